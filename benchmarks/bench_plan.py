"""Placement synthesis: ``plan_cage`` (measure margin) against an exhaustive grid, k = 3 and 4.

Run: ``python benchmarks/bench_plan.py [--quick | --all] [--budget B] [--grid M] [--no-baseline]``
(default: tee_open, l_bracket_open, comb_open and letter_s_open; ``--quick``: the two hard parts
letter_s_open and comb_open; ``--all``: every shipped ``scenarios/cage`` part; budget 15 (the CLI's
default), grid of M = 8 ring positions; ``--no-baseline`` skips the old code).

For each outline (``scenarios/cage/*.toml``, point robots as shipped) and k ∈ {3, 4}: one
:func:`analytic.cage.plan.plan_cage` call (seed 0; wall and CPU seconds, slice evaluations), and the
**exhaustive grid**: every one of the C(M, k) k-subsets of M positions evenly spaced in arc length
on the part's offset ring at ``r + 0.01 D`` (its resolution: one ring, spacing perimeter / M, printed
in % of D), each scored with the same certified all-at-once margin
(:func:`analytic.cage.plan.all_robot_margin`, 3000-slice runs, on the geometric ladder of ratio 1.1,
after the certified straight-translation escape test, which proves the set escapes). Printed: the
best certified margin / D of each, their ratio (goal ≥ 90 %), the plan's time (goal ≤ 10 s wall on
an idle machine) and the grid's, PASS / FAIL against both goals (wall and CPU are printed: on a
shared machine the CPU seconds are the closer figure), and beside them the same ``plan_cage`` call
of the baseline revision (:data:`_baseline.BASELINE`, run in a subprocess in the same run). The
load average and the ``_reference.py`` time are printed.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from _baseline import BASELINE, run_baseline  # noqa: E402
from _reference import print_reference  # noqa: E402

from analytic.cage.part import Part  # noqa: E402
from analytic.cage.plan import _Rings, _Scorer, all_robot_margin, plan_cage  # noqa: E402
from analytic.cage.verify import CageStatus  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402

PARTS = ["tee_open", "l_bracket_open", "comb_open", "letter_s_open"]
ALL_PARTS = ["tee_open", "l_bracket_open", "comb_open", "letter_g_open", "letter_c_caged", "letter_s_open", "spanner_caged"]
GOAL = "goals: plan_cage ≤ 10 s per part; its best certified margin ≥ 90 % of the exhaustive grid's best"
ANCHOR = "Aceituno-Cabezas et al.: mixed-integer cage synthesis (MATLAB + Gurobi, 2–4 fingers, convex pieces), no certified quality"


def grid_best(P, k: int, r: float, M: int) -> tuple[float, int, int, float]:
    """Best certified margin over every k-subset of M ring positions: (margin, caged count, sets, seconds)."""
    t0 = time.perf_counter()
    rings = _Rings(P, r)
    pts = np.array([rings.point(u, 0.01 * P.diameter) for u in np.arange(M) / M])
    score = _Scorer(P, r, "margin", None, (), None, 0.01, 3000)
    part = Part(P, r)  # shapes shared by every set (the margins are the same as with a fresh part each time)
    best, caged, sets = -1.0, 0, 0
    for idx in itertools.combinations(range(M), k):
        R = pts[list(idx)]
        sets += 1
        if not score.valid(R) or score._translation(R) is not None:
            continue
        v, m, _ = all_robot_margin(part, R, r, tolerance=0.01, budget=3000)
        if v.status == CageStatus.CAPTURED:
            caged += 1
            best = max(best, m)
    return best, caged, sets, time.perf_counter() - t0


OLD = """
import json, time
from analytic.cage.plan import plan_cage
from analytic.cage.verify import CageStatus
from cagesim.scenario import Scenario
out = {{}}
for name in {parts!r}:
    s = Scenario.load("scenarios/cage/" + name + ".toml")
    for k in (3, 4):
        t0, c0 = time.perf_counter(), time.process_time()
        b = plan_cage(s.polygon, k, s.radius, budget={budget}, seed=0).best
        m = b.score if b is not None and b.status == CageStatus.CAPTURED else -1.0
        out[name + "/" + str(k)] = [m / s.polygon.diameter, time.perf_counter() - t0, time.process_time() - c0]
print(json.dumps(out))
"""


def _frac(x: float, D: float) -> str:
    return f"{x / D:.3%}" if x >= 0 else "no cage"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--all", action="store_true")
    ap.add_argument("--budget", type=int)
    ap.add_argument("--grid", type=int)
    ap.add_argument("--parts", nargs="*")
    ap.add_argument("--no-baseline", action="store_true")
    a = ap.parse_args()
    budget = a.budget or 15
    M = a.grid or 8
    parts = a.parts or (["letter_s_open", "comb_open"] if a.quick else ALL_PARTS if a.all else PARTS)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; budget {budget}; exhaustive grid: every k-subset of {M} ring positions at r + 1 % D")
    print_reference()
    old: dict[str, list[float]] = {}
    if not a.no_baseline:
        old = run_baseline(BASELINE, OLD.format(parts=list(parts), budget=budget))
        print(f"baseline {BASELINE} run; load average now {os.getloadavg()[0]:.2f}")
    passed = 0
    rows = 0
    for name in parts:
        s = Scenario.load(ROOT / "scenarios" / "cage" / f"{name}.toml")
        P, r = s.polygon, s.radius
        D = P.diameter
        spacing = _Rings(P, r).ring(0.01 * D).length / M
        for k in (3, 4):
            t0, c0 = time.perf_counter(), time.process_time()
            plan = plan_cage(P, k, r, budget=budget, seed=0)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            b = plan.best
            mine = b.score if b is not None and b.status == CageStatus.CAPTURED else -1.0
            gb, gc, gs, gt = grid_best(P, k, r, M)
            if gb > 0:
                ratio = f"{mine / gb:.0%}" if mine >= 0 else "0%"
                good = mine >= 0.9 * gb
            else:
                ratio = "grid none"
                good = True  # nothing to reach
            fast = wall <= 10.0
            verdict = ("PASS" if good and fast else "FAIL") + ("" if fast else f" (wall > 10 s; CPU {cpu:.1f} s {'≤' if cpu <= 10 else '>'} 10)") + ("" if good else " (< 90 % of grid)")
            passed += verdict == "PASS"
            rows += 1
            o = old.get(f"{name}/{k}")
            was = (f" | {BASELINE}: {_frac(o[0], 1.0)} D in {o[1]:.1f} s ({o[2]:.1f} s CPU)" + (f", / grid {o[0] * D / gb:.0%}" if gb > 0 and o[0] >= 0 else "")) if o else ""
            print(
                f"{name:15s} {len(P.vertices):3d} v k={k}: plan {_frac(mine, D)} D in {wall:5.1f} s wall, {cpu:4.1f} s CPU ({plan.evaluations} slice evaluations) | "
                f"grid {_frac(gb, D)} D ({gc} cages of C({M},{k}) = {gs} sets, spacing {spacing / D:.1%} D, {gt:5.1f} s) | plan / grid {ratio} | {verdict}{was}",
                flush=True,
            )
    print(f"{passed} of {rows} PASS; load average at the end {os.getloadavg()[0]:.2f}")
    print(GOAL)
    print(ANCHOR)


if __name__ == "__main__":
    main()
