"""Quick measurement: theory-free escape discovery near ∂X for each shaker (uncaptured samples only).

    python benchmarks/measure_shakers.py [--per N] [--trials K] [--max-time T] [--shakers a,b,...]

For every scenario (shipped + random), draws band samples around the refined
boundary of X (cagesim.validation.sampling), keeps the analytically uncaptured
ones, and runs K trials of each shaker on each; prints discovery by margin band
and by escape kind, and CPU seconds.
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
    out = []
    for i, c in enumerate(pts):
        code = int(cls.code[i])
        if code == PointCode.INVALID or bool(cls.captured[i]):
            continue
        cert = escape_motion(prob, c)
        out.append(((float(c[0]), float(c[1])), float(marg[i]) / D, _escape_kind(code, cert)))
    return plan.context, out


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
    args = ap.parse_args()
    names = args.shakers.split(",")
    scen = shipped_scenarios() + random_scenarios(args.random) if not Path(f"/tmp/measure_shakers_{args.per}_{args.random}.pkl").exists() else []
    import pickle

    cache = Path(f"/tmp/measure_shakers_{args.per}_{args.random}.pkl")
    if cache.exists():
        work = pickle.loads(cache.read_bytes())
    else:
        work = []
        for sc in scen:
            ctx, pts = uncaptured_band_points(sc, args.per)
            work.append((sc.name, ctx, pts))
            print(f"{sc.name}: {len(pts)} uncaptured band samples", flush=True)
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
        for _sname, ctx, pts in work:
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


if __name__ == "__main__":
    main()
