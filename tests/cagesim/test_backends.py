"""Backends: serial, process pool and Ray hold one contract — same results, same order.

The worker function runs real physics trials (random shaking of a square among
three robots), so "identical" covers the harness's determinism across processes
too, not only the plumbing.
"""

from __future__ import annotations

import numpy as np
import pytest

from analytic import Polygon
from cagesim import RandomWrenchShaker, build_world, run_trial
from cagesim.errors import UsageError
from cagesim.validation.backends import (
    Backend,
    PoolBackend,
    SerialBackend,
    batches,
    make_backend,
    trial_seed,
)
from tests.common import SQUARE

R = 0.05
ROBOTS = np.array([(0.5, -R), (-R, 0.5), (1.0 + R, 0.8)])


def shake(context: tuple[np.ndarray, float], task: tuple[int, int]) -> dict:
    """Worker: one short random-shaking trial; the seed derives from (run seed, index)."""
    vertices, max_time = context
    run_seed, index = task
    world = build_world(Polygon.from_points(vertices), ROBOTS, R)
    result = run_trial(world, RandomWrenchShaker(), trial_seed(run_seed, index), max_time, trial_id=index)
    return result.to_dict(wall_time=False)


def square(context: int, task: int) -> int:
    return context * task * task


CONTEXT = (SQUARE, 0.4)
TASKS = [(7, i) for i in range(8)]


@pytest.fixture(scope="module")
def reference() -> list[dict]:
    with SerialBackend() as b:
        return list(b.imap(shake, CONTEXT, TASKS))


def ray_backend() -> Backend:
    ray = pytest.importorskip("ray")
    from cagesim.validation.backends import RayBackend

    if not ray.is_initialized():
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    return RayBackend()


def test_reference_is_physics(reference: list[dict]) -> None:
    outcomes = {r["outcome"] for r in reference}
    assert outcomes <= {"escaped", "caged", "immobile"} and len(reference) == len(TASKS)
    assert len({r["seed"] for r in reference}) == len(TASKS)  # distinct per-trial seeds


@pytest.mark.parametrize("workers, batch", [(2, 1), (2, 3), (1, None)])
def test_pool_identical_to_serial(reference: list[dict], workers: int, batch: int | None) -> None:
    with PoolBackend(workers) as b:
        assert list(b.imap(shake, CONTEXT, TASKS, batch)) == reference


@pytest.mark.ray
def test_ray_identical_to_serial(reference: list[dict]) -> None:
    with ray_backend() as b:
        assert list(b.imap(shake, CONTEXT, TASKS, 3)) == reference
        assert list(b.imap(square, 3, list(range(50)), 7)) == [3 * i * i for i in range(50)]


def test_order_preserved_with_many_batches() -> None:
    with PoolBackend(2, window=3) as b:
        assert list(b.imap(square, 2, list(range(200)), 7)) == [2 * i * i for i in range(200)]


def test_early_stop_terminates_the_pool() -> None:
    b = PoolBackend(2)
    it = b.imap(square, 1, list(range(10_000)), 1)
    assert [next(it) for _ in range(5)] == [0, 1, 4, 9, 16]
    it.close()  # what a Ctrl-C or a break in the driver does
    # the backend is reusable afterwards
    assert list(b.imap(square, 1, [3])) == [9]


def test_empty_task_list() -> None:
    for b in (SerialBackend(), PoolBackend(2)):
        assert list(b.imap(square, 1, [])) == []


def test_trial_seed() -> None:
    assert trial_seed(1, 2, 3) == trial_seed(1, 2, 3)
    seeds = {trial_seed(0, 1, i, j) for i in range(50) for j in range(4)}
    assert len(seeds) == 200  # no collisions among keys
    assert trial_seed(0, 1, 2) != trial_seed(0, 2, 1) != trial_seed(1, 1, 2)
    # the same child numpy's SeedSequence.spawn hands out
    child = np.random.SeedSequence(5).spawn(4)[3]
    assert trial_seed(5, 3) == int(child.generate_state(1, np.uint32)[0])
    with pytest.raises(ValueError):
        trial_seed(-1, 0)


def test_make_backend() -> None:
    assert isinstance(make_backend(1), SerialBackend)
    b = make_backend(2)
    assert isinstance(b, PoolBackend) and b.workers == 2
    assert make_backend().workers >= 1
    with pytest.raises(UsageError):
        make_backend(0)


def test_batches() -> None:
    assert list(batches(list(range(7)), 3)) == [[0, 1, 2], [3, 4, 5], [6]]
    with pytest.raises(ValueError):
        list(batches([1], 0))


def test_unreachable_ray_address_fails_fast() -> None:
    from cagesim.validation.backends import _check_reachable

    with pytest.raises(UsageError, match="no Ray head node"):
        _check_reachable("127.0.0.1:1")
    _check_reachable("auto")  # left to Ray


_QUIET_SCRIPT = """
import signal, sys
from cagesim.validation.backends import PoolBackend

def square(context, task):
    return context * task * task

def interrupt(signum, frame):
    raise KeyboardInterrupt

# What the validate command does: SIGTERM in the driver becomes Ctrl-C.
signal.signal(signal.SIGTERM, interrupt)
tasks = list(range(40))
for mode in ("zip", "early", "full"):
    b = PoolBackend(3)
    it = b.imap(square, 1, tasks, 1)
    if mode == "zip":      # the campaign driver: zip(tasks, stream) never asks for StopIteration
        got = [r for _, r in zip(tasks, it)]
        assert got == [t * t for t in tasks]
    elif mode == "early":  # a break: queued work is cancelled, workers stopped
        [next(it) for _ in range(3)]
    else:
        assert list(it) == [t * t for t in tasks]
    it.close()
print("ok")
"""


def test_pool_prints_no_worker_tracebacks() -> None:
    """A run that succeeds (or stops early on purpose) prints nothing on stderr.

    The workers are forked from a driver whose SIGTERM handler raises
    KeyboardInterrupt; stopping them must not run that handler (it printed
    ``Process ForkProcess-N: ... KeyboardInterrupt`` tracebacks). The race is
    repeated to catch it.
    """
    import subprocess
    import sys

    for _ in range(6):
        proc = subprocess.run([sys.executable, "-c", _QUIET_SCRIPT], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.strip() == "ok"
        assert "Traceback" not in proc.stderr and "KeyboardInterrupt" not in proc.stderr, proc.stderr
