"""Convex ropes: time and orientation tests per vertex, n = 10^3 … 10^6; the quadratic comb.

Run: ``cd /work/main && /tmp/venv/bin/python benchmarks/bench_ropes.py [--quick]``

Polygons: random star-shaped polygons with pockets (:func:`star_with_pockets`):
angles on a jittered uniform grid, a smooth random radius (5 Fourier modes), about
``n/200`` V-shaped pockets of random width and depth, and 1 % radial noise per vertex.
They are simple by construction (strictly increasing angles about an interior
point), so they are built with ``Polygon.from_points(..., check_simple=False)``:
GEOS's simplicity test alone takes seconds at 10^6 vertices and is not what is
measured. Timed: :func:`analytic.convex_ropes` with ``clearances=False`` (both rope
passes: sources, visibility, view ranges — the paper's algorithm), best of a few
runs; then, separately, the exact shadow/clearance ray shooting up to 10^5.

Goals (issue 6): linear growth (10^6 in ≤ 10 × the time of 10^5) and 10^5 vertices
in ≤ 1 s. The paper counted about 8n orientation tests per rope pass.

The comb of Fig. 10 (:func:`comb_polygon` in ``scenarios/ropes/figures.py``) is the
known quadratic case: its table prints orientation tests per vertex, which grow
linearly with n, and the exponent of a log-log fit (the paper: order n^2).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analytic import Polygon, convex_ropes  # noqa: E402
from benchmarks._reference import print_reference  # noqa: E402


def star_with_pockets(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 2) star-shaped simple polygon about the origin with V-shaped pockets."""
    t = (np.arange(n) + rng.uniform(0.05, 0.95, n)) * (2 * np.pi / n)
    r = np.ones(n)
    for k in range(1, 6):
        r += 0.08 / k * rng.normal() * np.cos(k * t + rng.uniform(0, 2 * np.pi))
    K = max(1, n // 200)
    centers = rng.uniform(0, 2 * np.pi, K)
    widths = rng.uniform(0.2, 1.0, K) * (2 * np.pi / K)
    depths = rng.uniform(0.2, 0.6, K)
    for c, w, d in zip(centers, widths, depths):
        x = np.angle(np.exp(1j * (t - c))) / (w / 2)
        m = np.abs(x) < 1
        r[m] *= 1 - d * (1 - np.abs(x[m]))
    r *= 1 + 0.01 * rng.random(n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def _best(f, repeats: int) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def main(quick: bool = False) -> None:
    print_reference()
    sizes = [10**3, 10**4, 10**5] + ([] if quick else [10**6])
    print("\nconvex ropes, random star-shaped polygons with pockets (clearances=False)")
    print(f"{'n':>9} {'seconds':>9} {'µs/vertex':>10} {'tests/n':>8} {'tests/n/pass':>12} {'exact':>6} {'visible':>8}")
    times = {}
    for n in sizes:
        P = Polygon.from_points(star_with_pockets(np.random.default_rng(n), n), check_simple=False)
        R = convex_ropes(P, clearances=False)
        sec = _best(lambda P=P: convex_ropes(P, clearances=False), 3)  # same repeats at every n, so ratios compare like with like
        times[n] = sec
        print(
            f"{n:>9} {sec:>9.3f} {1e6 * sec / n:>10.2f} {R.orientation_tests / n:>8.2f} "
            f"{R.orientation_tests / n / 2:>12.2f} {R.exact_tests:>6} {R.visible.mean():>8.3f}"
        )
    if 10**5 in times:
        print(f"goal 10^5 <= 1 s: {times[10**5]:.3f} s -> {'met' if times[10**5] <= 1.0 else 'NOT met'}")
    if 10**6 in times:
        ratio = times[10**6] / times[10**5]
        print(f"goal t(10^6) <= 10 t(10^5): ratio {ratio:.2f} -> {'met' if ratio <= 10 else 'NOT met'}")
    print("\nwith exact shadows and clearances (STR-tree ray shooting)")
    print(f"{'n':>9} {'seconds':>9} {'µs/vertex':>10}")
    for n in [10**3, 10**4] + ([] if quick else [10**5]):
        P = Polygon.from_points(star_with_pockets(np.random.default_rng(n), n), check_simple=False)
        sec = _best(lambda P=P: convex_ropes(P), 1)
        print(f"{n:>9} {sec:>9.3f} {1e6 * sec / n:>10.2f}")
    print("\ncomb of Fig. 10 (scenarios/ropes/figures.py: comb_polygon; facets = 2 teeth, about n/2 and n/4)")
    sys.path.insert(0, str(ROOT / "scenarios" / "ropes"))
    from figures import arc_comb_polygon, comb_polygon

    print(f"{'teeth':>6} {'facets':>6} {'n':>6} {'tests':>9} {'tests/n':>8} {'seconds':>8}")
    rows = []
    for teeth in (25, 50, 100) if quick else (25, 50, 100, 200, 400):
        P = comb_polygon(teeth)
        t0 = time.perf_counter()
        R = convex_ropes(P, clearances=False)
        sec = time.perf_counter() - t0
        rows.append((P.n, R.orientation_tests))
        per = R.orientation_tests / P.n
        print(f"{teeth:>6} {2 * teeth:>6} {P.n:>6} {R.orientation_tests:>9} {per:>8.1f} {sec:>8.3f}")
    ns, tests = np.log(np.array(rows, dtype=float)).T
    slope = np.polyfit(ns, tests, 1)[0]
    last = (tests[-1] - tests[-2]) / (ns[-1] - ns[-2])
    print(f"fitted exponent (tests ~ n^k): k = {slope:.2f} over all rows, {last:.2f} between the two largest (paper: 2)")
    print("for contrast, teeth on a faceted arc (arc_comb_polygon): stays linear")
    print(f"{'teeth':>6} {'n':>6} {'tests':>9} {'tests/n':>8}")
    for teeth in (16, 64) if quick else (16, 64, 256):
        P = arc_comb_polygon(teeth)
        R = convex_ropes(P, clearances=False)
        print(f"{teeth:>6} {P.n:>6} {R.orientation_tests:>9} {R.orientation_tests / P.n:>8.2f}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
