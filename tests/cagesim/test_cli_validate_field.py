"""``cagesim validate --field``: the energy campaign from the command line (table, JSON, picture, exit codes)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cagesim.cli.main import main

REPO = Path(__file__).resolve().parents[2]
RECT = str(REPO / "scenarios" / "energy" / "rectangle_two_fingers.toml")


def test_energy_campaign_from_the_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["validate", RECT, "--field", "0,-1", "--trials", "1", "--max-time", "1", "--workers", "1",
            "--log", str(tmp_path / "e.mcap"), "--report", str(tmp_path / "rep"), "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    rep = out["report"]
    assert rep["status"] == "bounded" and rep["field"] == [0.0, -1.0]
    assert rep["contradictions"] == [] and rep["escapes_below"] == 0
    assert rep["replay_escape_rate"] == 1.0  # the upper bound's path escapes above upper·(1 + δ)
    assert Path(out["png"]).stat().st_size > 10_000 and (tmp_path / "rep" / "energy_report.json").exists()
    assert (tmp_path / "e.mcap").stat().st_size > 0
    # review: the contradictions recounted from the logged trials are the logged report's (none)
    from dataclasses import replace

    from cagesim.validation.review import energy_section, review_log

    rv = review_log(tmp_path / "e.mcap")
    sec = next(s for s in rv.sections if s.title == "energy campaign")
    assert sec.json["matches_logged"] is True and sec.json["contradictions_recounted"] == []
    # the recount can disagree: with the lower bound claimed far higher, every escape is a contradiction
    escaped = [t.trial_id for t in rv.log.trials if t.result is not None and t.result.outcome.value == "escaped"]
    assert escaped
    fake = replace(rv, log=replace(rv.log, run=replace(rv.log.run, prediction={**rv.log.run.prediction, "lower": 1e9})))
    bad = energy_section(fake)
    assert bad is not None and bad.json["matches_logged"] is False and bad.json["contradictions_recounted"] == sorted(escaped)


def test_theory_energy_is_the_energy_campaign_of_field(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--theory energy`` runs what ``--field`` runs: the energy campaign, under the scenario's field unless
    ``--field X,Y`` is given (the campaign itself is tested above)."""
    import cagesim.cli.commands.validate as cmd

    seen: list[tuple[object, object]] = []
    monkeypatch.setattr(cmd, "run_energy", lambda args, scenario: seen.append((args.field, args.theory)) or 0)
    assert main(["validate", RECT, "--theory", "energy"]) == 0
    assert main(["validate", RECT, "--theory", "energy", "--field", "-1,0"]) == 0
    assert main(["validate", RECT, "--field"]) == 0
    assert seen == [("scenario", None), ("-1,0", None), ("scenario", None)]
    monkeypatch.undo()
    assert main(["validate", RECT, "--theory", "energy", "--shaker", "random", "--log", str(tmp_path / "x.mcap")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--shaker" in err and "energy campaigns" in err


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--field", "0"], ["--field", "X,Y"]),
        (["--field", "0,-1", "--resume"], ["--resume", "no such log"]),
        (["--field", "0,-1", "--free", "a"], ["--free", "--placements"]),
        (["--field", "0,-1", "--placements", "grid:1"], ["placements", "grid:N"]),
        (["--field", "0,-1", "--theory", "cage"], ["--theory", "energy campaigns"]),
        (["--placements", "sample"], ["--placements", "--field"]),
    ],
)
def test_bad_energy_options_exit_2(extra: list[str], words: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", RECT, *extra, "--log", str(tmp_path / "x.mcap"), "--report", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
