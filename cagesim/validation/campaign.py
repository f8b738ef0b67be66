"""Planning a validation campaign and running one of its trials.

A campaign is fixed before any physics runs: a stratified, seeded sample of placements of
the free robot (``c`` unless ``free`` says otherwise); the analytic verdict of each; and a
task list — ``K`` theory-free shaking trials per point plus one replay of the analytic escape
per escaping point — each task with its own seed from
:func:`cagesim.validation.backends.trial_seed`. :func:`run_task_recorded` is the worker
function the backends map over the tasks; it depends on nothing but its arguments, so any
backend and worker count produce the same results.

The theory (:mod:`cagesim.validation.theory`) is Erickson et al.'s capture region for a
convex part with ``a``, ``b`` touching and ``c`` free — ``classify``, the margin to the
region's refined boundary, the escape certificate, the orientation bounds — and otherwise
(any simple part, any number of robots, any free robot) :func:`analytic.verify_cage`, planned
by :func:`cagesim.validation.cage_plan.plan_cage`.

Erickson samples are drawn by :func:`cagesim.validation.sampling.design_sample`: a
declared uniform share over the domain, the rest in margin bands around the
refined boundary of X (both sides). Theory-free trials use the campaign's
shaker (:data:`cagesim.physics.shakers_theory_free.DEFAULT_SHAKER` unless
``shaker`` says otherwise); with ``stress`` on, every captured sample within
:data:`STRESS_MARGIN` · D of the boundary gets ``stress_trials`` extra trials of
``stress_factor`` × ``max_time`` with the strongest shaker.

Seed streams (``trial_seed(seed, stream, ...)``): 0 — the uniform sample of
``c``; 3 — the band samples; 1 — theory-free trial ``(point, repeat)``; 2 —
certificate replay ``(point, 0)``; 4 — stress trial ``(point, repeat)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import shapely

from analytic import TOL
from analytic.capture import CaptureProblem, Motion, PointCode, classify
from analytic.escape import escape_motion, orientation_bounds
from analytic.region import CaptureRegion, capture_region
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.shakers_theory_free import make_shaker
from cagesim.physics.trial import run_trial
from cagesim.physics.world import PhysicsSettings, build_world
from cagesim.scenario import Scenario, ScenarioError
from cagesim.validation.backends import Backend
from cagesim.validation.cage_plan import plan_cage
from cagesim.validation.report import EscapeKind, SamplePoint, TrialKind
from cagesim.validation.sampling import design_sample, stratified_sample
from cagesim.validation.tasks import (
    DEFAULT_DOMAIN_MARGIN,
    FINDING_LOG_EVERY,
    STRESS_MARGIN,
    CampaignSettings,
    Plan,
    TrialContext,
    TrialTask,
    campaign_info,
    make_world,
    task_world,
    tasks_for_point,
)
from cagesim.validation.theory import Theory, erickson_reason, free_robot

__all__ = [
    "CampaignSettings",
    "TrialContext",
    "TrialTask",
    "Plan",
    "STRESS_MARGIN",
    "FINDING_LOG_EVERY",
    "DEFAULT_DOMAIN_MARGIN",
    "stratified_sample",
    "sampling_domain",
    "plan_campaign",
    "choose_theory",
    "TheoryPlugin",
    "THEORIES",
    "angle_tolerances",
    "shaker_for",
    "run_task",
    "run_task_recorded",
    "StepRecorder",
    "make_world",
]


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


def _escape_kind(code: int, certificate: Any) -> EscapeKind:
    if code == PointCode.TRANSLATION or certificate is None:
        return EscapeKind.TRANSLATION
    name = str(getattr(certificate.kind, "name", certificate.kind)).lower()
    for kind in (EscapeKind.AB, EscapeKind.AC, EscapeKind.BC):
        if name.endswith(kind.value):
            return kind
    return EscapeKind.TRANSLATION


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


def choose_theory(scenario: Scenario, settings: CampaignSettings) -> tuple[Theory, str]:
    """The theory the campaign checks, and why Erickson's does not apply ('' when it does).

    ``auto``: Erickson's capture region when the free robot is ``c``, the only other robots
    are ``a`` and ``b`` and they touch the convex part (judged at the scenario radius);
    otherwise the general verifier. ``erickson`` insists (a :class:`ScenarioError` names the
    reason when it does not apply); ``cage`` always takes the general verifier; ``clearance`` and
    ``energy`` take theirs.

    Raises
    ------
    ScenarioError
        The free robot is not a robot of the scenario, or ``erickson`` cannot apply.
    """
    if settings.theory == "energy":  # escape energy under a field (the free robot: plan_energy's)
        return Theory.ENERGY, "the energy theory was asked for"
    free, fixed_names = free_robot(scenario, settings.free)
    if settings.theory == "clearance":
        return Theory.CLEARANCE, "the clearance theory was asked for"
    reason = erickson_reason(scenario.polygon, [*fixed_names, free], free, scenario.a, scenario.b, scenario.radius)
    if settings.theory == "cage":
        return Theory.CAGE, reason or "the general verifier was asked for"
    if settings.theory == "erickson" and reason:
        raise ScenarioError(scenario.path, "validation.theory", f"Erickson's capture region does not apply: {reason}; use theory auto or cage")
    return (Theory.CAGE, reason) if reason else (Theory.ERICKSON, "")


@dataclass(frozen=True)
class TheoryPlugin:
    """A theory of the common campaign pipeline.

    ``plan(scenario, settings, reason, backend, on_verdict, **options) -> Plan`` samples,
    judges and lists the trials; ``analyse(plan, records) -> dict`` (optional) adds the
    theory's own section to the common report (:attr:`ValidationReport.theory_section`);
    ``finish(scenario, plan, log, report, records)`` (optional) writes the theory's own topics
    into the campaign log before it is closed, and ``files(scenario, plan, report, records,
    folder)`` (optional) its own files into the report folder (the energy theory: its
    report). Sampling, backends, resume, the log, review and the power statement are shared.
    """

    plan: Callable[..., Plan]
    analyse: Callable[[Plan, Any], dict[str, Any]] | None = None
    finish: Callable[[Scenario, Plan, Any, Any, Any], None] | None = None
    files: Callable[[Scenario, Plan, Any, Any, Path], None] | None = None


def _erickson_plugin(scenario: Scenario, settings: CampaignSettings, reason: str, backend: Any, on_verdict: Any, **options: Any) -> Plan:
    return _plan_erickson(scenario, settings)


def _cage_plugin(scenario: Scenario, settings: CampaignSettings, reason: str, backend: Any, on_verdict: Any, **options: Any) -> Plan:
    return plan_cage(scenario, settings, reason, backend, on_verdict)


def _clearance_plugin(scenario: Scenario, settings: CampaignSettings, reason: str, backend: Any, on_verdict: Any, **options: Any) -> Plan:
    from cagesim.validation.clearance import plan_clearance

    return plan_clearance(scenario, settings, backend, on_verdict, field=options.get("field"), cache=options.get("cache"))


def _clearance_analysis(plan: Plan, records: Any) -> dict[str, Any]:
    from cagesim.validation.clearance import clearance_analysis, clearance_rows

    return clearance_analysis(clearance_rows(plan, records))


#: The theories of the common pipeline, by :class:`Theory` (:mod:`cagesim.validation.energy_campaign`
#: adds :attr:`Theory.ENERGY`; the package ``cagesim.validation`` imports it, so it is always there).
THEORIES: dict[Theory, TheoryPlugin] = {
    Theory.ERICKSON: TheoryPlugin(_erickson_plugin),
    Theory.CAGE: TheoryPlugin(_cage_plugin),
    Theory.CLEARANCE: TheoryPlugin(_clearance_plugin, _clearance_analysis),
}


def plan_campaign(
    scenario: Scenario,
    settings: CampaignSettings,
    backend: Backend | None = None,
    on_verdict: Callable[[int, int], None] | None = None,
    **options: Any,
) -> Plan:
    """Sample the free robot, give every sample its analytic verdict, and list the trials.

    ``options`` go to the theory's planner (:data:`THEORIES`): the clearance theory takes
    ``field`` and ``cache`` (:func:`cagesim.validation.clearance.plan_clearance`).

    The theory is :func:`choose_theory`'s; the analytic problem is built from the robots *as
    the physics places them* (radius possibly raised to the physics floor), so both sides
    judge the same configuration. ``backend`` runs the general verifier's per-sample work
    (default in-process) and ``on_verdict(done, total)`` follows it; Erickson's verdicts
    are vectorised here.

    Raises
    ------
    ScenarioError
        Unknown free robot, or ``theory = "erickson"`` where it does not apply.
    GeometryError
        From the analytic side (e.g. a fixed robot inside the part).
    """
    theory, reason = choose_theory(scenario, settings)
    return THEORIES[theory].plan(scenario, settings, reason, backend, on_verdict, **options)


def _plan_erickson(scenario: Scenario, settings: CampaignSettings) -> Plan:
    """Erickson's campaign: classify, margins to the refined region boundary, certificates."""
    a, b = scenario.require_capture()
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
    verdicts = _Verdicts.of(problem, region, pts, float(phys.penetration_bound), np.array([pa, pb]), radius)
    points: list[SamplePoint] = []
    tasks: list[TrialTask] = []
    skipped_polygon = skipped_robot = 0
    for i, c in enumerate(pts):
        if verdicts.codes[i] == PointCode.INVALID:
            if verdicts.near_robot[i]:
                skipped_robot += 1
            else:
                skipped_polygon += 1
            continue
        point, cert = verdicts.point(problem, i, c)
        points.append(point)
        replay = None
        if cert is not None:
            replay = AdversarialShaker(np.asarray(cert.poses, dtype=float).reshape(-1, 3), cert.translation, np.asarray(cert.path, dtype=float).reshape(-1, 2))
        tasks.extend(tasks_for_point(point, replay, settings, phys, polygon, len(tasks)))
    info = campaign_info(scenario, settings, domain, radius, (skipped_polygon, skipped_robot), len(tasks), design.to_dict())
    context = TrialContext(polygon, (pa, pb), radius, phys, ("a", "b", "c"))  # type: ignore[arg-type]
    return Plan(info, settings, problem, region, tuple(points), tuple(tasks), context, Theory.ERICKSON)


