"""Pictures of convex ropes (Peshkin & Sanderson): visible vertices, a cardioid hull, view
ranges, shadows, and parallel-jaw grasps."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.axes import Axes

from analytic import ConvexRopes, JawGrasp
from cagesim.plots.common import COLORS, draw_polygon, finish_axes, new_figure, save

__all__ = ["draw_ropes", "draw_grasps", "ropes_figure", "default_vertex"]


def default_vertex(R: ConvexRopes) -> int:
    """A vertex worth showing: the visible vertex off the hull with the narrowest view (else the root)."""
    hull = set(int(i) for i in R.polygon.hull_indices)
    cand = [int(j) for j in R.visible_vertices if int(j) not in hull]
    if not cand:
        return R.root
    return min(cand, key=lambda j: float(R.view_width[j]))


def draw_ropes(ax: Axes, R: ConvexRopes, vertex: int | None = None, *, labels: bool = True) -> int:
    """Polygon, visible (green) / hidden (grey) vertices, the cardioid hull of ``vertex`` (Fig. 4:
    CCW rope blue, CW rope orange), its view range (shaded wedge) and shadow points. Returns the vertex."""
    V = R.polygon.vertices
    D = R.polygon.diameter
    j = default_vertex(R) if vertex is None else int(vertex) % R.n
    draw_polygon(ax, V)
    vis = R.visible
    ax.plot(V[vis, 0], V[vis, 1], "o", color=COLORS["good"], markersize=3.5, zorder=4, label="visible")
    if (~vis).any():
        ax.plot(V[~vis, 0], V[~vis, 1], "x", color=COLORS["neutral"], markersize=5, zorder=4, label="hidden")
    if vis[j]:
        a = np.array(R.ccw_rope(j))
        b = np.array(R.cw_rope(j))
        ax.plot(V[a, 0], V[a, 1], "-", color="#1f77b4", lw=2.0, zorder=5, label=f"CCW rope to {j}")
        ax.plot(V[b, 0], V[b, 1], "-", color="#ff7f0e", lw=2.0, zorder=5, label=f"CW rope to {j}")
        t0, t1 = R.view_range[j]
        width = float(R.view_width[j])
        ts = t0 + np.linspace(0.0, width, 40)
        rad = 0.35 * D
        wedge = np.vstack([V[j], V[j] + rad * np.c_[np.cos(ts), np.sin(ts)], V[j]])
        ax.fill(wedge[:, 0], wedge[:, 1], color=COLORS["region"], alpha=0.25, zorder=3, label="view range")
        for clr, src in ((R.ccw_clearance, R.ccw_source), (R.cw_clearance, R.cw_source)):
            if np.isfinite(clr[j]):
                u = V[j] - V[src[j]]
                h = V[j] + clr[j] * u / np.hypot(*u)
                ax.plot([V[j, 0], h[0]], [V[j, 1], h[1]], ":", color=COLORS["bad"], lw=1.2, zorder=5)
                ax.plot([h[0]], [h[1]], "s", color=COLORS["bad"], markersize=4, zorder=6)
        ax.plot([V[j, 0]], [V[j, 1]], "o", color="black", markersize=6, zorder=7)
    if labels and R.n <= 40:
        for k, p in enumerate(V):
            ax.annotate(str(k), p, textcoords="offset points", xytext=(3, 3), fontsize=7)
    return j


def draw_grasps(ax: Axes, R: ConvexRopes, grasps: Sequence[JawGrasp], *, verdicts: Sequence[bool] | None = None) -> None:
    """Draw the polygon and each grasp's two jaws (thick segments) with its contacts."""
    P = R.polygon
    V = P.vertices
    draw_polygon(ax, V)
    cmap = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666"]
    for k, g in enumerate(grasps):
        color = cmap[k % len(cmap)]
        if verdicts is not None:
            color = COLORS["good"] if verdicts[k] else COLORS["bad"]
        for seg in g.jaw_lines(P, reach=0.3 * P.diameter):
            ax.plot(seg[:, 0], seg[:, 1], "-", color=color, lw=3.0, alpha=0.7, solid_capstyle="butt")
        c = g.contacts(P).reshape(-1, 2)
        ax.plot(c[:, 0], c[:, 1], "o", color=color, markersize=5, markeredgecolor="black", zorder=6)


def ropes_figure(
    R: ConvexRopes,
    path: str | Path,
    *,
    vertex: int | None = None,
    grasps: Sequence[JawGrasp] | None = None,
    verdicts: Sequence[bool] | None = None,
    title: str = "",
) -> Path:
    """Write a PNG: ropes panel (and a grasps panel when ``grasps`` is given)."""
    ncols = 2 if grasps else 1
    fig, axes = new_figure(ncols, 5.0)
    ax0 = axes if ncols == 1 else axes[0]
    j = draw_ropes(ax0, R, vertex)
    n_vis = int(R.visible.sum())
    finish_axes(ax0, f"{title} convex ropes: {n_vis}/{R.n} visible; cardioid hull of {j}".strip())
    ax0.legend(fontsize=7, loc="best")
    if grasps:
        ax1 = axes[1]
        draw_grasps(ax1, R, grasps, verdicts=verdicts)
        finish_axes(ax1, f"{len(grasps)} parallel-jaw grasp(s)")
    return save(fig, path)
