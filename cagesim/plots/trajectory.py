"""Pictures of one logged trial: the polygon's poses as fading outlines, or an animated GIF."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from cagesim.plots.common import (
    COLORS,
    draw_discs,
    draw_polygon,
    finish_axes,
    new_figure,
    robot_handle,
    save,
    wrap,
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
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, names = ax.get_legend_handles_labels()
    if len(outlines) > 1:
        handles.append(Line2D([], [], color=COLORS["polygon"], linewidth=0.7, alpha=0.5))
        names.append(f"poses in between ({min(max_outlines, len(outlines))} of {len(outlines)}, darker later)")
    if region:
        handles.append(Patch(facecolor=COLORS["region"], alpha=0.45, edgecolor=COLORS["good"]))
        names.append("capture region of c")
    if len(robots):
        h = robot_handle(radius, [str(x) for x in labels][: len(robots)] if labels is not None else None)
        handles.append(h)
        names.append(h.get_label())
    ax.legend(handles, names, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=8, ncol=2, framealpha=0.9)
    finish_axes(ax, wrap(title, 6.0, 10) if title else None, _bounds(np.asarray(vertices), outlines, robots, radius))
    ax.set_xlabel("x (scenario units)")
    ax.set_ylabel("y (scenario units)")
    fig.set_size_inches(6.0, 7.2)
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
    region: Sequence[ArrayLike] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Animated GIF of the trial: ``frames`` frames evenly spaced over the logged poses.

    Drawn directly with Pillow (a few milliseconds per frame; matplotlib's animation
    writer takes a tenth of a second per frame): x and y axes with ticks in scenario
    units, the capture region's outline (``region``: rings ``(m, 2)``, green) when given,
    the robots, the polygon at each pose and its track. ``size`` is the plot's width
    and height in pixels (plus margins for the axes and the title). ``progress(done, total)``
    is called after every frame drawn, then once more (``total + 1`` steps) when the file is written.
    """
    from PIL import Image, ImageDraw

    font, small = _gif_font(15), _gif_font(13)
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    V = np.asarray(vertices, dtype=float)
    if len(poses) == 0:
        poses = placed_origin(V)
    robots = np.asarray(robots, dtype=float).reshape(-1, 2)
    rings = [a for a in (np.asarray(r, dtype=float).reshape(-1, 2) for r in (region or [])) if len(a) >= 3]
    outlines = placed_outlines(V, poses)
    idx = np.unique(np.linspace(0, len(outlines) - 1, min(frames, len(outlines))).round().astype(int))
    lay = _GifLayout.of(_bounds(V, outlines, robots, radius, rings), size, title, font)
    base = Image.new("RGB", (lay.width, lay.height), "white")
    d = ImageDraw.Draw(base)
    for k, line in enumerate(lay.lines):
        d.text((8, 8 + 20 * k), line, fill="black", font=font)
    fx0, fy0, fx1, fy1 = _draw_gif_axes(base, d, lay, font, small)
    for ring in rings:
        d.polygon(lay.px(ring), outline=_hexrgb(COLORS["good"]))
    d.polygon(lay.px(V), outline=_hexrgb(COLORS["neutral"]))
    rr = max(radius * lay.scale, 2.0)
    robot_px = lay.px(robots)
    images = []
    track = lay.px(poses[:, :2])
    for i in idx:
        im = base.copy()
        dd = ImageDraw.Draw(im)
        dd.polygon(lay.px(outlines[i]), fill=_hexrgb(COLORS["polygon_fill"]), outline="black")
        if i > 0:
            dd.line(track[: i + 1], fill=_hexrgb(COLORS["robot_c"]), width=2)
        _draw_gif_robots(dd, robot_px, rr, labels, font)
        if times is not None and len(times) > i:
            dd.text((fx1, fy0), f"t = {float(times[i]):.3g}", fill="black", font=font, anchor="ra")
        images.append(im.convert("P", palette=Image.Palette.ADAPTIVE, colors=32))
        if progress is not None:
            progress(len(images), len(idx) + 1)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(p, save_all=True, append_images=images[1:], duration=max(1, int(1000 / fps)), loop=0)
    if progress is not None:
        progress(len(idx) + 1, len(idx) + 1)
    return p


