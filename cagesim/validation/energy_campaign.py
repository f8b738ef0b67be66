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

One pipeline. Energy is a theory of the common campaign pipeline (:func:`plan_energy`, run by
:func:`cagesim.validation.run.run_plan`): the same tasks, backends, log, resume and review as
Erickson, cage and clearance campaigns. Each ``(placement, level)`` is a sample point —
``below`` levels *captured* (an escape is a contradiction) at margin ``(lower − E_inject)/g``,
``above`` levels uncaptured at margin ``(E_inject − upper)/g`` with the replay as their
certificate — so the common report states discovery by margin band with Wilson intervals and
the power statements; :attr:`EnergyReport.power` adds the escape rates at 1×, 1.5× and 3×
``upper · (1 + δ₀)`` and what "0 escapes below the lower bound" is worth.

Sweeps. ``placements`` moves the free robot: the scenario's placement (default), draws near the
part, the N × N samples of an energy map, or a declared design; every placement has its own
bounds (computed on the backend) and its own levels.

Determinism. Every trial has its own seed (``trial_seed(seed, level, k)`` at the scenario's
placement, ``trial_seed(seed, level, k, p)`` at placement ``p``); trials run on any backend
(:mod:`cagesim.validation.backends`) and come back in order, so the report and the log are the
same whatever the backend or the number of workers, and a campaign killed (even by kill -9)
resumes (``resume=True``) to the same bytes.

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
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.pump import DEFAULT_ENERGY_SHAKER
from cagesim.physics.shakers_theory_free import SHAKERS
from cagesim.physics.trial import Outcome
from cagesim.physics.world import PhysicsSettings, build_world
from cagesim.scenario import Scenario
from cagesim.validation.backends import Backend, SerialBackend, trial_seed
from cagesim.validation.campaign import THEORIES, TheoryPlugin
from cagesim.validation.power import wilson
from cagesim.validation.report import EscapeKind, SamplePoint, TrialKind
from cagesim.validation.run import CampaignProgress
from cagesim.validation.tasks import CampaignSettings, Plan, TrialContext, TrialTask, campaign_info
from cagesim.validation.theory import Theory, free_robot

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
    "plan_energy",
    "energy_report",
    "energy_label",
    "EnergyContext",
    "EnergyLabel",
    "REPORT_TOPIC",
    "REPORT_SCHEMA",
]

