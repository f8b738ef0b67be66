"""Energy campaigns: physics under a constant field against the escape-energy bounds.

:func:`validate_energy` takes a scenario (every robot it gives: a, b, c, others) and a field
(``[energy] field`` of the scenario, or the one given), computes
:func:`analytic.escape_energy` once for the configuration the physics simulates (the robot
centres and radius of :func:`cagesim.physics.world.build_world`: point robots become discs of
the floor radius), then runs energy-budgeted trials (:func:`cagesim.physics.trial.run_trial`
with ``energy_budget``) at several levels ``E_inject`` per unit mass:

* **below** ``lower · (1 − δ₀)`` — theory-free shaking
  (:mod:`cagesim.physics.shakers_theory_free`, cycling through ``shakers``) and one replay of
  the upper bound's escape path. No trial may escape: an escape with ``E_inject < lower`` is a
  *contradiction*, listed with its trial id and seed;
* **above** ``upper · (1 + δ₀)`` — the same shaking (its escape rate is reported) and the path
  replay (:meth:`~cagesim.physics.adversary.AdversarialShaker.from_pose_path`, planned for the
  level's budget; it should escape).

When the part is caged at every energy (``status == "infinite"``), every level is "below"
(the levels are then fractions of ``g · D``) and there is no path to replay.

The replay. Below ``lower`` the replay is planned exactly as at the first level above (the
reference paced for ``upper · (1 + δ₀)``) and runs under the smaller budget; its time is capped
at ``2 ×`` the reference time to the saddle ``+ 10 T`` (it cannot pass the saddle: the gate holds
it below). Above, it runs for its planned duration.

δ. The levels are placed with the nominal margin ``δ₀`` (``delta``, default 0.05). The campaign
then *measures* what the physics can give a part beyond its budget, trial by trial:
``slack = max(0, max_energy − E_inject) + g · max(0, max_penetration)`` per unit mass —
the energy above the budget the trial reached (one substep of shaker work past the gate, the
solver's position correction, sampling; see :mod:`cagesim.physics.trial`) plus the potential a
part can save by cutting a corner through a robot as deep as it penetrated (its centroid moves
no farther than its points). ``δ = max slack / E_inject`` over all trials (:attr:`EnergyReport.delta`).
The goal is checked against the measured δ: :attr:`EnergyReport.escapes_below` counts escapes at
levels ``E_inject < lower · (1 − δ)`` (0 expected), and a measured δ above δ₀ is reported
(:attr:`EnergyReport.delta_ok`), not hidden.

Determinism. Every trial has its own seed, ``trial_seed(seed, level, k)``; trials run on any
backend (:mod:`cagesim.validation.backends`) and come back in order, so the report and the log
are the same whatever the backend or the number of workers.

Examples
--------
::

    from cagesim.validation.energy_campaign import validate_energy
    rep = validate_energy("scenarios/energy/rectangle_two_fingers.toml", trials=8, log="logs/e.mcap")
    rep.contradictions          # () — no escape below the lower bound
    print("\\n".join(rep.summary_lines()))
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, replace
from dataclasses import field as dc_field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from analytic import Polygon, escape_energy
from analytic.field import DEFAULT_FIELD, parse_field
from cagesim.errors import UsageError
from cagesim.jsonable import to_jsonable
from cagesim.logs.writer import LogWriter
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.shakers_theory_free import SHAKERS, make_shaker
from cagesim.physics.trial import Outcome, TrialResult, run_trial
from cagesim.physics.world import PhysicsSettings, World, build_world
from cagesim.scenario import Scenario
from cagesim.validation.backends import Backend, SerialBackend, trial_seed
from cagesim.validation.power import wilson
from cagesim.validation.tasks import FINDING_LOG_EVERY

__all__ = [
    "DEFAULT_BELOW",
    "DEFAULT_ABOVE",
    "DEFAULT_SHAKERS",
    "EnergyLevel",
    "EnergyTrial",
    "LevelSummary",
    "EnergyReport",
    "EnergyProgress",
    "validate_energy",
    "REPORT_TOPIC",
    "REPORT_SCHEMA",
]

#: Levels below: fractions of ``lower · (1 − δ₀)`` (of ``g · D`` when the part is caged at every energy).
DEFAULT_BELOW: tuple[float, ...] = (0.5, 0.8, 1.0)
#: Levels above: multiples of ``upper · (1 + δ₀)``.
DEFAULT_ABOVE: tuple[float, ...] = (1.0, 1.5, 3.0)
#: Theory-free shakers the shaking trials cycle through (trial k of a level uses ``shakers[k % len]``):
#: the energy pump with the adaptive trial length (``benchmarks/measure_energy_shakers.py``).
DEFAULT_SHAKERS: tuple[str, ...] = ("explore-pump",)
#: Where the report goes in the log.
REPORT_TOPIC = "/cagesim/energy/report"

_NUM: dict[str, Any] = {"type": "number"}
_NUM_OR_NULL: dict[str, Any] = {"type": ["number", "null"]}
_TRIAL_PROPS: dict[str, Any] = {
    "trial_id": {"type": "integer"},
    "seed": {"type": "integer"},
    "level": {"type": "integer"},
    "e_inject": _NUM,
    "kind": {"type": "string", "enum": ["shake", "replay"]},
    "shaker": {"type": "string"},
    "outcome": {"type": "string"},
    "escape_time": _NUM_OR_NULL,
    "max_energy": _NUM_OR_NULL,
    "max_potential": _NUM_OR_NULL,
    "max_penetration": _NUM_OR_NULL,
    "budget_clamps": {"type": "integer"},
    "sim_time": _NUM,
    "invalid_reason": {"type": ["string", "null"]},
}
_TRIAL_SCHEMA: dict[str, Any] = {"type": "object", "properties": _TRIAL_PROPS}
#: JSON Schema of :data:`REPORT_TOPIC` (:meth:`EnergyReport.to_dict` with ``timing=False``; extra fields allowed).
REPORT_SCHEMA: dict[str, Any] = {
    "title": "cagesim.EnergyReport",
    "description": "Energy campaign: escape-energy bounds, budget levels, trials, contradictions (escapes with E_inject < lower), measured delta",
    "type": "object",
    "properties": {
        "scenario": {"type": "string"},
        "field": {"type": "array", "items": _NUM, "minItems": 2, "maxItems": 2},
        "status": {"type": "string", "enum": ["bounded", "gap", "infinite"]},
        "lower": _NUM_OR_NULL,
        "upper": _NUM_OR_NULL,
        "saddle": {"type": ["array", "null"], "items": _NUM},
        "radius": _NUM,
        "delta_nominal": _NUM,
        "delta": _NUM,
        "delta_ok": {"type": "boolean"},
        "levels": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "level": {"type": "object", "properties": {"index": {"type": "integer"}, "e_inject": _NUM, "side": {"type": "string"}, "factor": _NUM}},
                    "shaking": {"type": "integer"},
                    "shaking_escapes": {"type": "integer"},
                    "escape_rate": _NUM,
                    "wilson95": {"type": "array", "items": _NUM},
                    "invalid": {"type": "integer"},
                    "replay": {"type": ["string", "null"]},
                    "max_slack": _NUM,
                },
            },
        },
        "trials": {"type": "array", "items": _TRIAL_SCHEMA},
        "contradictions": {"type": "array", "items": _TRIAL_SCHEMA},
        "escapes_below": {"type": "integer"},
        "replay_escape_rate": _NUM_OR_NULL,
        "shaking_escape_rate_above": _NUM_OR_NULL,
    },
    "required": ["scenario", "status", "delta", "contradictions", "escapes_below"],
}


@dataclass(frozen=True)
class EnergyLevel:
    """One budget of the campaign.

    Attributes
    ----------
    index : int
    e_inject : float
        ``E_inject`` per unit mass.
    side : str
        ``"below"`` (``E_inject ≤ lower · (1 − δ₀)``), ``"above"`` (``≥ upper · (1 + δ₀)``), or
        ``"between"`` (absolute budgets only: neither).
    factor : float
        ``e_inject`` over its reference (``lower · (1 − δ₀)``, ``upper · (1 + δ₀)``, or ``g · D``).
    """

    index: int
    e_inject: float
    side: str
    factor: float


@dataclass(frozen=True)
class EnergyTrial:
    """One trial of the campaign and what it measured (energies per unit mass).

    Attributes
    ----------
    trial_id, seed, level : int
    e_inject : float
    kind : str
        ``"shake"`` or ``"replay"``.
    shaker : str
        The theory-free shaker's name, or ``"replay"``.
    outcome : str
    escape_time : float or None
    max_energy, max_potential, max_penetration : float
    budget_clamps : int
    sim_time : float
    invalid_reason : str or None
    """

    trial_id: int
    seed: int
    level: int
    e_inject: float
    kind: str
    shaker: str
    outcome: str
    escape_time: float | None
    max_energy: float
    max_potential: float
    max_penetration: float
    budget_clamps: int
    sim_time: float
    invalid_reason: str | None = None

    @property
    def escaped(self) -> bool:
        return self.outcome == Outcome.ESCAPED.value

    def slack(self, g: float) -> float:
        """Energy beyond the budget the physics gave this trial (module docstring, "δ")."""
        return max(0.0, self.max_energy - self.e_inject) + g * max(0.0, self.max_penetration)


@dataclass(frozen=True)
class LevelSummary:
    """The trials of one level.

    Attributes
    ----------
    level : EnergyLevel
    shaking : int
        Theory-free trials (invalid ones excluded).
    shaking_escapes : int
    escape_rate : float
        ``shaking_escapes / shaking`` (0 when none).
    wilson95 : (float, float)
        Wilson 95 % interval of that rate.
    invalid : int
        Invalid trials (any kind).
    replay : str or None
        Outcome of the path replay (None: no replay at this level).
    max_slack : float
        Largest per-trial slack (module docstring, "δ") at this level.
    """

    level: EnergyLevel
    shaking: int
    shaking_escapes: int
    escape_rate: float
    wilson95: tuple[float, float]
    invalid: int
    replay: str | None
    max_slack: float


@dataclass(frozen=True)
class EnergyProgress:
    """A progress event of :func:`validate_energy` (the fields of :class:`cagesim.validation.run.CampaignProgress`)."""

    done: int
    total: int
    escapes: int
    note: str = ""


@dataclass(frozen=True)
class EnergyReport:
    """What an energy campaign found (frozen; :meth:`to_dict` for JSON).

    Attributes
    ----------
    scenario : str
    field : (2,) float
    status : str
        ``escape_energy``'s status (``bounded``, ``gap``, ``infinite``).
    lower, upper : float
        The bounds per unit mass, for the robots and radius the physics used (``inf`` when caged).
    saddle : (3,) float or None
    radius : float
        The physics radius the bounds were computed at.
    delta_nominal : float
        δ₀, used to place the levels.
    delta : float
        The measured δ: largest ``slack / E_inject`` over all trials (module docstring).
    levels : tuple of LevelSummary
    trials : tuple of EnergyTrial
    contradictions : tuple of EnergyTrial
        Escapes with ``E_inject < lower``.
    escapes_below : int
        Escapes at levels with ``E_inject < lower · (1 − δ)`` (measured δ): the goal is 0.
    replay_escape_rate : float or None
        Share of the replays above ``upper · (1 + δ₀)`` that escaped (None: no replay above).
    shaking_escape_rate_above : float or None
        Share of the theory-free trials above ``upper · (1 + δ₀)`` that escaped.
    analytic_seconds, physics_seconds : float
        CPU seconds of ``escape_energy`` and wall seconds of the trials (not compared by ``==``).
    backend : dict
    """

    scenario: str
    field: tuple[float, float]
    status: str
    lower: float
    upper: float
    saddle: tuple[float, float, float] | None
    radius: float
    delta_nominal: float
    delta: float
    levels: tuple[LevelSummary, ...]
    trials: tuple[EnergyTrial, ...]
    contradictions: tuple[EnergyTrial, ...]
    escapes_below: int
    replay_escape_rate: float | None
    shaking_escape_rate_above: float | None
    analytic_seconds: float = dc_field(default=0.0, compare=False)
    physics_seconds: float = dc_field(default=0.0, compare=False)
    backend: dict[str, Any] = dc_field(default_factory=dict, compare=False)

    @property
    def delta_ok(self) -> bool:
        """The measured δ is within the nominal δ₀ the levels were placed with."""
        return self.delta <= self.delta_nominal

    def to_dict(self, *, timing: bool = True) -> dict[str, Any]:
        """JSON-ready dict (infinite bounds as ``None``); ``timing=False`` drops the seconds and
        the backend (what the log stores: the same file whatever ran the trials, and when)."""
        d: dict[str, Any] = to_jsonable(self)
        d["delta_ok"] = self.delta_ok
        if not timing:
            for k in ("analytic_seconds", "physics_seconds", "backend"):
                d.pop(k)
        return d

    def summary_lines(self) -> list[str]:
        """A short human summary (one line per level)."""
        lo = "inf" if math.isinf(self.lower) else f"{self.lower:.6g}"
        up = "inf" if math.isinf(self.upper) else f"{self.upper:.6g}"
        lines = [
            f"{self.scenario}: field {list(self.field)}, {self.status}, lower {lo}, upper {up} (r = {self.radius:.4g})",
            f"  delta measured {self.delta:.4g} (nominal {self.delta_nominal:g}{'' if self.delta_ok else ', EXCEEDED'}); "
            f"escapes below lower(1-delta): {self.escapes_below}; contradictions: {len(self.contradictions)}",
        ]
        for s in self.levels:
            rep = "" if s.replay is None else f", replay {s.replay}"
            lines.append(
                f"  {s.level.side:5s} E={s.level.e_inject:.5g} ({s.level.factor:g}x): shaking {s.shaking_escapes}/{s.shaking} escaped"
                f"{rep}, invalid {s.invalid}, max slack {s.max_slack:.3g}"
            )
        for c in self.contradictions:
            lines.append(f"  CONTRADICTION trial {c.trial_id} (seed {c.seed}, {c.shaker}) escaped at t={c.escape_time} with E_inject {c.e_inject:.5g} < lower")
        return lines


# ---------------------------------------------------------------------------------- workers
@dataclass(frozen=True)
class _Context:
    """What every worker needs (picklable): the world's inputs, the field and the escape path."""

    vertices: np.ndarray
    robots: np.ndarray
    radius: float
    physics: dict[str, Any]
    field: tuple[float, float]
    path: np.ndarray | None
    plan_budget: float | None


