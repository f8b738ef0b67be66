"""All immobilizing grasps of a polygon (van der Stappen, Wentink, Overmars 1999).

Three enumerations, each returning a frozen :class:`GraspSet` of regions, one per edge
tuple, each region a constant-size description of the finger placements it induces and
able to :meth:`sample` concrete grasps:

- :func:`form_closure_grasps` — ``Q(P)``: edge quadruples (a multiset; an edge may hold
  two fingers) with ``F(e1..e4)`` as the union of ≤ 2 convex cells of the unit 4-cube
  (:mod:`analytic.fc_cells`). Grasps with fingers at concave vertices are the points of
  these cells on the closed cube faces at concave endpoints.
- :func:`second_order_grasps` — edge triples with ``I(e1, e2, e3)``: the convex polygon
  of concurrency points ``p = slab(e1) ∩ slab(e2) ∩ slab(e3)``; each ``p`` stands for the
  fingers obtained by projecting ``p`` onto the three edges (§4.1). A triple is reported
  when the slab directions positively span R², the intersection has interior and the
  three edge lines bound a triangle on the polygon's side (the Rimon–Burdick condition;
  the paper's ``slab⁺`` test is necessary but not sufficient for non-convex parts, see
  :mod:`analytic.immobility`). For convex polygons this is exactly the paper's ``T₁⁺(P)``.
  Two-finger grasps (a finger at a concave vertex) are the region's points projecting to
  that vertex on both incident edges.
- :func:`line_grasps` — ``T′(P)``: a convex-hull edge ``e`` (line contact) and two edges
  with ``F_e(e1, e2) = slab(e) ∩ slab(e1) ∩ slab(e2)`` (Lemma 2, §5.1).

Two implementations are held to one contract (``method=``): ``"brute"`` tests every tuple
with vectorised kernels; ``"search"`` (:mod:`analytic.grasps_search`) follows the paper's
reduction to geometric searching and only visits candidate tuples. Both finish with the
same constant-time kernels, so they return identical sets.

Regions with empty interior (within ``TOL.degenerate · D``) are not reported; their count
is in ``stats["degenerate"]``.
"""

from __future__ import annotations

import enum
import itertools
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable, Iterator, cast

import numpy as np
from numpy.typing import NDArray

from .fc_cells import cell_margins, cramer_affine, sample_cell
from .immobility import hull_edges
from .polygon import Polygon
from .slabs import Slabs, chebyshev_radius, clip_region, inward_triangle, positively_span3, slabs_of

