"""Energy coverage (issue 21): ≥ 1,000 shaking trials over ≥ 10 placements per energy scenario, 0 escapes below ``lower · (1 − δ)``.

Run: ``python benchmarks/bench_energy_coverage.py [--scenarios a,b] [--samples N] [--trials K] [--max-time T] [--shaker S] [--replay]``
(defaults: every scenario of scenarios/energy/, the scenario's placement + 12 draws near the
part, 16 shaking trials per level and placement, 4 T, the energy campaigns' default shaker,
no path replays; serial, so the CPU printed is the campaign's). ``--quick``: 2 draws, 2 trials,
1 T (a smoke run of a few minutes).

Each scenario is one energy campaign (:func:`cagesim.validation.energy_campaign.validate_energy`,
``placements="sample"``): every placement of the free robot gets its own ``escape_energy`` bounds
and its levels — 0.5, 0.8, 1.0 × ``lower · (1 − δ₀)`` and 1, 1.5, 3 × ``upper · (1 + δ₀)``
(δ₀ = 0.05; a placement caged at every energy gets all six as fractions of ``g · D``, below; one
the part falls out of — ``upper`` within the bounds' tolerance of 0 — gets none above, and none
below when ``lower = 0``). So 11 placements × 6 levels × 16 trials give about 1,056 shaking
trials, half of them below; placements without levels are counted apart.

Printed per scenario: the placements (used, skipped on the part / on a robot, by status), the
shaking trials and those below ``lower · (1 − δ₀)``, the escapes below ``lower · (1 − δ)``
(measured δ; goal 0) and the contradictions (escapes with ``E_inject < lower``), the measured δ,
the theory-free escape rates at 1×, 1.5×, 3× ``upper · (1 + δ₀)`` pooled over placements
(Wilson 95 %), the invalid trials, and the CPU seconds (escape_energy and trials), with the
``_reference.py`` time. ``--shaker random+ou+sweep+twist`` runs the cycle of before issue 21.
``--design near``: instead of draws near the part, ``--samples`` placements on rings around the
scenario's free robot (for scenarios where most draws near the part hold nothing, e.g. a
finger of the rectangle moved anywhere near it). The free robot: ``[energy] free``.

Measured (issue 21, budget-pump, 4 T, on the shared 2-core machine, load ~2-10; CPU includes escape_energy):
``--scenarios disc_on_three --samples 12 --trials 16``: 11 placements, 1,056 trials (528 below),
0 escapes below lower·(1 − δ), δ 0.0098, 23 % / 76 % / 99 % at 1 / 1.5 / 3 × upper·(1 + δ₀), 147 s CPU;
``--scenarios rectangle_two_fingers --design near --samples 28 --trials 16``: 12 placements,
1,152 trials (576 below), 0, δ 0.0076, 10 % / 79 % / 100 %, 181 s CPU;
``--scenarios parallel_jaw --design near --samples 24 --trials 16``: 11 placements, 1,056 trials
(528 below), 0, δ 0.011, 5 % / 46 % / 100 %, 226 s CPU (escape_energy 110 s of it);
``--scenarios u_hanging --design near --samples 48 --trials 24``: 13 placements (8 with levels), 1,152
trials (576 below), 0, δ 0.0133, 1 % / 56 % / 90 %, 353 s CPU (escape_energy 15 s);
``--scenarios four_disc_L --samples 12 --trials 32``: 10 placements (6 with levels, 3 with levels
above), 1,056 trials (768 below), 0, δ 0.187, 1 % / 12 % / 48 %, 205 s CPU (escape_energy 57 s).

``--shaker soft-budget-pump`` (the pump that does no work past the budget, :mod:`cagesim.physics.pump`),
the same designs: four_disc_L 1,056 trials (768 below), 0, δ 0.0213, 6 % / 24 % / 53 %, 221 s CPU
(escape_energy 58 s); parallel_jaw 1,056 (528), 0, δ 0.0022, 6 % / 62 % / 100 %, 238 s CPU (escape_energy 90 s);
disc_on_three 1,056 (528), 0, δ 0.0012, 13 % / 82 % / 97 %, 275 s CPU (escape_energy 14 s; run an hour
after budget-pump's, at another load: not a controlled CPU comparison); rectangle_two_fingers 1,152 (576), 0, δ 0.0018,
15 % / 88 % / 100 %, 244 s CPU (escape_energy 5 s); u_hanging 1,152 (576), 0, δ 0.0018, 1 % / 62 % / 90 %,
382 s CPU (escape_energy 10 s). Not the default: its
rates are not better everywhere (disc_on_three at 1× and 3×) and its CPU was not shown within 2 × the old cycle.
four_disc_L's δ of 0.19 under budget-pump is the pump's overshoot past the gate at a placement whose
lowest level is 0.6 % g·D; its escapes stay rare because the energy sits at the budget with the gate
closed (85-91 % of the steps at 1.5 ×): the part is thrown and coasts, with no authority left where
the saddle needs a lift, a tilt and a sideways move at once.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from benchmarks._reference import print_reference  # noqa: E402
from cagesim.physics.world import PhysicsSettings, build_world  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402
from cagesim.validation.energy_campaign import DEFAULT_SHAKERS, validate_energy  # noqa: E402
from cagesim.validation.power import wilson  # noqa: E402


def _rate(k: int, n: int) -> str:
    lo, hi = wilson(k, n) if n else (0.0, 1.0)
    return f"{k}/{n} = {100 * k / max(n, 1):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


def _free(path: Path) -> str:
    """The scenario's free robot: ``[energy] free`` when it names a robot, else the last robot (as the campaign)."""
    sc = Scenario.load(path)
    name = str(sc.energy.get("free", ""))
    return name if name in sc.robot_names else sc.robot_names[-1]


