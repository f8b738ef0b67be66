"""The toolchain the suite runs is reproducible: exact pins for the checkers, one lock for the rest.

A checker's new release (mypy 2.5.0 broke a fresh clone once) must not fail README's test command.
The checkers are pinned exactly in the ``test`` extra; every other package the suite was last run
against is pinned in ``constraints.txt``, which README's install command and ``.ci/run`` both pass
to pip.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHECKERS = ("mypy", "ruff")


def _requirements(extra: str) -> dict[str, str]:
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    reqs = data["project"]["optional-dependencies"][extra]
    out = {}
    for r in reqs:
        name = re.split(r"[<>=!~\[; ]", r, maxsplit=1)[0].lower()
        out[name] = r
    return out


def test_checkers_are_pinned_exactly() -> None:
    test = _requirements("test")
    for name in CHECKERS:
        assert name in test, f"{name} missing from the test extra"
        assert re.fullmatch(rf"{name}==\d+(\.\d+)*", test[name].replace(" ", "")), test[name]


def test_constraints_pin_every_line_exactly() -> None:
    lines = [ln.strip() for ln in (ROOT / "constraints.txt").read_text().splitlines()]
    pins = [ln for ln in lines if ln and not ln.startswith("#")]
    assert pins, "constraints.txt is empty"
    for ln in pins:
        assert re.fullmatch(r"[A-Za-z0-9_.\-]+==[A-Za-z0-9_.+\-]+", ln), ln
    names = {ln.split("==")[0].lower().replace("_", "-") for ln in pins}
    for name in (*CHECKERS, "numpy", "shapely", "pymunk", "pytest", "hypothesis"):
        assert name in names, f"constraints.txt does not pin {name}"


def test_checker_pins_agree_with_constraints() -> None:
    pins = dict(
        ln.strip().split("==") for ln in (ROOT / "constraints.txt").read_text().splitlines() if "==" in ln
    )
    pins = {k.lower(): v for k, v in pins.items()}
    test = _requirements("test")
    for name in CHECKERS:
        assert test[name].split("==")[1].strip() == pins[name], (test[name], pins[name])


def test_readme_and_ci_install_with_the_constraints() -> None:
    ci = (ROOT / ".ci" / "run").read_text()
    readme = (ROOT / "README.md").read_text()
    cmd = 'pip install -e ".[test,cluster,docs,import,dataset]" -c constraints.txt'
    assert cmd in ci, "the install line of .ci/run does not use constraints.txt"
    assert cmd in readme, "README's install command does not use constraints.txt"
