"""Where trials run: in-process, on a local process pool, or on a Ray cluster.

A backend maps a *worker function* ``fn(context, task) -> result`` over a sequence
of tasks and streams the results back **in task order**, so the driver (the only
process that writes the log) sees exactly the same sequence whatever the backend
or the number of workers. Work is sent in batches of ``batch_size`` tasks; at most
``window`` batches are in flight, so an interrupted run loses only those.

Determinism does not come from the backend but from the tasks: every task carries
its own seed, derived by :func:`trial_seed` from the run seed and the task's key
(its index), never from a shared random stream or from which worker ran it.

Ray is an optional extra (``pip install -e ".[cluster]"``) and is imported only by
:class:`RayBackend`.

Examples
--------
>>> from cagesim.validation.backends import SerialBackend, trial_seed
>>> def square(context, task):
...     return context * task * task
>>> with SerialBackend() as backend:
...     list(backend.imap(square, 2, [1, 2, 3]))
[2, 8, 18]
>>> trial_seed(7, 0, 3) == trial_seed(7, 0, 3)
True
"""

from __future__ import annotations

import importlib
import logging
import multiprocessing
import os
import signal
from abc import ABC, abstractmethod
from collections import deque
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any, Callable, Iterable, Iterator, Sequence, TypeVar

import numpy as np

from cagesim.errors import UsageError

__all__ = [
    "Backend",
    "SerialBackend",
    "PoolBackend",
    "RayBackend",
    "RayExecutor",
    "make_backend",
    "trial_seed",
    "default_workers",
    "batches",
]

C = TypeVar("C")
T = TypeVar("T")
R = TypeVar("R")
Worker = Callable[[Any, Any], Any]


def trial_seed(run_seed: int, *key: int) -> int:
    """A 32-bit seed for one unit of work, from the run seed and the work's key.

    Uses :class:`numpy.random.SeedSequence` with ``spawn_key=key`` — the same
    child sequence ``SeedSequence(run_seed).spawn(...)`` would hand out — so seeds
    of different keys are statistically independent and a task's seed depends on
    nothing but ``(run_seed, key)``.

    Parameters
    ----------
    run_seed : int >= 0
    *key : int >= 0
        E.g. ``(stream, point_index, trial_index)``.
    """
    if run_seed < 0 or any(k < 0 for k in key):
        raise ValueError(f"seeds and keys must be >= 0, got run_seed={run_seed}, key={key}")
    ss = np.random.SeedSequence(int(run_seed), spawn_key=tuple(int(k) for k in key))
    return int(ss.generate_state(1, np.uint32)[0])


def default_workers() -> int:
    """All cores this process may use (``os.sched_getaffinity`` where available)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS / Windows
        return max(1, os.cpu_count() or 1)


def batches(items: Sequence[T], size: int) -> Iterator[list[T]]:
    """Consecutive slices of ``items`` of at most ``size`` elements."""
    if size < 1:
        raise ValueError(f"batch size must be >= 1, got {size}")
    for i in range(0, len(items), size):
        yield list(items[i : i + size])


def _auto_batch(n: int, workers: int) -> int:
    # ~16 batches per worker keeps the pipeline full and the progress bar lively,
    # capped so a lost batch (Ctrl-C, crash) is small.
    return int(max(1, min(16, n // max(1, 16 * workers))))


def _run_batch(fn: Worker, context: Any, tasks: list[Any]) -> list[Any]:
    return [fn(context, t) for t in tasks]


class Backend(ABC):
    """Maps a worker function over tasks; results come back in task order.

    Attributes
    ----------
    name : str
        ``"serial"``, ``"pool"`` or ``"ray"``.
    workers : int
        Number of parallel workers (CPUs for Ray).
    """

    name: str = "backend"
    workers: int = 1

    @abstractmethod
    def imap(self, fn: Worker, context: Any, tasks: Sequence[Any], batch_size: int | None = None) -> Iterator[Any]:
        """Yield ``fn(context, task)`` for every task, in order.

        ``fn`` must be a module-level function and ``context`` / tasks picklable
        (they travel to other processes). ``context`` is shipped once per worker
        (pool) or once to the object store (Ray), not with every task.
        Closing the iterator early (``break``, an exception, Ctrl-C in the
        driver) cancels the work still queued.
        """

    def close(self, *, interrupted: bool = False) -> None:  # noqa: B027 - a no-op default, not an abstract method
        """Release workers (idempotent); ``interrupted``: after Ctrl-C (the work is cancelled)."""

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description: name and workers (stored in logs)."""
        return {"name": self.name, "workers": self.workers}

    def __enter__(self) -> "Backend":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class SerialBackend(Backend):
    """Runs every task in the calling process (no parallelism; the reference)."""

    name = "serial"
    workers = 1

    def imap(self, fn: Worker, context: Any, tasks: Sequence[Any], batch_size: int | None = None) -> Iterator[Any]:
        for task in tasks:
            yield fn(context, task)


# ------------------------------------------------------------------ process pool
_POOL_STATE: dict[str, Any] = {}