__all__ = [
    "GraspKind",
    "FormClosureRegion",
    "ConcurrencyRegion",
    "GraspSet",
    "form_closure_grasps",
    "second_order_grasps",
    "line_grasps",
    "brute_triples",
    "brute_line_triples",
    "brute_quadruples",
    "finish_triples",
    "finish_quadruples",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class GraspMethod(enum.StrEnum):
    """How an enumeration finds its candidate tuples (compares equal to ``"brute"`` / ``"search"``)."""

    BRUTE = "brute"
    SEARCH = "search"


class GraspKind(str, enum.Enum):
    """Which enumeration a :class:`GraspSet` holds."""

    FORM_CLOSURE = "form-closure"
    SECOND_ORDER = "second-order"
    LINE = "line"


# ---------------------------------------------------------------------------- regions
@dataclass(frozen=True, eq=False)
class FormClosureRegion:
    """``F(e1, e2, e3, e4)``: form-closure placements of four fingers on four edges.

    Attributes
    ----------
    edges : (4,) tuple of int
        Sorted edge multiset.

    The cell description is computed on first use (constant time per quadruple):
    :attr:`affine` (``λ(α) = g0 + G α``), :attr:`margins` and :attr:`centres` of the two
    Cramer-sign cells, and :attr:`cells` (the signs whose cell has interior).
    """

    polygon: Polygon
    edges: tuple[int, int, int, int]

    @cached_property
    def affine(self) -> tuple[FloatArray, FloatArray]:
        """``(g0 (4,), G (4, 4))``: cell ``s`` is ``s·(g0 + G α) > 0`` on ``(0, 1)⁴``."""
        g0, G = cramer_affine(slabs_of(self.polygon), np.array([self.edges]))
        return g0[0], G[0]

    @cached_property
    def _lp(self) -> tuple[FloatArray, FloatArray]:
        g0, G = self.affine
        m, c = cell_margins(g0[None], G[None])
        return m[0], c[0]

    @property
    def margins(self) -> FloatArray:
        """(2,) float: LP margin of the cells ``s = +1, −1`` (``≤ TOL.degenerate``: empty)."""
        return self._lp[0]

    @property
    def centres(self) -> FloatArray:
        """(2, 4) float: a deepest point of each cell."""
        return self._lp[1]

    @property
    def cells(self) -> tuple[int, ...]:
        """Signs of the non-empty cells (1 or 2 of them)."""
        tol = self.polygon.tol.degenerate
        return tuple(s for s, m in zip((1, -1), self.margins) if m > tol)

    def contains(self, alpha: FloatArray) -> NDArray[np.bool_]:
        """(k,) bool: parameters ``alpha`` (k, 4) lie in ``F`` (strictly inside a cell)."""
        g0, G = self.affine
        lam = g0[None] + np.asarray(alpha, dtype=float) @ G.T
        return cast("NDArray[np.bool_]", np.all(lam > 0, axis=1) | np.all(lam < 0, axis=1))

    def points(self, alpha: FloatArray) -> FloatArray:
        """(k, 4, 2) float: finger positions for parameters ``alpha`` (k, 4)."""
        V = self.polygon.vertices
        E = self.polygon.edge_vectors
        e = np.array(self.edges)
        return cast("FloatArray", V[e][None] + np.asarray(alpha)[..., None] * E[e][None])

    def sample(self, k: int, seed: int | np.random.Generator = 0) -> FloatArray:
        """(k, 4, 2) float: ``k`` form-closure grasps drawn from the cells (hit-and-run)."""
        rng = np.random.default_rng(seed)
        out = np.empty((k, 4))
        cells = self.cells
        g0, G = self.affine
        which = rng.choice(len(cells), size=k) if cells else np.zeros(k, dtype=int)
        for ci, s in enumerate(cells):
            sel = np.flatnonzero(which == ci)
            if len(sel):
                si = 0 if s > 0 else 1
                out[sel] = sample_cell(g0, G, float(s), self.centres[si], float(self.margins[si]), len(sel), rng)
        return self.points(out)


@dataclass(frozen=True, eq=False)
class ConcurrencyRegion:
    """A convex polygon of concurrency points standing for grasps (2nd order or line).

    Attributes
    ----------
    edges : tuple of int
        Second order: the sorted edge triple. Line: ``(line edge, e1, e2)``.
    finger_edges : tuple of int
        Edges that carry point fingers (all three, or ``(e1, e2)`` for a line grasp).
    radius : float
        Inradius of the region (units of the polygon; > 0).
    """

    polygon: Polygon
    kind: GraspKind
    edges: tuple[int, ...]
    finger_edges: tuple[int, ...]
    radius: float

    @cached_property
    def vertices(self) -> FloatArray:
        """(k, 2) float: the region's vertices in world coordinates (CCW)."""
        sl = slabs_of(self.polygon)
        poly = clip_region(sl, self.edges)
        return poly * self.polygon.diameter + self.polygon.centroid

    def fingers(self, p: FloatArray) -> FloatArray:
        """(k, f, 2) float: the finger positions represented by concurrency points ``p`` (k, 2)."""
        p = np.atleast_2d(np.asarray(p, dtype=float))
        V = self.polygon.vertices
        E = self.polygon.edge_vectors
        e = np.array(self.finger_edges)
        u = E[e] / np.linalg.norm(E[e], axis=1)[:, None]
        t = ((p[:, None, :] - V[e][None]) * u[None]).sum(axis=2)
        return cast("FloatArray", V[e][None] + t[..., None] * u[None])

    def sample_points(self, k: int, seed: int | np.random.Generator = 0) -> FloatArray:
        """(k, 2) float: concurrency points uniform in the region shrunk towards its centroid."""
        rng = np.random.default_rng(seed)
        P = self.vertices
        c = P.mean(axis=0)
        P = c + (P - c) * 0.98
        tri = np.array([[0, i, i + 1] for i in range(1, len(P) - 1)])
        d1, d2 = P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]]
        a = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
        pick = rng.choice(len(tri), size=k, p=a / a.sum())
        r1, r2 = rng.random(k), rng.random(k)
        flip = r1 + r2 > 1
        r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
        A, B, C = P[tri[pick, 0]], P[tri[pick, 1]], P[tri[pick, 2]]
        return cast("FloatArray", A + r1[:, None] * (B - A) + r2[:, None] * (C - A))

    def sample(self, k: int, seed: int | np.random.Generator = 0) -> FloatArray:
        """(k, f, 2) float: ``k`` grasps (finger positions) represented by points of the region."""
        return self.fingers(self.sample_points(k, seed))


