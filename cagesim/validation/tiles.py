"""Running the tiles of a placement raster so that Ctrl-C stops it and ``--resume`` continues it.

:func:`analytic.cage_region` and :func:`analytic.escape_energy_map` hand their tiles to any
:class:`concurrent.futures.Executor`. :class:`TileRunner` is the executor the CLI gives them:

- it runs the tiles in this process (lazily, one per ``result()``), on a local process pool
  whose workers ignore SIGINT, or on Ray;
- leaving it on an exception (Ctrl-C included) cancels the queued tiles and kills the pool's
  processes (Ray: cancels its tasks), so the command exits at once instead of waiting for
  every submitted tile;
- it reports ``progress(done_pixels, total_pixels)`` as tiles *finish* (in any order), so a bar
  advances with the work, not with the in-order tile stream;
- with a :class:`TileStore` every finished tile is written atomically (``.npz`` written to a
  temporary name, then renamed) and a resumed run takes the stored tiles instead of
  recomputing them: the raster is the same as an uninterrupted run's.

The store keys tiles by a hash of the tile function and its whole argument tuple (part,
robots, radius, box, resolution, tolerance, budget), so tiles of different inputs are never
mixed.

Examples
--------
>>> def double(args, tile):
...     return tile[0], tile[1], 2 * args
>>> with TileRunner(workers=1) as ex:
...     ex.submit(double, 21, (0, 0)).result()
(0, 0, 42)
"""

from __future__ import annotations

import hashlib
import multiprocessing
import os
import pickle
import shutil
import signal
import threading
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from pathlib import Path
from typing import Any, Callable

import numpy as np

from cagesim.errors import ResumeError

__all__ = ["TileRunner", "TileStore", "tile_pixels"]

Progress = Callable[[int, int], None]


def tile_pixels(N: int, size: int) -> Callable[[tuple[int, int]], int]:
    """Pixels of the ``size × size`` tile at ``(row, column)`` of an ``N × N`` raster (edge tiles are smaller)."""

    def pixels(origin: tuple[int, int]) -> int:
        j0, i0 = origin
        return max(0, min(size, N - int(j0))) * max(0, min(size, N - int(i0)))

    return pixels


class _LazyFuture(Future):  # type: ignore[type-arg]
    """A future computed in this process when its result is first asked for."""

    def __init__(self, fn: Callable[..., Any], args: tuple[Any, ...]) -> None:
        super().__init__()
        self._call = (fn, args)

    def result(self, timeout: float | None = None) -> Any:
        if not self.done():
            fn, args = self._call
            self.set_running_or_notify_cancel()
            try:
                value = fn(*args)
            except Exception as exc:  # noqa: BLE001 - stored like a pool's worker would
                self.set_exception(exc)
            else:
                self.set_result(value)
        return super().result(timeout)


def _worker_init() -> None:
    # The driver handles Ctrl-C (it kills the pool); a worker must neither die with a
    # KeyboardInterrupt traceback nor inherit the driver's SIGTERM handler.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _kill_pool(pool: ProcessPoolExecutor) -> None:
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.kill()
    for p in procs:
        p.join(timeout=2)


class TileStore:
    """A folder of finished tiles, one ``.npz`` per tile, written atomically.

    Parameters
    ----------
    folder : Path
    resume : bool
        True: keep the tiles already there (the folder must exist: nothing to resume is an
        error); False: start empty (a stale folder is cleared).
    layout : optional
        What else decides a tile's pixels beside the tile function's arguments, e.g. the tile
        size (``cagesim cage --region`` passes ``analytic.cage.region.TILE``): part of the key, so
        tiles of another layout (an older release's 16 × 16 tiles) are never taken.

    Raises
    ------
    ResumeError
        ``resume`` and no folder, or (at the first tile) the stored tiles belong to other inputs.
    """

    def __init__(self, folder: str | Path, *, resume: bool, layout: Any = None) -> None:
        self.folder = Path(folder)
        self.resume = resume
        self.layout = layout
        self.reused = 0
        self._key: str | None = None
        if resume:
            if not self.folder.is_dir():
                raise ResumeError(self.folder, "no saved tiles there (nothing to resume; run once without --resume)")
        else:
            if self.folder.exists():
                shutil.rmtree(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def bind(self, fn: Callable[..., Any], args: Any) -> None:
        """Key the store to ``fn(args, ·)``; a resumed store must hold tiles of the same inputs."""
        if self._key is not None:
            return
        key = (fn.__module__, fn.__qualname__, args) if self.layout is None else (fn.__module__, fn.__qualname__, args, self.layout)
        digest = hashlib.sha256(pickle.dumps(key, protocol=4)).hexdigest()[:20]
        stamp = self.folder / "inputs.sha256"
        if self.resume and stamp.exists() and stamp.read_text().strip() != digest:
            raise ResumeError(
                self.folder,
                "the saved tiles were computed for other inputs (scenario, resolution, tolerance, robot or tile layout changed); "
                "run without --resume",
            )
        _atomic_write(stamp, digest.encode())
        self._key = digest

    def _path(self, origin: tuple[int, int]) -> Path:
        return self.folder / f"tile-{int(origin[0])}-{int(origin[1])}.npz"

    def load(self, origin: tuple[int, int]) -> tuple[Any, ...] | None:
        """The stored result of the tile at ``origin``, or None."""
        path = self._path(origin)
        if not path.exists():
            return None
        with np.load(path, allow_pickle=False) as z:
            items = [z[f"r{k}"] for k in range(len(z.files))]
        self.reused += 1
        return tuple(a.item() if a.ndim == 0 else a for a in items)

    def save(self, origin: tuple[int, int], result: tuple[Any, ...]) -> None:
        """Store one tile's result (a tuple of numbers and arrays) atomically."""
        path = self._path(origin)
        tmp = path.with_name(path.name + f".{os.getpid()}.{threading.get_ident()}.tmp")
        with open(tmp, "wb") as fh:
            np.savez(fh, **{f"r{k}": np.asarray(v) for k, v in enumerate(result)})  # type: ignore[arg-type]
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)

    def tiles(self) -> int:
        """Number of tiles stored."""
        return len(list(self.folder.glob("tile-*.npz")))

    def remove(self) -> None:
        """Delete the folder (after a finished raster)."""
        shutil.rmtree(self.folder, ignore_errors=True)


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


