"""Pictures of immobilizing grasps: the polygon, finger positions with their normals,
the concurrency region of 2nd-order / line grasps, the line contact, the physics verdict."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib.pyplot as plt  # noqa: E402  (after common, which selects the Agg backend)
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.patches import Polygon as PolygonPatch

from analytic import GraspKind, GraspSet, Polygon, contacts
from cagesim.plots.common import (
    COLORS,
    MAY_CLIP,
    draw_discs,
    draw_polygon,
    finish_axes,
    save,
)

__all__ = ["draw_grasp", "plot_grasps", "legend_handles"]


def draw_grasp(ax, polygon: Polygon, fingers: np.ndarray, *, region: np.ndarray | None = None, line_edge: int | None = None, verdict: bool | None = None, title: str | None = None, discs: np.ndarray | None = None, disc_radius: float = 0.0, bounds: Sequence[float] | None = None) -> None:  # noqa: ANN001
    """Draw one grasp on ``ax``: fingers (dots), inward normals (arrows), optional region and line
    (``bounds``: view ``(xmin, ymin, xmax, ymax)``, default everything drawn)."""
    draw_polygon(ax, polygon.vertices)
    D = polygon.diameter
    # a zoom (``bounds`` given) cuts the region and the lines to its point on purpose
    gid = MAY_CLIP if bounds is not None else None
    if region is not None and len(region) >= 3:
        ax.add_patch(PolygonPatch(region, closed=True, facecolor=COLORS["region"], edgecolor=COLORS["good"], alpha=0.35, linewidth=0.8,
                                  gid=gid))
    line_pts = np.zeros((0, 2))
    if line_edge is not None:
        V = polygon.vertices
        a, b = V[line_edge], V[(line_edge + 1) % polygon.n]
        d = (b - a) / np.linalg.norm(b - a)
        line_pts = np.array([a - 0.3 * D * d, b + 0.3 * D * d])
        ax.plot(*line_pts.T, color="black", linewidth=2.5, gid=gid)
    if discs is not None and disc_radius > 0:
        draw_discs(ax, discs, disc_radius, color=COLORS["neutral"])
    color = COLORS["finger"] if verdict is None else (COLORS["good"] if verdict else COLORS["bad"])
    cs = contacts(polygon, fingers)
    if region is not None and len(cs) >= 2:
        # The concurrency point p of the normal lines (least squares) and the lines to it.
        A = np.array([[c.normal[1], -c.normal[0]] for c in cs])
        b = np.array([A[i] @ np.array(c.point) for i, c in enumerate(cs)])
        p = np.linalg.lstsq(A, b, rcond=None)[0]
        for c in cs:
            ax.plot([c.point[0], p[0]], [c.point[1], p[1]], "--", color=color, linewidth=0.8, alpha=0.8, gid=gid)
        ax.plot([p[0]], [p[1]], "*", color=color, markersize=9, markeredgecolor="black", gid=gid)
    for c in cs:
        a, n = np.array(c.point), np.array(c.normal)
        ax.annotate("", xy=a + 0.18 * D * n, xytext=a, arrowprops=dict(arrowstyle="->", color=color, lw=1.2))
    ax.plot(fingers[:, 0], fingers[:, 1], "o", color=color, markersize=5, markeredgecolor="black")
    if bounds is None:
        pts = polygon.vertices if region is None or len(region) < 3 else np.vstack([polygon.vertices, region])
        pts = np.vstack([pts, line_pts])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.15 * D
        bounds = (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad)
    finish_axes(ax, title, bounds)


def legend_handles(kind: GraspKind, *, verdicts: bool, discs: bool) -> list[Line2D | Patch]:
    """Legend entries for the marks :func:`draw_grasp` makes for grasps of ``kind``."""
    finger = COLORS["finger"] if not verdicts else "#555555"
    out: list[Line2D | Patch] = [
        Line2D([], [], marker="o", linestyle="none", color=finger, markeredgecolor="black", label="finger (point contact)"),
        Line2D([], [], marker=r"$\rightarrow$", linestyle="none", color=finger, markersize=10, label="inward normal"),
    ]
    if kind is not GraspKind.FORM_CLOSURE:
        out += [
            Patch(facecolor=COLORS["region"], edgecolor=COLORS["good"], alpha=0.35, label="concurrency region"),
            Line2D([], [], linestyle="--", color=finger, label="normal lines"),
            Line2D([], [], marker="*", linestyle="none", color=finger, markeredgecolor="black", markersize=9,
                   label="their common point"),
        ]
    if kind is GraspKind.LINE:
        out.append(Line2D([], [], color="black", linewidth=2.5, label="line contact (hull edge)"))
    if discs:
        out.append(Patch(facecolor=COLORS["neutral"], edgecolor="black", label="physics finger discs (radius ρ)"))
    if verdicts:
        out += [
            Line2D([], [], marker="o", linestyle="none", color=COLORS["good"], markeredgecolor="black",
                   label="immobile in physics"),
            Line2D([], [], marker="o", linestyle="none", color=COLORS["bad"], markeredgecolor="black",
                   label="moved in physics"),
        ]
    return out


def plot_grasps(
    grasps: GraspSet,
    samples: Sequence[tuple[int, np.ndarray]],
    path: str | Path,
    *,
    verdicts: Sequence[bool | None] | None = None,
    discs: Sequence[np.ndarray | None] | None = None,
    disc_radius: float = 0.0,
    title: str | None = None,
) -> Path:
    """Save a grid of panels, one sampled grasp each.

    Parameters
    ----------
    grasps : GraspSet
    samples : sequence of (region index, fingers (f, 2))
    path : PNG file
    verdicts : optional physics verdict per sample (green: immobile, red: moved)
    """
    P = grasps.polygon
    k = max(1, len(samples))
    ncols = min(4, k)
    nrows = int(np.ceil(k / ncols))
    regions = []
    for idx, _ in samples:
        r = grasps.region(idx)
        regions.append(getattr(r, "vertices", None) if grasps.kind is not GraspKind.FORM_CLOSURE else None)
    # A concurrency region far larger than the part (Fig. 10) squeezes the part into a
    # sliver: add a row of panels zoomed on the part.
    zoom = any(_spread(P, reg) > ZOOM_RATIO for reg in regions)
    rows_per = 2 if zoom else 1
    handles = legend_handles(grasps.kind, verdicts=verdicts is not None, discs=discs is not None and disc_radius > 0)
    per_row = 1 if ncols == 1 else (2 if ncols == 2 else 4)
    legend_rows = 0 if not samples else (len(handles) + per_row - 1) // per_row
    legend_h = 0.15 + 0.22 * legend_rows
    lo, hi = P.vertices.min(axis=0), P.vertices.max(axis=0)
    pad = 0.12 * P.diameter
    part_bounds = (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad)
    # zoom rows as tall as the part's box needs at the panel width
    flat = min(1.0, max(0.25, (part_bounds[3] - part_bounds[1]) / (part_bounds[2] - part_bounds[0])))
    # main rows as tall as their views need at the panel width (a flat part leaves no empty band)
    D = P.diameter
    aspects = []
    for reg in regions:
        pts = P.vertices if reg is None or len(reg) < 3 else np.vstack([P.vertices, reg])
        ext = pts.max(axis=0) - pts.min(axis=0) + 0.3 * D
        aspects.append(float(ext[1] / ext[0]))
    tall = min(1.0, max(0.3, max(aspects, default=1.0)))
    ratios = ([tall, flat] if zoom else [tall]) * nrows
    height = 3.6 * sum(ratios) + 0.55 * len(ratios) + legend_h + (0.5 if title else 0.1)
    fig, axes = plt.subplots(
        nrows * rows_per, ncols, figsize=(3.6 * ncols if ncols > 1 else 4.2, height), squeeze=False,
        gridspec_kw={"height_ratios": ratios},
    )
    axes = axes.ravel()
    if not samples:
        ax = axes[0]
        draw_polygon(ax, P.vertices)
        lo, hi = P.vertices.min(axis=0), P.vertices.max(axis=0)
        pad = 0.15 * P.diameter
        why = "no grasps of this kind" if len(grasps) == 0 else "no grasp sampled (--sample 0)"
        finish_axes(ax, why, (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad))
        ax.text(0.5, 0.5, "no grasps" if len(grasps) == 0 else "none sampled", transform=ax.transAxes,
                ha="center", va="center", fontsize=16, color=COLORS["bad"], weight="bold")
        if title:
            fig.suptitle(title, fontsize=11)
        return save(fig, path)
    grid = axes.reshape(nrows * rows_per, ncols)
    for i in range(nrows * ncols):
        row, col = divmod(i, ncols)
        main = grid[row * rows_per, col]
        close = grid[row * rows_per + 1, col] if zoom else None
        if i >= len(samples):
            main.axis("off")
            if close is not None:
                close.axis("off")
            continue
        idx, fingers = samples[i]
        r = grasps.region(idx)
        line = r.edges[0] if grasps.kind is GraspKind.LINE else None
        v = verdicts[i] if verdicts is not None else None
        status = "" if v is None else (" immobile" if v else " moved")
        common = dict(
            region=regions[i], line_edge=line, verdict=v,
            discs=None if discs is None else discs[i], disc_radius=disc_radius,
        )
        draw_grasp(main, P, np.asarray(fingers), title=f"edges {r.edges}{status}", **common)  # type: ignore[arg-type]
        if close is not None:
            draw_grasp(
                close, P, np.asarray(fingers), title=f"edges {r.edges}: zoom on the part",
                bounds=part_bounds, **common,  # type: ignore[arg-type]
            )
    if title:
        fig.suptitle(title, fontsize=11)
    fig.legend(handles=handles, loc="lower center", ncol=per_row, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, legend_h / height, 1, 1))
    return save(fig, path, layout=False)


#: A sample's drawing gets a zoomed row when its region spreads over more than this
#: many times the part's extent (in x or y).
ZOOM_RATIO = 3.0


def _spread(P: Polygon, region: np.ndarray | None) -> float:
    if region is None or len(region) < 3:
        return 1.0
    pts = np.vstack([P.vertices, region])
    ext = P.vertices.max(axis=0) - P.vertices.min(axis=0)
    full = pts.max(axis=0) - pts.min(axis=0)
    return float(np.max(full / np.maximum(ext, 1e-3 * P.diameter)))