def near_design(path: Path, n: int) -> np.ndarray:
    """``n`` placements of the free robot around the scenario's (as the physics places it): rings of
    radius 0.02, 0.04, 0.06 … D, 8 directions each, the first ring turned by 22.5°, and so on
    (those on the part or on a robot are skipped by the campaign)."""
    sc = Scenario.load(path)
    settings = PhysicsSettings.derive(sc.polygon, sc.radius, **dict(sc.physics))
    w = build_world(sc.polygon, sc.robots, sc.radius, settings, field=tuple(sc.energy.get("field", (0.0, -1.0))))
    c = np.asarray(w.robots, dtype=float).reshape(-1, 2)[sc.robot_names.index(_free(path))]
    D = float(sc.polygon.diameter)
    pts = []
    for k in range(n):
        ring, j = divmod(k, 8)
        ang = 2 * math.pi * j / 8 + (math.pi / 8 if ring % 2 == 0 else 0.0)
        rho = 0.02 * D * (ring + 1)
        pts.append((c[0] + rho * math.cos(ang), c[1] + rho * math.sin(ang)))
    return np.array(pts, dtype=float)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="", help="comma-separated stems of scenarios/energy/ (default: all)")
    ap.add_argument("--samples", type=int, default=12, help="draws near the part besides the scenario's placement (default 12)")
    ap.add_argument("--trials", type=int, default=16, help="shaking trials per level and placement (default 16)")
    ap.add_argument("--max-time", type=float, default=4.0, help="T per shaking trial (default 4, the campaigns')")
    ap.add_argument("--shaker", default="+".join(DEFAULT_SHAKERS), help="shaker names joined by + (trial k uses the k-th in turn)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--replay", action="store_true", help="also replay the upper bound's path at every level (slow: up to ~90 T each)")
    ap.add_argument("--design", default="sample", help="sample (draws near the part, default) or near (a ring design around the scenario's free robot)")
    ap.add_argument("--quick", action="store_true", help="2 draws, 2 trials, 1 T: a smoke run")
    args = ap.parse_args()
    if args.quick:
        args.samples, args.trials, args.max_time = 2, 2, 1.0
    paths = sorted((ROOT / "scenarios" / "energy").glob("*.toml"))
    if args.scenarios:
        paths = [p for p in paths if p.stem in args.scenarios.split(",")]
    shakers = tuple(args.shaker.split("+"))
    if args.design not in ("sample", "near"):
        ap.error(f"--design: sample or near, got {args.design!r}")
    print(f"energy coverage: {len(paths)} scenarios, the scenario's placement + {args.samples} draws near the part, {args.trials} shaking trials "
          f"per level and placement, {args.max_time:g} T, shaker {args.shaker}, replay {'on' if args.replay else 'off'}, serial; "
          f"load average {os.getloadavg()[0]:.2f}")
    print_reference()
    header = f"{'scenario':22s} {'placements':>10s} {'trials':>7s} {'below':>6s} {'esc<lo(1-d)':>11s} {'contra':>6s} {'delta':>7s}  " \
             f"{'1x upper':>20s} {'1.5x upper':>20s} {'3x upper':>20s} {'invalid':>7s} {'CPU s':>7s}"
    rows = []
    for path in paths:
        t0 = time.process_time()
        placements = "sample" if args.design == "sample" else near_design(path, args.samples)
        rep = validate_energy(path, trials=args.trials, seed=args.seed, max_time=args.max_time, shakers=shakers, replay=args.replay,
                              placements=placements, samples=args.samples, free=_free(path))
        cpu = time.process_time() - t0
        side = {(s.placement, s.level.index): s.level.side for s in rep.levels}
        shake = [t for t in rep.trials if t.kind == "shake"]
        below = [t for t in shake if side[(t.placement, t.level)] == "below"]
        rates = rep.power["rates_above"]
        statuses: dict[str, int] = {}
        for p in rep.placements:
            statuses[p["status"]] = statuses.get(p["status"], 0) + 1
        with_levels = len({s.placement for s in rep.levels})
        invalid = sum(t.outcome == "invalid" for t in rep.trials)
        row = (f"{path.stem:22s} {len(rep.placements):>10d} {len(shake):>7d} {len(below):>6d} {rep.escapes_below:>11d} {len(rep.contradictions):>6d} "
               f"{rep.delta:>7.4f}  " + " ".join(f"{_rate(rates[k]['escaped'], rates[k]['trials']):>20s}" for k in ("1x", "1.5x", "3x"))
               + f" {invalid:>7d} {cpu:>7.0f}")
        rows.append(row)
        print(f"{path.stem}: {len(rep.placements)} placements of {args.samples + 1} drawn (the rest on the part or a robot), "
              f"{with_levels} with levels (the others: the part falls out); by status {statuses}; escape_energy {rep.analytic_seconds:.1f} s CPU; "
              f"delta {'within' if rep.delta_ok else 'EXCEEDS'} the nominal {rep.delta_nominal:g}"
              + (f"; replay escape rate above {rep.replay_escape_rate:.0%}" if rep.replay_escape_rate is not None else ""))
        for c in rep.contradictions:
            print(f"  FINDING {path.stem}: placement {c.placement} trial {c.trial_id} seed {c.seed} {c.shaker} escaped at E_inject {c.e_inject:.6g} < lower")
        print(header)
        print(row, flush=True)
    print()
    print(header)
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
