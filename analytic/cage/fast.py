"""The fast slice evaluator: the reference geometry, with the unions that cannot form a hole left out.

:class:`FastEvaluator` computes the same cells as :class:`~analytic.cage.evaluators.ReferenceEvaluator`
(the same point sets; the corpus test of ``tests/analytic/test_cage_evaluators.py`` holds the
two to identical verdicts) with fewer polygon overlays:

* A bounded cell is a hole of the union of the slice's configuration obstacles. A hole lies in
  a bounded component of the complement, so it is enclosed by one connected component of the
  pieces' *intersection graph* (two pieces adjacent when they meet; touching counts). The
  components are found with box tests and one vectorised ``intersects`` on the candidate pairs.
* A component of one hole-free piece needs no union: it is its own filled obstacle.
* A component of hole-free **convex** pieces whose intersection graph is a tree has a union
  without holes: by the nerve theorem the union of closed convex sets is homotopy equivalent to
  the nerve of the family, and a nerve whose 1-skeleton is a tree is contractible (no triple
  meets without a cycle). Its union is built only if a search asks for its filled shape.
* Every other component is united (one ``union_all`` each) and its holes are analysed as the
  reference does (:func:`~analytic.cage.evaluators.cells_of_parts`), together with the other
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

from .evaluators import PieceGroup, SliceCells, cells_of_parts, forbidden_set, piece_groups
from .scene import Scene

__all__ = ["FastEvaluator"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@functools.cache
def _pairs(n: int) -> tuple[IntArray, IntArray]:
    """The index pairs ``i < j`` of ``n`` items (read-only)."""
    i, j = np.triu_indices(n, 1)
    i.setflags(write=False)
    j.setflags(write=False)
    return i, j


def _find(parent: list[int], x: int) -> int:
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


def _candidate_edges(scene: Scene, groups: list[PieceGroup], geoms: list[BaseGeometry], start: list[int]) -> tuple[IntArray, IntArray, NDArray[np.bool_]]:
    """Pairs of pieces that may meet (every meeting pair is among them) and whether each pair is known to meet.

    Copies of one robot shape are tested on their difference of positions (:meth:`Part.robot_difference`:
    exact for a convex shape); other pairs on their boxes, then with ``intersects``.
    """
    I: list[IntArray] = []
    J: list[IntArray] = []
    sure: list[NDArray[np.bool_]] = []
    robot = [q for q, g in enumerate(groups) if g.shape is not None and g.offsets is not None and len(g.offsets) > 1]
    for q in robot:
        g = groups[q]
        assert g.shape is not None and g.offsets is not None
        body, convex = scene.part.robot_difference(*g.shape)
        i, j = _pairs(len(g.offsets))
        c, s_ = math.cos(g.angle), math.sin(g.angle)
        d = (g.offsets[i] - g.offsets[j]) @ np.array([[c, -s_], [s_, c]])  # Rᵀ (p − q) as rows
        near = shapely.contains_xy(body, d[:, 0], d[:, 1])
        I.append(i[near] + start[q])
        J.append(j[near] + start[q])
        sure.append(np.full(int(near.sum()), convex, dtype=bool))
    p = len(geoms)
    others = len(robot) != len(groups) or len(robot) > 1
    if others and p > 1:  # pairs across groups (and within the non-robot groups): boxes, then intersects
        grp = np.repeat(np.arange(len(groups)), np.diff(np.r_[start, p]))
        bounds = shapely.bounds(np.array(geoms, dtype=object))
        i, j = _pairs(p)
        keep = (grp[i] != grp[j]) | ~np.isin(grp[i], robot)
        i, j = i[keep], j[keep]
        near = (bounds[i, 0] <= bounds[j, 2]) & (bounds[j, 0] <= bounds[i, 2]) & (bounds[i, 1] <= bounds[j, 3]) & (bounds[j, 1] <= bounds[i, 3])
        i, j = i[near], j[near]
        arr = np.array(geoms, dtype=object)
        hit = shapely.intersects(arr[i], arr[j]) if len(i) else np.zeros(0, dtype=bool)
        I.append(i[hit])
        J.append(j[hit])
        sure.append(np.ones(int(hit.sum()), dtype=bool))
    if not I:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp), np.zeros(0, dtype=bool)
    return np.concatenate(I), np.concatenate(J), np.concatenate(sure)


def _prepared(polys: list[BaseGeometry]) -> list[BaseGeometry]:
    if polys:
        shapely.prepare(np.array(polys, dtype=object))
    return polys


def _union_parts(geoms: list[BaseGeometry]) -> NDArray[np.object_]:
    """The non-empty polygons of the union of ``geoms``."""
    U = geoms[0] if len(geoms) == 1 else shapely.union_all(geoms)
    parts = shapely.get_parts(U)
    return parts[~shapely.is_empty(parts)] if len(parts) else parts


def _reference_cells(pieces: list[BaseGeometry]) -> SliceCells:
    """:func:`~analytic.cage.evaluators.slice_cells` of the pieces (their union analysed)."""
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
        if not pieces:
            return SliceCells(shapely.Polygon(), [None], [])
        if len(pieces) == 1 and pieces[0].geom_type == "Polygon" and not shapely.get_num_interior_rings(pieces[0]):
            return SliceCells(pieces[0], [None], _prepared([pieces[0]]))
        start = np.cumsum([0] + [len(grp.pieces) for grp in groups[:-1]]).tolist()
        i, j, sure = _candidate_edges(scene, groups, pieces, start)
        p = len(pieces)
        parent = list(range(p))
        for x, y in zip(i.tolist(), j.tolist()):
            rx, ry = _find(parent, x), _find(parent, y)
            if rx != ry:
                parent[rx] = ry
        roots = [_find(parent, x) for x in range(p)]
        comps: dict[int, list[int]] = {}
        for x, r in enumerate(roots):
            comps.setdefault(r, []).append(x)
        if len(comps) == 1:  # one component: the reference analysis of the union (no union skipped)
            return _reference_cells(pieces)
        # a component needs no union now when it is one hole-free polygon, or hole-free convex copies
        # meeting as a tree (every edge known: the nerve theorem leaves no hole)
        convex = np.zeros(p, dtype=bool)
        for q, grp in enumerate(groups):
            if grp.shape is not None and scene.part.robot_difference(*grp.shape)[1]:
                convex[start[q] : start[q] + len(grp.pieces)] = True
        plain = np.array([g.geom_type == "Polygon" and not shapely.get_num_interior_rings(g) for g in pieces], dtype=bool)
        edges: dict[int, int] = {}
        unsure: set[int] = set()
        for x, ok in zip(i.tolist(), sure.tolist()):
            r = roots[x]
            edges[r] = edges.get(r, 0) + 1
            if not ok:
                unsure.add(r)
        lazy: list[list[int]] = []
        united: list[NDArray[np.object_]] = []
        for r, mem in comps.items():
            if len(mem) == 1 and plain[mem[0]]:
                lazy.append(mem)
            elif r not in unsure and bool(np.all(convex[mem] & plain[mem])) and edges.get(r, 0) == len(mem) - 1:
                lazy.append(mem)
            else:
                united.append(_union_parts([pieces[x] for x in mem]))
        if any(bool(np.any(shapely.get_num_interior_rings(u))) for u in united):
            # a hole somewhere: the reference analysis over every component (one may lie in another's hole)
            parts = np.concatenate(united + [_union_parts([pieces[x] for x in mem]) for mem in lazy])
            cells, filled = cells_of_parts(parts)
            return SliceCells(lambda: shapely.union_all(pieces), cells, filled)
        done = [g for u in united for g in u.tolist()]
        bounds = shapely.bounds(np.array(pieces, dtype=object))
        box = np.array(
            [bounds[mem].min(axis=0)[:2].tolist() + bounds[mem].max(axis=0)[2:].tolist() for mem in lazy]
            + (shapely.bounds(np.array(done, dtype=object)).tolist() if done else []),
            dtype=float,
        ).reshape(-1, 4)

        def filled() -> list[BaseGeometry]:
            out = [g for mem in lazy for g in _union_parts([pieces[x] for x in mem]).tolist()] + done
            return _prepared([shapely.polygons(shapely.get_exterior_ring(g)) for g in out])

        return SliceCells(lambda: shapely.union_all(pieces), [None], filled, filled_bounds=box)

    def __repr__(self) -> str:
        return "FastEvaluator()"