Region = FormClosureRegion | ConcurrencyRegion


@dataclass(frozen=True, eq=False)
class GraspSet:
    """The result of an enumeration.

    Attributes
    ----------
    kind : GraspKind
    polygon : Polygon
    edges : (m, k) int, read-only
        The edge tuples, sorted lexicographically (k = 4 form closure, 3 otherwise; for
        line grasps the first column is the hull edge carrying the line).
    method : GraspMethod
        ``"brute"`` or ``"search"`` (a str enum).
    stats : dict
        ``candidates`` (tuples given to the final kernels), ``degenerate`` (rejected with
        empty interior, within tolerance), ``lp`` (form closure: tuples that needed the LP).

    Regions (:class:`FormClosureRegion` / :class:`ConcurrencyRegion`) are built on
    access (``regions``, ``region(i)``, iteration), so huge outputs stay arrays.
    """

    kind: GraspKind
    polygon: Polygon
    edges: IntArray
    method: GraspMethod
    stats: dict[str, Any] = field(default_factory=dict)
    radius: FloatArray | None = None

    @cached_property
    def tuples(self) -> tuple[tuple[int, ...], ...]:
        """The edge tuples, sorted."""
        return tuple(tuple(int(x) for x in row) for row in self.edges)

    def __len__(self) -> int:
        return int(len(self.edges))

    def region(self, i: int) -> Region:
        """The region of tuple ``i``."""
        row = tuple(int(x) for x in self.edges[i])
        if self.kind is GraspKind.FORM_CLOSURE:
            return FormClosureRegion(self.polygon, row)  # type: ignore[arg-type]
        fe = row if self.kind is GraspKind.SECOND_ORDER else row[1:]
        rad = float(self.radius[i]) if self.radius is not None else float("nan")
        return ConcurrencyRegion(self.polygon, self.kind, row, fe, rad)

    @cached_property
    def regions(self) -> tuple[Region, ...]:
        """All regions (built on first access)."""
        return tuple(self.region(i) for i in range(len(self)))

    def __iter__(self) -> Iterator[Region]:
        return (self.region(i) for i in range(len(self)))

    @cached_property
    def cells(self) -> int:
        """Number of convex cells (form closure: 1–2 per quadruple, computed; otherwise one per tuple).

        Form closure: the same count as ``sum(len(r.cells) for r in self)`` (each region's
        LP margins), decided in blocks by grid witnesses and emptiness bounds first, the
        LP only for the rest (:func:`form_closure_cell_signs`).
        """
        if self.kind is GraspKind.FORM_CLOSURE:
            return int(form_closure_cell_signs(self.polygon, self.edges).sum())
        return len(self)

    def sample(self, k: int, seed: int = 0) -> list[tuple[tuple[int, ...], FloatArray]]:
        """``k`` grasps from randomly chosen regions: list of ``(edges, fingers (f, 2))``."""
        rng = np.random.default_rng(seed)
        if len(self) == 0:
            return []
        pick = rng.choice(len(self), size=k, replace=k > len(self))
        out = []
        for i in pick:
            r = self.region(int(i))
            out.append((r.edges, r.sample(1, rng)[0]))
        return out


