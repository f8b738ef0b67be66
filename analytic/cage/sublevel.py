"""Bottleneck (minimax) searches of a linear potential over triangulated slice free sets.

Used by :mod:`.energy`. For one orientation partition and one mode (``"over"`` / ``"under"``
as in :mod:`.slices`), the free set ``F_i = box \\ forbidden_i`` of every slice is cut into
closed triangles (a constrained Delaunay triangulation). A triangle is convex and the
potential ``U`` is linear in the translation, so

* inside one triangle, a straight move between two of its points never rises above the
  higher end, at every θ of the slice (the triangle is free at the slice's θ in its mode);
* two closed triangles ``T``, ``T'`` (same slice, or neighbouring slices at their shared
  orientation) that meet can be crossed at the lowest point of ``T ∩ T'``: a convex polygon
  whose vertices are vertices of one triangle lying in the other, or crossings of their edges.

The search is Dijkstra on the *bottleneck* cost: a triangle entered at level ``k`` reaches
its neighbour at ``max(k, min U(T ∩ T'))`` and the box boundary (every point of which is an
escape pose, :attr:`Scene.box`) at ``max(k, min U over its box vertices)``. Its value is the
least level ``e`` at which the start's component of ``∪_i F_i ∩ {U ≤ U(q₀) + e}`` (slices
linked where they meet) reaches the box boundary — exactly what a cap at ``e`` would give,
without one graph per level:

* ``over``: every collision-free escape path with ``max U ≤ U(q₀) + e`` continues to the
  box boundary without rising (see :mod:`.energy`) and runs through triangles that meet one
  after the other, so the value is a **lower** bound of the escape energy. Membership tests
  use a slack of ``TOL.coincide · D`` (more links: the value can only drop).
* ``under``: the triangles and crossing points found are a collision-free path (legs inside
  one triangle each) whose potential peaks at the value: an **upper** bound, with its path.

Triangles whose lowest point lies above the search's cap are dropped before any link is
computed (they cannot be on a path below the cap).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ..tolerance import RES
from .evaluators import Evaluations, SliceEvaluator
from .part import GROWN_ARC_FLOOR
from .scene import Scene
from .shapes import safe_buffer, sample_angles, sample_error

__all__ = ["SublevelSearch", "Found", "meet", "chain_poses"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    out: FloatArray = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _inside_xy(px: FloatArray, py: FloatArray, tx: FloatArray, ty: FloatArray, eps: float) -> NDArray[np.bool_]:
    """``(N, p)`` bool: point ``(px, py)[n, j]`` lies in the closed triangle ``(tx, ty)[n]`` (``(N, 3)``; slack ``eps``)."""
    o = np.sign((tx[:, 1] - tx[:, 0]) * (ty[:, 2] - ty[:, 0]) - (ty[:, 1] - ty[:, 0]) * (tx[:, 2] - tx[:, 0]))[:, None]
    ok = np.ones(px.shape, dtype=bool)
    for q in range(3):
        x0, y0 = tx[:, q : q + 1], ty[:, q : q + 1]
        ex = tx[:, (q + 1) % 3 : (q + 1) % 3 + 1] - x0
        ey = ty[:, (q + 1) % 3 : (q + 1) % 3 + 1] - y0
        L = np.hypot(ex, ey)
        ok &= o * (ex * (py - y0) - ey * (px - x0)) >= -eps * L
    return ok


def _inside(P: FloatArray, T: FloatArray, eps: float) -> NDArray[np.bool_]:
    """``(N, p)`` bool: point ``P[n, j]`` lies in the closed triangle ``T[n]`` (slack ``eps``, length unit)."""
    return _inside_xy(P[..., 0], P[..., 1], T[..., 0], T[..., 1], eps)


def meet(A: FloatArray, B: FloatArray, u: FloatArray, eps: float) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """For triangle pairs ``A[n]``, ``B[n]`` (``(N, 3, 2)`` each): do they meet, and where is ``u · p`` largest on ``A ∩ B``?

    Returns ``(ok (N,) bool, s (N,) float, p (N, 2) float)``: ``s = max u · p`` over the
    intersection (a vertex of it: a vertex of one triangle in the other, or an edge crossing).
    Membership and crossings take a slack of ``eps`` (length unit).

    The work runs on ``(N,)`` rows, one per vertex, edge or edge pair (numpy is several times
    slower on ``(N, 3)`` blocks broadcast against each other).
    """
    N = len(A)
    if N == 0:
        return np.zeros(0, dtype=bool), np.zeros(0), np.zeros((0, 2))
    # (3, N): row q holds vertex q of every pair
    ax, ay = np.ascontiguousarray(A[:, :, 0].T), np.ascontiguousarray(A[:, :, 1].T)
    bx, by = np.ascontiguousarray(B[:, :, 0].T), np.ascontiguousarray(B[:, :, 1].T)
    nxt = [1, 2, 0]
    rx, ry = ax[nxt] - ax, ay[nxt] - ay  # edges of A
    sx, sy = bx[nxt] - bx, by[nxt] - by  # edges of B
    lr = np.sqrt(rx * rx + ry * ry)
    ls = np.sqrt(sx * sx + sy * sy)
    oa = np.sign(rx[0] * ry[1] - ry[0] * rx[1])
    ob = np.sign(sx[0] * sy[1] - sy[0] * sx[1])
    u0, u1 = float(u[0]), float(u[1])
    ua, ub, ur = ax * u0 + ay * u1, bx * u0 + by * u1, rx * u0 + ry * u1
    cand: list[tuple[FloatArray, NDArray[np.bool_]]] = []  # (u · candidate point, is it in A ∩ B) per candidate
    for px, py, tx, ty, ex, ey, L, o, sv in ((ax, ay, bx, by, sx, sy, ls, ob, ua), (bx, by, ax, ay, rx, ry, lr, oa, ub)):
        lim = -eps * L
        for p in range(3):  # vertex p of one triangle inside the other (every edge's half-plane, with slack)
            ok = o * (ex[0] * (py[p] - ty[0]) - ey[0] * (px[p] - tx[0])) >= lim[0]
            for q in (1, 2):
                ok &= o * (ex[q] * (py[p] - ty[q]) - ey[q] * (px[p] - tx[q])) >= lim[q]
            cand.append((sv[p], ok))
    cp = RES.crossing_parallel
    tcs = []
    for i in range(3):  # edge i of A against edge j of B
        et = eps / lr[i]
        for j in range(3):
            den = rx[i] * sy[j] - ry[i] * sx[j]
            good = np.abs(den) > cp * lr[i] * ls[j]
            d = np.where(good, den, 1.0)
            qx, qy = bx[j] - ax[i], by[j] - ay[i]
            t = (qx * sy[j] - qy * sx[j]) / d
            w = (qx * ry[i] - qy * rx[i]) / d
            es = eps / ls[j]
            ok = good & (t >= -et) & (t <= 1 + et) & (w >= -es) & (w <= 1 + es)
            tc = np.clip(t, 0.0, 1.0)
            tcs.append(tc)
            cand.append((ua[i] + tc * ur[i], ok))
    best = np.full(N, -np.inf)
    k = np.zeros(N, dtype=np.int64)
    for c, (sv, ok) in enumerate(cand):  # the first highest candidate
        val = np.where(ok, sv, -np.inf)
        better = val > best
        best = np.where(better, val, best)
        k[better] = c
    found = np.isfinite(best)
    r = np.arange(N)
    px = np.where(k < 3, ax[np.minimum(k, 2), r], bx[np.clip(k - 3, 0, 2), r])
    py = np.where(k < 3, ay[np.minimum(k, 2), r], by[np.clip(k - 3, 0, 2), r])
    m3 = k >= 6
    if m3.any():
        kk = k[m3] - 6
        i3, rr = kk // 3, r[m3]
        tt = np.stack(tcs)[kk, rr]
        px[m3] = ax[i3, rr] + tt * rx[i3, rr]
        py[m3] = ay[i3, rr] + tt * ry[i3, rr]
    s = px * u0 + py * u1
    return found, np.where(found, s, -np.inf), np.stack([px, py], axis=1)


@dataclass
class _Links:
    """CSR adjacency ``a → (b, s, p)``: neighbour triangle, ``max u·p`` on the intersection and that point."""

    indptr: IntArray
    nbr: IntArray
    s: FloatArray
    pt: FloatArray
    lists: tuple[list[int], list[int], list[float]] | None = None

    @classmethod
    def build(cls, n: int, a: IntArray, b: IntArray, s: FloatArray, pt: FloatArray) -> "_Links":
        order = np.argsort(a, kind="stable")
        indptr = np.searchsorted(a[order], np.arange(n + 1)).astype(np.int64)
        return cls(indptr, b[order].astype(np.int64), s[order], pt[order])

    def levels(self, g: float, s0: float) -> tuple[list[int], list[int], list[float]]:
        """``(indptr, neighbours, levels)`` as flat Python lists: the links of triangle ``t`` are
        ``indptr[t] ≤ q < indptr[t + 1]``, each to ``neighbours[q]`` at level ``g (s₀ − s)`` (built once
        per links object)."""
        if self.lists is None:
            self.lists = (self.indptr.tolist(), self.nbr.tolist(), (g * (s0 - self.s)).tolist())
        return self.lists

    def point(self, t: int, q: int) -> FloatArray:
        out: FloatArray = self.pt[int(self.indptr[t]) + q]
        return out


@dataclass
class _Mesh:
    """The triangles of one slice's search domain (free, inside the escape hull, at or below the cap ``s ≥ cap_s``)."""

    tri: FloatArray  # (n, 3, 2)
    box: FloatArray  # (n, 4): x_min, y_min, x_max, y_max of each triangle
    exit_s: list[float]  # (n,) largest u·v over the triangle's target vertices (−inf: none)
    exit_pt: FloatArray  # (n, 2)
    cap_s: float
    links: _Links  # within the slice
    _tree: shapely.STRtree | None = None

    @property
    def n(self) -> int:
        return len(self.tri)

    def tree(self) -> shapely.STRtree:
        """An R-tree of the triangles' boxes (built on first use: large meshes only)."""
        if self._tree is None:
            b = self.box
            self._tree = shapely.STRtree(shapely.box(b[:, 0], b[:, 1], b[:, 2], b[:, 3]))
        return self._tree

    def containing(self, p: FloatArray, eps: float) -> list[int]:
        """Triangles holding point ``p`` (slack ``eps``)."""
        if self.n == 0:
            return []
        b = self.box
        cand = np.flatnonzero((b[:, 0] <= p[0] + eps) & (b[:, 2] >= p[0] - eps) & (b[:, 1] <= p[1] + eps) & (b[:, 3] >= p[1] - eps))
        if len(cand) == 0:
            return []
        ok = _inside(np.broadcast_to(p, (len(cand), 1, 2)).copy(), self.tri[cand], eps)[:, 0]
        return [int(x) for x in cand[ok]]


