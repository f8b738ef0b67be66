"""The pieces of a validation campaign that every theory shares: settings, tasks and plans.

A campaign is fixed before any physics runs (:func:`cagesim.validation.campaign.plan_campaign`):
sampled placements of the free robot (:class:`~cagesim.validation.report.SamplePoint`), the
analytic verdict of each, and a task list (:class:`TrialTask`) — theory-free shaking trials,
stress trials near the verdict's boundary, and one replay per escaping sample of the analytic
escape (Erickson's certificate or the general verifier's path) — each task with its own seed.
:class:`TrialContext` is what every worker needs besides its task.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from analytic import Polygon
from analytic.capture import CaptureProblem
from analytic.region import CaptureRegion
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.shakers_theory_free import DEFAULT_SHAKER, SHAKERS, STRONGEST_SHAKER
from cagesim.physics.world import PhysicsSettings, build_world
from cagesim.scenario import Scenario, ScenarioError
from cagesim.validation.backends import trial_seed
from cagesim.validation.report import CampaignInfo, SamplePoint, TrialKind
from cagesim.validation.sampling import DEFAULT_UNIFORM_SHARE
from cagesim.validation.theory import THEORY_CHOICES, Theory

__all__ = [
    "DEFAULT_DOMAIN_MARGIN",
    "STRESS_MARGIN",
    "FINDING_LOG_EVERY",
    "CampaignSettings",
    "TrialContext",
    "TrialTask",
    "Plan",
    "make_world",
    "task_world",
    "tasks_for_point",
    "stress_info",
    "campaign_info",
]

#: Border added around X0 (Erickson) or the part and fixed robots (general verifier) when the
#: scenario gives no ``[sampling] bounds``, as a fraction of D.
DEFAULT_DOMAIN_MARGIN = 0.15
#: Captured samples closer than this fraction of D to the verdict's boundary get the stress trials (``stress`` on).
STRESS_MARGIN = 0.02


@dataclass(frozen=True)
class CampaignSettings:
    """What to run (defaults come from the scenario's ``[validation]`` / ``[sampling]``).

    Attributes
    ----------
    samples : int
        Placements of the free robot drawn (skipped ones included).
    trials : int
        Theory-free shaking trials per valid point (K; default 1: one long trial finds
        more escapes than two of half its length, measured in ``benchmarks/bench_power.py``).
    seed : int
        Run seed; every other seed derives from it.
    max_time : float
        Simulated time units T per theory-free trial (default 6).
    resolution : int
        Raster resolution of the analytic capture region (its refined boundary
        gives the margins).
    shaker : str
        Name of the theory-free shaker (:data:`cagesim.physics.shakers_theory_free.SHAKERS`).
    uniform_share : float
        Declared share of samples drawn uniformly over the domain; the rest go to
        margin bands around ∂X (:mod:`cagesim.validation.sampling`). 1.0: uniform only.
    stress : bool
        Give captured samples within :data:`STRESS_MARGIN` · D of ∂X extra trials.
    stress_trials : int
        Extra trials per such sample (default 1: with the default single trial, twice the trials).
    stress_factor : float
        Their length as a multiple of ``max_time`` (default 2).
    free : str
        The sampled robot's name (``a``, ``b``, ``c`` or ``others.K``; default ``c``); the
        others stay where the scenario puts them.
    theory : str
        ``auto`` (Erickson's capture region where it applies, else the general verifier),
        ``erickson`` or ``cage`` (:mod:`cagesim.validation.theory`).
    tolerance : float
        :func:`analytic.verify_cage` tolerance, fraction of D (general verifier only).
    """

    samples: int = 400
    trials: int = 1
    seed: int = 0
    max_time: float = 6.0
    resolution: int = 192
    shaker: str = DEFAULT_SHAKER
    uniform_share: float = DEFAULT_UNIFORM_SHARE
    stress: bool = False
    stress_trials: int = 1
    stress_factor: float = 2.0
    free: str = "c"
    theory: str = "auto"
    tolerance: float = 0.01

    @classmethod
    def from_scenario(cls, scenario: Scenario, **overrides: Any) -> "CampaignSettings":
        """Defaults, then the scenario's ``[sampling]``/``[validation]`` keys, then non-None ``overrides``."""
        v = dict(scenario.validation)
        values: dict[str, Any] = {}
        if "samples" in scenario.sampling:
            values["samples"] = scenario.sampling["samples"]
        for key in ("trials", "seed", "max_time", "resolution", "shaker", "stress", "free", "theory", "tolerance"):
            if key in v:
                values[key] = v[key]
        if "uniform_share" in scenario.sampling:
            values["uniform_share"] = scenario.sampling["uniform_share"]
        values.update({k: val for k, val in overrides.items() if val is not None})
        s = cls(**values)
        for name in ("samples", "trials", "resolution"):
            if int(getattr(s, name)) < 1:
                raise ScenarioError(scenario.path, f"validation.{name}", f"expected a positive integer, got {getattr(s, name)}")
        if not (s.max_time > 0 and math.isfinite(s.max_time)):
            raise ScenarioError(scenario.path, "validation.max_time", f"expected a number > 0, got {s.max_time}")
        if s.seed < 0:
            raise ScenarioError(scenario.path, "validation.seed", f"expected an integer >= 0, got {s.seed}")
        if not 0.0 <= float(s.uniform_share) <= 1.0:
            raise ScenarioError(scenario.path, "sampling.uniform_share", f"expected a number in [0, 1], got {s.uniform_share}")
        if s.shaker not in SHAKERS:
            raise ScenarioError(scenario.path, "validation.shaker", f"unknown shaker {s.shaker!r}; choose from {', '.join(SHAKERS)}")
        if int(s.stress_trials) < 1 or not (s.stress_factor > 0 and math.isfinite(s.stress_factor)):
            raise ScenarioError(scenario.path, "validation.stress", f"need stress_trials >= 1 and stress_factor > 0, got {s.stress_trials}, {s.stress_factor}")
        if s.theory not in THEORY_CHOICES:
            raise ScenarioError(scenario.path, "validation.theory", f"unknown theory {s.theory!r}; choose from {', '.join(THEORY_CHOICES)}")
        if not (0 < float(s.tolerance) < 1):
            raise ScenarioError(scenario.path, "validation.tolerance", f"expected a fraction of D in (0, 1), got {s.tolerance}")
        return s


@dataclass(frozen=True)
class TrialContext:
    """Everything a worker needs besides the task (shipped once per worker).

    Attributes
    ----------
    polygon : Polygon
    fixed : tuple of (2,) tuples
        The fixed robots as the physics places them (``a``, ``b`` for Erickson's theory).
    radius : float
        Robot radius the physics uses (the scenario's, or the documented floor).
    settings : PhysicsSettings
    labels : tuple of str
        Names of the fixed robots, then the free robot's.
    """

    polygon: Polygon
    fixed: tuple[tuple[float, float], ...]
    radius: float
    settings: PhysicsSettings
    labels: tuple[str, ...] = ("a", "b", "c")

    @property
    def free_label(self) -> str:
        return self.labels[-1]

    def robots_with(self, c: Any) -> np.ndarray:
        """(k + 1, 2) float: the fixed robots, then the free one at ``c``."""
        return np.vstack([np.asarray(self.fixed, dtype=float).reshape(-1, 2), np.asarray(c, dtype=float).reshape(1, 2)])


@dataclass(frozen=True)
class TrialTask:
    """One physics trial of the campaign.

    Attributes
    ----------
    trial_id : int
        Index in the task list (the log's order).
    point : int
        Index of the sample point.
    c : (2,) tuple
        The free robot's placement.
    kind : str
        :class:`TrialKind` (``certificate``: the replay of the analytic escape — Erickson's
        certificate or the general verifier's path).
    repeat : int
    seed : int
    max_time : float
        Simulated seconds (certificate replays get the time their plan needs).
    poses : (k, 3) float array or None
        Poses the replay follows (replays only).
    translation : (2,) float array or None
        Its final escape direction (replays only).
    path : (h, 2) float array or None
        Certificate translation waypoints (Erickson's replays; empty for the verifier's paths).
    captured : bool
        The analytic verdict of ``c`` (False for undecided samples).
    theta_low, theta_high : float
        Orientation bounds widened by the tolerance (captured points), for
        deciding whether the trial is a finding.
    shaker : str
        The theory-free shaker's name (shaking and stress trials).
    radius : float or None
        The robots' radius in this trial when it differs from the context's (the clearance
        theory's replay with every robot grown by ``lower · (1 − δ)``); ``None``: the context's.
    field : (2,) float or None
        Constant field (length / T²) of this trial's world (energy trials); ``None``: no field.
    energy_budget : float or None
        ``E_inject`` per unit mass of an energy-budgeted trial (:func:`cagesim.physics.trial.run_trial`).
    plan_budget : float or None
        The budget the replay of an energy path is paced for (:meth:`AdversarialShaker.from_pose_path`).
    level : int
        Index of the energy level (energy theory), else -1.
    keep_steps : bool
        Record the trajectory whatever the outcome (energy trials: the log carries every one).
    """

    trial_id: int
    point: int
    c: tuple[float, float]
    kind: TrialKind
    repeat: int
    seed: int
    max_time: float
    poses: np.ndarray | None = None
    translation: np.ndarray | None = None
    path: np.ndarray | None = None
    captured: bool = False
    theta_low: float = -math.inf
    theta_high: float = math.inf
    shaker: str = "random"
    radius: float | None = None
    field: tuple[float, float] | None = None
    energy_budget: float | None = None
    plan_budget: float | None = None
    level: int = -1
    keep_steps: bool = False

    def is_finding(self, result: Any) -> bool:
        """Would this result be reported (contradiction, failed certificate, orientation violation)?"""
        outcome = str(getattr(result.outcome, "value", result.outcome))
        if outcome == "invalid":
            return False
        if self.kind is TrialKind.CERTIFICATE:
            return outcome != "escaped"
        if not self.captured:
            return False
        return outcome == "escaped" or result.theta_min < self.theta_low or result.theta_max > self.theta_high


#: Steps between recorded poses of a finding's trajectory.
FINDING_LOG_EVERY = 10


@dataclass(frozen=True)
class Plan:
    """A campaign fixed before any physics runs.

    ``problem`` and ``region`` are Erickson's capture problem and region (``None`` when the
    general verifier is the theory, :attr:`theory`). ``extra`` holds what a theory plug-in keeps
    beside the points (the clearance theory's labels and their cost), else ``None``.
    """

    info: CampaignInfo
    settings: CampaignSettings
    problem: CaptureProblem | None
    region: CaptureRegion | None
    points: tuple[SamplePoint, ...]
    tasks: tuple[TrialTask, ...]
    context: TrialContext
    theory: Theory = Theory.ERICKSON
    extra: Any = None

def make_world(context: TrialContext, c: tuple[float, float], radius: float | None = None, field: Any = None) -> Any:
    """A fresh world with the fixed robots and the free one at ``c``, at the context's radius
    (or ``radius``), under ``field`` (default none)."""
    r = context.radius if radius is None else float(radius)
    settings = context.settings
    if radius is not None and r != settings.radius:  # grown robots: the same physics, discs of radius r
        settings = replace(settings, radius=r)
    if field is None:
        return build_world(context.polygon, context.robots_with(c), r, settings)
    return build_world(context.polygon, context.robots_with(c), r, settings, field=field)


def task_world(context: TrialContext, task: "TrialTask") -> Any:
    """The world of one task: its placement, its radius and its field."""
    return make_world(context, task.c, task.radius, task.field)


def tasks_for_point(
    point: SamplePoint, replay: AdversarialShaker | None, settings: CampaignSettings, phys: PhysicsSettings, polygon: Polygon, first_id: int
) -> list[TrialTask]:
    """The trials of one point: K theory-free shaking trials, the stress trials (captured, near
    the boundary), then the replay of the analytic escape (``replay``: escaping points)."""
    i, ct = point.index, point.c
    lo, hi = point.phi - point.angle_tolerance, point.psi + point.angle_tolerance
    if not point.captured or math.isnan(lo) or math.isnan(hi):
        lo, hi = -math.inf, math.inf
    tasks = [
        TrialTask(
            first_id + j, i, ct, TrialKind.RANDOM, j, trial_seed(settings.seed, 1, i, j), settings.max_time,
            captured=point.captured, theta_low=lo, theta_high=hi, shaker=settings.shaker,
        )
        for j in range(settings.trials)
    ]
    if settings.stress and point.captured and point.margin < STRESS_MARGIN * polygon.diameter:
        tasks += [
            TrialTask(
                first_id + len(tasks) + j, i, ct, TrialKind.STRESS, j, trial_seed(settings.seed, 4, i, j),
                settings.max_time * settings.stress_factor,
                captured=True, theta_low=lo, theta_high=hi, shaker=STRONGEST_SHAKER,
            )
            for j in range(settings.stress_trials)
        ]
    if replay is not None:
        need = replay.planned_duration(polygon, phys)
        tasks.append(
            TrialTask(
                first_id + len(tasks), i, ct, TrialKind.CERTIFICATE, 0, trial_seed(settings.seed, 2, i, 0),
                max(settings.max_time, need), replay.poses, replay.translation, replay.path,
            )
        )
    return tasks


def stress_info(settings: CampaignSettings) -> dict[str, Any] | None:
    """The campaign header's ``stress`` entry (None: off)."""
    if not settings.stress:
        return None
    return {"margin": STRESS_MARGIN, "trials": settings.stress_trials, "max_time": settings.max_time * settings.stress_factor, "shaker": STRONGEST_SHAKER}


def campaign_info(
    scenario: Scenario,
    settings: CampaignSettings,
    domain: Any,
    radius: float,
    skipped: tuple[int, int],
    tasks: int,
    sampling: dict[str, Any],
    **theory: Any,
) -> CampaignInfo:
    """The :class:`CampaignInfo` of a plan: what the settings asked for, the domain, the
    physics radius, ``skipped = (inside P ⊕ disc(r), on a robot)``, the task count and the
    sampling design; ``theory`` sets ``theory``, ``free``, ``labels``, ``theory_note``."""
    return CampaignInfo(
        scenario=scenario.name,
        samples=settings.samples,
        trials=settings.trials,
        seed=settings.seed,
        max_time=settings.max_time,
        domain=tuple(float(v) for v in domain),  # type: ignore[arg-type]
        diameter=float(scenario.polygon.diameter),
        radius=float(radius),
        skipped_polygon=int(skipped[0]),
        skipped_robot=int(skipped[1]),
        tasks=int(tasks),
        shaker=settings.shaker,
        sampling=sampling,
        stress=stress_info(settings),
        **theory,
    )
