"""``escape_clearance``: how wide is the widest escape? Certified bounds from both sides.

Definition
----------
The *clearance* of a path of the part is the least distance, along it, between the part and
the robot discs and obstacles. The **escape clearance** ``ε*`` of a placement is the largest
clearance of any escape path (from the start pose to infinity). Equivalently, ``ε*`` is the
largest ``ε`` for which the part still escapes when every robot's radius grows by ``ε`` and
every obstacle is buffered by ``ε``. Every path contains the start, so ``ε*`` is at most the
start's own clearance ``d₀``; a caged placement has no escape path at all (``ε* = −∞``, the
supremum of an empty set: it ranks below every partial cage).

Bounds
------
* ``lower`` comes with :attr:`EscapeClearance.path`, an escape path whose clearance is
  checked here independently of the verifier (:func:`path_clearance`): exact shapely
  distances at its poses and, between two poses ``a, b`` where no part point moves more than
  ``L``, the bound ``(f(a) + f(b) − L) / 2`` on the least clearance (the clearance is
  ``L``-Lipschitz along the straight interpolation), the segments halved until that bound is
  within a small fraction of the target gap of the sampled minimum. Beyond the path's last pose
  (convex hulls disjoint) the part translates away along the hulls' separation direction, where
  the clearance never falls below the hull distance less the radius (the path is extended when
  that is smaller).
* ``upper`` comes either with a capture proof (:attr:`EscapeClearance.proof`) of
  :func:`analytic.verify_cage` at radius ``radius + upper`` with every obstacle replaced by an
  inscribed polygonisation of its ``upper``-buffer (:attr:`EscapeClearance.proof_obstacles`, a
  subset of the exact buffer, so capture holds for the exact one too), which
  :func:`analytic.check_proof` accepts — or, when the start is the narrowest point, with the
  start clearance ``d₀`` itself (``upper_by == "start"``, an exact distance).

The search
----------
0. **Cheap certified escapes first** (no verifier run): straight translations
   (:func:`straight_escapes`: the start translated in ``RES.clearance_rays`` directions, and along
   the separating direction when the part's hull is apart from the hull of the robot centres and
   obstacles, where every distance only grows, so that translation's clearance is ``d₀`` itself),
   then, without obstacles, two-leg translations (:func:`bent_escapes`) and a turn in place
   followed by a translation (:func:`turned_escapes`), each scored by its exact robot clearance
   (a translation's robot clearance is a segment-to-polygon distance in the part's frame); the best
   are certified like any path. Unsigned distances cannot tell touching a robot from crossing it, so
   a path that is not the verifier's own counts only with a certified clearance ``> 0`` (the robot
   discs stay strictly apart along the whole motion). If none is certified, the best straight
   translation is widened briefly (``RES.widen_screen`` moves, ``RES.clearance_prewiden`` of them).
   When a certified escape is within the target of ``d₀`` (or ``d₀ ≤`` target) the bounds are closed
   (``runs == 0``). Once any escape is certified the verdict is not needed (clearance ≥ 0: not
   caged): the widening below starts from that path, and :attr:`EscapeClearance.verdict` is
   computed on first access. A caller that has the verdict already passes it (``verdict=``, or a
   function giving it, called only if the search needs it).
1. **Widest path first** (:func:`widest_paths`): the certified path above, else the verifier's escape path at ``radius``, and
   :data:`RES.widen_rays <analytic.tolerance.Resolution>` straight translations of the start are
   widened by a local maximin optimisation (:func:`widen_path`: the narrowest pose is moved
   across the path where every nearly-active distance grows, the robots' distances signed so a
   colliding ray is pushed out); each result counts only through the independent check above.
   A candidate sampled within half the target of ``d₀`` ends the widening.
2. **One capture-only run** (:func:`analytic.cage.capture_only.prove_capture`, the verifier's
   over-approximation without its under-approximation's searches) at ``lower + PROBE · target``:
   a proof there closes the gap, usually with no further run. It starts from the coarsest dyadic
   partition whose slice gap is within ``RES.clearance_slices`` times the probe's margin over
   ``lower`` (:func:`analytic.cage.capture_only.dyadic_thetas`), usually one search with no refinement.
3. Otherwise the bisection below, as before.

The bisection runs over ``ε`` between the two, each step one :func:`analytic.verify_cage` run at
``radius + ε``: every other step probes just above ``lower`` (a capture there closes the gap at
once), the others bisect. An escape's certified path clearance (usually above the ``ε`` tried)
raises ``lower`` at once. An ``undecided`` run proves nothing: the search bisects the intervals
around it; when every remaining interval is below half the target the result is ``undecided``
with the bounds proved so far.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray

from ..errors import GeometryError, InputShapeError
from ..polygon import Polygon
from ..tolerance import FLOOR, RES, TOL
from .capture_only import prove_capture
from .part import Part
from .proof import check_proof
from .scene import Scene
from .verify import CageProof, CageStatus, CageVerdict, check_tolerance, verify_cage

__all__ = ["ClearanceStatus", "EscapeClearance", "PathClearance", "escape_clearance", "path_clearance", "grown_obstacles"]

FloatArray = NDArray[np.float64]

#: Default target gap ``upper − lower`` as a fraction of D.
DEFAULT_TOLERANCE = 0.005
#: Default slice-evaluation budget of each verifier run: runs close to the escape clearance refine
#: the most; a run that cannot decide within it is left undecided (the search tries elsewhere).
DEFAULT_BUDGET = 3000
#: A probe just above the certified lower bound, at ``lower + PROBE · target gap``.
PROBE = 0.85


class ClearanceStatus(str, enum.Enum):
    """Outcome of :func:`escape_clearance`.

    * ``caged``: the placement is caged (capture proof at ``radius``); no escape path exists.
    * ``escapes``: an escape path of clearance ``lower`` is known and ``upper − lower ≤ tolerance · D``.
    * ``narrow``: no escape path was proved, but every escape, if there is one, has clearance at
      most ``upper ≤ tolerance · D`` (the part is caged or escapes only by squeezing through contact):
      its escape clearance is 0 within the tolerance.
    * ``undecided``: the verifier could not decide close enough to ``ε*``; the bounds are what was proved.
    """

    CAGED = "caged"
    ESCAPES = "escapes"
    NARROW = "narrow"
    UNDECIDED = "undecided"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, eq=False)
class PathClearance:
    """Result of :func:`path_clearance`: a certified lower bound on one path's clearance.

    Attributes
    ----------
    value : float
        Lower bound (length unit) on the least distance between the part and every robot disc
        and obstacle along the straight interpolations of :attr:`poses` and, when ``tail``, beyond
        the last pose (translating away along the hulls' separation). Negative: the check could
        not exclude contact or overlap.
    poses : (p, 3) float
        The path checked (the input, extended by a translation when ``tail`` needed it).
    bottleneck : (3,) float
        The sampled pose of least clearance (the path's poses and the check's halving points).
    blocker : str
        What is nearest there: ``"robot i"`` or ``"obstacle j"``.
    sampled : float
        The least clearance at a sampled pose (``value ≤ sampled``).
    escaped : bool
        The last pose's convex hull is disjoint from the hull of the robot discs and obstacles.
    samples : int
        Poses at which distances were computed.
    """

    value: float
    poses: FloatArray
    bottleneck: FloatArray
    blocker: str
    sampled: float
    escaped: bool
    samples: int


@dataclass(frozen=True, eq=False)
class EscapeClearance:
    """Result of :func:`escape_clearance` (lengths in the scene's unit).

    Attributes
    ----------
    status : ClearanceStatus
    lower : float
        The escape clearance is at least this: :attr:`path` is an escape path of clearance
        ``≥ lower`` (``−∞`` when no escape path was proved).
    upper : float
        The escape clearance is at most this (``−∞`` when caged; see :attr:`upper_by`).
    path : (p, 3) float or None
        Poses ``(x, y, θ)`` of the centroid from the start to an escape pose (convex hulls
        disjoint), straight interpolation between consecutive poses; clearance ``≥ lower``.
    bottleneck : (3,) float or None
        The pose of :attr:`path` where its clearance is least (the narrow passage).
    blocker : str
        What is nearest at :attr:`bottleneck` (``"robot i"``, ``"obstacle j"``), or ``""``.
    proof : CageProof or None
        ``upper_by == "proof"``: capture proof at radius :attr:`proof_radius` with obstacles
        :attr:`proof_obstacles`; ``caged``: the proof at ``radius``.
    proof_radius : float
    proof_obstacles : tuple of (m, 2) float
        Re-check with ``check_proof(polygon, robots, proof_radius, proof, obstacles=proof_obstacles)``.
    upper_by : str
        ``"proof"``, ``"start"`` (``upper`` is the start clearance: every path starts there) or
        ``"caged"``.
    start_clearance : float
        ``d₀``: the least distance between the part at the start and the robot discs and obstacles.
    D : float
        The part's diameter (unit of :attr:`tolerance`).
    tolerance : float
        Target ``upper − lower`` as a fraction of D.
    runs : int
        :func:`analytic.verify_cage` runs made.
    evaluations : int
        Slice evaluations of all runs.
    verdict : CageVerdict
        The verifier's verdict at ``radius`` (the placement as given). When a straight
        translation closed the bounds before any verifier run (``runs == 0``), it is computed on
        first access.
    """

    status: ClearanceStatus
    lower: float
    upper: float
    path: FloatArray | None
    bottleneck: FloatArray | None
    blocker: str
    proof: CageProof | None
    proof_radius: float
    proof_obstacles: tuple[FloatArray, ...]
    upper_by: str
    start_clearance: float
    D: float
    tolerance: float
    runs: int
    evaluations: int
    _verdict: "CageVerdict | _LazyVerdict" = field(repr=False)

    @property
    def verdict(self) -> CageVerdict:
        """The verifier's verdict at ``radius`` (see the class docstring)."""
        v = self._verdict
        if not isinstance(v, CageVerdict):
            v = v()
            object.__setattr__(self, "_verdict", v)
        return v

    @property
    def gap(self) -> float:
        """``upper − lower`` (0 when caged, ``∞`` when no escape was proved)."""
        if self.status == ClearanceStatus.CAGED:
            return 0.0
        return self.upper - self.lower if math.isfinite(self.lower) else math.inf

    @property
    def relative_gap(self) -> float:
        """:attr:`gap` / D."""
        return self.gap / self.D

    @property
    def value(self) -> float:
        """The escape clearance to rank by: ``−∞`` caged, 0 narrow, ``lower`` otherwise (a proved lower bound)."""
        if self.status == ClearanceStatus.CAGED:
            return -math.inf
        if self.status == ClearanceStatus.NARROW:
            return 0.0
        return self.lower

    def explain(self) -> str:
        """One sentence describing the result."""
        D = self.D
        if self.status == ClearanceStatus.CAGED:
            return "caged: no escape path exists (capture proof at the given radius)"
        up = f"{self.upper:.6g} ({self.upper / D:.3%} of D, by {'capture proof' if self.upper_by == 'proof' else 'start clearance'})"
        if self.status == ClearanceStatus.NARROW:
            return f"narrow: no escape with clearance above {up}; the part is caged or escapes only through contact"
        lo = f"{self.lower:.6g} ({self.lower / D:.3%} of D)" if math.isfinite(self.lower) else "none proved"
        msg = f"{self.status.value}: escape clearance in [{lo}, {up}]"
        if self.bottleneck is not None:
            x, y, th = self.bottleneck.tolist()
            msg += f"; narrowest at ({x:.4g}, {y:.4g}, {th:.4g} rad) next to {self.blocker}"
        return msg


@dataclass(frozen=True, eq=False)
class _LazyVerdict:
    """The verifier run of a placement, made when called (picklable: a Part pickles to its polygon and radius)."""

    polygon: Any
    robots: FloatArray
    radius: float
    obstacles: tuple[FloatArray, ...]
    tolerance: float
    budget: int

    def __call__(self) -> CageVerdict:
        return verify_cage(self.polygon, self.robots, self.radius, obstacles=self.obstacles, tolerance=self.tolerance, budget=self.budget)


# ------------------------------------------------------------------------------ obstacles
def _quad_segs(radius: float, error: float) -> int:
    """GEOS segments per quarter circle keeping a chord's sagitta within ``error`` (a chord may subtend 1.5 steps)."""
    if radius <= error:
        return 1
    step = 2.0 * math.acos(1.0 - error / radius) / 1.5
    return int(min(1 << 10, max(1, math.ceil((math.pi / 2) / step))))


def grown_obstacles(obstacles: Sequence[Any], amount: float, error: float) -> tuple[FloatArray, ...]:
    """Simple polygons whose union lies inside ``∪ O ⊕ disc(amount)`` and within ``error`` of it.

    GEOS's buffer places its chord vertices on the arcs, so it lies inside the exact buffer.
    When a buffer closes a hole (a notch of the obstacle narrower than ``2 · amount``), it is
    replaced by the obstacle and the (inscribed) buffers of its edges, each a simple convex
    polygon, whose union is the same set. ``amount = 0`` returns the obstacles.

    Parameters
    ----------
    obstacles : sequence of polygons or (m, 2) arrays
    amount, error : float
        Buffer radius and largest distance from the exact buffer (length unit).

    Returns
    -------
    tuple of (m, 2) float
    """
    out: list[FloatArray] = []
    for o in obstacles:
        V = (o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices
        if amount <= 0:
            out.append(np.array(V, dtype=float))
            continue
        q = _quad_segs(amount, error)
        g = shapely.Polygon(V).buffer(amount, quad_segs=q, join_style="round")
        if isinstance(g, shapely.Polygon) and not g.interiors:
            out.append(np.asarray(g.exterior.coords, dtype=float)[:-1])
            continue
        out.append(np.array(V, dtype=float))
        for a, b in zip(V, np.roll(V, -1, axis=0)):
            cap = shapely.LineString([a, b]).buffer(amount, quad_segs=q)
            out.append(np.asarray(cap.exterior.coords, dtype=float)[:-1])
    return tuple(out)


# ------------------------------------------------------------------------------ path check
class _Clearances:
    """Exact clearances of the part at poses: distances to the robot discs and obstacles."""

    def __init__(self, polygon: Polygon, robots: FloatArray, radius: float, obstacles: Sequence[FloatArray]) -> None:
        self.local = np.asarray(polygon.vertices - polygon.centroid, dtype=float)
        self.part0 = shapely.Polygon(self.local)
        self.ring = self.part0.exterior
        shapely.prepare(self.part0)
        self.t0 = np.asarray(polygon.centroid, dtype=float)
        self.rho = float(np.max(np.hypot(self.local[:, 0], self.local[:, 1])))
        self.robots = robots
        self.radius = radius
        self.points = shapely.points(robots)
        self.obstacles = [shapely.Polygon(o) for o in obstacles]
        self.names = [f"robot {i}" for i in range(len(robots))] + [f"obstacle {j}" for j in range(len(obstacles))]
        self.samples = 0
        self._others_hull: Any = None

    def parts(self, poses: FloatArray) -> NDArray[Any]:
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        L = self.local
        x = c * L[None, :, 0] - s * L[None, :, 1] + poses[:, 0:1]
        y = s * L[None, :, 0] + c * L[None, :, 1] + poses[:, 1:2]
        return shapely.polygons(np.stack([x, y], axis=2))  # type: ignore[no-any-return]

    def at(self, poses: FloatArray) -> tuple[FloatArray, NDArray[np.int64], FloatArray]:
        """(p,) least clearance at each pose, (p,) index into :attr:`names` of what attains it,
        and the (p, k + m) clearances to every robot disc and obstacle."""
        self.samples += len(poses)
        parts = self.parts(poses)
        cols = [np.asarray(shapely.distance(parts[:, None], self.points[None, :]), dtype=float) - self.radius]
        if self.obstacles:
            cols.append(np.asarray(shapely.distance(parts[:, None], np.array(self.obstacles, dtype=object)[None, :]), dtype=float))
        d = np.hstack(cols)
        who = np.argmin(d, axis=1)
        return d[np.arange(len(d)), who], who, d

    def segment_bounds(self, poses: FloatArray, full: FloatArray) -> FloatArray:
        """(p − 1,) lower bounds on the least clearance along each straight interpolation.

        Robots: in the part's frame a robot centre ``q(s) = R(−θ(s)) (p − t(s))`` follows a
        curve with ``|q''| ≤ Δθ² U + 2 |Δθ| |Δt|`` (``U`` bounding ``|p − t|`` on the segment),
        so it stays within ``|q''| / 8`` of the chord between its end points; the distance from
        that chord to the part, less this and the radius, bounds the clearance (exact for a pure
        translation). Obstacles: the clearance is ``L``-Lipschitz (``L`` the largest motion of a
        part point), so it is at least ``(f(a) + f(b) − L) / 2``. Each term also takes that
        Lipschitz bound when larger.
        """
        d = np.diff(poses, axis=0)
        dt = np.hypot(d[:, 0], d[:, 1])
        dth = np.abs(d[:, 2])
        L = dt + self.rho * dth
        lip = 0.5 * (full[:-1] + full[1:] - L[:, None])
        k = len(self.robots)
        u = self.robots[None, :, :] - poses[:, None, :2]  # (p, k, 2)
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        q = np.stack([c * u[..., 0] + s * u[..., 1], -s * u[..., 0] + c * u[..., 1]], axis=-1)  # R(−θ) u
        chords = shapely.linestrings(np.stack([q[:-1], q[1:]], axis=2).reshape(-1, 2, 2)).reshape(-1, k)
        nu = np.hypot(u[..., 0], u[..., 1])
        U = np.minimum(nu[:-1], nu[1:]) + dt[:, None]
        dev = (dth[:, None] ** 2 * U + 2.0 * dth[:, None] * dt[:, None]) / 8.0
        rob = np.asarray(shapely.distance(chords, self.part0), dtype=float) - dev - self.radius
        out = lip.copy()
        out[:, :k] = np.maximum(lip[:, :k], rob)
        return np.min(out, axis=1)  # type: ignore[no-any-return]

    def hull_gap(self, pose: FloatArray) -> tuple[float, FloatArray]:
        """Distance between the part's hull at ``pose`` and the hull of the robot discs and obstacles
        (a lower bound: centres' hull less the radius), and the unit direction separating them."""
        c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
        L = self.local
        placed = np.c_[c * L[:, 0] - s * L[:, 1] + pose[0], s * L[:, 0] + c * L[:, 1] + pose[1]]
        ph = shapely.convex_hull(shapely.multipoints(placed))
        if self._others_hull is None:
            pts = np.vstack([self.robots] + [np.asarray(o.exterior.coords) for o in self.obstacles])
            self._others_hull = shapely.convex_hull(shapely.multipoints(pts))
        oh = self._others_hull
        d = float(shapely.distance(ph, oh))
        if d <= 0:
            return -self.radius, np.zeros(2)
        a, b = shapely.ops.nearest_points(oh, ph)
        u = np.array([b.x - a.x, b.y - a.y])
        return d - self.radius, u / float(np.hypot(*u))


def path_clearance(
    polygon: Any,
    robots: ArrayLike,
    radius: float,
    path: ArrayLike,
    *,
    obstacles: Sequence[Any] = (),
    resolution: float | None = None,
    tail: bool = True,
) -> PathClearance:
    """Certified lower bound on the clearance of a path of poses (independent of the verifier).

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
        The part at its start placement (poses are of its area centroid, as in :func:`analytic.verify_cage`).
    robots : (k, 2) float
        Disc centres.
    radius : float
        Disc radius.
    path : (p, 3) float
        Poses ``(x, y, θ)``; the motion between consecutive poses is their straight interpolation.
    obstacles : sequence of polygons
    resolution : float, optional
        Segments are halved until each segment's bound is within ``resolution`` (length unit) of the
        least sampled clearance (default ``RES.clearance_check · DEFAULT_TOLERANCE · D``).
    tail : bool
        Also bound the clearance beyond the last pose (the part translating away along the
        separation of the convex hulls), extending the path by such a translation when the hull
        gap there is below the path's clearance.

    Returns
    -------
    PathClearance
    """
    P = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
    R = np.asarray(robots, dtype=float).reshape(-1, 2)
    obs = tuple((o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices for o in obstacles)
    poses = np.array(path, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) == 0 or not np.all(np.isfinite(poses)):
        raise InputShapeError(f"path should be a non-empty (p, 3) array of finite poses, got shape {poses.shape}", expected="(p, 3)", got=list(poses.shape))
    D = P.diameter
    res = RES.clearance_check * DEFAULT_TOLERANCE * D if resolution is None else float(resolution)
    C = _Clearances(P, R, float(radius), obs)
    return _path_certificate(C, poses, res, D, tail=tail)


def _certify(C: _Clearances, poses: FloatArray, res: float) -> tuple[float, FloatArray, FloatArray, int, float]:
    """Bound on the least clearance over the path's straight interpolations; segments halved near the minimum.

    Returns the bound, the poses (the input: halving only adds check points), the sampled pose of
    least clearance (among the check points too), the index of what is nearest there, and that clearance.
    """
    _, _, full = C.at(poses)
    pts, fm, bm = poses, full, C.segment_bounds(poses, full)
    for _ in range(RES.clearance_halvings):
        if len(pts) < 2:
            break
        bad = np.flatnonzero(bm < float(np.min(fm)) - res)
        if not len(bad):
            break
        mids = 0.5 * (pts[bad] + pts[bad + 1])
        _, _, fmid = C.at(mids)
        pts = np.insert(pts, bad + 1, mids, axis=0)
        fm = np.insert(fm, bad + 1, fmid, axis=0)
        bm = C.segment_bounds(pts, fm)
    value = float(np.min(bm)) if len(pts) > 1 else float(np.min(fm))
    i, j = np.unravel_index(int(np.argmin(fm)), fm.shape)
    least = float(fm[i, j])
    return min(value, least), poses, pts[i].copy(), int(j), least


# ------------------------------------------------------------------------------ path widening
def _resample(C: _Clearances, poses: FloatArray, step: float) -> FloatArray:
    """``poses`` with straight-interpolated poses inserted so no part point moves more than ``step`` between two."""
    d = np.diff(poses, axis=0)
    if not len(d):
        return np.array(poses[:1], dtype=float)
    L = np.hypot(d[:, 0], d[:, 1]) + C.rho * np.abs(d[:, 2])
    n = np.maximum(1, np.ceil(L / step)).astype(int)
    seg = np.repeat(np.arange(len(d)), n)  # the segment of each new pose
    i = np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n) + 1  # 1 … n within its segment
    frac = i / n[seg]
    return np.vstack([poses[:1], poses[:-1][seg] + d[seg] * frac[:, None]])


def _signed(C: _Clearances, poses: FloatArray) -> FloatArray:
    """(p, k + m) clearances at ``poses`` with the robots' **signed** (negative: the centre inside the
    part, less the radius): a widening objective that also pushes a colliding path out. Obstacles unsigned."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    u = C.robots[None, :, :] - poses[:, None, :2]
    q = np.stack([c * u[..., 0] + s * u[..., 1], -s * u[..., 0] + c * u[..., 1]], axis=-1).reshape(-1, 2)
    d = np.asarray(shapely.distance(C.ring, shapely.points(q)), dtype=float)
    d = np.where(shapely.contains_xy(C.part0, q[:, 0], q[:, 1]), -d, d).reshape(len(poses), -1) - C.radius
    if C.obstacles:
        parts = C.parts(poses)
        d = np.hstack([d, np.asarray(shapely.distance(parts[:, None], np.array(C.obstacles, dtype=object)[None, :]), dtype=float)])
    C.samples += len(poses)
    out: FloatArray = d
    return out


def widen_path(C: _Clearances, path: FloatArray, D: float, target: float, moves: int | None = None, goal: float = math.inf) -> FloatArray:
    """A path with the same ends whose least sampled clearance is locally as large as it gets.

    A local maximin (widest-path) optimisation, a heuristic whose output is certified afterwards
    like any other path: the path is resampled at ``RES.widen_step · D``; repeatedly the pose of
    least clearance (not an end; robots' distances signed, so a colliding path is pushed out) is
    moved, with a cosine bump over its neighbours, in the direction across the path (in
    ``(x, y, ρθ)``) that raises every nearly-active distance most to first order (finite
    differences); a move is kept when the least clearance over the moved poses rises, the step
    grows after a success (up to ``RES.widen_max · D``) and halves after a failure. It stops when the step is below
    ``RES.widen_min · target`` or after ``moves`` (default ``RES.widen_moves``) tries, or once the
    least sampled clearance is at least ``goal`` (nothing wider is needed).

    Parameters
    ----------
    C : _Clearances
    path : (p, 3) float
        An escape path (its first and last pose are kept).
    D, target : float
        The part's diameter and the target gap (length unit).
    moves : int, optional
    goal : float, optional
        Stop once every sampled clearance is at least this (length unit).

    Returns
    -------
    (q, 3) float
    """
    h = RES.widen_step * D
    Q = _resample(C, np.asarray(path, dtype=float), h)
    if len(Q) < 3:
        return Q
    full = _signed(C, Q)
    f = full.min(axis=1)
    scale = np.array([1.0, 1.0, 1.0 / max(C.rho, FLOOR)])  # scaled coordinates (x, y, ρθ) → pose
    eta = RES.widen_gradient * D
    step = RES.widen_start * D
    smin = RES.widen_min * target
    smax = RES.widen_max * D
    dirs = np.linspace(0.0, 2 * math.pi, RES.widen_directions, endpoint=False)
    for _ in range(RES.widen_moves if moves is None else moves):
        if step < smin:
            break
        b = 1 + int(np.argmin(f[1:-1]))
        if f[0] <= f[b]:  # the start itself is the narrowest point: nothing to widen
            break
        if min(f[b], f[0], f[-1]) >= goal:  # wide enough for the caller
            break
        act = np.flatnonzero(full[b] <= f[b] + 2.0 * step)
        q = Q[b]
        probes = q[None, :] + np.vstack([np.eye(3), -np.eye(3)]) * (eta * scale)[None, :]
        fp = _signed(C, probes)
        G = (fp[:3, act] - fp[3:, act]).T / (2.0 * eta)  # (a, 3) gradients in scaled coordinates
        tau = (Q[b + 1] - Q[b - 1]) / scale
        tau /= max(float(np.linalg.norm(tau)), FLOOR)
        u = np.cross(tau, [0.0, 0.0, 1.0] if abs(tau[2]) < 0.9 else [1.0, 0.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(tau, u)
        W = np.cos(dirs)[:, None] * u[None, :] + np.sin(dirs)[:, None] * v[None, :]  # (m, 3) unit directions across
        # linear model of the active distances: d_j + step (g_j · w); take the direction raising the least most
        gain = (full[b, act][None, :] + step * (W @ G.T)).min(axis=1)
        w = W[int(np.argmax(gain))]
        half = max(2, int(math.ceil(3.0 * step / h)))
        lo, hi = max(1, b - half), min(len(Q) - 1, b + half + 1)
        idx = np.arange(lo, hi)
        bump = 0.5 * (1.0 + np.cos(math.pi * (idx - b) / (half + 1)))
        Qn = Q.copy()
        Qn[idx] += (step * bump)[:, None] * (w * scale)[None, :]
        fulln = _signed(C, Qn[idx])
        if float(np.min(fulln)) > float(np.min(f[idx])):
            Q, full = Qn, full.copy()
            full[idx] = fulln
            step = min(1.5 * step, smax)
            # only the moved window's steps changed: resample it alone (poses lo − 1 and hi kept)
            win = Q[lo - 1 : hi + 1]
            d = np.diff(win, axis=0)
            if float(np.max(np.hypot(d[:, 0], d[:, 1]) + C.rho * np.abs(d[:, 2]))) > 2.0 * h:
                mid = _resample(C, win, h)[1:-1]
                Q = np.vstack([Q[:lo], mid, Q[hi:]])
                full = np.vstack([full[:lo], _signed(C, mid), full[hi:]])
            f = full.min(axis=1)
        else:
            step *= 0.5
    return Q


def widened_path(
    polygon: Polygon, robots: FloatArray, radius: float, path: ArrayLike, *, obstacles: Sequence[FloatArray] = (), target: float, moves: int | None = None
) -> FloatArray:
    """:func:`widen_path` on a scene given by its parts (a heuristic: certify the result with :func:`path_clearance`).

    Parameters
    ----------
    polygon : Polygon
    robots : (k, 2) float
    radius : float
    path : (p, 3) float
    obstacles : sequence of (m, 2) float
    target : float
        The target gap (length unit).
    moves : int, optional

    Returns
    -------
    (q, 3) float
    """
    C = _Clearances(polygon, np.asarray(robots, dtype=float).reshape(-1, 2), float(radius), tuple(obstacles))
    return widen_path(C, np.asarray(path, dtype=float), polygon.diameter, target, moves)


def _reach(C: _Clearances, D: float) -> float:
    """A translation of the start longer than this ends with the hulls disjoint."""
    pts = np.vstack([C.robots] + [np.asarray(o.exterior.coords) for o in C.obstacles])
    return float(np.max(np.hypot(pts[:, 0] - C.t0[0], pts[:, 1] - C.t0[1]))) + C.rho + C.radius + RES.widen_step * D


def straight_escapes(C: _Clearances, D: float) -> list[tuple[float, FloatArray]]:
    """Straight translations of the start (θ fixed) to hull-disjoint, ranked by their clearance, best first.

    The directions are ``RES.clearance_rays`` evenly spread ones and, when the hull of the part at
    the start is disjoint from the hull of the robot centres and obstacles, the direction that
    separates them: along it every distance between a part point and a robot centre or obstacle
    point only grows (``|x + t u − p|² = |x − p|² + 2 t (x − p)·u + t²`` with ``(x − p)·u > 0``),
    so its clearance is the start clearance ``d₀``, the most any path can have.

    The score of a direction is exact for the robots (the distance from each centre's relative
    segment to the part, less the radius) and, with obstacles, the least distance to them at poses
    ``RES.widen_step · D`` apart (a ranking only: a path counts through :func:`path_clearance`).

    Returns
    -------
    list of (score, (2, 3) poses)
    """
    reach = _reach(C, D)
    a = np.linspace(0.0, 2 * math.pi, RES.clearance_rays, endpoint=False)
    U = np.stack([np.cos(a), np.sin(a)], axis=1)
    gap, u = C.hull_gap(np.r_[C.t0, 0.0])
    if gap > -C.radius:
        U = np.vstack([u[None, :], U])
    q = C.robots - C.t0  # robot centres in the part's frame at the start (θ = 0)
    ends = q[None, :, :] - reach * U[:, None, :]  # (m, k, 2): the part moves by +t u, the centres by −t u
    segs = shapely.linestrings(np.stack([np.broadcast_to(q, ends.shape), ends], axis=2).reshape(-1, 2, 2))
    score = np.asarray(shapely.distance(segs, C.part0), dtype=float).reshape(len(U), -1).min(axis=1) - C.radius
    start = np.r_[C.t0, 0.0]
    paths = [np.vstack([start, start + np.r_[reach * w, 0.0]]) for w in U]
    if C.obstacles:
        n = max(2, int(math.ceil(reach / (RES.widen_step * D))) + 1)
        for j, Q in enumerate(paths):
            _, _, full = C.at(start + np.linspace(0.0, 1.0, n)[:, None] * (Q[1] - Q[0])[None, :])
            score[j] = min(score[j], float(full[:, len(C.robots):].min()))
    order = np.argsort(-score, kind="stable")
    return [(float(score[j]), paths[j]) for j in order]


def bent_escapes(C: _Clearances, D: float, floor: float = 0.0) -> list[tuple[float, FloatArray]]:
    """Two-leg translations of the start (θ fixed) to hull-disjoint, ranked by their exact robot clearance, best first.

    The first leg goes ``s · D`` (``s`` in ``RES.clearance_bend_lengths``) in one of
    ``RES.clearance_bends`` directions; the ``RES.clearance_bend_keep`` widest first legs above
    ``floor`` each go on in ``RES.clearance_bends`` directions, far enough that the part ends
    outside a disc holding every robot (hulls disjoint). A leg's clearance is exact: in the part's
    frame each robot centre moves along a segment, whose distance to the part less the radius is
    the least clearance to that robot along the leg. No obstacles (the caller's screen is for
    robots alone); a path counts only through :func:`path_clearance`.

    Returns
    -------
    list of (score, (3, 3) poses)
        Only those scoring above ``floor``.
    """
    reach = _reach(C, D)
    m = RES.clearance_bends
    a = np.linspace(0.0, 2 * math.pi, m, endpoint=False) + math.pi / m  # between the straight screen's directions
    U = np.stack([np.cos(a), np.sin(a)], axis=1)
    S = np.asarray(RES.clearance_bend_lengths, dtype=float) * D
    q = C.robots - C.t0  # (k, 2) robot centres in the part's frame at the start
    k = len(q)
    first = (S[None, :, None] * U[:, None, :]).reshape(-1, 2)  # (A·S, 2) end of the first leg (the part's move)
    e1 = q[None, :, :] - first[:, None, :]  # (A·S, k, 2)
    seg1 = shapely.linestrings(np.stack([np.broadcast_to(q, e1.shape), e1], axis=2).reshape(-1, 2, 2))
    d1 = np.asarray(shapely.distance(seg1, C.part0), dtype=float).reshape(-1, k).min(axis=1) - C.radius
    order = [int(j) for j in np.argsort(-d1, kind="stable")[: RES.clearance_bend_keep] if d1[j] > floor]
    if not order:
        return []
    far = reach + float(S.max())
    sel = e1[order]  # (M, k, 2)
    e2 = sel[:, None, :, :] - far * U[None, :, None, :]  # (M, B, k, 2)
    seg2 = shapely.linestrings(np.stack([np.broadcast_to(sel[:, None], e2.shape), e2], axis=3).reshape(-1, 2, 2))
    d2 = np.asarray(shapely.distance(seg2, C.part0), dtype=float).reshape(len(order), m, k).min(axis=2) - C.radius
    score = np.minimum(d1[order][:, None], d2)  # (M, B)
    flat = np.argsort(-score.ravel(), kind="stable")
    start = np.r_[C.t0, 0.0]
    out = []
    for f in flat[: RES.widen_keep]:
        i, j = divmod(int(f), m)
        if score[i, j] <= floor:
            break
        mid = start + np.r_[first[order[i]], 0.0]
        out.append((float(score[i, j]), np.vstack([start, mid, mid + np.r_[far * U[j], 0.0]])))
    return out


def turned_escapes(C: _Clearances, D: float, floor: float = 0.0, via: Sequence[FloatArray] = ()) -> list[tuple[float, FloatArray]]:
    """Turn in place, then translate straight to hull-disjoint: ranked by their robot clearance, best first.

    From the start and from each pose of ``via`` (reached from the start by one translation), the
    part turns by one of ``RES.clearance_turns`` angles in ``(−π, π]`` (poses at most
    ``RES.clearance_turn_step`` apart) and then translates in one of ``RES.clearance_bends``
    directions far enough that it ends outside a disc holding every robot. The score of the turn
    is the robots' least distance to the part at its poses' arc chords (in the part's frame a robot
    centre moves on a circle about the centroid; a ranking only), of the translation exact (a segment
    in the part's frame). No obstacles; a path counts only through :func:`path_clearance`.

    Returns
    -------
    list of (score, (p, 3) poses)
        The ``RES.widen_keep`` best scoring above ``floor``.
    """
    reach = _reach(C, D)
    m = RES.clearance_bends
    a = np.linspace(0.0, 2 * math.pi, m, endpoint=False)
    U = np.stack([np.cos(a), np.sin(a)], axis=1)
    nt = RES.clearance_turns
    turns = np.linspace(-math.pi, math.pi, nt + 1)[1:]
    turns = turns[np.abs(turns) > 1e-12]
    start = np.r_[C.t0, 0.0]
    bases = [start] + [np.asarray(v, dtype=float) for v in via]
    best: list[tuple[float, FloatArray]] = []
    k = len(C.robots)
    for b in bases:
        shift = float(np.hypot(*(b[:2] - C.t0)))
        far = reach + shift
        q = C.robots - b[:2]  # (k, 2) world offsets of the centres from the centroid (θ = 0 at the base)
        for th in turns:
            n = max(2, int(math.ceil(abs(th) / RES.clearance_turn_step)) + 1)
            phi = np.linspace(0.0, th, n)
            c, s_ = np.cos(phi), np.sin(phi)
            arc = np.stack([c[:, None] * q[None, :, 0] + s_[:, None] * q[None, :, 1], -s_[:, None] * q[None, :, 0] + c[:, None] * q[None, :, 1]], axis=-1)  # (n, k, 2) = R(−φ) q
            d1 = float(np.min(shapely.distance(shapely.linestrings(np.transpose(arc, (1, 0, 2))), C.part0))) - C.radius
            if d1 <= floor:
                continue
            qe = arc[-1]  # (k, 2) centres in the part's frame after the turn
            ct, st_ = math.cos(th), math.sin(th)
            Ul = np.stack([ct * U[:, 0] + st_ * U[:, 1], -st_ * U[:, 0] + ct * U[:, 1]], axis=1)  # R(−θ) u
            ends = qe[None, :, :] - far * Ul[:, None, :]
            segs = shapely.linestrings(np.stack([np.broadcast_to(qe, ends.shape), ends], axis=2).reshape(-1, 2, 2))
            d2 = np.asarray(shapely.distance(segs, C.part0), dtype=float).reshape(m, k).min(axis=1) - C.radius
            j = int(np.argmax(d2))
            sc = min(d1, float(d2[j]))
            if sc <= floor:
                continue
            poses = np.vstack([start, b] if shift > 0 else [start])
            turn = np.c_[np.broadcast_to(b[:2], (n - 1, 2)), phi[1:]]
            end = np.r_[b[:2] + far * U[j], th]
            best.append((sc, np.vstack([poses, turn, end[None, :]])))
    best.sort(key=lambda x: -x[0])
    return best[: RES.widen_keep]


def _rays(C: _Clearances, D: float) -> list[FloatArray]:
    """Straight translations of the start (θ fixed) in ``RES.widen_rays`` directions, each to hull-disjoint."""
    reach = _reach(C, D)
    out = []
    for a in np.linspace(0.0, 2 * math.pi, RES.widen_rays, endpoint=False):
        t0 = np.r_[C.t0, 0.0]
        out.append(np.vstack([t0, t0 + reach * np.array([math.cos(a), math.sin(a), 0.0])]))
    return out


def widest_paths(C: _Clearances, D: float, target: float, seeds: Sequence[FloatArray], goal: float = math.inf) -> list[FloatArray]:
    """Candidate widest escape paths: ``seeds`` and straight rays, each widened briefly
    (``RES.widen_screen`` moves), the best ``RES.widen_keep`` then widened fully; best first by least sampled clearance.

    The first candidate whose least sampled clearance reaches ``goal`` ends the search (it alone is returned)."""
    cands, score = [], []
    for p in [*seeds, *_rays(C, D)]:
        Q = widen_path(C, p, D, target, RES.widen_screen, goal)
        cands.append(Q)
        score.append(float(_signed(C, Q).min()) if len(Q) else -math.inf)
        if score[-1] >= goal:
            return [Q]
    order = np.argsort(score, kind="stable")[::-1][: RES.widen_keep]
    full = []
    for i in order:
        full.append(widen_path(C, cands[i], D, target, goal=goal))
        if float(_signed(C, full[-1]).min()) >= goal:
            break
    return sorted(full, key=lambda Q: -float(_signed(C, Q).min()))


# ------------------------------------------------------------------------------ the search
def _start_clearance(P: Polygon, R: FloatArray, r: float, obs: Sequence[FloatArray]) -> float:
    part = P.to_shapely()
    d = [float(np.min(shapely.distance(part, shapely.points(R)))) - r]
    d += [float(shapely.distance(part, shapely.Polygon(o))) for o in obs]
    return max(0.0, min(d))


def _check_tolerance(tolerance: float) -> float:
    try:
        t = float(tolerance)
    except (TypeError, ValueError) as exc:
        raise InputShapeError(f"tolerance should be a number, got {tolerance!r:.40}", expected="0 < tolerance < 1", got=repr(tolerance)) from exc
    if not (math.isfinite(t) and 0 < t < 1):
        raise InputShapeError(f"tolerance should be in (0, 1) (a fraction of D), got {t}", expected="0 < tolerance < 1", got=t)
    return t


def _check_runs(runs: int) -> int:
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or int(runs) < 1:
        raise InputShapeError(f"runs should be a positive integer (verifier runs), got {runs!r}", expected="int >= 1", got=runs)
    return int(runs)


def escape_clearance(
    polygon: Any,
    robots: ArrayLike,
    radius: float = 0.0,
    *,
    obstacles: Sequence[Any] = (),
    tolerance: float = DEFAULT_TOLERANCE,
    budget: int = DEFAULT_BUDGET,
    runs: int = RES.clearance_runs,
    check: bool = False,
    verdict: "CageVerdict | Callable[[], CageVerdict] | None" = None,
) -> EscapeClearance:
    """Bound the escape clearance of a placement from both sides (see the module docstring).

    Parameters
    ----------
    polygon : Polygon, (n, 2) array or Part
        The part at its start placement. A :class:`~analytic.cage.Part` (built with ``radius``)
        shares its cached slice shapes with the verifier run at ``radius`` (the labels of many
        placements of one part); the result is the same.
    robots : (k, 2) float, k ≥ 1
        Disc centres.
    radius : float
        Disc radius ``r ≥ 0`` (a given ``Part``'s radius).
    obstacles : sequence of polygons
        Fixed obstacles.
    tolerance : float in (0, 1)
        Target ``upper − lower`` as a fraction of D.
    budget : int
        Slice-evaluation budget of each verifier run.
    runs : int
        Largest number of :func:`analytic.verify_cage` runs.
    check : bool
        Re-verify the final capture proof with :func:`analytic.check_proof` (about as costly as
        a few runs); a proof that failed would be dropped for the next larger one.
    verdict : CageVerdict or callable, optional
        The verifier's verdict at ``radius`` when the caller has it already (any tolerance), or a
        function of no arguments returning it, called only when the search needs it (a
        straight escape certified first needs no verdict). It replaces the search's own first
        run: a ``captured`` verdict's proof is returned as the capture proof (re-check it with
        :func:`analytic.check_proof` when it does not come from :func:`analytic.verify_cage`),
        an ``escapes`` verdict's path counts only through the independent path check, an
        ``undecided`` one is replaced by the search's own run. A function left uncalled is not
        kept: :attr:`EscapeClearance.verdict` then runs :func:`analytic.verify_cage` on access.

    Returns
    -------
    EscapeClearance

    Raises
    ------
    GeometryError
        Bad input (the validation of :func:`analytic.verify_cage`), bad ``tolerance`` or ``runs``.

    Examples
    --------
    >>> from analytic import Polygon, escape_clearance
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> escape_clearance(square, [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]).status.value
    'caged'
    """
    tol = _check_tolerance(tolerance)
    nruns = _check_runs(runs)
    vtol = tol * RES.clearance_verify
    P = polygon.polygon if isinstance(polygon, Part) else polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
    source = polygon if isinstance(polygon, Part) else P
    check_tolerance(vtol, budget)
    scene = Scene.build(source, robots, radius, obstacles)  # the verifier's validation of the input
    R = np.asarray(robots, dtype=float).reshape(-1, 2)
    obs = tuple((o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices for o in obstacles)
    v0 = _LazyVerdict(source, R, scene.part.radius, obs, vtol, budget)
    return _search(P, R, scene.part.radius, obs, tol, budget, nruns, check, v0, verdict)


@dataclass
class _State:
    lower: float = -math.inf
    certified: PathClearance | None = None
    upper: float = math.inf
    upper_by: str = "start"
    proofs: list[tuple[float, CageProof, tuple[FloatArray, ...]]] = field(default_factory=list)
    undecided: list[float] = field(default_factory=list)
    probe: bool = True
    runs: int = 1
    evaluations: int = 0


def _first_verdict(lazy: _LazyVerdict, given: "CageVerdict | Callable[[], CageVerdict] | None") -> tuple[CageVerdict, bool]:
    """The verdict at the given radius: the caller's (called when a function) unless undecided, else
    the search's own run; and whether the search ran it (it then counts as one of its runs)."""
    if given is not None:
        v = given if isinstance(given, CageVerdict) else given()
        if not isinstance(v, CageVerdict):
            raise InputShapeError(f"verdict should be a CageVerdict or a function returning one, got {type(v).__name__}", expected="CageVerdict", got=type(v).__name__)
        if v.decided and (v.status != CageStatus.CAPTURED or v.proof is not None):
            return v, False
    return lazy(), True


def _search(
    P: Polygon,
    R: FloatArray,
    r: float,
    obs: tuple[FloatArray, ...],
    tol: float,
    budget: int,
    nruns: int,
    check: bool,
    lazy: _LazyVerdict,
    given: "CageVerdict | Callable[[], CageVerdict] | None" = None,
) -> EscapeClearance:
    D = P.diameter
    target = tol * D
    res = RES.clearance_check * target
    err = RES.clearance_obstacle * target  # polygonisation error of the buffered obstacles
    vtol = tol * RES.clearance_verify
    d0 = _start_clearance(P, R, r, obs)
    C = _Clearances(P, R, r, obs)
    st = _State(upper=d0, runs=0)

    def take(path: FloatArray, trusted: bool = False) -> None:
        # an escape path counts when it ends hull-disjoint and the independent check shows it clear.
        # The check measures unsigned distances, so a bound ≤ 0 cannot tell touching from crossing
        # a robot: a verifier's path (collision-free by the verifier's guarantee, ``trusted``) counts
        # from −contact (the contact tolerance), any other path (screens, widenings) only with a
        # bound > 0, which keeps every robot disc strictly apart along the whole motion
        contact = TOL.length(D, "contact")
        pc = _path_certificate(C, path, res, D)
        if trusted and pc.escaped and -contact <= pc.sampled and pc.value < -contact:
            # the bound between the poses is too coarse to show the path clear: halve finer (a
            # path hugging a robot, as shortened escape paths do) before claiming anything
            pc = _path_certificate(C, path, max(contact, 1e-3 * res), D)
        floor = -contact if trusted else 0.0
        if pc.escaped and (pc.value >= floor if trusted else pc.value > floor) and pc.value > st.lower:
            st.lower, st.certified = max(0.0, pc.value), pc

    def closed() -> bool:
        return math.isfinite(st.lower) and d0 - st.lower <= target

    # cheap certified escapes first, their robot clearance exact: straight translations, two-leg
    # translations, a turn then a translation. When the best is within the target of d₀ (the start
    # is the narrowest point, e.g. hulls already apart), or d₀ ≤ target and any is certified, that
    # escape (clearance ≥ 0: not caged) closes the bounds with no verifier run
    contact = TOL.length(D, "contact")
    straight = straight_escapes(C, D)
    for score, Q in straight[: 1 if not obs else RES.widen_keep]:
        if score > st.lower:
            take(Q)
    if not closed() and not obs:
        bends = bent_escapes(C, D, max(st.lower, -contact))
        for score, Q in bends:
            if score > st.lower:
                take(Q)
        if not closed():
            for score, Q in turned_escapes(C, D, max(st.lower, -contact), [Q[1] for _, Q in bends]):
                if score > st.lower:
                    take(Q)
    if not math.isfinite(st.lower):
        # none certified: a brief widening (``RES.widen_screen`` moves; a colliding path is pushed
        # out) of the best few straight translations before any verifier run; certified like any path
        for _, Q in straight[: RES.clearance_prewiden]:
            take(widen_path(C, Q, D, target, RES.widen_screen, goal=d0 - 0.5 * target))
            if math.isfinite(st.lower):
                break
    if closed():
        return _result(st, P, R, r, obs, tol, check, d0, lazy)
    seeds: list[FloatArray] = []
    v0: CageVerdict | _LazyVerdict = lazy
    if math.isfinite(st.lower):
        # a straight escape is certified (clearance ≥ 0: not caged): the verdict is not needed for the
        # bounds, the widening starts from the certified straight paths instead of the verifier's path
        assert st.certified is not None
        seeds = [st.certified.poses]
    else:
        first, ran = _first_verdict(lazy, given)
        v0 = first
        st.runs, st.evaluations = (1, first.evaluations) if ran else (0, 0)
        if first.status == CageStatus.CAPTURED:
            return EscapeClearance(ClearanceStatus.CAGED, -math.inf, -math.inf, None, None, "", first.proof, r, obs, "caged", d0, D, tol, st.runs, st.evaluations, first)
        if first.status == CageStatus.ESCAPES and first.path is not None:
            take(first.path, True)
            seeds = [first.path]
    if d0 > target and not closed():
        # (unless the verifier's path already closes the gap to the start clearance) a widest-path
        # heuristic from the verifier's path and straight rays, certified like any path:
        # usually within the target of the escape clearance, so the first probe's capture closes the gap
        # (a path sampled within half the target of d₀ is certified within the target: no wider one is needed)
        for Q in widest_paths(C, D, target, seeds, goal=d0 - 0.5 * target):
            take(Q)
        if math.isfinite(st.lower) and st.runs < nruns:
            # one capture-only run just above it (no under-approximation: the heuristic gave the escape)
            e_probe = st.lower + PROBE * target
            if e_probe < st.upper - 0.25 * target:
                grown = grown_obstacles(obs, e_probe, err)
                st.runs += 1
                st.probe = False
                try:
                    scene: Scene | None = Scene.build(P, R, r + e_probe, grown)
                except GeometryError:
                    scene = None
                if scene is not None:
                    # first partition: slice gaps within the probe's margin over ``lower`` (one search, usually)
                    proof, n, _ = prove_capture(scene, vtol * D, budget, gap=RES.clearance_slices * (e_probe - st.lower))
                    st.evaluations += n
                    if proof is not None:
                        st.proofs.append((e_probe, proof, grown))
                        st.upper, st.upper_by = e_probe, "proof"
    while st.runs < nruns:
        if math.isfinite(st.lower) and st.upper - st.lower <= target:
            break
        if not math.isfinite(st.lower) and st.upper <= target:
            break
        eps = _next_level(st, target)
        if eps is None:
            break
        grown = grown_obstacles(obs, eps, err)
        st.runs += 1
        try:
            v: CageVerdict | None = verify_cage(P, R, r + eps, obstacles=grown, tolerance=vtol, budget=budget)
        except GeometryError:  # the grown scene is not a valid start (cannot happen for eps ≤ d0 but for float noise)
            v = None
        if v is not None:
            st.evaluations += v.evaluations
        if v is None or not v.decided:
            st.undecided.append(eps)
        elif v.status == CageStatus.CAPTURED:
            assert v.proof is not None
            st.proofs.append((eps, v.proof, grown))
            if eps < st.upper:
                st.upper, st.upper_by = eps, "proof"
        else:
            assert v.path is not None
            before = st.lower
            take(v.path, True)
            take(widen_path(C, v.path, D, target, goal=st.upper - 0.5 * target))
            if st.lower <= before:  # the path could not be certified above what is known: nothing to bisect on
                st.undecided.append(eps)
    return _result(st, P, R, r, obs, tol, check, d0, v0)


def _result(
    st: _State, P: Polygon, R: FloatArray, r: float, obs: tuple[FloatArray, ...], tol: float, check: bool, d0: float, v0: CageVerdict | _LazyVerdict
) -> EscapeClearance:
    """The :class:`EscapeClearance` of the search's final state."""
    D = P.diameter
    target = tol * D
    proof, prad, pobs = None, r, obs
    if st.upper_by == "proof":
        chosen = _chosen_proof(P, R, r, st, check, d0)
        if chosen is not None:
            proof, prad, pobs = chosen[1], r + chosen[0], chosen[2]
    if math.isfinite(st.lower) and st.upper - st.lower <= target:
        status = ClearanceStatus.ESCAPES
    elif not math.isfinite(st.lower) and st.upper <= target:
        status = ClearanceStatus.NARROW
    else:
        status = ClearanceStatus.UNDECIDED
    pc = st.certified
    path = pc.poses if pc is not None else None
    if path is not None:
        path.setflags(write=False)
    return EscapeClearance(
        status,
        st.lower,
        st.upper,
        path,
        pc.bottleneck if pc is not None else None,
        pc.blocker if pc is not None else "",
        proof,
        prad,
        pobs,
        st.upper_by,
        d0,
        D,
        tol,
        st.runs,
        st.evaluations,
        v0,
    )


def _next_level(st: _State, target: float) -> float | None:
    """The next ``ε`` to try, or None when every interval left is below half the target.

    Every other run *probes* just above the certified lower bound (``lower + PROBE · target``):
    the verifier's escape paths often pass close to the widest one, and a capture there closes
    the gap at once. The other runs bisect the widest interval between the bounds and the
    undecided levels.
    """
    base = max(st.lower, 0.0)
    holes = [u for u in st.undecided if base < u < st.upper]
    if math.isfinite(st.lower) and st.probe and not holes:
        st.probe = False
        eps = st.lower + PROBE * target
        if eps < st.upper - 0.25 * target:
            return eps
    st.probe = True
    pts = sorted({base, st.upper, *holes})
    widths = np.diff(pts)
    j = int(np.argmax(widths))
    if widths[j] <= 0.5 * target:
        return None
    return float(0.5 * (pts[j] + pts[j + 1]))


def _chosen_proof(
    P: Polygon, R: FloatArray, r: float, st: _State, check: bool, d0: float
) -> tuple[float, CageProof, tuple[FloatArray, ...]] | None:
    """The smallest capture proof (re-checked with check_proof when ``check``); updates ``st.upper``."""
    for eps, proof, grown in sorted(st.proofs, key=lambda x: x[0]):
        if not check or check_proof(P, R, r + eps, proof, obstacles=grown):
            st.upper, st.upper_by = eps, "proof"
            return eps, proof, grown
    st.upper, st.upper_by = d0, "start"
    return None


def _path_certificate(C: _Clearances, path: FloatArray, res: float, D: float, *, tail: bool = True) -> PathClearance:
    """:func:`path_clearance` with the scene's data prepared (see there)."""
    poses = np.array(path, dtype=float)
    C.samples = 0
    value, poses, neck, who, least = _certify(C, poses, res)
    escaped = False
    if tail:
        gap, u = C.hull_gap(poses[-1])
        escaped = gap > -C.radius
        if escaped and gap < value:
            far = poses[-1] + np.r_[u * (value - gap + D), 0.0]
            value, poses, neck, who, least = _certify(C, np.vstack([poses, far]), res)
            gap, _ = C.hull_gap(poses[-1])
        value = min(value, gap)
    value -= TOL.length(D, "coincide")  # float guard on the distances
    return PathClearance(value, poses, neck, C.names[who], least, escaped, C.samples)
