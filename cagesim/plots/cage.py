"""Pictures of general cage verdicts (``cagesim cage``): escape paths with fading poses,
captured free cells over a few orientation slices, and cage regions."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from cagesim.plots.common import COLORS, draw_discs, draw_polygon, draw_shapely, finish_axes, new_figure, save

__all__ = ["plot_verdict", "plot_cage_region"]


def _placed(local: np.ndarray, pose: Sequence[float]) -> np.ndarray:
    x, y, t = (float(v) for v in pose)
    c, s = math.cos(t), math.sin(t)
    return np.c_[c * local[:, 0] - s * local[:, 1] + x, s * local[:, 0] + c * local[:, 1] + y]


def plot_verdict(
    path: str | Path,
    vertices: np.ndarray,
    centroid: np.ndarray,
    robots: np.ndarray,
    radius: float,
    verdict: Any,
    *,
    name: str = "",
    obstacles: Sequence[np.ndarray] = (),
    slices: int = 4,
) -> Path:
    """Draw the part, robots and either the escape path (poses fading in) or the captured cells.

    For ``captured`` the proof's free cells (centroid positions) are drawn for up to
    ``slices`` reached orientation slices, one panel each, the part drawn at the slice's mid-angle.
    """
    local = np.asarray(vertices, float) - np.asarray(centroid, float)
    status = str(verdict.status)
    if status == "captured" and verdict.proof is not None:
        reached = np.flatnonzero(verdict.proof.reached())
        pick = reached[np.linspace(0, len(reached) - 1, min(slices, len(reached))).round().astype(int)]
        fig, axes = new_figure(ncols=len(pick), size=4.0)
        axes = np.atleast_1d(axes)
        for ax, i in zip(axes, pick):
            a, b = float(verdict.proof.thetas[i]), float(verdict.proof.thetas[i + 1])
            draw_polygon(ax, _placed(local, (*centroid, 0.0)), fill=True, alpha=0.35)
            cell = verdict.proof.cells[i]
            draw_shapely(ax, cell, facecolor=COLORS["good"], edgecolor="black", alpha=0.6, linewidth=0.6)
            rp = cell.representative_point()
            draw_polygon(ax, _placed(local, (rp.x, rp.y, 0.5 * (a + b))), fill=False, linestyle="--")
            for o in obstacles:
                draw_polygon(ax, o, facecolor="#555555", edgecolor="black")
            draw_discs(ax, robots, radius)
            finish_axes(ax, f"θ ∈ [{a:.3f}, {b:.3f}]: free centroid cells")
        fig.suptitle(f"{name}: captured — proof cells in {len(reached)} of {len(verdict.proof.cells)} slices", fontsize=11)
        return save(fig, path)
    fig, ax = new_figure(size=6.0)
    for o in obstacles:
        draw_polygon(ax, o, facecolor="#555555", edgecolor="black")
    if status == "escapes" and verdict.path is not None:
        poses = np.asarray(verdict.path)
        k = min(16, len(poses))
        idx = np.linspace(0, len(poses) - 1, k).round().astype(int)
        for j, i in enumerate(idx):
            draw_polygon(ax, _placed(local, poses[i]), fill=True, alpha=0.08 + 0.5 * j / max(1, k - 1))
        ax.plot(poses[:, 0], poses[:, 1], "-", color=COLORS["bad"], linewidth=1.2, label="centroid path")
        ax.legend(loc="upper right", fontsize=8)
        title = f"{name}: escapes ({len(poses)} poses, turning {poses[-1, 2] - poses[0, 2]:+.2f} rad)"
    else:
        draw_polygon(ax, _placed(local, (*centroid, 0.0)))
        title = f"{name}: {status}"
    draw_polygon(ax, _placed(local, (*centroid, 0.0)), fill=False, linewidth=2.0)
    draw_discs(ax, robots, radius)
    finish_axes(ax, title)
    return save(fig, path)


def plot_cage_region(path: str | Path, vertices: np.ndarray, robots: np.ndarray, radius: float, region: Any, *, name: str = "") -> Path:
    """Draw a :class:`analytic.CageRegion`: caging placements green, undecided grey, the part and fixed robots."""
    fig, ax = new_figure(size=6.0)
    xmin, ymin, xmax, ymax = region.bounds
    img = np.zeros((*region.mask.shape, 4))
    img[region.mask] = (0.18, 0.49, 0.2, 0.8)
    img[region.undecided] = (0.6, 0.6, 0.6, 0.8)
    img[region.escapes] = (0.78, 0.16, 0.16, 0.15)
    ax.imshow(img, origin="lower", extent=(xmin, xmax, ymin, ymax), interpolation="nearest")
    draw_polygon(ax, vertices)
    draw_discs(ax, robots, radius)
    finish_axes(
        ax,
        f"{name}: placements of one more robot that cage (green; grey undecided) — {int(region.mask.sum())} of {region.mask.size} pixels",
        region.bounds,
    )
    return save(fig, path)
