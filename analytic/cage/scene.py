"""The validated input of a cage query: a :class:`~analytic.cage.part.Part` plus robots and obstacles.

A :class:`Scene` is a part ``P`` (any simple polygon, in its initial placement) with the robot
radius ``r ≥ 0`` (together a :class:`~analytic.cage.part.Part`, which owns the shapes and caches),
``k ≥ 1`` static disc robots and optional fixed polygonal obstacles. :meth:`Scene.with_robots`
gives the same part and obstacles with other robots (sharing the part's caches).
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
is computed. Arcs are polygonised on the safe side (:func:`~analytic.cage.shapes.safe_buffer`).

Contact is not collision: a robot may touch the part at the start. The start must be
collision-free up to ``TOL.contact · D`` (the tolerance scenario files are typed to).

Escape test
-----------
:meth:`Scene.escaped` is the harness's test at one pose (shapely hulls, as the physics checks
it); :meth:`Scene.escaped_many` gives its answers at many poses at once (a separating-axis test
over the hull edge normals and vertex–edge distances in numpy, the near-ties asked of
:meth:`Scene.escaped`), as the cut of an escape path needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from ..errors import InputShapeError
from ..polygon import Polygon
from ..tolerance import RES
from .part import Part, as_robots, hull_vertices
from .shapes import minkowski_sum, quad_segs_for, safe_buffer

__all__ = ["Scene", "safe_buffer", "quad_segs_for", "hulls_disjoint", "hull_vertices", "hull_separation", "minkowski_sum"]

FloatArray = NDArray[np.float64]


def hulls_disjoint(part_vertices: FloatArray, robots: FloatArray, radius: float, obstacles: Sequence[FloatArray] = ()) -> bool:
    """True when the part's convex hull and the convex hull of the robot discs and obstacles are disjoint.

    This is the harness's escape test: a separating line exists, the part translates away.
    The hull of the discs and obstacle polygons is contained in the hull of the centres and
    obstacle vertices grown by ``radius``, so a distance above ``radius`` from that hull is
    disjointness (exact for discs alone, conservative with obstacles).
    """
    ph = shapely.MultiPoint(part_vertices).convex_hull
    pts = np.vstack([np.asarray(robots, dtype=float).reshape(-1, 2)] + [np.asarray(o, dtype=float) for o in obstacles])
    return bool(shapely.distance(ph, shapely.MultiPoint(pts).convex_hull) > radius)


def _point_segment(px: Any, py: Any, ax: Any, ay: Any, bx: Any, by: Any) -> FloatArray:
    """Distance of points ``(px, py)`` from segments ``[(ax, ay), (bx, by)]`` (coordinate arrays, broadcast)."""
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    wx, wy = px - ax, py - ay
    t = np.minimum(np.maximum((wx * ex + wy * ey) / np.where(ee > 0, ee, 1.0), 0.0), 1.0)  # a zero-length edge: its point
    dx, dy = wx - t * ex, wy - t * ey
    out: FloatArray = np.sqrt(dx * dx + dy * dy)
    return out


def hull_separation(A: FloatArray, B: FloatArray, distances: bool = True) -> tuple[FloatArray, FloatArray]:
    """Separating-axis gap and vertex–edge distance of convex polygons ``A`` from one convex set ``B``.

    Parameters
    ----------
    A : (p, h, 2) float
        ``p`` convex polygons, counter-clockwise, ``h ≥ 3`` vertices each (no closing repeat).
    B : (b, 2) float
        One convex hull as :func:`hull_vertices` gives it (a point, a segment or a
        counter-clockwise polygon).
    distances : bool
        False: ``dist`` is not computed (returned empty), ``sat`` alone.

    Returns
    -------
    sat : (p,) float
        The largest gap along the outward edge normals of ``A`` and ``B``: positive exactly when
        ``A[j]`` and ``B`` are disjoint (separating-axis theorem), and then at most their distance.
    dist : (p,) float
        The least distance between a vertex of one and an edge of the other: their distance
        (length unit) when they are disjoint.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1, 2)
    # contiguous (p, h) coordinate planes; B is small (robot centres, obstacle vertices): loop over it
    ax, ay = np.ascontiguousarray(A[:, :, 0]), np.ascontiguousarray(A[:, :, 1])
    cx, cy = np.concatenate([ax[:, 1:], ax[:, :1]], axis=1), np.concatenate([ay[:, 1:], ay[:, :1]], axis=1)  # np.roll's, cheaper
    nx, ny = cy - ay, ax - cx  # outward normals of a counter-clockwise polygon
    ln = np.sqrt(nx * nx + ny * ny)
    ln[ln == 0] = 1.0
    nx, ny = nx / ln, ny / ln
    base = nx * ax + ny * ay
    # B is small (robot centres, obstacle vertices): broadcast over it (the same values as a loop over it)
    Bx, By = B[:, 0], B[:, 1]
    least = (nx[:, :, None] * Bx + ny[:, :, None] * By - base[:, :, None]).min(axis=2)  # along A's normals: B's least offset
    sat = least.max(axis=1)
    if len(B) >= 3:
        edges = list(zip(B.tolist(), np.roll(B, -1, axis=0).tolist()))
    elif len(B) == 2:
        edges = [(B[0].tolist(), B[1].tolist())]
    else:
        edges = [(B[0].tolist(), B[0].tolist())]
    normals: list[tuple[float, float, float]] = []
    if len(B) >= 2:
        for (x0, y0), (x1, y1) in edges if len(B) >= 3 else edges + [(edges[0][1], edges[0][0])]:
            fx, fy = x1 - x0, y1 - y0
            lf = math.hypot(fx, fy)
            if lf > 0:
                normals.append((fy / lf, -fx / lf, (fy * x0 - fx * y0) / lf))
    if normals:  # along B's normals: A's least offset
        Nm = np.array(normals)
        sat = np.maximum(sat, ((Nm[:, 0] * ax[:, :, None] + Nm[:, 1] * ay[:, :, None]).min(axis=1) - Nm[:, 2]).max(axis=1))
    if not distances:
        return np.asarray(sat, dtype=float), np.zeros(0)
    E0 = np.array([e[0] for e in edges])
    E1 = np.array([e[1] for e in edges])
    A3x, A3y = ax[:, :, None], ay[:, :, None]
    dist = np.minimum(
        _point_segment(A3x, A3y, E0[:, 0], E0[:, 1], E1[:, 0], E1[:, 1]).min(axis=(1, 2)),  # A's vertices to B's edges
        _point_segment(Bx, By, A3x, A3y, cx[:, :, None], cy[:, :, None]).min(axis=(1, 2)),  # B's vertices to A's edges
    )
    return np.asarray(sat, dtype=float), np.asarray(dist, dtype=float)


