"""``cagesim simulate`` end to end: outputs, the log it writes, determinism, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cagesim.cli.main import main
from cagesim.cli.paths import SCENARIOS
from cagesim.logs.reader import read_log

SQUARE = """name = "square-box"
[polygon]
vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
[robots]
radius = 0.1
a = [-0.1, 0.5]
b = [0.5, -0.1]
others = [[1.1, 0.5]]
[physics]
substeps = 4
"""


@pytest.fixture()
def scenario(tmp_path: Path) -> Path:
    p = tmp_path / "square.toml"
    p.write_text(SQUARE)
    return p


def simulate(capsys, *args: str) -> dict:  # noqa: ANN001
    assert main(["simulate", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_simulate_json_and_log(scenario: Path, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    log = tmp_path / "run.mcap"
    out = simulate(capsys, str(scenario), "--c", "0.5,1.1", "--trials", "3", "--max-time", "1", "--log", str(log))
    assert sum(out["counts"].values()) == 3 and out["log"] == str(log)
    assert list(out["robots"]) == ["a", "b", "c", "o1"]
    # a square with robots on all four sides cannot move: immobile. The capture verdict is about
    # a, b, c alone (the square escapes through the side of o1), so the logged check says the
    # predicted escape was not observed — "unconfirmed", not a contradiction.
    assert out["counts"]["immobile"] == 3
    assert out["prediction"]["kind"] == "capture" and out["prediction"]["captured"] is False
    assert out["prediction"]["others"] == 1
    assert out["agreement"] == {"unconfirmed": 3}
    data = read_log(log)
    assert [t.result.outcome.value for t in data.trials] == ["immobile"] * 3
    assert [t.seed for t in data.trials] == [0, 1, 2]
    assert data.run.scenario_toml == SQUARE
    assert data.trials[0].start["labels"] == ["a", "b", "c", "o1"]
    assert data.trials[0].start["c"] == [0.5, 1.1]


def test_simulate_human_output(scenario: Path, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    log = tmp_path / "h.mcap"
    # 6 T: the default (novelty) shaker needs 4.3 T for seed 1 here (measured)
    assert main(["simulate", str(scenario), "--trials", "2", "--max-time", "6", "--log", str(log), "--log-every", "5"]) == 0
    out = capsys.readouterr().out
    assert "escaped" in out and str(log) in out and "prediction: none" in out
    data = read_log(log)
    assert data.run.metadata["cagesim"]["log_every"] == "5"
    assert all(t.result.outcome.value == "escaped" for t in data.trials)  # three sides: it slides out


def test_simulate_is_reproducible(scenario: Path, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    ra = simulate(capsys, str(scenario), "--trials", "2", "--seed", "7", "--max-time", "1", "--log", str(a))
    rb = simulate(capsys, str(scenario), "--trials", "2", "--seed", "7", "--max-time", "1", "--log", str(b))
    strip = lambda r: [{k: v for k, v in t.items() if k != "wall_time"} for t in r["trials"]]  # noqa: E731
    assert strip(ra) == strip(rb)
    assert a.read_bytes() == b.read_bytes()


def test_simulate_summary_only(scenario: Path, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    log = tmp_path / "s.mcap"
    simulate(capsys, str(scenario), "--trials", "2", "--max-time", "1", "--log", str(log), "--log-every", "0")
    data = read_log(log)
    assert len(data.trials) == 2 and all(len(t.poses) == 0 for t in data.trials)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--c", "0.5,0.5"], "inside the polygon"),
        (["--c", "nope"], "--c expects"),
        (["--trials", "0"], "--trials"),
        (["--max-time", "-1"], "--max-time"),
        (["--log-every", "-2"], "--log-every"),
    ],
)
def test_simulate_bad_input(scenario: Path, tmp_path: Path, capsys, args: list, message: str) -> None:  # noqa: ANN001
    assert main(["simulate", str(scenario), *args, "--log", str(tmp_path / "x.mcap")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.strip().count("\n") == 0


def test_simulate_bad_physics_key(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    p = tmp_path / "bad.toml"
    p.write_text(SQUARE.replace("substeps = 4", "gravity = 9.8"))
    assert main(["simulate", str(p)]) == 2
    assert "physics.gravity" in capsys.readouterr().err
    assert main(["simulate", str(tmp_path / "missing.toml")]) == 2


@pytest.mark.skipif(not (SCENARIOS / "ninegon.toml").exists(), reason="ninegon scenario not in the tree")
def test_ninegon_point_robots_use_floor_radius(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    log = tmp_path / "n.mcap"
    out = simulate(capsys, str(SCENARIOS / "ninegon.toml"), "--c", "1.2,1.2", "--trials", "2", "--max-time", "2",
                   "--log", str(log), "--log-every", "10")
    assert out["radius"] == pytest.approx(0.02 * out["settings"]["diameter"])
    assert out["prediction"]["kind"] == "capture" and out["prediction"]["captured"] is False
    assert out["prediction"]["radius"] == out["radius"]
    # the capture region is stored (attachment + a Foxglove entity) and lies outside the polygon
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from mcap.reader import make_reader

    from analytic import Polygon

    data = read_log(log)
    assert data.run.region and len(data.run.region[0]) >= 3
    with open(log, "rb") as f:
        ids = [e.id for _, _, m in make_reader(f).iter_messages(topics=["/cagesim/scene"])
               for e in SceneUpdate.FromString(m.data).entities]
    assert ids.count("capture_region") == 1 and ids.count("polygon") == 2
    ring = Polygon.from_points(data.run.region[0])
    P = Polygon.from_points(data.trials[0].start["polygon"])
    assert ring.to_shapely().intersection(P.to_shapely()).area < 1e-6 * P.area


@pytest.mark.skipif(not (SCENARIOS / "ninegon.toml").exists(), reason="ninegon scenario not in the tree")
def test_ninegon_captured_c_never_escapes(tmp_path: Path, capsys) -> None:  # noqa: ANN001
    # (0.569, 1.161) is inside the capture region of the 9-gon at the floor radius
    out = simulate(capsys, str(SCENARIOS / "ninegon.toml"), "--c", "0.569,1.161", "--trials", "2", "--max-time", "3",
                   "--log", str(tmp_path / "c.mcap"), "--log-every", "0", "--no-region")
    assert out["prediction"]["captured"] is True
    assert out["counts"]["escaped"] == 0 and out["counts"]["invalid"] == 0
    assert out["agreement"] == {"agree": 2}


def test_simulate_shaker_option(scenario: Path, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    from cagesim.physics.shakers_theory_free import DEFAULT_SHAKER

    log = tmp_path / "s.mcap"
    out = simulate(capsys, str(scenario), "--trials", "1", "--max-time", "0.3", "--log", str(log), "--shaker", "ou")
    assert sum(out["counts"].values()) == 1
    assert read_log(log).trials[0].start["shaker"]["kind"] == "ou"
    simulate(capsys, str(scenario), "--trials", "1", "--max-time", "0.3", "--log", str(log))
    assert read_log(log).trials[0].start["shaker"]["kind"] == DEFAULT_SHAKER
    assert main(["simulate", str(scenario), "--shaker", "nope", "--log", str(log)]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and "Traceback" not in err