def _pool_init(fn: Worker, context: Any) -> None:
    # The driver handles Ctrl-C and tears the pool down; workers must not print
    # KeyboardInterrupt tracebacks of their own. A forked worker also inherits the
    # driver's SIGTERM handler (``cagesim validate`` turns SIGTERM into Ctrl-C), so
    # stopping it would raise KeyboardInterrupt inside it: restore the default
    # (exit quietly) instead.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _POOL_STATE["fn"] = fn
    _POOL_STATE["context"] = context


def _pool_batch(tasks: list[Any]) -> list[Any]:
    return _run_batch(_POOL_STATE["fn"], _POOL_STATE["context"], tasks)


class PoolBackend(Backend):
    """A local process pool (:class:`concurrent.futures.ProcessPoolExecutor`).

    Parameters
    ----------
    workers : int, optional
        Number of processes; default all cores (:func:`default_workers`).
    start_method : str, optional
        ``multiprocessing`` start method; default ``"fork"`` where available
        (cheap start-up, the worker inherits the imported modules), else
        ``"spawn"``.
    window : int, optional
        Batches in flight; default ``2 * workers``.
    """

    name = "pool"

    def __init__(self, workers: int | None = None, start_method: str | None = None, window: int | None = None) -> None:
        if workers is not None and workers < 1:
            raise UsageError(f"--workers must be >= 1, got {workers}")
        self.workers = int(workers or default_workers())
        methods = multiprocessing.get_all_start_methods()
        self.start_method = start_method or ("fork" if "fork" in methods else "spawn")
        self.window = int(window or 2 * self.workers)

    def imap(self, fn: Worker, context: Any, tasks: Sequence[Any], batch_size: int | None = None) -> Iterator[Any]:
        tasks = list(tasks)
        if not tasks:
            return
        size = batch_size or _auto_batch(len(tasks), self.workers)
        pending = deque(batches(tasks, size))
        executor = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context(self.start_method),
            initializer=_pool_init,
            initargs=(fn, context),
        )
        inflight: deque[Future[list[Any]]] = deque()
        remaining = len(tasks)
        try:
            while pending or inflight:
                while pending and len(inflight) < self.window:
                    inflight.append(executor.submit(_pool_batch, pending.popleft()))
                for result in inflight.popleft().result():
                    remaining -= 1
                    yield result
        finally:
            # Closed after the last result (e.g. by ``zip``) is a normal end: no
            # work is left, so the workers are shut down, not killed.
            if remaining == 0:
                executor.shutdown(wait=True)
            else:
                _terminate(executor)


