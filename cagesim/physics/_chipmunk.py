"""The inner loop of a trial — substeps with the shaker's wrench, state read-back, penetration,
speed caps — behind one interface, :class:`Stepper`, in two implementations.

:class:`PymunkStepper`
    pymunk's public API (``body.force``, ``space.step``, ``shape.point_query``): the reference.
:class:`ChipmunkStepper`
    The same Chipmunk calls made directly through pymunk's cffi module
    (``pymunk._chipmunk_cffi``, ``space._space``, ``body._body``, ``shape._shape``), skipping
    pymunk's Python wrappers (``benchmarks/bench_physics.py``). That module is private but not
    optional: pymunk 7 itself imports it (``pymunk/__init__.py``), so there is no "missing"
    case to fall back from; a pymunk that renamed it would fail here at import, loudly.

The two compute bit-identical trajectories (``tests/cagesim/test_trial.py`` runs every trial
kind through both and compares results and log bytes). The one difference in how they drive
Chipmunk: the fast stepper passes the wrench's force as the space's gravity ``F/m`` — the
polygon is the only dynamic body, and Chipmunk integrates ``v += (g + f·m⁻¹) dt``, so with
``g = F·m⁻¹`` and ``f = 0`` the sum is the same double as with ``g = 0`` and ``f = F``
(adding an exact zero) — and sets it only when the force changes, because unlike body forces
gravity is not cleared after each step. The torque is set before every substep in both (a zero
torque is what Chipmunk's cleared torque already is).

A world's constant ``field`` (an acceleration, :attr:`World.field`) is the space's gravity in
both: :meth:`World.reset` sets it, so :class:`PymunkStepper` integrates ``v += (field + F·m⁻¹) dt``
with nothing more to do, and :class:`ChipmunkStepper` sets the gravity ``F·m⁻¹ + field`` (the same
sum of the same two doubles; Chipmunk then adds the zero body force). With the default zero
field the fast stepper runs exactly the code it ran before the field existed (the sum is not
formed: ``x + 0.0`` would turn a ``-0.0`` into ``0.0``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable, Protocol

if TYPE_CHECKING:
    from cagesim.physics.shakers import Shaker
    from cagesim.physics.world import World

from pymunk._chipmunk_cffi import ffi as _ffi  # pymunk's cffi layer: the functions pymunk itself calls
from pymunk._chipmunk_cffi import lib as _lib

__all__ = ["Stepper", "PymunkStepper", "ChipmunkStepper", "DEFAULT_STEPPER"]

#: ``(x, y, θ, vx, vy, ω)`` of the polygon's body after a harness step.
State = tuple[float, float, float, float, float, float]


class Stepper(Protocol):
    """One trial's access to the physics (built by ``Stepper(world, shaker)`` after
    ``world.reset()`` and ``shaker.start(...)``).

    Attributes
    ----------
    wrench : (fx, fy, τ)
        The wrench applied in the last substep (``(0, 0, 0)`` before the first).
    """

    wrench: tuple[float, float, float]

    def __init__(self, world: World, shaker: Shaker) -> None: ...

    def advance(self, base: int) -> State:
        """Run ``settings.substeps`` pymunk steps of ``h = dt / substeps``, the wrench
        ``shaker.wrench(world, (base + j) h)`` applied before step ``j``; return the state."""
        ...

    def penetration(self) -> float:
        """:meth:`World.penetration` now (same doubles)."""
        ...

    def set_velocity(self, vx: float, vy: float, w: float) -> None:
        """Set the body's velocity and angular velocity (the speed caps)."""
        ...


class PymunkStepper:
    """:class:`Stepper` on pymunk's public API."""

    def __init__(self, world: World, shaker: Shaker) -> None:
        self.world, self.body, self.space = world, world.body, world.space
        self.wrench_of = shaker.wrench
        self.substeps = int(world.settings.substeps)
        self.h = float(world.settings.dt) / self.substeps
        self.wrench = (0.0, 0.0, 0.0)

    def advance(self, base: int) -> State:
        world, body, space, wrench_of, h = self.world, self.body, self.space, self.wrench_of, self.h
        fx = fy = tq = 0.0
        for j in range(self.substeps):
            fx, fy, tq = wrench_of(world, (base + j) * h)
            body.force = (fx, fy)
            body.torque = tq
            space.step(h)
        self.wrench = (fx, fy, tq)
        (x, y), a = body.position, body.angle
        (vx, vy), w = body.velocity, body.angular_velocity
        return x, y, a, vx, vy, w

    def penetration(self) -> float:
        return self.world.penetration()

    def set_velocity(self, vx: float, vy: float, w: float) -> None:
        self.body.velocity = (vx, vy)
        self.body.angular_velocity = w


