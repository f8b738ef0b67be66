"""Conservative polygon operations of :mod:`analytic.cage`: safe-side buffers, Minkowski sums, turned shapes.

Every function here works on shapely geometry in the part's frame and says on which side of
the exact set its result lies; :class:`~analytic.cage.part.Part` caches what they build.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ..tolerance import FLOOR, TOL

__all__ = [
    "Rings",
    "SAMPLES",
    "SIMPLIFY",
    "common_shape",
    "convex_rings",
    "minkowski_sum",
    "quad_segs_for",
    "rings_of",
    "safe_buffer",
    "sample_angles",
    "sample_error",
    "swept_shape",
]

FloatArray = NDArray[np.float64]
#: (shell, holes) coordinate arrays of each polygon of a geometry.
Rings = list[tuple[FloatArray, list[FloatArray]]]

#: Douglas–Peucker tolerance of the slice shapes, as a fraction of their sampling error.
SIMPLIFY = 0.1
#: Orientations sampled across a slice for the swept (union) and common (intersection) shapes.
SAMPLES = 9


def quad_segs_for(radius: float, error: float) -> int:
    """Segments per quarter circle so that GEOS's chords of a circle of ``radius`` stay within ``error``.

    GEOS may let one chord subtend up to 1.5 × its nominal step ``π / (2 q)``
    (see :meth:`analytic.Polygon.offset_error`), so the bound uses that.
    """
    if radius <= 0 or error >= radius:
        return 1
    # sagitta of a chord subtending 1.5 step: R (1 - cos(0.75 step)) <= error
    step = 2.0 * math.acos(max(-1.0, 1.0 - error / radius)) / 1.5
    return int(min(1 << 12, max(1, math.ceil((math.pi / 2) / max(step, FLOOR)))))


def safe_buffer(geom: BaseGeometry, distance: float, *, inner: bool, error: float) -> BaseGeometry:
    """Dilation (``distance > 0``) or erosion (``< 0``) of ``geom`` by a disc, on a chosen safe side.

    Parameters
    ----------
    geom : shapely geometry (polygonal)
    distance : float
        Signed radius of the disc (length unit).
    inner : bool
        True: the result is contained in the exact Minkowski dilation/erosion;
        False: the result contains it.
    error : float
        Largest distance (length unit) between the result and the exact set.

    Notes
    -----
    GEOS replaces arcs by chords whose vertices lie on the circle, so its positive
    buffer is inside the exact dilation and its negative buffer contains the exact
    erosion. The other side is reached by scaling the radius by ``1 / cos(0.75 step)``
    so the chords clear the circle.
    """
    if distance == 0 or geom.is_empty:
        return geom
    R = abs(float(distance))
    q = quad_segs_for(R, error)
    scale = 1.0 / math.cos(0.75 * (math.pi / 2) / q)
    if distance > 0:
        d = R if inner else R * scale
    else:
        d = -(R * scale) if inner else -R
    return geom.buffer(d, quad_segs=q, join_style="round")


def minkowski_sum(a: BaseGeometry, b: BaseGeometry) -> BaseGeometry:
    """Exact Minkowski sum of two polygonal geometries (via triangulations; empty if either is)."""
    if a.is_empty or b.is_empty:
        return shapely.Polygon()
    ta = _triangles(a)
    tb = _triangles(b)
    pieces = []
    for x in ta:
        for y in tb:
            pts = (x[:, None, :] + y[None, :, :]).reshape(-1, 2)
            pieces.append(shapely.MultiPoint(pts).convex_hull)
    return shapely.union_all(pieces)


def _triangles(g: BaseGeometry) -> list[FloatArray]:
    tris = shapely.constrained_delaunay_triangles(g)
    return [np.asarray(t.exterior.coords)[:3] for t in getattr(tris, "geoms", [tris]) if not t.is_empty and t.area > 0]


def rings_of(geom: BaseGeometry) -> Rings:
    """(shell, holes) coordinate arrays of each polygon of ``geom``."""
    out = []
    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty:
            continue
        out.append((np.asarray(g.exterior.coords), [np.asarray(h.coords) for h in g.interiors]))
    return out


def convex_rings(rings: Rings) -> bool:
    """True when ``rings`` is one hole-free ring that turns the same way at every vertex, each turn's
    sine above ``TOL.collinear`` (so rounding in a rotated, translated copy keeps it convex).

    Rings with nearly collinear vertices count as not convex (callers then take the general path).
    """
    if len(rings) != 1 or rings[0][1]:
        return False
    xy = np.asarray(rings[0][0], dtype=float)
    if len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]
    if len(xy) < 3:
        return False
    e = np.diff(np.vstack([xy, xy[:1]]), axis=0)
    f = np.roll(e, -1, axis=0)
    cross = e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0]
    lim = TOL.collinear * np.hypot(e[:, 0], e[:, 1]) * np.hypot(f[:, 0], f[:, 1])
    return bool(np.all(cross > lim) or np.all(cross < -lim))


def sample_angles(half: float) -> FloatArray:
    """The :data:`SAMPLES` orientations ``φ_j`` spread evenly over ``[−half, half]``."""
    return np.linspace(-half, half, SAMPLES)


def sample_error(R: float, half: float) -> float:
    """Largest distance from a point at radius ≤ ``R`` turned by any φ ∈ [−half, half] to its nearest sample."""
    sub = 2.0 * half / (SAMPLES - 1)
    return R * 2.0 * math.sin(min(sub, 2 * math.pi) / 4.0)


def _turn(geom: BaseGeometry, angle: float) -> BaseGeometry:
    c, s_ = math.cos(angle), math.sin(angle)
    M = np.array([[c, s_], [-s_, c]])
    return shapely.transform(geom, lambda xy: xy @ M)


def common_shape(G: BaseGeometry, half: float, R: float, erosion: float, err: float) -> BaseGeometry:
    """A subset of ``∩_{|φ| ≤ half} R(φ) G``: the sampled intersection eroded by the sampling error (+ ``erosion``).

    A point ``w`` whose arc ``{R(−φ) w}`` would leave ``G`` between two samples comes within
    :func:`sample_error` of the nearest sample's copy of the boundary, so eroding by it is safe.
    """
    if G.is_empty:
        return G
    if half == 0:
        return safe_buffer(G, -erosion, inner=True, error=err) if erosion > 0 else G
    inter = shapely.intersection_all([_turn(G, float(f)) for f in sample_angles(half)])
    # erode by the simplification tolerance too, so the simplified outline stays inside
    e = sample_error(R, half) + erosion
    simp = SIMPLIFY * e
    out = safe_buffer(inter, -(e + simp), inner=True, error=err)
    return _simplified(out, simp)


def swept_shape(G: BaseGeometry, half: float, R: float, growth: float, err: float) -> BaseGeometry:
    """A superset of ``∪_{|φ| ≤ half} R(φ) G``: the sampled union grown by the sampling error (+ ``growth``)."""
    if G.is_empty:
        return G
    if half == 0:
        return safe_buffer(G, growth, inner=False, error=err) if growth > 0 else G
    uni = shapely.union_all([_turn(G, float(f)) for f in sample_angles(half)])
    e = sample_error(R, half) + growth
    simp = SIMPLIFY * e
    out = safe_buffer(uni, e + simp, inner=False, error=err)
    return _simplified(out, simp)


def _simplified(g: BaseGeometry, tol: float) -> BaseGeometry:
    """Douglas–Peucker within ``tol`` (the caller has already moved the outline by ``tol`` to the safe side)."""
    if tol <= 0 or g.is_empty:
        return g
    out = shapely.simplify(g, tol, preserve_topology=True)
    return out if not out.is_empty else g
