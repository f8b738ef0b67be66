"""``cagesim plan``: where to put K robots around a part, ranked by a certified quality."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic.cage.plan import PLAN_MEASURES, CagePlan, PlannedCage, plan_cage
from cagesim.cli.console import ProgressBar, console, parse_point, print_json, seed_arg, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "run", "scenario_text", "placement_record"]


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "plan",
        help="synthesise placements of K robots ranked by a certified quality (margin, clearance, energy)",
        description=(
            "Search placements of K disc robots around the polygon (seeded sampling on offset rings of the part, "
            "then coordinate-move refinement) and rank them by a certified quality: 'margin' = the most robust "
            "cage (every robot may move by the margin at once and it stays caged), 'clearance' = the narrowest "
            "escape (caged first, then ascending upper bound of the escape clearance), 'energy' = the highest "
            "escape energy under --field. Prints the ranking, writes each placement as a scenario file "
            "(loadable by `cagesim cage`) and draws the best ones."
        ),
    )
    p.add_argument("polygon", type=Path, help="scenario or polygon TOML file (its robots are ignored; its radius is the default)")
    p.add_argument("--robots", type=int, required=True, metavar="K", help="number of robots")
    p.add_argument("--radius", type=float, metavar="R", help="robot radius (default: the file's robot radius)")
    p.add_argument("--measure", choices=PLAN_MEASURES, default="margin", help="quality to rank by (default margin)")
    p.add_argument("--field", type=lambda s: parse_point(s, "--field"), metavar="X,Y", help="constant field of --measure energy (default 0,-1)")
    p.add_argument("--top", type=int, default=5, metavar="N", help="placements kept (default 5)")
    p.add_argument("--budget", type=int, default=15, metavar="B", help="the search's work: with --measure margin 300·B slice evaluations of the verifier, otherwise B placements scored (default 15)")
    p.add_argument("--seed", type=seed_arg, default=0, metavar="S", help="search seed (default 0)")
    p.add_argument("--tolerance", type=float, default=0.01, metavar="T", help="verifier tolerance / target gap, fraction of D (default 0.01)")
    p.add_argument("--out", type=Path, metavar="DIR", help="directory of the scenario files (default logs/plan_<name>/)")
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default DIR/plan.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def _f(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _names(k: int) -> list[str]:
    from cagesim.plots.plan import robot_names

    return robot_names(k)


def scenario_text(name: str, description: str, vertices: np.ndarray, robots: np.ndarray, radius: float) -> str:
    """A scenario TOML (``[polygon]`` and ``[robots]``: a, b, c, others) loadable by ``cagesim cage``."""
    lines = [f'name = "{name}"', f'description = """{description}"""', "", "[polygon]", "vertices = ["]
    lines += [f"    [{x:.9g}, {y:.9g}]," for x, y in np.asarray(vertices, float)]
    lines += ["]", "", "[robots]", f"radius = {float(radius):.9g}"]
    R = np.asarray(robots, float)
    for n, (x, y) in zip(("a", "b", "c"), R[:3]):
        lines.append(f"{n} = [{x:.12g}, {y:.12g}]")
    if len(R) > 3:
        lines.append("others = [" + ", ".join(f"[{x:.12g}, {y:.12g}]" for x, y in R[3:]) + "]")
    return "\n".join(lines) + "\n"


def placement_record(pc: PlannedCage, D: float) -> dict[str, Any]:
    """One ranked placement as JSON-able data (infinite values as null)."""
    out: dict[str, Any] = {
        "robots": {n: [float(v) for v in c] for n, c in zip(_names(len(pc.robots)), pc.robots)},
        "status": pc.status.value,
        "measure": pc.measure,
        "score": _f(pc.score),
        "lower": _f(pc.lower),
        "upper": _f(pc.upper),
        "explain": pc.explain(D),
    }
    if pc.measure == "margin":
        out["margin_fraction_of_D"] = float(pc.lower / D) if pc.status.value == "captured" else None
        out["escape_by_translation"] = pc.escape_path is not None
    if pc.clearance is not None:
        ec = pc.clearance
        out["clearance"] = {"status": ec.status.value, "lower": _f(ec.lower), "upper": _f(ec.upper), "upper_by": ec.upper_by, "blocker": ec.blocker or None}
    if pc.energy is not None:
        out["energy"] = {"status": pc.energy.status.value, "lower": _f(pc.energy.lower), "upper": _f(pc.energy.upper)}
    return out


def _check(args: argparse.Namespace) -> None:
    if args.robots < 1:
        raise UsageError(f"--robots should be a positive integer, got {args.robots}")
    if args.radius is not None and not (math.isfinite(args.radius) and args.radius >= 0):
        raise UsageError(f"--radius should be a number >= 0, got {args.radius}")
    if args.top < 1:
        raise UsageError(f"--top should be a positive integer, got {args.top}")
    if args.budget < 1:
        raise UsageError(f"--budget should be a positive integer, got {args.budget}")
    if not (0 < args.tolerance < 1):
        raise UsageError(f"--tolerance should be in (0, 1), got {args.tolerance}")
    if args.field is not None and args.measure != "energy":
        raise UsageError("--field is only used with --measure energy")


def run(args: argparse.Namespace) -> int:
    _check(args)
    s = Scenario.load(args.polygon)
    P = s.polygon
    r = float(s.radius if args.radius is None else args.radius)
    field = (args.field or (0.0, -1.0)) if args.measure == "energy" else None
    t0 = time.perf_counter()
    with ProgressBar(f"plan {args.robots} robots", enabled=not args.json) as bar:
        plan: CagePlan = plan_cage(
            P, args.robots, r, measure=args.measure, field=field, budget=args.budget, seed=args.seed, top=args.top,
            tolerance=args.tolerance, progress=lambda d, t: bar(d, t, "slice evaluations" if args.measure == "margin" else "placements scored"),
        )
    seconds = time.perf_counter() - t0
    out = args.out or LOGS / f"plan_{args.polygon.stem}"
    out.mkdir(parents=True, exist_ok=True)
    D = plan.D
    files = []
    for rank, pc in enumerate(plan.placements, 1):
        f = out / f"{args.polygon.stem}_k{plan.k}_{args.measure}_{rank}.toml"
        desc = f"cagesim plan {args.polygon.name} --robots {plan.k} --measure {args.measure} --seed {plan.seed}: rank {rank}; {pc.explain(D)}"
        f.write_text(scenario_text(f"{s.name}_plan{rank}", desc.replace('"', "'"), P.vertices, pc.robots, r))
        files.append(f)
    png = None
    if not args.no_png and plan.placements:
        from cagesim.plots.plan import plan_figure

        png = args.png or out / "plan.png"
        plan_figure(P.vertices, P.centroid, plan, png, title=f"{s.name}: {plan.k} robots by {args.measure}")
    summary = {
        "polygon": str(args.polygon),
        "k": plan.k,
        "radius": r,
        "measure": plan.measure,
        "seed": plan.seed,
        "scored": plan.scored,
        "escapes_by_translation": plan.cheap,
        "search": plan.search,
        "D": D,
        "placements": [{**placement_record(pc, D), "scenario": str(f)} for pc, f in zip(plan.placements, files)],
        "seconds": seconds,
        "png": str(png) if png else None,
    }
    if args.json:
        print_json(summary)
        return 0
    rows = []
    unit = D if args.measure != "energy" else 1.0
    for rank, (pc, f) in enumerate(zip(plan.placements, files), 1):
        lo = f"{pc.lower / unit:.3%}" if math.isfinite(pc.lower) else "-"
        up = f"{pc.upper / unit:.3%}" if math.isfinite(pc.upper) else "-"
        if args.measure == "energy":
            lo, up = (f"{pc.lower:.4g}" if math.isfinite(pc.lower) else "inf"), (f"{pc.upper:.4g}" if math.isfinite(pc.upper) else "inf")
        where = " ".join(f"({x:.3g},{y:.3g})" for x, y in pc.robots)
        if args.measure == "margin":
            rows.append([rank, pc.status.value, lo if pc.status.value == "captured" else "-", where, f.name])
        else:
            rows.append([rank, pc.status.value, lo, up, where, f.name])
    cols = {"margin": ["margin / D (all at once)"], "clearance": ["clearance ≥ (/ D)", "clearance ≤ (/ D)"], "energy": ["energy ≥", "energy ≤"]}[args.measure]
    console.print(table(f"{plan.k} robots around {s.name} by {args.measure} (D = {D:.4g}, r = {r:.4g})", ["#", "verdict", *cols, "robots", "scenario"], rows))
    console.print(plan.search, markup=False)
    if plan.placements:
        console.print(f"best: {plan.placements[0].explain(D)}", markup=False)
    console.print(f"scenarios: {out}   seconds: {seconds:.1f}")
    if png:
        console.print(f"picture: {png}")
    return 0
