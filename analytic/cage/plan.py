"""``plan_cage``: where to put k disc robots, ranked by a certified quality.

Measures (each placement's number is proved, never estimated)
--------------------------------------------------------------
* ``"margin"`` — the most robust true cage. The quality is the certified **all-at-once
  placement margin** ``m``: every robot may move by up to ``m`` at the same time, in any
  directions, and the part stays caged. Proof: the verifier's over-approximation is re-run with
  *every* robot's configuration obstacle eroded by ``m`` (the obstacle of a disc within ``m`` of
  ``c`` contains the eroded one, as in :func:`analytic.free_robot_margin`, here for all robots at
  once); a capture proof of that eroded scene holds for every such displacement. ``m`` is the
  largest step of a geometric ladder (ratio :data:`LADDER_RATIO`, from :data:`LADDER_MIN` · D to
  :data:`LADDER_MAX` · D) proved this way, found by bisection; 0 when only the placement itself is
  proved caged. Placements that do not cage rank after every cage.
* ``"clearance"`` — the narrowest escape when k robots cannot cage: placements ranked by
  :func:`analytic.escape_clearance`, caged first, then ascending certified **upper** bound of the
  escape clearance (every escape is at most that wide; the lower bound comes with its path).
* ``"energy"`` — the highest escape energy under ``field``: ranked by the certified **lower**
  bound of :func:`analytic.escape_energy` (caged, ``∞``, first).

The search (deterministic per ``seed``)
---------------------------------------
**Candidate positions** lie on offset rings of the part: the boundary of the part grown by
``r + δ`` for offsets ``δ`` in :data:`OFFSETS` · D, i.e. points at distance ``δ`` outside the
part along its outward normals (contact-normal placements). A position is a pair (arc parameter
``u ∈ [0, 1)``, offset ``δ``). Sets with a robot outside ``region``, on an obstacle or
overlapping another robot are skipped; a set the part escapes by one straight translation
(:data:`TRANSLATIONS` directions, certified by :func:`analytic.path_clearance`) is proved not to
cage without a verifier run.

``"margin"`` — driven by the certified score itself. Its unit of work is a **threshold test**:
one verifier run with every robot's obstacle eroded by ladder step ``j`` (a capture proves the
margin ≥ that step; a failed test proves nothing and is kept cheap by a small slice budget). All
runs share one :class:`~analytic.cage.Part` (its shapes are reused). The budget is
``budget ·`` :data:`EVALS_PER_UNIT` **slice evaluations** of the verifier (so it tracks time: a
run's slice budget is at most what is left; the last round of a run and the verdicts of the
reported placements may pass it by a little). Its candidate rings are :data:`MARGIN_OFFSETS` · D
(the nearest at ``r + 0.003 D``: robots close to the part hold it more robustly, a cage's margin
grows as its robots come closer).

1. **Seeded starts**: every k-subset of ``g · k`` evenly spaced positions on the nearest ring,
   for each ``g`` of :data:`GRID_PER_ROBOT` (grid-like ring placements; the resolutions in turn,
   each in a seeded order), alternating with :data:`MARGIN_POOL` seeded spread sets (``u₀ + j/k``
   plus jitter, on random rings).
2. **Screen** (no verifier run, never reported): valid starts go through a sampled-slice
   screen (those free to translate away at the start orientation are dropped at its first sample
   and not counted; a certified straight-translation escape is computed for them only when the
   report needs placements; without a screen, i.e. with obstacles, the translation test filters
   the starts), up to ``budget ·`` :data:`SCREENS_PER_UNIT` counted: the part's free translations at :data:`SCREEN_SLICES` sampled orientations (exact
   polygons, point-sampled in angle), their bounded components linked between neighbouring
   samples where they overlap; it *holds* a start when the start's component, so followed, never
   meets the unbounded one. It also gives a margin **estimate** (the highest ladder step at which
   it still holds with every obstacle eroded, to :data:`SCREEN_RESOLUTION` steps). Screening
   stops after ``HELD_PER_UNIT · budget`` held starts. The screen is a heuristic (it can miss a
   thin passage or bridge a thin wall); it only orders and filters the certified tests.
3. **Certified tests of the held starts**, highest estimate first: while no cage is known, a start
   is tested at its estimate, then lower (halving) until one passes or it is given up (at
   :data:`FIRST_SLICES` slices); once a cage is known, a start is tested at one ladder step above
   the best proved so far (at :data:`START_SLICES`), when its estimate is within
   :data:`SCREEN_SLACK` steps of that. A pass is a new incumbent, whose margin is then climbed
   (gallop up the ladder, then bisection, at :data:`MOVE_SLICES`). At most :data:`START_SHARE`
   of the evaluations once a cage is known (all of them while none is).
4. **Moves of one robot at a time** from the best :data:`REFINE` cages: along its ring by
   ``±Δu`` and in or out (offset × ``1 ± 0.4``); a move is tested (when the screen holds it at
   the next step) and kept when the next ladder step is proved (then climbed); after a sweep
   without improvement the steps halve.
5. **Polish**: the best placement is climbed further at :data:`POLISH_SLICES` slices (the last
   :data:`POLISH_SHARE` of the evaluations).
6. When no start has a positive margin, the starts screened are given plain verdicts (margin 0
   if captured; held ones first) while evaluations remain. Each placement reported gets the
   verdict at the placement itself.

``"clearance"`` and ``"energy"``:

1. **Seeded sampling**: :data:`POOL` robot sets are drawn from ``numpy.random.default_rng(seed)``:
   a random start ``u₀``, the k robots spread at ``u₀ + j/k`` plus a jitter of up to
   ``±JITTER / k`` (a third of the sets ``±JITTER / 2k``, a third evenly spaced on the nearest ring), each on a random ring (but the last third). They are ranked by a cheap heuristic, the
   *translational blocking depth* (over :data:`TRANSLATIONS` directions, the least over directions
   of how deep the deepest robot's ray reaches into the part: sets that let the part slide out
   rank last), and the first ``budget · SAMPLE_SHARE`` are scored.
2. **Local refinement** of the best :data:`REFINE` distinct sets by coordinate moves: each robot in
   turn moves along its ring by ``±Δu`` and in or out (offset × ``1 ± 0.4``); a move is kept when
   its certified score is better; after a sweep without improvement the steps halve. It stops when
   the budget (scored placements) is spent.

Scores are cached per placement, so nothing is scored twice.
"""

from __future__ import annotations

import collections
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from ..errors import InputShapeError
from ..polygon import Polygon
from ..tolerance import TOL
from .clearance import ClearanceStatus, EscapeClearance, escape_clearance, path_clearance
from .energy import EnergyStatus, EscapeEnergy, check_field, escape_energy
from .part import Part
from .scene import Scene
from .verify import CageStatus, CageVerdict, check_tolerance, verify_scene

__all__ = ["CagePlan", "PLAN_MEASURES", "PlannedCage", "all_robot_margin", "plan_cage", "ring_position"]

