"""The fast slice evaluator: the reference geometry, with the unions that cannot form a hole left out.

:class:`FastEvaluator` computes the same cells as :class:`~analytic.cage.evaluators.ReferenceEvaluator`
(the same point sets; the corpus test of ``tests/analytic/test_cage_evaluators.py`` holds the
two to identical verdicts) with fewer polygon overlays:

* A bounded cell is a hole of the union of the slice's configuration obstacles. A hole lies in
  a bounded component of the complement, so it is enclosed by one connected component of the
  pieces' *intersection graph* (two pieces adjacent when they meet; touching counts). The
  graph's edges are over-estimated cheaply: copies of one robot shape by their difference of
  positions against the shape's difference body (exact for a convex shape, cached on the
  :class:`~analytic.cage.part.Part`), other pairs by their boxes.
* A component of one hole-free piece needs no union: it is its own filled obstacle.
* A component of hole-free **convex** pieces whose intersection graph is a tree has a union
  without holes: by the nerve theorem the union of closed convex sets is homotopy equivalent to
  the nerve of the family, and a nerve whose 1-skeleton is a tree is contractible (no triple
  meets without a cycle). Its union is built only if a search asks for its filled shape.
* Every other component is united (one ``union_all`` each) and its holes are analysed as the
  reference does (:func:`~analytic.cage.pieces.cells_of_parts`), together with the other
  components whenever one of them has a hole (a component may lie inside another's hole).
* The union of all pieces (:attr:`SliceCells.forbidden`) and the filled obstacles are built on
  first access only; their boxes are known at once (:meth:`SliceCells.filled_bounds`), so the
  slice graph skips most containment tests without them.

:meth:`FastEvaluator.forbidden` is the reference union (the bottleneck searches triangulate it).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from .pieces import PieceGroup, SliceCells, cells_of_parts, forbidden_set, piece_groups
from .scene import Scene

__all__ = ["FastEvaluator"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@functools.cache
def _pairs(n: int) -> tuple[IntArray, IntArray]:
    """The index pairs ``u < v`` of ``n`` items (read-only)."""
    u, v = np.triu_indices(n, 1)
    u.setflags(write=False)
    v.setflags(write=False)
    return u, v


def _find(parent: list[int], x: int) -> int:
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


def _copies(grp: PieceGroup) -> bool:
    """True for a group of one-ring copies of a robot shape, one per robot (a shape of several rings gives
    several pieces per robot: such a group is tested pair by pair)."""
    return grp.shape is not None and grp.offsets is not None and len(grp.offsets) == len(grp.pieces)


def _all_near(scene: Scene, grp: PieceGroup) -> bool:
    """True when every two robots of a robot group are within twice the shape's reach (their copies may
    all meet; a quick test in plain Python, decisive for the usual slice of a caging placement)."""
    if not _copies(grp):
        return False
    assert grp.shape is not None and grp.offsets is not None
    lim = 2.0 * scene.part.robot_difference(*grp.shape)[3]
    O = grp.offsets.tolist()
    n = len(O)
    return all(math.hypot(O[u][0] - O[v][0], O[u][1] - O[v][1]) <= lim for u in range(n) for v in range(u + 1, n))


def _meeting_pairs(scene: Scene, groups: list[PieceGroup], pieces: list[BaseGeometry]) -> list[tuple[int, int, bool]]:
    """Pairs ``(i, j, sure)`` of pieces that may meet (every meeting pair is among them); ``sure``: known to meet.

    Copies of one robot shape are tested on their difference of positions (:meth:`Part.robot_difference`:
    exact for a convex shape); other pairs on their boxes only (unsure when the boxes overlap). Plain Python
    loops: a slice has a handful of pieces, and small numpy calls cost more than they save.
    """
    out: list[tuple[int, int, bool]] = []
    start: list[int] = []
    off = 0
    cross = False
    for grp in groups:
        start.append(off)
        n = len(grp.pieces)
        if not _copies(grp):
            cross = True
        elif n > 1:
            assert grp.shape is not None and grp.offsets is not None
            normals, offsets, convex, _ = scene.part.robot_difference(*grp.shape)
            iu, iv = _pairs(n)
            O = grp.offsets
            c, s_ = math.cos(grp.angle), math.sin(grp.angle)
            d = (O[iu] - O[iv]) @ np.array([[c, -s_], [s_, c]])  # rows Rᵀ (p − q)
            near = (np.max(d @ normals.T - offsets, axis=1) <= 0).tolist()
            out.extend((int(u) + off, int(v) + off, convex) for u, v, h in zip(iu.tolist(), iv.tolist(), near) if h)
        off += n
    if len(groups) > 1:
        cross = True
    if cross:
        arr = np.array(pieces, dtype=object)
        B = shapely.bounds(arr).tolist()
        gid = [q for q, grp in enumerate(groups) for _ in grp.pieces]
        robot = [_copies(grp) for grp in groups]
        I: list[int] = []
        J: list[int] = []
        for u in range(off):
            bu = B[u]
            for v in range(u + 1, off):
                if gid[u] == gid[v] and robot[gid[u]]:
                    continue
                bv = B[v]
                if bu[0] <= bv[2] and bv[0] <= bu[2] and bu[1] <= bv[3] and bv[1] <= bu[3]:
                    I.append(u)
                    J.append(v)
        # an intersects test costs about as much as the union it might save: box-overlapping pairs count as
        # meeting, unsure (their component is united)
        out.extend((u, v, False) for u, v in zip(I, J))
    return out


def _prepared(polys: list[BaseGeometry]) -> list[BaseGeometry]:
    if polys:
        shapely.prepare(np.array(polys, dtype=object))
    return polys


def _union_parts(geoms: list[BaseGeometry]) -> NDArray[np.object_]:
    """The non-empty polygons of the union of ``geoms``."""
    U = geoms[0] if len(geoms) == 1 else shapely.union_all(geoms)
    parts: NDArray[np.object_] = shapely.get_parts(U)
    return parts[~shapely.is_empty(parts)] if len(parts) else parts


def _reference_cells(pieces: list[BaseGeometry]) -> SliceCells:
    """:func:`~analytic.cage.pieces.slice_cells` of the pieces (their union analysed)."""
    U = shapely.union_all(pieces)
    parts = shapely.get_parts(U)
    parts = parts[~shapely.is_empty(parts)] if len(parts) else parts
    cells, filled = cells_of_parts(parts)
    return SliceCells(U, cells, filled)


class FastEvaluator:
    """The fast :class:`~analytic.cage.evaluators.SliceEvaluator` (see the module docstring): the reference
    evaluator's cells and filled obstacles, with the unions that cannot form a hole skipped or deferred."""

    name = "fast"

    def forbidden(self, scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> BaseGeometry:
        return forbidden_set(scene, a, b, mode, extra, fixed)

    def cells(self, scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> SliceCells:
        groups = piece_groups(scene, a, b, mode, extra, fixed)
        pieces = [g for grp in groups for g in grp.pieces]
        p = len(pieces)
        if not p:
            return SliceCells(shapely.Polygon(), [None], [])
        if p == 1:
            g = pieces[0]
            if g.geom_type == "Polygon" and not shapely.get_num_interior_rings(g):
                return SliceCells(g, [None], _prepared([g]))
            return _reference_cells(pieces)
        if len(groups) == 1 and _all_near(scene, groups[0]):  # every pair may meet: one component
            return _reference_cells(pieces)
        pairs = _meeting_pairs(scene, groups, pieces)
        if len(pairs) == p * (p - 1) // 2:  # every pair may meet: one component, the reference analysis
            return _reference_cells(pieces)
        parent = list(range(p))
        for u, v, _ in pairs:
            ru, rv = _find(parent, u), _find(parent, v)
            if ru != rv:
                parent[ru] = rv
        roots = [_find(parent, x) for x in range(p)]
        comps: dict[int, list[int]] = {}
        for x, r in enumerate(roots):
            comps.setdefault(r, []).append(x)
        if len(comps) == 1:  # one component: the reference analysis of the union (no union skipped)
            return _reference_cells(pieces)
        # a component needs no union now when it is one hole-free polygon, or hole-free convex copies
        # meeting as a tree (every edge known: the nerve theorem leaves no hole)
        arr = np.array(pieces, dtype=object)
        plain = ((shapely.get_type_id(arr) == 3) & (shapely.get_num_interior_rings(arr) == 0)).tolist()  # 3: Polygon
        convex = [grp.shape is not None and _copies(grp) and scene.part.robot_difference(*grp.shape)[2] for grp in groups for _ in grp.pieces]
        edges: dict[int, int] = {}
        unsure: set[int] = set()
        for u, _, ok in pairs:
            r = roots[u]
            edges[r] = edges.get(r, 0) + 1
            if not ok:
                unsure.add(r)
        lazy: list[list[int]] = []
        united: list[NDArray[np.object_]] = []
        for r, mem in comps.items():
            if len(mem) == 1 and plain[mem[0]]:
                lazy.append(mem)
            elif r not in unsure and all(convex[x] and plain[x] for x in mem) and edges.get(r, 0) == len(mem) - 1:
                lazy.append(mem)
            else:
                united.append(_union_parts([pieces[x] for x in mem]))
        if any(bool(np.any(shapely.get_num_interior_rings(u))) for u in united):
            # a hole somewhere: the reference analysis over every component (one may lie in another's hole)
            parts = np.concatenate(united + [_union_parts([pieces[x] for x in mem]) for mem in lazy])
            cells, done_filled = cells_of_parts(parts)
            return SliceCells(lambda: shapely.union_all(pieces), cells, done_filled)
        done = [g for u in united for g in u.tolist()]
        B = shapely.bounds(arr).tolist()
        box = [
            [min(B[x][0] for x in mem), min(B[x][1] for x in mem), max(B[x][2] for x in mem), max(B[x][3] for x in mem)] for mem in lazy
        ]
        if done:
            box.extend(shapely.bounds(np.array(done, dtype=object)).tolist())

        def filled() -> list[BaseGeometry]:
            out = [pieces[mem[0]] if len(mem) == 1 else shapely.union_all([pieces[x] for x in mem]) for mem in lazy]
            # a tree of convex pieces touching at a point unites to several polygons
            flat = [g for u in out for g in (shapely.get_parts(u).tolist() if u.geom_type != "Polygon" else [u])] + done
            return _prepared(flat)

        return SliceCells(lambda: shapely.union_all(pieces), [None], filled, filled_bounds=np.array(box, dtype=float).reshape(-1, 4))

    def __repr__(self) -> str:
        return "FastEvaluator()"
