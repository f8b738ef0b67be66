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
the same at every θ, added exactly to every slice of the cage verifier's slice graphs
(:class:`~analytic.cage.slices.SliceGraph`) as one more forbidden piece. Then

* ``E ≤ e`` implies an escape inside ``{U ≤ U(q₀) + e}`` that continues to infinity inside it
  (above), so the start's cell of the capped **over**-approximation is unbounded. Hence when
  the capped over-approximation is *captured*, no escape costs ``e`` or less: **lower ≥ e**.
  ``lower`` is the largest such ``e`` found by bisection — conservative whatever the graph's
  resolution.
* a path of the capped **under**-approximation (collision-free, built by the verifier's escape
  construction, ending at an escape pose) is a real escape; ``upper`` is the exact maximum of
  ``U − U(q₀)`` over its poses (``U`` is linear in the translation, so the maximum along each
  straight leg is at a pose). ``saddle`` is the pose attaining it.

Both bisections run on the current orientation partition; while ``upper − lower`` exceeds
``tolerance · g · D`` the slices of the over-approximation's cheapest leak path (at the level
just above ``lower``) and the slices the under-approximation reached are halved (as
:func:`analytic.verify_cage` refines), until the gap closes or the budget is spent.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry.base import BaseGeometry

from ..errors import InputShapeError, NonFiniteError
from .scene import Scene
from .slices import Node, SliceGraph, _evaluate, _PartShapes, _Slice
from .verify import (
    DEFAULT_BUDGET,
    MAX_LEAKS,
    CageStatus,
    CageVerdict,
    _check_tolerance,
    _poses,
    _start_moves,
    _verify,
)

__all__ = ["EnergyStatus", "EscapeEnergy", "escape_energy", "potential"]

FloatArray = NDArray[np.float64]

#: Bisection resolution as a fraction of the requested tolerance (both bounds).
BISECT_FRACTION = 0.25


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
        No escape path costs ``lower`` or less (``U`` never exceeds ``U(q₀) + lower``).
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


