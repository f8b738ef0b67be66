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
from typing import Any, Iterator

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
    cells : tuple of int
        Which of the two Cramer-sign cells (+1, −1) are non-empty.
    g0, G : (4,), (4, 4) float
        Affine Cramer weights ``λ(α) = g0 + G α``; cell ``s`` is ``s·λ > 0`` on ``(0,1)⁴``.
    margins : (2,) float
        LP margin of each cell (``≤ TOL.degenerate``: empty).
    centres : (2, 4) float
        Deepest point of each cell.
    """

    polygon: Polygon
    edges: tuple[int, int, int, int]
    cells: tuple[int, ...]
    g0: FloatArray
    G: FloatArray
    margins: FloatArray
    centres: FloatArray

    def points(self, alpha: FloatArray) -> FloatArray:
        """(k, 4, 2) float: finger positions for parameters ``alpha`` (k, 4)."""
        V = self.polygon.vertices
        E = self.polygon.edge_vectors
        e = np.array(self.edges)
        return V[e][None] + np.asarray(alpha)[..., None] * E[e][None]

    def sample(self, k: int, seed: int | np.random.Generator = 0) -> FloatArray:
        """(k, 4, 2) float: ``k`` form-closure grasps drawn from the cells (hit-and-run)."""
        rng = np.random.default_rng(seed)
        out = np.empty((k, 4))
        which = rng.choice(len(self.cells), size=k) if self.cells else np.zeros(k, dtype=int)
        for ci, s in enumerate(self.cells):
            sel = np.flatnonzero(which == ci)
            if len(sel):
                si = 0 if s > 0 else 1
                out[sel] = sample_cell(self.g0, self.G, float(s), self.centres[si], float(self.margins[si]), len(sel), rng)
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
        return V[e][None] + t[..., None] * u[None]

    def sample_points(self, k: int, seed: int | np.random.Generator = 0) -> FloatArray:
        """(k, 2) float: concurrency points uniform in the region shrunk towards its centroid."""
        rng = np.random.default_rng(seed)
        P = self.vertices
        c = P.mean(axis=0)
        P = c + (P - c) * 0.98
        tri = np.array([[0, i, i + 1] for i in range(1, len(P) - 1)])
        a = np.abs(np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]]))
        pick = rng.choice(len(tri), size=k, p=a / a.sum())
        r1, r2 = rng.random(k), rng.random(k)
        flip = r1 + r2 > 1
        r1[flip], r2[flip] = 1 - r1[flip], 1 - r2[flip]
        A, B, C = P[tri[pick, 0]], P[tri[pick, 1]], P[tri[pick, 2]]
        return A + r1[:, None] * (B - A) + r2[:, None] * (C - A)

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
    regions : tuple of regions, sorted by edge tuple
    method : str
        ``"brute"`` or ``"search"``.
    stats : dict
        ``candidates`` (tuples given to the final kernels), ``degenerate`` (rejected with
        empty interior), ``cells`` (form closure: non-empty cells).
    """

    kind: GraspKind
    polygon: Polygon
    regions: tuple[Region, ...]
    method: str
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def tuples(self) -> tuple[tuple[int, ...], ...]:
        """The edge tuples, sorted."""
        return tuple(r.edges for r in self.regions)

    def __len__(self) -> int:
        return len(self.regions)

    def __iter__(self) -> Iterator[Region]:
        return iter(self.regions)

    @property
    def cells(self) -> int:
        """Number of convex cells (form closure: 1–2 per quadruple; otherwise one per tuple)."""
        if self.kind is GraspKind.FORM_CLOSURE:
            return int(sum(len(r.cells) for r in self.regions))  # type: ignore[union-attr]
        return len(self.regions)

    def sample(self, k: int, seed: int = 0) -> list[tuple[tuple[int, ...], FloatArray]]:
        """``k`` grasps from randomly chosen regions: list of ``(edges, fingers (f, 2))``."""
        rng = np.random.default_rng(seed)
        if not self.regions:
            return []
        pick = rng.choice(len(self.regions), size=k, replace=k > len(self.regions))
        return [(self.regions[i].edges, self.regions[i].sample(1, rng)[0]) for i in pick]


# --------------------------------------------------------------------- final kernels
def finish_triples(polygon: Polygon, sl: Slabs, idx: IntArray, kind: GraspKind) -> tuple[list[ConcurrencyRegion], int]:
    """Apply the constant-time tests to candidate triples; returns (regions, degenerate count).

    ``idx`` rows are sorted triples (2nd order) or ``(line edge, e1, e2)`` with e1 < e2.
    """
    idx = np.asarray(idx, dtype=np.int64).reshape(-1, 3)
    if len(idx):
        idx = np.unique(idx, axis=0)
    tol = polygon.tol.degenerate
    keep = positively_span3(sl.S, idx[:, 0], idx[:, 1], idx[:, 2])
    idx = idx[keep]
    r = chebyshev_radius(sl, idx)
    ok = r > tol
    degenerate = int(np.sum((r > -tol) & ~ok))
    if kind is GraspKind.SECOND_ORDER:
        tri = inward_triangle(sl, idx)
        degenerate += int(np.sum(ok & (np.abs(tri) <= tol)))
        ok &= tri > tol
    idx, r = idx[ok], r[ok]
    D = polygon.diameter
    out = []
    for row, rad in zip(idx.tolist(), r.tolist()):
        fe = tuple(row) if kind is GraspKind.SECOND_ORDER else tuple(row[1:])
        out.append(ConcurrencyRegion(polygon, kind, tuple(row), fe, rad * D))
    return out, degenerate


