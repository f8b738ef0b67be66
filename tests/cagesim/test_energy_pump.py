"""The ``pump`` shaker spends the trial's energy budget and keeps E_mech near it (issue 21),
without ever exceeding what the gate and the clamp allow."""

from __future__ import annotations

import math

import pytest

from analytic import Polygon
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.shakers_theory_free import EnergyPumpShaker, make_shaker
from cagesim.physics.trial import run_trial
from cagesim.physics.world import build_world

RECT = [(0, 0), (0.848528, 0.848528), (0.141421, 1.555635), (-0.707107, 0.707107)]
FINGERS = [(0.459619, 0.459619), (-0.459619, 0.459619)]
GRAVITY = (0.0, -1.0)


class EnergyTrace:
    """A trial logger keeping the logged energies (``total`` per step)."""

    def __init__(self) -> None:
        self.totals: list[float] = []

    def begin_trial(self, *args: object) -> None:
        self.totals = []

    def step(self, *args: object) -> None:
        pass

    def energy(self, t: float, kinetic: float, potential: float, budget: float | None) -> None:
        self.totals.append(kinetic + potential)

    def end_trial(self, result: object) -> None:
        pass


def _world():  # noqa: ANN202
    return build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)


@pytest.mark.parametrize("budget", [0.05, 0.12])
def test_the_pump_keeps_the_energy_near_the_budget_where_random_pulses_of_its_force_do_not(budget: float) -> None:
    # At a quarter of the default force and torque scales, pumping along the motion holds E_mech
    # near the budget against the inelastic contacts; random pulses of the same force do not
    # (measured: pump 0.98-0.99 of the budget, random 0.3-0.6).
    w = _world()
    means = {}
    for name, shaker in (("pump", EnergyPumpShaker(force_scale=1.0, torque_scale=1.0)), ("random", RandomWrenchShaker(force_scale=1.0, torque_scale=1.0))):
        trace = EnergyTrace()
        res = run_trial(w, shaker, 3, 2.0, trace, log_every=5, energy_budget=budget)
        assert res.outcome.value != "invalid"
        late = trace.totals[len(trace.totals) // 4:]  # after the first half T
        means[name] = sum(late) / len(late)
        assert max(trace.totals) <= max(budget, res.max_potential) + 1e-12  # gate and clamp still hold
    assert means["pump"] >= 0.85 * budget
    assert means["pump"] >= 1.4 * means["random"]


def test_the_trial_tells_the_pump_its_budget() -> None:
    w = _world()
    pump = make_shaker("pump")
    run_trial(w, pump, 1, 0.1, energy_budget=0.07)
    assert pump.budget == 0.07
    run_trial(w, pump, 1, 0.1)
    assert pump.budget is None  # no budget: the random pulses alone
    a = run_trial(w, EnergyPumpShaker(), 5, 0.5)
    b = run_trial(w, RandomWrenchShaker(), 5, 0.5)
    assert a.outcome.value != "invalid" and b.outcome.value != "invalid"


def test_bad_parameters() -> None:
    for kw in ({"fill": 0.0}, {"fill": 1.5}, {"force_scale": math.nan}, {"min_duration": 1.0, "max_duration": 0.5}):
        with pytest.raises(ValueError):
            EnergyPumpShaker(**kw)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        EnergyPumpShaker().set_budget(-1.0)
