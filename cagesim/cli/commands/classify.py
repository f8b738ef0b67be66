"""``cagesim classify``: explain in words whether one position of robot c captures the polygon."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from analytic import (
    Motion,
    PointCode,
    Translation,
    classify,
    escape_motion,
    orientation_bounds,
)
from cagesim.cli.commands.capture import capture_problem
from cagesim.cli.console import console, parse_point, print_json, table
from cagesim.scenario import Scenario

__all__ = ["register", "run", "explain_point"]


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "classify",
        help="explain whether a third robot c captures the polygon",
        description=(
            "Classify one position of robot c for a scenario's robots a and b (Lemmas 3 and 4 of Erickson "
            "et al.): whether the polygon escapes by translation, how each canonical motion ends "
            "(blocked by c, full turn, or escape through ab, ac or bc) and at which orientation; for a "
            "captured c the interval of reachable orientations, for an uncaptured one the escape."
        ),
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file (needs robots a and b)")
    p.add_argument("--c", metavar="X,Y", help="position of robot c, two numbers and a comma, no spaces; negative numbers allowed (--c -1.03,0.01) (default: the scenario's c)")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def _label(enum_type: Any, value: int) -> str | None:
    return enum_type(int(value)).label if value >= 0 else None


def explain_point(scenario: Scenario, c: tuple[float, float]) -> dict[str, Any]:
    """The verdict for ``c`` as a dict (sentence, codes, angles, orientation bounds / escape).

    Raises
    ------
    analytic.RobotInsidePolygonError, analytic.CoincidentRobotsError
        ``c`` overlaps the polygon or robot a / b.
    """
    problem = capture_problem(scenario)
    cls = classify(problem, np.array([c], dtype=float))
    code = PointCode(int(cls.code[0]))
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "c": list(c),
        "code": code.label,
        "captured": bool(cls.captured[0]),
        "explanation": cls.explain(0),
        "translation": _label(Translation, int(cls.translation[0])),
        "ccw": _label(Motion, int(cls.ccw[0])),
        "ccw_angle": float(cls.ccw_angle[0]),
        "cw": _label(Motion, int(cls.cw[0])),
        "cw_angle": float(cls.cw_angle[0]),
        "orientation_bounds": None,
        "escape": None,
    }
    if code == PointCode.INVALID:
        # c overlaps the polygon or a robot: bad input; escape_motion raises the
        # GeometryError that names the overlap (RobotInsidePolygonError / CoincidentRobotsError).
        escape_motion(problem, c)
        raise AssertionError("classify said invalid but escape_motion accepted c")  # pragma: no cover
    if out["captured"]:
        out["orientation_bounds"] = list(orientation_bounds(problem, c))  # type: ignore[arg-type]
    else:
        cert = escape_motion(problem, c)
        if cert is not None:
            out["escape"] = {
                "direction": {1: "counter-clockwise", -1: "clockwise", 0: "none (pure translation)"}[int(cert.direction)],
                "end_angle": float(cert.end_angle),
                "poses": len(cert.poses),
                "translation": [float(v) for v in cert.translation],
                "clearance": float(cert.clearance),
            }
    return out


def run(args: argparse.Namespace) -> int:
    scenario = Scenario.load(args.scenario)
    c = parse_point(args.c, "--c") if args.c is not None else scenario.require_c()
    info = explain_point(scenario, c)
    if args.json:
        print_json(info)
        return 0
    console.print(info["explanation"], markup=False, soft_wrap=True)

    def ang(x: float) -> str:
        return "—" if not math.isfinite(x) else f"{x:+.4f}"

    rows = [
        ["point code", info["code"]],
        ["captured", "yes" if info["captured"] else "no"],
    ]
    if info["translation"]:
        rows.append(["pure translation", info["translation"]])
    if info["ccw"]:
        rows.append(["counter-clockwise motion", f"{info['ccw']} at θ = {ang(info['ccw_angle'])} rad"])
        rows.append(["clockwise motion", f"{info['cw']} at θ = {ang(info['cw_angle'])} rad"])
    if info["orientation_bounds"]:
        lo, hi = info["orientation_bounds"]
        rows.append(["reachable orientations [φ, ψ]", f"[{ang(lo)}, {ang(hi)}] rad"])
    if info["escape"]:
        e = info["escape"]
        t = e["translation"]
        move = f"translate along ({t[0]:+.3f}, {t[1]:+.3f}) to infinity"
        if e["direction"].startswith("none"):
            rows.append(["escape", move])
        else:
            rows.append(["escape", f"rotate {e['direction']} to θ = {e['end_angle']:+.4f} rad, then {move}"])
    console.print(table(f"c = ({c[0]:.4g}, {c[1]:.4g}) in {scenario.name}", ["", "value"], rows))
    return 0
