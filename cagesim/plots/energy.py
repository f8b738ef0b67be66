"""Escape-energy pictures: the part at its start and at the saddle, the escape path, over the energy map."""

from __future__ import annotations

import math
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
    save,
)

__all__ = ["energy_figure"]


def _placed(local: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    x, y, t = (float(v) for v in pose)
    c, s = math.cos(t), math.sin(t)
    return np.c_[c * local[:, 0] - s * local[:, 1] + x, s * local[:, 0] + c * local[:, 1] + y]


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
    fig, ax = new_figure(size=6.0)
    local = np.asarray(vertices, float) - np.asarray(centroid, float)
    if energy_map is not None:
        m = energy_map
        val = np.array(m.upper, dtype=float) / (m.scale if m.scale > 0 else 1.0)
        shown = np.where(np.isfinite(val), val, np.nan)
        x0, y0, x1, y1 = m.bounds
        im = ax.imshow(shown, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis", alpha=0.85, interpolation="nearest")
        cb = fig.colorbar(im, ax=ax, shrink=0.8)
        cb.set_label("escape energy (upper bound) / g D")
        caged = np.where(m.caged, 1.0, np.nan)
        if np.any(m.caged):
            ax.imshow(caged, origin="lower", extent=(x0, x1, y0, y1), cmap="Reds", vmin=0, vmax=1.5, alpha=0.9, interpolation="nearest")
    draw_polygon(ax, np.asarray(vertices, float), alpha=0.9)
    if result.path is not None:
        p = np.asarray(result.path)
        ax.plot(p[:, 0], p[:, 1], "-", color=COLORS["robot_c"], linewidth=1.2, label="escape path (centroid)")
        for q in p[:: max(1, len(p) // 8)]:
            draw_polygon(ax, _placed(local, q), fill=False, alpha=0.25, edgecolor=COLORS["neutral"], linewidth=0.8)
    if result.saddle is not None:
        draw_polygon(ax, _placed(local, result.saddle), fill=False, edgecolor=COLORS["bad"], linewidth=1.6, label="saddle pose")
        ax.plot([result.saddle[0]], [result.saddle[1]], "x", color=COLORS["bad"])
    draw_discs(ax, robots, radius, labels=labels)
    if free is not None and energy_map is not None:
        ax.plot([robots[free][0]], [robots[free][1]], "o", markersize=11, markerfacecolor="none", markeredgecolor="white")
    field = np.asarray(result.field, float)
    g = float(np.hypot(*field))
    if g > 0:
        lo = np.min(np.vstack([np.asarray(vertices, float), robots]), axis=0)
        ax.annotate("", xy=(lo[0] + 0.25 * field[0] / g, lo[1] + 0.25 * field[1] / g), xytext=(lo[0], lo[1]), arrowprops={"arrowstyle": "->", "color": "black"})
    ax.legend(loc="upper right", fontsize=8)
    finish_axes(ax, title)
    return save(fig, path)
