"""cagesim — a pymunk harness that shakes polygons among disc robots and checks the theory.

See ``README.md`` for the command line and ``DESIGN.md`` for the architecture.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from .scenario import Scenario, ScenarioError, load_polygon

try:
    __version__ = version("cagesim")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+source"

__all__ = ["Scenario", "ScenarioError", "load_polygon", "__version__"]

# --- physics harness (world.py, shakers.py, trial.py) -------------------------------------
from .shakers import RandomWrenchShaker, Shaker  # noqa: E402
from .trial import Outcome, TrialResult, run_trial  # noqa: E402
from .world import PhysicsSettings, World, build_world  # noqa: E402

__all__ += ["PhysicsSettings", "World", "build_world", "Shaker", "RandomWrenchShaker", "Outcome", "TrialResult", "run_trial"]

# --- MCAP logs and review (log.py, review.py) ----------------------------------------------
from .log import LogData, LogError, LogWriter, NotMcapError, read_log  # noqa: E402

from .review import Review, review_log  # noqa: E402

__all__ += ["LogWriter", "read_log", "LogData", "LogError", "NotMcapError", "Review", "review_log"]

# --- validation campaigns (validate.py, backends.py) ---------------------------------------
from .adversary import AdversarialShaker  # noqa: E402
from .backends import Backend, PoolBackend, RayBackend, SerialBackend, make_backend  # noqa: E402
from .validate import CampaignSettings, ValidationReport, validate  # noqa: E402
from .validation_log import read_validation  # noqa: E402  (also registers the review section)

__all__ += [
    "AdversarialShaker",
    "validate",
    "ValidationReport",
    "CampaignSettings",
    "read_validation",
    "Backend",
    "SerialBackend",
    "PoolBackend",
    "RayBackend",
    "make_backend",
]

# --- immobilizing grasps, physics check (grasp_check.py) -----------------------------------
from .grasp_check import GraspCheck, check_grasp  # noqa: E402

__all__ += ["GraspCheck", "check_grasp"]