# --------------------------------------------------------------------- final kernels
def finish_triples(polygon: Polygon, sl: Slabs, idx: IntArray, kind: GraspKind) -> tuple[IntArray, FloatArray, int]:
    """Apply the constant-time tests to candidate triples.

    ``idx`` rows are sorted triples (2nd order) or ``(line edge, e1, e2)`` with e1 < e2.
    Returns the accepted rows (sorted, unique), their inradii (polygon units) and the
    number rejected as degenerate (within ``TOL.degenerate`` of the decision).
    """
    idx = np.asarray(idx, dtype=np.int64).reshape(-1, 3)
    if len(idx):
        idx = np.unique(idx, axis=0)
    tol = polygon.tol.degenerate
    keep = positively_span3(sl.S, idx[:, 0], idx[:, 1], idx[:, 2])
    idx = idx[keep]
    # Robust spanning: every equilibrium weight (sine between two normals) above tol.
    n = sl.normal[idx]
    lam = np.abs(np.stack([n[:, a, 0] * n[:, b, 1] - n[:, a, 1] * n[:, b, 0] for a, b in ((1, 2), (2, 0), (0, 1))], axis=1))
    robust = lam.min(axis=1) > tol if len(idx) else np.zeros(0, dtype=bool)
    degenerate = int(np.sum(~robust))
    idx = idx[robust]
    r = chebyshev_radius(sl, idx)
    ok = r > tol
    degenerate += int(np.sum((r > -tol) & ~ok))
    if kind is GraspKind.SECOND_ORDER:
        tri = inward_triangle(sl, idx)
        degenerate += int(np.sum(ok & (np.abs(tri) <= tol)))
        ok &= tri > tol
    return idx[ok], r[ok] * polygon.diameter, degenerate


_GRID = np.array(list(itertools.product((0.15, 0.5, 0.85), repeat=4)))  # (81, 4) witness points


#: Quadruples per LP call of :func:`finish_quadruples` (between two progress reports).
LP_CHUNK = 256


def finish_quadruples(
    polygon: Polygon, sl: Slabs, quads: IntArray, progress: Callable[[int, int], None] | None = None
) -> tuple[IntArray, int, int]:
    """Decide candidate quadruples (sorted multisets): non-empty form-closure cell.

    A quadruple is accepted iff the LP margin of one of its cells exceeds
    ``TOL.degenerate``. A grid point with margin above it is a witness (the LP margin
    is a maximum), so the LP runs only for quadruples without a witness.
    ``progress(done, total)``: quadruples decided of the candidates, after every block of
    the witness test and every :data:`LP_CHUNK` LPs.
    Returns (accepted rows, degenerate count, LP count).
    """
    q = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    if len(q):
        q = np.unique(np.sort(q, axis=1), axis=0)
        # No edge three times (three parallel normals never close).
        q = q[~((q[:, 0] == q[:, 2]) | (q[:, 1] == q[:, 3]))]
    q = q[_span4(sl.S, q)]
    tol = polygon.tol.degenerate
    accept = np.zeros(len(q), dtype=bool)
    empty = np.zeros(len(q), dtype=bool)
    for start in range(0, len(q), 20000):
        blk = q[start : start + 20000]
        g0, G = cramer_affine(sl, blk)
        lam = g0[:, None, :] + np.einsum("mkq,gq->mgk", G, _GRID)  # absolute units (see fc_cells)
        wit = np.maximum(lam.min(axis=2), (-lam).min(axis=2)).max(axis=1)
        accept[start : start + len(blk)] = wit > tol
        # Certificate of emptiness: some λ_k cannot reach the margin anywhere in the cube.
        hi = g0 + np.clip(G, 0, None).sum(axis=2)
        lo = g0 + np.clip(G, None, 0).sum(axis=2)
        dead = (hi.min(axis=1) <= tol) & ((-lo).min(axis=1) <= tol)
        empty[start : start + len(blk)] = dead & ~accept[start : start + len(blk)]
        if progress is not None:
            progress(int(np.sum(accept[: start + len(blk)] | empty[: start + len(blk)])), len(q))
    rest = np.flatnonzero(~accept & ~empty)
    decided = len(q) - len(rest)
    degenerate = 0
    for start in range(0, len(rest), LP_CHUNK):  # the LPs: the slow part on large polygons
        part = rest[start : start + LP_CHUNK]
        g0, G = cramer_affine(sl, q[part])
        margin, _ = cell_margins(g0, G)
        ok = np.any(margin > tol, axis=1)
        accept[part[ok]] = True
        degenerate += int(np.sum(~ok & np.any(margin > -tol, axis=1)))
        if progress is not None:
            progress(decided + start + len(part), len(q))
    return q[accept], degenerate, int(len(rest))


