"""The energy campaigns' shaker: the energy pump on a fast path, with an adaptive length tuned for budgets.

:class:`FastPumpShaker` is :class:`~cagesim.physics.shakers_theory_free.EnergyPumpShaker` — it
pumps along the motion while ``E_mech < fill · E_inject`` and draws the baseline's random pulses
otherwise — with the body's state read through Chipmunk directly before every substep (the same
doubles as ``body.velocity`` / ``.angular_velocity`` / ``.position``, without pymunk's ``Vec2d``
wrappers). It gives the same wrenches, so the same trials, bit for bit; only faster (measured:
``explore-pump``'s trials on disc_on_three in 0.77 × its CPU).

:func:`BudgetPumpShaker` (registry name ``budget-pump``, :data:`~cagesim.physics.shakers_theory_free.SHAKERS`)
wraps it in an :class:`~cagesim.physics.explore.Exploring` with the rule measured for energy
budgets (``benchmarks/measure_energy_shakers.py``): a trial may end from ``min_fraction ·
max_time`` on, once the part has entered no new cell of its pose grid (cells of ``cell · D``)
for ``patience`` T, and runs at most ``extend · max_time``. Under a budget the part soon moves
through everything its energy lets it reach; a trial that has stopped finding new cells is
ended instead of being run to a fixed length.

Measured (``benchmarks/measure_energy_shakers.py --scenarios disc_on_three,rectangle_two_fingers,u_hanging
--trials 12 --below 0.5,0.8,1.0``, the shakers interleaved trial by trial, CPU against the energy
campaigns' cycle before issue 21, random/ou/sweep/twist at 4 T: 3 % / 14 % / 56 % at 1 / 1.5 / 3 ×
``upper · (1 + δ₀)``): ``budget-pump`` 6 % / 67 % / 100 % at 1.51 × its CPU; with ``fill = 1`` (it
pumps whenever the part moves below the budget) 42 % / 86 % / 100 % at 2.28 ×; ``explore-pump``
(patience 2 T, at least ``max_time``, at most 4 ×) 19 % / 94 % / 100 % at 3.7–4.3 ×. No escape below
``lower · (1 − δ₀)`` in any of them (108 trials each).

Theory-free like every shaker: the constructors take scalars, :meth:`start` the world and the
generator, :meth:`wrench` the world and the time; the budget is the trial's own input
(:func:`cagesim.physics.trial.run_trial` hands it over through ``set_budget``). The rule reads
only the poses the part visits, the same on both sides of any boundary. Deterministic per seed.
"""

from __future__ import annotations

import numpy as np
from pymunk._chipmunk_cffi import lib as _lib  # the calls pymunk's Body properties make (see _chipmunk.py)

from cagesim.physics.explore import Exploration, Exploring
from cagesim.physics.shakers_theory_free import SHAKERS, EnergyPumpShaker
from cagesim.physics.world import World

__all__ = ["FastPumpShaker", "BudgetPumpShaker", "BUDGET_EXPLORATION", "DEFAULT_ENERGY_SHAKER"]

#: The registry name of the energy campaigns' default shaker (:data:`cagesim.validation.energy_campaign.DEFAULT_SHAKERS`).
DEFAULT_ENERGY_SHAKER = "budget-pump"

#: The adaptive-length rule of :func:`BudgetPumpShaker` (defaults measured, module docstring).
BUDGET_EXPLORATION = Exploration(cell=0.05, patience=1.0, min_fraction=0.5, extend=2.0)


class FastPumpShaker(EnergyPumpShaker):
    """:class:`~cagesim.physics.shakers_theory_free.EnergyPumpShaker` reading the body's state
    through Chipmunk (module docstring): the same parameters, the same wrenches, less CPU."""

    name = "fast-pump"

    def start(self, world: World, rng: np.random.Generator) -> None:
        super().start(world, rng)
        self._bp = world.body._body
        self._get_pos, self._get_vel, self._get_w = _lib.cpBodyGetPosition, _lib.cpBodyGetVelocity, _lib.cpBodyGetAngularVelocity

    def _state(self, world: World) -> tuple[float, float, float, float, float]:
        """``(vx, vy, ω, x, y)`` read through Chipmunk directly (the same doubles as pymunk's)."""
        bp = self._bp
        v = self._get_vel(bp)
        p = self._get_pos(bp)
        return v.x, v.y, self._get_w(bp), p.x, p.y


def BudgetPumpShaker(
    cell: float = BUDGET_EXPLORATION.cell, patience: float = BUDGET_EXPLORATION.patience,
    min_fraction: float = BUDGET_EXPLORATION.min_fraction, extend: float = BUDGET_EXPLORATION.extend,
    fill: float = 0.9, force_scale: float = 4.0, torque_scale: float = 4.0,
) -> Exploring:
    """:class:`FastPumpShaker` (``fill``, ``force_scale``, ``torque_scale``; ``fill = 1``: it pumps
    whenever the part moves below the budget, the random pulses only at rest — more escapes, more
    CPU, see the module docstring) with the adaptive trial
    length :class:`~cagesim.physics.explore.Exploration` (``cell``, ``patience``, ``min_fraction``,
    ``extend``; defaults :data:`BUDGET_EXPLORATION`): the energy campaigns' default shaker."""
    pump = FastPumpShaker(force_scale=force_scale, torque_scale=torque_scale, fill=fill)
    return Exploring(pump, Exploration(cell=cell, patience=patience, min_fraction=min_fraction, extend=extend), name="budget-pump")


SHAKERS[DEFAULT_ENERGY_SHAKER] = BudgetPumpShaker
