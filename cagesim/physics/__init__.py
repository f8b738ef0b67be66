"""The pymunk harness: worlds scaled to the part, shakers, and trials with a rigorous escape test."""

from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.shakers import RandomWrenchShaker, Shaker
from cagesim.physics.trial import Outcome, TrialResult, run_trial
from cagesim.physics.world import PhysicsSettings, World, build_world

__all__ = ["PhysicsSettings", "World", "build_world", "Shaker", "RandomWrenchShaker", "AdversarialShaker", "Outcome", "TrialResult", "run_trial"]