def _box_pairs(mi: _Mesh, mk: _Mesh) -> tuple[IntArray, IntArray]:
    """Index pairs ``(a, b)`` of triangles of ``mi`` and ``mk`` whose closed boxes intersect.

    All pairs at once in numpy while ``n_i · n_k ≤ RES.box_pairs``, else through an R-tree of
    ``mk``'s boxes (the same pairs).
    """
    if not (mi.n and mk.n):
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    bi, bk = mi.box, mk.box
    if mi.n * mk.n <= RES.box_pairs:
        hit = (bi[:, None, 0] <= bk[None, :, 2]) & (bi[:, None, 2] >= bk[None, :, 0])
        hit &= (bi[:, None, 1] <= bk[None, :, 3]) & (bi[:, None, 3] >= bk[None, :, 1])
        a, b = np.nonzero(hit)
        return a.astype(np.int64), b.astype(np.int64)
    a, b = mk.tree().query(shapely.box(bi[:, 0], bi[:, 1], bi[:, 2], bi[:, 3]))
    return a.astype(np.int64), b.astype(np.int64)


@dataclass(frozen=True)
class Found:
    """A search result: the level reached and the chain of triangles that reaches it.

    ``chain[q] = (slice, triangle, point)``: the triangle entered at ``point`` (the start point
    for ``q = 0``); ``exit`` is the target vertex the last triangle leaves by.
    ``level`` is in energy units relative to ``U(q₀)`` (the search's start level included).
    """

    level: float
    chain: tuple[tuple[int, int, FloatArray], ...]
    exit: FloatArray
    #: slices of the path's top: where its own points are within the search's ``window`` of ``level``
    critical: frozenset[int] = frozenset()


