"""Theory-free shakers that look for escapes near the boundary of a capture region.

:class:`~cagesim.physics.shakers.RandomWrenchShaker` draws short pulses
(0.05–0.5 T) in uniform directions with independent torques: it rarely keeps a
consistent torque while pressing the part against two robots, and that is what a
rotation escape needs (Erickson et al.: the canonical motion rotates the part
while it keeps contact with ``a`` and ``b``). The shakers here keep a wrench long
enough for the part to follow the constrained gradient flow it induces along
its contacts, so narrow corridors of the free configuration space get explored.

They are *theory-free*: like the baseline they receive only the world (polygon,
robot centres, radius, physics settings) at :meth:`start` and the physics state
(``world.pose()``, ``world.body``) at :meth:`wrench`. No analytic verdict, capture
region, margin or escape certificate reaches them (their constructors take
scalars only; a test checks the signatures and the imports of this module).

Scales. As for the baseline, forces are ``F = force_scale · m · max_speed / T``
and torques ``Γ = torque_scale · I · max_angular_speed / T`` (``max_speed = D / T``,
``max_angular_speed = max_speed / R``), so the shaking is the same for a part of
any size and density; durations are in time units ``T``.

Determinism. All randomness comes from the generator passed to :meth:`start`
(drawn in a fixed order that depends on nothing but the trial's own state), so the
same world, parameters and seed give the same wrench sequence on every backend.
A shaker holds its wrench as one tuple object between changes (the trial loop
then skips re-unpacking it).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pymunk._chipmunk_cffi import lib as _lib  # the calls pymunk's Body properties make (see _chipmunk.py)

from cagesim.physics.explore import Exploration, Exploring
from cagesim.physics.shakers import Pulse, RandomWrenchShaker
from cagesim.physics.world import World

__all__ = [
    "DEFAULT_SHAKER",
    "SHAKERS",
    "STRONGEST_SHAKER",
    "MixedShaker",
    "EnergyPumpShaker",
    "CreepShaker",
    "ExploringNoveltyShaker",
    "ExploringPumpShaker",
    "NoveltyShaker",
    "SweepShaker",
    "OrnsteinUhlenbeckShaker",
    "PressTwistShaker",
    "TwistShaker",
    "make_shaker",
]


def _check(name: str, v: float, positive: bool = False) -> float:
    v = float(v)
    if not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise ValueError(f"{name} should be a finite number {'>' if positive else '>='} 0, got {v}")
    return v


class _Scaled:
    """Shared state: scales from the world, the generator, and the pulse history."""

    force_scale: float
    torque_scale: float

    def _begin(self, world: World, rng: np.random.Generator) -> None:
        s = world.settings
        self._rng = rng
        self._F = self.force_scale * s.mass * s.max_speed
        self._G = self.torque_scale * s.moment * s.max_angular_speed
        self._end = -math.inf
        self._current: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.pulses: list[Pulse] = []

    def _hold(self, start: float, duration: float, wrench: tuple[float, float, float], t: float) -> tuple[float, float, float]:
        self._end = start + duration
        while self._end <= t:  # pragma: no cover - only if a caller skips ahead in time
            self._end += duration
        self._current = wrench
        self.pulses.append(Pulse(start, self._end, *wrench))
        return wrench

    def _start_of_next(self, t: float) -> float:
        return t if self._end == -math.inf else self._end

    def _need_rng(self) -> np.random.Generator:
        rng = getattr(self, "_rng", None)
        if rng is None:
            raise RuntimeError(f"{type(self).__name__}.wrench called before start()")
        return rng


class OrnsteinUhlenbeckShaker(_Scaled):
    """Coloured-noise wrenches: an Ornstein–Uhlenbeck process with a long correlation time.

    The wrench ``(F·u₁, F·u₂, Γ·u₃)`` follows a stationary OU process ``u`` with
    correlation time ``correlation`` (T), sampled every ``update`` T (held
    constant in between): ``u ← a·u + sqrt(1 − a²)·σ·ξ``, ``a = exp(−update /
    correlation)``, ``ξ`` standard normal, ``σ = (1/√2, 1/√2, 1/√3)`` so that
    ``E|f|² = F²`` and the torque's standard deviation is ``Γ/√3`` (the baseline's
    uniform torque). A long correlation time keeps force and torque consistent
    for about ``correlation`` T, then lets them wander to new combinations.

    Parameters
    ----------
    force_scale, torque_scale : float
        As :class:`~cagesim.physics.shakers.RandomWrenchShaker` (default 4).
    correlation : float
        Correlation time in T (default 0.3).
    update : float
        Sampling period in T (default 0.02).
    """

    name = "ou"

    def __init__(self, force_scale: float = 4.0, torque_scale: float = 4.0, correlation: float = 0.3, update: float = 0.02) -> None:
        self.force_scale = _check("force_scale", force_scale)
        self.torque_scale = _check("torque_scale", torque_scale)
        self.correlation = _check("correlation", correlation, positive=True)
        self.update = _check("update", update, positive=True)
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {"kind": self.name, "force_scale": self.force_scale, "torque_scale": self.torque_scale, "correlation": self.correlation, "update": self.update}

    def start(self, world: World, rng: np.random.Generator) -> None:
        self._begin(world, rng)
        self._a = math.exp(-self.update / self.correlation)
        self._b = math.sqrt(1.0 - self._a * self._a)
        self._sigma = np.array([1.0 / math.sqrt(2.0), 1.0 / math.sqrt(2.0), 1.0 / math.sqrt(3.0)])
        self._u = rng.standard_normal(3) * self._sigma  # stationary start
        self._block: np.ndarray = np.zeros((0, 3))
        self._k = 0

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t < self._end:
            return self._current
        rng = self._need_rng()
        if self._k >= len(self._block):
            self._block = rng.standard_normal((256, 3)) * self._sigma
            self._k = 0
        u = self._u = self._a * self._u + self._b * self._block[self._k]
        self._k += 1
        return self._hold(self._start_of_next(t), self.update, (self._F * float(u[0]), self._F * float(u[1]), self._G * float(u[2])), t)


class PressTwistShaker(_Scaled):
    """Press-and-twist episodes: a light constant force pressing the part against two robots while a strong torque turns it.

    The canonical motions of a capture problem rotate the part while it keeps
    contact with two robots (Erickson et al.); a light force pressing towards the
    two robots plus a strong torque makes the frictionless part do exactly that,
    sliding along both contacts (measured: turns of several radians), and when the
    rotation opens a gap the same world-fixed force carries the part through it.
    Which two robots and which sense of rotation matter, and nothing in the world
    says which (that would be theory), so the shaker *cycles* through every
    (robot pair, sense) combination in a seeded random order, one per episode
    (duration uniform in ``[min_duration, max_duration]`` T), then reshuffles.

    At an episode's start the force direction is computed from the physics state:
    the sum of the unit vectors from the closest point of the part to the two
    robots' centres, rotated by a uniform jitter in ``±jitter`` rad; its level is
    uniform in ``[force_low, force_high]·F``, the torque's in ``[torque_low,
    torque_high]·Γ``. Both are then held constant in the world frame.

    Parameters
    ----------
    force_scale, torque_scale : float
        Default 4 (as the baseline).
    min_duration, max_duration : float
        Episode duration range in T (default 0.8–1.2).
    force_low, force_high : float
        Force level range, fraction of F (default 0.2–0.45).
    torque_low, torque_high : float
        Torque level range, fraction of Γ (default 0.7–1).
    jitter : float
        Half-width of the uniform rotation of the pressing direction, radians (default 0.2).
    """

    name = "press-twist"

    def __init__(
        self,
        force_scale: float = 4.0,
        torque_scale: float = 4.0,
        min_duration: float = 0.8,
        max_duration: float = 1.2,
        force_low: float = 0.2,
        force_high: float = 0.45,
        torque_low: float = 0.7,
        torque_high: float = 1.0,
        jitter: float = 0.2,
    ) -> None:
        self.force_scale = _check("force_scale", force_scale)
        self.torque_scale = _check("torque_scale", torque_scale)
        if not (0 < min_duration <= max_duration and math.isfinite(max_duration)):
            raise ValueError(f"need 0 < min_duration <= max_duration, got {min_duration}, {max_duration}")
        self.min_duration, self.max_duration = float(min_duration), float(max_duration)
        for lo, hi, what in ((force_low, force_high, "force"), (torque_low, torque_high, "torque")):
            if not (0 <= lo <= hi and math.isfinite(hi)):
                raise ValueError(f"need 0 <= {what}_low <= {what}_high, got {lo}, {hi}")
        self.force_low, self.force_high = float(force_low), float(force_high)
        self.torque_low, self.torque_high = float(torque_low), float(torque_high)
        self.jitter = _check("jitter", jitter)
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {
            "kind": self.name,
            "force_scale": self.force_scale,
            "torque_scale": self.torque_scale,
            "min_duration": self.min_duration,
            "max_duration": self.max_duration,
            "force_low": self.force_low,
            "force_high": self.force_high,
            "torque_low": self.torque_low,
            "torque_high": self.torque_high,
            "jitter": self.jitter,
        }

    def start(self, world: World, rng: np.random.Generator) -> None:
        self._begin(world, rng)
        self._robots: list[tuple[float, float]] = [(float(p[0]), float(p[1])) for p in world._robot_list]
        n = len(self._robots)
        groups: list[tuple[int, ...]] = [(i, j) for i in range(n) for j in range(i + 1, n)] or [(i,) for i in range(n)]
        self._combos = [(g, sense) for g in groups for sense in (1.0, -1.0)] or [((), 1.0), ((), -1.0)]
        self._order: list[int] = []

    def _press_direction(self, world: World, chosen: tuple[int, ...]) -> tuple[float, float] | None:
        sx = sy = 0.0
        for i in chosen:
            p = self._robots[i]
            q = min((sh.point_query((float(p[0]), float(p[1]))) for sh in world.shapes), key=lambda info: info.distance)
            dx, dy = p[0] - float(q.point.x), p[1] - float(q.point.y)
            if q.distance < 0:  # centre inside the part (cannot happen with r > 0): the closest point is behind it
                dx, dy = -dx, -dy
            n = math.hypot(dx, dy)
            if n > 0:
                sx += dx / n
                sy += dy / n
        n = math.hypot(sx, sy)
        return (sx / n, sy / n) if n > 1e-9 else None

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t < self._end:
            return self._current
        rng = self._need_rng()
        if not self._order:
            self._order = [int(k) for k in rng.permutation(len(self._combos))]
        group, sense = self._combos[self._order.pop(0)]
        u = rng.random(4)  # fixed draw order: jitter/direction, force level, torque level, duration
        direction = self._press_direction(world, group) if group else None
        if direction is None:
            phi = 2.0 * math.pi * float(u[0])
        else:
            phi = math.atan2(direction[1], direction[0]) + self.jitter * (2.0 * float(u[0]) - 1.0)
        mag = self._F * (self.force_low + (self.force_high - self.force_low) * float(u[1]))
        torque = sense * self._G * (self.torque_low + (self.torque_high - self.torque_low) * float(u[2]))
        duration = self.min_duration + (self.max_duration - self.min_duration) * float(u[3])
        return self._hold(self._start_of_next(t), duration, (mag * math.cos(phi), mag * math.sin(phi), torque), t)


class NoveltyShaker(_Scaled):
    """Steers towards the least-visited cells of ``(x, y, θ)`` seen so far in the trial.

    Every ``period`` T the shaker records the current cell (size ``cell · D`` in
    position, ``cell · D / R`` rad in orientation, so a cell's rotation moves a
    point as far as its translation), scores ``candidates`` random unit directions
    of ``(x, y, R·θ)`` by the visit count of the cell one ``lookahead`` step of
    ``cell · D`` ahead (fewest first; ties by a random order), and pushes along
    the best one at full force and torque for the next period.

    Parameters
    ----------
    force_scale, torque_scale : float
        Default 4.
    period : float
        Decision period in T (default 0.3).
    cell : float
        Cell size as a fraction of D (default 0.04).
    candidates : int
        Directions scored per decision (default 8).
    lookahead : float
        Cells ahead at which a direction is scored (default 1.5).
    """

    name = "novelty"

    def __init__(
        self,
        force_scale: float = 4.0,
        torque_scale: float = 4.0,
        period: float = 0.3,
        cell: float = 0.04,
        candidates: int = 8,
        lookahead: float = 1.5,
    ) -> None:
        self.force_scale = _check("force_scale", force_scale)
        self.torque_scale = _check("torque_scale", torque_scale)
        self.period = _check("period", period, positive=True)
        self.cell = _check("cell", cell, positive=True)
        if int(candidates) < 1:
            raise ValueError(f"candidates should be >= 1, got {candidates}")
        self.candidates = int(candidates)
        self.lookahead = _check("lookahead", lookahead, positive=True)
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {
            "kind": self.name,
            "force_scale": self.force_scale,
            "torque_scale": self.torque_scale,
            "period": self.period,
            "cell": self.cell,
            "candidates": self.candidates,
            "lookahead": self.lookahead,
        }

    def start(self, world: World, rng: np.random.Generator) -> None:
        self._begin(world, rng)
        self._h = self.cell * float(world.settings.diameter)
        self._R = float(world.circumradius)
        self._visits: dict[tuple[int, int, int], int] = {}

    def _key(self, x: float, y: float, rt: float) -> tuple[int, int, int]:
        h = self._h
        return (math.floor(x / h), math.floor(y / h), math.floor(rt / h))

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t < self._end:
            return self._current
        rng = self._need_rng()
        x, y, th = world.pose()
        rt = self._R * th
        key = self._key(x, y, rt)
        self._visits[key] = self._visits.get(key, 0) + 1
        d = rng.standard_normal((self.candidates, 3))
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
        order = rng.random(self.candidates)
        step = self.lookahead * self._h
        best, best_score = 0, (math.inf, math.inf)
        for k in range(self.candidates):
            score = (self._visits.get(self._key(x + step * d[k, 0], y + step * d[k, 1], rt + step * d[k, 2]), 0), float(order[k]))
            if score < best_score:
                best, best_score = k, score
        dx, dy, dr = (float(v) for v in d[best])
        n = math.hypot(dx, dy)
        w = (self._F * dx / max(n, 1e-12) * min(1.0, 2.0 * n), self._F * dy / max(n, 1e-12) * min(1.0, 2.0 * n), self._G * max(-1.0, min(1.0, 2.0 * dr)))
        return self._hold(self._start_of_next(t), self.period, w, t)


class SweepShaker(_Scaled):
    """Turn to a random orientation and hold it while random force pulses explore translations.

    Segments of duration uniform in ``[min_segment, max_segment]`` T each pick a
    target orientation ``θ* = θ + sweep·(2u − 1)`` (``θ`` read from the physics
    state at the segment's start). A PD loop on the orientation (natural frequency
    ``omega`` per T, critically damped, torque saturated at ``±Γ``, updated once per
    harness step) turns the part to ``θ*`` — sliding it along its contacts when a
    robot is in the way — and then holds it, while force pulses drawn as the
    baseline's (uniform direction, level ``[min_level, 1]·F``, durations
    ``[min_duration, max_duration]`` T) explore the translations at that
    orientation. Escapes that need a rotation into a narrow window of orientations
    followed by a translation through a maze at that orientation become a 2-D
    search instead of a 3-D random walk.

    Parameters
    ----------
    force_scale, torque_scale : float
        Default 4.
    sweep : float
        Half-width of the target offsets, radians (default 1.2).
    min_segment, max_segment : float
        Segment durations in T (default 0.6–1.5).
    min_duration, max_duration : float
        Force pulse durations in T (default 0.05–0.5).
    min_level : float
        Smallest force level, fraction of F (default 0.25).
    omega : float
        Natural frequency of the orientation loop, rad per T (default 20).
    """

    name = "sweep"

    def __init__(
        self,
        force_scale: float = 4.0,
        torque_scale: float = 4.0,
        sweep: float = 1.2,
        min_segment: float = 0.6,
        max_segment: float = 1.5,
        min_duration: float = 0.05,
        max_duration: float = 0.5,
        min_level: float = 0.25,
        omega: float = 20.0,
    ) -> None:
        self.force_scale = _check("force_scale", force_scale)
        self.torque_scale = _check("torque_scale", torque_scale)
        self.sweep = _check("sweep", sweep)
        for lo, hi, what in ((min_segment, max_segment, "segment"), (min_duration, max_duration, "duration")):
            if not (0 < lo <= hi and math.isfinite(hi)):
                raise ValueError(f"need 0 < min_{what} <= max_{what}, got {lo}, {hi}")
        self.min_segment, self.max_segment = float(min_segment), float(max_segment)
        self.min_duration, self.max_duration = float(min_duration), float(max_duration)
        self.min_level = _check("min_level", min_level)
        self.omega = _check("omega", omega, positive=True)
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {
            "kind": self.name,
            "force_scale": self.force_scale,
            "torque_scale": self.torque_scale,
            "sweep": self.sweep,
            "min_segment": self.min_segment,
            "max_segment": self.max_segment,
            "min_duration": self.min_duration,
            "max_duration": self.max_duration,
            "min_level": self.min_level,
            "omega": self.omega,
        }

    def start(self, world: World, rng: np.random.Generator) -> None:
        self._begin(world, rng)
        s = world.settings
        self._I = float(s.moment)
        self._kp = self.omega * self.omega
        self._kd = 2.0 * self.omega
        self._dt = float(s.dt)
        self._seg_end = -math.inf
        self._target = 0.0
        self._force = (0.0, 0.0)
        self._next_torque = -math.inf

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t < self._next_torque and t < self._end:
            return self._current
        rng = self._need_rng()
        body = world.body
        if t >= self._seg_end:
            u = rng.random(2)
            self._target = float(body.angle) + self.sweep * (2.0 * float(u[0]) - 1.0)
            start = t if self._seg_end == -math.inf else self._seg_end
            self._seg_end = start + self.min_segment + (self.max_segment - self.min_segment) * float(u[1])
        if t >= self._end:
            u = rng.random(3)
            phi = 2.0 * math.pi * float(u[0])
            mag = self._F * (self.min_level + (1.0 - self.min_level) * float(u[1]))
            self._force = (mag * math.cos(phi), mag * math.sin(phi))
            self._end = self._start_of_next(t) + self.min_duration + (self.max_duration - self.min_duration) * float(u[2])
            while self._end <= t:  # pragma: no cover
                self._end += self.max_duration
        tq = self._I * (self._kp * (self._target - float(body.angle)) - self._kd * float(body.angular_velocity))
        tq = max(-self._G, min(self._G, tq))
        self._next_torque = t + self._dt
        self._current = (self._force[0], self._force[1], tq)
        return self._current


class MixedShaker:
    """Alternates between shakers within one trial, segment by segment.

    Each segment (duration uniform in ``[min_segment, max_segment]`` T) hands
    the wrench to one member chosen with the given weights. Every member is
    started once at :meth:`start` with its own generator spawned from the
    trial's, so each keeps its state across segments and the whole sequence
    depends only on the seed.

    Parameters
    ----------
    members : sequence of (name, weight)
        Registry names (:data:`SHAKERS`, not ``"mixed"``) and positive weights.
    min_segment, max_segment : float
        Segment duration range in T (default 0.8–1.6).
    """

    name = "mixed"

    def __init__(self, members: Any = (("novelty", 1.0), ("ou", 1.0), ("twist", 1.0)), min_segment: float = 0.8, max_segment: float = 1.6) -> None:
        members = tuple((str(n), float(w)) for n, w in members)
        if not members or any(not (w > 0 and math.isfinite(w)) for _, w in members):
            raise ValueError(f"members should be (name, weight > 0) pairs, got {members}")
        if any(n == self.name or n not in SHAKERS for n, _ in members):
            raise ValueError(f"unknown or nested member in {members}; choose from {sorted(set(SHAKERS) - {self.name})}")
        if not (0 < min_segment <= max_segment and math.isfinite(max_segment)):
            raise ValueError(f"need 0 < min_segment <= max_segment, got {min_segment}, {max_segment}")
        self.members = members
        self.min_segment, self.max_segment = float(min_segment), float(max_segment)
        self._shakers = [SHAKERS[n]() for n, _ in members]
        w = np.array([w for _, w in members])
        self._cum = np.cumsum(w / w.sum())
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters and the members' (for logs)."""
        return {
            "kind": self.name,
            "members": [[n, w] for n, w in self.members],
            "min_segment": self.min_segment,
            "max_segment": self.max_segment,
            "member_params": [s.params() for s in self._shakers],
        }

    def start(self, world: World, rng: np.random.Generator) -> None:
        self._rng = rng
        children = rng.spawn(len(self._shakers))
        for s, child in zip(self._shakers, children):
            s.start(world, child)
        self._seg_end = -math.inf
        self._active = self._shakers[0]
        self.pulses = []

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t >= self._seg_end:
            u = self._rng.random(2)
            k = min(int(np.searchsorted(self._cum, float(u[0]), side="right")), len(self._shakers) - 1)
            self._active = self._shakers[k]
            start = t if self._seg_end == -math.inf else self._seg_end
            self._seg_end = start + self.min_segment + (self.max_segment - self.min_segment) * float(u[1])
            # the new member starts a fresh pulse now (its held pulse belonged to an earlier segment)
            self._active._end = -math.inf
        w = self._active.wrench(world, t)
        return w


