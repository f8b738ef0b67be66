"""Shakers that follow narrow passages: novelty directions bent along the current contacts.

Four registry entries (:data:`cagesim.physics.shakers_theory_free.SHAKERS`):

``novelty-turn`` (:class:`TurnNoveltyShaker`)
    Novelty's search with the cells of ``θ`` taken modulo a turn.
``explore-turn`` (:func:`ExploringTurnShaker`)
    It, under the adaptive trial length with ``θ`` modulo a turn, restarts from the frontier of
    the visited cells after a stall, and a cap of 8 ``max_time`` (:mod:`cagesim.physics.explore`).
``passage`` (:class:`PassageShaker`)
    Novelty-turn's search with its directions projected along the contacts (below).
``explore-passage`` (:func:`ExploringPassageShaker`)
    It, under ``explore-turn``'s rule.

In a non-convex cage (a letter hooked on a robot inside its bowl) the way out is a narrow
corridor of configuration space: the part must slide along its contacts and turn about them,
and a push in a random direction mostly presses it into a robot, where the frictionless contact
cancels the push. :class:`PassageShaker` reads the contacts from the physics state and spends its
wrench on the motions the contacts allow.

Contacts. At every decision (every ``period`` T) the shaker queries the part's shapes at every
robot centre (pymunk's ``point_query``: the closest point ``p`` of the part and the outward unit
normal ``g`` there, pointing to the robot). A robot at distance ``< r + contact · D`` from the part
is a *contact*. In the generalized velocity ``u = (vx, vy, R ω)`` (``R`` the circumradius, so a
unit of each component moves a point at most as far), the part approaches contact ``i`` at the
rate ``J_i · u`` with ``J_i = (g_x, g_y, ((p − c) × g) / R)`` (``c`` the centroid).

Candidates. ``candidates`` random unit directions of ``u`` (as :class:`NoveltyShaker` draws them),
each *projected* onto the motions that do not approach any contact (``J_i · u ≤ 0``: a few
Gauss–Seidel passes over the violated rows), plus, for every contact, the two *twists* about its
contact point (``v = ω × (c − p)``: the point stays put, the part turns about it). Every candidate
is scored like :class:`NoveltyShaker`'s (visits of the cell ``lookahead`` cells ahead, fewest
first; ties by a random order), and the best is pushed at full scale for the period: force
``F · (u_x, u_y)``, torque ``Γ · u_θ`` with the direction scaled so that its largest component is 1,
plus a light press ``press · F`` towards the contacts (the mean of their normals) that keeps the
part sliding along them instead of drifting off into the open.

Theory-free: the shaker reads the world (robots, radius, part) at :meth:`start` and the physics
state (pose, contacts) at :meth:`wrench`; no prediction reaches it. Deterministic per seed: the
generator's draws come in a fixed order and the contacts are a function of the trajectory, the
same on every stepper (the queries read the same doubles).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cagesim.physics.explore import Exploration, Exploring
from cagesim.physics.shakers_theory_free import SHAKERS, NoveltyShaker
from cagesim.physics.world import World

__all__ = ["TurnNoveltyShaker", "PassageShaker", "ExploringPassageShaker", "ExploringTurnShaker", "contacts"]


def contacts(world: World, reach: float) -> list[tuple[float, float, float, float]]:
    """The robots within ``reach`` of the part now: ``(px, py, gx, gy)`` per contact.

    ``(px, py)`` is the closest point of the part to the robot's centre, ``(gx, gy)`` the unit
    outward normal there (pointing to the robot). ``reach`` is the largest distance from a robot's
    centre to the part that counts (scenario length units, e.g. ``r + 0.02 D``).
    """
    out = []
    shapes = world.shapes
    for q in world._robot_list:
        best = None
        for s in shapes:
            info = s.point_query(q)
            if best is None or info.distance < best.distance:
                best = info
        if best is not None and best.distance < reach:
            p, g = best.point, best.gradient
            out.append((float(p.x), float(p.y), float(g.x), float(g.y)))
    return out


def _check(name: str, v: float, positive: bool = False) -> float:
    v = float(v)
    if not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise ValueError(f"{name} should be a finite number {'>' if positive else '>='} 0, got {v}")
    return v


class TurnNoveltyShaker(NoveltyShaker):
    """:class:`~cagesim.physics.shakers_theory_free.NoveltyShaker`'s search with its cells of ``θ``
    taken modulo a turn: a pose and the same pose one turn later are the same configuration, so a
    part that spins round is steered to what it has not seen instead of spinning on.

    Every ``period`` T the shaker records the current cell (side ``cell · D`` in ``(x, y, R·θ)``,
    ``R·θ`` modulo ``2π R``), scores ``candidates`` random unit directions of ``(x, y, R·θ)`` by the
    visit count of the cell ``lookahead`` cells ahead (fewest first; ties by a random order), and
    pushes along the best one at full force and torque for the next period (novelty's rule, draw
    for draw; for ``0 ≤ θ < 2π`` the cells are novelty's).

    Parameters
    ----------
    force_scale, torque_scale : float
        Force ``F = force_scale · m · max_speed / T``, torque ``Γ = torque_scale · I ·
        max_angular_speed / T`` (default 4, as every shaker).
    period : float
        Decision period in T (default 0.3).
    cell : float
        Cell size as a fraction of D (default 0.04).
    candidates : int
        Directions scored per decision (default 8).
    lookahead : float
        Cells ahead at which a direction is scored (default 1.5).
    """

    name = "novelty-turn"

    def start(self, world: World, rng: np.random.Generator) -> None:
        super().start(world, rng)
        self._turn = 2.0 * math.pi * self._R  # R · 2π: the cells' θ axis wraps there

    def restart(self, world: World, t: float) -> None:
        """After a restart from a visited pose (:mod:`cagesim.physics.explore`): decide afresh now."""
        self._end = -math.inf

    def _key(self, x: float, y: float, rt: float) -> tuple[int, int, int]:
        h = self._h
        return (math.floor(x / h), math.floor(y / h), math.floor((rt % self._turn) / h))


class PassageShaker(TurnNoveltyShaker):
    """Novelty's search (θ cells modulo a turn, :class:`TurnNoveltyShaker`) with its directions
    projected along the contacts (module docstring).

    Parameters
    ----------
    force_scale, torque_scale, period, cell, candidates, lookahead
        As :class:`TurnNoveltyShaker` (defaults 4, 4, 0.3 T, 0.04 D, 8, 1.5).
    contact : float
        A robot closer to the part than ``r + contact · D`` is a contact (default 0.02).
    press : float
        Force towards the contacts, fraction of F (default 0.2).
    twists : bool
        Score the twists about every contact point too (default True).
    """

    name = "passage"

    def __init__(
        self, force_scale: float = 4.0, torque_scale: float = 4.0, period: float = 0.3, cell: float = 0.04, candidates: int = 8,
        lookahead: float = 1.5, contact: float = 0.02, press: float = 0.2, twists: bool = True,
    ) -> None:
        super().__init__(force_scale, torque_scale, period, cell, candidates, lookahead)
        self.contact = _check("contact", contact, positive=True)
        self.press = _check("press", press)
        if self.press > 1:
            raise ValueError(f"press should be in [0, 1], got {press}")
        self.twists = bool(twists)

    def params(self) -> dict[str, Any]:
        """Constructor parameters (for logs)."""
        return {**super().params(), "kind": self.name, "contact": self.contact, "press": self.press, "twists": self.twists}

    def start(self, world: World, rng: np.random.Generator) -> None:
        super().start(world, rng)
        self._reach = float(world.radius) + self.contact * float(world.settings.diameter)
        #: contacts seen at each decision (counts; tests and benchmarks read them)
        self.contact_decisions = 0

    def _directions(self, world: World, d: np.ndarray, x: float, y: float) -> tuple[np.ndarray, tuple[float, float]]:
        """The candidate directions (rows of ``u``) and the press direction for the contacts now."""
        found = contacts(world, self._reach)
        if not found:
            return d, (0.0, 0.0)
        self.contact_decisions += 1
        R = self._R
        rows = np.array([(gx, gy, ((px - x) * gy - (py - y) * gx) / R) for px, py, gx, gy in found])
        norms2 = np.maximum(np.einsum("ij,ij->i", rows, rows), 1e-24)
        u = d.copy()
        for _ in range(3):  # Gauss–Seidel passes: remove the approach along every violated row
            for i in range(len(rows)):
                a = u @ rows[i]
                pos = a > 0.0
                if pos.any():
                    u[pos] -= np.outer(a[pos] / norms2[i], rows[i])
        out = [u]
        if self.twists:
            tw = []
            for px, py, _, _ in found:
                # turn at unit rate about (px, py): v = ω × (c − p) = ω (−(y − py), x − px); u_θ = R ω
                vx, vy = -(y - py) / R, (x - px) / R
                tw += [(vx, vy, 1.0), (-vx, -vy, -1.0)]
            out.append(np.array(tw))
        gx = sum(c[2] for c in found) / len(found)
        gy = sum(c[3] for c in found) / len(found)
        gn = math.hypot(gx, gy)
        press = (gx / gn, gy / gn) if gn > 1e-9 else (0.0, 0.0)
        return np.vstack(out), press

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
        cand, press = self._directions(world, d, x, y)
        n = np.linalg.norm(cand, axis=1)
        order = rng.random(len(cand))
        step = self.lookahead * self._h
        best, best_score = -1, (math.inf, math.inf)
        for k in range(len(cand)):
            if n[k] < 1e-6:  # projected to nothing: every motion along it approaches a contact
                continue
            dk = cand[k] / n[k]
            score = (self._visits.get(self._key(x + step * dk[0], y + step * dk[1], rt + step * dk[2]), 0), float(order[k]))
            if score < best_score:
                best, best_score = k, score
        if best < 0:  # jammed: push along a raw random direction (the contacts decide)
            u = d[0]
        else:
            u = cand[best] / max(float(np.max(np.abs(cand[best]))), 1e-12)
        # the press pushes the part towards its contacts (g points from the part to the robot)
        fx = self._F * (float(u[0]) + self.press * press[0])
        fy = self._F * (float(u[1]) + self.press * press[1])
        tq = self._G * max(-1.0, min(1.0, float(u[2])))
        return self._hold(self._start_of_next(t), self.period, (fx, fy, tq), t)


def ExploringPassageShaker(cell: float = 0.05, patience: float = 1.0, min_fraction: float = 1.0, extend: float = 8.0, restarts: int = 6) -> Exploring:
    """:class:`PassageShaker` with :func:`ExploringTurnShaker`'s rule: the adaptive trial length
    with ``θ`` cells modulo a turn, ``restarts`` from the frontier, a cap at ``extend · max_time``.

    Measured on the captured tasks of ``letter_g_caged`` (24 samples, 2 seeds per escape with a
    verified path): 27/32 escapes found (``explore-turn``: 24/32; ``explore``: 16/32; PassageShaker
    under ``explore``'s rule: 18/32), 16 T per escaping trial. Over the ten scenes of
    ``bench_cage_validate.py --samples 16``: 118/122 (``letter_g_caged`` 7/11) at 1.27 s of CPU per
    campaign sample — no better than ``explore-turn`` there, and dearer (the contact queries)."""
    rule = Exploration(cell=cell, patience=patience, min_fraction=min_fraction, extend=extend, restarts=restarts, wrap=True)
    return Exploring(PassageShaker(), rule, name="explore-passage")


def ExploringTurnShaker(cell: float = 0.05, patience: float = 1.0, min_fraction: float = 1.0, extend: float = 8.0, restarts: int = 6) -> Exploring:
    """:class:`TurnNoveltyShaker` with the adaptive trial length, its cells of ``θ`` modulo a turn
    too (:class:`~cagesim.physics.explore.Exploration` ``wrap``), and ``restarts`` from the
    frontier of the visited cells.

    Defaults measured on the captured tasks of the shipped non-convex scenes (24 samples, 2 seeds
    per escape): on ``letter_g_caged`` it found 24/32 escapes with a verified path against 16/32
    for ``explore`` (and 36/36 against 31/36 on ``letter_c_caged``); a captured sample's trial
    lasted 21 T on ``letter_g_caged`` (``explore``: 10 T, ``novelty``: the fixed 4 T).
    ``benchmarks/bench_cage_validate.py --samples 16 --workers 1`` over ten shipped non-convex
    scenes: 119/122 escapes with a verified path found (``explore`` 116/122, ``novelty`` 80/122),
    ``letter_g_caged`` 8/11 (7/11, 1/11), at 1.04 s of CPU per campaign sample (1.13 s, 0.83 s)."""
    rule = Exploration(cell=cell, patience=patience, min_fraction=min_fraction, extend=extend, restarts=restarts, wrap=True)
    return Exploring(TurnNoveltyShaker(), rule, name="explore-turn")


SHAKERS.update(
    {
        "novelty-turn": TurnNoveltyShaker,
        "explore-turn": ExploringTurnShaker,
        "passage": PassageShaker,
        "explore-passage": ExploringPassageShaker,
    }
)
