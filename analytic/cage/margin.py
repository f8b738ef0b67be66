"""How far one robot can move and keep a cage verdict: a certified margin for campaigns.

A validation campaign asks, for a sampled placement ``c`` of the *free* robot: how far is
``c`` from a placement with the other verdict? For Erickson's convex three-robot problems
that is the distance to the boundary of the capture region. For :func:`analytic.verify_cage`
there is no region to measure, so :func:`free_robot_margin` returns a **certified lower
bound** ``m`` instead — every placement of the free robot within ``m`` of ``c`` has the same
verdict, proved:

* ``captured``: the over-approximation is re-run with the free robot's configuration
  obstacle eroded by ``η`` (the obstacle of every disc within ``η`` of ``c`` contains the
  eroded one, so a capture proof of the eroded scene holds for all of them, as the block
  proofs of :func:`analytic.cage_region` use). ``m`` is an ``η`` of ``ladder · D`` that
  still proves capture, found by binary search over the ladder (0 when none does; a larger
  one may exist — the bound stays a bound).
* ``escapes``: the escape path stays clear of the free robot by at least the distance from
  ``c`` to the part at the path's poses, less the radius and half the largest point
  displacement between neighbouring poses; and the final pose stays hull-disjoint while the
  robot moves less than the hull gap. ``m`` is the smaller of the two.
* ``undecided``: 0.

Since ``m`` never overstates the true distance, a disagreement with physics at margin
``≥ m`` is at least that far from the verdict's boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from .evaluators import SliceEvaluator, evaluator_of
from .scene import Scene
from .verify import DEFAULT_BUDGET, CageStatus, CageVerdict, check_tolerance, verify_scene

__all__ = ["DEFAULT_LADDER", "FreeRobotMargin", "free_robot_margin"]

#: Erosions tried for a captured verdict, as fractions of D (the validation margin bands).
DEFAULT_LADDER: tuple[float, ...] = (0.005, 0.01, 0.02, 0.05)


@dataclass(frozen=True, eq=False)
class FreeRobotMargin:
    """A verdict for one placement of the free robot and its certified margin.

    Attributes
    ----------
    verdict : CageVerdict
        :func:`analytic.verify_cage` of the scene with the free robot at its placement.
    margin : float
        Certified lower bound (length unit) on the distance the free robot can move and keep
        ``verdict.status`` (see the module docstring); 0 for ``undecided``.
    evaluations : int
        Slice evaluations spent, the verdict's included.
    """

    verdict: CageVerdict
    margin: float
    evaluations: int

    @property
    def status(self) -> CageStatus:
        return self.verdict.status


def free_robot_margin(
    polygon: Any,
    robots: ArrayLike,
    radius: float | None = None,
    *,
    free: int = -1,
    obstacles: Sequence[Any] = (),
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
    ladder: Sequence[float] = DEFAULT_LADDER,
    evaluator: SliceEvaluator | str | None = None,
) -> FreeRobotMargin:
    """:func:`analytic.verify_cage` with robot ``free`` as the sampled one, and its certified margin.

    Parameters
    ----------
    polygon, robots, radius, obstacles, tolerance, budget
        As for :func:`analytic.verify_cage` (``polygon`` may be a :class:`~analytic.cage.Part`).
    free : int
        Index of the free (sampled) robot in ``robots`` (default the last).
    ladder : sequence of float
        Erosions tried for a captured verdict, fractions of D, increasing.
    evaluator : SliceEvaluator or str, optional
        As for :func:`analytic.verify_cage`.

    Returns
    -------
    FreeRobotMargin

    Examples
    --------
    >>> from analytic import Polygon
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> fm = free_robot_margin(square, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)])
    >>> fm.status.value, fm.margin > 0
    ('captured', True)
    """
    tol, budget = check_tolerance(tolerance, budget)
    ev = evaluator_of(evaluator)
    scene = Scene.build(polygon, robots, radius, obstacles)
    k = len(scene.robots)
    i = int(free) % k
    verdict = verify_scene(scene, tol, budget, evaluator=ev, shorten=True, deepen=True)  # verify_cage's verdict
    spent = verdict.evaluations
    if verdict.status == CageStatus.ESCAPES:
        assert verdict.path is not None
        return FreeRobotMargin(verdict, _escape_margin(scene, verdict.path, i), spent)
    if verdict.status != CageStatus.CAPTURED:
        return FreeRobotMargin(verdict, 0.0, spent)
    # binary search over the ladder (a larger erosion proves less): at most ⌈log2(len + 1)⌉ runs
    steps = sorted(float(f) for f in ladder)
    lo, hi = 0, len(steps)  # steps[:lo] known to prove capture (the largest kept), steps[hi:] unknown or failing
    best = 0.0
    while lo < hi:
        mid = (lo + hi) // 2
        eta = steps[mid] * scene.D
        extra = np.zeros(k)
        extra[i] = eta
        v = verify_scene(scene, max(tol, 2.0 * eta / scene.D), budget, extra=extra, evaluator=ev)
        spent += v.evaluations
        if v.status == CageStatus.CAPTURED:
            best, lo = eta, mid + 1
        else:
            hi = mid
    return FreeRobotMargin(verdict, best, spent)


def _escape_margin(scene: Scene, path: NDArray[np.float64], i: int) -> float:
    """Distance robot ``i`` can move and the escape path still clears it and still ends hull-disjoint."""
    poses = np.asarray(path, dtype=float)
    parts = shapely.polygons(scene.part.placed_many(poses))
    step = scene.part.max_step(poses)
    p = scene.robots[i]
    along = float(np.min(shapely.distance(parts, shapely.Point(float(p[0]), float(p[1]))))) - scene.radius - 0.5 * step
    final = shapely.MultiPoint(scene.part.placed_many(poses[-1:])[0]).convex_hull
    pts = np.vstack([scene.robots] + [np.asarray(o, dtype=float) for o in scene.obstacles])
    hull_gap = float(shapely.distance(final, shapely.MultiPoint(pts).convex_hull)) - scene.radius
    m = min(along, hull_gap)
    return m if math.isfinite(m) and m > 0 else 0.0
