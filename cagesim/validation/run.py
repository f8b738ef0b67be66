"""Monte-Carlo cross-validation of analytic capture regions against physics.

:func:`validate` plans a campaign (:func:`cagesim.validation.campaign.plan_campaign`: a
stratified sample of ``c``, the analytic verdict and margin of each, the list of
trials with their seeds), runs the trials on a backend
(:mod:`cagesim.validation.backends`), writes everything into one MCAP log as results stream
back in order, and returns the :class:`~cagesim.validation.report.ValidationReport`.

Crash safety and resume. The driver alone writes the log, one record per trial,
in task order; the log is finalised on every exit path (Ctrl-C included) and a
file cut short by a crash is readable up to its last complete chunk. With
``resume=True`` the recovered trial records are read back, checked against the
campaign (same scenario text, settings and seed), written into a fresh file
followed by the missing trials only, and the fresh file atomically replaces the
old one. Since trials are deterministic and the report is a function of the
records, the resumed report equals the uninterrupted one.

Examples
--------
A campaign on all cores, logged, with pictures (about a minute on two cores)::

    from cagesim import PoolBackend, validate
    with PoolBackend() as pool:
        report = validate("scenarios/ninegon.toml", samples=400, trials=2, backend=pool,
                          log="logs/nine.mcap", report_dir="logs/nine")
    report.contradictions_at(0.01)      # contradictions at margin >= 1 % of D: ()
"""

from __future__ import annotations

import os
import time
from contextlib import closing
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

from cagesim.errors import CampaignMismatchError, ResumeError
from cagesim.logs.format import LogError
from cagesim.logs.reader import read_log
from cagesim.scenario import Scenario
from cagesim.validation.backends import Backend, SerialBackend
from cagesim.validation.campaign import (
    THEORIES,
    CampaignSettings,
    Plan,
    plan_campaign,
    run_task_recorded,
)
from cagesim.validation.log import CampaignLog, Timeline, ValidationLog, read_validation
from cagesim.validation.report import (
    Throughput,
    TrialRecord,
    ValidationReport,
    summarize,
)

__all__ = ["validate", "run_plan", "ValidationReport", "CampaignSettings", "CampaignProgress", "ProgressCallback"]


@dataclass(frozen=True)
class CampaignProgress:
    """A progress event of :func:`validate`.

    Attributes
    ----------
    done, total : int
        Trials done (recovered ones included) and planned.
    escapes : int
        Trials done so far whose polygon escaped.
    note : str
        A message for the user (what a resume recovered, a log cut short), else empty.
    phase : str
        ``"trials"`` (physics), or ``"analytic"`` while a general-verifier campaign judges its
        samples (``done``/``total`` count samples then, ``escapes`` is 0).
    """

    done: int
    total: int
    escapes: int
    note: str = ""
    phase: str = "trials"


#: Called by :func:`validate` with a :class:`CampaignProgress` once the campaign is planned,
#: after every trial, and with every note.
ProgressCallback = Callable[[CampaignProgress], None]


def _load(scenario: Scenario | str | Path) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)


