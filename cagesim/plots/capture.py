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

__all__ = ["SURFACE_COLORS", "draw_capture", "draw_surfaces", "plot_capture"]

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
        draw_polygon(ax, pr.grown.vertices, fill=False, linestyle=":", linewidth=0.8)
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
    handles = [
        Patch(facecolor=COLORS["region"], edgecolor="#2e7d32", label=f"capture region X (area {region.area:.4g})"),
        Patch(facecolor="none", edgecolor=COLORS["x0"], linestyle="--", label="X⁰ (no escape by translation)"),
    ]
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)
    finish_axes(ax, title, (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad))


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
    draw_polygon(ax, region.problem.polygon.vertices, fill=False, linewidth=0.6)
    if legend:
        present = sorted({int(v) for v in np.unique(codes)})
        handles = [Patch(facecolor=SURFACE_COLORS[Surface(v)], edgecolor="#555555", label=_SURFACE_NAMES[Surface(v)]) for v in present]
        ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)
    finish_axes(ax, title, region.bounds)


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
    fig.set_size_inches(15.0, 5.8)
    head = f"{name}: " if name else ""
    n_comp = region.components
    draw_capture(
        axes[0],
        region,
        c=c,
        title=f"{head}capture region, {n_comp} component{'s' if n_comp != 1 else ''}",
    )
    for ax, which, label in ((axes[1], "ccw", "X⁺: counter-clockwise"), (axes[2], "cw", "X⁻: clockwise")):
        extra = ""
        if critical is not None:
            sweep = critical.ccw if which == "ccw" else critical.cw
            sigma = "none" if sweep.escape_angle is None else f"{sweep.escape_angle:+.3f} rad"
            plural = "s" if sweep.count != 1 else ""
            extra = f"\n{sweep.count} critical orientation{plural}, escape angle σ {sigma}"
        draw_surfaces(ax, region, which, title=f"first surface, {label}{extra}")
    return save(fig, path)
