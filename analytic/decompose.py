"""Convex decomposition of a simple polygon (for rigid-body engines that need convex shapes).

The decomposition is exact: ear-clipping triangulation decided by the exact
orientation predicate, then Hertel–Mehlhorn merging of triangles across
diagonals while the merged piece stays convex. The pieces have disjoint
interiors and their union is the polygon (up to nothing: every piece vertex is a
polygon vertex, no new coordinates are computed). Hertel–Mehlhorn yields at most
four times the minimum number of convex pieces.

Examples
--------
>>> from analytic import Polygon
>>> L = Polygon.from_points([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
>>> [len(p) for p in convex_decomposition(L)]
[4, 4]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .polygon import Polygon
from .predicates import orient

__all__ = ["convex_decomposition", "triangulate"]

FloatArray = NDArray[np.float64]


def _strict_vertices(polygon: Polygon) -> FloatArray:
    """The polygon's vertices with exactly straight (turn 0) vertices removed.

    Removing a vertex that lies exactly on the segment between its neighbours
    changes neither the region nor the exact turns of the remaining vertices.
    """
    keep = polygon.turns != 0
    return np.array(polygon.vertices[keep], dtype=float)


def triangulate(polygon: Polygon) -> list[tuple[int, int, int]]:
    """Ear-clipping triangulation.

    Parameters
    ----------
    polygon : Polygon
        A validated simple polygon.

    Returns
    -------
    list of (i, j, k)
        Counter-clockwise triangles as indices into ``_strict_vertices(polygon)``
        (the vertices with straight vertices removed), ``n − 2`` of them.

    Notes
    -----
    An ear ``(prev, i, next)`` is accepted when ``i`` turns strictly left and no
    other remaining vertex lies in the *closed* triangle — a conservative test
    that every true ear passes (its diagonal is interior), decided exactly.
    O(n²) predicate evaluations, vectorised per candidate.
    """
    return _triangulate(_strict_vertices(polygon))


def _triangulate(v: FloatArray) -> list[tuple[int, int, int]]:
    idx = list(range(len(v)))
    tris: list[tuple[int, int, int]] = []
    guard = 0
    i = 0
    while len(idx) > 3:
        m = len(idx)
        p, c, n = idx[(i - 1) % m], idx[i % m], idx[(i + 1) % m]
        if _is_ear(v, idx, p, c, n):
            tris.append((p, c, n))
            idx.pop(i % m)
            guard = 0
            i = max(i - 1, 0)
            continue
        i += 1
        guard += 1
        if guard > 2 * m:  # pragma: no cover - impossible for a validated simple polygon
            raise RuntimeError("ear clipping found no ear; the polygon is not simple")
    tris.append((idx[0], idx[1], idx[2]))
    return tris


def _is_ear(v: FloatArray, idx: list[int], p: int, c: int, n: int) -> bool:
    if int(orient(v[p], v[c], v[n])) <= 0:
        return False
    others = np.array([j for j in idx if j not in (p, c, n)], dtype=int)
    if len(others) == 0:
        return True
    q = v[others]
    A = np.broadcast_to(v[p], q.shape)
    B = np.broadcast_to(v[c], q.shape)
    C = np.broadcast_to(v[n], q.shape)
    inside = (np.asarray(orient(A, B, q)) >= 0) & (np.asarray(orient(B, C, q)) >= 0) & (np.asarray(orient(C, A, q)) >= 0)
    return not bool(inside.any())


def convex_decomposition(polygon: Polygon) -> tuple[FloatArray, ...]:
    """Convex pieces whose union is ``polygon``.

    Parameters
    ----------
    polygon : Polygon
        A validated simple polygon (convex or not).

    Returns
    -------
    tuple of (m_i, 2) float arrays
        Counter-clockwise convex pieces with pairwise disjoint interiors; each
        vertex is a vertex of the polygon. A convex polygon is returned as one
        piece (its vertices, straight ones included).

    Notes
    -----
    Hertel–Mehlhorn: triangulate, then visit every diagonal once and remove it
    when both of its endpoints stay convex (exact turn ≥ 0) in the merged piece.
    """
    if polygon.is_convex:
        return (np.array(polygon.vertices, dtype=float),)
    v = _strict_vertices(polygon)
    pieces: dict[int, list[int]] = {k: list(t) for k, t in enumerate(_triangulate(v))}
    owner: dict[tuple[int, int], int] = {}
    for k, piece in pieces.items():
        for a, b in zip(piece, piece[1:] + piece[:1]):
            owner[(a, b)] = k
    n = len(v)
    diagonals = [(a, b) for (a, b) in owner if (b, a) in owner and a < b and (b - a) % n not in (1, n - 1)]
    for a, b in diagonals:
        ka, kb = owner.get((a, b)), owner.get((b, a))
        if ka is None or kb is None or ka == kb:
            continue
        merged = _merge(v, pieces[ka], pieces[kb], a, b)
        if merged is None:
            continue
        del pieces[kb]
        pieces[ka] = merged
        owner.pop((a, b), None)
        owner.pop((b, a), None)
        for e in zip(merged, merged[1:] + merged[:1]):
            owner[e] = ka
    return tuple(np.array(v[p], dtype=float) for _, p in sorted(pieces.items()))


def _merge(v: FloatArray, pa: list[int], pb: list[int], a: int, b: int) -> list[int] | None:
    """Merge piece ``pa`` (holding directed edge a→b) with ``pb`` (holding b→a); None if not convex."""
    ia = pa.index(b)
    chain_a = pa[ia:] + pa[:ia]  # b ... a
    ib = pb.index(a)
    chain_b = pb[ib:] + pb[:ib]  # a ... b
    merged = chain_a + chain_b[1:-1]
    m = len(merged)
    for j in (0, m - 1 - (len(chain_b) - 2)):  # positions of b and a in ``merged``
        p, c, n = merged[(j - 1) % m], merged[j], merged[(j + 1) % m]
        if int(orient(v[p], v[c], v[n])) < 0:
            return None
    return merged
