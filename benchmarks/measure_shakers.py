"""Quick measurement: theory-free escape discovery near ∂X for each shaker (uncaptured samples only).

    python benchmarks/measure_shakers.py [--per N] [--trials K] [--max-time T] [--shakers a,b,...] [--captured]

For every scenario (shipped + random), draws band samples around the refined
boundary of X (cagesim.validation.sampling), keeps the analytically uncaptured
ones, and runs K trials of each shaker on each; prints discovery by margin band
(Wilson 95 % at margin ≥ 1 % D and at 0.5–1 % D) and by escape kind, and CPU seconds.

``--captured``: also one trial of each shaker on each captured band sample (what a campaign
spends most of its trial time on: those run to the end), printed as the mean simulated time and
CPU per captured sample — the cost side of an adaptive trial length (``explore``); any escape
there is printed as a contradiction.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
import shapely

from analytic.capture import PointCode, classify
from analytic.escape import escape_motion
from benchmarks._power_common import random_scenarios, shipped_scenarios
from cagesim.physics.trial import run_trial
from cagesim.validation.backends import trial_seed
from cagesim.validation.campaign import (
    CampaignSettings,
    _escape_kind,
    make_world,
    plan_campaign,
    sampling_domain,
)
from cagesim.validation.report import margin_band
from cagesim.validation.sampling import design_sample


def uncaptured_band_points(sc, n, seed=0):
    plan = plan_campaign(sc, CampaignSettings.from_scenario(sc, samples=4, trials=1))
    prob, region = plan.problem, plan.region
    D = prob.polygon.diameter
    r = plan.context.radius
    excluded = shapely.union_all([prob.grown.to_shapely(), shapely.Point(plan.context.fixed[0]).buffer(2 * r), shapely.Point(plan.context.fixed[1]).buffer(2 * r)])
    domain = sampling_domain(sc, prob, region)
    pts, _ = design_sample(n, seed, domain, region.polygons(), excluded, D, uniform_share=0.0)
    cls = classify(prob, pts)
    geom = region.polygons()
    marg = shapely.distance(geom.boundary, shapely.points(pts))
    out, caged = [], []
    for i, c in enumerate(pts):
        code = int(cls.code[i])
        if code == PointCode.INVALID:
            continue
        if bool(cls.captured[i]):
            caged.append(((float(c[0]), float(c[1])), float(marg[i]) / D))
            continue
        cert = escape_motion(prob, c)
        out.append(((float(c[0]), float(c[1])), float(marg[i]) / D, _escape_kind(code, cert)))
    return plan.context, out, caged


def build(spec):
    """``name`` or ``name:key=value;key=value`` (measurement variants)."""
    from cagesim.physics.shakers_theory_free import SHAKERS

    name, _, rest = spec.partition(":")
    kw = {k: float(v) for k, v in (item.split("=") for item in rest.split(";") if item)}
    return SHAKERS[name](**kw)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per", type=int, default=40, help="band samples drawn per scenario")
    ap.add_argument("--trials", type=int, default=2)
    ap.add_argument("--max-time", type=float, default=3.0)
    ap.add_argument("--shakers", default="random,ou,press-twist,novelty,mixed", help="comma-separated; name:key=v;key=v for variants")
    ap.add_argument("--random", type=int, default=6)
    ap.add_argument("--captured", action="store_true", help="also time one trial per captured band sample")
    args = ap.parse_args()
    from cagesim.validation.power import wilson

    def ci(k: int, n: int) -> str:
        lo, hi = wilson(k, n) if n else (0.0, 1.0)
        return f"{k}/{n} = {100 * k / max(n, 1):.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"

    names = args.shakers.split(",")
    scen = shipped_scenarios() + random_scenarios(args.random) if not Path(f"/tmp/measure_shakers_v2_{args.per}_{args.random}.pkl").exists() else []
    import pickle

    cache = Path(f"/tmp/measure_shakers_v2_{args.per}_{args.random}.pkl")
    if cache.exists():
        work = pickle.loads(cache.read_bytes())
    else:
        work = []
        for sc in scen:
            ctx, pts, caged = uncaptured_band_points(sc, args.per)
            work.append((sc.name, ctx, pts, caged))
            print(f"{sc.name}: {len(pts)} uncaptured, {len(caged)} captured band samples", flush=True)
        cache.write_bytes(pickle.dumps(work))
    for name in names:
        spec, _, budget = name.partition("@")
        k_trials, t_max = (int(budget.split("x")[0]), float(budget.split("x")[1])) if budget else (args.trials, args.max_time)
        band = defaultdict(lambda: [0, 0])
        kind = defaultdict(lambda: [0, 0])
        cpu = 0.0
        times = []
        invalid = trials = 0
        maxpen = 0.0
        for _sname, ctx, pts, _caged in work:
            for i, (c, frac, k) in enumerate(pts):
                hit = False
                for j in range(k_trials):
                    w = make_world(ctx, c)
                    t0 = time.process_time()
                    res = run_trial(w, build(spec), trial_seed(0, 1, i, j), t_max)
                    cpu += time.process_time() - t0
                    trials += 1
                    invalid += res.outcome.value == "invalid"
                    maxpen = max(maxpen, res.max_penetration / w.settings.penetration_bound)
                    if res.outcome.value == "escaped":
                        hit = True
                        times.append(res.escape_time)
                        break
                b = margin_band(frac)
                for d, key in ((band, b), (kind, k), (kind, "all")):
                    d[key][0] += 1
                    d[key][1] += hit
        bands = "  ".join(f"{b}: {band[b][1]}/{band[b][0]}" for b in ("<0.5%", "0.5-1%", "1-2%", "2-5%"))
        kinds = "  ".join(f"{k}: {v[1]}/{v[0]}" for k, v in sorted(kind.items()))
        med = float(np.median(times)) if times else float("nan")
        tt = np.array(times)
        cdf = "  ".join(f"t<={q:g}: {int((tt <= q).sum())}" for q in (1.5, 3, 4.5, 6, 9) if q <= t_max)
        print(f"{name:12s} {bands} | {kinds} | cpu {cpu:.1f} s, invalid {invalid}/{trials}, max pen/bound {maxpen:.2f}, median t_esc {med:.2f} | found by {cdf}", flush=True)
        ge1 = [sum(band[b][1] for b in ("1-2%", "2-5%", ">=5%")), sum(band[b][0] for b in ("1-2%", "2-5%", ">=5%"))]
        rot = [sum(kind[k][1] for k in ("ab", "ac", "bc")), sum(kind[k][0] for k in ("ab", "ac", "bc"))]
        print(f"{'':12s} margin >= 1 % D: {ci(*ge1)}; 0.5-1 % D: {ci(band['0.5-1%'][1], band['0.5-1%'][0])}; rotation escapes (all margins): {ci(*rot)}", flush=True)
        if args.captured:
            ccpu, csim, cn, contra = 0.0, 0.0, 0, 0
            for _sname, ctx, _pts, caged in work:
                for i, (c, frac) in enumerate(caged):
                    w = make_world(ctx, c)
                    t0 = time.process_time()
                    res = run_trial(w, build(spec), trial_seed(0, 2, i, 0), t_max)
                    ccpu += time.process_time() - t0
                    csim += res.sim_time
                    cn += 1
                    contra += res.outcome.value == "escaped" and frac >= 0.01
            print(f"{'':12s} captured band samples: {cn}, mean trial {csim / max(cn, 1):.2f} T, CPU {1000 * ccpu / max(cn, 1):.0f} ms per sample, "
                  f"escapes at margin >= 1 % D (contradictions) {contra}", flush=True)


if __name__ == "__main__":
    main()
