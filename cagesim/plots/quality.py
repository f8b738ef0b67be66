"""Cage-quality pictures: the widest escape path and its bottleneck pose (the narrow passage)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cagesim.plots.common import COLORS, draw_discs, draw_polygon, finish_axes, new_figure, placed, robot_handle, save, wrap

__all__ = ["quality_figure"]



def quality_figure(
    vertices: np.ndarray,
    centroid: np.ndarray,
    robots: np.ndarray,
    radius: float,
    quality: Any,
    path: str | Path,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
) -> Path:
    """Draw the scene, the widest escape path (centroid trace, ghost poses) and its bottleneck pose.

    ``quality`` is an :class:`analytic.CageQuality`. The robots are drawn at their radius and,
    dashed, grown by the escape clearance's lower bound: the path clears those. A caged or
    undecided placement is drawn without a path, and the title says why.
    """
    fig, ax = new_figure(size=6.0)
    V = np.asarray(vertices, float)
    local = V - np.asarray(centroid, float)
    from matplotlib.patches import Circle

    ec = quality.clearance
    draw_polygon(ax, V, alpha=0.9)
    if ec.path is not None:
        p = np.asarray(ec.path)
        ax.plot(p[:, 0], p[:, 1], "-", color=COLORS["robot_c"], linewidth=1.2, label="widest escape path (centroid)")
        for q in p[:: max(1, len(p) // 8)]:
            draw_polygon(ax, placed(local, q), fill=False, alpha=0.25, edgecolor=COLORS["neutral"], linewidth=0.8)
    if ec.bottleneck is not None:
        b = np.asarray(ec.bottleneck)
        blocker = str(ec.blocker)
        if labels is not None and blocker.startswith("robot ") and blocker[6:].isdigit() and int(blocker[6:]) < len(labels):
            blocker = f"robot {labels[int(blocker[6:])]}"
        draw_polygon(ax, placed(local, b), fill=False, edgecolor=COLORS["bad"], linewidth=1.6, label=f"bottleneck pose (next to {blocker})")
        ax.plot([b[0]], [b[1]], "x", color=COLORS["bad"])
    if ec.path is not None and math.isfinite(ec.lower) and ec.lower > 0:
        for c in np.asarray(robots, float):
            ax.add_patch(Circle((float(c[0]), float(c[1])), radius + ec.lower, fill=False, linestyle="--", edgecolor=COLORS["robot"], linewidth=0.8))
        ax.plot([], [], "--", color=COLORS["robot"], linewidth=0.8, label=f"robots grown by the clearance {ec.lower:.3g}")
    draw_discs(ax, robots, radius, labels=labels)
    handles = [*ax.get_legend_handles_labels()[0], robot_handle(radius, labels)]
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    ax.set_xlabel("x (scenario units)")
    ax.set_ylabel("y (scenario units)")
    finish_axes(ax, wrap(title, 6.0, 10) if title else None, _view(V, ec.path, robots, radius + max(0.0, ec.lower if math.isfinite(ec.lower) else 0.0)))
    return save(fig, path)


def _view(V: np.ndarray, path: Any, robots: Any, reach: float) -> tuple[float, float, float, float]:
    """Bounds around the part, the path and the robots, with room for the (grown) discs and their labels."""
    pts = [np.asarray(V, float).reshape(-1, 2), np.asarray(robots, float).reshape(-1, 2)]
    if path is not None:
        pts.append(np.asarray(path, float)[:, :2])
    xy = np.concatenate(pts)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    side = float(np.max(hi - lo)) + 2.0 * reach + 0.5 * float(np.max(hi - lo))   # square, room for labels and the legend
    mid = 0.5 * (lo + hi)
    return (float(mid[0] - side / 2), float(mid[1] - side / 2), float(mid[0] + side / 2), float(mid[1] + side / 2))
