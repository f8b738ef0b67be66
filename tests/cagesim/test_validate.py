"""Validation campaigns: theory vs physics, backends, resume, logs and the CLI.

The campaign runs on a convex quadrilateral whose capture region is non-empty and
whose uncaptured samples escape in all the ways the theory knows (pure
translation, through ac, through bc), sampled on the side where those regions
meet, so the findings below are exercised on every kind of certificate.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from cagesim.cli.main import main
from cagesim.errors import CampaignMismatchError, ResumeError, UsageError
from cagesim.scenario import Scenario
from cagesim.validation.backends import PoolBackend
from cagesim.validation.campaign import (
    CampaignSettings,
    plan_campaign,
    stratified_sample,
)
from cagesim.validation.log import read_validation
from cagesim.validation.report import CampaignInfo, SamplePoint, TrialRecord, summarize
from cagesim.validation.run import CampaignProgress, validate

QUAD = """
name = "quad"
description = "Convex quadrilateral: non-empty capture region, escapes by translation, through ac and through bc."

[polygon]
vertices = [[0.0, 0.0], [3.0, 0.0], [2.2, 1.4], [0.4, 1.2]]

[robots]
radius = 0.0
a = [1.2, 0.0]
b = [2.6, 0.7]

[sampling]
bounds = [-0.55, 0.0, 0.45, 1.5]
"""
CAMPAIGN = dict(samples=36, trials=1, seed=1, max_time=1.5, progress=False)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("validate")
    (d / "quad.toml").write_text(QUAD)
    return d


@pytest.fixture(scope="module")
def scenario(folder: Path) -> Path:
    return folder / "quad.toml"


@pytest.fixture(scope="module")
def serial(folder: Path, scenario: Path):  # the reference campaign: in-process, logged, with a report
    return validate(scenario, log=folder / "serial.mcap", report_dir=folder / "report", **CAMPAIGN)


# ------------------------------------------------------------------ theory vs physics
def test_no_contradiction_away_from_the_boundary(serial) -> None:
    assert serial.complete and serial.points > 20 and serial.captured_points > 0
    assert serial.contradictions_at(0.01) == ()
    for x in serial.contradictions:  # anything left is within 1 % of D of the boundary
        assert x.margin_fraction < 0.01


def test_every_certificate_replay_escapes(serial) -> None:
    cert = serial.discovery["certificate"]
    assert serial.certificate_failures == ()
    assert cert["overall"].total == serial.points - serial.captured_points
    assert cert["overall"].rate == 1.0
    # the campaign exercised canonical escapes, not only pure translations
    assert cert["by_kind"]["ac"].total > 0 and cert["by_kind"]["bc"].total > 0 and cert["by_kind"]["translation"].total > 0


def test_random_discovery_reported(serial) -> None:
    rnd = serial.discovery["random"]
    assert rnd["overall"].total == serial.points - serial.captured_points
    assert 0.0 <= rnd["overall"].rate <= 1.0
    assert rnd["per_trial"].total == rnd["overall"].total * CAMPAIGN["trials"]
    assert sum(r.total for r in rnd["by_kind"].values()) == rnd["overall"].total
    assert sum(r.total for r in rnd["by_band"].values()) == rnd["overall"].total


def test_orientations_within_bounds_and_no_invalid(serial) -> None:
    assert serial.orientation_violations == ()
    assert serial.invalid_trials == ()


def test_confusion_matrix_counts_points(serial) -> None:
    conf = serial.confusion
    assert sum(conf["captured"].values()) == serial.captured_points
    assert sum(conf["not_captured"].values()) == serial.points - serial.captured_points
    info = serial.info
    assert serial.points + info.skipped_polygon + info.skipped_robot == info.samples


# ------------------------------------------------------------------ backends and resume
def test_pool_gives_the_same_report(serial, scenario: Path) -> None:
    with PoolBackend(2) as backend:
        assert validate(scenario, backend=backend, **CAMPAIGN) == serial


@pytest.mark.ray
def test_ray_gives_the_same_report(serial, scenario: Path) -> None:
    ray = pytest.importorskip("ray")
    from cagesim.validation.backends import RayBackend

    if not ray.is_initialized():
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    with RayBackend() as backend:
        assert validate(scenario, backend=backend, **CAMPAIGN) == serial


def test_interrupt_and_resume(serial, scenario: Path, folder: Path) -> None:
    log = folder / "interrupted.mcap"
    seen = []

    def interrupt(record: TrialRecord) -> None:
        seen.append(record.trial_id)
        if len(seen) == 9:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        validate(scenario, log=log, on_result=interrupt, **CAMPAIGN)
    partial = read_validation(log)
    assert [t.trial_id for t in partial.trials] == list(range(9)) and partial.report is None
    events: list[CampaignProgress] = []
    resumed = validate(scenario, log=log, resume=True, **{**CAMPAIGN, "progress": events.append})
    assert resumed == serial
    assert resumed.throughput.trials == serial.trials_run - 9  # only what was missing ran
    back = read_validation(log)
    assert len(back.trials) == serial.trials_run and back.summarize() == serial
    # progress: the resume note, then done/total/escapes after the recovered trials and every new one
    total = serial.trials_planned
    assert events[0].note == f"resume: 9 of {total} trials recovered from {log}"
    assert [e.done for e in events[1:]] == list(range(9, total + 1)) and {e.total for e in events} == {total}
    assert [e.escapes for e in events[1:]] == list(np.cumsum([r.escaped for r in back.trials]))[8:]


def test_resume_after_a_crash(serial, scenario: Path, folder: Path) -> None:
    """A file cut short (a killed process) resumes from its last complete trial."""
    log = folder / "crashed.mcap"
    data = (folder / "serial.mcap").read_bytes()
    log.write_bytes(data[: int(len(data) * 0.4)])
    partial = read_validation(log)
    assert partial.lost and 0 < len(partial.trials) < serial.trials_run
    notes: list[str] = []
    progress = lambda e: notes.append(e.note) if e.note else None  # noqa: E731
    assert validate(scenario, log=log, resume=True, **{**CAMPAIGN, "progress": progress}) == serial
    assert notes[0] == f"resume: {log} was cut short ({partial.lost})" and "trials recovered" in notes[1]


def test_resume_refuses_another_campaign(serial, scenario: Path, folder: Path) -> None:
    log = folder / "other.mcap"
    shutil.copy(folder / "serial.mcap", log)
    with pytest.raises(UsageError, match="different campaign: seed is 1 in the log, 2 requested") as info:
        validate(scenario, log=log, resume=True, **{**CAMPAIGN, "seed": 2})
    assert isinstance(info.value, CampaignMismatchError)
    assert (info.value.field, info.value.logged, info.value.requested, info.value.path) == ("seed", 1, 2, log)
    with pytest.raises(CampaignMismatchError, match="max_time is 1.5 in the log, 1.25 requested"):
        validate(scenario, log=log, resume=True, **{**CAMPAIGN, "max_time": 1.25})
    with pytest.raises(ResumeError, match="needs a log") as no_log:
        validate(scenario, resume=True, **CAMPAIGN)
    assert no_log.value.path is None


# ------------------------------------------------------------------ log and report
def test_log_reproduces_the_report(serial, folder: Path) -> None:
    back = read_validation(folder / "serial.mcap")
    assert back.lost == "" and back.info == serial.info
    assert back.summarize() == serial
    logged = dict(back.report)
    assert "throughput" not in logged  # wall time: kept out of the log (byte-reproducible), in report.json
    fresh = serial.to_dict()
    fresh.pop("throughput")
    assert logged == fresh


def test_report_folder(serial, folder: Path) -> None:
    rep = folder / "report"
    data = json.loads((rep / "report.json").read_text())
    assert data["confusion"] == serial.to_dict()["confusion"]
    for name in ("agreement.png", "margins.png"):
        assert (rep / name).stat().st_size > 10_000


def test_review_shows_the_validation_report(serial, folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("cagesim.cli.commands.review")
    assert main(["review", str(folder / "serial.mcap"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    (section,) = [s["data"] for s in out["sections"] if s["title"] == "validation campaign"]
    report = section["report"]
    assert section["matches_logged"] is True
    fresh = serial.to_dict()
    for key in ("confusion", "contradictions", "discovery", "certificate_failures", "orientation_violations", "invalid_trials"):
        assert report[key] == fresh[key]


# ------------------------------------------------------------------ pieces, independently
def test_summarize_counts_by_hand() -> None:
    info = CampaignInfo("t", 4, 2, 0, 1.0, (0, 0, 1, 1), 2.0, 0.1, 0, 0, 7)
    pts = [
        SamplePoint(0, (0.1, 0.1), True, None, 0.1, -0.5, 0.5, 0.01),  # captured, margin 5 % of D
        SamplePoint(1, (0.2, 0.2), True, None, 0.001, -0.5, 0.5, 0.01),  # captured, margin 0.05 %
        SamplePoint(2, (0.3, 0.3), False, "ac", 0.05, math.nan, math.nan, 0.0),
    ]

    def rec(tid: int, point: int, kind: str, outcome: str, tmin: float = 0.0, tmax: float = 0.0) -> TrialRecord:
        res = {"outcome": outcome, "theta_min": tmin, "theta_max": tmax, "escape_time": 0.5 if outcome == "escaped" else None}
        return TrialRecord(tid, point, kind, 0, tid, float(tid), res)

    trials = [
        rec(0, 0, "random", "caged", -0.2, 0.6),  # violates ψ + tol = 0.51
        rec(1, 0, "random", "immobile"),
        rec(2, 1, "random", "escaped"),  # contradiction at small margin
        rec(3, 1, "random", "invalid"),
        rec(4, 2, "random", "caged"),
        rec(5, 2, "random", "escaped"),
        rec(6, 2, "certificate", "caged"),  # failed certificate
    ]
    r = summarize(info, pts, trials)
    assert r.confusion == {"captured": {"escaped": 1, "never": 1, "undecided": 0}, "not_captured": {"escaped": 1, "never": 0, "undecided": 0}}
    assert [x.point for x in r.contradictions] == [1] and r.contradictions[0].trial_ids == (2,)
    assert r.contradictions_at(0.01) == ()
    assert [v.trial_id for v in r.orientation_violations] == [0]
    assert r.orientation_violations[0].excess == pytest.approx(0.09)
    assert [(f.point, f.trial_id) for f in r.certificate_failures] == [(2, 6)]
    assert [t.trial_id for t in r.invalid_trials] == [3]
    assert r.discovery["random"]["by_kind"]["ac"] == (1, 1, 1.0)
    assert r.discovery["certificate"]["by_kind"]["ac"] == (1, 0, 0.0)
    assert r.discovery["random"]["per_trial"] == (2, 1, 0.5)
    assert r.complete and r.trials_run == 7 and r.orientation_unchecked == 0
    assert summarize(info, pts, trials[::-1]) == r  # order of records is irrelevant


def test_stratified_sample() -> None:
    box = (-1.0, 2.0, 3.0, 4.0)
    pts = stratified_sample(box, 50, seed=4)
    assert pts.shape == (50, 2)
    assert np.all((pts >= [-1.0, 2.0]) & (pts < [3.0, 4.0]))
    assert np.array_equal(pts, stratified_sample(box, 50, seed=4))
    assert not np.array_equal(pts, stratified_sample(box, 50, seed=5))
    # one point per cell of the nx × ny grid
    nx = int(round(math.sqrt(50 * 4.0 / 2.0)))
    ny = math.ceil(50 / nx)
    cells = np.floor((pts - [-1.0, 2.0]) / [4.0 / nx, 2.0 / ny]).astype(int)
    assert len({tuple(c) for c in cells}) == 50


def test_margins_bound_the_distance_to_a_verdict_change(scenario: Path) -> None:
    """Independent of the region's vector outline: classify on a circle of 0.9 × margin around
    each sample gives the sample's own verdict everywhere (the margin is a distance to ∂X)."""
    from analytic.capture import classify

    plan = plan_campaign(Scenario.load(scenario), CampaignSettings(samples=36, trials=1, seed=1))
    t = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ring = np.c_[np.cos(t), np.sin(t)]
    checked = 0
    for p in plan.points:
        m = p.margin - plan.region.refine_tolerance
        if not (math.isfinite(m) and m > 1e-3 * plan.info.diameter):
            continue
        cls = classify(plan.problem, np.asarray(p.c) + 0.9 * m * ring)
        assert np.all(np.asarray(cls.captured) == p.captured), p
        checked += 1
    assert checked > 10


