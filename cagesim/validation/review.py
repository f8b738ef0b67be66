"""Review of a run log: what the run was, outcome counts, per-trial rows, and the re-check of
every logged outcome against the logged analytic prediction.

:func:`review_log` does the work and returns a frozen :class:`Review`; the
``cagesim review`` command only prints it. Extra sections (e.g. a validation report read
from its own topics, available in ``Review.topics``) come from the section functions passed
to :func:`review_log` (default: :data:`BUILTIN_SECTIONS`, today :func:`validation_section`);
there is no registry and nothing happens at import time. The command prints every section
and includes it in ``--json``.

Two checks are made per trial: the logged outcome against the logged prediction
(:func:`cagesim.validation.prediction.agreement`), and the logged prediction itself, re-derived
from the trial's logged polygon, robots and radius with :func:`analytic.classify`
(:func:`rederive`) — so a log whose prediction does not match its own geometry is caught.

Only real disagreements are listed as such: a *contradiction* (escaped although
predicted captured) and an *invalid* trial (it checks nothing). An *unconfirmed*
trial — predicted not captured, not escaped within the time limit — is not one: the
prediction says an escape exists, and random shaking may simply not find it; those
are counted (``Review.unconfirmed``, ``Review.agreements``), listed per trial only
on request.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Sequence

from analytic import CaptureProblem, GeometryError, Polygon, classify, verify_cage
from cagesim.logs.format import EmptyLogError
from cagesim.logs.reader import JsonMessage, LogData, TrialLog, read_log
from cagesim.physics.trial import Outcome
from cagesim.validation.log import TOPIC_CAMPAIGN, read_validation
from cagesim.validation.prediction import Agreement, Prediction, PredictionKind, agreement

__all__ = [
    "Review", "TrialRow", "ReviewSection", "SectionFunction", "review_log", "validation_section", "BUILTIN_SECTIONS",
    "review_to_dict", "rederive", "DISAGREEMENTS",
]


@dataclass(frozen=True)
class TrialRow:
    """One trial in the review (``outcome`` None: no end record in the file)."""

    trial_id: int
    seed: int | None
    outcome: Outcome | None
    escape_time: float | None
    sim_time: float | None
    theta_min: float | None
    theta_max: float | None
    max_penetration: float | None
    logged_steps: int
    predicted: str | None
    agreement: Agreement | None
    invalid_reason: str | None = None
    #: The logged capture verdict re-derived from the logged polygon, robots and radius:
    #: True (same verdict), False (differs: the log's prediction is stale or wrong), None (n/a).
    prediction_rederived: bool | None = None


@dataclass(frozen=True)
class ReviewSection:
    """An extra section: a table (``columns``, ``rows``), lines of text, and its JSON form.

    ``data`` holds the section's own result object when it has one (the
    :class:`~cagesim.validation.report.ValidationReport` of :func:`validation_section`), for
    front ends that render it themselves; it is not part of the JSON form.
    """

    title: str
    columns: Sequence[str] = ()
    rows: Sequence[Sequence[Any]] = ()
    lines: Sequence[str] = ()
    json: Any = None
    data: Any = None


@dataclass(frozen=True)
class Review:
    """Everything ``cagesim review`` shows.

    Attributes
    ----------
    path : str
    log : LogData
        The data read (trajectories for plots are in ``log.trials``).
    scenario : str or None
        Scenario name (metadata) — the TOML text is ``log.run.scenario_toml``.
    version : str or None
    settings : dict or None
    prediction : object or None
        The run's prediction (attachment).
    counts : dict of str to int
        Trials per outcome (``incomplete``: no end record).
    rows : tuple of TrialRow
    disagreements : tuple of TrialRow
        Rows whose agreement is ``contradiction`` or ``invalid`` (see :data:`DISAGREEMENTS`).
    unconfirmed : tuple of TrialRow
        Rows whose agreement is ``unconfirmed`` (predicted escape not found by the shaking).
    agreements : dict of str to int
        Trials per :class:`~cagesim.validation.prediction.Agreement` value (complete trials only).
    topics : dict of str to list of JsonMessage
        Every other JSON topic of the log (for sections added by other modules).
    sections : tuple of ReviewSection
        Filled by the registered section functions.
    """

    path: str
    log: LogData
    scenario: str | None
    version: str | None
    settings: dict[str, Any] | None
    prediction: Any
    counts: dict[str, int]
    rows: tuple[TrialRow, ...]
    disagreements: tuple[TrialRow, ...]
    topics: dict[str, list[JsonMessage]] = field(default_factory=dict)
    unconfirmed: tuple[TrialRow, ...] = ()
    agreements: dict[str, int] = field(default_factory=dict)
    sections: tuple[ReviewSection, ...] = ()

    @property
    def truncated(self) -> bool:
        return self.log.truncated


#: The agreements that are real disagreements with the prediction (listed by ``cagesim review``).
DISAGREEMENTS = (Agreement.CONTRADICTION, Agreement.INVALID)

#: ``fn(review) -> ReviewSection | None``: an extra section of a review (None: not applicable).
SectionFunction = Callable[[Review], ReviewSection | None]


def _strip_timing(report: Any) -> dict[str, Any]:
    return {k: v for k, v in report.items() if k != "throughput"}


def validation_section(review: Review) -> ReviewSection | None:
    """The section of a validation log (``None`` for other logs).

    The report is recomputed from the logged records and compared with the
    report logged at the end of the run (``matches_logged``; ``None`` when the
    run did not finish — the recomputed report then covers the trials recovered).
    ``lines`` holds the verdict of that comparison, ``data`` the recomputed
    :class:`~cagesim.validation.report.ValidationReport`.
    """
    if not review.topics.get(TOPIC_CAMPAIGN):
        return None
    found = read_validation(review.log)
    report = found.summarize()
    data = report.to_dict()
    matches = None if found.report is None else _strip_timing(found.report) == _strip_timing(data)
    if matches is None:
        note = f"the run did not finish: report of the {report.trials_run} recovered trials (of {report.trials_planned})"
    elif matches:
        note = "the report recomputed from the logged records matches the one logged at the end of the run"
    else:
        note = "WARNING: the report recomputed from the logged records differs from the one logged at the end of the run"
    return ReviewSection(
        title="validation campaign",
        lines=[note],
        json={"report": data, "logged": found.report is not None, "matches_logged": matches, "lost": found.lost},
        data=report,
    )


def _num(x: Any) -> str:
    return "∞" if x is None else f"{float(x):.5g}"


def energy_section(review: Review) -> ReviewSection | None:
    """The section of an energy-campaign log (``None`` for other logs).

    Recounts, from the logged trials alone (start records: ``energy_budget``; end records:
    outcome), the escapes with ``E_inject < lower`` (contradictions) and checks that they are
    the ones the logged report (:data:`cagesim.validation.energy_campaign.REPORT_TOPIC`) lists;
    then summarises that report.
    """
    from cagesim.validation.energy_campaign import REPORT_TOPIC

    pred = review.log.run.prediction
    if not (isinstance(pred, dict) and pred.get("kind") == "escape_energy"):
        return None
    lower = pred.get("lower")
    lower = math.inf if lower is None else float(lower)
    sweep = int(pred.get("placements") or 1) > 1  # a sweep: each trial is judged against its own placement's lower bound

    def lower_of(t: Any) -> float:
        if sweep and "energy_lower" in t.start:
            v = t.start["energy_lower"]
            return math.inf if v is None else float(v)
        return lower

    budgets = [(t.trial_id, t.energy_budget, t.result, lower_of(t)) for t in review.log.trials]
    recount = sorted(i for i, e, r, lo in budgets if r is not None and e is not None and r.outcome.value == "escaped" and e < lo)
    msgs = review.topics.get(REPORT_TOPIC) or []
    logged = msgs[-1].data if msgs else None
    lines: list[str] = []
    if isinstance(logged, dict):
        said = sorted(int(c["trial_id"]) for c in logged.get("contradictions") or [])
        lines.append(
            f"escape energy {logged.get('status')}: lower {lower:.5g}, upper {_num(pred.get('upper'))} under field {pred.get('field')}; "
            f"measured δ {float(logged.get('delta', math.nan)):.3g}, escapes below lower·(1 − δ): {logged.get('escapes_below')}"
        )
        for lv in logged.get("levels") or []:
            level = lv.get("level") or {}
            lines.append(
                f"  {level.get('side', '?'):5s} E = {float(level.get('e_inject', math.nan)):.5g}: shaking {lv.get('shaking_escapes')}/{lv.get('shaking')} escaped"
                + (f", replay {lv.get('replay')}" if lv.get("replay") else "")
            )
        agree = said == recount
        lines.append(
            f"contradictions (escape with E_inject < lower) recounted from the trials: {len(recount)} — "
            + ("the same as the logged report" if agree else f"WARNING: the logged report lists {said}")
        )
    else:
        agree = None
        lines.append(f"the run did not finish (no report logged): {len(recount)} contradictions among the {len(budgets)} trials recovered")
    for i in recount[:10]:
        lines.append(f"  CONTRADICTION: trial {i} escaped with a budget below lower")
    return ReviewSection(
        title="energy campaign",
        lines=lines,
        json={"report": logged, "contradictions_recounted": recount, "matches_logged": agree},
        data=logged,
    )


#: The sections :func:`review_log` adds when not told otherwise, in order.
BUILTIN_SECTIONS: tuple[SectionFunction, ...] = (validation_section, energy_section)


def rederive(trials: Sequence[TrialLog], run_prediction: Any) -> list[bool | None]:
    """Recompute each trial's capture verdict from its logged geometry; compare with its prediction.

    Uses every start record's ``polygon``, ``robots``, ``radius`` and ``labels`` (a, b, c)
    and :func:`analytic.classify` — one classification per distinct (polygon, a, b, r),
    vectorised over the trials' ``c``; general-verifier predictions (kind ``cage``) are
    recomputed with :func:`analytic.verify_cage` at the logged robots and radius, once per
    distinct placement. Per trial: True (same verdict as logged), False (differs), None (no
    decided prediction, its geometry missing, or the verifier now undecided).
    """
    out: list[bool | None] = [None] * len(trials)
    groups: dict[Any, list[tuple[int, Any, bool]]] = {}
    cages: dict[Any, list[tuple[int, str]]] = {}
    for i, t in enumerate(trials):
        start = t.start
        pred = Prediction.from_dict(start.get("prediction", run_prediction))
        if pred is not None and pred.kind is PredictionKind.CAGE and pred.status in ("captured", "escapes") and "polygon" in start:
            ckey = (json.dumps(start["polygon"]), json.dumps([list(p) for p in pred.robots or ()]), float(pred.radius or 0.0))
            cages.setdefault(ckey, []).append((i, str(pred.status)))
            continue
        labels, robots = start.get("labels"), start.get("robots")
        if pred is None or pred.kind is not PredictionKind.CAPTURE or pred.captured is None:
            continue
        if not (isinstance(labels, list) and isinstance(robots, list) and {"a", "b", "c"} <= set(labels)):
            continue
        try:
            a, b, c = (robots[labels.index(n)] for n in ("a", "b", "c"))
            key = (json.dumps(start["polygon"]), json.dumps(a), json.dumps(b), float(start.get("radius", 0.0)))
        except (KeyError, IndexError, TypeError, ValueError):
            continue
        groups.setdefault(key, []).append((i, c, pred.captured))
    for (cpoly, crobots, cradius), cmembers in cages.items():
        try:
            status = verify_cage(Polygon.from_points(json.loads(cpoly)), json.loads(crobots), cradius).status.value
        except (GeometryError, TypeError, ValueError):
            continue
        for i, said in cmembers:
            out[i] = None if status == "undecided" else status == said
    if not groups:
        return out
    for (poly, a, b, radius), members in groups.items():
        try:
            problem = CaptureProblem(Polygon.from_points(json.loads(poly)), json.loads(a), json.loads(b), radius=radius)
            verdicts = classify(problem, [m[1] for m in members]).captured
        except (GeometryError, TypeError, ValueError):
            continue
        for (i, _, logged), v in zip(members, verdicts):
            out[i] = bool(v) == logged
    return out


def _row(t: TrialLog, run_prediction: Any, again: bool | None) -> TrialRow:
    pred = Prediction.from_dict(t.start.get("prediction", run_prediction))
    predicted = None if pred is None or pred.expected is None else pred.expected.value
    r = t.result
    if r is None:
        return TrialRow(t.trial_id, t.seed, None, None, None, None, None, None, len(t.poses), predicted, None, None, again)
    return TrialRow(
        trial_id=t.trial_id,
        seed=t.seed,
        outcome=r.outcome,
        escape_time=r.escape_time,
        sim_time=r.sim_time,
        theta_min=r.theta_min,
        theta_max=r.theta_max,
        max_penetration=r.max_penetration,
        logged_steps=len(t.poses),
        predicted=predicted,
        agreement=agreement(pred, r.outcome),
        invalid_reason=r.invalid_reason,
        prediction_rederived=again,
    )


def review_log(path: str | Path, data: LogData | None = None, sections: Sequence[SectionFunction] | None = None) -> Review:
    """Read ``path`` (or use ``data`` already read) and build its :class:`Review`.

    ``sections``: the section functions to run, in order (default :data:`BUILTIN_SECTIONS`).

    Raises
    ------
    FileNotFoundError, cagesim.logs.format.NotMcapError
    cagesim.logs.format.EmptyLogError
        The file holds no records (empty, or only the MCAP magic).
    """
    data = read_log(path) if data is None else data
    if data.empty:
        what = "is empty" if data.total_bytes == 0 else f"holds only {data.total_bytes} bytes of the MCAP magic/header"
        raise EmptyLogError(f"{path}: no records to review (the file {what})")
    run = data.run
    again = rederive(data.trials, run.prediction)
    rows = tuple(_row(t, run.prediction, g) for t, g in zip(data.trials, again))
    counts = Counter(r.outcome.value if r.outcome else "incomplete" for r in rows)
    ordered = {o.value: counts.get(o.value, 0) for o in Outcome}
    if counts.get("incomplete"):
        ordered["incomplete"] = counts["incomplete"]
    agreements = Counter(r.agreement.value for r in rows if r.agreement is not None)
    review = Review(
        path=str(path),
        log=data,
        scenario=run.metadata.get("cagesim", {}).get("scenario"),
        version=run.version,
        settings=run.settings,
        prediction=run.prediction,
        counts=ordered,
        rows=rows,
        disagreements=tuple(r for r in rows if r.agreement in DISAGREEMENTS),
        topics=data.topics,
        unconfirmed=tuple(r for r in rows if r.agreement is Agreement.UNCONFIRMED),
        agreements={a.value: agreements[a.value] for a in Agreement if agreements.get(a.value)},
    )
    found = [s for s in (fn(review) for fn in (BUILTIN_SECTIONS if sections is None else sections)) if s is not None]
    return replace(review, sections=tuple(found)) if found else review


def _clean(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def review_to_dict(review: Review) -> dict[str, Any]:
    """JSON-ready summary (no trajectories)."""
    log = review.log
    return {
        "path": review.path,
        "scenario": review.scenario,
        "version": review.version,
        "settings": review.settings,
        "prediction": review.prediction,
        "metadata": log.run.metadata,
        "attachments": sorted(log.run.attachments),
        "truncated": log.truncated,
        "recovered_bytes": log.recovered_bytes,
        "total_bytes": log.total_bytes,
        "lost": log.lost,
        "counts": review.counts,
        "trials": [
            {
                "trial": r.trial_id,
                "seed": r.seed,
                "outcome": r.outcome.value if r.outcome else None,
                "escape_time": r.escape_time,
                "sim_time": r.sim_time,
                "theta_min": _clean(r.theta_min),
                "theta_max": _clean(r.theta_max),
                "max_penetration": _clean(r.max_penetration),
                "logged_steps": r.logged_steps,
                "predicted": r.predicted,
                "agreement": r.agreement.value if r.agreement else None,
                "invalid_reason": r.invalid_reason,
                "prediction_rederived": r.prediction_rederived,
            }
            for r in review.rows
        ],
        "disagreements": [r.trial_id for r in review.disagreements],
        "unconfirmed": [r.trial_id for r in review.unconfirmed],
        "agreements": review.agreements,
        "topics": {k: len(v) for k, v in review.topics.items()},
        "sections": [{"title": s.title, "data": s.json} for s in review.sections],
    }
