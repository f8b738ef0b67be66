"""Escape-energy pictures: the part at its start and at the saddle, the escape path, over the energy map."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cagesim.plots.common import (
    COLORS,
    draw_discs,
    draw_polygon,
    finish_axes,
    new_figure,
    placed,
    robot_handle,
    save,
    wrap,
)

__all__ = ["energy_figure"]



def energy_figure(
    vertices: np.ndarray,
    centroid: np.ndarray,
    robots: np.ndarray,
    radius: float,
    result: Any,
    path: str | Path,
    *,
    energy_map: Any = None,
    free: int | None = None,
    labels: Sequence[str] | None = None,
    title: str | None = None,
) -> Path:
    """Draw the scene with the start and saddle poses and the escape path (centroid trace).

    With ``energy_map`` (an :class:`analytic.EnergyMap`) the map's upper bound is shown under
    the scene, in units of ``g D``, caged placements hatched dark; ``free`` marks the robot it moves.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, ax = new_figure(size=6.0)
    local = np.asarray(vertices, float) - np.asarray(centroid, float)
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    handles: list[Any] = [Patch(facecolor=COLORS["polygon_fill"], edgecolor=COLORS["polygon"], label="part at its start pose")]
    if energy_map is not None:
        m = energy_map
        val = np.array(m.upper, dtype=float) / (m.scale if m.scale > 0 else 1.0)
        shown = np.where(np.isfinite(val), val, np.nan)
        x0, y0, x1, y1 = m.bounds
        im = ax.imshow(shown, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis", alpha=0.85, interpolation="nearest")
        cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        cb.set_label("escape energy (upper bound) / g D")
        who = labels[free] if labels is not None and free is not None and free < len(labels) else "the free robot"
        if np.any(m.caged):
            ax.imshow(np.where(m.caged, 1.0, np.nan), origin="lower", extent=(x0, x1, y0, y1), cmap="Reds", vmin=0, vmax=1.5,
                      alpha=0.9, interpolation="nearest")
            handles.append(Patch(facecolor="#c62828", alpha=0.9, label=f"{who} here: caged at every energy ({int(m.caged.sum())})"))
        if np.any(m.invalid):
            ax.imshow(np.where(m.invalid, 1.0, np.nan), origin="lower", extent=(x0, x1, y0, y1), cmap="Greys", vmin=0, vmax=4,
                      alpha=0.9, interpolation="nearest")
            handles.append(Patch(facecolor="#d9d9d9", edgecolor="black", label=f"{who} here would overlap the part ({int(m.invalid.sum())})"))
        open_gap = ~np.isfinite(val) & ~m.caged & ~m.invalid
        if np.any(open_gap):
            handles.append(Patch(facecolor="white", edgecolor="black", label=f"white: no finite upper bound found ({int(open_gap.sum())})"))
        ax.set_xlabel(f"x (map: position of {who})")
    else:
        ax.set_xlabel("x")
    ax.set_ylabel("y")
    draw_polygon(ax, np.asarray(vertices, float), alpha=0.9)
    if result.path is not None:
        p = np.asarray(result.path)
        (line,) = ax.plot(p[:, 0], p[:, 1], "-", color=COLORS["robot_c"], linewidth=1.2)
        line.set_label("escape path of the centroid, as the verifier found it\n(not shortened: a loop is a detour the escape does not need)")
        handles.append(line)
        for q in p[:: max(1, len(p) // 8)]:
            draw_polygon(ax, placed(local, q), fill=False, alpha=0.25, edgecolor=COLORS["neutral"], linewidth=0.8)
        handles.append(Line2D([], [], color=COLORS["neutral"], alpha=0.5, linewidth=0.8, label="part along the path"))
    if result.saddle is not None:
        draw_polygon(ax, placed(local, result.saddle), fill=False, edgecolor=COLORS["bad"], linewidth=1.6)
        ax.plot([result.saddle[0]], [result.saddle[1]], "x", color=COLORS["bad"])
        handles.append(Line2D([], [], color=COLORS["bad"], linewidth=1.6, marker="x", label="saddle pose (highest point of the path)"))
    draw_discs(ax, robots, radius, labels=labels)
    if len(robots):
        handles.append(robot_handle(radius, list(labels)[: len(robots)] if labels is not None else None))
    if free is not None and energy_map is not None:
        ax.plot([robots[free][0]], [robots[free][1]], "o", markersize=11, markerfacecolor="none", markeredgecolor="white")
        handles.append(Line2D([], [], marker="o", linestyle="none", markersize=9, markerfacecolor="none", markeredgecolor="black",
                              label="the robot the map moves (ringed)"))
    field = np.asarray(result.field, float)
    g = float(np.hypot(*field))
    if g > 0:  # in a corner of the axes (axes fractions): always in view, whatever the scale
        u = field / g
        tail = np.array([0.1, 0.9]) - 0.07 * u
        ax.annotate("", xy=tuple(tail + 0.12 * u), xytext=tuple(tail), xycoords="axes fraction",
                    arrowprops={"arrowstyle": "-|>", "color": "black", "linewidth": 1.4})
        ax.text(tail[0] + 0.06 * u[0] + 0.04, tail[1] + 0.06 * u[1], f"field g = ({field[0]:.3g}, {field[1]:.3g})", transform=ax.transAxes,
                fontsize=8, va="center", ha="left", bbox={"facecolor": "white", "alpha": 0.7, "edgecolor": "none", "pad": 1})
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=7.5, ncol=1, framealpha=0.9)
    finish_axes(ax, wrap(title, 6.0, 10) if title else None)
    fig.set_size_inches(7.0 if energy_map is not None else 6.0, 8.6 if result.path is not None else 8.0)
    return save(fig, path)
