"""Certificates for the per-point verdicts of :func:`analytic.capture.classify`.

* :func:`escape_motion` — for an uncaptured ``c``: the canonical rotation (poses of
  the polygon touching ``a`` and ``b``, sampled at every critical orientation)
  followed by a translation to infinity, planned in the translational
  configuration plane at the final orientation (obstacles ``r − G_θ`` for the
  three robots ``r``; a shortest visibility path among their vertices to a point
  from which a free ray exists).
* :func:`orientation_bounds` — for a captured ``c``: the interval ``[φ, ψ]`` of
  orientations the polygon can reach (Section II: the stack of pockets
  ``∪_{φ ≤ θ ≤ ψ} V_θ``), or ``(−inf, inf)`` when it can turn fully.

Poses follow DESIGN.md: ``q = (x, y, θ)`` of the ORIGINAL polygon's centroid,
``P(q) = R(θ)(V − centroid) + (x, y)``; θ = 0 is the initial placement.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from .capture import CaptureProblem, Classification, Motion, PointCode, Translation, classify
from .errors import CoincidentRobotsError, GeometryError, RobotInsidePolygonError
from .polygon import as_points, rotation_matrix

__all__ = ["EscapeCertificate", "escape_motion", "orientation_bounds", "contact_pose", "NoEscapePathError"]

FloatArray = NDArray[np.float64]


class NoEscapePathError(RuntimeError):
    """No translation path to infinity was found although the verdict says escape.

    Not an input error: it means the classification and the planner disagree, which
    can only happen for points within the tolerances of a region boundary (or a bug).
    ``angle`` is the orientation at which the translation was planned.
    """

    def __init__(self, message: str, angle: float) -> None:
        super().__init__(message)
        self.angle = angle


@dataclass(frozen=True, eq=False)
class EscapeCertificate:
    """An explicit escape of the polygon for one position of ``c``.

    Attributes
    ----------
    kind : Motion or Translation
        ``Motion.ESCAPE_AB/AC/BC`` after a canonical rotation, or a
        :class:`Translation` code for a pure translation at θ = 0.
    direction : int
        +1 (counter-clockwise rotation), −1 (clockwise), 0 (pure translation).
    end_angle : float
        Orientation (radians) where the rotation ends.
    angles : (k,) float
        Orientations of the sampled rotation, from 0 to ``end_angle``; every
        critical orientation in between is included.
    poses : (k, 3) float
        ``(x, y, θ)`` of the polygon's centroid, touching ``a`` and ``b``.
    path : (h, 2) float
        Centroid positions of the translation phase at ``end_angle`` (``path[0]``
        is the last pose's position): straight moves between them touch no robot.
    translation : (2,) float
        Unit vector along which the polygon, at ``path[-1]``, translates to
        infinity without touching the robots.
    clearance : float
        Angular width (radians) of the cone of free directions around ``translation``.
    """

    kind: int
    direction: int
    end_angle: float
    angles: FloatArray
    poses: FloatArray
    path: FloatArray
    translation: FloatArray
    clearance: float

    def vertices_at(self, k: int, problem: CaptureProblem) -> FloatArray:
        """(n, 2) vertices of the ORIGINAL polygon at pose ``k``."""
        return problem.polygon.placed(self.poses[k])


def contact_pose(problem: CaptureProblem, direction: int, theta: ArrayLike) -> FloatArray:
    """(k, 3) centroid poses ``(x, y, θ)`` of the canonical motion at orientations ``theta``.

    ``theta`` must lie between 0 and the sweep's end angle in ``direction``.
    """
    g = problem._geo
    sw = problem.critical.sweep(direction)
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    br = np.abs(sw.breaks)
    k = np.clip(np.searchsorted(br, np.abs(th), side="right") - 1, 0, len(sw.edges) - 1)
    out = np.empty((len(th), 3))
    for kk in np.unique(k):
        sel = k == kk
        ap = g.contact_offset(sw, int(kk), th[sel])
        c, s = np.cos(th[sel]), np.sin(th[sel])
        rel = g.centroid[None, :] - ap
        out[sel, 0] = g.origin[0] + g.a[0] + c * rel[:, 0] - s * rel[:, 1]
        out[sel, 1] = g.origin[1] + g.a[1] + s * rel[:, 0] + c * rel[:, 1]
        out[sel, 2] = th[sel]
    return out


def _pose_on_interval(problem: CaptureProblem, direction: int, k: int, theta: float) -> FloatArray:
    """(3,) centroid pose at ``theta`` using the contact edges of interval ``k`` of the sweep."""
    g = problem._geo
    sw = problem.critical.sweep(direction)
    ap = g.contact_offset(sw, k, np.array([theta]))[0]
    R = rotation_matrix(theta)
    xy = g.origin + g.a + R @ (g.centroid - ap)
    return np.array([xy[0], xy[1], theta])


def _check_c(problem: CaptureProblem, c: ArrayLike) -> tuple[FloatArray, Classification]:
    pts = as_points(c, "c")
    if len(pts) != 1:
        raise GeometryError(f"c should be a single point, got {len(pts)}", got=len(pts))
    cls = classify(problem, pts)
    if cls.code[0] == PointCode.INVALID:
        p = pts[0]
        for name, r in (("a", problem.a), ("b", problem.b)):
            dist = float(np.hypot(*(p - r)))
            if dist < max(2 * problem.radius, problem.polygon.length_tol("coincide")):
                raise CoincidentRobotsError(
                    f"robot c at {p.tolist()} overlaps robot {name} (distance {dist:.6g})", robots=("c", name), distance=dist
                )
        depth = float(problem.radius - problem.polygon.signed_distance(pts)[0])
        raise RobotInsidePolygonError(f"robot c at {p.tolist()} overlaps the polygon (depth {depth:.6g})", robot="c", depth=depth)
    return pts[0], cls


def orientation_bounds(problem: CaptureProblem, c: ArrayLike) -> tuple[float, float] | None:
    """``(φ, ψ)`` for a captured ``c``: the clockwise (≤ 0) and counter-clockwise (≥ 0) blocked angles.

    ``(−inf, inf)`` when the polygon turns fully; ``None`` when ``c`` does not capture.
    """
    _, cls = _check_c(problem, c)
    if not cls.captured[0]:
        return None
    lo = -math.inf if cls.cw[0] == Motion.FULL_TURN else float(cls.cw_angle[0])
    hi = math.inf if cls.ccw[0] == Motion.FULL_TURN else float(cls.ccw_angle[0])
    return (lo, hi)


def escape_motion(problem: CaptureProblem, c: ArrayLike, max_step: float = 0.05) -> EscapeCertificate | None:
    """A certificate of escape for robot position ``c``, or ``None`` when ``c`` captures.

    Parameters
    ----------
    problem : CaptureProblem
    c : (2,) float
    max_step : float
        Largest angular step (radians) between sampled poses of the rotation.

    Raises
    ------
    RobotInsidePolygonError, CoincidentRobotsError
        ``c`` overlaps the polygon or a robot.
    """
    p, cls = _check_c(problem, c)
    if cls.captured[0]:
        return None
    if cls.code[0] == PointCode.TRANSLATION:
        kind: int = Translation(int(cls.translation[0]))
        direction, end = 0, 0.0
        angles = np.zeros(1)
        poses = np.array([[*problem.polygon.centroid, 0.0]])
    else:
        opts = []
        for d, mo, ang in ((1, cls.ccw[0], cls.ccw_angle[0]), (-1, cls.cw[0], cls.cw_angle[0])):
            if mo in (Motion.ESCAPE_AB, Motion.ESCAPE_AC, Motion.ESCAPE_BC):
                opts.append((abs(float(ang)), d, Motion(int(mo)), float(ang)))
        _, direction, kind, end = min(opts)
        sw = problem.critical.sweep(direction)
        crit = sw.angles[np.abs(sw.angles) < abs(end)]
        k = max(1, int(math.ceil(abs(end) / max_step)))
        angles = np.unique(np.concatenate([np.linspace(0.0, end, k + 1), crit, [end]]))
        angles = angles[np.argsort(np.abs(angles))]
        poses = contact_pose(problem, direction, angles)
        # a slide (both robots on one edge) is a translation at fixed θ: add the pose before it
        for th_s, k in zip(sw.slide_angles[::-1], sw.slide_interval[::-1]):
            if k == 0 or abs(th_s) > abs(end) or abs(th_s) == 0.0:
                continue
            at = int(np.flatnonzero(angles == th_s)[0]) if np.any(angles == th_s) else None
            if at is None:
                continue
            before = _pose_on_interval(problem, direction, int(k) - 1, float(th_s))
            angles = np.insert(angles, at, th_s)
            poses = np.insert(poses, at, before, axis=0)
    path, trans, clearance = _translation_path(problem, p, poses[-1])
    return EscapeCertificate(int(kind) if not isinstance(kind, (Motion, Translation)) else kind, int(direction),
                             float(end), angles, poses, path, trans, clearance)


# --------------------------------------------------------------------- translation plan
def _free_direction(x: FloatArray, obstacles: list[FloatArray], tol: float, ang_tol: float) -> tuple[FloatArray, float] | None:
    """A ray direction from ``x`` missing every (shrunk) obstacle, with its angular clearance."""
    arcs = []
    for O in obstacles:
        rel = O - x
        dist = np.hypot(rel[:, 0], rel[:, 1])
        if np.all(dist <= tol):
            continue
        ang = np.arctan2(rel[:, 1], rel[:, 0])
        ref = math.atan2(float(rel[:, 1].mean()), float(rel[:, 0].mean()))
        dev = (ang - ref + math.pi) % (2 * math.pi) - math.pi
        lo, hi = float(dev.min()), float(dev.max())
        if hi - lo >= math.pi - ang_tol:
            return None  # x inside or on the obstacle's hull boundary facing it
        arcs.append((ref + lo, hi - lo))
    if not arcs:
        return np.array([1.0, 0.0]), 2 * math.pi
    # complement of union of arcs on the circle
    starts = sorted(((s % (2 * math.pi)), w) for s, w in arcs)
    best_gap, best_mid = -1.0, 0.0
    # sweep: merge arcs, find largest gap
    merged: list[list[float]] = []
    for s, w in starts:
        if merged and s <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], s + w)
        else:
            merged.append([s, s + w])
    # wrap-around
    first = merged[0]
    while len(merged) > 1 and merged[-1][1] >= first[0] + 2 * math.pi:
        last = merged.pop()
        first[0] = min(first[0], last[0] - 2 * math.pi)
        first[1] = max(first[1], last[1] - 2 * math.pi)
    if first[1] - first[0] >= 2 * math.pi:
        return None
    for idx in range(len(merged)):
        e = merged[idx][1]
        s_next = merged[(idx + 1) % len(merged)][0] + (2 * math.pi if idx + 1 == len(merged) else 0.0)
        gap = s_next - e
        if gap > best_gap:
            best_gap, best_mid = gap, e + gap / 2
    if best_gap <= ang_tol:
        return None
    return np.array([math.cos(best_mid), math.sin(best_mid)]), best_gap


def _translation_path(problem: CaptureProblem, c: FloatArray, pose: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    g = problem._geo
    th = float(pose[2])
    R = rotation_matrix(th)
    xy = pose[:2] - g.origin  # local frame
    c = c - g.origin
    Gw = (g.V - g.centroid) @ R.T + xy  # grown polygon at the pose (local frame)
    # obstacles are shrunk by the tolerance band: robots touching G (or, for r > 0, inside the
    # circumscribed arcs by at most their error) must not block the path
    shrink = g.band - problem.polygon.length_tol("contact") * 0.5
    obst_pts = []
    obst_geo = []
    for r in (g.a, g.b, c):
        O = r[None, :] - Gw  # translations t with r ∈ G + t
        poly = shapely.Polygon(O[::-1])
        sh = poly.buffer(-shrink, join_style="mitre")
        obst_geo.append(sh)
        obst_pts.append(np.asarray(sh.exterior.coords)[:-1] if not sh.is_empty else O)
    nodes = [np.zeros(2)] + [v for O in (r[None, :] - Gw for r in (g.a, g.b, c)) for v in O]
    nodes_arr = np.array(nodes)
    for o in obst_geo:
        shapely.prepare(o)
    inside = np.zeros(len(nodes_arr), dtype=bool)
    for o in obst_geo:
        inside |= shapely.contains_xy(o, nodes_arr[:, 0], nodes_arr[:, 1])
    inside[0] = False
    # goal test per node (only evaluated lazily in Dijkstra order)
    n = len(nodes_arr)
    dist = np.full(n, np.inf)
    prev = np.full(n, -1)
    dist[0] = 0.0
    heap = [(0.0, 0)]
    seen = np.zeros(n, dtype=bool)
    while heap:
        dcur, u = heapq.heappop(heap)
        if seen[u]:
            continue
        seen[u] = True
        fd = _free_direction(nodes_arr[u], obst_pts, shrink, problem.polygon.tol.angle)
        if fd is not None:
            chain = [u]
            while prev[chain[-1]] >= 0:
                chain.append(int(prev[chain[-1]]))
            path = nodes_arr[chain[::-1]] + pose[:2]
            return path, fd[0], fd[1]
        cand = np.flatnonzero(~seen & ~inside)
        if len(cand) == 0:
            continue
        segs = shapely.linestrings(np.stack([np.repeat(nodes_arr[u][None, :], len(cand), axis=0), nodes_arr[cand]], axis=1))
        free = np.ones(len(cand), dtype=bool)
        for o in obst_geo:
            free &= ~shapely.intersects(o, segs)
        for v, ok in zip(cand, free):
            if ok:
                nd = dcur + float(np.hypot(*(nodes_arr[v] - nodes_arr[u])))
                if nd < dist[v]:
                    dist[v] = nd
                    prev[v] = u
                    heapq.heappush(heap, (nd, int(v)))
    raise NoEscapePathError(
        f"no translation to infinity found at θ = {th:.6g} for c = {(c + g.origin).tolist()}", angle=th
    )