def _check_field(field: Any) -> FloatArray:
    try:
        f = np.asarray(field, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InputShapeError(f"field should be two numbers, got {field!r:.40}", expected="(2,) float", got=repr(field)) from exc
    if f.shape != (2,):
        raise InputShapeError(f"field should be two numbers, got shape {f.shape}", expected="(2,) float", got=list(f.shape))
    if not np.all(np.isfinite(f)):
        bad = int(np.flatnonzero(~np.isfinite(f))[0])
        raise NonFiniteError(f"field[{bad}] = {f[bad]} is not finite", index=bad, value=float(f[bad]))
    return f


@dataclass
class _CappedGraph(SliceGraph):
    """A slice graph with one more forbidden piece, the same at every θ: ``{U > U(q₀) + e}``."""

    cap: BaseGeometry | None = None

    def _slice(self, i: int) -> _Slice:
        a, b = self.interval(i)
        key = (a, b)
        got = self._cache.get(key)
        if got is None:
            self.counter[0] += 1
            assert self._shapes is not None
            more = (self.cap,) if self.cap is not None and not self.cap.is_empty else ()
            got = _evaluate(self.scene, self._shapes, a, b, self.mode, None, self.fixed, more)
            self._cache[key] = got
        return got


class _Problem:
    """The capped searches of one scene and field, sharing part shapes and fixed-robot unions."""

    def __init__(self, scene: Scene, f: FloatArray, shapes: tuple[_PartShapes, _PartShapes] | None = None, fixed: int | None = None) -> None:
        self.scene = scene
        #: robots whose union per slice is cached in the shared shapes (all of them unless shared by a map)
        self.fixed = len(scene.robots) if fixed is None else fixed
        self.f = f
        self.g = float(np.hypot(*f))
        self.u = f / self.g
        self.t0 = scene.start[:2]
        self.s0 = float(self.u @ self.t0)  # "downness" of the start: U = −g s
        self.shapes = shapes if shapes is not None else (_PartShapes(scene), _PartShapes(scene))
        self.counter = [0]
        x0, y0, x1, y1 = scene.box
        pad = 0.5 * (x1 - x0 + y1 - y0)
        self.big = shapely.box(x0 - pad, y0 - pad, x1 + pad, y1 + pad)
        self.centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
        self.reach = 2.0 * (x1 - x0 + y1 - y0)
        self._moves: dict[tuple[float, float], FloatArray] = {}

    def cap(self, e: float) -> BaseGeometry:
        """The translations with ``U > U(q₀) + e``: ``u · t < s₀ − e / g`` (clipped to a box around the scene's)."""
        s = self.s0 - e / self.g
        u = self.u
        w = np.array([-u[1], u[0]])
        base = self.centre + u * (s - float(u @ self.centre))  # on the cap's line, beside the scene
        L = self.reach
        quad = shapely.Polygon([base + w * L, base - w * L, base - w * L - u * L, base + w * L - u * L])
        return self.big.intersection(quad)

    def graph(self, mode: str, thetas: FloatArray, e: float) -> _CappedGraph:
        sh = self.shapes[0] if mode == "over" else self.shapes[1]
        return _CappedGraph(self.scene, mode, thetas, None, _shapes=sh, counter=self.counter, fixed=self.fixed, cap=self.cap(e))  # type: ignore[arg-type]

    def over_caged(self, thetas: FloatArray, e: float) -> tuple[bool, list[Node], dict[Node, Node | None], _CappedGraph]:
        """Is the start's component of the capped over-approximation bounded? (and the leak hits)."""
        g = self.graph("over", thetas, e)
        starts = [(i, c) for i in (0, g.m - 1) if (c := g.locate(i, self.t0)) is not None]
        if not starts:  # the start is on the cap's boundary only for e ≤ 0
            return False, [], {}, g
        parent, hits = g.search(starts, max_hits=MAX_LEAKS)
        return not hits, hits, parent, g

    def moves(self, g: _CappedGraph, e: float) -> list[tuple[int, int, FloatArray]]:
        """Contact-leaving first moves into the capped under-approximation ``g`` at level ``e``.

        The verifier's moves of the uncapped slice are computed once per slice and reused
        while they stay below the cap; otherwise they are searched again in ``g``.
        """
        out: list[tuple[int, int, FloatArray]] = []
        for i in (0, g.m - 1):
            key = g.interval(i)
            got = self._moves.get(key)
            if got is None:
                free = SliceGraph(self.scene, "under", np.array(key), _shapes=self.shapes[1], counter=self.counter, fixed=self.fixed)
                mv = _start_moves(self.scene, free)
                got = mv[0][2] if mv else np.array([np.nan, np.nan])
                self._moves[key] = got
            if np.all(np.isfinite(got)) and self.level(got) <= e and (j := g.locate(i, got)) is not None:
                out.append((i, j, got))
        if not out:  # the stored moves rise above the cap (or there were none): search under it
            out = _start_moves(self.scene, g)
        return out

    def under_reach(self, thetas: FloatArray, e: float) -> tuple[Any, set[int]]:
        """Search the capped under-approximation; returns (graph, moves, chain) or None, and the slices reached."""
        g = self.graph("under", thetas, e)
        moves = self.moves(g, e)
        if not moves:
            return None, {0, g.m - 1}
        parent, hits = g.search([(i, j) for i, j, _ in moves])
        seen = {n[0] for n in parent}
        if not hits:
            return None, seen
        chain = [hits[0]]
        while parent[chain[-1]] is not None:
            chain.append(parent[chain[-1]])  # type: ignore[arg-type]
        chain.reverse()
        return (g, moves, chain), seen

    def path(self, found: Any) -> FloatArray | None:
        """The poses of a search result of :meth:`under_reach` (None if a cell was pinched)."""
        g, moves, chain = found
        first = next(p for i, j, p in moves if (i, j) == chain[0])
        try:
            return _poses(self.scene, g, chain, first)
        except RuntimeError:
            return None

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
    radius: float = 0.0,
    *,
    field: ArrayLike = (0.0, -1.0),
    obstacles: Sequence[Any] = (),
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
) -> EscapeEnergy:
    """Bound the energy the part needs to escape ``robots`` (and ``obstacles``) under ``field``.

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
        The part (any simple polygon) at its start pose.
    robots : (k, 2) float, k ≥ 1
        Disc centres.
    radius : float
        Disc radius ``r ≥ 0``.
    field : (2,) float
        Constant acceleration on the part's centroid (unit mass), e.g. ``(0, −g)``.
    obstacles : sequence of polygons
        Fixed obstacles.
    tolerance : float in (0, 1)
        Target ``upper − lower`` as a fraction of ``g · D`` (and the verifier's spatial tolerance).
    budget : int
        Largest number of slice evaluations.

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
    tol, budget = _check_tolerance(tolerance, budget)
    f = _check_field(field)
    scene = Scene.build(polygon, robots, radius, obstacles)
    return _energy(scene, f, tol, budget)


def _energy(
    scene: Scene,
    f: FloatArray,
    tol: float,
    budget: int,
    shapes: tuple[_PartShapes, _PartShapes] | None = None,
    fixed: int | None = None,
) -> EscapeEnergy:
    """The bisection / refinement loop (see the module docstring); ``shapes`` and ``fixed`` share
    part shapes and the first ``fixed`` robots' unions between problems on one part (maps)."""
    D = scene.D
    fro = f.copy()
    fro.setflags(write=False)
    if shapes is None:
        shapes = (_PartShapes(scene), _PartShapes(scene))
        fixed = len(scene.robots)
    v = _verify(scene, tol, budget, None, shapes, fixed=fixed or 0)
    g = float(np.hypot(*f))
    scale = g * D
    if v.status == CageStatus.CAPTURED:
        return EscapeEnergy(EnergyStatus.INFINITE, math.inf, math.inf, None, None, fro, scale, tol, v.slices, v.evaluations, v)
    if g == 0.0:
        if v.status == CageStatus.ESCAPES:
            assert v.path is not None
            return EscapeEnergy(EnergyStatus.BOUNDED, 0.0, 0.0, v.path, v.path[0].copy(), fro, 0.0, tol, v.slices, v.evaluations, v)
        return EscapeEnergy(EnergyStatus.GAP, 0.0, math.inf, None, None, fro, 0.0, tol, v.slices, v.evaluations, v)
    pb = _Problem(scene, f, shapes, fixed)
    pb.counter[0] = v.evaluations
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
    eps0 = BISECT_FRACTION * tol * scale
    target = tol * scale
    while True:
        lo, leak_hits, leak_parent = _lower_level(pb, thetas, lo, hi, top, eps0)
        found, seen = _upper_level(pb, thetas, lo, hi, top, eps0, target)
        if found is not None:
            p = pb.path(found)
            if p is not None:
                en, k = pb.energy(p)
                if en < hi:
                    hi, path, saddle = en, p, p[k].copy()
        if hi - lo <= target:
            status = EnergyStatus.BOUNDED
            break
        refined = None if pb.counter[0] >= budget else _refined(thetas, leak_hits, leak_parent, seen, scene, tol)
        if refined is None:
            status = EnergyStatus.GAP
            break
        thetas = refined
    if path is not None:
        path = np.asarray(path, dtype=float)
        path.setflags(write=False)
    if saddle is not None:
        saddle.setflags(write=False)
    return EscapeEnergy(status, lo, hi, path, saddle, fro, scale, tol, len(thetas) - 1, pb.counter[0], v)


