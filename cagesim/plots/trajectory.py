"""Pictures of one logged trial: the polygon's poses as fading outlines, or an animated GIF."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .common import COLORS, draw_discs, draw_polygon, finish_axes, new_figure, save

__all__ = ["placed_outlines", "plot_trajectory", "animate_trajectory"]


def placed_outlines(vertices: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(m, n, 2) float: the polygon at each pose.

    Parameters
    ----------
    vertices : (n, 2) float
        Vertices at the initial configuration (centroid, θ = 0).
    poses : (m, 3) float
        ``x, y, θ`` of the centroid.
    """
    V = np.asarray(vertices, dtype=float)
    area2 = np.roll(V, -1, axis=0)
    cross = V[:, 0] * area2[:, 1] - area2[:, 0] * V[:, 1]
    centroid = ((V + area2) * cross[:, None]).sum(axis=0) / (3.0 * cross.sum())
    local = V - centroid
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    x = local[None, :, 0] * c[:, None] - local[None, :, 1] * s[:, None] + poses[:, None, 0]
    y = local[None, :, 0] * s[:, None] + local[None, :, 1] * c[:, None] + poses[:, None, 1]
    return np.stack([x, y], axis=2)


def _bounds(vertices: np.ndarray, outlines: np.ndarray, robots: np.ndarray, radius: float) -> tuple[float, float, float, float]:
    pts = [vertices, outlines.reshape(-1, 2)]
    if len(robots):
        pts.append(robots - radius)
        pts.append(robots + radius)
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    return (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad)


def plot_trajectory(
    path: str | Path,
    vertices: np.ndarray,
    robots: np.ndarray,
    radius: float,
    poses: np.ndarray,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    max_outlines: int = 40,
) -> Path:
    """PNG of a trial: the initial polygon, up to ``max_outlines`` later poses fading in, the final pose.

    Parameters
    ----------
    path : output PNG
    vertices : (n, 2) float, initial configuration
    robots : (k, 2) float
    radius : float
    poses : (m, 3) float, ``x, y, θ``
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    fig, ax = new_figure(1, 6.0)
    outlines = placed_outlines(vertices, poses) if len(poses) else np.zeros((0, len(vertices), 2))
    draw_polygon(ax, vertices, fill=True, alpha=0.35)
    if len(outlines):
        idx = np.unique(np.linspace(0, len(outlines) - 1, min(max_outlines, len(outlines))).round().astype(int))
        for j, i in enumerate(idx):
            alpha = 0.1 + 0.6 * (j + 1) / len(idx)
            draw_polygon(ax, outlines[i], fill=False, alpha=alpha, edgecolor=COLORS["polygon"], linewidth=0.8)
        ax.plot(poses[:, 0], poses[:, 1], "-", color=COLORS["robot_c"], linewidth=0.8, alpha=0.8, label="centroid")
        draw_polygon(ax, outlines[-1], fill=True, alpha=0.8, edgecolor="black", linewidth=1.4)
    draw_discs(ax, robots, radius, labels=labels)
    finish_axes(ax, title, _bounds(np.asarray(vertices), outlines, robots, radius))
    return save(fig, path)


def animate_trajectory(
    path: str | Path,
    vertices: np.ndarray,
    robots: np.ndarray,
    radius: float,
    poses: np.ndarray,
    times: np.ndarray | None = None,
    *,
    labels: Sequence[str] | None = None,
    title: str | None = None,
    frames: int = 60,
    fps: int = 15,
) -> Path:
    """Animated GIF (pillow) of the trial, ``frames`` frames evenly spaced over the logged poses."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Polygon as PolygonPatch

    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    if len(poses) == 0:
        poses = np.array([[*np.asarray(vertices).mean(axis=0), 0.0]])
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    outlines = placed_outlines(vertices, poses)
    idx = np.unique(np.linspace(0, len(outlines) - 1, min(frames, len(outlines))).round().astype(int))
    fig, ax = new_figure(1, 4.5)
    draw_polygon(ax, vertices, fill=False, alpha=0.3, linestyle="--")
    draw_discs(ax, robots, radius, labels=labels)
    patch = PolygonPatch(outlines[idx[0]], closed=True, facecolor=COLORS["polygon_fill"], edgecolor="black")
    ax.add_patch(patch)
    (trail,) = ax.plot([], [], "-", color=COLORS["robot_c"], linewidth=0.8)
    finish_axes(ax, title, _bounds(np.asarray(vertices), outlines, robots, radius))
    stamp = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)

    def frame(k: int) -> tuple:
        i = idx[k]
        patch.set_xy(outlines[i])
        trail.set_data(poses[: i + 1, 0], poses[: i + 1, 1])
        if times is not None and len(times) > i:
            stamp.set_text(f"t = {times[i]:.3g}")
        return patch, trail, stamp

    anim = FuncAnimation(fig, frame, frames=len(idx), blit=False)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    anim.save(p, writer=PillowWriter(fps=fps))
    import matplotlib.pyplot as plt

    plt.close(fig)
    return p

