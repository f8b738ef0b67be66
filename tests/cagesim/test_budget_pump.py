"""The energy campaigns' shaker ``budget-pump`` (cagesim.physics.pump): the pump's wrenches on a
fast path, an adaptive length that may end a trial early, deterministic, equal across backends."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import cagesim.physics.pump as pump
from analytic import Polygon
from cagesim.physics.pump import BUDGET_EXPLORATION, BudgetPumpShaker, FastPumpShaker, SoftBudgetPumpShaker, SoftPumpShaker
from cagesim.physics.shakers_theory_free import SHAKERS, EnergyPumpShaker, make_shaker
from cagesim.physics.trial import Outcome, run_trial
from cagesim.physics.world import build_world
from cagesim.validation.backends import PoolBackend, SerialBackend

RECT = [(0, 0), (0.848528, 0.848528), (0.141421, 1.555635), (-0.707107, 0.707107)]
FINGERS = [(0.459619, 0.459619), (-0.459619, 0.459619)]
GRAVITY = (0.0, -1.0)


def _world():  # noqa: ANN202
    return build_world(Polygon.from_points(RECT), FINGERS, 0.0, field=GRAVITY)


def test_registered_and_imports_nothing_analytic() -> None:
    assert SHAKERS["budget-pump"] is BudgetPumpShaker
    assert SHAKERS["soft-budget-pump"] is SoftBudgetPumpShaker
    src = Path(pump.__file__).read_text(encoding="utf-8")
    mods = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, ast.Import):
            mods |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            mods.add(node.module or "")
    assert not {m for m in mods if m.startswith("analytic") or m.startswith("cagesim.validation")}, mods


@pytest.mark.parametrize(("seed", "budget"), [(1, 0.05), (2, 0.12), (3, None)])
def test_the_fast_pump_gives_the_pumps_trials_bit_for_bit(seed: int, budget: float | None) -> None:
    w = _world()
    slow = run_trial(w, EnergyPumpShaker(), seed, 1.5, energy_budget=budget)
    fast = run_trial(w, FastPumpShaker(), seed, 1.5, energy_budget=budget)
    assert slow.outcome is not Outcome.INVALID
    assert fast == slow  # wall time excluded from equality


def test_budget_pump_ends_a_trial_that_stopped_exploring_and_caps_the_rest() -> None:
    # A tiny budget: the part barely moves, enters no new cell, and the trial ends at
    # min_fraction · max_time, not at max_time; the length never passes extend · max_time.
    w = _world()
    T = 4.0
    small = run_trial(w, make_shaker("budget-pump"), 1, T, energy_budget=1e-4)
    assert small.outcome is not Outcome.ESCAPED
    assert small.sim_time < T
    assert small.sim_time == pytest.approx(BUDGET_EXPLORATION.min_fraction * T, abs=(BUDGET_EXPLORATION.every + 1) * w.settings.dt)  # cells are recorded every `every` steps
    for seed in (1, 2):
        r = run_trial(w, make_shaker("budget-pump"), seed, 1.0, energy_budget=0.05)
        assert r.sim_time <= BUDGET_EXPLORATION.extend * 1.0 + w.settings.dt
        assert r.explored_cells is not None and r.explored_cells >= 1


def test_deterministic_per_seed() -> None:
    w = _world()
    a = run_trial(w, make_shaker("budget-pump"), 7, 1.0, energy_budget=0.08)
    b = run_trial(w, make_shaker("budget-pump"), 7, 1.0, energy_budget=0.08)
    c = run_trial(w, make_shaker("budget-pump"), 8, 1.0, energy_budget=0.08)
    assert a == b and a != c


def _trial(context: object, task: tuple[int, float]) -> dict:
    seed, budget = task
    return run_trial(_world(), BudgetPumpShaker(extend=1.5), seed, 0.6, energy_budget=budget).to_dict(wall_time=False)


def test_serial_equals_pool() -> None:
    tasks = [(s, b) for s in (1, 2) for b in (0.03, 0.1)]
    with SerialBackend() as be:
        serial = list(be.imap(_trial, None, tasks))
    with PoolBackend(2) as be:
        pool = list(be.imap(_trial, None, tasks, 2))
    assert serial == pool


def test_bad_parameters() -> None:
    with pytest.raises(ValueError):
        BudgetPumpShaker(fill=0.0)
    with pytest.raises(ValueError):
        BudgetPumpShaker(min_fraction=3.0, extend=2.0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_soft_pump_does_no_work_past_the_budget(seed: int) -> None:
    # The gate cuts the fast pump only once E_mech >= budget: the substep before carries a full
    # wrench past it (here 1-1.5 % of a small budget). The soft pump scales its wrench so that one
    # substep cannot pass the room: what is left is the solver's (~1e-5 of the budget).
    w = _world()
    budget = 0.01
    fast = run_trial(w, FastPumpShaker(), seed, 1.5, energy_budget=budget)
    soft = run_trial(w, SoftPumpShaker(), seed, 1.5, energy_budget=budget)
    assert fast.max_energy is not None and soft.max_energy is not None
    assert fast.max_energy > budget * (1 + 1e-3)
    assert soft.max_energy <= budget * (1 + 1e-4)
    assert soft.outcome is not Outcome.INVALID and soft.max_potential is not None and soft.max_potential > 0.5 * budget  # it still spends the budget


def test_the_soft_pump_without_a_budget_is_the_pump() -> None:
    w = _world()
    assert run_trial(w, SoftPumpShaker(), 4, 1.0) == run_trial(w, FastPumpShaker(), 4, 1.0)


def test_soft_budget_pump_deterministic_with_the_budget_pumps_rule() -> None:
    w = _world()
    sh = make_shaker("soft-budget-pump")
    assert sh.exploration == BUDGET_EXPLORATION and sh.params()["kind"] == "soft-budget-pump"
    a = run_trial(w, sh, 7, 1.0, energy_budget=0.08)
    b = run_trial(w, make_shaker("soft-budget-pump"), 7, 1.0, energy_budget=0.08)
    c = run_trial(w, make_shaker("soft-budget-pump"), 8, 1.0, energy_budget=0.08)
    assert a == b and a != c
    assert a.max_energy is not None and a.max_energy <= 0.08 * (1 + 1e-4)