def _halfplanes(poly: BaseGeometry) -> tuple[FloatArray, FloatArray]:
    """Outward unit normals ``(e, 2)`` and offsets ``(e,)`` of a convex polygon: ``poly = {x : n · x ≤ c}``."""
    xy = shapely.get_coordinates(poly)  # the exterior ring, closed (a convex polygon has no holes)
    d = xy[1:] - xy[:-1]
    if float(np.sum(xy[:-1, 0] * xy[1:, 1] - xy[1:, 0] * xy[:-1, 1])) <= 0:  # clockwise: the edges reversed
        d = -d
    n = np.stack([d[:, 1], -d[:, 0]], axis=1)
    L = np.hypot(n[:, 0], n[:, 1])
    keep = L > 0
    n = n[keep] / L[keep, None]
    c = np.einsum("ij,ij->i", n, xy[:-1][keep])
    return n, c


class SublevelSearch:
    """Bottleneck searches over one scene, mode and field, caching meshes and links per slice interval.

    Parameters
    ----------
    scene : Scene
    mode : "over" or "under"
    evaluator : SliceEvaluator
        Computes the forbidden union of each slice (the part's caches shared with the
        verifier and other problems on the part).
    fixed : int
        Leading robots whose per-slice union is cached on the part.
    u : (2,) float
        Unit field direction; ``g`` its magnitude; ``s0 = u · t₀``. ``U − U(q₀) = g (s₀ − u · t)``.
    counter : Evaluations
        Slice evaluations, incremented per forbidden set computed here.
    forbidden : dict, optional
        Already computed forbidden unions per interval (e.g. the verifier's over-approximation).

    Notes
    -----
    **Targets.** Write ``C`` for the robot centres and obstacle vertices and ``V`` for the
    vertices of the part's hull about its centroid. At orientation θ the pose is an escape
    pose (:meth:`Scene.escaped`) exactly when the translation lies outside
    ``K_θ = hull(C − R(θ) V) ⊕ disc(r)``. Within a slice, sample θ at the
    :func:`~analytic.cage.slices.sample_angles` ``θ_j``; between samples the support function
    of ``hull(C − R(θ) V)`` moves by at most the sampling error ``ε``
    (:func:`~analytic.cage.slices.sample_error` at radius ``ρ``), so

    * ``over``: with ``θm`` the mid-angle, ``K_θ ⊇ hull(C − R(θm) V) ⊖ δ_P =: K⁻`` for every θ
      of the slice (``δ_P = ρ · 2 sin(h / 2)`` bounds how far the support function moves within
      the half-width ``h``; a convex set eroded: its edges moved in). A real escape path,
      before it first reaches an escape pose, leaves ``K⁻``; the search domain is ``F_i ∩ K⁻``
      and its targets the vertices on ``∂K⁻``. (A smaller ``K⁻`` would do as well; this one
      is small and cheap.)
    * ``under``: ``K_θ ⊆ hull(∪_j (C − R(θ_j) V)) ⊕ (r + ε) =: K⁺`` (edges moved out; plus a
      hair). A translation on ``∂K⁺`` is an escape pose at every θ of the slice; the domain
      is ``F_i ∩ K⁺`` and its targets the vertices on ``∂K⁺``.

    Both domains are clipped to the box (whose boundary is escape poses too) and to the cap.
    """

    def __init__(
        self,
        scene: Scene,
        mode: str,
        evaluator: SliceEvaluator,
        fixed: int,
        u: FloatArray,
        g: float,
        s0: float,
        counter: Evaluations,
        forbidden: dict[tuple[float, float], BaseGeometry] | None = None,
    ) -> None:
        self.scene = scene
        self.mode = mode
        self.evaluator = evaluator
        self.fixed = fixed
        self.u = np.asarray(u, dtype=float)
        self.g = float(g)
        self.s0 = float(s0)
        self.counter = counter
        self.eps = scene.polygon.length_tol("coincide")
        self._forbidden: dict[tuple[float, float], BaseGeometry] = dict(forbidden or {})
        self._meshes: dict[tuple[float, float], _Mesh] = {}
        self._cross: dict[tuple[tuple[float, float], tuple[float, float]], tuple[_Mesh, _Mesh, _Links]] = {}
        x0, y0, x1, y1 = scene.box
        self.box = (x0, y0, x1, y1)
        self._boxgeom = shapely.box(x0, y0, x1, y1)
        pts = [scene.robots] + list(scene.obstacles)
        self._C = np.vstack(pts)
        hull = shapely.MultiPoint(scene.local).convex_hull
        self._V = np.asarray(hull.exterior.coords)[:-1]
        span = 4.0 * (x1 - x0 + y1 - y0)
        self._span = span
        self._centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])

    # ------------------------------------------------------------------ geometry per slice
    def forbidden(self, key: tuple[float, float]) -> BaseGeometry:
        got = self._forbidden.get(key)
        if got is None:
            self.counter.add()
            got = self.evaluator.forbidden(self.scene, key[0], key[1], self.mode, None, self.fixed)
            self._forbidden[key] = got
        return got

    def cap_s(self, cap: float) -> float:
        return -math.inf if math.isinf(cap) else self.s0 - cap / self.g

    def hull(self, key: tuple[float, float]) -> BaseGeometry:
        """``K⁻`` (over) or ``K⁺`` (under) of the slice (see the class notes)."""
        a, b = key
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        ang = mid + sample_angles(half)
        if self.mode == "over":  # the middle sample's hull moved by r − δ_P: its support function is at most
            # that of K_θ at every θ of the slice, so it lies inside every K_θ (a smaller search domain)
            ang = ang[len(ang) // 2 : len(ang) // 2 + 1]
        c, s_ = np.cos(ang), np.sin(ang)
        V = self._V
        # R(θ) v for every sample θ and hull vertex v: (S, n, 2)
        RV = np.stack([c[:, None] * V[None, :, 0] - s_[:, None] * V[None, :, 1], s_[:, None] * V[None, :, 0] + c[:, None] * V[None, :, 1]], axis=2)
        pts = self._C[None, :, None, :] - RV[:, None, :, :]  # (S, k, n, 2)
        # the hull of a line string through the points: the same hull as of the multipoint, without a
        # point geometry per point (3-4x faster)
        H = shapely.convex_hull(shapely.linestrings(pts.reshape(-1, 2)))
        if self.mode == "over":
            d = self.scene.radius - (self.scene.delta(half, with_radius=False) + self.eps)
        else:
            d = self.scene.radius + sample_error(self.scene.rho, half) + RES.target_slack * self.eps
        if H.is_empty or H.geom_type != "Polygon":
            return shapely.Polygon()
        if self.mode == "over" and d > 0:  # rounded corners on the inner side (chords inside the exact dilation)
            return safe_buffer(H, d, inner=True, error=max(GROWN_ARC_FLOOR * d, self.eps))
        return shapely.buffer(H, d, join_style="mitre", mitre_limit=1e6)

    def _below(self, cap_s: float) -> BaseGeometry:
        """The half-plane ``u · t ≥ cap_s`` (around the box), or the box's surroundings if uncapped."""
        u = self.u
        w = np.array([-u[1], u[0]])
        L = self._span
        base = self._centre + u * ((cap_s if math.isfinite(cap_s) else float(u @ self._centre) - L) - float(u @ self._centre))
        return shapely.Polygon([base + w * L, base - w * L, base - w * L + u * 2 * L, base + w * L + u * 2 * L])

    def mesh(self, key: tuple[float, float], cap_s: float) -> _Mesh:
        got = self._meshes.get(key)
        if got is not None and got.cap_s <= cap_s:
            return got
        K = self.forbidden(key)
        Q = self.hull(key)
        dom = shapely.clip_by_rect(Q, *self.box)  # Q is convex: the clip is exact and valid
        if math.isfinite(cap_s):
            dom = shapely.intersection(dom, self._below(cap_s))
        free = dom.difference(K) if not K.is_empty else dom
        tris = shapely.get_parts(shapely.constrained_delaunay_triangles(free)) if not free.is_empty else np.zeros(0, dtype=object)
        T = shapely.get_coordinates(tris).reshape(-1, 4, 2)[:, :3].copy() if len(tris) else np.zeros((0, 3, 2))
        area = 0.5 * np.abs(_cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]))
        T = T[area > 0]
        n = len(T)
        s = T @ self.u
        # target vertices: on ∂Q (or the box boundary)
        flat = T.reshape(-1, 2)
        if not Q.is_empty:
            nq, cq = _halfplanes(Q)
            out = np.max(flat @ nq.T - cq[None, :], axis=1) >= -self.eps
        else:
            out = np.ones(len(flat), dtype=bool)
        x0, y0, x1, y1 = self.box
        out |= (flat[:, 0] <= x0) | (flat[:, 0] >= x1) | (flat[:, 1] <= y0) | (flat[:, 1] >= y1)
        es = np.where(out.reshape(n, 3), s, -np.inf)
        k = np.argmax(es, axis=1) if n else np.zeros(0, dtype=np.int64)
        exit_s = es[np.arange(n), k]
        exit_pt = T[np.arange(n), k]
        bb = np.concatenate([T.min(axis=1), T.max(axis=1)], axis=1) if n else np.zeros((0, 4))
        links = self._inner_links(T, s, free)
        m = _Mesh(T, bb, exit_s.tolist(), exit_pt, cap_s, links)
        self._meshes[key] = m
        return m

    def _inner_links(self, T: FloatArray, s: FloatArray, free: BaseGeometry) -> _Links:
        """Links between triangles of one slice: shared edges, and shared pinch vertices.

        The triangles of one constrained Delaunay triangulation meet at shared vertices or
        edges. Two triangles around a vertex are joined through the fan of triangles around
        it (at that vertex's level) unless the free set pinches there: a point where two of
        its rings (or polygons) touch, which GEOS outputs as a vertex of both. Those vertices
        link every triangle around them.
        """
        n = len(T)
        if n == 0:
            return _Links.build(0, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 2)))
        flat = T.reshape(-1, 2)
        uz, vid = np.unique(flat[:, 0] + 1j * flat[:, 1], return_inverse=True)  # exact: both doubles kept
        uniq = np.stack([uz.real, uz.imag], axis=1)
        vid = vid.reshape(n, 3)
        vs = uniq @ self.u
        tri_of = np.repeat(np.arange(n), 3)
        e0 = vid.reshape(-1)
        e1 = vid[:, [1, 2, 0]].reshape(-1)
        lo, hi = np.minimum(e0, e1), np.maximum(e0, e1)
        code = lo.astype(np.int64) * (len(uniq) + 1) + hi
        order = np.argsort(code, kind="stable")
        cs = code[order]
        same = np.flatnonzero(cs[1:] == cs[:-1])
        a = tri_of[order][same]
        b = tri_of[order][same + 1]
        lo_v, hi_v = lo[order][same], hi[order][same]
        pick = np.where(vs[lo_v] >= vs[hi_v], lo_v, hi_v)
        A, B, S, P = [a], [b], [vs[pick]], [uniq[pick]]
        # pinch vertices: ring coordinates shared by two rings / polygons
        rings = shapely.get_rings(shapely.get_parts(free))
        if len(rings) > 1:
            xy, ri = shapely.get_coordinates(rings, return_index=True)
            last = np.append(ri[1:] != ri[:-1], True)  # the closing point of each ring
            allr = xy[~last]
            rz, rc = np.unique(allr[:, 0] + 1j * allr[:, 1], return_counts=True)
            pinch = np.stack([rz.real, rz.imag], axis=1)[rc > 1]
            for v in (np.flatnonzero(np.all(uniq == q[None, :], axis=1)) for q in pinch):
                if len(v) == 0:
                    continue
                ts = np.flatnonzero(np.any(vid == int(v[0]), axis=1))
                if len(ts) > 1:
                    A.append(np.full(len(ts) - 1, ts[0]))
                    B.append(ts[1:])
                    S.append(np.full(len(ts) - 1, vs[int(v[0])]))
                    P.append(np.repeat(uniq[int(v[0])][None, :], len(ts) - 1, axis=0))
        a, b, ss, pp = np.concatenate(A), np.concatenate(B), np.concatenate(S), np.concatenate(P)
        return _Links.build(n, np.concatenate([a, b]), np.concatenate([b, a]), np.concatenate([ss, ss]), np.concatenate([pp, pp]))

    def cross(self, ki: tuple[float, float], kk: tuple[float, float], cap_s: float) -> _Links:
        """Links from the triangles of slice interval ``ki`` to those of ``kk``."""
        mi, mk = self.mesh(ki, cap_s), self.mesh(kk, cap_s)
        got = self._cross.get((ki, kk))
        if got is not None and got[0] is mi and got[1] is mk:
            return got[2]
        a, b = _box_pairs(mi, mk)
        ok, ss, pp = meet(mi.tri[a], mk.tri[b], self.u, self.eps)
        a, b, ss, pp = a[ok], b[ok], ss[ok], pp[ok]
        fwd = _Links.build(mi.n, a, b, ss, pp)
        bwd = _Links.build(mk.n, b, a, ss, pp)
        self._cross[(ki, kk)] = (mi, mk, fwd)
        self._cross[(kk, ki)] = (mk, mi, bwd)
        return fwd

    def prepare(self, keys: list[tuple[float, float]], cap_s: float, only: set[int] | None = None) -> None:
        """Build the meshes of the slices and the links of neighbouring pairs not cached yet (one vectorised
        intersection test for all new pairs)."""
        m = len(keys)
        idx = range(m) if only is None else sorted(only)
        for i in idx:
            self.mesh(keys[i], cap_s)
        todo = []
        for i in idx:
            j = (i + 1) % m
            if only is not None and j not in only:
                continue
            ki, kk = keys[i], keys[j]
            mi, mk = self._meshes[ki], self._meshes[kk]
            got = self._cross.get((ki, kk))
            if got is not None and got[0] is mi and got[1] is mk:
                continue
            a, b = _box_pairs(mi, mk)
            todo.append((ki, kk, mi, mk, a, b))
        if not todo:
            return
        A = np.concatenate([t[2].tri[t[4]] for t in todo]) if todo else np.zeros((0, 3, 2))
        B = np.concatenate([t[3].tri[t[5]] for t in todo]) if todo else np.zeros((0, 3, 2))
        ok, ss, pp = meet(A, B, self.u, self.eps)
        pos = 0
        for ki, kk, mi, mk, a, b in todo:
            sl = slice(pos, pos + len(a))
            pos += len(a)
            o = ok[sl]
            a2, b2, s2, p2 = a[o], b[o], ss[sl][o], pp[sl][o]
            fwd = _Links.build(mi.n, a2, b2, s2, p2)
            bwd = _Links.build(mk.n, b2, a2, s2, p2)
            self._cross[(ki, kk)] = (mi, mk, fwd)
            self._cross[(kk, ki)] = (mk, mi, bwd)

    # ------------------------------------------------------------------ the search
    def search(
        self,
        thetas: FloatArray,
        starts: list[tuple[int, FloatArray, float]],
        cap: float = math.inf,
        more: float | None = None,
        only: set[int] | None = None,
        window: float = 0.0,
    ) -> tuple[Found | None, list[Found]]:
        """Least bottleneck level from the start points to a target, at most ``cap``.

        Parameters
        ----------
        thetas : (m + 1,) float
            The partition.
        starts : list of (slice, point (2,), level)
            Start points in a slice and the level already spent to get there.
        cap : float
            Levels above it are not explored.
        more : float, optional
            Keep searching after the first target, collecting every slice's first target
            reached at a level below ``more`` (the other leaks). From the first target on,
            links across slices are no longer followed: a further leak climbs, inside its own
            slice, out of what the start reached below the first target's level (its *basin*),
            so each slice's own passage shows (instead of every slice being reached over the
            first leak's saddle, at its level). The first result is unaffected; the others are
            only where to refine.
        only : set of int, optional
            Search these slices only (a corridor; any path found is still valid).
        window : float
            :attr:`Found.critical` holds the slices where the path itself (its entry points
            and exit vertex) is within ``window`` of its level: its top (:func:`_tops`).

        Returns
        -------
        (Found or None, list of Found)
            The cheapest result, and the further leaks (one per slice, cheapest first).
        """
        th = np.asarray(thetas, dtype=float).tolist()
        m = len(th) - 1
        keys = list(zip(th[:-1], th[1:]))
        cs = self.cap_s(cap)
        g, s0 = self.g, self.s0
        inf = math.inf
        self.prepare(keys, cs, only)
        meshes: dict[int, _Mesh] = {}
        best: dict[int, list[float]] = {}
        #: parent of (i, t): (slice, triangle, links, link index) or the start point
        parent: dict[int, list[Any]] = {}
        heap: list[tuple[float, int, int, int]] = []  # (level, kind 0 tri / 1 exit, slice, tri)
        rel: dict[int, list[tuple[int, list[float], list[Any], list[int], list[int], list[float], _Links]]] = {}

        def mesh_of(i: int) -> _Mesh:
            got = meshes.get(i)
            if got is None:
                got = meshes[i] = self.mesh(keys[i], cs)
                best[i] = [inf] * got.n
                parent[i] = [None] * got.n
            return got

        for i, p, lev in starts:
            if lev > cap or (only is not None and i not in only):
                continue
            for t in mesh_of(i).containing(p, self.eps):
                if lev < best[i][t]:
                    best[i][t] = lev
                    parent[i][t] = np.asarray(p, dtype=float)
                    heapq.heappush(heap, (lev, 0, i, t))
        if not heap:  # no start point in the domain: it lies outside the target hull (or above the cap)
            return _outside(starts, cap, only), []
        first: Found | None = None
        leaks: list[Found] = []
        leaked: set[int] = set()
        limit = cap
        #: after the first leak (with ``more``): links across slices are no longer followed, so each
        #: further slice's leak climbs out of the start's basin in that slice (see the docstring)
        local = False
        while heap:
            k, kind, i, t = heapq.heappop(heap)
            if k > limit:
                break
            if kind == 0:
                if k > best[i][t]:
                    continue
                mesh = meshes[i]
                es = mesh.exit_s[t]
                if es >= cs and es > -inf:
                    ke = g * (s0 - es)
                    if ke > k:
                        heapq.heappush(heap, (ke, 1, i, t))
                    elif i not in leaked:  # the exit is no higher than the triangle's level: a leak at k now
                        kind = 1
                if kind == 0 or local:
                    R = rel.get(i)
                    if R is None:
                        R = []
                        for j in (i, (i - 1) % m, (i + 1) % m):
                            if only is not None and j not in only:
                                continue
                            L = mesh.links if j == i else self.cross(keys[i], keys[j], cs)
                            mesh_of(j)
                            ipl, nbl, lvl = L.levels(g, s0)
                            R.append((j, best[j], parent[j], ipl, nbl, lvl, L))
                        rel[i] = R
                    for j, bj, pj, ipl, nbl, lvl, L in R[:1] if local else R:
                        q0 = ipl[t]
                        for q in range(q0, ipl[t + 1]):
                            lv = lvl[q]
                            if lv <= cap:
                                key = lv if lv > k else k
                                h = nbl[q]
                                if key < bj[h]:
                                    bj[h] = key
                                    pj[h] = (i, t, L, q - q0)
                                    heapq.heappush(heap, (key, 0, j, h))
                    if kind == 0:
                        continue
            if i in leaked:
                continue
            leaked.add(i)
            ex = meshes[i].exit_pt[t].copy()
            crit = _tops(best, parent, i, t, k - window, g, s0, g * (s0 - meshes[i].exit_s[t]))
            if first is None:
                first = Found(k, self._chain(i, t, parent), ex, crit)
                if more is None:
                    break
                limit = min(cap, more)
                local = True
            else:  # further leaks: their slice and exit only
                leaks.append(Found(k, ((i, t, ex),), ex, crit))
        return first, leaks

    def _chain(self, i: int, t: int, parent: dict[int, list[Any]]) -> tuple[tuple[int, int, FloatArray], ...]:
        out = []
        while True:
            par = parent[i][t]
            if isinstance(par, tuple):
                pi, pt_, L, q = par
                out.append((i, t, np.asarray(L.point(pt_, q), dtype=float).copy()))
                i, t = pi, pt_
            else:
                out.append((i, t, np.asarray(par, dtype=float).copy()))
                break
        out.reverse()
        return tuple(out)