@dataclass(frozen=True)
class _Verdicts:
    """The analytic side of every sample: codes, verdicts, margins, orientation bounds and
    their tolerances, and which invalid samples sit on a robot."""

    codes: np.ndarray
    captured: np.ndarray
    margins: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    tol: np.ndarray
    near_robot: np.ndarray

    @classmethod
    def of(
        cls, problem: CaptureProblem, region: CaptureRegion, pts: np.ndarray, delta: float, robots: np.ndarray, radius: float
    ) -> "_Verdicts":
        cls_ = classify(problem, pts)
        codes = np.asarray(cls_.code)
        captured = np.asarray(cls_.captured, dtype=bool)
        geom = region.polygons()
        if geom is None or geom.is_empty:
            margins = np.full(len(pts), math.inf)
        else:
            margins = shapely.distance(geom.boundary, shapely.points(pts))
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
        return cls(codes, captured, margins, phi, psi, tol, near_robot)

    def point(self, problem: CaptureProblem, i: int, c: np.ndarray) -> tuple[SamplePoint, Any]:
        """The :class:`SamplePoint` of valid sample ``i`` and its escape certificate (None if captured)."""
        ct = (float(c[0]), float(c[1]))
        if self.captured[i]:
            return SamplePoint(i, ct, True, None, float(self.margins[i]), float(self.phi[i]), float(self.psi[i]), float(self.tol[i])), None
        cert = escape_motion(problem, c)
        return SamplePoint(i, ct, False, _escape_kind(int(self.codes[i]), cert), float(self.margins[i])), cert