class EnergyPumpShaker(_Scaled):
    """Spends the trial's energy budget and keeps the mechanical energy near it.

    Under an energy budget ``E`` (per unit mass; :func:`cagesim.physics.trial.run_trial` hands it
    over through :meth:`set_budget` before :meth:`start` — the trial's own input, not a
    prediction), before every substep the shaker reads the body's state and its mechanical
    energy ``E_mech = ½|v|² + ½ (I/m) ω² + U(c) − U(c₀)`` (``U(c) = −field · c``, the world's field):

    * ``E_mech < fill · E`` and the part moves (``|v| > slow``): it *pumps* — the force
      ``F · v / |v|`` along the current velocity, and the torque ``Γ · sign(ω)`` when the part
      turns (``|ω| R > slow``; else none) — which does positive work at the rate the scales allow,
      so inelastic contacts and damping cannot drain the part below the budget for long;
    * otherwise (full, or at rest): the baseline's random pulses (uniform direction, level in
      ``[min_level, 1] · F``, torque in ``[−1, 1] · Γ``, duration in
      ``[min_duration, max_duration]`` T), so the energy near the budget is spent in all
      directions of motion. A pulse is dropped when pumping resumes.

    The budget gate (:class:`~cagesim.physics.budget.BudgetGate`) still cuts the wrench at
    ``E_mech ≥ E`` and the clamp still holds: the shaker aims below the budget, it cannot exceed
    it. Without a budget (``set_budget`` not called, or None) it is the random pulses alone.
    ``slow = slow_fraction · max_speed``.

    Parameters
    ----------
    force_scale, torque_scale : float
        As :class:`~cagesim.physics.shakers.RandomWrenchShaker` (default 4).
    fill : float
        Fraction of the budget below which it pumps, in (0, 1] (default 0.9).
    slow_fraction : float
        Speed below which the part counts as at rest, fraction of ``max_speed`` (default 0.02).
    min_level, min_duration, max_duration : float
        The random pulses (defaults 0.5, 0.05 T, 0.5 T: the baseline's).
    """

    name = "pump"

    def __init__(
        self, force_scale: float = 4.0, torque_scale: float = 4.0, fill: float = 0.9, slow_fraction: float = 0.02,
        min_level: float = 0.5, min_duration: float = 0.05, max_duration: float = 0.5,
    ) -> None:
        self.force_scale = _check("force_scale", force_scale)
        self.torque_scale = _check("torque_scale", torque_scale)
        self.fill = _check("fill", fill, positive=True)
        if self.fill > 1:
            raise ValueError(f"fill should be in (0, 1], got {fill}")
        self.slow_fraction = _check("slow_fraction", slow_fraction)
        self.min_level = _check("min_level", min_level)
        self.min_duration = _check("min_duration", min_duration, positive=True)
        self.max_duration = _check("max_duration", max_duration, positive=True)
        if self.min_level > 1 or self.min_duration > self.max_duration:
            raise ValueError(f"need min_level <= 1 and min_duration <= max_duration, got {min_level}, {min_duration}, {max_duration}")
        self.budget: float | None = None
        self.pulses: list[Pulse] = []

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {
            "kind": self.name, "force_scale": self.force_scale, "torque_scale": self.torque_scale, "fill": self.fill,
            "slow_fraction": self.slow_fraction, "min_level": self.min_level, "min_duration": self.min_duration,
            "max_duration": self.max_duration,
        }

    def set_budget(self, budget: float | None) -> None:
        """The trial's energy budget ``E_inject`` per unit mass (None: no budget)."""
        self.budget = None if budget is None else _check("budget", budget)

    def start(self, world: World, rng: np.random.Generator) -> None:
        self._begin(world, rng)
        s = world.settings
        x, y = world.body.position
        self._x0, self._y0 = float(x), float(y)
        self._ax, self._ay = world.field
        self._j_m = float(s.moment) / float(s.mass)
        self._slow = self.slow_fraction * float(s.max_speed)
        self._R = float(world.circumradius)
        self._target = None if self.budget is None else self.fill * self.budget

    def _state(self, world: World) -> tuple[float, float, float, float, float]:
        """``(vx, vy, ω, x, y)`` of the part now (a subclass may read them faster)."""
        body = world.body
        vx, vy = body.velocity
        x, y = body.position
        return vx, vy, body.angular_velocity, x, y

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        target = self._target
        if target is not None:
            vx, vy, om, x, y = self._state(world)
            e = 0.5 * (vx * vx + vy * vy) + 0.5 * self._j_m * om * om - (self._ax * (x - self._x0) + self._ay * (y - self._y0))
            sp = math.hypot(vx, vy)
            if e < target and sp > self._slow:
                self._end = -math.inf  # a random pulse in progress is dropped
                k = self._F / sp
                tq = math.copysign(self._G, om) if abs(om) * self._R > self._slow else 0.0
                return (k * vx, k * vy, tq)
        if t < self._end:
            return self._current
        rng = self._need_rng()
        u = rng.random(4)
        ang = 2.0 * math.pi * float(u[0])
        level = self._F * (self.min_level + (1.0 - self.min_level) * float(u[1]))
        tq = self._G * (2.0 * float(u[2]) - 1.0)
        dur = self.min_duration + (self.max_duration - self.min_duration) * float(u[3])
        return self._hold(t, dur, (level * math.cos(ang), level * math.sin(ang), tq), t)


