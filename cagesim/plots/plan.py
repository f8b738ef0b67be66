"""Placement-synthesis pictures: the best placements of ``cagesim plan``, each with its certified quality.

* ``margin``: the robots and, dashed, the discs of radius ``m`` around their centres: every robot
  may stand anywhere in its dashed disc (all at once) and the part stays caged;
* ``clearance``: the widest escape path (centroid trace, ghost poses) and its bottleneck pose;
* ``energy``: the cheapest escape path found and its saddle pose;
* a placement that does not cage under ``margin``: its certified escape path.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from cagesim.plots.common import COLORS, draw_discs, draw_polygon, finish_axes, new_figure, placed, robot_handle, save, wrap

__all__ = ["plan_figure", "robot_names"]


def robot_names(k: int) -> list[str]:
    """Scenario names of ``k`` robots: a, b, c, others.0, others.1, ..."""
    return ["a", "b", "c", *(f"others.{j}" for j in range(max(0, k - 3)))][:k]



def _path(ax: Any, local: np.ndarray, path: np.ndarray | None, mark: np.ndarray | None, label: str, mark_label: str) -> np.ndarray:
    """Draw an escape path (centroid trace, ghost poses) and a marked pose; returns the (m, 2) points drawn (for the view)."""
    drawn = [np.zeros((0, 2))]
    if path is not None:
        p = np.asarray(path)
        ax.plot(p[:, 0], p[:, 1], "-", color=COLORS["robot_c"], linewidth=1.1, label=label)
        drawn.append(p[:, :2])
        for q in p[:: max(1, len(p) // 6)]:
            ghost = placed(local, q)
            draw_polygon(ax, ghost, fill=False, alpha=0.25, edgecolor=COLORS["neutral"], linewidth=0.7)
            drawn.append(np.asarray(ghost, float).reshape(-1, 2))
    if mark is not None:
        pose = placed(local, mark)
        draw_polygon(ax, pose, fill=False, edgecolor=COLORS["bad"], linewidth=1.4, label=mark_label)
        drawn.append(np.asarray(pose, float).reshape(-1, 2))
    return np.concatenate(drawn)


def _view(V: np.ndarray, robots: Any, reach: float, drawn: np.ndarray | None = None) -> tuple[float, float, float, float]:
    """A square view around the part, the robots and what else was ``drawn`` ((m, 2) points), with room
    for the discs, their labels and the legend."""
    extra = [np.asarray(drawn, float).reshape(-1, 2)] if drawn is not None else []
    xy = np.concatenate([np.asarray(V, float).reshape(-1, 2), np.asarray(robots, float).reshape(-1, 2), *extra])
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    side = 1.6 * float(np.max(hi - lo)) + 2.0 * reach
    mid = 0.5 * (lo + hi)
    return (float(mid[0] - side / 2), float(mid[1] - side / 2), float(mid[0] + side / 2), float(mid[1] + side / 2))


def plan_figure(vertices: np.ndarray, centroid: np.ndarray, plan: Any, path: str | Path, *, count: int = 4, title: str | None = None) -> Path:
    """Draw the best ``count`` placements of an :class:`analytic.cage.plan.CagePlan`, one panel each."""
    from matplotlib.patches import Circle

    items = list(plan.placements[:count])
    n = max(1, len(items))
    fig, axes = new_figure(ncols=n, size=4.2)
    axes = np.atleast_1d(axes).ravel()
    V = np.asarray(vertices, float)
    local = V - np.asarray(centroid, float)
    D, r = float(plan.D), float(plan.radius)
    for rank, (ax, pc) in enumerate(zip(axes, items), 1):
        draw_polygon(ax, V, alpha=0.9)
        drawn: np.ndarray | None = None
        if plan.measure == "margin" and pc.status.value == "captured":
            for c in pc.robots:
                ax.add_patch(Circle((float(c[0]), float(c[1])), max(pc.lower, 1e-12), fill=False, linestyle="--", edgecolor=COLORS["robot"], linewidth=0.9))
            ax.plot([], [], "--", color=COLORS["robot"], label=f"each robot anywhere within {pc.lower:.3g} ({pc.lower / D:.2%} D)")
            sub = f"caged, margin {pc.lower / D:.2%} D (all at once)"
        elif plan.measure == "margin":
            esc = pc.escape_path if pc.escape_path is not None else (pc.verdict.path if pc.verdict is not None else None)
            drawn = _path(ax, local, esc, None, "escape path", "")
            sub = f"{pc.status.value}: not a cage"
        elif plan.measure == "clearance":
            ec = pc.clearance
            drawn = _path(ax, local, ec.path, ec.bottleneck, "widest escape path", f"bottleneck (next to {ec.blocker})")
            if ec.status.value == "caged":
                sub = "caged"
            else:
                lo = f"{ec.lower / D:.2%}" if math.isfinite(ec.lower) else "-"
                sub = f"clearance in [{lo}, {ec.upper / D:.2%}] D"
        else:
            e = pc.energy
            drawn = _path(ax, local, e.path, e.saddle, "cheapest escape path", "saddle pose")
            sub = "caged (infinite energy)" if e.status.value == "infinite" else f"energy ≥ {e.lower / e.scale:.3g} g·D"
        names = robot_names(len(pc.robots))
        draw_discs(ax, pc.robots, r, labels=names)
        ax.legend(handles=[*ax.get_legend_handles_labels()[0], robot_handle(r, names)], loc="upper right", fontsize=7)
        ax.set_xlabel("x (scenario units)")
        ax.set_ylabel("y (scenario units)")
        finish_axes(ax, wrap(f"#{rank}: {sub}", 4.0, 10), _view(V, pc.robots, r + (max(pc.lower, 0.0) if plan.measure == "margin" else 0.0), drawn))
    if title:
        fig.suptitle(title, fontsize=11)
    return save(fig, path)