def validate(
    scenario: Scenario | str | Path,
    samples: int | None = None,
    trials: int | None = None,
    seed: int | None = None,
    backend: Backend | None = None,
    log: str | Path | None = None,
    report_dir: str | Path | None = None,
    resume: bool = False,
    progress: ProgressCallback | None = None,
    *,
    max_time: float | None = None,
    resolution: int | None = None,
    shaker: str | None = None,
    uniform_share: float | None = None,
    stress: bool | None = None,
    free: str | None = None,
    theory: str | None = None,
    tolerance: float | None = None,
    on_result: Callable[[TrialRecord], None] | None = None,
    field: Any = None,
    label_cache: str | Path | None = None,
    placements: Any = None,
) -> ValidationReport:
    """Run a validation campaign and return its report.

    Parameters
    ----------
    scenario : Scenario or path
        Any scenario with robots: Erickson's capture problems (``a``, ``b`` touching a convex
        part, ``c`` free) use his theory, everything else the general verifier
        (:mod:`cagesim.validation.theory`).
    samples, trials, seed, max_time, resolution : optional
        Override the scenario's ``[sampling] samples`` and ``[validation]``
        ``trials``, ``seed``, ``max_time``, ``resolution`` (defaults in
        :class:`~cagesim.validation.campaign.CampaignSettings`).
    shaker : str, optional
        Theory-free shaker by name (default
        :data:`~cagesim.physics.shakers_theory_free.DEFAULT_SHAKER`).
    uniform_share : float, optional
        Declared share of uniformly drawn samples (the rest near ∂X).
    stress : bool, optional
        Extra, longer trials for captured samples near ∂X (default off).
    free : str, optional
        The sampled robot (``a``, ``b``, ``c`` or ``others.K``; default ``[validation] free``
        or ``c``); the others stay fixed.
    theory : str, optional
        ``auto`` (default), ``erickson``, ``cage``, ``clearance`` or ``energy``
        (:func:`cagesim.validation.campaign.choose_theory`). ``energy`` runs the energy campaign of
        :func:`cagesim.validation.energy_campaign.validate_energy` (its default levels, δ₀ and
        replays; ``trials`` default 8, ``max_time`` 4 T, ``shaker`` default
        :data:`~cagesim.validation.energy_campaign.DEFAULT_SHAKERS`) through this pipeline; the
        energy figures (escapes below ``lower · (1 − δ)``, the escape rates at 1×, 1.5×, 3×
        ``upper · (1 + δ₀)``) are the report's :attr:`~ValidationReport.theory_section`.
    tolerance : float, optional
        The general verifier's tolerance, fraction of D (default 0.01).
    backend : Backend, optional
        Where trials run; default in-process (:class:`SerialBackend`). It is
        not closed here.
    log : path, optional
        The MCAP log to write (default: none).
    report_dir : path, optional
        Folder for ``report.json`` and the PNG pictures.
    resume : bool
        Continue the campaign recorded in ``log`` (see module docs); a missing
        log starts afresh.
    progress : callable, optional
        Called with a :class:`CampaignProgress` as the campaign advances (the CLI draws a
        progress bar from it); ``None`` (or ``False``): silent.
    on_result : callable, optional
        Called with every :class:`TrialRecord` after it is logged (tests use it
        to simulate an interruption).
    field : (2,) float, optional
        ``theory="clearance"``: also label escape energies under this field and shake under it.
        ``theory="energy"``: the field (default the scenario's ``[energy] field``, else ``(0, -1)``).
    label_cache : path, optional
        ``theory="clearance"``: folder caching the clearance labels (:class:`cagesim.validation.clearance.LabelCache`).
    placements : optional
        ``theory="energy"``: the placements of the free robot (``"scenario"``, default; ``"sample"``:
        ``samples`` draws near the part; ``"grid:N"``; or an ``(m, 2)`` array), as for ``validate_energy``.

    Returns
    -------
    ValidationReport

    Raises
    ------
    CampaignMismatchError
        ``resume`` with a log of a different campaign (``field``, ``logged``, ``requested``).
    ResumeError
        ``resume`` without ``log``, or with a log that is unreadable or not a validation log.

    Both are :class:`cagesim.errors.UsageError` (a ``ValueError``).
    """
    sc = _load(scenario)
    if theory == "energy" or (theory is None and sc.validation.get("theory") == "energy"):
        from cagesim.physics.pump import DEFAULT_ENERGY_SHAKER

        trials = trials if trials is not None or "trials" in sc.validation else 8  # validate_energy's defaults
        max_time = max_time if max_time is not None or "max_time" in sc.validation else 4.0
        shaker = shaker if shaker is not None or "shaker" in sc.validation else DEFAULT_ENERGY_SHAKER
    settings = CampaignSettings.from_scenario(
        sc, samples=samples, trials=trials, seed=seed, max_time=max_time, resolution=resolution,
        shaker=shaker, uniform_share=uniform_share, stress=stress, free=free, theory=theory, tolerance=tolerance,
    )
    backend = backend or SerialBackend()
    notify: ProgressCallback = progress or (lambda event: None)
    options: dict[str, Any] = {}
    if settings.theory == "clearance":
        from analytic.field import parse_field

        options = {"field": None if field is None else parse_field(field, where="field", nonzero=True), "cache": label_cache}
    elif settings.theory == "energy":
        options = {"field": field, "placements": placements, "shakers": (settings.shaker,), "keep_steps": log is not None}
    plan = plan_campaign(sc, settings, backend, on_verdict=lambda done, total: notify(CampaignProgress(done, total, 0, phase="analytic")), **options)
    plugin = THEORIES.get(plan.theory)
    finish = None if plugin is None else plugin.finish
    finalize = None if finish is None else (lambda campaign_log, common, records: finish(sc, plan, campaign_log, common, records))
    report, records = run_plan(sc, plan, backend, log, resume=resume, progress=notify, on_result=on_result, finalize=finalize)
    if report_dir is not None:
        write_report(report, plan, records, report_dir)
        if plugin is not None and plugin.files is not None:
            plugin.files(sc, plan, report, records, Path(report_dir))
    return report