def form_closure_cell_signs(polygon: Polygon, quads: IntArray, block: int = 20000) -> NDArray[np.bool_]:
    """(m, 2) bool: whether the cells ``s = +1, −1`` of each quadruple have interior.

    Exactly :attr:`FormClosureRegion.cells` (LP margin ``> TOL.degenerate``), vectorised:
    a grid point whose margin exceeds the tolerance proves a cell non-empty (the LP margin
    is a maximum over the cube), ``min_k max_cube s·λ_k <= tol`` proves it empty, and only
    the cells neither decides go to the LP (:func:`analytic.fc_cells.cell_margins`).
    """
    q = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    out = np.zeros((len(q), 2), dtype=bool)
    if not len(q):
        return out
    sl = slabs_of(polygon)
    tol = polygon.tol.degenerate
    undecided = np.zeros((len(q), 2), dtype=bool)
    for start in range(0, len(q), block):
        blk = q[start : start + block]
        g0, G = cramer_affine(sl, blk)
        lam = g0[:, None, :] + np.einsum("mkq,gq->mgk", G, _GRID)
        hi = g0 + np.clip(G, 0, None).sum(axis=2)
        lo = g0 + np.clip(G, None, 0).sum(axis=2)
        for si, (wit, bound) in enumerate(((lam.min(axis=2), hi.min(axis=1)), ((-lam).min(axis=2), (-lo).min(axis=1)))):
            yes = wit.max(axis=1) > tol
            out[start : start + len(blk), si] = yes
            undecided[start : start + len(blk), si] = ~yes & (bound > tol)
    rest = np.flatnonzero(undecided.any(axis=1))
    if len(rest):
        g0, G = cramer_affine(sl, q[rest])
        margin, _ = cell_margins(g0, G)
        out[rest] = np.where(undecided[rest], margin > tol, out[rest])
    return out


def _span4(S: Any, q: IntArray) -> NDArray[np.bool_]:
    """(m,) bool: the four inward normals positively span R² (exact signs)."""
    if len(q) == 0:
        return np.zeros(0, dtype=bool)
    sub = S[q[:, :, None], q[:, None, :]]  # (m, 4, 4)
    return cast("NDArray[np.bool_]", np.all(np.any(sub > 0, axis=2) & np.any(sub < 0, axis=2), axis=1))


# ------------------------------------------------------------------------ brute force
def brute_triples(sl: Slabs) -> IntArray:
    """(m, 3) int: every triple i < j < k whose normals positively span (vectorised scan)."""
    n = len(sl.u)
    S = sl.S.full()
    out = []
    for i in range(n - 2):
        j = np.arange(i + 1, n)
        a = S[i, j]  # (nj,)
        # k > j: S[j, k] == a[j] and S[k, i] == a[j]
        sub = S[i + 1 :, i + 1 :]  # rows j, cols k
        m = (sub == a[:, None]) & (S[i + 1 :, i][None, :] == a[:, None]) & (a[:, None] != 0)
        m = np.triu(m, 1)
        jj, kk = np.nonzero(m)
        if len(jj):
            out.append(np.c_[np.full(len(jj), i), jj + i + 1, kk + i + 1])
    return np.concatenate(out) if out else np.zeros((0, 3), dtype=np.int64)


def brute_line_triples(polygon: Polygon, sl: Slabs) -> IntArray:
    """(m, 3) int: ``(h, e1, e2)`` for every hull edge ``h`` and pair e1 < e2 (≠ h), spanning."""
    n = len(sl.u)
    out = []
    for h in hull_edges(polygon):
        j, k = np.triu_indices(n, 1)
        keep = (j != h) & (k != h)
        j, k = j[keep], k[keep]
        hh = np.full(len(j), h)
        m = positively_span3(sl.S, hh, j, k)
        out.append(np.c_[hh[m], j[m], k[m]])
    return np.concatenate(out) if out else np.zeros((0, 3), dtype=np.int64)


