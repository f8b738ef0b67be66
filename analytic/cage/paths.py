"""Paths inside one free cell (constrained Delaunay triangulation + dual-graph search)."""

from __future__ import annotations

from collections import deque

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from .part import pose_steps

__all__ = ["cell_triangles", "path_in_cell", "subdivide", "triangle_adjacency"]

FloatArray = NDArray[np.float64]


def cell_triangles(cell: BaseGeometry) -> FloatArray:
    """(T, 3, 2) float: the constrained Delaunay triangles of ``cell`` with positive area."""
    tris = shapely.constrained_delaunay_triangles(cell)
    parts = shapely.get_parts(tris)
    if not len(parts):
        return np.zeros((0, 3, 2))
    counts = shapely.get_num_coordinates(parts)
    xy = shapely.get_coordinates(parts)
    if not np.all(counts == 4):  # pragma: no cover - GEOS returns closed 3-vertex rings
        xy = np.vstack([np.asarray(g.exterior.coords)[:3] for g in parts if not g.is_empty])
        T = xy.reshape(-1, 3, 2)
    else:
        T = xy.reshape(-1, 4, 2)[:, :3, :]
    a = (T[:, 1, 0] - T[:, 0, 0]) * (T[:, 2, 1] - T[:, 0, 1]) - (T[:, 1, 1] - T[:, 0, 1]) * (T[:, 2, 0] - T[:, 0, 0])
    return np.ascontiguousarray(T[a != 0])


def _locate(tris: FloatArray, *points: FloatArray) -> list[int]:
    """Per point, the index of the triangle nearest to it (containing it if any)."""
    polys = shapely.polygons(tris)
    d = shapely.distance(polys[None, :], shapely.points(np.array(points, dtype=float))[:, None])
    return [int(k) for k in np.argmin(d, axis=1)]


def triangle_adjacency(tris: FloatArray) -> dict[int, list[tuple[int, FloatArray]]]:
    """Triangles sharing an edge (exactly equal end points), with the edge's midpoint."""
    T = len(tris)
    a = tris
    b = np.roll(tris, -1, axis=1)
    swap = (a[:, :, 0] > b[:, :, 0]) | ((a[:, :, 0] == b[:, :, 0]) & (a[:, :, 1] > b[:, :, 1]))
    lo = np.where(swap[:, :, None], b, a).reshape(-1, 2)
    hi = np.where(swap[:, :, None], a, b).reshape(-1, 2)
    keys = np.c_[lo, hi]
    owner = np.repeat(np.arange(T), 3)
    # equal rows grouped in lexicographic order, each group in row order (a stable sort): as
    # np.unique(axis=0) with a stable argsort of its inverse, without its structured-array sort
    order = np.lexsort((keys[:, 3], keys[:, 2], keys[:, 1], keys[:, 0]))
    ks = keys[order]
    group = np.cumsum(np.r_[True, np.any(ks[1:] != ks[:-1], axis=1)]) - 1
    shared = np.bincount(group)[group] == 2
    idx = order[shared].reshape(-1, 2)  # pairs of edge rows, each an edge two triangles share
    adj: dict[int, list[tuple[int, FloatArray]]] = {}
    for e0, e1 in idx.tolist():
        t0, t1 = int(owner[e0]), int(owner[e1])
        mid = 0.5 * (lo[e0] + hi[e0])
        adj.setdefault(t0, []).append((t1, mid))
        adj.setdefault(t1, []).append((t0, mid))
    return adj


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
    if cell.covers(seg) or cell.buffer(1e-12 * max(1.0, float(np.hypot(*(goal - start))))).covers(seg):
        return np.array([start, goal])
    tris = cell_triangles(cell)
    if not len(tris):
        raise RuntimeError("empty cell")
    s, g = _locate(tris, start, goal)
    adj = triangle_adjacency(tris)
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
    cents = tris[order].mean(axis=1)  # the centroids of the triangles passed, in order
    for idx, mid in enumerate(mids):
        pts.append(cents[idx])
        pts.append(mid)
    pts.append(cents[-1])
    pts.append(goal)
    out = np.array(pts)
    keep = np.r_[True, np.hypot(*np.diff(out, axis=0).T) > 0]
    return out[keep]


def subdivide(poses: FloatArray, max_disp: float, rho: float) -> FloatArray:
    """Insert poses so that no point of the part moves more than ``max_disp`` between neighbours."""
    poses = np.asarray(poses, dtype=float)
    if len(poses) < 2:
        return poses
    d = np.diff(poses, axis=0)
    disp = pose_steps(poses, rho)
    n = np.maximum(1, np.ceil(disp / max_disp).astype(int))
    seg = np.repeat(np.arange(len(d)), n)
    within = np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n)  # 0 … n_i − 1 along each leg
    k = (within + 1) / n[seg]  # 1/n_i, 2/n_i, …, 1
    out = poses[seg] + d[seg] * k[:, None]
    return np.vstack([poses[:1], out])
