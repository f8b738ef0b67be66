"""``verify_cage``: is a polygon caged by disc robots (and fixed obstacles)? A proof either way.

Method
------
The free space of the part over an orientation partition is approximated twice
(:class:`~analytic.cage.slices.SliceGraph`): from outside (``"over"``: obstacles shrunk by
the most any point moves within a slice) and from inside (``"under"``: obstacles grown by
as much). The public queries first try a **direct escape** (:func:`direct_escape`): one or two
straight translations at θ = 0 from the start to a pose whose hull is clear of the robots' hull,
each exactly checked; most escaping placements end there, with no slice evaluated. Otherwise,
starting from 8 equal slices:

1. breadth-first search of the over-approximation from the start cell. If it never reaches
   the unbounded cell, the part is **captured**; the visited cells are the proof.
2. otherwise search the under-approximation from the start (after a straight, exactly
   checked translation at θ = 0 that leaves the contacts). Reaching the unbounded cell is an
   **escape**; its cells give a path of poses, every straight interpolation between two
   consecutive poses is collision-free. When robots touch the part so that no translation at
   θ = 0 leaves (their contact normals span the plane), the search starts instead from the
   end of a *turning* first leg that leaves every contact, proved free by conservative
   advancement (:mod:`.contact`, :mod:`.legs`); the slice holding its end is split until a
   free cell holds it.
3. otherwise halve every slice the over-approximate search visited (θ refinement; the arc
   polygonisation, the only spatial approximation, is refined with the slices: its error is
   ``0.2 δ``) until a decision, until every visited slice has ``2δ ≤ tolerance · D``, or until
   ``budget`` slice evaluations. A start whose robots touch the part (clearance within
   ``tolerance · D``) is refined on past that, to ``2δ ≤ RES.contact_refine · tolerance · D``
   around its leaks and its way out (the leaks of a touching start pass at the contacts, finer
   than the tolerance); :func:`verify_cage` refines any start still undecided there the same way
   (a passage narrower than the tolerance, e.g. a robot moved 1 % D on ``l_bracket_caged``).
   Then the verdict is **undecided** and carries ``gap``, the largest ``2δ`` left (length unit).
4. an escape path of :func:`verify_cage` is then cut at its first hull-disjoint pose and
   shortened by exactly checked shortcuts (:mod:`.shortcut`); :attr:`CageVerdict.length`
   is its length ``Σ |Δt| + ρ |Δθ|``.

A direct escape is a collision-free path to a hull-disjoint pose, so the loop could only have
confirmed it (a capture proof is sound) or stopped undecided. Decided verdicts are those of the
loop without the touching-start (and ``deepen``) additions: the extra
refinement runs only where it would have stopped undecided, and the turning start is tried only
when the translations found no escape; a capture proof still comes from the over-approximation
alone (sound, so it never contradicts a real escape), an escape from a collision-free path.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable, Iterator, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from ..errors import InputShapeError
from ..tolerance import RES
from .contact import contact_leaving_leg, start_clearance
from .evaluators import Evaluations, SliceEvaluator, evaluator_of
from .legs import path_length
from .paths import path_in_cell, subdivide
from .scene import Scene, hull_vertices
from .shortcut import finish_escape, shorten_escape
from .slices import Node, SliceGraph, uniform_thetas

__all__ = [
    "CageStatus",
    "CageProof",
    "CageVerdict",
    "verify_cage",
    "verify_scene",
    "check_tolerance",
    "start_moves",
    "direct_escape",
    "placed_many",
    "reached_proof",
    "slice_gaps",
    "DEFAULT_BUDGET",
    "INITIAL_SLICES",
]

FloatArray = NDArray[np.float64]

#: Default limit on slice evaluations (over- and under-approximation counted together).
DEFAULT_BUDGET = 20000
#: Slices of the first partition.
INITIAL_SLICES = 8
#: Leak paths (spurious escapes of the over-approximation) refined per round.
MAX_LEAKS = 16
#: The under-approximation is searched again once the partition has grown by this factor
#: since its last search (and always before widening or giving up): refinement rounds of a
#: capture mostly fail to find an escape, so most of them skip it.
UNDER_GROWTH = 2.0
#: Halvings of a leak slice per refinement round (while its halves' gap exceeds the tolerance):
#: every round re-searches all it reaches, so skipping a level saves that level's evaluations.
SPLIT_LEVELS = 2
#: Largest displacement (fraction of D) of any part point between consecutive path poses.
PATH_STEP = 0.02
#: The erosion a captured verdict's clearance tries, as a fraction of ``tolerance · D``.
CLEARANCE_EROSION = 0.25


class CageStatus(str, enum.Enum):
    """Verdict of :func:`verify_cage`."""

    CAPTURED = "captured"
    ESCAPES = "escapes"
    UNDECIDED = "undecided"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, eq=False)
class CageProof:
    """Certificate of capture: the free cells that hold every reachable configuration.

    Attributes
    ----------
    thetas : (m + 1,) float
        Slice boundaries ``0 = θ₀ < … < θ_m = 2π``.
    cells : tuple of m shapely geometries
        ``cells[i]``: the union of the over-approximated free cells of slice ``i`` that the
        start reaches (empty where the part never gets that orientation). Bounded.
    start : (3,) float
        Start pose ``(x, y, 0)``.

    Notes
    -----
    :func:`analytic.check_proof` re-derives, independently, the obstacles forbidden at
    every θ of each slice and checks that no free path can leave these cells.
    """

    thetas: FloatArray
    cells: tuple[BaseGeometry, ...]
    start: FloatArray

    @property
    def slices(self) -> int:
        return len(self.cells)

    def reached(self) -> NDArray[np.bool_]:
        """(m,) bool: slices whose orientation the part can reach."""
        return np.array([not c.is_empty for c in self.cells])


@dataclass(frozen=True, eq=False)
class CageVerdict:
    """Result of :func:`verify_cage`.

    Attributes
    ----------
    status : CageStatus
    path : (p, 3) float or None
        ``escapes``: poses ``(x, y, θ)`` of the centroid from the start to a pose where the
        part's convex hull is disjoint from the hull of robots and obstacles (θ unwrapped:
        it may leave ``[0, 2π)``). The straight interpolation between consecutive poses is
        collision-free; no point of the part moves more than ``PATH_STEP · D`` between them.
        Cut where the hulls first separate and shortened by exactly checked shortcuts
        (:mod:`analytic.cage.shortcut`; a direct escape, :func:`direct_escape`, is one or two
        straight translations at θ = 0 already), then moved on until the hull gap is the path's
        clearance (at most ``RES.escape_clear · D``).
    length : float (computed on first access)
        ``escapes``: ``Σ |Δt| + ρ |Δθ|`` along :attr:`path` (length unit, ``ρ`` the part's largest
        vertex distance from its centroid); 0 otherwise.
    proof : CageProof or None
        ``captured``: the certificate (see :func:`analytic.check_proof`).
    clearance : float (computed on first access)
        ``escapes``: the least distance (length unit) between a robot or obstacle and the part
        along the path after its first, contact-leaving move — each robot could move that far
        without blocking it. ``captured``: ``η = tolerance · D / 4`` if every robot's obstacle
        eroded by ``η`` still proves capture on the final partition (so each robot could move
        that far and the part stays caged), else 0 (one erosion is tried, not a search).
        ``undecided``: 0.
    gap : float
        ``undecided``: the largest ``2δ`` (length unit) of the slices left undecided; 0 otherwise.
    slices : int
        Slices in the final partition.
    evaluations : int
        Slice evaluations spent (over + under).
    graph : SliceGraph
        The final over-approximation slice graph (for reuse by later searches).
    """

    status: CageStatus
    path: FloatArray | None
    proof: CageProof | None
    gap: float
    slices: int
    evaluations: int
    graph: SliceGraph = field(repr=False)
    tolerance: float = field(default=0.01, repr=False)

    @cached_property
    def clearance(self) -> float:
        """See the class docstring (computed on first access, then kept)."""
        if self.status == CageStatus.CAPTURED:
            return _captured_clearance(self.graph.scene, self.graph, self.tolerance)
        if self.status == CageStatus.ESCAPES:
            assert self.path is not None
            return _path_clearance(self.graph.scene, self.path)
        return 0.0

    @cached_property
    def length(self) -> float:
        """``escapes``: the path's length ``Σ |Δt| + ρ |Δθ|`` (length unit; ``ρ`` the part's largest
        vertex distance from its centroid, so ``ρ |Δθ|`` bounds how far a turn moves any point); else 0."""
        if self.path is None:
            return 0.0
        return path_length(self.graph.scene, self.path)

    @property
    def decided(self) -> bool:
        return self.status != CageStatus.UNDECIDED

    def explain(self) -> str:
        """One sentence describing the verdict."""
        if self.status == CageStatus.CAPTURED:
            assert self.proof is not None
            reached = int(self.proof.reached().sum())
            return (
                f"captured: every reachable configuration lies in {reached} of {self.slices} orientation slices' "
                f"bounded free cells (clearance {self.clearance:.3g})"
            )
        if self.status == CageStatus.ESCAPES:
            assert self.path is not None
            turn = float(self.path[-1, 2] - self.path[0, 2])
            return (
                f"escapes: a collision-free path of {len(self.path)} poses (turning {turn:+.3g} rad) takes the part to "
                f"a pose whose convex hull is clear of the robots (clearance {self.clearance:.3g})"
            )
        return f"undecided: the approximations still differ by {self.gap:.3g} after {self.evaluations} slice evaluations"


# ---------------------------------------------------------------------------------------------


def check_tolerance(tolerance: float, budget: int) -> tuple[float, int]:
    """``(tolerance, budget)`` checked: a float in (0, 1) and an int ≥ 1.

    Raises
    ------
    InputShapeError
        Either is out of range or of the wrong type.
    """
    try:
        t = float(tolerance)
    except (TypeError, ValueError) as exc:
        raise InputShapeError(f"tolerance should be a number, got {tolerance!r:.40}", expected="0 < tolerance < 1", got=repr(tolerance)) from exc
    if not (math.isfinite(t) and 0 < t < 1):
        raise InputShapeError(f"tolerance should be in (0, 1) (a fraction of D), got {t}", expected="0 < tolerance < 1", got=t)
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or int(budget) < 1:
        raise InputShapeError(f"budget should be a positive integer (slice evaluations), got {budget!r}", expected="int >= 1", got=budget)
    return t, int(budget)


def verify_cage(
    polygon: Any,
    robots: ArrayLike,
    radius: float | None = None,
    *,
    obstacles: Sequence[Any] = (),
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
    evaluator: SliceEvaluator | str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> CageVerdict:
    """Decide whether ``robots`` (and ``obstacles``) cage ``polygon``, with a proof either way.

    Parameters
    ----------
    polygon : Part, Polygon or (n, 2) array
        The part, any simple polygon, in its initial configuration (the start pose). A
        :class:`~analytic.cage.Part` carries the radius and its cached shapes: queries on the
        same ``Part`` reuse them.
    robots : (k, 2) float, k ≥ 1
        Centres of the static disc robots.
    radius : float, optional
        Disc radius ``r ≥ 0`` (0: point robots; default 0, or the ``Part``'s radius).
    obstacles : sequence of polygons
        Fixed obstacles (walls, fixtures), as :class:`Polygon` or vertex arrays.
    tolerance : float
        Refinement stops when every relevant slice's over/under gap ``2δ`` is at most
        ``tolerance · D``; a placement still undecided then (a passage narrower than that, or
        a touching start) is refined on around its leaks to ``RES.contact_refine · tolerance · D``
        while the budget lasts.
    budget : int
        Largest number of slice evaluations.
    evaluator : SliceEvaluator or str, optional
        How slices are computed: None (the default evaluator), a name of
        :data:`analytic.cage.EVALUATORS` (``"reference"``) or a
        :class:`~analytic.cage.SliceEvaluator` instance. Every evaluator gives the same verdicts.
    progress : callable(done, total), optional
        Called after every slice evaluation with ``done`` the evaluations so far and ``total =
        budget`` (``done`` is capped at ``total``). A query usually ends well before its budget.

    Returns
    -------
    CageVerdict

    Raises
    ------
    NoRobotsError, InputShapeError, NonFiniteError, SelfIntersectionError, RobotInsidePolygonError,
    ObstacleOverlapError
        Bad input (see :meth:`analytic.cage.Scene.build`); an unknown ``evaluator``.

    Examples
    --------
    >>> from analytic import Polygon, verify_cage
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> verify_cage(square, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]).status.value
    'captured'
    >>> verify_cage(square, [(-0.2, 0.5)]).status.value
    'escapes'
    """
    tol, budget = check_tolerance(tolerance, budget)
    ev = evaluator_of(evaluator)
    scene = Scene.build(polygon, robots, radius, obstacles)
    return verify_scene(scene, tol, budget, evaluator=ev, progress=progress, shorten=True, deepen=True)


def verify_scene(
    scene: Scene,
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
    *,
    extra: FloatArray | None = None,
    fixed: int = 0,
    thetas: FloatArray | None = None,
    evaluator: SliceEvaluator | str | None = None,
    progress: Callable[[int, int], None] | None = None,
    counter: Evaluations | None = None,
    shorten: bool = False,
    deepen: bool = False,
) -> CageVerdict:
    """:func:`verify_cage` on a validated :class:`~analytic.cage.Scene` (the refinement loop of the module docstring).

    Parameters
    ----------
    scene : Scene
    tolerance, budget
        As for :func:`verify_cage` (not checked here: ``tolerance`` may be ≥ 1).
    extra : (k,) float, optional
        Erodes (over) / grows (under) robot ``i``'s obstacle by ``extra[i]`` (length unit): a
        ``captured`` verdict then holds for every robot ``i`` within ``extra[i]`` of its place.
    fixed : int
        The first ``fixed`` robots are shared by many queries on ``scene.part`` (a raster):
        their union per slice is cached on the part.
    thetas : (m + 1,) float, optional
        The first partition (default :data:`INITIAL_SLICES` equal slices; a neighbouring
        query's final partition saves its refinement rounds).
    evaluator, progress
        As for :func:`verify_cage`.
    counter : Evaluations, optional
        Count into this (and report through its ``progress``) instead of a new count.
    shorten : bool
        Cut and shorten an escape path (:func:`.shortcut.shorten_escape`; the public queries
        do, searches that only need the verdict do not).
    deepen : bool
        A start still undecided once every slice it needs is within the tolerance is refined on
        as a touching start is, to gaps of ``RES.contact_refine · tolerance · D`` (within the
        budget): a passage narrower than the tolerance (:func:`verify_cage` and
        :func:`analytic.free_robot_margin` do; the raster and search queries, which decide
        many near-critical placements, do not).

    Returns
    -------
    CageVerdict
    """
    tol = float(tolerance)
    D = scene.D
    ev = evaluator_of(evaluator)
    count = counter if counter is not None else Evaluations(budget, progress)
    thetas = uniform_thetas(INITIAL_SLICES) if thetas is None else np.asarray(thetas, dtype=float)
    over = SliceGraph(scene, "over", thetas, extra, ev, fixed, count)
    if shorten and (extra is None or not np.any(extra)):
        # a straight, exactly checked translation out of the robots' hull: an escape without slices
        direct = direct_escape(scene, PATH_STEP * D)
        if direct is not None:
            return _verdict(CageStatus.ESCAPES, over, tol, path=direct)
    under = SliceGraph(scene, "under", thetas, extra, ev, fixed, count)
    t0 = scene.start[:2]
    under_m = 0  # partition size at the last search of the under-approximation
    touching, turning = _touching_start(scene, tol, extra)
    seen: set[int] = set()
    located: dict[tuple[float, float], int | None] = {}  # the start's cell per slice interval (the cells are cached per interval)
    while True:
        parent, hits = over.search(_start_cells(over, t0, located), max_hits=MAX_LEAKS)
        if not hits:
            proof = reached_proof(scene, over, parent)
            return _verdict(CageStatus.CAPTURED, over, tol, proof=proof)
        ran = over.m >= UNDER_GROWTH * under_m
        if ran:
            under_m = over.m
            path, seen = _under_escape(scene, under, turning, shorten)
            if path is not None:
                return _verdict(CageStatus.ESCAPES, over, tol, path=path)
        # refine the slices of the spurious escape (the over-approximation's leak path); when they
        # are all fine, widen the under-approximation's reach around what it attained
        leak = leak_slices(parent, hits)
        gaps = slice_gaps(scene, over.thetas)
        split = _coarsest_split(leak, gaps, tol * D)
        if (not split or over.evaluations >= budget) and not ran:
            # about to widen or stop: search the under-approximation of this very partition first
            under_m = over.m
            path, seen = _under_escape(scene, under, turning, shorten)
            if path is not None:
                return _verdict(CageStatus.ESCAPES, over, tol, path=path)
        if not split:
            split = _widening_split(over.m, seen, gaps, tol * D)
        if not split and (touching or deepen):
            # a touching start: its leaks pass at the contacts and its way out starts there, both
            # finer than the tolerance; refine on (the slices of the turning start first). With
            # ``deepen``, any start still undecided here: a passage narrower than the tolerance
            split = _contact_split(over.m, leak | seen, under, gaps, turning, RES.contact_refine * tol * D)
        if not split or over.evaluations >= budget:
            gap = max(float(gaps[i]) for i in leak | seen)
            return _verdict(CageStatus.UNDECIDED, over, tol, gap=gap)
        over, under = _split(scene, over, under, split, gaps, tol * D)


def _verdict(
    status: CageStatus, over: SliceGraph, tol: float, *, path: FloatArray | None = None, proof: CageProof | None = None, gap: float = 0.0
) -> CageVerdict:
    """The :class:`CageVerdict` of a decision (or of giving up) on the partition of ``over``, the final
    over-approximation (its slices and evaluations so far are recorded; ``gap`` in length unit)."""
    return CageVerdict(status, path, proof, gap, over.m, over.evaluations, over, tol)


def _touching_start(scene: Scene, tol: float, extra: FloatArray | None) -> tuple[bool, "TurningStart | None"]:
    """Whether robots (or obstacles) are within ``tol · D`` of the part at the start, and then (without
    ``extra``) its :class:`TurningStart`, else None."""
    D = scene.D
    touching = start_clearance(scene) <= tol * D  # robots (or obstacles) within the tolerance of the part
    # only a touching start can be blocked in translation; its leg is checked against the robots
    # as placed, so not for the grown obstacles of ``extra`` (whose escapes hold for moved robots)
    turning = TurningStart(tol * D) if touching and (extra is None or not np.any(extra)) else None
    return touching, turning


def _start_cells(over: SliceGraph, t0: FloatArray, located: dict[tuple[float, float], int | None]) -> list[Node]:
    """The start's cells ``(slice, cell)`` of the over-approximation in the first and last slices
    (those at θ = 0; ``t0`` (2,) the start's position), located once per slice interval into ``located``.

    Raises
    ------
    RuntimeError
        The start lies in none (cannot happen for a validated scene: the over-approximated obstacles
        are eroded).
    """
    for i in (0, over.m - 1):
        if over.interval(i) not in located:
            located[over.interval(i)] = over.locate(i, t0)
    starts = [(i, c) for i in (0, over.m - 1) if (c := located[over.interval(i)]) is not None]
    if not starts:  # cannot happen for a validated scene: the over-approximated obstacles are eroded
        raise RuntimeError("the start lies in the over-approximated obstacles")
    return starts


def _under_escape(scene: Scene, under: SliceGraph, turning: "TurningStart | None", shorten: bool) -> tuple[FloatArray | None, set[int]]:
    """A search of the under-approximation (:func:`_escape`): the escape path ((p, 3) poses, shortened
    by :func:`.shortcut.shorten_escape` if ``shorten``) or None, and the slices the search attained."""
    path, seen = _escape(scene, under, turning)
    if path is not None:
        path = shorten_escape(scene, path, PATH_STEP * scene.D) if shorten else path
    return path, seen


def leak_slices(parent: dict[Node, Node | None], hits: Sequence[Node]) -> set[int]:
    """The slices of the leak paths: those of every cell on the search-tree chain from a hit (a spurious
    escape of the over-approximation) back to the start."""
    leak: set[int] = set()
    for hit in hits:
        node: Node | None = hit
        while node is not None:
            leak.add(node[0])
            node = parent[node]
    return leak


def _coarsest_split(leak: set[int], gaps: FloatArray, fine: float) -> set[int]:
    """The leak slices to split: of those whose gap ``2δ`` (``gaps``, (m,) length unit) exceeds ``fine``
    (``tolerance · D``), the coarsest (within half the largest gap: the culprits, most often)."""
    wide = {i for i in leak if gaps[i] > fine}
    top = max((gaps[i] for i in wide), default=0.0)
    return {i for i in wide if gaps[i] >= 0.5 * top}


def _widening_split(m: int, seen: set[int], gaps: FloatArray, fine: float) -> set[int]:
    """Every leak slice is fine: widen the under-approximation's reach, the slices (of ``m``) next to
    or among those it attained (``seen``) whose gap ``2δ`` (``gaps``, length unit) exceeds ``fine``."""
    near = {(i + d) % m for i in seen for d in (-1, 0, 1)}
    return {i for i in near if gaps[i] > fine}


def _contact_split(m: int, around: set[int], under: SliceGraph, gaps: FloatArray, turning: "TurningStart | None", finer: float) -> set[int]:
    """The refinement of a touching (or ``deepen``) start past the tolerance: the turning start's slices
    (:meth:`TurningStart.split`) first, else the slices (of ``m``) next to or among ``around`` (leaks and
    reach) whose gap ``2δ`` exceeds ``finer`` (``RES.contact_refine · tolerance · D``, length unit)."""
    near = {(i + d) % m for i in around for d in (-1, 0, 1)}
    return (turning.split(under, gaps) if turning is not None else set()) or {i for i in near if gaps[i] > finer}


def _split(scene: Scene, over: SliceGraph, under: SliceGraph, split: set[int], gaps: FloatArray, fine: float) -> tuple[SliceGraph, SliceGraph]:
    """Both graphs with slices ``split`` halved, and their halves again (up to :data:`SPLIT_LEVELS`)
    while the halves' gap ``2δ`` still exceeds ``fine`` (length unit)."""
    for _ in range(SPLIT_LEVELS):
        over, under = over.refined(split), under.refined(split)
        # the halves of slice i are the slices at i + (number of split slices before i) and one after
        before = np.cumsum([0] + [1 if i in split else 0 for i in range(len(gaps))])
        halves = [(i + int(before[i]), i + int(before[i]) + 1) for i in sorted(split)]
        gaps = slice_gaps(scene, over.thetas)
        split = {h for pair in halves for h in pair if gaps[h] > fine}
        if not split:
            break
    return over, under


def slice_gaps(scene: Scene, thetas: FloatArray) -> FloatArray:
    """(m,) float: :meth:`SliceGraph.gap` of every slice of ``thetas`` (``2δ``, length unit)."""
    gaps: FloatArray = 2.0 * scene.part.delta(0.5 * np.diff(np.asarray(thetas, dtype=float)))
    return gaps


def reached_proof(scene: Scene, over: SliceGraph, parent: dict[Node, Node | None]) -> CageProof:
    """The capture proof of a bounded search of the over-approximation: the cells ``parent``
    reached, united per slice, with the partition and the start (read-only arrays)."""
    per: dict[int, list[BaseGeometry]] = {}
    for i, j in parent:
        per.setdefault(i, []).append(over.geometry(i, j))
    # one cell (the usual case) is its own union
    cells = tuple((per[i][0] if len(per[i]) == 1 else shapely.union_all(per[i])) if i in per else shapely.Polygon() for i in range(over.m))
    th = np.array(over.thetas, dtype=float)
    th.setflags(write=False)
    st = scene.start.copy()
    st.setflags(write=False)
    return CageProof(th, cells, st)


def _captured_clearance(scene: Scene, over: SliceGraph, tol: float) -> float:
    """η = :data:`CLEARANCE_EROSION` · ``tol`` · D if the final partition still proves capture with every
    robot's obstacle eroded by η, else 0."""
    t0 = scene.start[:2]
    k = len(scene.robots)
    eta = CLEARANCE_EROSION * tol * scene.D
    g = SliceGraph(scene, "over", over.thetas, np.full(k, eta), over.evaluator)
    starts = [(i, c) for i in (0, g.m - 1) if (c := g.locate(i, t0)) is not None]
    _, hits = g.search(starts)
    return eta if not hits else 0.0


# ------------------------------------------------------------------------------ escape paths
def start_moves(scene: Scene, under: SliceGraph) -> list[tuple[int, int, FloatArray]]:
    """Contact-leaving moves at θ = 0: (slice, cell, point) reachable by a checked straight translation.

    Candidates leave the grown obstacles of the slice by the shortest way and along 16 rays
    (shortest blocked stretch first); the first that passes :func:`translation_free` is kept.
    """
    t0 = scene.start[:2]
    P0 = shapely.Point(float(t0[0]), float(t0[1]))
    out: list[tuple[int, int, FloatArray]] = []
    for i in (0, under.m - 1):
        key = under.interval(i)
        if key in under.starts:
            hit = under.starts[key]
            if hit is not None:
                out.append((i, int(hit[0]), hit[1]))
            continue
        under.starts[key] = None
        K = under.forbidden(i)
        d = under.gap(i)
        gen = _start_candidates(scene, K, P0, t0, d)
        first = next(gen, None)
        if first is None:
            continue
        # the first candidate (the shortest way out) alone, the rest (rays) checked in one batch:
        # the first candidate in order that lies in a cell and translates freely, as one by one
        for batch in ([first], list(gen)):
            if not batch:
                break
            free = translations_free(scene, t0, np.array(batch))
            hit = next(((j, p) for p, ok in zip(batch, free.tolist()) if ok and (j := under.locate(i, p)) is not None), None)
            if hit is not None:
                out.append((i, hit[0], hit[1]))
                under.starts[key] = hit
                break
    return out


def _directions(n: int) -> FloatArray:
    """(n, 2) float: ``n`` unit vectors at the angles ``2π i / n`` (read-only; a few µs, so not
    memoised: no module-level state)."""
    ang = 2.0 * math.pi * np.arange(n) / n
    out = np.column_stack([np.cos(ang), np.sin(ang)])
    out.setflags(write=False)
    return out


def direct_escape(scene: Scene, step: float) -> FloatArray | None:
    """An escape path that only translates, in one or two straight legs at θ = 0, or None.

    The part's hull ``H`` translated by ``t`` meets the hull ``B`` of the robot centres and obstacle
    vertices grown by ``r`` only if ``t`` lies in ``M = B ⊕ (−H)`` grown by ``r``; outside the
    half-planes of ``M`` pushed out by ``r`` it cannot. From a point, along each of
    ``RES.direct_directions`` directions, a last leg runs to just past that polygon
    (``RES.direct_beyond · D``) and must end at a pose :meth:`Scene.escaped_many` accepts.
    One-leg candidates start at the start; two-leg ones (without obstacles) first translate by
    ``RES.direct_reach · D`` in one of the directions. Every leg is checked exactly (a robot meets
    the translating part iff the segment it sweeps in the part's frame comes within ``r`` of it;
    contact allowed, as for :func:`translation_free`), the shortest candidates first in batches of
    ``4 · RES.direct_candidates`` (at most ``RES.direct_batches`` of them), until
    ``RES.direct_candidates`` paths pass, a batch adds none to those found, or two batches find none
    (none are checked when every first leg is blocked and no one-leg candidate is shorter than a first
    leg: each sweeps its direction's first leg, so none could pass). Of those, the one with the most robot clearance after its
    first pose (one ``step`` out, capped at ``RES.escape_clear · D``; then the shortest: a path that
    slides along a contact comes last) is kept and finished as a shortened path is
    (:func:`.shortcut.finish_escape`: cut at its first escape pose, cleared, subdivided to ``step``).

    An escape found so is a collision-free path to a hull-disjoint pose, so the verdict it gives is
    one the slice search could only have confirmed or left undecided (a capture proof is sound).
    """
    start = scene.start
    t0 = start[:2]
    planes = _hull_planes(scene)
    if planes is None:
        return None
    U = _directions(RES.direct_directions)
    legs = _LastLegs.of(planes[0], planes[1], U, RES.direct_beyond * scene.D)
    cand = _direct_candidates(scene, U, legs)
    if cand is None:
        return None
    Pa, Pb = cand
    total = np.hypot(Pa[:, 0], Pa[:, 1]) + np.hypot(Pb[:, 0] - Pa[:, 0], Pb[:, 1] - Pa[:, 1])
    fin = np.flatnonzero(np.isfinite(total))
    order = fin[np.argsort(total[fin], kind="stable")]
    picked = _passing_candidates(scene, t0, Pa, Pb, order)
    if not picked:
        return None
    w = _best_candidate(scene, Pa, Pb, total, picked, step)
    way = [start] + ([np.append(t0 + Pa[w], 0.0)] if np.any(Pa[w] != 0) else []) + [np.append(t0 + Pb[w], 0.0)]
    return finish_escape(scene, np.array(way), step)


def _hull_planes(scene: Scene) -> tuple[FloatArray, FloatArray] | None:
    """The half-planes ``n · t ≤ c`` of ``M = B ⊕ (−H)`` (about the start) pushed out by ``r``: outward unit
    normals ``N`` (K, 2) and offsets ``c`` (K,) (length unit); None if ``M`` is degenerate or the start
    is (nearly) clear of the robots' hull already (left to the search)."""
    H, B = scene.hulls
    t0 = scene.start[:2]
    M = hull_vertices((B[:, None, :] - (H[None, :, :] + t0[None, None, :])).reshape(-1, 2))  # about the start
    if len(M) < 3:
        return None
    E = np.roll(M, -1, axis=0) - M
    L = np.hypot(E[:, 0], E[:, 1])
    keep = L > 0
    N = np.column_stack([E[keep, 1], -E[keep, 0]]) / L[keep, None]  # outward normals of the counter-clockwise hull
    c = np.einsum("ij,ij->i", N, M[keep]) + scene.radius
    if np.any(c <= 0):  # the start is (nearly) clear of the robots' hull already: left to the search
        return None
    return N, c


@dataclass(frozen=True)
class _LastLegs:
    """The last legs of direct-escape candidates: along each direction, to just past the pushed-out
    half-planes of :func:`_hull_planes` (``RES.direct_beyond · D`` beyond).

    Attributes
    ----------
    N, c : (K, 2), (K,) float
        The half-planes' outward unit normals and offsets (length unit).
    pos : (u, K) bool
        Direction ``u`` leaves half-plane ``K`` (positive component along its normal).
    inv : (u, K) float
        The inverse of that component where positive, else 0.
    far : float
        ``RES.direct_beyond · D`` (length unit).
    """

    N: FloatArray
    c: FloatArray
    pos: NDArray[np.bool_]
    inv: FloatArray
    far: float

    @classmethod
    def of(cls, N: FloatArray, c: FloatArray, U: FloatArray, far: float) -> "_LastLegs":
        """From the half-planes ``N`` (K, 2), ``c`` (K,) and the unit directions ``U`` (u, 2)."""
        dot = U @ N.T  # (u, K)
        pos = dot > 0
        inv = np.where(pos, 1.0 / np.where(pos, dot, 1.0), 0.0)
        return cls(N, c, pos, inv, far)

    def __call__(self, O: FloatArray) -> FloatArray:
        """(o, u) float: from offsets ``O`` (o, 2) of the start, the length of the last leg along each direction."""
        room = self.c[None, :] - O @ self.N.T  # (o, K): the offsets' slack in each half-plane
        out = np.where(self.pos[None, :, :], room[:, None, :] * self.inv[None, :, :], math.inf).min(axis=2)
        out = np.where(np.any(room <= 0, axis=1)[:, None], math.inf, out)  # already clear: no last leg needed
        res: FloatArray = out * (1.0 + RES.direct_beyond) + self.far
        return res


def _direct_candidates(scene: Scene, U: FloatArray, last_legs: _LastLegs) -> tuple[FloatArray, FloatArray] | None:
    """Candidate paths as offsets from the start, (first-leg end ``Pa``, last-leg end ``Pb``), each (c, 2)
    (``Pa = 0`` for one-leg candidates; two-leg ones without obstacles, their first legs of
    ``RES.direct_reach · D`` along ``U`` (u, 2) checked free); None when every first leg is blocked and
    no one-leg candidate is shorter than a first leg (none could pass). Lengths may be inf (or NaN)."""
    # an unbounded last leg (inf) times a zero direction component is NaN: such candidates are
    # dropped below by the finite-length filter, so the warning is silenced where they are made
    cand_a = [np.zeros((RES.direct_directions, 2))]
    one = last_legs(np.zeros((1, 2)))[0]  # (u,) the one-leg candidates' lengths
    with np.errstate(invalid="ignore"):
        cand_b = [one[:, None] * U]
    if not scene.obstacles:
        reach = RES.direct_reach * scene.D
        A = reach * U  # (u, 2) first legs
        ok1 = _moves_clear(scene, np.zeros_like(A), A)
        if not np.any(ok1) and bool(np.all(one >= reach)):
            # every first leg is blocked, and each one-leg candidate sweeps its direction's first leg
            # and more (the robots' segments contain those of the first leg): none can pass
            return None
        A = A[ok1]
        if len(A):
            s2 = last_legs(A)  # (a, u)
            cand_a.append(np.repeat(A, len(U), axis=0))
            with np.errstate(invalid="ignore"):
                cand_b.append((A[:, None, :] + s2[:, :, None] * U[None, :, :]).reshape(-1, 2))
    return np.vstack(cand_a), np.vstack(cand_b)


def _passing_candidates(scene: Scene, t0: FloatArray, Pa: FloatArray, Pb: FloatArray, order: NDArray[np.intp]) -> list[int]:
    """Up to ``RES.direct_candidates`` indices of candidates (offsets ``Pa``, ``Pb`` (c, 2) of the start
    ``t0`` (2,)) whose legs are free and whose end is escaped, checked in ``order`` (shortest first) in
    batches of ``4 · RES.direct_candidates`` (at most ``RES.direct_batches``) until enough pass, a batch
    adds none to those found, or two batches find none."""
    picked: list[int] = []
    size = 4 * RES.direct_candidates
    for batch, lo in enumerate(range(0, min(len(order), RES.direct_batches * size), size)):  # in batches, until enough pass
        idx = order[lo : lo + size]
        if scene.obstacles:  # one-leg candidates only, their obstacles checked too
            ok = translations_free(scene, t0, t0[None, :] + Pb[idx])
        else:  # a one-leg candidate's first leg is the zero offset: every leg checked in one call
            ok = _moves_clear(scene, Pa[idx], Pb[idx])
        idx = idx[ok]
        if len(idx):  # the exact escape test (the ends are built past the hulls' separation)
            idx = idx[scene.escaped_many(np.column_stack([t0[None, :] + Pb[idx], np.zeros(len(idx))]))]
        got = idx.tolist()
        picked.extend(got)
        if len(picked) >= RES.direct_candidates or (picked and not got) or (not picked and batch >= 1):
            break  # enough; or a batch that adds none to those found; or two batches with none at all
    return picked[: RES.direct_candidates]


def _best_candidate(scene: Scene, Pa: FloatArray, Pb: FloatArray, total: FloatArray, picked: list[int], step: float) -> int:
    """Of the ``picked`` candidates (offsets ``Pa``, ``Pb`` (c, 2), lengths ``total`` (c,)), the one with
    the most robot clearance after its first pose (one ``step`` out, capped at ``RES.escape_clear · D``),
    then the shortest, then the first."""
    # each candidate's least robot clearance after its first pose (one step out), exactly
    sel = np.array(picked)
    La = np.hypot(Pa[sel, 0], Pa[sel, 1])
    first_leg = np.where((La > 0)[:, None], Pa[sel], Pb[sel])
    Lf = np.hypot(first_leg[:, 0], first_leg[:, 1])
    d1 = first_leg * (np.minimum(Lf, step) / np.where(Lf > 0, Lf, 1.0))[:, None]
    score = _move_clearance(scene, d1, first_leg)
    two = La > 0
    if np.any(two):
        score[two] = np.minimum(score[two], _move_clearance(scene, Pa[sel[two]], Pb[sel[two]]))
    cap = RES.escape_clear * scene.D
    w: int = min((-min(float(g), cap), float(total[w]), int(w)) for w, g in zip(picked, score.tolist()))[2]
    return w


def _sweeps(scene: Scene, d0: FloatArray, d1: FloatArray) -> Any:
    """(c · k,) shapely segments: each robot's sweep ``[p − d₀, p − d₁]`` in the frame of the part at the
    start, for the translations of the part from offset ``d₀`` to ``d₁`` (rows of ``(c, 2)``)."""
    R = scene.robots
    a = R[None, :, :] - np.asarray(d0, dtype=float)[:, None, :]
    b = R[None, :, :] - np.asarray(d1, dtype=float)[:, None, :]
    return shapely.linestrings(np.stack([a, b], axis=2).reshape(-1, 2, 2))


def _move_clearance(scene: Scene, d0: FloatArray, d1: FloatArray) -> FloatArray:
    """(c,) float: the least robot clearance (distance less ``r``) while the part translates from offset
    ``d₀`` to ``d₁`` of the start (rows of ``(c, 2)``), exactly."""
    part, _ = scene.start_part
    out: FloatArray = shapely.distance(_sweeps(scene, d0, d1), part).reshape(len(d0), len(scene.robots)).min(axis=1) - scene.radius
    return out


def _moves_clear(scene: Scene, d0: FloatArray, d1: FloatArray) -> NDArray[np.bool_]:
    """(c,) bool: the part translating from offset ``d₀`` to ``d₁`` of the start meets no robot (contact
    allowed, as :func:`translation_free` decides it; the obstacles are not checked)."""
    R = scene.robots
    d0, d1 = np.asarray(d0, dtype=float).reshape(-1, 2), np.asarray(d1, dtype=float).reshape(-1, 2)
    a = (R[None, :, :] - d0[:, None, :]).reshape(-1, 2)
    b = (R[None, :, :] - d1[:, None, :]).reshape(-1, 2)
    ok: NDArray[np.bool_] = ~np.any(_sweep_hits(scene, a, b).reshape(len(d0), len(R)), axis=1)
    return ok


def _point_segments(px: FloatArray, py: FloatArray, ax: FloatArray, ay: FloatArray, ex: FloatArray, ey: FloatArray) -> FloatArray:
    """Distances of points ``(px, py)`` from the segments ``a + [0, 1] e`` (broadcast arrays)."""
    ee = ex * ex + ey * ey
    wx, wy = px - ax, py - ay
    t = np.clip((wx * ex + wy * ey) / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
    dx, dy = wx - t * ex, wy - t * ey
    out: FloatArray = np.sqrt(dx * dx + dy * dy)
    return out


def _sweep_hits(scene: Scene, a: FloatArray, b: FloatArray) -> NDArray[np.bool_]:
    """(s,) bool: the segment from ``a[i]`` to ``b[i]`` (``(s, 2)``: a robot centre's positions in the frame
    of the part at the start) comes nearer than ``r − contact_tol`` to the part (``r > contact_tol``), or
    meets the part eroded by the contact tolerance (smaller ``r``): shapely's answers (``distance``,
    ``intersects``), vectorised.

    Against every edge of that geometry (:attr:`Part.start_edges`) the four orientations tell a
    proper crossing (a hit) or a segment on one side of the edge's line or the edge on one side of the
    segment's (they do not meet), unless one is within ``RES.sweep_band`` of the squared coordinate
    scale of 0; with ``r > contact_tol`` the endpoint–segment distances decide against the limit
    away from a band of ``RES.sweep_band`` times the scale. A segment that meets no edge lies in the
    geometry or outside it whole: its first point decides. The segments left (ties), and all of them
    for a geometry of more than ``RES.sweep_edges`` edges, get shapely's test.
    """
    part, inner = scene.start_part
    lim = scene.radius - scene.contact_tol
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    s = len(a)
    out = np.zeros(s, dtype=bool)
    if not s or (lim <= 0 and inner.is_empty):
        return out
    geom = part if lim > 0 else inner
    E = scene.part.start_edges[0 if lim > 0 else 1]
    n = E.shape[1]
    unsure = np.ones(s, dtype=bool)
    if 0 < n <= RES.sweep_edges:  # more edges: shapely's prepared test is the quicker
        ux0, uy0, ux1, uy1 = E[0], E[1], E[2], E[3]
        ex, ey = ux1 - ux0, uy1 - uy0
        scale = max(float(np.max(np.abs(E))), float(np.max(np.abs(a))), float(np.max(np.abs(b))))
        eo = RES.sweep_band * scale * scale
        ed = RES.sweep_band * scale
        step = max(1, RES.sweep_pairs // n)
        for lo in range(0, s, step):
            hi = min(s, lo + step)
            px, py, qx, qy = a[lo:hi, 0:1], a[lo:hi, 1:2], b[lo:hi, 0:1], b[lo:hi, 1:2]
            dx, dy = qx - px, qy - py
            o1 = dx * (uy0 - py) - dy * (ux0 - px)  # the edge's ends about the segment's line
            o2 = dx * (uy1 - py) - dy * (ux1 - px)
            o3 = ex * (py - uy0) - ey * (px - ux0)  # the segment's ends about the edge's line
            o4 = ex * (qy - uy0) - ey * (qx - ux0)
            b1, b2, b3, b4 = np.abs(o1) > eo, np.abs(o2) > eo, np.abs(o3) > eo, np.abs(o4) > eo
            s1, s3 = (o1 > 0) == (o2 > 0), (o3 > 0) == (o4 > 0)
            cross = b1 & b2 & b3 & b4 & ~s1 & ~s3
            apart = (b1 & b2 & s1) | (b3 & b4 & s3)
            hit = cross.any(axis=1)
            loose = ~(cross | apart).all(axis=1)
            if lim > 0:
                dmin = np.minimum(
                    np.minimum(_point_segments(px, py, ux0, uy0, ex, ey), _point_segments(qx, qy, ux0, uy0, ex, ey)),
                    np.minimum(_point_segments(ux0, uy0, px, py, dx, dy), _point_segments(ux1, uy1, px, py, dx, dy)),
                ).min(axis=1)
                hit |= dmin < lim - ed
                sure = hit | (~loose & (dmin > lim + ed))
            else:
                sure = hit | ~loose
            out[lo:hi] = hit
            unsure[lo:hi] = ~sure
    # a segment that meets no edge is inside the geometry or outside it whole (its first point is off
    # the boundary: an edge through it would not be apart)
    clear = np.flatnonzero(~out & ~unsure)
    if len(clear):
        out[clear] = shapely.intersects_xy(geom, a[clear, 0], a[clear, 1])
    left = np.flatnonzero(unsure)
    if len(left):
        segs = shapely.linestrings(np.stack([a[left], b[left]], axis=1))
        out[left] = shapely.distance(segs, part) < lim if lim > 0 else shapely.intersects(segs, inner)
    return out


def _start_candidates(scene: Scene, K: BaseGeometry, P0: shapely.Point, t0: FloatArray, d: float) -> Iterator[FloatArray]:
    """Candidate first points, shortest blocked stretch first (the rays are built only if needed).

    The shortest way out of ``K`` comes first: no ray leaves ``K`` sooner than the nearest
    boundary point. Then the 16 rays, at most 6 candidates in all, and only those whose blocked
    stretch is within ``8 d`` of the shortest.
    """
    if K.is_empty or not K.covers(P0):
        yield np.array(t0, dtype=float)
        return
    near = shapely.ops.nearest_points(K.boundary, P0)[0]
    n = np.array([near.x, near.y])
    v = n - t0
    L = float(np.hypot(*v))
    if L > 0:
        yield t0 + v * (1.0 + 0.25 * d / L)
    cands: list[tuple[float, FloatArray]] = []
    angs = np.linspace(0, 2 * math.pi, 16, endpoint=False)
    rays = shapely.linestrings([[t0, t0 + np.array([math.cos(x), math.sin(x)]) * 2.0 * scene.D] for x in angs])
    parts, owner = shapely.get_parts(shapely.difference(rays, K), return_index=True)
    if len(parts):
        # per ray, the piece of its free part nearest the start (the first on ties), as one by one
        dist = shapely.distance(parts, P0)
        order = np.lexsort((np.arange(len(parts)), dist, owner))
        pick = order[np.r_[True, owner[order][1:] != owner[order][:-1]]]
        xy, at = shapely.get_coordinates(parts[pick], return_index=True)
        starts = np.searchsorted(at, np.arange(len(pick)), side="left")
        ends = np.searchsorted(at, np.arange(len(pick)), side="right") - 1
        A_, B_ = xy[starts], xy[ends]
        swap = np.hypot(B_[:, 0] - t0[0], B_[:, 1] - t0[1]) < np.hypot(A_[:, 0] - t0[0], A_[:, 1] - t0[1])
        A_, B_ = np.where(swap[:, None], B_, A_), np.where(swap[:, None], A_, B_)
        seglen = np.hypot(B_[:, 0] - A_[:, 0], B_[:, 1] - A_[:, 1])
        f = np.minimum(0.5, np.where(seglen > 0, 0.25 * d / np.where(seglen > 0, seglen, 1.0), 0.0))
        P_ = A_ + (B_ - A_) * f[:, None]
        far = np.hypot(A_[:, 0] - t0[0], A_[:, 1] - t0[1])
        cands = [(float(x), p) for x, p in zip(far.tolist(), P_)]
    cands.sort(key=lambda x: x[0])
    # a long blocked stretch means the ray runs through an obstacle: try the short ones only
    first = L if L > 0 else (cands[0][0] if cands else 0.0)
    cands = [c for c in cands if c[0] <= first + 8.0 * d][: 5 if L > 0 else 6]
    for _, p in cands:
        yield p


def translation_free(scene: Scene, t0: FloatArray, t1: FloatArray) -> bool:
    """Exact test: the part translating from ``t0`` to ``t1`` at θ = 0 never overlaps a robot or obstacle.

    A robot at ``p`` meets the part translated by ``s·d`` iff ``p − s·d`` meets the part, so the
    least distance over the motion is the distance from the segment ``[p, p − d]`` to the part.
    Overlap up to the contact tolerance is contact.
    """
    return bool(translations_free(scene, t0, np.asarray(t1, dtype=float).reshape(1, 2))[0])


def translations_free(scene: Scene, t0: FloatArray, targets: FloatArray) -> NDArray[np.bool_]:
    """(c,) bool: :func:`translation_free` from ``t0`` to each of the ``(c, 2)`` targets, the robots
    of all of them in one vectorised test (:func:`_sweep_hits`; the obstacles, if any, target by target)."""
    T = np.asarray(targets, dtype=float).reshape(-1, 2)
    D = T - np.asarray(t0, dtype=float)[None, :]  # (c, 2) translations
    moves = np.hypot(D[:, 0], D[:, 1]) != 0
    part = scene.start_part[0]
    R = scene.robots
    ok = np.ones(len(T), dtype=bool)
    idx = np.flatnonzero(moves)
    if not len(idx):
        return ok
    ends = (R[None, :, :] - D[idx, None, :]).reshape(-1, 2)  # (c' k, 2)
    starts = np.broadcast_to(R, (len(idx), len(R), 2)).reshape(-1, 2)
    ok[idx] = ~np.any(_sweep_hits(scene, starts, ends).reshape(len(idx), len(R)), axis=1)
    if scene.obstacles:
        for c in np.flatnonzero(ok & moves).tolist():
            ok[c] = _obstacles_clear(scene, part, D[c])
    return ok


def _obstacles_clear(scene: Scene, part: BaseGeometry, d: FloatArray) -> bool:
    if not scene.obstacles:
        return True
    swept = shapely.union_all([part, shapely.affinity.translate(part, *d), _sweep_hull(scene.placed(scene.start), d)])
    inner = swept.buffer(-scene.contact_tol)
    return not any(inner.intersects(o) for o in scene.obstacle_geoms)


def _sweep_hull(V: FloatArray, d: FloatArray) -> BaseGeometry:
    """The region swept by polygon ``V`` translating by ``d`` (union over its triangles)."""
    tris = shapely.constrained_delaunay_triangles(shapely.Polygon(V))
    pieces = []
    for t in getattr(tris, "geoms", [tris]):
        c = np.asarray(t.exterior.coords)[:3]
        pieces.append(shapely.MultiPoint(np.vstack([c, c + d])).convex_hull)
    return shapely.union_all(pieces)


def _escape(scene: Scene, under: SliceGraph, turning: "TurningStart | None" = None) -> tuple[FloatArray | None, set[int]]:
    """An escape path in the under-approximation, or None; and the slices the search reached.

    The search starts from the contact-leaving translations at θ = 0 (:func:`start_moves`);
    when none leads out, from the end of a turning contact-leaving leg (:mod:`.contact`).
    """
    moves = start_moves(scene, under)
    seen = {0, under.m - 1}
    if moves:
        starts = [(i, j) for i, j, _ in moves]
        parent, hits = under.search(starts)
        seen = {n[0] for n in parent}
        if hits:
            chain = _chain(parent, hits[0])
            first = next(p for i, j, p in moves if (i, j) == chain[0])
            try:
                return _poses(scene, under, chain, first), seen
            except RuntimeError:  # a cell pinched at a point: no triangulated path this round
                return None, seen
    if turning is None:
        return None, seen
    path, more = _turning_escape(scene, under, turning)
    return path, seen | more


def _chain(parent: dict[Node, Node | None], hit: Node) -> list[Node]:
    """The nodes from a search start to ``hit``."""
    chain = [hit]
    while parent[chain[-1]] is not None:
        chain.append(parent[chain[-1]])  # type: ignore[arg-type]
    chain.reverse()
    return chain


@dataclass
class TurningStart:
    """The turning contact-leaving first leg of one query (:func:`.contact.contact_leaving_leg`),
    found once, and the slice its end still needs split.

    Attributes
    ----------
    target : float
        Clearance (length unit) the leg aims for (``tolerance · D``).
    leg : (pose (3,), clearance) or None
        The leg's end and its clearance (None: no leg); computed on first use.
    need : (angle, clearance) or None
        The end's orientation (mod 2π) and clearance while no under-approximated cell holds it.
    """

    target: float
    leg: Any = None
    tried: bool = False
    need: tuple[float, float] | None = None

    def get(self, scene: Scene) -> Any:
        if not self.tried:
            self.tried = True
            self.leg = contact_leaving_leg(scene, self.target)
        return self.leg

    def split(self, under: SliceGraph, gaps: FloatArray) -> set[int]:
        """The slice holding the leg's end while its gap exceeds half the end's clearance."""
        if self.need is None:
            return set()
        at, c = self.need
        i = _slice_of(under.thetas, at)
        return {i} if gaps[i] > 0.5 * c else set()


def _slice_of(thetas: FloatArray, angle: float) -> int:
    """Index of the slice of ``thetas`` holding ``angle ∈ [0, 2π]``."""
    m = len(thetas) - 1
    return int(np.clip(int(np.searchsorted(thetas, angle, side="right")) - 1, 0, m - 1))


def _turning_escape(scene: Scene, under: SliceGraph, turning: TurningStart) -> tuple[FloatArray | None, set[int]]:
    """An escape path that starts with the turning contact-leaving leg.

    The leg's end pose ``(p, φ)`` (clearance ``c``) starts the search in the cell of the slice
    holding ``φ``; when that slice's grown obstacles still cover ``p``, ``turning.need`` records
    ``(φ mod 2π, c)`` for :func:`verify_scene` to split it.
    """
    leg = turning.get(scene)
    if leg is None:
        return None, set()
    end, c = leg
    phi = float(end[2])
    at = phi % (2.0 * math.pi)
    i = _slice_of(under.thetas, at)
    j = under.locate(i, end[:2])
    if j is None:
        turning.need = (at, c)
        return None, {i}
    turning.need = None
    parent, hits = under.search([(i, j)])
    seen = {n[0] for n in parent}
    if not hits:
        return None, seen
    chain = _chain(parent, hits[0])
    w = math.floor(phi / (2.0 * math.pi))  # the unwrapped frame of slice i holds φ
    try:
        return _poses(scene, under, chain, end[:2], phi0=phi, wrap=w, head=[scene.start.copy(), np.array(end, dtype=float)]), seen
    except RuntimeError:
        return None, seen


def _poses(
    scene: Scene,
    g: SliceGraph,
    chain: list[Node],
    first: FloatArray,
    *,
    phi0: float = 0.0,
    wrap: int | None = None,
    head: list[FloatArray] | None = None,
) -> FloatArray:
    """The poses through the cells of ``chain``: ``head`` (default: the start and ``first`` at θ = 0),
    then from ``first`` at ``phi0`` (in the unwrapped frame ``wrap`` of ``chain[0]``'s slice)."""
    m = g.m
    t0 = scene.start[:2]
    i0 = chain[0][0]
    w = (0 if i0 == 0 else -1) if wrap is None else wrap  # slice m−1 is [−Δ, 0] in unwrapped angles
    phi = phi0
    poses: list[FloatArray] = head if head is not None else [np.array([t0[0], t0[1], 0.0]), np.array([first[0], first[1], 0.0])]
    cur = first
    for (i, j), (k, h) in zip(chain[:-1], chain[1:]):
        up = k == (i + 1) % m
        if up:
            b = float(g.thetas[i + 1]) + 2 * math.pi * w
            if i == m - 1:
                w += 1
        else:
            b = float(g.thetas[i]) + 2 * math.pi * w
            if i == 0:
                w -= 1
        inter = g.geometry(i, j).intersection(g.geometry(k, h))
        rp = inter.representative_point() if not inter.is_empty else g.geometry(k, h).representative_point()
        x = np.array([rp.x, rp.y])
        poses.extend(_leg(g.geometry(i, j), cur, x, phi, b))
        cur, phi = x, b
    # final, unbounded cell: go to a box corner
    cell = g.geometry(*chain[-1])
    xmin, ymin, xmax, ymax = scene.box
    inset = 0.02 * (xmax - xmin)
    for gx, gy in ((xmax - inset, ymax - inset), (xmin + inset, ymax - inset), (xmin + inset, ymin + inset), (xmax - inset, ymin + inset)):
        goal = np.array([gx, gy])
        if cell.covers(shapely.Point(gx, gy)) and scene.escaped((gx, gy, phi)):
            poses.extend(_leg(cell, cur, goal, phi, phi))
            break
    else:  # pragma: no cover - the box is built so that its corners are escape poses
        raise RuntimeError("no escape pose in the unbounded cell")
    out = np.array(poses)
    return subdivide(out, PATH_STEP * scene.D, scene.rho)


def _leg(cell: BaseGeometry, a: FloatArray, b: FloatArray, phi_a: float, phi_b: float) -> list[FloatArray]:
    pts = path_in_cell(cell, a, b)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.r_[0.0, np.cumsum(seg)]
    frac = s / s[-1] if s[-1] > 0 else np.linspace(0, 1, len(pts))
    th = phi_a + (phi_b - phi_a) * frac
    return [np.array([p[0], p[1], t]) for p, t in zip(pts[1:], th[1:])] if len(pts) > 1 else []


def _path_clearance(scene: Scene, path: FloatArray) -> float:
    """Lower bound on the robot/obstacle distance to the part over the path after its first move (length unit).

    Distances at the poses, less half the largest point displacement between neighbours.
    """
    poses = path[1:]
    parts = shapely.polygons(placed_many(scene, poses))
    step = scene.part.max_step(poses)
    best = math.inf
    for p in scene.robots:
        best = min(best, float(np.min(shapely.distance(parts, shapely.Point(*p)))) - scene.radius)
    for o in scene.obstacle_geoms:
        best = min(best, float(np.min(shapely.distance(parts, o))))
    return max(0.0, best - 0.5 * step)


def placed_many(scene: Scene, poses: FloatArray) -> FloatArray:
    """(p, n, 2) float: the part's vertices at each of the ``(p, 3)`` poses (:meth:`Part.placed_many`)."""
    return scene.part.placed_many(poses)


import shapely.affinity  # noqa: E402
import shapely.ops  # noqa: E402
