"""Planning a validation campaign and running one of its trials.

A campaign is fixed before any physics runs: a stratified, seeded sample of
positions of the third robot ``c``; the analytic verdict of each (``classify``,
the margin to the capture region, the escape certificate or the orientation
bounds); and a task list — ``K`` random-shaking trials per point plus one
certificate replay per uncaptured point — each task with its own seed from
:func:`cagesim.validation.backends.trial_seed`. :func:`run_task_recorded` is the worker
function the backends map over the tasks; it depends on nothing but its arguments, so any
backend and worker count produce the same results.

Samples are drawn by :func:`cagesim.validation.sampling.design_sample`: a
declared uniform share over the domain, the rest in margin bands around the
refined boundary of X (both sides). Theory-free trials use the campaign's
shaker (:data:`cagesim.physics.shakers_theory_free.DEFAULT_SHAKER` unless
``shaker`` says otherwise); with ``stress`` on, every captured sample within
:data:`STRESS_MARGIN` · D of ∂X gets ``stress_trials`` extra trials of
``stress_factor`` × ``max_time`` with the strongest shaker.

Seed streams (``trial_seed(seed, stream, ...)``): 0 — the uniform sample of
``c``; 3 — the band samples; 1 — theory-free trial ``(point, repeat)``; 2 —
certificate replay ``(point, 0)``; 4 — stress trial ``(point, repeat)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from analytic import TOL, Polygon
from analytic.capture import CaptureProblem, Motion, PointCode, classify
from analytic.escape import escape_motion, orientation_bounds
from analytic.region import CaptureRegion, capture_region
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.shakers_theory_free import DEFAULT_SHAKER, SHAKERS, STRONGEST_SHAKER, make_shaker
from cagesim.physics.trial import run_trial
from cagesim.physics.world import PhysicsSettings, build_world
from cagesim.scenario import Scenario, ScenarioError
from cagesim.validation.backends import trial_seed
from cagesim.validation.report import CampaignInfo, EscapeKind, SamplePoint, TrialKind
from cagesim.validation.sampling import DEFAULT_UNIFORM_SHARE, design_sample, stratified_sample

__all__ = [
    "CampaignSettings",
    "TrialContext",
    "TrialTask",
    "Plan",
    "stratified_sample",
    "sampling_domain",
    "plan_campaign",
    "angle_tolerances",
    "shaker_for",
    "run_task",
    "run_task_recorded",
    "StepRecorder",
    "make_world",
]

#: Border added around X0 when the scenario gives no ``[sampling] bounds``, as a fraction of D.
DEFAULT_DOMAIN_MARGIN = 0.15
#: Captured samples closer than this fraction of D to ∂X get the stress trials (``stress`` on).
STRESS_MARGIN = 0.02


@dataclass(frozen=True)
class CampaignSettings:
    """What to run (defaults come from the scenario's ``[validation]`` / ``[sampling]``).

    Attributes
    ----------
    samples : int
        Positions of ``c`` drawn (skipped ones included).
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

    @classmethod
    def from_scenario(cls, scenario: Scenario, **overrides: Any) -> "CampaignSettings":
        """Defaults, then the scenario's ``[sampling]``/``[validation]`` keys, then non-None ``overrides``."""
        v = dict(scenario.validation)
        values: dict[str, Any] = {}
        if "samples" in scenario.sampling:
            values["samples"] = scenario.sampling["samples"]
        for key in ("trials", "seed", "max_time", "resolution", "shaker", "stress"):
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
        return s


@dataclass(frozen=True)
class TrialContext:
    """Everything a worker needs besides the task (shipped once per worker).

    Attributes
    ----------
    polygon : Polygon
    a, b : (2,) tuple
        Robots a and b as the physics places them.
    radius : float
        Robot radius the physics uses (the scenario's, or the documented floor).
    settings : PhysicsSettings
    """

    polygon: Polygon
    a: tuple[float, float]
    b: tuple[float, float]
    radius: float
    settings: PhysicsSettings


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
    kind : str
        :class:`TrialKind` value.
    repeat : int
    seed : int
    max_time : float
        Simulated seconds (certificate replays get the time their plan needs).
    poses : (k, 3) float array or None
        Certificate poses (certificate replays only).
    translation : (2,) float array or None
        Certificate escape direction (certificate replays only).
    path : (h, 2) float array or None
        Certificate translation waypoints (certificate replays only).
    captured : bool
        The analytic verdict of ``c``.
    theta_low, theta_high : float
        Orientation bounds widened by the tolerance (captured points), for
        deciding whether the trial is a finding.
    """

    trial_id: int
    point: int
    c: tuple[float, float]
    kind: str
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

    def is_finding(self, result: Any) -> bool:
        """Would this result be reported (contradiction, failed certificate, orientation violation)?"""
        outcome = str(getattr(result.outcome, "value", result.outcome))
        if outcome == "invalid":
            return False
        if self.kind == TrialKind.CERTIFICATE.value:
            return outcome != "escaped"
        if not self.captured:
            return False
        return outcome == "escaped" or result.theta_min < self.theta_low or result.theta_max > self.theta_high


#: Steps between recorded poses of a finding's trajectory.
FINDING_LOG_EVERY = 10


@dataclass(frozen=True)
class Plan:
    """A campaign fixed before any physics runs."""

    info: CampaignInfo
    settings: CampaignSettings
    problem: CaptureProblem
    region: CaptureRegion
    points: tuple[SamplePoint, ...]
    tasks: tuple[TrialTask, ...]
    context: TrialContext


def sampling_domain(scenario: Scenario, problem: CaptureProblem, region: CaptureRegion) -> tuple[float, float, float, float]:
    """The box ``c`` is sampled from: ``[sampling] bounds``, else X0's box plus a border.

    The border is ``[sampling] margin`` (fraction of D, default
    :data:`DEFAULT_DOMAIN_MARGIN`). When X0 is empty the grown polygon's box is used.
    """
    if "bounds" in scenario.sampling:
        return tuple(float(v) for v in scenario.sampling["bounds"])  # type: ignore[return-value]
    D = problem.polygon.diameter
    border = float(scenario.sampling.get("margin", DEFAULT_DOMAIN_MARGIN)) * D
    x0 = region.x0
    if x0 is None or x0.is_empty:
        box = problem.grown.bounds
    else:
        box = x0.bounds
    return (box[0] - border, box[1] - border, box[2] + border, box[3] + border)


def make_world(context: TrialContext, c: tuple[float, float]) -> Any:
    """A fresh world with robots a, b, c at the context's radius."""
    robots = np.array([context.a, context.b, c], dtype=float)
    return build_world(context.polygon, robots, context.radius, context.settings)


def _escape_kind(code: int, certificate: Any) -> str:
    if code == PointCode.TRANSLATION or certificate is None:
        return EscapeKind.TRANSLATION.value
    name = str(getattr(certificate.kind, "name", certificate.kind)).lower()
    for kind in (EscapeKind.AB, EscapeKind.AC, EscapeKind.BC):
        if name.endswith(kind.value):
            return kind.value
    return EscapeKind.TRANSLATION.value


def angle_tolerances(problem: CaptureProblem, points: np.ndarray, phi: np.ndarray, psi: np.ndarray, delta: float) -> np.ndarray:
    """Radians by which a penetration of ``delta`` can widen ``[φ, ψ]`` at each captured ``c``.

    Measured on the analytic side, not guessed: ``classify`` at ``c`` moved by
    ``delta`` in eight directions (a robot penetrated by ``delta`` acts like one
    moved away by ``delta``) gives the sensitivity of φ and ψ to a contact's
    depth; the largest change, times 3 (each of the three contacts may
    penetrate), plus ``TOL.angle``. ``inf`` when a moved ``c`` no longer blocks
    both rotations (``c`` within ``delta`` of a region boundary): such points are
    not checked. ``0`` for full turns (nothing to violate).

    Parameters
    ----------
    points : (m, 2) float
    phi, psi : (m,) float
        Orientation bounds (``-inf``/``inf`` for full turns).
    delta : float
        Penetration bound of the physics (length).

    Returns
    -------
    (m,) float
    """
    m = len(points)
    out = np.zeros(m)
    bounded = np.isfinite(phi) & np.isfinite(psi)
    idx = np.flatnonzero(bounded)
    if len(idx) == 0:
        return out
    t = np.arange(8) * (math.pi / 4)
    shifts = delta * np.c_[np.cos(t), np.sin(t)]
    moved = (points[idx, None, :] + shifts[None, :, :]).reshape(-1, 2)
    cls = classify(problem, moved)
    blocked = (np.asarray(cls.captured) & (np.asarray(cls.ccw) == Motion.BLOCKED) & (np.asarray(cls.cw) == Motion.BLOCKED)).reshape(-1, 8)
    d_phi = np.abs(np.asarray(cls.cw_angle).reshape(-1, 8) - phi[idx, None])
    d_psi = np.abs(np.asarray(cls.ccw_angle).reshape(-1, 8) - psi[idx, None])
    worst = np.where(blocked, np.maximum(d_phi, d_psi), np.inf).max(axis=1)
    out[idx] = 3.0 * worst + TOL.angle
    return out


def plan_campaign(scenario: Scenario, settings: CampaignSettings) -> Plan:
    """Sample ``c``, classify every sample analytically, and list the trials.

    The analytic problem is built from the robots *as the physics places them*
    (radius possibly raised to the physics floor), so both sides judge the same
    configuration.

    Raises
    ------
    ScenarioError
        The scenario has no robots a/b, or has extra robots (the theory is for
        three robots).
    GeometryError
        From ``CaptureProblem`` (non-convex polygon, robots not touching, ...).
    """
    a, b = scenario.require_capture()
    if scenario.others:
        raise ScenarioError(scenario.path, "robots.others", "validation compares with the three-robot theory; remove the extra robots")
    polygon = scenario.polygon
    phys = PhysicsSettings.derive(polygon, scenario.radius, **dict(scenario.physics))
    # robots touching at the scenario radius are pushed out to touch at the physics radius
    probe = build_world(polygon, np.array([a, b], dtype=float), scenario.radius, phys)
    radius = float(probe.radius)
    pa, pb = (tuple(float(v) for v in probe.robots[i]) for i in (0, 1))
    problem = CaptureProblem(polygon, np.array(pa), np.array(pb), radius=radius)
    region = capture_region(problem, settings.resolution)
    domain = sampling_domain(scenario, problem, region)
    D = polygon.diameter

    geom = region.polygons()
    # band samples avoid where a sample is invalid: P ⊕ disc(r) and the discs about a, b (the skip rule below)
    excluded = shapely.union_all([problem.grown.to_shapely(), shapely.Point(pa).buffer(2 * radius), shapely.Point(pb).buffer(2 * radius)])
    pts, design = design_sample(settings.samples, settings.seed, domain, geom, excluded, D, uniform_share=float(settings.uniform_share))
    cls = classify(problem, pts)
    codes = np.asarray(cls.code)
    captured = np.asarray(cls.captured, dtype=bool)
    if geom is None or geom.is_empty:
        margins = np.full(len(pts), math.inf)
    else:
        margins = shapely.distance(geom.boundary, shapely.points(pts))
    delta = float(phys.penetration_bound)

    robots = np.array([pa, pb])
    near_robot = np.min(np.linalg.norm(pts[:, None, :] - robots[None, :, :], axis=2), axis=1) < 2 * radius
    phi = np.full(len(pts), math.nan)
    psi = np.full(len(pts), math.nan)
    for ic in np.flatnonzero(captured):
        bounds = orientation_bounds(problem, pts[ic])
        if bounds is not None:
            phi[ic], psi[ic] = bounds
    tol = np.full(len(pts), math.inf)
    ok = captured & ~np.isnan(phi) & ~np.isnan(psi)
    tol[ok] = angle_tolerances(problem, pts[ok], phi[ok], psi[ok], delta)

    points: list[SamplePoint] = []
    tasks: list[TrialTask] = []
    skipped_polygon = skipped_robot = 0
    for i, c in enumerate(pts):
        if codes[i] == PointCode.INVALID:
            if near_robot[i]:
                skipped_robot += 1
            else:
                skipped_polygon += 1
            continue
        ct = (float(c[0]), float(c[1]))
        cert = None
        if captured[i]:
            point = SamplePoint(i, ct, True, None, float(margins[i]), float(phi[i]), float(psi[i]), float(tol[i]))
        else:
            cert = escape_motion(problem, c)
            point = SamplePoint(i, ct, False, _escape_kind(int(codes[i]), cert), float(margins[i]))
        points.append(point)
        lo, hi = point.phi - point.angle_tolerance, point.psi + point.angle_tolerance
        if not point.captured or math.isnan(lo) or math.isnan(hi):
            lo, hi = -math.inf, math.inf
        for j in range(settings.trials):
            tasks.append(
                TrialTask(
                    len(tasks), i, ct, TrialKind.RANDOM.value, j, trial_seed(settings.seed, 1, i, j), settings.max_time,
                    captured=bool(captured[i]), theta_low=lo, theta_high=hi, shaker=settings.shaker,
                )
            )
        if settings.stress and point.captured and point.margin < STRESS_MARGIN * D:
            for j in range(settings.stress_trials):
                tasks.append(
                    TrialTask(
                        len(tasks), i, ct, TrialKind.STRESS.value, j, trial_seed(settings.seed, 4, i, j),
                        settings.max_time * settings.stress_factor,
                        captured=True, theta_low=lo, theta_high=hi, shaker=STRONGEST_SHAKER,
                    )
                )
        if cert is not None:
            poses = np.asarray(cert.poses, dtype=float).reshape(-1, 3)
            direction = np.asarray(cert.translation, dtype=float)
            path = np.asarray(cert.path, dtype=float).reshape(-1, 2)
            need = AdversarialShaker(poses, direction, path).planned_duration(polygon, phys)
            tasks.append(
                TrialTask(
                    len(tasks), i, ct, TrialKind.CERTIFICATE.value, 0, trial_seed(settings.seed, 2, i, 0),
                    max(settings.max_time, need), poses, direction, path,
                )
            )
    info = CampaignInfo(
        scenario=scenario.name,
        samples=settings.samples,
        trials=settings.trials,
        seed=settings.seed,
        max_time=settings.max_time,
        domain=tuple(float(v) for v in domain),  # type: ignore[arg-type]
        diameter=float(D),
        radius=radius,
        skipped_polygon=skipped_polygon,
        skipped_robot=skipped_robot,
        tasks=len(tasks),
        shaker=settings.shaker,
        sampling=design.to_dict(),
        stress=(
            {"margin": STRESS_MARGIN, "trials": settings.stress_trials, "max_time": settings.max_time * settings.stress_factor, "shaker": STRONGEST_SHAKER}
            if settings.stress else None
        ),
    )
    context = TrialContext(polygon, pa, pb, radius, phys)  # type: ignore[arg-type]
    return Plan(info, settings, problem, region, tuple(points), tuple(tasks), context)


def shaker_for(task: TrialTask) -> Any:
    """The shaker a task asks for."""
    if task.kind == TrialKind.CERTIFICATE.value:
        assert task.poses is not None and task.translation is not None
        return AdversarialShaker(task.poses, task.translation, task.path)
    return make_shaker(task.shaker)


class StepRecorder:
    """A ``TrialLogger`` that keeps the logged steps in memory (workers have no log file)."""

    def __init__(self) -> None:
        self.steps: list[tuple[float, tuple[float, float, float], tuple[float, float, float], float, float]] = []

    def begin_trial(self, trial_id: int, seed: int, world: Any, shaker: Any, info: Any) -> None:
        self.steps = []

    def step(self, t: float, pose: Any, wrench: Any, penetration: float, kinetic_energy: float) -> None:
        self.steps.append((float(t), tuple(pose), tuple(wrench), float(penetration), float(kinetic_energy)))

    def end_trial(self, result: Any) -> None:
        pass


def run_task(context: TrialContext, task: TrialTask) -> dict[str, Any]:
    """Run one trial; returns ``TrialResult.to_dict()``."""
    return run_task_recorded(context, task)[0]


def run_task_recorded(context: TrialContext, task: TrialTask, keep_steps: bool | None = None) -> tuple[dict[str, Any], list[Any] | None]:
    """The worker function: ``(TrialResult.to_dict(), steps)``.

    ``steps`` is the trajectory (every :data:`FINDING_LOG_EVERY` steps, the
    ``TrialLogger.step`` arguments) when the trial is a finding
    (:meth:`TrialTask.is_finding`) or ``keep_steps`` is true, else ``None``;
    recording does not change the trial.
    """
    world = make_world(context, task.c)
    recorder = StepRecorder()
    result = run_trial(world, shaker_for(task), task.seed, task.max_time, logger=recorder, trial_id=task.trial_id, log_every=FINDING_LOG_EVERY)
    keep = task.is_finding(result) if keep_steps is None else keep_steps
    return result.to_dict(), (recorder.steps if keep else None)
