"""``cagesim energy``: the escape energy of a scenario under a constant field, bounded from both sides."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic import escape_energy, escape_energy_map
from analytic.field import DEFAULT_FIELD, parse_field
from cagesim.cli.console import ProgressBar, console, print_json, table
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
    p.add_argument("--field", metavar="X,Y", help="constant field, two numbers and a comma; negative numbers allowed (--field -1,0) (default: [energy] field, else 0,-1)")
    p.add_argument("--tolerance", type=float, metavar="T", help="target upper - lower as a fraction of g D (default [energy] tolerance or 0.01)")
    p.add_argument("--budget", type=int, default=20000, metavar="N", help="slice evaluations per problem (default 20000)")
    p.add_argument("--map", type=int, default=None, metavar="N", help="also compute the N x N energy map of one robot's placements (N >= 2)")
    p.add_argument("--free", metavar="NAME", help="with --map: robot the map moves: a, b, c or others.N (default [energy] free or the last robot)")
    p.add_argument("--workers", type=int, default=None, metavar="K", help="with --map: processes for the map (default 1)")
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


def _energy_map(s: Scenario, robots: np.ndarray, free: int, field: Any, tol: float, args: argparse.Namespace) -> Any:
    """escape_energy_map with a bar advanced by pixels; Ctrl-C cancels its tiles and kills the pool."""
    from analytic.cage.energy_map import energy_tile
    from cagesim.validation.tiles import TileRunner, tile_pixels

    N = args.map
    with ProgressBar(f"energy map {N}x{N}", enabled=not args.json) as bar:
        with TileRunner(
            args.workers or 1, pixels=tile_pixels(N, energy_tile(N)), total=N * N, progress=lambda d, t: bar(d, t, "pixels"),
        ) as runner:
            return escape_energy_map(
                s.polygon, robots, s.radius, free=free, field=field, resolution=N,
                tolerance=max(tol, 0.02), budget=args.budget, executor=runner,
            )


def run(args: argparse.Namespace) -> int:
    s = Scenario.load(args.scenario)
    robots = s.robots
    if len(robots) == 0:
        raise UsageError(f"{args.scenario}: the scenario gives no robots")
    # no field given: the scenario's [energy] field, else DEFAULT_FIELD (0, -1), as `validate --field`
    field = parse_field(args.field, where="--field") if args.field is not None else s.energy.get("field", DEFAULT_FIELD)
    # [energy] tolerance was checked (in (0, 1)) when the scenario was read, naming file and key
    tol = args.tolerance if args.tolerance is not None else s.energy.get("tolerance", 0.01)
    if args.tolerance is not None and not (0 < args.tolerance < 1):
        raise UsageError(f"--tolerance should be in (0, 1), got {args.tolerance}")
    if args.budget < 1:
        raise UsageError(f"--budget should be >= 1 slice evaluations, got {args.budget}")
    if args.map is not None and args.map < 2:
        raise UsageError(f"--map N should be >= 2 (pixels per side), got {args.map}")
    names = robot_names(s)
    free_name = args.free or s.energy.get("free") or names[-1]
    if free_name not in names:
        raise UsageError(f"--free {free_name!r}: not a robot of this scenario (robots: {', '.join(names)})")
    free = names.index(free_name)
    if args.map is None and (args.free is not None or args.workers is not None):
        raise UsageError(f"{'--free' if args.free is not None else '--workers'} needs --map (it applies to the energy map only)")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers should be >= 1, got {args.workers}")
    t0 = time.perf_counter()
    # the bar counts slice evaluations against --budget (the search usually ends before it)
    with ProgressBar("escape_energy", enabled=not args.json) as bar:
        res = escape_energy(
            s.polygon, robots, s.radius, field=field, tolerance=tol, budget=args.budget,
            progress=lambda d, t: bar(d, t, "evaluations"),
        )
    seconds = time.perf_counter() - t0
    emap = None
    if args.map:
        emap = _energy_map(s, robots, free, field, tol, args)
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
    # one quantity per row: the table fits any terminal and never cuts a number
    console.print(
        table(
            f"escape energy of {s.name} under field ({res.field[0]:g}, {res.field[1]:g})",
            ["quantity", "value"],
            [
                ["status", res.status.value],
                ["lower bound (per unit mass)", lo],
                ["upper bound (per unit mass)", up],
                ["gap / gD", rel],
                ["gD", f"{res.scale:.6g}"],
                ["slices / evaluations", f"{res.slices} / {res.evaluations}"],
                ["time", f"{seconds:.2f} s"],
            ],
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