class CreepShaker(NoveltyShaker):
    """Novelty's directions followed at a slow, controlled speed, holding the part against the field.

    Every ``period`` T a direction of ``(x, y, R·θ)`` is chosen as :class:`NoveltyShaker` chooses
    it (towards the least-visited cells); in between, before every substep, a velocity loop drives
    the part along it at ``speed · max_speed`` (and ``speed · max_angular_speed`` in rotation, in
    proportion to the direction's components): force ``m · (−field + gain · (v* − v))``, torque
    ``I · gain · (ω* − ω)``, saturated at ``F`` and ``Γ``. The ``−m · field`` term holds the part
    against a constant field (:attr:`World.field`, a world input), so under an energy budget the
    shaker's work goes into potential energy at a low kinetic energy: the part *climbs* towards
    any configuration whose potential is below the budget, instead of spending the budget on speed
    (the gate then cuts a full-force push long before the part is anywhere). In a horizontal
    world it is a slow novelty search that slides along contacts without bouncing off them.

    Parameters
    ----------
    force_scale, torque_scale, period, cell, candidates, lookahead
        As :class:`NoveltyShaker`.
    speed : float
        Target speed, fraction of the speed caps (default 0.25).
    gain : float
        Velocity-loop gain, per T (default 20).
    """

    name = "creep"

    def __init__(
        self, force_scale: float = 4.0, torque_scale: float = 4.0, period: float = 0.3, cell: float = 0.04, candidates: int = 8,
        lookahead: float = 1.5, speed: float = 0.25, gain: float = 20.0,
    ) -> None:
        super().__init__(force_scale, torque_scale, period, cell, candidates, lookahead)
        self.speed = _check("speed", speed, positive=True)
        self.gain = _check("gain", gain, positive=True)

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {**super().params(), "kind": self.name, "speed": self.speed, "gain": self.gain}

    def start(self, world: World, rng: np.random.Generator) -> None:
        super().start(world, rng)
        s = world.settings
        self._m, self._I = float(s.mass), float(s.moment)
        self._hold_x, self._hold_y = -self._m * world.field[0], -self._m * world.field[1]
        self._vc, self._wc = self.speed * float(s.max_speed), self.speed * float(s.max_angular_speed)
        self._target = (0.0, 0.0, 0.0)
        bp = world.body._body
        get_vel, get_w = _lib.cpBodyGetVelocity, _lib.cpBodyGetAngularVelocity
        self._vel = lambda: (get_vel(bp), get_w(bp))

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        if t >= self._end:
            fx, fy, tq = super().wrench(world, t)  # novelty's decision: a direction at full scale
            self._target = (self._vc * fx / self._F if self._F else 0.0, self._vc * fy / self._F if self._F else 0.0,
                            self._wc * tq / self._G if self._G else 0.0)
        v, om = self._vel()
        vx, vy, wt = self._target
        k = self.gain
        fx = self._hold_x + self._m * k * (vx - v.x)
        fy = self._hold_y + self._m * k * (vy - v.y)
        n = math.hypot(fx, fy)
        if n > self._F:
            fx, fy = fx * self._F / n, fy * self._F / n
        tq = max(-self._G, min(self._G, self._I * k * (wt - om)))
        return (fx, fy, tq)


