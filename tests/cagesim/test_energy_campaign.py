"""Energy campaigns: budgets below the lower bound never free the part, the path replay above
the upper bound does, δ is measured, trials are recorded with field and budget, and the campaign
is the same on every backend."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
from mcap.reader import make_reader

from analytic.field import FieldError
from cagesim.errors import UsageError
from cagesim.logs.format import _SCHEMAS, TOPICS
from cagesim.logs.reader import read_log
from cagesim.logs.writer import LogWriter
from cagesim.scenario import Scenario
from cagesim.validation.backends import PoolBackend, SerialBackend
from cagesim.validation.energy_campaign import REPORT_TOPIC, _field_of, validate_energy
from cagesim.validation.tasks import FINDING_LOG_EVERY

REPO = Path(__file__).resolve().parents[2]
ENERGY = REPO / "scenarios" / "energy"
SMALL = dict(trials=2, levels=((1.0,), (1.0,)), shakers=("random", "ou"), max_time=2.0)


@pytest.fixture(scope="module")
def rectangle(tmp_path_factory):  # noqa: ANN001, ANN201
    out = tmp_path_factory.mktemp("energy")
    rep = validate_energy(ENERGY / "rectangle_two_fingers.toml", seed=3, log=out / "serial.mcap", report_dir=out, **SMALL)
    return rep, out


def test_rectangle_bounds_bracket_the_closed_form(rectangle) -> None:  # noqa: ANN001
    # The rectangle (1.2 x 1) turns 45 degrees over the right finger until its unit-height edge
    # lies on it: E = y_f + r + h/2 - c_y, with the finger centre and radius the physics uses
    # (point fingers become discs of the floor radius, pushed out to touch).
    rep, out = rectangle
    s = Scenario.load(ENERGY / "rectangle_two_fingers.toml")
    info = json.loads(read_log(out / "serial.mcap").run.attachments["prediction.json"])
    y_f = max(p[1] for p in info["robots"])
    closed = y_f + rep.radius + 0.5 - float(s.polygon.centroid[1])
    assert rep.status == "bounded"
    assert rep.lower <= closed <= rep.upper
    assert rep.upper - rep.lower <= 0.01 * 1.0 * float(s.polygon.diameter)


def test_rectangle_never_escapes_below_lower_and_the_replay_escapes_above(rectangle) -> None:  # noqa: ANN001
    rep, _ = rectangle
    below = [lv for lv in rep.levels if lv.level.side == "below"]
    above = [lv for lv in rep.levels if lv.level.side == "above"]
    assert len(below) == 1 and len(above) == 1
    assert all(lv.level.e_inject < rep.lower * (1 - rep.delta_nominal) + 1e-12 for lv in below)
    assert all(lv.level.e_inject > rep.upper * (1 + rep.delta_nominal) - 1e-12 for lv in above)
    assert rep.contradictions == () and rep.escapes_below == 0
    assert all(lv.shaking_escapes == 0 and lv.replay == "caged" for lv in below)
    assert above[0].replay == "escaped" and rep.replay_escape_rate == 1.0
    assert all(t.outcome != "invalid" for t in rep.trials)
    # δ measured, small, and what the trials say it is
    g = 1.0
    assert 0 < rep.delta <= rep.delta_nominal and rep.delta_ok
    assert rep.delta == max(t.slack(g) / t.e_inject for t in rep.trials)
    assert all(t.max_energy <= t.e_inject * (1 + rep.delta) for t in rep.trials)


def test_every_trial_is_logged_with_field_and_budget(rectangle) -> None:  # noqa: ANN001
    rep, out = rectangle
    data = read_log(out / "serial.mcap")
    assert len(data.trials) == len(rep.trials) == 2 * (2 + 1)
    for logged, t in zip(data.trials, rep.trials):
        assert logged.field == (0.0, -1.0) and logged.energy_budget == t.e_inject
        assert logged.trial_id == t.trial_id and logged.seed == t.seed
        assert logged.result is not None and logged.result.outcome.value == t.outcome
        assert logged.result.max_energy == t.max_energy
    assert data.run.metadata["cagesim"]["campaign"] == "energy"
    assert "escape_path.json" in data.run.attachments
    (report,) = [m.data for m in data.topics.get(REPORT_TOPIC, [])]
    assert report["contradictions"] == [] and report["lower"] == rep.lower
    assert json.loads((out / "energy_report.json").read_text())["escapes_below"] == 0


def test_the_same_campaign_on_a_pool_gives_the_same_report_and_log(tmp_path) -> None:  # noqa: ANN001
    kw = dict(trials=3, levels=((0.9,), (1.5,)), replay=False, max_time=1.0, seed=5)
    one = validate_energy(ENERGY / "rectangle_two_fingers.toml", log=tmp_path / "serial.mcap", **kw)
    with PoolBackend(2) as pool:
        two = validate_energy(ENERGY / "rectangle_two_fingers.toml", backend=pool, log=tmp_path / "pool.mcap", **kw)
    assert two == one and two.backend["name"] == "pool"
    assert (tmp_path / "pool.mcap").read_bytes() == (tmp_path / "serial.mcap").read_bytes()


def test_a_part_caged_at_every_energy_never_escapes() -> None:
    rep = validate_energy(ENERGY / "four_disc_L.toml", trials=1, levels=((0.5,), (2.0,)), max_time=2.0, backend=SerialBackend())
    assert rep.status == "infinite" and math.isinf(rep.lower)
    assert [lv.level.side for lv in rep.levels] == ["below", "below"]
    assert rep.replay_escape_rate is None and rep.shaking_escape_rate_above is None
    assert not any(t.escaped for t in rep.trials) and rep.contradictions == ()
    assert rep.to_dict()["lower"] is None  # infinite as JSON null


def test_absolute_budgets_are_placed_against_the_bounds() -> None:
    rep = validate_energy(ENERGY / "rectangle_two_fingers.toml", levels=[0.5, 0.05, 0.19], trials=1, replay=False, max_time=0.5)
    assert [(lv.level.e_inject, lv.level.side) for lv in rep.levels] == [(0.05, "below"), (0.19, "between"), (0.5, "above")]
    assert rep.levels[0].level.factor == pytest.approx(0.05 / (rep.lower * 0.95))
    assert rep.levels[1].level.factor == pytest.approx(0.19 / rep.lower)
    assert rep.levels[2].level.factor == pytest.approx(0.5 / (rep.upper * 1.05))
    assert len(rep.trials) == 3 and not rep.trials[0].escaped


def test_bad_input() -> None:
    # no [energy] field: (0, -1), the fallback of `cagesim energy` too (analytic.field.DEFAULT_FIELD)
    assert _field_of(Scenario.load(REPO / "scenarios" / "ninegon.toml"), None) == (0.0, -1.0)
    with pytest.raises(FieldError, match="zero"):
        validate_energy(ENERGY / "u_hanging.toml", field=(0, 0))
    with pytest.raises(UsageError, match="shaker"):
        validate_energy(ENERGY / "u_hanging.toml", shakers=("nope",))
    for bad in (((1.5,), (2.0,)), ((0.5,), (0.5,)), (), (0.1, -1.0), (math.inf,)):
        with pytest.raises(UsageError, match="levels"):
            validate_energy(ENERGY / "u_hanging.toml", levels=bad)


@pytest.mark.skipif(shutil.which("node") is None, reason="node is not installed (the Foxglove reader check needs node >= 18)")
def test_the_energy_log_reads_in_the_foxglove_stack(rectangle) -> None:  # noqa: ANN001
    from tests.cagesim.test_foxglove_node import run_check

    _, out = rectangle
    code, (result,) = run_check(out / "serial.mcap")
    assert code == 0 and result["errors"] == [], result["errors"]
    assert result["topics"][REPORT_TOPIC] == 1 and result["trials"] == 6
    for topic in ("metrics", "wrench", "energy"):  # the layout's plots have data
        assert result["topics"][TOPICS[topic]] >= 6, topic


# ------------------------------------------------------------- trajectories and energy in the log
def _energy_by_trial(data) -> dict[int, list[dict]]:  # noqa: ANN001
    out: dict[int, list[dict]] = {}
    for m in data.topics.get(TOPICS["energy"], []):
        out.setdefault(m.data["trial"], []).append(m.data)
    return out


def test_every_trial_carries_metrics_wrench_and_energy(rectangle) -> None:  # noqa: ANN001
    # Before: an energy campaign's log had start and end records only (0 /cagesim/metrics,
    # 0 /cagesim/wrench messages), so the shipped layout's plots were empty.
    rep, out = rectangle
    data = read_log(out / "serial.mcap")
    energy = _energy_by_trial(data)
    assert len(data.trials) == len(rep.trials)
    for logged in data.trials:
        n = len(logged.poses)
        steps = logged.result.steps
        assert n == steps // FINDING_LOG_EVERY + 1 + (logged.result.outcome.value == "escaped" and steps % FINDING_LOG_EVERY != 0)
        assert len(logged.metrics) == n and len(logged.wrench_records) >= 1
        assert [e["t"] for e in energy[logged.trial_id]] == logged.poses[:, 0].tolist()


def test_logged_energy_is_e_mech_of_the_logged_state(rectangle) -> None:  # noqa: ANN001
    rep, out = rectangle
    data = read_log(out / "serial.mcap")
    settings = json.loads(data.run.attachments["settings.json"])
    mass = settings["mass"]
    energy = _energy_by_trial(data)
    fx, fy = rep.field
    for logged in data.trials:
        x0, y0, _ = logged.start["initial_pose"]
        res = logged.result
        for e, (t, x, y, _th), (_, _pen, ke) in zip(energy[logged.trial_id], logged.poses, logged.metrics):
            assert set(e) == {"trial", "t", "kinetic", "potential", "total", "budget"}
            assert e["budget"] == logged.energy_budget
            assert e["kinetic"] == pytest.approx(ke / mass, rel=1e-9, abs=1e-15)
            assert e["potential"] == pytest.approx(-(fx * (x - x0) + fy * (y - y0)), rel=1e-12, abs=1e-15)
            assert e["total"] == e["kinetic"] + e["potential"]
            if t > 0:  # after the caps and the clamp: within the budget (or the potential alone) and the trial's max
                assert e["total"] <= max(e["budget"], res.max_potential) + 1e-12
                assert e["total"] <= res.max_energy + 1e-12
        assert max(e["total"] for e in energy[logged.trial_id]) > 0.2 * logged.energy_budget  # the shaker did spend energy


def test_a_field_without_budget_logs_energy_and_no_field_logs_none(tmp_path) -> None:  # noqa: ANN001
    from analytic import Polygon
    from cagesim.physics.shakers import RandomWrenchShaker
    from cagesim.physics.trial import run_trial
    from cagesim.physics.world import build_world

    rect = Polygon.from_points([(0, 0), (0.848528, 0.848528), (0.141421, 1.555635), (-0.707107, 0.707107)])
    fingers = [(0.459619, 0.459619), (-0.459619, 0.459619)]
    for field, expect in (((0.0, -1.0), True), ((0.0, 0.0), False)):
        path = tmp_path / f"{expect}.mcap"
        with LogWriter(path) as log:
            run_trial(build_world(rect, fingers, 0.0, field=field), RandomWrenchShaker(), 2, 0.5, log, log_every=7)
        data = read_log(path)
        msgs = data.topics.get(TOPICS["energy"], [])
        assert (len(msgs) == len(data.trials[0].poses)) is expect and bool(msgs) is expect
        assert all("budget" not in m.data for m in msgs)
        with open(path, "rb") as f:
            assert (TOPICS["energy"] in {c.topic for c in make_reader(f).get_summary().channels.values()}) is expect


def test_review_reads_the_log_with_trajectories(rectangle, capsys) -> None:  # noqa: ANN001
    from cagesim.cli.main import main

    _, out = rectangle
    assert main(["review", str(out / "serial.mcap"), "--trials"]) == 0
    assert "contradictions" in capsys.readouterr().out


def test_the_layout_plots_the_logged_energy_fields() -> None:
    layout = json.loads((REPO / "foxglove" / "cagesim-layout.json").read_text())
    props = set(_SCHEMAS[TOPICS["energy"]]["properties"])
    paths = [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]
    energy = sorted(p.split(".", 1)[1] for p in paths if p.split(".", 1)[0] == TOPICS["energy"])
    assert energy == sorted(["kinetic", "potential", "total", "budget"]) and set(energy) <= props
    assert "Plot!energy" in json.dumps(layout["layout"])


# ------------------------------------------------------------------ one pipeline: sweeps, resume, power
# a declared design: finger b moved down and out (it still holds the rectangle), a draw near the
# part that holds nothing (upper = 0), one the part leaves at an energy the bounds cannot tell
# from 0 (upper < 0.01 g·D), and one on the part (skipped)
SWEEP = dict(
    trials=1, levels=((0.9,), (1.0, 1.5, 3.0)), shakers=("random",), max_time=1.0, seed=2, free="b",
    placements=[(-0.5, 0.42), (-0.3396491334601315, 1.385979470596999), (-0.8786255863137603, 0.6991147062471029), (-0.44, 0.44)],
)


def test_an_energy_campaign_sweeps_placements_each_with_its_own_bounds(tmp_path: Path) -> None:
    """Issue 21: energy campaigns ran at one placement only. Now they sweep the free robot, each
    placement with its own escape-energy bounds and levels, and are identical on a pool."""
    one = validate_energy(ENERGY / "rectangle_two_fingers.toml", log=tmp_path / "serial.mcap", **SWEEP)
    assert len(one.placements) >= 2 and one.placements[0]["c"] != one.placements[1]["c"]
    # every placement has levels, except those the part falls out of (upper within the bounds'
    # tolerance 0.01 g·D of 0: any budget frees it, the escape rates above would say nothing)
    resolution = 0.01 * Scenario.load(ENERGY / "rectangle_two_fingers.toml").polygon.diameter
    assert len(one.placements) == 4  # the one on the part skipped
    assert {lv.placement for lv in one.levels} == {p for p, pl in enumerate(one.placements) if pl["upper"] > resolution} == {0, 1}
    assert one.placements[2]["upper"] == 0.0 and 0 < one.placements[3]["upper"] < resolution
    for p, pl in enumerate(one.placements):
        mine = [lv for lv in one.levels if lv.placement == p]
        if pl["upper"] is not None:
            assert all(lv.level.e_inject > pl["upper"] for lv in mine if lv.level.side == "above")
    assert one.contradictions == ()
    with PoolBackend(2) as pool:
        two = validate_energy(ENERGY / "rectangle_two_fingers.toml", backend=pool, log=tmp_path / "pool.mcap", **SWEEP)
    assert two == one
    assert (tmp_path / "pool.mcap").read_bytes() == (tmp_path / "serial.mcap").read_bytes()
    # review recounts each trial against its own placement's lower bound (logged in its start record)
    from cagesim.validation.review import review_log

    rv = review_log(tmp_path / "serial.mcap")
    sec = next(s for s in rv.sections if s.title == "energy campaign")
    assert sec.json["matches_logged"] is True
    lowers = {t.start.get("energy_lower") for t in rv.log.trials}
    assert len(lowers) >= 2


def test_an_energy_campaign_resumes_after_kill_9_with_the_same_bytes(tmp_path: Path) -> None:
    """Issue 21: energy campaigns had no --resume. A log cut short (kill -9: no finalisation) resumes
    to the bytes and report of an uninterrupted run; so does one stopped by Ctrl-C."""
    kw = dict(trials=2, levels=((0.9,), (1.5,)), shakers=("random",), max_time=1.0, seed=4)
    full = validate_energy(ENERGY / "rectangle_two_fingers.toml", log=tmp_path / "full.mcap", **kw)
    data = (tmp_path / "full.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.5)])
    assert read_log(cut).truncated
    again = validate_energy(ENERGY / "rectangle_two_fingers.toml", log=cut, resume=True, **kw)
    assert again == full and cut.read_bytes() == data
    stopped = tmp_path / "stopped.mcap"
    seen: list[int] = []

    def interrupt(record: object) -> None:
        seen.append(1)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        validate_energy(ENERGY / "rectangle_two_fingers.toml", log=stopped, on_result=interrupt, **kw)
    assert validate_energy(ENERGY / "rectangle_two_fingers.toml", log=stopped, resume=True, **kw) == full
    assert stopped.read_bytes() == data


def test_the_energy_report_states_what_zero_escapes_below_is_worth(rectangle) -> None:  # noqa: ANN001
    """Issue 21, item 3: the escape rate at 1x, 1.5x and 3x upper·(1 + δ₀) with Wilson intervals, and
    the implication; the common report's discovery by margin band rides along."""
    rep, _ = rectangle
    rates = rep.power["rates_above"]
    assert list(rates) == ["1x", "1.5x", "3x"]
    assert rates["1x"]["trials"] == 2 and rates["1.5x"]["trials"] == 0
    lo, hi = rates["1x"]["wilson95"]
    assert 0.0 <= lo <= hi <= 1.0
    assert "at least one would have escaped with probability" in rep.power["sentence"]
    common = rep.power["common"]
    assert common["implications"] and all("sentence" in r for r in common["implications"])
    d = rep.to_dict()
    assert d["power"]["rates_above"]["1x"]["trials"] == 2


def test_an_energy_log_is_a_validation_log(rectangle) -> None:  # noqa: ANN001
    """The energy campaign writes the common pipeline's log: /validation/* topics whose records
    summarise to the same common report, with the energy theory named in the header."""
    from cagesim.validation.log import read_validation

    rep, out = rectangle
    back = read_validation(read_log(out / "serial.mcap"))
    assert back.info is not None and back.info.theory == "energy"
    assert len(back.trials) == len(rep.trials) and back.report is not None
    assert back.summarize().power == rep.power["common"]
