"""``cage_region``: the placements of one more robot that cage the part (others fixed).

The raster is decided incrementally, not by N² cold queries:

* **shared slices** — every query is on the same part, radius and fixed robots, so the
  buffered part shapes and the union of the fixed robots' configuration obstacles per slice
  are computed once and shared: they are cached on the one :class:`~analytic.cage.part.Part`
  that the tiles of a process share (:class:`~analytic.cage.slices.SliceGraph` ``fixed``);
* **block proofs** — a square block of pixels is tried at its centre ``c`` with the free
  robot's obstacle eroded by the block's half-diagonal ``η`` (over-approximation): a
  ``captured`` proof then holds for every robot within ``η`` of ``c``, i.e. for the whole
  block. Undecided blocks split in four, down to single pixels;
* **path reuse** — every escape path found is tried on all pending pixels at once: a pixel is
  an escape when its disc stays clear of the part swept along the path (union of the placed
  part at the path's poses, grown by half the step between them) and the final pose is
  still hull-disjoint from all robots.

Tiles of the raster run in parallel on a process pool (``workers``) or any
:class:`concurrent.futures.Executor` (e.g. one backed by Ray); ``progress(done, total)`` is
called as tiles finish.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from .evaluators import SliceEvaluator, evaluator_of
from .paths import subdivide
from .raster import check_resolution, fixed_robots, pixel_centres, raster_box, run_tiles, tile_origins
from .scene import Scene
from .verify import DEFAULT_BUDGET, CageStatus, CageVerdict, check_tolerance, verify_scene

__all__ = ["CageRegion", "CageTile", "cage_region", "MAX_CAGE_RESOLUTION", "TILE", "PENDING", "CAPTURED", "ESCAPES", "UNDECIDED", "INVALID"]

#: Largest raster side.
MAX_CAGE_RESOLUTION = 1024
#: Tile side (pixels) of the parallel split and of the first block proofs. 8 rather than 16: the
#: costly pixels (the region's boundary) spread over more tiles for the workers, and a tile's
#: queries inherit one another's partitions (:attr:`CageTile.seeds`) for fewer steps, which costs
#: fewer slice evaluations in all (nine-gon 64 × 64: 199,990 against 207,331; 32 × 32: 26,206
#: against 28,632; the same rasters).
TILE = 8


@dataclass(frozen=True, eq=False)
class CageRegion:
    """Placements of the free robot that cage the part, on a raster.

    Attributes
    ----------
    mask : (N, N) bool
        ``mask[j, i]``: a free robot at pixel centre ``(xmin + (i+½)dx, ymin + (j+½)dy)``
        cages the part (proved). Row 0 is at ``ymin`` (as :class:`analytic.CaptureRegion`).
    undecided : (N, N) bool
        Pixels left undecided at the tolerance / budget.
    invalid : (N, N) bool
        Pixels where the free robot would overlap the part at the start.
    bounds : (xmin, ymin, xmax, ymax)
    resolution : int
    queries : int
        Verifier runs spent (blocks and pixels), against ``N²`` cold queries.
    evaluations : int
        Slice evaluations of all those runs (a measure of the work that does not depend on the
        machine's load or the worker count).
    """

    mask: NDArray[np.bool_]
    undecided: NDArray[np.bool_]
    invalid: NDArray[np.bool_]
    bounds: tuple[float, float, float, float]
    resolution: int
    queries: int
    evaluations: int = 0

    @property
    def escapes(self) -> NDArray[np.bool_]:
        """(N, N) bool: pixels proved not to cage."""
        return ~(self.mask | self.undecided | self.invalid)

    def pixel_centres(self) -> NDArray[np.float64]:
        """(N, N, 2) float: pixel centres, indexed like :attr:`mask`."""
        return pixel_centres(self.bounds, self.resolution)


def cage_region(
    polygon: Any,
    robots: ArrayLike,
    radius: float | None = None,
    *,
    free: int | None = None,
    bounds: Sequence[float] | None = None,
    resolution: int = 64,
    obstacles: Sequence[Any] = (),
    tolerance: float = 0.01,
    budget: int = DEFAULT_BUDGET,
    workers: int = 1,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    evaluator: SliceEvaluator | str | None = None,
) -> CageRegion:
    """Rasterise the placements of one more robot that cage ``polygon`` with ``robots`` fixed.

    Parameters
    ----------
    polygon : Part, Polygon or (n, 2) array
        Anywhere in the plane. A :class:`~analytic.cage.Part` shares its cached shapes.
    robots : (k, 2) float
        The robots. With ``free=None`` all are fixed and the free robot is one more; with
        ``free=i`` robot ``i`` is the free one (its given position is ignored).
    radius : float, optional
        Radius of every robot, the free one too (default 0, or the ``Part``'s radius).
    bounds : (xmin, ymin, xmax, ymax), optional
        The raster box; default the part's bounding box grown by ``0.6 D + r``.
    resolution : int
        Pixels per side ``N`` (2 … :data:`MAX_CAGE_RESOLUTION`).
    obstacles, tolerance, budget
        As for :func:`analytic.verify_cage` (``budget`` per query).
    workers : int
        Processes for the tiles (1: in this process).
    executor : concurrent.futures.Executor, optional
        Runs the tiles instead of a new process pool (e.g. a Ray-backed executor).
    progress : callable(done, total), optional
        Called as tiles finish: ``done`` tiles of ``total`` (tiles of :data:`TILE` × :data:`TILE` pixels).
    evaluator : SliceEvaluator or str, optional
        As for :func:`analytic.verify_cage`.

    Returns
    -------
    CageRegion

    Raises
    ------
    GeometryError
        Bad scene (as :func:`analytic.verify_cage`; the fixed robots may be empty), bad
        ``bounds`` or ``resolution``.
    """
    tol, budget = check_tolerance(tolerance, budget)
    ev = evaluator_of(evaluator)
    R = fixed_robots(robots, free)
    N = check_resolution(resolution, MAX_CAGE_RESOLUTION)
    base = Scene.build(polygon, R, radius, obstacles, allow_empty=True)  # the fixed robots (maybe none)
    box = raster_box(base.polygon, base.radius, bounds)
    tiles = tile_origins(N, TILE)
    args = (base, box, N, tol, budget, ev)
    codes = np.zeros((N, N), dtype=np.int8)
    queries = evaluations = 0
    for j0, i0, tile_codes, q, ne in run_tiles(_tile, args, tiles, workers, executor, progress):
        h, w = tile_codes.shape
        codes[j0 : j0 + h, i0 : i0 + w] = tile_codes
        queries += q
        evaluations += ne
    mask, und, inv = codes == CAPTURED, codes == UNDECIDED, codes == INVALID
    for a in (mask, und, inv):
        a.setflags(write=False)
    return CageRegion(mask, und, inv, box, N, queries, evaluations)


#: Pixel codes of a tile: not decided yet, and the four outcomes.
PENDING, CAPTURED, ESCAPES, UNDECIDED, INVALID = 0, 1, 2, 3, 4
#: Largest displacement (fraction of D) of a part point between the poses of a reused escape path.
REUSE_STEP = 0.002
#: Smallest block (pixels) tried as one eroded query before its pixels are queried one by one.
MIN_BLOCK = 2


class CageTile:
    """One tile of a cage region: pixel codes, the escape paths found so far, the seeds of its queries.

    Parameters
    ----------
    base : Scene
        The part and the fixed robots (possibly none) and obstacles; its part's caches are
        shared by every tile given the same ``base`` (pure caches: a raster does not depend
        on how its tiles are spread over processes; escape paths, which would, stay per tile).
    box : (xmin, ymin, xmax, ymax)
    N : int
        Raster side.
    tol, budget
        The verifier's tolerance and per-query budget.
    evaluator : SliceEvaluator
    origin : (row, column)
        The tile's first pixel.

    Attributes
    ----------
    codes : (h, w) int8
        :data:`PENDING`, :data:`CAPTURED`, :data:`ESCAPES`, :data:`UNDECIDED` or :data:`INVALID`.
    centres : (h, w, 2) float
        The tile's pixel centres.
    queries : int
        Verifier runs so far.
    evaluations : int
        Slice evaluations of those runs.
    """

    def __init__(self, base: Scene, box: tuple[float, float, float, float], N: int, tol: float, budget: int, evaluator: SliceEvaluator, origin: tuple[int, int]) -> None:
        self.base = base
        self.part = base.part
        self.fixed = base.robots
        self.r = base.radius
        self.tol, self.budget, self.evaluator = tol, budget, evaluator
        j0, i0 = origin
        self.j0, self.i0 = j0, i0
        h, w = min(TILE, N - j0), min(TILE, N - i0)
        c = pixel_centres(box, N)[j0 : j0 + h, i0 : i0 + w]
        self.centres = c
        self.codes = np.zeros((h, w), dtype=np.int8)
        self.codes[~self.part.valid_placements(c.reshape(-1, 2)).reshape(h, w)] = INVALID
        self.queries = self.evaluations = 0
        self.paths: list[tuple[Any, Any]] = []
        #: final partition of the last decided query per erosion η (the next one starts from it)
        self.seeds: dict[float, NDArray[np.float64]] = {}

    def scene(self, c: NDArray[np.float64]) -> Scene:
        """The scene with the free robot at ``c`` (a valid placement: not checked again)."""
        return self.base.with_robots(np.vstack([self.fixed, c[None, :]]), check=False)

    def verify(self, c: NDArray[np.float64], eta: float) -> CageVerdict:
        """The verdict with the free robot at ``c``, its obstacle eroded by ``eta`` (a block proof)."""
        sc = self.scene(c)
        extra = np.zeros(len(sc.robots))
        extra[-1] = eta
        tol = max(self.tol, 2.0 * eta / sc.D) if eta > 0 else self.tol
        self.queries += 1
        seed = self.seeds.get(eta)
        v = verify_scene(sc, tol, self.budget, extra=extra if eta > 0 else None, fixed=len(self.fixed), thetas=seed, evaluator=self.evaluator)
        self.evaluations += v.evaluations
        if v.status != CageStatus.UNDECIDED:
            self.seeds[eta] = np.asarray(v.graph.thetas, dtype=float)
        return v

    def add_path(self, path: NDArray[np.float64]) -> None:
        """Keep an escape path and mark every pending pixel it also frees (see the module docstring)."""
        part = self.part
        # finer poses: the clearance asked of other pixels' discs shrinks with the step
        poses = subdivide(np.asarray(path, dtype=float), REUSE_STEP * part.D, part.rho)
        parts = shapely.polygons(part.placed_many(poses))
        step = part.max_step(poses)
        swept = shapely.STRtree(parts)  # nearest-pose distances without the union of the poses
        final = shapely.MultiPoint(part.placed_many(poses[-1:])[0]).convex_hull
        self.paths.append((swept, (final, 0.5 * step)))
        self.apply_paths(len(self.paths) - 1)

    def apply_paths(self, start: int = 0) -> None:
        pend = self.codes == PENDING
        if not pend.any():
            return
        pts = self.centres[pend]
        hit = np.zeros(len(pts), dtype=bool)
        for swept, (final, half) in self.paths[start:]:
            todo = ~hit
            if not todo.any():
                break
            p = pts[todo]
            (which, _), d = swept.query_nearest(shapely.points(p), return_distance=True, all_matches=False)
            dist = np.zeros(len(p))  # a pixel the tree did not answer for counts as blocked
            dist[which] = d
            ok = dist >= self.r + half + self.part.contact_tol
            if ok.any():
                # the final pose must stay hull-disjoint with the new robot in the hull
                hulls = [shapely.MultiPoint(np.vstack([self.fixed, q[None, :]])).convex_hull for q in p[ok]]
                ok2 = shapely.distance(final, np.array(hulls, dtype=object)) > self.r
                idx = np.flatnonzero(todo)[np.flatnonzero(ok)[ok2]]
                hit[idx] = True
        sub = self.codes[pend]
        sub[hit] = ESCAPES
        self.codes[pend] = sub

    def block(self, j: int, i: int, size: int) -> None:
        """Decide the pixels of the ``size``-block at ``(j, i)`` (one eroded query, else its quarters)."""
        h, w = self.codes.shape
        sl = (slice(j, min(j + size, h)), slice(i, min(i + size, w)))
        if not (self.codes[sl] == PENDING).any():
            return
        cj, ci = min(j + size, h) - j, min(i + size, w) - i
        if cj * ci == 1:
            v = self.verify(self.centres[j, i], 0.0)
            self._record(v, sl)
            return
        # the block's centre and the radius of the disc covering its pixel centres
        pts = self.centres[sl].reshape(-1, 2)
        c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        eta = 0.5 * float(np.hypot(*(pts.max(axis=0) - pts.min(axis=0))))
        sd = self.part.polygon.signed_distance(c[None, :])[0]
        # a block holding a pixel already known to escape (or undecided) cannot be proved captured
        mixed = bool(np.isin(self.codes[sl], (ESCAPES, UNDECIDED)).any())
        if not mixed and cj * ci >= MIN_BLOCK and sd - self.r > eta + self.part.contact_tol:
            # the centre and its η-disc are valid placements
            v = self.verify(c, eta)
            if v.status == CageStatus.CAPTURED:
                s = self.codes[sl]
                s[s == PENDING] = CAPTURED
                self.codes[sl] = s
                return
            if v.status == CageStatus.ESCAPES:
                assert v.path is not None
                self.add_path(v.path)
                if not (self.codes[sl] == PENDING).any():
                    return
        half = (size + 1) // 2
        for dj in (0, half):
            for di in (0, half):
                if dj < cj and di < ci:
                    self.block(j + dj, i + di, half)

    def _record(self, v: CageVerdict, sl: tuple[slice, slice]) -> None:
        if v.status == CageStatus.CAPTURED:
            self.codes[sl] = CAPTURED
        elif v.status == CageStatus.ESCAPES:
            self.codes[sl] = ESCAPES
            assert v.path is not None
            self.add_path(v.path)
        else:
            self.codes[sl] = UNDECIDED


def _tile(args: tuple[Any, ...], origin: tuple[int, int]) -> tuple[int, int, NDArray[np.int8], int, int]:
    """Decide one tile (top-level task of the pool)."""
    base, box, N, tol, budget, ev = args
    t = CageTile(base, box, N, tol, budget, ev, origin)
    h, w = t.codes.shape
    t.block(0, 0, max(h, w))
    return t.j0, t.i0, t.codes, t.queries, t.evaluations
