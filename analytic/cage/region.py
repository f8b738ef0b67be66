"""``cage_region``: the placements of one more robot that cage the part (others fixed).

The raster is decided incrementally, not by N² cold queries:

* **shared slices** — every query is on the same part, radius and fixed robots, so the
  buffered part shapes and the union of the fixed robots' configuration obstacles per slice
  are computed once and shared (:class:`~analytic.cage.slices.SliceGraph` ``fixed``);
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

import math
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from .paths import subdivide
from .raster import check_resolution, fixed_robots, raster_box, run_tiles, tile_origins
from .scene import Scene
from .slices import _PartShapes
from .verify import DEFAULT_BUDGET, CageStatus, _check_tolerance, _verify, placed_many

__all__ = ["CageRegion", "cage_region", "MAX_CAGE_RESOLUTION", "TILE"]

#: Largest raster side.
MAX_CAGE_RESOLUTION = 1024
#: Tile side (pixels) of the parallel split and of the first block proofs.
TILE = 16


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
    """

    mask: NDArray[np.bool_]
    undecided: NDArray[np.bool_]
    invalid: NDArray[np.bool_]
    bounds: tuple[float, float, float, float]
    resolution: int
    queries: int

    @property
    def escapes(self) -> NDArray[np.bool_]:
        """(N, N) bool: pixels proved not to cage."""
        return ~(self.mask | self.undecided | self.invalid)

    def pixel_centres(self) -> NDArray[np.float64]:
        """(N, N, 2) float: pixel centres, indexed like :attr:`mask`."""
        return _centres(self.bounds, self.resolution)


def _centres(box: tuple[float, float, float, float], N: int) -> NDArray[np.float64]:
    xmin, ymin, xmax, ymax = box
    xs = xmin + (np.arange(N) + 0.5) * (xmax - xmin) / N
    ys = ymin + (np.arange(N) + 0.5) * (ymax - ymin) / N
    X, Y = np.meshgrid(xs, ys)
    return np.stack([X, Y], axis=-1)


def cage_region(
    polygon: Any,
    robots: ArrayLike,
    radius: float = 0.0,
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
) -> CageRegion:
    """Rasterise the placements of one more robot that cage ``polygon`` with ``robots`` fixed.

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
    robots : (k, 2) float
        The robots. With ``free=None`` all are fixed and the free robot is one more; with
        ``free=i`` robot ``i`` is the free one (its given position is ignored).
    radius : float
        Radius of every robot, the free one too.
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
        Called after each tile.

    Returns
    -------
    CageRegion

    Raises
    ------
    GeometryError
        Bad scene (as :func:`analytic.verify_cage`; the fixed robots may be empty), bad
        ``bounds`` or ``resolution``.
    """
    tol, budget = _check_tolerance(tolerance, budget)
    R = fixed_robots(robots, free)
    N = check_resolution(resolution, MAX_CAGE_RESOLUTION)
    # validate the scene with a far-away probe robot standing in for the free one
    probe = Scene.build(polygon, np.vstack([R, [[1e3, 1e3]]]) if len(R) else [[1e3, 1e3]], radius, obstacles)
    P = probe.polygon
    box = raster_box(P, probe.radius, bounds)
    tiles = tile_origins(N, TILE)
    args = (P.vertices.copy(), R, float(probe.radius), [o.copy() for o in probe.obstacles], box, N, tol, budget)
    codes = np.zeros((N, N), dtype=np.int8)
    queries = 0
    for j0, i0, tile_codes, q in run_tiles(_tile, args, tiles, workers, executor, progress):
        h, w = tile_codes.shape
        codes[j0 : j0 + h, i0 : i0 + w] = tile_codes
        queries += q
    mask, und, inv = codes == _CAPTURED, codes == _UNDECIDED, codes == _INVALID
    for a in (mask, und, inv):
        a.setflags(write=False)
    return CageRegion(mask, und, inv, box, N, queries)


