"""``cagesim capture``: the capture region of a scenario (Erickson et al.), tabulated and drawn."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from analytic import (
    CaptureProblem,
    CaptureRegion,
    CriticalOrientations,
    capture_region,
    critical_orientations,
)
from cagesim.cli.console import console, print_json, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "run", "capture_problem", "parse_bounds", "summarize", "summary_tables"]

#: Critical orientations listed per direction in the human summary.
SHOWN_ANGLES = 8


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "capture",
        help="compute and draw the capture region of a third robot c",
        description=(
            "Given robots a and b touching a convex polygon (a scenario file), compute the critical "
            "orientations of both canonical motions, the escape angles and the capture region of a third "
            "robot c on a raster around X0 (refined to polygons), print a summary and draw a Fig. 7-style "
            "picture: the region with X0 outlined, and the first surface met by each point's canonical "
            "motions (A*, B*, P*, Π, Π′)."
        ),
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file (needs robots a and b)")
    p.add_argument("--resolution", type=int, default=256, metavar="N", help="raster side in pixels (default 256)")
    p.add_argument(
        "--bounds",
        metavar="XMIN,YMIN,XMAX,YMAX",
        help="raster box, four numbers and commas, no spaces; negative numbers allowed (--bounds -1,-1,1,1) (default: a square around X0)",
    )
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default logs/capture_<scenario>.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def capture_problem(scenario: Scenario) -> CaptureProblem:
    """The :class:`analytic.CaptureProblem` of a scenario (robots a, b required)."""
    a, b = scenario.require_capture()
    return CaptureProblem(scenario.polygon, np.asarray(a, dtype=float), np.asarray(b, dtype=float), scenario.radius)


def parse_bounds(text: str, option: str = "--bounds") -> tuple[float, float, float, float]:
    """Parse ``"XMIN,YMIN,XMAX,YMAX"`` or raise :class:`UsageError` naming the option."""
    parts = text.replace(" ", "").split(",")
    try:
        if len(parts) != 4:
            raise ValueError
        vals = tuple(float(v) for v in parts)
    except ValueError:
        raise UsageError(f"{option} expects XMIN,YMIN,XMAX,YMAX (four numbers), got {text!r}") from None
    if not all(math.isfinite(v) for v in vals) or not (vals[0] < vals[2] and vals[1] < vals[3]):
        raise UsageError(f"{option} needs finite numbers with XMIN < XMAX and YMIN < YMAX, got {text!r}")
    return vals  # type: ignore[return-value]


def _sweep_info(crit: CriticalOrientations) -> list[dict[str, Any]]:
    out = []
    for name, sw in (("ccw", crit.ccw), ("cw", crit.cw)):
        out.append(
            {
                "direction": name,
                "count": sw.count,
                "escape_angle": sw.escape_angle,
                "end_angle": sw.end_angle,
                "angles": [float(x) for x in sw.angles],
            }
        )
    return out


def summarize(
    scenario: Scenario,
    resolution: int = 256,
    bounds: tuple[float, float, float, float] | None = None,
    png: Path | None = None,
) -> tuple[dict[str, Any], CaptureRegion, CriticalOrientations]:
    """Compute critical orientations and the capture region (timed), optionally draw; returns (summary, region, crit)."""
    t0 = time.perf_counter()
    problem = capture_problem(scenario)
    crit = critical_orientations(problem)
    t1 = time.perf_counter()
    region = capture_region(problem, resolution, bounds)
    t2 = time.perf_counter()
    picture = None
    if png is not None:
        from cagesim.plots.capture import plot_capture

        try:
            picture = plot_capture(region, png, name=scenario.name, c=scenario.c, critical=crit)
        except OSError as exc:
            raise UsageError(f"cannot write the picture {png}: {exc.strerror or exc}") from None
    t3 = time.perf_counter()
    summary: dict[str, Any] = {
        "scenario": scenario.name,
        "path": scenario.path,
        "n": scenario.polygon.n,
        "radius": scenario.radius,
        "a": list(problem.a),
        "b": list(problem.b),
        "critical_orientations": _sweep_info(crit),
        "resolution": region.resolution,
        "bounds": list(region.bounds),
        "x0_area": float(region.x0.area),
        "area": region.area,
        "raster_area": region.raster_area,
        "components": region.components,
        "specks": region.specks,
        "refine_tolerance": region.refine_tolerance,
        "seconds": {"critical": t1 - t0, "region": t2 - t1, "plot": t3 - t2 if png is not None else 0.0},
        "png": str(picture) if picture is not None else None,
    }
    return summary, region, crit


def summary_tables(summary: dict[str, Any]) -> list[Any]:
    """Rich tables of a :func:`summarize` result."""

    def angle(x: float | None) -> str:
        return "none" if x is None else f"{x:+.4f}"

    rows = []
    for sw in summary["critical_orientations"]:
        shown = ", ".join(f"{x:+.3f}" for x in sw["angles"][:SHOWN_ANGLES])
        if sw["count"] > SHOWN_ANGLES:
            shown += f", … (+{sw['count'] - SHOWN_ANGLES})"
        label = "counter-clockwise" if sw["direction"] == "ccw" else "clockwise"
        rows.append([label, sw["count"], angle(sw["escape_angle"]), shown or "—"])
    crit = table("Critical orientations (rad)", ["direction", "count", "escape angle σ", "orientations"], rows)
    s = summary["seconds"]
    b = summary["bounds"]
    region = table(
        f"Capture region of {summary['scenario']}",
        ["quantity", "value"],
        [
            ["raster", f"{summary['resolution']} × {summary['resolution']} over [{b[0]:.4g}, {b[2]:.4g}] × [{b[1]:.4g}, {b[3]:.4g}]"],
            ["area of X⁰ (no escape by translation)", f"{summary['x0_area']:.6g}"],
            ["area of the capture region X (refined polygons)", f"{summary['area']:.6g}"],
            ["area of the captured pixels", f"{summary['raster_area']:.6g}"],
            ["components", f"{summary['components']}" + (f" (+{summary['specks']} sub-pixel specks)" if summary["specks"] else "")],
            ["boundary accuracy (vertex to classifier boundary)", f"{summary['refine_tolerance']:.2g}"],
            ["time: critical orientations", f"{s['critical'] * 1e3:.1f} ms"],
            ["time: region (raster + refinement)", f"{s['region'] * 1e3:.1f} ms"],
            ["time: picture", f"{s['plot'] * 1e3:.1f} ms"],
        ],
    )
    return [crit, region]


def run(args: argparse.Namespace) -> int:
    scenario = Scenario.load(args.scenario)
    bounds = parse_bounds(args.bounds) if args.bounds else None
    png = None if args.no_png else (args.png or LOGS / f"capture_{Path(args.scenario).stem}.png")
    summary, _, _ = summarize(scenario, args.resolution, bounds, png)
    if args.json:
        print_json(summary)
        return 0
    for t in summary_tables(summary):
        console.print(t)
    if summary["png"]:
        console.print(f"picture: {summary['png']}")
    return 0
