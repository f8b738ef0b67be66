"""Restarts from visited poses, θ cells modulo a turn, and the contact-following shaker (cagesim.physics.passage)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import Polygon
from cagesim.physics._chipmunk import ChipmunkStepper, PymunkStepper
from cagesim.physics.explore import Exploration, Exploring
from cagesim.physics.passage import PassageShaker, TurnNoveltyShaker, contacts
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.shakers_theory_free import SHAKERS, NoveltyShaker, make_shaker
from cagesim.physics.trial import Outcome, TrialResult, _restart_pose, run_trial
from cagesim.physics.world import build_world
from tests.common import SQUARE

R = 0.05


def _locked():
    """A square touching a robot at the middle of each side: it cannot move, so it stalls at once."""
    return build_world(Polygon.from_points(SQUARE), [(-R, 0.5), (1 + R, 0.5), (0.5, -R), (0.5, 1 + R)], R)


def _ring():
    """A square inside a wide ring of robots: it can spin in place for ever."""
    c = 0.5
    pts = [(c + 2.0 * math.cos(k * math.pi / 4), c + 2.0 * math.sin(k * math.pi / 4)) for k in range(8)]
    return build_world(Polygon.from_points(SQUARE), pts, R)


def _one_contact():
    """A square with one robot touching the middle of its right side."""
    return build_world(Polygon.from_points(SQUARE), [(1 + R, 0.5)], R)


class _Spin:
    """Torque only, always the same sense: the part turns round and round in place."""

    def start(self, world, rng) -> None:  # noqa: ANN001
        self._w = (0.0, 0.0, 2.0 * world.settings.moment * world.settings.max_angular_speed)

    def wrench(self, world, t):  # noqa: ANN001, ANN201
        return self._w


def test_the_new_shakers_are_registered() -> None:
    for name in ("passage", "novelty-turn", "explore-turn", "explore-passage"):
        assert name in SHAKERS
    assert make_shaker("explore-turn").exploration.wrap and make_shaker("explore-turn").exploration.restarts == 6
    assert make_shaker("explore").exploration.restarts == 0  # the default shaker is unchanged
    assert "restarts" not in make_shaker("explore").params()["exploration"]  # and logs as before


def test_a_stalled_trial_restarts_instead_of_ending() -> None:
    w = _locked()
    plain = Exploration(patience=0.1, min_fraction=0.25, extend=2.0)
    again = Exploration(patience=0.1, min_fraction=0.25, extend=2.0, restarts=3)
    a = run_trial(w, RandomWrenchShaker(), 1, 2.0, exploration=plain)
    b = run_trial(w, RandomWrenchShaker(), 1, 2.0, exploration=again)
    assert a.restarts is None and b.restarts == 3
    # without restarts it ends at the first stall; with them it goes on (3 more patience periods at least)
    assert b.sim_time >= a.sim_time + 3 * 0.1 - 1e-9
    assert b.outcome is Outcome.IMMOBILE and b.max_point_displacement <= w.settings.immobile_bound
    assert TrialResult.from_dict(b.to_dict()) == b and "restarts" not in a.to_dict()


def test_restarts_are_the_same_on_both_steppers_and_deterministic() -> None:
    w = _locked()
    rule = Exploration(patience=0.1, min_fraction=0.25, extend=2.0, restarts=2)
    a = run_trial(w, Exploring(NoveltyShaker(), rule), 4, 1.0, stepper=ChipmunkStepper)
    b = run_trial(w, Exploring(NoveltyShaker(), rule), 4, 1.0, stepper=PymunkStepper)
    c = run_trial(w, Exploring(NoveltyShaker(), rule), 5, 1.0)
    assert a == b and a.restarts == 2 and a != c


def test_the_restart_pose_is_the_least_visited_then_the_farthest() -> None:
    visited = {(0, 0, 0): [5.0, 0.0, 0.0, 0.0], (1, 0, 0): [1.0, 0.1, 0.0, 0.0], (3, 0, 0): [1.0, 0.3, 0.0, 0.0], (9, 0, 0): [2.0, 0.9, 0.0, 0.0]}
    assert _restart_pose(visited, 0.0, 0.0, 0.0, 1.0) == (0.3, 0.0, 0.0)
    visited[(3, 0, 0)][0] = 3.0
    assert _restart_pose(visited, 0.0, 0.0, 0.0, 1.0) == (0.1, 0.0, 0.0)


def test_with_theta_modulo_a_turn_a_spinning_part_stalls() -> None:
    w = _ring()
    turn = 2 * math.pi * w.circumradius / (0.05 * w.settings.diameter)  # cells in one turn
    spin = run_trial(w, _Spin(), 1, 1.0, exploration=Exploration(patience=0.5, extend=6.0))
    wrapped = run_trial(w, _Spin(), 1, 1.0, exploration=Exploration(patience=0.5, extend=6.0, wrap=True))
    assert spin.max_rotation > 3 * math.pi  # it spun round more than one and a half turns
    assert spin.sim_time == pytest.approx(6.0, abs=w.settings.dt)  # unwrapped: every turn is new, it never stalls
    assert wrapped.sim_time < 5.0  # wrapped: after a turn nothing is new, it stops
    assert wrapped.explored_cells is not None and wrapped.explored_cells <= turn + 4 < spin.explored_cells  # type: ignore[operator]


def test_turn_novelty_keys_wrap_a_turn() -> None:
    w = _ring()
    s = TurnNoveltyShaker()
    s.start(w, np.random.default_rng(0))
    rt = 0.3 * w.circumradius
    assert s._key(0.2, 0.1, rt) == s._key(0.2, 0.1, rt + 2 * math.pi * w.circumradius)
    assert NoveltyShaker._key(s, 0.2, 0.1, rt) != NoveltyShaker._key(s, 0.2, 0.1, rt + 2 * math.pi * w.circumradius)


def test_contacts_and_the_projection_along_them() -> None:
    w = _one_contact()
    found = contacts(w, w.radius + 0.02 * w.settings.diameter)
    assert len(found) == 1
    px, py, gx, gy = found[0]
    assert px == pytest.approx(1.0) and py == pytest.approx(0.5) and (gx, gy) == pytest.approx((1.0, 0.0))  # normal to the robot
    s = PassageShaker()
    s.start(w, np.random.default_rng(0))
    x, y, _ = w.pose()
    d = np.random.default_rng(1).standard_normal((64, 3))
    cand, press = s._directions(w, d, x, y)
    assert press == pytest.approx((1.0, 0.0)) and s.contact_decisions == 1
    # every projected direction leaves the contact or slides along it: J · u ≤ 0, J = (g, (p − c) × g / R)
    J = np.array([gx, gy, ((px - x) * gy - (py - y) * gx) / w.circumradius])
    assert np.all(cand[:64] @ J <= 1e-12) and np.any(d @ J > 0.1)
    # and the two twists keep the contact point in place (J · u = 0)
    assert cand[64:] @ J == pytest.approx([0.0, 0.0], abs=1e-12)


def test_passage_reads_the_contacts_in_a_trial() -> None:
    w = _locked()
    s = PassageShaker()
    res = run_trial(w, s, 3, 0.6)
    assert res.outcome is not Outcome.INVALID and s.contact_decisions >= 2
    free = build_world(Polygon.from_points(SQUARE), [(-2.0, 0.5), (3.0, 0.5), (0.5, -2.0)], R)
    s2 = PassageShaker()
    run_trial(free, s2, 3, 0.6)
    assert s2.contact_decisions == 0  # no robot near: plain (turn) novelty
    a = run_trial(_one_contact(), PassageShaker(), 2, 0.6, stepper=ChipmunkStepper)
    b = run_trial(_one_contact(), PassageShaker(), 2, 0.6, stepper=PymunkStepper)
    assert a == b


@pytest.mark.parametrize("kw", [{"restarts": -1}])
def test_bad_restarts_are_refused(kw: dict) -> None:
    with pytest.raises(ValueError, match="restarts"):
        Exploration(**kw)
    with pytest.raises(ValueError, match="press"):
        PassageShaker(press=2.0)


def test_the_press_pushes_towards_the_contact() -> None:
    w = _one_contact()  # the robot is to the right of the square
    s = PassageShaker(press=1.0, twists=False)
    s.start(w, np.random.default_rng(0))
    fx, _, _ = s.wrench(w, 0.0)
    u_x = (fx / s._F) - 1.0  # the projected direction's x part: it cannot approach the robot
    assert u_x <= 1e-12 and fx > -1e-12  # yet the total force does not pull away from the robot: the press adds +F
    no = PassageShaker(press=0.0, twists=False)
    no.start(w, np.random.default_rng(0))
    assert no.wrench(w, 0.0)[0] == pytest.approx(fx - s._F)
