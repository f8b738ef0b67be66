"""The geometry of one orientation slice: configuration-obstacle pieces, their union, free cells.

The building blocks the slice evaluators of :mod:`.evaluators` and :mod:`.fast` share:
:func:`piece_groups` / :func:`forbidden_pieces` (the robots' turned shapes placed at each robot,
the obstacles' Minkowski sums, the fixed robots' cached union), :func:`forbidden_set` (their
union), :func:`cells_of_parts` (the free cells and filled outer obstacles of a union, the hole
analysis) and :class:`SliceCells` (one evaluated slice, with lazily built parts).
"""

from __future__ import annotations

import math
from typing import Any, Callable, NamedTuple

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from .scene import Scene
from .shapes import Rings, minkowski_sum, rings_of

__all__ = [
    "PieceGroup",
    "SliceCells",
    "cells_of_parts",
    "components",
    "forbidden_pieces",
    "forbidden_set",
    "piece_groups",
    "slice_cells",
]

FloatArray = NDArray[np.float64]


class SliceCells:
    """One evaluated slice.

    Attributes
    ----------
    forbidden : shapely geometry
        The union of the slice's configuration obstacles (translations of the centroid); an
        evaluator may build it on first access.
    cells : list
        ``cells[0]`` stands for the unbounded cell (None: built on demand by the slice graph,
        clipped to the scene's box); ``cells[1:]`` are the bounded free cells.
    filled : list of shapely polygons
        The outer obstacles with their bounded holes filled (prepared): the unbounded cell is
        the box minus their union. A hole joined to the outside at a point stays open. An
        evaluator may build them on first access (:meth:`filled_bounds` is known before).
    tree : shapely.STRtree or None
        The slice graph's search tree of the bounded cells (built by it on first use).

    Parameters
    ----------
    forbidden : shapely geometry or callable() -> geometry
    cells : list
    filled : list of shapely polygons, or callable() -> list
    filled_bounds : (f, 4) float, optional
        With a callable ``filled``: boxes ``(xmin, ymin, xmax, ymax)`` such that every filled
        polygon lies in one of them (a filled polygon can properly contain a set only when one
        box holds that set's box strictly inside).
    """

    __slots__ = ("cells", "tree", "_forbidden", "_filled", "_filled_bounds", "_bounded", "_bounded_bounds", "_filled_arr", "_boxes", "_fboxes")

    def __init__(
        self,
        forbidden: BaseGeometry | Callable[[], BaseGeometry],
        cells: list[BaseGeometry | None],
        filled: list[BaseGeometry] | Callable[[], list[BaseGeometry]],
        tree: shapely.STRtree | None = None,
        filled_bounds: FloatArray | None = None,
    ) -> None:
        self._forbidden = forbidden
        self.cells = cells
        self._filled = filled
        self.tree = tree
        self._filled_bounds = filled_bounds
        self._bounded: NDArray[np.object_] | None = None
        self._bounded_bounds: FloatArray | None = None
        self._filled_arr: NDArray[np.object_] | None = None
        self._boxes: list[list[float]] | None = None
        self._fboxes: list[list[float]] | None = None

    def __repr__(self) -> str:
        return f"SliceCells({len(self.cells) - 1} bounded cells)"

    @property
    def forbidden(self) -> BaseGeometry:
        f = self._forbidden
        if callable(f):
            f = self._forbidden = f()
        return f

    @property
    def filled(self) -> list[BaseGeometry]:
        f = self._filled
        if callable(f):
            f = self._filled = f()
            self._filled_bounds = self._fboxes = None  # the boxes of the polygons themselves from now on
        return f

    def filled_boxes(self) -> list[list[float]]:
        """:meth:`filled_bounds` as lists ``[xmin, ymin, xmax, ymax]`` (for plain loops; built once)."""
        if self._fboxes is None:
            self._fboxes = self.filled_bounds().tolist()
        return self._fboxes

    def bounded_boxes(self) -> list[list[float]]:
        """:meth:`bounded_bounds` as lists ``[xmin, ymin, xmax, ymax]`` (built once)."""
        if self._boxes is None:
            self._boxes = self.bounded_bounds().tolist()
        return self._boxes

    def filled_bounds(self) -> FloatArray:
        """(f, 4) float: boxes holding the filled polygons (of the polygons themselves once built)."""
        if self._filled_bounds is None:
            fl = self.filled
            self._filled_bounds = shapely.bounds(np.array(fl, dtype=object)) if fl else np.zeros((0, 4))
        return self._filled_bounds

    def bounded(self) -> NDArray[np.object_]:
        """The bounded cells ``cells[1:]`` as an object array (built once)."""
        if self._bounded is None:
            self._bounded = np.array(self.cells[1:], dtype=object)
        return self._bounded

    def bounded_bounds(self) -> FloatArray:
        """(c, 4) float: the boxes of the bounded cells (built once)."""
        if self._bounded_bounds is None:
            b = self.bounded()
            self._bounded_bounds = shapely.bounds(b) if len(b) else np.zeros((0, 4))
        return self._bounded_bounds

    def filled_array(self) -> NDArray[np.object_]:
        """:attr:`filled` as an object array (built once)."""
        if self._filled_arr is None:
            self._filled_arr = np.array(self.filled, dtype=object)
        return self._filled_arr


