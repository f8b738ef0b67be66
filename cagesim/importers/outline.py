"""What every importer shares: drawn shapes, curve flattening with an error bound, rings → one
simple outline, Douglas–Peucker simplification and its measured Hausdorff error.

Imports numpy, shapely and :mod:`analytic.tolerance` only (no format library): the format modules
(:mod:`.svg`, :mod:`.dxf`, :mod:`.image`) turn a file into :class:`Shape` objects, this module turns
one shape into the vertices of a simple polygon.

Flattening is bounded, not estimated: a curve ``C`` on ``[a, b]`` and its chord differ by at most
``(b − a)² / 8 · max |C''|`` at every parameter, so a Bézier curve of degree ``p`` with control
points ``P`` is cut into ``ceil(sqrt(p (p − 1) max|Δ²P| / (8 ε)))`` equal parameter steps and an
elliptic arc ``c + u cos t + v sin t`` of sweep ``Δ`` into ``ceil(|Δ| sqrt(sqrt(|u|² + |v|²) / (8 ε)))``;
the polyline is then within Hausdorff distance ``ε`` of the curve.

Examples
--------
>>> import numpy as np
>>> quarter = bezier_points(np.array([[1.0, 0.0], [1.0, 0.55], [0.55, 1.0], [0.0, 1.0]]), 1e-3)
>>> len(quarter), quarter[0].tolist(), quarter[-1].tolist()
(20, [1.0, 0.0], [0.0, 1.0])
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.validation import explain_validity

from analytic.tolerance import RES, TOL
from cagesim.importers.errors import (
    DegenerateOutlineError,
    DisjointPartsError,
    HolesError,
    NonSimpleOutlineError,
)

__all__ = [
    "Shape",
    "Outline",
    "bezier_steps",
    "bezier_points",
    "arc_points",
    "bulge_points",
    "extent",
    "diameter",
    "dedupe_ring",
    "assemble",
    "simplify",
    "chord_error",
    "douglas_peucker",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Shape:
    """One shape drawn in a file, before flattening.

    Attributes
    ----------
    index : int
        Its position among the file's shapes (document / entity / size order), from 0.
    id : str
        Its name: the SVG ``id`` (or ``kind#index``), the DXF handle, ``c<index>`` for a mask component.
    kind : str
        What it is in the file (``path``, ``circle``, ``LWPOLYLINE``, ``SPLINE``, ``component`` …).
    gap : float
        0 when the file draws it closed (``Z``, the closed flag, a circle); else the largest distance
        between the two ends of one of its open pieces (file units). An import closes a gap up to its
        tolerance (as a renderer fills an open path) and refuses a larger one.
    flatten : callable
        ``flatten(eps) -> list of (m, 2) float arrays``: its rings (implicitly closed, last vertex ≠
        first), every curve replaced by chords within ``eps`` (file units) of it.
    size : float
        Extent of its control points (``max(width, height)``, file units; ≥ the drawn extent), used to
        size the first, coarse flattening.
    exact : bool
        True when :attr:`flatten` ignores ``eps`` (mask contours, straight polygons).
    note : str
        Extra information for listings (the DXF layer).
    """

    index: int
    id: str
    kind: str
    gap: float
    flatten: Callable[[float], list[FloatArray]]
    size: float
    exact: bool = False
    note: str = ""

    @property
    def closed(self) -> bool:
        """Whether the file draws the shape closed (:attr:`gap` is 0)."""
        return self.gap == 0.0

    @property
    def label(self) -> str:
        """``shape K (id, kind)``, as error messages name it."""
        return f"shape {self.index} ({self.id}, {self.kind})"


@dataclass(frozen=True)
class Outline:
    """One shape reduced to a simple polygon.

    Attributes
    ----------
    vertices : (n, 2) float
        The simplified outline, in the file's units (not yet oriented: :class:`analytic.Polygon` does that).
    flattened : (m, 2) float
        The flattened outer ring it simplifies.
    diameter : float
        ``D`` of the flattened ring (largest vertex distance).
    hausdorff : float
        Measured Hausdorff distance between the two boundaries (file units; see :func:`simplify`).
    holes : int
        Holes of the shape that were dropped (only with ``outer=True``).
    """

    vertices: FloatArray
    flattened: FloatArray
    diameter: float
    hausdorff: float
    holes: int = 0


# ------------------------------------------------------------------ flattening
def bezier_steps(control: FloatArray, eps: float) -> int:
    """Equal parameter steps that flatten a Bézier curve to within ``eps``.

    Parameters
    ----------
    control : (p + 1, 2) float
        Control points of a Bézier curve of degree ``p``.
    eps : float
        Largest distance between curve and chords (> 0, same unit).
    """
    p = len(control) - 1
    if p < 2:
        return 1
    second = control[:-2] - 2.0 * control[1:-1] + control[2:]
    bound = p * (p - 1) * float(np.sqrt((second**2).sum(axis=1)).max())
    return max(1, math.ceil(math.sqrt(bound / (8.0 * eps))))


@functools.lru_cache(maxsize=1024)
def _bernstein(p: int, n: int) -> FloatArray:
    """``(n + 1, p + 1)`` Bernstein basis of degree ``p`` at ``n + 1`` equal parameter steps (cached, read-only)."""
    t = (np.arange(n + 1) / n)[:, None]
    k = np.arange(p + 1)[None, :]
    basis = np.array([math.comb(p, j) for j in range(p + 1)], float)[None, :] * t**k * (1.0 - t) ** (p - k)
    basis.setflags(write=False)
    return basis


def bezier_points(control: FloatArray, eps: float) -> FloatArray:
    """A Bézier curve flattened to within ``eps``: ``(steps + 1, 2)`` points from its start to its end."""
    n = bezier_steps(control, eps)
    out = _bernstein(len(control) - 1, n) @ control
    out[0], out[-1] = control[0], control[-1]
    return np.asarray(out)


def arc_points(center: FloatArray, u: FloatArray, v: FloatArray, t0: float, sweep: float, eps: float) -> FloatArray:
    """The elliptic arc ``center + u cos t + v sin t``, ``t`` from ``t0`` over ``sweep``, flattened to within ``eps``.

    Returns ``(steps + 1, 2)`` points, the ends included.
    """
    reach = math.hypot(float(np.hypot(*u)), float(np.hypot(*v)))  # bounds |C''| = |u cos t + v sin t|
    n = max(1, math.ceil(abs(sweep) * math.sqrt(reach / (8.0 * eps)))) if reach > 0 else 1
    t = t0 + sweep * (np.arange(n + 1) / n)
    return center[None, :] + np.cos(t)[:, None] * u[None, :] + np.sin(t)[:, None] * v[None, :]


def bulge_points(points: FloatArray, bulges: FloatArray, closed: bool, eps: float) -> FloatArray:
    """A polyline with DXF bulges (``tan(angle / 4)`` of the arc to the next vertex), flattened to within ``eps``.

    Parameters
    ----------
    points : (m, 2) float
    bulges : (m,) float
        Bulge of the segment from each vertex to the next (0: straight).
    closed : bool
        Whether a segment joins the last vertex to the first.

    Returns
    -------
    (k, 2) float
        The vertices in order (for a closed polyline the first is not repeated at the end).
    """
    m = len(points)
    ends = np.roll(points, -1, axis=0) if closed else points[1:]
    starts = points if closed else points[:-1]
    b = bulges[: len(starts)]
    out: list[FloatArray] = []
    for i in range(len(starts)):
        p0, p1, bi = starts[i], ends[i], float(b[i])
        out.append(p0[None, :])
        if bi == 0.0:
            continue
        chord = p1 - p0
        length = float(np.hypot(*chord))
        if length == 0.0:
            continue
        theta = 4.0 * math.atan(bi)  # included angle, counter-clockwise positive
        radius = length / (2.0 * abs(math.sin(theta / 2.0)))
        left = np.array([-chord[1], chord[0]]) / length
        center = (p0 + p1) / 2.0 + left * (length * (1.0 - bi * bi) / (4.0 * bi))
        a0 = math.atan2(p0[1] - center[1], p0[0] - center[0])
        arc = arc_points(center, np.array([radius, 0.0]), np.array([0.0, radius]), a0, theta, eps)
        out.append(arc[1:-1])
    if not closed and m:
        out.append(points[-1:])
    return np.concatenate(out) if out else np.zeros((0, 2))


# ------------------------------------------------------------------ measures
def extent(rings: Sequence[FloatArray]) -> float:
    """``max(width, height)`` of the rings' points (0 for no points): a lower bound of their diameter."""
    pts = [r for r in rings if len(r)]
    if not pts:
        return 0.0
    allp = np.concatenate(pts)
    return float((allp.max(axis=0) - allp.min(axis=0)).max())


def diameter(points: FloatArray) -> float:
    """Largest distance between two of the ``(m, 2)`` points (over their convex hull)."""
    if len(points) < 2:
        return 0.0
    hull = shapely.convex_hull(shapely.multipoints(points))
    h = np.asarray(shapely.get_coordinates(hull))
    best = 0.0
    for start in range(0, len(h), 1024):
        block = h[start : start + 1024]
        best = max(best, float(((block[:, None, :] - h[None, :, :]) ** 2).sum(axis=2).max()))
    return math.sqrt(best)


def dedupe_ring(ring: FloatArray, eps: float) -> FloatArray:
    """The closed ring without consecutive vertices within ``eps`` of each other (nor a repeated first vertex)."""
    if len(ring) == 0:
        return ring
    step = np.hypot(*(np.diff(ring, axis=0)).T)
    keep = np.concatenate([[True], step > eps])
    r = ring[keep]
    while len(r) > 1 and float(np.hypot(*(r[-1] - r[0]))) <= eps:
        r = r[:-1]
    return r


# ------------------------------------------------------------------ rings → one outline
def _where(reason: str) -> tuple[float, float] | None:
    if "[" in reason and "]" in reason:
        try:
            xy = reason[reason.index("[") + 1 : reason.index("]")].split()
            return (float(xy[0]), float(xy[1]))
        except (ValueError, IndexError):
            return None
    return None


def _check(label: str, stage: str, ring: FloatArray, scale: float) -> shapely.Polygon:
    """The ring as a shapely polygon, or the error saying why it is not a simple polygon."""
    area_floor = TOL.area * scale * scale
    if len(ring) < 3:
        raise DegenerateOutlineError(label, stage, len(ring), 0.0, diameter(ring))
    poly = shapely.Polygon(ring)
    if float(shapely.area(shapely.convex_hull(poly))) <= area_floor:  # collinear or coincident points
        raise DegenerateOutlineError(label, stage, len(ring), float(poly.area), diameter(ring))
    if not poly.is_valid:
        reason = explain_validity(poly)
        raise NonSimpleOutlineError(label, stage, reason.split("[")[0].strip(), _where(reason))
    if poly.area <= area_floor:
        raise DegenerateOutlineError(label, stage, len(ring), poly.area, diameter(ring))
    return poly


def assemble(label: str, rings: Sequence[FloatArray], *, outer: bool = False) -> tuple[FloatArray, int]:
    """The outer ring of a shape's rings, after checking that they describe one polygon.

    Rings with fewer than three distinct vertices enclose nothing and are ignored. The ring of
    largest area is the outline; every other ring must lie inside it (a hole), else the shape is
    several disjoint parts.

    Returns
    -------
    ring : (m, 2) float
    holes : int
        Holes dropped (0 unless ``outer``).

    Raises
    ------
    HolesError
        The shape has holes and ``outer`` is false.
    DisjointPartsError, NonSimpleOutlineError, DegenerateOutlineError
    """
    scale = extent(rings)
    eps = TOL.coincide * scale
    cleaned = [dedupe_ring(np.asarray(r, float), eps) for r in rings]
    cleaned = [r for r in cleaned if len(r) >= 3]
    if not cleaned:
        raise DegenerateOutlineError(label, "flattened", max((len(r) for r in rings), default=0), 0.0, scale)
    polys = [shapely.Polygon(r) for r in cleaned]
    areas = [abs(float(shapely.area(p))) for p in polys]
    order = sorted(range(len(cleaned)), key=lambda i: -areas[i])
    main = order[0]
    ring = cleaned[main]
    shell = _check(label, "flattened", ring, scale)
    holes: list[float] = []
    parts: list[float] = []
    for i in order[1:]:
        inside = shell.contains(shapely.Point(cleaned[i][0])) or shell.contains(polys[i].representative_point())
        (holes if inside else parts).append(areas[i])
    if parts:
        raise DisjointPartsError(label, 1 + len(parts), [areas[main], *parts])
    if holes and not outer:
        raise HolesError(label, len(holes), holes)
    return ring, len(holes)


def chord_error(ring: FloatArray, vertices: FloatArray) -> float | None:
    """Hausdorff distance between a ring and a simplification of it whose vertices are some of its
    vertices, in order: the largest distance of a ring vertex from the chord that replaces it.

    That is an upper bound of the Hausdorff distance of the two boundaries (every chord point has a
    ring point at the same position along the chord, no farther from it than the ring's farthest
    vertex; every ring vertex is that close to its chord), and equals it unless another chord passes
    closer to the farthest vertex. ``O(m)``. ``None`` when ``vertices`` are not such a subsequence.

    Examples
    --------
    >>> ring = np.array([[0.0, 0.0], [1.0, 0.1], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    >>> chord_error(ring, ring[[0, 2, 3, 4]])
    0.1
    """
    m = len(ring)
    lookup = {(float(x), float(y)): i for i, (x, y) in enumerate(ring)}
    try:
        idx = np.array([lookup[(float(x), float(y))] for x, y in vertices])
    except KeyError:
        return None
    shift = (idx - idx[0]) % m
    if len(idx) < 3 or not bool(np.all(np.diff(shift) > 0)):
        return None
    r = np.roll(ring, -int(idx[0]), axis=0)
    ends = np.append(shift, m)
    k = np.searchsorted(ends, np.arange(m), side="right") - 1
    a, b = r[ends[k] % m], r[ends[k + 1] % m]
    ab = b - a
    L2 = (ab**2).sum(axis=1)
    t = np.clip(((r - a) * ab).sum(axis=1) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    return float(np.sqrt(((r - a - t[:, None] * ab) ** 2).sum(axis=1)).max())


def _segment_distances(points: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    ab = b - a
    L2 = float(ab @ ab)
    t = np.clip(((points - a) @ ab) / L2, 0.0, 1.0) if L2 > 0 else np.zeros(len(points))
    return np.asarray(np.hypot(*(points - a - t[:, None] * ab).T))


def douglas_peucker(ring: FloatArray, eps: float) -> NDArray[np.intp]:
    """Indices of the vertices Douglas–Peucker keeps of a closed ring (every dropped vertex is within
    ``eps`` of the chord between the kept vertices around it).

    The ring is split at vertex 0 and the vertex farthest from it, then each chain is simplified.
    Distances within :attr:`TOL.coincide` · extent of each other are ties, broken by the lower index
    (evenly flattened arcs have exact ties; so a drawing and its scaled copy keep the same vertices).
    (:func:`shapely.simplify` is not used: on polygon rings it can leave vertices farther than its
    tolerance from the result, 0.070 for a tolerance of 0.05 on a 300-vertex star.)

    Examples
    --------
    >>> ring = np.array([[0.0, 0.0], [1.0, 0.01], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    >>> douglas_peucker(ring, 0.05).tolist()
    [0, 2, 3, 4]
    """
    m = len(ring)
    tie = TOL.coincide * extent([ring])

    def first_max(d: FloatArray) -> int:
        return int(np.argmax(d >= d.max() - tie))

    far = first_max(np.hypot(*(ring - ring[0]).T))
    keep = np.zeros(m, bool)
    keep[[0, far]] = True
    closed = np.vstack([ring, ring[:1]])
    stack = [(0, far), (far, m)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        d = _segment_distances(closed[i + 1 : j], closed[i], closed[j])
        k = first_max(d)
        if d[k] > eps:
            mid = i + 1 + k
            keep[mid] = True
            stack += [(i, mid), (mid, j)]
    return np.flatnonzero(keep)


def simplify(label: str, ring: FloatArray, tolerance: float, *, holes: int = 0) -> Outline:
    """Simplify a flattened outer ring to within ``tolerance · D`` and measure the error.

    Douglas–Peucker (:func:`douglas_peucker`): every dropped vertex is within ``tolerance · D`` of the
    kept chord over it and the kept vertices lie on the ring, so the Hausdorff distance of the two
    boundaries is at most ``tolerance · D``. Should the result cross itself, the ring is simplified
    again with half the tolerance (at most :attr:`RES.simplify_retries` times). The distance reported
    is measured by :func:`chord_error`.

    Parameters
    ----------
    label : str
        The shape, as error messages name it.
    ring : (m, 2) float
        The flattened outer ring (simple; last vertex ≠ first).
    tolerance : float
        Fraction of ``D`` (the flattened ring's diameter), > 0.

    Raises
    ------
    NonSimpleOutlineError, DegenerateOutlineError
        The simplified outline crosses itself or collapses even with the smallest tolerance tried.
    """
    D = diameter(ring)
    _check(label, "flattened", ring, D)
    eps = tolerance * D
    for attempt in range(RES.simplify_retries + 1):
        verts = ring[douglas_peucker(ring, eps)]
        try:
            _check(label, "simplified", verts, D)
            break
        except (NonSimpleOutlineError, DegenerateOutlineError):
            if attempt == RES.simplify_retries:
                raise
            eps /= 2.0
    h = chord_error(ring, verts)
    assert h is not None  # the kept vertices are ring vertices, in order
    return Outline(vertices=verts, flattened=ring, diameter=D, hausdorff=h, holes=holes)
