"""Pictures of general cage verdicts (``cagesim cage``): escape paths with fading poses,
captured free cells over a few orientation slices, and cage regions."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from cagesim.plots.common import COLORS, draw_discs, draw_polygon, draw_shapely, finish_axes, new_figure, placed, robot_handle, save, wrap

__all__ = ["plot_verdict", "plot_cage_region"]



def _names(robots: np.ndarray, labels: Sequence[str] | None) -> list[str]:
    """The robots' names: ``labels`` when given, else ``r1, r2, ...``."""
    return list(labels) if labels is not None else [f"r{i + 1}" for i in range(len(robots))]


def _view(points: Sequence[np.ndarray], radius: float) -> tuple[float, float, float, float]:
    """Bounds around every point (parts, path, robots) with room for the discs and their labels."""
    xy = np.concatenate([np.asarray(p, dtype=float).reshape(-1, 2) for p in points if len(p)])
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    m = radius + 0.08 * float(np.max(hi - lo))
    return (lo[0] - m, lo[1] - m, hi[0] + m, hi[1] + m)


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
    labels: Sequence[str] | None = None,
) -> Path:
    """Draw the part, robots and either the escape path (poses fading in) or the captured cells.

    For ``captured`` the proof's free cells (centroid positions) are drawn for up to
    ``slices`` reached orientation slices, one panel each, the part drawn at the slice's mid-angle.
    ``labels``: the robots' names (the scenario's ``a, b, c, others.K``).
    """
    local = np.asarray(vertices, float) - np.asarray(centroid, float)
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    names = _names(robots, labels)
    status = str(verdict.status)
    start = placed(local, (*centroid, 0.0))
    obstacle_handles = [Patch(facecolor="#555555", edgecolor="black", label="obstacles")] if len(obstacles) else []
    if status == "captured" and verdict.proof is not None:
        reached = np.flatnonzero(verdict.proof.reached())
        pick = reached[np.linspace(0, len(reached) - 1, min(slices, len(reached))).round().astype(int)]
        fig, axes = new_figure(ncols=len(pick), size=4.0)
        axes = np.atleast_1d(axes)
        for ax, i in zip(axes, pick):
            a, b = float(verdict.proof.thetas[i]), float(verdict.proof.thetas[i + 1])
            draw_polygon(ax, start, fill=True, alpha=0.35)
            cell = verdict.proof.cells[i]
            draw_shapely(ax, cell, facecolor=COLORS["good"], edgecolor="black", alpha=0.6, linewidth=0.6)
            rp = cell.representative_point()
            mid = placed(local, (rp.x, rp.y, 0.5 * (a + b)))
            draw_polygon(ax, mid, fill=False, linestyle="--")
            for o in obstacles:
                draw_polygon(ax, o, facecolor="#555555", edgecolor="black")
            draw_discs(ax, robots, radius, labels=names)
            finish_axes(ax, f"θ ∈ [{a:.3f}, {b:.3f}]", _view([start, mid, robots, *obstacles], radius))
            ax.set_xlabel("x")
            ax.set_ylabel("y")
        cell_handles: list[Any] = [
            Patch(facecolor=COLORS["good"], edgecolor="black", alpha=0.6, label="free cell of the centroid (the part cannot leave it)"),
            Patch(facecolor=COLORS["polygon_fill"], edgecolor=COLORS["polygon"], alpha=0.35, label="part at its start pose"),
            Line2D([], [], color=COLORS["polygon"], linestyle="--", label="part in the cell, at the slice's mid-angle"),
            robot_handle(radius, names),
            *obstacle_handles,
        ]
        width = fig.get_size_inches()[0]
        fig.legend(handles=cell_handles, loc="lower center", ncol=min(3, len(cell_handles)) if width > 8 else 1, fontsize=8, framealpha=0.9)
        fig.suptitle(wrap(f"{name}: captured — proof cells in {len(reached)} of {len(verdict.proof.cells)} orientation slices θ",
                          width, 11), fontsize=11)
        fig.tight_layout(rect=(0, 0.2 if width > 8 else 0.3, 1, 1))
        return save(fig, path, layout=False)
    fig, ax = new_figure(size=6.0)
    for o in obstacles:
        draw_polygon(ax, o, facecolor="#555555", edgecolor="black")
    handles: list[Any] = []
    points: list[np.ndarray] = [start, robots, *obstacles]
    if status == "escapes" and verdict.path is not None:
        poses = np.asarray(verdict.path)
        k = min(16, len(poses))
        idx = np.linspace(0, len(poses) - 1, k).round().astype(int)
        for j, i in enumerate(idx):
            outline = placed(local, poses[i])
            points.append(outline)
            draw_polygon(ax, outline, fill=True, alpha=0.08 + 0.5 * j / max(1, k - 1))
        (line,) = ax.plot(poses[:, 0], poses[:, 1], "-", color=COLORS["bad"], linewidth=1.2, label="centroid path")
        handles += [
            line,
            Patch(facecolor=COLORS["polygon_fill"], edgecolor=COLORS["polygon"], alpha=0.45, label=f"part along the path ({k} of {len(poses)} poses, darker later)"),
        ]
        title = f"{name}: escapes ({len(poses)} poses, turning {poses[-1, 2] - poses[0, 2]:+.2f} rad)"
    else:
        draw_polygon(ax, start)
        title = f"{name}: {status}"
    draw_polygon(ax, start, fill=False, linewidth=2.0)
    handles.append(Line2D([], [], color=COLORS["polygon"], linewidth=2.0, label="part at its start pose"))
    draw_discs(ax, robots, radius, labels=names)
    handles += [robot_handle(radius, names), *obstacle_handles]
    finish_axes(ax, wrap(title, 6.0, 10), _view(points, radius))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=8, ncol=2, framealpha=0.9)
    fig.set_size_inches(6.0, 7.0)
    return save(fig, path)


