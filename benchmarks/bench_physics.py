"""Physics harness throughput on the 9-gon scenario: raw pymunk vs harness vs harness + MCAP logging.

Run from the repository root::

    python benchmarks/bench_physics.py

Figures are pymunk steps (substeps) per second, all on the same space:

- raw, at rest: a bare ``space.step(h)`` loop on the freshly reset world (no forces, the
  polygon at rest touching a and b);
- raw, in motion: the same bare loop continued from the state a shaken trial ended in
  (the polygon moving, in or near contact; without forces it then coasts and settles, so
  which of the two raw figures is faster depends on that state);
- harness: :func:`cagesim.run_trial` without a logger (wrench before every substep,
  per-step checks: finiteness, motion bound, penetration, speed caps, escape test);
- harness + log every step / every 10th step (:class:`cagesim.logs.writer.LogWriter`).

Goals (issue 3): harness >= 0.7 x raw, every-10th logging >= 0.6 x raw.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._reference import print_reference  # noqa: E402
from cagesim.logs.format import TOPICS
from cagesim.logs.reader import read_log  # noqa: E402
from cagesim.logs.writer import LogWriter
from cagesim.physics.shakers import RandomWrenchShaker  # noqa: E402
from cagesim.physics.trial import run_trial  # noqa: E402
from cagesim.physics.world import build_world  # noqa: E402
from cagesim.scenario import (
    Scenario,  # noqa: E402
    scenarios_dir,  # noqa: E402
)

MAX_TIME = 3.0  # time units per measured trial
ROUNDS = 7  # interleaved rounds; figures are medians over rounds (the machine is shared)


def scenario_robots() -> tuple[Scenario, list, str]:
    """The 9-gon scenario with a captured c (so trials run their full length)."""
    from analytic import CaptureProblem, Polygon, classify

    path = scenarios_dir() / "ninegon.toml"
    if path.exists():
        sc = Scenario.load(path)
        note = str(path.relative_to(scenarios_dir().parent))
    else:  # fallback: a regular 9-gon with a, b touching two edges
        P = Polygon.regular(9, 1.0)
        mids = (P.vertices + np.roll(P.vertices, -1, axis=0)) / 2 + 0.05 * P.outward_normals
        sc = Scenario(name="regular 9-gon", description="", polygon=P, radius=0.05, a=tuple(mids[0]), b=tuple(mids[4]))
        note = "regular 9-gon (scenarios/ninegon.toml absent)"
    if sc.c is None:
        w = build_world(sc.polygon, [sc.a, sc.b], sc.radius)
        problem = CaptureProblem(sc.polygon, w.robots[0], w.robots[1], radius=w.radius)
        lo, hi = np.array(sc.polygon.bounds[:2]) - 0.5, np.array(sc.polygon.bounds[2:]) + 0.5
        pts = np.random.default_rng(0).uniform(lo, hi, size=(4000, 2))
        ok = classify(problem, pts).captured
        far = sc.polygon.boundary_distance(pts) > 2 * w.radius
        c = pts[np.flatnonzero(ok & far)[0]] if (ok & far).any() else pts[np.flatnonzero(ok)[0]]
        sc = sc.with_c((float(c[0]), float(c[1])))
    return sc, [sc.a, sc.b, sc.c], note


def raw_rate(world, substeps: int) -> float:  # noqa: ANN001
    space, h = world.space, world.settings.h
    t0 = time.perf_counter()
    for _ in range(substeps):
        space.step(h)
    return substeps / (time.perf_counter() - t0)


def harness_rate(world, logger=None, log_every: int = 1) -> tuple[float, int, object]:  # noqa: ANN001
    t0 = time.perf_counter()
    res = run_trial(world, RandomWrenchShaker(), 1, MAX_TIME, logger, log_every=log_every)
    el = time.perf_counter() - t0
    return res.steps * world.settings.substeps / el, res.steps, res


def main() -> None:
    ref = print_reference()
    sc, robots, note = scenario_robots()
    world = build_world(sc.polygon, robots, sc.radius)
    s = world.settings
    print(f"scenario: {note}, c = ({sc.c[0]:.4g}, {sc.c[1]:.4g}), r = {world.radius:.4g} (physics), "
          f"h = {s.h:.3g}, substeps = {s.substeps}, {MAX_TIME:g} time units per trial")
    run_trial(world, RandomWrenchShaker(), 0, 1.0)  # warm-up (imports, caches)

    names = ["harness", "raw, at rest", "raw, in motion", "harness + log every 1", "harness + log every 10"]
    rounds: list[dict[str, float]] = []
    sizes: dict[int, float] = {}
    wrench_share: dict[int, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        empty = Path(tmp) / "empty.mcap"
        with LogWriter(empty, scenario=sc, settings=s):
            pass
        for _ in range(ROUNDS):
            rates: dict[str, float] = {}
            rates["harness"], steps, res = harness_rate(world)
            n = steps * s.substeps
            world.reset()
            rates["raw, at rest"] = raw_rate(world, n)
            run_trial(world, RandomWrenchShaker(), 1, MAX_TIME)  # leaves the space in its final, moving state
            rates["raw, in motion"] = raw_rate(world, n)
            for k in (1, 10):
                path = Path(tmp) / f"every{k}.mcap"
                with LogWriter(path, scenario=sc, settings=s) as log:
                    rates[f"harness + log every {k}"], steps_k, _ = harness_rate(world, log, k)
                sizes[k] = (os.path.getsize(path) - os.path.getsize(empty)) / (1 + steps_k // k)
                counts = read_log(path).message_counts
                wrench_share[k] = counts.get(TOPICS["wrench"], 0) / max(1, counts.get(TOPICS["metrics"], 0))
            rounds.append(rates)
    print(f"trial outcome {res.outcome.value}, {steps} steps x {s.substeps} substeps per measurement, max penetration "
          f"{res.max_penetration:.2e} (bound {s.penetration_bound:.2e}); medians of {ROUNDS} interleaved rounds")
    med = {k: statistics.median(r[k] for r in rounds) for k in names}
    ratio_rest = {k: statistics.median(r[k] / r["raw, at rest"] for r in rounds) for k in names}
    ratio_motion = {k: statistics.median(r[k] / r["raw, in motion"] for r in rounds) for k in names}
    print(f"{'':26s} {'steps/s':>10s} {'x raw (rest)':>13s} {'x raw (motion)':>15s}")
    for k in names:
        print(f"{k:26s} {med[k]:10.0f} {ratio_rest[k]:13.2f} {ratio_motion[k]:15.2f}")
    for k, b in sizes.items():
        print(f"log every {k:2d}: {b:.0f} bytes per logged step (zstd chunks; tf + metrics per step, "
              f"wrench when it changes: {wrench_share[k]:.2f} wrench messages per logged step)")
    print(f"goals: harness >= 0.7 x raw, every-10th logging >= 0.6 x raw; reference workload {ref * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