#: Levels below: fractions of ``lower · (1 − δ₀)`` (of ``g · D`` when the part is caged at every energy).
DEFAULT_BELOW: tuple[float, ...] = (0.5, 0.8, 1.0)
#: Levels above: multiples of ``upper · (1 + δ₀)``.
DEFAULT_ABOVE: tuple[float, ...] = (1.0, 1.5, 3.0)
#: Theory-free shakers the shaking trials cycle through (trial k of a level uses ``shakers[k % len]``):
#: the energy pump with the adaptive trial length tuned for budgets (:func:`cagesim.physics.pump.BudgetPumpShaker`;
#: measured with ``benchmarks/measure_energy_shakers.py``: at 1.5 × the CPU of the cycle random, ou,
#: sweep, twist — this default before issue 21 — it escapes 67 % at 1.5 × and 100 % at 3 × ``upper · (1 + δ₀)``,
#: against 14 % and 56 %).
DEFAULT_SHAKERS: tuple[str, ...] = (DEFAULT_ENERGY_SHAKER,)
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
    placement : int
        Index of the placement of the free robot (0: the scenario's).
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
    placement: int = 0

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
    placement : int
        The placement (0: the scenario's).
    """

    level: EnergyLevel
    shaking: int
    shaking_escapes: int
    escape_rate: float
    wilson95: tuple[float, float]
    invalid: int
    replay: str | None
    max_slack: float
    placement: int = 0


#: The progress event of energy campaigns: the common pipeline's.
EnergyProgress = CampaignProgress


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
        Escapes at levels with ``E_inject < lower · (1 − δ)`` (measured δ): the goal is 0. With
        several placements, each placement's own ``lower`` and measured δ (the largest
        ``slack / E_inject`` of its trials; :attr:`delta` is the largest of them).
    replay_escape_rate : float or None
        Share of the replays above ``upper · (1 + δ₀)`` that escaped (None: no replay above).
    shaking_escape_rate_above : float or None
        Share of the theory-free trials above ``upper · (1 + δ₀)`` that escaped.
    placements : tuple of dict
        Every placement of the free robot: ``c``, ``status``, ``lower``, ``upper`` (the first is
        the scenario's; ``lower``, ``upper``, ``status`` and ``saddle`` above are its).
    power : dict
        What "0 escapes below the lower bound" is worth: the theory-free escape rates at 1×,
        1.5× and 3× ``upper · (1 + δ₀)`` with Wilson intervals, the implication sentence, and the
        common report's power section (``common``: discovery by margin band, implications).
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
    placements: tuple[dict[str, Any], ...] = ()
    power: dict[str, Any] = dc_field(default_factory=dict)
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
            where = f"p{s.placement} " if len(self.placements) > 1 else ""
            lines.append(
                f"  {where}{s.level.side:5s} E={s.level.e_inject:.5g} ({s.level.factor:g}x): shaking {s.shaking_escapes}/{s.shaking} escaped"
                f"{rep}, invalid {s.invalid}, max slack {s.max_slack:.3g}"
            )
        rates = (self.power or {}).get("rates_above") or {}
        if any(r["trials"] for r in rates.values()):
            lines.append("  shaking escape rate above upper(1+delta): " + ", ".join(
                f"{k} {r['escaped']}/{r['trials']} [{100 * r['wilson95'][0]:.0f}-{100 * r['wilson95'][1]:.0f} %]" for k, r in rates.items() if r["trials"]
            ))
        if rates:
            lines.append("  " + self.power["sentence"])
        for c in self.contradictions:
            lines.append(f"  CONTRADICTION trial {c.trial_id} (seed {c.seed}, {c.shaker}) escaped at t={c.escape_time} with E_inject {c.e_inject:.5g} < lower")
        return lines


def _field_of(sc: Scenario, field: Any) -> tuple[float, float]:
    """The campaign's field: the one given, else the scenario's ``[energy] field``, else
    :data:`analytic.field.DEFAULT_FIELD` ``(0, -1)`` — the same fallback as ``cagesim energy``."""
    if field is None:
        return parse_field(sc.energy.get("field", DEFAULT_FIELD), where=f"{sc.path or sc.name}: energy.field", nonzero=True)
    return parse_field(field, where="field", nonzero=True)


def _levels(
    lower: float, upper: float, scale: float, delta: float, below: Sequence[float], above: Sequence[float], resolution: float = 0.0
) -> list[EnergyLevel]:
    """The levels of one placement. A placement the part falls out of (``upper ≤ resolution``, the
    bounds' tolerance ``tolerance · g · D``: it leaves at no energy the bounds can tell from 0) gets
    no level above: it would escape at any budget and make the escape rates above say nothing."""
    out: list[EnergyLevel] = []
    if math.isinf(lower):  # caged at every energy: all levels are below, as fractions of g·D
        for k in sorted(set(below) | set(above)):
            out.append(EnergyLevel(len(out), float(k * scale), "below", float(k)))
        return out
    ref_lo = lower * (1.0 - delta)
    for k in sorted(below):
        if ref_lo > 0:
            out.append(EnergyLevel(len(out), float(k * ref_lo), "below", float(k)))
    if math.isfinite(upper) and upper > max(resolution, 0.0):  # a placement the part falls out of gets no level above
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


# ---------------------------------------------------------------------------------- labels (workers)
@dataclass(frozen=True)
class EnergyContext:
    """What the label worker needs besides the free robot's placement (picklable)."""

    polygon: Polygon
    fixed: tuple[tuple[float, float], ...]
    radius: float
    field: tuple[float, float]
    tolerance: float


@dataclass(frozen=True, eq=False)
class EnergyLabel:
    """:func:`analytic.escape_energy` of one placement, as plain values."""

    status: str
    lower: float
    upper: float
    scale: float
    saddle: tuple[float, float, float] | None
    path: np.ndarray | None
    tolerance: float
    seconds: float = 0.0


def energy_label(context: EnergyContext, c: tuple[float, float]) -> EnergyLabel:
    """The worker: :func:`analytic.escape_energy` with the free robot at ``c`` (last)."""
    t0 = time.process_time()
    robots = np.vstack([np.asarray(context.fixed, dtype=float).reshape(-1, 2), np.asarray(c, dtype=float)[None, :]])
    e = escape_energy(context.polygon, robots, context.radius, field=context.field, tolerance=context.tolerance)
    saddle = None if e.saddle is None else tuple(float(v) for v in e.saddle)
    path = None if e.path is None else np.array(e.path, dtype=float).reshape(-1, 3)
    return EnergyLabel(
        e.status.value, float(e.lower), float(e.upper), float(e.scale), saddle, path, float(e.tolerance), time.process_time() - t0  # type: ignore[arg-type]
    )


# ---------------------------------------------------------------------------------- planning
def _scenario(scenario: Scenario | str | Path) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)


def _saddle_time(shaker: AdversarialShaker, polygon: Polygon, settings: PhysicsSettings, path: np.ndarray, field: tuple[float, float]) -> float:
    """Reference time (T) at which the replay's plan reaches its highest pose."""
    times = shaker.schedule(polygon, settings)
    du = -(path[:, :2] - path[0, :2]) @ np.asarray(field)
    k = int(np.argmax(du))
    return float(times[min(k, len(times) - 1)])


def _placements(
    sc: Scenario, how: Any, c0: np.ndarray, fixed: np.ndarray, radius: float, settings: CampaignSettings
) -> tuple[list[tuple[float, float]], str, int, int]:
    """The placements of the free robot: the scenario's first, then the sweep.

    ``how``: ``None`` / ``"scenario"`` (the scenario's only), ``"sample"`` (``settings.samples``
    draws of :func:`cagesim.validation.sampling.near_part_sample`), ``"grid:N"`` (the N × N
    samples of an energy map over the same domain), or an ``(m, 2)`` array (a declared design).
    Draws on the part or within ``2r`` of a fixed robot are skipped (counted).
    """
    from cagesim.validation.cage_plan import NEAR_PART, cage_domain
    from cagesim.validation.sampling import near_part_sample

    P = sc.polygon
    first = (float(c0[0]), float(c0[1]))
    if how is None or (isinstance(how, str) and how == "scenario"):
        return [first], "the scenario's placement only", 0, 0
    domain = cage_domain(sc, fixed)
    if isinstance(how, str) and how == "sample":
        pts, _ = near_part_sample(settings.samples, settings.seed, domain, P.to_shapely(), radius, NEAR_PART * P.diameter, float(settings.uniform_share))
        note = f"the scenario's placement, then {settings.samples} draws near the part (near_part_sample, seed {settings.seed})"
    elif isinstance(how, str) and how.startswith("grid:"):
        try:
            n = int(how.split(":", 1)[1])
        except ValueError:
            raise UsageError(f"placements: expected grid:N with N >= 2, got {how!r}") from None
        if n < 2:
            raise UsageError(f"placements: expected grid:N with N >= 2, got {how!r}")
        xs, ys = np.linspace(domain[0], domain[2], n), np.linspace(domain[1], domain[3], n)
        pts = np.array([(x, y) for y in ys for x in xs], dtype=float)
        note = f"the scenario's placement, then the {n} x {n} samples of an energy map over [{domain[0]:.4g}, {domain[2]:.4g}] x [{domain[1]:.4g}, {domain[3]:.4g}]"
    elif isinstance(how, str):
        raise UsageError(f"placements: expected 'scenario', 'sample', 'grid:N' or an (m, 2) array, got {how!r}")
    else:
        pts = np.asarray(how, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or not np.isfinite(pts).all():
            raise UsageError(f"placements: expected an (m, 2) array of finite numbers, got shape {pts.shape}")
        note = f"the scenario's placement, then {len(pts)} declared placements"
    on_part = P.signed_distance(pts) < radius + P.length_tol("contact") if len(pts) else np.zeros(0, dtype=bool)
    near = (np.min(np.linalg.norm(pts[:, None, :] - fixed[None, :, :], axis=2), axis=1) < 2 * radius) if len(fixed) and len(pts) else np.zeros(len(pts), dtype=bool)
    ok = ~on_part & ~near
    return [first, *((float(x), float(y)) for x, y in pts[ok])], note, int(on_part.sum()), int((near & ~on_part).sum())


def plan_energy(
    scenario: Scenario,
    settings: CampaignSettings,
    reason: str = "",
    backend: Backend | None = None,
    on_verdict: Callable[[int, int], None] | None = None,
    *,
    field: Any = None,
    levels: Any = None,
    delta: float = 0.05,
    shakers: Sequence[str] = DEFAULT_SHAKERS,
    replay: bool = True,
    tolerance: float | None = None,
    placements: Any = None,
    keep_steps: bool = True,
) -> Plan:
    """The energy theory's plan for the common pipeline (:data:`cagesim.validation.campaign.THEORIES`).

    Every placement of the free robot (:func:`_placements`) gets :func:`energy_label` (on
    ``backend``) and its levels; every ``(placement, level)`` is one
    :class:`~cagesim.validation.report.SamplePoint`: ``below`` levels are *captured* (an escape
    is a contradiction), with margin ``(lower − E_inject) / g`` (the height the part lacks);
    ``above`` levels are uncaptured (escape kind ``path``), margin ``(E_inject − upper) / g``,
    the replay being their certificate; ``between`` levels are undecided (apart). So the
    common report's discovery by margin band, power statements and implications speak of
    the energy bounds. Task order per point: ``trials`` shaking trials (``shakers`` in turn),
    then the replay. Seeds: placement 0 (the scenario's) ``trial_seed(seed, level, k)``, as
    before sweeps existed; placement ``p > 0`` ``trial_seed(seed, level, k, p)``.
    """
    polygon = scenario.polygon
    f = _field_of(scenario, field)
    _check_options(scenario, settings.trials, delta, settings.max_time, shakers)
    absolute, below, above = _level_factors(levels)
    tol = float(tolerance if tolerance is not None else scenario.energy.get("tolerance", 0.01))
    names = scenario.robot_names
    free_name = settings.free if settings.free in names else names[-1]
    free, fixed_names = free_robot(scenario, free_name)
    phys = PhysicsSettings.derive(polygon, scenario.radius, **dict(scenario.physics))
    probe = build_world(polygon, np.asarray(scenario.robots, dtype=float), scenario.radius, phys, field=f)
    radius = float(probe.radius)
    robots = np.asarray(probe.robots, dtype=float).reshape(-1, 2)
    fi = names.index(free)
    fixed = np.delete(robots, fi, axis=0)
    where, note, on_part, near = _placements(scenario, placements, robots[fi], fixed, radius, settings)
    fixed_t = tuple((float(x), float(y)) for x, y in fixed)
    ctx = EnergyContext(polygon, fixed_t, radius, f, tol)
    runner = backend or SerialBackend()
    labels: list[EnergyLabel] = []
    if on_verdict is not None:
        on_verdict(0, len(where))
    for lab in runner.imap(energy_label, ctx, where):
        labels.append(lab)
        if on_verdict is not None:
            on_verdict(len(labels), len(where))
    g = float(np.hypot(*f))
    context = TrialContext(polygon, fixed_t, radius, phys, (*fixed_names, free))
    points: list[SamplePoint] = []
    tasks: list[TrialTask] = []
    per_placement: list[tuple[EnergyLevel, ...]] = []
    point_of: list[tuple[int, int]] = []
    for p, (c, lab) in enumerate(zip(where, labels)):
        lvls = _levels(lab.lower, lab.upper, lab.scale, delta, below, above, lab.tolerance * lab.scale) if absolute is None else _placed(lab.lower, lab.upper, lab.scale, delta, absolute)
        per_placement.append(tuple(lvls))
        sh = None
        if replay and lab.path is not None:
            sh = AdversarialShaker.from_pose_path(lab.path, context.robots_with(c), field=f)
        plan_budget = lab.upper * (1.0 + delta) if lab.path is not None else None
        for lv in lvls:
            i = len(points)
            point_of.append((p, lv.index))
            if lv.side == "below":
                pt = SamplePoint(i, c, True, None, (lab.lower - lv.e_inject) / g if math.isfinite(lab.lower) else math.inf)
            elif lv.side == "above":
                pt = SamplePoint(i, c, False, EscapeKind.PATH, (lv.e_inject - lab.upper) / g)
            else:
                pt = SamplePoint(i, c, False, None, 0.0, undecided=True, gap=max(lab.upper - lab.lower, 0.0) / g)
            points.append(pt)

            def seed_of(k: int, level: int = lv.index, placement: int = p) -> int:
                return trial_seed(settings.seed, level, k) if placement == 0 else trial_seed(settings.seed, level, k, placement)

            for k in range(settings.trials):
                tasks.append(TrialTask(
                    len(tasks), i, c, TrialKind.RANDOM, k, seed_of(k), float(settings.max_time), captured=pt.captured,
                    shaker=shakers[k % len(shakers)], field=f, energy_budget=lv.e_inject, level=lv.index, keep_steps=keep_steps,
                ))
            if sh is not None and lab.path is not None:
                pb = plan_budget if lv.e_inject < (plan_budget or math.inf) else lv.e_inject
                rsh = AdversarialShaker(sh.poses, sh.translation, sh.path, field=f, energy_budget=pb)
                duration = rsh.planned_duration(polygon, phys)
                if lv.side == "below":
                    duration = min(duration, _saddle_time(rsh, polygon, phys, lab.path, f) + 5.0)
                tasks.append(TrialTask(
                    len(tasks), i, c, TrialKind.CERTIFICATE, 0, seed_of(settings.trials), float(duration), rsh.poses, rsh.translation, rsh.path,
                    captured=pt.captured, field=f, energy_budget=lv.e_inject, plan_budget=pb, level=lv.index, keep_steps=keep_steps,
                ))
    theory_note = (
        f"escape energy under field ({f[0]:g}, {f[1]:g}), tolerance {tol:g} g·D; levels "
        + (f"absolute {list(absolute)}" if absolute is not None else f"below {list(below)} x lower·(1-δ₀), above {list(above)} x upper·(1+δ₀)")
        + f", δ₀ = {delta:g}; shakers {', '.join(shakers)}; replay {'on' if replay else 'off'}; placements: {note}"
    )
    design = {"uniform_share": 1.0, "uniform": len(where), "band_edges": [], "band_counts": [], "note": note, "near_part": 0.0, "near_count": 0}
    info = campaign_info(
        scenario, settings, cage_domain_of(scenario, fixed), radius, (on_part, near), len(tasks), design,
        theory=Theory.ENERGY.value, free=free, labels=(*fixed_names, free), theory_note=theory_note,
    )
    info = replace(info, shaker="+".join(shakers))
    extra = {
        "field": f, "delta": float(delta), "labels": tuple(labels), "levels": tuple(per_placement), "point_of": tuple(point_of),
        "placements": tuple(where), "tolerance": tol, "replay": bool(replay),
    }
    plan = Plan(info, settings, None, None, tuple(points), tuple(tasks), context, Theory.ENERGY, extra)
    extra["log"] = energy_log_extras(plan)  # read by CampaignLog: the energy log's prediction, metadata, escape path
    return plan


def _energy_plugin(scenario: Scenario, settings: CampaignSettings, reason: str, backend: Any, on_verdict: Any, **options: Any) -> Plan:
    return plan_energy(scenario, settings, reason, backend, on_verdict, **options)


def _energy_analysis(plan: Plan, records: Any) -> dict[str, Any]:
    """The energy section of the common report (:attr:`ValidationReport.theory_section`): the
    :class:`EnergyReport` as a dict without its timings and its trial list (the log keeps those
    on :data:`REPORT_TOPIC` and the trial records), and without the common power section it
    repeats."""
    d = _report(plan.info.scenario, plan, None, records).to_dict(timing=False)
    d.pop("trials")
    return d


def _log_energy_report(sc: Scenario, plan: Plan, campaign_log: Any, common: Any, records: Any) -> None:
    """The energy report on :data:`REPORT_TOPIC` of the campaign log, without timings (the same
    bytes whatever ran the trials, and when)."""
    rep = energy_report(sc, plan, common, records)
    campaign_log.writer.write_json(REPORT_TOPIC, rep.to_dict(timing=False), campaign_log.writer.next_start_ns, schema=REPORT_SCHEMA)


def _write_energy_report(report: EnergyReport, folder: Path, *, timing: bool) -> None:
    """``folder/energy_report.json`` (created with its folder)."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "energy_report.json").write_text(json.dumps(report.to_dict(timing=timing), indent=1, allow_nan=False) + "\n", encoding="utf-8")


def _energy_files(sc: Scenario, plan: Plan, common: Any, records: Any, folder: Path) -> None:
    """``validate(theory="energy", report_dir=…)``: the energy report beside the common one
    (no timings: the common pipeline measures none of its own)."""
    _write_energy_report(energy_report(sc, plan, common, records), folder, timing=False)


# the energy theory in the common pipeline's registry: its full report goes on REPORT_TOPIC of the
# log and into energy_report.json, whichever of validate_energy and validate(theory="energy") ran it
THEORIES[Theory.ENERGY] = TheoryPlugin(_energy_plugin, _energy_analysis, finish=_log_energy_report, files=_energy_files)


def cage_domain_of(scenario: Scenario, fixed: np.ndarray) -> tuple[float, float, float, float]:
    from cagesim.validation.cage_plan import cage_domain

    return cage_domain(scenario, fixed)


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
    placements: Any = None,
    samples: int | None = None,
    free: str | None = None,
    resume: bool = False,
    on_result: Callable[[Any], None] | None = None,
) -> EnergyReport:
    """Run an energy campaign (module docstring) through the common campaign pipeline and return its report.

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
        Levels are placed per placement, against its own bounds.
    trials : int
        Theory-free shaking trials per level and placement (≥ 0).
    seed : int
        Run seed (:func:`plan_energy` gives the streams).
    backend : Backend, optional
        Default in-process (:class:`~cagesim.validation.backends.SerialBackend`); not closed here.
        It runs the escape energies of the placements and the trials.
    log : path, optional
        MCAP log, a validation log of the common pipeline (``/validation/*`` topics, resumable)
        with every trial's trajectory (every :data:`~cagesim.validation.tasks.FINDING_LOG_EVERY`
        steps: ``/cagesim/tf``, ``/cagesim/metrics``, ``/cagesim/wrench`` and the energy per unit
        mass on ``/cagesim/energy``: kinetic, ``U − U₀``, total and the budget), the start record
        of each with its field, ``energy_budget`` and ``energy_lower``, the first placement's bounds
        as ``prediction.json`` and its path as ``escape_path.json`` (attachments), metadata
        ``campaign = energy``, and this report on :data:`REPORT_TOPIC`.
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
        Called with an :class:`EnergyProgress` (:class:`cagesim.validation.run.CampaignProgress`)
        as the campaign advances.
    placements : optional
        The sweep (:func:`_placements`): ``None`` / ``"scenario"`` (default: the scenario's
        placement only), ``"sample"``, ``"grid:N"`` or an ``(m, 2)`` array of placements of the
        free robot; the scenario's placement always comes first.
    samples : int, optional
        Draws for ``placements="sample"`` (default ``[sampling] samples`` or 400).
    free : str, optional
        The robot the sweep moves (default ``[energy] free``, else ``[validation] free``, if it names a robot, else the last robot).
    resume : bool
        Continue the campaign recorded in ``log`` after a crash or kill -9 (the resumed log
        and report equal an uninterrupted run's, byte for byte).
    on_result : callable, optional
        Called with every trial record after it is logged.

    Returns
    -------
    EnergyReport

    Raises
    ------
    UsageError
        No field, a zero field, no robots, bad levels / trials / shakers / delta / placements.
    """
    from cagesim.validation.run import run_plan

    sc = _scenario(scenario)
    if trials < 0 or not (math.isfinite(max_time) and max_time > 0):
        raise UsageError(f"need trials >= 0, 0 <= delta < 1, max_time > 0; got {trials}, {delta}, {max_time}")
    if len(sc.robots) == 0:
        raise UsageError(f"{sc.path or sc.name}: the scenario gives no robots")
    settings = CampaignSettings(
        samples=int(samples if samples is not None else sc.sampling.get("samples", 400)), trials=int(trials), seed=int(seed), max_time=float(max_time),
        shaker=shakers[0] if shakers and shakers[0] in SHAKERS else "random", free=str(free or sc.energy.get("free") or sc.validation.get("free", "c")), theory="energy",
    )
    runner = backend or SerialBackend()
    plan = plan_energy(sc, settings, "", runner, None, field=field, levels=levels, delta=delta, shakers=shakers, replay=replay,
                       tolerance=tolerance, placements=placements, keep_steps=log is not None)
    analytic_seconds = sum(lab.seconds for lab in plan.extra["labels"])  # CPU seconds of escape_energy, in whichever process ran it
    wall0 = time.perf_counter()

    def finalize(campaign_log: Any, common: Any, records: Any) -> None:
        _log_energy_report(sc, plan, campaign_log, common, records)

    common, records = run_plan(sc, plan, runner, log, resume=resume, progress=progress, on_result=on_result, finalize=finalize)
    report = replace(
        energy_report(sc, plan, common, records),
        analytic_seconds=analytic_seconds, physics_seconds=time.perf_counter() - wall0, backend=runner.describe(),
    )
    if report_dir is not None:
        _write_energy_report(report, Path(report_dir), timing=True)
    return report


def energy_log_extras(plan: Plan) -> dict[str, Any]:
    """What an energy campaign's log adds to a validation log: the first placement's bounds as the
    prediction, metadata ``campaign = energy`` and the escape path attachment."""
    lab: EnergyLabel = plan.extra["labels"][0]
    f = plan.extra["field"]
    prediction = {
        "kind": "escape_energy",
        "status": lab.status,
        "lower": lab.lower,
        "upper": lab.upper,
        "saddle": None if lab.saddle is None else list(lab.saddle),
        "path_poses": 0 if lab.path is None else int(len(lab.path)),
        "field": list(f),
        "robots": plan.context.robots_with(plan.extra["placements"][0]).tolist(),
        "radius": plan.context.radius,
        "tolerance": lab.tolerance,
        "placements": len(plan.extra["placements"]),
    }
    levels0 = plan.extra["levels"][0]
    meta = {
        "campaign": "energy",
        "field": json.dumps(list(f)),
        "energy_levels": json.dumps([lv.e_inject for lv in levels0]),
        "delta_nominal": repr(float(plan.extra["delta"])),
        "seed": str(int(plan.settings.seed)),
    }
    attachments = {}
    if lab.path is not None:
        attachments["escape_path.json"] = json.dumps({"poses": np.asarray(lab.path).tolist()})
    return {"prediction": prediction, "metadata": meta, "attachments": attachments}


def energy_report(sc: Scenario, plan: Plan, common: Any, records: Sequence[Any]) -> EnergyReport:
    """The :class:`EnergyReport` of a campaign from its plan and trial records (order irrelevant)."""
    return _report(sc.name, plan, common, records)


def _report(name: str, plan: Plan, common: Any, records: Sequence[Any]) -> EnergyReport:
    f = plan.extra["field"]
    g = float(np.hypot(*f))
    labels: Sequence[EnergyLabel] = plan.extra["labels"]
    per: Sequence[tuple[EnergyLevel, ...]] = plan.extra["levels"]
    point_of = plan.extra["point_of"]
    delta = float(plan.extra["delta"])
    tasks = {t.trial_id: t for t in plan.tasks}
    trials = []
    for r in sorted(records, key=lambda r: r.trial_id):
        t = tasks[r.trial_id]
        p, _ = point_of[t.point]
        res = r.result
        trials.append(EnergyTrial(
            trial_id=t.trial_id, seed=t.seed, level=t.level, e_inject=float(t.energy_budget or 0.0),
            kind="replay" if t.kind == TrialKind.CERTIFICATE else "shake", shaker="replay" if t.kind == TrialKind.CERTIFICATE else t.shaker,
            outcome=str(res.get("outcome")), escape_time=None if res.get("escape_time") is None else float(res["escape_time"]),
            max_energy=_num_or_nan(res.get("max_energy")), max_potential=_num_or_nan(res.get("max_potential")),
            max_penetration=float(res.get("max_penetration") or 0.0), budget_clamps=int(res.get("budget_clamps") or 0),
            sim_time=float(res.get("sim_time") or 0.0), invalid_reason=res.get("invalid_reason"), placement=p,
        ))
    valid = [t for t in trials if t.outcome != Outcome.INVALID.value]
    measured = max((t.slack(g) / t.e_inject for t in valid if t.e_inject > 0), default=0.0)
    summaries = []
    for p, lvls in enumerate(per):
        for lv in lvls:
            mine = [t for t in trials if t.placement == p and t.level == lv.index]
            shake = [t for t in mine if t.kind == "shake" and t.outcome != Outcome.INVALID.value]
            k = sum(t.escaped for t in shake)
            rep = [t.outcome for t in mine if t.kind == "replay"]
            summaries.append(LevelSummary(
                level=lv, shaking=len(shake), shaking_escapes=k, escape_rate=k / len(shake) if shake else 0.0, wilson95=wilson(k, len(shake)),
                invalid=sum(t.outcome == Outcome.INVALID.value for t in mine), replay=rep[0] if rep else None,
                max_slack=max((t.slack(g) for t in mine if t.outcome != Outcome.INVALID.value), default=0.0), placement=p,
            ))
    lower_of = [lab.lower for lab in labels]
    contradictions = tuple(t for t in trials if t.escaped and t.e_inject < lower_of[t.placement])
    # the measured δ of each placement (its own trials): a placement with a small budget, where the
    # physics' slack weighs more, does not loosen the test at the others (one placement: δ itself)
    delta_of = [0.0] * len(labels)
    for tr in valid:
        if tr.e_inject > 0:
            delta_of[tr.placement] = max(delta_of[tr.placement], tr.slack(g) / tr.e_inject)
    escapes_below = sum(1 for t in trials if t.escaped and t.e_inject < lower_of[t.placement] * (1.0 - delta_of[t.placement]))
    side = {(p, lv.index): lv for p, lvls in enumerate(per) for lv in lvls}
    above = [t for t in valid if side[(t.placement, t.level)].side == "above"]
    rep_above = [t for t in above if t.kind == "replay"]
    shake_above = [t for t in above if t.kind == "shake"]
    lab0 = labels[0]
    return EnergyReport(
        scenario=name, field=f, status=lab0.status, lower=float(lab0.lower), upper=float(lab0.upper), saddle=lab0.saddle,
        radius=float(plan.context.radius), delta_nominal=delta, delta=float(measured), levels=tuple(summaries), trials=tuple(trials),
        contradictions=contradictions, escapes_below=escapes_below,
        replay_escape_rate=(sum(t.escaped for t in rep_above) / len(rep_above)) if rep_above else None,
        shaking_escape_rate_above=(sum(t.escaped for t in shake_above) / len(shake_above)) if shake_above else None,
        placements=tuple(
            {"c": list(c), "status": lab.status, "lower": _jnum(lab.lower), "upper": _jnum(lab.upper)} for c, lab in zip(plan.extra["placements"], labels)
        ),
        power=_energy_power(summaries, trials, per, common),
    )


def _num_or_nan(x: Any) -> float:
    return math.nan if x is None else float(x)


def _jnum(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _energy_power(summaries: Sequence[LevelSummary], trials: Sequence[EnergyTrial], per: Any, common: Any) -> dict[str, Any]:
    """What "0 escapes below the lower bound" is worth: the theory-free escape rate at 1×, 1.5× and
    3× ``upper · (1 + δ₀)`` (pooled over placements, Wilson 95 %), the trials below, and the
    implication; plus the common report's power section (discovery by margin band)."""
    from cagesim.validation.power import _prob_text

    rates: dict[str, dict[str, Any]] = {}
    for factor in DEFAULT_ABOVE:
        rows = [s for s in summaries if s.level.side == "above" and abs(s.level.factor - factor) < 1e-9]
        n, k = sum(s.shaking for s in rows), sum(s.shaking_escapes for s in rows)
        lo, hi = wilson(k, n)
        rates[f"{factor:g}x"] = {"factor": factor, "trials": n, "escaped": k, "rate": (k / n) if n else None, "wilson95": [lo, hi]}
    below = [s for s in summaries if s.level.side == "below"]
    nb = sum(s.shaking for s in below)
    base: dict[str, Any] = rates.get("1x") or {}
    p = float(base["wilson95"][0]) if base.get("trials") else 0.0
    caught = 1.0 - (1.0 - p) ** nb if nb else 0.0
    if base.get("trials"):
        sentence = (
            f"Shaking escaped {base['escaped']}/{base['trials']} trials at 1 x upper·(1 + δ₀) (Wilson 95 % lower bound {_prob_text(p)}). "
            f"Had the lower bound been so wrong that the {nb} shaking trials below it could escape as easily as at 1 x upper, "
            f"at least one would have escaped with probability ≥ {_prob_text(caught)}; a lower bound too high by less is caught less often."
        )
    else:
        sentence = "No shaking trial ran at 1 x upper·(1 + δ₀): nothing can be said about what 0 escapes below the lower bound is worth."
    return {"rates_above": rates, "shaking_below": nb, "caught_if_wrong": caught, "sentence": sentence, "common": common.power if common is not None else {}}
