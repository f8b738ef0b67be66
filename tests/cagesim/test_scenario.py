"""cagesim.scenario: loading and the errors for malformed files."""

from __future__ import annotations

from pathlib import Path

import pytest

from cagesim import Scenario, ScenarioError

GOOD = """
name = "square"
[polygon]
vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]
[robots]
radius = 0.05
a = [0.5, -0.05]
b = [1.05, 0.5]
"""


def test_load_good(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text(GOOD)
    s = Scenario.load(p)
    assert s.name == "square" and s.radius == 0.05 and s.c is None
    assert s.require_capture() == ((0.5, -0.05), (1.05, 0.5))
    assert s.source == GOOD
    assert s.robots.shape == (2, 2)


@pytest.mark.parametrize(
    "text, key, words",
    [
        ("colour = 'red'\n" + GOOD, "colour", "unknown key"),
        (GOOD + "colour = 'red'\n", "robots.colour", "unknown key"),
        (GOOD.replace("radius = 0.05", "radius = 'big'"), "robots.radius", "expected"),
        (GOOD.replace("radius = 0.05", "radius = -1.0"), "robots.radius", ">= 0"),
        (GOOD.replace("radius = 0.05", "radus = 0.05"), "robots.radus", "unknown key"),
        (GOOD.replace("a = [0.5, -0.05]", "a = [0.5]"), "robots.a", "point"),
        ("[robots]\nradius = 0\n", "polygon", "missing"),
        ("[polygon]\n", "polygon.vertices", "missing"),
        ("[polygon]\nvertices = [[0,0],[1,1],[1,0],[0,1]]\n", "polygon.vertices", "self-intersecting"),
        ("[polygon]\nvertices = [[0,0],[1,1],[2,2]]\n", "polygon.vertices", "zero area"),
        ("this is = = not toml", None, "not valid TOML"),
    ],
)
def test_bad_files_name_file_and_key(tmp_path: Path, text: str, key: str | None, words: str) -> None:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ScenarioError) as info:
        Scenario.load(p)
    msg = str(info.value)
    assert str(p) in msg and words in msg
    assert info.value.key == key


def test_missing_file_and_missing_robots(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no such file"):
        Scenario.load(tmp_path / "nope.toml")
    p = tmp_path / "poly.toml"
    p.write_text("[polygon]\nvertices = [[0, 0], [1, 0], [0, 1]]\n")
    s = Scenario.load(p)
    with pytest.raises(ScenarioError, match="robots.a"):
        s.require_capture()