@dataclass(frozen=True)
class _Task:
    trial_id: int
    seed: int
    level: int
    e_inject: float
    kind: str
    shaker: str
    max_time: float
    log_every: int = 0


class _Recorder:
    """A trial logger that keeps the logged steps (and their energies) in memory: workers have no
    log file; the driver writes them (:func:`_run_logged`)."""

    def __init__(self) -> None:
        self.steps: list[tuple[tuple[Any, ...], tuple[Any, ...] | None]] = []

    def begin_trial(self, trial_id: int, seed: int, world: Any, shaker: Any, info: Any) -> None:
        self.steps = []

    def step(self, t: float, pose: Any, wrench: Any, penetration: float, kinetic_energy: float) -> None:
        self.steps.append(((float(t), tuple(pose), tuple(wrench), float(penetration), float(kinetic_energy)), None))

    def energy(self, t: float, kinetic: float, potential: float, budget: float | None) -> None:
        self.steps[-1] = (self.steps[-1][0], (float(t), float(kinetic), float(potential), budget))

    def end_trial(self, result: Any) -> None:
        pass


#: One world per context per process (built on first use; a world is not picklable).
_WORLDS: dict[int, tuple[_Context, World]] = {}


def _build(ctx: _Context) -> World:
    """A fresh world of ``ctx`` (the driver keeps its own: a worker's world is stepped)."""
    polygon = Polygon.from_points(ctx.vertices)
    settings = PhysicsSettings.derive(polygon, ctx.radius, **ctx.physics)
    return build_world(polygon, ctx.robots, ctx.radius, settings, field=ctx.field)


