"""``cagesim cage`` and the general-cage scenarios of scenarios/cage/."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from analytic import CageStatus, check_proof, verify_cage
from cagesim.cli.main import main
from cagesim.scenario import Scenario
from tests.analytic.cage_checks import hull_escaped, swept_collision_free

REPO = Path(__file__).resolve().parents[2]
CAGE_SCENARIOS = sorted((REPO / "scenarios" / "cage").glob("*.toml"))


def test_there_are_enough_cage_scenarios():
    assert len(CAGE_SCENARIOS) >= 5
    readme = (REPO / "scenarios" / "README.md").read_text()
    for f in CAGE_SCENARIOS:
        assert f"`cage/{f.name}`" in readme, f"{f.name} has no README line"
        s = Scenario.load(f)
        assert 3 <= len(s.robots) <= 6


@pytest.mark.slow
@pytest.mark.parametrize("path", CAGE_SCENARIOS, ids=[p.stem for p in CAGE_SCENARIOS])
def test_cage_scenarios_have_the_verdict_their_name_says(path):
    s = Scenario.load(path)
    robots = np.asarray(s.robots, float)
    v = verify_cage(s.polygon, robots, s.radius)
    want = CageStatus.CAPTURED if path.stem.endswith("_caged") else CageStatus.ESCAPES
    assert v.status == want
    if want == CageStatus.CAPTURED:
        assert check_proof(s.polygon, robots, s.radius, v.proof)
    else:
        D = s.polygon.diameter
        ok, why = swept_collision_free(s.polygon.vertices, robots, s.radius, np.asarray(v.path), step=5e-3 * D, slack=s.polygon.tol.contact * D)
        assert ok, why
        assert hull_escaped(s.polygon.vertices, robots, s.radius, v.path[-1])


def test_cli_cage_json_and_picture(tmp_path, capsys):
    f = REPO / "scenarios" / "cage" / "tee_open.toml"
    png = tmp_path / "t.png"
    assert main(["cage", str(f), "--json", "--png", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "escapes" and out["proof_checked"] is None
    assert len(out["path_poses"]) >= 2 and png.exists() and png.stat().st_size > 0
    assert main(["cage", str(REPO / "scenarios" / "cage" / "tee_caged.toml"), "--no-png"]) == 0
    assert "captured" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv,words",
    [
        (["cage", "nowhere.toml"], ["nowhere.toml"]),
        (["cage", "scenarios/cage/tee_open.toml", "--tolerance", "2"], ["--tolerance"]),
        (["cage", "scenarios/cage/tee_open.toml", "--region", "4", "--free", "zz"], ["--free", "zz"]),
    ],
)
def test_cli_cage_bad_input_exits_2_with_one_line(argv, words, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    assert main(argv + ["--no-png"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(w in err[0] for w in words)


def test_cli_cage_robot_inside_part_exits_2(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text('[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\na = [0.5, 0.5]\nb = [2, 2]\nc = [3, 3]\n')
    assert main(["cage", str(f), "--no-png"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "robot 0" in err[0]


def test_cli_cage_reports_the_escape_path_length(capsys):
    """The escape path's length (translation + ρ·|Δθ|) is printed and in --json, and agrees with its poses."""
    path = str(Path(__file__).resolve().parents[2] / "scenarios" / "cage" / "tee_open.toml")
    assert main(["cage", path, "--no-png", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    poses = np.asarray(out["path_poses"])
    sc = Scenario.load(path)
    rho = float(np.max(np.linalg.norm(sc.polygon.vertices - sc.polygon.centroid, axis=1)))
    steps = np.diff(poses, axis=0)
    expected = float(np.sum(np.hypot(steps[:, 0], steps[:, 1]) + rho * np.abs(steps[:, 2])))
    assert out["path_length"] == pytest.approx(expected, rel=1e-9)
    assert len(poses) < 100
    assert main(["cage", path, "--no-png"]) == 0
    assert "escape path" in capsys.readouterr().out
