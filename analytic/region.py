"""Capture regions as pictures and as polygons (Erickson et al., Sections III–IV C).

:func:`capture_region` evaluates :func:`analytic.capture.classify` once, vectorised,
at the centres of an ``N × N`` raster over a bounding box of the translation region
``X⁰``, and returns

* the capture mask ``X = X⁰ ∩ X⁺ ∩ X⁻``;
* the per-pixel *first surface* met by the vertical half-line above each point in
  the counter-clockwise and the clockwise direction (Fig. 7 right: ``A*``, ``B*``,
  ``P*``, ``Π``, ``Π′``; Lemma 4);
* ``X⁰`` itself as an exact polygon, built geometrically from the second-order
  obstacles: the component of ``A*₀ ∩ B*₀ \\ P*₀`` below the chord ``a* b*``
  (Lemma 3), see :func:`translation_region`;
* a vector region whose boundary points lie on the classifier's boundary to a small
  fraction of a pixel: the raster boundary is traced by marching squares on the
  lattice of pixel centres, every crossing is pushed to the classifier's boundary
  by bisection along its lattice edge (ambiguous saddle cells are resolved by
  classifying the cell centre), and every resulting chord gets one more boundary
  point, found by bisection along its normal from its midpoint (this recovers the
  corners and bulges the chords cut).

Conventions: ``mask[j, i]`` is the pixel whose centre is
``(xmin + (i + ½) dx, ymin + (j + ½) dy)`` — row 0 is at ``ymin`` (draw with
``origin="lower"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum, StrEnum
from typing import Sequence, cast

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely import affinity
from shapely.geometry import MultiPolygon
from shapely.geometry import Polygon as ShapelyPolygon
from shapely.geometry.base import BaseGeometry

from .capture import CaptureProblem, Classification, Motion, PointCode, classify
from .errors import InputShapeError, NonFiniteError, ProblemSizeError
from .polygon import Polygon
from .tolerance import TOL

#: Integer codes, as an array or a sequence.
ArrayLikeInt = NDArray[np.integer] | Sequence[int]

__all__ = [
    "Surface",
    "CaptureRegion",
    "capture_region",
    "translation_region",
    "surface_of_motion",
    "MAX_RESOLUTION",
    "REFINE_STEPS",
]

#: Largest raster side accepted by :func:`capture_region` (memory: ~30 bytes per pixel).
MAX_RESOLUTION = 4096
#: Bisection steps per boundary vertex: the vertex is on the classifier's boundary to
#: within ``2**-REFINE_STEPS`` of a lattice edge (a pixel).
REFINE_STEPS = 12


class Surface(IntEnum):
    """The first surface above (ccw) or below (cw) a point of the plane Π₀ (Lemma 4, Fig. 7 right).

    ``A_STAR``/``B_STAR``: escape through ac / bc; ``P_STAR``: the rotation is blocked
    by c; ``PI``: full turn (θ = ±2π); ``PI_PRIME``: the escape angle (escape through
    ab); ``NONE``: no canonical motion starts at this point (c inside ``P ⊕ disc(r)``
    or overlapping a robot).
    """

    A_STAR = 0
    B_STAR = 1
    P_STAR = 2
    PI = 3
    PI_PRIME = 4
    NONE = 5

    @property
    def label(self) -> str:
        """Short printable name: ``"A*"``, ``"B*"``, ``"P*"``, ``"Π"``, ``"Π′"``, ``"—"``."""
        return _LABELS[self]


_LABELS = {
    Surface.A_STAR: "A*",
    Surface.B_STAR: "B*",
    Surface.P_STAR: "P*",
    Surface.PI: "Π",
    Surface.PI_PRIME: "Π′",
    Surface.NONE: "—",
}

#: Lemma 4: the outcome of a canonical motion names the first surface met.
_MOTION_TO_SURFACE = {
    Motion.ESCAPE_AC: Surface.A_STAR,
    Motion.ESCAPE_BC: Surface.B_STAR,
    Motion.ESCAPE_AB: Surface.PI_PRIME,
    Motion.BLOCKED: Surface.P_STAR,
    Motion.FULL_TURN: Surface.PI,
}


def surface_of_motion(motion: ArrayLikeInt, code: ArrayLikeInt | None = None) -> NDArray[np.int8]:
    """Map :class:`~analytic.capture.Motion` codes to :class:`Surface` codes (Lemma 4).

    Parameters
    ----------
    motion : (m,) int
        Motion codes of one direction.
    code : (m,) int, optional
        :class:`~analytic.capture.PointCode` per point; ``INVALID`` points get
        ``Surface.NONE``.

    Returns
    -------
    (m,) int8
    """
    motion = np.asarray(motion)
    table = np.full(max(int(m) for m in Motion) + 1, Surface.NONE, dtype=np.int8)
    for m, s in _MOTION_TO_SURFACE.items():
        table[int(m)] = int(s)
    ok = (motion >= 0) & (motion < len(table))
    out = np.full(motion.shape, Surface.NONE, dtype=np.int8)
    out[ok] = table[motion[ok].astype(np.int64)]
    if code is not None:
        out[np.asarray(code) == PointCode.INVALID] = Surface.NONE
    return out


# ---------------------------------------------------------------------- X⁰
class _Mark(StrEnum):
    """Marks on ∂P in :func:`translation_region`: the robots and their antipodes ``a*``, ``b*``.

    The values order the marks at one arc position (antipodes before robots, as ASCII).
    """

    ROBOT_A = "a"
    ROBOT_B = "b"
    ANTIPODE_A = "A"
    ANTIPODE_B = "B"


def translation_region(problem: CaptureProblem) -> BaseGeometry:
    """``X⁰``: positions of c that prevent escape by pure translation at θ = 0 (Lemma 3).

    ``X⁰`` is the component of ``A*₀ ∩ B*₀ \\ P*₀`` on the far side of the chord
    ``a* b*``, where ``A*₀ = a ⊕ Q``, ``B*₀ = b ⊕ Q`` with ``Q = P ⊕ (−P)`` (the
    area swept by ``P`` translating while it touches ``a``, resp. ``b``),
    ``P*₀ = P`` and ``a*``, ``b*`` are the points where ``∂P`` touches ``∂A*₀``,
    ``∂B*₀`` (the antipodes of ``a`` and ``b``). Of the two arcs of ``∂P`` between
    ``a*`` and ``b*``, ``X⁰`` lies along the one that contains neither ``a`` nor ``b``.
    (``P`` here is the grown polygon ``P ⊕ disc(r)``; for ``r > 0`` the positions
    where disc ``c`` would overlap disc ``a`` or ``b`` are removed too.)

    Returns
    -------
    shapely Polygon
        Possibly empty (contacts on parallel edges, contact normals that admit a
        common antipode, …).
    """
    P: Polygon = problem.grown
    V = np.asarray(P.vertices, dtype=float)
    D = float(P.diameter)
    tol = TOL.length(D, "coincide")
    ring = P.to_shapely().exterior
    a = _snap_to_boundary(ring, np.asarray(problem.a, dtype=float))
    b = _snap_to_boundary(ring, np.asarray(problem.b, dtype=float))

    diffs = (V[:, None, :] - V[None, :, :]).reshape(-1, 2)
    Q = shapely.convex_hull(shapely.multipoints(diffs))
    A_star = affinity.translate(Q, *a)
    B_star = affinity.translate(Q, *b)
    S = A_star.intersection(B_star)
    empty = ShapelyPolygon()
    if S.is_empty or S.area <= TOL.area * D * D:
        return empty
    arc = _antipode_arc(ring, V, a, b, A_star, B_star, tol)
    if arc is None:
        return empty
    half = _far_side(V, a, b, *arc, D)
    if half is None:
        return empty
    X0 = S.intersection(half).difference(P.to_shapely())
    if problem.radius > 0:
        # a disc robot c may not overlap robots a, b either (centres closer than 2r)
        robots = shapely.union(shapely.Point(a).buffer(2 * problem.radius, quad_segs=64),
                               shapely.Point(b).buffer(2 * problem.radius, quad_segs=64))
        X0 = X0.difference(robots)
    pieces = [g for g in getattr(X0, "geoms", [X0]) if g.geom_type == "Polygon" and g.area > TOL.area * D * D]
    if not pieces:
        return empty
    return max(pieces, key=lambda g: g.area)


def _antipode_arc(
    ring: BaseGeometry,
    V: NDArray[np.float64],
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    A_star: BaseGeometry,
    B_star: BaseGeometry,
    tol: float,
) -> tuple[int, int] | None:
    """Vertices ``(i1, i2)`` of ``P`` bounding the arc of ``∂P`` between the antipodes ``a*``,
    ``b*`` (counter-clockwise from ``i1``) that holds neither robot; ``None`` when degenerate
    (no antipode, a robot at an antipode of the other, a shared antipode, wrong interleaving)."""
    # Antipodes: the vertices of P on ∂A*₀ (resp. ∂B*₀).
    da = shapely.distance(A_star.exterior, shapely.points(V))
    db = shapely.distance(B_star.exterior, shapely.points(V))
    Ta = np.flatnonzero(da <= tol)
    Tb = np.flatnonzero(db <= tol)
    if len(Ta) == 0 or len(Tb) == 0:
        return None

    # Arc-length positions around ∂P (counter-clockwise from vertex 0).
    perim = float(ring.length)
    pos_v = np.asarray(shapely.line_locate_point(ring, shapely.points(V)))
    pos_v[0] = 0.0
    s_a = float(ring.project(shapely.Point(a)))
    s_b = float(ring.project(shapely.Point(b)))
    events: list[tuple[float, _Mark, int]] = [(s_a, _Mark.ROBOT_A, -1), (s_b, _Mark.ROBOT_B, -1)]
    events += [(float(pos_v[i]), _Mark.ANTIPODE_A, int(i)) for i in Ta]
    events += [(float(pos_v[i]), _Mark.ANTIPODE_B, int(i)) for i in Tb]
    # a robot exactly at an antipode of the other (parallel contact lines) → no X⁰
    for s_r in (s_a, s_b):
        for i in np.r_[Ta, Tb]:
            if _arc_gap(s_r, float(pos_v[i]), perim) <= tol:
                return None
    events.sort(key=lambda e: (e[0], e[1].value))
    m = len(events)
    pairs: list[tuple[tuple[float, _Mark, int], tuple[float, _Mark, int]]] = []
    for k in range(m):
        e1, e2 = events[k], events[(k + 1) % m]
        if {e1[1], e2[1]} == {_Mark.ANTIPODE_A, _Mark.ANTIPODE_B}:
            pairs.append((e1, e2))
    if len(pairs) != 1:
        # zero: a* and b* interleave with a, b wrongly; two: a shared antipode — degenerate
        return None
    (_, _, i1), (_, _, i2) = pairs[0]
    if i1 == i2:
        return None
    return i1, i2


def _far_side(
    V: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64], i1: int, i2: int, D: float
) -> ShapelyPolygon | None:
    """The (large) half-plane beyond the chord ``V[i1] V[i2]`` on the side of the arc from ``i1``
    to ``i2`` (away from the robots when the arc has no inner vertex); ``None`` if flat."""
    n = len(V)
    e1p, e2p = V[i1], V[i2]
    # vertices strictly inside the arc from i1 to i2 (counter-clockwise)
    inner = [(i1 + k) % n for k in range(1, (i2 - i1) % n)]
    d = e2p - e1p
    normal = np.array([-d[1], d[0]])  # left of e1 → e2
    if inner:
        side = float(np.sign(np.max((V[inner] - e1p) @ normal)))
    else:
        side = -float(np.sign(((a + b) / 2 - e1p) @ normal))
    if side == 0:
        return None
    big = 4.0 * D + float(np.max(np.abs(np.r_[V.ravel(), a, b])))
    u = d / np.linalg.norm(d)
    nrm = side * normal / np.linalg.norm(normal)
    return ShapelyPolygon([e1p - big * u, e1p + big * u, e1p + big * u + big * nrm, e1p - big * u + big * nrm])


def _snap_to_boundary(ring: BaseGeometry, p: NDArray[np.float64]) -> NDArray[np.float64]:
    q = ring.interpolate(ring.project(shapely.Point(p)))
    return np.array([q.x, q.y])


def _arc_gap(s: float, t: float, perim: float) -> float:
    d = abs(s - t) % perim
    return min(d, perim - d)


# ---------------------------------------------------------------------- raster + vector
@dataclass(frozen=True, eq=False)
class CaptureRegion:
    """A capture region sampled on a raster, with its refined vector outline.

    Attributes
    ----------
    problem : CaptureProblem
    mask : (N, N) bool
        ``mask[j, i]``: the pixel centre ``(xmin + (i+½)dx, ymin + (j+½)dy)`` is
        captured. Row 0 is at ``ymin``.
    bounds : (xmin, ymin, xmax, ymax)
        The rasterised box (scenario length unit).
    resolution : int
        ``N``.
    surface_ccw, surface_cw : (N, N) int8
        :class:`Surface` code of the first surface above (counter-clockwise motion)
        and below (clockwise motion) each pixel centre.
    x0 : shapely Polygon
        The translation region ``X⁰`` (exact, from :func:`translation_region`).
    area : float
        Area of the refined vector region (length unit squared).
    components : int
        Number of connected components of the vector region with an area of at
        least one pixel.
    specks : int
        Further components smaller than a pixel: isolated captured pixel centres
        where the region is thinner than the raster resolves (typically the cusps
        of X⁰); they are kept in :attr:`geometry`.
    geometry : shapely Polygon or MultiPolygon
        The refined vector region (see :meth:`polygons`).
    refine_tolerance : float
        Upper bound (length unit) on the distance, along its search line, between a
        vertex of :attr:`geometry` and the classifier's boundary.
    classification : Classification
        ``classify`` at the pixel centres (flattened row-major, shape ``(N*N,)``).
    """

    problem: CaptureProblem
    mask: NDArray[np.bool_]
    bounds: tuple[float, float, float, float]
    resolution: int
    surface_ccw: NDArray[np.int8]
    surface_cw: NDArray[np.int8]
    x0: BaseGeometry
    area: float
    components: int
    specks: int
    geometry: BaseGeometry
    refine_tolerance: float
    classification: Classification

    @property
    def pixel_size(self) -> tuple[float, float]:
        """``(dx, dy)`` of one pixel."""
        xmin, ymin, xmax, ymax = self.bounds
        return ((xmax - xmin) / self.resolution, (ymax - ymin) / self.resolution)

    def pixel_centres(self) -> NDArray[np.float64]:
        """(N, N, 2) float: the pixel centres, indexed like :attr:`mask`."""
        return _centres(self.bounds, self.resolution)

    @property
    def raster_area(self) -> float:
        """Area of the captured pixels (length unit squared)."""
        dx, dy = self.pixel_size
        return float(self.mask.sum()) * dx * dy

    @property
    def empty(self) -> bool:
        """True when no pixel centre is captured."""
        return not bool(self.mask.any())

    def polygons(self) -> BaseGeometry:
        """The capture region as a shapely (Multi)Polygon with refined boundary.

        Every vertex lies within :attr:`refine_tolerance` of a point where
        :func:`classify` changes its verdict — along a lattice edge between two pixel
        centres, or along the normal of the chord between two such vertices. Parts cut
        by :attr:`bounds` are clipped there.
        """
        return self.geometry


def capture_region(
    problem: CaptureProblem,
    resolution: int = 256,
    bounds: Sequence[float] | None = None,
) -> CaptureRegion:
    """Rasterise the capture region of ``problem`` and refine its outline.

    Parameters
    ----------
    problem : CaptureProblem
    resolution : int
        Pixels per side ``N`` (2 … :data:`MAX_RESOLUTION`).
    bounds : (xmin, ymin, xmax, ymax), optional
        The box to rasterise; by default a square box around ``X⁰`` (which
        contains the capture region, ``X ⊆ X⁰``) with a 3 % margin, or around
        ``P ⊕ disc(r)`` when ``X⁰`` is empty.

    Returns
    -------
    CaptureRegion

    Raises
    ------
    InputShapeError
        ``resolution`` not an integer ≥ 2, or malformed ``bounds``.
    NonFiniteError
        ``bounds`` not finite.
    ProblemSizeError
        ``resolution`` above :data:`MAX_RESOLUTION`.

    Examples
    --------
    >>> from analytic import Polygon, CaptureProblem, capture_region
    >>> P = Polygon.regular(9, 1.0)
    >>> V = P.vertices
    >>> a, b = (V[4] + V[5]) / 2, (V[7] + V[8]) / 2
    >>> region = capture_region(CaptureProblem(P, a, b), resolution=64)
    >>> region.mask.shape, region.components >= 1
    ((64, 64), True)
    """
    N = _check_resolution(resolution)
    x0 = translation_region(problem)
    box = _default_bounds(problem, x0) if bounds is None else _check_bounds(bounds)
    centres = _centres(box, N).reshape(-1, 2)
    cls = classify(problem, centres)
    mask = np.asarray(cls.captured, dtype=bool).reshape(N, N)
    code = np.asarray(cls.code)
    s_ccw = surface_of_motion(np.asarray(cls.ccw), code).reshape(N, N)
    s_cw = surface_of_motion(np.asarray(cls.cw), code).reshape(N, N)
    geometry, tol = _refined_outline(problem, mask, box)
    parts = [g for g in getattr(geometry, "geoms", [geometry]) if not g.is_empty]
    pixel = (box[2] - box[0]) * (box[3] - box[1]) / (N * N)
    big = sum(1 for g in parts if g.area >= pixel)
    return CaptureRegion(
        problem=problem,
        mask=mask,
        bounds=box,
        resolution=N,
        surface_ccw=s_ccw,
        surface_cw=s_cw,
        x0=x0,
        area=float(geometry.area),
        components=big,
        specks=len(parts) - big,
        geometry=geometry,
        refine_tolerance=tol,
        classification=cls,
    )


def _check_resolution(resolution: int) -> int:
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or int(resolution) < 2:
        raise InputShapeError(
            f"resolution should be an integer >= 2, got {resolution!r}", expected="integer >= 2", got=resolution
        )
    if int(resolution) > MAX_RESOLUTION:
        raise ProblemSizeError(
            f"resolution {int(resolution)} exceeds the limit {MAX_RESOLUTION}", size=int(resolution), limit=MAX_RESOLUTION
        )
    return int(resolution)


def _check_bounds(bounds: Sequence[float]) -> tuple[float, float, float, float]:
    try:
        b = np.asarray(bounds, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputShapeError(
            f"bounds should be (xmin, ymin, xmax, ymax), got {bounds!r}", expected="(xmin, ymin, xmax, ymax)", got=bounds
        ) from None
    if b.shape != (4,):
        raise InputShapeError(
            f"bounds should be 4 numbers (xmin, ymin, xmax, ymax), got {len(b)}", expected=4, got=len(b)
        )
    if not np.all(np.isfinite(b)):
        raise NonFiniteError(f"bounds should be finite, got {tuple(b)}", index=int(np.flatnonzero(~np.isfinite(b))[0]))
    if not (b[0] < b[2] and b[1] < b[3]):
        raise InputShapeError(
            f"bounds need xmin < xmax and ymin < ymax, got {tuple(b)}", expected="xmin < xmax, ymin < ymax", got=tuple(b)
        )
    return (float(b[0]), float(b[1]), float(b[2]), float(b[3]))


def _default_bounds(problem: CaptureProblem, x0: BaseGeometry) -> tuple[float, float, float, float]:
    if x0.is_empty:
        xmin, ymin, xmax, ymax = problem.grown.bounds
        pad = 0.25 * problem.grown.diameter
    else:
        xmin, ymin, xmax, ymax = x0.bounds
        pad = 0.0
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    half = 0.5 * max(xmax - xmin, ymax - ymin) * 1.03 + pad
    half = max(half, TOL.length(problem.grown.diameter, "contact"))
    return (cx - half, cy - half, cx + half, cy + half)


def _centres(box: tuple[float, float, float, float], N: int) -> NDArray[np.float64]:
    xmin, ymin, xmax, ymax = box
    xs = xmin + (np.arange(N) + 0.5) * (xmax - xmin) / N
    ys = ymin + (np.arange(N) + 0.5) * (ymax - ymin) / N
    X, Y = np.meshgrid(xs, ys)
    return np.stack([X, Y], axis=-1)


# Marching squares, True on the left of every oriented segment (outer rings CCW).
# Cell corners bl=1, br=2, tr=4, tl=8; edges 0=bottom, 1=right, 2=top, 3=left.
_B, _R, _T, _L = 0, 1, 2, 3
_SEGMENTS: dict[int, tuple[tuple[int, int], ...]] = {
    1: ((_B, _L),),
    2: ((_R, _B),),
    3: ((_R, _L),),
    4: ((_T, _R),),
    6: ((_T, _B),),
    7: ((_T, _L),),
    8: ((_L, _T),),
    9: ((_B, _T),),
    11: ((_R, _T),),
    12: ((_L, _R),),
    13: ((_B, _R),),
    14: ((_L, _B),),
}
_SADDLE = {
    # (separate, connected) — connected means the two True corners are joined
    5: (((_B, _L), (_T, _R)), ((_B, _R), (_T, _L))),
    10: (((_R, _B), (_L, _T)), ((_L, _B), (_R, _T))),
}


def _refined_outline(
    problem: CaptureProblem, mask: NDArray[np.bool_], box: tuple[float, float, float, float]
) -> tuple[BaseGeometry, float]:
    """Trace ``mask`` by marching squares and bisect every crossing onto the classifier's boundary."""
    N = mask.shape[0]
    xmin, ymin, xmax, ymax = box
    dx, dy = (xmax - xmin) / N, (ymax - ymin) / N
    if not mask.any():
        return ShapelyPolygon(), 0.0
    M, start, end = _marching_squares(problem, mask, box)
    eids = np.unique(start)
    xy = _crossings(problem, M, eids, box)
    tol = max(dx, dy) * float(_PROBES + 1) ** -_ROUNDS
    rings = _chain_rings(start, end, eids, xy)
    rings = _refine_midpoints(problem, rings, box, max(dx, dy))
    return _assemble(rings), tol