def _world(ctx: _Context) -> World:
    """The world of ``ctx`` in this worker (built once)."""
    got = _WORLDS.get(id(ctx))
    if got is not None and got[0] is ctx:
        return got[1]
    w = _build(ctx)
    _WORLDS.clear()
    _WORLDS[id(ctx)] = (ctx, w)
    return w


def _shaker(ctx: _Context, world: World, task: _Task) -> Any:
    if task.kind == "replay":
        assert ctx.path is not None
        plan = ctx.plan_budget if task.e_inject < (ctx.plan_budget or math.inf) else task.e_inject
        return AdversarialShaker.from_pose_path(ctx.path, world.robots, field=ctx.field, energy_budget=plan)
    return make_shaker(task.shaker)


def _run(ctx: _Context, task: _Task) -> tuple[TrialResult, list[Any]]:
    """The worker: the trial's result and its logged steps (none when ``task.log_every`` is 0)."""
    world = _world(ctx)
    rec = _Recorder() if task.log_every else None
    res = run_trial(
        world, _shaker(ctx, world, task), task.seed, task.max_time, logger=rec, trial_id=task.trial_id,
        log_every=task.log_every, energy_budget=task.e_inject,
    )
    return res, (rec.steps if rec is not None else [])


# ---------------------------------------------------------------------------------- planning
def _scenario(scenario: Scenario | str | Path) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)


