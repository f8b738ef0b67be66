"""``escape_energy_map``: the escape energy over placements of one robot (the others fixed), as a raster.

The energy analogue of :func:`analytic.cage_region`. Every pixel is one
:func:`analytic.escape_energy` problem on the same part, radius, field and fixed robots, so the
buffered part shapes and, per orientation slice, the union of the fixed robots' (and the
obstacles') configuration obstacles are computed once per tile and shared by all its pixels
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

from .energy import EnergyStatus, _check_field, _energy
from .raster import check_resolution, fixed_robots, raster_box, run_tiles, tile_origins
from .scene import Scene
from .slices import _PartShapes
from .verify import DEFAULT_BUDGET, _check_tolerance

__all__ = ["ENERGY_TILE", "MAX_ENERGY_RESOLUTION", "EnergyMap", "escape_energy_map"]

#: Largest raster side.
MAX_ENERGY_RESOLUTION = 256
#: Tile side (pixels) of the parallel split.
ENERGY_TILE = 8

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
        return _centres(self.bounds, self.resolution)


def _centres(box: tuple[float, float, float, float], N: int) -> NDArray[np.float64]:
    xs = box[0] + (np.arange(N) + 0.5) * (box[2] - box[0]) / N
    ys = box[1] + (np.arange(N) + 0.5) * (box[3] - box[1]) / N
    X, Y = np.meshgrid(xs, ys)
    return np.stack([X, Y], axis=-1)


def escape_energy_map(
    polygon: Any,
    robots: ArrayLike,
    radius: float = 0.0,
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
) -> EnergyMap:
    """Rasterise :func:`analytic.escape_energy` over placements of one robot, the others fixed.

    Parameters
    ----------
    polygon : Polygon or (n, 2) array
    robots : (k, 2) float
        With ``free=None`` all are fixed and the free robot is one more; with ``free=i``,
        robot ``i`` is the free one (its given position ignored).
    radius : float
        Radius of every robot.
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
        Called after each tile.

    Returns
    -------
    EnergyMap
    """
    tol, budget = _check_tolerance(tolerance, budget)
    f = _check_field(field)
    R = fixed_robots(robots, free)
    N = check_resolution(resolution, MAX_ENERGY_RESOLUTION)
    probe = Scene.build(polygon, np.vstack([R, [[1e3, 1e3]]]) if len(R) else [[1e3, 1e3]], radius, obstacles)
    P = probe.polygon
    box = raster_box(P, probe.radius, bounds)
    tiles = tile_origins(N, ENERGY_TILE)
    args = (P.vertices.copy(), R, float(probe.radius), [o.copy() for o in probe.obstacles], box, N, f, tol, budget)
    lower = np.full((N, N), np.nan)
    upper = np.full((N, N), np.nan)
    status = np.full((N, N), _INVALID, dtype=np.int8)
    evaluations = 0
    for j0, i0, lo, hi, st, ev in run_tiles(_energy_tile, args, tiles, workers, executor, progress):
        h, w = st.shape
        lower[j0 : j0 + h, i0 : i0 + w] = lo
        upper[j0 : j0 + h, i0 : i0 + w] = hi
        status[j0 : j0 + h, i0 : i0 + w] = st
        evaluations += ev
    for a in (lower, upper, status):
        a.setflags(write=False)
    fro = f.copy()
    fro.setflags(write=False)
    return EnergyMap(lower, upper, status, box, N, fro, float(np.hypot(*f)) * P.diameter, evaluations)


def _energy_tile(args: tuple[Any, ...], origin: tuple[int, int]) -> tuple[int, int, NDArray[np.float64], NDArray[np.float64], NDArray[np.int8], int]:
    """One tile of the map (top-level task of the pool): pixels share the part shapes and fixed-robot unions."""
    V, R, r, obst, box, N, f, tol, budget = args
    j0, i0 = origin
    h, w = min(ENERGY_TILE, N - j0), min(ENERGY_TILE, N - i0)
    c = _centres(box, N)[j0 : j0 + h, i0 : i0 + w]
    fixed = np.asarray(R, dtype=float).reshape(-1, 2)
    probe = Scene.build(V, np.vstack([fixed, [[1e3 * (1 + abs(box[2])), 0.0]]]), r, obst)
    shapes = (_PartShapes(probe), _PartShapes(probe))
    lo = np.full((h, w), np.nan)
    hi = np.full((h, w), np.nan)
    st = np.full((h, w), _INVALID, dtype=np.int8)
    sd = probe.polygon.signed_distance(c.reshape(-1, 2)).reshape(h, w)
    ev = 0
    for jj in range(h):
        for ii in range(w):
            if sd[jj, ii] < r - probe.contact_tol:
                continue
            sc = Scene(probe.polygon, np.vstack([fixed, c[jj, ii][None, :]]), r, probe.obstacles)
            sc.__dict__.update({k: probe.__dict__[k] for k in ("local", "rho", "part0", "obstacle_geoms", "start_part") if k in probe.__dict__})
            res = _energy(sc, f, tol, budget, shapes, fixed=len(fixed))
            lo[jj, ii], hi[jj, ii] = res.lower, res.upper
            st[jj, ii] = {EnergyStatus.BOUNDED: _BOUNDED, EnergyStatus.INFINITE: _INFINITE, EnergyStatus.GAP: _GAP}[res.status]
            ev += res.evaluations
    return j0, i0, lo, hi, st, ev