def TwistShaker() -> RandomWrenchShaker:
    """The baseline's random pulses with twice its torque scale (8): rotations get pushed harder."""
    return RandomWrenchShaker(torque_scale=8.0)


def ExploringNoveltyShaker(cell: float = 0.05, patience: float = 2.0, min_fraction: float = 1.0, extend: float = 4.0) -> Exploring:
    """:class:`NoveltyShaker` with an adaptive trial length (:class:`~cagesim.physics.explore.Exploration`
    with these parameters): the trial goes on past ``max_time`` while the part still enters new cells
    (no new cell for ``patience`` T ends it), for at most ``extend · max_time``.

    Defaults measured (``benchmarks/measure_shakers.py --per 60 --captured``, 6 T trials): at
    margin ≥ 1 % D it found 200/202 escapes against 182/202 for :class:`NoveltyShaker` at a fixed
    6 T, while a captured sample's trial lasted 11.0 T on average instead of 6 (1.66 × the CPU)."""
    return Exploring(NoveltyShaker(), Exploration(cell=cell, patience=patience, min_fraction=min_fraction, extend=extend), name="explore")


def ExploringPumpShaker(cell: float = 0.05, patience: float = 2.0, min_fraction: float = 1.0, extend: float = 4.0) -> Exploring:
    """:class:`EnergyPumpShaker` with the adaptive trial length of :func:`ExploringNoveltyShaker`."""
    return Exploring(EnergyPumpShaker(), Exploration(cell=cell, patience=patience, min_fraction=min_fraction, extend=extend), name="explore-pump")


#: Registry of shakers by name (``--shaker NAME``); each builds with its default, D- and r-scaled parameters.
SHAKERS: dict[str, Any] = {
    "random": RandomWrenchShaker,
    "twist": TwistShaker,
    "ou": OrnsteinUhlenbeckShaker,
    "press-twist": PressTwistShaker,
    "novelty": NoveltyShaker,
    "sweep": SweepShaker,
    "mixed": MixedShaker,
    "pump": EnergyPumpShaker,
    "explore": ExploringNoveltyShaker,
    "creep": CreepShaker,
    "explore-pump": ExploringPumpShaker,
}

#: The default shaker of ``validate`` and ``simulate`` (chosen by measured discovery, see README):
#: novelty with the adaptive trial length.
DEFAULT_SHAKER = "explore"
#: The shaker used for stress trials of captured samples near the boundary (the best measured).
STRONGEST_SHAKER = "explore"


def make_shaker(name: str) -> Any:
    """A new shaker by registry name (:data:`SHAKERS`).

    Raises
    ------
    ValueError
        An unknown name (the message lists the known ones).
    """
    try:
        return SHAKERS[name]()
    except KeyError:
        raise ValueError(f"unknown shaker {name!r}; choose from {', '.join(SHAKERS)}") from None

