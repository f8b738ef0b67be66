"""The validated input of a cage query and the conservative polygon operations it needs.

A :class:`Scene` is a part ``P`` (any simple polygon, in its initial placement), ``k ≥ 1``
static disc robots of one radius ``r ≥ 0`` and optional fixed polygonal obstacles.
Configurations of the part are ``q = (x, y, θ)`` of its centroid, as everywhere in
:mod:`analytic`: ``P(q) = R(θ)(V − centroid) + (x, y)``.

Configuration obstacles
-----------------------
Write ``P₀ = V − centroid`` (the part about its reference point) and ``G = P₀ ⊕ disc(r)``.
At orientation ``θ`` the part overlaps robot ``i`` (interiors meet) exactly when the
translation ``t`` lies in the open set ``p_i − R(θ) int G`` — the Minkowski sum of the disc
with the reflected, rotated part. It overlaps an obstacle ``O`` when ``t ∈ int(O ⊕ −R(θ)P₀)``.

For an orientation *slice* ``[θ₀, θ₁]`` with mid-angle ``θm`` and half-width ``h``, every
point of ``G`` (radius at most ``ρ + r``, ``ρ`` the part's largest vertex distance from the
centroid) moves by at most ``δ = (ρ + r) · 2 sin(h / 2)`` between ``θm`` and any ``θ`` of the
slice. Hence, with ``E ⊖`` erosion and ``⊕`` dilation,

* ``p_i − R(θm) (G ⊖ δ)`` is forbidden at **every** ``θ`` of the slice (under-approximation of
  the forbidden set, used for ``captured`` proofs), and
* ``p_i − R(θm) (G ⊕ δ)`` contains the forbidden set of **every** ``θ`` of the slice
  (over-approximation, used for ``escapes`` paths),

and likewise for obstacles with ``P₀ ⊖ δ_P`` / ``P₀ ⊕ δ_P`` (``δ_P = ρ · 2 sin(h/2)``).
``G ⊖ δ ⊇ P₀ ⊕ disc(r − δ)`` (a negative radius meaning erosion of ``P₀``), which is what
is computed. Arcs are polygonised on the safe side (:func:`safe_buffer`).

Contact is not collision: a robot may touch the part at the start. The start must be
collision-free up to ``TOL.contact · D`` (the tolerance scenario files are typed to).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Sequence, cast

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from ..errors import (
    InputShapeError,
    NonFiniteError,
    NoRobotsError,
    ObstacleOverlapError,
    RobotInsidePolygonError,
)
from ..polygon import Polygon, as_points

__all__ = ["Scene", "safe_buffer", "quad_segs_for", "hulls_disjoint", "minkowski_sum"]

FloatArray = NDArray[np.float64]


def quad_segs_for(radius: float, error: float) -> int:
    """Segments per quarter circle so that GEOS's chords of a circle of ``radius`` stay within ``error``.

    GEOS may let one chord subtend up to 1.5 × its nominal step ``π / (2 q)``
    (see :meth:`analytic.Polygon.offset_error`), so the bound uses that.
    """
    if radius <= 0 or error >= radius:
        return 1
    # sagitta of a chord subtending 1.5 step: R (1 - cos(0.75 step)) <= error
    step = 2.0 * math.acos(max(-1.0, 1.0 - error / radius)) / 1.5
    return int(min(1 << 12, max(1, math.ceil((math.pi / 2) / max(step, 1e-12)))))


def safe_buffer(geom: BaseGeometry, distance: float, *, inner: bool, error: float) -> BaseGeometry:
    """Dilation (``distance > 0``) or erosion (``< 0``) of ``geom`` by a disc, on a chosen safe side.

    Parameters
    ----------
    geom : shapely geometry (polygonal)
    distance : float
        Signed radius of the disc (length unit).
    inner : bool
        True: the result is contained in the exact Minkowski dilation/erosion;
        False: the result contains it.
    error : float
        Largest distance (length unit) between the result and the exact set.

    Notes
    -----
    GEOS replaces arcs by chords whose vertices lie on the circle, so its positive
    buffer is inside the exact dilation and its negative buffer contains the exact
    erosion. The other side is reached by scaling the radius by ``1 / cos(0.75 step)``
    so the chords clear the circle.
    """
    if distance == 0 or geom.is_empty:
        return geom
    R = abs(float(distance))
    q = quad_segs_for(R, error)
    scale = 1.0 / math.cos(0.75 * (math.pi / 2) / q)
    if distance > 0:
        d = R if inner else R * scale
    else:
        d = -(R * scale) if inner else -R
    return geom.buffer(d, quad_segs=q, join_style="round")


def minkowski_sum(a: BaseGeometry, b: BaseGeometry) -> BaseGeometry:
    """Exact Minkowski sum of two polygonal geometries (via triangulations; empty if either is)."""
    if a.is_empty or b.is_empty:
        return shapely.Polygon()
    ta = _triangles(a)
    tb = _triangles(b)
    pieces = []
    for x in ta:
        for y in tb:
            pts = (x[:, None, :] + y[None, :, :]).reshape(-1, 2)
            pieces.append(shapely.MultiPoint(pts).convex_hull)
    return shapely.union_all(pieces)


def _triangles(g: BaseGeometry) -> list[FloatArray]:
    tris = shapely.constrained_delaunay_triangles(g)
    return [np.asarray(t.exterior.coords)[:3] for t in getattr(tris, "geoms", [tris]) if not t.is_empty and t.area > 0]


def hulls_disjoint(part_vertices: FloatArray, robots: FloatArray, radius: float, obstacles: Sequence[FloatArray] = ()) -> bool:
    """True when the part's convex hull and the convex hull of the robot discs and obstacles are disjoint.

    This is the harness's escape test: a separating line exists, the part translates away.
    The hull of the discs is the hull of their centres grown by ``radius`` (exact distance test).
    """
    ph = shapely.MultiPoint(part_vertices).convex_hull
    pts = [np.asarray(robots, dtype=float)] + [np.asarray(o, dtype=float) for o in obstacles]
    if obstacles:
        # the hull of discs ∪ polygons: hull of (centres ⊕ disc) ∪ polygon vertices; test by distance
        centres_hull = shapely.MultiPoint(np.vstack(pts)).convex_hull
        # conservative: grow the whole hull by the radius (contains the exact hull of the union)
        return bool(shapely.distance(ph, centres_hull) > radius)
    centres_hull = shapely.MultiPoint(pts[0]).convex_hull
    return bool(shapely.distance(ph, centres_hull) > radius)


@dataclass(frozen=True, eq=False)
class Scene:
    """A validated cage query: part, robots, radius and obstacles.

    Build it with :meth:`build`, which validates.

    Attributes
    ----------
    polygon : Polygon
        The part in its initial placement.
    robots : (k, 2) float
        Disc centres (world frame).
    radius : float
        Robot radius ``r ≥ 0``.
    obstacles : tuple of (m_j, 2) float
        Fixed obstacle polygons (world frame, counter-clockwise).
    """

    polygon: Polygon
    robots: FloatArray
    radius: float
    obstacles: tuple[FloatArray, ...] = field(default=())

    @classmethod
    def build(cls, polygon: Any, robots: ArrayLike, radius: float = 0.0, obstacles: Sequence[Any] = ()) -> "Scene":
        """Validate the input of :func:`analytic.verify_cage`.

        Raises
        ------
        NoRobotsError
            ``robots`` is empty.
        InputShapeError, NonFiniteError
            Malformed or non-finite robots, radius or vertices.
        SelfIntersectionError, TooFewVerticesError, ZeroAreaError
            The part (or an obstacle) is not a simple polygon.
        RobotInsidePolygonError
            A robot disc overlaps the part by more than ``TOL.contact · D`` at the start.
        ObstacleOverlapError
            An obstacle overlaps the part at the start.
        """
        P = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
        raw = np.asarray(robots, dtype=object) if not isinstance(robots, np.ndarray) else robots
        if getattr(raw, "size", 1) == 0:
            raise NoRobotsError("a cage query needs at least one robot, got none", count=0)
        R = as_points(robots, "robots", min_rows=1)
        try:
            r = float(radius)
        except (TypeError, ValueError) as exc:
            raise InputShapeError(f"radius should be a number, got {radius!r:.40}", expected="float >= 0", got=repr(radius)) from exc
        if not math.isfinite(r):
            raise NonFiniteError(f"radius = {r} is not finite", index=0, value=r)
        if r < 0:
            raise InputShapeError(f"radius should be >= 0, got {r}", expected=">= 0", got=r)
        obs = tuple(
            (o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices.copy() for o in obstacles
        )
        scene = cls(P, R, r, obs)
        scene._check_start()
        return scene

    def _check_start(self) -> None:
        P = self.polygon
        tol = self.contact_tol
        sd = P.signed_distance(self.robots)
        for i, (p, s) in enumerate(zip(self.robots, sd)):
            depth = self.radius - float(s)
            if depth > tol:
                raise RobotInsidePolygonError(
                    f"robot {i} at {p.tolist()} overlaps the part at the start (distance {float(s):.6g} from P, "
                    f"radius {self.radius:.6g}, depth {depth:.3g} > tolerance {tol:.3g})",
                    robot=i,
                    depth=depth,
                    point=p.tolist(),
                )
        part = P.to_shapely()
        for j, o in enumerate(self.obstacles):
            area = float(part.intersection(shapely.Polygon(o)).area)
            if area > tol * P.diameter:
                raise ObstacleOverlapError(
                    f"obstacle {j} overlaps the part at the start (common area {area:.3g})", obstacle=j, area=area
                )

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
        """Largest distance of a part vertex from the centroid."""
        return float(np.max(np.hypot(self.local[:, 0], self.local[:, 1])))

    @cached_property
    def part0(self) -> shapely.Polygon:
        """``P₀`` as a shapely polygon."""
        return shapely.Polygon(self.local)

    @cached_property
    def obstacle_geoms(self) -> tuple[shapely.Polygon, ...]:
        return tuple(shapely.Polygon(o) for o in self.obstacles)

    @cached_property
    def box(self) -> tuple[float, float, float, float]:
        """A box of translations holding every configuration obstacle, with room to spare.

        Its corners are outside ``hull(robots ⊕ r ∪ obstacles) ⊕ −R(θ) hull(P₀)`` for every θ,
        so a translation near a corner is an escape (hull-disjoint) pose.
        """
        pts = [self.robots] + list(self.obstacles)
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        pad = 1.6 * (self.rho + self.radius) + 0.25 * self.D
        return (float(lo[0] - pad), float(lo[1] - pad), float(hi[0] + pad), float(hi[1] + pad))

    @cached_property
    def start_part(self) -> tuple[shapely.Polygon, BaseGeometry]:
        """The part at the start and the part eroded by the contact tolerance (prepared)."""
        part = shapely.Polygon(self.polygon.vertices)
        inner = part.buffer(-self.contact_tol)
        shapely.prepare(part)
        shapely.prepare(inner)
        return part, inner

    def delta(self, half_width: float, with_radius: bool = True) -> float:
        """Largest displacement of a point of ``G`` (``P₀`` if not ``with_radius``) within ``half_width`` of rotation."""
        R = self.rho + (self.radius if with_radius else 0.0)
        return R * 2.0 * math.sin(min(abs(half_width), math.pi) / 2.0)

    def placed(self, pose: Sequence[float] | FloatArray) -> FloatArray:
        """(n, 2) float: the part's vertices at ``pose = (x, y, θ)``."""
        x, y, th = (float(v) for v in pose)
        c, s = math.cos(th), math.sin(th)
        L = self.local
        return cast("FloatArray", np.c_[c * L[:, 0] - s * L[:, 1] + x, s * L[:, 0] + c * L[:, 1] + y])

    def escaped(self, pose: Sequence[float]) -> bool:
        """The harness's escape test at ``pose``: part hull disjoint from the hull of robots and obstacles."""
        return hulls_disjoint(self.placed(pose), self.robots, self.radius, self.obstacles)
