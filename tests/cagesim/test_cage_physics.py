"""Physics on the general-cage scenarios: escape paths of verify_cage replayed by the
adversarial shaker escape; random shaking never frees a part with a proved cage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analytic import CageStatus, verify_cage
from cagesim import Scenario, build_world, run_trial
from cagesim.physics.adversary import AdversarialShaker
from cagesim.physics.shakers import RandomWrenchShaker

REPO = Path(__file__).resolve().parents[2]
OPEN = ["tee_open", "comb_open", "l_bracket_open", "letter_s_open"]
CAGED = ["tee_caged", "comb_caged", "spanner_caged"]


def _world(name: str):
    s = Scenario.load(REPO / "scenarios" / "cage" / f"{name}.toml")
    world = build_world(s.polygon, np.asarray(s.robots, float), s.radius)
    return s, world


@pytest.mark.slow
@pytest.mark.parametrize("name", OPEN)
def test_escape_paths_replayed_in_physics_escape(name):
    s, world = _world(name)
    # the analytic side judges the configuration the physics simulates (floor radius for points)
    v = verify_cage(s.polygon, world.robots, world.radius)
    assert v.status == CageStatus.ESCAPES
    shaker = AdversarialShaker.from_pose_path(v.path, world.robots)
    res = run_trial(world, shaker, 0, shaker.planned_duration(s.polygon, world.settings))
    assert res.outcome.value == "escaped", (name, res.outcome, res.final_pose)
    assert res.max_penetration <= world.settings.penetration_bound


@pytest.mark.slow
@pytest.mark.parametrize("name", CAGED)
def test_proved_cages_hold_under_random_shaking(name):
    s, world = _world(name)
    v = verify_cage(s.polygon, world.robots, world.radius)
    assert v.status == CageStatus.CAPTURED
    for seed in range(3):
        res = run_trial(world, RandomWrenchShaker(), seed, 2.0)
        assert res.outcome.value != "escaped", (name, seed)
