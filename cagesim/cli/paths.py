"""Where the project's files are: scenarios shipped with the repository, the default log folder."""

from __future__ import annotations

from pathlib import Path

__all__ = ["REPO_ROOT", "SCENARIOS", "LOGS", "default_scenario"]

#: The repository root (the package is installed in editable mode, as README says).
REPO_ROOT = Path(__file__).resolve().parents[2]
#: Folder of scenario files.
SCENARIOS = REPO_ROOT / "scenarios"
#: Default output folder for logs and reports (relative to the working directory).
LOGS = Path("logs")


def default_scenario() -> Path:
    """The scenario ``cagesim demo`` runs: the 9-gon with a non-empty capture region."""
    return SCENARIOS / "ninegon.toml"