def brute_quadruples(sl: Slabs) -> IntArray:
    """(m, 4) int: every sorted edge multiset (each edge ≤ 2 times) with spanning normals."""
    n = len(sl.u)
    out = []
    for a in range(n):
        rest = np.array(list(itertools.combinations_with_replacement(range(a, n), 3)), dtype=np.int64).reshape(-1, 3)
        q = np.c_[np.full(len(rest), a), rest]
        q = q[~((q[:, 0] == q[:, 2]) | (q[:, 1] == q[:, 3]))]
        out.append(q[_span4(sl.S, q)])
    return np.concatenate(out) if out else np.zeros((0, 4), dtype=np.int64)


# ------------------------------------------------------------------------ entry points
def _method(method: str) -> GraspMethod:
    try:
        return GraspMethod(method)
    except ValueError:
        from .errors import InputShapeError

        raise InputShapeError(f"method should be 'brute' or 'search', got {method!r}", expected="brute|search", got=method) from None


def second_order_grasps(polygon: Polygon, method: GraspMethod | str = GraspMethod.SEARCH) -> GraspSet:
    """All 2nd-order-immobility grasps with three point fingers (§4), as concurrency regions.

    Parameters
    ----------
    polygon : Polygon
    method : GraspMethod or {"search", "brute"}
        Output-sensitive geometric search (default) or the brute-force reference.
    """
    method = _method(method)
    sl = slabs_of(polygon)
    if method is GraspMethod.BRUTE:
        cand = brute_triples(sl)
    else:
        from .grasps_search import search_triples

        cand = search_triples(sl)
    rows, radius, degenerate = finish_triples(polygon, sl, cand, GraspKind.SECOND_ORDER)
    return GraspSet(GraspKind.SECOND_ORDER, polygon, _ro(rows), method, {"candidates": int(len(cand)), "degenerate": degenerate}, _ro(radius))


def line_grasps(polygon: Polygon, method: GraspMethod | str = GraspMethod.SEARCH) -> GraspSet:
    """All form-closure grasps with a line along a hull edge and two point fingers (§5)."""
    method = _method(method)
    sl = slabs_of(polygon)
    if method is GraspMethod.BRUTE:
        cand = brute_line_triples(polygon, sl)
    else:
        from .grasps_search import search_line_triples

        cand = search_line_triples(polygon, sl)
    rows, radius, degenerate = finish_triples(polygon, sl, cand, GraspKind.LINE)
    return GraspSet(GraspKind.LINE, polygon, _ro(rows), method, {"candidates": int(len(cand)), "degenerate": degenerate}, _ro(radius))


def form_closure_grasps(
    polygon: Polygon, method: GraspMethod | str = GraspMethod.SEARCH, *, progress: Callable[[int, int], None] | None = None
) -> GraspSet:
    """All form-closure grasps with four point fingers (§3), as cells in the 4-cube.

    The brute-force reference tests all ``O(n⁴)`` edge multisets and is meant for small
    polygons; ``"search"`` generates candidates as in §3.2 (plus the two-antiparallel-
    pairs case the paper's reduction misses, see :mod:`analytic.grasps_search`).
    ``progress(done, total)``, optional: candidate quadruples decided (the LP-bound part of
    the work; minutes on a 64-gon).
    """
    method = _method(method)
    sl = slabs_of(polygon)
    if method is GraspMethod.BRUTE:
        cand = brute_quadruples(sl)
    else:
        from .grasps_search import search_quadruples

        cand = search_quadruples(polygon, sl)
    rows, degenerate, lp = finish_quadruples(polygon, sl, cand, progress)
    return GraspSet(GraspKind.FORM_CLOSURE, polygon, _ro(rows), method, {"candidates": int(len(cand)), "degenerate": degenerate, "lp": lp})


def _ro(a: NDArray[Any]) -> NDArray[Any]:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a