def chain_poses(scene: Scene, thetas: FloatArray, found: Found, head: list[FloatArray]) -> FloatArray:
    """Poses ``(x, y, θ)`` of an ``under`` search result, after the ``head`` poses (start, first move).

    Each leg runs inside one triangle of one slice: between two consecutive entry points of
    the same slice at a constant θ, into the next slice at their shared orientation (θ
    unwrapped, so it may leave ``[0, 2π)``), and out to the exit vertex on the box boundary.
    """
    th = np.asarray(thetas, dtype=float)
    m = len(th) - 1
    i0 = found.chain[0][0]
    w = 0 if i0 == 0 else -1  # slice m − 1 is [−Δ, 0] in unwrapped angles
    phi = float(head[-1][2])
    poses = list(head)
    for (i, _, _), (k, _, p) in zip(found.chain[:-1], found.chain[1:]):
        if k == i:
            b = phi
        elif k == (i + 1) % m:
            b = float(th[i + 1]) + 2 * math.pi * w
            if i == m - 1:
                w += 1
        else:
            b = float(th[i]) + 2 * math.pi * w
            if i == 0:
                w -= 1
        poses.append(np.array([p[0], p[1], b]))
        phi = b
    poses.append(np.array([found.exit[0], found.exit[1], phi]))
    return np.array(poses)


