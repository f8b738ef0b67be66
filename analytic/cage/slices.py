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
partition reuses every slice it keeps) and can be re-partitioned with :meth:`refined`. Its
slices come from a :class:`~analytic.cage.evaluators.SliceEvaluator` (the reference one by
default); the part's shapes they are built from are cached on the scene's
:class:`~analytic.cage.part.Part`.
It is the structure later searches (bottleneck / energy) run on: ``cells(i)``,
``neighbours(node)``, ``locate(i, point)`` and ``thetas`` are its whole interface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterator, Literal

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from .evaluators import Evaluations, SliceCells, SliceEvaluator, evaluator_of, forbidden_set
from .scene import Scene
from .shapes import sample_angles, sample_error

__all__ = ["Cell", "SliceGraph", "Mode", "Node", "StartMove", "forbidden_set", "sample_angles", "sample_error", "uniform_thetas"]

Mode = Literal["over", "under"]
Node = tuple[int, int]
FloatArray = NDArray[np.float64]
#: A contact-leaving first move into a slice of the under-approximation: (cell index, point (2,)),
#: or None when none was found (see :func:`analytic.cage.verify.start_moves`).
StartMove = tuple[int, FloatArray] | None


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
    evaluator : SliceEvaluator, optional
        Computes the slices (default :class:`~analytic.cage.evaluators.ReferenceEvaluator`).
    fixed : int
        The first ``fixed`` robots' union (with the obstacles') is cached on the part.
    counter : Evaluations, optional
        The slice-evaluation count to add to (shared by the graphs of one query).

    Attributes
    ----------
    evaluations : int
        Number of slices computed so far (cache misses), shared with refinements.
    starts : dict
        Per slice interval, the contact-leaving first move found into it (or None when none
        was), filled by :func:`analytic.cage.verify.start_moves`; shared with refinements.
    """

    scene: Scene
    mode: Mode
    thetas: FloatArray
    extra: FloatArray | None = None
    evaluator: SliceEvaluator | None = None
    fixed: int = 0
    counter: Evaluations = field(default_factory=Evaluations, repr=False)
    starts: dict[tuple[float, float], StartMove] = field(default_factory=dict, repr=False)
    _cache: dict[tuple[float, float], SliceCells] = field(default_factory=dict, repr=False)
    _links_cache: dict[tuple[tuple[float, float], tuple[float, float]], dict[int, list[int]]] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.thetas = np.asarray(self.thetas, dtype=float)
        t = self.thetas.tolist()
        self._iv = list(zip(t[:-1], t[1:]))
        self._local: dict[tuple[int, int], dict[int, list[int]]] = {}
        self.evaluator = evaluator_of(self.evaluator)

    # --------------------------------------------------------------- structure
    @property
    def m(self) -> int:
        """Number of slices."""
        return len(self.thetas) - 1

    @property
    def evaluations(self) -> int:
        return self.counter.count

    def computed(self) -> dict[tuple[float, float], BaseGeometry]:
        """The forbidden unions computed so far (of this graph and its refinements), per slice interval."""
        return {key: sl.forbidden for key, sl in self._cache.items()}

    def interval(self, i: int) -> tuple[float, float]:
        """``(θ₀, θ₁)`` of slice ``i``."""
        return self._iv[i]

    def half_width(self, i: int) -> float:
        a, b = self.interval(i)
        return 0.5 * (b - a)

    def gap(self, i: int) -> float:
        """Width (length unit) between the over- and under-approximated obstacles of slice ``i``: ``2δ``."""
        return 2.0 * self.scene.delta(self.half_width(i))

    def _slice(self, i: int) -> SliceCells:
        a, b = self.interval(i)
        key = (a, b)
        got = self._cache.get(key)
        if got is None:
            self.counter.add()
            assert self.evaluator is not None
            got = self.evaluator.cells(self.scene, a, b, self.mode, self.extra, self.fixed)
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
        x, y = float(point[0]), float(point[1])
        fb = sl.filled_bounds()
        if not np.any((fb[:, 0] < x) & (x < fb[:, 2]) & (fb[:, 1] < y) & (y < fb[:, 3])):
            return 0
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
        ci, ck = si.cells, sk.cells
        ni, nk = len(ci) - 1, len(ck) - 1
        links: dict[int, list[int]] = {j: [] for j in range(ni + 1)}
        links[0].append(0)  # far away, both unbounded regions coincide
        # plain loops with box tests first: a slice has a handful of cells, and small numpy calls cost more
        Bi, Bk = si.bounded_boxes(), sk.bounded_boxes()
        if ni and nk:
            if ni * nk <= 64:
                for x in range(ni):
                    bx, out = Bi[x], links[x + 1]
                    gx: Any = ci[x + 1]  # bounded cells are never None
                    for y in range(nk):
                        by = Bk[y]
                        if bx[0] <= by[2] and by[0] <= bx[2] and bx[1] <= by[3] and by[1] <= bx[3] and gx.intersects(ck[y + 1]):
                            out.append(y + 1)
            else:
                left, right = shapely.STRtree(sk.bounded()).query(si.bounded(), predicate="intersects")
                for x, y in zip(left.tolist(), right.tolist()):
                    links[x + 1].append(y + 1)
        for x in range(ni):  # bounded cells of i meeting the unbounded region of k
            if not _held(sk, Bi[x], ci[x + 1]):
                links[x + 1].append(0)
        for y in range(nk):  # the unbounded region of i meeting bounded cells of k
            if not _held(si, Bk[y], ck[y + 1]):
                links[0].append(y + 1)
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
        return SliceGraph(
            self.scene, self.mode, np.array(new), self.extra, self.evaluator, self.fixed, self.counter, self.starts, self._cache, self._links_cache
        )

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


def _held(sl: SliceCells, box: list[float], g: BaseGeometry | None) -> bool:
    """True when ``g`` (its box ``box = [xmin, ymin, xmax, ymax]``) lies properly inside a filled obstacle of ``sl``.

    Only a geometry whose box is strictly inside a filled obstacle's box can be; the filled
    obstacles are built (and tested with ``contains_properly``) only when one is.
    """
    x0, y0, x1, y1 = box
    if not any(f[0] < x0 and x1 < f[2] and f[1] < y0 and y1 < f[3] for f in sl.filled_boxes()):
        return False
    filled = sl.filled  # built now if deferred; the boxes are then the polygons' own
    for f, poly in zip(sl.filled_boxes(), filled):
        if f[0] < x0 and x1 < f[2] and f[1] < y0 and y1 < f[3] and poly.contains_properly(g):
            return True
    return False


def uniform_thetas(m: int) -> FloatArray:
    """``m + 1`` boundaries of ``m`` equal slices of ``[0, 2π]``."""
    return np.linspace(0.0, 2.0 * math.pi, m + 1)
