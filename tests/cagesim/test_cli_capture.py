"""``cagesim capture``, ``classify`` and ``demo``: exit codes, human and JSON output, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cagesim.cli.main import main

REPO = Path(__file__).resolve().parents[2]
NINEGON = str(REPO / "scenarios" / "ninegon.toml")


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("cagesim: error:"), err
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def _write(tmp_path: Path, text: str, name: str = "s.toml") -> str:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


# ------------------------------------------------------------------ capture
def test_capture_prints_summary_and_writes_png(tmp_path, capsys):
    png = tmp_path / "cap.png"
    assert main(["capture", NINEGON, "--resolution", "48", "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert "Critical orientations" in out and "counter-clockwise" in out and "clockwise" in out
    assert "Capture region of nine-gon" in out and "components" in out and "time: region" in out
    assert png.exists() and png.stat().st_size > 10_000
    assert str(png) in out


def test_capture_json(tmp_path, capsys):
    assert main(["capture", NINEGON, "--resolution", "40", "--no-png", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["scenario"] == "nine-gon" and data["resolution"] == 40 and data["png"] is None
    assert data["area"] > 0 and data["components"] >= 1 and data["x0_area"] > data["area"]
    ccw, cw = data["critical_orientations"]
    assert ccw["direction"] == "ccw" and ccw["count"] == len(ccw["angles"]) > 0 and ccw["escape_angle"] is None
    assert cw["direction"] == "cw" and all(x < 0 for x in cw["angles"])
    assert set(data["seconds"]) == {"critical", "region", "plot"}


def test_capture_escape_angles_and_bounds(capsys):
    path = str(REPO / "scenarios" / "escape_angle.toml")
    assert main(["capture", path, "--resolution", "32", "--no-png", "--bounds=-2.6,-0.2,0.6,1.2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["bounds"] == [-2.6, -0.2, 0.6, 1.2]
    assert all(sw["escape_angle"] is not None for sw in data["critical_orientations"])


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--resolution", "1"], "resolution"),
        (["--resolution", "many"], "invalid int"),
        (["--bounds", "1,2,3"], "--bounds"),
        (["--bounds", "3,0,1,1"], "XMIN < XMAX"),
    ],
)
def test_capture_bad_options(args, needle, capsys):
    assert main(["capture", NINEGON, "--no-png", *args]) == 2
    assert needle in _one_line_error(capsys)


def test_capture_bad_scenarios(tmp_path, capsys):
    assert main(["capture", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in _one_line_error(capsys)
    poly_only = _write(tmp_path, "[polygon]\nvertices = [[0, 0], [2, 0], [1, 1.5]]\n", "poly.toml")
    assert main(["capture", poly_only, "--no-png"]) == 2
    assert "robots.a" in _one_line_error(capsys)
    gap = _write(tmp_path, "[polygon]\nvertices = [[0, 0], [2, 0], [1, 1.5]]\n[robots]\na = [1.0, -0.5]\nb = [1.5, 0.75]\n", "gap.toml")
    assert main(["capture", gap, "--no-png"]) == 2
    assert "does not touch" in _one_line_error(capsys)
    concave = _write(
        tmp_path,
        "[polygon]\nvertices = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]\n[robots]\na = [1.0, 0.0]\nb = [2.0, 0.5]\n",
        "concave.toml",
    )
    assert main(["capture", concave, "--no-png"]) == 2
    assert "convex" in _one_line_error(capsys)
    same = _write(tmp_path, "[polygon]\nvertices = [[0, 0], [2, 0], [1, 1.5]]\n[robots]\na = [1.0, 0.0]\nb = [1.0, 0.0]\n", "same.toml")
    assert main(["capture", same, "--no-png"]) == 2
    _one_line_error(capsys)


def test_capture_unwritable_png(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["capture", NINEGON, "--resolution", "16", "--png", str(blocker / "sub" / "x.png")]) == 2
    assert "cannot write" in _one_line_error(capsys)


# ------------------------------------------------------------------ classify
def test_classify_explains_a_captured_point(capsys):
    assert main(["classify", NINEGON, "--c", "0.6,0.9"]) == 0
    out = capsys.readouterr().out
    assert "is captured" in out and "blocked by c at θ" in out and "reachable orientations" in out


def test_classify_explains_an_escape_in_words(capsys):
    assert main(["classify", NINEGON, "--c", "0.8,0.88"]) == 0
    out = capsys.readouterr().out
    assert "escapes counter-clockwise through ac at θ = 1.296 rad" in out
    assert "not captured" in out and "escape_ac at θ = +1.2962 rad" in out
    assert main(["classify", NINEGON, "--c", "0.8,0.88", "--json"]) == 0
    esc = json.loads(capsys.readouterr().out)["escape"]
    assert esc["direction"] == "clockwise" and esc["end_angle"] == pytest.approx(-0.1237, abs=1e-3)


def test_classify_json(capsys):
    assert main(["classify", NINEGON, "--c", "3,3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["code"] == "translation" and data["captured"] is False and data["translation"] == "escape_ac"
    assert data["escape"]["direction"].startswith("none")
    assert main(["classify", NINEGON, "--c", "0.6,0.9", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["captured"] is True and data["ccw"] == "blocked" and data["cw"] == "blocked"
    lo, hi = data["orientation_bounds"]
    assert lo == pytest.approx(data["cw_angle"]) and hi == pytest.approx(data["ccw_angle"])


def test_classify_uses_the_scenarios_c(tmp_path, capsys):
    text = (REPO / "scenarios" / "ninegon.toml").read_text().replace("b = [", "c = [0.6, 0.9]\nb = [")
    path = _write(tmp_path, text)
    assert main(["classify", path]) == 0
    assert "is captured" in capsys.readouterr().out


@pytest.mark.parametrize(
    "c,needle",
    [
        (["--c", "0,0"], "overlaps the polygon"),
        (["--c", "abc"], "--c expects"),
        (["--c", "1,nan"], "finite"),
        ([], "robots.c"),
    ],
)
def test_classify_bad_input(c, needle, capsys):
    assert main(["classify", NINEGON, *c]) == 2
    assert needle in _one_line_error(capsys)


def test_classify_c_on_a_robot(capsys):
    assert main(["classify", NINEGON, "--c", "-1.029244,0.016365"]) == 2
    _one_line_error(capsys)


# ------------------------------------------------------------------ demo
def test_run_demo_capture_part(tmp_path):
    """The capture part of the demo (the validation campaign that follows it is tested with validate)."""
    from cagesim.cli.commands.demo import run_demo

    result = run_demo(tmp_path, validation=False)
    assert set(result) >= {"scenario", "capture", "files", "seconds"}
    png = Path(result["files"]["capture_png"])
    assert png == tmp_path / "demo_capture.png" and png.stat().st_size > 10_000
    assert result["capture"]["area"] > 0 and result["scenario"].endswith("ninegon.toml")
    assert result["capture"]["components"] == 1