def _tops(best: dict[int, list[float]], parent: dict[int, list[Any]], i: int, t: int, floor: float, g: float, s0: float, exit_level: float) -> frozenset[int]:
    """Slices of the *top* of the search path ending at node ``(i, t)``: where the path itself is at a level ``≥ floor``.

    The path's level at a node is that of the point it enters by (the start point, or the
    link point; a link across slices counts for both), and at its end that of the exit vertex
    (``exit_level``); ``U`` is linear in the translation, so the path's highest points are among
    them. Walking back stops at the first node reached below ``floor`` (keys never decrease
    along a path of the search, and a node's own level is at most its key). Never empty.
    """
    crit = {i} if exit_level >= floor else set()
    ci, ct = i, t
    while best[ci][ct] >= floor:
        par = parent[ci][ct]
        if not isinstance(par, tuple):  # the start point: its level is the node's key
            crit.add(ci)
            break
        pi, pt_, L, q = par
        if g * (s0 - float(L.s[int(L.indptr[pt_]) + q])) >= floor:
            crit.add(ci)
            crit.add(pi)
        ci, ct = pi, pt_
    return frozenset(crit or {i})


def _outside(starts: list[tuple[int, FloatArray, float]], cap: float, only: set[int] | None) -> Found | None:
    """The result when no start point lies in a searched domain: every start is already an
    exit (outside the target hull); the cheapest one, or None when all are above ``cap``."""
    ok = [(lev, i, p) for i, p, lev in starts if lev <= cap and (only is None or i in only)]
    if not ok:
        return None
    lev, _, p = min(ok, key=lambda x: x[0])
    return Found(lev, tuple((i_, -1, np.asarray(p_, dtype=float)) for _, i_, p_ in ok), np.asarray(p, dtype=float))
