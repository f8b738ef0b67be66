"""Quick measurement: theory-free escape rate of energy-budgeted shakers, per budget level.

    python benchmarks/measure_energy_shakers.py [--trials N] [--max-time T] [--shakers a,b,...] [--scenarios s,t]

For every scenario of scenarios/energy/ (``escape_energy`` once, cached in /tmp), runs ``--trials``
energy-budgeted trials (:func:`cagesim.physics.trial.run_trial` with ``energy_budget``) of each
shaker at ``1.0 × lower · (1 − δ₀)`` (an escape there is a finding, printed) and at
``1, 1.5, 3 × upper · (1 + δ₀)`` (δ₀ = 0.05), the robots and radius as the physics places them,
and prints per shaker the escape rate per level with Wilson 95 % intervals, the escapes below,
and the CPU seconds. Shaker specs as in measure_shakers.py: ``name``, ``name:key=v;key=v`` and
``@T`` for a trial length. Serial (the machine is shared): before and after in one run.
"""

from __future__ import annotations

import argparse
import pickle
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analytic import escape_energy  # noqa: E402
from benchmarks.measure_shakers import build  # noqa: E402
from cagesim.physics.trial import run_trial  # noqa: E402
from cagesim.physics.world import PhysicsSettings, build_world  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402
from cagesim.validation.backends import trial_seed  # noqa: E402
from cagesim.validation.power import wilson  # noqa: E402

DELTA0 = 0.05
ABOVE = (1.0, 1.5, 3.0)


def _ci(k: int, n: int) -> str:
    lo, hi = wilson(k, n) if n else (0.0, 1.0)
    return f"{k}/{n} = {100 * k / max(n, 1):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


def _bounds(path: Path) -> tuple[float, float]:
    """``(lower, upper)`` of ``escape_energy`` for the scenario (cached)."""
    cache = Path(f"/tmp/measure_energy_{path.stem}.pkl")
    if cache.exists():
        got: tuple[float, float] = pickle.loads(cache.read_bytes())
        return got
    sc = Scenario.load(path)
    w = _world(sc)
    e = escape_energy(sc.polygon, w.robots, w.radius, field=tuple(sc.energy["field"]), tolerance=float(sc.energy.get("tolerance", 0.01)))
    cache.write_bytes(pickle.dumps((float(e.lower), float(e.upper))))
    return float(e.lower), float(e.upper)


def _world(sc: Scenario):  # noqa: ANN202
    settings = PhysicsSettings.derive(sc.polygon, sc.radius, **dict(sc.physics))
    return build_world(sc.polygon, sc.robots, sc.radius, settings, field=tuple(sc.energy["field"]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=12, help="trials per level, shaker and scenario")
    ap.add_argument("--max-time", type=float, default=4.0)
    ap.add_argument("--shakers", default="random+ou+sweep+twist,explore-pump,budget-pump", help="comma-separated specs (module docstring)")
    ap.add_argument("--below", default="1.0", help="factors of lower*(1-delta0) below (default 1.0; 0.5,0.8,1.0 weighs the CPU as a campaign does)")
    ap.add_argument("--scenarios", default="", help="comma-separated stems (default: all)")
    args = ap.parse_args()
    paths = sorted((ROOT / "scenarios" / "energy").glob("*.toml"))
    if args.scenarios:
        paths = [p for p in paths if p.stem in args.scenarios.split(",")]
    work = []
    for p in paths:
        sc = Scenario.load(p)
        lo, up = _bounds(p)
        if up == float("inf"):
            print(f"{p.stem}: caged at every energy (skipped)")
            continue
        work.append((p.stem, sc, lo, up))
    print(f"{len(work)} scenarios, {args.trials} trials per level and shaker, {args.max_time:g} T unless @T, serial, "
          "the specs interleaved trial by trial (a shared machine's load weighs on all alike)")
    specs = args.shakers.split(",")
    parsed = []
    for spec in specs:
        name, _, t = spec.partition("@")
        parsed.append((name, name.split("+"), float(t) if t else args.max_time))
    acc = {spec: {f: [0, 0] for f in ABOVE} for spec in specs}
    below = {spec: [0, 0] for spec in specs}
    cpu = dict.fromkeys(specs, 0.0)
    simt = {spec: [0.0, 0] for spec in specs}
    rows: dict[str, list[str]] = {spec: [] for spec in specs}
    levels = [("below", float(f)) for f in args.below.split(",")] + [("above", f) for f in ABOVE]
    for stem, sc, lo, up in work:
        w = _world(sc)
        cells: dict[str, list[str]] = {spec: [] for spec in specs}
        for li, (side, factor) in enumerate(levels):
            budget = lo * (1 - DELTA0) * factor if side == "below" else up * (1 + DELTA0) * factor
            k = dict.fromkeys(specs, 0)
            for j in range(args.trials):
                for spec, (name, members, tmax) in zip(specs, parsed):
                    t0 = time.process_time()
                    r = run_trial(w, build(members[j % len(members)]), trial_seed(0, li, j), tmax, energy_budget=budget)
                    cpu[spec] += time.process_time() - t0
                    simt[spec][0] += r.sim_time
                    simt[spec][1] += 1
                    esc = r.outcome.value == "escaped"
                    k[spec] += esc
                    if side == "below" and esc:
                        print(f"  FINDING {stem} {name}: escape below lower*(1-delta0) at E={budget:.4g}, trial {j}")
            for spec in specs:
                if side == "below":
                    below[spec][0] += k[spec]
                    below[spec][1] += args.trials
                else:
                    acc[spec][factor][0] += k[spec]
                    acc[spec][factor][1] += args.trials
                    cells[spec].append(f"{factor:g}x {k[spec]}/{args.trials}")
        for spec in specs:
            rows[spec].append(f"{stem} {' '.join(cells[spec])}")
    cpu0 = cpu[specs[0]]
    for spec in specs:
        print(f"{spec}: " + "; ".join(f"{f:g}x upper {_ci(*acc[spec][f])}" for f in ABOVE)
              + f"; escapes below lower*(1-delta0) {below[spec][0]}/{below[spec][1]}; mean trial {simt[spec][0] / max(simt[spec][1], 1):.2f} T; "
              + f"CPU {cpu[spec]:.1f} s ({cpu[spec] / cpu0:.2f} x the first)", flush=True)
        print("    " + " | ".join(rows[spec]), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
