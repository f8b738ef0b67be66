"""``cagesim ropes``: convex ropes, reachable surfaces and parallel-jaw grasps (Peshkin & Sanderson)."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

from analytic import convex_ropes, parallel_jaw_grasps, reachable_surfaces
from cagesim.cli.console import ProgressBar, console, err_console, print_json, progress, table
from cagesim.cli.paths import LOGS
from cagesim.errors import UsageError
from cagesim.scenario import Scenario

__all__ = ["register", "run"]

#: Rows of the human tables.
SHOWN = 16


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "ropes",
        help="convex ropes, visible vertices and parallel-jaw grasps of a polygon",
        description=(
            "Compute the CCW and CW convex ropes of a simple polygon (Peshkin & Sanderson 1986): the "
            "externally visible vertices, the range of directions from which each is seen, the "
            "shadowed segment and clearance behind each, and the reachable (real and virtual) "
            "surfaces. Draws the polygon with the cardioid hull of one vertex (Fig. 4). With --grasps "
            "also the parallel-jaw grasps (a CCW-class and a CW-class surface with parallel rays); "
            "--check closes two kinematic jaws on each grasp in pymunk and reports whether the first "
            "contacts are the predicted surfaces and the part ends held."
        ),
    )
    p.add_argument("polygon", type=Path, help="polygon or scenario TOML file")
    p.add_argument("--vertex", type=int, metavar="J", help="vertex whose cardioid hull is drawn (default: a deep visible one)")
    p.add_argument("--grasps", action="store_true", help="list (and draw) the parallel-jaw grasps")
    p.add_argument("--check", action="store_true", help="physics jaw check of every grasp (implies --grasps)")
    p.add_argument("--png", type=Path, metavar="FILE", help="picture path (default logs/ropes_<name>.png)")
    p.add_argument("--no-png", action="store_true", help="do not draw the picture")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def _f(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def run(args: argparse.Namespace) -> int:
    scenario = Scenario.load(args.polygon)
    P = scenario.polygon
    if args.vertex is not None and not (-P.n <= args.vertex < P.n):
        raise UsageError(f"--vertex should be in [0, {P.n - 1}], got {args.vertex}")
    want_grasps = args.grasps or args.check
    t0 = time.perf_counter()
    with ProgressBar(f"convex ropes, n = {P.n}", enabled=not args.json) as bar:
        R = convex_ropes(P, progress=lambda d, t: bar(d, t, "vertex steps"))
    seconds = time.perf_counter() - t0
    surfaces = reachable_surfaces(R)
    grasps: Any = ()
    if want_grasps:
        with ProgressBar("parallel-jaw grasps", enabled=not args.json) as bar:
            grasps = parallel_jaw_grasps(R, progress=lambda d, t: bar(d, t, "CCW surfaces"))
    checks = _jaw_checks(P, grasps, not args.json) if args.check and grasps else []
    vertex = _drawn_vertex(args, R, P)
    png = None if vertex is None else _figure(args, scenario, R, vertex, grasps if want_grasps else None, checks)
    summary = _summary(args, P, R, seconds, surfaces, grasps if want_grasps else None, checks, png, vertex)
    if args.json:
        print_json(summary)
    else:
        _print(args, P, R, seconds, surfaces, grasps if want_grasps else None, checks, png, vertex)
    return 0 if all(c.ok for c in checks) else 1


def _drawn_vertex(args: argparse.Namespace, R: Any, P: Any) -> int | None:
    """The vertex whose ropes the picture draws (None without a picture)."""
    if args.no_png:
        return None
    from cagesim.plots.ropes import default_vertex

    return default_vertex(R) if args.vertex is None else int(args.vertex) % P.n


def _jaw_checks(P: Any, grasps: Any, show: bool) -> list[Any]:
    """The physics check of every grasp (:func:`cagesim.checks.jaw_check.check_jaw_grasp`), with a progress bar."""
    from cagesim.checks.jaw_check import check_jaw_grasp

    checks = []
    with progress(len(grasps), "closing jaws", enabled=show) as bar:
        for g in grasps:
            checks.append(check_jaw_grasp(P, g))
            bar.update(bar.task_ids[0], advance=1, info=f"({g.ccw.j},{g.ccw.source})|({g.cw.j},{g.cw.source})")
    return checks


def _figure(args: argparse.Namespace, scenario: Scenario, R: Any, vertex: int, grasps: Any, checks: list[Any]) -> Path:
    """Draw the ropes (and grasps, with their verdicts) to the PNG; returns its path."""
    from cagesim.plots.ropes import ropes_figure

    png: Path = args.png or LOGS / f"ropes_{args.polygon.stem}.png"
    ropes_figure(
        R,
        png,
        vertex=vertex,
        grasps=list(grasps) if grasps is not None else None,
        verdicts=[c.ok for c in checks] if checks else None,
        title=scenario.name or args.polygon.stem,
    )
    return png


def _summary(
    args: argparse.Namespace, P: Any, R: Any, seconds: float, surfaces: Any, grasps: Any, checks: list[Any], png: Path | None,
    vertex: int | None,
) -> dict[str, Any]:
    """The ``--json`` form (``grasps`` only when they were asked for)."""
    want_grasps = grasps is not None
    V = P.vertices
    summary: dict[str, Any] = {
        "polygon": str(args.polygon),
        "n": P.n,
        "root": R.root,
        "seconds": seconds,
        "orientation_tests": R.orientation_tests,
        "visible": R.visible.tolist(),
        "vertices": [
            {
                "j": j,
                "point": V[j].tolist(),
                "visible": bool(R.visible[j]),
                "ccw_source": int(R.ccw_source[j]),
                "cw_source": int(R.cw_source[j]),
                "view_range": [_f(R.view_range[j, 0]), _f(R.view_range[j, 1])],
                "ccw_shadow": int(R.ccw_shadow[j]),
                "cw_shadow": int(R.cw_shadow[j]),
                "ccw_clearance": _f(R.ccw_clearance[j]),
                "cw_clearance": _f(R.cw_clearance[j]),
            }
            for j in range(P.n)
        ],
        "surfaces": [
            {"j": s.j, "source": s.source, "rope": s.rope.value, "virtual": s.virtual, "direction": s.direction, "clearance": _f(s.clearance)}
            for s in surfaces
        ],
        "png": str(png) if png else None,
        "drawn_vertex": vertex,
    }
    if want_grasps:
        summary["grasps"] = [
            {
                "ccw": [g.ccw.j, g.ccw.source],
                "cw": [g.cw.j, g.cw.source],
                "approach": g.approach,
                "width": g.width,
                "clearance": _f(g.clearance),
                "virtual": [g.ccw.virtual, g.cw.virtual],
                **(
                    {"check": {"verdict": checks[k].verdict.value, "contact_errors": checks[k].contact_errors.tolist(), "displacement": checks[k].displacement}}
                    if checks
                    else {}
                ),
            }
            for k, g in enumerate(grasps)
        ]
    return summary


def _print(
    args: argparse.Namespace, P: Any, R: Any, seconds: float, surfaces: Any, grasps: Any, checks: list[Any], png: Path | None,
    vertex: int | None,
) -> None:
    """The human form: a summary, the vertices, the grasps and the failed checks."""
    want_grasps = grasps is not None
    nvis = int(R.visible.sum())
    console.print(
        table(
            f"convex ropes of {args.polygon.name} (n = {P.n})",
            ["visible", "hidden", "surfaces", "virtual", "orientation tests", "tests / n", "seconds"],
            [[nvis, P.n - nvis, len(surfaces), sum(s.virtual for s in surfaces), R.orientation_tests, f"{R.orientation_tests / P.n:.2f}", f"{seconds:.3f}"]],
        )
    )
    rows = []
    for j in range(min(P.n, SHOWN)):
        if R.visible[j]:
            a, b = R.view_range[j]
            rows.append([j, int(R.ccw_source[j]), int(R.cw_source[j]), f"{math.degrees(a):.1f}° → {math.degrees(b):.1f}°", f"{math.degrees(R.view_width[j]):.1f}°", f"{R.ccw_clearance[j]:.3g}", f"{R.cw_clearance[j]:.3g}"])
        else:
            rows.append([j, "-", "-", "hidden", "", "", ""])
    more = f" (first {SHOWN} of {P.n})" if P.n > SHOWN else ""
    console.print(table(f"vertices{more}", ["j", "CCW source", "CW source", "view range", "width", "CCW clearance", "CW clearance"], rows))
    if want_grasps:
        grasp_rows: list[list[str]] = []
        for k, g in enumerate(grasps[:SHOWN]):
            row = [f"({g.ccw.j},{g.ccw.source})" + ("*" if g.ccw.virtual else ""), f"({g.cw.j},{g.cw.source})" + ("*" if g.cw.virtual else ""), f"{math.degrees(g.approach):.1f}°", f"{g.width:.4g}", f"{g.clearance:.3g}"]
            if checks:
                row.append(checks[k].verdict.value)
            grasp_rows.append(row)
        cols = ["CCW surface", "CW surface", "approach", "width", "clearance"] + (["physics"] if checks else [])
        console.print(table(f"{len(grasps)} parallel-jaw grasp(s) (* virtual surface)", cols, grasp_rows))
    if checks:
        bad = [k for k, c in enumerate(checks) if not c.ok]
        if bad:
            err_console.print(f"{len(bad)} of {len(checks)} grasp(s) failed the jaw check: {[checks[k].verdict.value for k in bad]}")
    if vertex is not None and not R.visible[vertex]:
        console.print(f"vertex {vertex} is hidden: no ray from it escapes, so it has no convex rope (marked in the picture)")
    if png:
        console.print(f"picture: {png}")

