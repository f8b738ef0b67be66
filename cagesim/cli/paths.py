"""Where the project's files are, for the commands: the shipped scenarios and the default log folder.

The library-level names live in :mod:`cagesim.scenario` (:func:`~cagesim.scenario.scenarios_dir`,
:func:`~cagesim.scenario.shipped_scenario`, :data:`~cagesim.scenario.DEFAULT_LOGS`); scripts use
those, not this module (the CLI is private).
"""

from __future__ import annotations

from pathlib import Path

from cagesim.scenario import DEFAULT_LOGS, scenarios_dir, shipped_scenario

__all__ = ["REPO_ROOT", "SCENARIOS", "LOGS", "default_scenario"]

#: Folder of scenario files.
SCENARIOS = scenarios_dir()
#: The repository root (the package is installed in editable mode, as README says).
REPO_ROOT = SCENARIOS.parent
#: Default output folder for logs and reports (relative to the working directory).
LOGS: Path = DEFAULT_LOGS


def default_scenario() -> Path:
    """The scenario ``cagesim demo`` runs: the 9-gon with a non-empty capture region."""
    return shipped_scenario("ninegon.toml")