def _field_of(sc: Scenario, field: Any) -> tuple[float, float]:
    """The campaign's field: the one given, else the scenario's ``[energy] field``, else
    :data:`analytic.field.DEFAULT_FIELD` ``(0, -1)`` — the same fallback as ``cagesim energy``."""
    if field is None:
        return parse_field(sc.energy.get("field", DEFAULT_FIELD), where=f"{sc.path or sc.name}: energy.field", nonzero=True)
    return parse_field(field, where="field", nonzero=True)


def _levels(lower: float, upper: float, scale: float, delta: float, below: Sequence[float], above: Sequence[float]) -> list[EnergyLevel]:
    out: list[EnergyLevel] = []
    if math.isinf(lower):  # caged at every energy: all levels are below, as fractions of g·D
        for k in sorted(set(below) | set(above)):
            out.append(EnergyLevel(len(out), float(k * scale), "below", float(k)))
        return out
    ref_lo = lower * (1.0 - delta)
    for k in sorted(below):
        if ref_lo > 0:
            out.append(EnergyLevel(len(out), float(k * ref_lo), "below", float(k)))
    if math.isfinite(upper):
        ref_up = upper * (1.0 + delta)
        for k in sorted(above):
            out.append(EnergyLevel(len(out), float(k * ref_up), "above", float(k)))
    return out


