"""Fig. 7-style pictures of a capture region (Erickson et al.).

Left: the polygon in its initial placement, robots ``a`` and ``b`` (and ``c`` if
given), the capture region shaded and ``X⁰`` outlined. Middle and right: the first
surface met above (counter-clockwise motion, ``X⁺``) and below (clockwise motion,
``X⁻``) each point — ``A*``/``B*`` (escape through ac / bc), ``P*`` (blocked by c),
``Π`` (full turn), ``Π′`` (escape angle: escape through ab) — with ``X⁰`` outlined.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from analytic import CaptureRegion, Surface
from cagesim.plots.common import (
    COLORS,
    draw_discs,
    draw_polygon,
    draw_shapely,
    finish_axes,
    new_figure,
    save,
)

__all__ = ["SURFACE_COLORS", "draw_capture", "draw_surfaces", "plot_capture", "capture_title"]

#: One colour per :class:`analytic.Surface` (Π white and Π′ grey, as in the paper's Fig. 7).
SURFACE_COLORS: dict[Surface, str] = {
    Surface.A_STAR: "#4e79a7",
    Surface.B_STAR: "#f28e2b",
    Surface.P_STAR: "#59a14f",
    Surface.PI: "#ffffff",
    Surface.PI_PRIME: "#9e9e9e",
    Surface.NONE: "#ececec",
}

_SURFACE_NAMES = {
    Surface.A_STAR: "A*  escape through ac",
    Surface.B_STAR: "B*  escape through bc",
    Surface.P_STAR: "P*  blocked by c",
    Surface.PI: "Π  full turn",
    Surface.PI_PRIME: "Π′  escape angle (through ab)",
    Surface.NONE: "not in X⁰ (translation / invalid)",
}


def draw_capture(ax: Axes, region: CaptureRegion, *, c: Sequence[float] | None = None, title: str | None = None) -> None:
    """Polygon, robots, shaded capture region (refined polygons) and the ``X⁰`` outline."""
    pr = region.problem
    if pr.radius > 0:
        draw_polygon(ax, pr.grown.vertices, fill=False, linestyle=":", linewidth=0.8, edgecolor=COLORS["polygon"])
    draw_polygon(ax, pr.polygon.vertices)
    draw_shapely(ax, region.polygons(), facecolor=COLORS["region"], edgecolor="#2e7d32", linewidth=0.8, alpha=0.75)
    if not region.x0.is_empty:
        for g in getattr(region.x0, "geoms", [region.x0]):
            xy = np.asarray(g.exterior.coords)
            ax.plot(xy[:, 0], xy[:, 1], "--", color=COLORS["x0"], linewidth=0.9)
    draw_discs(ax, [pr.a, pr.b], pr.radius, labels=["a", "b"])
    if c is not None:
        draw_discs(ax, [c], pr.radius, labels=["c"], color=COLORS["robot_c"])
    xs = [pr.grown.bounds, region.bounds]
    lo = np.min([[b[0], b[1]] for b in xs], axis=0)
    hi = np.max([[b[2], b[3]] for b in xs], axis=0)
    pad = 0.05 * float(np.max(hi - lo))
    robots = np.array([pr.a, pr.b] + ([c] if c is not None else []), dtype=float)
    room = pr.radius + 0.06 * float(np.max(hi - lo))  # the discs and their labels
    lo = np.minimum(lo, robots.min(axis=0) - room + pad)
    hi = np.maximum(hi, robots.max(axis=0) + room - pad)
    handles: list[Any] = [
        Patch(facecolor=COLORS["region"], edgecolor="#2e7d32", label=f"capture region X (area {region.area:.4g})"),
        Patch(facecolor="none", edgecolor=COLORS["x0"], linestyle="--", label="X⁰ (no escape by translation)"),
    ]
    # components too small to see at this scale are ringed, so the count in the title is visible
    tiny = _tiny_components(region, float(np.max(hi - lo)))
    if tiny:
        for cx, cy in tiny:
            ax.plot([cx], [cy], "o", markersize=14, markerfacecolor="none", markeredgecolor="#2e7d32", markeredgewidth=1.2)
        handles.append(Line2D([], [], marker="o", linestyle="none", markersize=10, markerfacecolor="none",
                              markeredgecolor="#2e7d32", label="parts too small to see here (ringed)"))
    if pr.radius > 0:
        handles.append(Line2D([], [], color=COLORS["polygon"], linestyle=":", linewidth=0.8,
                              label=f"P ⊕ disc(r): c's centre stays outside (r = {pr.radius:.3g})"))
    handles.append(Patch(facecolor=COLORS["robot"], edgecolor="black", label=f"robots a, b (r = {pr.radius:.3g})"))
    if c is not None:
        handles.append(Patch(facecolor=COLORS["robot_c"], edgecolor="black", label="robot c"))
    # below the axes: inside, the legend covered parts of the picture (the triangle's apex)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=_below_xlabel(ax), fontsize=7, framealpha=0.85, ncol=2)
    finish_axes(ax, title, (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad))
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def _below_xlabel(ax: Axes) -> Any:
    """Axes coordinates shifted down past the tick labels and the x label (for a legend under them)."""
    from matplotlib.transforms import offset_copy

    return offset_copy(ax.transAxes, fig=ax.get_figure(root=True), y=-34, units="points")


def _tiny_components(region: CaptureRegion, view: float) -> list[tuple[float, float]]:
    """Centres of the region's parts smaller than 1 % of the view (invisible as patches): the
    tiny components and the specks (parts thinner than a pixel)."""
    return [c for c, _ in _small_parts(region, view)]


def _small_parts(region: CaptureRegion, view: float) -> list[tuple[tuple[float, float], bool]]:
    """``((x, y), counted)`` of every part below 1 % of the view; ``counted``: it is one of
    :attr:`CaptureRegion.components` (area at least a pixel), else a speck."""
    geom = region.polygons()
    xmin, ymin, xmax, ymax = region.bounds
    pixel = (xmax - xmin) * (ymax - ymin) / float(region.resolution) ** 2
    out = []
    for g in getattr(geom, "geoms", [geom]):
        if g.is_empty:
            continue
        x0, y0, x1, y1 = g.bounds
        if max(x1 - x0, y1 - y0) < 0.01 * view:
            c = g.centroid
            out.append(((float(c.x), float(c.y)), bool(g.area >= pixel)))
    return out


def capture_title(region: CaptureRegion, view: float) -> str:
    """"N components" and, when some cannot be seen at this scale, how many are tiny or specks."""
    n = region.components
    small = _small_parts(region, view)
    tiny = sum(1 for _, counted in small if counted)
    specks = len(small) - tiny
    out = f"{n} component{'s' if n != 1 else ''}"
    if tiny:
        out += f" ({tiny} tiny, ringed)"
    if specks:
        out += f" + {specks} speck{'s' if specks != 1 else ''} thinner than a pixel (ringed)"
    return out


def draw_surfaces(ax: Axes, region: CaptureRegion, which: str = "ccw", *, title: str | None = None, legend: bool = True) -> None:
    """The first-surface map of one direction (``"ccw"``: above Π₀, ``"cw"``: below)."""
    codes = region.surface_ccw if which == "ccw" else region.surface_cw
    order = list(Surface)
    cmap = ListedColormap([SURFACE_COLORS[s] for s in order])
    xmin, ymin, xmax, ymax = region.bounds
    ax.imshow(
        codes,
        origin="lower",
        extent=(xmin, xmax, ymin, ymax),
        cmap=cmap,
        vmin=-0.5,
        vmax=len(order) - 0.5,
        interpolation="nearest",
    )
    if not region.x0.is_empty:
        for g in getattr(region.x0, "geoms", [region.x0]):
            xy = np.asarray(g.exterior.coords)
            ax.plot(xy[:, 0], xy[:, 1], "-", color="black", linewidth=0.9)
    pr = region.problem
    draw_polygon(ax, pr.polygon.vertices, fill=False, linewidth=0.6)
    draw_discs(ax, [pr.a, pr.b], pr.radius, labels=["a", "b"])  # the robots the map is about
    if legend:
        present = sorted({int(v) for v in np.unique(codes)})
        handles: list[Any] = [Patch(facecolor=SURFACE_COLORS[Surface(v)], edgecolor="#555555", label=_SURFACE_NAMES[Surface(v)]) for v in present]
        handles.append(Line2D([], [], color="black", linewidth=0.9, label="X⁰ outline"))
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), bbox_transform=_below_xlabel(ax), fontsize=7, framealpha=0.85, ncol=2)
    # the whole part, the robots with room for their labels, and the map
    xmin, ymin, xmax, ymax = region.bounds
    px0, py0, px1, py1 = pr.polygon.bounds
    pts = np.array([pr.a, pr.b], dtype=float)
    span = max(xmax - xmin, ymax - ymin, px1 - px0, py1 - py0)
    m = pr.radius + 0.08 * span
    pad = 0.03 * span
    view = (min(xmin, px0 - pad, *(pts[:, 0] - m)), min(ymin, py0 - pad, *(pts[:, 1] - m)),
            max(xmax, px1 + pad, *(pts[:, 0] + m)), max(ymax, py1 + pad, *(pts[:, 1] + m)))
    finish_axes(ax, title, view)
    ax.set_xlabel("x (position of c)")
    ax.set_ylabel("y")


def plot_capture(
    region: CaptureRegion,
    path: str | Path,
    *,
    name: str | None = None,
    c: Sequence[float] | None = None,
    critical: Any | None = None,
) -> Path:
    """Write the three-panel Fig. 7-style picture of ``region`` to ``path`` (PNG).

    Parameters
    ----------
    region : analytic.CaptureRegion
    path : str or Path
    name : str, optional
        Scenario name for the title.
    c : (2,) float, optional
        A third robot to draw.
    critical : analytic.CriticalOrientations, optional
        Adds the critical-orientation counts and escape angles to the titles.

    Returns
    -------
    Path
        Where the picture was written.
    """
    fig, axes = new_figure(3, 5.0)
    fig.set_size_inches(15.0, 6.6)
    head = f"{name}: " if name else ""
    xs = [region.problem.grown.bounds, region.bounds]
    view = max(max(b[2] for b in xs) - min(b[0] for b in xs), max(b[3] for b in xs) - min(b[1] for b in xs))
    draw_capture(axes[0], region, c=c, title=f"{head}capture region\n{capture_title(region, view)}")
    for ax, which, label in ((axes[1], "ccw", "X⁺: counter-clockwise"), (axes[2], "cw", "X⁻: clockwise")):
        extra = ""
        if critical is not None:
            sweep = critical.ccw if which == "ccw" else critical.cw
            sigma = "none" if sweep.escape_angle is None else f"{sweep.escape_angle:+.3f} rad"
            plural = "s" if sweep.count != 1 else ""
            extra = f"\n{sweep.count} critical orientation{plural}, escape angle σ {sigma}"
        draw_surfaces(ax, region, which, title=f"first surface, {label}{extra}")
    fig.tight_layout()
    return save(fig, path, layout=False)  # cropped to what is drawn (legends under the axes)
