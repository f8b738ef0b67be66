"""Placement synthesis: ``plan_cage`` (measure margin) against an exhaustive grid, k = 3 and 4.

Run: ``python benchmarks/bench_plan.py [--quick] [--budget B] [--grid M]``
(``--quick``: the two hard parts letter_s_open and comb_open, budget 15, grid of 8 ring positions;
default every shipped ``scenarios/cage`` part, budget 15, grid 8; ``--no-baseline`` skips the old code).

For each shipped outline (``scenarios/cage/*.toml``, one per shape, point robots as shipped) and
k ∈ {3, 4}: one :func:`analytic.cage.plan.plan_cage` call (seed 0; wall time), and the
**exhaustive grid**: every k-subset of M positions evenly spaced (arc length) on the part's
offset ring at ``r + 0.01 D``, each scored with the same certified all-at-once margin
(:func:`analytic.cage.plan.all_robot_margin` after the certified straight-translation escape
test). Printed: best certified margin / D of each, their ratio (goal ≥ 90 %), time per part
(goal ≤ 10 s, wall and CPU seconds) and the grid's time, and beside them the same ``plan_cage``
call of the baseline revision (:data:`_baseline.BASELINE`, run in a subprocess in the same run).
Wall clock on a shared machine: the load average and the ``_reference.py`` time are printed.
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

from analytic.cage.plan import _Rings, _Scorer, plan_cage  # noqa: E402
from analytic.cage.verify import CageStatus  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402

PARTS = ["tee_open", "l_bracket_open", "comb_open", "letter_g_open", "letter_c_caged", "letter_s_open", "spanner_caged"]
GOAL = "goals: plan_cage ≤ 10 s per part; its best certified margin ≥ 90 % of the exhaustive grid's best"
ANCHOR = "Aceituno-Cabezas et al.: mixed-integer cage synthesis (MATLAB + Gurobi, 2–4 fingers, convex pieces), no certified quality"


def grid_best(P, k: int, r: float, M: int) -> tuple[float, int, int, float]:
    """Best certified margin over every k-subset of M ring positions: (margin, caged count, scored, seconds)."""
    t0 = time.perf_counter()
    rings = _Rings(P, r)
    pts = np.array([rings.point(u, 0.01 * P.diameter) for u in np.arange(M) / M])
    score = _Scorer(P, r, "margin", None, (), None, 0.01, 3000)
    best, caged = -1.0, 0
    for idx in itertools.combinations(range(M), k):
        pc = score(pts[list(idx)])
        if pc is not None and pc.status == CageStatus.CAPTURED:
            caged += 1
            best = max(best, pc.score)
    return best, caged, score.scored + score.cheap, time.perf_counter() - t0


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
    ap.add_argument("--budget", type=int)
    ap.add_argument("--grid", type=int)
    ap.add_argument("--parts", nargs="*")
    ap.add_argument("--no-baseline", action="store_true")
    a = ap.parse_args()
    budget = a.budget or 15
    M = a.grid or 8
    parts = a.parts or (["letter_s_open", "comb_open"] if a.quick else PARTS)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; budget {budget}, grid {M} ring positions at r + 1 % D")
    print_reference()
    old: dict[str, list[float]] = {}
    if not a.no_baseline:
        old = run_baseline(BASELINE, OLD.format(parts=list(parts), budget=budget))
        print(f"baseline {BASELINE} run; load average now {os.getloadavg()[0]:.2f}")
    for name in parts:
        s = Scenario.load(ROOT / "scenarios" / "cage" / f"{name}.toml")
        P, r = s.polygon, s.radius
        D = P.diameter
        for k in (3, 4):
            t0, c0 = time.perf_counter(), time.process_time()
            plan = plan_cage(P, k, r, budget=budget, seed=0)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            b = plan.best
            mine = b.score if b is not None and b.status == CageStatus.CAPTURED else -1.0
            gb, gc, gs, gt = grid_best(P, k, r, M)
            ratio = f"{mine / gb:.0%}" if gb > 0 and mine >= 0 else ("both none" if gb < 0 and mine < 0 else ("grid none" if gb < 0 else "n/a"))
            o = old.get(f"{name}/{k}")
            was = (f" | {BASELINE} {_frac(o[0], 1.0)} D in {o[1]:5.1f} s ({o[2]:.1f} s CPU)" + (f", / grid {o[0] * D / gb:.0%}" if gb > 0 and o[0] >= 0 else "")) if o else ""
            print(
                f"{name:15s} {len(P.vertices):3d} v k={k}: plan {_frac(mine, D)} D in {wall:5.1f} s ({cpu:.1f} s CPU; {plan.scored} tested, {plan.cheap} by translation) | "
                f"grid {_frac(gb, D)} D ({gc} cages of {gs} sets) in {gt:5.1f} s | plan / grid {ratio}{was}",
                flush=True,
            )
    print(GOAL)
    print(ANCHOR)


if __name__ == "__main__":
    main()
