"""``cagesim import``: output, polygon files the other commands read, --list, exit codes."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from cagesim import load_polygon
from cagesim.cli.main import main
from tests.common import L_SHAPE
from tests.fixtures.make_fixtures import rasterize, svg_polygon_path, write_dxf, write_png, write_svg


@pytest.fixture
def drawing(tmp_path):
    return write_svg(
        tmp_path / "parts.svg",
        [svg_polygon_path(L_SHAPE * 10, id="ell"), '<circle id="disc" cx="50" cy="0" r="5"/>', "<text>t</text>"],
        width="100mm", height="40mm", viewbox="0 -30 100 40",
    )


def test_import_writes_a_polygon_file_the_other_commands_read(tmp_path, drawing, capsys):
    out = tmp_path / "ell.toml"
    assert main(["import", str(drawing), "--id", "ell", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "polygon file:" in text and "ell" in text
    P = load_polygon(out)
    assert P.n == 6 and P.area == pytest.approx(300.0)
    header = out.read_text()
    assert header.startswith("# Polygon file written by `cagesim import`") and "# sha256: " in header
    assert main(["ropes", str(out), "--no-png", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n"] == 6


def test_import_json_reports_the_error(tmp_path, drawing, capsys):
    assert main(["import", str(drawing), "--index", "1", "--tolerance", "0.002", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["shape"]["id"] == "disc" and out["shapes"] == 2 and out["tolerance"] == 0.002
    assert 0 < out["hausdorff_relative"] <= 0.002 and out["hausdorff"] == pytest.approx(out["hausdorff_relative"] * out["diameter"])
    assert out["flatten"] <= 0.25 * 0.002 and out["vertices"] == len(out["polygon"]) and out["out"] is None
    assert len(out["sha256"]) == 64 and out["format"] == "svg"


def test_import_without_out_prints_the_file(tmp_path, drawing, capsys):
    assert main(["import", str(drawing), "--id", "ell"]) == 0
    cap = capsys.readouterr()
    assert cap.out.startswith("# Polygon file written by `cagesim import`") and "[polygon]" in cap.out
    assert "vertices" in cap.err  # the summary goes to stderr
    f = tmp_path / "printed.toml"
    f.write_text(cap.out)
    assert load_polygon(f).n == 6


def test_list(drawing, capsys):
    assert main(["import", str(drawing), "--list"]) == 0
    text = capsys.readouterr().out
    assert "ell" in text and "disc" in text and "not read: 1 text" in text
    assert main(["import", str(drawing), "--list", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [s["id"] for s in out["shapes"]] == ["ell", "disc"] and out["skipped"] == {"text": 1}


def test_mask_and_dxf(tmp_path, capsys):
    png = write_png(tmp_path / "m.png", rasterize(L_SHAPE * 30 + 3, (70, 70)))
    assert main(["import", str(png), "--scale", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["format"] == "image" and out["vertices"] <= 12 and out["pixel"] > 0
    assert out["diameter"] == pytest.approx(0.1 * np.hypot(60, 60), rel=0.05)
    dxf = write_dxf(tmp_path / "p.dxf", [{"type": "lwpolyline", "points": L_SHAPE * 3, "layer": "cut"}])
    assert main(["import", str(dxf), "--list"]) == 0
    assert "layer cut" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv,words",
    [
        (["{svg}"], ["holds 2 shapes", "--index"]),
        (["{svg}", "--index", "5"], ["no shape with index 5"]),
        (["{svg}", "--id", "nope"], ["no shape with id 'nope'"]),
        (["{svg}", "--index", "0", "--id", "ell"], ["not allowed with argument"]),
        (["{svg}", "--tolerance", "0"], ["--tolerance", "(0, 0.5)"]),
        (["{svg}", "--tolerance", "x"], ["--tolerance"]),
        (["{svg}", "--scale", "-1"], ["--scale"]),
        (["{svg}", "--list", "--index", "0"], ["--list takes no"]),
        (["{holes}"], ["hole", "--outer"]),
        (["{open}"], ["not closed"]),
        (["{bowtie}"], ["not a simple polygon", "Self-intersection"]),
        (["{bad}"], ["cannot import .stl"]),
        (["{missing}"], ["no such file"]),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, drawing, capsys, argv, words):
    sq = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    files = {
        "svg": drawing,
        "holes": write_svg(tmp_path / "h.svg", [svg_polygon_path(sq, holes=[sq / 2 + 2])]),
        "open": write_svg(tmp_path / "o.svg", ['<polyline points="0,0 10,0 10,10"/>']),
        "bowtie": write_svg(tmp_path / "b.svg", [svg_polygon_path(np.array([[0, 0], [4, 4], [4, 0], [0, 4]], float))]),
        "bad": tmp_path / "x.stl",
        "missing": tmp_path / "missing.svg",
    }
    (tmp_path / "x.stl").write_text("solid")
    args = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    assert main(["import", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("cagesim: error:") and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_outer_takes_the_boundary(tmp_path, capsys):
    sq = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    f = write_svg(tmp_path / "h.svg", [svg_polygon_path(sq, holes=[sq / 2 + 2])])
    assert main(["import", str(f), "--outer", "--out", str(tmp_path / "o.toml")]) == 0
    assert "1 hole(s) left out" in capsys.readouterr().out
    assert load_polygon(tmp_path / "o.toml").area == pytest.approx(100.0)
    assert "holes dropped: 1" in (tmp_path / "o.toml").read_text()


def test_missing_extra_exits_2_naming_it(drawing, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "svgelements", None)
    assert main(["import", str(drawing), "--list"]) == 2
    err = capsys.readouterr().err
    assert "pip install 'cagesim[import]'" in err and "svgelements" in err and len(err.strip().splitlines()) == 1