def run_plan(
    sc: Scenario,
    plan: Plan,
    backend: Backend,
    log: str | Path | None = None,
    *,
    resume: bool = False,
    progress: ProgressCallback | None = None,
    on_result: Callable[[TrialRecord], None] | None = None,
    finalize: Callable[[CampaignLog, ValidationReport, list[TrialRecord]], None] | None = None,
) -> tuple[ValidationReport, list[TrialRecord]]:
    """Run a planned campaign of any theory: resume from ``log`` (when asked), run the missing
    trials on ``backend``, log them in order, and return the common report and every record.

    ``finalize(campaign_log, report, records)`` runs before the log is closed (a theory adds
    its own topics there: the energy report). This is the one runner every theory shares.
    """
    notify: ProgressCallback = progress or (lambda event: None)
    log_path = Path(log) if log is not None else None
    recovered = _resumed_records(log_path, sc, plan, notify) if resume else []
    return _run_logged(sc, plan, backend, log_path, recovered, notify, on_result, finalize)


def _run_logged(
    sc: Scenario,
    plan: Plan,
    backend: Backend,
    log_path: Path | None,
    recovered: list[TrialRecord],
    notify: ProgressCallback,
    on_result: Callable[[TrialRecord], None] | None,
    finalize: Callable[[CampaignLog, ValidationReport, list[TrialRecord]], None] | None = None,
) -> tuple[ValidationReport, list[TrialRecord]]:
    """Run the campaign into its log (a fresh file replacing ``log_path`` atomically when
    resuming) and return the report and every record; the log is finalised on every exit."""
    write_path = log_path
    if log_path is not None and recovered:
        write_path = log_path.with_name(log_path.name + ".resume.tmp")
    campaign_log = CampaignLog(write_path, sc, plan, backend.describe()) if write_path is not None else None
    try:
        records, ran, wall = _run_trials(plan, backend, recovered, campaign_log, notify, on_result)
        report = summarize(plan.info, plan.points, records, _throughput(records, ran, wall, backend))
        report = with_theory_section(report, plan, records)
        if campaign_log is not None:
            campaign_log.report(report)
            if finalize is not None:
                finalize(campaign_log, report, records)
    finally:
        if campaign_log is not None:
            campaign_log.finish()
            if write_path != log_path and log_path is not None and write_path is not None:
                os.replace(write_path, log_path)
    return report, records


def with_theory_section(report: ValidationReport, plan: Plan, records: list[TrialRecord]) -> ValidationReport:
    """``report`` with its theory plug-in's own section (:data:`cagesim.validation.campaign.THEORIES`)."""
    from dataclasses import replace

    plugin = THEORIES.get(plan.theory)
    if plugin is None or plugin.analyse is None:
        return report
    return replace(report, theory_section=plugin.analyse(plan, records))