_PENDING, _CAPTURED, _ESCAPES, _UNDECIDED, _INVALID = 0, 1, 2, 3, 4
#: Largest displacement (fraction of D) of a part point between the poses of a reused escape path.
REUSE_STEP = 0.002
#: Smallest block (pixels) tried as one eroded query before its pixels are queried one by one.
MIN_BLOCK = 2
#: Queries start from the final partition of the last decided query of the same block size.
SEED_PARTITION = True
#: Escape paths a tile shares with the later tiles of its process (most recent kept).
SHARED_PATHS = 64
_SHARED: dict[Any, tuple[tuple[_PartShapes, _PartShapes], list[tuple[Any, Any]]]] = {}


def _shared(probe: Scene, args: tuple[Any, ...]) -> tuple[tuple[_PartShapes, _PartShapes], list[tuple[Any, Any]]]:
    """What every tile of one raster shares in this process: the shapes and fixed-robot unions, and
    the escape paths found so far (valid for any free robot they clear: same part, fixed robots,
    radius and obstacles, which make the key)."""
    V, R, r, obst = args[:4]
    key = (np.asarray(V).tobytes(), np.asarray(R, dtype=float).tobytes(), float(r), tuple(np.asarray(o).tobytes() for o in obst))
    got = _SHARED.get(key)
    if got is None:
        _SHARED.clear()  # one raster's unions at a time
        got = ((_PartShapes(probe), _PartShapes(probe)), [])
        _SHARED[key] = got
    return got