def _rotated(rings: Rings, angle: float, offset: FloatArray) -> list[BaseGeometry]:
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


def _rotated_many(rings: Rings, angle: float, offsets: FloatArray) -> list[BaseGeometry]:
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


def forbidden_pieces(
    scene: Scene,
    a: float,
    b: float,
    mode: str,
    extra: FloatArray | None = None,
    fixed: int = 0,
) -> list[BaseGeometry]:
    """The configuration obstacles of slice ``[a, b]`` in ``mode`` (see :mod:`.scene`), one per robot / obstacle piece.

    ``extra`` (k,) optionally erodes (over) or grows (under) robot ``i``'s obstacle by
    ``extra[i]`` more: a proof built so holds for every robot within that distance. With
    ``fixed > 0`` (and no ``extra`` on them) the first ``fixed`` robots and the obstacles come
    as one piece, their union, cached on the scene's part.
    """
    return [g for grp in piece_groups(scene, a, b, mode, extra, fixed) for g in grp.pieces]


class PieceGroup(NamedTuple):
    """Configuration obstacles of one slice built alike (see :func:`piece_groups`)."""

    pieces: list[BaseGeometry]
    """The pieces (shapely polygons, or multi-part geometry for ``shape = None``)."""
    shape: tuple[str, float, float] | None
    """``(mode, half-width, extra)`` of the part's robot shape they are copies of (None: obstacles, fixed union)."""
    offsets: FloatArray | None
    """(g, 2) float: the robots they are placed at (their copies of the shape are turned by ``angle``)."""
    angle: float
    """The turn ``θm + π`` of the shape's copies (radians)."""


def piece_groups(
    scene: Scene,
    a: float,
    b: float,
    mode: str,
    extra: FloatArray | None = None,
    fixed: int = 0,
) -> list[PieceGroup]:
    """:func:`forbidden_pieces` in groups: the robots' copies of one turned shape per group (one per
    distinct ``extra``), then the fixed robots' union or the obstacles' pieces."""
    part = scene.part
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    groups: list[PieceGroup] = []
    ang = mid + math.pi  # −R(θm) X = R(θm + π) X
    first = 0
    if fixed > 0 and (extra is None or not np.any(extra[:fixed])):
        key = (np.ascontiguousarray(scene.robots[:fixed], dtype=float).tobytes() + scene.obstacles_key, mode, a, b)
        U = part.fixed_union(key)
        if U is None:
            sub = Scene(part, scene.robots[:fixed], scene.obstacles, scene.obstacle_geoms)
            U = forbidden_set(sub, a, b, mode)
            part.keep_fixed_union(key, U)
        if not U.is_empty:
            groups.append(PieceGroup([U], None, None, 0.0))
        first = fixed
    _robot_pieces(groups, scene, mode, half, ang, extra, first)
    if first > 0:
        return groups
    if scene.obstacles:
        E = part.obstacle_shape(mode, half)
        if not E.is_empty:
            Er = shapely.union_all(_rotated(rings_of(E), ang, np.zeros(2)))
            groups.append(PieceGroup([minkowski_sum(o, Er) for o in scene.obstacle_geoms], None, None, 0.0))
    return groups


