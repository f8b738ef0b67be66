"""The report of a validation campaign, computed from its records alone.

A campaign produces two kinds of records: one :class:`SamplePoint` per sampled
position of the third robot ``c`` (the analytic verdict and its margin) and one
:class:`TrialRecord` per physics trial. :func:`summarize` turns them into a
frozen :class:`ValidationReport`. Because the report is a pure function of the
records, the same report comes out of an uninterrupted run, a resumed run, any
backend, and a log read back by ``cagesim review``.

Definitions
-----------
theory
    Which analytic side ran (:attr:`CampaignInfo.theory`): ``erickson`` — Erickson et al.'s
    capture region (:func:`analytic.classify`), for a convex part with ``a``, ``b`` touching
    and ``c`` free; ``verify_cage`` — the general verifier (:func:`analytic.verify_cage`), for
    any simple part, any robots and any free robot (:attr:`CampaignInfo.free`).
margin
    ``erickson``: distance from ``c`` to the boundary of the analytic capture region ``X``
    (``capture_region(...).polygons()``): for a captured point, how far ``c`` is
    inside ``X``; for an uncaptured point (in or out of ``X0``), how far it is
    from ``X``. ``inf`` when ``X`` is empty (no boundary to be near).
    ``verify_cage``: a *certified lower bound* on that distance
    (:func:`analytic.free_robot_margin`): the free robot may move this far and keep the
    verdict, proved (capture: re-proved with its obstacle eroded by the margin; escape: the
    path's clearance). A margin band therefore never overstates how far a sample is from
    the verdict's boundary. Bands are fractions of the polygon diameter ``D``
    (:data:`MARGIN_BANDS`).
undecided
    ``verify_cage`` left the sample undecided at its tolerance: reported apart (its own
    confusion row, :attr:`ValidationReport.undecided`), never counted as agreement or as a
    contradiction.
physics escaped
    Some trial of the point ended ``escaped`` (random shaking or the
    certificate replay). ``never``: at least one valid trial and none escaped.
    ``undecided``: every trial was ``invalid``.
contradiction
    Analytically captured, escaped in physics.
certificate failure
    Analytically not captured, but the replay of the analytic escape
    certificate (:class:`cagesim.physics.adversary.AdversarialShaker`) did not escape.
orientation violation
    Analytically captured, but a trial visited an orientation outside
    ``[φ - tol, ψ + tol]`` (``orientation_bounds`` widened by the angular
    equivalent of the penetration tolerance, recorded per point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Iterable, Mapping, NamedTuple, Sequence

__all__ = [
    "EscapeKind",
    "TrialKind",
    "MARGIN_BANDS",
    "margin_band",
    "SamplePoint",
    "TrialRecord",
    "Rate",
    "Contradiction",
    "CertificateFailure",
    "OrientationViolation",
    "InvalidTrial",
    "UndecidedSample",
    "Throughput",
    "CampaignInfo",
    "ValidationReport",
    "summarize",
]


class EscapeKind(StrEnum):
    """How an uncaptured point escapes analytically (Erickson et al., Sec. II)."""

    TRANSLATION = "translation"  # c not in X0: pure translation at θ = 0
    AB = "ab"
    AC = "ac"
    BC = "bc"
    PATH = "path"  # the general verifier's escape path (analytic.verify_cage)


class TrialKind(StrEnum):
    """What drove the polygon in a trial."""

    RANDOM = "random"  # the campaign's theory-free shaker (CampaignInfo.shaker)
    CERTIFICATE = "certificate"  # AdversarialShaker replaying escape_motion
    STRESS = "stress"  # extra, longer theory-free trials of captured samples near the boundary
    GRAVITY = "gravity"  # theory-free shaking under a constant field (clearance theory)


#: Margin band edges as fractions of the diameter D (last band open-ended).
MARGIN_BANDS: tuple[float, ...] = (0.0, 0.005, 0.01, 0.02, 0.05, math.inf)
_BAND_LABELS: tuple[str, ...] = ("<0.5%", "0.5-1%", "1-2%", "2-5%", ">=5%")


def margin_band(fraction: float) -> str:
    """Label of the band holding ``margin / D`` (``"none"`` for an empty region)."""
    if math.isinf(fraction):
        return "none"
    for lo, hi, label in zip(MARGIN_BANDS[:-1], MARGIN_BANDS[1:], _BAND_LABELS):
        if lo <= fraction < hi:
            return label
    return _BAND_LABELS[0]


def _f(x: Any) -> float:
    """JSON value back to float (``None`` stands for ``inf``: JSON has no infinity)."""
    return math.inf if x is None else float(x)


def _jf(x: float) -> float | None:
    return None if math.isinf(x) or math.isnan(x) else float(x)


@dataclass(frozen=True)
class SamplePoint:
    """One sampled position of robot ``c`` and its analytic verdict.

    Attributes
    ----------
    index : int
        Position in the stratified sample (0 .. samples-1); skipped points keep
        their index, so indices of valid points have gaps.
    c : (2,) tuple of float
        World coordinates.
    captured : bool
        ``classify(...).captured``.
    escape_kind : str or None
        :class:`EscapeKind` of the certificate for uncaptured points.
    margin : float
        Distance to the boundary of the capture region (see module docs); ``inf``
        when the region is empty.
    phi, psi : float
        ``orientation_bounds`` for captured points (``-inf``/``inf`` for a full
        turn); NaN for uncaptured points.
    angle_tolerance : float
        Radians added on both sides of ``[phi, psi]`` before a visited
        orientation counts as a violation.
    undecided : bool
        ``verify_cage`` campaigns: the verifier left the sample undecided (``captured`` is
        then False and the sample is reported apart).
    gap : float
        Undecided samples: the gap the verifier left (length); 0 otherwise.
    """

    index: int
    c: tuple[float, float]
    captured: bool
    escape_kind: EscapeKind | None
    margin: float
    phi: float = math.nan
    psi: float = math.nan
    angle_tolerance: float = 0.0
    undecided: bool = False
    gap: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "c": [float(self.c[0]), float(self.c[1])],
            "captured": self.captured,
            "escape_kind": self.escape_kind,
            "margin": _jf(self.margin),
            "phi": None if math.isnan(self.phi) else (("-inf" if self.phi < 0 else "inf") if math.isinf(self.phi) else self.phi),
            "psi": None if math.isnan(self.psi) else (("-inf" if self.psi < 0 else "inf") if math.isinf(self.psi) else self.psi),
            "angle_tolerance": _jf(self.angle_tolerance),
            "undecided": self.undecided,
            "gap": _jf(self.gap),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SamplePoint":
        def ang(x: Any) -> float:
            return math.nan if x is None else float(x)

        return cls(
            index=int(d["index"]),
            c=(float(d["c"][0]), float(d["c"][1])),
            captured=bool(d["captured"]),
            escape_kind=None if d.get("escape_kind") is None else EscapeKind(d["escape_kind"]),
            margin=_f(d.get("margin")),
            phi=ang(d.get("phi")),
            psi=ang(d.get("psi")),
            angle_tolerance=_f(d.get("angle_tolerance", 0.0)),
            undecided=bool(d.get("undecided", False)),
            gap=_f(d.get("gap", 0.0)),
        )


@dataclass(frozen=True)
class TrialRecord:
    """One physics trial of a campaign, as the driver logs it.

    Attributes
    ----------
    trial_id : int
        Position in the campaign's task list (the log's order).
    point : int
        :attr:`SamplePoint.index` of its ``c``.
    kind : str
        :class:`TrialKind`.
    repeat : int
        0 .. K-1 for random trials, 0 for the certificate replay.
    seed : int
        Seed passed to ``run_trial`` (from the run seed and the trial's key).
    log_time : float
        Seconds: where the trial sits on the log's timeline.
    result : dict
        ``TrialResult.to_dict()``.
    """

    trial_id: int
    point: int
    kind: TrialKind
    repeat: int
    seed: int
    log_time: float
    result: Mapping[str, Any]

    @property
    def outcome(self) -> str:
        o = self.result.get("outcome")
        return str(getattr(o, "value", o))

    @property
    def escaped(self) -> bool:
        return self.outcome == "escaped"

    @property
    def invalid(self) -> bool:
        return self.outcome == "invalid"

    def to_dict(self) -> dict[str, Any]:
        return {
            "trial_id": self.trial_id,
            "point": self.point,
            "kind": self.kind,
            "repeat": self.repeat,
            "seed": self.seed,
            "log_time": self.log_time,
            "result": dict(self.result),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "TrialRecord":
        return cls(
            trial_id=int(d["trial_id"]),
            point=int(d["point"]),
            kind=TrialKind(d["kind"]),
            repeat=int(d["repeat"]),
            seed=int(d["seed"]),
            log_time=float(d["log_time"]),
            result=dict(d["result"]),
        )


class Rate(NamedTuple):
    """``escaped`` of ``total`` (``rate`` is ``None`` when ``total`` is 0)."""

    total: int
    escaped: int
    rate: float | None


def _rate(total: int, escaped: int) -> Rate:
    return Rate(total, escaped, (escaped / total) if total else None)


class Contradiction(NamedTuple):
    """Analytically captured, escaped in physics."""

    point: int
    c: tuple[float, float]
    margin: float
    margin_fraction: float  # margin / D
    trial_ids: tuple[int, ...]  # the trials that escaped
    log_times: tuple[float, ...]  # their positions on the log timeline (s)
    escape_times: tuple[float, ...]  # simulation time of each escape (s)


class CertificateFailure(NamedTuple):
    """Analytically not captured, but the certificate replay did not escape."""

    point: int
    c: tuple[float, float]
    escape_kind: EscapeKind
    margin: float
    margin_fraction: float
    trial_id: int
    log_time: float
    outcome: str


class OrientationViolation(NamedTuple):
    """A captured point whose trial left ``[phi - tolerance, psi + tolerance]``."""

    point: int
    c: tuple[float, float]
    trial_id: int
    log_time: float
    theta_min: float
    theta_max: float
    phi: float
    psi: float
    tolerance: float
    excess: float  # radians beyond the widened interval


class UndecidedSample(NamedTuple):
    """A sample the general verifier left undecided, and what physics saw."""

    point: int
    c: tuple[float, float]
    gap: float  # the verifier's remaining gap (length)
    physics: str  # "escaped", "never" or "undecided" (every trial invalid)
    trial_ids: tuple[int, ...]  # its escaping trials (empty when none escaped)


class InvalidTrial(NamedTuple):
    """A trial the harness rejected (penetration beyond its bound, non-finite state)."""

    trial_id: int
    point: int
    kind: TrialKind
    reason: str


class Throughput(NamedTuple):
    """How fast the campaign ran (not part of report equality)."""

    wall_time: float  # seconds the driver spent on trials in this run
    trials: int  # trials run in this run (resumed trials excluded)
    trials_per_second: float | None
    trial_seconds: float  # sum of per-trial wall times over all records
    backend: str
    workers: int


@dataclass(frozen=True)
class CampaignInfo:
    """What the campaign was asked to do (stored in the log's header)."""

    scenario: str
    samples: int
    trials: int  # random trials per point (K)
    seed: int
    max_time: float
    domain: tuple[float, float, float, float]
    diameter: float
    radius: float  # the robot radius the physics used
    skipped_polygon: int  # sampled c inside P ⊕ disc(r)
    skipped_robot: int  # sampled c overlapping a robot
    tasks: int  # trials planned in total
    shaker: str = "random"  # theory-free shaker of the campaign's trials (logs before it: random)
    sampling: Mapping[str, Any] | None = None  # SampleDesign.to_dict() (None: uniform, older logs)
    stress: Mapping[str, Any] | None = None  # stress trials: margin, trials, max_time, shaker (None: off)
    theory: str = "erickson"  # the analytic side: "erickson" (classify) or "verify_cage"
    free: str = "c"  # the sampled robot
    labels: tuple[str, ...] = ("a", "b", "c")  # the fixed robots' names, then the free one's
    theory_note: str = ""  # why Erickson's theory did not apply ('' when it ran)

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}

    def sampling_sentence(self) -> str:
        """How the samples were drawn, in one sentence."""
        from cagesim.validation.sampling import SampleDesign

        if not self.sampling:
            return f"{self.samples} samples drawn uniformly (stratified) over the domain"
        return SampleDesign.from_dict(self.sampling).describe()

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "CampaignInfo":
        return cls(
            scenario=str(d["scenario"]),
            samples=int(d["samples"]),
            trials=int(d["trials"]),
            seed=int(d["seed"]),
            max_time=float(d["max_time"]),
            domain=tuple(float(x) for x in d["domain"]),  # type: ignore[arg-type]
            diameter=float(d["diameter"]),
            radius=float(d["radius"]),
            skipped_polygon=int(d["skipped_polygon"]),
            skipped_robot=int(d["skipped_robot"]),
            tasks=int(d["tasks"]),
            shaker=str(d.get("shaker", "random")),
            sampling=d.get("sampling"),
            stress=d.get("stress"),
            theory=str(d.get("theory", "erickson")),
            free=str(d.get("free", "c")),
            labels=tuple(str(x) for x in d.get("labels", ("a", "b", "c"))),
            theory_note=str(d.get("theory_note", "")),
        )

    def theory_sentence(self) -> str:
        """Which theory ran, in one sentence."""
        if self.theory == "verify_cage":
            fixed = ", ".join(self.labels[:-1]) or "none"
            why = f" ({self.theory_note})" if self.theory_note else ""
            return f"theory: the general cage verifier analytic.verify_cage (free robot {self.free}, fixed {fixed}){why}"
        if self.theory == "clearance":
            return f"theory: certified quality numbers (free robot {self.free}; {self.theory_note})"
        if self.theory == "energy":
            return f"theory: analytic.escape_energy (free robot {self.free}; {self.theory_note})"
        return "theory: Erickson et al.'s capture region (analytic.classify; a, b touching, c free)"


@dataclass(frozen=True)
class ValidationReport:
    """Analytic capture regions checked against physics, point by point.

    Equality ignores :attr:`throughput` (timings differ between runs); every
    other field is a deterministic function of the campaign's records.

    Attributes
    ----------
    info : CampaignInfo
    points : int
        Valid sampled points (not skipped).
    captured_points : int
    trials_run, trials_planned : int
    complete : bool
        Every planned trial has a record.
    confusion : dict
        ``{"captured" | "not_captured" | "undecided": {"escaped" | "never" | "undecided": n}}``
        over points (analytic × physics; the analytic ``undecided`` row only for
        ``verify_cage`` campaigns, the physics ``undecided`` column: every trial invalid).
    undecided_points : int
        Samples the general verifier left undecided (never counted as agreement).
    undecided : tuple of UndecidedSample
        Those samples, with what physics saw.
    contradictions : tuple of Contradiction
        Sorted by decreasing margin (the first is the worst).
    contradictions_by_band : dict
        Count per margin band.
    certificate_failures : tuple of CertificateFailure
    discovery : dict
        ``{"random" | "certificate": {"overall": Rate, "per_trial": Rate (random
        only), "by_kind": {kind: Rate}, "by_band": {band: Rate}}}`` over
        analytically uncaptured points: the share whose escape was found.
    orientation_violations : tuple of OrientationViolation
    orientation_unchecked : int
        Captured samples whose bounds were not checked: ``c`` lies within the
        penetration tolerance of the region's boundary (infinite angular
        tolerance, see :func:`cagesim.validation.campaign.angle_tolerances`).
    invalid_trials : tuple of InvalidTrial
    power : dict
        What the campaign could have caught (:func:`power_section`): theory-free
        discovery on uncaptured samples by band and kind with Wilson 95 % intervals,
        rotation escapes by band, captured samples by band, the distribution of
        time to escape, and the power statements (:mod:`cagesim.validation.power`).
    throughput : Throughput
    theory_section : dict
        A theory plug-in's own analysis (:class:`cagesim.validation.campaign.TheoryPlugin`;
        the clearance theory's Spearman ρ, bands and grown replays); empty for the others.
    """

    info: CampaignInfo
    points: int
    captured_points: int
    trials_run: int
    trials_planned: int
    complete: bool
    confusion: Mapping[str, Mapping[str, int]]
    contradictions: tuple[Contradiction, ...]
    contradictions_by_band: Mapping[str, int]
    certificate_failures: tuple[CertificateFailure, ...]
    discovery: Mapping[str, Mapping[str, Any]]
    orientation_violations: tuple[OrientationViolation, ...]
    orientation_unchecked: int
    invalid_trials: tuple[InvalidTrial, ...]
    power: Mapping[str, Any] = field(default_factory=dict)
    undecided_points: int = 0
    undecided: tuple[UndecidedSample, ...] = ()
    throughput: Throughput = field(compare=False, default=Throughput(0.0, 0, None, 0.0, "none", 0))
    theory_section: Mapping[str, Any] = field(default_factory=dict)

    @property
    def worst_contradiction(self) -> Contradiction | None:
        return self.contradictions[0] if self.contradictions else None

    def contradictions_at(self, min_fraction: float) -> tuple[Contradiction, ...]:
        """Contradictions whose margin is at least ``min_fraction · D``."""
        return tuple(x for x in self.contradictions if x.margin_fraction >= min_fraction)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (``inf`` margins become ``None``)."""
        from cagesim.jsonable import to_jsonable

        out = {
            "info": self.info.to_dict(),
            "points": self.points,
            "captured_points": self.captured_points,
            "trials_run": self.trials_run,
            "trials_planned": self.trials_planned,
            "complete": self.complete,
            "confusion": self.confusion,
            "contradictions": [x._asdict() for x in self.contradictions],
            "contradictions_by_band": self.contradictions_by_band,
            "certificate_failures": [x._asdict() for x in self.certificate_failures],
            "discovery": self.discovery,
            "orientation_violations": [x._asdict() for x in self.orientation_violations],
            "orientation_unchecked": self.orientation_unchecked,
            "invalid_trials": [x._asdict() for x in self.invalid_trials],
            "power": self.power,
            "undecided_points": self.undecided_points,
            "undecided": [x._asdict() for x in self.undecided],
            "throughput": self.throughput._asdict(),
        }
        if self.theory_section:  # a theory plug-in's own analysis (the clearance theory's quality check)
            out["theory_section"] = self.theory_section
        return to_jsonable(out)


def _unchecked(p: SamplePoint) -> bool:
    """Captured sample whose orientation bounds cannot be checked (no bounds, or infinite tolerance)."""
    return math.isnan(p.phi) or math.isnan(p.psi) or math.isinf(p.angle_tolerance)


def summarize(
    info: CampaignInfo,
    points: Sequence[SamplePoint],
    trials: Iterable[TrialRecord],
    throughput: Throughput | None = None,
) -> ValidationReport:
    """The report of a campaign from its records (order of ``trials`` is irrelevant).

    Parameters
    ----------
    info : CampaignInfo
    points : sequence of SamplePoint
        The valid sampled points.
    trials : iterable of TrialRecord
        Completed trials (a partial set gives a partial report, ``complete`` false).
    throughput : Throughput, optional
    """
    records = sorted(trials, key=lambda r: r.trial_id)
    tally = _Tally(info.diameter)
    by_point: dict[int, list[TrialRecord]] = {p.index: [] for p in points}
    for r in records:
        if r.point in by_point:
            by_point[r.point].append(r)
    for p in points:
        tally.add_point(p, by_point[p.index])
    tally.contradictions.sort(key=lambda x: (-x.margin, x.point))
    if throughput is None:
        throughput = Throughput(0.0, 0, None, sum(float(r.result.get("wall_time", 0.0)) for r in records), "none", 0)
    contradictions, failures, violations, invalid = tally.contradictions, tally.failures, tally.violations, tally.invalid
    confusion, discovery, band_counts = tally.confusion, tally.discovery(), tally.band_counts
    if info.theory != "verify_cage":  # Erickson's theory decides every valid sample
        confusion = {k: v for k, v in confusion.items() if k != "undecided"}
    return ValidationReport(
        info=info,
        points=len(points),
        captured_points=sum(p.captured for p in points),
        trials_run=len(records),
        trials_planned=info.tasks,
        complete=len(records) == info.tasks,
        confusion=confusion,
        contradictions=tuple(contradictions),
        contradictions_by_band={b: n for b, n in band_counts.items() if n or b != "none"},
        certificate_failures=tuple(failures),
        discovery=discovery,
        orientation_violations=tuple(violations),
        orientation_unchecked=sum(1 for p in points if p.captured and _unchecked(p)),
        invalid_trials=tuple(invalid),
        power=power_section(info, tally.found, tally.escape_times, tally.captured_margins),
        undecided_points=sum(1 for p in points if p.undecided),
        undecided=tuple(tally.undecided),
        throughput=throughput,
    )


class _Tally:
    """What :func:`summarize` accumulates point by point (the report's counters and findings)."""

    def __init__(self, diameter: float) -> None:
        self.D = diameter
        self.confusion = {k: {"escaped": 0, "never": 0, "undecided": 0} for k in ("captured", "not_captured", "undecided")}
        self.undecided: list[UndecidedSample] = []
        self.contradictions: list[Contradiction] = []
        self.failures: list[CertificateFailure] = []
        self.violations: list[OrientationViolation] = []
        self.invalid: list[InvalidTrial] = []
        bands = [*_BAND_LABELS, "none"]
        self.disc: dict[str, dict[str, dict[str, list[int]]]] = {
            s: {"by_kind": {k.value: [0, 0] for k in EscapeKind}, "by_band": {b: [0, 0] for b in bands}, "overall": {"_": [0, 0]}}
            for s in ("random", "certificate")
        }
        self.per_trial = [0, 0]
        self.band_counts = {b: 0 for b in bands}
        # for the power section: (band, kind, found by theory-free shaking) per uncaptured sample,
        # the escape times of those trials, and the margins / D of the captured samples
        self.found: list[tuple[str, str, bool]] = []
        self.escape_times: list[float] = []
        self.captured_margins: list[float] = []

    def add_point(self, p: SamplePoint, rs: list[TrialRecord]) -> None:
        """Count one sample point and its trials."""
        for r in rs:
            if r.invalid:
                self.invalid.append(InvalidTrial(r.trial_id, r.point, r.kind, str(r.result.get("invalid_reason") or "")))
        valid = [r for r in rs if not r.invalid]
        escaped = [r for r in valid if r.escaped]
        row = self.confusion["undecided" if p.undecided else "captured" if p.captured else "not_captured"]
        physics = "escaped" if escaped else "never" if valid else "undecided"
        if escaped or valid or rs:
            row[physics] += 1
        if p.undecided:  # apart: neither agreement nor contradiction
            self.undecided.append(UndecidedSample(p.index, p.c, p.gap, physics, tuple(r.trial_id for r in escaped)))
            return
        frac = p.margin / self.D if self.D > 0 else math.inf
        band = margin_band(frac)
        if p.captured:
            self._captured(p, valid, escaped, frac, band)
        else:
            self._uncaptured(p, valid, frac, band)

    def _captured(self, p: SamplePoint, valid: list[TrialRecord], escaped: list[TrialRecord], frac: float, band: str) -> None:
        """Contradictions (escaped although captured) and orientation-bound violations."""
        self.captured_margins.append(frac)
        if escaped:
            self.contradictions.append(
                Contradiction(
                    p.index,
                    p.c,
                    p.margin,
                    frac,
                    tuple(r.trial_id for r in escaped),
                    tuple(r.log_time for r in escaped),
                    tuple(_f(r.result.get("escape_time")) for r in escaped),
                )
            )
            self.band_counts[band] += 1
        lo, hi = p.phi - p.angle_tolerance, p.psi + p.angle_tolerance
        for r in valid:
            tmin, tmax = float(r.result.get("theta_min", 0.0)), float(r.result.get("theta_max", 0.0))
            excess = max(lo - tmin, tmax - hi, 0.0)
            if excess > 0:
                self.violations.append(
                    OrientationViolation(p.index, p.c, r.trial_id, r.log_time, tmin, tmax, p.phi, p.psi, p.angle_tolerance, excess)
                )

    def _uncaptured(self, p: SamplePoint, valid: list[TrialRecord], frac: float, band: str) -> None:
        """Escape discovery by source (random shaking, certificate replay) and failed certificates."""
        kind = p.escape_kind or EscapeKind.TRANSLATION
        rand = [r for r in valid if r.kind == TrialKind.RANDOM]
        cert = [r for r in valid if r.kind == TrialKind.CERTIFICATE]
        for source, rs_ in (("random", rand), ("certificate", cert)):
            if not rs_:
                continue
            hit = int(any(r.escaped for r in rs_))
            d = self.disc[source]
            for bucket in (d["by_kind"][kind], d["by_band"][band], d["overall"]["_"]):
                bucket[0] += 1
                bucket[1] += hit
        self.per_trial[0] += len(rand)
        self.per_trial[1] += sum(r.escaped for r in rand)
        if rand:
            self.found.append((band, str(kind), any(r.escaped for r in rand)))
            self.escape_times.extend(_f(r.result.get("escape_time")) for r in rand if r.escaped)
        for r in cert:
            if not r.escaped:
                self.failures.append(CertificateFailure(p.index, p.c, kind, p.margin, frac, r.trial_id, r.log_time, r.outcome))

    def discovery(self) -> dict[str, dict[str, Any]]:
        """The discovery rates (``overall``, ``by_kind``, ``by_band``; ``per_trial`` for random shaking)."""
        out: dict[str, dict[str, Any]] = {}
        for source, d in self.disc.items():
            out[source] = {
                "overall": _rate(*d["overall"]["_"]),
                "by_kind": {k: _rate(*v) for k, v in d["by_kind"].items()},
                "by_band": {b: _rate(*v) for b, v in d["by_band"].items() if v[0] or b != "none"},
            }
        out["random"]["per_trial"] = _rate(*self.per_trial)
        return out


def _wilson_row(hits: Sequence[bool]) -> dict[str, Any]:
    from cagesim.validation.power import wilson

    k, n = int(sum(hits)), len(hits)
    lo, hi = wilson(k, n)
    return {"found": k, "total": n, "rate": (k / n) if n else None, "low": lo, "high": hi}


#: Margins (fraction of D) at which :func:`implications` states what a wrong capture verdict would have cost.
IMPLICATION_MARGINS: tuple[float, ...] = (0.005, 0.01, 0.02, 0.05)


def implications(found: Sequence[tuple[str, str, bool]]) -> list[dict[str, Any]]:
    """Per margin ``m`` (:data:`IMPLICATION_MARGINS`): discovery over the uncaptured samples at margin
    ``≥ m`` with its Wilson 95 % interval, and the sentence "a wrong capture verdict at margin ≥ m
    would have been seen with probability ≥ p" (``p`` the interval's lower bound;
    :func:`cagesim.validation.power.implication`)."""
    from cagesim.validation.power import implication

    out = []
    for m in IMPLICATION_MARGINS:
        keep = [b for lo, b in zip(MARGIN_BANDS[:-1], _BAND_LABELS) if lo >= m]
        row = _wilson_row([f for bb, _, f in found if bb in keep])
        out.append({"margin": m, **row, "sentence": implication(f"margin ≥ {100 * m:g} % D", row["found"], row["total"])})
    return out


def power_section(
    info: CampaignInfo,
    found: Sequence[tuple[str, str, bool]],
    escape_times: Sequence[float],
    captured_margins: Sequence[float],
) -> dict[str, Any]:
    """The report's ``power`` section (see :mod:`cagesim.validation.power` for the statement's assumptions).

    Parameters
    ----------
    found : sequence of (band, escape kind, found)
        One per analytically uncaptured sample with theory-free trials.
    escape_times : sequence of float
        Times to escape (T) of the escaping theory-free trials on those samples.
    captured_margins : sequence of float
        Margins / D of the captured samples.
    """
    from cagesim.validation.power import DEFAULT_DELTAS, escape_time_summary, power_statement

    bands = list(_BAND_LABELS)
    rotation = {EscapeKind.AB.value, EscapeKind.AC.value, EscapeKind.BC.value}
    by_band = {b: _wilson_row([f for bb, _, f in found if bb == b]) for b in bands}
    by_kind = {k.value: _wilson_row([f for _, kk, f in found if kk == k.value]) for k in EscapeKind}
    rot = {b: _wilson_row([f for bb, kk, f in found if bb == b and kk in rotation]) for b in bands}
    at_least = {
        "margin >= 1% D": _wilson_row([f for bb, _, f in found if bb in ("1-2%", "2-5%", ">=5%")]),
        "rotation, margin >= 1% D": _wilson_row([f for bb, kk, f in found if bb in ("1-2%", "2-5%", ">=5%") and kk in rotation]),
    }
    captured_by_band = {b: 0 for b in bands}
    for m in captured_margins:
        b = margin_band(m)
        if b in captured_by_band:
            captured_by_band[b] += 1
    low = {b: float(r["low"]) if r["total"] else 0.0 for b, r in by_band.items()}
    statements = [power_statement(d, captured_margins, low, margin_band, f"theory-free shaking ({info.shaker})").to_dict() for d in DEFAULT_DELTAS]
    return {
        "implications": implications(found),
        "shaker": info.shaker,
        "sampling": info.sampling_sentence(),
        "bands": bands,
        "discovery": by_band,
        "by_kind": by_kind,
        "rotation": rot,
        "at_least": at_least,
        "captured_by_band": captured_by_band,
        "escape_times": escape_time_summary(escape_times, info.max_time),
        "statements": statements,
    }
