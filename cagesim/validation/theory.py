"""Which theory a validation campaign checks, and the general-cage verdict of one sample.

Two theories predict a sample (a placement of the *free* robot, the others fixed):

* :attr:`Theory.ERICKSON` — Erickson et al.'s capture region (:func:`analytic.classify`):
  a convex part, robots ``a`` and ``b`` touching it, ``c`` free, nothing else;
* :attr:`Theory.CAGE` — :func:`analytic.verify_cage` for any simple part and any number of
  robots (:func:`analytic.free_robot_margin`: the verdict and its certified margin). It may
  be ``undecided`` at its tolerance; such samples are reported apart, never as agreement.

``auto`` (the default) picks Erickson where it applies and the general verifier otherwise;
the campaign's header and report say which ran.

The worker :func:`cage_sample` depends only on its arguments, so the analytic side of a
campaign runs on any backend (in-process, pool, Ray) with the same results.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from functools import cached_property
from typing import Any

import numpy as np

from analytic import GeometryError, Polygon, free_robot_margin
from analytic.cage import Part
from analytic.capture import CaptureProblem
from cagesim.scenario import Scenario

__all__ = ["free_robot", "Theory", "THEORY_CHOICES", "CageContext", "CageSample", "cage_sample", "erickson_reason"]


class Theory(StrEnum):
    """The analytic side of a campaign."""

    ERICKSON = "erickson"  # analytic.classify: convex part, a and b touching, c free
    CAGE = "verify_cage"  # analytic.verify_cage: any simple part, any robots
    CLEARANCE = "clearance"  # analytic.escape_clearance: the quality numbers (cagesim.validation.clearance)
    ENERGY = "energy"  # analytic.escape_energy under a field (cagesim.validation.energy_campaign)


#: Values of ``--theory`` / ``[validation] theory`` (``energy``: ``validate(theory="energy")``, the
#: energy campaign of :mod:`cagesim.validation.energy_campaign` through :func:`cagesim.validation.run.validate`).
THEORY_CHOICES = ("auto", "erickson", "cage", "clearance", "energy")


def free_robot(scenario: Scenario, name: str) -> tuple[str, tuple[str, ...]]:
    """The free robot's name and the fixed robots' names, in scenario order.

    ``c`` may be absent from the scenario: it is then one more robot and every given robot is
    fixed (the usual capture problem, robots ``a`` and ``b`` only).

    Raises
    ------
    ScenarioError
        ``name`` is neither a robot of the scenario nor ``c``.
    """
    names = scenario.robot_names
    if name == "c" and "c" not in names:
        return "c", tuple(names)
    i = scenario.robot_index(name)
    return names[i], tuple(n for j, n in enumerate(names) if j != i)


def erickson_reason(polygon: Polygon, names: list[str], free: str, a: Any, b: Any, radius: float) -> str:
    """Why Erickson's theory does not apply ('' when it does): the free robot must be ``c``,
    the only others ``a`` and ``b``, touching the convex part."""
    if free != "c":
        return f"the free robot is {free}, not c"
    if sorted(names) != ["a", "b", "c"]:
        extra = [n for n in names if n not in ("a", "b", "c")]
        missing = [n for n in ("a", "b", "c") if n not in names]
        return f"robots {', '.join(extra)} beyond a, b, c" if extra else f"no robot {', '.join(missing)}"
    try:
        CaptureProblem(polygon, np.asarray(a, dtype=float), np.asarray(b, dtype=float), radius=radius)
    except GeometryError as exc:
        return str(exc)
    return ""


@dataclass(frozen=True)
class CageContext:
    """What the general-cage worker needs besides the sample (shipped once per worker).

    Attributes
    ----------
    polygon : Polygon
    fixed : tuple of (2,) tuples
        The fixed robots as the physics places them.
    radius : float
        The physics radius (every robot, the free one too).
    tolerance : float
        :func:`analytic.verify_cage` tolerance (fraction of D).
    budget : int
        Its budget of slice evaluations.
    """

    polygon: Polygon
    fixed: tuple[tuple[float, float], ...]
    radius: float
    tolerance: float
    budget: int

    @cached_property
    def part(self) -> Part:
        """The part at the physics radius, built once per worker (it pickles to polygon and radius
        only, so each worker builds its own shape caches and shares them over its samples)."""
        return Part(self.polygon, self.radius)


@dataclass(frozen=True)
class CageSample:
    """The general-cage verdict of one placement of the free robot (picklable, plain values).

    Attributes
    ----------
    status : str
        ``captured``, ``escapes`` or ``undecided`` (:class:`analytic.CageStatus`).
    margin : float
        Certified margin (length): the free robot may move this far and keep the verdict.
    gap : float
        ``undecided``: the gap left (length); else 0.
    evaluations : int
        Slice evaluations spent.
    path : (p, 3) float array or None
        ``escapes``: the escape path of poses (x, y, θ) of the centroid.
    """

    status: str
    margin: float
    gap: float
    evaluations: int
    path: np.ndarray | None


def cage_sample(context: CageContext, c: tuple[float, float]) -> CageSample:
    """The worker: :func:`analytic.free_robot_margin` with the free robot at ``c`` (last)."""
    robots = np.vstack([np.asarray(context.fixed, dtype=float).reshape(-1, 2), np.asarray(c, dtype=float)[None, :]])
    fm = free_robot_margin(context.part, robots, free=-1, tolerance=context.tolerance, budget=context.budget)
    v = fm.verdict
    path = None if v.path is None else np.asarray(v.path, dtype=float)
    return CageSample(str(v.status.value), float(fm.margin), float(v.gap), int(fm.evaluations), path)
