"""Escape clearance: median time per placement and the gap reached, ~100-vertex outlines, 3–4 robots.

Run: ``python benchmarks/bench_clearance.py [--quick] [--tolerance T] [--no-baseline] [--also REF]``
(``--quick``: 4 placements; ``--also``: time another revision too, e.g. the previous tip). The same placements are timed on the baseline revision (``benchmarks/_baseline.py``)
in a subprocess and printed beside (old: about 12 s CPU each).

Outlines: seeded 100-vertex non-convex stars (``bench_cage.star``) and the letter S of
``scenarios/cage/letter_s_open.toml`` resampled to 102 boundary vertices (same shape, more
vertices). Placements: 3 or 4 point robots on rays from the centroid at random phases, each a
random 3–25 % of D outside the outline's farthest point on its ray (seeded). Timed: one
:func:`analytic.escape_clearance` call per placement (wall clock and CPU), at ``tolerance``
(default 0.5 % of D). Printed: status counts, median / p90 time of the non-caged placements,
the largest gap / D among those that reached ``escapes``, and the anchor: CageClearanceNN (Welle
et al.) < 6 ms per placement on a GTX 1080 GPU, an uncertified estimate.

The machine's load average is printed too (wall-clock figures on a shared box drift with the load).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tomllib
from pathlib import Path

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analytic import ClearanceStatus, Polygon  # noqa: E402
from benchmarks.bench_cage import ring_robots, star  # noqa: E402

#: The old code: main before this round (issue 18's last measured figure, 555 ms median, predates
#: its straight-translation screen; this is the code with that screen).
BASELINE = "2ee62c0"
ANCHOR = "CageClearanceNN (Welle et al. 2021): < 6 ms per placement on a GTX 1080, uncertified"


def letter_s(n: int = 102) -> Polygon:
    d = tomllib.loads((ROOT / "scenarios" / "cage" / "letter_s_open.toml").read_text())
    ring = shapely.Polygon(d["polygon"]["vertices"]).exterior
    pts = [ring.interpolate(t, normalized=True).coords[0] for t in np.linspace(0, 1, n, endpoint=False)]
    # keep the original corners too (a resampled ring alone would cut them)
    verts = np.asarray(ring.coords)[:-1]
    s = np.array([ring.project(shapely.Point(p), normalized=True) for p in verts])
    allp = np.vstack([pts, verts])
    order = np.argsort(np.r_[np.linspace(0, 1, n, endpoint=False), s], kind="stable")
    return Polygon.from_points(allp[order])


def placements(count: int, seed: int = 18) -> list[tuple[str, Polygon, np.ndarray]]:
    rng = np.random.default_rng(seed)
    parts = [("star0", star(100, 0)), ("star1", star(100, 1)), ("letter S", letter_s())]
    out = []
    for j in range(count):
        name, P = parts[j % len(parts)]
        k = 3 + (j // len(parts)) % 2
        gaps = rng.uniform(0.03, 0.25) * P.diameter
        R = ring_robots(P, k, gaps, float(rng.uniform(0, 2 * math.pi / k)))
        out.append((f"{name}, k={k}", P, R))
    return out


#: The timing loop, run here on this tree and in a subprocess on the baseline revision's packages.
SNIPPET = """
import json, math, time
from analytic import escape_clearance
from bench_clearance import placements
out = []
for name, P, R in placements({n}):
    w0, c0 = time.perf_counter(), time.process_time()
    e = escape_clearance(P, R, 0.0, tolerance={tol})
    out.append(dict(name=name, n=P.n, status=e.status.value, lower=e.lower / P.diameter, upper=e.upper / P.diameter,
                    gap=e.relative_gap, runs=e.runs, evaluations=e.evaluations, wall=1e3 * (time.perf_counter() - w0), cpu=1e3 * (time.process_time() - c0)))