def _marching_squares(
    problem: CaptureProblem, mask: NDArray[np.bool_], box: tuple[float, float, float, float]
) -> tuple[NDArray[np.bool_], NDArray[np.int64], NDArray[np.int64]]:
    """Marching squares on ``mask`` padded by one False pixel: ``(M, start, end)``, the padded
    mask and the outline segments as pairs of lattice-edge ids (saddles decided by classifying
    the cell centre)."""
    N = mask.shape[0]
    xmin, ymin, xmax, ymax = box
    dx, dy = (xmax - xmin) / N, (ymax - ymin) / N
    M = np.zeros((N + 2, N + 2), dtype=bool)
    M[1:-1, 1:-1] = mask
    # node (j, i) of the padded lattice sits at pixel centre (j-1, i-1)
    nx = N + 2
    bl, br, tr, tl = M[:-1, :-1], M[:-1, 1:], M[1:, 1:], M[1:, :-1]
    case = bl * 1 + br * 2 + tr * 4 + tl * 8
    cj, ci = np.nonzero((case != 0) & (case != 15))
    cases = case[cj, ci]

    # saddle cells: classify the cell centre to decide whether the True corners connect
    saddle = np.flatnonzero((cases == 5) | (cases == 10))
    connected = np.zeros(len(cases), dtype=bool)
    if len(saddle):
        pts = np.c_[xmin + ci[saddle] * dx, ymin + cj[saddle] * dy]  # cell centre = corner of 4 pixels
        connected[saddle] = np.asarray(classify(problem, pts).captured, dtype=bool)

    # global edge ids: horizontal edge (j, i) between nodes (j,i),(j,i+1): id = 2*(j*nx+i);
    # vertical edge (j, i) between nodes (j,i),(j+1,i): id = 2*(j*nx+i)+1
    def edge_id(j: NDArray[np.int64], i: NDArray[np.int64], e: int) -> NDArray[np.int64]:
        if e == _B:
            return cast("NDArray[np.int64]", 2 * (j * nx + i))
        if e == _T:
            return cast("NDArray[np.int64]", 2 * ((j + 1) * nx + i))
        if e == _L:
            return cast("NDArray[np.int64]", 2 * (j * nx + i) + 1)
        return cast("NDArray[np.int64]", 2 * (j * nx + i + 1) + 1)

    starts: list[NDArray[np.int64]] = []
    ends: list[NDArray[np.int64]] = []
    for cval, segs in _SEGMENTS.items():
        sel = cases == cval
        if not sel.any():
            continue
        for e1, e2 in segs:
            starts.append(edge_id(cj[sel], ci[sel], e1))
            ends.append(edge_id(cj[sel], ci[sel], e2))
    for cval, (sep, con) in _SADDLE.items():
        for flag, segs in ((False, sep), (True, con)):
            sel = (cases == cval) & (connected == flag)
            if not sel.any():
                continue
            for e1, e2 in segs:
                starts.append(edge_id(cj[sel], ci[sel], e1))
                ends.append(edge_id(cj[sel], ci[sel], e2))
    return M, np.concatenate(starts), np.concatenate(ends)


