"""Escape paths a user can replay: cut where the part is clear, shortened by checked shortcuts.

The verifier's raw escape path (:func:`analytic.verify_cage`) runs through the cells of the
under-approximation to a corner of a box far around the scene. :func:`shorten_escape` makes it
short and usable, keeping every guarantee of the raw path:

1. **Cut** at the first pose whose convex hull is disjoint from the hull of the robot discs and
   obstacles (:meth:`Scene.escaped`, the harness's escape test): the part is free there. The
   poses are tested in growing chunks by :meth:`Scene.escaped_many` (a vectorised
   separating-axis test that hands near-ties to :meth:`Scene.escaped`: the same answers).
2. **Shortcuts.** From the first, contact-leaving pose on, a greedy pass jumps to the farthest
   pose that a straight leg reaches, then random shortcuts between points of the path
   (``RES.shortcut_rounds`` per waypoint, a fixed seed: reproducible). A leg is accepted only
   when :func:`.legs.leg_free` proves it keeps the clearance at least ``RES.shortcut_keep · c``,
   ``c`` the raw path's certified clearance after its first move (so the path's clearance, the
   escape margin of validation campaigns, drops by at most that factor).
3. **Clear.** The shortened path is cut again where it first separates, then translated along the
   separating direction (the hulls' nearest-point direction, which widens their gap one for one:
   collision-free) until the hull gap less ``r`` reaches ``min(c', RES.escape_clear · D)``, ``c'``
   the shortened path's clearance.
4. Poses are inserted so no point moves more than ``PATH_STEP · D`` between neighbours.

:func:`analytic.cage.legs.path_length` gives the length ``Σ |Δt| + ρ |Δθ|`` (``ρ`` the part's
largest vertex distance from its centroid), reported as :attr:`CageVerdict.length`.
"""

from __future__ import annotations

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray

from ..tolerance import RES
from .legs import clearances, leg_free
from .paths import subdivide
from .scene import Scene

__all__ = ["cut_at_escape", "finish_escape", "shorten_escape", "shortcut_path", "path_clearance", "clear_hulls"]

FloatArray = NDArray[np.float64]


def cut_at_escape(scene: Scene, path: ArrayLike) -> FloatArray:
    """The poses of ``path`` up to and including its first escape pose (all of it if none)."""
    P = np.asarray(path, dtype=float).reshape(-1, 3)
    k, size = 1, 32
    while k < len(P):  # in growing chunks: the escape pose is usually early on a raw path
        hit = np.flatnonzero(scene.escaped_many(P[k : k + size]))  # the same answers as scene.escaped
        if len(hit):
            out: FloatArray = P[: k + int(hit[0]) + 1].copy()
            return out
        k, size = k + size, 2 * size
    return P.copy()


def path_clearance(scene: Scene, path: ArrayLike) -> float:
    """Certified least clearance (length unit) along ``path`` after its first pose: over its legs
    from the second pose on, ``(g(a) + g(b) − L) / 2`` (see :mod:`.legs`), and at least 0."""
    P = np.asarray(path, dtype=float).reshape(-1, 3)[1:]
    if not len(P):
        return 0.0
    g = clearances(scene, P)
    if len(P) == 1:
        return max(0.0, float(g[0]))
    d = np.diff(P, axis=0)
    L = np.hypot(d[:, 0], d[:, 1]) + scene.rho * np.abs(d[:, 2])
    return max(0.0, float(np.min(0.5 * (g[:-1] + g[1:] - L))))


def _at(P: FloatArray, s: FloatArray, x: float) -> tuple[int, FloatArray]:
    """The pose at arc position ``x`` of the polyline ``P`` (cumulative positions ``s``) and its leg index."""
    k = int(np.clip(int(np.searchsorted(s, x, side="right")) - 1, 0, len(P) - 2))
    span = s[k + 1] - s[k]
    f = (x - s[k]) / span if span > 0 else 0.0
    return k, P[k] + f * (P[k + 1] - P[k])