class TileRunner(Executor):
    """The executor of a raster's tiles; a context manager that cancels everything on error.

    Parameters
    ----------
    workers : int
        1: in this process, tile by tile as the raster asks for them; > 1: a new local
        process pool of that many workers.
    ray : RayBackend, optional
        Run the tiles as Ray tasks instead (``workers`` is then ignored).
    store : TileStore, optional
        Keep finished tiles and reuse stored ones.
    pixels : callable(origin) -> int, optional
        Weight of a tile in the progress count (default 1 per tile).
    total : int
        Total weight (pixels of the raster) for ``progress``.
    progress : callable(done, total), optional
        Called (from any thread) whenever a tile finishes or is taken from the store.

    Submitted calls must look like ``fn(args, origin)`` or ``fn(tile_fn, args, origins)`` (the
    two forms :func:`analytic.cage.raster.run_tiles` uses).
    """

    def __init__(
        self,
        workers: int = 1,
        *,
        ray: Any = None,
        store: TileStore | None = None,
        pixels: Callable[[tuple[int, int]], int] | None = None,
        total: int = 0,
        progress: Progress | None = None,
    ) -> None:
        self.workers = int(workers)
        self.store = store
        self._pixels = pixels or (lambda origin: 1)
        self.total = int(total)
        self.done = 0
        self._progress = progress
        self._lock = threading.Lock()
        self._ray = ray
        self._ray_exec = ray.executor() if ray is not None else None
        self._pool: ProcessPoolExecutor | None = None
        if self._ray_exec is None and self.workers > 1:
            methods = multiprocessing.get_all_start_methods()
            ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx, initializer=_worker_init)

    # -- Executor
    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        """Run a tile call: ``fn(args, origin)`` (one tile's result) or ``fn(tile_fn, args, [origins])``
        (a chunk runner returning the list of its tiles' results) — the two forms of
        :func:`analytic.cage.raster.run_tiles`."""
        if kwargs:
            raise TypeError("TileRunner runs tile calls without keyword arguments")
        if len(args) == 2:
            tile_fn, tile_args, origins, chunk = fn, args[0], [tuple(args[1])], False
        elif len(args) == 3 and callable(args[0]):
            tile_fn, tile_args, origins, chunk = args[0], args[1], [tuple(o) for o in args[2]], True
        else:
            raise TypeError("TileRunner runs fn(args, origin) or fn(tile_fn, args, origins) only")
        if self.store is not None:
            self.store.bind(tile_fn, tile_args)
            stored = [self.store.load(o) for o in origins]  # type: ignore[arg-type]
            if all(r is not None for r in stored):
                fut: Future[Any] = Future()
                fut.set_result(stored if chunk else stored[0])
                for o in origins:
                    self._advance(o)  # type: ignore[arg-type]
                return fut
        if self._ray_exec is not None:
            fut = self._ray_exec.submit(fn, *args)
        elif self._pool is not None:
            fut = self._pool.submit(fn, *args)
        else:
            fut = _LazyFuture(fn, args)
        fut.add_done_callback(lambda f, o=origins, c=chunk: self._finished(f, o, c))  # type: ignore[misc]
        return fut

    def _finished(self, fut: Future[Any], origins: list[tuple[int, int]], chunk: bool) -> None:
        if fut.cancelled() or fut.exception() is not None:
            return
        results = fut.result() if chunk else [fut.result()]
        for o, r in zip(origins, results):
            if self.store is not None:
                self.store.save(o, r)
            self._advance(o)

    def _advance(self, origin: tuple[int, int]) -> None:
        with self._lock:
            self.done += self._pixels(origin)
            done = self.done
        if self._progress is not None:
            self._progress(done, self.total)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Shut the pool down; ``cancel_futures``: stop now (queued tiles cancelled, processes killed)."""
        if self._pool is not None:
            if cancel_futures:
                _kill_pool(self._pool)
            else:
                self._pool.shutdown(wait=wait)
            self._pool = None
        if self._ray_exec is not None:
            if cancel_futures:
                self._ray_exec.cancel_all()
            self._ray_exec.shutdown()
            self._ray_exec = None

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> bool | None:
        self.shutdown(wait=exc_type is None, cancel_futures=exc_type is not None)
        return None
