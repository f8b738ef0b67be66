"""Energy-budgeted shaking that spends the budget: the ``pump`` shaker against the default cycle.

Run: ``python benchmarks/bench_energy_pump.py [--trials N] [--max-time T] [--scenarios a,b]``
(defaults: 6 trials per level, 3 T per trial, every scenario of scenarios/energy/; serial: the
machine is shared). For each scenario and each shaker set — ``before``: the campaign's default
cycle (random, ou, sweep, twist), ``after``: ``pump``
(:class:`cagesim.physics.shakers_theory_free.EnergyPumpShaker`) — one energy campaign without
path replays at ``1.0 × lower · (1 − δ₀)`` and ``1, 1.5, 3 × upper · (1 + δ₀)``; printed: the
theory-free escape rate per factor above (Wilson 95 %), the escapes below ``lower · (1 − δ)``
(measured δ; goal 0) and the measured δ, and the CPU seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from cagesim.validation.energy_campaign import DEFAULT_SHAKERS, validate_energy
from cagesim.validation.power import wilson

SETS = {"before": DEFAULT_SHAKERS, "after": ("pump",)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=6)
    ap.add_argument("--max-time", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenarios", default="", help="comma-separated stems (default: all)")
    args = ap.parse_args()
    paths = sorted((ROOT / "scenarios" / "energy").glob("*.toml"))
    if args.scenarios:
        paths = [p for p in paths if p.stem in args.scenarios.split(",")]
    print(f"{len(paths)} scenarios, {args.trials} trials per level, {args.max_time} T, seed {args.seed}, serial")
    totals: dict[str, dict[float, list[int]]] = {k: {} for k in SETS}
    below: dict[str, list[int]] = {k: [0, 0] for k in SETS}
    cpu = dict.fromkeys(SETS, 0.0)
    for path in paths:
        for name, shakers in SETS.items():
            t0 = time.process_time()
            rep = validate_energy(path, trials=args.trials, seed=args.seed, levels=((1.0,), (1.0, 1.5, 3.0)), shakers=shakers,
                                  max_time=args.max_time, replay=False)
            cpu[name] += time.process_time() - t0
            cells = []
            for s in rep.levels:
                if s.level.side == "above":
                    acc = totals[name].setdefault(s.level.factor, [0, 0])
                    acc[0] += s.shaking_escapes
                    acc[1] += s.shaking
                    cells.append(f"{s.level.factor:g}x {s.shaking_escapes}/{s.shaking}")
            n_below = sum(s.shaking for s in rep.levels if s.level.side == "below")
            below[name][0] += rep.escapes_below
            below[name][1] += n_below
            print(f"{path.stem:22s} {name:6s} {rep.status:8s} above: {', '.join(cells) or '-':28s} "
                  f"below: {rep.escapes_below}/{n_below} escapes, delta {rep.delta:.4f}")
            sys.stdout.flush()
    print()
    for name in SETS:
        rows = []
        for factor in sorted(totals[name]):
            k, n = totals[name][factor]
            lo, hi = wilson(k, n)
            rows.append(f"{factor:g}x {k}/{n} = {100 * k / max(n, 1):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]")
        print(f"{name:6s} ({', '.join(SETS[name])}): escape rate above upper*(1+delta0): {'; '.join(rows)}; "
              f"escapes below lower*(1-delta): {below[name][0]}/{below[name][1]}; CPU {cpu[name]:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
