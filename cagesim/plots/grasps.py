"""Pictures of immobilizing grasps: the polygon, finger positions with their normals,
the concurrency region of 2nd-order / line grasps, the line contact, the physics verdict."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.patches import Polygon as PolygonPatch

from analytic import GraspKind, GraspSet, Polygon, contacts
from cagesim.plots.common import (
    COLORS,
    draw_discs,
    draw_polygon,
    finish_axes,
    new_figure,
    save,
)

__all__ = ["draw_grasp", "plot_grasps"]


def draw_grasp(ax, polygon: Polygon, fingers: np.ndarray, *, region: np.ndarray | None = None, line_edge: int | None = None, verdict: bool | None = None, title: str | None = None, discs: np.ndarray | None = None, disc_radius: float = 0.0) -> None:  # noqa: ANN001
    """Draw one grasp on ``ax``: fingers (dots), inward normals (arrows), optional region and line."""
    draw_polygon(ax, polygon.vertices)
    D = polygon.diameter
    if region is not None and len(region) >= 3:
        ax.add_patch(PolygonPatch(region, closed=True, facecolor=COLORS["region"], edgecolor=COLORS["good"], alpha=0.35, linewidth=0.8))
    if line_edge is not None:
        V = polygon.vertices
        a, b = V[line_edge], V[(line_edge + 1) % polygon.n]
        d = (b - a) / np.linalg.norm(b - a)
        ax.plot(*np.array([a - 0.3 * D * d, b + 0.3 * D * d]).T, color="black", linewidth=2.5)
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
            ax.plot([c.point[0], p[0]], [c.point[1], p[1]], "--", color=color, linewidth=0.8, alpha=0.8)
        ax.plot([p[0]], [p[1]], "*", color=color, markersize=9, markeredgecolor="black")
    for c in cs:
        a, n = np.array(c.point), np.array(c.normal)
        ax.annotate("", xy=a + 0.18 * D * n, xytext=a, arrowprops=dict(arrowstyle="->", color=color, lw=1.2))
    ax.plot(fingers[:, 0], fingers[:, 1], "o", color=color, markersize=5, markeredgecolor="black")
    pts = polygon.vertices if region is None or len(region) < 3 else np.vstack([polygon.vertices, region])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.15 * D
    finish_axes(ax, title, (lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad))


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
    k = max(1, len(samples))
    ncols = min(4, k)
    nrows = int(np.ceil(k / ncols))
    fig, axes = new_figure(ncols, 3.6, nrows)
    axes = np.atleast_1d(axes)
    P = grasps.polygon
    for i, ax in enumerate(axes):
        if i >= len(samples):
            ax.axis("off")
            continue
        idx, fingers = samples[i]
        r = grasps.region(idx)
        region = getattr(r, "vertices", None) if grasps.kind is not GraspKind.FORM_CLOSURE else None
        line = r.edges[0] if grasps.kind is GraspKind.LINE else None
        v = verdicts[i] if verdicts is not None else None
        status = "" if v is None else (" immobile" if v else " moved")
        draw_grasp(
            ax,
            P,
            np.asarray(fingers),
            region=region,
            line_edge=line,
            verdict=v,
            title=f"edges {r.edges}{status}",
            discs=None if discs is None else discs[i],
            disc_radius=disc_radius,
        )
    if title:
        fig.suptitle(title, fontsize=11)
    return save(fig, path)