FloatArray = NDArray[np.float64]

#: The measures :func:`plan_cage` ranks by.
PLAN_MEASURES = ("margin", "clearance", "energy")
#: Offsets of the candidate rings beyond ``r``, fractions of D.
OFFSETS: tuple[float, ...] = (0.01, 0.03, 0.07)
#: Share of the budget spent on seeded sampling (the rest on local refinement).
SAMPLE_SHARE = 0.6
#: Jitter of the spread sampling, as a fraction of the even spacing ``1/k``.
JITTER = 0.3
#: Seeded robot sets drawn (cheaply ranked by their translational blocking depth) before any is scored.
POOL = 160
#: Distinct robot sets refined.
REFINE = 3
#: The margin ladder: ``LADDER_MIN · D · LADDER_RATIO^j`` up to ``LADDER_MAX · D``.
LADDER_MIN, LADDER_RATIO, LADDER_MAX = 0.002, 1.1, 0.25
#: Default verifier tolerance (fraction of D) and slice-evaluation budget per verifier run.
PLAN_TOLERANCE, PLAN_SLICES = 0.01, 3000
#: Directions of the straight-translation escape test tried before the verifier (measure ``"margin"``).
TRANSLATIONS = 32
#: Verifier runs of each escape_clearance scored.
CLEARANCE_RUNS = 10
#: ``"margin"``: slice evaluations (of the verifier, over- and under-approximation) allowed per unit of ``budget``.
EVALS_PER_UNIT = 200
#: ``"margin"``: offsets of its candidate rings beyond ``r``, fractions of D (robots near the part hold it
#: tightly: a cage's margin grows as its robots come closer).
MARGIN_OFFSETS: tuple[float, ...] = (0.003, 0.01, 0.03)
#: ``"margin"``: share of the evaluations spent on the seeded starts (the rest on moves of one robot and the polish).
START_SHARE = 0.6
#: ``"margin"``: slice budget of a start's threshold test before any cage is found (is it a cage at all?), after
#: one is (does it beat the incumbent?), and of a move's (failed tests stay cheap; a pass is a proof).
FIRST_SLICES, START_SLICES, MOVE_SLICES = 30, 30, 200
#: ``"margin"``: the least slice budget of a verifier run when the evaluations left are fewer.
MIN_SLICES = 20
#: ``"margin"``: share of the evaluations kept for the best placement's last climb, and its slice budget
#: (at most the ``slices`` of :func:`plan_cage`).
POLISH_SHARE, POLISH_SLICES = 0.1, 800
#: ``"margin"``: orientations sampled by the (uncertified) screen of the starts, starts screened per unit of
#: ``budget``, and how many ladder steps below the incumbent a start's screen estimate may be and still be tested.
SCREEN_SLICES, SCREENS_PER_UNIT, SCREEN_SLACK = 64, 12, 3
#: ``"margin"``: the screen's margin estimate is found to within this many ladder steps; screening stops once
#: ``HELD_PER_UNIT · budget`` starts are held.
SCREEN_RESOLUTION, HELD_PER_UNIT = 5, 2
#: ``"margin"``: seeded spread sets drawn for the starts (the screen ranks them).
MARGIN_POOL = 48
#: ``"margin"``: ring positions (per robot) of the grid-like starts, coarse to fine: every k-subset of
#: ``g · k`` positions for each ``g``.
GRID_PER_ROBOT: tuple[int, ...] = (2, 3, 4)


@dataclass(frozen=True, eq=False)
class PlannedCage:
    """One placement of :func:`plan_cage` with its certified quality.

    Attributes
    ----------
    robots : (k, 2) float
        Robot centres.
    status : CageStatus
        The verdict of :func:`analytic.verify_cage` at ``radius``.
    measure : str
    score : float
        The ranking value: margin (``"margin"``; ``−1`` when not caged), the escape clearance's
        upper bound (``"clearance"``; ``−∞`` caged), the escape energy's lower bound (``"energy"``;
        ``∞`` caged).
    lower, upper : float
        Certified bounds of the measure (margin: ``upper`` is ``inf``, no upper bound is claimed).
    verdict : CageVerdict or None
        None when a straight translation already proved the escape (:attr:`escape_path`).
    clearance : EscapeClearance or None
        ``"clearance"``: the full result (path, bottleneck, proof).
    energy : EscapeEnergy or None
        ``"energy"``: the full result.
    margin_radius : float
        ``"margin"``: the erosion ``m`` proved (equal to :attr:`lower`).
    escape_path : (p, 3) float or None
        ``"margin"``, not caged: a straight translation to infinity of positive clearance
        (certified with :func:`analytic.path_clearance`), found before any verifier run.
    """

    robots: FloatArray
    status: CageStatus
    measure: str
    score: float
    lower: float
    upper: float
    verdict: CageVerdict | None
    clearance: EscapeClearance | None = None
    energy: EscapeEnergy | None = None
    margin_radius: float = 0.0
    escape_path: FloatArray | None = None

    def explain(self, D: float = 1.0) -> str:
        """One line describing the placement's quality."""
        if self.measure == "margin":
            if self.status != CageStatus.CAPTURED:
                return f"{self.status.value}: not a cage"
            return f"caged; every robot may move by {self.lower:.4g} ({self.lower / D:.2%} of D) at once and it stays caged"
        if self.measure == "clearance":
            assert self.clearance is not None
            return self.clearance.explain()
        assert self.energy is not None
        return self.energy.explain()


@dataclass(frozen=True, eq=False)
class CagePlan:
    """Ranked placements of :func:`plan_cage` (best first).

    Attributes
    ----------
    placements : tuple of PlannedCage
    measure : str
    k : int
    radius : float
    seed : int
    scored : int
        Placements given at least one verifier run.
    cheap : int
        Placements proved not to cage by a straight translation (no verifier run).
    D : float
    search : str
        The search, in words.
    evaluations : int
        ``"margin"``: slice evaluations of every verifier run of the search (its budget is
        ``budget ·`` :data:`EVALS_PER_UNIT`; the final verdicts of the placements reported are
        counted too). 0 for the other measures.
    """

    placements: tuple[PlannedCage, ...]
    measure: str
    k: int
    radius: float
    seed: int
    scored: int
    cheap: int
    D: float
    search: str
    evaluations: int = 0

    @property
    def best(self) -> PlannedCage | None:
        return self.placements[0] if self.placements else None


# ------------------------------------------------------------------------------ geometry
class _Rings:
    """Offset rings of the part: ``ring_position(u, δ)`` at distance ``r + δ`` along the outward normal."""

    def __init__(self, P: Polygon, r: float) -> None:
        self.part = P.to_shapely()
        self.r = r
        self.D = P.diameter
        self._cache: dict[float, Any] = {}

    def ring(self, delta: float) -> Any:
        key = round(float(delta) / self.D, 6)
        got = self._cache.get(key)
        if got is None:
            g = self.part.buffer(self.r + key * self.D, quad_segs=16)
            got = g.exterior if isinstance(g, shapely.Polygon) else max(g.geoms, key=lambda x: x.area).exterior
            self._cache[key] = got
        return got

    def point(self, u: float, delta: float) -> FloatArray:
        p = self.ring(delta).interpolate(float(u) % 1.0, normalized=True)
        return np.array([p.x, p.y])


