"""``cagesim quality``: the certified quality record of a scenario's placement."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic import cage_quality
from cagesim.cli.commands._quality_map import add_map_options, check_map_options, run_map
from cagesim.cli.console import console, parse_point, print_json, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "quality",
        help="certified quality of a placement: verdict, placement margin, escape clearance (and energy)",
        description=(
            "Print the quality record of the scenario's placement (all robots given): the cage verdict, the "
            "certified placement margin (how far every robot may move, all at once and one at a time, and the "
            "verdict still holds), the escape clearance (the widest escape path's least distance to the robots, "
            "bounded from both sides: lower with a checked path, upper with a capture proof) and, with --field, "
            "the escape energy. Draws the widest escape path and its bottleneck pose."
        ),
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file (all robots given are used)")
    p.add_argument("--field", type=lambda s: parse_point(s, "--field"), metavar="X,Y", help="also bound the escape energy under this field")
    p.add_argument("--tolerance", type=float, default=0.005, metavar="T", help="target gap of the clearance (fraction of D; default 0.005)")
    p.add_argument("--budget", type=int, default=20000, metavar="N", help="slice evaluations per verifier run (default 20000)")
    p.add_argument("--no-each", action="store_true", help="skip the one-robot-at-a-time margins of a capture (faster)")
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default logs/quality_<name>.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    add_map_options(p)
    p.set_defaults(func=run)
    return p


def _f(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def record(q: Any, names: list[str]) -> dict[str, Any]:
    """The quality record as JSON-able data (infinite bounds as null)."""
    ec = q.clearance
    out: dict[str, Any] = {
        "status": q.status.value,
        "verdict": q.verdict.explain(),
        "margin": {
            "all_at_once": float(q.margin),
            "one_at_a_time": {n: float(m) for n, m in zip(names, q.robot_margins.tolist())},
            "basis": q.margin_basis,
            "proof_radius": float(q.margin_radius) if q.margin_proof is not None else None,
        },
        "clearance": {
            "status": ec.status.value,
            "lower": _f(ec.lower),
            "upper": _f(ec.upper),
            "relative_gap": _f(ec.relative_gap),
            "upper_by": ec.upper_by,
            "proof_radius": float(ec.proof_radius) if ec.proof is not None else None,
            "start_clearance": float(ec.start_clearance),
            "bottleneck": ec.bottleneck.tolist() if ec.bottleneck is not None else None,
            "blocker": ec.blocker or None,
            "path": np.asarray(ec.path).tolist() if ec.path is not None else None,
            "runs": ec.runs,
            "evaluations": ec.evaluations,
        },
        "D": float(q.D),
    }
    if q.energy is not None:
        e = q.energy
        out["energy"] = {"field": [float(v) for v in e.field], "status": e.status.value, "lower": _f(e.lower), "upper": _f(e.upper)}
    return out


def run(args: argparse.Namespace) -> int:
    s = Scenario.load(args.scenario)
    robots = s.robots
    if len(robots) == 0:
        raise UsageError(f"{args.scenario}: the scenario gives no robots")
    if not (0 < args.tolerance < 1):
        raise UsageError(f"--tolerance should be in (0, 1), got {args.tolerance}")
    if args.budget < 1:
        raise UsageError(f"--budget should be a positive integer, got {args.budget}")
    names = s.robot_names
    check_map_options(args, s)
    t0 = time.perf_counter()
    q = cage_quality(s.polygon, robots, s.radius, field=args.field, tolerance=args.tolerance, budget=args.budget, each=not args.no_each)
    seconds = time.perf_counter() - t0
    png = None
    if not args.no_png:
        from cagesim.plots.quality import quality_figure

        png = args.png or LOGS / f"quality_{args.scenario.stem}.png"
        quality_figure(s.polygon.vertices, s.polygon.centroid, robots, s.radius, q, png, labels=names, title=f"{s.name}: {q.clearance.status.value}")
    summary = {"scenario": str(args.scenario), **record(q, names), "seconds": seconds, "png": str(png) if png else None}
    qmap = run_map(args, s, names)
    if qmap is not None:
        summary["map"] = qmap
    if args.json:
        print_json(summary)
        return 0
    ec = q.clearance
    D = q.D
    lo = f"{ec.lower:.6g}" if math.isfinite(ec.lower) else "-"
    up = f"{ec.upper:.6g}" if math.isfinite(ec.upper) else "-"
    gap = f"{ec.relative_gap:.3%}" if math.isfinite(ec.relative_gap) else "-"
    rows = [[q.status.value, f"{q.margin:.4g}", ec.status.value, lo, up, gap, f"{ec.runs} / {seconds:.1f} s"]]
    console.print(
        table(
            f"quality of {s.name} (D = {D:.4g})",
            ["verdict", "margin", "clearance", "lower", "upper", "gap/D", "runs"],
            rows,
        )
    )
    console.print(q.explain(), markup=False)
    if png:
        console.print(f"picture: {png}")
    return 0