def _terminate(executor: ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel queued batches and kill the processes it started.

    SIGKILL, not SIGTERM: a worker forked a moment ago may not have run
    :func:`_pool_init` yet and would still carry the driver's SIGTERM handler
    (which raises KeyboardInterrupt and prints a traceback).
    """
    processes = list(getattr(executor, "_processes", {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.kill()
    for p in processes:
        p.join(timeout=5)


# ------------------------------------------------------------------ Ray
def _import_ray() -> Any:
    try:
        return importlib.import_module("ray")
    except ImportError:
        raise UsageError('--ray needs the optional dependency ray: pip install -e ".[cluster]"') from None


def _parse_address(address: str) -> tuple[str, int] | None:
    """``(host, port)`` of a ``HOST:PORT`` or ``ray://HOST:PORT`` address, None for ``auto``.

    Raises
    ------
    UsageError
        The address is malformed (checked whether or not Ray is already running here).
    """
    if address == "auto":
        return None
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not host or not port.isdigit():
        raise UsageError(f"--ray {address}: expected HOST:PORT (e.g. 127.0.0.1:6379), ray://HOST:PORT or auto")
    return host, int(port)


def _check_reachable(address: str) -> None:
    """Fail fast on a ``HOST:PORT`` nobody listens on (Ray itself retries for minutes)."""
    import socket

    parsed = _parse_address(address)
    if parsed is None:
        return
    host, port = parsed
    try:
        socket.create_connection((host, port), timeout=5).close()
    except OSError as exc:
        raise UsageError(f"--ray {address}: no Ray head node reachable there ({exc.strerror or exc}); start one with `ray start --head`") from None


class RayBackend(Backend):
    """Runs batches as Ray tasks, locally or on a cluster.

    Parameters
    ----------
    address : str or None
        ``None``: start a private local Ray instance (``num_cpus=workers``);
        ``"auto"`` or ``"HOST:PORT"``: connect to a running cluster
        (``ray start --head`` on the head node). Every node must have cagesim
        installed (``pip install -e ".[cluster]"``) at the same version.
    workers : int, optional
        CPUs of the local instance (default all cores); ignored for a cluster,
        whose size is read from ``ray.cluster_resources()``.
    window : int, optional
        Batches in flight; default ``2 * workers``.

    A Ray instance already initialised in this process (e.g. by a test calling
    ``ray.init``) is reused and left running by :meth:`close`.
    """

    name = "ray"

    def __init__(self, address: str | None = None, workers: int | None = None, window: int | None = None) -> None:
        self.ray = _import_ray()
        if address:
            _parse_address(address)  # a malformed address is bad input even when Ray already runs here
        if address and not self.ray.is_initialized():
            _check_reachable(address)
        self.address = address
        self._owns = False
        if not self.ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": logging.WARNING}
            if address:
                kwargs["address"] = address
            else:
                kwargs["num_cpus"] = int(workers or default_workers())
            try:
                self.ray.init(**kwargs)
            except (ConnectionError, ValueError) as exc:
                raise UsageError(f"--ray {address}: cannot connect to a Ray cluster ({exc})") from None
            self._owns = True
        cpus = int(self.ray.cluster_resources().get("CPU", 1))
        self.workers = max(1, cpus)
        self.window = int(window or 2 * self.workers)
        self._remote = self.ray.remote(num_cpus=1)(_run_batch)

    def imap(self, fn: Worker, context: Any, tasks: Sequence[Any], batch_size: int | None = None) -> Iterator[Any]:
        tasks = list(tasks)
        if not tasks:
            return
        ray = self.ray
        size = batch_size or _auto_batch(len(tasks), self.workers)
        pending = deque(batches(tasks, size))
        fn_ref = ray.put(fn)
        ctx_ref = ray.put(context)
        inflight: deque[Any] = deque()
        finished = False
        try:
            while pending or inflight:
                while pending and len(inflight) < self.window:
                    inflight.append(self._remote.remote(fn_ref, ctx_ref, pending.popleft()))
                yield from ray.get(inflight.popleft())
            finished = True
        finally:
            if not finished:
                for ref in inflight:
                    ray.cancel(ref, force=True)

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "workers": self.workers, "address": self.address or "local"}

    def executor(self) -> "RayExecutor":
        """A :class:`concurrent.futures.Executor` over this Ray instance (for the tile runners
        of :func:`analytic.cage_region` and :func:`analytic.escape_energy_map`)."""
        return RayExecutor(self.ray)

    def close(self, *, interrupted: bool = False) -> None:
        """Shut the private local Ray instance down (a cluster is left running).

        ``interrupted`` (Ctrl-C; the tasks were cancelled already): Ray's graceful shutdown of
        a local instance takes seconds, so it is left to the process exit (Ray's own exit
        hook). The ``cagesim`` command then ends at once (``os._exit``); the instance's
        processes share the driver's fate and stop with it.
        """
        if self._owns and self.ray.is_initialized() and not (interrupted and self.address is None):
            self.ray.shutdown()
        self._owns = False

    def __exit__(self, exc_type: Any, *exc: Any) -> None:
        self.close(interrupted=exc_type is not None and issubclass(exc_type, KeyboardInterrupt))


class RayExecutor(Executor):
    """``submit(fn, *args)`` as a Ray task (one CPU); the future is Ray's own
    (``ObjectRef.future()``). :meth:`shutdown` leaves Ray running (its backend owns it);
    ``shutdown(cancel_futures=True)`` or :meth:`cancel_all` cancels the tasks not finished."""

    def __init__(self, ray: Any) -> None:
        self._ray = ray
        self._remotes: dict[Any, Any] = {}
        self._refs: list[Any] = []

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        remote = self._remotes.get(fn)
        if remote is None:
            remote = self._remotes[fn] = self._ray.remote(num_cpus=1)(fn)
        ref = remote.remote(*args, **kwargs)
        self._refs.append(ref)
        return ref.future()  # type: ignore[no-any-return]

    def cancel_all(self) -> None:
        """Cancel (force: kill the worker) every submitted task that has not finished."""
        ready, pending = self._ray.wait(self._refs, num_returns=len(self._refs), timeout=0) if self._refs else ([], [])
        for ref in pending:
            try:
                self._ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001 - a task finishing meanwhile cannot be cancelled; nothing to do
                pass
        self._refs = []

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if cancel_futures:
            self.cancel_all()
        self._remotes.clear()
        self._refs = []


def make_backend(workers: int | None = None, ray: str | bool | None = None) -> Backend:
    """The backend the command-line options ask for.

    Parameters
    ----------
    workers : int or None
        ``1``: in-process (:class:`SerialBackend`); ``> 1`` or ``None`` (all
        cores): :class:`PoolBackend` — in-process when only one core exists.
    ray : str, True or None
        ``True`` or ``""``: a local Ray instance; ``"HOST:PORT"`` / ``"auto"``:
        a cluster. Takes precedence over ``workers`` (which then sizes the local
        Ray instance).
    """
    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    if ray is not None and ray is not False:
        address = ray if isinstance(ray, str) and ray else None
        return RayBackend(address=address, workers=workers)
    n = int(workers or default_workers())
    return SerialBackend() if n == 1 else PoolBackend(n)


def run_all(backend: Backend, fn: Worker, context: Any, tasks: Iterable[Any], batch_size: int | None = None) -> list[Any]:
    """Convenience: every result of :meth:`Backend.imap` as a list."""
    return list(backend.imap(fn, context, list(tasks), batch_size))
