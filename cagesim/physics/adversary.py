"""The adversarial shaker: replays an analytic escape certificate in physics.

``escape_motion(problem, c)`` certifies that ``c`` does not capture the polygon:
a canonical rotation keeping contact with robots ``a`` and ``b`` (poses
``(k, 3)`` of the centroid), then a collision-free polyline of centroid positions
at the final orientation (``path``), then a translation to infinity along a unit
direction. :class:`AdversarialShaker` turns that certificate into wrenches on the
dynamic body — a tracking controller, not a kinematic override, so contacts,
penetration checks and the escape test of the harness all stay in force:

1. **Rotation.** A time-parameterised reference runs through the poses at a
   speed limited by the physics' velocity caps; a PD controller with velocity
   feed-forward makes the body follow it (force on the centroid, torque about
   it). The reference waits (advances at 10 % speed) while the body lags by more
   than a fraction of D, so contacts never get fought hard. The rotation ends a
   little *past* the certificate's last orientation (:data:`OVERSHOOT`): at the
   escape angle itself the corridor between two configuration obstacles has
   zero width.
2. **Path.** The same reference and controller continue through the path's
   waypoints at the final orientation.
3. **Translation.** A velocity servo drives the centroid along the escape
   direction at the reference speed, while a PD holds the orientation.

The harness ends the trial when the polygon has escaped (separating line); a
replay that does not escape within its time is a finding of the validation.

Forces and torques are scaled by the body's mass and moment of inertia, speeds
by D, so the controller behaves the same for any size of part.

Under a constant field (:attr:`cagesim.physics.world.World.field`, e.g. gravity) the controller
adds the feed-forward ``−m · field`` to its force in every phase, so it holds the part against
the field while it follows the path (the PD then only corrects tracking errors). Given an
``energy_budget`` (``E_inject`` per unit mass, for trials under
:func:`~cagesim.physics.trial.run_trial`'s budget) and the ``field`` it is meant for, the
reference slows down where the path climbs: on each segment the reference's kinetic energy
``½|v|² + ½ (I/m) ω²`` is at most :data:`KE_SHARE` of the room ``E_inject − (U − U₀)`` left at
the segment's higher end (never below :data:`MIN_SPEED_SHARE` of the normal speed), and the
final translation turns perpendicular to the field when it would climb, at a speed within the
room at the path's end. The replay then keeps ``E_mech`` below the budget whenever the budget
exceeds the path's highest potential, ``EscapeEnergy.upper``, by a little.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from analytic.errors import InputShapeError, NonFiniteError
from analytic.field import parse_field

__all__ = ["AdversarialShaker", "OVERSHOOT"]

#: Radians the rotation continues past the certificate's last orientation.
OVERSHOOT = 0.02
#: Reference speeds as a fraction of the physics speed caps (``max_speed``, ``max_angular_speed``).
SPEED_FRACTION = 0.5
#: Lag (fraction of D, or radians × D/2) beyond which the reference slows down.
LAG_LIMIT = 0.02
#: Damping ratio of the PD loops.
ZETA = 1.0
#: Share of the energy room (budget − potential) the reference's kinetic energy may use.
KE_SHARE = 0.25
#: Slowest reference under a budget, as a fraction of the normal reference speeds.
MIN_SPEED_SHARE = 0.01


def _limits(polygon: Any, settings: Any) -> tuple[float, float, float]:
    """(reference linear speed, reference angular speed, loop natural frequency)."""
    D = float(polygon.diameter)
    v = SPEED_FRACTION * float(settings.max_speed)
    w = SPEED_FRACTION * float(settings.max_angular_speed)
    omega = min(40.0 * v / D, 0.1 / float(settings.h))  # explicit-integration stability
    return v, w, omega


class AdversarialShaker:
    """Drives the polygon along an escape certificate (the ``Shaker`` protocol).

    Parameters
    ----------
    poses : (k, 3) float
        Centroid poses ``(x, y, θ)`` of the canonical rotation, world frame,
        starting at the initial configuration (``k >= 1``; one pose for a pure
        translation).
    translation : (2,) float
        Unit direction of the final translation to infinity.
    path : (h, 2) float, optional
        Centroid waypoints between the rotation and the final translation
        (``EscapeCertificate.path``; ``path[0]`` is the last pose's position).
    field : (2,) float, optional
        The constant field the replay is planned for (with ``energy_budget``); default none.
        The feed-forward against the field always uses the world's own field.
    energy_budget : float, optional
        ``E_inject`` per unit mass the replay must stay within (module docstring); default none.

    Raises
    ------
    InputShapeError, NonFiniteError
        Malformed poses or a zero / non-finite direction.

    Notes
    -----
    ``start(world, rng)`` reads the body's mass and inertia and the physics
    settings; ``wrench(world, t)`` returns ``(fx, fy, torque)`` for simulation
    time ``t`` (called every substep). The shaker is deterministic and ignores
    ``rng``.
    """

    def __init__(self, poses: Any, translation: Any, path: Any = None, *, field: Any = None, energy_budget: float | None = None) -> None:
        q = np.asarray(poses, dtype=float)
        if q.ndim == 1 and q.shape == (3,):
            q = q[None, :]
        if q.ndim != 2 or q.shape[1] != 3 or len(q) == 0:
            raise InputShapeError(f"certificate poses should have shape (k>=1, 3), got {q.shape}", expected="(k>=1, 3)", got=q.shape)
        if not np.isfinite(q).all():
            raise NonFiniteError("certificate poses contain a non-finite value", value=q.tolist())
        d = np.asarray(translation, dtype=float).reshape(-1)
        n = float(np.hypot(*d)) if d.shape == (2,) else math.nan
        if not (math.isfinite(n) and n > 0):
            raise InputShapeError(f"certificate translation should be a finite non-zero (2,) direction, got {d.tolist()}", expected="(2,)", got=d.tolist())
        w = np.zeros((0, 2)) if path is None else np.asarray(path, dtype=float).reshape(-1, 2)
        if not np.isfinite(w).all():
            raise NonFiniteError("certificate path contains a non-finite value", value=w.tolist())
        f = np.zeros(2) if field is None else np.asarray(parse_field(field), dtype=float)
        if energy_budget is not None and not (math.isfinite(energy_budget) and energy_budget >= 0):
            raise NonFiniteError(f"energy_budget should be a finite number >= 0, got {energy_budget}", value=energy_budget)
        self.poses = q
        self.field = f
        self.energy_budget = None if energy_budget is None else float(energy_budget)
        self.translation = self._level_direction(d / n)
        self.path = w
        self._ready = False

    def _level_direction(self, d: np.ndarray) -> np.ndarray:
        """``d``, turned perpendicular to the planned field when it would climb against it."""
        g = float(np.hypot(*self.field))
        if self.energy_budget is None or g == 0.0:
            return d
        u = self.field / g
        up = float(d @ u)
        if up >= 0.0:
            return d
        flat = d - up * u
        n = float(np.hypot(*flat))
        return flat / n if n > 1e-12 else d

    @classmethod
    def from_pose_path(cls, poses: Any, robots: Any, *, field: Any = None, energy_budget: float | None = None) -> "AdversarialShaker":
        """Follow an arbitrary pose path (e.g. ``analytic.verify_cage(...).path`` or
        ``analytic.escape_energy(...).path``), then translate out.

        The path's poses are followed as the "rotation" phase (every pose, position and
        orientation); the final translation points from the robots' centroid to the path's
        last position (the path ends where the part's hull is clear of the robots' hull),
        made level when it would climb against ``field`` under an ``energy_budget``
        (class docstring).
        """
        q = np.asarray(poses, dtype=float)
        r = np.asarray(robots, dtype=float).reshape(-1, 2)
        if q.ndim != 2 or q.shape[1] != 3 or len(q) == 0 or len(r) == 0:
            raise InputShapeError(f"pose path should be (k>=1, 3) with robots (m>=1, 2), got {q.shape} and {r.shape}", expected="(k, 3), (m, 2)", got=(q.shape, r.shape))
        d = q[-1, :2] - r.mean(axis=0)
        if not np.isfinite(d).all() or float(np.hypot(*d)) == 0:
            d = np.array([1.0, 0.0])
        return cls(q, d, field=field, energy_budget=energy_budget)

    # ------------------------------------------------------------------ plan
    def _schedule(self, polygon: Any, settings: Any) -> np.ndarray:
        """Reference times ``(k',)`` of the (overshoot-extended) poses."""
        v, w, _ = _limits(polygon, settings)
        q = self._extended()
        dq = np.diff(q, axis=0)
        seg = np.maximum(np.hypot(dq[:, 0], dq[:, 1]) / v, np.abs(dq[:, 2]) / w)
        if self.energy_budget is not None:
            # ½|Δc|²/τ² + ½ (I/m) Δθ²/τ² ≤ KE_SHARE · room  ⇒  τ ≥ sqrt(…/ (KE_SHARE · room))
            j_m = float(settings.moment) / float(settings.mass)
            room = self._room(q)
            need = 0.5 * (dq[:, 0] ** 2 + dq[:, 1] ** 2) + 0.5 * j_m * dq[:, 2] ** 2
            floor = seg / MIN_SPEED_SHARE
            with np.errstate(divide="ignore", invalid="ignore"):
                slow = np.where(room > 0, np.sqrt(need / (KE_SHARE * np.maximum(room, 1e-300))), floor)
            seg = np.maximum(seg, np.minimum(slow, floor))
        return np.concatenate([[0.0], np.cumsum(seg)])

    def _room(self, q: np.ndarray) -> np.ndarray:
        """Per segment of the reference ``q``: budget − (U − U₀) at its higher end (per unit mass)."""
        assert self.energy_budget is not None
        du = -(q[:, :2] - q[0, :2]) @ self.field
        return self.energy_budget - np.maximum(du[:-1], du[1:])

    def _out_speed(self, v: float) -> float:
        """Reference speed of the final translation (within the room at the path's end under a budget)."""
        if self.energy_budget is None:
            return v
        q = self._extended()
        room = float(self.energy_budget - (-(q[-1, :2] - q[0, :2]) @ self.field))
        if room <= 0:
            return MIN_SPEED_SHARE * v
        return max(MIN_SPEED_SHARE * v, min(v, math.sqrt(2.0 * KE_SHARE * room)))

    def schedule(self, polygon: Any, settings: Any) -> np.ndarray:
        """Reference times (T) of the reference poses: the poses given, the rotation's overshoot
        pose (when the poses rotate), then the path's waypoints; ``times[k]`` for ``k <`` the
        number of poses is the time the reference reaches pose ``k`` (without waiting for lag)."""
        return self._schedule(polygon, settings)

    def _extended(self) -> np.ndarray:
        """Reference poses: the rotation, its overshoot, then the path's waypoints."""
        q = self.poses
        if len(q) >= 2 and q[-1, 2] != q[0, 2]:
            # continue the last segment's motion (to first order the same rotation)
            last = q[-1] - q[-2]
            if abs(last[2]) > 0:
                step = last * (OVERSHOOT / abs(last[2]))
            else:
                step = np.array([0.0, 0.0, (1.0 if q[-1, 2] > q[0, 2] else -1.0) * OVERSHOOT])
            q = np.vstack([q, q[-1] + step])
        if len(self.path) > 1:
            shift = q[-1, :2] - self.path[0]  # the overshoot moved the start a little
            way = np.c_[self.path[1:] + shift, np.full(len(self.path) - 1, q[-1, 2])]
            q = np.vstack([q, way])
        return q

    def planned_duration(self, polygon: Any, settings: Any) -> float:
        """Simulated seconds the replay needs, with slack (rotation + translation out).

        The translation phase is budgeted for ``2 D`` plus four robot radii at
        the reference speed (the polygon must clear the robots' hull).
        """
        v, _, omega = _limits(polygon, settings)
        rotation = float(self._schedule(polygon, settings)[-1])  # rotation and path
        radius = float(getattr(settings, "radius", 0.0) or 0.0)
        out = (2.0 * float(polygon.diameter) + 4.0 * radius) / self._out_speed(v)
        return 1.5 * (rotation + out) + 10.0 / omega + 0.5

    def params(self) -> dict[str, Any]:
        """What the shaker replays (for logs)."""
        return {
            "kind": "adversarial",
            "poses": int(len(self.poses)),
            "start_angle": float(self.poses[0, 2]),
            "end_angle": float(self.poses[-1, 2]),
            "path": self.path.tolist(),
            "translation": self.translation.tolist(),
            "overshoot": OVERSHOOT,
        } | ({} if self.energy_budget is None else {"field": self.field.tolist(), "energy_budget": self.energy_budget})

    # ------------------------------------------------------------------ protocol
    def start(self, world: Any, rng: Any = None) -> None:
        body = world.body
        self._mass = float(body.mass)
        self._moment = float(body.moment)
        self._D = float(world.polygon.diameter)
        self._v, self._w, self._omega = _limits(world.polygon, world.settings)
        self._q = self._extended()
        self._times = self._schedule(world.polygon, world.settings)
        self._vout = self._out_speed(self._v)
        ax, ay = getattr(world, "field", (0.0, 0.0))
        # feed-forward against the world's field (none for a zero field: the wrenches stay bit for bit)
        self._hold = (-self._mass * float(ax), -self._mass * float(ay)) if (ax != 0.0 or ay != 0.0) else None
        self._tau = 0.0  # reference time along the rotation
        self._last_t: float | None = None
        self._ready = True

    def _reference(self, tau: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference pose and velocity at reference time ``tau``."""
        times, q = self._times, self._q
        if len(q) == 1 or tau >= times[-1]:
            return q[-1], np.zeros(3)
        k = int(np.searchsorted(times, tau, side="right") - 1)
        k = min(max(k, 0), len(q) - 2)
        span = times[k + 1] - times[k]
        if span <= 0:
            return q[k + 1], np.zeros(3)
        s = (tau - times[k]) / span
        return q[k] + s * (q[k + 1] - q[k]), (q[k + 1] - q[k]) / span

    def wrench(self, world: Any, t: float) -> tuple[float, float, float]:
        if not self._ready:
            self.start(world)
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        x, y, th = (float(v) for v in world.pose())
        vel = world.body.velocity
        vx, vy, wz = float(vel[0]), float(vel[1]), float(world.body.angular_velocity)
        m, inertia, om = self._mass, self._moment, self._omega
        kp, kd = om * om, 2.0 * ZETA * om
        done = len(self._q) == 1 or self._tau >= self._times[-1]
        if not done:
            ref, dref = self._reference(self._tau)
            lag = math.hypot(ref[0] - x, ref[1] - y) + abs(ref[2] - th) * self._D / 2
            self._tau += dt * (1.0 if lag < LAG_LIMIT * self._D else 0.1)
            fx = m * (kp * (ref[0] - x) + kd * (dref[0] - vx))
            fy = m * (kp * (ref[1] - y) + kd * (dref[1] - vy))
            tq = inertia * (kp * (ref[2] - th) + kd * (dref[2] - wz))
        else:
            d = self.translation
            target = self._vout * d
            fx = m * kd * (target[0] - vx)
            fy = m * kd * (target[1] - vy)
            tq = inertia * (kp * (self._q[-1, 2] - th) - kd * wz)
        if self._hold is not None:
            fx, fy = fx + self._hold[0], fy + self._hold[1]
        return fx, fy, tq
