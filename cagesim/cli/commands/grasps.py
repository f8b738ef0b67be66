"""``cagesim grasps``: all immobilizing grasps of a polygon (van der Stappen et al.), drawn and physics-checked."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic import (
    GraspKind,
    form_closure_grasps,
    is_form_closure,
    is_form_closure_with_line,
    is_second_order_immobile,
    line_grasps,
    second_order_grasps,
)
from cagesim.cli.console import ProgressBar, console, err_console, print_json, progress, seed_arg, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "run", "ENUMERATIONS"]

ENUMERATIONS = {
    GraspKind.FORM_CLOSURE: form_closure_grasps,
    GraspKind.SECOND_ORDER: second_order_grasps,
    GraspKind.LINE: line_grasps,
}

#: Tuples listed in the human output.
SHOWN_TUPLES = 12


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "grasps",
        help="enumerate immobilizing grasps of a polygon and check samples in physics",
        description=(
            "Compute all form-closure grasps with four point fingers, all 2nd-order-immobility grasps "
            "with three, or all form-closure grasps with a line along a hull edge and two fingers "
            "(van der Stappen, Wentink, Overmars). Prints the edge tuples and cell counts, draws "
            "sampled grasps (fingers and their normals; concurrency regions for 2nd-order and line "
            "grasps) and, with --check, places the fingers as small static discs touching the part, "
            "shakes it with random wrenches and reports whether it stayed immobile."
        ),
    )
    p.add_argument("polygon", type=Path, help="polygon or scenario TOML file")
    p.add_argument("--kind", choices=[k.value for k in GraspKind], default=GraspKind.FORM_CLOSURE.value, help="which grasps (default form-closure)")
    p.add_argument("--method", choices=["search", "brute"], default="search", help="output-sensitive search (default) or brute force")
    p.add_argument("--sample", type=int, default=4, metavar="K", help="sampled grasps to draw / check (default 4)")
    p.add_argument("--seed", type=seed_arg, default=0, help="sampling and shaking seed (default 0)")
    p.add_argument("--check", action="store_true", help="shake each sampled grasp in the physics harness")
    p.add_argument("--trials", type=int, default=2, metavar="N", help="shaking trials per grasp with --check (default 2)")
    p.add_argument("--max-time", type=float, default=2.0, metavar="T", help="time units per trial (default 2)")
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default logs/grasps_<name>_<kind>.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def _verdict(kind: GraspKind, polygon: Any, edges: tuple[int, ...], fingers: np.ndarray) -> Any:
    if kind is GraspKind.FORM_CLOSURE:
        return is_form_closure(polygon, fingers)
    if kind is GraspKind.SECOND_ORDER:
        return is_second_order_immobile(polygon, fingers)
    return is_form_closure_with_line(polygon, edges[0], fingers)


def _sample_info(edges: tuple[int, ...], fingers: np.ndarray, v: Any, check: Any) -> dict[str, Any]:
    out: dict[str, Any] = {
        "edges": list(edges),
        "fingers": fingers.tolist(),
        "immobile": bool(v.immobile),
        "degenerate": bool(v.degenerate),
        "margin": float(v.margin),
    }
    if check is not None:
        out["check"] = check.to_dict()
    return out


def run(args: argparse.Namespace) -> int:
    if args.sample < 0:
        raise UsageError(f"--sample should be >= 0, got {args.sample}")
    if args.trials < 1:
        raise UsageError(f"--trials should be >= 1, got {args.trials}")
    if not (args.max_time > 0):
        raise UsageError(f"--max-time should be > 0, got {args.max_time}")
    scenario = Scenario.load(args.polygon)
    P = scenario.polygon
    kind = GraspKind(args.kind)
    t0 = time.perf_counter()
    if args.json:
        gs = ENUMERATIONS[kind](P, method=args.method)
    elif kind is GraspKind.FORM_CLOSURE:  # large parts take minutes (disc64): a bar over the candidates decided
        with ProgressBar(f"form closure, n = {P.n}") as bar:
            gs = form_closure_grasps(P, method=args.method, progress=lambda d, t: bar(d, t, "candidates"))
        with err_console.status(f"counting the form-closure cells of {len(gs)} quadruples ..."):
            gs.cells  # noqa: B018 - computed (cached) here, under an indicator
    else:  # second-order and line grasps: seconds at most
        with err_console.status(f"enumerating {kind.value} grasps of {args.polygon.name} (n = {P.n}) ..."):
            gs = ENUMERATIONS[kind](P, method=args.method)
    seconds = time.perf_counter() - t0
    rng = np.random.default_rng(args.seed)
    picks = rng.choice(len(gs), size=min(args.sample, len(gs)), replace=False) if len(gs) else np.zeros(0, dtype=int)
    samples = []
    for i in picks:
        r = gs.region(int(i))
        samples.append((int(i), r.sample(1, rng)[0]))
    verdicts = [_verdict(kind, P, gs.region(i).edges, f) for i, f in samples]
    checks = []
    if args.check and samples:
        from cagesim.checks.grasp_check import check_grasp

        with progress(len(samples), "shaking grasps", enabled=not args.json) as bar:
            for i, f in samples:
                r = gs.region(i)
                line = r.edges[0] if kind is GraspKind.LINE else None
                checks.append(check_grasp(P, f, line_edge=line, trials=args.trials, max_time=args.max_time, seed=args.seed))
                bar.update(bar.task_ids[0], advance=1, info=f"edges {r.edges}")
    png = None
    if not args.no_png:
        from cagesim.plots.grasps import plot_grasps

        name = scenario.name or args.polygon.stem
        png = args.png or LOGS / f"grasps_{args.polygon.stem}_{kind.value}.png"
        plot_grasps(
            gs,
            samples,
            png,
            verdicts=[c.immobile for c in checks] if checks else None,
            discs=[c.centres for c in checks] if checks else None,
            disc_radius=checks[0].radius if checks else 0.0,
            title=f"{name}: {len(gs)} {kind.value} tuple{'' if len(gs) == 1 else 's'}",
        )
    cells = gs.cells
    summary = {
        "polygon": str(args.polygon),
        "n": P.n,
        "kind": kind.value,
        "method": args.method,
        "tuples": len(gs),
        "cells": cells,
        "seconds": seconds,
        "stats": gs.stats,
        "edge_tuples": [list(t) for t in gs.tuples[:1000]],
        "samples": [_sample_info(gs.region(i).edges, f, v, checks[j] if checks else None) for j, ((i, f), v) in enumerate(zip(samples, verdicts))],
        "png": str(png) if png else None,
    }
    if args.json:
        print_json(summary)
        return 0
    console.print(
        table(
            f"{kind.value} grasps of {args.polygon.name} (n = {P.n})",
            ["tuples", "cells", "candidates", "degenerate", "method", "seconds"],
            [[len(gs), cells, gs.stats.get("candidates"), gs.stats.get("degenerate"), args.method, f"{seconds:.3f}"]],
        )
    )
    if len(gs):
        shown = ", ".join(str(t) for t in gs.tuples[:SHOWN_TUPLES])
        more = f" … (+{len(gs) - SHOWN_TUPLES})" if len(gs) > SHOWN_TUPLES else ""
        console.print(f"edge tuples: {shown}{more}")
    if samples:
        rows = []
        for j, ((i, f), v) in enumerate(zip(samples, verdicts)):
            row = [str(gs.region(i).edges),  " ".join(f"({x:.2f},{y:.2f})" for x, y in f), "yes" if v.immobile else "NO", f"{v.margin:.3g}"]
            if checks:
                c = checks[j]
                row += ["unplaceable" if not c.placeable else ("immobile" if c.immobile else "moved"), ",".join(o.value for o in c.outcomes), f"{c.max_displacement:.2e}"]
            rows.append(row)
        cols = ["edges", "fingers", "predicate", "margin"] + (["physics", "outcomes", "max disp."] if checks else [])
        console.print(table("sampled grasps", cols, rows))
    if checks:
        bad = sum(1 for c in checks if c.placeable and not c.immobile)
        if bad:
            err_console.print(f"{bad} sampled grasp(s) moved in physics")
    if png:
        console.print(f"picture: {png}")
    return 0
