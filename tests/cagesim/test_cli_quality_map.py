"""The ``--map`` part of ``cagesim quality`` (cagesim/cli/commands/_quality_map.py), on the quality parser."""

from __future__ import annotations

import argparse

import pytest

from cagesim.cli.commands import quality
from cagesim.cli.commands._quality_map import run_map
from cagesim.cli.main import main
from cagesim.errors import UsageError
from cagesim.scenario import Scenario, ScenarioError

CAGED = "[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\nradius = 0.1\na = [-0.2, 0.5]\nb = [1.2, 0.5]\nc = [0.5, -0.2]\nothers = [[0.5, 1.2]]\n"


def _parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser()
    quality.register(top.add_subparsers())  # the map options are part of the quality command
    return top


def test_map_summary_and_picture(tmp_path):
    f = tmp_path / "sq.toml"
    f.write_text(CAGED, encoding="utf-8")
    png = tmp_path / "m.png"
    args = _parser().parse_args(["quality", str(f), "--map", "3", "--measure", "clearance", "--tolerance", "0.05", "--map-png", str(png), "--json"])
    s = Scenario.load(f)
    out = run_map(args, s, s.robot_names)
    assert out is not None and out["resolution"] == 3 and out["free"] == 3
    assert sum(out["pixels"].values()) == 9
    assert png.stat().st_size > 1000
    none = _parser().parse_args(["quality", str(f)])
    assert run_map(none, s, s.robot_names) is None


def test_map_bad_input(tmp_path):
    f = tmp_path / "sq.toml"
    f.write_text(CAGED, encoding="utf-8")
    s = Scenario.load(f)
    with pytest.raises(UsageError, match="--map"):
        run_map(_parser().parse_args(["quality", str(f), "--map", "1"]), s, s.robot_names)
    with pytest.raises(ScenarioError, match="--free"):
        run_map(_parser().parse_args(["quality", str(f), "--map", "2", "--free", "z"]), s, s.robot_names)


def test_quality_map_from_the_command_line(tmp_path, capsys):
    import json

    f = tmp_path / "sq.toml"
    f.write_text(CAGED, encoding="utf-8")
    png = tmp_path / "m.png"
    assert main(["quality", str(f), "--tolerance", "0.05", "--no-each", "--png", str(tmp_path / "q.png"), "--map", "3", "--map-png", str(png), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["map"]["resolution"] == 3 and sum(out["map"]["pixels"].values()) == 9 and png.exists()
    assert main(["quality", str(f), "--map", "1"]) == 2
