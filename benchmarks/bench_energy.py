"""Escape energy under gravity: time to status ``bounded`` at 1 % of g·D, 40-vertex part, 2–4 fingers.

Run: ``python benchmarks/bench_energy.py [--quick]`` (``--quick``: tolerance 5 %).

Part: a 40-vertex gear outline ``r(φ) = 1 + 0.08 cos(10 φ)`` (non-convex), under gravity
``(0, −1)``, resting in the V of two point fingers under it (touching it within 10⁻³ D);
3 fingers adds one at its upper right, 4 fingers instead two at its sides just below the
equator (all side fingers 10⁻² D away; the top stays open, so the escape energy is finite). Timed: one :func:`analytic.escape_energy` call
per problem (cold: nothing cached), wall-clock and CPU (``time.process_time``). Printed beside it: EBCA-2D's ≈ 180 s per
problem (Mahler et al., RA-L 2016, C++, ~200,000 sampled poses; lower bound only).

The machine's load average is printed too: wall-clock figures on a shared 2-core box drift with
the load; the CPU column less so.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analytic import Polygon, escape_energy

EBCA_SECONDS = 180.0


def gear(n: int = 40) -> np.ndarray:
    phi = 2 * math.pi * np.arange(n) / n
    r = 1.0 + 0.08 * np.cos(10 * phi)
    return np.c_[r * np.cos(phi), r * np.sin(phi)]


def finger_at(V: np.ndarray, angle: float, gap: float) -> np.ndarray:
    """A point just outside the polygon's boundary in direction ``angle`` from the centroid."""
    import shapely

    P = shapely.Polygon(V)
    c = np.array(P.centroid.coords[0])
    d = np.array([math.cos(angle), math.sin(angle)])
    ray = shapely.LineString([c, c + 3.0 * d])
    hit = P.exterior.intersection(ray)
    pts = np.array([g.coords[0] for g in getattr(hit, "geoms", [hit])])
    far = pts[np.argmax(pts @ d)]
    return far + gap * d


def problems() -> list[tuple[str, np.ndarray, np.ndarray]]:
    V = gear()
    D = Polygon.from_points(V).diameter
    g = 1e-3 * D
    base = [finger_at(V, math.radians(a), g) for a in (-125.0, -55.0)]
    side = 0.01 * D
    return [
        ("2 fingers", V, np.array(base)),
        ("3 fingers", V, np.array(base + [finger_at(V, math.radians(20.0), side)])),
        ("4 fingers", V, np.array(base + [finger_at(V, math.radians(-5.0), side), finger_at(V, math.radians(185.0), side)])),
    ]


def main() -> None:
    tol = 0.05 if "--quick" in sys.argv else 0.01
    print(f"escape_energy, 40-vertex gear under gravity (0, -1), tolerance {tol:.0%} of g·D; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'problem':<10} {'status':<9} {'lower':>9} {'upper':>9} {'gap/gD':>8} {'slices':>6} {'evals':>6} {'seconds':>8} {'cpu s':>7}   EBCA-2D")
    for name, V, F in problems():
        t0, c0 = time.perf_counter(), time.process_time()
        r = escape_energy(V, F, 0.0, field=(0.0, -1.0), tolerance=tol)
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        up = f"{r.upper:9.5f}" if math.isfinite(r.upper) else f"{'inf':>9}"
        lo = f"{r.lower:9.5f}" if math.isfinite(r.lower) else f"{'inf':>9}"
        gap = f"{r.relative_gap:8.3%}" if math.isfinite(r.gap) else f"{'-':>8}"
        print(f"{name:<10} {r.status.value:<9} {lo} {up} {gap} {r.slices:6d} {r.evaluations:6d} {dt:8.2f} {dc:7.2f}   ≈ {EBCA_SECONDS:.0f} s", flush=True)


if __name__ == "__main__":
    main()
