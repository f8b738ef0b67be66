"""Fig. 7 of Erickson et al.: three polygons, their capture regions and the first-surface maps.

Run ``python scenarios/fig7.py [OUT_DIR]`` (default ``logs/``). Writes ``fig7.png`` (one
row per polygon: the capture region with X0 outlined, then the surfaces met first above
and below Π₀ — A*, B*, P*, Π, Π′) and prints, per polygon, the numbers the paper
quotes: edges, critical orientations, escape angles, and the region's area.

The polygons: the nine-gon of ``ninegon.toml``; a second, rounder nine-gon (built
here) whose region almost fills X0; and the eight-gon of ``escape_angle.toml``
whose robots are farther apart than its width, so escape angles exist and Π′ shows.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analytic import CaptureProblem, Polygon, capture_region, critical_orientations  # noqa: E402
from cagesim.plots.capture import draw_capture, draw_surfaces  # noqa: E402
from cagesim.plots.common import new_figure, save  # noqa: E402
from cagesim.scenario import Scenario  # noqa: E402

__all__ = ["problems", "main"]

HERE = Path(__file__).resolve().parent


def _round_ninegon() -> CaptureProblem:
    ang = np.radians([5, 45, 83, 125, 163, 203, 240, 283, 322])
    rad = np.array([1.0, 0.97, 1.0, 0.98, 1.02, 0.97, 1.0, 0.99, 1.01])
    P = Polygon.from_points(np.c_[rad * np.cos(ang), rad * np.sin(ang)])
    V = P.vertices
    a = 0.5 * (V[3] + V[4])
    b = 0.45 * V[7] + 0.55 * V[8]
    return CaptureProblem(P, a, b)


def problems() -> list[tuple[str, CaptureProblem]]:
    """The three (name, problem) pairs of the figure."""
    out = []
    for name in ("ninegon.toml", None, "escape_angle.toml"):
        if name is None:
            out.append(("round nine-gon", _round_ninegon()))
            continue
        scn = Scenario.load(HERE / name)
        a, b = scn.require_capture()
        out.append((scn.name, CaptureProblem(scn.polygon, a, b, scn.radius)))
    return out


def main(out_dir: str | Path = "logs", resolution: int = 256) -> Path:
    """Compute and draw the figure into ``out_dir``; returns the PNG path."""
    rows = problems()
    fig, axes = new_figure(3, 4.6, nrows=len(rows))
    print(f"{'polygon':<18} {'edges':>5} {'critical':>9} {'escape angles':>22} {'area X':>8} {'area X0':>8} {'s':>6}")
    for r, (name, pr) in enumerate(rows):
        t0 = time.perf_counter()
        crit = critical_orientations(pr)
        region = capture_region(pr, resolution)
        dt = time.perf_counter() - t0
        esc = ", ".join("none" if s is None else f"{s:+.3f}" for s in crit.escape_angles)
        print(f"{name:<18} {pr.polygon.n:>5} {crit.count:>9} {esc:>22} {region.area:>8.4f} {region.x0.area:>8.4f} {dt:>6.2f}")
        draw_capture(axes[3 * r], region, title=f"{name}: {pr.polygon.n} edges, {crit.count} critical orientations")
        draw_surfaces(axes[3 * r + 1], region, "ccw", title="first surface above Π₀ (counter-clockwise)")
        draw_surfaces(axes[3 * r + 2], region, "cw", title="first surface below Π₀ (clockwise)")
    path = save(fig, Path(out_dir) / "fig7.png")
    print(f"wrote {path}")
    return path


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "logs")
