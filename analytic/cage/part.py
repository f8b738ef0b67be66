"""The part of a cage query: a polygon and the robots' radius, with every shape derived from them.

A :class:`Part` is what every query on one polygon and radius shares: the part about its
centroid ``P₀``, its reach ``ρ``, the grown part ``G = P₀ ⊕ disc(r)`` and, per orientation
slice width, the turned (common / swept) shapes the slice evaluators build configuration
obstacles from, plus the union of a fixed set of robots' obstacles per slice (cage regions and
energy maps vary one robot only). The caches belong to the object: build one ``Part`` and pass
it to :func:`analytic.verify_cage` (or any query of :mod:`analytic.cage`) to reuse them across
queries; drop it (or :meth:`Part.clear`) to free them. Nothing is kept at module level.

A ``Part`` pickles to its polygon and radius only (a worker rebuilds the caches it needs), so
it can be shipped to process pools and Ray workers.

The two point-movement bounds of :mod:`analytic.cage` live here, written once:

* :meth:`Part.delta` — the most a point of ``G`` (or ``P₀``) moves while the part turns by up
  to ``h`` about its centroid: ``δ = R · 2 sin(h / 2)``, the chord of the arc;
* :func:`pose_steps` (:meth:`Part.steps`) — the most any point of the part moves between
  consecutive poses of a path when each leg is a straight interpolation: ``|Δt| + ρ |Δθ|``.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Any, Sequence, cast

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from ..errors import InputShapeError, NonFiniteError, NoRobotsError, ObstacleOverlapError, RobotInsidePolygonError
from ..polygon import Polygon, as_points
from .shapes import Rings, common_shape, convex_rings, quad_segs_for, rings_of, safe_buffer, swept_shape

__all__ = ["Part", "as_robots", "pose_steps", "shape_half", "HALF_BITS", "ARC_FRACTION", "ARC_FLOOR", "GROWN_ARC", "GROWN_ARC_FLOOR", "PART_CACHE_ENTRIES"]

FloatArray = NDArray[np.float64]

#: Arc polygonisation error of the slice shapes, as a fraction of the slice's displacement bound δ ...
ARC_FRACTION = 0.2
#: ... and at least this fraction of the contact tolerance ``TOL.contact · D``.
ARC_FLOOR = 0.05
#: Arc error of the grown part ``G`` as a fraction of the proof margin μ (``check_proof`` builds the same polygon) ...
GROWN_ARC = 0.1
#: ... and, for the under-approximation's circumscribed arcs, at least this fraction of the radius.
GROWN_ARC_FLOOR = 1e-3
#: Entries kept in each of a part's caches before that cache is emptied (bounds memory under varied
#: erosions and robots).
PART_CACHE_ENTRIES = 2048
#: The turned shapes are built (and cached) for the slice half-width rounded up to this many
#: significant bits (:func:`shape_half`): partitions that reach one width by different sums of
#: floating-point boundaries then share one shape.
HALF_BITS = 30


def shape_half(half: float) -> float:
    """The half-width ``h' ≥ half`` (radians) the turned shapes of a slice of half-width ``half`` are built for.

    ``half`` rounded **up** to :data:`HALF_BITS` significant bits (``h' − h ≤ 2^-29 h``). Sound for
    both modes: the common shape ``∩_{|φ| ≤ h'}`` of a wider turn lies inside that of ``h`` (a
    smaller forbidden set, still forbidden at every θ of the slice), the swept shape ``∪_{|φ| ≤ h'}``
    holds that of ``h`` (a larger obstacle, still holding every θ's). Half-widths that differ by a
    few ulps (a slice width reached by different floating-point boundaries) share one ``h'``.
    """
    h = float(half)
    if not (h > 0 and math.isfinite(h)):
        return h
    _, e = math.frexp(h)  # h = m · 2^e, 0.5 ≤ m < 1
    grid = math.ldexp(1.0, e - HALF_BITS)
    return math.ceil(h / grid) * grid


class Part:
    """A validated part and robot radius, owning the shapes (and their caches) every query on it needs.

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
        The part, any simple polygon, in its initial placement.
    radius : float
        Radius ``r ≥ 0`` of every robot disc (0: point robots).

    Raises
    ------
    InputShapeError, NonFiniteError
        ``radius`` is not a finite number ``≥ 0``.
    SelfIntersectionError, TooFewVerticesError, ZeroAreaError
        ``polygon`` is not a simple polygon.

    Examples
    --------
    >>> from analytic import verify_cage
    >>> from analytic.cage import Part
    >>> part = Part([(0, 0), (1, 0), (1, 1), (0, 1)], radius=0.0)
    >>> cage = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]
    >>> verify_cage(part, cage).status.value   # the second query on ``part`` reuses its shapes
    'captured'
    """

    def __init__(self, polygon: Any, radius: float = 0.0) -> None:
        self.polygon: Polygon = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
        self.radius: float = _check_radius(radius)
        self._init_caches()

    def _init_caches(self) -> None:
        #: (mode, half-width, extra) → rings of the common (over) / swept (under) grown part
        self._robot: dict[tuple[str, float, float], Rings] = {}
        #: (mode, half-width) → common / swept ``P₀`` (obstacles)
        self._obstacle: dict[tuple[str, float], BaseGeometry] = {}
        #: mode → ``G`` (over: inscribed arcs; under: circumscribed arcs)
        self._grown: dict[str, BaseGeometry] = {}
        #: (fixed robots and obstacles key, mode, θ₀, θ₁) → union of their configuration obstacles
        self._fixed: dict[tuple[bytes, str, float, float], BaseGeometry] = {}
        #: (mode, half-width, extra) → the grown difference body of :meth:`robot_shape`'s hull, and its convexity
        self._convex: dict[tuple[str, float, float], tuple[FloatArray, FloatArray, bool, float]] = {}

    # ------------------------------------------------------------------ pickling: polygon and radius only
    def __getstate__(self) -> dict[str, Any]:
        return {"polygon": self.polygon, "radius": self.radius}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.polygon = state["polygon"]
        self.radius = state["radius"]
        self._init_caches()

    def __repr__(self) -> str:
        return f"Part(n={self.polygon.n}, radius={self.radius:.6g}, cached={self.cached})"

    @property
    def cached(self) -> int:
        """Number of shapes held in this part's caches."""
        return len(self._robot) + len(self._obstacle) + len(self._grown) + len(self._fixed) + len(self._convex)

    def clear(self) -> None:
        """Forget every cached shape (e.g. to time cold queries)."""
        self._init_caches()

    def _room(self, cache: dict[Any, Any]) -> None:
        """Empty ``cache`` once it holds :data:`PART_CACHE_ENTRIES` (each of the part's caches is bounded alone,
        so many queries with other robots do not flush the turned shapes)."""
        if len(cache) >= PART_CACHE_ENTRIES:
            cache.clear()

    # ------------------------------------------------------------------ scale
    @property
    def D(self) -> float:
        """The part's diameter (scale of every tolerance)."""
        return float(self.polygon.diameter)

    @property
    def contact_tol(self) -> float:
        """Penetration below which a touch is contact, not collision (``TOL.contact · D``)."""
        return self.polygon.length_tol("contact")

    @property
    def margin(self) -> float:
        """Proof safety margin ``μ = TOL.cage · D`` (see :class:`analytic.Tolerance`)."""
        return self.polygon.length_tol("cage")

    @cached_property
    def start(self) -> FloatArray:
        """(3,) float: the start pose ``(x, y, 0)`` of the centroid."""
        c = self.polygon.centroid
        return np.array([float(c[0]), float(c[1]), 0.0])

    @cached_property
    def local(self) -> FloatArray:
        """(n, 2) float: ``P₀ = V − centroid``."""
        return np.asarray(self.polygon.vertices - self.polygon.centroid, dtype=float)

    @cached_property
    def rho(self) -> float:
        """Largest distance (length unit) of a part vertex from the centroid."""
        return float(np.max(np.hypot(self.local[:, 0], self.local[:, 1])))

    @cached_property
    def edge_arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
        """The edges of ``P₀`` as seven (n,) arrays: start points ``ax, ay``, vectors ``ex, ey``, ``|e|²``,
        end heights ``ay + ey`` and ``ey > 0`` (for the vectorised clearances of :mod:`.legs`)."""
        A = self.local
        E = np.roll(A, -1, axis=0) - A
        ee = np.maximum(E[:, 0] * E[:, 0] + E[:, 1] * E[:, 1], 1e-300)
        ax, ay, ex, ey = A[:, 0].copy(), A[:, 1].copy(), E[:, 0].copy(), E[:, 1].copy()
        return ax, ay, ex, ey, ee, ay + ey, ey > 0

    @cached_property
    def part0(self) -> shapely.Polygon:
        """``P₀`` as a shapely polygon."""
        return shapely.Polygon(self.local)

    @cached_property
    def start_part(self) -> tuple[shapely.Polygon, BaseGeometry]:
        """The part at the start and the part eroded by the contact tolerance (both prepared)."""
        part = shapely.Polygon(self.polygon.vertices)
        inner = part.buffer(-self.contact_tol)
        shapely.prepare(part)
        shapely.prepare(inner)
        return part, inner

    @cached_property
    def start_edges(self) -> tuple[FloatArray, FloatArray]:
        """The edges of :attr:`start_part`'s two geometries (every ring), each as a ``(4, e)`` float
        array of rows ``x₀, y₀, x₁, y₁`` (the eroded part's may be empty), for the vectorised sweep
        tests of :mod:`.verify`."""
        return _ring_edges(self.start_part[0]), _ring_edges(self.start_part[1])

    @cached_property
    def hull(self) -> FloatArray:
        """(h, 2) float: the convex hull of ``P₀`` (counter-clockwise, :func:`hull_vertices`; read-only)."""
        out = hull_vertices(self.local)
        out.setflags(write=False)
        return out

    # ------------------------------------------------------------------ the two point-movement bounds
    def delta(self, half_width: Any, with_radius: bool = True) -> Any:
        """Largest displacement of a point of ``G`` (``P₀`` if not ``with_radius``) within ``half_width`` of rotation.

        Parameters
        ----------
        half_width : float or (m,) float
            Half-width(s) ``h`` (radians) of the rotation about the centroid.
        with_radius : bool
            Bound the grown part ``G = P₀ ⊕ disc(r)`` (reach ``ρ + r``) rather than ``P₀`` (``ρ``).

        Returns
        -------
        float or (m,) float
            ``R · 2 sin(min(|h|, π) / 2)`` (length unit), a float for a scalar ``half_width``.
        """
        R = self.rho + (self.radius if with_radius else 0.0)
        if np.ndim(half_width) == 0:
            return R * 2.0 * math.sin(min(abs(float(half_width)), math.pi) / 2.0)
        h = np.minimum(np.abs(np.asarray(half_width, dtype=float)), math.pi)
        return R * 2.0 * np.sin(h / 2.0)

    def steps(self, poses: ArrayLike) -> FloatArray:
        """(p − 1,) float: the most any part point moves between consecutive ``(p, 3)`` poses (:func:`pose_steps`)."""
        return pose_steps(poses, self.rho)

    def max_step(self, poses: ArrayLike) -> float:
        """Largest of :meth:`steps` (0 for fewer than two poses)."""
        s = self.steps(poses)
        return float(np.max(s)) if len(s) else 0.0

    # ------------------------------------------------------------------ placements
    def placed(self, pose: Sequence[float] | FloatArray) -> FloatArray:
        """(n, 2) float: the part's vertices at ``pose = (x, y, θ)``."""
        x, y, th = (float(v) for v in pose)
        c, s = math.cos(th), math.sin(th)
        L = self.local
        return cast("FloatArray", np.c_[c * L[:, 0] - s * L[:, 1] + x, s * L[:, 0] + c * L[:, 1] + y])

    def placed_many(self, poses: ArrayLike) -> FloatArray:
        """(p, n, 2) float: the part's vertices at each of the ``(p, 3)`` poses."""
        q = np.asarray(poses, dtype=float).reshape(-1, 3)
        c, s = np.cos(q[:, 2])[:, None], np.sin(q[:, 2])[:, None]
        L = self.local
        x = c * L[None, :, 0] - s * L[None, :, 1] + q[:, 0:1]
        y = s * L[None, :, 0] + c * L[None, :, 1] + q[:, 1:2]
        return np.stack([x, y], axis=2)

    # ------------------------------------------------------------------ start checks
    def check_robots(self, robots: FloatArray) -> None:
        """Raise :class:`RobotInsidePolygonError` if a robot disc overlaps the part by more than ``TOL.contact · D``.

        ``robots`` is ``(k, 2)``, ``k ≥ 0``.
        """
        R = np.asarray(robots, dtype=float).reshape(-1, 2)
        if not len(R):
            return
        tol = self.contact_tol
        sd = self.polygon.signed_distance(R)
        for i, (p, s) in enumerate(zip(R, sd)):
            depth = self.radius - float(s)
            if depth > tol:
                raise RobotInsidePolygonError(
                    f"robot {i} at {p.tolist()} overlaps the part at the start (distance {float(s):.6g} from P, "
                    f"radius {self.radius:.6g}, depth {depth:.3g} > tolerance {tol:.3g})",
                    robot=i,
                    depth=depth,
                    point=p.tolist(),
                )

    def check_obstacles(self, obstacles: Sequence[FloatArray]) -> None:
        """Raise :class:`ObstacleOverlapError` if an obstacle polygon overlaps the part at the start."""
        part = self.polygon.to_shapely()
        tol = self.contact_tol
        for j, o in enumerate(obstacles):
            area = float(part.intersection(shapely.Polygon(o)).area)
            if area > tol * self.D:
                raise ObstacleOverlapError(f"obstacle {j} overlaps the part at the start (common area {area:.3g})", obstacle=j, area=area)

    def valid_placements(self, points: ArrayLike) -> NDArray[np.bool_]:
        """(m,) bool: robot centres ``(m, 2)`` whose disc overlaps the part by at most ``TOL.contact · D``."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ok: NDArray[np.bool_] = self.polygon.signed_distance(pts) >= self.radius - self.contact_tol
        return ok

    # ------------------------------------------------------------------ turned shapes (cached)
    def grown(self, mode: str) -> BaseGeometry:
        """``G = P₀ ⊕ disc(r)``: inscribed arcs within ``0.1 μ`` (``"over"``, as :func:`analytic.check_proof`
        builds it) or circumscribed arcs (``"under"``)."""
        g = self._grown.get(mode)
        if g is None:
            err = GROWN_ARC * self.margin
            if self.radius <= 0:
                g = self.part0
            elif mode == "over":
                g = self.part0.buffer(self.radius, quad_segs=quad_segs_for(self.radius, err), join_style="round")
            else:
                g = safe_buffer(self.part0, self.radius, inner=False, error=max(err, GROWN_ARC_FLOOR * self.radius))
            self._grown[mode] = g
        return g

    def robot_shape(self, mode: str, half: float, extra: float = 0.0) -> Rings:
        """Rings of the common (over) or swept (under) grown part for slices of half-width ``half``.

        ``over``: ``∩_φ R(φ) G`` eroded by the sampling error, the margin μ and ``extra`` — every
        robot piece built from it is forbidden at **every** θ of the slice; ``under``:
        ``∪_φ R(φ) G`` grown by the sampling error and ``extra`` — it holds the robot's obstacle
        of **every** θ of the slice.
        """
        half = shape_half(half)
        key = (mode, half, extra)
        g = self._robot.get(key)
        if g is None:
            self._room(self._robot)
            R = self.rho + self.radius
            err = max(ARC_FRACTION * self.delta(half), ARC_FLOOR * self.contact_tol)
            if mode == "over":
                geom = common_shape(self.grown("over"), half, R, self.margin + extra, err)
            else:
                geom = swept_shape(self.grown("under"), half, R, extra, err)
            g = rings_of(geom)
            self._robot[key] = g
        return g

    def robot_difference(self, mode: str, half: float, extra: float = 0.0) -> tuple[FloatArray, FloatArray, bool, float]:
        """The difference body ``H ⊕ (−H)`` of the convex hull ``H`` of :meth:`robot_shape` ``S``, as half-planes,
        and whether ``S`` is convex (``H = S``, :func:`.shapes.convex_rings`).

        Returns ``(normals (m, 2), offsets (m,), convex, reach)``: the body is ``{x : normals · x ≤ offsets}``
        with unit normals, the offsets already grown by ``TOL.coincide · D``; ``reach`` (length unit) is
        the largest distance of a point of ``S`` from the origin, grown alike (copies farther apart
        than ``2 reach`` are disjoint). Two copies ``R S + p``
        and ``R S + q`` of the shape (one rotation ``R``) can meet only if ``Rᵀ (p − q)`` lies in
        ``S ⊕ (−S) ⊆ H ⊕ (−H)``: a point outside the grown body is a disjoint pair whatever the
        rounding of the copies' coordinates; for a convex ``S`` a point inside is a pair that meets
        (or misses by less than the growth).
        """
        half = shape_half(half)
        key = (mode, half, extra)
        got = self._convex.get(key)
        if got is None:
            self._room(self._convex)
            rings = self.robot_shape(mode, half, extra)
            xy = np.vstack([r[0] for r in rings]) if rings else np.zeros((1, 2))
            h = np.asarray(shapely.get_coordinates(shapely.MultiPoint(xy).convex_hull), dtype=float)
            d = (h[:, None, :] - h[None, :, :]).reshape(-1, 2)
            ring = np.asarray(shapely.get_coordinates(shapely.MultiPoint(d).convex_hull.exterior), dtype=float)
            if shapely.is_ccw(shapely.linearrings(ring)):
                ring = ring[::-1]
            e = np.diff(ring, axis=0)  # clockwise: the outward normal of edge e is (−e_y, e_x)
            L = np.hypot(e[:, 0], e[:, 1])
            keep = L > 0
            normals = np.c_[-e[keep, 1], e[keep, 0]] / L[keep, None]
            offsets = np.einsum("ij,ij->i", normals, ring[:-1][keep]) + self.polygon.length_tol("coincide")
            reach = float(np.max(np.hypot(h[:, 0], h[:, 1]))) + self.polygon.length_tol("coincide")
            got = (normals, offsets, convex_rings(rings), reach)
            self._convex[key] = got
        return got

    def obstacle_shape(self, mode: str, half: float) -> BaseGeometry:
        """Common (over) or swept (under) ``P₀``, to be reflected, rotated and summed with obstacles."""
        half = shape_half(half)
        key = (mode, half)
        g = self._obstacle.get(key)
        if g is None:
            self._room(self._obstacle)
            err = max(ARC_FRACTION * self.delta(half, with_radius=False), ARC_FLOOR * self.contact_tol)
            if mode == "over":
                g = common_shape(self.part0, half, self.rho, self.margin, err)
            else:
                g = swept_shape(self.part0, half, self.rho, 0.0, err)
            self._obstacle[key] = g
        return g

    def fixed_union(self, key: tuple[bytes, str, float, float]) -> BaseGeometry | None:
        """The cached union of fixed robots' (and obstacles') obstacles under ``key`` (see :meth:`keep_fixed_union`)."""
        return self._fixed.get(key)

    def keep_fixed_union(self, key: tuple[bytes, str, float, float], union: BaseGeometry) -> None:
        """Cache ``union`` under ``key = (robots-and-obstacles bytes, mode, θ₀, θ₁)``."""
        self._room(self._fixed)
        self._fixed[key] = union


def hull_vertices(points: ArrayLike) -> FloatArray:
    """(h, 2) float: the convex hull of ``points`` (``(m, 2)``), counter-clockwise, without the closing repeat.

    Degenerate hulls keep their shapely form: one row for a single point, the two end points
    for collinear points.
    """
    g = shapely.convex_hull(shapely.multipoints(np.asarray(points, dtype=float).reshape(-1, 2)))
    if isinstance(g, shapely.Polygon):
        ring = g.exterior
        c = np.asarray(ring.coords, dtype=float)[:-1]
        out: FloatArray = c if shapely.is_ccw(ring) else c[::-1].copy()
        return out
    return np.asarray(shapely.get_coordinates(g), dtype=float)


def _ring_edges(geom: BaseGeometry) -> FloatArray:
    """(4, e) float: the edges ``x₀, y₀, x₁, y₁`` of every ring of a (multi)polygon (read-only)."""
    rings = [r for poly in shapely.get_parts(geom).tolist() for r in [poly.exterior, *poly.interiors]] if not geom.is_empty else []
    pts = [np.asarray(r.coords, dtype=float) for r in rings]
    out = np.concatenate([np.r_["0", c[:-1].T, c[1:].T] for c in pts], axis=1) if pts else np.zeros((4, 0))
    out.setflags(write=False)
    return out


def pose_steps(poses: ArrayLike, rho: float) -> FloatArray:
    """(p − 1,) float: the most any point within ``rho`` of the centroid moves between consecutive ``(p, 3)``
    poses, each leg a straight interpolation of ``(x, y, θ)``: ``|Δt| + ρ |Δθ|`` (length unit)."""
    q = np.asarray(poses, dtype=float).reshape(-1, 3)
    d = np.diff(q, axis=0)
    out: FloatArray = np.hypot(d[:, 0], d[:, 1]) + rho * np.abs(d[:, 2])
    return out


def _check_radius(radius: Any) -> float:
    try:
        r = float(radius)
    except (TypeError, ValueError) as exc:
        raise InputShapeError(f"radius should be a number, got {radius!r:.40}", expected="float >= 0", got=repr(radius)) from exc
    if not math.isfinite(r):
        raise NonFiniteError(f"radius = {r} is not finite", index=0, value=r)
    if r < 0:
        raise InputShapeError(f"radius should be >= 0, got {r}", expected=">= 0", got=r)
    return r


def as_robots(robots: ArrayLike, *, allow_empty: bool = False) -> FloatArray:
    """``robots`` as a validated ``(k, 2)`` float array (``k ≥ 1`` unless ``allow_empty``)."""
    raw = np.asarray(robots, dtype=object) if not isinstance(robots, np.ndarray) else robots
    if getattr(raw, "size", 1) == 0:
        if allow_empty:
            return np.zeros((0, 2))
        raise NoRobotsError("a cage query needs at least one robot, got none", count=0)
    return as_points(robots, "robots", min_rows=1)
