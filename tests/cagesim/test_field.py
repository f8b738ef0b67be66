"""The harness under a constant field, and energy-budgeted shaking.

Free fall against the discrete closed form of Chipmunk's integrator, the force ``m · field``
(trajectories independent of the mass), the energy bookkeeping, the budget (gate + clamp) holding
with the slack it documents, the log records of field and budget, and a zero field leaving
everything as it was.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import Polygon
from cagesim.logs.reader import read_log
from cagesim.logs.writer import LogWriter
from cagesim.physics._chipmunk import ChipmunkStepper, PymunkStepper
from cagesim.physics.budget import BudgetGate, mechanical_energy
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.trial import TrialResult, run_trial
from cagesim.physics.world import PhysicsSettings, build_world
from tests.common import TRIANGLE

#: The 1.2 x 1 rectangle of scenarios/energy/rectangle_two_fingers.toml, on a corner in the V of two fingers.
RECT = [(0, 0), (0.848528, 0.848528), (0.141421, 1.555635), (-0.707107, 0.707107)]
FINGERS = [(0.459619, 0.459619), (-0.459619, 0.459619)]
GRAVITY = (0.0, -1.0)


class Idle:
    """A shaker that never pushes."""

    def start(self, world, rng) -> None:  # noqa: ANN001 - protocol signature
        pass

    def wrench(self, world, t: float) -> tuple[float, float, float]:  # noqa: ANN001
        return (0.0, 0.0, 0.0)


class Recorder:
    """A TrialLogger keeping every logged step."""

    def __init__(self) -> None:
        self.steps: list[tuple[float, tuple[float, float, float], float]] = []

    def begin_trial(self, *args, **kwargs) -> None:  # noqa: ANN002, ANN003
        pass

    def step(self, t, pose, wrench, penetration, kinetic_energy) -> None:  # noqa: ANN001
        self.steps.append((t, pose, kinetic_energy))

    def end_trial(self, result) -> None:  # noqa: ANN001
        pass


@pytest.mark.parametrize("stepper", [ChipmunkStepper, PymunkStepper])
@pytest.mark.parametrize("field", [(0.0, -1.0), (0.7, 0.2)])
def test_free_fall_follows_the_discrete_closed_form(stepper, field) -> None:  # noqa: ANN001
    # Chipmunk's substep: x <- x + v h (positions first), then v <- v d + field h (d = damping^h).
    # From rest, v_n = field h (1 - d^n) / (1 - d) and x_n - x_0 = h (v_1 + ... + v_{n-1}).
    P = Polygon.from_points(TRIANGLE)
    w = build_world(P, np.zeros((0, 2)), 0.1, field=field)
    w.reset()
    s = w.settings
    phys = stepper(w, Idle())
    n_steps = 50
    for k in range(n_steps):
        x, y, a, vx, vy, om = phys.advance(k * s.substeps)
    n = n_steps * s.substeps
    h = s.dt / s.substeps
    d = s.damping**h
    v = np.array(field) * h * (1 - d**n) / (1 - d)
    vk = np.array(field)[:, None] * h * (1 - d ** np.arange(1, n)) / (1 - d)
    dx = h * vk.sum(axis=1)
    c = P.centroid
    assert np.allclose([vx, vy], v, rtol=1e-9, atol=1e-15)
    assert np.allclose([x - c[0], y - c[1]], dx, rtol=1e-9, atol=1e-15)
    assert om == 0.0 and a == 0.0


def test_the_field_is_an_acceleration_the_same_for_any_mass() -> None:
    P = Polygon.from_points(RECT)
    poses = []
    for mass in (1.0, 3.0):
        settings = PhysicsSettings.derive(P, 0.0, mass=mass)
        w = build_world(P, FINGERS, 0.0, settings, field=GRAVITY)
        rec = Recorder()
        run_trial(w, Idle(), 0, 0.5, rec, log_every=10)
        poses.append(np.array([p for _, p, _ in rec.steps]))
        assert w.potential(0.0, 2.0) == pytest.approx(-mass * -1.0 * 2.0)
    assert np.allclose(poses[0], poses[1], rtol=0, atol=1e-12)


def test_a_part_resting_on_two_fingers_settles_and_stays() -> None:
    # (the start is not quite an equilibrium: the part rocks a little on the fingers and settles lower)
    w = build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)
    res = run_trial(w, Idle(), 0, 2.0)
    assert res.outcome.value == "caged" and res.max_rotation < 0.2
    assert res.max_penetration <= w.settings.penetration_bound
    assert res.max_potential is not None and res.max_potential <= 1e-9  # it never rises
    assert res.energy_budget is None and res.budget_clamps is None


def test_zero_field_changes_nothing(tmp_path) -> None:  # noqa: ANN001
    P = Polygon.from_points(RECT)
    robots = [(0.459619, 0.459619), (-0.459619, 0.459619), (0.2, 1.7)]
    files = []
    for kwargs in ({}, {"field": (0.0, 0.0)}, {"field": (-0.0, 0.0)}):
        w = build_world(P, robots, 0.0, **kwargs)
        assert w.field == (0.0, 0.0) and math.copysign(1, w.field[0]) == 1
        path = tmp_path / f"{len(files)}.mcap"
        with LogWriter(path) as log:
            res = run_trial(w, RandomWrenchShaker(), 7, 2.0, log, log_every=3)
        assert res.max_energy is None and set(TrialResult.ENERGY_FIELDS).isdisjoint(res.to_dict())
        files.append(path.read_bytes())
    assert files[0] == files[1] == files[2]
    trial = read_log(tmp_path / "0.mcap").trials[0]
    assert "field" not in trial.start and "energy_budget" not in trial.start
    assert trial.field == (0.0, 0.0) and trial.energy_budget is None


def _slack(w, shaker_scale: float = 4.0) -> float:  # noqa: ANN001
    """What the budget documents may exceed it, per unit mass: the shaker's work in one substep
    past the gate, at up to twice the speed caps (a speed may exceed a cap within a step), twice
    over (the sampling of E_mech once per step), for a shaker of force / torque scale 4."""
    s = w.settings
    R = w.circumradius
    F_m = shaker_scale * s.max_speed  # F / m of the shakers (force_scale · max_speed)
    G_m = shaker_scale * (s.moment / s.mass) * s.max_angular_speed
    return 2.0 * s.h * (F_m * 2 * s.max_speed + G_m * 2 * s.max_angular_speed) + 1e-12 * R


@pytest.mark.parametrize("budget", [0.05, 0.15, 0.3])
def test_the_budget_holds_with_the_documented_slack(budget: float) -> None:
    w = build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)
    x0, y0 = w.polygon.centroid
    for seed in range(3):
        rec = Recorder()
        res = run_trial(w, RandomWrenchShaker(), seed, 2.0, rec, log_every=1, energy_budget=budget)
        assert res.outcome.value != "invalid"
        assert res.energy_budget == budget and res.budget_clamps is not None and res.budget_clamps > 0
        assert res.max_energy <= budget + _slack(w), (seed, res.max_energy - budget)
        assert res.max_potential <= budget + _slack(w)
        assert res.max_energy >= 0.9 * budget  # the shaker did reach the budget
        # after the clamp, every logged step is within the budget (logged KE is after caps and clamp)
        for _, (x, y, _), ke in rec.steps[1:]:
            du = -(GRAVITY[0] * (x - x0) + GRAVITY[1] * (y - y0))
            assert ke / w.settings.mass <= max(0.0, budget - du) * (1 + 1e-9) + 1e-15
    if budget < 0.2:  # the same shaking without the budget goes far beyond it: the bound is not vacuous
        free = run_trial(w, RandomWrenchShaker(), 0, 2.0)
        assert free.max_energy > budget + 10 * _slack(w) and free.max_potential > budget + 4 * _slack(w)


def test_a_steady_lift_stops_at_the_budget() -> None:
    # A constant upward push three times gravity lifts the part off the fingers (it escapes
    # without a budget); under the budget it rises to the budget's height and no higher.
    w = build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)

    class Lift(Idle):
        def wrench(self, world, t: float) -> tuple[float, float, float]:  # noqa: ANN001
            return (0.0, 3.0, 0.0)

    assert run_trial(w, Lift(), 0, 3.0).outcome.value == "escaped"
    res = run_trial(w, Lift(), 0, 3.0, energy_budget=0.1)
    assert res.outcome.value != "escaped"
    assert res.max_potential == pytest.approx(0.1, abs=_slack(w))
    assert mechanical_energy(w, tuple(w.polygon.centroid)) <= 0.1 + _slack(w)
    gate = BudgetGate(Lift(), 0.0)
    w.reset()
    gate.start(w, np.random.default_rng(0))
    assert gate.wrench(w, 0.0) == (0.0, 0.0, 0.0) and gate.closed == 1  # E_mech = 0 >= budget 0
    assert gate.params() == {"energy_budget": 0.0}


def test_budget_and_field_in_the_log_and_the_result(tmp_path) -> None:  # noqa: ANN001
    w = build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)
    path = tmp_path / "e.mcap"
    with LogWriter(path) as log:
        res = run_trial(w, RandomWrenchShaker(), 1, 1.0, log, log_every=0, energy_budget=0.12)
    trial = read_log(path).trials[0]
    assert trial.start["field"] == [0.0, -1.0] and trial.field == GRAVITY
    assert trial.energy_budget == 0.12
    assert trial.result == res
    d = res.to_dict()
    assert d["energy_budget"] == 0.12 and "max_energy" in d and "budget_clamps" in d
    assert TrialResult.from_dict(d) == res


def test_bad_field_and_budget() -> None:
    P = Polygon.from_points(RECT)
    for bad in ((1.0,), (math.nan, 0.0), "up"):
        with pytest.raises(ValueError):
            build_world(P, FINGERS, 0.0, field=bad)
    w = build_world(P, FINGERS, 0.0, field=GRAVITY)
    for bad in (-1.0, math.inf, math.nan):
        with pytest.raises(ValueError):
            run_trial(w, Idle(), 0, 1.0, energy_budget=bad)


def test_a_budget_never_reached_changes_no_trajectory() -> None:
    w = build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)
    free = run_trial(w, RandomWrenchShaker(), 4, 1.5)
    big = run_trial(w, RandomWrenchShaker(), 4, 1.5, energy_budget=1e6)
    assert big.budget_clamps == 0 and big.energy_budget == 1e6
    assert (big.outcome, big.final_pose, big.steps, big.max_energy, big.max_penetration) == (
        free.outcome, free.final_pose, free.steps, free.max_energy, free.max_penetration)
