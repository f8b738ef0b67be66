"""Validation throughput: trials/s on 1 and 2 workers, Ray vs the process pool, theory vs physics cost.

Run from the repository root::

    /tmp/venv/bin/python benchmarks/bench_validate.py [--quick]

Figures (all on the default scenario, ``scenarios/ninegon.toml``):

1. trials/s of the campaign's own worker function (random shaking + certificate
   replays, as planned by ``cagesim.validation.run``) on a process pool of 1 and of 2
   workers, same task list — goal: speed-up ≥ 1.8×;
2. a local Ray instance (2 CPUs) vs the pool (2 workers) on ≥ 1,000 shorter trials
   — goal: within 20 %;
3. analytic ``classify`` time per point (vectorised) vs physics time per trial.

Timings exclude ``ray.init`` (printed separately). On a shared machine the
speed-up is bounded by the CPU actually available: the script prints the load
average, the CPU seconds the workers used and the mean number of trials in
flight, so a low speed-up can be told apart from a pool that does not scale.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from benchmarks._reference import print_reference  # noqa: E402
from cagesim.scenario import (
    Scenario,  # noqa: E402
    shipped_scenario,  # noqa: E402
)
from cagesim.validation.backends import PoolBackend, RayBackend  # noqa: E402
from cagesim.validation.campaign import (  # noqa: E402
    CampaignSettings,
    plan_campaign,
    run_task_recorded,
)


def outcomes(out: list) -> list[dict]:
    """Results without wall times (which differ between runs)."""
    return [{k: v for k, v in r.items() if k != "wall_time"} for r, _ in out]


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(backend, ctx, tasks, batch=None) -> tuple[float, list]:
    t0 = time.perf_counter()
    out = list(backend.imap(run_task_recorded, ctx, tasks, batch))
    return time.perf_counter() - t0, out


def pool_run(workers: int, ctx, tasks) -> tuple[float, list, float]:
    """(elapsed, results, CPU seconds used by the worker processes)."""
    cpu0 = _child_cpu()
    with PoolBackend(workers) as b:
        dt, out = timed(b, ctx, tasks)
    return dt, out, _child_cpu() - cpu0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller workloads (smoke test)")
    args = ap.parse_args()
    n_speedup = 60 if args.quick else 240
    n_ray = 200 if args.quick else 1000

    print_reference()
    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} (1 / 5 / 15 min) at start")
    scenario = Scenario.load(shipped_scenario("ninegon.toml"))
    t0 = time.perf_counter()
    plan = plan_campaign(scenario, CampaignSettings(samples=400, trials=2, seed=0, max_time=3.0))
    t_plan = time.perf_counter() - t0
    tasks = list(plan.tasks)[:n_speedup]
    print(f"scenario {scenario.name}: {len(plan.points)} valid samples, {len(plan.tasks)} planned trials; plan (analytic) {t_plan:.2f} s")
    print(f"speed-up workload: the first {len(tasks)} trials of the campaign (max_time 3 T; certificate replays as planned)")

    results = {}
    for w in (1, 2):
        dt, out, cpu = pool_run(w, plan.context, tasks)
        results[w] = (dt, out)
        busy = sum(float(r["wall_time"]) for r, _ in out) / dt
        print(
            f"pool, {w} worker(s): {len(tasks)} trials in {dt:.2f} s = {len(tasks) / dt:.1f} trials/s; "
            f"workers used {cpu:.1f} CPU s ({cpu / len(tasks) * 1e3:.0f} ms per trial), trials in flight on average {busy:.2f}"
        )
    same = outcomes(results[1][1]) == outcomes(results[2][1])
    speedup = results[1][0] / results[2][0]
    print(f"speed-up 2 vs 1 workers: {speedup:.2f}x (goal >= 1.8x); identical results: {same}")

    # Ray vs pool on >= 1,000 short trials (same worker function, same tasks)
    short = [replace(t, trial_id=i, max_time=min(t.max_time, 0.5)) for i, t in enumerate((tasks * (n_ray // len(tasks) + 1))[:n_ray])]
    dt_pool, out_pool, _ = pool_run(2, plan.context, short)
    print(f"pool, 2 workers: {len(short)} trials (max_time 0.5 T) in {dt_pool:.2f} s = {len(short) / dt_pool:.1f} trials/s")
    try:
        import ray

        t0 = time.perf_counter()
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        t_init = time.perf_counter() - t0
        with RayBackend() as b:
            timed(b, plan.context, short[:8])  # warm the workers (imports)
            dt_ray, out_ray = timed(b, plan.context, short)
        ray.shutdown()
        ratio = dt_ray / dt_pool
        print(
            f"ray local (2 CPUs): {len(short)} trials in {dt_ray:.2f} s = {len(short) / dt_ray:.1f} trials/s "
            f"(ray.init {t_init:.1f} s excluded); ray/pool time ratio {ratio:.2f} (goal <= 1.20); "
            f"identical results: {outcomes(out_ray) == outcomes(out_pool)}"
        )
    except ImportError:
        print("ray not installed: Ray comparison skipped")

    # theory vs physics
    from analytic.capture import classify

    x0, y0, x1, y1 = plan.info.domain
    pts = np.random.default_rng(0).uniform([x0, y0], [x1, y1], (100_000, 2))
    classify(plan.problem, pts[:1000])
    best = min(_time(lambda: classify(plan.problem, pts)) for _ in range(3))
    per_trial = [float(r["wall_time"]) for r, _ in results[1][1]]
    print(
        f"analytic classify: {best / len(pts) * 1e6:.2f} us per point ({len(pts)} points vectorised); "
        f"physics: {statistics.mean(per_trial) * 1e3:.1f} ms per trial (mean of {len(per_trial)}, 1 worker) "
        f"= {statistics.mean(per_trial) / (best / len(pts)):.0f}x a classification"
    )


def _time(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
