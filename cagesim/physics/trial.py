"""One shaking trial: reset the world, shake, decide the outcome.

Every harness step (``settings.dt``) runs ``settings.substeps`` pymunk steps, each
preceded by the shaker's wrench, then checks, in this order:

1. the state is finite (else ``invalid``: ``non-finite state``);
2. no point of the polygon moved farther in the step than ``substeps ·
   penetration_bound`` (else ``invalid``: a contact could have been skipped —
   this is how an absurd time step is caught even when it tunnels cleanly);
3. the penetration of every robot disc, measured at the end of the step
   (:meth:`World.penetration`), plus the most it can have been larger in between
   (``slack = dt/2 · (max_speed + max_angular_speed · R)``: no point moves farther
   than that in half a step under the speed caps, and penetration depth changes
   no faster than the points move) stays within ``penetration_bound`` (else
   ``invalid``) — so the bound holds at every instant, not only at the samples
   (the neglected excess speed a shaker can build up within one step is
   ``a·dt``, about 2 % of the cap with the default shaker);
4. the speed caps (velocity rescaled, angular velocity clamped);
5. the escape test (:meth:`World.escaped`: a separating line between the hulls),
   skipped — provably without changing its answer — while the last test's "no" is
   still guaranteed: the centroid was inside the robots' hull (or too close to a
   robot) by a margin ``m`` and has since moved less than ``m``, or the hulls' gap
   was ``g`` below the threshold ``t`` and no point of the polygon has since moved
   ``t − g`` (the gap is 1-Lipschitz in the points' displacement).

Energy (a world with a ``field``, or a trial with an ``energy_budget``). Per unit mass, with
``U(c) = −field · c`` (:attr:`World.field`, the potential of :func:`analytic.escape_energy`), the
trial tracks the mechanical energy relative to the start,
``E_mech = ½|v|² + ½ (I/m) ω² + U(c) − U(c₀)``, read at the end of every step straight after the
physics (before the speed caps and the clamp below), and records its maximum
(:attr:`TrialResult.max_energy`) and that of ``U(c) − U(c₀)`` (:attr:`TrialResult.max_potential`).

The budget ``E_inject`` (per unit mass, same units as :attr:`analytic.EscapeEnergy.lower`) is
enforced twice (:mod:`cagesim.physics.budget`):

a. *the shaker's work is cut*: before every substep the shaker's wrench is replaced by zero
   while ``E_mech ≥ E_inject`` (:class:`~cagesim.physics.budget.BudgetGate`; the field and the
   contacts still act), so the shaker does work only from below the budget — at most one
   substep's worth past it;
b. *the clamp*: after every step (after the speed caps, step 4 below) the velocities are scaled
   by one factor so that ``½|v|² + ½ (I/m) ω² ≤ E_inject − (U(c) − U(c₀))`` (set to zero when the
   potential alone is at or above the budget); :attr:`TrialResult.budget_clamps` counts the steps.

Contacts (inelastic), damping and the speed caps only remove energy; what can still exceed
the budget is the one substep of shaker work before the gate sees it, the solver's position
correction (penetration push-out moves the body without adding velocity), and the sampling
of ``E_mech`` once per step — ``max_energy − E_inject`` measures it (the campaigns report it as δ).

Logged energy. With a logger that has an ``energy(t, kinetic, potential, budget)`` method
(:meth:`cagesim.logs.writer.LogWriter.energy`; it is optional), a trial that tracks energy also
hands it, after every logged :meth:`TrialLogger.step` (the initial state included), the energy
per unit mass of that step's end state — after the speed caps and the clamp, i.e. the state the
logged pose and ``kinetic_energy`` describe: ``kinetic = ½|v|² + ½ (I/m) ω²`` (the logged
``kinetic_energy`` over the mass), ``potential = U(c) − U(c₀)``, and the budget (None without
one). Trials without field and budget never call it, so their log records are unchanged.

A trial that runs to ``max_time`` without escaping is ``immobile`` when no point
of the polygon ever moved farther than ``immobile_bound`` and ``caged`` otherwise.

Adaptive length. With an :class:`~cagesim.physics.explore.Exploration` (the ``exploration``
argument, or the shaker's ``exploration`` attribute) the trial's end is decided by what the part
explores (:mod:`cagesim.physics.explore`): between ``min_fraction · max_time`` and
``extend · max_time`` it stops once no new cell of its pose grid was entered for ``patience`` T;
:attr:`TrialResult.explored_cells` counts the cells, :attr:`TrialResult.sim_time` the length.
With ``restarts`` a stall first puts the part back, at rest, at a visited pose (the frontier of
its cells) and lets the shaker go on from there (:attr:`TrialResult.restarts` counts them; the
logged trajectory jumps there, the motion checks start afresh from that pose).

Determinism: a trial depends only on the world's inputs, the shaker's parameters,
the seed and ``max_time``; the space is rebuilt at the start
(:meth:`World.reset`), so the same call gives a bit-identical
:class:`TrialResult` (``wall_time`` excepted: it is excluded from equality) and,
with a logger, identical log records — whichever :class:`~cagesim.physics._chipmunk.Stepper`
runs the substeps (Chipmunk through cffi, or pymunk's public API: the same doubles).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, fields
from enum import Enum
from typing import Any, Callable, Mapping, Protocol

import numpy as np

from cagesim.physics._chipmunk import DEFAULT_STEPPER, Stepper
from cagesim.physics.budget import BudgetGate
from cagesim.physics.explore import Exploration
from cagesim.physics.shakers import Shaker
from cagesim.physics.world import World

__all__ = ["Outcome", "TrialResult", "TrialLogger", "run_trial"]


class Outcome(str, Enum):
    """How a trial ended."""

    ESCAPED = "escaped"
    CAGED = "caged"
    IMMOBILE = "immobile"
    INVALID = "invalid"


@dataclass(frozen=True)
class TrialResult:
    """The outcome and measurements of one trial (lengths in scenario units, times in T).

    Attributes
    ----------
    outcome : Outcome
    escape_time : float or None
        Simulation time of the step at which the escape test first held.
    steps : int
        Harness steps simulated (each ``settings.substeps`` pymunk steps).
    sim_time : float
        ``steps · dt``.
    theta_min, theta_max : float
        Range of orientations visited, radians, relative to the initial θ = 0.
    max_displacement : float
        Largest distance of the centroid from its initial position.
    max_rotation : float
        Largest ``|θ|``.
    max_point_displacement : float
        Upper bound on the distance any point of the polygon moved from its initial
        place: ``max_displacement + 2 R sin(max_rotation / 2)`` (R: circumradius).
    max_penetration : float
        Largest penetration depth of a robot disc measured over all steps (≤ 0: never touched).
    seed : int
    trial_id : int
    invalid_reason : str or None
    final_pose : (x, y, θ)
    capped_steps : int
        Steps at which a speed cap was applied.
    energy_budget : float or None
        ``E_inject`` per unit mass when the trial ran under an energy budget, else None.
    max_energy : float or None
        Largest ``E_mech`` per unit mass over the steps (module docstring, "Energy"), measured
        before the speed caps and the clamp; None unless the world has a field or the trial a budget.
    max_potential : float or None
        Largest ``U(c) − U(c₀)`` per unit mass over the steps (likewise).
    budget_clamps : int or None
        Steps whose velocities the budget clamp scaled down (None without a budget).
    explored_cells : int or None
        Cells of the pose grid the part entered (:mod:`cagesim.physics.explore`; None unless
        the trial ran with an :class:`~cagesim.physics.explore.Exploration`).
    restarts : int or None
        Restarts from a visited pose (:mod:`cagesim.physics.explore`; None unless the trial's
        exploration allows restarts).
    wall_time : float or None
        Seconds of wall-clock time (not compared by ``==``; not stored in logs by default).
    """

    outcome: Outcome
    escape_time: float | None
    steps: int
    sim_time: float
    theta_min: float
    theta_max: float
    max_displacement: float
    max_rotation: float
    max_point_displacement: float
    max_penetration: float
    seed: int
    trial_id: int = 0
    invalid_reason: str | None = None
    final_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    capped_steps: int = 0
    energy_budget: float | None = None
    max_energy: float | None = None
    max_potential: float | None = None
    budget_clamps: int | None = None
    explored_cells: int | None = None
    restarts: int | None = None
    wall_time: float | None = field(default=None, compare=False)

    #: Fields left out of :meth:`to_dict` when None (trials without field or budget: the dict,
    #: and so the log records, are exactly those of the harness before energy tracking existed).
    ENERGY_FIELDS = ("energy_budget", "max_energy", "max_potential", "budget_clamps")
    #: Fields left out of :meth:`to_dict` when None, the energy fields and the exploration's.
    OPTIONAL_FIELDS = (*ENERGY_FIELDS, "explored_cells", "restarts")

    def to_dict(self, *, wall_time: bool = True) -> dict[str, Any]:
        """Plain JSON-ready dict (``outcome`` as its string value); ``wall_time=False`` drops it.

        The energy and exploration fields appear only when set (see :attr:`OPTIONAL_FIELDS`)."""
        d = asdict(self)
        d["outcome"] = self.outcome.value
        d["final_pose"] = list(self.final_pose)
        for k in self.OPTIONAL_FIELDS:
            if d[k] is None:
                del d[k]
        if not wall_time:
            d.pop("wall_time")
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "TrialResult":
        """Inverse of :meth:`to_dict`; unknown keys are ignored."""
        names = {f.name for f in fields(cls)}
        d = {k: v for k, v in data.items() if k in names}
        d["outcome"] = Outcome(d["outcome"])
        d["final_pose"] = tuple(float(v) for v in d.get("final_pose", (0.0, 0.0, 0.0)))
        return cls(**d)


class TrialLogger(Protocol):
    """What :func:`run_trial` calls on its ``logger`` (:class:`cagesim.logs.writer.LogWriter` implements it)."""

    def begin_trial(self, trial_id: int, seed: int, world: World, shaker: Any, info: Mapping[str, Any] | None) -> None: ...

    def step(
        self,
        t: float,
        pose: tuple[float, float, float],
        wrench: tuple[float, float, float],
        penetration: float,
        kinetic_energy: float,
    ) -> None: ...

    def end_trial(self, result: TrialResult) -> None: ...


def run_trial(
    world: World,
    shaker: Shaker,
    seed: int,
    max_time: float,
    logger: TrialLogger | None = None,
    trial_id: int = 0,
    log_every: int = 1,
    info: Mapping[str, Any] | None = None,
    *,
    stepper: type[Stepper] | None = None,
    energy_budget: float | None = None,
    exploration: Exploration | None = None,
) -> TrialResult:
    """Reset ``world``, shake it with ``shaker`` seeded by ``seed`` for up to ``max_time``.

    Parameters
    ----------
    world : World
    shaker : Shaker
        Started with ``numpy.random.default_rng(seed)``.
    seed : int
    max_time : float
        Simulation time limit (time units T); the trial runs ``ceil(max_time / dt)`` steps.
    logger : TrialLogger, optional
        Receives ``begin_trial``, a ``step`` every ``log_every`` steps (and the initial
        state), and ``end_trial``; under a field or a budget also ``energy`` after each
        ``step`` when it has that method (module docstring, "Logged energy").
    trial_id : int
        Recorded in the result and the log.
    log_every : int
        Decimation of logged steps; 0 logs only the trial's start and end records.
    info : mapping, optional
        Extra JSON-ready fields for the logged start record (e.g. ``c``, the prediction).
    stepper : Stepper class, optional
        What runs the substeps (:mod:`cagesim.physics._chipmunk`); default
        :data:`~cagesim.physics._chipmunk.DEFAULT_STEPPER` (Chipmunk through cffi), the
        reference is ``PymunkStepper`` (public API). Both give the same result and log records.
    energy_budget : float, optional
        ``E_inject`` per unit mass (≥ 0): the shaker may raise the mechanical energy
        ``E_mech`` (module docstring, "Energy") to it and no more — its wrench is gated
        (:class:`~cagesim.physics.budget.BudgetGate`) and the velocities clamped after every
        step. Recorded in the result and in the log's start record (``"energy_budget"``).
    exploration : Exploration, optional
        Adaptive length (:mod:`cagesim.physics.explore`): the trial runs from
        ``min_fraction · max_time`` to ``extend · max_time``, ending once the part has entered
        no new cell of its pose grid for ``patience`` T. Default: the shaker's ``exploration``
        attribute when it has one (:class:`~cagesim.physics.explore.Exploring`), else none
        (exactly ``max_time``).

    Returns
    -------
    TrialResult
    """
    if not (math.isfinite(max_time) and max_time > 0):
        raise ValueError(f"max_time should be a finite number > 0, got {max_time}")
    if log_every < 0:
        raise ValueError(f"log_every should be >= 0, got {log_every}")
    if energy_budget is not None:
        energy_budget = float(energy_budget)
        if not (math.isfinite(energy_budget) and energy_budget >= 0):
            raise ValueError(f"energy_budget should be a finite number >= 0, got {energy_budget}")
        info = {**(info or {}), "energy_budget": energy_budget}
    if exploration is None:
        exploration = getattr(shaker, "exploration", None)
    wall0 = time.perf_counter()
    world.reset()
    if hasattr(shaker, "set_budget"):  # a shaker that spends the budget is told it (None: no budget)
        shaker.set_budget(energy_budget)
    driver: Shaker = shaker if energy_budget is None else BudgetGate(shaker, energy_budget)
    driver.start(world, np.random.default_rng(seed))  # a gate starts the shaker it wraps with this generator
    physics = (stepper or DEFAULT_STEPPER)(world, driver)
    every = int(log_every) if logger is not None else 0
    run = _Run(world.pose(), physics.penetration())
    run.budget = energy_budget
    log_energy = _energy_logger(world, logger if every else None, energy_budget)
    if logger is not None:
        logger.begin_trial(trial_id, seed, world, shaker, info)
        if every:
            logger.step(0.0, run.start, (0.0, 0.0, 0.0), run.max_pen, 0.0)
            if log_energy is not None:
                log_energy(0.0, 0.0, 0.0, energy_budget)
    _shake(world, physics, max_time, run, logger if every else None, every, log_energy, exploration, getattr(shaker, "restart", None))
    result = _result(world, run, seed, trial_id, time.perf_counter() - wall0)
    if logger is not None:
        logger.end_trial(result)
    return result


class _Run:
    """What the step loop records (mutable; becomes a :class:`TrialResult`)."""

    def __init__(self, start: tuple[float, float, float], penetration: float) -> None:
        self.start = start
        self.outcome: Outcome | None = None
        self.reason: str | None = None
        self.escape_time: float | None = None
        self.steps = 0
        self.th_min = self.th_max = 0.0
        self.max_d2 = 0.0
        self.max_pen = penetration
        self.capped = 0
        self.last = start  # the last pose that passed the checks
        self.budget: float | None = None
        self.max_energy: float | None = None
        self.max_potential: float | None = None
        self.clamps: int | None = None
        self.cells: int | None = None
        self.restarts: int | None = None


def _energy_logger(world: World, logger: TrialLogger | None, budget: float | None) -> Callable[[float, float, float, float | None], None] | None:
    """The logger's ``energy`` method when the trial tracks energy (a field or a budget) and the
    logger has one (module docstring, "Logged energy"), else None."""
    if logger is None or (world.field == (0.0, 0.0) and budget is None):
        return None
    return getattr(logger, "energy", None)


def _shake(
    world: World, physics: Stepper, max_time: float, run: _Run, logger: TrialLogger | None, every: int,
    log_energy: Callable[[float, float, float, float | None], None] | None = None,
    exploration: Exploration | None = None,
    restart: Callable[[World, float], None] | None = None,
) -> None:
    """The step loop: advance, check (finite, motion bound, penetration), cap speeds, test
    for escape, log; fills ``run``. One function with everything in locals: it is the hot loop."""
    s = world.settings
    dt = float(s.dt)
    nsteps = max(1, int(math.ceil(max_time / dt - 1e-9)))
    # adaptive length (cagesim.physics.explore): a cell record every `rec_every` steps; from step
    # `soft` on, the loop ends once no new cell was entered for `patience_steps` steps
    # per cell: [records in it, the pose of its first record] (restarts start from one of them)
    visited: dict[tuple[int, int, int], list[float]] = {}
    restarts_left = 0
    if exploration is not None:
        restarts_left = int(exploration.restarts)
        rec_every = int(exploration.every)
        soft = max(1, int(math.ceil(exploration.min_fraction * max_time / dt - 1e-9)))
        nsteps = max(soft, int(math.ceil(exploration.extend * max_time / dt - 1e-9)))
        patience_steps = exploration.patience / dt
        inv_cell = 1.0 / (exploration.cell * float(s.diameter))
        next_rec = 0
        turn = 2.0 * math.pi if exploration.wrap else math.inf  # θ of the cells modulo a turn (or not)
        visited[(math.floor(run.start[0] * inv_cell), math.floor(run.start[1] * inv_cell), math.floor(world.circumradius * (run.start[2] % turn if exploration.wrap else run.start[2]) * inv_cell))] = [1.0, *run.start]
    else:
        rec_every = soft = next_rec = nsteps + 1  # never
        patience_steps = inv_cell = 0.0
        turn = math.inf
    last_new = restarted = 0
    wrap = turn != math.inf
    substeps = int(s.substeps)
    R = world.circumradius
    x0, y0, _ = px, py, pa = run.start
    vmax, wmax = float(s.max_speed), float(s.max_angular_speed)
    vmax2 = vmax * vmax
    pen_bound = float(s.penetration_bound)
    slack = 0.5 * dt * (vmax + wmax * R)
    pen_limit = pen_bound - slack
    move_bound = substeps * pen_bound
    mass, moment = float(s.mass), float(s.moment)
    advance, penetration, set_velocity = physics.advance, physics.penetration, physics.set_velocity
    escape_check = world._escape_check
    ax, ay = world.field
    budget = run.budget
    track = ax != 0.0 or ay != 0.0 or budget is not None
    j_m = moment / mass  # I/m: energies per unit mass
    e_max = u_max = -math.inf
    clamps = 0
    du = 0.0
    centroid_budget = point_budget = 0.0
    th_min = th_max = max_d2 = 0.0
    max_pen, capped = run.max_pen, 0
    step = 0
    for step in range(1, nsteps + 1):
        x, y, a, vx, vy, w = advance((step - 1) * substeps)
        t = step * dt
        if not math.isfinite(x + y + a + vx + vy + w):
            run.outcome, run.reason = Outcome.INVALID, f"non-finite state at t={t:.6g}"
            break
        dc = math.hypot(x - px, y - py)
        moved = dc + R * abs(a - pa)
        if moved > move_bound:
            run.outcome = Outcome.INVALID
            run.reason = (
                f"moved {moved:.3g} in one step at t={t:.6g} (bound {move_bound:.3g} = substeps x penetration bound): "
                "contacts may have been skipped; the time step is too large"
            )
            break
        pen = penetration()
        if pen > max_pen:
            max_pen = pen
        if pen > pen_limit:
            run.outcome = Outcome.INVALID
            run.reason = f"penetration {pen:.3g} (+ {slack:.3g} possible between samples) > bound {pen_bound:.3g} at t={t:.6g}"
            break
        px, py, pa = x, y, a
        sp2 = vx * vx + vy * vy
        if track:
            du = -(ax * (x - x0) + ay * (y - y0))  # U(c) − U(c₀) per unit mass
            e = 0.5 * sp2 + 0.5 * j_m * w * w + du
            if e > e_max:
                e_max = e
            if du > u_max:
                u_max = du
        if sp2 > vmax2 or w > wmax or w < -wmax:
            capped += 1
            if sp2 > vmax2:
                k = vmax / math.sqrt(sp2)
                vx, vy = vx * k, vy * k
            w = max(-wmax, min(wmax, w))
            set_velocity(vx, vy, w)
        if budget is not None:
            ke = 0.5 * (vx * vx + vy * vy) + 0.5 * j_m * w * w
            room = budget - du
            if ke > room:
                clamps += 1
                k = math.sqrt(room / ke) if room > 0.0 else 0.0
                vx, vy, w = vx * k, vy * k, w * k
                set_velocity(vx, vy, w)
        dx, dy = x - x0, y - y0
        d2 = dx * dx + dy * dy
        if d2 > max_d2:
            max_d2 = d2
        if a < th_min:
            th_min = a
        elif a > th_max:
            th_max = a
        # Escape test. A "no" comes with budgets (World._escape_check): it provably stays "no"
        # until the centroid has travelled centroid_budget or the polygon's points
        # point_budget (sums of step displacements; `moved` bounds every point's), so those
        # steps need no test.
        centroid_budget -= dc
        point_budget -= moved
        if centroid_budget > 0.0 or point_budget > 0.0:
            escaped = False
        else:
            escaped, centroid_budget, point_budget = escape_check(x, y, a)
        if logger is not None and (step % every == 0 or escaped):
            ke = 0.5 * mass * (vx * vx + vy * vy) + 0.5 * moment * w * w
            logger.step(t, (x, y, a), physics.wrench, pen, ke)
            if log_energy is not None:
                log_energy(t, 0.5 * (vx * vx + vy * vy) + 0.5 * j_m * w * w, du, budget)
        if escaped:
            run.outcome, run.escape_time = Outcome.ESCAPED, t
            break
        if step >= next_rec:
            next_rec = step + rec_every
            key = (math.floor(x * inv_cell), math.floor(y * inv_cell), math.floor(R * (a % turn if wrap else a) * inv_cell))
            rec = visited.get(key)
            if rec is None:
                visited[key] = [1.0, x, y, a]
                last_new = step
            else:
                rec[0] += 1.0
            if step >= soft and step - last_new >= patience_steps:
                if restarts_left <= 0:
                    break
                restarts_left -= 1
                restarted += 1
                px, py, pa = _restart_pose(visited, x0, y0, run.start[2], R)
                body = world.body
                body.position = (px, py)
                body.angle = pa
                set_velocity(0.0, 0.0, 0.0)
                centroid_budget = point_budget = 0.0  # test for escape at the next step
                last_new = step
                if restart is not None:
                    restart(world, t)
    run.steps, run.last = step, (px, py, pa)
    if exploration is not None:
        run.cells = len(visited)
        if exploration.restarts:
            run.restarts = restarted
    run.th_min, run.th_max, run.max_d2, run.max_pen, run.capped = th_min, th_max, max_d2, max_pen, capped
    if track:
        run.max_energy = e_max if e_max > -math.inf else 0.0
        run.max_potential = u_max if u_max > -math.inf else 0.0
    if budget is not None:
        run.clamps = clamps


def _restart_pose(visited: Mapping[tuple[int, int, int], list[float]], x0: float, y0: float, a0: float, R: float) -> tuple[float, float, float]:
    """The pose a restart starts from: the first pose of the least-visited cell, ties going to
    the cell whose first pose is farthest from the start in ``(x, y, R·θ)`` (then the first entered)."""
    best: list[float] | None = None
    best_key = (math.inf, 0.0)
    for rec in visited.values():
        n, x, y, a = rec
        k = (n, -((x - x0) ** 2 + (y - y0) ** 2 + (R * (a - a0)) ** 2))
        if k < best_key:
            best, best_key = rec, k
    assert best is not None
    return best[1], best[2], best[3]


def _result(world: World, run: _Run, seed: int, trial_id: int, wall_time: float) -> TrialResult:
    """The :class:`TrialResult` of a finished step loop (outcome ``immobile``/``caged`` decided here)."""
    R = world.circumradius
    max_disp = math.sqrt(run.max_d2)
    max_rot = max(abs(run.th_min), abs(run.th_max))
    point_disp = max_disp + 2.0 * R * math.sin(min(max_rot, math.pi) / 2.0)
    outcome = run.outcome
    if outcome is None:
        outcome = Outcome.IMMOBILE if point_disp <= world.settings.immobile_bound else Outcome.CAGED
    reason = run.reason
    final = world.pose() if reason is None or not reason.startswith("non-finite") else run.last
    x, y, a = (float(v) for v in final)
    return TrialResult(
        outcome=outcome,
        escape_time=run.escape_time,
        steps=run.steps,
        sim_time=run.steps * float(world.settings.dt),
        theta_min=run.th_min,
        theta_max=run.th_max,
        max_displacement=max_disp,
        max_rotation=max_rot,
        max_point_displacement=point_disp,
        max_penetration=run.max_pen,
        seed=int(seed),
        trial_id=int(trial_id),
        invalid_reason=reason,
        final_pose=(x, y, a),
        capped_steps=run.capped,
        energy_budget=run.budget,
        max_energy=run.max_energy,
        max_potential=run.max_potential,
        budget_clamps=run.clamps,
        explored_cells=run.cells,
        restarts=run.restarts,
        wall_time=wall_time,
    )