def finish_quadruples(polygon: Polygon, sl: Slabs, quads: IntArray) -> tuple[list[FormClosureRegion], int]:
    """Constant-time cell computation for candidate quadruples (sorted multisets)."""
    q = np.asarray(quads, dtype=np.int64).reshape(-1, 4)
    if len(q):
        q = np.unique(np.sort(q, axis=1), axis=0)
        # No edge three times (three parallel normals never close).
        q = q[~((q[:, 0] == q[:, 2]) | (q[:, 1] == q[:, 3]))]
    q = q[_span4(sl.S, q)]
    tol = polygon.tol.degenerate
    g0, G = cramer_affine(sl, q)
    margin, centre = cell_margins(g0, G)
    ok = margin > tol
    degenerate = int(np.sum(np.any((margin > -tol) & ~ok, axis=1) & ~np.any(ok, axis=1)))
    out = []
    for i in np.flatnonzero(ok.any(axis=1)):
        cells = tuple(s for s, good in zip((1, -1), ok[i]) if good)
        out.append(FormClosureRegion(polygon, tuple(int(x) for x in q[i]), cells, g0[i], G[i], margin[i], centre[i]))  # type: ignore[arg-type]
    return out, degenerate


def _span4(S: NDArray[np.int8], q: IntArray) -> NDArray[np.bool_]:
    """(m,) bool: the four inward normals positively span R² (exact signs)."""
    if len(q) == 0:
        return np.zeros(0, dtype=bool)
    sub = S[q[:, :, None], q[:, None, :]]  # (m, 4, 4)
    return np.all(np.any(sub > 0, axis=2) & np.any(sub < 0, axis=2), axis=1)


# ------------------------------------------------------------------------ brute force
def brute_triples(sl: Slabs) -> IntArray:
    """(m, 3) int: every triple i < j < k whose normals positively span (vectorised scan)."""
    n = len(sl.u)
    S = sl.S.astype(np.int8)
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
def _method(method: str) -> str:
    if method not in ("brute", "search"):
        from .errors import InputShapeError

        raise InputShapeError(f"method should be 'brute' or 'search', got {method!r}", expected="brute|search", got=method)
    return method


def second_order_grasps(polygon: Polygon, method: str = "search") -> GraspSet:
    """All 2nd-order-immobility grasps with three point fingers (§4), as concurrency regions.

    Parameters
    ----------
    polygon : Polygon
    method : {"search", "brute"}
        Output-sensitive geometric search (default) or the brute-force reference.
    """
    sl = slabs_of(polygon)
    if _method(method) == "brute":
        cand = brute_triples(sl)
    else:
        from .grasps_search import search_triples

        cand = search_triples(sl)
    regions, degenerate = finish_triples(polygon, sl, cand, GraspKind.SECOND_ORDER)
    regions.sort(key=lambda r: r.edges)
    return GraspSet(GraspKind.SECOND_ORDER, polygon, tuple(regions), method, {"candidates": int(len(cand)), "degenerate": degenerate})


def line_grasps(polygon: Polygon, method: str = "search") -> GraspSet:
    """All form-closure grasps with a line along a hull edge and two point fingers (§5)."""
    sl = slabs_of(polygon)
    if _method(method) == "brute":
        cand = brute_line_triples(polygon, sl)
    else:
        from .grasps_search import search_line_triples

        cand = search_line_triples(polygon, sl)
    regions, degenerate = finish_triples(polygon, sl, cand, GraspKind.LINE)
    regions.sort(key=lambda r: r.edges)
    return GraspSet(GraspKind.LINE, polygon, tuple(regions), method, {"candidates": int(len(cand)), "degenerate": degenerate})


def form_closure_grasps(polygon: Polygon, method: str = "search") -> GraspSet:
    """All form-closure grasps with four point fingers (§3), as cells in the 4-cube.

    The brute-force reference tests all ``O(n⁴)`` edge multisets and is meant for small
    polygons; ``"search"`` generates candidates as in §3.2 (plus the two-antiparallel-
    pairs case the paper's reduction misses, see :mod:`analytic.grasps_search`).
    """
    sl = slabs_of(polygon)
    if _method(method) == "brute":
        cand = brute_quadruples(sl)
    else:
        from .grasps_search import search_quadruples

        cand = search_quadruples(polygon, sl)
    regions, degenerate = finish_quadruples(polygon, sl, cand)
    regions.sort(key=lambda r: r.edges)
    cells = int(sum(len(r.cells) for r in regions))
    return GraspSet(
        GraspKind.FORM_CLOSURE, polygon, tuple(regions), method, {"candidates": int(len(cand)), "degenerate": degenerate, "cells": cells}
    )
