"""Validated simple polygons.

A :class:`Polygon` holds its vertices counter-clockwise in the polygon's *initial
configuration* (world coordinates at θ = 0). Its reference point is the centroid;
a configuration ``q = (x, y, θ)`` places it at ``R(θ)(V − centroid) + (x, y)``.

Examples
--------
>>> P = Polygon.from_points([(0, 0), (0, 1), (1, 1), (1, 0)])   # clockwise input
>>> P.vertices.tolist()                                            # stored CCW
[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
>>> P.area, P.is_convex
(1.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Sequence, cast

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry import Polygon as ShapelyPolygon

from .errors import (
    InputShapeError,
    NonFiniteError,
    NotConvexError,
    SelfIntersectionError,
    TooFewVerticesError,
    ZeroAreaError,
)
from .predicates import orient
from .tolerance import TOL, Tolerance

__all__ = ["Polygon", "as_points", "rotation_matrix"]

FloatArray = NDArray[np.float64]


def rotation_matrix(theta: float) -> FloatArray:
    """The (2, 2) matrix of a counter-clockwise rotation by ``theta`` radians."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def as_points(points: ArrayLike, name: str = "points", *, min_rows: int = 0) -> FloatArray:
    """Validate and return ``points`` as a finite ``(m, 2)`` float array.

    Raises
    ------
    InputShapeError
        When the array is not ``(m, 2)`` (a single ``(2,)`` point is promoted).
    NonFiniteError
        When a coordinate is NaN or infinite.
    """
    try:
        arr = np.array(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputShapeError(
            f"{name} should be an (m, 2) array of numbers, got {points!r:.80}", expected="(m, 2)", got=repr(points)[:80]
        ) from exc
    if arr.ndim == 1 and arr.shape == (2,):
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < min_rows:
        raise InputShapeError(
            f"{name} should have shape (m, 2) with m >= {min_rows}, got shape {arr.shape}",
            expected=f"(m>={min_rows}, 2)",
            got=arr.shape,
        )
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise NonFiniteError(f"{name}[{i}] = {arr[i].tolist()} is not finite", index=i, value=arr[i].tolist())
    return arr


@dataclass(frozen=True, eq=False, repr=False)
class Polygon:
    """A simple polygon, vertices counter-clockwise.

    Build it with :meth:`from_points`, which validates; the constructor trusts
    its input.

    Attributes
    ----------
    vertices : (n, 2) float, read-only
        Counter-clockwise vertices in the initial configuration. Collinear
        vertices are kept (they are legitimate input; predicates treat them
        exactly).
    tol : Tolerance
        The tolerances used with this polygon (relative to :attr:`diameter`).
    """

    vertices: FloatArray
    tol: Tolerance = field(default=TOL)

    # ------------------------------------------------------------------ building
    @classmethod
    def from_points(cls, points: ArrayLike, *, tol: Tolerance = TOL, check_simple: bool = True) -> "Polygon":
        """Validate ``points`` and return a counter-clockwise polygon.

        Consecutive vertices closer than ``tol.coincide * D`` are merged (also
        the closing duplicate of a ring given with ``first == last``).

        Raises
        ------
        InputShapeError, NonFiniteError
            Bad array.
        TooFewVerticesError
            Fewer than 3 distinct vertices.
        ZeroAreaError
            Area below ``tol.area * D**2`` (all vertices collinear).
        SelfIntersectionError
            Two edges cross or overlap; ``edges`` names them.

        Notes
        -----
        Simplicity is decided exactly (exact orientations on a grid of edges) up
        to ``EXACT_SIMPLICITY_LIMIT`` vertices and by GEOS above; GEOS is slow on
        very large, densely folded rings (about 2 s for 10^5 vertices), so a caller
        that *generates* a polygon known to be simple may pass
        ``check_simple=False`` to skip only that test.
        """
        pts = as_points(points, "polygon vertices")
        if len(pts) < 3:
            raise TooFewVerticesError(f"a polygon needs at least 3 vertices, got {len(pts)}", count=len(pts))
        span = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
        eps = tol.coincide * span
        pts = _merge_duplicates(pts, eps)
        if len(pts) < 3:
            raise TooFewVerticesError(
                f"a polygon needs at least 3 distinct vertices, got {len(pts)} after merging duplicates",
                count=len(pts),
            )
        signed = _signed_area(pts)
        if abs(signed) <= tol.area * span * span:
            far = pts[np.argmax(np.linalg.norm(pts - pts[0], axis=1))] - pts[0]
            height = float(np.max(np.abs(far[0] * (pts[:, 1] - pts[0, 1]) - far[1] * (pts[:, 0] - pts[0, 0]))))
            if height > tol.collinear * span * np.linalg.norm(far):
                _check_simple(pts)
            raise ZeroAreaError(
                f"polygon has zero area (|area| = {abs(signed):.3g} <= {tol.area * span * span:.3g})",
                area=abs(signed),
                tolerance=tol.area * span * span,
            )
        if signed < 0:
            pts = np.concatenate([pts[:1], pts[:0:-1]])
        if check_simple:
            _check_simple(pts)
        pts.setflags(write=False)
        return cls(pts, tol)

    @classmethod
    def regular(cls, n: int, radius: float = 1.0, center: Sequence[float] = (0.0, 0.0), phase: float = 0.0) -> "Polygon":
        """A regular ``n``-gon with circumradius ``radius`` (vertex 0 at angle ``phase``)."""
        t = phase + 2 * np.pi * np.arange(n) / n
        return cls.from_points(np.c_[center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)])

    # ---------------------------------------------------------------- properties
    @property
    def n(self) -> int:
        """Number of vertices."""
        return int(self.vertices.shape[0])

    @cached_property
    def edge_vectors(self) -> FloatArray:
        """(n, 2) float: ``v[i+1] - v[i]``; edge ``i`` runs from vertex ``i`` to ``i+1``."""
        return np.roll(self.vertices, -1, axis=0) - self.vertices

    @cached_property
    def edge_lengths(self) -> FloatArray:
        """(n,) float: length of each edge."""
        return np.hypot(self.edge_vectors[:, 0], self.edge_vectors[:, 1])

    @cached_property
    def outward_normals(self) -> FloatArray:
        """(n, 2) float: unit outward normal of each edge (right of the CCW direction)."""
        e = self.edge_vectors / self.edge_lengths[:, None]
        return cast("FloatArray", np.c_[e[:, 1], -e[:, 0]])

    @cached_property
    def turns(self) -> NDArray[np.int64]:
        """(n,) int: exact orientation at each vertex (+1 convex, 0 straight, −1 reflex)."""
        prev = np.roll(self.vertices, 1, axis=0)
        nxt = np.roll(self.vertices, -1, axis=0)
        return np.asarray(orient(prev, self.vertices, nxt))

    @cached_property
    def reflex_vertices(self) -> NDArray[np.int64]:
        """Indices of reflex (concave) vertices, in order."""
        return np.flatnonzero(self.turns < 0)

    @property
    def is_convex(self) -> bool:
        """True when no vertex is reflex (straight vertices are allowed)."""
        return len(self.reflex_vertices) == 0

    @cached_property
    def area(self) -> float:
        """Area (positive)."""
        return _signed_area(self.vertices)

    @cached_property
    def centroid(self) -> FloatArray:
        """(2,) float: area centroid, the polygon's reference point."""
        v = self.vertices - self.vertices[0]
        w = np.roll(v, -1, axis=0)
        cross = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
        c = ((v + w) * cross[:, None]).sum(axis=0) / (3.0 * cross.sum())
        out = c + self.vertices[0]
        out.setflags(write=False)
        return cast("FloatArray", out)

    @cached_property
    def hull_indices(self) -> NDArray[np.int64]:
        """Indices of the convex-hull vertices, counter-clockwise (collinear ones dropped)."""
        return _hull_indices(self.vertices)

    @cached_property
    def diameter(self) -> float:
        """Largest distance between two vertices (the scale ``D`` of every tolerance)."""
        h = self.vertices[self.hull_indices]
        best = 0.0
        for start in range(0, len(h), 2048):
            block = h[start : start + 2048]
            d = ((block[:, None, :] - h[None, :, :]) ** 2).sum(axis=2)
            best = max(best, float(d.max()))
        return math.sqrt(best)

    @cached_property
    def perimeter(self) -> float:
        """Total edge length."""
        return float(self.edge_lengths.sum())

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)``."""
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    def length_tol(self, kind: str = "coincide") -> float:
        """Absolute tolerance of ``kind`` for this polygon (see :class:`Tolerance`)."""
        return self.tol.length(self.diameter, kind)

    # ------------------------------------------------------------------ queries
    def require_convex(self) -> "Polygon":
        """Return ``self`` or raise :class:`NotConvexError` naming the first reflex vertex."""
        if not self.is_convex:
            i = int(self.reflex_vertices[0])
            raise NotConvexError(
                f"polygon is not convex: vertex {i} at {self.vertices[i].tolist()} is reflex",
                vertex=i,
                point=self.vertices[i].tolist(),
            )
        return self

    def to_shapely(self) -> ShapelyPolygon:
        """The polygon as a :class:`shapely.Polygon`."""
        return ShapelyPolygon(self.vertices)

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """(m,) bool: points strictly inside (boundary points are not contained)."""
        pts = as_points(points)
        return np.asarray(shapely.contains_xy(self.to_shapely(), pts[:, 0], pts[:, 1]), dtype=bool)

    def boundary_distance(self, points: ArrayLike) -> FloatArray:
        """(m,) float: Euclidean distance from each point to the boundary."""
        pts = as_points(points)
        ring = shapely.LinearRing(self.vertices)
        return np.asarray(shapely.distance(ring, shapely.points(pts)), dtype=float)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """(m,) float: distance to the boundary, negative inside the polygon."""
        d = self.boundary_distance(points)
        return np.where(self.contains(points), -d, d)

    def placed(self, q: Sequence[float]) -> FloatArray:
        """(n, 2) float: vertices at configuration ``q = (x, y, θ)`` of the centroid."""
        x, y, theta = (float(v) for v in q)
        return cast("FloatArray", (self.vertices - self.centroid) @ rotation_matrix(theta).T + np.array([x, y]))

    @property
    def initial_configuration(self) -> tuple[float, float, float]:
        """``(x, y, θ)`` of the initial placement: the centroid and θ = 0."""
        return (float(self.centroid[0]), float(self.centroid[1]), 0.0)

    # -------------------------------------------------------------- transforms
    def transformed(
        self, rotation: float = 0.0, translation: Sequence[float] = (0.0, 0.0), scale: float = 1.0, mirror: bool = False
    ) -> "Polygon":
        """The polygon mirrored (about the x-axis, first), scaled, rotated about the origin, then translated."""
        v = np.array(self.vertices, dtype=float)
        if mirror:
            v[:, 1] = -v[:, 1]
        v = scale * v @ rotation_matrix(rotation).T + np.asarray(translation, dtype=float)
        return Polygon.from_points(v, tol=self.tol)

    def offset_error(self, r: float, max_error: float | None = None) -> tuple[int, float]:
        """Segments per quarter circle and the Hausdorff error of :meth:`offset` for radius ``r``."""
        if r <= 0:
            return (0, 0.0)
        bound = self.tol.arc * self.diameter if max_error is None else float(max_error)
        # GEOS splits an arc of angle α into round(α / δ) chords (δ = π / (2 quad_segs)), so a
        # chord may subtend up to 1.5 δ. A chord of the circle of radius r' subtending 1.5 δ is
        # at distance r' cos(0.75 δ) from the centre: r' = r / cos(0.75 δ) keeps every chord
        # outside radius r, and the error is r' − r = r (sec(0.75 δ) − 1) ≤ bound.
        quad_segs = 1
        while r * (1.0 / math.cos(0.75 * (math.pi / 2) / quad_segs) - 1.0) > bound and quad_segs < 1 << 16:
            quad_segs = max(quad_segs + 1, int(quad_segs * 1.25))
        delta = (math.pi / 2) / quad_segs
        return quad_segs, r * (1.0 / math.cos(0.75 * delta) - 1.0)

    def offset(self, r: float, max_error: float | None = None) -> "Polygon":
        """Minkowski sum ``P ⊕ disc(r)`` as a polygon with *circumscribed* arcs.

        Each circular arc of radius ``r`` is replaced by a polygonal arc whose
        vertices lie on the circle of radius ``r'`` and whose chords stay outside
        the circle of radius ``r`` (``r' = r / cos(0.75 δ)``, δ the angular step);
        straight parts are pushed out to ``r'``.
        The result therefore *contains* the exact offset and lies within
        Hausdorff distance ``r' − r ≤ max_error`` of it; ``max_error``
        defaults to ``tol.arc * D``. :meth:`offset_error` reports the bound
        actually reached. ``r = 0`` returns ``self``.

        Parameters
        ----------
        r : float
            Disc radius, ≥ 0, in the polygon's length unit.
        max_error : float, optional
            Largest allowed Hausdorff error (length unit).
        """
        if not math.isfinite(r) or r < 0:
            raise InputShapeError(f"offset radius should be finite and >= 0, got {r}", expected=">= 0", got=r)
        if r == 0:
            return self
        quad_segs, err = self.offset_error(r, max_error)
        grown = self.to_shapely().buffer(r + err, quad_segs=quad_segs, join_style="round")
        ring = np.asarray(grown.exterior.coords)[:-1]
        return Polygon.from_points(ring, tol=self.tol)

    def hull(self) -> "Polygon":
        """The convex hull as a polygon."""
        return Polygon(np.array(self.vertices[self.hull_indices]), self.tol) if len(self.hull_indices) >= 3 else self

    def __repr__(self) -> str:
        return f"Polygon(n={self.n}, area={self.area:.6g}, convex={self.is_convex})"

    def __iter__(self) -> Iterable[FloatArray]:  # pragma: no cover - convenience
        return iter(self.vertices)


# ---------------------------------------------------------------------- helpers
def _merge_duplicates(pts: FloatArray, eps: float) -> FloatArray:
    """Drop vertices within ``eps`` of the previous kept vertex (and a closing duplicate)."""
    step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if np.all(step > eps):
        keep = pts
    else:
        out = [0]
        for i in range(1, len(pts)):
            if np.linalg.norm(pts[i] - pts[out[-1]]) > eps:
                out.append(i)
        keep = pts[out]
    while len(keep) > 1 and np.linalg.norm(keep[-1] - keep[0]) <= eps:
        keep = keep[:-1]
    return keep


def _signed_area(pts: FloatArray) -> float:
    v = pts - pts[0]
    w = np.roll(v, -1, axis=0)
    return 0.5 * float((v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]).sum())


def _hull_indices(pts: FloatArray) -> NDArray[np.int64]:
    """Andrew's monotone chain with exact orientation; CCW, collinear points dropped."""
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    if len(order) < 3:
        return order

    def chain(idx: Iterable[int]) -> list[int]:
        out: list[int] = []
        for i in idx:
            while len(out) >= 2 and orient(pts[out[-2]], pts[out[-1]], pts[i]) <= 0:
                out.pop()
            out.append(int(i))
        return out

    if len(pts) > 4096:
        # Vectorised pre-filter: only shapely's hull vertices can be hull vertices.
        hull = shapely.convex_hull(shapely.multipoints(pts))
        hv = np.asarray(hull.exterior.coords)[:-1] if hasattr(hull, "exterior") else pts
        cand = np.flatnonzero(shapely.intersects_xy(hull.boundary.buffer(TOL.coincide * float(np.ptp(pts))), pts[:, 0], pts[:, 1]))
        if len(cand) >= 3 and len(hv) >= 3:
            order = cand[np.lexsort((pts[cand, 1], pts[cand, 0]))]
    lower = chain(order)
    upper = chain(order[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=np.int64)


def _segments_intersect(p1: FloatArray, p2: FloatArray, q1: FloatArray, q2: FloatArray) -> NDArray[np.bool_]:
    """(k,) bool: closed segments ``p1p2`` and ``q1q2`` share a point (exact orientations)."""
    o1 = orient(p1, p2, q1)
    o2 = orient(p1, p2, q2)
    o3 = orient(q1, q2, p1)
    o4 = orient(q1, q2, p2)
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0)
    # All four collinear: the sign test above is vacuous; compare the projections.
    lo_p, hi_p = np.minimum(p1, p2), np.maximum(p1, p2)
    lo_q, hi_q = np.minimum(q1, q2), np.maximum(q1, q2)
    overlap = np.all((lo_p <= hi_q) & (lo_q <= hi_p), axis=1)
    return cast("NDArray[np.bool_]", np.where(collinear, overlap, proper))


def _crossing_edges(pts: FloatArray) -> tuple[int, int] | None:
    """The first pair of edges violating simplicity, or ``None``.

    A uniform grid buckets the edges (cells about one edge long), so only
    edges that share a cell are tested: near-linear for ordinary polygons,
    unlike a quadratic all-pairs test. Adjacent edges are tested for
    folding back onto each other (a spike).
    """
    n = len(pts)
    a, b = pts, np.roll(pts, -1, axis=0)
    # Adjacent edges i, i+1 overlap iff they are collinear and turn back.
    nxt = np.roll(pts, -2, axis=0)
    straight = np.asarray(orient(a, b, nxt)) == 0
    back = np.einsum("ij,ij->i", b - a, nxt - b) < 0
    spike = np.flatnonzero(straight & back)
    if len(spike):
        return (int(spike[0]), int((spike[0] + 1) % n))
    lo = np.minimum(a, b)
    hi = np.maximum(a, b)
    span = float(np.max(pts.max(axis=0) - pts.min(axis=0)))
    length = np.linalg.norm(b - a, axis=1)
    h = max(float(np.median(length)), span / math.sqrt(n), TOL.coincide * span)
    origin = pts.min(axis=0)
    c0 = np.floor((lo - origin) / h).astype(np.int64)
    c1 = np.floor((hi - origin) / h).astype(np.int64)
    counts = (c1[:, 0] - c0[:, 0] + 1) * (c1[:, 1] - c0[:, 1] + 1)
    if counts.sum() > 64 * n + 1024:
        h *= math.sqrt(counts.sum() / (16.0 * n))
        c0 = np.floor((lo - origin) / h).astype(np.int64)
        c1 = np.floor((hi - origin) / h).astype(np.int64)
        counts = (c1[:, 0] - c0[:, 0] + 1) * (c1[:, 1] - c0[:, 1] + 1)
    edge = np.repeat(np.arange(n), counts)
    offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    w = np.repeat(c1[:, 0] - c0[:, 0] + 1, counts)
    cx = np.repeat(c0[:, 0], counts) + offs % w
    cy = np.repeat(c0[:, 1], counts) + offs // w
    key = cx * (int(cy.max()) + 2) + cy
    order = np.lexsort((edge, key))
    key, edge = key[order], edge[order]
    pairs_i: list[NDArray[np.int64]] = []
    pairs_j: list[NDArray[np.int64]] = []
    d = 1
    while d < len(key):
        same = key[d:] == key[:-d]
        if not same.any():
            break
        pairs_i.append(edge[:-d][same])
        pairs_j.append(edge[d:][same])
        d += 1
    if not pairs_i:
        return None
    i = np.concatenate(pairs_i)
    j = np.concatenate(pairs_j)
    i, j = np.minimum(i, j), np.maximum(i, j)
    adjacent = (j - i == 1) | ((i == 0) & (j == n - 1)) | (i == j)
    i, j = i[~adjacent], j[~adjacent]
    if len(i) == 0:
        return None
    pair = np.unique(i * n + j)
    i, j = pair // n, pair % n
    hit = _segments_intersect(a[i], b[i], a[j], b[j])
    if hit.any():
        k = int(np.argmax(hit))
        return (int(i[k]), int(j[k]))
    return None


#: Above this many vertices simplicity is checked by GEOS (shapely) rather than by the
#: exact grid test, whose cost grows with how densely edges crowd together.
EXACT_SIMPLICITY_LIMIT = 5000


def _check_simple(pts: FloatArray) -> None:
    n = len(pts)
    if n > EXACT_SIMPLICITY_LIMIT:
        if shapely.is_simple(shapely.LinearRing(pts)):
            return
        reason = shapely.is_valid_reason(shapely.Polygon(pts))
        raise SelfIntersectionError(f"polygon is self-intersecting ({reason})", edges=None, reason=reason)
    edges = _crossing_edges(pts)
    if edges is None:
        return
    i, j = edges
    raise SelfIntersectionError(
        f"polygon is self-intersecting: edge {i} {pts[i].tolist()}->{pts[(i + 1) % n].tolist()} "
        f"meets edge {j} {pts[j].tolist()}->{pts[(j + 1) % n].tolist()}",
        edges=edges,
    )
