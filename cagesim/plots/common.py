"""Drawing helpers shared by every plot module."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Sequence

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from matplotlib.patches import Polygon as PolygonPatch

__all__ = ["new_figure", "save", "draw_polygon", "draw_discs", "draw_shapely", "finish_axes", "COLORS"]

#: Colours used consistently across pictures.
COLORS = {
    "polygon": "#4a5a70",
    "polygon_fill": "#c9d3e0",
    "robot": "#d1495b",
    "robot_c": "#2e86ab",
    "region": "#66bb6a",
    "x0": "#222222",
    "finger": "#d1495b",
    "good": "#2e7d32",
    "bad": "#c62828",
    "neutral": "#9e9e9e",
}


def new_figure(ncols: int = 1, size: float = 5.0, nrows: int = 1) -> tuple[Figure, Any]:
    """A figure with ``nrows × ncols`` square axes of ``size`` inches."""
    fig, axes = plt.subplots(nrows, ncols, figsize=(size * ncols, size * nrows), squeeze=False)
    return fig, axes[0, 0] if nrows * ncols == 1 else axes.ravel()


def save(fig: Figure, path: str | Path, dpi: int = 130, *, layout: bool = True) -> Path:
    """Save ``fig`` as PNG at ``path`` (parent folders created) and close it
    (``layout=False``: the caller has laid the figure out already)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    if layout:
        fig.tight_layout()
        fig.savefig(p, dpi=dpi)
    else:
        fig.savefig(p, dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return p


def draw_polygon(ax: Axes, vertices: np.ndarray, *, fill: bool = True, alpha: float = 1.0, **kw: Any) -> None:
    """Draw a closed polygon ``(n, 2)``."""
    kw.setdefault("edgecolor", COLORS["polygon"])
    kw.setdefault("facecolor", COLORS["polygon_fill"] if fill else "none")
    kw.setdefault("linewidth", 1.2)
    ax.add_patch(PolygonPatch(np.asarray(vertices), closed=True, alpha=alpha, **kw))


def draw_discs(ax: Axes, centers: Iterable[Sequence[float] | np.ndarray], radius: float, *, labels: Sequence[str] | None = None, color: str | None = None, point_size: float = 5.0) -> None:
    """Draw robots: discs of ``radius`` (a dot when ``radius`` is 0), optionally labelled."""
    color = color or COLORS["robot"]
    for i, c in enumerate(centers):
        if radius > 0:
            ax.add_patch(Circle((float(c[0]), float(c[1])), radius, facecolor=color, edgecolor="black", alpha=0.85, linewidth=0.8))
        else:
            ax.plot([c[0]], [c[1]], "o", color=color, markersize=point_size, markeredgecolor="black")
        if labels is not None and i < len(labels):
            ax.annotate(labels[i], (float(c[0]), float(c[1])), textcoords="offset points", xytext=(5, 5), fontsize=10, weight="bold")


def draw_shapely(ax: Axes, geom: Any, **kw: Any) -> None:
    """Draw a shapely (Multi)Polygon with holes, filled."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    if geom is None or geom.is_empty:
        return
    polys = getattr(geom, "geoms", [geom])
    for poly in polys:
        if poly.geom_type != "Polygon":
            continue
        verts: list[np.ndarray] = []
        codes: list[np.ndarray] = []
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)
            c = np.full(len(xy), MplPath.LINETO)
            c[0] = MplPath.MOVETO
            c[-1] = MplPath.CLOSEPOLY
            verts.append(xy)
            codes.append(c)
        ax.add_patch(PathPatch(MplPath(np.concatenate(verts), np.concatenate(codes)), **kw))


def finish_axes(ax: Axes, title: str | None = None, bounds: Sequence[float] | None = None) -> None:
    """Equal aspect, optional bounds ``(xmin, ymin, xmax, ymax)``, title, light grid."""
    ax.set_aspect("equal")
    if bounds is not None:
        ax.set_xlim(bounds[0], bounds[2])
        ax.set_ylim(bounds[1], bounds[3])
    else:
        ax.autoscale_view()
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.25)
