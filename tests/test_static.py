"""Type gate: ``python -m mypy`` with the ``[tool.mypy]`` config of pyproject.toml finds no error.

The config checks both packages (``files``): cagesim with mypy's default settings, analytic with
the strict flags of its override. (The lint gate, ruff, is ``tests/test_ruff.py``.)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _mypy(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--no-error-summary", *args],
        cwd=ROOT, capture_output=True, text=True,
    )


def test_mypy_finds_no_error() -> None:
    """mypy (declared in the ``test`` extra) over the packages configured in pyproject.toml."""
    proc = _mypy()
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy_gate_can_fail(tmp_path: Path) -> None:
    """The same command reports a type error when there is one (the gate is not vacuous)."""
    bad = tmp_path / "bad.py"
    bad.write_text("def f(x: int) -> str:\n    return x\n")
    proc = _mypy("--config-file", str(ROOT / "pyproject.toml"), str(bad))
    assert proc.returncode == 1 and "Incompatible return value type" in proc.stdout
