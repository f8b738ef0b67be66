"""Energy-budgeted shaking: the shaker's work is cut once the part's mechanical energy reaches ``E_inject``.

:func:`cagesim.physics.trial.run_trial` with ``energy_budget=E_inject`` wraps the trial's shaker
in a :class:`BudgetGate` and clamps the velocities after every step (the trial module's
docstring, "Energy", states both and what they guarantee). Energies are per unit mass, as in
:func:`analytic.escape_energy`: with ``U(c) = −field · c``,

    E_mech = ½ |v|² + ½ (I/m) ω² + U(c) − U(c₀)

(``v``, ``ω``: the body's velocity and angular velocity; ``c``: its centroid, ``c₀`` at the
trial's start; ``field``: :attr:`cagesim.physics.world.World.field`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pymunk._chipmunk_cffi import lib as _lib  # the calls pymunk's Body properties make (see _chipmunk.py)

from cagesim.physics.world import World

__all__ = ["BudgetGate", "mechanical_energy"]

#: The wrench of a closed gate (one tuple object: the fast stepper skips re-unpacking it).
ZERO: tuple[float, float, float] = (0.0, 0.0, 0.0)


def mechanical_energy(world: World, start: tuple[float, float]) -> float:
    """``E_mech`` per unit mass of ``world``'s body now, relative to the centroid ``start`` (module docstring)."""
    body = world.body
    (vx, vy), w = body.velocity, body.angular_velocity
    (x, y) = body.position
    ax, ay = world.field
    j_m = float(world.settings.moment) / float(world.settings.mass)
    return 0.5 * (vx * vx + vy * vy) + 0.5 * j_m * w * w - (ax * (x - start[0]) + ay * (y - start[1]))


class BudgetGate:
    """A shaker wrapper: the wrapped shaker's wrench while ``E_mech < budget``, zero from there on.

    Checked before every substep (the harness asks for the wrench before each), from the body's
    state at that instant. The wrapped shaker is asked for its wrench every time, gate open or
    not, so its own time line (pulses drawn, controller clocks) is the same as without the gate.

    Parameters
    ----------
    shaker : Shaker
        Any shaker (``start(world, rng)``, ``wrench(world, t)``).
    budget : float
        ``E_inject`` per unit mass, ≥ 0.

    Attributes
    ----------
    closed : int
        Substeps at which the gate replaced the wrench by zero (since :meth:`start`).
    """

    def __init__(self, shaker: Any, budget: float) -> None:
        budget = float(budget)
        if not (math.isfinite(budget) and budget >= 0):
            raise ValueError(f"energy budget should be a finite number >= 0, got {budget}")
        self.shaker = shaker
        self.budget = budget
        self.closed = 0

    def params(self) -> dict[str, Any]:
        """The wrapped shaker's parameters with the budget (for logs)."""
        inner = self.shaker.params() if hasattr(self.shaker, "params") else {}
        return {**inner, "energy_budget": self.budget}

    def start(self, world: World, rng: np.random.Generator) -> None:
        """Start the wrapped shaker with ``rng``; remember the start centroid and the field."""
        self.shaker.start(world, rng)
        bp = world.body._body
        get_pos, get_vel, get_w = _lib.cpBodyGetPosition, _lib.cpBodyGetVelocity, _lib.cpBodyGetAngularVelocity
        # the state read through Chipmunk directly: the same doubles as body.position / .velocity /
        # .angular_velocity, without pymunk's Vec2d wrappers (read before every substep)
        self._state = lambda: (get_pos(bp), get_vel(bp), get_w(bp))
        x, y = world.body.position
        self._x0, self._y0 = float(x), float(y)
        self._ax, self._ay = world.field
        self._j_m = float(world.settings.moment) / float(world.settings.mass)
        self.closed = 0

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        w = self.shaker.wrench(world, t)
        p, v, om = self._state()
        vx, vy = v.x, v.y
        e = 0.5 * (vx * vx + vy * vy) + 0.5 * self._j_m * om * om - (self._ax * (p.x - self._x0) + self._ay * (p.y - self._y0))
        if e >= self.budget:
            self.closed += 1
            return ZERO
        return w
