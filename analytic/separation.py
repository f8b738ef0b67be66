"""Separation of two convex hulls in the plane: the gap along the best direction.

The escape test of the physics harness (``cagesim.physics.world``) asks whether a line
separates the convex hull of a placed polygon from the convex hull of the robot discs; with
discs of radius ``r`` that is ``hull_gap(P(q), robot centres) > r``. This module holds the
pure geometry: :class:`Hull` (a hull prepared for repeated tests), :func:`hull_gap` and its
pieces (edge-normal separations, vertex-to-edge distances) and :func:`hull_halfplanes`.

Examples
--------
>>> hull_gap([(0, 0), (1, 0), (0, 1)], [(3, 0), (4, 0)])
2.0
>>> hull_gap([(0, 0), (2, 0), (2, 2), (0, 2)], [(1, 1)])  # a point 1 deep inside the square
-1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.geometry
from numpy.typing import ArrayLike, NDArray

from .polygon import as_points

__all__ = [
    "Hull",
    "hull_gap",
    "hulls_gap",
    "edge_gap",
    "hulls_distance",
    "points_to_segments",
    "difference_is_2d",
    "hull_halfplanes",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Hull:
    """The convex hull of a finite point set, ready for separation tests.

    Attributes
    ----------
    vertices : (h, 2) float
        Hull vertices, counter-clockwise (h = 1: a point, h = 2: a segment).
    normals : (e, 2) float
        Outward unit normals of the edges (a segment has two, one per side; a point none).
    offsets : (e,) float
        ``normals[i] · v`` for a vertex ``v`` of edge ``i`` (the hull is ``{p: n·p ≤ offset}``).
    starts, vectors : (s, 2) float
        The edges as segments ``starts + t · vectors``, ``t ∈ [0, 1]`` (a point: one segment
        of length 0).
    sq_lengths : (s,) float
        ``|vectors|²``, with 1.0 in place of 0 (a point's segment; its ``t`` is then 0).
    dim : int
        0 (point), 1 (segment) or 2.
    """

    vertices: FloatArray
    normals: FloatArray
    offsets: FloatArray
    starts: FloatArray
    vectors: FloatArray
    sq_lengths: FloatArray
    dim: int

    @classmethod
    def of_ring(cls, V: FloatArray) -> "Hull":
        """From hull vertices ``V`` (h, 2), counter-clockwise, distinct, no repeated first vertex."""
        V = np.array(V, dtype=float).reshape(-1, 2)
        if len(V) == 1:
            z = np.zeros((0, 2))
            return cls(V, z, np.zeros(0), V.copy(), np.zeros((1, 2)), np.ones(1), 0)
        if len(V) == 2:
            e = V[1] - V[0]
            n = np.array([e[1], -e[0]]) / math.hypot(e[0], e[1])
            normals = np.array([n, -n])
            return cls(V, normals, normals @ V[0], V[:1].copy(), e[None, :], np.array([e @ e]), 1)
        E = np.roll(V, -1, axis=0) - V
        L = np.hypot(E[:, 0], E[:, 1])
        normals = np.c_[E[:, 1], -E[:, 0]] / L[:, None]
        return cls(V, normals, (normals * V).sum(axis=1), V.copy(), E, L * L, 2)

    @classmethod
    def of_points(cls, points: ArrayLike) -> "Hull":
        """The hull of any non-empty (k, 2) point set (duplicates and collinear points allowed)."""
        P = np.asarray(points, dtype=float).reshape(-1, 2)
        hull = shapely.MultiPoint([tuple(p) for p in P]).convex_hull
        if hull.geom_type == "Polygon" and hull.area > 0:
            ring = np.asarray(shapely.geometry.polygon.orient(hull, 1.0).exterior.coords)[:-1]
            return cls.of_ring(ring)
        # collinear or coincident: the two extreme points of the set (or one)
        lo = np.lexsort((P[:, 1], P[:, 0]))
        a, b = P[lo[0]], P[lo[-1]]
        return cls.of_ring(np.array([a]) if np.array_equal(a, b) else np.array([a, b]))


def edge_gap(A: Hull, B: Hull) -> float:
    """Largest separation over the edge normals of both hulls (−inf when neither has an edge).

    Along the outward normal ``n`` of an edge of ``A`` the separation is
    ``min_{b∈B} n·b − offset``, and symmetrically.
    """
    g = -math.inf
    if len(A.normals):
        g = max(g, float(((A.normals @ B.vertices.T).min(axis=1) - A.offsets).max()))
    if len(B.normals):
        g = max(g, float(((B.normals @ A.vertices.T).min(axis=1) - B.offsets).max()))
    return g


def points_to_segments(Q: FloatArray, starts: FloatArray, vectors: FloatArray, sq_lengths: FloatArray) -> float:
    """Smallest distance from the points ``Q`` (q, 2) to the segments (s of them); vectorised."""
    D = Q[:, None, :] - starts[None, :, :]
    t = np.clip((D[..., 0] * vectors[:, 0] + D[..., 1] * vectors[:, 1]) / sq_lengths, 0.0, 1.0)
    ex = D[..., 0] - t * vectors[:, 0]
    ey = D[..., 1] - t * vectors[:, 1]
    return math.sqrt(float((ex * ex + ey * ey).min()))


def hulls_distance(A: Hull, B: Hull) -> float:
    """Distance between the hulls when they are disjoint (0 when they meet): vertex-to-edge minimum."""
    return min(
        points_to_segments(A.vertices, B.starts, B.vectors, B.sq_lengths),
        points_to_segments(B.vertices, A.starts, A.vectors, A.sq_lengths),
    )


def difference_is_2d(A: Hull, B: Hull) -> bool:
    """Whether ``hull(A) ⊖ hull(B)`` has an interior: one hull is 2-D, or both are non-parallel segments."""
    if A.dim == 2 or B.dim == 2:
        return True
    if A.dim == 1 and B.dim == 1:
        (ux, uy), (vx, vy) = A.vectors[0], B.vectors[0]
        return bool(ux * vy - uy * vx != 0.0)
    return False


def hulls_gap(A: Hull, B: Hull) -> float:
    """:func:`hull_gap` of two hulls (see there for why this is exact)."""
    g = edge_gap(A, B)
    if g <= 0.0 and difference_is_2d(A, B):
        return g  # the hulls meet, and the deepest overlap is along an edge normal
    d = hulls_distance(A, B)
    if d > 0.0 or g > 0.0:
        return d
    return g if math.isfinite(g) else 0.0


def hull_gap(A: ArrayLike, B: ArrayLike) -> float:
    """Largest separation ``max_u [min_{a∈A} u·a − max_{b∈B} u·b]`` over unit directions ``u``.

    For two finite point sets it equals the Euclidean distance between their
    convex hulls when those are disjoint, and is ≤ 0 when they intersect.

    Parameters
    ----------
    A : (m, 2) float, m ≥ 1
    B : (k, 2) float, k ≥ 1

    Notes
    -----
    The value is ``−min_u h_M(−u)`` for the Minkowski difference ``M = hull(A) ⊖
    hull(B)`` (``h_M``: its support function). When one hull is 2-D, ``M`` is a
    convex polygon whose edges are parallel to edges of ``hull(A)`` or ``hull(B)``:

    - if ``M`` does not contain the origin, some edge line of ``M`` separates it
      from the origin, so the best edge normal of the two hulls gives a positive
      separation (separating-axis theorem), and the value is the distance between
      the hulls, the smallest vertex-to-edge distance between them;
    - if it does, the value (≤ 0) is minus the distance from the origin to the
      boundary of ``M``, attained on an edge of ``M``: again an edge normal.

    So the edge normals of both hulls (``m + k`` directions) and the ``m·k``
    vertex-to-edge distances give the exact value (up to rounding, relative error
    ~1e-15 of the coordinates). When both hulls are points or segments the
    vertex-to-edge distance covers the disjoint case; two crossing segments have a
    parallelogram as ``M`` (their normals suffice), parallel ones meeting give 0.
    """
    return hulls_gap(Hull.of_points(as_points(A, "A", min_rows=1)), Hull.of_points(as_points(B, "B", min_rows=1)))


def hull_halfplanes(points: ArrayLike) -> list[tuple[float, float, float]]:
    """Outward unit normals and offsets ``(nx, ny, n·v)`` of the edges of the hull of the
    ``(k, 2)`` ``points``, counter-clockwise (empty when the hull has no interior).

    The hull is ``{p : n·p ≤ offset for every edge}``.

    Examples
    --------
    >>> [tuple(float(round(v, 12)) + 0.0 for v in h) for h in hull_halfplanes([(0, 0), (1, 0), (0, 1)])]
    [(0.0, -1.0, 0.0), (0.707106781187, 0.707106781187, 0.707106781187), (-1.0, 0.0, 0.0)]
    """
    P = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(P) < 3:
        return []
    hull = shapely.MultiPoint([tuple(p) for p in P]).convex_hull
    if hull.geom_type != "Polygon" or hull.area <= 0:
        return []
    ring = np.asarray(shapely.geometry.polygon.orient(hull, 1.0).exterior.coords)
    out = []
    for (ax, ay), (bx, by) in zip(ring[:-1], ring[1:]):
        ex, ey = bx - ax, by - ay
        n = math.hypot(ex, ey)
        nx, ny = ey / n, -ex / n
        out.append((nx, ny, nx * ax + ny * ay))
    return out
