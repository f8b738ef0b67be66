"""Exactly checked straight legs of the part: a pose-to-pose motion proved collision-free.

A *leg* from pose ``q₀ = (x₀, y₀, θ₀)`` to ``q₁`` moves the part along the straight
interpolation ``q(u) = q₀ + u (q₁ − q₀)``, ``u ∈ [0, 1]``. No point of the part moves more than
``L · |u − u'|`` between ``q(u)`` and ``q(u')``, with ``L = |Δt| + ρ |Δθ|`` (``ρ`` the part's
largest vertex distance from its centroid: a point at radius ``≤ ρ`` turned by ``Δθ`` moves at
most ``ρ |Δθ|`` along its arc). The *clearance* ``g(u)`` — the least over robots of the signed
distance from the robot's centre to the placed part less ``r``, and over obstacles of their
distance to the part — is therefore ``L``-Lipschitz in ``u``, and on an interval ``[u, u']``

    ``min g ≥ (g(u) + g(u') − L |u' − u|) / 2``.

:func:`leg_free` bisects the leg until that bound proves ``g ≥ floor`` on every piece
(conservative advancement), and refuses the leg when a sample violates it or the pieces get
shorter than ``RES.leg_min_piece · D``. ``floor = −TOL.contact · D`` accepts a leg that starts
in contact (contact is not collision, as in :meth:`Scene.build`); ``floor = c > 0`` asks the
leg to keep the robots and obstacles ``c`` away. Overlapping obstacles count as ``−∞`` (an
under-estimate of the signed distance, so the bound stays a bound).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from ..tolerance import RES
from .scene import Scene

__all__ = ["clearances", "leg_free", "leg_length", "path_length"]

FloatArray = NDArray[np.float64]


def _placed(scene: Scene, poses: FloatArray) -> FloatArray:
    """(p, n, 2) float: the part's vertices at each of the ``(p, 3)`` poses."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    L = scene.local
    x = c * L[None, :, 0] - s * L[None, :, 1] + poses[:, 0:1]
    y = s * L[None, :, 0] + c * L[None, :, 1] + poses[:, 1:2]
    return np.stack([x, y], axis=2)


def clearances(scene: Scene, poses: ArrayLike) -> FloatArray:
    """(p,) float: the clearance ``g`` (length unit) of the part at each pose (see the module docstring).

    Robots: signed distance of the centre from the placed part (negative inside) less the radius;
    obstacles: their distance to the part, ``−inf`` when the interiors overlap.

    The robots' distances are computed in the part's frame (each centre turned by ``−θ`` about
    the pose's translation, distances being invariant under that motion), for all poses, robots
    and edges at once; a centre is inside by the even–odd crossing rule (on the boundary its
    distance is 0 either way).
    """
    Q = np.asarray(poses, dtype=float).reshape(-1, 3)
    c, s = np.cos(Q[:, 2:3]), np.sin(Q[:, 2:3])
    R = scene.robots
    dx = R[:, 0] - Q[:, 0:1]
    dy = R[:, 1] - Q[:, 1:2]
    x, y = (c * dx + s * dy)[:, :, None], (c * dy - s * dx)[:, :, None]  # (p, k, 1): the centres in the part's frame
    ax, ay, ex, ey, ee, by, up = scene.part.edge_arrays
    ux, uy = x - ax, y - ay  # (p, k, n)
    t = np.minimum(np.maximum((ux * ex + uy * ey) / ee, 0.0), 1.0)  # np.clip's values, cheaper on small arrays
    wx, wy = ux - t * ex, uy - t * ey
    d = np.sqrt((wx * wx + wy * wy).min(axis=2))
    # even–odd rule: edges spanning the centre's height with the centre left of them (ex·uy − ey·ux > 0 upwards)
    cross = (ux * ey - uy * ex) < 0
    crossing = ((ay > y) != (by > y)) & (cross == up)
    inside = (crossing.sum(axis=2) & 1).astype(bool)
    g = np.where(inside, -d, d).min(axis=1) - scene.radius
    if scene.obstacle_geoms:
        parts = shapely.polygons(_placed(scene, Q))
        for o in scene.obstacle_geoms:
            do = shapely.distance(parts, o)
            touch = do <= 0
            if np.any(touch):
                area = shapely.area(shapely.intersection(parts[touch], o))
                do = do.copy()
                do[np.flatnonzero(touch)[area > 0]] = -math.inf
            g = np.minimum(g, do)
    out: FloatArray = np.asarray(g, dtype=float)
    return out


def leg_length(scene: Scene, q0: ArrayLike, q1: ArrayLike) -> float:
    """``|Δt| + ρ |Δθ|`` (length unit): the most any point of the part moves along the leg."""
    a, b = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    return float(math.hypot(b[0] - a[0], b[1] - a[1]) + scene.rho * abs(b[2] - a[2]))