class _Tile:
    """One tile's state: pixel codes, shared shapes and the escape paths found so far."""

    def __init__(self, args: tuple[Any, ...], origin: tuple[int, int]) -> None:
        V, R, r, obst, box, N, tol, budget = args
        self.fixed = np.asarray(R, dtype=float).reshape(-1, 2)
        self.r, self.obst, self.tol, self.budget = r, obst, tol, budget
        j0, i0 = origin
        self.j0, self.i0 = j0, i0
        h, w = min(TILE, N - j0), min(TILE, N - i0)
        c = _centres(box, N)[j0 : j0 + h, i0 : i0 + w]
        self.centres = c
        self.pitch = ((box[2] - box[0]) / N, (box[3] - box[1]) / N)
        self.codes = np.zeros((h, w), dtype=np.int8)
        probe = Scene.build(V, np.vstack([self.fixed, [[1e3 * (1 + abs(box[2])), 0.0]]]), r, obst)
        self.probe = probe
        self.V = V
        P = probe.polygon
        pts = c.reshape(-1, 2)
        sd = P.signed_distance(pts)
        self.codes[(sd < r - probe.contact_tol).reshape(h, w)] = _INVALID
        self.shapes, self.shared_paths = _shared(probe, args)
        self.queries = 0
        self.paths: list[tuple[Any, Any]] = list(self.shared_paths)
        if self.paths:
            self.apply_paths()
        #: final partition of the last decided query per erosion η (the next one starts from it)
        self.seeds: dict[float, NDArray[np.float64]] = {}

    def scene(self, c: NDArray[np.float64]) -> Scene:
        sc = Scene(self.probe.polygon, np.vstack([self.fixed, c[None, :]]), self.r, self.probe.obstacles)
        sc.__dict__.update({k: self.probe.__dict__[k] for k in ("local", "rho", "part0", "obstacle_geoms", "start_part") if k in self.probe.__dict__})
        return sc

    def verify(self, c: NDArray[np.float64], eta: float) -> Any:
        sc = self.scene(c)
        extra = np.zeros(len(sc.robots))
        extra[-1] = eta
        tol = max(self.tol, 2.0 * eta / sc.D) if eta > 0 else self.tol
        self.queries += 1
        seed = self.seeds.get(eta) if SEED_PARTITION else None
        v = _verify(sc, tol, self.budget, extra if eta > 0 else None, self.shapes, fixed=len(self.fixed), thetas=seed)
        if v.status != CageStatus.UNDECIDED:
            self.seeds[eta] = np.asarray(v.graph.thetas, dtype=float)
        return v

    def add_path(self, path: NDArray[np.float64]) -> None:
        sc = self.probe
        # finer poses: the clearance asked of other pixels' discs shrinks with the step
        poses = subdivide(np.asarray(path, dtype=float), REUSE_STEP * sc.D, sc.rho)
        parts = shapely.polygons(placed_many(sc, poses))
        step = float(np.max(np.hypot(*np.diff(poses[:, :2], axis=0).T) + sc.rho * np.abs(np.diff(poses[:, 2])))) if len(poses) > 1 else 0.0
        swept = shapely.STRtree(parts)  # nearest-pose distances without the union of the poses
        final = shapely.MultiPoint(placed_many(sc, poses[-1:])[0]).convex_hull
        self.paths.append((swept, (final, 0.5 * step)))
        self.shared_paths.append(self.paths[-1])
        del self.shared_paths[:-SHARED_PATHS]
        self.apply_paths(len(self.paths) - 1)

    def apply_paths(self, start: int = 0) -> None:
        pend = self.codes == _PENDING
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
            ok = dist >= self.r + half + self.probe.contact_tol
            if ok.any():
                # the final pose must stay hull-disjoint with the new robot in the hull
                hulls = [shapely.MultiPoint(np.vstack([self.fixed, q[None, :]])).convex_hull for q in p[ok]]
                ok2 = shapely.distance(final, np.array(hulls, dtype=object)) > self.r
                idx = np.flatnonzero(todo)[np.flatnonzero(ok)[ok2]]
                hit[idx] = True
        sub = self.codes[pend]
        sub[hit] = _ESCAPES
        self.codes[pend] = sub

    def block(self, j: int, i: int, size: int) -> None:
        h, w = self.codes.shape
        sl = (slice(j, min(j + size, h)), slice(i, min(i + size, w)))
        if not (self.codes[sl] == _PENDING).any():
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
        sd = self.probe.polygon.signed_distance(c[None, :])[0]
        # a block holding a pixel already known to escape (or undecided) cannot be proved captured
        mixed = bool(np.isin(self.codes[sl], (_ESCAPES, _UNDECIDED)).any())
        if not mixed and cj * ci >= MIN_BLOCK and sd - self.r > eta + self.probe.contact_tol:
            # the centre and its η-disc are valid placements
            v = self.verify(c, eta)
            if v.status == CageStatus.CAPTURED:
                s = self.codes[sl]
                s[s == _PENDING] = _CAPTURED
                self.codes[sl] = s
                return
            if v.status == CageStatus.ESCAPES:
                self.add_path(v.path)
                if not (self.codes[sl] == _PENDING).any():
                    return
        half = (size + 1) // 2
        for dj in (0, half):
            for di in (0, half):
                if dj < cj and di < ci:
                    self.block(j + dj, i + di, half)

    def _record(self, v: Any, sl: tuple[slice, slice]) -> None:
        if v.status == CageStatus.CAPTURED:
            self.codes[sl] = _CAPTURED
        elif v.status == CageStatus.ESCAPES:
            self.codes[sl] = _ESCAPES
            self.add_path(v.path)
        else:
            self.codes[sl] = _UNDECIDED


def _tile(args: tuple[Any, ...], origin: tuple[int, int]) -> tuple[int, int, NDArray[np.int8], int]:
    """Decide one tile (top-level task of the pool)."""
    t = _Tile(args, origin)
    # the escape at the fixed robots alone (free robot far away) is shared by most far pixels
    h, w = t.codes.shape
    t.block(0, 0, max(h, w))
    return t.j0, t.i0, t.codes, t.queries


def _sizes_ok(N: int) -> bool:  # pragma: no cover - kept for symmetry with region.py
    return 2 <= N <= MAX_CAGE_RESOLUTION and math.isfinite(N)