def plot_cage_region(
    path: str | Path,
    vertices: np.ndarray,
    robots: np.ndarray,
    radius: float,
    region: Any,
    *,
    name: str = "",
    labels: Sequence[str] | None = None,
    free: str = "one more robot",
) -> Path:
    """Draw a :class:`analytic.CageRegion`: placements of one more robot (``free``) that cage
    (green), that let the part escape (pink), undecided (grey), impossible (white: the robot
    would overlap the part); the part and the fixed robots (``labels``)."""
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    names = _names(robots, labels)
    fig, ax = new_figure(size=6.0)
    xmin, ymin, xmax, ymax = region.bounds
    img = np.zeros((*region.mask.shape, 4))
    caged, undecided, escapes = (0.18, 0.49, 0.2, 0.8), (0.6, 0.6, 0.6, 0.8), (0.78, 0.16, 0.16, 0.15)
    img[region.mask] = caged
    img[region.undecided] = undecided
    img[region.escapes] = escapes
    ax.imshow(img, origin="lower", extent=(xmin, xmax, ymin, ymax), interpolation="nearest")
    draw_polygon(ax, vertices)
    draw_discs(ax, robots, radius, labels=names)
    n = region.mask.size
    title = (f"{name}: where {free} cages the part — {int(region.mask.sum())} of {n} placements "
             f"({region.resolution} × {region.resolution} grid)")
    finish_axes(ax, wrap(title, 6.0, 10), region.bounds)
    ax.set_xlabel(f"x (position of {free})")
    ax.set_ylabel("y")
    handles = [
        Patch(facecolor=caged, edgecolor="black", label=f"cages the part ({int(region.mask.sum())})"),
        Patch(facecolor=escapes, edgecolor="black", label=f"the part escapes ({int(region.escapes.sum())})"),
        Patch(facecolor=undecided, edgecolor="black", label=f"undecided ({int(region.undecided.sum())})"),
        Patch(facecolor="white", edgecolor="black", label=f"impossible: overlaps the part ({int(region.invalid.sum())})"),
        Patch(facecolor=COLORS["polygon_fill"], edgecolor=COLORS["polygon"], label="part"),
        robot_handle(radius, names, what="fixed robots"),
    ]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=8, ncol=2, framealpha=0.9)
    fig.set_size_inches(6.0, 7.4)
    return save(fig, path)
