"""Adaptive trial length (cagesim.physics.explore): on while the part explores, bounded, deterministic."""

from __future__ import annotations

import math

import pytest

from analytic import Polygon
from cagesim.physics._chipmunk import ChipmunkStepper, PymunkStepper
from cagesim.physics.explore import Exploration, Exploring
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.shakers_theory_free import NoveltyShaker, make_shaker
from cagesim.physics.trial import Outcome, TrialResult, run_trial
from cagesim.physics.world import build_world
from tests.common import SQUARE

R = 0.05


def _loose():
    """A square far inside four robots: it wanders for a long time before it can leave."""
    return build_world(Polygon.from_points(SQUARE), [(-2.0, 0.5), (3.0, 0.5), (0.5, -2.0), (0.5, 3.0)], R)


def _locked():
    """A square touching a robot at the middle of each side: it cannot move."""
    return build_world(Polygon.from_points(SQUARE), [(-R, 0.5), (1 + R, 0.5), (0.5, -R), (0.5, 1 + R)], R)


def test_a_trial_that_keeps_exploring_runs_past_max_time_up_to_the_cap() -> None:
    w = _loose()
    rule = Exploration(patience=0.5, extend=3.0)
    plain = run_trial(w, NoveltyShaker(), 3, 0.5)
    res = run_trial(w, Exploring(NoveltyShaker(), rule), 3, 0.5)
    assert plain.outcome is Outcome.CAGED and plain.explored_cells is None
    assert res.outcome is Outcome.CAGED
    assert res.sim_time == pytest.approx(1.5, abs=w.settings.dt)  # 3 × 0.5 T: it never stopped exploring
    assert res.explored_cells is not None and res.explored_cells > 20
    # the first max_time is the plain trial's, step for step (same wrenches, same physics)
    short = run_trial(w, NoveltyShaker(), 3, 0.5, exploration=rule)
    assert short == res


def test_a_part_that_explores_nothing_new_stops_once_patience_runs_out() -> None:
    w = _locked()
    rule = Exploration(patience=0.1, min_fraction=0.25, extend=2.0)
    res = run_trial(w, RandomWrenchShaker(), 1, 2.0, exploration=rule)
    assert res.outcome is Outcome.IMMOBILE
    assert res.explored_cells is not None and res.explored_cells <= 2  # its start may sit on a cell border
    # stops at the first cell record at or after 0.25 × 2 T (patience has run out long before)
    assert 0.5 <= res.sim_time <= 0.5 + rule.every * w.settings.dt + 1e-12
    full = run_trial(w, RandomWrenchShaker(), 1, 2.0)
    assert full.sim_time == pytest.approx(2.0, abs=w.settings.dt)


def test_exploration_is_deterministic_and_the_same_on_both_steppers() -> None:
    w = _loose()
    a = run_trial(w, make_shaker("explore"), 11, 0.4, stepper=ChipmunkStepper)
    b = run_trial(w, make_shaker("explore"), 11, 0.4, stepper=PymunkStepper)
    c = run_trial(w, make_shaker("explore"), 12, 0.4)
    assert a == b and a != c
    assert a.sim_time > 0.4  # the default rule extends an exploring trial
    assert TrialResult.from_dict(a.to_dict()) == a
    assert "explored_cells" in a.to_dict() and "explored_cells" not in run_trial(w, NoveltyShaker(), 11, 0.4).to_dict()


def test_the_wrapper_logs_its_rule_and_passes_the_budget_on() -> None:
    s = make_shaker("explore")
    p = s.params()
    assert p["kind"] == "explore" and p["shaker"]["kind"] == "novelty" and p["exploration"]["extend"] == 4.0
    pump = Exploring(make_shaker("pump"))
    pump.set_budget(0.5)
    assert pump.shaker.budget == 0.5


@pytest.mark.parametrize(
    "kw",
    [{"cell": 0.0}, {"patience": -1.0}, {"extend": math.inf}, {"min_fraction": 0.0}, {"min_fraction": 3.0, "extend": 2.0}, {"every": 0}],
)
def test_bad_rules_are_refused(kw: dict) -> None:
    with pytest.raises(ValueError, match="exploration"):
        Exploration(**kw)
