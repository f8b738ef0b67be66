"""The pymunk harness: worlds scaled to the part (optionally under a constant field), shakers,
energy-budgeted trials, and a rigorous escape test."""

import cagesim.physics.passage  # noqa: F401  (registers novelty-turn, explore-turn, passage, explore-passage in SHAKERS)
import cagesim.physics.pump  # noqa: F401  (registers "budget-pump", the energy campaigns' shaker, in SHAKERS)
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.budget import BudgetGate
from cagesim.physics.shakers import RandomWrenchShaker, Shaker
from cagesim.physics.trial import Outcome, TrialResult, run_trial
from cagesim.physics.world import PhysicsSettings, World, build_world

__all__ = [
    "PhysicsSettings",
    "World",
    "build_world",
    "Shaker",
    "RandomWrenchShaker",
    "AdversarialShaker",
    "BudgetGate",
    "Outcome",
    "TrialResult",
    "run_trial",
]
