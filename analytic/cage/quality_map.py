"""``quality_map``: certified lower and upper rasters of a placement quality over one robot's placements.

Welle et al.'s partial-caging heat maps (IROS 2019), with proved bounds. The free robot is put
at every pixel centre (the other robots fixed) and one certified measure is bounded there:

* ``"clearance"`` — :func:`analytic.escape_clearance` (``lower``/``upper``; ``−∞`` both where caged);
* ``"margin"`` — :func:`analytic.free_robot_margin` of the free robot: ``lower`` is its
  certified margin; ``upper`` is the distance to the nearest pixel whose verdict was proved the
  other way (a placement there has the other verdict, so the margin cannot exceed it; ``inf``
  when no such pixel exists). :attr:`QualityMap.verdict` says which verdict the margin keeps;
* ``"energy"`` — :func:`analytic.escape_energy_map` (its ``lower``/``upper``; ``inf`` where caged).

How the clearance map saves verifier runs, every bound still proved per pixel
-----------------------------------------------------------------------------
* **The fixed robots alone** (free robot removed) are bounded once, ``[L₀, U₀]``. Adding a robot
  only removes escape paths and only lowers every path's clearance, so ``U₀`` bounds every
  pixel's escape clearance from above (the capture proof at ``radius + U₀`` of the fixed robots
  alone holds with one more robot too); when the fixed robots alone cage the part, every valid
  pixel is caged by the same argument. Each pixel's own start clearance ``d₀`` (an exact
  distance) bounds it from above as well.
* **Path reuse.** Escape paths are first thinned to every ``s``-th pose where the fixed robots'
  certified clearance barely drops (:data:`SIMPLIFY_STEPS`). Each pixel then re-checks, with the independent :func:`analytic.path_clearance`
  on *its* scene (all robots, the free one at the pixel), the widest escape path of the fixed
  robots alone and the last escape paths found in its tile: the largest certified value is a
  lower bound. When it is within the target gap of the upper bound the pixel is done; otherwise
  the best of those paths is widened on the pixel's scene (:func:`analytic.cage.clearance.widen_path`,
  a few dozen moves) and re-checked the same way; if that does not close it either,
  :func:`analytic.escape_clearance` runs at the pixel and the bounds are combined (the larger
  lower bound, the smaller upper bound).

Invalid pixels (the free robot overlapping the part or another robot at the start) are marked
and hold NaN. Tiles run in this process, on a process pool (``workers``) or on any
:class:`concurrent.futures.Executor` (e.g. ``cagesim.validation.backends.RayBackend().executor()``);
each tile only uses its own state, so the raster is the same whatever the worker count.
``progress(done, total)`` counts pixels.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from ..errors import InputShapeError
from ..polygon import Polygon
from ..tolerance import TOL
from .clearance import DEFAULT_BUDGET as CLEARANCE_BUDGET
from .clearance import DEFAULT_TOLERANCE as CLEARANCE_TOLERANCE
from .clearance import ClearanceStatus, escape_clearance, path_clearance, widened_path
from .energy_map import energy_tile, escape_energy_map
from .margin import free_robot_margin
from .raster import check_resolution, fixed_robots, pixel_centres, raster_box, run_tiles, tile_origins
from .verify import CageStatus

__all__ = ["MAP_TILE", "MAX_MAP_RESOLUTION", "MEASURES", "PixelStatus", "QualityMap", "quality_map"]

#: Largest raster side.
MAX_MAP_RESOLUTION = 512
#: Tile side (pixels) of the parallel split.
MAP_TILE = 8
#: The measures a map can show.
MEASURES = ("clearance", "margin", "energy")
#: Escape paths of earlier pixels of the same tile re-checked at each pixel (newest first).
REUSED_PATHS = 4
#: Decimations tried when a reused path is simplified, and the clearance it may lose (fraction of the target gap).
SIMPLIFY_STEPS: tuple[int, ...] = (32, 8, 2)
SIMPLIFY_SLACK = 0.25
#: Moves of the widening of the best reused path at a pixel the reused paths do not close.
WIDEN_MOVES = 60

FloatArray = NDArray[np.float64]


class PixelStatus(enum.IntEnum):
    """What is proved at a pixel of a :class:`QualityMap`.

    * ``CAGED``: the placement cages the part (clearance ``−∞``, energy ``inf``; margin: the
      margin keeps the capture).
    * ``BOUNDED``: the measure is bounded to the target gap (clearance: an escape, or
      ``narrow``: 0 within the tolerance; margin: the margin keeps an escape).
    * ``UNDECIDED``: the bounds are what was proved, the gap is wider than asked.
    * ``INVALID``: the free robot overlaps the part or another robot at the start.
    """

    CAGED = 0
    BOUNDED = 1
    UNDECIDED = 2
    INVALID = 3


@dataclass(frozen=True, eq=False)
class QualityMap:
    """Certified bounds of a placement quality over the free robot's placements.

    Attributes
    ----------
    measure : str
        ``"clearance"``, ``"margin"`` or ``"energy"``.
    lower, upper : (N, N) float
        Proved bounds at pixel centre ``(xmin + (i+½)dx, ymin + (j+½)dy)`` (row 0 at ``ymin``).
        Length unit for clearance and margin, energy unit (``g · length``) for energy. NaN at
        invalid pixels. Clearance: ``−∞`` both where caged; energy: ``inf`` both where caged.
    status : (N, N) int8
        :class:`PixelStatus` codes.
    verdict : (N, N) int8
        1 captured, 0 escapes, −1 undecided or invalid (the verdict at ``radius``; for
        ``"margin"`` the verdict the margin keeps).
    free : int
        Index of the free robot in ``robots``.
    robots : (k, 2) float
        The robots as given (the free one's position is where the caller had it).
    radius : float
    bounds : (xmin, ymin, xmax, ymax)
    resolution : int
    D : float
        The part's diameter.
    target : float
        Target gap ``upper − lower`` (unit of the measure).
    runs : int
        Expensive per-pixel calls made (escape_clearance / free_robot_margin / energy pixels).
    reused : int
        Clearance pixels closed by a re-checked path and the shared upper bound alone.
    """

    measure: str
    lower: FloatArray
    upper: FloatArray
    status: NDArray[np.int8]
    verdict: NDArray[np.int8]
    free: int
    robots: FloatArray
    radius: float
    bounds: tuple[float, float, float, float]
    resolution: int
    D: float
    target: float
    runs: int
    reused: int

    @property
    def invalid(self) -> NDArray[np.bool_]:
        """(N, N) bool: pixels where the free robot cannot stand."""
        return np.asarray(self.status == PixelStatus.INVALID, dtype=bool)

    @property
    def undecided(self) -> NDArray[np.bool_]:
        """(N, N) bool: pixels whose bounds are wider than the target gap."""
        return np.asarray(self.status == PixelStatus.UNDECIDED, dtype=bool)

    @property
    def caged(self) -> NDArray[np.bool_]:
        """(N, N) bool: pixels proved to cage."""
        return np.asarray(self.verdict == 1, dtype=bool)

    def pixel_centres(self) -> FloatArray:
        """(N, N, 2) float: the free robot's position at each pixel."""
        return pixel_centres(self.bounds, self.resolution)

    def placement(self, j: int, i: int) -> FloatArray:
        """(k, 2) float: all robots with the free one at pixel ``(j, i)``."""
        R = np.array(self.robots, dtype=float)
        R[self.free] = self.pixel_centres()[j, i]
        return R


def _check_measure(measure: Any) -> str:
    if measure not in MEASURES:
        raise InputShapeError(f"measure should be one of {', '.join(MEASURES)}, got {measure!r}", expected="|".join(MEASURES), got=repr(measure))
    return str(measure)


def _free_index(robots: FloatArray, free: Any) -> int:
    k = len(robots)
    if isinstance(free, bool) or not isinstance(free, (int, np.integer)) or not (-k <= int(free) < k):
        raise InputShapeError(f"free should index one of the {k} robots, got {free!r}", expected=f"0..{k - 1}", got=repr(free))
    return int(free) % k


def _invalid(P: Polygon, fixed: FloatArray, r: float, pts: FloatArray) -> NDArray[np.bool_]:
    """(m,) bool: the free robot at ``pts`` overlaps the part or a fixed robot (beyond the contact tolerance)."""
    tol = TOL.length(P.diameter, "contact")
    bad = P.signed_distance(pts) < r - tol
    if len(fixed) and r > 0:
        d = np.hypot(pts[:, None, 0] - fixed[None, :, 0], pts[:, None, 1] - fixed[None, :, 1])
        bad |= np.min(d, axis=1) < 2.0 * r - tol
    return np.asarray(bad, dtype=bool)


def quality_map(
    polygon: Any,
    robots: ArrayLike,
    radius: float = 0.0,
    *,
    free: int = -1,
    measure: str = "clearance",
    field: ArrayLike | None = None,
    resolution: int = 32,
    bounds: Sequence[float] | None = None,
    obstacles: Sequence[Any] = (),
    tolerance: float = CLEARANCE_TOLERANCE,
    budget: int = CLEARANCE_BUDGET,
    workers: int = 1,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> QualityMap:
    """Certified lower and upper rasters of ``measure`` over the placements of robot ``free``.

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
        The part at its start placement.
    robots : (k, 2) float
        The robots; robot ``free`` is moved over the raster (its given position is ignored).
    radius : float
        Radius of every robot.
    free : int
        Index of the free robot (default the last).
    measure : {"clearance", "margin", "energy"}
    field : (2,) float, optional
        The constant field of ``"energy"`` (default ``(0, −1)``).
    resolution : int
        Pixels per side ``N`` (2 … :data:`MAX_MAP_RESOLUTION`; 256 for energy).
    bounds : (xmin, ymin, xmax, ymax), optional
        Raster box; default the part's bounding box grown by ``0.6 D + r``.
    obstacles : sequence of polygons
    tolerance : float in (0, 1)
        Target gap as a fraction of ``D`` (``g · D`` for energy); the verifier tolerance of
        ``"margin"``.
    budget : int
        Slice-evaluation budget of each verifier run.
    workers : int
        Processes for the tiles (1: in this process).
    executor : concurrent.futures.Executor, optional
        Runs the tiles instead of a new process pool.
    progress : callable(done, total), optional
        Called with pixels done and the pixel count as tiles finish.

    Returns
    -------
    QualityMap

    Raises
    ------
    GeometryError
        Bad scene, ``measure``, ``free``, ``bounds`` or ``resolution``.

    Examples
    --------
    >>> from analytic import Polygon
    >>> from analytic.cage.quality_map import quality_map
    >>> square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    >>> m = quality_map(square, [(-0.2, 0.5), (1.2, 0.5), (0.5, -0.2), (0.5, 1.2)], 0.1, resolution=2, measure="margin")
    >>> m.lower.shape
    (2, 2)
    """
    meas = _check_measure(measure)
    P = polygon if isinstance(polygon, Polygon) else Polygon.from_points(polygon)
    R = np.asarray(robots, dtype=float).reshape(-1, 2)
    if len(R) == 0:
        raise InputShapeError("a quality map needs at least one robot (the free one), got none", expected="k >= 1", got=0)
    i = _free_index(R, free)
    fixed = fixed_robots(R, i)
    r = float(radius)
    N = check_resolution(resolution, 256 if meas == "energy" else MAX_MAP_RESOLUTION)
    box = raster_box(P, r, bounds)
    obs = tuple((o if isinstance(o, Polygon) else Polygon.from_points(o)).vertices for o in obstacles)
    D = P.diameter
    Rc = R.copy()
    Rc.setflags(write=False)
    if meas == "energy":
        return _energy(P, Rc, i, fixed, r, field, N, box, obs, tolerance, budget, workers, executor, progress)
    if field is not None:
        raise InputShapeError(f"field is only used by measure='energy', got measure={meas!r}", expected="field=None", got=repr(field))
    base = _base(P, fixed, r, obs, tolerance, budget) if meas == "clearance" else None
    tiles = tile_origins(N, MAP_TILE)
    args = (meas, P.vertices.copy(), fixed, r, obs, box, N, float(tolerance), int(budget), base)
    lower = np.full((N, N), np.nan)
    upper = np.full((N, N), np.nan)
    status = np.full((N, N), int(PixelStatus.INVALID), dtype=np.int8)
    verdict = np.full((N, N), -1, dtype=np.int8)
    runs = reused = 0
    done = 0
    for j0, i0, lo, hi, st, vd, nr, nu in run_tiles(_tile, args, tiles, workers, executor, None):
        h, w = st.shape
        sl = (slice(j0, j0 + h), slice(i0, i0 + w))
        lower[sl], upper[sl], status[sl], verdict[sl] = lo, hi, st, vd
        runs += nr
        reused += nu
        done += h * w
        if progress is not None:
            progress(done, N * N)
    if meas == "margin":
        upper = _margin_upper(pixel_centres(box, N), verdict, lower)
    for a in (lower, upper, status, verdict):
        a.setflags(write=False)
    return QualityMap(meas, lower, upper, status, verdict, i, Rc, r, box, N, D, float(tolerance) * D, runs, reused)


def _base(P: Polygon, fixed: FloatArray, r: float, obs: tuple[FloatArray, ...], tolerance: float, budget: int) -> tuple[float, float, FloatArray | None] | None:
    """``(lower, upper, path)`` of the escape clearance of the fixed robots alone (None without fixed robots)."""
    if len(fixed) == 0:
        return None
    ec = escape_clearance(P, fixed, r, obstacles=obs, tolerance=tolerance, budget=budget)
    if ec.status == ClearanceStatus.CAGED:
        return (-math.inf, -math.inf, None)
    path = None if ec.path is None else _simplify(P, fixed, r, obs, np.array(ec.path), ec.lower, tolerance * P.diameter)
    return (ec.lower, ec.upper, path)


def _simplify(P: Polygon, fixed: FloatArray, r: float, obs: tuple[FloatArray, ...], path: FloatArray, value: float, target: float) -> FloatArray:
    """A subsequence of the path's poses (every ``s``-th, the last kept) whose clearance against the fixed
    robots, re-checked with :func:`analytic.path_clearance`, stays within ``SIMPLIFY_SLACK · target`` of
    ``value``: re-checking it at each pixel costs less. The pixels certify whichever path they use."""
    if len(fixed) == 0 or not math.isfinite(value):
        return path
    for step in SIMPLIFY_STEPS:
        if len(path) <= 2 * step:
            continue
        p = np.vstack([path[::step], path[-1:]])
        pc = path_clearance(P, fixed, r, p, obstacles=obs)
        if pc.escaped and pc.value >= value - SIMPLIFY_SLACK * target:
            return np.array(pc.poses)
    return path


def _tile(args: tuple[Any, ...], origin: tuple[int, int]) -> tuple[int, int, FloatArray, FloatArray, NDArray[np.int8], NDArray[np.int8], int, int]:
    """One tile of the map (top-level task of the pool)."""
    meas, V, fixed, r, obs, box, N, tol, budget, base = args
    P = Polygon.from_points(V)
    D = P.diameter
    target = tol * D
    j0, i0 = origin
    h, w = min(MAP_TILE, N - j0), min(MAP_TILE, N - i0)
    c = pixel_centres(box, N)[j0 : j0 + h, i0 : i0 + w]
    lo = np.full((h, w), np.nan)
    hi = np.full((h, w), np.nan)
    st = np.full((h, w), int(PixelStatus.INVALID), dtype=np.int8)
    vd = np.full((h, w), -1, dtype=np.int8)
    bad = _invalid(P, fixed, r, c.reshape(-1, 2)).reshape(h, w)
    paths: list[FloatArray] = []
    if base is not None and base[2] is not None:
        paths.append(base[2])
    runs = reused = 0
    part = P.to_shapely()
    for jj in range(h):
        for ii in range(w):
            if bad[jj, ii]:
                continue
            p = c[jj, ii]
            Rp = np.vstack([fixed, p[None, :]])
            if meas == "margin":
                fm = free_robot_margin(P, Rp, r, free=len(fixed), obstacles=obs, tolerance=tol, budget=budget)
                runs += 1
                lo[jj, ii] = fm.margin
                if fm.status == CageStatus.CAPTURED:
                    st[jj, ii], vd[jj, ii] = PixelStatus.CAGED, 1
                elif fm.status == CageStatus.ESCAPES:
                    st[jj, ii], vd[jj, ii] = PixelStatus.BOUNDED, 0
                else:
                    st[jj, ii] = PixelStatus.UNDECIDED
                continue
            # clearance
            if base is not None and not math.isfinite(base[1]):
                # the fixed robots alone cage the part: so do they with one more robot
                lo[jj, ii] = hi[jj, ii] = -math.inf
                st[jj, ii], vd[jj, ii] = PixelStatus.CAGED, 1
                reused += 1
                continue
            d0 = float(shapely.distance(part, shapely.Point(float(p[0]), float(p[1])))) - r
            up = min(d0, base[1] if base is not None else math.inf)
            low = -math.inf
            widest: tuple[float, FloatArray] | None = None
            for path in _candidates(paths, base is not None and base[2] is not None):
                pc = path_clearance(P, Rp, r, path, obstacles=obs)
                if widest is None or pc.sampled > widest[0]:
                    widest = (pc.sampled, path)
                if pc.escaped and pc.sampled >= -TOL.length(D, "contact") and pc.value > low:
                    low = max(0.0, pc.value)
                    if up - low <= target:
                        break
            if widest is not None and math.isfinite(up) and not (math.isfinite(low) and up - low <= target):
                # the free robot narrows the reused paths: widen the best one on this pixel's scene (cheap), certify it
                W = widened_path(P, Rp, r, widest[1], obstacles=obs, target=target, moves=WIDEN_MOVES)
                pc = path_clearance(P, Rp, r, W, obstacles=obs)
                if pc.escaped and pc.sampled >= -TOL.length(D, "contact") and pc.value > low:
                    low = max(0.0, pc.value)
            if math.isfinite(low) and up - low <= target:
                lo[jj, ii], hi[jj, ii] = low, up
                st[jj, ii], vd[jj, ii] = PixelStatus.BOUNDED, 0
                reused += 1
                continue
            ec = escape_clearance(P, Rp, r, obstacles=obs, tolerance=tol, budget=budget)
            runs += 1
            if ec.status == ClearanceStatus.CAGED:
                lo[jj, ii] = hi[jj, ii] = -math.inf
                st[jj, ii], vd[jj, ii] = PixelStatus.CAGED, 1
                continue
            if ec.path is not None:
                paths.append(_simplify(P, fixed, r, obs, np.array(ec.path), ec.lower, target))
            low, up = max(low, ec.lower), min(up, ec.upper)
            lo[jj, ii], hi[jj, ii] = low, up
            escaped = math.isfinite(low) or ec.verdict.status == CageStatus.ESCAPES
            vd[jj, ii] = 0 if escaped else -1
            closed = (math.isfinite(low) and up - low <= target) or (not math.isfinite(low) and up <= target)
            st[jj, ii] = PixelStatus.BOUNDED if closed else PixelStatus.UNDECIDED
    return j0, i0, lo, hi, st, vd, runs, reused


def _candidates(paths: list[FloatArray], has_base: bool) -> list[FloatArray]:
    """The paths re-checked at a pixel: the fixed robots' own escape path and the newest of the tile's."""
    head = paths[:1] if has_base else []
    tail = paths[len(head) :][-REUSED_PATHS:][::-1]
    return head + tail


def _margin_upper(centres: FloatArray, verdict: NDArray[np.int8], lower: FloatArray) -> FloatArray:
    """Per pixel: the distance to the nearest pixel proved to have the other verdict (``inf`` if none)."""
    up = np.full(verdict.shape, np.nan)
    valid = verdict >= 0
    up[~valid & np.isfinite(lower)] = np.inf
    for v in (0, 1):
        mine, other = verdict == v, verdict == 1 - v
        if not mine.any():
            continue
        if not other.any():
            up[mine] = np.inf
            continue
        a, b = centres[mine], centres[other]
        d = np.full(len(a), np.inf)
        for s in range(0, len(b), 4096):
            bb = b[s : s + 4096]
            d = np.minimum(d, np.min(np.hypot(a[:, None, 0] - bb[None, :, 0], a[:, None, 1] - bb[None, :, 1]), axis=1))
        up[mine] = d
    und = (verdict < 0) & np.isfinite(lower)
    up[und] = np.inf
    return up


def _energy(
    P: Polygon,
    R: FloatArray,
    i: int,
    fixed: FloatArray,
    r: float,
    field: ArrayLike | None,
    N: int,
    box: tuple[float, float, float, float],
    obs: tuple[FloatArray, ...],
    tolerance: float,
    budget: int,
    workers: int,
    executor: Executor | None,
    progress: Callable[[int, int], None] | None,
) -> QualityMap:
    """The energy map (:func:`analytic.escape_energy_map`) as a :class:`QualityMap`."""
    size = energy_tile(N)
    sizes = [min(size, N - j0) * min(size, N - i0) for j0, i0 in tile_origins(N, size)]
    em = escape_energy_map(
        P, fixed, r, field=(0.0, -1.0) if field is None else field, bounds=box, resolution=N, obstacles=obs,
        tolerance=tolerance, budget=budget, workers=workers, executor=executor,
        progress=None if progress is None else (lambda d, t: progress(sum(sizes[:d]), N * N)),
    )
    lower = np.array(em.lower)
    upper = np.array(em.upper)
    status = np.full((N, N), int(PixelStatus.INVALID), dtype=np.int8)
    verdict = np.full((N, N), -1, dtype=np.int8)
    # the energy map marks only part overlaps invalid; robot-robot overlaps are marked here
    bad = em.invalid | _invalid(P, fixed, r, pixel_centres(box, N).reshape(-1, 2)).reshape(N, N)
    status[em.caged] = PixelStatus.CAGED
    verdict[em.caged] = 1
    status[em.bounded] = PixelStatus.BOUNDED
    verdict[em.bounded] = 0
    gap = ~(em.caged | em.bounded | em.invalid)
    status[gap] = PixelStatus.UNDECIDED
    verdict[gap & np.isfinite(upper)] = 0  # a finite upper bound comes with an escape path
    status[bad], verdict[bad] = PixelStatus.INVALID, -1
    lower[bad] = upper[bad] = np.nan
    for a in (lower, upper, status, verdict):
        a.setflags(write=False)
    return QualityMap("energy", lower, upper, status, verdict, i, R, r, box, N, P.diameter, float(tolerance) * float(em.scale), int(np.sum(~bad)), 0)
