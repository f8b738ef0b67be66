"""``cagesim energy``: JSON and human output, the picture, bad input (exit 2, one line)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from cagesim.cli.main import main

REPO = Path(__file__).resolve().parents[2]
RECT = str(REPO / "scenarios" / "energy" / "rectangle_two_fingers.toml")
#: the closed form of tests/analytic/test_energy.py for this scenario (w = 1.2, h = 1, t = 0.65)
RECT_E = 0.65 / math.sqrt(2) + 0.5 - 2.2 / (2 * math.sqrt(2))


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("cagesim: error:"), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_energy_json_brackets_the_closed_form(capsys):
    assert main(["energy", RECT, "--tolerance", "0.05", "--no-png", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "bounded" and d["field"] == [0.0, -1.0]
    assert d["lower"] <= RECT_E <= d["upper"] + 1e-9
    assert len(d["saddle"]) == 3 and len(d["path"]) > 2


def test_energy_human_output_map_and_picture(tmp_path, capsys):
    png = tmp_path / "e.png"
    assert main(["energy", RECT, "--tolerance", "0.05", "--map", "2", "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert "escape energy of rectangle on two fingers" in out and "saddle at" in out and "escape path" in out
    assert "energy map (b moved, 2²)" in out
    assert png.exists() and png.stat().st_size > 10_000


def test_energy_zero_field_and_caged(tmp_path, capsys):
    assert main(["energy", RECT, "--field", "0,0", "--no-png", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "bounded" and d["lower"] == d["upper"] == 0.0
    caged = tmp_path / "caged.toml"
    caged.write_text(
        '[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\na = [-0.1, 0.5]\nb = [1.1, 0.5]\nc = [0.5, -0.1]\nothers = [[0.5, 1.1]]\n',
        encoding="utf-8",
    )
    assert main(["energy", str(caged), "--no-png", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "infinite" and d["lower"] is None and d["upper"] is None and d["path"] is None


def test_energy_bad_input(tmp_path, capsys):
    assert main(["energy", RECT, "--free", "z", "--no-png"]) == 2
    assert "not a robot" in _one_line_error(capsys)
    assert main(["energy", RECT, "--tolerance", "2", "--no-png"]) == 2
    _one_line_error(capsys)
    assert main(["energy", RECT, "--field", "0,nan", "--no-png"]) == 2
    _one_line_error(capsys)
    assert main(["energy", str(tmp_path / "missing.toml")]) == 2
    _one_line_error(capsys)
    inside = tmp_path / "inside.toml"
    inside.write_text("[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\na = [0.5, 0.5]\n", encoding="utf-8")
    assert main(["energy", str(inside), "--no-png"]) == 2
    _one_line_error(capsys)