def path_length(scene: Scene, path: ArrayLike) -> float:
    """Sum of :func:`leg_length` over consecutive poses of a ``(p, 3)`` path (length unit)."""
    P = np.asarray(path, dtype=float).reshape(-1, 3)
    if len(P) < 2:
        return 0.0
    d = np.diff(P, axis=0)
    return float(np.sum(np.hypot(d[:, 0], d[:, 1]) + scene.rho * np.abs(d[:, 2])))


def _look_ahead(
    scene: Scene, a: FloatArray, b: FloatArray, pieces: list[tuple[float, float]], known: dict[float, float], with_ends: bool = False
) -> tuple[float, float]:
    """Evaluate the clearance at the midpoints of ``pieces`` (leg positions ``[u0, u1]``) and, while
    they are few, at the midpoints of their halves for ``RES.leg_lookahead − 1`` more levels, in one
    :func:`clearances` call; store them in ``known`` by position. ``with_ends``: the poses ``a``
    and ``b`` themselves too, returned (else ``(nan, nan)``).

    The positions are computed as :func:`leg_free`'s bisection computes them (``0.5 (u0 + u1)``),
    so its decisions, taken level by level from ``known``, are those of evaluating each level when
    it is reached; a level evaluated ahead only saves the per-call cost.
    """
    us: list[float] = []
    level = list(pieces)
    for depth in range(max(1, RES.leg_lookahead)):
        if depth and len(us) + 2 * len(level) > RES.leg_lookahead_poses:
            break
        nxt: list[tuple[float, float]] = []
        for u0, u1 in level:
            um = 0.5 * (u0 + u1)
            us.append(um)
            nxt.append((u0, um))
            nxt.append((um, u1))
        level = nxt
    us = [u for u in dict.fromkeys(us) if u not in known]
    U = np.array(us)
    Q = a[None, :] + U[:, None] * (b - a)[None, :]
    if not with_ends:
        known.update(zip(us, clearances(scene, Q).tolist()))
        return math.nan, math.nan
    g = clearances(scene, np.vstack([a[None, :], b[None, :], Q])).tolist()
    known.update(zip(us, g[2:]))
    return g[0], g[1]


def leg_free(
    scene: Scene,
    q0: ArrayLike,
    q1: ArrayLike,
    floor: float,
    *,
    ends: Sequence[float] | None = None,
    max_evaluations: int | None = None,
) -> bool:
    """True when the leg ``q0 → q1`` keeps the clearance at least ``floor`` (length unit) all along, proved.

    Parameters
    ----------
    scene : Scene
    q0, q1 : (3,) float
        Poses ``(x, y, θ)`` of the centroid (θ unwrapped).
    floor : float
        Least clearance allowed (``−TOL.contact · D``: contact allowed; ``> 0``: keep away).
    ends : (2,) float, optional
        The clearances at ``q0`` and ``q1`` if already known.
    max_evaluations : int, optional
        Most poses evaluated (default ``RES.leg_evaluations``); the leg is refused past it.

    Returns
    -------
    bool
        False when the proof fails (a sample below ``floor``, pieces below
        ``RES.leg_min_piece · D`` or the evaluation budget spent): the leg may still be free.
    """
    a, b = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    L = leg_length(scene, a, b)
    known: dict[float, float] = {}  # clearances at leg positions u, evaluated ahead of need
    if ends is not None:
        g0, g1 = (float(v) for v in ends)
    else:  # the ends with the first levels of the bisection, in one call
        g0, g1 = _look_ahead(scene, a, b, [(0.0, 1.0)], known, with_ends=True)
    if min(g0, g1) < floor:
        return False
    if L == 0:
        return True
    budget = RES.leg_evaluations if max_evaluations is None else int(max_evaluations)
    shortest = RES.leg_min_piece * scene.D
    todo: list[tuple[float, float, float, float]] = [(0.0, 1.0, g0, g1)]
    spent = 0
    while todo:
        pending: list[tuple[float, float, float, float]] = []
        for u0, u1, h0, h1 in todo:
            if 0.5 * (h0 + h1 - L * (u1 - u0)) >= floor:
                continue
            if L * (u1 - u0) < shortest:
                return False
            pending.append((u0, u1, h0, h1))
        if not pending:
            return True
        spent += len(pending)
        if spent > budget:
            return False
        mids = [0.5 * (u0 + u1) for u0, u1, _, _ in pending]
        if any(u not in known for u in mids):
            _look_ahead(scene, a, b, [(u0, u1) for u0, u1, _, _ in pending], known)
        gm = np.array([known[u] for u in mids])
        if np.any(gm < floor):
            return False
        todo = []
        for (u0, u1, h0, h1), um, hm in zip(pending, mids, gm.tolist()):
            todo.append((u0, um, h0, hm))
            todo.append((um, u1, hm, h1))
    return True
