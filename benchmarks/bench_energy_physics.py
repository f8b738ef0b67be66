"""Physics against the escape-energy bounds: energy campaigns over every scenario in scenarios/energy/.

Run: ``python benchmarks/bench_energy_physics.py [--trials N] [--workers K] [--max-time T] [--log DIR] [--placements sample --samples N]``
(defaults: 34 theory-free trials per level, 2 workers, 4 T per shaking trial: 1,010 trials).

For each scenario :func:`cagesim.validation.energy_campaign.validate_energy` computes
``escape_energy`` once (robots and radius as the physics places them), then runs energy-budgeted
trials at ``E_inject`` = 0.5, 0.8, 1.0 × ``lower · (1 − δ₀)`` and 1.0, 1.5, 3.0 × ``upper · (1 + δ₀)``
(δ₀ = 0.05; a part caged at every energy gets the levels as fractions of ``g · D``, all below):
theory-free shaking with the energy campaigns' default shaker (:data:`~cagesim.validation.energy_campaign.DEFAULT_SHAKERS`, ``budget-pump``; before issue 21 the cycle random, ou, sweep, twist) and one path replay per level.

Printed: per scenario the bounds and the levels; then the goal figures — escapes below
``lower · (1 − δ)`` with the measured δ (goal 0; any is a finding, listed with trial ids),
contradictions (escapes with ``E_inject < lower``), δ measured (largest energy the physics gave a
trial beyond its budget, over the budget), the replay escape rate and the theory-free escape
rates above ``upper``. Times are wall-clock on a shared 2-core machine (load printed).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from cagesim.validation.backends import PoolBackend, SerialBackend
from cagesim.validation.energy_campaign import validate_energy
from cagesim.validation.power import wilson


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=34, help="theory-free trials per level (default 34)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-time", type=float, default=4.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--log", type=Path, help="folder for one MCAP log per scenario")
    ap.add_argument("--placements", default=None, help="sweep the free robot: sample (with --samples) or grid:N (default: the scenario's placement only)")
    ap.add_argument("--samples", type=int, default=10, help="draws for --placements sample (default 10)")
    args = ap.parse_args()
    scenarios = sorted((ROOT / "scenarios" / "energy").glob("*.toml"))
    print(f"energy campaigns: {len(scenarios)} scenarios, {args.trials} shaking trials per level, {args.workers} workers, "
          f"load average {os.getloadavg()[0]:.2f}")
    reports = []
    wall0 = time.perf_counter()
    backend = PoolBackend(args.workers) if args.workers > 1 else SerialBackend()
    with backend:
        for path in scenarios:
            t0 = time.perf_counter()
            log = args.log / f"energy_{path.stem}.mcap" if args.log else None
            rep = validate_energy(path, trials=args.trials, seed=args.seed, backend=backend, log=log, max_time=args.max_time,
                                  placements=args.placements, samples=args.samples)
            reports.append(rep)
            print("\n".join(rep.summary_lines()))
            print(f"  {len(rep.trials)} trials in {time.perf_counter() - t0:.1f} s wall (escape_energy {rep.analytic_seconds:.1f} s CPU)")
            sys.stdout.flush()
    wall = time.perf_counter() - wall0
    trials = [t for r in reports for t in r.trials]
    def side(r, t) -> str:  # noqa: ANN001
        return next(s.level.side for s in r.levels if s.placement == t.placement and s.level.index == t.level)

    below = [t for r in reports for t in r.trials if side(r, t) == "below"]
    invalid = sum(t.outcome == "invalid" for t in trials)
    print()
    print(f"total: {len(trials)} trials ({len(below)} at budgets below lower(1-delta0), {invalid} invalid) in {wall:.0f} s wall")
    esc_below = sum(r.escapes_below for r in reports)
    print(f"escapes below lower*(1-delta) (measured delta per scenario; goal 0): {esc_below}")
    contra = [(r.scenario, c) for r in reports for c in r.contradictions]
    print(f"contradictions (escape with E_inject < lower): {len(contra)}")
    for name, c in contra:
        print(f"  FINDING {name}: trial {c.trial_id} seed {c.seed} {c.shaker} E_inject {c.e_inject:.6g} escaped at t={c.escape_time}")
    deltas = ", ".join(f"{r.scenario}: {r.delta:.4f}" for r in reports)
    print(f"delta measured (max over trials of (max(0, max E_mech - E_inject) + g*max penetration) / E_inject): {deltas}")
    print(f"delta max {max(r.delta for r in reports):.4f} (nominal 0.05: {'within' if all(r.delta_ok for r in reports) else 'EXCEEDED'})")
    reps = [(t.escaped) for r in reports for t in r.trials if t.kind == "replay" and side(r, t) == "above"]
    print(f"path replay escape rate above upper*(1+delta0): {sum(reps)}/{len(reps)}")
    reps_below = [(t.escaped) for r in reports for t in r.trials if t.kind == "replay" and side(r, t) == "below"]
    print(f"path replay escapes below lower*(1-delta0): {sum(reps_below)}/{len(reps_below)}")
    for factor in sorted({s.level.factor for r in reports for s in r.levels if s.level.side == "above"}):
        rows = [(r.scenario, s) for r in reports for s in r.levels if s.level.side == "above" and s.level.factor == factor]
        k = sum(s.shaking_escapes for _, s in rows)
        n = sum(s.shaking for _, s in rows)
        per = ", ".join(f"{name} {s.shaking_escapes}/{s.shaking}" for name, s in rows)
        lo, hi = wilson(k, n)
        print(f"theory-free escape rate at {factor:g} x upper*(1+delta0): {k}/{n} = {k / max(n, 1):.1%} [Wilson 95 % {lo:.1%}, {hi:.1%}] ({per})")
    for r in reports:
        print(f"{r.scenario}: {r.power.get('sentence', '')}")
    by_shaker: dict[str, list[int]] = {}
    for r in reports:
        for t in r.trials:
            if t.kind == "shake" and side(r, t) == "above" and t.outcome != "invalid":
                by_shaker.setdefault(t.shaker, [0, 0])
                by_shaker[t.shaker][0] += t.escaped
                by_shaker[t.shaker][1] += 1
    print("theory-free escape rate above upper by shaker: " + ", ".join(f"{k} {a}/{b}" for k, (a, b) in sorted(by_shaker.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
