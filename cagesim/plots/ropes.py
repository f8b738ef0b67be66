"""Pictures of convex ropes (Peshkin & Sanderson): visible vertices, a cardioid hull, view
ranges, shadows, and parallel-jaw grasps."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.axes import Axes

from analytic import ConvexRopes, JawGrasp
from cagesim.plots.common import COLORS, draw_polygon, finish_axes, new_figure, save, wrap

__all__ = ["draw_ropes", "draw_grasps", "ropes_figure", "default_vertex", "MARKER_LIMIT"]

#: Above this many vertices, vertex markers are drawn small and rasterised.
MARKER_LIMIT = 5000


#: Reaches past the vertex shorter than this fraction of D are not drawn (smaller than a marker).
VISIBLE_REACH = 0.005


def default_vertex(R: ConvexRopes) -> int:
    """A vertex worth showing: the visible vertex off the hull with the narrowest view (else the root)."""
    hull = set(int(i) for i in R.polygon.hull_indices)
    cand = [int(j) for j in R.visible_vertices if int(j) not in hull]
    if not cand:
        return R.root
    width = R.view_width  # an (n,) array computed per access: once, not per candidate
    return min(cand, key=lambda j: float(width[j]))


def draw_ropes(ax: Axes, R: ConvexRopes, vertex: int | None = None, *, labels: bool = True) -> int:
    """Polygon, visible (green) / hidden (grey) vertices, the cardioid hull of ``vertex`` (Fig. 4:
    CCW rope blue, CW rope orange), its view range (shaded wedge) and shadow points. Returns the vertex."""
    V = R.polygon.vertices
    D = R.polygon.diameter
    j = default_vertex(R) if vertex is None else int(vertex) % R.n
    draw_polygon(ax, V)
    vis = R.visible
    # Large polygons: markers and long ropes are rasterised (a vector path of 10^5 markers
    # takes minutes to render and cannot be seen anyway), markers shrink.
    big = R.n > MARKER_LIMIT
    ms = 1.0 if big else 3.5
    ax.plot(V[vis, 0], V[vis, 1], "o", color=COLORS["good"], markersize=ms, zorder=4, label="visible", rasterized=big)
    if (~vis).any():
        ax.plot(
            V[~vis, 0], V[~vis, 1], "x", color=COLORS["neutral"], markersize=1.5 if big else 5, zorder=4,
            label="hidden", rasterized=big,
        )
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
        first = True
        for clr, src in ((R.ccw_clearance, R.ccw_source), (R.cw_clearance, R.cw_source)):
            # a reach shorter than a marker cannot be seen: neither drawn nor in the legend
            if np.isfinite(clr[j]) and clr[j] > VISIBLE_REACH * D:
                u = V[j] - V[src[j]]
                h = V[j] + clr[j] * u / np.hypot(*u)
                ax.plot(
                    [V[j, 0], h[0]], [V[j, 1], h[1]], ":", color=COLORS["bad"], lw=1.2, zorder=5,
                    label=f"reach past {j} (clearance)" if first else None,
                )
                ax.plot(
                    [h[0]], [h[1]], "s", color=COLORS["bad"], markersize=4, zorder=6,
                    label="first edge hit (shadow)" if first else None,
                )
                first = False
        ax.plot([V[j, 0]], [V[j, 1]], "o", color="black", markersize=6, zorder=7, label=f"vertex {j}")
    else:
        ax.plot(
            [V[j, 0]], [V[j, 1]], "X", color=COLORS["bad"], markersize=9, markeredgecolor="black", zorder=7,
            label=f"vertex {j}: hidden, no rope",
        )
        ax.annotate(
            f"vertex {j} is hidden:\nno ray from it escapes,\nso it has no convex rope",
            V[j], textcoords="offset points", xytext=(8, -8), fontsize=8, color=COLORS["bad"], va="top", zorder=8,
        )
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
        ok = ""
        if verdicts is not None:
            ok = ": held" if verdicts[k] else ": NOT held"
        style = "-" if verdicts is None or verdicts[k] else "--"
        label = f"#{k + 1} ({g.ccw.j},{g.ccw.source})|({g.cw.j},{g.cw.source}){ok}"
        for i, seg in enumerate(g.jaw_lines(P, reach=0.3 * P.diameter)):
            ax.plot(
                seg[:, 0], seg[:, 1], style, color=color, lw=3.0, alpha=0.7, solid_capstyle="butt",
                label=label if i == 0 else None,
            )
            mid = seg.mean(axis=0)
            ax.annotate(
                f"#{k + 1}", mid, textcoords="offset points", xytext=(4, 4), fontsize=8, color=color, weight="bold"
            )
        c = g.contacts(P).reshape(-1, 2)
        ax.plot(c[:, 0], c[:, 1], "o", color=color, markersize=5, markeredgecolor="black", zorder=6)
    if grasps:
        ax.plot([], [], "o", color="white", markeredgecolor="black", markersize=5, label="contacts")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                  title="jaw pairs (CCW|CW surface)" + (", dashed: not held" if verdicts is not None else ""),
                  title_fontsize=7)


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
    fig.set_size_inches(15.5 if grasps else 7.0, 5.0)
    ax0 = axes if ncols == 1 else axes[0]
    j = draw_ropes(ax0, R, vertex)
    n_vis = int(R.visible.sum())
    what = f"cardioid hull of {j}" if R.visible[j] else f"vertex {j} is hidden"
    finish_axes(ax0, wrap(f"{title} convex ropes: {n_vis}/{R.n} visible; {what}".strip(), 5.0, 10))
    # beside the axes: inside, it covered the part
    ax0.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    if grasps is not None:
        ax1 = axes[1] if grasps else None
        if ax1 is not None:
            draw_grasps(ax1, R, grasps, verdicts=verdicts)
            finish_axes(ax1, f"{len(grasps)} parallel-jaw grasp(s)")
        else:
            ax0.set_title(ax0.get_title() + "\nno parallel-jaw grasps", fontsize=10)
    return save(fig, path)