def _absolute_levels(levels: Any) -> tuple[float, ...] | None:
    """``levels`` as absolute budgets when it is a flat sequence of numbers, else None."""
    if levels is None or len(levels) == 0 or not all(isinstance(k, (int, float)) and not isinstance(k, bool) for k in levels):
        if levels is not None and len(levels) == 0:
            raise UsageError("levels: give at least one level")
        return None
    out = tuple(float(k) for k in levels)
    if not all(0 < k < math.inf for k in out):
        raise UsageError(f"levels: absolute budgets should be finite numbers > 0, got {out}")
    return out


def _placed(lower: float, upper: float, scale: float, delta: float, budgets: Sequence[float]) -> list[EnergyLevel]:
    """Absolute budgets, sorted, with their side (below / between / above) and factor."""
    out: list[EnergyLevel] = []
    for e in sorted(set(budgets)):
        if math.isinf(lower):
            side, ref = "below", scale
        elif e < lower * (1.0 - delta):
            side, ref = "below", lower * (1.0 - delta)
        elif math.isfinite(upper) and e > upper * (1.0 + delta):
            side, ref = "above", upper * (1.0 + delta)
        else:
            side, ref = "between", lower
        out.append(EnergyLevel(len(out), e, side, e / ref if ref > 0 else math.inf))
    return out


def _saddle_time(shaker: AdversarialShaker, world: World, path: np.ndarray, field: tuple[float, float]) -> float:
    """Reference time (T) at which the replay's plan reaches its highest pose."""
    times = shaker.schedule(world.polygon, world.settings)
    du = -(path[:, :2] - path[0, :2]) @ np.asarray(field)
    k = int(np.argmax(du))
    return float(times[min(k, len(times) - 1)])


