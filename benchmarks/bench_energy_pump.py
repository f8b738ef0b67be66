"""Energy-budgeted shaking that spends the budget: the ``pump`` shaker against the default cycle.

Run: ``python benchmarks/bench_energy_pump.py [--trials N] [--max-time T] [--scenarios a,b]``
(defaults: 8 trials per level and shaker set, 3 T per trial, every scenario of
scenarios/energy/; serial: the machine is shared). One energy campaign per scenario
(``escape_energy`` once), without path replays, at ``1.0 × lower · (1 − δ₀)`` and
``1, 1.5, 3 × upper · (1 + δ₀)``, its trials split between two shaker sets — ``before``: the
campaign's default cycle (random, ou, sweep, twist), ``after``: ``pump``
(:class:`cagesim.physics.shakers_theory_free.EnergyPumpShaker`). Printed: per set the
theory-free escape rate per factor above (Wilson 95 %), the escapes below ``lower · (1 − δ)``
(measured δ; goal 0), and the CPU seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from cagesim.validation.energy_campaign import validate_energy
from cagesim.validation.power import wilson

#: The energy campaign's default cycle before issue 21 (now ``explore-pump``).
DEFAULT_SHAKERS = ("random", "ou", "sweep", "twist")
SETS = {"before": DEFAULT_SHAKERS, "after": ("pump",)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=8, help="trials per level and shaker set (a multiple of 4)")
    ap.add_argument("--max-time", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenarios", default="", help="comma-separated stems (default: all)")
    args = ap.parse_args()
    paths = sorted((ROOT / "scenarios" / "energy").glob("*.toml"))
    if args.scenarios:
        paths = [p for p in paths if p.stem in args.scenarios.split(",")]
    # one campaign per scenario (escape_energy once): trial k of a level uses cycle[k % 8], half
    # the default cycle (before), half the pump (after)
    cycle = (*DEFAULT_SHAKERS, *("pump",) * len(DEFAULT_SHAKERS))
    per = max(1, args.trials // len(DEFAULT_SHAKERS))
    print(f"{len(paths)} scenarios, {per * len(DEFAULT_SHAKERS)} trials per level and set, {args.max_time} T, seed {args.seed}, serial")
    totals: dict[str, dict[float, list[int]]] = {k: {} for k in SETS}
    below = {k: [0, 0] for k in SETS}
    cpu = 0.0
    for path in paths:
        t0 = time.process_time()
        rep = validate_energy(path, trials=per * len(cycle), seed=args.seed, levels=((1.0,), (1.0, 1.5, 3.0)), shakers=cycle,
                              max_time=args.max_time, replay=False)
        cpu += time.process_time() - t0
        lower_ok = rep.lower * (1.0 - rep.delta)
        for name, names in SETS.items():
            cells = []
            for s in rep.levels:
                mine = [t for t in rep.trials if t.level == s.level.index and t.shaker in names and t.outcome != "invalid"]
                k = sum(t.escaped for t in mine)
                if s.level.side == "above":
                    acc = totals[name].setdefault(s.level.factor, [0, 0])
                    acc[0] += k
                    acc[1] += len(mine)
                    cells.append(f"{s.level.factor:g}x {k}/{len(mine)}")
                else:
                    below[name][0] += sum(t.escaped for t in mine if t.e_inject < lower_ok)
                    below[name][1] += len(mine)
            nb = sum(t.escaped for t in rep.trials if t.shaker in names and rep.levels[t.level].level.side == "below")
            print(f"{path.stem:22s} {name:6s} {rep.status:8s} above: {', '.join(cells) or '-':28s} below: {nb} escapes")
        print(f"{'':22s} delta {rep.delta:.4f}, escapes below lower*(1-delta) {rep.escapes_below}, {time.process_time() - t0:.0f} s CPU")
        sys.stdout.flush()
    print()
    for name in SETS:
        rows = []
        for factor in sorted(totals[name]):
            k, n = totals[name][factor]
            lo, hi = wilson(k, n)
            rows.append(f"{factor:g}x {k}/{n} = {100 * k / max(n, 1):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]")
        print(f"{name:6s} ({', '.join(SETS[name])}): escape rate above upper*(1+delta0): {'; '.join(rows)}; "
              f"escapes below lower*(1-delta): {below[name][0]}/{below[name][1]}")
    print(f"CPU {cpu:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
