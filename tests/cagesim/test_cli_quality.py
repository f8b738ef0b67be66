"""``cagesim quality``: JSON and human output, the picture, bad input (exit 2, one line)."""

from __future__ import annotations

import json
import math

from cagesim.cli.main import main

#: the square of side 1 in a ring of four discs (r = 0.05) at 45°, 135°, … on the unit circle:
#: escape clearance √2/2 − 1/2 − 0.05 (the closed form of tests/analytic/test_clearance.py)
H = math.sqrt(0.5)
RING = f"""name = "square_ring"
[polygon]
vertices = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
[robots]
radius = 0.05
a = [{H}, {H}]
b = [{-H}, {H}]
c = [{-H}, {-H}]
others = [[{H}, {-H}]]
"""
EXACT = H - 0.5 - 0.05
CAGED = "[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\na = [-0.1, 0.5]\nb = [1.1, 0.5]\nc = [0.5, -0.1]\nothers = [[0.5, 1.1]]\n"


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("cagesim: error:"), err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_quality_json_and_picture(tmp_path, capsys):
    f = tmp_path / "ring.toml"
    f.write_text(RING, encoding="utf-8")
    png = tmp_path / "q.png"
    assert main(["quality", str(f), "--tolerance", "0.02", "--png", str(png), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "escapes"
    c = d["clearance"]
    assert c["status"] == "escapes" and c["lower"] <= EXACT <= c["upper"]
    assert c["relative_gap"] <= 0.02 and c["blocker"].startswith("robot") and len(c["bottleneck"]) == 3
    assert 0 < d["margin"]["all_at_once"] <= c["upper"]
    assert set(d["margin"]["one_at_a_time"]) == {"a", "b", "c", "others.0"}
    assert "energy" not in d
    assert png.exists() and png.stat().st_size > 10_000


def test_quality_human_output_caged_with_field(tmp_path, capsys):
    f = tmp_path / "caged.toml"
    f.write_text(CAGED, encoding="utf-8")
    assert main(["quality", str(f), "--no-each", "--field", "0,-1", "--no-png"]) == 0
    out = capsys.readouterr().out
    assert "quality of caged" in out and "captured" in out and "escape clearance: caged" in out
    assert "escape energy: infinite" in out


def test_quality_bad_input(tmp_path, capsys):
    f = tmp_path / "caged.toml"
    f.write_text(CAGED, encoding="utf-8")
    assert main(["quality", str(f), "--tolerance", "2", "--no-png"]) == 2
    assert "--tolerance" in _one_line_error(capsys)
    assert main(["quality", str(f), "--field", "0,nan", "--no-png"]) == 2
    _one_line_error(capsys)
    assert main(["quality", str(f), "--budget", "0", "--no-png"]) == 2
    _one_line_error(capsys)
    assert main(["quality", str(tmp_path / "missing.toml")]) == 2
    _one_line_error(capsys)
    inside = tmp_path / "inside.toml"
    inside.write_text("[polygon]\nvertices = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[robots]\na = [0.5, 0.5]\n", encoding="utf-8")
    assert main(["quality", str(inside), "--no-png"]) == 2
    _one_line_error(capsys)
