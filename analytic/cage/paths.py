"""Paths inside one free cell (constrained Delaunay triangulation + dual-graph search)."""

from __future__ import annotations

from collections import deque

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

__all__ = ["path_in_cell", "interior_point_near"]

FloatArray = NDArray[np.float64]


def _triangles(cell: BaseGeometry) -> list[FloatArray]:
    tris = shapely.constrained_delaunay_triangles(cell)
    return [np.asarray(t.exterior.coords)[:3] for t in getattr(tris, "geoms", [tris]) if not t.is_empty and t.area > 0]


def _locate(tris: list[FloatArray], p: FloatArray) -> int:
    """Index of the triangle nearest to ``p`` (containing it if any)."""
    polys = shapely.polygons([t for t in tris])
    d = shapely.distance(polys, shapely.Point(float(p[0]), float(p[1])))
    return int(np.argmin(d))


def path_in_cell(cell: BaseGeometry, start: FloatArray, goal: FloatArray) -> FloatArray:
    """A polyline from ``start`` to ``goal`` inside ``cell`` (both points in the closed cell).

    Each leg lies inside one triangle of a constrained Delaunay triangulation of the cell
    or crosses the shared edge of two adjacent triangles at its midpoint, so the polyline
    stays in the cell. Returns ``(p, 2)`` points including both ends.

    Raises
    ------
    RuntimeError
        The two points are not in one connected piece of the cell.
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    seg = shapely.LineString([start, goal])
    if cell.buffer(1e-12 * max(1.0, float(np.hypot(*(goal - start))))).covers(seg):
        return np.array([start, goal])
    tris = _triangles(cell)
    if not tris:
        raise RuntimeError("empty cell")
    s, g = _locate(tris, start), _locate(tris, goal)
    edges: dict[tuple[tuple[float, float], tuple[float, float]], list[int]] = {}
    for k, t in enumerate(tris):
        for u in range(3):
            a, b = tuple(t[u]), tuple(t[(u + 1) % 3])
            key = (a, b) if a <= b else (b, a)
            edges.setdefault(key, []).append(k)
    adj: dict[int, list[tuple[int, FloatArray]]] = {}
    for key, ts in edges.items():
        if len(ts) == 2:
            mid = 0.5 * (np.array(key[0]) + np.array(key[1]))
            adj.setdefault(ts[0], []).append((ts[1], mid))
            adj.setdefault(ts[1], []).append((ts[0], mid))
    prev: dict[int, tuple[int, FloatArray] | None] = {s: None}
    q = deque([s])
    while q:
        k = q.popleft()
        if k == g:
            break
        for nb, mid in adj.get(k, []):
            if nb not in prev:
                prev[nb] = (k, mid)
                q.append(nb)
    if g not in prev:
        raise RuntimeError("start and goal are in different pieces of the cell")
    mids: list[FloatArray] = []
    k = g
    while prev[k] is not None:
        pk, mid = prev[k]  # type: ignore[misc]
        mids.append(mid)
        k = pk
    mids.reverse()
    pts = [start]
    # pass through triangle centroids between edge midpoints (keeps each leg inside a triangle)
    order = [s]
    k = g
    chain = []
    while prev[k] is not None:
        chain.append(k)
        k = prev[k][0]  # type: ignore[index]
    order += chain[::-1]
    for idx, mid in enumerate(mids):
        pts.append(tris[order[idx]].mean(axis=0))
        pts.append(mid)
    pts.append(tris[order[-1]].mean(axis=0))
    pts.append(goal)
    out = np.array(pts)
    keep = np.r_[True, np.hypot(*np.diff(out, axis=0).T) > 0]
    return out[keep]


def interior_point_near(cell: BaseGeometry, p: FloatArray, depth: float) -> FloatArray:
    """A point of ``cell`` near ``p``, at least about ``depth`` inside the cell when possible."""
    inner = cell.buffer(-depth) if depth > 0 else cell
    target = inner if not inner.is_empty else cell
    pt = shapely.Point(float(p[0]), float(p[1]))
    if target.covers(pt):
        return np.array([float(p[0]), float(p[1])])
    near = shapely.ops.nearest_points(target, pt)[0]
    q = np.array([near.x, near.y])
    if not cell.covers(shapely.Point(q)):
        rp = cell.representative_point()
        q = np.array([rp.x, rp.y])
    return q


def subdivide(poses: FloatArray, max_disp: float, rho: float) -> FloatArray:
    """Insert poses so that no point of the part moves more than ``max_disp`` between neighbours."""
    poses = np.asarray(poses, dtype=float)
    if len(poses) < 2:
        return poses
    d = np.diff(poses, axis=0)
    disp = np.hypot(d[:, 0], d[:, 1]) + rho * np.abs(d[:, 2])
    n = np.maximum(1, np.ceil(disp / max_disp).astype(int))
    seg = np.repeat(np.arange(len(d)), n)
    k = np.concatenate([np.arange(1, m + 1) / m for m in n.tolist()])
    out = poses[seg] + d[seg] * k[:, None]
    return np.vstack([poses[:1], out])


import shapely.ops  # noqa: E402  (nearest_points)
