"""``escape_energy``: how much energy an escape costs under a constant field, bounded from both sides.

Potential and escape
--------------------
The part has unit mass; ``field`` is the constant acceleration ``g · u`` (gravity: ``(0, −g)``).
Its potential is ``U(q) = −field · c(q)`` with ``c(q) = (x, y)`` the centroid, so ``U``
depends on the translation only, not on ``θ``. The *escape energy* of the start ``q₀`` is

    E = inf over collision-free paths γ from q₀ to an escape pose of  max_γ U − U(q₀),

where an **escape pose** is, as for :func:`analytic.verify_cage` and in the harness, a pose whose
convex hull is disjoint from the convex hull of the robot discs and obstacles. This is the same
as "the part can then translate to infinity without ever rising above its current potential":
a strict separating line with normal ``n`` (pointing to the part) exists, and the closed
half-planes ``{d · n ≥ 0}`` and ``{d · field ≥ 0}`` always share a ray ``d ≠ 0``; translating
along it keeps the hulls apart and ``U`` non-increasing, for ever. So no extra energy is needed
after an escape pose and the definition is the minimax of ``U`` between the start and the
escape set. With ``field = 0``, ``E`` is 0 when the part escapes and ``∞`` when it is caged.

Bounds
------
Cap the potential at ``U(q₀) + e``: the translations ``{U > U(q₀) + e}`` form a half-plane,
the same at every θ. Rather than one capped slice graph per level, each slice's free set of
the cage verifier's two approximations is triangulated once and searched for the least level
at which the start connects to an escape (a bottleneck Dijkstra, :mod:`.sublevel`):

* ``E ≤ e`` implies an escape inside ``{U ≤ U(q₀) + e}`` that continues to infinity inside it
  (above), so it lies in the capped **over**-approximation and leaves the (eroded) hull of
  non-escape poses there. The over-approximation's bottleneck level is therefore at most
  ``E``: it is **lower**, exact for the partition (no bisection), conservative whatever the
  partition's resolution.
* the **under**-approximation's bottleneck comes with a path of triangles, each leg straight
  inside one triangle of one slice (collision-free at every θ of the slice), ending at an
  escape pose; ``upper`` is the exact maximum of ``U − U(q₀)`` over its poses (``U`` is
  linear in the translation, so the maximum along each straight leg is at a pose).
  ``saddle`` is the pose attaining it. While that is more than the tolerance above ``lower``,
  the path is first cut at its first escape point and its highest stretches are then cut off
  by straight legs that :func:`.legs.leg_free` proves collision-free (:func:`shave`): the
  under-approximation is conservative most where the path is highest, in a narrow passage,
  and a chord under the top is often free (on the gear with 4 fingers at 1 % this closes the
  gap at 128 slices instead of 262).

While ``upper − lower`` exceeds ``tolerance · g · D``, the slices at the tops of the leaks
of the over-approximation (the cheapest leak, and every slice's own cheapest climb out of the
start's basin below ``upper − tolerance · g · D``) and of the under-approximation's path are
halved, until the gap closes or the budget is spent. A path's *top* is where the path itself is
within a quarter tolerance of its highest level (not every slice it crosses after it: all those
are reached at that level, downhill of the one saddle that matters).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from ..field import parse_field
from ..tolerance import RES
from .evaluators import Evaluations, SliceEvaluator, evaluator_of
from .legs import leg_free
from .paths import subdivide
from .scene import Scene
from .shortcut import cut_at_escape
from .slices import SliceGraph
from .sublevel import Found, SublevelSearch, chain_poses
from .verify import (
    DEFAULT_BUDGET,
    PATH_STEP,
    CageStatus,
    CageVerdict,
    check_tolerance,
    start_moves,
    verify_scene,
)

__all__ = ["EnergyStatus", "EscapeEnergy", "escape_energy", "escape_energy_scene", "check_field", "potential", "shave"]

#: The top of a bottleneck path (where its slices are refined): levels within this fraction of the
#: tolerance (``tolerance · g · D``) of its highest.
WINDOW = 0.25
#: Slices of the cheapest leak and of the escape path are split while at least this fraction of the
#: widest slice split at a path's top (the under-approximation needs them finer all along).
ROUTE = 1.0
#: The slices at θ = 0 may be split down to this fraction of the finest width while the first,
#: contact-leaving move into the under-approximation is not found.
FORCE_FLOOR = 0.25
#: Slices are cut in four instead of halved while the gap exceeds this many tolerances.
SPLIT4 = 4.0
#: Shaving an escape path's top (:func:`shave`): the first drop tried, as a fraction of the
#: tolerance ``tolerance · g · D`` (then doubled while the chord under it is proved free) ...
SHAVE_FIRST = 1.0 / 16.0
#: ... and the most tops shaved off one path.
SHAVE_ROUNDS = 24
#: Halvings of the leg into the first escape pose of a path, looking for its first escape point.
EXIT_HALVINGS = 10

FloatArray = NDArray[np.float64]

class EnergyStatus(str, enum.Enum):
    """Outcome of :func:`escape_energy`."""

    BOUNDED = "bounded"
    INFINITE = "infinite"
    GAP = "gap"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, eq=False)
class EscapeEnergy:
    """Result of :func:`escape_energy` (energies per unit mass: length × acceleration).

    Attributes
    ----------
    status : EnergyStatus
        ``bounded``: ``upper − lower ≤ tolerance · g · D``; ``infinite``: the part is caged
        (no escape at any energy; ``lower = upper = ∞``); ``gap``: the budget ran out first.
    lower : float
        No escape path costs less than ``lower`` (every path to an escape pose rises at least to ``U(q₀) + lower``).
    upper : float
        ``max U − U(q₀)`` along :attr:`path` (``∞`` when no path was found).
    path : (p, 3) float or None
        Collision-free poses ``(x, y, θ)`` from the start to an escape pose (see the module docstring).
    saddle : (3,) float or None
        The pose of :attr:`path` with the highest potential.
    field : (2,) float
        The field (acceleration vector) used.
    scale : float
        ``g · D`` (``|field|`` times the part's diameter): the unit of ``tolerance``.
    tolerance : float
    slices : int
        Slices of the final orientation partition.
    evaluations : int
        Slice evaluations spent (all levels, both approximations, the verifier's included).
    verdict : CageVerdict
        The uncapped :func:`analytic.verify_cage` verdict it started from.
    """

    status: EnergyStatus
    lower: float
    upper: float
    path: FloatArray | None
    saddle: FloatArray | None
    field: FloatArray
    scale: float
    tolerance: float
    slices: int
    evaluations: int
    verdict: CageVerdict = dc_field(repr=False)

    @property
    def gap(self) -> float:
        """``upper − lower`` (0 when both are infinite)."""
        if math.isinf(self.lower) and math.isinf(self.upper):
            return 0.0
        return self.upper - self.lower

    @property
    def relative_gap(self) -> float:
        """``gap / (g D)`` (``gap`` itself when the field is zero)."""
        return self.gap / self.scale if self.scale > 0 else self.gap

    def explain(self) -> str:
        """One sentence describing the result."""
        if self.status == EnergyStatus.INFINITE:
            return "infinite: the part is caged, no escape at any energy"
        up = "∞" if math.isinf(self.upper) else f"{self.upper:.6g}"
        msg = f"{self.status.value}: escape energy in [{self.lower:.6g}, {up}] per unit mass"
        if self.scale > 0:
            msg += f" (g·D = {self.scale:.6g}; gap {self.relative_gap:.3%} of g·D)"
        if self.saddle is not None:
            x, y, th = self.saddle.tolist()
            msg += f", saddle at ({x:.4g}, {y:.4g}, {th:.4g} rad)"
        return msg


def potential(field: ArrayLike, poses: ArrayLike) -> FloatArray:
    """``U = −field · (x, y)`` per unit mass at each pose; ``(p, 3)`` or ``(p, 2)`` → ``(p,)``."""
    q = np.atleast_2d(np.asarray(poses, dtype=float))
    f = np.asarray(field, dtype=float)
    out: FloatArray = -(q[:, 0] * f[0] + q[:, 1] * f[1])
    return out


def check_field(field: Any) -> FloatArray:
    """``field`` as a finite ``(2,)`` float array (:func:`analytic.field.parse_field`, the one field parser).

    Raises
    ------
    FieldError
        Not two finite numbers (an :class:`~analytic.errors.InputShapeError`).
    """
    return np.asarray(parse_field(field), dtype=float)


class _Problem:
    """The two bottleneck searches of one scene and field, sharing the part's shapes and fixed-robot unions."""

    def __init__(
        self,
        scene: Scene,
        f: FloatArray,
        evaluator: SliceEvaluator,
        fixed: int,
        counter: Evaluations,
        over_cache: dict[tuple[float, float], BaseGeometry],
    ) -> None:
        self.scene = scene
        self.evaluator = evaluator
        self.fixed = fixed
        self.g = float(np.hypot(*f))
        self.u = f / self.g
        self.t0 = scene.start[:2]
        self.s0 = float(self.u @ self.t0)  # "downness" of the start: U = −g s
        self.counter = counter
        self.over = SublevelSearch(scene, "over", evaluator, fixed, self.u, self.g, self.s0, counter, over_cache)
        self.under = SublevelSearch(scene, "under", evaluator, fixed, self.u, self.g, self.s0, counter)
        self._moves: dict[tuple[float, float], FloatArray | None] = {}
        #: the top of a path: levels within this of its highest (slices refined there)
        self.window = 0.0

    def lower(self, thetas: FloatArray, cap: float, more: float) -> tuple[Found | None, list[Found]]:
        """The over-approximation's bottleneck from the start (None: no leak at or below ``cap``),
        and the other slices' leaks below ``more``."""
        m = len(thetas) - 1
        return self.over.search(thetas, [(0, self.t0, 0.0), (m - 1, self.t0, 0.0)], cap, more=more, window=self.window)

    def move(self, thetas: FloatArray, i: int) -> FloatArray | None:
        """The verifier's contact-leaving first move into the under-approximation of slice ``i`` (cached per interval)."""
        key = (float(thetas[i]), float(thetas[i + 1]))
        if key not in self._moves:
            free = SliceGraph(self.scene, "under", np.array(key), None, self.evaluator, self.fixed, self.counter)
            mv = start_moves(self.scene, free)
            self._moves[key] = mv[0][2] if mv else None
        return self._moves[key]

    def upper(
        self,
        thetas: FloatArray,
        cap: float,
        near: FloatArray | None = None,
        route: FloatArray | None = None,
        tops: FloatArray | None = None,
        gain: float = 0.0,
    ) -> tuple[FloatArray | None, Found | None]:
        """The under-approximation's cheapest escape below ``cap``: its poses (None if none / pinched) and the search result.

        With ``near`` (angles), the search first keeps to the slices holding them and their
        neighbours (a corridor: what it finds is as valid, if not the cheapest), and searches
        every slice only when the corridor has no escape.

        With ``route`` (the angles of the last escape path) and ``tops`` (those of the top of the
        over-approximation's cheapest leak), a narrower corridor around both comes first; its
        escape is taken when it is at least ``gain`` cheaper than ``cap``. When it has an escape, not
        cheaper at all, and the leak's top lies on the route already, the wider searches are skipped:
        the cheapest leak runs where the escape path does, and refining there (both tops are
        split) is what lowers ``upper``.
        """
        m = len(thetas) - 1
        if route is not None and len(route):
            on_route = self._corridor(thetas, route)
            only = on_route | self._corridor(thetas, tops if tops is not None else np.zeros(0))
            if len(only) < m:
                got = self._upper(thetas, cap, only)
                cost = self.energy(got[0])[0] if got[0] is not None else math.inf
                if cost <= cap - gain:
                    return got
                top_slices = self._corridor(thetas, tops, spread=0) - {0, m - 1} if tops is not None and len(tops) else set()
                if got[0] is not None and cost >= cap and top_slices and top_slices <= on_route:
                    return got
        if near is not None and len(near):
            only = self._corridor(thetas, near)
            got = self.upper(thetas, cap, None) if len(only) >= m else self._upper(thetas, cap, only)
            if got[0] is not None or len(only) >= m:
                return got
        return self._upper(thetas, cap, None)

    @staticmethod
    def _corridor(thetas: FloatArray, angles: FloatArray, spread: int = 1) -> set[int]:
        """The slices holding ``angles`` and their ``spread`` neighbours each side, and the start's two slices."""
        m = len(thetas) - 1
        idx = np.clip(np.searchsorted(thetas, np.mod(np.asarray(angles, dtype=float), 2 * math.pi), side="right") - 1, 0, m - 1)
        return {(int(i) + d) % m for i in idx for d in range(-spread, spread + 1)} | {0, m - 1}

    def _upper(self, thetas: FloatArray, cap: float, only: set[int] | None) -> tuple[FloatArray | None, Found | None]:
        m = len(thetas) - 1
        starts = []
        first: dict[int, FloatArray] = {}
        for i in (0, m - 1):
            p = self.move(thetas, i)
            if p is not None:
                first[i] = p
                starts.append((i, p, max(0.0, self.level(p))))
        if not starts:
            return None, None
        found, _ = self.under.search(thetas, starts, cap, only=only, window=self.window)
        if found is None:
            return None, None
        i0 = found.chain[0][0]
        head = [np.array([self.t0[0], self.t0[1], 0.0]), np.array([first[i0][0], first[i0][1], 0.0])]
        if found.chain[0][1] < 0:  # the first move already leaves K⁺: an escape pose if the exact test agrees
            ok = [i for i, _, _ in found.chain if self.scene.escaped((first[i][0], first[i][1], 0.0))]
            if not ok:
                return None, None
            head[1] = np.array([first[ok[0]][0], first[ok[0]][1], 0.0])
            return subdivide(np.array(head), PATH_STEP * self.scene.D, self.scene.rho), found
        poses = chain_poses(self.scene, thetas, found, head)
        return subdivide(poses, PATH_STEP * self.scene.D, self.scene.rho), found

    def level(self, t: FloatArray) -> float:
        """``U(t) − U(q₀)`` at translation ``t``."""
        return -self.g * (float(self.u @ np.asarray(t, dtype=float)[:2]) - self.s0)

    def energy(self, path: FloatArray) -> tuple[float, int]:
        """``max U − U(q₀)`` over the poses of ``path`` and the index attaining it."""
        U = -self.g * (path[:, :2] @ self.u - self.s0)
        k = int(np.argmax(U))
        return max(0.0, float(U[k])), k


def escape_energy(
    polygon: Any,
    robots: ArrayLike,
    radius: float | None = None,
    *,
    field: ArrayLike = (0.0, -1.0),
    obstacles: Sequence[Any] = (),
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
    evaluator: SliceEvaluator | str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> EscapeEnergy:
    """Bound the energy the part needs to escape ``robots`` (and ``obstacles``) under ``field``.

    Parameters
    ----------
    polygon : Part, Polygon or (n, 2) array
        The part (any simple polygon) at its start pose; a :class:`~analytic.cage.Part`
        shares its cached shapes.
    robots : (k, 2) float, k ≥ 1
        Disc centres.
    radius : float, optional
        Disc radius ``r ≥ 0`` (default 0, or the ``Part``'s radius).
    field : (2,) float
        Constant acceleration on the part's centroid (unit mass), e.g. ``(0, −g)``.
    obstacles : sequence of polygons
        Fixed obstacles.
    tolerance : float in (0, 1)
        Target ``upper − lower`` as a fraction of ``g · D`` (and the verifier's spatial tolerance).
    budget : int
        Largest number of slice evaluations.
    evaluator : SliceEvaluator or str, optional
        As for :func:`analytic.verify_cage`.
    progress : callable(done, total), optional
        Called after every slice evaluation (the verifier's first, then both bottleneck
        searches') with ``done`` the evaluations so far and ``total = budget`` (``done`` capped
        at ``total``); the query usually ends before its budget.

    Returns
    -------
    EscapeEnergy
        Energies per unit mass, relative to the start's potential (see the module docstring).

    Raises
    ------
    NoRobotsError, InputShapeError, NonFiniteError, SelfIntersectionError, RobotInsidePolygonError,
    ObstacleOverlapError
        Bad input.

    Examples
    --------
    >>> from analytic import Polygon, escape_energy
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> escape_energy(square, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]).status.value
    'infinite'
    """
    tol, budget = check_tolerance(tolerance, budget)
    f = check_field(field)
    ev = evaluator_of(evaluator)
    scene = Scene.build(polygon, robots, radius, obstacles)
    return escape_energy_scene(scene, f, tol, budget, evaluator=ev, progress=progress)


def escape_energy_scene(
    scene: Scene,
    field: ArrayLike,
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
    *,
    fixed: int | None = None,
    evaluator: SliceEvaluator | str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> EscapeEnergy:
    """:func:`escape_energy` on a validated :class:`~analytic.cage.Scene` (the refinement loop of the module docstring).

    Parameters
    ----------
    scene : Scene
    field : (2,) float
    tolerance, budget, evaluator, progress
        As for :func:`escape_energy` (``tolerance`` and ``budget`` not checked here).
    fixed : int, optional
        The first ``fixed`` robots' union per slice is cached on ``scene.part`` (default: all
        robots; an energy map passes the number of its fixed robots).

    Returns
    -------
    EscapeEnergy
    """
    f = np.asarray(field, dtype=float)
    tol = float(tolerance)
    D = scene.D
    fro = f.copy()
    fro.setflags(write=False)
    if fixed is None:
        fixed = len(scene.robots)
    ev = evaluator_of(evaluator)
    count = Evaluations(budget, progress)
    g = float(np.hypot(*f))
    # without a field the verdict is the answer: verify_cage's (refined on below the tolerance)
    v = verify_scene(scene, tol, budget, fixed=fixed, evaluator=ev, counter=count, deepen=g == 0.0)
    scale = g * D
    if v.status == CageStatus.CAPTURED:
        return EscapeEnergy(EnergyStatus.INFINITE, math.inf, math.inf, None, None, fro, scale, tol, v.slices, v.evaluations, v)
    if g == 0.0:
        if v.status == CageStatus.ESCAPES:
            assert v.path is not None
            return EscapeEnergy(EnergyStatus.BOUNDED, 0.0, 0.0, v.path, v.path[0].copy(), fro, 0.0, tol, v.slices, v.evaluations, v)
        return EscapeEnergy(EnergyStatus.GAP, 0.0, math.inf, None, None, fro, 0.0, tol, v.slices, v.evaluations, v)
    pb = _Problem(scene, f, ev, fixed, count, v.graph.computed())
    thetas = np.asarray(v.graph.thetas, dtype=float)
    lo = 0.0
    hi = math.inf
    path: FloatArray | None = None
    saddle: FloatArray | None = None
    if v.status == CageStatus.ESCAPES and v.path is not None:
        path = v.path
        hi, k = pb.energy(path)
        saddle = path[k].copy()
    # beyond this level the cap lies outside the box: the capped searches equal the uncapped ones
    x0, y0, x1, y1 = scene.box
    corners = np.array([[x0, y0], [x0, y1], [x1, y0], [x1, y1]])
    top = float(np.max(-g * (corners @ pb.u - pb.s0)))
    target = tol * scale
    pb.window = WINDOW * target
    esc_near: list[float] = []
    while True:
        cap = min(hi, top)
        leak, others = pb.lower(thetas, cap, hi - target)
        lo = max(lo, leak.level if leak is not None else cap)
        near = [0.5 * (thetas[i] + thetas[i + 1]) for i, _, _ in leak.chain] if leak is not None else []
        tops_at = [0.5 * (thetas[i] + thetas[i + 1]) for i in leak.critical] if leak is not None else []
        p, esc = pb.upper(thetas, hi, np.array(near + esc_near), np.array(esc_near), np.array(tops_at), target)
        if esc is not None:
            esc_near = [0.5 * (thetas[i] + thetas[i + 1]) for i, _, _ in esc.chain]
        if p is not None and scene.escaped(p[-1]):
            if pb.energy(p)[0] - lo > target:  # cut its top down by checked chords (as far as the lower bound)
                p = shave(scene, p, pb.level, lo, target)
            en, k = pb.energy(p)
            if en < hi:
                hi, path, saddle = en, p, p[k].copy()
        if hi - lo <= target:
            status = EnergyStatus.BOUNDED
            break
        tops = [f for f in ([leak] if leak is not None else []) + others if f.level < hi - target]
        if esc is not None:
            tops.append(esc)
        route = {i for f in (leak, esc) if f is not None for i, _, _ in f.chain}
        parts = 4 if hi - lo > SPLIT4 * target else 2
        m = len(thetas) - 1
        # no escape path yet: the first move needs the slices at θ = 0 narrower too
        force = {0, m - 1} if esc is None else set()
        if math.isinf(hi):  # nothing to close the gap against yet: only the start's slices
            tops = []
        refined = None if pb.counter.count >= budget else _refined(thetas, tops, scene, tol, route, parts, force)
        if refined is None:
            status = EnergyStatus.GAP
            break
        thetas = refined
    if path is not None:
        path = np.asarray(path, dtype=float)
        path.setflags(write=False)
    if saddle is not None:
        saddle.setflags(write=False)
    return EscapeEnergy(status, lo, hi, path, saddle, fro, scale, tol, len(thetas) - 1, pb.counter.count, v)


def shave(scene: Scene, path: FloatArray, level: Callable[[FloatArray], float], floor: float, target: float) -> FloatArray:
    """``path`` cut at its first escape point, with its highest stretches cut off by straight legs proved collision-free.

    The path is first cut at its first escape pose (:func:`.shortcut.cut_at_escape`), and the
    leg into that pose bisected (:data:`EXIT_HALVINGS` times) for an earlier escape point on it:
    a prefix of a free leg is free, and it never rises above the leg's higher end. The potential ``U`` is linear in the translation, so on a straight leg between two poses it
    never exceeds the higher end. Around the path's highest pose, the stretch above a level
    ``T − d`` is replaced by the leg between the last pose before it and the first after it
    when :func:`.legs.leg_free` proves that leg keeps a clearance ≥ 0 within
    ``RES.shortcut_evaluations`` poses (as a shortcut of :mod:`.shortcut`; ``d`` from
    :data:`SHAVE_FIRST` · ``target``, doubled while it works, never below ``floor``); repeated on
    the new highest pose, :data:`SHAVE_ROUNDS` times at most, until the path is within
    ``target`` of ``floor`` or a top cannot be cut. The first two poses (the start and the
    contact-leaving move) stay; the path still ends at its escape pose.

    Parameters
    ----------
    scene : Scene
    path : (p, 3) float
        A collision-free escape path (consecutive poses joined by free straight legs).
    level : callable((3,) float) -> float
        ``U − U(q₀)`` at a pose.
    floor : float
        A lower bound of the escape energy (no cut goes below it: none could be free).
    target : float
        The tolerance ``tolerance · g · D`` (energy units).

    Returns
    -------
    (q, 3) float
        The shaved path (new legs subdivided to ``PATH_STEP · D``), ending at an escape pose.
    """
    P = cut_at_escape(scene, path)
    if len(P) > 2 and scene.escaped(P[-1]) and not scene.escaped(P[-2]):
        a, b = P[-2].copy(), P[-1].copy()
        for _ in range(EXIT_HALVINGS):
            mid = 0.5 * (a + b)
            if scene.escaped(mid):
                b = mid
            else:
                a = mid
        P[-1] = b
    step = PATH_STEP * scene.D
    for _ in range(SHAVE_ROUNDS):
        U = np.array([level(q) for q in P])
        k = int(np.argmax(U))
        T = float(U[k])
        if T - floor <= target:
            break
        best: tuple[int, int] | None = None
        d = SHAVE_FIRST * target
        while True:
            lim = max(T - d, floor)
            a = k
            while a > 1 and U[a] > lim:
                a -= 1
            b = k
            while b < len(U) - 1 and U[b] > lim:
                b += 1
            if U[a] > lim or U[b] > lim or a < 1 or not leg_free(scene, P[a], P[b], 0.0, max_evaluations=RES.shortcut_evaluations):
                break
            best = (a, b)
            if lim <= floor:
                break
            d *= 2.0
        if best is None:
            break
        a, b = best
        P = np.vstack([P[:a], subdivide(P[[a, b]], step, scene.rho), P[b + 1 :]])
    return P


def _refined(
    thetas: FloatArray, found: list[Found], scene: Scene, tol: float, route: set[int], parts: int = 2, force: set[int] | None = None
) -> FloatArray | None:
    """The partition with the slices at the tops of the given paths halved (see :attr:`Found.critical`),
    and the slices of ``route`` (the over-approximation's cheapest leak, which the under-approximation
    has to follow all along) as wide as the widest of those.

    When none of them is wider than the finest slice the verifier would use, every slice of
    the paths is a candidate. The ``force`` slices are split too. None when nothing can be split.
    """
    m = len(thetas) - 1
    width = np.diff(thetas)
    min_width = 2.0 * math.asin(min(1.0, 0.125 * tol * scene.D / (scene.rho + scene.radius)))
    crit = set().union(*(f.critical for f in found)) if found else set()
    every = {i for f in found for i, _, _ in f.chain}
    split = {i for i in crit if width[i] > min_width} or {i for i in every if width[i] > min_width}
    if split:
        top_w = max(width[i] for i in split)
        split |= {i for i in route if width[i] >= ROUTE * top_w and width[i] > min_width}
    split |= {i for i in force or () if width[i] > FORCE_FLOOR * min_width}
    if not split:
        return None
    new = [float(thetas[0])]
    for i in range(m):
        a, b = float(thetas[i]), float(thetas[i + 1])
        if i in split:
            n = parts if (b - a) / parts > min_width else 2
            new.extend(a + (b - a) * k / n for k in range(1, n))
        new.append(b)
    return np.array(new)
