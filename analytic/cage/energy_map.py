"""``escape_energy_map``: the escape energy over placements of one robot (the others fixed), as a raster.

The energy analogue of :func:`analytic.cage_region`. Every pixel is one
:func:`analytic.escape_energy` problem on the same part, radius, field and fixed robots, so the
buffered part shapes and, per orientation slice, the union of the fixed robots' (and the
obstacles') configuration obstacles are computed once and shared by the pixels of every tile
a process runs: they are cached on the one :class:`~analytic.cage.part.Part` of the map
(:class:`~analytic.cage.slices.SliceGraph` ``fixed``); only the free robot's piece and the
energy cap change from pixel to pixel. Tiles run on a process pool (``workers``) or any
:class:`concurrent.futures.Executor` (e.g. Ray-backed); ``progress(done, total)`` is called as
tiles finish.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .energy import EnergyStatus, check_field, escape_energy_scene
from .evaluators import SliceEvaluator, evaluator_of
from .raster import check_resolution, fixed_robots, pixel_centres, raster_box, run_tiles, tile_origins
from .scene import Scene
from .verify import DEFAULT_BUDGET, check_tolerance

__all__ = ["ENERGY_TILE", "MAX_ENERGY_RESOLUTION", "EnergyMap", "energy_tile", "escape_energy_map"]

#: Largest raster side.
MAX_ENERGY_RESOLUTION = 256
#: Largest tile side (pixels) of the parallel split.
ENERGY_TILE = 8


def energy_tile(N: int) -> int:
    """Tile side for an ``N × N`` map: :data:`ENERGY_TILE`, smaller for small maps so that there
    are at least 16 tiles (progress advances as tiles finish; each pixel's result does not
    depend on the tiling).

    >>> energy_tile(64), energy_tile(16), energy_tile(8), energy_tile(3)
    (8, 4, 2, 1)
    """
    return max(1, min(ENERGY_TILE, -(-int(N) // 4)))

_BOUNDED, _INFINITE, _GAP, _INVALID = 0, 1, 2, 3


@dataclass(frozen=True, eq=False)
class EnergyMap:
    """Escape energy per placement of the free robot.

    Attributes
    ----------
    lower, upper : (N, N) float
        The bounds of :func:`analytic.escape_energy` at each pixel centre
        ``(xmin + (i+½)dx, ymin + (j+½)dy)`` (row 0 at ``ymin``); ``inf`` where caged, NaN where
        the free robot would overlap the part.
    status : (N, N) int8
        0 bounded, 1 infinite (caged), 2 gap, 3 invalid placement.
    bounds : (xmin, ymin, xmax, ymax)
    resolution : int
    field : (2,) float
    scale : float
        ``g · D``.
    evaluations : int
        Slice evaluations spent over all pixels.
    """

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    status: NDArray[np.int8]
    bounds: tuple[float, float, float, float]
    resolution: int
    field: NDArray[np.float64]
    scale: float
    evaluations: int

    @property
    def invalid(self) -> NDArray[np.bool_]:
        return np.asarray(self.status == _INVALID, dtype=bool)

    @property
    def caged(self) -> NDArray[np.bool_]:
        return np.asarray(self.status == _INFINITE, dtype=bool)

    @property
    def bounded(self) -> NDArray[np.bool_]:
        return np.asarray(self.status == _BOUNDED, dtype=bool)

    def pixel_centres(self) -> NDArray[np.float64]:
        """(N, N, 2) float: the free robot's position at each pixel."""
        return pixel_centres(self.bounds, self.resolution)


