"""Output-sensitive candidate generation for the grasp enumerations (paper §3.2, §4.2, §5.1).

Triples (2nd order, and ``T₁`` for form closure). The paper's Query A / C selects, for a
slab ``v``, the pairs of slabs whose directions positively span R² with it (first level,
a range tree on orientations) and then those meeting inside ``v`` (interval and 2-D
range trees). Here the first level is an angular sweep over all edges at once
(:func:`search_triples`), which lists exactly the orientation-feasible triples ``T(P)``
in ``O(n² + |T(P)|)``; the geometric condition is then decided by the shared
constant-time kernel. ``|T(P)|`` equals the output for convex parts whose slabs all meet
(Fig. 9) and is ``O(n)`` on Fig. 10, but can exceed the output on other non-convex
parts: the paper's second-level trees, which give ``O(n² log² n + K)`` in every case,
are not implemented. Line grasps use :func:`query_a` per hull edge (red/blue split, blues
sorted by angle, one binary search per red: the same first level for a single ``v``).

Form closure (§3.2). ``Q(P)`` is generated as
  Q₁: every triple of ``T₁(P)`` (Query A) with every fourth edge;
  Q₀: Query B — for each pair ``(e1, e2)`` the slabs that positively span with both and
      leave the parallelogram ``slab(e1) ∩ slab(e2)`` on their left, times those that
      leave it on their right (a vectorised scan per pair, ``O(n³)`` in total instead of
      the paper's cutting trees);
  Q₂: two pairs of antiparallel edges whose couples can take opposite signs. The paper
      assumes three of the four normals positively span R², which fails exactly for this
      case (rectangles, Theorem 4(ii)'s rectilinear grasps), so it is added here;
  Q₃: one (nearly, |sin| ≤ ``PARALLEL_TOL``) antiparallel pair with any two edges. With
      an exactly antiparallel pair only one of the four triples positively spans, and
      the paper's argument for the T₀ case (the fourth slab spans with a pair of the
      triple) fails — e.g. on the Fig. 7 stadium, whose opposite chords are
      antiparallel. This adds ``O(A n²)`` candidates for ``A`` antiparallel pairs (zero
      for polygons without parallel edges), so it is not output-sensitive.
Every candidate is then verified by the constant-time cell computation, as in brute force.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .immobility import hull_edges
from .polygon import Polygon
from .slabs import Slabs, chebyshev_radius, positively_span3
from .tolerance import TOL

__all__ = ["search_triples", "search_line_triples", "search_quadruples", "query_a"]

IntArray = NDArray[np.int64]

#: Angular slack (radians) that keeps the orientation sweep a superset of the exact test, and
#: the |sin| below which the form-closure search treats edges as (anti)parallel (Query B skips
#: such pairs; Q₃ takes them), so nearly degenerate parallelograms never decide.
_ANGLE_SLACK = TOL.parallel
PARALLEL_TOL = TOL.parallel


def query_a(sl: Slabs, v: int, others: IntArray) -> tuple[IntArray, IntArray]:
    """Orientation-feasible (red, blue) pairs of ``others`` for slab ``v``.

    Returns two equal-length index arrays; every pair whose directions positively span
    R² together with ``n_v`` is included (plus, at most, pairs within the slack).
    """
    S = sl.S
    side = S[v, others]
    red = others[side < 0]  # n_s · u_v > 0: crosses slab(v) left to right
    blue = others[side > 0]
    if len(red) == 0 or len(blue) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    uv, nv = sl.u[v], sl.normal[v]
    dr = sl.normal[red]
    db = sl.normal[blue]
    theta = np.arctan2(dr @ uv, -(dr @ nv))  # in (0, π)
    beta = np.arctan2(-(db @ uv), -(db @ nv))  # in (0, π)
    order = np.argsort(beta, kind="stable")
    beta_sorted = beta[order]
    counts = np.searchsorted(beta_sorted, np.pi - theta + _ANGLE_SLACK, side="left")
    total = int(counts.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    r_idx = np.repeat(red, counts)
    starts = np.repeat(np.cumsum(counts) - counts, counts)
    pos = np.arange(total) - starts
    b_idx = blue[order[pos]]
    return r_idx.astype(np.int64), b_idx.astype(np.int64)


def search_triples(sl: Slabs) -> IntArray:
    """(m, 3) int: the orientation-feasible triples (candidates for ``T₁``), each once, sorted.

    An angular sweep instead of one Query A per edge: with the inward normals sorted by
    angle ``a_0 ≤ … ≤ a_{n−1}`` in ``[0, 2π)``, three directions ``i < j < k`` positively
    span R² iff ``a_j − a_i < π``, ``a_k − a_j < π`` and ``a_k > a_i + π`` (all three
    angular gaps below π); for every pair ``(i, j)`` the admissible ``k`` form one
    contiguous run of the sorted angles, found by binary search. This reports exactly
    the orientation-feasible triples in ``O(n² + |T(P)|)`` vectorised time (plus a slack
    of ``_ANGLE_SLACK`` radians, removed by the exact test in the final kernel).
    """
    n = len(sl.u)
    if n < 3:
        return np.zeros((0, 3), dtype=np.int64)
    order = np.argsort(sl.angle, kind="stable")
    a = sl.angle[order]
    slack = _ANGLE_SLACK
    ar = np.arange(n)
    # Pairs i < j with a[j] - a[i] < π (each triple is listed from its smallest angle).
    J = np.searchsorted(a, a + np.pi + slack, side="left")
    cnt = np.maximum(J - ar - 1, 0)
    total = int(cnt.sum())
    if total == 0:
        return np.zeros((0, 3), dtype=np.int64)
    I = np.repeat(ar, cnt)
    Jp = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt) + I + 1
    # k > j with a[i] + π < a[k] < a[j] + π.
    lo = np.maximum(np.searchsorted(a, a[I] + np.pi - slack, side="right"), Jp + 1)
    hi = np.searchsorted(a, a[Jp] + np.pi + slack, side="left")
    kc = np.maximum(hi - lo, 0)
    m = int(kc.sum())
    if m == 0:
        return np.zeros((0, 3), dtype=np.int64)
    II = np.repeat(I, kc)
    JJ = np.repeat(Jp, kc)
    KK = np.arange(m) - np.repeat(np.cumsum(kc) - kc, kc) + np.repeat(lo, kc)
    tri = order[np.c_[II, JJ, KK]]
    return np.sort(tri, axis=1)


def search_line_triples(polygon: Polygon, sl: Slabs) -> IntArray:
    """(m, 3) int: candidate ``(hull edge, e1, e2)`` triples for ``T′(P)`` (Query A per hull edge)."""
    n = len(sl.u)
    out = []
    for h in hull_edges(polygon):
        others = np.array([i for i in range(n) if i != h], dtype=np.int64)
        r, b = query_a(sl, h, others)
        if len(r):
            out.append(np.c_[np.full(len(r), h), np.minimum(r, b), np.maximum(r, b)])
    return np.concatenate(out) if out else np.zeros((0, 3), dtype=np.int64)


def _t1(polygon: Polygon, sl: Slabs) -> IntArray:
    cand = search_triples(sl)
    if len(cand) == 0:
        return cand
    cand = cand[positively_span3(sl.S, cand[:, 0], cand[:, 1], cand[:, 2])]
    # Superset with slack: the final cell test decides.
    r = chebyshev_radius(sl, cand)
    return cand[r > -polygon.tol.degenerate]


def _query_b(polygon: Polygon, sl: Slabs) -> IntArray:
    n = len(sl.u)
    S = sl.S.full()  # Query B scans all pairs anyway
    tol = polygon.tol.degenerate
    out = []
    for i in range(n):
        for j in range(i + 1, n):
            if S[i, j] == 0:
                continue
            # Parallelogram slab(i) ∩ slab(j): u_i·x ∈ {lo, hi}, u_j·x ∈ {lo, hi}.
            M = np.array([sl.u[i], sl.u[j]])
            if abs(np.linalg.det(M)) <= PARALLEL_TOL:
                continue  # (nearly) antiparallel: handled by Q₃
            rhs = np.array([[sl.lo[i], sl.lo[j]], [sl.lo[i], sl.hi[j]], [sl.hi[i], sl.lo[j]], [sl.hi[i], sl.hi[j]]])
            X = np.linalg.solve(M, rhs.T).T  # (4, 2)
            s = np.arange(n)
            ok = positively_span3(S, np.full(n, i), np.full(n, j), s)
            if not ok.any():
                continue
            proj = X @ sl.u.T  # (4, n)
            left = ok & np.all(proj < sl.lo[None, :] + tol, axis=0)
            right = ok & np.all(proj > sl.hi[None, :] - tol, axis=0)
            L, R = np.flatnonzero(left), np.flatnonzero(right)
            if len(L) and len(R):
                a, b = np.meshgrid(L, R, indexing="ij")
                out.append(np.c_[np.full(a.size, i), np.full(a.size, j), a.ravel(), b.ravel()])
    return np.concatenate(out) if out else np.zeros((0, 4), dtype=np.int64)


def _antiparallel_pairs(polygon: Polygon, sl: Slabs) -> IntArray:
    """Two antiparallel edge pairs whose couples can have opposite signs."""
    n = len(sl.u)
    S = sl.S.full()
    tol = polygon.tol.degenerate
    # Direction classes modulo π (parallel edges, exact).
    cls = np.full(n, -1)
    k = 0
    for e in range(n):
        if cls[e] < 0:
            same = (S[e] == 0) & (cls < 0)
            cls[same] = k
            k += 1
    pairs: dict[int, dict[int, list[tuple[int, int]]]] = {+1: {}, -1: {}}  # sign -> class -> list of pairs
    for e in range(n):
        for f in range(e + 1, n):
            if cls[e] != cls[f] or float(sl.u[e] @ sl.u[f]) >= 0:
                continue
            ne = sl.normal[e]
            A = np.array([sl.V[e], sl.V[(e + 1) % n]])
            B = np.array([sl.V[f], sl.V[(f + 1) % n]])
            d = A[:, None, :] - B[None, :, :]
            g = d[..., 0] * ne[1] - d[..., 1] * ne[0]
            if g.max() > -tol:
                pairs[+1].setdefault(int(cls[e]), []).append((e, f))
            if g.min() < tol:
                pairs[-1].setdefault(int(cls[e]), []).append((e, f))
    out = []
    for c1, plus in pairs[+1].items():
        for c2, minus in pairs[-1].items():
            if c1 == c2:
                continue
            P = np.array(plus)
            M = np.array(minus)
            a, b = np.meshgrid(np.arange(len(P)), np.arange(len(M)), indexing="ij")
            out.append(np.c_[P[a.ravel()], M[b.ravel()]])
    return np.concatenate(out) if out else np.zeros((0, 4), dtype=np.int64)


def _one_antiparallel_pair(sl: Slabs) -> IntArray:
    """Q₃: every (nearly) antiparallel edge pair with every pair of edges (multiset)."""
    n = len(sl.u)
    cr = sl.u[:, None, 0] * sl.u[None, :, 1] - sl.u[:, None, 1] * sl.u[None, :, 0]
    dot = sl.u @ sl.u.T
    e, f = np.nonzero(np.triu((np.abs(cr) <= PARALLEL_TOL) & (dot < 0), 1))
    if len(e) == 0:
        return np.zeros((0, 4), dtype=np.int64)
    g, h = np.triu_indices(n)
    out = [np.c_[np.full(len(g), a), np.full(len(g), b), g, h] for a, b in zip(e.tolist(), f.tolist())]
    return np.concatenate(out)


def search_quadruples(polygon: Polygon, sl: Slabs) -> IntArray:
    """(m, 4) int: candidate quadruples Q₁ ∪ Q₀ ∪ Q₂ ∪ Q₃ (see module notes)."""
    n = len(sl.u)
    parts = []
    t1 = _t1(polygon, sl)
    if len(t1):
        rep = np.repeat(t1, n, axis=0)
        e4 = np.tile(np.arange(n), len(t1))
        parts.append(np.c_[rep, e4])
    parts.append(_query_b(polygon, sl))
    parts.append(_antiparallel_pairs(polygon, sl))
    parts.append(_one_antiparallel_pair(sl))
    q = np.concatenate([p for p in parts if len(p)]) if any(len(p) for p in parts) else np.zeros((0, 4), dtype=np.int64)
    return np.sort(q, axis=1)
