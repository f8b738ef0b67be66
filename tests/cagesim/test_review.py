"""Review of logs: counts, the prediction re-check, pictures, sections, damaged files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analytic import Polygon
from cagesim.cli.main import main
from cagesim.logs.writer import LogWriter
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.trial import Outcome, run_trial
from cagesim.physics.world import build_world
from cagesim.validation.prediction import Agreement, agreement
from cagesim.validation.review import (
    BUILTIN_SECTIONS,
    ReviewSection,
    review_log,
    review_to_dict,
)

R = 0.1


def make_log(path: Path, prediction: dict) -> list:
    """Square between two robots (escapes) and a boxed square (immobile), one prediction for all."""
    P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    free = build_world(P, [(-R, 0.5), (1 + R, 0.5)], R)
    boxed = build_world(P, [(-R, 0.5), (1 + R, 0.5), (0.5, -R), (0.5, 1 + R)], R)
    results = []
    with LogWriter(path, settings=free.settings, prediction=prediction, metadata={"scenario": "squares"}) as log:
        for k, w in enumerate([free, boxed, free]):
            info = {"prediction": prediction, "labels": [chr(97 + i) for i in range(len(w.robots))]}
            results.append(run_trial(w, RandomWrenchShaker(), k, 1.5, log, trial_id=k, log_every=2, info=info))
        log.write_json("/test/report", {"ok": True}, 0)
    return results


CAPTURED = {"kind": "capture", "captured": True, "expected": "caged", "explanation": "says captured"}


@pytest.fixture(scope="module")
def logged(tmp_path_factory):  # noqa: ANN001, ANN201
    path = tmp_path_factory.mktemp("review") / "squares.mcap"
    return path, make_log(path, CAPTURED)


def test_agreement_table() -> None:
    free = {"kind": "capture", "captured": False}
    assert agreement(CAPTURED, Outcome.ESCAPED) is Agreement.CONTRADICTION
    assert agreement(CAPTURED, Outcome.CAGED) is Agreement.AGREE
    assert agreement(CAPTURED, Outcome.IMMOBILE) is Agreement.AGREE
    assert agreement(free, Outcome.ESCAPED) is Agreement.AGREE
    assert agreement(free, "caged") is Agreement.UNCONFIRMED
    assert agreement(free, Outcome.INVALID) is Agreement.INVALID
    assert agreement({"kind": "none"}, Outcome.ESCAPED) is Agreement.NO_PREDICTION
    assert agreement(None, Outcome.CAGED) is Agreement.NO_PREDICTION


def test_review_counts_and_disagreements(logged) -> None:  # noqa: ANN001
    path, results = logged
    rv = review_log(path)
    assert [r.outcome for r in rv.rows] == [r.outcome for r in results]
    assert [r.outcome for r in results] == [Outcome.ESCAPED, Outcome.IMMOBILE, Outcome.ESCAPED]
    assert rv.counts == {"escaped": 2, "caged": 0, "immobile": 1, "invalid": 0}
    # the prediction says captured: both escapes are contradictions, the immobile trial agrees
    assert [r.trial_id for r in rv.disagreements] == [0, 2]
    assert all(r.agreement is Agreement.CONTRADICTION for r in rv.disagreements)
    assert rv.rows[1].agreement is Agreement.AGREE
    assert rv.scenario == "squares" and rv.settings and rv.prediction == CAPTURED
    # re-derived from the logged geometry: the boxed trial's a, b, c (left, right, bottom) do not
    # capture the square (it slides up), so the logged "captured" is flagged; no c, no check
    assert [r.prediction_rederived for r in rv.rows] == [None, False, None]
    assert rv.topics["/test/report"][0].data == {"ok": True}
    d = review_to_dict(rv)
    json.dumps(d)
    assert d["disagreements"] == [0, 2] and d["counts"]["escaped"] == 2
    assert rv.unconfirmed == () and rv.agreements == {"agree": 1, "contradiction": 2}


NOT_CAPTURED = {"kind": "capture", "captured": False, "expected": "escaped", "explanation": "says escapes"}


def test_unconfirmed_is_counted_not_listed_invalid_is_listed(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    # predicted not captured: the boxed square's "immobile" is unconfirmed (an escape exists
    # per the prediction, shaking did not find it) -- not a disagreement; an invalid trial is one
    path = tmp_path / "free.mcap"
    make_log(path, NOT_CAPTURED)
    P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = [(-R, 0.5), (1 + R, 0.5), (0.5, -R), (0.5, 1 + R)]
    good = build_world(P, robots, R)
    bad = build_world(P, robots, R, good.settings.with_(dt=good.settings.dt * 5000.0))
    info = {"prediction": NOT_CAPTURED}
    inv = tmp_path / "invalid.mcap"
    with LogWriter(inv, settings=bad.settings, prediction=NOT_CAPTURED) as log:
        run_trial(good, RandomWrenchShaker(), 0, 1.0, log, trial_id=0, info=info)  # immobile: unconfirmed
        res = run_trial(bad, RandomWrenchShaker(force_scale=20.0), 0, 200 * bad.settings.dt, log, trial_id=1, info=info)
    assert res.outcome is Outcome.INVALID

    rv = review_log(path)
    assert [r.outcome for r in rv.rows] == [Outcome.ESCAPED, Outcome.IMMOBILE, Outcome.ESCAPED]
    assert rv.disagreements == ()
    assert [r.trial_id for r in rv.unconfirmed] == [1] and rv.agreements == {"agree": 2, "unconfirmed": 1}
    assert main(["review", str(path)]) == 0
    out = capsys.readouterr().out
    assert "disagreements with the prediction" not in out
    assert "unconfirmed: 1 trial(s)" in out and "no disagreement with the prediction (2 agree, 1 unconfirmed)" in out
    assert main(["review", str(path), "--trials"]) == 0  # per-trial detail on request
    assert capsys.readouterr().out.count("unconfirmed") >= 2
    assert main(["review", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["disagreements"] == [] and d["unconfirmed"] == [1]
    assert [t["agreement"] for t in d["trials"]] == ["agree", "unconfirmed", "agree"]

    rv = review_log(inv)
    assert [(r.trial_id, r.agreement) for r in rv.disagreements] == [(1, Agreement.INVALID)]
    assert [r.trial_id for r in rv.unconfirmed] == [0]
    assert main(["review", str(inv)]) == 0
    out = capsys.readouterr().out
    assert "disagreements with the prediction" in out and "invalid" in out and "unconfirmed: 1 trial(s)" in out


def test_sections_are_passed_explicitly(logged) -> None:  # noqa: ANN001
    """Sections come from the functions given to review_log (no registry, no import side effects)."""
    path, _ = logged

    def report(rv):  # noqa: ANN001, ANN202
        msgs = rv.topics.get("/test/report")
        if not msgs:
            return None
        return ReviewSection("test report", ["ok"], [[m.data["ok"]] for m in msgs], json={"n": len(msgs)})

    rv = review_log(path, sections=(*BUILTIN_SECTIONS, report))
    assert [s.title for s in rv.sections] == ["test report"]  # not a validation log: that section is None
    assert review_to_dict(rv)["sections"] == [{"title": "test report", "data": {"n": 1}}]
    assert review_log(path).sections == ()  # default: the built-in sections only
    assert review_log(path, sections=()).sections == ()


def test_review_cli_pictures(logged, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    path, _ = logged
    png, gif = tmp_path / "t0.png", tmp_path / "t0.gif"
    assert main(["review", str(path), "--trials", "--trial", "0", "--png", str(png), "--gif", str(gif)]) == 0
    out = capsys.readouterr().out
    assert "contradiction" in out and "escaped" in out and "immobile" in out
    assert "differs from the one re-derived" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames > 5
    assert main(["review", str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["counts"]["immobile"] == 1


def test_review_cli_bad_input(logged, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    path, _ = logged
    junk = tmp_path / "junk.mcap"
    junk.write_text("not an mcap file")
    assert main(["review", str(junk)]) == 2
    assert main(["review", str(tmp_path / "missing.mcap")]) == 2
    assert main(["review", str(path), "--trial", "9", "--png", str(tmp_path / "x.png")]) == 2
    assert main(["review", str(path), "--png", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("cagesim: error:") == 4 and "Traceback" not in err


@settings(deadline=None, max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fraction=st.floats(0.0, 1.0))
def test_review_of_truncated_log_never_crashes(logged, tmp_path: Path, capsys, fraction: float) -> None:  # noqa: ANN001
    path, results = logged
    raw = path.read_bytes()
    cut = int(fraction * len(raw))
    short = tmp_path / "cut.mcap"
    short.write_bytes(raw[:cut])
    assert main(["review", str(short), "--trials", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["truncated"] == (cut < len(raw))
    assert data["recovered_bytes"] <= cut
    for t in data["trials"]:
        if t["outcome"] is not None:
            assert t["outcome"] == results[t["trial"]].outcome.value
    assert main(["review", str(short), "--trials"]) == 0
    out = capsys.readouterr().out
    if cut < len(raw):
        assert "truncated" in out
    rv = review_log(short)
    done = [r for r in rv.rows if r.outcome is not None]
    if done and len(rv.log.trial(done[0].trial_id).poses):
        assert main(["review", str(short), "--trial", str(done[0].trial_id), "--png", str(tmp_path / "c.png")]) == 0
        capsys.readouterr()


def test_placed_outlines_match_polygon_placed() -> None:
    from cagesim.plots.trajectory import placed_outlines

    P = Polygon.from_points([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)])
    poses = np.array([[0.3, -0.2, 0.4], [5.0, 1.0, -2.0]])
    out = placed_outlines(P.vertices, poses)
    for q, o in zip(poses, out):
        np.testing.assert_allclose(o, P.placed(q), atol=1e-12)
