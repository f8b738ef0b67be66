"""Lint gate: ``ruff check`` with the rule set of ``[tool.ruff]`` in pyproject.toml passes on the repository."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_finds_nothing() -> None:
    """ruff (declared in the ``test`` extra) reports no finding over analytic, cagesim, tests, benchmarks, scenarios."""
    exe = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    proc = subprocess.run([exe, "check", "--no-cache", "--output-format", "concise", "."], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