def shortcut_path(scene: Scene, path: ArrayLike, floor: float, *, keep: int = 1, seed: int = 0) -> FloatArray:
    """``path`` shortened by straight legs proved to keep the clearance ≥ ``floor`` (length unit).

    The first ``keep ≥ 1`` poses stay (the contact-leaving move); the last pose stays.
    Returns the waypoints (not subdivided).
    """
    P = np.asarray(path, dtype=float).reshape(-1, 3)
    if len(P) <= keep + 1:
        return P.copy()
    g = clearances(scene, P)

    def free(i: int, j: int) -> bool:
        return j == i + 1 or leg_free(scene, P[i], P[j], floor, ends=(float(g[i]), float(g[j])), max_evaluations=RES.shortcut_evaluations)

    # greedy: from each waypoint, the farthest pose a checked leg reaches (doubling, then bisection)
    keep = max(1, keep)
    out = list(range(keep))
    i, last = keep - 1, len(P) - 1
    while i < last:
        if free(i, last):
            j = last
        else:
            good, step = i + 1, 1
            while good + step < last and free(i, good + step):
                good += step
                step *= 2
            bad = min(good + step, last)
            while bad - good > 1:
                mid = (good + bad) // 2
                if free(i, mid):
                    good = mid
                else:
                    bad = mid
            j = good
        out.append(j)
        i = j
    W = P[out]
    # random shortcuts between points of the polyline (after the kept head)
    rng = np.random.default_rng(seed)
    head = keep - 1
    for _ in range(RES.shortcut_rounds * len(W)):
        if len(W) - head < 3:
            break
        d = np.diff(W, axis=0)
        seg = np.hypot(d[:, 0], d[:, 1]) + scene.rho * np.abs(d[:, 2])
        s = np.r_[0.0, np.cumsum(seg)]
        lo, hi = s[head], s[-1]
        x, y = np.sort(rng.uniform(lo, hi, 2))
        a, qa = _at(W, s, float(x))
        b, qb = _at(W, s, float(y))
        if b <= a:
            continue  # both on one leg: nothing to gain
        # leg_free evaluates the ends with its first bisection levels (refusing an end below the floor)
        if not leg_free(scene, qa, qb, floor, max_evaluations=RES.shortcut_evaluations):
            continue
        W = np.vstack([W[: a + 1], qa[None], qb[None], W[b + 1 :]])
        keepw = np.r_[True, np.any(np.diff(W, axis=0) != 0, axis=1)]
        W = W[keepw]
    return W


def clear_hulls(scene: Scene, pose: ArrayLike, want: float) -> FloatArray | None:
    """A pose translated from the escape pose ``pose`` along the hulls' nearest-point direction so
    that their gap less ``r`` is at least ``want``; None when it already is (or ``want ≤ 0``)."""
    q = np.asarray(pose, dtype=float)
    part = shapely.MultiPoint(scene.placed(q)).convex_hull
    pts = np.vstack([scene.robots] + [np.asarray(o, dtype=float) for o in scene.obstacles])
    other = shapely.MultiPoint(pts).convex_hull
    gap = float(shapely.distance(part, other)) - scene.radius
    if want <= 0 or gap >= want:
        return None
    a, b = shapely.ops.nearest_points(part, other)
    n = np.array([a.x - b.x, a.y - b.y])
    L = float(np.hypot(*n))
    if L == 0:
        return None
    out: FloatArray = q + np.r_[n / L * (want - gap), 0.0]
    return out


def shorten_escape(scene: Scene, path: ArrayLike, step: float) -> FloatArray:
    """The raw escape ``path`` cut, shortened and cleared (see the module docstring).

    Parameters
    ----------
    scene : Scene
    path : (p, 3) float
        A raw verifier path: from the start, collision-free legs, ending at an escape pose.
    step : float
        Largest point displacement (length unit) between poses of the result.

    Returns
    -------
    (q, 3) float
        Starts at the start pose, ends at an escape pose; every straight leg between neighbours
        is collision-free (the raw path's legs, or legs proved by :func:`.legs.leg_free`).
    """
    P = cut_at_escape(scene, path)
    if len(P) <= 2:
        return subdivide(P, step, scene.rho)
    c = path_clearance(scene, P)
    floor = RES.shortcut_keep * c
    W = shortcut_path(scene, P, floor, keep=2)
    return finish_escape(scene, W, step)


def finish_escape(scene: Scene, path: ArrayLike, step: float) -> FloatArray:
    """Steps 3 and 4 of the module docstring: the collision-free ``path`` (waypoints ``(p, 3)``, ending
    at an escape pose) subdivided, cut at its first escape pose and cleared (:func:`clear_hulls`
    to ``min(c', RES.escape_clear · D)``, ``c'`` its :func:`path_clearance`), then subdivided to ``step``."""
    W = cut_at_escape(scene, subdivide(np.asarray(path, dtype=float).reshape(-1, 3), step, scene.rho))
    want = min(path_clearance(scene, W), RES.escape_clear * scene.D)
    end = clear_hulls(scene, W[-1], want)
    if end is not None:
        W = np.vstack([W, end[None]])
    return subdivide(W, step, scene.rho)

