"""``cagesim energy``: the escape energy of a scenario under a constant field, bounded from both sides."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic import escape_energy, escape_energy_map
from cagesim.cli.console import ProgressBar, console, parse_point, print_json, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "robot_names", "run"]


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "energy",
        help="escape energy of a scenario under gravity (or any constant field)",
        description=(
            "Bound the energy per unit mass the part needs to escape the robots under a constant field "
            "(gravity by default): lower from the over-approximated free space (no escape below it), upper "
            "from a collision-free escape path (printed, with its highest pose, the saddle). Draws the part "
            "at the start and at the saddle, over the energy map of one robot's placements with --map."
        ),
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file (all robots given are used)")
    p.add_argument("--field", type=lambda s: parse_point(s, "--field"), metavar="X,Y", help="field (default [energy] field or 0,-1)")
    p.add_argument("--tolerance", type=float, metavar="T", help="target upper - lower as a fraction of g D (default [energy] tolerance or 0.01)")
    p.add_argument("--budget", type=int, default=20000, metavar="N", help="slice evaluations per problem (default 20000)")
    p.add_argument("--map", type=int, default=0, metavar="N", help="also compute the N x N energy map of one robot's placements")
    p.add_argument("--free", metavar="NAME", help="robot the map moves: a, b, c or others.N (default [energy] free or the last robot)")
    p.add_argument("--workers", type=int, default=1, metavar="K", help="processes for the map (default 1)")
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default logs/energy_<name>.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def robot_names(s: Scenario) -> list[str]:
    """Names of :attr:`Scenario.robots` in order: a, b, c (those given), others.0, others.1, …"""
    names = [k for k in ("a", "b", "c") if getattr(s, k) is not None]
    return names + [f"others.{i}" for i in range(len(s.others))]


def _f(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def run(args: argparse.Namespace) -> int:
    s = Scenario.load(args.scenario)
    robots = s.robots
    if len(robots) == 0:
        raise UsageError(f"{args.scenario}: the scenario gives no robots")
    field = args.field if args.field is not None else s.energy.get("field", (0.0, -1.0))
    tol = args.tolerance if args.tolerance is not None else s.energy.get("tolerance", 0.01)
    if not (0 < tol < 1):
        raise UsageError(f"--tolerance should be in (0, 1), got {tol}")
    if args.map < 0 or args.map == 1:
        raise UsageError(f"--map should be 0 (none) or >= 2, got {args.map}")
    names = robot_names(s)
    free_name = args.free or s.energy.get("free") or names[-1]
    if free_name not in names:
        raise UsageError(f"--free {free_name!r}: not a robot of this scenario (robots: {', '.join(names)})")
    free = names.index(free_name)
    t0 = time.perf_counter()
    res = escape_energy(s.polygon, robots, s.radius, field=field, tolerance=tol, budget=args.budget)
    seconds = time.perf_counter() - t0
    emap = None
    if args.map:
        with ProgressBar(f"energy map {args.map}x{args.map}", enabled=not args.json) as bar:
            emap = escape_energy_map(
                s.polygon, robots, s.radius, free=free, field=field, resolution=args.map,
                tolerance=max(tol, 0.02), budget=args.budget, workers=args.workers, progress=bar,
            )
    png = None
    if not args.no_png:
        from cagesim.plots.energy import energy_figure

        png = args.png or LOGS / f"energy_{args.scenario.stem}.png"
        energy_figure(
            s.polygon.vertices, s.polygon.centroid, robots, s.radius, res, png,
            energy_map=emap, free=free, labels=names, title=f"{s.name}: {res.status.value}",
        )
    summary: dict[str, Any] = {
        "scenario": str(args.scenario),
        "field": [float(v) for v in res.field],
        "status": res.status.value,
        "lower": _f(res.lower),
        "upper": _f(res.upper),
        "scale_gD": res.scale,
        "relative_gap": _f(res.relative_gap) if res.scale > 0 else None,
        "saddle": res.saddle.tolist() if res.saddle is not None else None,
        "path": np.asarray(res.path).tolist() if res.path is not None else None,
        "slices": res.slices,
        "evaluations": res.evaluations,
        "seconds": seconds,
        "png": str(png) if png else None,
    }
    if emap is not None:
        summary["map"] = {
            "free": free_name, "resolution": emap.resolution, "bounds": list(emap.bounds),
            "caged": int(emap.caged.sum()), "bounded": int(emap.bounded.sum()), "invalid": int(emap.invalid.sum()),
            "evaluations": emap.evaluations,
        }
    if args.json:
        print_json(summary)
        return 0
    up = "∞" if math.isinf(res.upper) else f"{res.upper:.6g}"
    lo = "∞" if math.isinf(res.lower) else f"{res.lower:.6g}"
    rel = f"{res.relative_gap:.3%}" if res.scale > 0 and math.isfinite(res.gap) else "-"
    console.print(
        table(
            f"escape energy of {s.name} under field ({res.field[0]:g}, {res.field[1]:g})",
            ["status", "lower", "upper", "gap / gD", "gD", "slices", "evaluations", "seconds"],
            [[res.status.value, lo, up, rel, f"{res.scale:.4g}", res.slices, res.evaluations, f"{seconds:.2f}"]],
        )
    )
    console.print(res.explain())
    if res.path is not None:
        p = np.asarray(res.path)
        idx = sorted({0, len(p) - 1, *np.linspace(0, len(p) - 1, 8).astype(int).tolist()})
        rows = [[k, f"{p[k, 0]:.4f}", f"{p[k, 1]:.4f}", f"{p[k, 2]:.4f}", f"{-(p[k, :2] - p[0, :2]) @ res.field:.4g}"] for k in idx]
        console.print(table(f"escape path ({len(p)} poses, every straight step collision-free)", ["pose", "x", "y", "θ", "U − U₀"], rows))
    if emap is not None:
        console.print(f"energy map ({free_name} moved, {emap.resolution}²): {int(emap.caged.sum())} caged, {int(emap.bounded.sum())} bounded, {int(emap.invalid.sum())} invalid placements")
    if png:
        console.print(f"picture: {png}")
    return 0
