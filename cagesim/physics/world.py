"""The pymunk world of one caging problem: static disc robots around one dynamic polygon.

Units. Lengths are the scenario's unit; ``D`` is the polygon's diameter and ``R``
the largest distance from its centroid to a vertex. The *time unit* ``T`` is
defined by the speed cap: ``max_speed = D / T`` (by default the polygon can
travel at most its own diameter per time unit). Every setting below is derived
from ``D``, ``R`` and the physics radius ``r`` in :meth:`PhysicsSettings.derive`,
and each field documents its derivation.

Field. A world may carry a constant acceleration ``field`` (a ``(2,)`` vector, length / T²
in the scenario's length unit and the time unit ``T`` above; ``(0, −1)`` is gravity of
magnitude 1). The body of mass ``m`` then feels the force ``m · field`` at its centroid, and its
potential energy is ``U(q) = −m · field · c(q)`` — per unit mass exactly
:func:`analytic.cage.energy.potential`, the potential of :func:`analytic.escape_energy`.
Default ``(0, 0)``: the horizontal plane of the capture problems (and, bit for bit, the
harness as it was before the field existed).

Frames. The polygon body's position is its centroid and its angle is ``θ``; the
shapes hold ``V − centroid`` in body coordinates, so the pose ``(x, y, θ)`` of
the body is exactly the configuration ``q`` of :meth:`analytic.Polygon.placed`:
``P(q) = R(θ)(V − centroid) + (x, y)``. The initial configuration is
``(centroid, 0)``.

Examples
--------
>>> from analytic import Polygon
>>> P = Polygon.from_points([(0, 0), (1, 0), (0.5, 0.866)])
>>> w = build_world(P, [(0.5, -0.1)], 0.1)
>>> [round(v, 6) for v in w.pose()] == [round(float(P.centroid[0]), 6), round(float(P.centroid[1]), 6), 0.0]
True
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Mapping

import numpy as np
import pymunk
import shapely
from numpy.typing import ArrayLike, NDArray

from analytic import Polygon, RobotInsidePolygonError, as_points
from analytic.decompose import convex_decomposition
from analytic.field import parse_field
from analytic.separation import Hull, hull_gap, hull_halfplanes, points_to_segments

__all__ = [
    "PhysicsSettings",
    "World",
    "build_world",
    "hull_gap",
    "polar_moment",
    "FLOOR_RADIUS_FRACTION",
    "PENETRATION_FRACTION",
    "IMMOBILE_FRACTION",
    "SLOP_FRACTION",
    "STEP_FRACTION",
]

FloatArray = NDArray[np.float64]

#: Point robots (r = 0) are simulated as discs of radius ``FLOOR_RADIUS_FRACTION · D``.
FLOOR_RADIUS_FRACTION = 0.02
#: A trial is ``invalid`` once a robot disc penetrates the polygon deeper than this fraction of r.
PENETRATION_FRACTION = 0.1
#: A trial is ``immobile`` when no point of the polygon ever moved farther than this fraction of r.
IMMOBILE_FRACTION = 0.25
#: Collision slop (overlap the solver leaves alone) as a fraction of r.
SLOP_FRACTION = 0.005
#: Largest distance any point of the polygon moves in one physics substep, as a fraction of r.
STEP_FRACTION = 0.02


@dataclass(frozen=True)
class PhysicsSettings:
    """Physics settings of one world, derived from ``D``, ``R`` and ``r`` (see :meth:`derive`).

    Attributes
    ----------
    diameter : float
        ``D``, the polygon's diameter (recorded, every other length is relative to it).
    radius : float
        ``r``, the robot radius the physics uses: ``max(scenario radius, floor_radius)``.
    floor_radius : float
        Smallest simulated robot radius, ``FLOOR_RADIUS_FRACTION · D`` (0.02 D): point
        robots become discs of this radius (touching robots are pushed out to touch, see
        :func:`build_world`). Analytic comparisons are made at :attr:`radius`.
    max_speed : float
        Cap on the centroid speed, ``D / T`` (defines the time unit ``T``). Applied after
        every step.
    max_angular_speed : float
        Cap on ``|ω|``, ``max_speed / R``: rotation moves no point faster than translation.
    dt : float
        One harness step (time unit ``T``): ``substeps · h`` where the physics substep
        ``h = step_fraction · r / (max_speed + max_angular_speed · R)`` keeps the distance
        travelled by any point in one substep below ``step_fraction · r`` — discrete
        collision detection then cannot tunnel (pymunk has no CCD) and a contact cannot
        overshoot by more than that. Penetration, speed caps, finiteness and escape are
        checked once per step.
    substeps : int
        pymunk steps per harness step (4). The shaker's wrench is asked for before every
        substep; pymunk clears body forces after each step, so the torque is re-applied
        every substep and the force enters as the space's gravity ``F/m`` (exactly the force
        ``F`` at the centroid for the only dynamic body; gravity persists, so it is set
        only when the force changes).
    step_fraction : float
        ``STEP_FRACTION`` (0.02): the per-substep motion bound above, as a fraction of r.
    iterations : int
        Solver iterations per substep (20, twice pymunk's default: three or more
        simultaneous contacts converge).
    collision_slop : float
        Overlap pymunk leaves uncorrected, ``SLOP_FRACTION · r`` (0.005 r; pymunk's default
        0.1 is an absolute length and would be 50 r for a unit part).
    collision_bias : float
        Fraction of an overlap left after one time unit; set so that 10 % of the overlap is
        corrected per substep (pymunk's design value at 60 Hz): ``0.9 ** (1 / h)``. It
        underflows for ``h < 1.4e-4`` (robots thinner than about 0.014 D); it is then
        clamped to the smallest normal float, which corrects ``1 − exp(−708 h)`` per
        substep (7 % at h = 1e-4) — slower, never unstable.
    damping : float
        Fraction of velocity kept after one time unit (0.5): the shaken part does not gain
        energy without bound.
    mass : float
        Mass of the polygon (1.0; forces of the shakers are scaled to it).
    moment : float
        Moment of inertia about the centroid of the uniform polygon of that mass, computed
        exactly for the (possibly non-convex) polygon (:func:`polar_moment`).
    penetration_bound : float
        ``PENETRATION_FRACTION · r`` (0.1 r): a trial whose penetration may ever have
        exceeded it is ``invalid`` (measured every step, plus the most it can change in
        half a step, ``dt/2 · (max_speed + max_angular_speed · R)`` = 0.04 r by default;
        see :mod:`cagesim.physics.trial`).
    immobile_bound : float
        ``IMMOBILE_FRACTION · r`` (0.25 r): a trial in which no point of the polygon moved
        farther (bound: ``max |Δcentroid| + 2 R sin(max |θ| / 2)``) is ``immobile``. Larger
        than the penetration bound because at second-order contacts a penetration ``p``
        permits a rotation of order ``sqrt(2 p / ρ)``.
    friction : float
        Contact friction (0: the papers' frictionless contacts).
    elasticity : float
        Contact restitution (0: inelastic; the shaker supplies the energy).
    """

    diameter: float
    radius: float
    floor_radius: float
    max_speed: float
    max_angular_speed: float
    dt: float
    substeps: int
    step_fraction: float
    iterations: int
    collision_slop: float
    collision_bias: float
    damping: float
    mass: float
    moment: float
    penetration_bound: float
    immobile_bound: float
    friction: float = 0.0
    elasticity: float = 0.0

    #: Names a scenario's ``[physics]`` table (or ``derive(**overrides)``) may set.
    OVERRIDABLE = (
        "floor_radius",
        "max_speed",
        "max_angular_speed",
        "dt",
        "substeps",
        "step_fraction",
        "iterations",
        "collision_slop",
        "collision_bias",
        "damping",
        "mass",
        "penetration_bound",
        "immobile_bound",
        "friction",
        "elasticity",
    )

    @property
    def h(self) -> float:
        """The physics substep ``dt / substeps``."""
        return self.dt / self.substeps

    @classmethod
    def derive(cls, polygon: Polygon, radius: float, **overrides: Any) -> "PhysicsSettings":
        """Settings for ``polygon`` among robots of ``radius`` (scenario units).

        Parameters
        ----------
        polygon : Polygon
        radius : float
            Robot radius ``r ≥ 0`` asked for; the physics uses ``max(radius, floor_radius)``.
        **overrides
            Any of :attr:`OVERRIDABLE` (e.g. a scenario's ``[physics]`` table). Quantities
            derived from an overridden one follow it (overriding ``max_speed`` changes the
            substep; overriding ``dt`` keeps it).

        Raises
        ------
        TypeError
            An unknown override name.
        ValueError
            A non-positive or non-finite value.
        """
        unknown = sorted(set(overrides) - set(cls.OVERRIDABLE))
        if unknown:
            raise TypeError(f"unknown physics setting(s) {unknown}; allowed: {', '.join(cls.OVERRIDABLE)}")
        for k, v in overrides.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"physics setting {k} should be a finite number >= 0, got {v!r}")
        o = overrides.get
        D = float(polygon.diameter)
        R = _circumradius(polygon)
        floor_radius = float(o("floor_radius", FLOOR_RADIUS_FRACTION * D))
        r = max(float(radius), floor_radius)
        if not r > 0:
            raise ValueError(f"the physics needs a robot radius > 0, got radius={radius}, floor_radius={floor_radius}")
        max_speed = float(o("max_speed", D))
        max_angular_speed = float(o("max_angular_speed", max_speed / R))
        step_fraction = float(o("step_fraction", STEP_FRACTION))
        substeps = int(o("substeps", 4))
        h = step_fraction * r / (max_speed + max_angular_speed * R) if max_speed > 0 else 0.0
        dt = float(o("dt", substeps * h))
        h = dt / substeps
        for k, v in (("max_speed", max_speed), ("max_angular_speed", max_angular_speed), ("dt", dt), ("substeps", substeps)):
            if not v > 0:
                raise ValueError(f"physics setting {k} should be > 0, got {v}")
        mass = float(o("mass", 1.0))
        values = dict(
            diameter=D,
            radius=r,
            floor_radius=floor_radius,
            max_speed=max_speed,
            max_angular_speed=max_angular_speed,
            dt=dt,
            substeps=substeps,
            step_fraction=step_fraction,
            iterations=int(o("iterations", 20)),
            collision_slop=float(o("collision_slop", SLOP_FRACTION * r)),
            collision_bias=float(o("collision_bias", max(0.9 ** (1.0 / h), sys.float_info.min))),
            damping=float(o("damping", 0.5)),
            mass=mass,
            moment=polar_moment(polygon, mass),
            penetration_bound=float(o("penetration_bound", PENETRATION_FRACTION * r)),
            immobile_bound=float(o("immobile_bound", IMMOBILE_FRACTION * r)),
            friction=float(o("friction", 0.0)),
            elasticity=float(o("elasticity", 0.0)),
        )
        for k in ("max_speed", "max_angular_speed", "dt", "substeps", "iterations", "mass", "penetration_bound"):
            if not values[k] > 0:
                raise ValueError(f"physics setting {k} should be > 0, got {values[k]}")
        return cls(**values)  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "PhysicsSettings":
        """Inverse of :meth:`to_dict` (unknown keys are ignored, so older logs still read)."""
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})

    def with_(self, **changes: Any) -> "PhysicsSettings":
        """A copy with fields changed verbatim (no re-derivation; tests use it for bad settings)."""
        return replace(self, **changes)


def _circumradius(polygon: Polygon) -> float:
    return float(np.max(np.linalg.norm(polygon.vertices - polygon.centroid, axis=1)))


def polar_moment(polygon: Polygon, mass: float) -> float:
    """Moment of inertia about the centroid of a uniform lamina of ``mass`` shaped as ``polygon``.

    Exact for any simple polygon (the standard Green's-theorem sum over edges,
    relative to the centroid).
    """
    v = polygon.vertices - polygon.centroid
    w = np.roll(v, -1, axis=0)
    cross = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
    terms = (v * v).sum(axis=1) + (v * w).sum(axis=1) + (w * w).sum(axis=1)
    j = float((cross * terms).sum() / 12.0)
    return mass * j / float(polygon.area)


class World:
    """A pymunk space holding the polygon (one dynamic body) and the robots (static discs).

    Build it with :func:`build_world`. Attributes are read-only by convention.

    Attributes
    ----------
    space : pymunk.Space
        Rebuilt from scratch by :meth:`reset` (so no contact cache survives a trial).
    body : pymunk.Body
        The polygon's body (position = centroid, angle = θ). Shakers read its velocity here.
    shapes : list of pymunk.Poly
        The convex pieces of the polygon, body coordinates.
    robot_shapes : list of pymunk.Circle
    polygon : analytic.Polygon
    pieces : tuple of (m_i, 2) float
        Convex decomposition in world coordinates at the initial configuration.
    robots : (k, 2) float
        Robot centres the physics uses (point robots pushed out to touch, see :func:`build_world`).
    input_robots : (k, 2) float
        The robot centres as given.
    radius : float
        The robot radius the physics uses, ``settings.radius``.
    settings : PhysicsSettings
    field : (fx, fy) float
        Constant acceleration on the body (module docstring, "Field"); ``(0.0, 0.0)`` by default.
        It is the space's gravity (:meth:`reset`).
    """

    def __init__(
        self,
        polygon: Polygon,
        robots: FloatArray,
        input_robots: FloatArray,
        settings: PhysicsSettings,
        field: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        self.polygon = polygon
        self.settings = settings
        self.field = (float(field[0]), float(field[1]))
        self.radius = float(settings.radius)
        self.robots = robots
        self.robots.setflags(write=False)
        self.input_robots = input_robots
        self.input_robots.setflags(write=False)
        self.pieces = convex_decomposition(polygon)
        c = polygon.centroid
        self._local_pieces = [[(float(px - c[0]), float(py - c[1])) for px, py in piece] for piece in self.pieces]
        self.circumradius = _circumradius(polygon)
        hull = polygon.vertices[polygon.hull_indices] - c
        self.hull_local: FloatArray = np.array(hull)
        # Distance from the centroid to the boundary of the polygon's hull (escape prefilter).
        self._rho = float(shapely.distance(shapely.LinearRing(hull), shapely.Point(0.0, 0.0)))
        self._robot_halfplanes = hull_halfplanes(robots)
        # The escape test's data: the polygon's hull in body coordinates (edge normals, offsets,
        # edge vectors: rotated per test, never recomputed) and the robots' hull (fixed).
        self._body_hull = Hull.of_ring(self.hull_local)
        self._robot_hull = Hull.of_points(robots) if len(robots) else None
        self._escape_threshold = self.radius + polygon.length_tol("contact")
        # Budgets of skipped tests are shortened by this much, so rounding in the gap and in
        # the summed displacements can never let a skip hide an escape.
        self._budget_guard = polygon.length_tol("coincide")
        self._robot_list = [(float(x), float(y)) for x, y in robots]
        self.reset()

    # ---------------------------------------------------------------- state
    def reset(self) -> None:
        """Rebuild the space with the polygon at its initial configuration, at rest.

        A fresh space (not a moved body) so that cached contacts, warm-start impulses
        and shape ids cannot carry over from one trial to the next: a trial's result
        depends only on the world's inputs and the seed.
        """
        s = self.settings
        space = pymunk.Space()
        space.gravity = self.field  # (0.0, 0.0) unless a field is set
        space.iterations = int(s.iterations)
        space.collision_slop = float(s.collision_slop)
        space.collision_bias = float(s.collision_bias)
        space.damping = float(s.damping)
        body = pymunk.Body(float(s.mass), float(s.moment), body_type=pymunk.Body.DYNAMIC)
        c = self.polygon.centroid
        body.position = (float(c[0]), float(c[1]))
        body.angle = 0.0
        shapes = []
        for piece in self._local_pieces:
            shape = pymunk.Poly(body, piece, radius=0.0)
            shape.friction = float(s.friction)
            shape.elasticity = float(s.elasticity)
            shapes.append(shape)
        space.add(body, *shapes)
        robot_shapes = []
        for p in self._robot_list:
            circle = pymunk.Circle(space.static_body, self.radius, p)
            circle.friction = float(s.friction)
            circle.elasticity = float(s.elasticity)
            robot_shapes.append(circle)
        if robot_shapes:
            space.add(*robot_shapes)
        space.step(0.0)  # runs pymunk's body checks and caches shape transforms; moves nothing
        self.space, self.body, self.shapes, self.robot_shapes = space, body, shapes, robot_shapes

    def pose(self) -> tuple[float, float, float]:
        """``(x, y, θ)``: centroid position and orientation now (θ relative to the initial 0)."""
        x, y = self.body.position
        return (float(x), float(y), float(self.body.angle))

    def potential(self, x: float, y: float) -> float:
        """``U = −m · field · (x, y)``: the potential energy of the body with its centroid at ``(x, y)``."""
        fx, fy = self.field
        return -float(self.settings.mass) * (fx * x + fy * y)

    def placed(self) -> FloatArray:
        """(n, 2) float: the polygon's vertices at the current pose."""
        return self.polygon.placed(self.pose())

    def penetration(self) -> float:
        """Deepest penetration of any robot disc into the polygon now (≤ 0: no contact).

        Measured geometrically: ``r − distance(robot centre, placed polygon)`` with the
        distance taken over the convex pieces (negative inside a piece), i.e. the
        depth of every contact whether or not pymunk has an arbiter for it yet.
        """
        best = -math.inf
        for p in self._robot_list:
            d = min(shape.point_query(p).distance for shape in self.shapes)
            best = max(best, self.radius - d)
        return best if self._robot_list else 0.0

    def escaped(self) -> bool:
        """True when a line separates the polygon's hull from the hull of the robot discs.

        Tested exactly (up to rounding) as ``hull_gap(P(q), robots) > r + contact tolerance``
        (:func:`hull_gap`: the distance between the hull of the placed polygon and the hull
        of the robot centres; the hull of the discs is the latter grown by ``r``). Once it
        holds the polygon can translate to infinity along the separating normal.
        """
        x, y, a = self.pose()
        return self._escaped_at(x, y, a)

    def escaped_at_pose(self, x: float, y: float, theta: float) -> bool:
        """:meth:`escaped` for the polygon placed at ``(x, y, θ)`` (the body is not moved)."""
        return self._escaped_at(float(x), float(y), float(theta))

    # --------------------------------------------------- fast paths (trial loop)
    def _escaped_at(self, x: float, y: float, theta: float) -> bool:
        return self._escape_check(x, y, theta)[0]

    def _escape_check(self, x: float, y: float, theta: float) -> tuple[bool, float, float]:
        """The escape test at pose ``(x, y, θ)``, with how long its "no" provably lasts.

        Returns
        -------
        escaped : bool
            ``hull_gap(P(q), robots) > r + contact tolerance`` (exact, see :func:`hull_gap`).
        centroid_budget, point_budget : float
            When not escaped: the answer stays "no" until the centroid has moved farther than
            ``centroid_budget`` or some point of the polygon farther than ``point_budget``
            (distances summed over steps; ≤ 0: no promise). The gap is 1-Lipschitz in the
            displacement of the polygon's points (each direction's separation changes by at
            most the largest displacement), so a gap ``g`` below the threshold ``t`` stays
            below it for a displacement ``< t − g``. Both budgets are shortened by a rounding
            guard (``coincide`` tolerance).
        """
        if self._robot_hull is None:
            return True, 0.0, 0.0
        guard = self._budget_guard
        # Necessary conditions first (cheap, exact): the centroid lies on the polygon's side
        # of any separating line, so it is outside the robots' hull and at least r + rho
        # (rho: centroid to the polygon hull's boundary) from every robot centre.
        if self._robot_halfplanes:
            m = min(off - nx * x - ny * y for nx, ny, off in self._robot_halfplanes)
            if m > 0.0:
                return False, m - guard, 0.0
        reach = self.radius + self._rho
        d2 = min((px - x) * (px - x) + (py - y) * (py - y) for px, py in self._robot_list)
        if d2 < reach * reach:
            return False, reach - math.sqrt(d2) - guard, 0.0
        # The exact test (hull_gap on the precomputed hulls): edge normals of both hulls first,
        # the vertex-to-edge distance only when those show the hulls disjoint but not far enough.
        t = self._escape_threshold
        A, B = self._body_hull, self._robot_hull
        c, s = math.cos(theta), math.sin(theta)
        rot = np.array([[c, s], [-s, c]])  # row vectors: v @ rot = R(θ) v
        P = A.vertices @ rot
        P += (x, y)
        NA = A.normals @ rot
        g = float(((NA @ B.vertices.T).min(axis=1) - (A.offsets + NA @ (x, y))).max())
        if len(B.normals):
            g = max(g, float(((P @ B.normals.T).min(axis=0) - B.offsets).max()))
        if g > t:
            return True, 0.0, 0.0
        if g > 0.0:
            g = min(
                points_to_segments(P, B.starts, B.vectors, B.sq_lengths),
                points_to_segments(B.vertices, P, A.vectors @ rot, A.sq_lengths),
            )
            if g > t:
                return True, 0.0, 0.0
        return False, 0.0, t - g - guard


def _closest_on_boundary(polygon: Polygon, p: FloatArray, inside: bool = False) -> tuple[float, FloatArray]:
    """Distance from ``p`` to the boundary and the outward direction at the closest point.

    For a point ``inside`` the polygon the direction is still outward (from ``p`` to
    the boundary); callers treat such a distance as negative.
    """
    V = polygon.vertices
    E = polygon.edge_vectors
    L2 = (E * E).sum(axis=1)
    t = np.clip(((p - V) * E).sum(axis=1) / L2, 0.0, 1.0)
    Q = V + t[:, None] * E
    d = np.hypot(*(p - Q).T)
    i = int(np.argmin(d))
    if d[i] > polygon.length_tol("coincide") and not inside:  # (p - Q)/d is noise for d ~ rounding
        return float(d[i]), (p - Q[i]) / d[i]
    if d[i] > 0 and d[i] > polygon.length_tol("coincide"):
        return float(d[i]), (Q[i] - p) / d[i]
    N = polygon.outward_normals
    if 0.0 < t[i] < 1.0:
        return float(d[i]), N[i]
    j = i if t[i] == 0.0 else (i + 1) % polygon.n  # the vertex the point sits on
    n = N[j - 1] + N[j]
    return float(d[i]), n / np.linalg.norm(n)


def build_world(
    polygon: Polygon,
    robots: ArrayLike,
    radius: float,
    settings: PhysicsSettings | None = None,
    *,
    field: ArrayLike | None = None,
) -> World:
    """Place ``polygon`` (initial configuration) among static disc robots in a fresh space.

    Parameters
    ----------
    polygon : Polygon
        Convex or not (non-convex: several convex shapes on one body, union = polygon).
    robots : (k, 2) float
        Robot centres, world frame; any number (0 is allowed: the polygon is free).
    radius : float
        Robot radius ``r ≥ 0`` (scenario units).
    settings : PhysicsSettings, optional
        Default: ``PhysicsSettings.derive(polygon, radius)``.
    field : (2,) float, optional
        Constant acceleration (length / T², e.g. ``(0, −1)``: gravity of magnitude 1) applied to
        the body as the force ``m · field`` at its centroid; default none (``(0, 0)``).

    Returns
    -------
    World

    Raises
    ------
    RobotInsidePolygonError
        A robot centre is inside the polygon, or (when ``radius`` is at least the floor
        radius) a disc overlaps the polygon by more than the contact tolerance.

    Notes
    -----
    When ``radius`` is below ``settings.floor_radius`` the physics uses discs of the
    floor radius; a robot whose disc would then overlap the polygon (in particular a
    robot touching it, like ``a`` and ``b`` of a capture problem with point robots) is
    pushed outward along the normal at its closest boundary point until it touches.
    ``World.robots`` holds the positions used, ``World.input_robots`` the given ones;
    analytic comparisons must use ``World.robots`` and ``World.radius``.
    """
    pts = as_points(robots, "robots") if np.size(robots) else np.zeros((0, 2))
    g = _check_field(field)
    if not (math.isfinite(radius) and radius >= 0):
        raise ValueError(f"robot radius should be finite and >= 0, got {radius}")
    if settings is None:
        settings = PhysicsSettings.derive(polygon, radius)
    r = settings.radius
    tol = polygon.length_tol("contact")
    used = np.array(pts, dtype=float)
    inside = polygon.contains(pts) if len(pts) else np.zeros(0, dtype=bool)
    for i, p in enumerate(pts):
        d, n = _closest_on_boundary(polygon, p, bool(inside[i]))
        if inside[i]:
            if d > tol:
                raise RobotInsidePolygonError(
                    f"robot {i} at {p.tolist()} is inside the polygon (depth {d:.6g})", robot=i, depth=d
                )
            d = -d  # on the boundary within tolerance, rounding put it inside
        if d < r - tol:
            if radius < r:
                used[i] = p + (r - d) * n
            else:
                raise RobotInsidePolygonError(
                    f"robot {i} at {p.tolist()} overlaps the polygon by {r - d:.6g} (> tolerance {tol:.3g})",
                    robot=i,
                    depth=r - d,
                )
    return World(polygon, used, np.array(pts, dtype=float), settings, g)


def _check_field(field: ArrayLike | None) -> tuple[float, float]:
    """``field`` as two finite floats (``None`` → ``(0.0, 0.0)``)."""
    if field is None:
        return (0.0, 0.0)
    # the one field parser; it also turns a -0.0 into 0.0, so a zero field is exactly the default
    return parse_field(field)
