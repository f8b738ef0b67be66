"""Escape energy under gravity: time to status ``bounded``, new code beside the old (main before this round).

Run: ``python benchmarks/bench_energy.py [--quick] [--no-baseline] [--outlines N]``
(``--quick``: tolerance 5 % and two outline problems; default: the gear and four outline
problems at 1 % of g·D, about two minutes with the old code on a loaded machine).

Gear: a 40-vertex outline ``r(φ) = 1 + 0.08 cos(10 φ)`` (non-convex), under gravity
``(0, −1)``, resting in the V of two point fingers under it (touching it within 10⁻³ D);
3 fingers adds one at its upper right, 4 fingers instead two at its sides just below the
equator (all side fingers 10⁻² D away; the top stays open, so the escape energy is finite).

Outlines: the shipped outlines of ``scenarios/cage`` (letters, L-bracket, tee, comb, spanner)
with their robots, the highest robot of a caged scenario removed (so the part can escape by
rising), under gravity ``(0, −1)``.

Timed: one :func:`analytic.escape_energy` call per problem (cold: nothing cached), wall-clock
and CPU (``time.process_time``). The old code (:data:`_baseline.BASELINE`) runs the same
problems in a subprocess of the same run (:func:`_baseline.run_baseline`). Printed beside it:
EBCA-2D's ≈ 180 s per problem (Mahler et al., RA-L 2016, C++, ~200,000 sampled poses; lower
bound only), the machine's load average and the numpy reference workload (``_reference.py``):
wall-clock figures on a shared 2-core box drift with the load; the CPU column less so.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if __name__ == "__main__":  # run as a script: this tree's packages; loaded by the baseline snippet: the old ones
    for _p in (ROOT / "benchmarks", ROOT):
        if str(_p) not in sys.path:
            sys.path.insert(0, str(_p))

from analytic import Polygon, escape_energy

EBCA_SECONDS = 180.0
#: The outline scenarios timed (``--outlines N`` takes the first N).
OUTLINES = ("l_bracket_caged", "tee_caged", "spanner_caged", "letter_c_caged", "comb_caged", "letter_g_open", "letter_g_caged")


def gear(n: int = 40) -> np.ndarray:
    phi = 2 * math.pi * np.arange(n) / n
    r = 1.0 + 0.08 * np.cos(10 * phi)
    return np.c_[r * np.cos(phi), r * np.sin(phi)]


def finger_at(V: np.ndarray, angle: float, gap: float) -> np.ndarray:
    """A point just outside the polygon's boundary in direction ``angle`` from the centroid."""
    import shapely

    P = shapely.Polygon(V)
    c = np.array(P.centroid.coords[0])
    d = np.array([math.cos(angle), math.sin(angle)])
    ray = shapely.LineString([c, c + 3.0 * d])
    hit = P.exterior.intersection(ray)
    pts = np.array([g.coords[0] for g in getattr(hit, "geoms", [hit])])
    far = pts[np.argmax(pts @ d)]
    return far + gap * d


def problems() -> list[tuple[str, np.ndarray, np.ndarray]]:
    V = gear()
    D = Polygon.from_points(V).diameter
    g = 1e-3 * D
    base = [finger_at(V, math.radians(a), g) for a in (-125.0, -55.0)]
    side = 0.01 * D
    return [
        ("2 fingers", V, np.array(base)),
        ("3 fingers", V, np.array(base + [finger_at(V, math.radians(20.0), side)])),
        ("4 fingers", V, np.array(base + [finger_at(V, math.radians(-5.0), side), finger_at(V, math.radians(185.0), side)])),
    ]


def outline_problems(names: tuple[str, ...]) -> list[tuple[str, np.ndarray, np.ndarray, float]]:
    """``(name, vertices, robots, radius)`` of the named ``scenarios/cage`` files (caged: highest robot removed)."""
    from cagesim.scenario import Scenario

    out = []
    for name in names:
        s = Scenario.load(ROOT / "scenarios" / "cage" / f"{name}.toml")
        V = np.asarray(s.polygon.vertices, dtype=float)
        R = np.asarray(s.robots, dtype=float)
        if "caged" in name:
            R = np.delete(R, int(np.argmax(R[:, 1])), axis=0)
        out.append((name, V, R, float(s.radius)))
    return out