def part_of(polygon: Any, radius: float | None) -> Part:
    """``polygon`` as a :class:`Part`: a given ``Part`` (whose radius ``radius``, if given, must equal), or a new one.

    Raises
    ------
    InputShapeError
        A ``Part`` was given with a different ``radius``.
    """
    if isinstance(polygon, Part):
        if radius is not None and float(radius) != polygon.radius:
            raise InputShapeError(
                f"radius {radius!r} differs from the given Part's radius {polygon.radius!r}", expected=polygon.radius, got=radius
            )
        return polygon
    return Part(polygon, 0.0 if radius is None else radius)


@dataclass(frozen=True, eq=False)
class Scene:
    """A validated cage query: a part (with the robot radius), robots and obstacles.

    Build it with :meth:`build`, which validates, and vary the robots with :meth:`with_robots`.

    Attributes
    ----------
    part : Part
        The polygon and robot radius with their cached shapes (shared by scenes on one part).
    robots : (k, 2) float
        Disc centres (world frame).
    obstacles : tuple of (m_j, 2) float
        Fixed obstacle polygons (world frame, counter-clockwise).
    obstacle_geoms : tuple of shapely Polygon
        The obstacles as shapely polygons (built from ``obstacles`` when not given).

    Constructing a ``Scene`` directly skips the start checks of :meth:`build`.
    """

    part: Part
    robots: FloatArray
    obstacles: tuple[FloatArray, ...] = field(default=())
    obstacle_geoms: tuple[shapely.Polygon, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if len(self.obstacle_geoms) != len(self.obstacles):  # built from the vertex arrays unless given
            object.__setattr__(self, "obstacle_geoms", tuple(shapely.Polygon(o) for o in self.obstacles))

    @classmethod
    def build(
        cls, polygon: Any, robots: ArrayLike, radius: float | None = None, obstacles: Sequence[Any] = (), *, allow_empty: bool = False
    ) -> "Scene":
        """Validate the input of :func:`analytic.verify_cage`.

        Parameters
        ----------
        polygon : Part, Polygon or (n, 2) array
            A :class:`Part` is used as it is (its caches shared); otherwise a new one is built.
        robots : (k, 2) float
        radius : float, optional
            Robot radius (default 0, or the given ``Part``'s radius).
        obstacles : sequence of polygons
        allow_empty : bool
            Accept ``k = 0`` (a scene of fixed robots that :meth:`with_robots` completes).

        Raises
        ------
        NoRobotsError
            ``robots`` is empty (and not ``allow_empty``).
        InputShapeError, NonFiniteError
            Malformed or non-finite robots, radius or vertices; a ``Part`` with another radius.
        SelfIntersectionError, TooFewVerticesError, ZeroAreaError
            The part (or an obstacle) is not a simple polygon.
        RobotInsidePolygonError
            A robot disc overlaps the part by more than ``TOL.contact · D`` at the start.
        ObstacleOverlapError
            An obstacle overlaps the part at the start.
        """
        part = part_of(polygon, radius)
        R = as_robots(robots, allow_empty=allow_empty)
        obs = tuple((o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices.copy() for o in obstacles)
        part.check_robots(R)
        part.check_obstacles(obs)
        return cls(part, R, obs)

    def with_robots(self, robots: ArrayLike, *, check: bool = True) -> "Scene":
        """The same part and obstacles with ``robots`` (``(k, 2)``) instead; the part's caches are shared.

        ``check`` validates the robots' start as :meth:`build` does (skip it only for robots
        already known to be valid placements).
        """
        R = as_robots(robots)
        if check:
            self.part.check_robots(R)
        return Scene(self.part, R, self.obstacles, self.obstacle_geoms)

    # ------------------------------------------------------------------ the part's, for convenience
    @property
    def polygon(self) -> Polygon:
        """The part in its initial placement."""
        return self.part.polygon

    @property
    def radius(self) -> float:
        """Robot radius ``r ≥ 0``."""
        return self.part.radius

    @property
    def D(self) -> float:
        """The part's diameter (scale of every tolerance)."""
        return self.part.D

    @property
    def contact_tol(self) -> float:
        """Penetration below which a touch is contact, not collision (``TOL.contact · D``)."""
        return self.part.contact_tol

    @property
    def margin(self) -> float:
        """Proof safety margin ``μ = TOL.cage · D`` (see :class:`analytic.Tolerance`)."""
        return self.part.margin

    @property
    def start(self) -> FloatArray:
        """(3,) float: the start pose ``(x, y, 0)`` of the centroid."""
        return self.part.start

    @property
    def local(self) -> FloatArray:
        """(n, 2) float: ``P₀ = V − centroid``."""
        return self.part.local

    @property
    def rho(self) -> float:
        """Largest distance of a part vertex from the centroid."""
        return self.part.rho

    @property
    def part0(self) -> shapely.Polygon:
        """``P₀`` as a shapely polygon."""
        return self.part.part0

    @property
    def start_part(self) -> tuple[shapely.Polygon, BaseGeometry]:
        """The part at the start and the part eroded by the contact tolerance (prepared)."""
        return self.part.start_part

    def delta(self, half_width: float, with_radius: bool = True) -> float:
        """:meth:`Part.delta`: the most a point of ``G`` (``P₀``) moves within ``half_width`` of rotation."""
        return float(self.part.delta(half_width, with_radius))

    def placed(self, pose: Sequence[float] | FloatArray) -> FloatArray:
        """(n, 2) float: the part's vertices at ``pose = (x, y, θ)``."""
        return self.part.placed(pose)

    # ------------------------------------------------------------------ the scene's own
    @cached_property
    def obstacles_key(self) -> bytes:
        """The obstacles' coordinates as bytes (with the fixed robots', keys the part's fixed-robot unions)."""
        return b"".join(b"|" + np.ascontiguousarray(o, dtype=float).tobytes() for o in self.obstacles)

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

    def escaped(self, pose: Sequence[float]) -> bool:
        """The harness's escape test at ``pose``: part hull disjoint from the hull of robots and obstacles."""
        return hulls_disjoint(self.placed(pose), self.robots, self.radius, self.obstacles)

    @cached_property
    def local_edges(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The edges of ``P₀`` as five (n,) arrays: start points ``ax, ay``, vectors ``ex, ey`` and ``|e|²``
        (for the vectorised clearances of :mod:`.legs`)."""
        return self.part.edge_arrays[:5]

    @cached_property
    def hulls(self) -> tuple[FloatArray, FloatArray]:
        """The part's hull about its centroid (``(h, 2)``, counter-clockwise) and the hull of the robot
        centres and obstacle vertices (:func:`hull_vertices`): the two sides of :meth:`escaped`."""
        pts = np.vstack([self.robots] + [np.asarray(o, dtype=float) for o in self.obstacles]) if self.obstacles else self.robots
        return self.part.hull, hull_vertices(pts)

    @cached_property
    def translation_sat(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The separating-axis gap of :func:`hull_separation` for the part's hull translated by ``t``
        (θ = 0), as ``max(max(a − N t), max(b + M t))``: returns ``(a, N, b, M)``, the hull's unit outward
        normals ``N`` (``(h, 2)``) with their offsets ``a`` (``(h,)``), and those of the robots' hull
        ``M`` (``(e, 2)``, none for a single point) with ``b`` (``(e,)``)."""
        H, B = self.hulls
        E = np.concatenate([H[1:], H[:1]]) - H
        N = np.column_stack([E[:, 1], -E[:, 0]])
        ln = np.sqrt(N[:, 0] * N[:, 0] + N[:, 1] * N[:, 1])
        ln[ln == 0] = 1.0
        N = N / ln[:, None]
        a = (N @ B.T).min(axis=1) - np.einsum("ij,ij->i", N, H)
        if len(B) >= 2:
            F = (np.concatenate([B[1:], B[:1]]) - B) if len(B) >= 3 else np.array([B[1] - B[0], B[0] - B[1]])
            S = B if len(B) >= 3 else np.array([B[0], B[1]])
            lf = np.hypot(F[:, 0], F[:, 1])
            keep = lf > 0
            M = np.column_stack([F[keep, 1], -F[keep, 0]]) / lf[keep, None]
            off = np.einsum("ij,ij->i", M, S[keep])
            b = (M @ H.T).min(axis=1) - off
        else:
            M, b = np.zeros((0, 2)), np.zeros(0)
        return a, N, b, M

    def escaped_many(self, poses: ArrayLike) -> NDArray[np.bool_]:
        """(p,) bool: :meth:`escaped` at each of the ``(p, 3)`` poses, the same answers, vectorised.

        The part's hull at a pose is its hull about the centroid, placed. A separating-axis test
        over the edge normals of both hulls and the vertex–edge distances decide every pose whose
        figures are farther than ``RES.escape_band`` times the scene's coordinate scale from a
        tie (touching hulls, or a gap equal to ``r``); those few poses are asked of
        :meth:`escaped` itself.
        """
        Q = np.asarray(poses, dtype=float).reshape(-1, 3)
        if not len(Q):
            return np.zeros(0, dtype=bool)
        H, B = self.hulls
        if not np.any(Q[:, 2]):  # translations at θ = 0: the gap from the hulls' normals, computed once
            a, N, b, M = self.translation_sat
            T = Q[:, :2]
            sat: FloatArray = (a[None, :] - T @ N.T).max(axis=1)
            if len(b):
                sat = np.maximum(sat, (b[None, :] + T @ M.T).max(axis=1))
            A = H[None, :, :] + T[:, None, :]
        else:
            c, s = np.cos(Q[:, 2])[:, None], np.sin(Q[:, 2])[:, None]
            A = np.stack([c * H[None, :, 0] - s * H[None, :, 1] + Q[:, 0:1], s * H[None, :, 0] + c * H[None, :, 1] + Q[:, 1:2]], axis=2)
            sat, _ = hull_separation(A, B, distances=False)
        scale = self.D + float(np.max(np.abs(B))) + float(np.max(np.abs(Q[:, :2])))
        eps = RES.escape_band * scale
        r = self.radius
        apart = sat > eps
        # sat is at most the distance of disjoint hulls: above r + 2 eps, the distance (computed to far
        # better than eps) is above r + eps, so the vertex–edge distances are needed below that only
        dist = np.full(len(Q), np.inf)
        need = np.flatnonzero(apart & (sat <= r + 2.0 * eps))
        if len(need):
            dist[need] = hull_separation(A[need], B)[1]
        yes = apart & (dist > r + eps)
        sure = yes | (sat < -eps) | (apart & (dist < r - eps))
        out: NDArray[np.bool_] = yes.copy()
        for k in np.flatnonzero(~sure).tolist():
            out[k] = self.escaped(Q[k])
        return out
