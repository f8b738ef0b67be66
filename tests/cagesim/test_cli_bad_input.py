"""Issue 20, part 4: bad input exits 2 with one line naming the file, key or option.

Each case failed before its fix: a typo in ``validate --resume --log`` ran a full fresh
campaign; a robot on another robot was accepted; ``[energy] tolerance = 1`` blamed a flag never
passed; ``energy --field 1`` printed "invalid <lambda> value"; ``classify --c -1.03,0.01`` was
"expected one argument"; ``energy --map 0`` and ``cage --free a`` without ``--region`` were
silently ignored; and the field was checked five times with three error types.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from analytic import InputShapeError, Polygon, escape_energy
from analytic.field import DEFAULT_FIELD, FieldError, parse_field
from cagesim.cli.main import main
from cagesim.scenario import Scenario, ScenarioError

REPO = Path(__file__).resolve().parents[2]
NINEGON = str(REPO / "scenarios" / "ninegon.toml")
U = str(REPO / "scenarios" / "energy" / "u_hanging.toml")

SQUARE = """name = "square"
[polygon]
vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]
[robots]
radius = {r}
a = [-0.2, 0.5]
b = [1.2, 0.5]
c = {c}
others = [[0.5, -0.3]]
"""


def one_line_error(capsys: pytest.CaptureFixture[str], *words: str) -> str:
    err = capsys.readouterr().err.strip()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("cagesim: error:"), err
    assert "Traceback" not in err and "internal error" not in err, err
    for w in words:
        assert w in lines[0], err
    return lines[0]


def test_resume_from_a_log_that_does_not_exist(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    typo = tmp_path / "typo.mcap"
    argv = ["validate", NINEGON, "--samples", "4", "--trials", "1", "--workers", "1", "--resume", "--log", str(typo), "--report", str(tmp_path / "r")]
    assert main(argv) == 2
    one_line_error(capsys, str(typo), "nothing to resume")
    assert not typo.exists()


@pytest.mark.parametrize("command", [["cage", "--no-png"], ["classify"], ["simulate", "--trials", "1"]], ids=["cage", "classify", "simulate"])
@pytest.mark.parametrize(("r", "c", "key"), [(0.0, "[0.5, -0.3]", "robots.others.0"), (0.1, "[0.5, -0.2]", "robots.others.0")], ids=["points-coincide", "discs-overlap"])
def test_a_robot_on_another_robot_is_rejected_with_file_and_key(tmp_path: Path, capsys: pytest.CaptureFixture[str], command: list[str], r: float, c: str, key: str) -> None:
    f = tmp_path / "overlap.toml"
    f.write_text(SQUARE.format(r=r, c=c))
    assert main([command[0], str(f), *command[1:]]) == 2
    line = one_line_error(capsys, str(f), key, "robot c")
    assert "overlaps" in line or "coincides" in line


def test_robots_that_touch_are_accepted() -> None:
    # discs of radius 0.1 with centres 0.2 apart touch: allowed
    s = Scenario.loads(SQUARE.format(r=0.1, c="[0.5, -0.5]"))
    assert len(s.robots) == 4


@pytest.mark.parametrize("value", ["1", "2", "1.5", "0"])
@pytest.mark.parametrize("section", ["energy", "validation"])
def test_scenario_tolerances_name_the_file_and_key(tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str, section: str) -> None:
    text = SQUARE.format(r=0, c="[0.5, 1.2]") + f"\n[{section}]\ntolerance = {value}\n"
    f = tmp_path / "tol.toml"
    f.write_text(text)
    with pytest.raises(ScenarioError, match=rf"{section}\.tolerance: expected a fraction in \(0, 1\)"):
        Scenario.load(f)
    assert main(["energy", str(f), "--no-png"]) == 2
    line = one_line_error(capsys, str(f), f"{section}.tolerance")
    assert "--tolerance" not in line


@pytest.mark.parametrize("bad", ["1", "a,b", "1,2,3", "nan,1", "1,inf", ","])
def test_energy_field_option_gets_a_clean_message(capsys: pytest.CaptureFixture[str], bad: str) -> None:
    assert main(["energy", U, "--field", bad, "--no-png"]) == 2
    line = one_line_error(capsys, "--field")
    assert "lambda" not in line and "X,Y" in line or "finite" in line


def test_validate_field_option_uses_the_same_message(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", U, "--field", "1,2,3"]) == 2
    assert one_line_error(capsys, "--field").endswith("got '1,2,3' (3 values)")
    assert main(["validate", U, "--field", "0,0"]) == 2
    one_line_error(capsys, "--field", "zero")


def test_negative_coordinates_are_accepted_after_a_space(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["classify", NINEGON, "--c", "-1.03,0.01", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["c"] == [-1.03, 0.01]
    assert main(["capture", NINEGON, "--bounds", "-2,-2,2,2", "--resolution", "8", "--no-png", "--json"]) == 0
    capsys.readouterr()
    assert main(["energy", U, "--field", "-1e-1,-1", "--no-png", "--json", "--budget", "50"]) == 0
    assert '"field": [\n    -0.1,\n    -1.0\n  ]' in capsys.readouterr().out
    for command in (["classify", "--help"], ["simulate", "--help"], ["energy", "--help"], ["capture", "--help"]):
        with pytest.raises(SystemExit):
            from cagesim.cli.main import build_parser

            build_parser().parse_args(command)
        assert "negative numbers allowed" in " ".join(capsys.readouterr().out.split()), command


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["energy", U, "--map", "0", "--no-png"], ["--map", "0"]),
        (["energy", U, "--map", "1", "--no-png"], ["--map", "1"]),
        (["energy", U, "--free", "a", "--no-png"], ["--free", "--map"]),
        (["energy", U, "--workers", "2", "--no-png"], ["--workers", "--map"]),
        (["cage", NINEGON, "--free", "a", "--no-png"], ["--free", "--region"]),
        (["cage", NINEGON, "--resume", "--no-png"], ["--resume", "--region"]),
        (["cage", NINEGON, "--workers", "2", "--no-png"], ["--workers", "--region"]),
    ],
)
def test_options_that_would_be_ignored_are_errors(capsys: pytest.CaptureFixture[str], argv: list[str], words: list[str]) -> None:
    assert main(argv) == 2
    one_line_error(capsys, *words)


# ------------------------------------------------------------------ the one field parser
BAD_FIELDS = [(1.0,), (1.0, 2.0, 3.0), ("a", 1.0), (math.nan, 1.0), (0.0, math.inf), "1", "a,b", "1,2,3", 3.0]


@pytest.mark.parametrize("bad", BAD_FIELDS, ids=repr)
def test_every_place_that_takes_a_field_raises_the_same_error(bad: object) -> None:
    from cagesim.physics.adversary import AdversarialShaker
    from cagesim.physics.world import build_world
    from cagesim.validation.energy_campaign import _field_of

    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)]
    with pytest.raises(FieldError) as want:
        parse_field(bad)
    assert isinstance(want.value, InputShapeError) and isinstance(want.value, ValueError)
    reason = want.value.reason
    calls = [
        lambda: escape_energy(square, robots, 0.0, field=bad),
        lambda: build_world(square, robots, 0.05, field=bad),
        lambda: AdversarialShaker(np.zeros((2, 3)), (1.0, 0.0), field=bad),
        lambda: _field_of(Scenario.loads(SQUARE.format(r=0, c="[0.5, 1.2]")), bad),
    ]
    for call in calls:
        with pytest.raises(FieldError) as got:
            call()
        assert got.value.reason == reason


@pytest.mark.parametrize("toml", ["[1]", "[1, 2, 3]", "['a', 1]", "'0,-1'", "[nan, 1]"])
def test_the_scenario_field_uses_the_same_parser(toml: str) -> None:
    text = SQUARE.format(r=0, c="[0.5, 1.2]") + f"\n[energy]\nfield = {toml}\n"
    with pytest.raises(ScenarioError, match=r"energy\.field: expected a field \[fx, fy\] of two finite numbers") as info:
        Scenario.loads(text, path="f.toml")
    assert str(info.value).startswith("f.toml: energy.field")


def test_the_field_defaults_agree(capsys: pytest.CaptureFixture[str]) -> None:
    """`cagesim energy` and `validate --field` (alone) fall back to the same (0, -1)."""
    from cagesim.validation.energy_campaign import _field_of

    s = Scenario.load(NINEGON)
    assert "field" not in s.energy
    assert _field_of(s, None) == DEFAULT_FIELD == (0.0, -1.0)
    assert main(["energy", NINEGON, "--no-png", "--json", "--budget", "30"]) == 0
    assert '"field": [\n    0.0,\n    -1.0\n  ]' in capsys.readouterr().out


def test_simulate_c_on_another_robot_names_the_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "ok.toml"
    f.write_text(SQUARE.format(r=0.05, c="[0.5, 1.3]"))
    assert main(["simulate", str(f), "--c", "0.52,-0.3", "--trials", "1"]) == 2  # on others.0 (0.5, -0.3)
    one_line_error(capsys, str(f), "--c", "others.0", "overlaps", "robot c")
