"""The ``--map N --free NAME --measure M`` part of ``cagesim quality`` (a quality map of one robot's placements).

``cagesim quality`` calls :func:`add_map_options` on its parser, :func:`check_map_options` before
its record (bad map options exit 2 at once) and :func:`run_map` after it; :func:`run_map` returns
the map summary for the JSON output (None without ``--map``).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic.cage.quality_map import MEASURES, PixelStatus, QualityMap, quality_map
from cagesim.cli.console import ProgressBar, console
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["add_map_options", "check_map_options", "map_summary", "run_map"]


def add_map_options(p: argparse.ArgumentParser) -> None:
    """Add ``--map N``, ``--free NAME``, ``--measure M``, ``--map-workers W`` and ``--map-png FILE``."""
    g = p.add_argument_group("quality map (one robot's placements)")
    g.add_argument("--map", type=int, nargs="?", const=32, metavar="N", help="also draw the certified quality map of one robot's placements (N × N, default 32)")
    g.add_argument("--free", metavar="NAME", help="with --map: the robot that moves (a, b, c or others.K; default the last)")
    g.add_argument("--measure", choices=MEASURES, default="clearance", help="with --map: clearance, margin or energy (--field; default 0,-1)")
    g.add_argument("--map-workers", type=int, default=1, metavar="W", help="with --map: processes (default 1)")
    g.add_argument("--map-png", type=Path, metavar="FILE", help="with --map: picture path (default logs/quality_map_<name>.png)")


def map_summary(m: QualityMap) -> dict[str, Any]:
    """Counts and bounds of a map as JSON-able data."""

    def count(code: PixelStatus) -> int:
        return int(np.sum(m.status == code))

    fin = np.isfinite(m.lower)
    return {
        "measure": m.measure,
        "resolution": m.resolution,
        "bounds": list(m.bounds),
        "free": int(m.free),
        "pixels": {"caged": count(PixelStatus.CAGED), "bounded": count(PixelStatus.BOUNDED), "undecided": count(PixelStatus.UNDECIDED), "invalid": count(PixelStatus.INVALID)},
        "lower_max": float(np.max(m.lower[fin])) if fin.any() else None,
        "target_gap": float(m.target),
        "runs": m.runs,
        "reused": m.reused,
    }


def check_map_options(args: argparse.Namespace, s: Scenario) -> int | None:
    """Validate the map options before any costly work; the free robot's index, or None without ``--map``.

    Raises
    ------
    UsageError
        Bad ``--map``, ``--map-workers``; ``ScenarioError`` for an unknown ``--free``.
    """
    if args.map is None:
        return None
    if args.map < 2:
        raise UsageError(f"--map should be an integer >= 2, got {args.map}")
    if args.map_workers < 1:
        raise UsageError(f"--map-workers should be a positive integer, got {args.map_workers}")
    return len(s.robots) - 1 if args.free is None else s.robot_index(args.free, "--free")


def run_map(args: argparse.Namespace, s: Scenario, names: list[str]) -> dict[str, Any] | None:
    """Compute, draw and summarise the map when ``--map`` was given (None otherwise).

    Raises
    ------
    UsageError
        Bad ``--map``, ``--map-workers``; ``ScenarioError`` for an unknown ``--free``.
    """
    free = check_map_options(args, s)
    if free is None:
        return None
    field = (args.field or (0.0, -1.0)) if args.measure == "energy" else None
    t0 = time.perf_counter()
    with ProgressBar(f"{args.measure} map", enabled=not args.json) as bar:
        m = quality_map(
            s.polygon, s.robots, s.radius, free=free, measure=args.measure, field=field, resolution=args.map,
            tolerance=args.tolerance, workers=args.map_workers, progress=lambda d, t: bar(d, t, "pixels"),
        )
    seconds = time.perf_counter() - t0
    png = None
    if not args.no_png:
        from cagesim.plots.quality_map import quality_map_figure

        png = args.map_png or LOGS / f"quality_map_{Path(s.path or s.name).stem}.png"
        quality_map_figure(s.polygon.vertices, m, png, labels=names, title=f"{s.name}: {args.measure} map, {args.map}×{args.map}")
    out = {**map_summary(m), "seconds": seconds, "png": str(png) if png else None}
    if not args.json:
        px = out["pixels"]
        lm = out["lower_max"]
        lm_text = f"{lm:.4g}" if lm is not None and math.isfinite(lm) else "-"
        console.print(
            f"{args.measure} map {args.map}×{args.map} (free robot {names[free]}): {px['caged']} caged, {px['bounded']} bounded, "
            f"{px['undecided']} undecided, {px['invalid']} invalid; largest finite lower bound {lm_text}; {seconds:.1f} s",
            markup=False,
        )
        if png:
            console.print(f"map picture: {png}")
    return out