def _resumed_records(log_path: Path | None, scenario: Scenario, plan: Plan, notify: ProgressCallback) -> list[TrialRecord]:
    """The trials of ``log_path`` to keep when resuming (none when it does not exist), with notes."""
    total = len(plan.tasks)
    if log_path is None:
        raise ResumeError(None, "resume=True needs a log (the log of the campaign to continue)")
    if not log_path.exists():
        # a typo in --log must not start a fresh full campaign under the user's feet
        raise ResumeError(log_path, "no such log (nothing to resume; run without --resume to start the campaign)")
    recovered, lost = _recover(log_path, scenario, plan)
    if lost:
        notify(CampaignProgress(0, total, 0, f"resume: {log_path} was cut short ({lost})"))
    notify(CampaignProgress(0, total, 0, f"resume: {len(recovered)} of {total} trials recovered from {log_path}"))
    return recovered


def _run_trials(
    plan: Plan,
    backend: Backend,
    recovered: list[TrialRecord],
    campaign_log: CampaignLog | None,
    notify: ProgressCallback,
    on_result: Callable[[TrialRecord], None] | None,
) -> tuple[list[TrialRecord], int, float]:
    """Log the recovered trials, run the others on ``backend`` and log each as it arrives (in
    task order); returns all records, how many ran, and the wall time spent."""
    total = len(plan.tasks)
    done = {r.trial_id for r in recovered}
    todo = [t for t in plan.tasks if t.trial_id not in done]
    timeline = Timeline()
    for r in recovered:
        timeline.place(float(r.result.get("sim_time") or 0.0))
    t0 = time.perf_counter()
    if campaign_log is not None:
        for r in recovered:
            campaign_log.trial(r, None, recovered=True)
    records = list(recovered)
    escapes = sum(r.escaped for r in records)
    notify(CampaignProgress(len(records), total, escapes))
    with closing(backend.imap(run_task_recorded, plan.context, todo)) as stream:  # type: ignore[type-var]  # a generator
        for task, (result, steps) in zip(todo, stream):
            start = timeline.place(float(result.get("sim_time") or 0.0))
            record = TrialRecord(task.trial_id, task.point, task.kind, task.repeat, task.seed, start, result)
            if campaign_log is not None:
                campaign_log.trial(record, steps)
            records.append(record)
            escapes += record.escaped
            notify(CampaignProgress(len(records), total, escapes))
            if on_result is not None:
                on_result(record)
    return records, len(records) - len(recovered), time.perf_counter() - t0


def _throughput(records: list[TrialRecord], ran: int, wall: float, backend: Backend) -> Throughput:
    return Throughput(
        wall_time=wall,
        trials=ran,
        trials_per_second=(ran / wall) if wall > 0 and ran else None,
        trial_seconds=sum(float(r.result.get("wall_time") or 0.0) for r in records),
        backend=backend.name,
        workers=backend.workers,
    )


def _recover(path: Path, scenario: Scenario, plan: Plan) -> tuple[list[TrialRecord], str]:
    """Trial records of an earlier run of the same campaign (checked), possibly truncated,
    and what the reader could not recover (empty for a complete file)."""
    try:
        data = read_log(path)
    except LogError as exc:
        raise ResumeError(path, f"cannot read it: {exc}") from None
    found = read_validation(data)
    if found.info is None:
        if data.trials:
            raise ResumeError(path, f"it is not a validation log (it holds {len(data.trials)} other trials); use a new log")
        return [], found.lost  # cut short before its header: start afresh
    _check_same_campaign(path, found, scenario, plan)
    # Keep the longest prefix of the task list (trials are written in order; a
    # prefix keeps every later trial at the timeline position of an uninterrupted run).
    good: list[TrialRecord] = []
    for r in found.trials:
        k = len(good)
        if r.trial_id != k or k >= len(plan.tasks) or plan.tasks[k].seed != r.seed:
            break
        good.append(r)
    return good, found.lost


