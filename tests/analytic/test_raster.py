"""The shared raster runner: chunks that spread costly neighbouring tiles, every tile once, any executor."""

from __future__ import annotations

import itertools
from concurrent.futures import Executor, Future
from typing import Any, Callable

import numpy as np
import pytest

from analytic import Polygon, cage_region
from analytic.cage import region
from analytic.cage.quality_map import quality_map
from analytic.cage.raster import CHUNKS_PER_WORKER, run_tiles, spread_chunks, tile_origins


@pytest.mark.parametrize("N, size, n", [(64, 16, 8), (128, 8, 8), (40, 8, 5), (96, 16, 12), (17, 4, 7), (8, 8, 4)])
def test_spread_chunks_hold_every_tile_once_and_part_neighbours(N, size, n):
    tiles = tile_origins(N, size)
    chunks = spread_chunks(tiles, n)
    flat = [t for c in chunks for t in c]
    assert sorted(flat) == sorted(tiles) and len(flat) == len(tiles)
    assert len(chunks) <= n and all(chunks)
    assert all(c == sorted(c) for c in chunks)  # each chunk in tile order
    where = {t: k for k, c in enumerate(chunks) for t in c}
    if n >= 5:
        for (j, i), k in where.items():
            for dj, di in itertools.product((-size, 0, size), repeat=2):
                nb = (j + dj, i + di)
                if (dj or di) and nb in where:
                    assert where[nb] != k, (j, i, nb)


def _square_tile(args: Any, origin: tuple[int, int]) -> tuple[tuple[int, int], int]:
    return origin, args * (origin[0] + 1) * (origin[1] + 2)


class _LazyExecutor(Executor):
    """Futures that run only when their result is asked for (as the CLI's in-process TileRunner)."""

    def __init__(self) -> None:
        self.calls = 0

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        outer = self

        class Lazy(Future):  # type: ignore[type-arg]
            def result(self, timeout: float | None = None) -> Any:
                if not self.done():
                    outer.calls += 1
                    self.set_result(fn(*args, **kwargs))
                return super().result(timeout)

        return Lazy()


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_run_tiles_gives_every_tile_once_on_any_executor(workers):
    tiles = tile_origins(40, 8)
    seen: list[tuple[int, int]] = []
    ex = _LazyExecutor()
    out = dict(run_tiles(_square_tile, 3, tiles, workers, ex, lambda d, t: seen.append((d, t))))
    assert out == {t: 3 * (t[0] + 1) * (t[1] + 2) for t in tiles}
    assert seen == [(d, len(tiles)) for d in range(1, len(tiles) + 1)]
    # one task per chunk: CHUNKS_PER_WORKER per worker on several workers, one per tile otherwise
    assert ex.calls == (min(len(tiles), CHUNKS_PER_WORKER * workers) if workers > 1 else len(tiles))


def test_run_tiles_on_a_process_pool_matches_this_process():
    tiles = tile_origins(24, 8)
    here = dict(run_tiles(_square_tile, 5, tiles, 1, None, None))
    pool = dict(run_tiles(_square_tile, 5, tiles, 2, None, None))
    assert here == pool


def test_cage_region_counts_its_work_the_same_on_any_worker_count(monkeypatch):
    # small tiles (forked workers inherit the patched module), so that the raster has several
    monkeypatch.setattr(region, "TILE", 2)
    sq = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)]
    box = (0.3, 1.05, 0.7, 1.85)
    one = cage_region(sq, robots, 0.0, bounds=box, resolution=4)
    two = cage_region(sq, robots, 0.0, bounds=box, resolution=4, workers=2)
    assert one.mask.any() and one.escapes.any()
    assert np.array_equal(one.mask, two.mask) and np.array_equal(one.undecided, two.undecided)
    assert one.queries == two.queries >= 1
    assert one.evaluations == two.evaluations >= one.queries


def test_quality_map_progress_counts_pixels_on_two_workers():
    sq = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]
    calls: list[tuple[int, int]] = []
    N = 9
    # far from the part: every pixel is closed by the fixed robots' own path (cheap)
    box = (1.8, 1.8, 2.8, 2.8)
    m = quality_map(sq, robots, 0.05, resolution=N, bounds=box, tolerance=0.05, workers=2, progress=lambda d, t: calls.append((d, t)))
    assert m.lower.shape == (N, N) and not m.invalid.any()
    done = [d for d, _ in calls]
    assert all(t == N * N for _, t in calls)
    assert done == sorted(done) and done[-1] == N * N and len(set(done)) == len(done)
    # each step is one tile's pixels: 8 × 8, 8 × 1, 1 × 8 or 1 × 1
    assert sorted(np.diff([0] + done).tolist()) == [1, 8, 8, 64]