class ChipmunkStepper:
    """:class:`Stepper` calling Chipmunk through pymunk's cffi module.

    ``advance`` and ``penetration`` are closures over locals made once per trial (cheaper
    than attribute look-ups in the substep loop).
    """

    def __init__(self, world: World, shaker: Shaker) -> None:
        self.wrench = (0.0, 0.0, 0.0)
        self.advance: Callable[[int], State] = self._make_advance(world, shaker)
        self.penetration: Callable[[], float] = self._make_penetration(world)
        sp_body = world.body._body
        set_vel, set_w = _lib.cpBodySetVelocity, _lib.cpBodySetAngularVelocity

        def set_velocity(vx: float, vy: float, w: float) -> None:
            set_vel(sp_body, (vx, vy))
            set_w(sp_body, w)

        self.set_velocity: Callable[[float, float, float], None] = set_velocity

    def _make_advance(self, world: World, shaker: Shaker) -> Callable[[int], State]:
        sp, bp = world.space._space, world.body._body
        step_fn, set_gravity, set_torque = _lib.cpSpaceStep, _lib.cpSpaceSetGravity, _lib.cpBodySetTorque
        get_pos, get_angle = _lib.cpBodyGetPosition, _lib.cpBodyGetAngle
        get_vel, get_w = _lib.cpBodyGetVelocity, _lib.cpBodyGetAngularVelocity
        wrench_of = shaker.wrench
        substeps = int(world.settings.substeps)
        h = float(world.settings.dt) / substeps
        inv_mass = 1.0 / float(world.settings.mass)
        ax, ay = world.field
        with_field = ax != 0.0 or ay != 0.0
        gx, gy = (ax, ay) if with_field else (0.0, 0.0)  # the space's gravity after reset
        fx = fy = tq = 0.0
        last: Any = None
        stepper = self

        def advance(base: int) -> State:
            nonlocal gx, gy, fx, fy, tq, last
            for j in range(substeps):
                wr = wrench_of(world, (base + j) * h)
                # A shaker holding a pulse returns the same tuple object again (tuples are
                # immutable: the same object means the same values), so there is nothing to unpack.
                if wr is not last or type(wr) is not tuple:
                    last = wr
                    fx, fy, tq = wr
                    if with_field:
                        nx, ny = fx * inv_mass + ax, fy * inv_mass + ay
                        if nx != gx or ny != gy:
                            gx, gy = nx, ny
                            set_gravity(sp, (gx, gy))
                    elif fx * inv_mass != gx or fy * inv_mass != gy:
                        gx, gy = fx * inv_mass, fy * inv_mass
                        set_gravity(sp, (gx, gy))
                if tq:
                    set_torque(bp, tq)
                step_fn(sp, h)
            stepper.wrench = (fx, fy, tq)
            p, v = get_pos(bp), get_vel(bp)
            return p.x, p.y, get_angle(bp), v.x, v.y, get_w(bp)

        return advance

    @staticmethod
    def _make_penetration(world: World) -> Callable[[], float]:
        query, qinfo = _lib.cpShapePointQuery, _ffi.new("cpPointQueryInfo *")
        shapes = [sh._shape for sh in world.shapes]
        r = world.radius
        # The robot centres as cpVect structs made once: passing a struct to cffi is cheaper than
        # converting a tuple on every query (the same doubles, so the same distances).
        robots = [_ffi.new("cpVect *", p)[0] for p in world._robot_list]
        if not robots:
            return lambda: 0.0
        if len(shapes) == 1:
            s0 = shapes[0]

            def penetration_one() -> float:
                best = -math.inf
                for q in robots:
                    d = r - query(s0, q, qinfo)
                    if d > best:
                        best = d
                return best

            return penetration_one

        def penetration() -> float:
            best = -math.inf
            for q in robots:
                d = r - min([query(s, q, qinfo) for s in shapes])
                if d > best:
                    best = d
            return best

        return penetration


#: The stepper :func:`cagesim.physics.trial.run_trial` uses unless told otherwise.
DEFAULT_STEPPER: type[Stepper] = ChipmunkStepper