def escape_energy_map(
    polygon: Any,
    robots: ArrayLike,
    radius: float | None = None,
    *,
    free: int | None = None,
    field: ArrayLike = (0.0, -1.0),
    bounds: Sequence[float] | None = None,
    resolution: int = 32,
    obstacles: Sequence[Any] = (),
    tolerance: float = 0.02,
    budget: int = DEFAULT_BUDGET,
    workers: int = 1,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    evaluator: SliceEvaluator | str | None = None,
) -> EnergyMap:
    """Rasterise :func:`analytic.escape_energy` over placements of one robot, the others fixed.

    Parameters
    ----------
    polygon : Part, Polygon or (n, 2) array
        Anywhere in the plane. A :class:`~analytic.cage.Part` shares its cached shapes.
    robots : (k, 2) float
        With ``free=None`` all are fixed and the free robot is one more; with ``free=i``,
        robot ``i`` is the free one (its given position ignored).
    radius : float, optional
        Radius of every robot (default 0, or the ``Part``'s radius).
    field : (2,) float
        As for :func:`analytic.escape_energy`.
    bounds : (xmin, ymin, xmax, ymax), optional
        Raster box; default the part's bounding box grown by ``0.6 D + r``.
    resolution : int
        Pixels per side (2 … :data:`MAX_ENERGY_RESOLUTION`).
    obstacles, tolerance, budget
        As for :func:`analytic.escape_energy` (``budget`` per pixel).
    workers : int
        Processes (1: in this process).
    executor : concurrent.futures.Executor, optional
        Runs the tiles instead of a new process pool.
    progress : callable(done, total), optional
        Called as tiles finish: ``done`` tiles of ``total`` (tiles of ``energy_tile(N)`` ×
        ``energy_tile(N)`` pixels, at most :data:`ENERGY_TILE`).
    evaluator : SliceEvaluator or str, optional
        As for :func:`analytic.verify_cage`.

    Returns
    -------
    EnergyMap
    """
    tol, budget = check_tolerance(tolerance, budget)
    f = check_field(field)
    ev = evaluator_of(evaluator)
    R = fixed_robots(robots, free)
    N = check_resolution(resolution, MAX_ENERGY_RESOLUTION)
    base = Scene.build(polygon, R, radius, obstacles, allow_empty=True)  # the fixed robots (maybe none)
    P = base.polygon
    box = raster_box(P, base.radius, bounds)
    size = energy_tile(N)
    tiles = tile_origins(N, size)
    args = (base, box, N, size, f, tol, budget, ev)
    lower = np.full((N, N), np.nan)
    upper = np.full((N, N), np.nan)
    status = np.full((N, N), _INVALID, dtype=np.int8)
    evaluations = 0
    for j0, i0, lo, hi, st, spent in run_tiles(_energy_tile, args, tiles, workers, executor, progress):
        h, w = st.shape
        lower[j0 : j0 + h, i0 : i0 + w] = lo
        upper[j0 : j0 + h, i0 : i0 + w] = hi
        status[j0 : j0 + h, i0 : i0 + w] = st
        evaluations += spent
    for a in (lower, upper, status):
        a.setflags(write=False)
    fro = f.copy()
    fro.setflags(write=False)
    return EnergyMap(lower, upper, status, box, N, fro, float(np.hypot(*f)) * P.diameter, evaluations)


def _energy_tile(args: tuple[Any, ...], origin: tuple[int, int]) -> tuple[int, int, NDArray[np.float64], NDArray[np.float64], NDArray[np.int8], int]:
    """One tile of the map (top-level task of the pool): pixels share the part's shapes and fixed-robot unions."""
    base, box, N, size, f, tol, budget, ev = args
    j0, i0 = origin
    h, w = min(size, N - j0), min(size, N - i0)
    c = pixel_centres(box, N)[j0 : j0 + h, i0 : i0 + w]
    fixed = base.robots
    lo = np.full((h, w), np.nan)
    hi = np.full((h, w), np.nan)
    st = np.full((h, w), _INVALID, dtype=np.int8)
    valid = base.part.valid_placements(c.reshape(-1, 2)).reshape(h, w)
    ev_count = 0
    for jj in range(h):
        for ii in range(w):
            if not valid[jj, ii]:
                continue
            sc = base.with_robots(np.vstack([fixed, c[jj, ii][None, :]]), check=False)
            res = escape_energy_scene(sc, f, tol, budget, fixed=len(fixed), evaluator=ev)
            lo[jj, ii], hi[jj, ii] = res.lower, res.upper
            st[jj, ii] = {EnergyStatus.BOUNDED: _BOUNDED, EnergyStatus.INFINITE: _INFINITE, EnergyStatus.GAP: _GAP}[res.status]
            ev_count += res.evaluations
    return j0, i0, lo, hi, st, ev_count