def shaker_for(task: TrialTask) -> Any:
    """The shaker a task asks for."""
    if task.kind is TrialKind.CERTIFICATE:
        assert task.poses is not None and task.translation is not None
        if task.field is not None:
            return AdversarialShaker(task.poses, task.translation, task.path, field=task.field, energy_budget=task.plan_budget)
        return AdversarialShaker(task.poses, task.translation, task.path)
    return make_shaker(task.shaker)


class StepRecorder:
    """A ``TrialLogger`` that keeps the logged steps in memory (workers have no log file)."""

    def __init__(self) -> None:
        # (t, pose, wrench, penetration, kinetic energy), plus (t, kinetic, U − U₀, budget) under a field or a budget
        self.steps: list[tuple[Any, ...]] = []

    def begin_trial(self, trial_id: int, seed: int, world: Any, shaker: Any, info: Any) -> None:
        self.steps = []

    def step(self, t: float, pose: Any, wrench: Any, penetration: float, kinetic_energy: float) -> None:
        self.steps.append((float(t), tuple(pose), tuple(wrench), float(penetration), float(kinetic_energy)))

    def energy(self, t: float, kinetic: float, potential: float, budget: float | None) -> None:
        """The energy of the last step (trials under a field or a budget): appended to its tuple."""
        self.steps[-1] = (*self.steps[-1], (float(t), float(kinetic), float(potential), budget))

    def end_trial(self, result: Any) -> None:
        pass


def run_task(context: TrialContext, task: TrialTask) -> dict[str, Any]:
    """Run one trial; returns ``TrialResult.to_dict()``."""
    return run_task_recorded(context, task)[0]


def run_task_recorded(context: TrialContext, task: TrialTask, keep_steps: bool | None = None) -> tuple[dict[str, Any], list[Any] | None]:
    """The worker function: ``(TrialResult.to_dict(), steps)``.

    ``steps`` is the trajectory (every :data:`FINDING_LOG_EVERY` steps, the
    ``TrialLogger.step`` arguments, plus the ``energy`` arguments as a sixth item under a
    field or a budget) when the trial is a finding (:meth:`TrialTask.is_finding`), the task
    asks for it (``task.keep_steps``) or ``keep_steps`` is true, else ``None``; recording
    does not change the trial.
    """
    world = task_world(context, task)
    recorder = StepRecorder()
    result = run_trial(
        world, shaker_for(task), task.seed, task.max_time, logger=recorder, trial_id=task.trial_id, log_every=FINDING_LOG_EVERY,
        energy_budget=task.energy_budget,
    )
    keep = (task.keep_steps or task.is_finding(result)) if keep_steps is None else keep_steps
    return result.to_dict(), (recorder.steps if keep else None)
