"""A validation campaign inside one MCAP log, and reading it back.

The campaign is written through :class:`cagesim.logs.writer.LogWriter` (the same file
format as ``cagesim simulate``: scenario, settings and version stored in the file,
Foxglove topics for trajectories) with four JSON topics of its own:

``/validation/campaign`` (t = 0, once)
    :class:`~cagesim.validation.report.CampaignInfo`, the campaign settings, the
    scenario's TOML text, the robots as the physics placed them (the backend only with ``timing``).
``/validation/point`` (t = 0, one per valid sample)
    :class:`~cagesim.validation.report.SamplePoint` (analytic verdict and margin).
``/validation/trial`` (at the trial's place on the timeline)
    :class:`~cagesim.validation.report.TrialRecord` (task key, seed, result).
``/validation/report`` (after the last trial)
    :meth:`ValidationReport.to_dict` — also attached as ``validation_report.json``.

Every trial is also logged as a harness trial (start and end records); trials
that are findings (contradictions, failed certificates, orientation violations)
carry their trajectory (every :data:`~cagesim.validation.campaign.FINDING_LOG_EVERY` steps),
so they can be watched in Foxglove. The timeline is the log's
(:data:`cagesim.logs.format.TRIAL_GAP` between trials, each as long as it simulated);
trials are written in task order, so a trial's position (``TrialRecord.log_time``,
computed by :class:`Timeline` without needing a log) does not depend on the
backend, and a resumed log places every trial where an uninterrupted run does.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from cagesim.validation.prediction import Prediction
from cagesim.validation.report import (
    CampaignInfo,
    EscapeKind,
    SamplePoint,
    TrialRecord,
    ValidationReport,
)
from cagesim.validation.schemas import (
    CAMPAIGN_SCHEMA,
    POINT_SCHEMA,
    REPORT_SCHEMA,
    TRIAL_SCHEMA,
)

__all__ = [
    "TOPIC_CAMPAIGN",
    "TOPIC_POINT",
    "TOPIC_TRIAL",
    "TOPIC_REPORT",
    "CampaignLog",
    "Timeline",
    "ValidationLog",
    "read_validation",
    "is_validation_log",
    "logged_settings",
]

TOPIC_CAMPAIGN = "/validation/campaign"
TOPIC_POINT = "/validation/point"
TOPIC_TRIAL = "/validation/trial"
TOPIC_REPORT = "/validation/report"


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


class Timeline:
    """Start times of consecutive trials, exactly as :class:`cagesim.logs.writer.LogWriter` lays them out.

    Trial ``k`` starts ``TRIAL_GAP`` after trial ``k-1`` ended (integer nanoseconds,
    the same rounding as the writer), so positions are known with or without a log.
    """

    def __init__(self) -> None:
        self.next_ns = 0

    def place(self, sim_time: float) -> float:
        """Start (seconds) of a trial simulating ``sim_time``; advances the clock."""
        from cagesim.logs.format import TRIAL_GAP

        start = self.next_ns
        end = start + int(round(float(sim_time) * 1e9))
        self.next_ns = end + int(round(TRIAL_GAP * 1e9))
        return start / 1e9


class CampaignLog:
    """Writes one campaign into an MCAP log (the driver's only writer).

    Parameters
    ----------
    path : path
    scenario : Scenario
    plan : cagesim.validation.campaign.Plan
    backend : dict
        ``Backend.describe()``.
    timing : bool
        Also log wall times (each trial's ``wall_time`` and the report's ``throughput``).
        Off by default, so that the same campaign gives a byte-identical log; the backend
        (``backend``) is then left out of the header too, so that serial, pool and Ray runs
        write the same bytes.
    """

    def __init__(
        self, path: str | Path, scenario: Any, plan: Any, backend: Mapping[str, Any], *, timing: bool = False
    ) -> None:
        from cagesim._version import __version__
        from cagesim.logs.writer import LogWriter

        self.plan = plan
        self.scenario = scenario
        self.timing = bool(timing)
        info: CampaignInfo = plan.info
        n_cap = sum(p.captured for p in plan.points)
        if plan.region is not None:
            prediction = Prediction.region(
                f"validation campaign: analytic capture region of area {float(plan.region.area):.4g} "
                f"({int(plan.region.components)} component(s)) at the physics radius {plan.context.radius:.4g}; "
                f"{n_cap} of {len(plan.points)} sampled positions of c captured",
                float(plan.region.area),
                int(plan.region.components),
                n_cap,
                len(plan.points),
            )
        else:
            n_und = sum(p.undecided for p in plan.points)
            prediction = Prediction.cage_campaign(
                f"validation campaign judged by analytic.verify_cage at the physics radius {plan.context.radius:.4g}: "
                f"{n_cap} of {len(plan.points)} sampled placements of {info.free} captured, {n_und} undecided",
                n_cap, n_und, len(plan.points),
            )
        pred_dict = prediction.to_dict()
        metadata = {"kind": "validation", "samples": str(info.samples), "seed": str(info.seed), "trials": str(info.trials)}
        attachments: dict[str, str] = {}
        extras = plan.extra.get("log") if isinstance(plan.extra, dict) else None
        if extras:  # a theory's own prediction, metadata and attachments (the energy theory's bounds and escape path)
            pred_dict, attachments = extras["prediction"], extras["attachments"]
            metadata.update(extras["metadata"])
        self.writer = LogWriter(
            Path(path),
            scenario=scenario,
            settings=plan.context.settings,
            prediction=pred_dict,
            metadata=metadata,
        )
        for name, text in attachments.items():
            self.writer.add_attachment(name, text, "application/json")
        header = {
            "info": info.to_dict(),
            "settings": asdict(plan.settings),
            "scenario_source": scenario.source,
            "scenario_name": scenario.name,
            "scenario_file": Path(scenario.path).name if getattr(scenario, "path", None) else "",
            "robots": [list(p) for p in plan.context.fixed],
            "labels": list(plan.context.labels),
            "radius": plan.context.radius,
            "version": __version__,
        }
        if self.timing:  # which backend ran is kept out of the log by default: serial, pool and Ray give the same bytes
            header["backend"] = dict(backend)
        self.writer.write_json(TOPIC_CAMPAIGN, header, 0, schema=CAMPAIGN_SCHEMA)
        for p in plan.points:
            self.writer.write_json(TOPIC_POINT, p.to_dict(), 0, schema=POINT_SCHEMA)
        # the region validated, as in simulate's logs (attachment + /cagesim/region, drawn in Foxglove)
        if plan.region is not None:
            self.writer.add_region(_region_rings(plan.region), "analytic capture region X (refined polygons)")
        self._tasks = {t.trial_id: t for t in plan.tasks}
        self._world_key: Any = None
        self._world: Any = None
        self._end = 0.0

    def _world_for(self, task: Any) -> Any:
        from cagesim.validation.tasks import task_world

        key = (task.c, task.radius, task.field)
        if self._world_key != key:
            self._world, self._world_key = task_world(self.plan.context, task), key
        return self._world

    def trial(self, record: TrialRecord, steps: Sequence[Any] | None, recovered: bool = False) -> None:
        """Log one trial: harness start/end records (+ ``steps``), then the campaign record.

        A recovered finding (``recovered`` and no steps given) is re-simulated —
        trials are deterministic — so the rewritten log keeps its trajectory.
        """
        from cagesim.physics.trial import TrialResult
        from cagesim.validation.campaign import run_task_recorded, shaker_for

        task = self._tasks[record.trial_id]
        if recovered and steps is None:
            result = TrialResult.from_dict(record.result)
            if task.keep_steps or task.is_finding(result):
                steps = run_task_recorded(self.plan.context, task)[1]
        world = self._world_for(task)
        point = next((p for p in self.plan.points if p.index == task.point), None)
        info = {
            "c": list(task.c),
            "campaign_trial": record.trial_id,
            "point": task.point,
            "kind": task.kind,
            "repeat": task.repeat,
            "labels": list(self.plan.context.labels),
        }
        if task.energy_budget is not None:  # energy trials: the budget and the bound it is judged against
            info.update({"energy_budget": task.energy_budget, "level": task.level, "shaker_name": task.shaker if task.kind != "certificate" else "replay"})
            labels = (self.plan.extra or {}).get("labels") if isinstance(self.plan.extra, dict) else None
            if labels and point is not None:
                p = self.plan.extra["point_of"][point.index][0]
                info["energy_lower"] = labels[p].lower if math.isfinite(labels[p].lower) else None
        if point is not None and self.plan.region is None:
            status = "undecided" if point.undecided else "captured" if point.captured else "escapes"
            info["prediction"] = Prediction.cage(
                status,
                f"{self.plan.context.free_label} = ({task.c[0]:.4g}, {task.c[1]:.4g}): verify_cage says {status}"
                + (f", certified margin {point.margin:.3g}" if status != "undecided" else f" (gap {point.gap:.3g})"),
                self.plan.context.robots_with(task.c),
                self.plan.context.labels,
                self.plan.context.radius,
                point.margin,
            ).to_dict()
        elif point is not None:
            info["prediction"] = Prediction.capture(
                point.captured,
                "translation" if point.escape_kind == EscapeKind.TRANSLATION else "canonical",
                f"c = ({task.c[0]:.4g}, {task.c[1]:.4g}) is "
                + ("captured" if point.captured else f"not captured (escape: {point.escape_kind})")
                + f", margin {point.margin:.3g} to the region boundary",
                self.plan.context.fixed[0],
                self.plan.context.fixed[1],
                task.c,
                self.plan.context.radius,
            ).to_dict()
        if self.writer.next_start_ns != _ns(record.log_time):
            raise RuntimeError(
                f"trial {record.trial_id}: log timeline at {self.writer.next_start_ns} ns, record says {_ns(record.log_time)} ns"
            )
        self.writer.begin_trial(record.trial_id, record.seed, world, shaker_for(task), info)
        for s in steps or ():
            self.writer.step(*s[:5])
            if len(s) > 5:  # under a field or a budget: the step's energy (/cagesim/energy)
                self.writer.energy(*s[5])
        # the campaign record goes before the end record: end_trial closes the chunk,
        # so a trial is on disk with both records or not at all
        rec = record.to_dict()
        if not self.timing:  # wall time differs between runs: kept out of the log
            rec["result"] = {k: v for k, v in rec["result"].items() if k != "wall_time"}
        self.writer.write_json(
            TOPIC_TRIAL, rec, _ns(record.log_time + float(record.result.get("sim_time") or 0.0)),
            schema=TRIAL_SCHEMA,
        )
        self.writer.end_trial(TrialResult.from_dict(record.result))
        self._end = self.writer.next_start_ns / 1e9

    def report(self, report: ValidationReport) -> None:
        """Log the final report (topic and attachment)."""
        data = report.to_dict()
        if not self.timing:  # throughput is wall time: kept out of the log (report.json has it)
            data.pop("throughput", None)
        self.writer.write_json(TOPIC_REPORT, data, _ns(self._end), schema=REPORT_SCHEMA)
        self.writer.add_attachment("validation_report.json", json.dumps(data, indent=2).encode("utf-8"), "application/json")

    def finish(self) -> None:
        self.writer.finish()


@dataclass(frozen=True)
class ValidationLog:
    """A validation campaign read back from a log (possibly cut short).

    Attributes
    ----------
    info : CampaignInfo or None
        ``None`` when the file holds no campaign header.
    header : dict
    scenario_source : str
    points : tuple of SamplePoint
    trials : tuple of TrialRecord
        In log order.
    report : dict or None
        The report as logged at the end of the run (``None`` if the run did not finish).
    lost : str
        What the reader could not recover (empty for a complete file).
    """

    info: CampaignInfo | None
    header: Mapping[str, Any]
    scenario_source: str
    points: tuple[SamplePoint, ...]
    trials: tuple[TrialRecord, ...]
    report: Mapping[str, Any] | None
    lost: str

    def summarize(self) -> ValidationReport:
        """The report recomputed from the logged records."""
        from cagesim.validation.report import summarize

        if self.info is None:
            raise ValueError("not a validation log: no /validation/campaign record")
        return summarize(self.info, self.points, self.trials)


def logged_settings(path: str | Path) -> dict[str, Any]:
    """The campaign settings (``samples``, ``trials``, ``seed``, ``max_time``, ``resolution``)
    recorded in a validation log, ``{}`` when the file is missing, unreadable or holds no
    campaign (``--resume`` takes the options it is not given from here)."""
    from cagesim.logs.format import LogError
    from cagesim.logs.reader import read_log

    try:
        data = read_log(Path(path))
    except (OSError, LogError):
        return {}
    headers = _messages(data, TOPIC_CAMPAIGN)
    settings = headers[0].get("settings") if headers and isinstance(headers[0], dict) else None
    return dict(settings) if isinstance(settings, dict) else {}


def _region_rings(region: Any) -> list[Any]:
    """Outline rings ((m, 2) arrays: exteriors and holes) of a capture region's refined polygons."""
    import numpy as np

    rings = []
    geom = region.polygons()
    for poly in getattr(geom, "geoms", [geom]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        for ring in (poly.exterior, *poly.interiors):
            rings.append(np.asarray(ring.coords)[:-1])
    return rings


def _messages(data: Any, topic: str) -> list[Any]:
    """JSON payloads of ``topic`` from a :class:`cagesim.logs.reader.LogData`, in log order."""
    return [m.data for m in data.topics.get(topic, [])]


def _lost(data: Any) -> str:
    return str(data.lost or "")


def is_validation_log(data: Any) -> bool:
    """Whether a :class:`cagesim.logs.reader.LogData` holds a validation campaign."""
    return bool(data.topics.get(TOPIC_CAMPAIGN))


def read_validation(source: str | Path | Any) -> ValidationLog:
    """Read the campaign records of a log (path or an already read ``LogData``)."""
    if isinstance(source, (str, Path)):
        from cagesim.logs.reader import read_log

        data = read_log(Path(source))
    else:
        data = source
    headers = _messages(data, TOPIC_CAMPAIGN)
    if not headers:
        return ValidationLog(None, {}, "", (), (), None, _lost(data))
    header = headers[0]
    points = tuple(SamplePoint.from_dict(p) for p in _messages(data, TOPIC_POINT))
    trials = tuple(TrialRecord.from_dict(t) for t in _messages(data, TOPIC_TRIAL))
    reports = _messages(data, TOPIC_REPORT)
    return ValidationLog(
        CampaignInfo.from_dict(header["info"]),
        header,
        str(header.get("scenario_source", "")),
        points,
        trials,
        reports[-1] if reports else None,
        _lost(data),
    )