def _crossings(
    problem: CaptureProblem, M: NDArray[np.bool_], eids: NDArray[np.int64], box: tuple[float, float, float, float]
) -> NDArray[np.float64]:
    """(k, 2) crossing point on each lattice edge ``eids``, bisected onto the classifier's
    boundary (edges against the padding: the box edge)."""
    N = M.shape[0] - 2
    nx = N + 2
    xmin, ymin, xmax, ymax = box
    dx, dy = (xmax - xmin) / N, (ymax - ymin) / N
    horiz = (eids % 2) == 0
    node = eids // 2
    j0, i0 = node // nx, node % nx
    j1 = np.where(horiz, j0, j0 + 1)
    i1 = np.where(horiz, i0 + 1, i0)

    def pos(j: NDArray[np.int64], i: NDArray[np.int64]) -> NDArray[np.float64]:
        return cast("NDArray[np.float64]", np.c_[xmin + (i - 0.5) * dx, ymin + (j - 0.5) * dy])

    p0, p1 = pos(j0, i0), pos(j1, i1)
    v0 = M[j0, i0]
    lo = np.where(v0[:, None], p0, p1)  # captured end
    hi = np.where(v0[:, None], p1, p0)  # uncaptured end
    border = (j0 == 0) | (i0 == 0) | (j1 == N + 1) | (i1 == N + 1)
    inner = np.flatnonzero(~border)
    if len(inner):
        lo[inner], hi[inner] = _bisect(problem, lo[inner], hi[inner])
    xy = 0.5 * (lo + hi)
    # crossings against the padding lie on the box edge (the region is clipped to bounds)
    xy[border] = 0.5 * (p0[border] + p1[border])
    xy[:, 0] = np.clip(xy[:, 0], xmin, xmax)
    xy[:, 1] = np.clip(xy[:, 1], ymin, ymax)
    return cast("NDArray[np.float64]", xy)


