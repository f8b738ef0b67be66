"""Validation campaigns judged by the general cage verifier (any part, any robots, any free robot).

Small campaigns on the non-convex L-bracket (four robots, the free one ``c``): the theory the
campaign reports, no contradiction at a certified margin >= 1 % D, every escape-path replay
escapes, undecided samples kept apart, the same report whatever the backend and after an
interrupted run is resumed; on the convex nine-gon the general verifier agrees with
Erickson's classify wherever it decides; bad options exit 2 with one line.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analytic import CaptureProblem, classify
from cagesim.cli.main import main
from cagesim.scenario import Scenario, ScenarioError
from cagesim.validation.backends import PoolBackend
from cagesim.validation.campaign import CampaignSettings, choose_theory, plan_campaign
from cagesim.validation.log import read_validation
from cagesim.validation.report import TrialKind, TrialRecord
from cagesim.validation.run import validate
from cagesim.validation.theory import Theory

REPO = Path(__file__).resolve().parents[2]
BRACKET = REPO / "scenarios" / "cage" / "l_bracket_caged.toml"
TEE_OPEN = REPO / "scenarios" / "cage" / "tee_open.toml"
NINEGON = REPO / "scenarios" / "ninegon.toml"
CAMPAIGN = dict(samples=8, trials=1, seed=3, max_time=1.0)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("validate_cage")


@pytest.fixture(scope="module")
def serial(folder: Path):
    return validate(BRACKET, log=folder / "serial.mcap", **CAMPAIGN)


def test_theory_is_chosen_and_reported() -> None:
    nine, tee = Scenario.load(NINEGON), Scenario.load(TEE_OPEN)
    assert choose_theory(nine, CampaignSettings()) == (Theory.ERICKSON, "")
    theory, why = choose_theory(nine, CampaignSettings(theory="cage"))
    assert theory is Theory.CAGE and why
    theory, why = choose_theory(tee, CampaignSettings())
    assert theory is Theory.CAGE and "convex" in why
    with pytest.raises(ScenarioError, match="does not apply"):
        choose_theory(tee, CampaignSettings(theory="erickson"))
    with pytest.raises(ScenarioError, match="not a robot of this scenario"):
        choose_theory(tee, CampaignSettings(free="zz"))


def test_non_convex_campaign_agrees_with_physics(serial) -> None:
    r = serial
    assert r.info.theory == "verify_cage" and r.info.free == "c" and r.info.labels == ("a", "b", "others.0", "c")
    assert r.complete and r.points > 0
    assert r.contradictions_at(0.01) == ()  # captured at a certified margin >= 1 % D, yet escaped: none
    assert r.certificate_failures == ()  # every escape-path replay escaped
    assert r.discovery["certificate"]["by_kind"]["path"].total == r.points - r.captured_points - r.undecided_points
    # undecided samples have their own row and never enter agreement or contradictions
    assert sum(r.confusion["undecided"].values()) == r.undecided_points == len(r.undecided)
    undecided = {u.point for u in r.undecided}
    assert not undecided & {x.point for x in r.contradictions}
    assert r.invalid_trials == ()


def test_log_records_the_theory_and_reads_back(serial, folder: Path) -> None:
    back = read_validation(folder / "serial.mcap")
    assert back.info == serial.info and back.summarize() == serial
    assert back.header["labels"] == ["a", "b", "others.0", "c"] and len(back.header["robots"]) == 3
    kinds = {t.kind for t in back.trials}
    assert TrialKind.CERTIFICATE in kinds  # the escape-path replays


def test_same_report_on_a_pool(serial) -> None:
    with PoolBackend(2) as pool:
        assert validate(BRACKET, backend=pool, **CAMPAIGN) == serial


def test_interrupted_cage_campaign_resumes(serial, folder: Path) -> None:
    log = folder / "interrupted.mcap"
    seen: list[int] = []

    def interrupt(record: TrialRecord) -> None:
        seen.append(record.trial_id)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        validate(BRACKET, log=log, on_result=interrupt, **CAMPAIGN)
    assert validate(BRACKET, log=log, resume=True, **CAMPAIGN) == serial


def test_general_verifier_agrees_with_erickson_on_a_convex_part() -> None:
    """Cross-check 1 at the campaign level: the cage theory's decided verdicts equal classify's."""
    plan = plan_campaign(Scenario.load(NINEGON), CampaignSettings(samples=16, seed=5, theory="cage"))
    assert plan.theory is Theory.CAGE and plan.problem is None
    a, b = (np.asarray(p, dtype=float) for p in plan.context.fixed)
    problem = CaptureProblem(plan.context.polygon, a, b, radius=plan.context.radius)
    decided = [p for p in plan.points if not p.undecided]
    assert len(decided) >= 0.8 * len(plan.points)
    got = classify(problem, np.array([p.c for p in decided])).captured
    assert [bool(v) for v in got] == [p.captured for p in decided]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["validate", str(TEE_OPEN), "--free", "zz"], ["'zz' is not a robot", "robots: a, b, c"]),
        (["validate", str(TEE_OPEN), "--theory", "erickson"], ["does not apply"]),
        (["validate", str(TEE_OPEN), "--tolerance", "2"], ["--tolerance"]),
    ],
)
def test_bad_cage_options_exit_2(argv: list[str], words: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*argv, "--samples", "2", "--log", str(tmp_path / "x.mcap"), "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_a_scenario_without_robots_samples_the_only_one(tmp_path: Path) -> None:
    """No robot in the file: c is the only robot (fixed: none); one disc never cages, and the replays show it."""
    bare = tmp_path / "bare.toml"
    bare.write_text('name = "bare"\n[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n', encoding="utf-8")
    r = validate(bare, samples=4, trials=1, max_time=0.5, report_dir=tmp_path / "rep")
    assert r.info.theory == "verify_cage" and r.info.labels == ("c",)
    assert r.points > 0 and r.captured_points == 0 and r.undecided_points == 0
    assert r.certificate_failures == () and r.discovery["certificate"]["overall"].escaped == r.points
    assert (tmp_path / "rep" / "agreement.png").exists()