def ring_position(polygon: Any, radius: float, u: float, offset: float) -> FloatArray:
    """(2,) float: the point at arc parameter ``u ∈ [0, 1)`` on the part's ``radius + offset`` offset ring."""
    P = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
    return _Rings(P, float(radius)).point(u, offset)


def _ladder(D: float) -> list[float]:
    out, x = [], LADDER_MIN
    while x <= LADDER_MAX * (1 + 1e-12):
        out.append(x * D)
        x *= LADDER_RATIO
    return out


def all_robot_margin(
    polygon: Any,
    robots: ArrayLike,
    radius: float = 0.0,
    *,
    obstacles: Sequence[Any] = (),
    tolerance: float = PLAN_TOLERANCE,
    budget: int = PLAN_SLICES,
    ladder: Sequence[float] | None = None,
) -> tuple[CageVerdict, float, float]:
    """The verdict and the certified all-at-once margin of a placement (see the module docstring).

    Parameters
    ----------
    polygon, robots, radius, obstacles, tolerance, budget
        As for :func:`analytic.verify_cage`.
    ladder : sequence of float, optional
        Erosions tried (length unit, increasing); default the geometric ladder of the module.

    Returns
    -------
    verdict : CageVerdict
    margin : float
        Every robot may move by up to this much, all at once, and the part stays caged (0 when
        not captured or nothing beyond the placement itself was proved).
    refuted : float
        The smallest erosion tried whose run did not prove capture (``inf`` when none failed):
        the margin is not *proved* beyond it (it is no upper bound on the true margin).
    """
    tol, budget = check_tolerance(tolerance, budget)
    scene = Scene.build(polygon, robots, radius, obstacles)
    verdict = verify_scene(scene, tol, budget)
    if verdict.status != CageStatus.CAPTURED:
        return verdict, 0.0, 0.0
    steps = sorted(float(x) for x in (_ladder(scene.D) if ladder is None else ladder))
    k = len(scene.robots)
    lo, hi = 0, len(steps)
    best, refuted = 0.0, math.inf
    while lo < hi:
        mid = (lo + hi) // 2
        eta = steps[mid]
        v = verify_scene(scene, max(tol, 2.0 * eta / scene.D), budget, extra=np.full(k, eta))
        if v.status == CageStatus.CAPTURED:
            best, lo = eta, mid + 1
        else:
            refuted, hi = min(refuted, eta), mid
    return verdict, best, refuted


# ------------------------------------------------------------------------------ scoring
def _check_measure(measure: Any) -> str:
    if measure not in PLAN_MEASURES:
        raise InputShapeError(f"measure should be one of {', '.join(PLAN_MEASURES)}, got {measure!r}", expected="|".join(PLAN_MEASURES), got=repr(measure))
    return str(measure)


def _key(pc: PlannedCage) -> tuple[float, float]:
    """Sort key (smaller is better)."""
    if pc.measure == "margin":
        return (0.0 if pc.status == CageStatus.CAPTURED else 1.0, -pc.score)
    if pc.measure == "clearance":
        return (0.0 if pc.score == -math.inf else 1.0, pc.score if math.isfinite(pc.score) else (0.0 if pc.score < 0 else math.inf))
    return (0.0 if pc.score == math.inf else 1.0, -pc.score if math.isfinite(pc.score) else math.inf)


