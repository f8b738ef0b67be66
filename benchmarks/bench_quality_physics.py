"""Physics check of the quality numbers: escape rate against certified escape clearance and escape energy.

Run: ``python benchmarks/bench_quality_physics.py [--quick] [--samples N] [--trials K] [--workers W]``
(full default: 6 outlines × 45 sampled placements of the free robot, ≥ 200 valid; ``--quick``:
6 × 6, shorter trials, a few minutes on a shared 2-core machine).

Every shipped caged outline of ``scenarios/cage/`` (comb, L bracket, letter C, letter G,
spanner, tee) runs one ``clearance`` campaign (:mod:`cagesim.validation.clearance`) through the
common pipeline: the free robot ``c`` sampled near the part (the rest fixed), each placement
labelled with its certified escape clearance (:func:`analytic.escape_clearance`) and its escape
energy under gravity ``(0, -1)`` (:func:`analytic.escape_energy`) — on the pool, cached on disk —
and shaken by the same theory-free trials (same shaker, count and length for every placement),
as many again under gravity, plus one replay of the widest escape path with every robot grown
by ``lower · (1 − δ)``.

Printed: per outline the label cost (CPU s, cached labels) and the clearance statuses; then,
pooled over the outlines, Spearman's ρ (clearance vs escape rate, Fisher-z 95 % interval), the
escape rate per clearance band with Wilson 95 % intervals, the same against escape energy under
gravity, and the grown replays (must all escape). The picture goes to ``--out``
(``quality_physics.png``). Wall and CPU seconds and the ``_reference.py`` time are printed.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks._reference import print_reference  # noqa: E402
from cagesim.plots.clearance_campaign import plot_quality_physics  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402
from cagesim.validation.backends import PoolBackend, SerialBackend  # noqa: E402
from cagesim.validation.campaign import CampaignSettings, plan_campaign  # noqa: E402
from cagesim.validation.clearance import clearance_analysis  # noqa: E402
from cagesim.validation.run import validate  # noqa: E402

OUTLINES = ("comb_caged", "l_bracket_caged", "letter_c_caged", "letter_g_caged", "spanner_caged", "tee_caged")


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _pct(r: float | None) -> str:
    return "—" if r is None else f"{100 * r:.0f} %"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="6 placements per outline, 2 trials of 3 T (a few minutes)")
    ap.add_argument("--samples", type=int, help="placements drawn per outline (default 45; quick 6)")
    ap.add_argument("--trials", type=int, help="theory-free trials per placement, as many under gravity (default 4; quick 2)")
    ap.add_argument("--max-time", type=float, help="T per trial (default 6; quick 3)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-field", action="store_true", help="skip the escape energies and the trials under gravity")
    ap.add_argument("--cache", type=Path, default=ROOT / "logs" / "cache" / "quality_physics", help="label cache folder")
    ap.add_argument("--out", type=Path, default=ROOT / "logs" / "bench_quality_physics", help="folder for the picture, rows and logs")
    args = ap.parse_args()
    samples = args.samples or (6 if args.quick else 45)
    trials = args.trials or (2 if args.quick else 4)
    max_time = args.max_time or (3.0 if args.quick else 6.0)
    field = None if args.no_field else (0.0, -1.0)
    ref = print_reference()
    print(f"quality physics: {len(OUTLINES)} outlines x {samples} placements drawn, {trials} theory-free trials of {max_time:g} T"
          f"{'' if field is None else f' + {trials} under gravity (0, -1)'} + 1 grown replay per escaping placement; "
          f"{args.workers} workers, load average {os.getloadavg()[0]:.2f}")
    args.out.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    wall0, cpu0 = time.perf_counter(), _cpu()
    label_cpu = 0.0
    backend = PoolBackend(args.workers) if args.workers > 1 else SerialBackend()
    with backend:
        for name in OUTLINES:
            t0 = time.perf_counter()
            path = ROOT / "scenarios" / "cage" / f"{name}.toml"
            settings = CampaignSettings.from_scenario(Scenario.load(path), samples=samples, trials=trials, seed=args.seed, max_time=max_time, theory="clearance")
            t_lab = time.perf_counter()
            plan = plan_campaign(Scenario.load(path), settings, backend, field=field, cache=args.cache)  # the labels, on the pool, into the cache
            t_lab = time.perf_counter() - t_lab
            rep = validate(path, samples=samples, trials=trials, seed=args.seed, max_time=max_time, theory="clearance", backend=backend,
                           field=field, label_cache=args.cache, log=args.out / f"{name}.mcap")  # labels from the cache
            mine = list(rep.theory_section["rows"])
            rows.extend(mine)
            ex = plan.extra
            label_cpu += ex["label_cpu_seconds"]
            sc = rep.theory_section["status_counts"]
            print(f"  {name:16s} {len(mine):3d} placements: caged {sc['caged']}, narrow {sc['narrow']}, escapes {sc['escapes']}, undecided {sc['undecided']}; "
                  f"labels {ex['labels_total'] - ex['labels_cached']} computed ({ex['label_cpu_seconds']:.1f} s CPU, {t_lab:.1f} s wall), {ex['labels_cached']} cached; "
                  f"{rep.trials_run} trials; contradictions {len(rep.contradictions)}; {time.perf_counter() - t0:.1f} s wall")
            sys.stdout.flush()
    wall, cpu = time.perf_counter() - wall0, _cpu() - cpu0
    a = clearance_analysis(rows)
    (args.out / "rows.json").write_text(json.dumps({"rows": rows, "analysis": a}, indent=1, default=str) + "\n", encoding="utf-8")
    png = plot_quality_physics(args.out / "quality_physics.png", rows, a, f"{len(OUTLINES)} shipped outlines, {len(rows)} placements")
    print(f"\npooled over {len(a['scenarios'])} outlines, {a['placements']} placements: {a['status_counts']}")
    for s in a["sentences"]:
        print(s)
    print("escape rate of theory-free shaking by certified clearance (trials, Wilson 95 %):")
    for b, r in a["by_band"].items():
        if r["trials"]:
            print(f"  {b:8s} {r['placements']:4d} placements  {r['escaped']:4d}/{r['trials']:<4d} {_pct(r['rate']):>5s} [{100 * r['wilson95'][0]:.0f}, {100 * r['wilson95'][1]:.0f}]")
    if "energy" in a:
        print("escape rate under gravity by escape energy (fraction of g·D; trials, Wilson 95 %):")
        for b, r in a["energy"]["by_band"].items():
            if r["trials"]:
                print(f"  {b:8s} {r['placements']:4d} placements  {r['escaped']:4d}/{r['trials']:<4d} {_pct(r['rate']):>5s} [{100 * r['wilson95'][0]:.0f}, {100 * r['wilson95'][1]:.0f}]")
        cf = a["clearance_under_field"]
        rho, ci = cf["spearman"], cf["ci95"]
        text = f"{rho:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}]" if rho is not None and ci is not None else "undefined"
        print(f"clearance vs escape rate under gravity: rho {text} (n = {cf['n']})")
    if a["replay"]["failed"]:
        print(f"FAILED grown replays: {a['replay']['failed']}")
    print(f"labels: {label_cpu:.1f} s CPU computed now (escape_clearance + escape_energy, on {args.workers} workers; cache {args.cache})")
    print(f"total: {wall:.1f} s wall, {cpu:.1f} s CPU (this process and its workers); reference {1e3 * ref:.1f} ms; picture {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