def _chain_rings(
    start: NDArray[np.int64], end: NDArray[np.int64], eids: NDArray[np.int64], xy: NDArray[np.float64]
) -> list[NDArray[np.float64]]:
    """Chain the outline segments (``start → end`` edge ids) into closed rings of crossing points."""
    index_of = {int(e): k for k, e in enumerate(eids)}
    nxt = dict(zip(start.tolist(), end.tolist()))
    seen: set[int] = set()
    rings: list[NDArray[np.float64]] = []
    for s in start.tolist():
        if s in seen:
            continue
        ring_ids = []
        e = s
        while e not in seen:
            seen.add(e)
            ring_ids.append(index_of[e])
            e = nxt[e]
        if len(ring_ids) >= 3:
            rings.append(xy[ring_ids])
    return rings


#: Points probed per segment and round by :func:`_bisect` (2**4 − 1: four bits per round).
_PROBES = 15
#: Rounds of :func:`_bisect` (four bits each) to reach ``2**-REFINE_STEPS`` of a segment.
_ROUNDS = -(-REFINE_STEPS // 4)


def _bisect(
    problem: CaptureProblem, lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Shrink segments ``[lo, hi]`` (``lo`` captured, ``hi`` not) onto a change of verdict.

    A 16-ary search: each round classifies :data:`_PROBES` evenly spaced points of every
    segment in one vectorised call and keeps the sub-segment before the first uncaptured
    probe, until the segments are ``2**-REFINE_STEPS`` of their initial length (few
    calls, because a call to :func:`classify` has a fixed cost per critical orientation).
    """
    lo = lo.copy()
    hi = hi.copy()
    m = len(lo)
    if m == 0:
        return lo, hi
    t = np.arange(1, _PROBES + 1) / (_PROBES + 1)
    rounds = _ROUNDS
    rows = np.arange(m)
    for _ in range(rounds):
        d = hi - lo
        probes = lo[:, None, :] + t[None, :, None] * d[:, None, :]  # (m, K, 2)
        cap = np.asarray(classify(problem, probes.reshape(-1, 2)).captured, dtype=bool).reshape(m, _PROBES)
        first_out = np.where(cap.all(axis=1), _PROBES, np.argmin(cap, axis=1))  # index of first uncaptured probe
        new_lo = np.where((first_out > 0)[:, None], probes[rows, np.maximum(first_out - 1, 0)], lo)
        new_hi = np.where((first_out < _PROBES)[:, None], probes[rows, np.minimum(first_out, _PROBES - 1)], hi)
        lo, hi = new_lo, new_hi
    return lo, hi


def _refine_midpoints(
    problem: CaptureProblem, rings: list[NDArray[np.float64]], box: tuple[float, float, float, float], reach: float
) -> list[NDArray[np.float64]]:
    """Insert, on every outline segment, the boundary point found by bisection along its normal.

    The marching-squares chords cut corners and bulges of the true boundary by up to a
    pixel; searching from each chord's midpoint along its normal (within ``reach``)
    for the classifier's change of verdict recovers them. A ring whose refinement would
    self-intersect (features thinner than a pixel) keeps its chords.
    """
    if not rings:
        return rings
    xmin, ymin, xmax, ymax = box
    sizes = np.array([len(r) for r in rings])
    v1 = np.concatenate(rings)
    v2 = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    d = v2 - v1
    L = np.hypot(d[:, 0], d[:, 1])
    eps = TOL.coincide * reach  # on the box edge: coincident at the pixel scale
    on_edge = (
        ((np.abs(v1[:, 0] - xmin) < eps) & (np.abs(v2[:, 0] - xmin) < eps))
        | ((np.abs(v1[:, 0] - xmax) < eps) & (np.abs(v2[:, 0] - xmax) < eps))
        | ((np.abs(v1[:, 1] - ymin) < eps) & (np.abs(v2[:, 1] - ymin) < eps))
        | ((np.abs(v1[:, 1] - ymax) < eps) & (np.abs(v2[:, 1] - ymax) < eps))
    )
    cand = np.flatnonzero((L > eps) & ~on_edge)
    new = np.full(v1.shape, np.nan)
    if len(cand):
        m = 0.5 * (v1[cand] + v2[cand])
        nl = np.c_[-d[cand, 1], d[cand, 0]] / L[cand, None]  # captured side is on the left
        ins = np.asarray(classify(problem, m).captured, dtype=bool)
        far = m + np.where(ins, -reach, reach)[:, None] * nl
        far[:, 0] = np.clip(far[:, 0], xmin, xmax)
        far[:, 1] = np.clip(far[:, 1], ymin, ymax)
        far_in = np.asarray(classify(problem, far).captured, dtype=bool)
        ok = far_in != ins
        lo = np.where(ins[:, None], m, far)[ok]
        hi = np.where(ins[:, None], far, m)[ok]
        lo, hi = _bisect(problem, lo, hi)
        new[cand[ok]] = 0.5 * (lo + hi)
    out: list[NDArray[np.float64]] = []
    start = 0
    for r, k in zip(rings, sizes):
        ins_pts = new[start : start + k]
        start += k
        has = ~np.isnan(ins_pts[:, 0])
        if not has.any():
            out.append(r)
            continue
        merged = np.empty((k + int(has.sum()), 2))
        pos = np.arange(k) + np.r_[0, np.cumsum(has)[:-1]]
        merged[pos] = r
        merged[pos[has] + 1] = ins_pts[has]
        out.append(merged if shapely.Polygon(merged).is_valid else r)
    return out


def _assemble(rings: list[NDArray[np.float64]]) -> BaseGeometry:
    """Shells (counter-clockwise rings) with the holes (clockwise rings) they contain."""
    shells: list[NDArray[np.float64]] = []
    holes: list[NDArray[np.float64]] = []
    for r in rings:
        x, y = r[:, 0], r[:, 1]
        signed = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        (shells if signed > 0 else holes).append(r)
    shell_polys = [ShapelyPolygon(s) for s in shells]
    owned: list[list[NDArray[np.float64]]] = [[] for _ in shells]
    for h in holes:
        probe = shapely.Point(h[0])
        # the smallest shell containing the hole's first vertex
        best, best_area = -1, math.inf
        for k, sp in enumerate(shell_polys):
            if sp.area < best_area and sp.covers(probe):
                best, best_area = k, sp.area
        if best >= 0:
            owned[best].append(h)
    polys = [ShapelyPolygon(s, holes=owned[k]) for k, s in enumerate(shells)]
    polys = [p if p.is_valid else shapely.make_valid(p) for p in polys]
    flat: list[ShapelyPolygon] = []
    for p in polys:
        flat.extend(g for g in getattr(p, "geoms", [p]) if g.geom_type == "Polygon" and not g.is_empty)
    if not flat:
        return ShapelyPolygon()
    if len(flat) == 1:
        return flat[0]
    return MultiPolygon(flat)
