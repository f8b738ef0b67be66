"""Power of validation campaigns: theory-free escape discovery near ∂X, cost, contradictions, invalid trials.

Run from the repository root::

    python benchmarks/bench_power.py [--samples N] [--random K] [--workers W]

Scenarios: the shipped capture scenarios with a non-empty region (nine-gon,
nine-gon with disc robots, escape angles, 64-gon) plus ``--random`` (default 6)
seeded random convex polygons with random contact pairs
(``benchmarks/_power_common.py``). Three campaigns per scenario, all with the
default options except what is named:

``new``      the defaults: sampling design (uniform share + margin bands), default shaker, 1 × 6 T;
``novelty``  the same campaign with the default shaker before issue 21 (``novelty``, fixed 6 T);
``random``   the same campaign (same samples) with ``RandomWrenchShaker`` (``--shaker random``);
``today``    the campaign before issue 11: uniform sampling, ``RandomWrenchShaker``, 2 × 3 T.

Printed, against the goals of issue 11:

- theory-free discovery of uncaptured samples by margin band and escape kind,
  with Wilson 95 % intervals (goals: ≥ 95 % at margin ≥ 1 % D, ≥ 80 % at
  0.5–1 % D, ≥ 95 % for rotation escapes at ≥ 1 % D);
- CPU seconds per campaign (process time of ``validate`` in a serial worker)
  against ``today`` (goal ≤ 1.5 ×), also per valid sample, and escapes found per
  CPU second for both shakers;
- contradictions at margin ≥ 1 % D (goal: 0 on every scenario) and below;
- invalid-trial rate (goal < 1 %) and the largest penetration against its bound.

Each campaign runs in its own process (``--workers`` at a time), so the CPU
seconds are not inflated by the others; on a shared machine the wall time is.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._power_common import random_scenarios, shipped_scenarios  # noqa: E402
from benchmarks._reference import print_reference  # noqa: E402

CONFIGS: dict[str, dict] = {
    "new": {},
    "novelty": {"shaker": "novelty"},
    "random": {"shaker": "random"},
    "today": {"shaker": "random", "uniform_share": 1.0, "trials": 2, "max_time": 3.0},
}
ROTATION = ("ab", "ac", "bc")
AT_LEAST_1 = ("1-2%", "2-5%", ">=5%")


def run_campaign(job: tuple[str, str, str, dict, int | None]) -> dict:
    """One campaign in this (worker) process; returns what the summary needs."""
    from cagesim.physics.world import PENETRATION_FRACTION
    from cagesim.scenario import Scenario
    from cagesim.validation.backends import SerialBackend
    from cagesim.validation.run import validate

    name, config, source, overrides, samples = job
    sc = Scenario.loads(source, path=f"{name}.toml")
    maxpen = [0.0]
    invalid = [0]
    trials = [0]

    def seen(record) -> None:
        trials[0] += 1
        invalid[0] += record.invalid
        maxpen[0] = max(maxpen[0], float(record.result.get("max_penetration") or 0.0))

    t0 = time.process_time()
    w0 = time.perf_counter()
    report = validate(sc, samples=samples, backend=SerialBackend(), progress=False, on_result=seen, **overrides)
    cpu = time.process_time() - t0
    bound = PENETRATION_FRACTION * report.info.radius
    pw = report.power
    return {
        "scenario": name,
        "config": config,
        "cpu": cpu,
        "wall": time.perf_counter() - w0,
        "points": report.points,
        "captured": report.captured_points,
        "trials": trials[0],
        "invalid": invalid[0],
        "max_pen_ratio": maxpen[0] / bound,
        "contradictions": [(x.margin_fraction, len(x.trial_ids)) for x in report.contradictions],
        "discovery": pw["discovery"],
        "rotation": pw["rotation"],
        "by_kind": pw["by_kind"],
        "escape_times": pw["escape_times"],
        "sampling": pw["sampling"],
        "shaker": pw["shaker"],
        "found": sum(r["found"] for r in pw["discovery"].values()),
        "certificate_failures": len(report.certificate_failures),
        "statement": pw["statements"][1]["sentence"] if len(pw["statements"]) > 1 else "",
    }


def _add(acc: dict, rows: dict) -> None:
    for b, r in rows.items():
        acc[b][0] += r["found"]
        acc[b][1] += r["total"]


def _ci(found: int, total: int) -> str:
    from cagesim.validation.power import wilson

    if not total:
        return "—"
    lo, hi = wilson(found, total)
    return f"{found}/{total} = {100 * found / total:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=None, help="samples per campaign (default: the scenario's or 400)")
    ap.add_argument("--random", type=int, default=6, help="random convex scenarios (default 6)")
    ap.add_argument("--workers", type=int, default=2, help="campaigns run at a time (default 2)")
    ap.add_argument("--max-time", type=float, default=None, help="override max_time of the new and random campaigns (default: the campaign default)")
    ap.add_argument("--configs", default=",".join(CONFIGS), help="campaigns to run (default new,novelty,random,today)")
    args = ap.parse_args()
    if args.max_time is not None:
        for cfg in ("new", "random"):
            CONFIGS[cfg] = {**CONFIGS[cfg], "max_time": args.max_time}

    print_reference()
    print(f"load average: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    scen = shipped_scenarios() + random_scenarios(args.random)
    jobs = [(sc.name, cfg, sc.source, CONFIGS[cfg], args.samples) for sc in scen for cfg in CONFIGS if cfg in args.configs.split(",")]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(run_campaign, jobs))
    print(f"{len(jobs)} campaigns in {time.perf_counter() - t0:.0f} s wall on {args.workers} workers")
    by: dict = defaultdict(dict)
    for r in results:
        by[r["config"]][r["scenario"]] = r
    ran = [c for c in CONFIGS if c in by]

    print("\nper scenario (points: valid samples; cap: captured; cpu: process seconds of the campaign)")
    print(f"{'scenario':24s} {'config':7s} {'points':>6s} {'cap':>4s} {'trials':>6s} {'cpu s':>7s} {'found':>6s} {'contra':>6s} {'≥1%':>4s} {'inval':>5s} {'pen/bound':>9s} {'cert fail':>9s}")
    for sc in scen:
        for cfg in ran:
            r = by[cfg][sc.name]
            strong = sum(1 for m, _ in r["contradictions"] if m >= 0.01)
            print(
                f"{sc.name[:24]:24s} {cfg:7s} {r['points']:6d} {r['captured']:4d} {r['trials']:6d} {r['cpu']:7.1f} {r['found']:6d} "
                f"{len(r['contradictions']):6d} {strong:4d} {r['invalid']:5d} {r['max_pen_ratio']:9.2f} {r['certificate_failures']:9d}"
            )
    if "new" in by:
        print("\nsampling of the new design, nine-gon:", by["new"][scen[0].name]["sampling"])

    print("\ntheory-free discovery of uncaptured samples, all scenarios (found/total = rate [Wilson 95 %])")
    bands = ("<0.5%", "0.5-1%", "1-2%", "2-5%", ">=5%")
    agg = {}
    for cfg in ran:
        d, rot, kind = defaultdict(lambda: [0, 0]), defaultdict(lambda: [0, 0]), defaultdict(lambda: [0, 0])
        for r in by[cfg].values():
            _add(d, r["discovery"])
            _add(rot, r["rotation"])
            _add(kind, r["by_kind"])
        agg[cfg] = (d, rot, kind)
        shaker = next(iter(by[cfg].values()))["shaker"]
        print(f"\n  {cfg} (shaker {shaker}):")
        for b in bands:
            print(f"    margin {b:7s} all: {_ci(*d[b]):34s} rotation: {_ci(*rot[b])}")
        print("    by kind: " + "; ".join(f"{k} {_ci(*v)}" for k, v in sorted(kind.items()) if v[1]))
        ge = [sum(d[b][0] for b in AT_LEAST_1), sum(d[b][1] for b in AT_LEAST_1)]
        rge = [sum(rot[b][0] for b in AT_LEAST_1), sum(rot[b][1] for b in AT_LEAST_1)]
        print(f"    margin >= 1 % D: {_ci(*ge)}   goal >= 95 %  -> {'MET' if ge[1] and ge[0] / ge[1] >= 0.95 else 'NOT MET'}")
        print(f"    margin 0.5-1 % D: {_ci(*d['0.5-1%'])}   goal >= 80 %  -> {'MET' if d['0.5-1%'][1] and d['0.5-1%'][0] / d['0.5-1%'][1] >= 0.80 else 'NOT MET'}")
        print(f"    rotation escapes, margin >= 1 % D: {_ci(*rge)}   goal >= 95 %  -> {'MET' if rge[1] and rge[0] / rge[1] >= 0.95 else 'NOT MET'}")
        times = [r["escape_times"] for r in by[cfg].values() if r["escape_times"]["count"]]
        if times:
            med = sorted(t["median"] for t in times)[len(times) // 2]
            p90 = max(t["p90"] for t in times)
            print(f"    time to escape: median of the scenarios' medians {med:.2f} T, largest 90th percentile {p90:.2f} T")

    print("\ncost")
    tot = {cfg: sum(r["cpu"] for r in by[cfg].values()) for cfg in ran}
    pts = {cfg: sum(r["points"] for r in by[cfg].values()) for cfg in ran}
    for cfg in ran:
        print(f"  {cfg:7s} CPU {tot[cfg]:7.1f} s for {len(by[cfg])} campaigns = {tot[cfg] / len(by[cfg]):6.1f} s per campaign, {1000 * tot[cfg] / max(pts[cfg], 1):6.1f} ms per valid sample")
    if "today" in by and "new" in by:
        ratio = tot["new"] / tot["today"]
        print(f"  new / today per campaign (same --samples): {ratio:.2f} x   goal <= 1.5 x -> {'MET' if ratio <= 1.5 else 'NOT MET'}")
        print(f"  new / today per valid sample: {(tot['new'] / pts['new']) / (tot['today'] / pts['today']):.2f} x "
              f"(the band stage draws only valid samples: {pts['new']} valid vs {pts['today']} for today's uniform draw)")
    if "novelty" in by and "new" in by:
        ratio = tot["new"] / tot["novelty"]
        print(f"  new / novelty (the default before issue 21) per campaign, same samples: {ratio:.2f} x   goal <= 2 x -> {'MET' if ratio <= 2 else 'NOT MET'}")
    if "new" in by and "random" in by:
        per_s = {cfg: sum(r["found"] for r in by[cfg].values()) / tot[cfg] for cfg in ("new", "random")}
        print(f"  escapes found per CPU second, same samples: new shaker {per_s['new']:.2f}, RandomWrenchShaker {per_s['random']:.2f}")

    print("\ncontradictions (analytic captured, physics escaped)")
    for cfg in ran:
        allc = [(s, m, n) for s, r in by[cfg].items() for m, n in r["contradictions"]]
        strong = [c for c in allc if c[1] >= 0.01]
        print(f"  {cfg:7s} {len(allc)} in all, {len(strong)} at margin >= 1 % D (goal 0)" + ("" if not allc else ": " + ", ".join(f"{s} at {100 * m:.3g} % D ({n} trials)" for s, m, n in sorted(allc, key=lambda c: -c[1])[:8])))

    print("\ninvalid trials and penetration")
    for cfg in ran:
        n = sum(r["trials"] for r in by[cfg].values())
        inv = sum(r["invalid"] for r in by[cfg].values())
        pen = max(r["max_pen_ratio"] for r in by[cfg].values())
        print(f"  {cfg:7s} {inv}/{n} invalid = {100 * inv / max(n, 1):.2f} % (goal < 1 %); max penetration {pen:.2f} x its bound (0.1 r)")
    if "new" in by:
        print("\npower statement, nine-gon (new):", by["new"][scen[0].name]["statement"])


if __name__ == "__main__":
    main()
