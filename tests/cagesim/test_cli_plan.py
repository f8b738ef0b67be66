"""``cagesim plan``: JSON output, scenario files loadable by ``cagesim cage``, the picture, exit 2 on bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cagesim.cli.main import main
from cagesim.scenario import Scenario

SQUARE = "[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\nradius = 0.05\n"


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("cagesim: error:"), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_plan_json_scenarios_and_picture(tmp_path, capsys):
    f = tmp_path / "sq.toml"
    f.write_text(SQUARE, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["plan", str(f), "--robots", "4", "--budget", "6", "--top", "2", "--seed", "1", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["k"] == 4 and d["measure"] == "margin" and d["radius"] == 0.05
    assert 1 <= len(d["placements"]) <= 2
    best = d["placements"][0]
    assert best["status"] == "captured" and best["margin_fraction_of_D"] > 0
    s = Scenario.load(best["scenario"])
    assert len(s.robots) == 4 and s.radius == 0.05
    np.testing.assert_allclose(s.robots, np.array(list(best["robots"].values())), rtol=0, atol=1e-9)
    # the written scenario is what `cagesim cage` decides: captured
    assert main(["cage", best["scenario"], "--no-png", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "captured"
    assert (out / "plan.png").stat().st_size > 1000


def test_plan_table(tmp_path, capsys):
    f = tmp_path / "sq.toml"
    f.write_text(SQUARE, encoding="utf-8")
    assert main(["plan", str(f), "--robots", "2", "--measure", "clearance", "--budget", "2", "--top", "1", "--out", str(tmp_path), "--no-png"]) == 0
    text = capsys.readouterr().out
    assert "robots around sq by clearance" in text and "best:" in text
    assert Scenario.load(tmp_path / "sq_k2_clearance_1.toml").radius == 0.05


@pytest.mark.parametrize(
    "extra, word",
    [
        (["--robots", "0"], "--robots"),
        (["--robots", "3", "--radius", "-1"], "--radius"),
        (["--robots", "3", "--field", "0,-1"], "--field"),
        (["--robots", "3", "--measure", "width"], "invalid choice"),
        (["--robots", "3", "--budget", "0"], "--budget"),
        (["--robots", "3", "--field", "zero"], "--field"),
    ],
)
def test_plan_bad_input_exit_2(tmp_path, capsys, extra, word):
    f = tmp_path / "sq.toml"
    f.write_text(SQUARE, encoding="utf-8")
    assert main(["plan", str(f), *extra, "--out", str(tmp_path), "--no-png"]) == 2
    assert word in _one_line_error(capsys)


def test_plan_missing_file(tmp_path, capsys):
    assert main(["plan", str(tmp_path / "none.toml"), "--robots", "3"]) == 2
    _one_line_error(capsys)