def _robot_pieces(
    groups: list[PieceGroup], scene: Scene, mode: str, half: float, ang: float, extra: FloatArray | None, first: int
) -> None:
    """Append the pieces of robots ``first …`` (grouped by their extra erosion, one call per group)."""
    R = scene.robots[first:]
    if not len(R):
        return
    part = scene.part
    if extra is None:
        groups.append(PieceGroup(_rotated_many(part.robot_shape(mode, half, 0.0), ang, R), (mode, half, 0.0), R, ang))
        return
    e = np.asarray(extra, dtype=float)[first:]
    for val in dict.fromkeys(e.tolist()):
        sel = R[e == val]
        groups.append(PieceGroup(_rotated_many(part.robot_shape(mode, half, float(val)), ang, sel), (mode, half, float(val)), sel, ang))


def forbidden_set(scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> BaseGeometry:
    """The union of :func:`forbidden_pieces`."""
    pieces = forbidden_pieces(scene, a, b, mode, extra, fixed)
    return shapely.union_all(pieces) if pieces else shapely.Polygon()


def slice_cells(scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> SliceCells:
    """Cells of one slice: the bounded ones are the holes of the forbidden union (minus what lies inside).

    A hole whose ring touches the shell (directly or through holes touching it) is joined to
    the unbounded region at that point and is left open in :attr:`SliceCells.filled`.
    """
    pieces = forbidden_pieces(scene, a, b, mode, extra, fixed)
    U = shapely.union_all(pieces) if pieces else shapely.Polygon()
    parts = shapely.get_parts(U)
    parts = parts[~shapely.is_empty(parts)] if len(parts) else parts
    cells, filled = cells_of_parts(parts)
    return SliceCells(U, cells, filled)


def cells_of_parts(parts: NDArray[np.object_]) -> tuple[list[BaseGeometry | None], list[BaseGeometry]]:
    """The cells and filled outer obstacles (prepared) of the polygons ``parts`` of a forbidden union.

    ``parts`` (p,) are the non-empty polygons of the union (interiors disjoint). Returns
    ``cells`` (``cells[0]`` None, the unbounded cell) and ``filled`` as :class:`SliceCells` holds them.
    """
    polys: list[BaseGeometry] = parts.tolist()
    nholes = shapely.get_num_interior_rings(parts) if len(parts) else np.zeros(0, dtype=int)
    cells: list[BaseGeometry | None] = [None]
    filled: list[BaseGeometry] = []
    if len(polys) == 1 and nholes[0] == 1:  # the common case of a caging slice, in fewer calls
        g = polys[0]
        shell, ring = shapely.get_exterior_ring(g), shapely.get_interior_ring(g, 0)
        if shapely.intersects(shell, ring):
            f = shapely.Polygon(g.exterior.coords, [ring.coords])
        else:
            cells.append(shapely.polygons(ring))
            f = shapely.polygons(shell)
        shapely.prepare(f)
        return cells, [f]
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
                groups = components(shapely.MultiPolygon(hs) if len(hs) > 1 else hs[0], as_groups=True) if len(hs) > 1 else [hs]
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
                        cells.extend(components(free))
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
    return cells, filled


def components(free: BaseGeometry, as_groups: bool = False) -> Any:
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
