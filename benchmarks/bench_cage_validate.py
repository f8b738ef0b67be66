"""Physics against the general cage verifier on every scenario of scenarios/cage/ (issue 12, cross-check 4).

    python benchmarks/bench_cage_validate.py [--samples N] [--trials K] [--max-time T] [--workers W] [--free NAME] [--shakers a,b]

For each scenario a validation campaign (:func:`cagesim.validate`, theory ``verify_cage``, the
free robot the scenario's ``[validation] free`` (else ``c``) unless ``--free``) and one line: valid samples, captured / escapes / undecided,
contradictions (captured, yet escaped) in total and at a certified margin ≥ 1 % D, escape-path
replays that escaped, and theory-free discovery on escaping samples. Then the totals, with the
goals: 0 contradictions at margin ≥ 1 % D, 100 % of the replays escape.

``--shakers a,b`` runs the campaigns once per theory-free shaker (same samples, same seeds: the
analytic side is the same) and ends with one line per shaker: escapes with a verified path
found, overall, at margin ≥ 1 % D and per scenario (Wilson 95 %), and CPU seconds — before and
after in one run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cagesim.validation.backends import PoolBackend, SerialBackend  # noqa: E402
from cagesim.validation.power import wilson  # noqa: E402
from cagesim.validation.run import validate  # noqa: E402


def _ci(k: int, n: int) -> str:
    lo, hi = wilson(k, n) if n else (0.0, 1.0)
    return f"{k}/{n} = {100 * k / max(n, 1):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


AT_LEAST_1 = ("1-2%", "2-5%", ">=5%")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=40)
    ap.add_argument("--trials", type=int, default=1)
    ap.add_argument("--max-time", type=float, default=4.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--free", default=None, help="the sampled robot (default: the scenario's [validation] free, else c)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", default="", help="comma list of scenario names (default: all)")
    ap.add_argument("--shakers", default="", help="comma list of theory-free shakers, one round of campaigns each (default: the campaign default)")
    args = ap.parse_args()
    shakers = [s for s in args.shakers.split(",") if s] or [None]
    summary = []
    for shaker in shakers:
        summary.append(_round(args, shaker))
    if len(shakers) > 1 or args.shakers:
        print("\ntheory-free discovery of escapes with a verified path, per shaker (Wilson 95 %)")
        for line in summary:
            print("  " + line)


def _round(args, shaker):  # noqa: ANN001, ANN202
    """One campaign per scenario with ``shaker``; prints the per-scenario lines, returns the summary line."""
    files = sorted((REPO / "scenarios" / "cage").glob("*.toml"))
    if args.only:
        keep = set(args.only.split(","))
        files = [f for f in files if f.stem in keep]
    backend = PoolBackend(args.workers) if args.workers > 1 else SerialBackend()
    tot = dict(points=0, captured=0, undecided=0, contra=0, contra1=0, rep=0, rep_ok=0, rand=0, rand_ok=0, trials=0, invalid=0)
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    per, ge1 = [], [0, 0]
    print(f"shaker {shaker or 'default'}: {args.samples} samples × ({args.trials} theory-free trial of {args.max_time:g} T + replays) per scenario, free robot {args.free or 'as the scenario says'}, {backend.describe()}")
    try:
        for f in files:
            t1 = time.perf_counter()
            r = validate(f, samples=args.samples, trials=args.trials, seed=args.seed, max_time=args.max_time, free=args.free, backend=backend, shaker=shaker)
            cert = r.discovery["certificate"]["overall"]
            rand = r.discovery["random"]["overall"]
            esc = r.points - r.captured_points - r.undecided_points
            c1 = len(r.contradictions_at(0.01))
            print(
                f"  {f.stem:18s} [{r.info.theory}, free {r.info.free}] {r.points:3d} samples: {r.captured_points:3d} captured, {esc:3d} escapes, "
                f"{r.undecided_points:2d} undecided | contradictions {len(r.contradictions)} ({c1} at ≥ 1 % D) | "
                f"replays escaped {cert.escaped}/{cert.total} | theory-free found {rand.escaped}/{rand.total} | "
                f"invalid trials {len(r.invalid_trials)} | {time.perf_counter() - t1:.0f} s"
            )
            for x in r.contradictions:
                print(f"      CONTRADICTION sample {x.point} at {x.c}, margin {100 * x.margin_fraction:.2g} % D, trials {x.trial_ids}")
            for fl in r.certificate_failures:
                print(f"      FAILED REPLAY sample {fl.point} at {fl.c}, trial {fl.trial_id}: {fl.outcome}")
            tot["points"] += r.points
            tot["captured"] += r.captured_points
            tot["undecided"] += r.undecided_points
            tot["contra"] += len(r.contradictions)
            tot["contra1"] += c1
            tot["rep"] += cert.total
            tot["rep_ok"] += cert.escaped
            tot["rand"] += rand.total
            tot["rand_ok"] += rand.escaped
            tot["trials"] += r.trials_run
            tot["invalid"] += len(r.invalid_trials)
            g1 = [sum(r.power["discovery"][b][k] for b in AT_LEAST_1) for k in ("found", "total")]
            if rand.total:
                per.append(f"{f.stem} {rand.escaped}/{rand.total} (>= 1 % D {g1[0]}/{g1[1]})")
            ge1[0] += g1[0]
            ge1[1] += g1[1]
    finally:
        backend.close()
    rate = 100 * tot["rep_ok"] / tot["rep"] if tot["rep"] else float("nan")
    print(
        f"total: {len(files)} scenarios, {tot['points']} samples ({tot['captured']} captured, {tot['undecided']} undecided), {tot['trials']} trials; "
        f"contradictions at margin ≥ 1 % D: {tot['contra1']} (goal 0; {tot['contra']} at any margin); "
        f"escape-path replays escaped: {tot['rep_ok']}/{tot['rep']} = {rate:.1f} % (goal 100 %); "
        f"theory-free shaking found {tot['rand_ok']}/{tot['rand']} escapes; {time.perf_counter() - t0:.0f} s wall"
    )
    print(f"(load average: {', '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores)")
    cpu = time.process_time() - cpu0
    what = "CPU (trials included: serial)" if args.workers <= 1 else "driver CPU (the workers' not included)"
    return (f"{shaker or 'default':10s} all {_ci(tot['rand_ok'], tot['rand'])}; margin >= 1 % D {_ci(*ge1)}; " + ", ".join(per)
            + f"; {what} {cpu:.0f} s = {cpu / max(tot['points'], 1):.2f} s per sample; invalid trials {tot['invalid']}")


if __name__ == "__main__":
    main()
