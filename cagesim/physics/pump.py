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

:class:`SoftPumpShaker` (in :func:`SoftBudgetPumpShaker`, registry name ``soft-budget-pump``: the
same rule) scales the pump's wrench so that one substep of its work cannot pass the budget. Under
``budget-pump`` the energy sits at the budget (the gate closes, the part coasts, damping and the
contacts drain a little, the gate opens for a substep): each opening may carry a full-scale
wrench past the budget, by up to 19 % of a small one (four_disc_L, a placement whose lowest level
is 0.6 % g·D) — the measured δ of the campaign. The soft pump leaves ``max_energy`` within 1e-5 of
the budget (test_budget_pump) at 1.13–1.27 × the CPU per simulated T of ``budget-pump`` (serial,
shared machine), with the same escape rates at the scenarios' placements
(``measure_energy_shakers.py --scenarios parallel_jaw,u_hanging,disc_on_three --trials 12``:
0 / 67 / 97 % at 1 / 1.5 / 3 × ``upper · (1 + δ₀)`` against 0 / 67 / 92 %).

Theory-free like every shaker: the constructors take scalars, :meth:`start` the world and the
generator, :meth:`wrench` the world and the time; the budget is the trial's own input
(:func:`cagesim.physics.trial.run_trial` hands it over through ``set_budget``). The rule reads
only the poses the part visits, the same on both sides of any boundary. Deterministic per seed.
"""

from __future__ import annotations

import math

import numpy as np
from pymunk._chipmunk_cffi import lib as _lib  # the calls pymunk's Body properties make (see _chipmunk.py)

from cagesim.physics.explore import Exploration, Exploring
from cagesim.physics.shakers_theory_free import SHAKERS, EnergyPumpShaker
from cagesim.physics.world import World

__all__ = ["FastPumpShaker", "SoftPumpShaker", "BudgetPumpShaker", "SoftBudgetPumpShaker", "BUDGET_EXPLORATION", "DEFAULT_ENERGY_SHAKER"]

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


class SoftPumpShaker(FastPumpShaker):
    """:class:`FastPumpShaker` whose wrench is scaled down so that one substep of its work cannot
    lift the mechanical energy past the budget: it spends the budget *up to* the budget, not past it.

    The trial's :class:`~cagesim.physics.budget.BudgetGate` cuts the wrench only once ``E_mech ≥
    E_inject``, so the substep before the cut may carry a full-scale wrench past the budget — at a
    small budget a large share of it (measured on four_disc_L, a placement whose lowest level is
    0.017 per unit mass: ``budget-pump`` trials reached ``max_energy`` up to 1.11 × the budget in
    16 trials, the campaign's measured δ 0.19 over 32). Here, before every
    substep, with the state the pump reads (``v``, ``ω``, ``E_mech``), the work the wrench
    ``(f, τ)`` does per unit mass in one substep ``h`` is bounded by ``k a + k² b`` for the wrench
    scaled by ``k``: ``a = h (f·v + τ ω) / m``, ``b = ½ h² (|f|²/m² + τ²/(I m))`` (the velocity
    change ``f h / m``, ``τ h / I``; the field's work is conserved in ``E_mech``). When it could pass
    the room ``E_inject − E_mech``, ``k ∈ [0, 1]`` is the root of ``k a + k² b = room`` (zero when there
    is no room). Far below the budget (room above the largest one-substep work at the speed caps) the
    wrench is the pump's, untouched.

    Theory-free as the pump: it reads the budget (the trial's input), the world's settings and the
    body's state. Deterministic per seed (the pump's draws, unchanged).
    """

    name = "soft-pump"

    def start(self, world: World, rng: np.random.Generator) -> None:
        super().start(world, rng)
        s = world.settings
        m, inertia = float(s.mass), float(s.moment)
        h = float(s.dt) / int(s.substeps)
        self._h_m = h / m  # work per unit mass in one substep: h (f·v + τ ω) / m
        self._b_f, self._b_t = 0.5 * h * h / (m * m), 0.5 * h * h / (inertia * m)
        # the largest one-substep work (per unit mass) at full scale and the speed caps: far below the budget, no scaling
        self._far = h * (self._F * float(s.max_speed) + self._G * float(s.max_angular_speed)) / m + self._b_f * self._F ** 2 + self._b_t * self._G ** 2
        self._last = (0.0, 0.0, 0.0, 0.0, 0.0)

    def _state(self, world: World) -> tuple[float, float, float, float, float]:
        """The pump's state read (through Chipmunk), kept for the scaling in :meth:`wrench`."""
        st = self._last = super()._state(world)
        return st

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        w = super().wrench(world, t)
        budget = self.budget
        if budget is None:
            return w
        vx, vy, om, x, y = self._last  # read by the pump's decision just now
        room = budget - (0.5 * (vx * vx + vy * vy) + 0.5 * self._j_m * om * om - (self._ax * (x - self._x0) + self._ay * (y - self._y0)))
        if room >= self._far:
            return w
        fx, fy, tq = w
        a = self._h_m * (fx * vx + fy * vy + tq * om)
        b = self._b_f * (fx * fx + fy * fy) + self._b_t * tq * tq
        if a + b <= room:
            return w
        if room <= 0.0 or b <= 0.0:
            return (0.0, 0.0, 0.0)
        k = (math.sqrt(a * a + 4.0 * b * room) - a) / (2.0 * b)
        k = 0.0 if k < 0.0 else (1.0 if k > 1.0 else k)
        return (k * fx, k * fy, k * tq)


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


def SoftBudgetPumpShaker(
    cell: float = BUDGET_EXPLORATION.cell, patience: float = BUDGET_EXPLORATION.patience,
    min_fraction: float = BUDGET_EXPLORATION.min_fraction, extend: float = BUDGET_EXPLORATION.extend,
    fill: float = 0.9, force_scale: float = 4.0, torque_scale: float = 4.0,
) -> Exploring:
    """:func:`BudgetPumpShaker` with :class:`SoftPumpShaker` in place of :class:`FastPumpShaker`
    (registry name ``soft-budget-pump``): the same rule and parameters, no substep of shaker work past
    the budget."""
    pump = SoftPumpShaker(force_scale=force_scale, torque_scale=torque_scale, fill=fill)
    return Exploring(pump, Exploration(cell=cell, patience=patience, min_fraction=min_fraction, extend=extend), name="soft-budget-pump")


SHAKERS[DEFAULT_ENERGY_SHAKER] = BudgetPumpShaker
SHAKERS["soft-budget-pump"] = SoftBudgetPumpShaker
