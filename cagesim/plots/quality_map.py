"""Quality-map pictures: the certified lower and upper rasters side by side (Welle et al.'s heat maps, with bounds).

Colour: the measure (unit in the colour bar); caged pixels in red (clearance ``−∞``: no escape,
energy ``∞``); undecided pixels (gap wider than asked) hatched grey; invalid pixels (the free robot
would overlap the part or another robot) left white. The fixed robots are labelled, the free
robot's given position is a hollow marker.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cagesim.plots.common import COLORS, draw_discs, draw_polygon, finish_axes, new_figure, save

__all__ = ["quality_map_figure"]

_UNITS = {"clearance": "escape clearance (length)", "margin": "free-robot margin (length)", "energy": "escape energy (g · length)"}


def quality_map_figure(vertices: np.ndarray, qmap: Any, path: str | Path, *, labels: Sequence[str] | None = None, title: str | None = None) -> Path:
    """Draw an :class:`analytic.QualityMap`: lower bound (left) and upper bound (right)."""
    from matplotlib.patches import Patch

    fig, axes = new_figure(ncols=2, size=5.0)
    x0, y0, x1, y1 = qmap.bounds
    lo, hi = np.asarray(qmap.lower, float), np.asarray(qmap.upper, float)
    finite = np.concatenate([lo[np.isfinite(lo)], hi[np.isfinite(hi)]])
    vmax = float(np.max(finite)) if finite.size else 1.0
    vmin = min(0.0, float(np.min(finite))) if finite.size else 0.0
    undecided = np.asarray(qmap.undecided, bool)
    caged = np.asarray(qmap.caged, bool)
    fixed = np.delete(np.asarray(qmap.robots, float), qmap.free, axis=0)
    names = list(labels) if labels is not None else [str(i) for i in range(len(qmap.robots))]
    fixed_names = [n for j, n in enumerate(names) if j != qmap.free]
    im = None
    for ax, data, which in ((axes[0], lo, "lower bound"), (axes[1], hi, "upper bound")):
        shown = np.where(np.isfinite(data), data, np.nan)
        im = ax.imshow(shown, origin="lower", extent=(x0, x1, y0, y1), cmap="viridis", vmin=vmin, vmax=vmax, interpolation="nearest")
        if caged.any():
            ax.imshow(np.where(caged, 1.0, np.nan), origin="lower", extent=(x0, x1, y0, y1), cmap="Reds", vmin=0, vmax=1.3, interpolation="nearest")
        if undecided.any():
            ax.contourf(
                np.linspace(x0, x1, qmap.resolution), np.linspace(y0, y1, qmap.resolution), undecided.astype(float),
                levels=[0.5, 1.5], colors="none", hatches=["///"],
            )
        draw_polygon(ax, np.asarray(vertices, float), alpha=0.95)
        draw_discs(ax, fixed, qmap.radius, labels=fixed_names)
        g = np.asarray(qmap.robots, float)[qmap.free]
        ax.plot([g[0]], [g[1]], "o", markerfacecolor="none", markeredgecolor="black", markersize=8)
        handles = [Patch(facecolor=COLORS["bad"], label="caged")] if caged.any() else []
        if undecided.any():
            handles.append(Patch(facecolor="white", edgecolor="grey", hatch="///", label=f"undecided ({int(undecided.sum())} px: gap > target)"))
        handles.append(Patch(facecolor="white", edgecolor="lightgrey", label="invalid (overlap)"))
        ax.legend(handles=handles, loc="upper right", fontsize=7)
        finish_axes(ax, f"{qmap.measure}: certified {which} (free robot {names[qmap.free]})", (x0, y0, x1, y1))
    assert im is not None
    cb = fig.colorbar(im, ax=list(axes), shrink=0.8)
    cb.set_label(_UNITS[qmap.measure])
    if title:
        fig.suptitle(title, fontsize=11)
    return save(fig, path, layout=False)
