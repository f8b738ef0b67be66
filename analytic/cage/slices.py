"""The slice graph: free-space cells per orientation slice, linked across neighbouring slices.

The configuration space of the part is ``R² × S¹``. An orientation *slice* is a closed
interval ``[θ₀, θ₁]`` of a partition ``0 = θ₀ < θ₁ < … < θ_m = 2π`` (θ periodic: slice
``m − 1`` neighbours slice ``0`` at ``2π ≡ 0``). For each slice and each *mode*

* ``"over"``: the free translations of **some** θ of the slice are contained in the cells
  (the forbidden sets are those forbidden at every θ of the slice) — a conservative
  over-approximation of the free space, whose bounded start component proves capture;
* ``"under"``: the cells hold only translations free at **every** θ of the slice — an
  under-approximation, whose paths are collision-free motions,

:meth:`SliceGraph.cells` returns the connected components (:class:`Cell`) of
``box \\ ∪ forbidden`` (shapely geometry; pieces touching at a point are one cell). The cell
touching the box boundary is the unbounded component (``bounded = False``). A node is the
pair ``(slice index, cell index)``; two nodes of neighbouring slices are adjacent when their
cells intersect (touching counts: the shared orientation belongs to both slices).

The graph is lazy (slices are computed on first use and cached per interval, so a refined
partition reuses every slice it keeps) and can be re-partitioned with :meth:`refined`.
It is the structure later searches (bottleneck / energy) run on: ``cells(i)``,
``neighbours(node)``, ``locate(i, point)`` and ``thetas`` are its whole interface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterator, Literal, cast

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from .scene import Scene, minkowski_sum, quad_segs_for, safe_buffer

__all__ = ["Cell", "SliceGraph", "Mode", "forbidden_set"]

Mode = Literal["over", "under"]
Node = tuple[int, int]
FloatArray = NDArray[np.float64]

#: Arc polygonisation error as a fraction of the slice's displacement bound δ.
ARC_FRACTION = 0.2


@dataclass(frozen=True, eq=False)
class Cell:
    """One connected component of a slice's free set.

    Attributes
    ----------
    slice : int
        Index of the slice in the partition it was built for.
    index : int
        Index among the slice's cells.
    geometry : shapely Polygon or MultiPolygon
        The closed cell (translations of the centroid).
    bounded : bool
        False for the component that reaches the box boundary (the unbounded one).
    """

    slice: int
    index: int
    geometry: BaseGeometry
    bounded: bool


def _rings(geom: BaseGeometry) -> list[tuple[FloatArray, list[FloatArray]]]:
    """(shell, holes) coordinate arrays of each polygon of ``geom``."""
    out = []
    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty:
            continue
        out.append((np.asarray(g.exterior.coords), [np.asarray(h.coords) for h in g.interiors]))
    return out


def _rotated(rings: list[tuple[FloatArray, list[FloatArray]]], angle: float, offset: FloatArray) -> list[BaseGeometry]:
    """The polygons of ``rings`` rotated by ``angle`` about the origin, then translated by ``offset``."""
    c, s = math.cos(angle), math.sin(angle)
    M = np.array([[c, s], [-s, c]])  # row vectors: xy @ M == R(angle) xy
    out = []
    for shell, holes in rings:
        if holes:
            out.append(shapely.Polygon(shell @ M + offset, [h @ M + offset for h in holes]))
        else:
            out.append(shapely.polygons(shell @ M + offset))
    return out


def _rotated_many(rings: list[tuple[FloatArray, list[FloatArray]]], angle: float, offsets: FloatArray) -> list[BaseGeometry]:
    """:func:`_rotated` for each row of ``offsets`` (k, 2), hole-free rings built in one call."""
    if any(holes for _, holes in rings):
        return [g for o in offsets for g in _rotated(rings, angle, o)]
    c, s = math.cos(angle), math.sin(angle)
    M = np.array([[c, s], [-s, c]])
    out: list[BaseGeometry] = []
    for shell, _ in rings:
        turned = shell @ M
        out.extend(shapely.polygons(turned[None, :, :] + np.asarray(offsets, dtype=float)[:, None, :]).tolist())
    return out


#: Douglas–Peucker tolerance of the slice shapes, as a fraction of their sampling error.
SIMPLIFY = 0.1
#: Orientations sampled across a slice for the swept (union) and common (intersection) shapes.
SAMPLES = 9


def sample_angles(half: float) -> FloatArray:
    """The :data:`SAMPLES` orientations ``φ_j`` spread evenly over ``[−half, half]``."""
    return np.linspace(-half, half, SAMPLES)


def sample_error(R: float, half: float) -> float:
    """Largest distance from a point at radius ≤ ``R`` turned by any φ ∈ [−half, half] to its nearest sample."""
    sub = 2.0 * half / (SAMPLES - 1)
    return R * 2.0 * math.sin(min(sub, 2 * math.pi) / 4.0)


def _turn(geom: BaseGeometry, angle: float) -> BaseGeometry:
    c, s_ = math.cos(angle), math.sin(angle)
    M = np.array([[c, s_], [-s_, c]])
    return shapely.transform(geom, lambda xy: xy @ M)


def common_shape(G: BaseGeometry, half: float, R: float, erosion: float, err: float) -> BaseGeometry:
    """A subset of ``∩_{|φ| ≤ half} R(φ) G``: the sampled intersection eroded by the sampling error (+ ``erosion``).

    A point ``w`` whose arc ``{R(−φ) w}`` would leave ``G`` between two samples comes within
    :func:`sample_error` of the nearest sample's copy of the boundary, so eroding by it is safe.
    """
    if G.is_empty:
        return G
    if half == 0:
        return safe_buffer(G, -erosion, inner=True, error=err) if erosion > 0 else G
    inter = shapely.intersection_all([_turn(G, float(f)) for f in sample_angles(half)])
    # erode by the simplification tolerance too, so the simplified outline stays inside
    e = sample_error(R, half) + erosion
    simp = SIMPLIFY * e
    out = safe_buffer(inter, -(e + simp), inner=True, error=err)
    return _simplified(out, simp)


def swept_shape(G: BaseGeometry, half: float, R: float, growth: float, err: float) -> BaseGeometry:
    """A superset of ``∪_{|φ| ≤ half} R(φ) G``: the sampled union grown by the sampling error (+ ``growth``)."""
    if G.is_empty:
        return G
    if half == 0:
        return safe_buffer(G, growth, inner=False, error=err) if growth > 0 else G
    uni = shapely.union_all([_turn(G, float(f)) for f in sample_angles(half)])
    e = sample_error(R, half) + growth
    simp = SIMPLIFY * e
    out = safe_buffer(uni, e + simp, inner=False, error=err)
    return _simplified(out, simp)


def _simplified(g: BaseGeometry, tol: float) -> BaseGeometry:
    """Douglas–Peucker within ``tol`` (the caller has already moved the outline by ``tol`` to the safe side)."""
    if tol <= 0 or g.is_empty:
        return g
    out = shapely.simplify(g, tol, preserve_topology=True)
    return out if not out.is_empty else g


#: Parts whose shapes are kept (least recently used dropped first).
PART_CACHE_SIZE = 8
#: Shapes kept per part before its cache is emptied (bounds memory under varied ``extra``).
PART_CACHE_ENTRIES = 2048
_PART_CACHE: dict[tuple[Any, ...], tuple[dict[Any, Any], dict[Any, Any], dict[Any, Any]]] = {}


def _part_cache(scene: Scene) -> tuple[dict[Any, Any], dict[Any, Any], dict[Any, Any]]:
    """The shape dictionaries (robot rings, obstacle shapes, grown part) of ``scene``'s part and radius.

    Keyed by the exact vertex bytes, radius and tolerances, so two scenes share them only
    when every input of the shapes is identical (the robots' positions are not an input).
    """
    L = np.ascontiguousarray(scene.local, dtype=float)
    key = (L.shape, L.tobytes(), float(scene.radius), float(scene.margin), float(scene.contact_tol), float(scene.rho))
    got = _PART_CACHE.pop(key, None)
    if got is None or sum(len(d) for d in got) > PART_CACHE_ENTRIES:
        got = ({}, {}, {})
    _PART_CACHE[key] = got  # most recent last
    while len(_PART_CACHE) > PART_CACHE_SIZE:
        _PART_CACHE.pop(next(iter(_PART_CACHE)))
    return got


def clear_part_cache() -> None:
    """Forget every cached part shape (benchmarks of cold queries)."""
    _PART_CACHE.clear()


class _PartShapes:
    """The part's shapes per (mode, slice half-width), as rings, cached (a dyadic partition has few widths).

    ``over`` (robots): ``∩_φ R(φ) (P₀ ⊕ disc r)`` eroded by the sampling error and the margin μ —
    every robot piece built from it is forbidden at **every** θ of the slice;
    ``under`` (robots): ``∪_φ R(φ) (P₀ ⊕ disc r)`` grown by the sampling error — it holds the
    robot's obstacle of **every** θ of the slice. Obstacles use ``P₀`` alone.
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        # the shapes depend on the part and radius only: shared by every query on the same part
        self._robot, self._obst, self._base = _part_cache(scene)
        #: union of the first ``fixed`` robots' (and the obstacles') pieces per (mode, slice), shared
        #: by every scene that has those robots first (cage regions vary only the last robot)
        self.fixed: dict[tuple[str, float, float, int], BaseGeometry] = {}

    def _grown(self, mode: str) -> BaseGeometry:
        g = self._base.get(mode)
        if g is None:
            sc = self.scene
            err = 0.1 * sc.margin
            if mode == "over":  # inscribed arcs within 0.1 μ (check_proof builds the same polygon)
                g = sc.part0.buffer(sc.radius, quad_segs=quad_segs_for(sc.radius, err), join_style="round") if sc.radius > 0 else sc.part0
            else:
                g = safe_buffer(sc.part0, sc.radius, inner=False, error=max(err, 1e-3 * sc.radius)) if sc.radius > 0 else sc.part0
            self._base[mode] = g
        return g

    def robot_shape(self, mode: str, half: float, extra: float = 0.0) -> list[tuple[FloatArray, list[FloatArray]]]:
        """Rings of the common (over) or swept (under) grown part for slices of half-width ``half``."""
        key = (mode, half, extra)
        g = self._robot.get(key)
        if g is None:
            sc = self.scene
            R = sc.rho + sc.radius
            d = sc.delta(half)
            err = max(ARC_FRACTION * d, 0.05 * sc.contact_tol)
            if mode == "over":
                geom = common_shape(self._grown("over"), half, R, sc.margin + extra, err)
            else:
                geom = swept_shape(self._grown("under"), half, R, extra, err)
            g = _rings(geom)
            self._robot[key] = g
        return g

    def obstacle_shape(self, mode: str, half: float) -> BaseGeometry:
        """Common (over) or swept (under) ``P₀``, to be reflected, rotated and summed with obstacles."""
        key = (mode, half)
        g = self._obst.get(key)
        if g is None:
            sc = self.scene
            d = sc.delta(half, with_radius=False)
            err = max(ARC_FRACTION * d, 0.05 * sc.contact_tol)
            if mode == "over":
                g = common_shape(sc.part0, half, sc.rho, sc.margin, err)
            else:
                g = swept_shape(sc.part0, half, sc.rho, 0.0, err)
            self._obst[key] = g
        return g


def forbidden_pieces(
    scene: Scene,
    shapes: _PartShapes,
    a: float,
    b: float,
    mode: str,
    extra: FloatArray | None = None,
    fixed: int = 0,
) -> list[BaseGeometry]:
    """The configuration obstacles of slice ``[a, b]`` in ``mode`` (see :mod:`.scene`), one per robot / obstacle piece.

    ``extra`` (k,) optionally erodes (over) or grows (under) robot ``i``'s obstacle by
    ``extra[i]`` more: a proof built so holds for every robot within that distance.
    """
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    pieces: list[BaseGeometry] = []
    ang = mid + math.pi  # −R(θm) X = R(θm + π) X
    first = 0
    if fixed > 0 and (extra is None or not np.any(extra[:fixed])):
        key = (mode, a, b, fixed)
        U = shapes.fixed.get(key)
        if U is None:
            sub = Scene(scene.polygon, scene.robots[:fixed], scene.radius, scene.obstacles)
            sub.__dict__.update({k: scene.__dict__[k] for k in ("local", "rho", "part0", "obstacle_geoms") if k in scene.__dict__})
            U = forbidden_set(sub, shapes, a, b, mode)
            shapes.fixed[key] = U
        if not U.is_empty:
            pieces.append(U)
        first = fixed
    _robot_pieces(pieces, scene, shapes, mode, half, ang, extra, first)
    if first > 0:
        return pieces
    if scene.obstacles:
        E = shapes.obstacle_shape(mode, half)
        if not E.is_empty:
            Er = shapely.union_all(_rotated(_rings(E), ang, np.zeros(2)))
            for o in scene.obstacle_geoms:
                pieces.append(minkowski_sum(o, Er))
    return pieces


def _robot_pieces(
    pieces: list[BaseGeometry], scene: Scene, shapes: _PartShapes, mode: str, half: float, ang: float, extra: FloatArray | None, first: int
) -> None:
    """Append the pieces of robots ``first …`` (grouped by their extra erosion, one call per group)."""
    R = scene.robots[first:]
    if not len(R):
        return
    if extra is None:
        pieces.extend(_rotated_many(shapes.robot_shape(mode, half, 0.0), ang, R))
        return
    e = np.asarray(extra, dtype=float)[first:]
    for val in dict.fromkeys(e.tolist()):
        pieces.extend(_rotated_many(shapes.robot_shape(mode, half, float(val)), ang, R[e == val]))


def forbidden_set(scene: Scene, shapes: _PartShapes, a: float, b: float, mode: str, extra: FloatArray | None = None) -> BaseGeometry:
    """The union of :func:`forbidden_pieces`."""
    pieces = forbidden_pieces(scene, shapes, a, b, mode, extra)
    return shapely.union_all(pieces) if pieces else shapely.Polygon()


@dataclass
class _Slice:
    """One evaluated slice: its cells (index 0 is the unbounded one) and the filled outer obstacles."""

    forbidden: BaseGeometry
    cells: list[BaseGeometry | None]  # cells[0] (unbounded) built on demand
    filled: list[BaseGeometry]
    tree: shapely.STRtree | None = None
    _bounded: Any = field(default=None, repr=False)
    _filled: Any = field(default=None, repr=False)

    def bounded(self) -> NDArray[np.object_]:
        """The bounded cells ``cells[1:]`` as an object array (built once)."""
        if self._bounded is None:
            self._bounded = np.array(self.cells[1:], dtype=object)
        return cast("NDArray[np.object_]", self._bounded)

    def filled_array(self) -> NDArray[np.object_]:
        """:attr:`filled` as an object array (built once)."""
        if self._filled is None:
            self._filled = np.array(self.filled, dtype=object)
        return cast("NDArray[np.object_]", self._filled)


def _evaluate(
    scene: Scene,
    shapes: _PartShapes,
    a: float,
    b: float,
    mode: str,
    extra: FloatArray | None,
    fixed: int = 0,
    more: tuple[BaseGeometry, ...] = (),
) -> _Slice:
    """Cells of one slice: the bounded ones are the holes of the forbidden union (minus what lies inside).

    A hole whose ring touches the shell (directly or through holes touching it) is joined to
    the unbounded region at that point and is left open in :attr:`_Slice.filled`.
    ``more`` adds orientation-independent forbidden translations (the energy cap of
    :mod:`.energy`), exact in both modes.
    """
    pieces = forbidden_pieces(scene, shapes, a, b, mode, extra, fixed) + list(more)
    U = shapely.union_all(pieces) if pieces else shapely.Polygon()
    parts = shapely.get_parts(U)
    parts = parts[~shapely.is_empty(parts)] if len(parts) else parts
    polys: list[BaseGeometry] = parts.tolist()
    nholes = shapely.get_num_interior_rings(parts) if len(parts) else np.zeros(0, dtype=int)
    cells: list[BaseGeometry | None] = [None]
    filled: list[BaseGeometry] = []
    if not nholes.any():
        filled = shapely.polygons(shapely.get_exterior_ring(parts)).tolist() if polys else []
    else:
        # a polygon can lie in another's hole only when there are several
        reps = shapely.point_on_surface(parts) if len(polys) > 1 else None
        nested = np.zeros(len(polys), dtype=bool)
        fills: list[tuple[int, list[BaseGeometry]]] = []
        for gi, g in enumerate(polys):
            open_holes: list[BaseGeometry] = []
            nh = int(nholes[gi])
            hs = shapely.polygons(shapely.get_interior_ring(g, np.arange(nh))).tolist() if nh else []
            if hs:
                groups = _components(shapely.MultiPolygon(hs) if len(hs) > 1 else hs[0], as_groups=True) if len(hs) > 1 else [hs]
                shell = shapely.get_exterior_ring(g)
                for grp in groups:
                    if shapely.intersects(shell, shapely.get_exterior_ring(grp)).any():
                        open_holes.extend(grp)
                        continue
                    region = grp[0] if len(grp) == 1 else shapely.union_all(grp)
                    if reps is None:
                        cells.append(region)
                        continue
                    inside = shapely.contains(region, reps)
                    inside[gi] = False
                    if inside.any():
                        nested |= inside
                        free = region.difference(shapely.union_all([polys[q] for q in np.flatnonzero(inside)]))
                        cells.extend(_components(free))
                    else:
                        cells.append(region)
            fills.append((gi, open_holes))
        for gi, open_holes in fills:
            if not nested[gi]:
                if open_holes:
                    filled.append(shapely.Polygon(polys[gi].exterior.coords, [h.exterior.coords for h in open_holes]))
                else:
                    filled.append(shapely.polygons(polys[gi].exterior))
    if filled:
        shapely.prepare(np.array(filled, dtype=object))
    return _Slice(U, cells, filled)


def _components(free: BaseGeometry, as_groups: bool = False) -> Any:
    """Connected components of a polygonal set (parts touching at points merged).

    Returns geometries, or with ``as_groups`` the lists of polygons of each component.
    """
    parts = [g for g in getattr(free, "geoms", [free]) if not g.is_empty and g.area > 0]
    if len(parts) <= 1:
        return [parts] if as_groups and parts else parts
    tree = shapely.STRtree(parts)
    left, right = tree.query(parts, predicate="intersects")
    parent = list(range(len(parts)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for i, j in zip(left.tolist(), right.tolist()):
        ri, rj = find(i), find(j)
        if ri != rj:
            parent[ri] = rj
    groups: dict[int, list[BaseGeometry]] = {}
    for i, g in enumerate(parts):
        groups.setdefault(find(i), []).append(g)
    if as_groups:
        return list(groups.values())
    return [gs[0] if len(gs) == 1 else shapely.MultiPolygon(gs) for gs in groups.values()]


@dataclass
class SliceGraph:
    """Lazily built free-space cells over an orientation partition (see the module docstring).

    Parameters
    ----------
    scene : Scene
    mode : "over" or "under"
    thetas : (m + 1,) float
        Slice boundaries, strictly increasing from 0 to 2π.
    extra : (k,) float, optional
        Per-robot extra erosion (over) / growth (under) of the configuration obstacles.

    Attributes
    ----------
    evaluations : int
        Number of slices computed so far (cache misses), shared with refinements.
    """

    scene: Scene
    mode: Mode
    thetas: FloatArray
    extra: FloatArray | None = None
    _cache: dict[tuple[float, float], _Slice] = field(default_factory=dict, repr=False)
    _shapes: _PartShapes | None = field(default=None, repr=False)
    _links_cache: dict[tuple[tuple[float, float], tuple[float, float]], dict[int, list[int]]] = field(default_factory=dict, repr=False)
    counter: list[int] = field(default_factory=lambda: [0], repr=False)
    memo: dict[Any, Any] = field(default_factory=dict, repr=False)
    fixed: int = 0

    def __post_init__(self) -> None:
        self.thetas = np.asarray(self.thetas, dtype=float)
        t = self.thetas.tolist()
        self._iv = list(zip(t[:-1], t[1:]))
        self._local: dict[tuple[int, int], dict[int, list[int]]] = {}
        if self._shapes is None:
            self._shapes = _PartShapes(self.scene)

    # --------------------------------------------------------------- structure
    @property
    def m(self) -> int:
        """Number of slices."""
        return len(self.thetas) - 1

    @property
    def evaluations(self) -> int:
        return self.counter[0]

    def interval(self, i: int) -> tuple[float, float]:
        """``(θ₀, θ₁)`` of slice ``i``."""
        return self._iv[i]

    def half_width(self, i: int) -> float:
        a, b = self.interval(i)
        return 0.5 * (b - a)

    def gap(self, i: int) -> float:
        """Width (length unit) between the over- and under-approximated obstacles of slice ``i``: ``2δ``."""
        return 2.0 * self.scene.delta(self.half_width(i))

    def _slice(self, i: int) -> _Slice:
        a, b = self.interval(i)
        key = (a, b)
        got = self._cache.get(key)
        if got is None:
            self.counter[0] += 1
            assert self._shapes is not None
            got = _evaluate(self.scene, self._shapes, a, b, self.mode, self.extra, self.fixed)
            self._cache[key] = got
        return got

    def forbidden(self, i: int) -> BaseGeometry:
        """The union of configuration obstacles of slice ``i`` (this graph's mode)."""
        return self._slice(i).forbidden

    def cell_count(self, i: int) -> int:
        """Number of cells of slice ``i`` (cell 0 is the unbounded one)."""
        return len(self._slice(i).cells)

    def geometry(self, i: int, j: int) -> BaseGeometry:
        """Geometry of cell ``j`` of slice ``i`` (cell 0, the unbounded one, is clipped to the box)."""
        sl = self._slice(i)
        g = sl.cells[j]
        if g is None:
            box = shapely.box(*self.scene.box)
            outer = shapely.union_all(sl.filled) if sl.filled else shapely.Polygon()
            g = box.difference(outer) if not outer.is_empty else box
            sl.cells[0] = g
        return g

    def cells(self, i: int) -> tuple[Cell, ...]:
        """The cells of slice ``i`` (computed on first use); ``cells(i)[0]`` is unbounded."""
        sl = self._slice(i)
        return tuple(Cell(i, j, self.geometry(i, j), j != 0) for j in range(len(sl.cells)))

    def bounded(self, node: Node) -> bool:
        return node[1] != 0

    def _outside_fill(self, k: int, g: BaseGeometry) -> bool:
        """True when ``g`` meets the closure of the unbounded region of slice ``k``."""
        for f in self._slice(k).filled:
            if f.contains_properly(g):
                return False
        return True

    def _tree(self, k: int) -> shapely.STRtree | None:
        sl = self._slice(k)
        if len(sl.cells) <= 1:
            return None
        if sl.tree is None:
            sl.tree = shapely.STRtree(sl.cells[1:])
        return sl.tree

    def locate(self, i: int, point: FloatArray) -> int | None:
        """Index of the cell of slice ``i`` that covers ``point`` (None if it is forbidden there)."""
        sl = self._slice(i)
        p = shapely.Point(float(point[0]), float(point[1]))
        tree = self._tree(i)
        if tree is not None:
            hits = tree.query(p, predicate="intersects")
            if len(hits):
                return int(hits[0]) + 1
        for f in sl.filled:
            if f.contains_properly(p):
                return None
        return 0

    def _links(self, i: int, k: int) -> dict[int, list[int]]:
        """For every cell of slice ``i``, the cells of slice ``k`` it meets (cached per pair of intervals)."""
        key = (self.interval(i), self.interval(k))
        got = self._links_cache.get(key)
        if got is not None:
            return got
        si, sk = self._slice(i), self._slice(k)
        links: dict[int, list[int]] = {j: [] for j in range(len(si.cells))}
        links[0].append(0)  # far away, both unbounded regions coincide
        bi, bk = si.bounded(), sk.bounded()
        if len(bi) and len(bk):
            if len(bi) * len(bk) <= 64:
                left, right = np.nonzero(shapely.intersects(bi[:, None], bk[None, :]))
            else:
                left, right = shapely.STRtree(bk).query(bi, predicate="intersects")
            for x, y in zip(left.tolist(), right.tolist()):
                links[x + 1].append(y + 1)
        if len(bi):  # bounded cells of i meeting the unbounded region of k
            fk = sk.filled_array()
            inside = shapely.contains_properly(fk[:, None], bi[None, :]).any(axis=0) if len(fk) else np.zeros(len(bi), dtype=bool)
            for x in np.flatnonzero(~inside).tolist():
                links[x + 1].append(0)
        if len(bk):  # the unbounded region of i meeting bounded cells of k
            fi = si.filled_array()
            inside = shapely.contains_properly(fi[:, None], bk[None, :]).any(axis=0) if len(fi) else np.zeros(len(bk), dtype=bool)
            links[0].extend((np.flatnonzero(~inside) + 1).tolist())
        self._links_cache[key] = links
        return links

    def _links_at(self, i: int, k: int) -> dict[int, list[int]]:
        """:meth:`_links` through a cache keyed by this partition's slice indices."""
        got = self._local.get((i, k))
        if got is None:
            got = self._links(i, k)
            self._local[(i, k)] = got
        return got

    def neighbours(self, node: Node) -> Iterator[Node]:
        """Nodes of slices ``i − 1`` and ``i + 1`` (cyclic) whose cells meet this node's cell."""
        i, j = node
        for k in {(i - 1) % self.m, (i + 1) % self.m}:
            for h in self._links(i, k)[j]:
                yield (k, h)

    def refined(self, split: set[int] | list[int]) -> "SliceGraph":
        """A graph over the partition with slices ``split`` halved (the cache is shared)."""
        t = self.thetas
        new = [float(t[0])]
        for i in range(self.m):
            if i in split:
                new.append(0.5 * (float(t[i]) + float(t[i + 1])))
            new.append(float(t[i + 1]))
        g = SliceGraph(self.scene, self.mode, np.array(new), self.extra, self._cache, self._shapes, self._links_cache, self.counter, self.memo, self.fixed)
        return g

    def search(self, starts: list[Node], max_hits: int = 1) -> tuple[dict[Node, Node | None], list[Node]]:
        """Breadth-first search from ``starts`` over bounded cells.

        Unbounded cells reached are recorded as *hits* and not expanded; the search stops
        after ``max_hits`` of them. Returns the parent map of the visited nodes (a start maps
        to None) and the hits (empty: the start's component is bounded, the part is caged in
        this approximation).
        """
        parent: dict[Node, Node | None] = {}
        queue: list[Node] = []
        hits: list[Node] = []
        for s in starts:
            if s not in parent:
                parent[s] = None
                queue.append(s)
        head = 0
        m = self.m
        links_at = self._links_at
        while head < len(queue):
            node = queue[head]
            head += 1
            i, j = node
            if j == 0:
                hits.append(node)
                if len(hits) >= max_hits:
                    break
                continue
            for k in (i - 1) % m, (i + 1) % m:
                for h in links_at(i, k)[j]:
                    nb = (k, h)
                    if nb not in parent:
                        parent[nb] = node
                        queue.append(nb)
        return parent, hits


def uniform_thetas(m: int) -> FloatArray:
    """``m + 1`` boundaries of ``m`` equal slices of ``[0, 2π]``."""
    return np.linspace(0.0, 2.0 * math.pi, m + 1)