# ---------------------------------------------------------------------------------- the campaign
def validate_energy(
    scenario: Scenario | str | Path,
    field: Any = None,
    levels: tuple[Sequence[float], Sequence[float]] | Sequence[float] | None = None,
    trials: int = 8,
    seed: int = 0,
    backend: Backend | None = None,
    log: str | Path | None = None,
    report_dir: str | Path | None = None,
    *,
    delta: float = 0.05,
    max_time: float = 4.0,
    shakers: Sequence[str] = DEFAULT_SHAKERS,
    replay: bool = True,
    tolerance: float | None = None,
    progress: Callable[[EnergyProgress], None] | None = None,
) -> EnergyReport:
    """Run an energy campaign (module docstring) and return its report.

    Parameters
    ----------
    scenario : Scenario or path
        Any robots (a, b, c, others; at least one). Its ``[physics]`` table applies.
    field : (2,) float, optional
        Constant acceleration (length / T²), default the scenario's ``[energy] field``, else
        ``(0, -1)`` (:data:`analytic.field.DEFAULT_FIELD`, as for ``cagesim energy``); a bad or
        zero field raises :class:`analytic.field.FieldError`.
    levels : (below, above) or sequence of float, optional
        Level factors: ``below`` fractions in (0, 1] of ``lower · (1 − δ₀)``, ``above``
        multiples ≥ 1 of ``upper · (1 + δ₀)``; default (:data:`DEFAULT_BELOW`, :data:`DEFAULT_ABOVE`).
        A flat sequence of numbers gives absolute budgets ``E_inject`` (per unit mass, > 0)
        instead; each is ``below`` when ``< lower · (1 − δ₀)``, ``above`` when ``> upper · (1 + δ₀)``
        and ``between`` otherwise (run and reported; an escape there is a contradiction only if
        ``E_inject < lower``), its factor relative to ``lower``, ``upper`` or ``g · D`` likewise.
    trials : int
        Theory-free shaking trials per level (≥ 0).
    seed : int
        Run seed; trial ``k`` of level ``i`` has seed ``trial_seed(seed, i, k)`` (the replay: ``k = trials``).
    backend : Backend, optional
        Default in-process (:class:`~cagesim.validation.backends.SerialBackend`); not closed here.
    log : path, optional
        MCAP log: every trial (start record with field and energy budget, its trajectory every
        :data:`~cagesim.validation.tasks.FINDING_LOG_EVERY` steps — ``/cagesim/tf``,
        ``/cagesim/metrics``, ``/cagesim/wrench`` and the energy per unit mass on
        ``/cagesim/energy``: kinetic, ``U − U₀``, total and the budget — and the end record with
        the result), the escape energy's bounds as ``prediction.json`` and its path as
        ``escape_path.json`` (attachments), metadata ``campaign = energy`` (field, levels, δ₀,
        seed), the report on :data:`REPORT_TOPIC`.
    report_dir : path, optional
        Folder for ``energy_report.json``.
    delta : float
        Nominal δ₀ in [0, 1) for placing the levels.
    max_time : float
        Simulated time per shaking trial (T).
    shakers : sequence of str
        Theory-free shaker names (:data:`cagesim.physics.shakers_theory_free.SHAKERS`).
    replay : bool
        Also replay the escape path at every level (when there is one).
    tolerance : float, optional
        ``escape_energy`` tolerance (fraction of ``g · D``); default ``[energy] tolerance`` or 0.01.
    progress : callable, optional
        Called with an :class:`EnergyProgress` after every trial.

    Returns
    -------
    EnergyReport

    Raises
    ------
    UsageError
        No field, a zero field, no robots, bad levels / trials / shakers / delta.
    """
    sc = _scenario(scenario)
    f = _field_of(sc, field)
    _check_options(sc, trials, delta, max_time, shakers)
    absolute, below, above = _level_factors(levels)
    tol = float(tolerance if tolerance is not None else sc.energy.get("tolerance", 0.01))
    ctx = _Context(np.asarray(sc.polygon.vertices, dtype=float), np.asarray(sc.robots, dtype=float), float(sc.radius), dict(sc.physics), f, None, None)
    world = _build(ctx)
    t0 = time.process_time()
    energy = escape_energy(sc.polygon, world.robots, world.radius, field=f, tolerance=tol)
    analytic_seconds = time.process_time() - t0
    if absolute is None:
        lvls = _levels(energy.lower, energy.upper, energy.scale, delta, below, above)
    else:
        lvls = _placed(energy.lower, energy.upper, energy.scale, delta, absolute)
    path = None if energy.path is None else np.array(energy.path, dtype=float)
    ctx = replace(ctx, path=path, plan_budget=energy.upper * (1.0 + delta) if path is not None else None)
    tasks = _tasks(ctx, world, lvls, trials, seed, shakers, max_time, replay)
    if log is not None:  # every trial carries its trajectory in the log, as a campaign's findings do
        tasks = [replace(t, log_every=FINDING_LOG_EVERY) for t in tasks]
    backend = backend or SerialBackend()
    writer = _open_log(log, sc, world, energy, f, lvls, delta, seed) if log is not None else None
    try:
        wall0 = time.perf_counter()
        done_trials = _run_logged(ctx, world, tasks, backend, writer, progress)
        g = float(np.hypot(*f))
        report = _summarize(sc, f, energy, world, lvls, delta, done_trials, g, analytic_seconds, time.perf_counter() - wall0, backend.describe())
        if writer is not None:
            writer.write_json(REPORT_TOPIC, report.to_dict(timing=False), writer.next_start_ns, schema=REPORT_SCHEMA)
    finally:
        if writer is not None:
            writer.finish()
    if report_dir is not None:
        out = Path(report_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "energy_report.json").write_text(json.dumps(report.to_dict(), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return report


def _check_options(sc: Scenario, trials: int, delta: float, max_time: float, shakers: Sequence[str]) -> None:
    """Raise :class:`UsageError` for bad trials, delta, max_time or shakers, or a scenario without robots."""
    if trials < 0 or not (0 <= delta < 1) or not (math.isfinite(max_time) and max_time > 0):
        raise UsageError(f"need trials >= 0, 0 <= delta < 1, max_time > 0; got {trials}, {delta}, {max_time}")
    bad = [s for s in shakers if s not in SHAKERS]
    if bad or not shakers:
        raise UsageError(f"unknown shaker(s) {bad}; choose from {', '.join(SHAKERS)}")
    if len(sc.robots) == 0:
        raise UsageError(f"{sc.path or sc.name}: the scenario gives no robots")


def _level_factors(levels: Any) -> tuple[tuple[float, ...] | None, tuple[float, ...], tuple[float, ...]]:
    """``(absolute budgets or None, below factors, above factors)`` of the ``levels`` argument (checked)."""
    absolute = _absolute_levels(levels)
    if absolute is not None:
        return absolute, (), ()
    pair: Any = levels if levels is not None else (DEFAULT_BELOW, DEFAULT_ABOVE)
    try:
        below, above = tuple(float(k) for k in pair[0]), tuple(float(k) for k in pair[1])
    except (TypeError, ValueError, IndexError):
        raise UsageError(f"levels: give (below factors, above factors) or absolute budgets, got {levels!r}") from None
    if len(pair) != 2 or not all(0 < k <= 1 for k in below) or not all(1 <= k < math.inf for k in above) or not (below or above):
        raise UsageError(f"levels: below should be fractions in (0, 1] of lower·(1-delta), above multiples >= 1 of upper·(1+delta); got {below}, {above}")
    return None, below, above


def _tasks(
    ctx: _Context, world: World, lvls: list[EnergyLevel], trials: int, seed: int, shakers: Sequence[str], max_time: float, replay: bool
) -> list[_Task]:
    """Per level: ``trials`` theory-free trials (shakers in turn), then the path replay (when there is a path)."""
    tasks: list[_Task] = []
    for lv in lvls:
        for k in range(trials):
            tasks.append(_Task(len(tasks), trial_seed(seed, lv.index, k), lv.index, lv.e_inject, "shake", shakers[k % len(shakers)], float(max_time)))
        if replay and ctx.path is not None:
            sh = _shaker(ctx, world, _Task(0, 0, lv.index, lv.e_inject, "replay", "replay", 0.0))
            duration = sh.planned_duration(world.polygon, world.settings)
            if lv.side == "below":
                duration = min(duration, _saddle_time(sh, world, ctx.path, ctx.field) + 5.0)
            tasks.append(_Task(len(tasks), trial_seed(seed, lv.index, trials), lv.index, lv.e_inject, "replay", "replay", float(duration)))
    return tasks


def _run_logged(
    ctx: _Context, world: World, tasks: list[_Task], backend: Backend, writer: LogWriter | None, progress: Callable[[EnergyProgress], None] | None
) -> list[EnergyTrial]:
    """Run the tasks on ``backend`` and log each as it comes back, in order; returns their records."""
    done: list[EnergyTrial] = []
    escapes = 0
    for task, (res, steps) in zip(tasks, backend.imap(_run, ctx, tasks)):
        if writer is not None:
            info = {"level": task.level, "kind": task.kind, "shaker_name": task.shaker, "energy_budget": task.e_inject}
            writer.begin_trial(task.trial_id, task.seed, world, _shaker(ctx, world, task), info)
            for step, energy in steps:
                writer.step(*step)
                if energy is not None:
                    writer.energy(*energy)
            writer.end_trial(res)
        tr = _record(task, res)
        escapes += tr.escaped
        done.append(tr)
        if progress is not None:
            progress(EnergyProgress(len(done), len(tasks), escapes))
    return done


def _record(task: _Task, res: TrialResult) -> EnergyTrial:
    return EnergyTrial(
        trial_id=task.trial_id,
        seed=task.seed,
        level=task.level,
        e_inject=task.e_inject,
        kind=task.kind,
        shaker=task.shaker,
        outcome=res.outcome.value,
        escape_time=res.escape_time,
        max_energy=float(res.max_energy if res.max_energy is not None else math.nan),
        max_potential=float(res.max_potential if res.max_potential is not None else math.nan),
        max_penetration=float(res.max_penetration),
        budget_clamps=int(res.budget_clamps or 0),
        sim_time=float(res.sim_time),
        invalid_reason=res.invalid_reason,
    )


def _open_log(path: str | Path, sc: Scenario, world: World, energy: Any, f: tuple[float, float], lvls: list[EnergyLevel], delta: float, seed: int) -> LogWriter:
    prediction = {
        "kind": "escape_energy",
        "status": energy.status.value,
        "lower": energy.lower,
        "upper": energy.upper,
        "saddle": None if energy.saddle is None else np.asarray(energy.saddle).tolist(),
        "path_poses": 0 if energy.path is None else int(len(energy.path)),
        "field": list(f),
        "robots": np.asarray(world.robots).tolist(),
        "radius": world.radius,
        "tolerance": energy.tolerance,
    }
    meta = {
        "campaign": "energy",
        "field": json.dumps(list(f)),
        "energy_levels": json.dumps([lv.e_inject for lv in lvls]),
        "delta_nominal": repr(float(delta)),
        "seed": str(int(seed)),
    }  # no backend: the file is the same whichever backend ran the trials
    writer = LogWriter(path, scenario=sc, settings=world.settings, prediction=prediction, metadata=meta, log_every=0)
    if energy.path is not None:
        try:
            writer.add_attachment("escape_path.json", json.dumps({"poses": np.asarray(energy.path).tolist()}), "application/json")
        except BaseException:
            writer.finish()
            raise
    return writer


def _summarize(
    sc: Scenario, f: tuple[float, float], energy: Any, world: World, lvls: list[EnergyLevel], delta: float,
    trials: list[EnergyTrial], g: float, analytic_seconds: float, physics_seconds: float, backend: dict[str, Any],
) -> EnergyReport:
    valid = [t for t in trials if t.outcome != Outcome.INVALID.value]
    measured = max((t.slack(g) / t.e_inject for t in valid if t.e_inject > 0), default=0.0)
    lower = float(energy.lower)
    summaries = []
    for lv in lvls:
        mine = [t for t in trials if t.level == lv.index]
        shake = [t for t in mine if t.kind == "shake" and t.outcome != Outcome.INVALID.value]
        k = sum(t.escaped for t in shake)
        rep = [t.outcome for t in mine if t.kind == "replay"]
        summaries.append(
            LevelSummary(
                level=lv,
                shaking=len(shake),
                shaking_escapes=k,
                escape_rate=k / len(shake) if shake else 0.0,
                wilson95=wilson(k, len(shake)),
                invalid=sum(t.outcome == Outcome.INVALID.value for t in mine),
                replay=rep[0] if rep else None,
                max_slack=max((t.slack(g) for t in mine if t.outcome != Outcome.INVALID.value), default=0.0),
            )
        )
    contradictions = tuple(t for t in trials if t.escaped and t.e_inject < lower)
    escapes_below = sum(1 for t in trials if t.escaped and t.e_inject < lower * (1.0 - measured))
    above = [t for t in valid if lvls[t.level].side == "above"]
    rep_above = [t for t in above if t.kind == "replay"]
    shake_above = [t for t in above if t.kind == "shake"]
    return EnergyReport(
        scenario=sc.name,
        field=f,
        status=energy.status.value,
        lower=lower,
        upper=float(energy.upper),
        saddle=None if energy.saddle is None else tuple(float(v) for v in energy.saddle),  # type: ignore[arg-type]
        radius=float(world.radius),
        delta_nominal=float(delta),
        delta=float(measured),
        levels=tuple(summaries),
        trials=tuple(trials),
        contradictions=contradictions,
        escapes_below=escapes_below,
        replay_escape_rate=(sum(t.escaped for t in rep_above) / len(rep_above)) if rep_above else None,
        shaking_escape_rate_above=(sum(t.escaped for t in shake_above) / len(shake_above)) if shake_above else None,
        analytic_seconds=analytic_seconds,
        physics_seconds=physics_seconds,
        backend=backend,
    )
