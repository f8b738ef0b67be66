"""Benchmark of the grasp enumerations (van der Stappen et al.).

    cd /work/main && /tmp/venv/bin/python benchmarks/bench_grasps.py

1. Fig. 10-type polygon (constant output) for n = 250, 500, 1000, 2000: wall time of the
   output-sensitive search and of the brute-force reference for all 2nd-order grasps,
   the fitted growth exponent of each, and the speed-up at n = 1000 (goals: search
   exponent <= 2.3, >= 10x faster than brute force at n = 1000). The polygon's cached
   properties (diameter, centroid) are computed before either is timed. Brute force is skipped
   above ``BRUTE_LIMIT`` seconds of projected time and reported as skipped.
2. Fig. 9-type polygon (Theta(n^3) output): search time per reported triple.
3. Form closure (not a stated goal, for reference): search and brute force on a random
   convex polygon and on the Fig. 7 stadium, whose outputs are Theta(n^4)-large.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analytic import Polygon, form_closure_grasps, line_grasps, second_order_grasps  # noqa: E402
from analytic.grasps_examples import fig7_polygon, fig9_polygon, fig10_polygon  # noqa: E402
from benchmarks._reference import print_reference  # noqa: E402

#: Brute force is not run when its time projected from the previous n (cubic) exceeds this.
BRUTE_LIMIT = 120.0


def timed(f, *a, **k):  # noqa: ANN001, ANN002, ANN003
    t0 = time.perf_counter()
    out = f(*a, **k)
    return out, time.perf_counter() - t0


def fit(ns: list[int], ts: list[float]) -> float:
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0]) if len(ns) >= 2 else float("nan")


def main() -> None:
    print_reference()
    print("\n== Fig. 10-type polygon: all 2nd-order grasps (constant output) ==")
    print(f"{'n':>6} {'tuples':>7} {'candidates':>10} {'search s':>10} {'brute s':>10} {'speed-up':>9}")
    ns, ts, nb, tb = [], [], [], []
    last_brute = None
    for n in (250, 500, 1000, 2000):
        P = fig10_polygon(n + 1)  # odd vertex counts are exact for this family
        _ = P.diameter, P.centroid  # the polygon's cached properties are not part of either timing
        g, t_s = timed(second_order_grasps, P, method="search")
        ns.append(P.n)
        ts.append(t_s)
        projected = None if last_brute is None else last_brute[1] * (P.n / last_brute[0]) ** 3
        if projected is not None and projected > BRUTE_LIMIT:
            print(f"{P.n:>6} {len(g):>7} {g.stats['candidates']:>10} {t_s:>10.3f} {'skipped':>10} {'':>9}  (brute force projected {projected:.0f} s)")
            continue
        b, t_b = timed(second_order_grasps, P, method="brute")
        assert b.tuples == g.tuples
        nb.append(P.n)
        tb.append(t_b)
        last_brute = (P.n, t_b)
        print(f"{P.n:>6} {len(g):>7} {g.stats['candidates']:>10} {t_s:>10.3f} {t_b:>10.3f} {t_b / t_s:>8.1f}x")
    print(f"fitted exponent: search {fit(ns, ts):.2f} (goal <= 2.3), brute force {fit(nb, tb):.2f} (over n = {nb})")
    if 1001 in nb or any(abs(x - 1001) < 2 for x in nb):
        i = [abs(x - 1001) < 2 for x in nb].index(True)
        j = [abs(x - 1001) < 2 for x in ns].index(True)
        print(f"speed-up at n = {nb[i]}: {tb[i] / ts[j]:.1f}x (goal >= 10x)")

    print("\n== Fig. 10-type polygon: line grasps ==")
    for n in (250, 1000, 2000):
        P = fig10_polygon(n + 1)
        _ = P.diameter, P.centroid, P.hull_indices
        g, t_s = timed(line_grasps, P, method="search")
        print(f"n = {P.n:>5}: {len(g)} tuples, search {t_s:.3f} s")

    print("\n== Fig. 9-type polygon: time per reported 2nd-order triple (search) ==")
    print(f"{'n':>6} {'triples':>9} {'seconds':>9} {'us/triple':>10}")
    for n in (64, 128, 256):
        P = fig9_polygon(n)
        _ = P.diameter, P.centroid
        g, t_s = timed(second_order_grasps, P, method="search")
        print(f"{P.n:>6} {len(g):>9} {t_s:>9.3f} {1e6 * t_s / max(1, len(g)):>10.2f}")

    print("\n== Form closure (reference only): search vs brute force ==")
    print(f"{'polygon':>16} {'n':>4} {'quadruples':>11} {'search s':>9} {'brute s':>9}")
    rng = np.random.default_rng(0)
    for n in (16, 24):
        t = np.sort(rng.uniform(0, 2 * np.pi, n))
        for name, P in (("random convex", Polygon.from_points(np.c_[np.cos(t), 0.6 * np.sin(t)])), ("Fig. 7 stadium", fig7_polygon(n))):
            g, t_s = timed(form_closure_grasps, P, method="search")
            b, t_b = timed(form_closure_grasps, P, method="brute")
            assert b.tuples == g.tuples
            print(f"{name:>16} {P.n:>4} {len(g):>11} {t_s:>9.3f} {t_b:>9.3f}")


if __name__ == "__main__":
    main()
