"""cagesim — a pymunk harness that shakes polygons among disc robots and checks the theory.

See ``README.md`` for the command line and ``DESIGN.md`` for the architecture.
"""

from __future__ import annotations

from cagesim._version import __version__
from cagesim.scenario import Scenario, ScenarioError, load_polygon, scenarios_dir, shipped_scenario

__all__ = ["Scenario", "ScenarioError", "load_polygon", "scenarios_dir", "shipped_scenario", "__version__"]

# --- physics harness (world.py, shakers.py, trial.py) -------------------------------------
from cagesim.physics.shakers import RandomWrenchShaker, Shaker  # noqa: E402
from cagesim.physics.trial import Outcome, TrialResult, run_trial  # noqa: E402
from cagesim.physics.world import PhysicsSettings, World, build_world  # noqa: E402

__all__ += ["PhysicsSettings", "World", "build_world", "Shaker", "RandomWrenchShaker", "Outcome", "TrialResult", "run_trial"]
from cagesim.physics.shakers_theory_free import (  # noqa: E402
    DEFAULT_SHAKER,
    SHAKERS,
    NoveltyShaker,
    OrnsteinUhlenbeckShaker,
    PressTwistShaker,
    make_shaker,
)

__all__ += ["SHAKERS", "DEFAULT_SHAKER", "make_shaker", "NoveltyShaker", "OrnsteinUhlenbeckShaker", "PressTwistShaker"]

# --- MCAP logs and review (log.py, review.py) ----------------------------------------------
from cagesim.logs.format import LogError, NotMcapError
from cagesim.logs.reader import LogData, read_log
from cagesim.logs.writer import LogWriter  # noqa: E402
from cagesim.validation.review import Review, review_log  # noqa: E402

__all__ += ["LogWriter", "read_log", "LogData", "LogError", "NotMcapError", "Review", "review_log"]

# --- validation campaigns (validate.py, backends.py) ---------------------------------------
from cagesim.physics.adversary import AdversarialShaker  # noqa: E402
from cagesim.validation.backends import (  # noqa: E402
    Backend,
    PoolBackend,
    RayBackend,
    SerialBackend,
    make_backend,
)
from cagesim.validation.log import read_validation  # noqa: E402
from cagesim.validation.run import CampaignSettings, ValidationReport, validate  # noqa: E402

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
from cagesim.checks.grasp_check import GraspCheck, check_grasp  # noqa: E402

__all__ += ["GraspCheck", "check_grasp"]
