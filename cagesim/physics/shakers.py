"""Shakers: what pushes the polygon around during a trial.

A shaker is any object with ``start(world, rng)`` (called once at the start of a
trial, after the world is reset) and ``wrench(world, t)`` returning the world-frame
``(fx, fy, torque)`` applied at the centroid during the physics substep that
starts at simulation time ``t``. The harness calls ``wrench`` before *every*
substep (pymunk clears forces after each step), so it must be cheap; a shaker may
read the state of the polygon (``world.body.velocity``, ``world.pose()``) to act as
a controller.

A shaker must be deterministic given the generator it is started with: all its
randomness comes from ``rng``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cagesim.physics.world import World

__all__ = ["Shaker", "RandomWrenchShaker", "Pulse"]


@runtime_checkable
class Shaker(Protocol):
    """The protocol every shaker implements."""

    def start(self, world: World, rng: np.random.Generator) -> None:
        """Prepare a trial (draw or reset internal state from ``rng``)."""

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        """``(fx, fy, torque)`` in the world frame, applied at the centroid, at time ``t``."""


@dataclass(frozen=True)
class Pulse:
    """One constant wrench held over ``[start, end)`` (time unit T)."""

    start: float
    end: float
    fx: float
    fy: float
    torque: float


class RandomWrenchShaker:
    """Seeded random wrench pulses.

    Each pulse draws a force direction uniformly on the circle, a force magnitude
    uniformly in ``[min_level, 1] · F``, a torque uniformly in ``[−1, 1] · Γ`` and a
    duration uniformly in ``[min_duration, max_duration]``; it is held constant
    (re-applied every substep) until the next pulse.

    The scales come from the world at :meth:`start`:
    ``F = force_scale · m · max_speed / T`` (reaches the speed cap in ``1/force_scale``
    time units when unopposed) and ``Γ = torque_scale · I · max_angular_speed / T``
    (likewise for rotation), with ``m``, ``I`` the polygon's mass and moment and
    ``max_speed = D / T`` by default, so the shaking is the same for a part of any
    size and density.

    Parameters
    ----------
    force_scale : float
        Force magnitude scale (default 4: the cap is reached in a quarter time unit).
    torque_scale : float
        Torque magnitude scale (default 4).
    min_duration, max_duration : float
        Pulse duration range in time units (default 0.05–0.5 T).
    min_level : float
        Smallest force magnitude as a fraction of ``F`` (default 0.25).
    """

    def __init__(
        self,
        force_scale: float = 4.0,
        torque_scale: float = 4.0,
        min_duration: float = 0.05,
        max_duration: float = 0.5,
        min_level: float = 0.25,
    ) -> None:
        for name, v in (("force_scale", force_scale), ("torque_scale", torque_scale), ("min_level", min_level)):
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} should be a finite number >= 0, got {v}")
        if not (0 < min_duration <= max_duration and math.isfinite(max_duration)):
            raise ValueError(f"need 0 < min_duration <= max_duration, got {min_duration}, {max_duration}")
        self.force_scale = float(force_scale)
        self.torque_scale = float(torque_scale)
        self.min_duration = float(min_duration)
        self.max_duration = float(max_duration)
        self.min_level = float(min_level)
        self._rng: np.random.Generator | None = None
        self._end = -math.inf
        self._current = (0.0, 0.0, 0.0)
        self._F = 0.0
        self._G = 0.0
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {
            "kind": "random_wrench",
            "force_scale": self.force_scale,
            "torque_scale": self.torque_scale,
            "min_duration": self.min_duration,
            "max_duration": self.max_duration,
            "min_level": self.min_level,
        }

    def start(self, world: World, rng: np.random.Generator) -> None:
        s = world.settings
        self._rng = rng
        self._F = self.force_scale * s.mass * s.max_speed
        self._G = self.torque_scale * s.moment * s.max_angular_speed
        self._end = -math.inf
        self._current = (0.0, 0.0, 0.0)
        self.pulses = []

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t < self._end:
            return self._current
        return self._next(t)

    def _next(self, t: float) -> tuple[float, float, float]:
        rng = self._rng
        if rng is None:
            raise RuntimeError("RandomWrenchShaker.wrench called before start()")
        u = rng.random(4)
        phi = 2.0 * math.pi * float(u[0])
        mag = self._F * (self.min_level + (1.0 - self.min_level) * float(u[1]))
        torque = self._G * (2.0 * float(u[2]) - 1.0)
        duration = self.min_duration + (self.max_duration - self.min_duration) * float(u[3])
        start = t if self._end == -math.inf else self._end
        self._end = start + duration
        while self._end <= t:  # pragma: no cover - only if a caller skips ahead in time
            self._end += duration
        self._current = (mag * math.cos(phi), mag * math.sin(phi), torque)
        self.pulses.append(Pulse(start, self._end, *self._current))
        return self._current