def _lower_level(
    pb: _Problem, thetas: FloatArray, lo: float, hi: float, top: float, eps: float
) -> tuple[float, list[Node], dict[Node, Node | None]]:
    """Bisect for the largest level at which the capped over-approximation is captured.

    Returns the new ``lower`` and the leak (hits and BFS parents) of the lowest level found
    leaking, which the refinement follows.
    """
    a, b = lo, min(hi, top)
    leak_hits: list[Node] = []
    leak_parent: dict[Node, Node | None] = {}
    while b - a > eps:
        mid = 0.5 * (a + b)
        caged, hits, parent, _ = pb.over_caged(thetas, mid)
        if caged:
            a = mid
        else:
            b = mid
            leak_hits, leak_parent = hits, parent
    lo = max(lo, a)
    if not leak_hits and not math.isinf(hi):
        _, leak_hits, leak_parent, _ = pb.over_caged(thetas, min(b, hi))
    return lo, leak_hits, leak_parent


def _upper_level(
    pb: _Problem, thetas: FloatArray, lo: float, hi: float, top: float, eps: float, target: float
) -> tuple[Any, set[int]]:
    """Bisect for the lowest level at which the capped under-approximation has an escape path.

    Probes just above ``lower`` first (the bounds are usually that close). Returns the escape
    found (or None) and the slices where the under-approximation got stuck.
    """
    seen: set[int] = set()
    found: Any = None
    a, b = lo, min(hi, top)
    if math.isinf(hi):  # no path yet: is there one below the top level at all?
        found, s = pb.under_reach(thetas, top)
        seen |= s
        if found is None:
            a = b
    probe = lo + 0.9 * target
    while b - a > eps:
        mid = probe if a < probe < b else 0.5 * (a + b)
        probe = -1.0
        hit, s = pb.under_reach(thetas, mid)
        if hit is not None:
            found, b = hit, mid
        else:
            seen |= s
            a = mid
    return found, seen


def _refined(
    thetas: FloatArray, leak_hits: list[Node], leak_parent: dict[Node, Node | None], seen: set[int], scene: Scene, tol: float
) -> FloatArray | None:
    """The partition with the widest slices of the leak path halved (or, when none is left to
    split, those next to where the under-approximation got stuck); None when nothing can be split."""
    m = len(thetas) - 1
    leak: set[int] = set()
    for hit in leak_hits:
        node: Node | None = hit
        while node is not None:
            leak.add(node[0])
            node = leak_parent.get(node)
    width = np.diff(thetas)
    min_width = 2.0 * math.asin(min(1.0, 0.125 * tol * scene.D / (scene.rho + scene.radius)))
    cand = {i for i in leak if width[i] > min_width}
    if not cand:
        near = {(i + d) % m for i in seen for d in (-1, 0, 1)}
        cand = {i for i in near if width[i] > min_width}
    if not cand:
        return None
    top_w = max(width[i] for i in cand)
    split = {i for i in cand if width[i] >= 0.5 * top_w}
    new = [float(thetas[0])]
    for i in range(m):
        if i in split:
            new.append(0.5 * (float(thetas[i]) + float(thetas[i + 1])))
        new.append(float(thetas[i + 1]))
    return np.array(new)