def _hexrgb(h: str) -> tuple[int, int, int]:
    """``(r, g, b)`` 0–255 of a ``#rrggbb`` colour."""
    return tuple(int(h[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]


@dataclass(frozen=True)
class _GifLayout:
    """The pixel layout of an animated GIF: the title's lines above the plot, margins for the axes.

    Attributes
    ----------
    bounds : (x0, y0, x1, y1) float
        The plotted area (scenario units).
    scale : float
        Pixels per scenario unit.
    left, top : int
        The plot's offset (pixels) from the image's left and top edges.
    width, height : int
        The image's size (pixels).
    lines : list of str
        The title, wrapped to the image's width.
    """

    bounds: tuple[float, float, float, float]
    scale: float
    left: int
    top: int
    width: int
    height: int
    lines: list[str]

    @classmethod
    def of(cls, bounds: tuple[float, float, float, float], size: int, title: str | None, font: Any) -> _GifLayout:
        """The layout of a ``size``-pixel plot of ``bounds`` titled ``title`` in ``font``."""
        from PIL import Image, ImageDraw

        x0, y0, x1, y1 = bounds
        scale = (size - 8) / max(x1 - x0, y1 - y0)
        left, bottom, right = 78, 56, 14
        plot_w = int((x1 - x0) * scale) + 8
        measure = ImageDraw.Draw(Image.new("RGB", (1, 1)))
        lines = _wrap_px(title or "", font, left + plot_w + right - 12, measure) if title else []
        top = 12 + 20 * len(lines) + 8
        width = left + plot_w + right
        height = top + int((y1 - y0) * scale) + 8 + bottom
        return cls(bounds, scale, left, top, width, height, lines)

    def px(self, p: np.ndarray) -> list[tuple[float, float]]:
        """The pixel positions of points ``p`` (m, 2) (scenario units; y up)."""
        x0, _, _, y1 = self.bounds
        left, top, scale = self.left, self.top, self.scale
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        return [(left + 4 + (x - x0) * scale, top + 4 + (y1 - y) * scale) for x, y in p]


def _draw_gif_axes(base: Any, d: Any, lay: _GifLayout, font: Any, small: Any) -> tuple[float, float, float, float]:
    """The axes on ``base`` (drawn by ``d``): frame, grid, ticks, tick labels, axis names. Returns the
    frame's pixel corners ``(fx0, fy0, fx1, fy1)`` (``fy0`` the top)."""
    from matplotlib.ticker import MaxNLocator
    from PIL import Image, ImageDraw

    x0, y0, x1, y1 = lay.bounds
    px, height = lay.px, lay.height
    (fx0, fy1), (fx1, fy0) = px(np.array([[x0, y0], [x1, y1]]))
    d.rectangle([fx0 - 4, fy0 - 4, fx1 + 4, fy1 + 4], outline="black")
    grid = (225, 225, 225)
    for t in MaxNLocator(6).tick_values(x0, x1):
        if x0 <= t <= x1:
            (gx, _), = px(np.array([[t, y0]]))
            d.line([(gx, fy0 - 4), (gx, fy1 + 4)], fill=grid)
            d.line([(gx, fy1 + 4), (gx, fy1 + 9)], fill="black")
            d.text((gx, fy1 + 11), f"{t:.3g}", fill="black", font=small, anchor="ma")
    for t in MaxNLocator(6).tick_values(y0, y1):
        if y0 <= t <= y1:
            (_, gy), = px(np.array([[x0, t]]))
            d.line([(fx0 - 4, gy), (fx1 + 4, gy)], fill=grid)
            d.line([(fx0 - 9, gy), (fx0 - 4, gy)], fill="black")
            d.text((fx0 - 11, gy), f"{t:.3g}", fill="black", font=small, anchor="rm")
    d.text(((fx0 + fx1) / 2, height - 8), "x (scenario units)", fill="black", font=font, anchor="md")
    ylab = Image.new("RGB", (int(d.textlength("y (scenario units)", font=font)) + 4, 20), "white")
    ImageDraw.Draw(ylab).text((2, 1), "y (scenario units)", fill="black", font=font)
    ylab = ylab.rotate(90, expand=True)
    base.paste(ylab, (4, int((fy0 + fy1) / 2 - ylab.height / 2)))
    return fx0, fy0, fx1, fy1


def _draw_gif_robots(dd: Any, robot_px: list[tuple[float, float]], rr: float, labels: Sequence[str] | None, font: Any) -> None:
    """The robots (discs of ``rr`` pixels at ``robot_px``) and their ``labels`` on a frame (drawn by ``dd``), last:
    never hidden by the polygon."""
    for k, (cx, cy) in enumerate(robot_px):  # robots last: never hidden by the polygon
        dd.ellipse([cx - rr, cy - rr, cx + rr, cy + rr], fill=_hexrgb(COLORS["robot"]), outline="black")
        if labels is not None and k < len(labels):
            dd.text((cx + rr + 2, cy - rr - 2), str(labels[k]), fill="black", font=font, anchor="ld")


def _gif_font(size: int) -> Any:
    """Pillow's bundled scalable font at ``size`` pixels (the bitmap default is 11 px, too small to read)."""
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except (TypeError, OSError):  # Pillow without FreeType: the bitmap font
        return ImageFont.load_default()


def _wrap_px(text: str, font: Any, width: int, draw: Any) -> list[str]:
    """``text`` in lines no wider than ``width`` pixels in ``font``."""
    out: list[str] = []
    for para in text.split("\n"):
        line = ""
        for word in para.split(" "):
            trial = f"{line} {word}".strip()
            if line and draw.textlength(trial, font=font) > width:
                out.append(line)
                line = word
            else:
                line = trial
        out.append(line)
    return out


def placed_origin(vertices: np.ndarray) -> np.ndarray:
    """(1, 3) float: the pose ``(centroid, 0)`` of the initial configuration."""
    return np.array([[*_centroid(vertices), 0.0]])


def _centroid(vertices: np.ndarray) -> np.ndarray:
    V = np.asarray(vertices, dtype=float)
    W = np.roll(V, -1, axis=0)
    cross = V[:, 0] * W[:, 1] - W[:, 0] * V[:, 1]
    return ((V + W) * cross[:, None]).sum(axis=0) / (3.0 * cross.sum())
