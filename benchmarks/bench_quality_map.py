"""Quality map (escape clearance) wall time on 2 workers; goal: 128 × 128 in ≤ 20 s.

Run: ``python benchmarks/bench_quality_map.py [--quick] [--resolution N] [--workers W]``
(``--quick``: 16 × 16 on one scenario; default 128 × 128 on two).

Scenes: shipped ``scenarios/cage`` placements with the last robot free (``tee_open``: the T with
robots a, b below its bar; ``letter_g_open``). Timed: one :func:`analytic.quality_map` call,
``measure="clearance"``, tolerance 0.5 % D, wall clock. Printed: pixels by status, expensive
per-pixel ``escape_clearance`` runs against pixels closed by a re-checked path and the shared
upper bound, ms per pixel, and the time a 128 × 128 map would take at the same rate (an
extrapolation, labelled as such: the share of reused pixels changes with resolution). The load
average is printed: the figures are wall clock on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analytic.cage.quality_map import PixelStatus, quality_map  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402

GOAL = "goal: 128 × 128 clearance map ≤ 20 s wall on 2 workers"
ANCHOR = "Welle et al. (2019/2021): heat maps from CageClearanceNN on a GPU, no bounds"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--resolution", type=int)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tolerance", type=float, default=0.005)
    a = ap.parse_args()
    N = a.resolution or (16 if a.quick else 128)
    names = ["tee_open"] if a.quick else ["tee_open", "letter_g_open"]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {N} × {N}, {a.workers} workers, tolerance {a.tolerance:.2%} D")
    for name in names:
        s = Scenario.load(ROOT / "scenarios" / "cage" / f"{name}.toml")
        t0 = time.perf_counter()
        m = quality_map(s.polygon, s.robots, s.radius, free=len(s.robots) - 1, measure="clearance", resolution=N, tolerance=a.tolerance, workers=a.workers)
        wall = time.perf_counter() - t0
        counts = {c.name.lower(): int(np.sum(m.status == c)) for c in PixelStatus}
        per = wall / (N * N)
        print(
            f"{name:15s} {len(s.polygon.vertices)} vertices, {len(s.robots)} robots: {wall:7.1f} s wall, {1e3 * per:6.1f} ms/pixel; "
            f"{counts}; escape_clearance runs {m.runs}, reused {m.reused}; "
            f"128×128 at this rate (extrapolated): {per * 128 * 128:.0f} s"
        )
    print(GOAL)
    print(ANCHOR)


if __name__ == "__main__":
    main()
