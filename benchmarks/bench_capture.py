"""Benchmark of record for capture regions (issue 2).

Targets, on the nine-gon of ``scenarios/ninegon.toml`` unless stated:

* ``classify``: ≥ 200,000 points/s in one process;
* ``capture_region`` at 512 × 512 (raster + refined outline): ≤ 1.5 s;
* ``critical_orientations`` for a convex polygon with n = 1,000 vertices: ≤ 50 ms.

Run ``python benchmarks/bench_capture.py``. Figures are best-of-k wall times in this
process, printed with the fixed numpy reference workload timed in the same run.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analytic import (  # noqa: E402
    CaptureProblem,
    Polygon,
    capture_region,
    classify,
    critical_orientations,
)
from benchmarks._reference import print_reference  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402


def _times(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def ninegon() -> CaptureProblem:
    scn = Scenario.load(ROOT / "scenarios" / "ninegon.toml")
    return CaptureProblem(scn.polygon, scn.a, scn.b, scn.radius)


def thousand_gon(seed: int = 0) -> tuple[Polygon, np.ndarray, np.ndarray]:
    """A random convex 1000-gon (sorted angles on an ellipse) with a, b mid-edge on roughly opposite sides."""
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * math.pi, 1000))
    P = Polygon.from_points(np.c_[1.3 * np.cos(t), np.sin(t)])
    V = P.vertices
    i, j = 100, 100 + P.n * 2 // 5
    return P, 0.5 * (V[i] + V[i + 1]), 0.5 * (V[j] + V[j + 1])


def main() -> None:
    print_reference()
    pr = ninegon()
    classify(pr, np.zeros((10, 2)))  # warm the cached critical orientations

    # classify throughput: 10^6 points over the scenario's sampling box (mostly X0)
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = Scenario.load(ROOT / "scenarios" / "ninegon.toml").sampling["bounds"]
    pts = rng.uniform([xmin, ymin], [xmax, ymax], (1_000_000, 2))
    cls = classify(pr, pts)
    frac = float(np.mean(cls.code == 0))
    ts = _times(lambda: classify(pr, pts), 3)
    rate = len(pts) / min(ts)
    print(
        f"classify, nine-gon: {rate:,.0f} points/s (best of 3 over 1e6 points, {frac:.0%} in X0; "
        f"median {len(pts) / statistics.median(ts):,.0f}/s) — target >= 200,000 points/s: "
        f"{'met' if rate >= 200_000 else 'NOT met'}"
    )

    # the hard case: every point in X0, so both canonical motions are followed for all
    inx = pts[cls.code == 0][:100_000]
    ts = _times(lambda: classify(pr, inx), 3)
    print(f"classify, nine-gon, points all in X0: {len(inx) / min(ts):,.0f} points/s (best of 3 over {len(inx):,} points)")

    # capture_region at 512 × 512
    ts = _times(lambda: capture_region(pr, 512), 3)
    reg = capture_region(pr, 512)
    print(
        f"capture_region, nine-gon, 512x512: {min(ts):.3f} s best of 3 (median {statistics.median(ts):.3f} s; "
        f"area {reg.area:.5f}, {reg.components} component(s)) — target <= 1.5 s: {'met' if min(ts) <= 1.5 else 'NOT met'}"
    )
    ts = _times(lambda: capture_region(pr, 256), 3)
    print(f"capture_region, nine-gon, 256x256: {min(ts):.3f} s best of 3")

    # critical orientations, n = 1000 (fresh problem each time: the sweep is cached on the problem)
    P, a, b = thousand_gon()
    build, crit = [], []
    count = 0
    for _ in range(5):
        t0 = time.perf_counter()
        p1 = CaptureProblem(P, a, b)
        t1 = time.perf_counter()
        co = critical_orientations(p1)
        t2 = time.perf_counter()
        build.append(t1 - t0)
        crit.append(t2 - t1)
        count = co.count
    print(
        f"critical_orientations, n = {P.n}: {min(crit) * 1e3:.1f} ms best of 5 ({count} critical orientations, "
        f"both directions, incl. O(n) set-up; CaptureProblem construction {min(build) * 1e3:.1f} ms) — "
        f"target <= 50 ms: {'met' if min(crit) <= 0.05 else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
