"""A fixed numpy reference workload, timed next to every benchmark figure.

Benchmarks print their figures together with the time of this workload in the
same run, so figures from different machines (or a busy machine) can be compared:
divide a figure's time by the reference time.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["reference_seconds", "print_reference"]


def reference_seconds(repeats: int = 5) -> float:
    """Best-of-``repeats`` seconds for: 400×400 matmul, sort of 10^6 floats, 10^6 sin/cos."""
    rng = np.random.default_rng(0)
    a = rng.random((400, 400))
    x = rng.random(1_000_000)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        a @ a
        np.sort(x)
        np.sin(x) + np.cos(x)
        best = min(best, time.perf_counter() - t0)
    return best


def print_reference() -> float:
    """Time the reference workload and print it; returns the seconds."""
    t = reference_seconds()
    print(f"reference numpy workload: {t * 1e3:.1f} ms (400x400 matmul + sort 1e6 + sin/cos 1e6, best of 5)")
    return t