def run(cases: list[tuple[str, Any, Any, float]], tol: float) -> list[dict[str, Any]]:
    """Time one cold ``escape_energy`` per case; the figures as plain numbers (also what the baseline prints)."""
    rows = []
    for name, V, F, r in cases:
        t0, c0 = time.perf_counter(), time.process_time()
        res = escape_energy(V, F, r, field=(0.0, -1.0), tolerance=tol)
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        rows.append(
            {
                "name": name,
                "status": res.status.value,
                "lower": res.lower,
                "upper": res.upper,
                "gap": res.relative_gap,
                "slices": res.slices,
                "evals": res.evaluations,
                "seconds": dt,
                "cpu": dc,
            }
        )
    return rows


_SNIPPET = """
import importlib.util, json
spec = importlib.util.spec_from_file_location("bench_energy_new", {path!r})
b = importlib.util.module_from_spec(spec)
spec.loader.exec_module(b)
out = {{}}
out["gear"] = b.run([(n, V, F, 0.0) for n, V, F in b.problems()], {tol})
out["outlines"] = b.run(b.outline_problems({names!r}), {otol}) if {names!r} else []
print(json.dumps(out))
"""


def _fmt(v: float, w: int = 9) -> str:
    return f"{v:{w}.5f}" if math.isfinite(v) else f"{'inf':>{w}}"


def _gap(v: float) -> str:
    return f"{v:7.2%}" if math.isfinite(v) else f"{'-':>7}"


def table(title: str, new: list[dict[str, Any]], old: list[dict[str, Any]] | None) -> None:
    print(title)
    head = f"{'problem':<16} {'status':<8} {'lower':>9} {'upper':>9} {'gap/gD':>7} {'slices':>6} {'evals':>5} {'s':>6} {'cpu s':>6}"
    if old is not None:
        head += f" | {'old lower':>9} {'old upper':>9} {'slices':>6} {'s':>6} {'cpu s':>6} {'cpu ×':>5}"
    print(head + "   EBCA-2D")
    for k, r in enumerate(new):
        line = (
            f"{r['name']:<16} {r['status']:<8} {_fmt(r['lower'])} {_fmt(r['upper'])} "
            f"{_gap(r['gap'])} {r['slices']:6d} {r['evals']:5d} {r['seconds']:6.2f} {r['cpu']:6.2f}"
        )
        if old is not None:
            o = old[k]
            speed = o["cpu"] / r["cpu"] if r["cpu"] > 0 else math.inf
            line += f" | {_fmt(o['lower'])} {_fmt(o['upper'])} {o['slices']:6d} {o['seconds']:6.2f} {o['cpu']:6.2f} {speed:5.1f}"
            # both bound the same value: the intervals must meet
            if max(r["lower"], o["lower"]) > min(r["upper"], o["upper"]) + 1e-9:
                line += "  DISJOINT"
        print(line + f"   ≈ {EBCA_SECONDS:.0f} s")
    if old is not None and new:
        med_new = statistics.median(r["cpu"] for r in new)
        med_old = statistics.median(o["cpu"] for o in old)
        print(f"{'median cpu s':<16} new {med_new:.2f}, old {med_old:.2f}")
    sys.stdout.flush()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tolerance 5 %% and two outline problems")
    ap.add_argument("--no-baseline", action="store_true", help="skip the old code")
    ap.add_argument("--outlines", type=int, default=None, help="number of outline problems (default 4, quick 2)")
    args = ap.parse_args()
    from _reference import print_reference

    tol = 0.05 if args.quick else 0.01
    otol = 0.05 if args.quick else 0.01
    k = args.outlines if args.outlines is not None else (2 if args.quick else 4)
    names = OUTLINES[:k]
    print(f"escape_energy under gravity (0, -1); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print_reference()
    new_gear = run([(n, V, F, 0.0) for n, V, F in problems()], tol)
    new_out = run(outline_problems(names), otol) if names else []
    old: dict[str, Any] | None = None
    if not args.no_baseline:
        from _baseline import BASELINE, run_baseline

        old = run_baseline(BASELINE, _SNIPPET.format(path=str(Path(__file__).resolve()), tol=tol, names=tuple(names), otol=otol))
        print(f"old code: {BASELINE} (in a subprocess of this run); load average now {os.getloadavg()[0]:.1f}")
    table(f"40-vertex gear, tolerance {tol:.0%} of g·D (goal: ≤ 1 s per problem at 1 %)", new_gear, old["gear"] if old else None)
    if names:
        table(f"outlines of scenarios/cage, tolerance {otol:.0%} of g·D", new_out, old["outlines"] if old else None)
    print(json.dumps({"load": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