class _Scorer:
    def __init__(self, P: Polygon, r: float, measure: str, field: FloatArray | None, obstacles: Sequence[Any], region: Any, tol: float, slices: int) -> None:
        self.P, self.r, self.measure, self.field = P, r, measure, field
        self.obstacles = tuple(obstacles)
        self.obst_geoms = [shapely.Polygon((o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices) for o in obstacles]
        self.region = region
        self.tol, self.slices = tol, slices
        self.part = P.to_shapely()
        self.cache: dict[bytes, PlannedCage | None] = {}
        self.scored = 0
        self.cheap = 0

    def valid(self, R: FloatArray) -> bool:
        ctol = TOL.length(self.P.diameter, "contact")
        pts = shapely.points(R)
        if np.any(np.asarray(shapely.distance(self.part, pts)) < self.r - ctol):
            return False
        if self.r > 0 and len(R) > 1:
            d = np.hypot(R[:, None, 0] - R[None, :, 0], R[:, None, 1] - R[None, :, 1])
            d[np.diag_indices(len(R))] = np.inf
            if np.min(d) < 2 * self.r:
                return False
        for g in self.obst_geoms:
            if np.any(np.asarray(shapely.distance(g, pts)) < self.r):
                return False
        if self.region is not None and not np.all(shapely.covers(self.region, pts)):
            return False
        return True

    def depth(self, R: FloatArray) -> float:
        """Translational blocking depth ``min_d max_i`` (deepest point of robot ``i``'s ray ``c_i − t d``
        inside the part, from its boundary, less nothing for point robots; ``r`` added for discs): how
        deeply the robots block the part's straight translations, ``−inf`` when some direction is
        blocked by none. A search heuristic only (never reported as a quality)."""
        c = self.P.centroid
        L = 2.0 * (self.P.diameter + float(np.max(np.hypot(*(R - c).T))) + self.r)
        boundary = self.part.exterior
        worst = math.inf
        for a in np.linspace(0.0, 2 * math.pi, TRANSLATIONS, endpoint=False):
            d = np.array([math.cos(a), math.sin(a)])
            segs = shapely.linestrings(np.stack([R, R - L * d], axis=1))
            gap = np.asarray(shapely.distance(segs, self.part)) - self.r
            if np.all(gap > 0):
                return -math.inf
            best = -float(np.min(gap))  # a disc grazing the part blocks by its overlap
            for seg in np.asarray(segs)[gap <= 0]:
                inside = shapely.intersection(seg, self.part)
                if inside.is_empty or inside.length == 0:
                    continue
                pts = shapely.line_interpolate_point(inside, np.linspace(0.0, 1.0, 9), normalized=True)
                best = max(best, float(np.max(shapely.distance(pts, boundary))) + self.r)
            worst = min(worst, best)
        return worst

    def _translation(self, R: FloatArray) -> FloatArray | None:
        """A straight translation of the part to infinity clearing every robot (exact segment distances
        pick the direction; :func:`analytic.path_clearance` certifies it), or None."""
        c = self.P.centroid
        L = 2.0 * (self.P.diameter + float(np.max(np.hypot(*(R - c).T))) + self.r)
        ctol = TOL.length(self.P.diameter, "contact")
        for a in np.linspace(0.0, 2 * math.pi, TRANSLATIONS, endpoint=False):
            d = np.array([math.cos(a), math.sin(a)])
            segs = shapely.linestrings(np.stack([R, R - L * d], axis=1))
            if np.any(np.asarray(shapely.distance(segs, self.part)) < self.r + ctol):
                continue
            path = np.array([[c[0], c[1], 0.0], [c[0] + L * d[0], c[1] + L * d[1], 0.0]])
            pc = path_clearance(self.P, R, self.r, path, obstacles=self.obstacles)
            if pc.escaped and pc.value > 0:
                out = np.array(pc.poses)
                out.setflags(write=False)
                return out
        return None

    def __call__(self, R: FloatArray) -> PlannedCage | None:
        key = np.round(R / self.P.diameter, 9).tobytes()
        if key in self.cache:
            return self.cache[key]
        out = self._score(R) if self.valid(R) else None
        self.cache[key] = out
        if out is not None:
            if out.verdict is None:
                self.cheap += 1
            else:
                self.scored += 1
        return out

    def _score(self, R: FloatArray) -> PlannedCage:
        R = np.array(R, dtype=float)
        R.setflags(write=False)
        if self.measure == "margin":
            path = self._translation(R)
            if path is not None:
                return PlannedCage(R, CageStatus.ESCAPES, "margin", -1.0, 0.0, math.inf, None, escape_path=path)
            v, m, refuted = all_robot_margin(self.P, R, self.r, obstacles=self.obstacles, tolerance=self.tol, budget=self.slices)
            if v.status != CageStatus.CAPTURED:
                return PlannedCage(R, v.status, "margin", -1.0, 0.0, math.inf, v)
            return PlannedCage(R, v.status, "margin", m, m, math.inf, v, margin_radius=m)
        if self.measure == "clearance":
            ec = escape_clearance(self.P, R, self.r, obstacles=self.obstacles, tolerance=self.tol, budget=self.slices, runs=CLEARANCE_RUNS)
            score = -math.inf if ec.status == ClearanceStatus.CAGED else ec.upper
            return PlannedCage(R, ec.verdict.status, "clearance", score, ec.lower, ec.upper, ec.verdict, clearance=ec)
        assert self.field is not None
        e = escape_energy(self.P, R, self.r, field=self.field, obstacles=self.obstacles, tolerance=self.tol, budget=self.slices)
        score = math.inf if e.status == EnergyStatus.INFINITE else e.lower
        return PlannedCage(R, e.verdict.status, "energy", score, e.lower, e.upper, e.verdict, energy=e)


# ------------------------------------------------------------------------------ the search
def _seed_pool(
    rng: np.random.Generator, kk: int, offsets: list[float], size: int, place: Callable[[FloatArray], FloatArray], score: Any
) -> list[tuple[float, int, FloatArray]]:
    """A pool of ``size`` seeded spread sets of ``kk`` ring parameters ``(u, offset)``, the valid ones
    ranked by the cheap translational blocking depth (deepest first, ties by draw order)."""
    pool: list[tuple[float, int, FloatArray]] = []
    for n in range(size):
        u0 = rng.random()
        jit = (JITTER, 0.5 * JITTER, 0.0)[n % 3]  # sets closer to even spacing too (the last on the nearest ring)
        us = (u0 + np.arange(kk) / kk + rng.uniform(-jit, jit, kk) / kk) % 1.0
        ds = np.array(offsets)[rng.integers(0, len(offsets), kk)] if n % 3 < 2 else np.full(kk, offsets[0])
        params = np.c_[us, ds]
        R = place(params)
        if score.valid(R):
            pool.append((score.depth(R), n, params))
    pool.sort(key=lambda t: (-t[0], t[1]))
    return pool


def _spread_sets(rng: np.random.Generator, kk: int, offsets: list[float], size: int) -> list[FloatArray]:
    """``size`` seeded spread sets of ``kk`` ring parameters ``(u, offset)``, drawn as :func:`_seed_pool` draws them (unranked)."""
    out: list[FloatArray] = []
    for n in range(size):
        u0 = rng.random()
        jit = (JITTER, 0.5 * JITTER, 0.0)[n % 3]
        us = (u0 + np.arange(kk) / kk + rng.uniform(-jit, jit, kk) / kk) % 1.0
        ds = np.array(offsets)[rng.integers(0, len(offsets), kk)] if n % 3 < 2 else np.full(kk, offsets[0])
        out.append(np.c_[us, ds])
    return out


def _plan_inputs(
    polygon: Any, k: Any, radius: Any, measure: Any, field: Any, obstacles: Sequence[Any], region: Any, budget: Any, top: Any,
    tolerance: float, slices: int,
) -> tuple[str, int, float, int, Polygon, float, FloatArray | None, Any]:
    """:func:`plan_cage`'s inputs checked: ``(measure, k, tolerance, slices, polygon, radius, field, region)``.

    Raises
    ------
    GeometryError
        Any input out of range (the part, radius and obstacles are validated as a scene is).
    """
    meas = _check_measure(measure)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or int(k) < 1:
        raise InputShapeError(f"k should be a positive integer (robots), got {k!r}", expected="int >= 1", got=repr(k))
    for name, val in (("budget", budget), ("top", top)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or int(val) < 1:
            raise InputShapeError(f"{name} should be a positive integer, got {val!r}", expected="int >= 1", got=repr(val))
    tol, slices = check_tolerance(tolerance, slices)
    P = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
    r = float(radius)
    if not (math.isfinite(r) and r >= 0):
        raise InputShapeError(f"radius should be a finite number >= 0, got {radius!r}", expected=">= 0", got=repr(radius))
    f: FloatArray | None = None
    if meas == "energy":
        if field is None:
            raise InputShapeError("measure='energy' needs a field, e.g. (0, -9.81)", expected="(2,) float", got="None")
        f = check_field(field)
    reg = None
    if region is not None:
        reg = region if isinstance(region, shapely.Geometry) else shapely.Polygon(np.asarray(region, dtype=float).reshape(-1, 2))
        if reg.is_empty or not reg.is_valid:
            raise InputShapeError("region should be a valid, non-empty area", expected="polygon", got=str(reg)[:60])
    Scene.build(P, np.zeros((0, 2)), r, obstacles, allow_empty=True)  # validates part, radius and obstacles (no probe robot)
    return meas, int(k), tol, slices, P, r, f, reg


def plan_cage(
    polygon: Any,
    k: int,
    radius: float = 0.0,
    *,
    measure: str = "margin",
    field: ArrayLike | None = None,
    obstacles: Sequence[Any] = (),
    region: Any = None,
    budget: int = 40,
    seed: int = 0,
    top: int = 5,
    tolerance: float = PLAN_TOLERANCE,
    slices: int = PLAN_SLICES,
    progress: Callable[[int, int], None] | None = None,
) -> CagePlan:
    """Ranked placements of ``k`` disc robots around ``polygon``, each with its certified quality.

    The search is stated in the module docstring (``"margin"``: seeded ring starts screened by a
    sampled-slice heuristic, then certified threshold tests of the margin, best estimate first,
    and moves of one robot; otherwise offset-ring
    sampling, then coordinate-move refinement scored by the certified measure); it is
    deterministic per ``seed``.

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
        The part at its start placement.
    k : int, ≥ 1
        Number of robots.
    radius : float
        Robot radius ``r ≥ 0``.
    measure : {"margin", "clearance", "energy"}
    field : (2,) float, optional
        The constant field of ``"energy"`` (required there, e.g. gravity ``(0, −g)``).
    obstacles : sequence of polygons
        Fixed obstacles (robots may not overlap them).
    region : shapely geometry or (m, 2) array, optional
        Robots' centres must lie in it.
    budget : int
        ``"margin"``: ``budget ·`` :data:`EVALS_PER_UNIT` slice evaluations of the verifier
        (certified threshold tests; the screen of the starts costs none). ``"clearance"`` /
        ``"energy"``: placements scored (each one escape_clearance / escape_energy). Translation
        escapes are free.
    seed : int
    top : int
        Placements returned (best first).
    tolerance : float
        Verifier tolerance / target gap of the measure (fraction of D).
    slices : int
        Slice-evaluation budget of each verifier run.
    progress : callable(done, total), optional
        Called with the work done and the total (``"margin"``: slice evaluations; else placements scored).

    Returns
    -------
    CagePlan

    Raises
    ------
    GeometryError
        Bad ``k``, ``measure``, ``field``, ``budget``, ``region`` or scene.

    Examples
    --------
    >>> from analytic import Polygon
    >>> from analytic.cage.plan import plan_cage
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> plan = plan_cage(square, 4, 0.05, budget=6, seed=1)
    >>> plan.best.status.value
    'captured'
    """
    meas, kk, tol, slices, P, r, f, reg = _plan_inputs(polygon, k, radius, measure, field, obstacles, region, budget, top, tolerance, slices)
    if meas == "margin":
        return _margin_plan(P, kk, r, obstacles, reg, int(budget), int(seed), int(top), tol, slices, progress)
    return _sampled_plan(P, kk, r, meas, f, obstacles, reg, budget, seed, top, tol, slices, progress)


def _sampled_plan(
    P: Polygon, kk: int, r: float, meas: str, f: FloatArray | None, obstacles: Sequence[Any], reg: Any, budget: int, seed: int,
    top: int, tol: float, slices: int, progress: Callable[[int, int], None] | None,
) -> CagePlan:
    """The ``"clearance"`` / ``"energy"`` search of :func:`plan_cage` (module docstring): seeded spread sets on
    offset rings ranked by translational blocking depth, scored by the certified measure (field ``f`` (2,) of
    ``"energy"``), then coordinate-move refinement of the best."""
    D = P.diameter
    rings = _Rings(P, r)
    offsets = [o * D for o in OFFSETS]
    score = _Scorer(P, r, meas, f, obstacles, reg, tol, slices)
    rng = np.random.default_rng(int(seed))
    n_sample = max(1, int(round(budget * SAMPLE_SHARE)))

    def place(params: FloatArray) -> FloatArray:
        return np.array([rings.point(u, d) for u, d in params])

    def report() -> None:
        if progress is not None:
            progress(min(score.scored, int(budget)), int(budget))

    pool = _seed_pool(rng, kk, offsets, max(POOL, 4 * n_sample), place, score)
    found: list[tuple[PlannedCage, FloatArray]] = []
    for _, _, params in pool:
        if score.scored >= n_sample:
            break
        before = score.scored + score.cheap
        pc = score(place(params))
        if pc is not None and score.scored + score.cheap > before:
            found.append((pc, params))
            report()
    # refinement of the best distinct sets
    found.sort(key=lambda t: _key(t[0]))
    seeds = found[:REFINE]
    refined = _refine_seeds(seeds, place, score, int(budget), 0.5 / (2 * kk), report)
    every = {id(p): p for p, _ in found + refined}
    ranked = sorted({np.round(p.robots / D, 9).tobytes(): p for p in every.values()}.values(), key=_key)
    search = (
        f"{len(pool)} seeded spread sets on offset rings {list(OFFSETS)}·D beyond r ranked by translational blocking depth, "
        f"the first {len(found)} scored, then coordinate-move refinement "
        f"of the best {len(seeds)}; {score.scored} placements scored by the verifier, {score.cheap} escapes by translation (seed {int(seed)})"
    )
    return CagePlan(tuple(ranked[: int(top)]), meas, kk, r, int(seed), score.scored, score.cheap, D, search)


def _refine_seeds(
    seeds: list[tuple[PlannedCage, FloatArray]], place: Callable[[FloatArray], FloatArray], score: _Scorer, budget: int, du: float,
    report: Callable[[], None],
) -> list[tuple[PlannedCage, FloatArray]]:
    """:func:`_refine` of each of the ``seeds`` (best first), each with an equal share of the placements left to
    score of ``budget`` (the last with all that remain); ``du`` the first ring step (fraction of the ring)."""
    refined: list[tuple[PlannedCage, FloatArray]] = []
    share = max(0, (budget - score.scored) // max(1, len(seeds)))
    for pc, params in seeds:
        stop = min(budget, score.scored + share) if pc is not seeds[-1][0] else budget
        refined.append(_refine(pc, params, place, score, stop, du, report))
    return refined


def _refine(
    pc: PlannedCage,
    params: FloatArray,
    place: Callable[[FloatArray], FloatArray],
    score: _Scorer,
    stop: int,
    du: float,
    report: Callable[[], None],
) -> tuple[PlannedCage, FloatArray]:
    """Coordinate moves from ``params`` while ``score.scored < stop``: keep improvements, halve steps after a dry sweep."""
    best, bp = pc, params.copy()
    dd = 0.4
    stale = 0
    while score.scored < stop and du > 1e-4:
        improved = False
        for i in range(len(bp)):
            for move in ((du, 1.0), (-du, 1.0), (0.0, 1.0 + dd), (0.0, 1.0 - dd)):
                if score.scored >= stop:
                    break
                trial = bp.copy()
                trial[i, 0] = (trial[i, 0] + move[0]) % 1.0
                trial[i, 1] = trial[i, 1] * move[1]
                before = score.scored
                cand = score(place(trial))
                if score.scored > before:
                    report()
                if cand is not None and _key(cand) < _key(best):
                    best, bp, improved = cand, trial, True
        if not improved:
            du, dd = du / 2, dd / 2
            stale += 1
            if stale > 6:
                break
    return best, bp


# ------------------------------------------------------------------------------ the margin search
class _Margins:
    """Certified threshold tests of the all-at-once margin: ``test(R, j)`` is one verifier run with every
    robot's obstacle eroded by ladder step ``j`` (a capture proves the margin ≥ that step). Every run is on
    one shared :class:`~analytic.cage.Part` (its shapes are reused across placements) and its slice
    evaluations are counted in :attr:`evals` (the search's budget)."""

    def __init__(self, P: Polygon, r: float, obstacles: Sequence[Any], tol: float) -> None:
        self.P, self.r, self.obstacles, self.tol = P, r, tuple(obstacles), tol
        self.part = Part(P, r)
        self.base = Scene.build(self.part, np.zeros((0, 2)), r, obstacles, allow_empty=True)
        self.D = P.diameter
        self.steps = _ladder(self.D)
        self.runs = 0
        self.evals = 0
        self.limit = math.inf  # a run's slice budget is at most the evaluations left (at least MIN_SLICES)
        self.proved: dict[bytes, int] = {}
        self.proof: dict[bytes, CageVerdict] = {}
        self.refuted: dict[tuple[bytes, int], int] = {}
        self.tested: set[bytes] = set()

    def key(self, R: FloatArray) -> bytes:
        return np.round(R / self.D, 9).tobytes()

    def scene(self, R: FloatArray) -> Scene:
        return self.base.with_robots(R)

    def verdict(self, R: FloatArray, slices: int) -> CageVerdict:
        """The plain verdict of ``R`` (counted in :attr:`evals`)."""
        v = verify_scene(self.scene(R), self.tol, slices)
        self.runs += 1
        self.evals += v.evaluations
        return v

    def test(self, R: FloatArray, j: int, slices: int) -> bool:
        """Is the margin of ``R`` proved ≥ ``steps[j]`` (one run unless known)?"""
        kb = self.key(R)
        if self.proved.get(kb, -1) >= j:
            return True
        if self.refuted.get((kb, slices), len(self.steps)) <= j or j >= len(self.steps):
            return False
        eta = self.steps[j]
        left = self.limit - self.evals
        budget = slices if left >= slices else max(MIN_SLICES, int(left))
        v = verify_scene(self.scene(R), max(self.tol, 2.0 * eta / self.D), budget, extra=np.full(len(R), eta))
        self.runs += 1
        self.evals += v.evaluations
        self.tested.add(kb)
        if v.status == CageStatus.CAPTURED:
            self.proved[kb] = j
            self.proof[kb] = v
            return True
        self.refuted[(kb, budget)] = min(j, self.refuted.get((kb, budget), len(self.steps)))
        return False

    def climb(self, R: FloatArray, j: int, slices: int, evals: int) -> int:
        """The highest ladder index proved for ``R`` from a proved ``j`` (gallop up, then bisect), while fewer than
        ``evals`` slice evaluations are spent in all."""
        lo, step, hi = j, 1, len(self.steps)
        while self.evals < evals:
            nxt = min(lo + step, hi - 1)
            if nxt <= lo:
                break
            if self.test(R, nxt, slices):
                lo, step = nxt, 2 * step
            else:
                hi = nxt
                break
        while hi - lo > 1 and self.evals < evals:
            mid = (lo + hi) // 2
            if self.test(R, mid, slices):
                lo = mid
            else:
                hi = mid
        return lo


class _Screen:
    """A cheap, *uncertified* screen of the margin search: the part's free translations at
    :data:`SCREEN_SLICES` sampled orientations (point-sampled, not swept), linked between neighbouring
    samples where they overlap. ``caged(R, η)`` is True when the start's bounded component, followed
    through the samples, never meets the unbounded one (robots' obstacles eroded by ``η``): a search
    heuristic only, never reported (thin passages between samples are missed, thin walls may be
    bridged); every margin reported is proved by :class:`_Margins`."""

    def __init__(self, P: Polygon, r: float) -> None:
        self.c = np.asarray(P.centroid, dtype=float)
        self.base = shapely.Polygon(-(P.vertices - self.c))  # −(part − c): the obstacle of a point robot at c
        self.r, self.D = r, P.diameter
        self.thetas = np.linspace(0.0, 2.0 * math.pi, SCREEN_SLICES, endpoint=False)
        self.shapes: dict[tuple[float, int], Any] = {}
        self.area = TOL.length(self.D, "contact") ** 2
        self.runs = 0
        self.last_cuts = 0  # orientation samples cut by the last call of caged (1: rejected at the start's)

    def shape(self, eta: float, i: int) -> Any:
        """The obstacle of a point robot at the origin (eroded by ``eta``) at orientation sample ``i`` (cached)."""
        key = (round(float(eta) / self.D, 9), i)
        got = self.shapes.get(key)
        if got is None:
            B = self.shapes.get((key[0], -1))
            if B is None:
                b = self.r - key[0] * self.D
                B = self.base.buffer(b, quad_segs=4) if b != 0 else self.base
                self.shapes[(key[0], -1)] = B
            a = float(self.thetas[i])
            rot = np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])  # row vectors: xy @ rot = R(a) xy
            got = shapely.transform(B, lambda xy: xy @ rot)
            self.shapes[key] = got
        return got

    def caged(self, R: FloatArray, eta: float = 0.0) -> bool:
        """Does the sampled screen hold the part with every robot's obstacle eroded by ``eta``?"""
        self.runs += 1
        n = len(self.thetas)
        cache: dict[int, tuple[list[Any], Any]] = {}
        shifts = R - self.c

        def cut(i: int) -> tuple[list[Any], Any]:
            """The bounded free components (holes of the obstacles' union) at sample ``i``, and the union filled."""
            got = cache.get(i)
            if got is None:
                B = self.shape(eta, i)
                U = shapely.union_all([shapely.transform(B, lambda xy, d=d: xy + d) for d in shifts])
                polys = [g for g in shapely.get_parts(U) if isinstance(g, shapely.Polygon)]
                holes = [shapely.Polygon(h) for g in polys for h in g.interiors]
                got = (holes, shapely.union_all([shapely.Polygon(g.exterior) for g in polys]))
                cache[i] = got
            return got

        o = shapely.Point(0.0, 0.0)
        first = [h for h, g in enumerate(cut(0)[0]) if g.contains(o)]
        self.last_cuts = 1
        if not first:
            return False
        seen = {(0, first[0])}
        todo = collections.deque([(0, first[0])])  # breadth first: the nearest orientations first, both ways
        while todo:
            i, h = todo.popleft()
            A = cut(i)[0][h]
            for j in ((i + 1) % n, (i - 1) % n):
                holes, fill = cut(j)
                self.last_cuts = len(cache)
                if A.difference(fill).area > self.area:
                    return False
                for g, H in enumerate(holes):
                    if (j, g) not in seen and A.intersection(H).area > self.area:
                        seen.add((j, g))
                        todo.append((j, g))
        return True

    def estimate(self, R: FloatArray, steps: Sequence[float]) -> int:
        """A ladder index the screen holds, within :data:`SCREEN_RESOLUTION` steps of the highest (gallop up from 0
        by that many steps, then bisect); −1 when it does not hold at 0."""
        if not self.caged(R):
            return -1
        lo, step, hi = 0, SCREEN_RESOLUTION, len(steps)
        while True:
            nxt = min(lo + step, hi - 1)
            if nxt <= lo:
                break
            if self.caged(R, steps[nxt]):
                lo, step = nxt, 2 * step
            else:
                hi = nxt
                break
        while hi - lo > SCREEN_RESOLUTION:
            mid = (lo + hi) // 2
            if self.caged(R, steps[mid]):
                lo = mid
            else:
                hi = mid
        return lo


def _grid_starts(rng: np.random.Generator, kk: int, offset: float) -> tuple[list[FloatArray], list[int]]:
    """Every ``kk``-subset of ``M`` evenly spaced positions on the nearest ring, for each ``M`` of
    :data:`GRID_PER_ROBOT` ``· kk``: the resolutions in turn (one subset of each, coarse first), each in a
    seeded order; a subset already in a coarser grid is not repeated. Returns the starts and the ``M`` used."""
    sizes = [g * kk for g in GRID_PER_ROBOT]
    orders: list[list[tuple[float, ...]]] = []
    for M in sizes:
        subsets = list(itertools.combinations(range(M), kk))
        orders.append([tuple(round(u / M, 9) for u in subsets[n]) for n in rng.permutation(len(subsets))])
    out: list[FloatArray] = []
    seen: set[tuple[float, ...]] = set()
    for n in range(max(len(o) for o in orders)):
        for o in orders:
            if n < len(o) and o[n] not in seen:
                seen.add(o[n])
                out.append(np.array([[u, offset] for u in o[n]]))
    return out, sizes


def _margin_plan(
    P: Polygon, kk: int, r: float, obstacles: Sequence[Any], reg: Any, budget: int, seed: int, top: int, tol: float, slices: int,
    progress: Callable[[int, int], None] | None,
) -> CagePlan:
    """The ``"margin"`` search of :func:`plan_cage` (module docstring): screened starts, certified threshold tests."""
    D = P.diameter
    rings = _Rings(P, r)
    offsets = [o * D for o in MARGIN_OFFSETS]
    score = _Scorer(P, r, "margin", None, obstacles, reg, tol, slices)
    mg = _Margins(P, r, obstacles, tol)
    screen = _Screen(P, r) if not obstacles else None  # the screen ignores obstacles: with them every start passes it
    rng = np.random.default_rng(int(seed))
    full = int(budget) * EVALS_PER_UNIT
    mg.limit = full
    total = max(1, int(round(full * (1.0 - POLISH_SHARE))))  # the search's evaluations; the rest polish the best
    start_evals = max(1, int(round(total * START_SHARE)))
    n_screen = int(budget) * SCREENS_PER_UNIT

    def place(params: FloatArray) -> FloatArray:
        return np.array([rings.point(u, d) for u, d in params])

    def report() -> None:
        if progress is not None:
            progress(min(mg.evals, full), full)

    escapes: dict[bytes, PlannedCage] = {}

    def translates(R: FloatArray) -> bool:
        """Does the part escape by a certified straight translation (free: no verifier run)? Recorded if so."""
        path = score._translation(R)
        if path is not None:
            Rf = np.array(R, dtype=float)
            Rf.setflags(write=False)
            escapes[mg.key(R)] = PlannedCage(Rf, CageStatus.ESCAPES, "margin", -1.0, 0.0, math.inf, None, escape_path=path)
        return path is not None

    def usable(R: FloatArray) -> bool:
        """Valid and (without a screen, which rejects them itself) not escaping by a straight translation."""
        if mg.key(R) in escapes or not score.valid(R):
            return False
        return screen is not None or not translates(R)

    grid, sizes = _grid_starts(rng, kk, offsets[0])
    pool = _spread_sets(rng, kk, offsets, MARGIN_POOL)  # the screen ranks them: no blocking depth needed
    starts: list[FloatArray] = []
    for n in range(max(len(grid), len(pool))):  # grid-like ring placements and depth-ranked spread sets, alternately
        starts += [s[n] for s in (grid, pool) if n < len(s)]
    # 1. screen the starts (free of verifier runs); 2. certified tests of the held ones, best estimate first
    held, tried, rejected, screened = _screen_starts(starts, place, usable, screen, mg.steps, n_screen, HELD_PER_UNIT * int(budget))
    found = _test_held(held, mg, start_evals, total, report)
    # 3. moves of one robot at a time from the best starts, each tested one step above the incumbent
    found.sort(key=lambda t: -mg.proved.get(mg.key(t[2]), t[0]))
    for _, params, R in found[:REFINE]:
        if mg.evals >= total:
            break
        j0 = mg.proved.get(mg.key(R), -1)
        bj, bp = _climb_moves(mg, screen, j0, params, place, usable, total, 0.5 / (2 * kk), report)
        if bj > j0:
            found.append((bj, bp, place(bp)))
    # 4. the best placement climbed further at a larger slice budget
    if found:
        jb, pb, Rb = max(found, key=lambda t: mg.proved.get(mg.key(t[2]), t[0]))
        jp = mg.climb(Rb, mg.proved.get(mg.key(Rb), jb), min(slices, POLISH_SLICES), full)
        found.append((jp, pb, Rb))
    # 5. no placement with a positive margin: plain verdicts of the starts tried; then the ranked placements
    zero = _plain_verdicts(held, tried, mg, slices, full, top, report) if not found else []
    ranked = _proved_margins(found, mg, top) + sorted(zero, key=_key)
    for R in rejected + [R for _, R in tried]:  # fewer placements than asked: certified translation escapes
        if len(ranked) + len(escapes) >= int(top):
            break
        if mg.key(R) not in escapes:
            translates(R)
    ranked += list(escapes.values())
    ranked = sorted(ranked, key=_key)[: int(top)]
    search = (
        f"{len(starts)} seeded starts ({len(grid)} k-subsets of {'/'.join(map(str, sizes))} ring positions at r + {MARGIN_OFFSETS[0]}·D, "
        f"{len(pool)} seeded spread sets on rings {list(MARGIN_OFFSETS)}·D); {screened} screened "
        f"({len(rejected)} more free at the start orientation, {len(held)} held by the sampled-slice screen; {len(escapes)} escapes by "
        f"translation certified), the held ones tested best estimate first "
        f"at one margin step above the best so far, then moves of one robot at a time from the best {min(REFINE, len(found))} accepted when "
        f"the next step is proved; the best climbed at {min(slices, POLISH_SLICES)} slices; {mg.runs} verifier runs, {mg.evals} slice "
        f"evaluations of {full} (seed {int(seed)})"
    )
    return CagePlan(tuple(ranked), "margin", kk, r, int(seed), len(mg.tested), len(escapes), D, search, mg.evals)


#: A start held by the screen: (estimated ladder index, order among the starts, ring parameters (k, 2), robots (k, 2)).
_Held = tuple[int, int, FloatArray, FloatArray]
#: A placement with a proved margin: (ladder index, ring parameters (k, 2), robots (k, 2)).
_Found = tuple[int, FloatArray, FloatArray]


def _screen_starts(
    starts: list[FloatArray], place: Callable[[FloatArray], FloatArray], usable: Callable[[FloatArray], bool],
    screen: _Screen | None, steps: Sequence[float], n_screen: int, n_held: int,
) -> tuple[list[_Held], list[tuple[FloatArray, FloatArray]], list[FloatArray], int]:
    """Step 1 of the margin search: screen the ``starts`` (ring parameters (k, 2); free of verifier runs), up to
    ``n_screen`` screened or ``n_held`` held.

    Returns
    -------
    held : list of (estimated ladder index, order, params, robots)
        The ones the screen holds (every one without a screen), ranked by the screen's margin estimate
        (of ladder ``steps``, length unit), then in order.
    tried : list of (params, robots)
        Every start screened.
    rejected : list of (k, 2) float
        Starts free at the start orientation (not counted as screened): escape certificates only if
        needed for the report.
    screened : int
    """
    held: list[_Held] = []  # (estimated ladder index, order, params, robots)
    tried: list[tuple[FloatArray, FloatArray]] = []
    rejected: list[FloatArray] = []  # free at the start orientation: escape certificates only if needed for the report
    screened = 0
    for n, params in enumerate(starts):
        if screened >= n_screen or len(held) >= n_held:
            break
        R = place(params)
        if not usable(R):
            continue
        e = screen.estimate(R, steps) if screen is not None else 0
        if screen is not None and e < 0 and screen.last_cuts == 1:
            rejected.append(R)  # the start's translations are unbounded: not counted as screened
            continue
        tried.append((params, R))
        screened += 1
        if e >= 0:
            held.append((e, n, params, R))
    held.sort(key=lambda t: (-t[0], t[1]))
    return held, tried, rejected, screened


def _test_held(held: list[_Held], mg: _Margins, start_evals: int, total: int, report: Callable[[], None]) -> list[_Found]:
    """Step 2 of the margin search: certified tests of the ``held`` starts, best estimate first: the first at its
    estimate (then down while it fails), the others one step above the incumbent when their estimate reaches
    it; a pass is climbed at once. Within ``start_evals`` slice evaluations once a cage is known (``total``
    before). Returns the placements proved, as (ladder index, params, robots)."""
    found: list[_Found] = []  # (ladder index, params, robots)
    best_j = -1
    for e, _, params, R in held:
        if mg.evals >= (start_evals if found else total):  # while no cage is known, the starts may take every evaluation
            break
        if best_j >= 0:
            if e + SCREEN_SLACK <= best_j:
                continue
            if mg.test(R, best_j + 1, START_SLICES):
                best_j = mg.climb(R, best_j + 1, MOVE_SLICES, total)
                found.append((best_j, params, R))
        else:
            j = e
            while j >= 0 and mg.evals < total and not mg.test(R, j, FIRST_SLICES):
                j = j // 2 - 1 if j > 1 else j - 1
            if j >= 0:
                best_j = mg.climb(R, j, MOVE_SLICES, total)
                found.append((best_j, params, R))
        report()
    return found


def _plain_verdicts(
    held: list[_Held], tried: list[tuple[FloatArray, FloatArray]], mg: _Margins, slices: int, full: int, top: int,
    report: Callable[[], None],
) -> list[PlannedCage]:
    """Step 5 of the margin search, when no placement has a positive margin: plain verdicts of the starts tried
    (held ones first) while evaluations remain (of ``full``), until ``top`` with a capture among them."""
    zero: list[PlannedCage] = []
    order = [(p, R) for _, _, p, R in held] + [t for t in tried if all(t[1] is not h[3] for h in held)]
    for _, R in order:
        if mg.evals >= full or (len(zero) >= int(top) and any(z.status == CageStatus.CAPTURED for z in zero)):
            break
        v = mg.verdict(R, min(slices, MOVE_SLICES, max(MIN_SLICES, full - mg.evals)))
        report()
        Rf = np.array(R, dtype=float)
        Rf.setflags(write=False)
        zero.append(PlannedCage(Rf, v.status, "margin", 0.0 if v.status == CageStatus.CAPTURED else -1.0, 0.0, math.inf, v))
    return zero


def _proved_margins(found: list[_Found], mg: _Margins, top: int) -> list[PlannedCage]:
    """The ranked placements with a proved margin (the ``top`` best distinct ones, margin in length unit), each
    with the verdict at the placement itself (else its eroded proof, a capture proof of the placement too)."""
    uniq: dict[bytes, tuple[int, FloatArray]] = {}
    for j, _, R in found:
        kb = mg.key(R)
        if kb not in uniq or uniq[kb][0] < j:
            uniq[kb] = (mg.proved.get(kb, j), R)
    ranked: list[PlannedCage] = []
    for kb, (j, R) in sorted(uniq.items(), key=lambda t: -t[1][0])[: int(top)]:
        m = mg.steps[j]
        v = mg.verdict(R, MOVE_SLICES)
        if v.status != CageStatus.CAPTURED:  # the eroded proof is a capture proof of the placement too
            v = mg.proof[kb]
        Rf = np.array(R, dtype=float)
        Rf.setflags(write=False)
        ranked.append(PlannedCage(Rf, CageStatus.CAPTURED, "margin", m, m, math.inf, v, margin_radius=m))
    return ranked


def _climb_moves(
    mg: _Margins, screen: _Screen | None, j0: int, params: FloatArray, place: Callable[[FloatArray], FloatArray],
    usable: Callable[[FloatArray], bool], total: int, du: float, report: Callable[[], None],
) -> tuple[int, FloatArray]:
    """Moves of one robot (along its ring ``±du``, in or out ``× (1 ± dd)``) kept when the next margin step is proved
    (tested only when the screen holds the moved set at that step); steps halve after a dry sweep."""
    bj, bp = j0, params.copy()
    dd = 0.4
    while mg.evals < total and du > 1e-3:
        improved = False
        for i in range(len(bp)):
            for move in ((du, 1.0), (-du, 1.0), (0.0, 1.0 + dd), (0.0, 1.0 - dd)):
                if mg.evals >= total or bj + 1 >= len(mg.steps):
                    break
                trial = bp.copy()
                trial[i, 0] = (trial[i, 0] + move[0]) % 1.0
                trial[i, 1] = trial[i, 1] * move[1]
                R = place(trial)
                if not usable(R) or (screen is not None and not screen.caged(R, mg.steps[bj + 1])):
                    continue
                ok = mg.test(R, bj + 1, MOVE_SLICES)
                report()
                if ok:
                    bj, bp, improved = mg.climb(R, bj + 1, MOVE_SLICES, total), trial, True
        if not improved:
            du, dd = du / 2, dd / 2
    return bj, bp