def _check_same_campaign(path: Path, found: ValidationLog, scenario: Scenario, plan: Plan) -> None:
    """Raise :class:`CampaignMismatchError` naming the first setting that differs."""
    logged_settings = found.header.get("settings")
    if isinstance(logged_settings, dict):
        for name, requested in asdict(plan.settings).items():
            if name in logged_settings and logged_settings[name] != requested:
                raise CampaignMismatchError(path, name, logged_settings[name], requested)
    if found.scenario_source != scenario.source:
        raise CampaignMismatchError(path, "scenario", found.scenario_source, scenario.source)
    if found.info != plan.info:
        assert found.info is not None
        logged, requested = found.info.to_dict(), plan.info.to_dict()
        name = next((k for k in requested if logged.get(k) != requested[k]), "campaign")
        raise CampaignMismatchError(path, name, logged.get(name), requested.get(name))


def worst_trajectory(report: ValidationReport, plan: Plan) -> tuple[str, Any, Any] | None:
    """``(title, robots (k, 2), poses (m, 3))`` of the worst contradiction, else the worst
    failed certificate; re-simulated (trials are deterministic), ``None`` if neither exists."""
    import numpy as np

    if report.contradictions:
        x = report.contradictions[0]
        trial_id = x.trial_ids[0]
        title = f"worst contradiction: {plan.context.free_label} = ({x.c[0]:.3g}, {x.c[1]:.3g}), margin {100 * x.margin_fraction:.2g} % of D, trial {trial_id}"
    elif report.certificate_failures:
        f = max(report.certificate_failures, key=lambda f: (f.margin, -f.point))
        trial_id = f.trial_id
        title = f"worst failed {'escape-path replay' if f.escape_kind == 'path' else 'certificate'} ({f.escape_kind}): {plan.context.free_label} = ({f.c[0]:.3g}, {f.c[1]:.3g}), margin {100 * f.margin_fraction:.2g} % of D"
    else:
        return None
    task = plan.tasks[trial_id]
    _, steps = run_task_recorded(plan.context, task, keep_steps=True)
    poses = np.array([s[1] for s in steps or ()], dtype=float).reshape(-1, 3)
    robots = plan.context.robots_with(task.c)
    return title, robots, poses


def plot_title(plan: Plan) -> str:
    return str(plan.info.scenario)


def write_report(report: ValidationReport, plan: Plan, trials: list[TrialRecord], folder: str | Path) -> dict[str, Path]:
    """Write ``report.json`` and the pictures (:mod:`cagesim.plots.validation`) into ``folder``.

    Returns the written paths by name (``report``, ``agreement``, ``margins``, ``power``,
    ``quality_physics`` for clearance campaigns and, when there is a contradiction or a failed
    certificate, ``worst_contradiction``).
    """
    import json

    import numpy as np

    from cagesim.jsonable import to_jsonable
    from cagesim.plots.validation import plot_report

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"report": out / "report.json"}
    paths["report"].write_text(json.dumps(to_jsonable(report.to_dict()), indent=2) + "\n", encoding="utf-8")
    ctx = plan.context
    rows = (report.theory_section or {}).get("rows")
    if rows:  # the clearance theory: escape rate against the certified clearance (and escape energy)
        from cagesim.plots.clearance_campaign import plot_quality_physics

        paths["quality_physics"] = plot_quality_physics(out / "quality_physics.png", rows, report.theory_section, f"{plot_title(plan)}: {len(rows)} placements")
    if report.power:
        from cagesim.plots.power import plot_power

        paths["power"] = plot_power(out / "power.png", report.power, f"{plot_title(plan)}: theory-free discovery", theory=str(plan.info.theory))
    paths.update(
        plot_report(
            out,
            ctx.polygon,
            np.asarray(ctx.fixed, dtype=float).reshape(-1, 2),
            ctx.radius,
            plan.info.diameter,
            plan.info.domain,
            plan.points,
            trials,
            region=plan.region,
            worst=worst_trajectory(report, plan),
            title=f"{plan.info.scenario}: {report.points} samples, {report.trials_run} trials",
            labels=plan.context.labels,
            theory=str(plan.info.theory),
        )
    )
    return paths
