"""``cagesim simulate``: shake a scenario's polygon among its robots, log to MCAP, tabulate outcomes."""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path
from typing import Any

from cagesim.cli.console import (
    console,
    err_console,
    parse_point,
    print_json,
    progress,
    seed_arg,
    table,
)
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.logs.writer import LogWriter
from cagesim.physics.shakers_theory_free import DEFAULT_SHAKER, SHAKERS, make_shaker
from cagesim.physics.trial import Outcome, run_trial
from cagesim.physics.world import PhysicsSettings, build_world
from cagesim.scenario import Scenario
from cagesim.validation.prediction import (
    PredictionKind,
    agreement,
    capture_prediction,
    capture_region_rings,
)


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "simulate",
        help="shake the polygon among the robots (pymunk) and log the trials to MCAP",
        description=(
            "Run N shaking trials of a scenario: robots a, b, c (if given) and others are static discs, the "
            "polygon is shaken by seeded random wrench pulses; each trial ends escaped, caged, immobile or "
            "invalid. Trial k uses seed S + k. With a, b touching a convex polygon and c given, the analytic "
            "capture verdict is shown and stored in the log."
        ),
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file")
    p.add_argument("--c", metavar="X,Y", help="position of robot c, two numbers and a comma, no spaces; negative numbers allowed (--c -1.03,0.01) (overrides the scenario's)")
    p.add_argument("--trials", type=int, default=10, metavar="N", help="number of trials (default 10)")
    p.add_argument("--seed", type=seed_arg, default=0, metavar="S", help="seed of trial 0 (default 0)")
    p.add_argument("--max-time", type=float, default=10.0, metavar="T", help="time limit per trial, time units (default 10)")
    p.add_argument("--log", type=Path, metavar="FILE", help="MCAP log path (default logs/<scenario>-s<seed>.mcap)")
    p.add_argument(
        "--log-every",
        type=int,
        default=10,
        metavar="K",
        help="log every K-th harness step (default 10; 1: every step; 0: trial summaries only)",
    )
    p.add_argument(
        "--no-region", action="store_true", help="do not compute the capture region for the log (saves about a second)"
    )
    p.add_argument(
        "--shaker", choices=list(SHAKERS), default=DEFAULT_SHAKER, metavar="NAME",
        help=f"theory-free shaker: {', '.join(SHAKERS)} (default {DEFAULT_SHAKER}; random: the baseline random wrench pulses)",
    )
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def robots_and_labels(scenario: Scenario) -> tuple[list[tuple[float, float]], list[str]]:
    """Robot positions a, b, c, others (those present) and their labels."""
    pts, labels = [], []
    for name in ("a", "b", "c"):
        p = getattr(scenario, name)
        if p is not None:
            pts.append(p)
            labels.append(name)
    for i, p in enumerate(scenario.others):
        pts.append(p)
        labels.append(f"o{i + 1}")
    return pts, labels


def run(args: argparse.Namespace) -> int:
    if args.trials < 1:
        raise UsageError(f"--trials should be >= 1, got {args.trials}")
    if not (args.max_time > 0):
        raise UsageError(f"--max-time should be > 0, got {args.max_time}")
    if args.log_every < 0:
        raise UsageError(f"--log-every should be >= 0, got {args.log_every}")
    scenario = Scenario.load(args.scenario)
    if args.c is not None:
        scenario = scenario.with_c(parse_point(args.c, "--c"), key="--c")
    pts, labels = robots_and_labels(scenario)
    try:
        settings = PhysicsSettings.derive(scenario.polygon, scenario.radius, **dict(scenario.physics))
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{args.scenario}: [physics]: {exc}") from None
    world = build_world(scenario.polygon, pts, scenario.radius, settings)
    prediction = capture_prediction(world, labels)
    log_path = args.log or LOGS / f"{Path(args.scenario).stem}-s{args.seed}.mcap"
    shaker = make_shaker(args.shaker)
    info: dict[str, Any] = {
        "labels": labels,
        "c": list(world.robots[labels.index("c")]) if "c" in labels else None,
        "prediction": prediction.to_dict(),
    }
    results = []
    counts: Counter[str] = Counter()
    t0 = time.perf_counter()
    rings = None if args.no_region or prediction.kind is not PredictionKind.CAPTURE else capture_region_rings(world, labels)
    with LogWriter(log_path, scenario=scenario, settings=settings, prediction=prediction.to_dict(), log_every=args.log_every) as log:
        if rings:
            log.add_region(rings, f"capture region of c for a, b at r = {world.radius:.6g}")
        with progress(args.trials, f"simulate {scenario.name}", enabled=not args.json) as bar:
            for k in range(args.trials):
                res = run_trial(
                    world, shaker, args.seed + k, args.max_time, log, trial_id=k, log_every=args.log_every, info=info
                )
                results.append(res)
                counts[res.outcome.value] += 1
                bar.update(bar.task_ids[0], advance=1, info=" ".join(f"{o}:{n}" for o, n in sorted(counts.items())))
    elapsed = time.perf_counter() - t0
    agreements = Counter(agreement(prediction, r.outcome).value for r in results)
    if args.json:
        print_json(
            {
                "scenario": scenario.name,
                "robots": dict(zip(labels, world.robots.tolist())),
                "radius": world.radius,
                "prediction": prediction.to_dict(),
                "settings": settings.to_dict(),
                "counts": {o.value: counts.get(o.value, 0) for o in Outcome},
                "agreement": dict(agreements),
                "trials": [r.to_dict() for r in results],
                "log": str(log_path),
                "wall_time": elapsed,
            }
        )
        return 0
    if world.radius != scenario.radius:
        err_console.print(
            f"note: robots simulated as discs of the floor radius r = {world.radius:.4g} (scenario r = {scenario.radius:g});"
            " touching robots were pushed out to touch",
            highlight=False,
        )
    if prediction.kind is PredictionKind.CAPTURE:
        console.print(f"prediction (r = {world.radius:.4g}): {prediction.explanation}")
    else:
        console.print(f"prediction: none ({prediction.reason})")
    rows = [
        (o.value, counts.get(o.value, 0), f"{100.0 * counts.get(o.value, 0) / len(results):.0f}%") for o in Outcome
    ]
    console.print(table(f"{len(results)} trials, max time {args.max_time:g}, seeds {args.seed}..{args.seed + len(results) - 1}",
                        ["outcome", "trials", "share"], rows))
    escapes = [r.escape_time for r in results if r.escape_time is not None]
    if escapes:
        console.print(f"escape time: min {min(escapes):.3g}, median {sorted(escapes)[len(escapes) // 2]:.3g}, max {max(escapes):.3g}")
    if prediction.kind is PredictionKind.CAPTURE:
        console.print("agreement with the prediction: " + ", ".join(f"{k} {v}" for k, v in sorted(agreements.items())))
    steps = sum(r.steps for r in results) * settings.substeps
    console.print(f"{steps} physics steps in {elapsed:.2f} s; log: {log_path}")
    return 0