print(json.dumps(out))
"""


def measure(n: int, tol: float) -> list[dict[str, object]]:
    """The records of :data:`SNIPPET` on this tree."""
    import json
    import subprocess

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "benchmarks")])
    proc = subprocess.run([sys.executable, "-c", SNIPPET.format(n=n, tol=tol)], cwd=ROOT, env=env, check=True, stdout=subprocess.PIPE, text=True)
    return json.loads(proc.stdout.splitlines()[-1])  # type: ignore[no-any-return]


def summary(label: str, recs: list[dict[str, object]]) -> None:
    """Print the table and the medians of one run."""
    print(f"{label}:")
    print(f"  {'placement':<16} {'n':>4} {'status':<9} {'lower/D':>8} {'upper/D':>8} {'gap/D':>7} {'runs':>4} {'ms wall':>8} {'ms cpu':>7}")
    walls, cpus, gaps = [], [], []
    for r in recs:
        lo = f"{r['lower']:8.4f}" if math.isfinite(float(r["lower"])) else f"{'-':>8}"  # type: ignore[arg-type]
        up = f"{r['upper']:8.4f}" if math.isfinite(float(r["upper"])) else f"{'-':>8}"  # type: ignore[arg-type]
        g = float(r["gap"])  # type: ignore[arg-type]
        gap = f"{g:7.3%}" if math.isfinite(g) else f"{'-':>7}"
        print(f"  {r['name']:<16} {r['n']:4d} {r['status']:<9} {lo} {up} {gap} {r['runs']:4d} {r['wall']:8.0f} {r['cpu']:7.0f}", flush=True)
        if r["status"] != ClearanceStatus.CAGED.value:
            walls.append(float(r["wall"]))  # type: ignore[arg-type]
            cpus.append(float(r["cpu"]))  # type: ignore[arg-type]
        if r["status"] == ClearanceStatus.ESCAPES.value:
            gaps.append(g)
    counts = {s.value: sum(1 for r in recs if r["status"] == s.value) for s in ClearanceStatus}
    print("  statuses: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    if walls:
        print(f"  non-caged placements: median {np.median(walls):.0f} ms wall, {np.median(cpus):.0f} ms CPU (p90 {np.percentile(walls, 90):.0f} ms wall)")
    if gaps:
        print(f"  largest gap of the 'escapes' results: {max(gaps):.3%} of D (goal ≤ 0.5 %)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="4 placements")
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--tolerance", type=float, default=0.005)
    ap.add_argument("--no-baseline", action="store_true", help="skip the old code's run")
    ap.add_argument("--also", metavar="REF", default=None, help="also time this git revision (e.g. the previous tip), printed beside")
    a = ap.parse_args()
    n = 4 if a.quick else a.count
    from benchmarks._reference import print_reference

    print_reference()
    print(f"escape_clearance at tolerance {a.tolerance:.2%} of D, {n} placements; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"goal: median ≤ 30 ms per placement with gap ≤ 0.5 % D; anchor: {ANCHOR}")
    new = measure(n, a.tolerance)
    summary("this tree", new)
    if not a.no_baseline:
        from benchmarks._baseline import run_baseline

        old = run_baseline(BASELINE, SNIPPET.format(n=n, tol=a.tolerance))
        summary(f"baseline {BASELINE} (main before this round: straight screen, then the verifier's run, widening, capture probe)", old)
        c_new = np.median([float(r["cpu"]) for r in new if r["status"] != "caged"] or [math.nan])
        c_old = np.median([float(r["cpu"]) for r in old if r["status"] != "caged"] or [math.nan])
        print(f"median CPU per non-caged placement: {c_old:.0f} ms old, {c_new:.0f} ms new ({c_old / c_new:.1f}× faster)")
        e_old = sum(int(r["evaluations"]) for r in old)
        e_new = sum(int(r["evaluations"]) for r in new)
        print(f"slice evaluations in all (load-independent): {e_old} old, {e_new} new; verifier runs {sum(int(r['runs']) for r in old)} old, "
              f"{sum(int(r['runs']) for r in new)} new")
    if a.also:
        from benchmarks._baseline import run_baseline

        prev = run_baseline(a.also, SNIPPET.format(n=n, tol=a.tolerance))
        summary(f"revision {a.also}", prev)
        c_prev = np.median([float(r["cpu"]) for r in prev if r["status"] != "caged"] or [math.nan])
        c_new = np.median([float(r["cpu"]) for r in new if r["status"] != "caged"] or [math.nan])
        print(f"median CPU per non-caged placement: {c_prev:.0f} ms at {a.also}, {c_new:.0f} ms this tree")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