# ------------------------------------------------------------------ CLI
def test_cli_json(scenario: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["validate", str(scenario), "--samples", "8", "--trials", "1", "--max-time", "0.5", "--workers", "1"]
    code = main([*args, "--log", str(tmp_path / "v.mcap"), "--report", str(tmp_path / "rep"), "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["report"]["complete"] is True and Path(out["log"]).exists()
    assert (tmp_path / "rep" / "agreement.png").exists() and (tmp_path / "rep" / "power.png").exists()
    assert out["report"]["info"]["shaker"] == "explore" and out["report"]["power"]["statements"]
    code = main([*args, "--shaker", "random", "--stress", "--uniform-share", "1", "--log", str(tmp_path / "w.mcap"), "--report", str(tmp_path / "rep2"), "--json"])
    assert code == 0
    info = json.loads(capsys.readouterr().out)["report"]["info"]
    assert info["shaker"] == "random" and info["stress"]["trials"] == 1 and info["sampling"]["uniform"] == 8


@pytest.mark.parametrize("bad", [["--samples", "0"], ["--workers", "0"], ["--max-time", "-1"], ["--seed", "-3"], ["--shaker", "nope"], ["--uniform-share", "2"]])
def test_cli_bad_input(scenario: Path, bad: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(scenario), *bad]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err


def test_cli_resume_other_campaign(serial, scenario: Path, folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = folder / "cli-other.mcap"
    shutil.copy(folder / "serial.mcap", log)
    assert main(["validate", str(scenario), "--samples", "36", "--seed", "9", "--log", str(log), "--resume", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    # options not given come from the log (--trials 1, --max-time 1.5); the given one that differs
    # is named with its logged and its given value
    assert "resume: options from" in err and "--trials 1" in err
    assert "different campaign (--seed differs: 1 in the log, 9 requested)" in err and "Traceback" not in err


def test_cli_resume_takes_the_campaign_options_from_the_log(
    serial, scenario: Path, folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """README's resume line gives only --log and --resume (issue 10: it failed with "campaign differ")."""
    from cagesim.logs.reader import read_log

    log = folder / "cli-resume.mcap"
    raw = (folder / "serial.mcap").read_bytes()
    log.write_bytes(raw[: len(raw) // 2])  # cut short, as by a crash
    assert 0 < len(read_validation(log).trials) < serial.trials_run
    assert main(["validate", str(scenario), "--log", str(log), "--resume", "--workers", "1", "--report",
                 str(folder / "cli-resume"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["report"]["trials_run"] == serial.trials_run
    assert read_validation(log).summarize() == serial and not read_log(log).truncated


def test_resume_refuses_a_foreign_log(scenario: Path, tmp_path: Path) -> None:
    """--resume never overwrites a log that is not a validation campaign."""
    import numpy as np

    from cagesim import LogWriter, RandomWrenchShaker, build_world, run_trial

    sc = Scenario.load(scenario)
    log = tmp_path / "simulate.mcap"
    world = build_world(sc.polygon, np.array([sc.a, sc.b]), sc.radius)
    with LogWriter(log, scenario=sc) as w:
        run_trial(world, RandomWrenchShaker(), 0, 0.1, logger=w, log_every=0)
    before = log.read_bytes()
    with pytest.raises(UsageError, match="not a validation log"):
        validate(scenario, log=log, resume=True, **CAMPAIGN)
    assert log.read_bytes() == before
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(UsageError, match="cannot read"):
        validate(scenario, log=tmp_path / "junk.mcap", resume=True, **CAMPAIGN)


def test_campaign_logs_are_byte_reproducible(scenario: Path, folder: Path) -> None:
    """Issue 10: wall times (each trial's, the throughput record) made two identical runs differ, and
    the scenario path was stored as given (absolute or not). Now: the same bytes, whatever the path."""
    from cagesim.logs.reader import read_log

    a, b = folder / "rep-a.mcap", folder / "rep-b.mcap"
    small = {**CAMPAIGN, "samples": 8}
    validate(scenario, log=a, **small)
    rel = Path(os.path.relpath(scenario))
    validate(rel if len(str(rel)) < len(str(scenario)) else scenario.resolve(), log=b, **small)
    assert a.read_bytes() == b.read_bytes()
    data = read_log(a)
    assert data.run.metadata["cagesim"]["scenario_file"] == scenario.name
    assert str(scenario.parent) not in a.read_bytes().decode("latin-1")
    assert all("wall_time" not in m.data["result"] for m in data.topics["/validation/trial"])
    assert "throughput" not in data.topics["/validation/report"][0].data
