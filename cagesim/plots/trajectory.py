"""Pictures of one logged trial: the polygon's poses as fading outlines, or an animated GIF."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from cagesim.plots.common import (
    COLORS,
    draw_discs,
    draw_polygon,
    finish_axes,
    new_figure,
    save,
)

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
    local = V - _centroid(V)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    x = local[None, :, 0] * c[:, None] - local[None, :, 1] * s[:, None] + poses[:, None, 0]
    y = local[None, :, 0] * s[:, None] + local[None, :, 1] * c[:, None] + poses[:, None, 1]
    return np.stack([x, y], axis=2)


def _bounds(
    vertices: np.ndarray, outlines: np.ndarray, robots: np.ndarray, radius: float, rings: Sequence[np.ndarray] = ()
) -> tuple[float, float, float, float]:
    pts = [vertices, outlines.reshape(-1, 2), *[np.asarray(r, dtype=float).reshape(-1, 2) for r in rings]]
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
    region: Sequence[ArrayLike] | None = None,
) -> Path:
    """PNG of a trial: the initial polygon, up to ``max_outlines`` later poses fading in, the final pose.

    Parameters
    ----------
    path : output PNG
    vertices : (n, 2) float, initial configuration
    robots : (k, 2) float
    radius : float
    poses : (m, 3) float, ``x, y, θ``
    region : list of (m, 2) float, optional
        Outline rings of the capture region (drawn as green outlines).
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    fig, ax = new_figure(1, 6.0)
    for ring in region or []:  # on top of the outlines (zorder), lightly filled
        ring = np.asarray(ring, dtype=float)
        if len(ring) >= 3:
            draw_polygon(ax, ring, fill=True, alpha=0.45, facecolor=COLORS["region"], edgecolor=COLORS["good"],
                         linewidth=1.2, zorder=6)
    outlines = placed_outlines(vertices, poses) if len(poses) else np.zeros((0, len(vertices), 2))
    draw_polygon(ax, vertices, fill=True, alpha=0.6, label="start")
    if len(outlines):
        idx = np.unique(np.linspace(0, len(outlines) - 1, min(max_outlines, len(outlines))).round().astype(int))
        for j, i in enumerate(idx):
            alpha = 0.08 + 0.5 * (j + 1) / len(idx)
            draw_polygon(ax, outlines[i], fill=False, alpha=alpha, edgecolor=COLORS["polygon"], linewidth=0.7)
        ax.plot(poses[:, 0], poses[:, 1], "-", color=COLORS["robot_c"], linewidth=0.9, alpha=0.9, label="centroid path")
        draw_polygon(ax, outlines[-1], fill=False, edgecolor=COLORS["robot_c"], linewidth=1.8, linestyle="--",
                     label="end", zorder=5)
    draw_discs(ax, robots, radius, labels=labels)
    if region:
        from matplotlib.patches import Patch

        handles, names = ax.get_legend_handles_labels()
        handles.append(Patch(facecolor=COLORS["region"], alpha=0.45, edgecolor=COLORS["good"]))
        names.append("capture region of c")
        ax.legend(handles, names, loc="upper right", fontsize=8)
    else:
        ax.legend(loc="upper right", fontsize=8)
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
    size: int = 640,
    region: Sequence[np.ndarray] | None = None,
) -> Path:
    """Animated GIF of the trial: ``frames`` frames evenly spaced over the logged poses.

    Drawn directly with Pillow (a few milliseconds per frame; matplotlib's animation
    writer takes a tenth of a second per frame): x and y axes with ticks in scenario
    units, the capture region's outline (``region``: rings ``(m, 2)``, green) when given,
    the robots, the polygon at each pose and its track. ``size`` is the plot's width
    and height in pixels (plus margins for the axes and the title).
    """
    from matplotlib.ticker import MaxNLocator
    from PIL import Image, ImageDraw

    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    V = np.asarray(vertices, dtype=float)
    if len(poses) == 0:
        poses = placed_origin(V)
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    rings = [np.asarray(r, dtype=float).reshape(-1, 2) for r in (region or []) if len(r) >= 3]
    outlines = placed_outlines(V, poses)
    idx = np.unique(np.linspace(0, len(outlines) - 1, min(frames, len(outlines))).round().astype(int))
    x0, y0, x1, y1 = _bounds(V, outlines, robots, radius, rings)
    left, bottom, right = 52, 34, 10
    top = 26 if title else 8
    scale = (size - 8) / max(x1 - x0, y1 - y0)
    width = left + int((x1 - x0) * scale) + 8 + right
    height = top + int((y1 - y0) * scale) + 8 + bottom

    def px(p: np.ndarray) -> list[tuple[float, float]]:
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        return [(left + 4 + (x - x0) * scale, top + 4 + (y1 - y) * scale) for x, y in p]

    def hexrgb(h: str) -> tuple[int, int, int]:
        return tuple(int(h[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]

    base = Image.new("RGB", (width, height), "white")
    d = ImageDraw.Draw(base)
    if title:
        d.text((6, 6), title, fill="black")
    # axes: frame, ticks, tick labels, axis names
    (fx0, fy1), (fx1, fy0) = px(np.array([[x0, y0], [x1, y1]]))
    d.rectangle([fx0 - 4, fy0 - 4, fx1 + 4, fy1 + 4], outline="black")
    grid = (225, 225, 225)
    for t in MaxNLocator(6).tick_values(x0, x1):
        if x0 <= t <= x1:
            (gx, _), = px(np.array([[t, y0]]))
            d.line([(gx, fy0 - 4), (gx, fy1 + 4)], fill=grid)
            d.line([(gx, fy1 + 4), (gx, fy1 + 9)], fill="black")
            d.text((gx - 10, fy1 + 11), f"{t:.3g}", fill="black")
    for t in MaxNLocator(6).tick_values(y0, y1):
        if y0 <= t <= y1:
            (_, gy), = px(np.array([[x0, t]]))
            d.line([(fx0 - 4, gy), (fx1 + 4, gy)], fill=grid)
            d.line([(fx0 - 9, gy), (fx0 - 4, gy)], fill="black")
            d.text((4, gy - 6), f"{t:.3g}", fill="black")
    d.text(((fx0 + fx1) / 2, height - 12), "x", fill="black")
    d.text((4, top - 2 if title else 0), "y", fill="black")
    for ring in rings:
        d.polygon(px(ring), outline=hexrgb(COLORS["good"]))
    d.polygon(px(V), outline=hexrgb(COLORS["neutral"]))
    rr = max(radius * scale, 2.0)
    robot_px = px(robots)
    images = []
    track = px(poses[:, :2])
    for i in idx:
        im = base.copy()
        dd = ImageDraw.Draw(im)
        dd.polygon(px(outlines[i]), fill=hexrgb(COLORS["polygon_fill"]), outline="black")
        if i > 0:
            dd.line(track[: i + 1], fill=hexrgb(COLORS["robot_c"]), width=2)
        for k, (cx, cy) in enumerate(robot_px):  # robots last: never hidden by the polygon
            dd.ellipse([cx - rr, cy - rr, cx + rr, cy + rr], fill=hexrgb(COLORS["robot"]), outline="black")
            if labels is not None and k < len(labels):
                dd.text((cx + rr + 2, cy - rr - 10), str(labels[k]), fill="black")
        if times is not None and len(times) > i:
            dd.text((fx1 - 80, fy0 + 2), f"t = {float(times[i]):.3g}", fill="black")
        images.append(im.convert("P", palette=Image.Palette.ADAPTIVE, colors=32))
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(p, save_all=True, append_images=images[1:], duration=max(1, int(1000 / fps)), loop=0)
    return p


def placed_origin(vertices: np.ndarray) -> np.ndarray:
    """(1, 3) float: the pose ``(centroid, 0)`` of the initial configuration."""
    return np.array([[*_centroid(vertices), 0.0]])


def _centroid(vertices: np.ndarray) -> np.ndarray:
    V = np.asarray(vertices, dtype=float)
    W = np.roll(V, -1, axis=0)
    cross = V[:, 0] * W[:, 1] - W[:, 0] * V[:, 1]
    return ((V + W) * cross[:, None]).sum(axis=0) / (3.0 * cross.sum())
