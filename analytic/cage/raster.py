"""What the placement rasters share (:func:`~analytic.cage.cage_region`, :func:`~analytic.cage.escape_energy_map`).

The checks of the fixed robots, the resolution and the box, the pixel-centre grid, and the
tile runner (in this process, on a new process pool, or on any
:class:`concurrent.futures.Executor`). On several workers the tiles go out in a few chunks
per worker, so that the tiles of one chunk share one unpickled
:class:`~analytic.cage.part.Part` (its cached shapes) as the tiles of a serial run do. A
chunk takes tiles spread over the raster (:func:`spread_chunks`), not a run of consecutive ones:
the costly tiles of a raster (those on the boundary of a region) lie together, and these chunks
spread them over the workers. Each tile depends on its own pixels only, so the raster is the same for any
split.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputShapeError, ProblemSizeError
from ..polygon import Polygon, as_points

__all__ = ["fixed_robots", "check_resolution", "raster_box", "pixel_centres", "tile_origins", "run_tiles", "spread_chunks", "CHUNKS_PER_WORKER"]

T = TypeVar("T")
Box = tuple[float, float, float, float]

#: Chunks of tiles per worker of a process pool made by :func:`run_tiles` (load balance against sharing).
CHUNKS_PER_WORKER = 4


def pixel_centres(box: Box, N: int) -> NDArray[np.float64]:
    """(N, N, 2) float: the centres ``(xmin + (i+½)dx, ymin + (j+½)dy)`` at ``[j, i]`` (row 0 at ``ymin``)."""
    xmin, ymin, xmax, ymax = box
    xs = xmin + (np.arange(N) + 0.5) * (xmax - xmin) / N
    ys = ymin + (np.arange(N) + 0.5) * (ymax - ymin) / N
    X, Y = np.meshgrid(xs, ys)
    return np.stack([X, Y], axis=-1)


def fixed_robots(robots: ArrayLike, free: int | None) -> NDArray[np.float64]:
    """The fixed robots, ``(k, 2)``: all of ``robots``, or all but robot ``free`` (the free one).

    Raises
    ------
    InputShapeError
        ``free`` does not index one of the robots.
    """
    R = np.asarray(robots, dtype=float).reshape(-1, 2) if np.size(robots) else np.zeros((0, 2))
    if free is None:
        return R
    if not (isinstance(free, (int, np.integer)) and 0 <= int(free) < len(R)):
        raise InputShapeError(f"free should index one of the {len(R)} robots, got {free!r}", expected=f"0..{len(R) - 1}", got=free)
    return np.delete(R, int(free), axis=0)


def check_resolution(resolution: Any, limit: int) -> int:
    """``resolution`` as an int in ``[2, limit]``.

    Raises
    ------
    InputShapeError
        Not an integer >= 2.
    ProblemSizeError
        Above ``limit``.
    """
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or int(resolution) < 2:
        raise InputShapeError(f"resolution should be an integer >= 2, got {resolution!r}", expected="int >= 2", got=resolution)
    N = int(resolution)
    if N > limit:
        raise ProblemSizeError(f"resolution {N} exceeds {limit}", size=N, limit=limit)
    return N


def raster_box(P: Polygon, radius: float, bounds: Sequence[float] | None) -> Box:
    """The raster box: ``bounds`` checked, or the part's bounding box grown by ``0.6 D + r``.

    Raises
    ------
    InputShapeError
        ``bounds`` is not ``(xmin, ymin, xmax, ymax)`` with ``xmin < xmax``, ``ymin < ymax``.
    """
    if bounds is None:
        xmin, ymin, xmax, ymax = P.bounds
        pad = 0.6 * P.diameter + radius
        return (xmin - pad, ymin - pad, xmax + pad, ymax + pad)
    b = as_points(np.asarray(bounds, dtype=float).reshape(-1, 2), "bounds")
    if b.shape != (2, 2) or not (b[1, 0] > b[0, 0] and b[1, 1] > b[0, 1]):
        raise InputShapeError(
            f"bounds should be (xmin, ymin, xmax, ymax) with xmin < xmax, ymin < ymax, got {list(bounds)}",
            expected="(xmin, ymin, xmax, ymax)",
            got=list(bounds),
        )
    return (float(b[0, 0]), float(b[0, 1]), float(b[1, 0]), float(b[1, 1]))


def tile_origins(N: int, size: int) -> list[tuple[int, int]]:
    """``(row, column)`` of the first pixel of each ``size × size`` tile of an ``N × N`` raster."""
    return [(j0, i0) for j0 in range(0, N, size) for i0 in range(0, N, size)]


def spread_chunks(tiles: Sequence[tuple[int, int]], n: int) -> list[list[tuple[int, int]]]:
    """The tiles in ``n`` chunks: the tile in tile row ``a``, tile column ``b`` goes to chunk
    ``(a + 3b) mod n`` (each chunk in tile order; empty chunks dropped).

    The eight neighbours of a tile land in chunks other than its own (for ``n ≥ 5``), so a
    cluster of costly tiles (those on a region's boundary lie together) is spread over the
    workers, unlike chunks of consecutive tiles (a row of tiles), every ``n``-th tile (a column
    of tiles when ``n`` divides the row length) or anti-diagonals (a cluster along one).
    """
    rows = {j: a for a, j in enumerate(sorted({t[0] for t in tiles}))}
    cols = {i: b for b, i in enumerate(sorted({t[1] for t in tiles}))}
    out: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for t in tiles:
        out[(rows[t[0]] + 3 * cols[t[1]]) % n].append(t)
    return [c for c in out if c]


def _chunk(fn: Callable[[Any, tuple[int, int]], T], args: Any, tiles: Sequence[tuple[int, int]]) -> list[T]:
    """``fn(args, tile)`` for each tile of a chunk (one task of a pool: ``args`` unpickled once)."""
    return [fn(args, t) for t in tiles]


def run_tiles(
    fn: Callable[[Any, tuple[int, int]], T],
    args: Any,
    tiles: Sequence[tuple[int, int]],
    workers: int,
    executor: Executor | None,
    progress: Callable[[int, int], None] | None,
) -> Iterator[T]:
    """``fn(args, tile)`` for every tile; ``progress(done, total)`` as tiles finish.

    In this process when ``executor`` is None and ``workers <= 1``; otherwise on ``executor`` or
    on a process pool of ``workers`` made (and shut down) here. With ``workers > 1`` the tiles go
    out in :data:`CHUNKS_PER_WORKER` chunks per worker (one task each, so the tiles of a chunk
    share one unpickled ``args``), made by :func:`spread_chunks` (the costly neighbouring tiles
    spread over the chunks), and the results are yielded chunk after
    chunk (so not in tile order: each names its tile, callers place it by its origin). With an
    executor and ``workers <= 1``, one task per tile, in tile order.
    """
    total = len(tiles)

    def report(done: int) -> None:
        if progress is not None:
            progress(done, total)

    if executor is None and workers <= 1:
        for done, t in enumerate(tiles, 1):
            yield fn(args, t)
            report(done)
        return
    own = executor is None
    ex = executor if executor is not None else ProcessPoolExecutor(max_workers=int(workers))
    chunks = spread_chunks(tiles, min(total, CHUNKS_PER_WORKER * int(workers))) if workers > 1 else [[t] for t in tiles]
    try:
        futures = [ex.submit(_chunk, fn, args, c) for c in chunks]
        done = 0
        for fut in futures:  # in submission order: an executor's futures may run only when asked (TileRunner)
            for out in fut.result():
                done += 1
                yield out
                report(done)
    finally:
        if own:
            ex.shutdown()
