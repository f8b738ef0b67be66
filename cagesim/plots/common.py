"""Drawing helpers shared by every plot module."""

from __future__ import annotations

import math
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

__all__ = ["new_figure", "save", "wrap", "robot_handle", "draw_polygon", "draw_discs", "draw_shapely", "finish_axes", "figure_problems", "COLORS", "MAY_CLIP"]

#: ``artist.set_gid(MAY_CLIP)``: the artist may run past its axes on purpose (an unbounded
#: region, a field arrow drawn to the frame); :func:`figure_problems` then leaves it alone.
MAY_CLIP = "cagesim-may-clip"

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
    """Save ``fig`` as PNG at ``path`` (parent folders created), cropped to what is drawn,
    and close it (``layout=False``: the caller has laid the figure out already)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    if layout:
        fig.tight_layout()
    # cropped to what is drawn (figure_problems checks that nothing needs the crop to be seen)
    fig.savefig(p, dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return p


def wrap(text: str, width_inches: float, fontsize: float = 10.0) -> str:
    """``text`` broken into lines that fit ``width_inches`` at ``fontsize`` points (titles that
    would run past the figure's edges otherwise)."""
    import textwrap

    chars = max(12, int(0.9 * width_inches * 72.0 / (0.62 * fontsize)))
    return "\n".join(textwrap.fill(line, chars) for line in text.split("\n"))


def robot_handle(radius: float, labels: Sequence[str] | None = None, *, color: str | None = None, what: str = "robots") -> Any:
    """Legend entry for robots drawn by :func:`draw_discs` (names and radius in the label)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    names = f" {', '.join(labels)}" if labels else ""
    label = f"{what}{names} (r = {radius:.3g})"
    if radius > 0:
        return Patch(facecolor=color or COLORS["robot"], edgecolor="black", alpha=0.85, label=label)
    return Line2D([], [], marker="o", linestyle="none", color=color or COLORS["robot"], markeredgecolor="black", label=label)



def placed(local: np.ndarray, pose: Sequence[float] | np.ndarray) -> np.ndarray:
    """The part's vertices ``local`` (relative to its centroid, ``(n, 2)``) placed at pose ``(x, y, θ)``."""
    x, y, t = (float(v) for v in pose)
    c, s = math.cos(t), math.sin(t)
    return np.c_[c * local[:, 0] - s * local[:, 1] + x, s * local[:, 0] + c * local[:, 1] + y]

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
            # at the disc's upper-right rim, pushed out: the label never covers the disc
            rim = radius * np.sqrt(0.5)
            ax.annotate(labels[i], (float(c[0]) + rim, float(c[1]) + rim), textcoords="offset points", xytext=(3, 3), fontsize=10,
                        weight="bold", va="bottom", ha="left")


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


def _text_of(artist: Any) -> str:
    get = getattr(artist, "get_text", None)
    return repr(get()) if get else type(artist).__name__


def figure_problems(fig: Figure, *, slack: float = 1.5) -> list[str]:
    """What a reader of the saved picture would see as broken, one line each.

    * a legend with no entry (matplotlib draws an empty box and warns);
    * a title, suptitle, axis label, text, annotation or legend that sticks out of the
      figure (cut off in the PNG) — nothing may rely on ``bbox_inches="tight"`` to be seen;
    * a text or annotation placed in data coordinates that sticks out of its axes (a robot's
      label half over the frame);
    * a drawn shape (patch, line, collection, image) in data coordinates that runs past the
      axes' view, so the picture cuts it off (unless its gid is :data:`MAY_CLIP`).

    Parameters
    ----------
    fig : matplotlib Figure
        Drawn here (Agg) as it would be saved.
    slack : float
        Pixels an extent may pass a border by (antialiasing, line widths).

    Returns
    -------
    list of str
        Empty when the figure is clean.
    """
    from matplotlib.collections import Collection
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.text import Text
    from matplotlib.transforms import Bbox

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    out: list[str] = []
    W, H = fig.bbox.width, fig.bbox.height

    def outside(box: Any, frame: Any) -> bool:
        return bool(box.x0 < frame.x0 - slack or box.y0 < frame.y0 - slack or box.x1 > frame.x1 + slack or box.y1 > frame.y1 + slack)

    legends: list[tuple[Any, Any]] = [(None, leg) for leg in fig.legends]
    legends += [(ax, ax.get_legend()) for ax in fig.axes if ax.get_legend() is not None]
    for ax, leg in legends:
        where = f"axes {ax.get_title()!r}" if ax is not None else "figure"
        if not [t for t in leg.get_texts() if t.get_text()]:
            out.append(f"{where}: empty legend")
        box = leg.get_window_extent(renderer)
        if outside(box, fig.bbox):
            out.append(f"{where}: legend outside the figure ({box.x0:.0f}..{box.x1:.0f} x {box.y0:.0f}..{box.y1:.0f} px of {W:.0f} x {H:.0f})")
    texts: list[tuple[Any, Text]] = []
    sup = getattr(fig, "_suptitle", None)
    if sup is not None and sup.get_text():
        texts.append((None, sup))
    texts += [(None, t) for t in fig.texts if t.get_text() and t is not sup]
    for ax in fig.axes:
        own = [ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None), ax.xaxis.label, ax.yaxis.label]
        texts += [(ax, t) for t in own if t is not None and t.get_text() and t.get_visible()]
        texts += [(ax, t) for t in ax.texts if t.get_text() and t.get_visible()]
    for ax, t in texts:
        box = t.get_window_extent(renderer)
        if box.width == 0 and box.height == 0:
            continue
        if outside(box, fig.bbox):
            kind = "title" if ax is not None and t is ax.title or t is sup else "text"
            out.append(f"{kind} {_text_of(t)} outside the figure ({box.x0:.0f}..{box.x1:.0f} x {box.y0:.0f}..{box.y1:.0f} px of {W:.0f} x {H:.0f})")
        elif ax is not None and t in ax.texts and _text_in_data(t, ax) and outside(box, ax.bbox):
            out.append(f"axes {ax.get_title()!r}: text {_text_of(t)} sticks out of the axes")
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison and not ax.get_children():
            continue
        xlim, ylim = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        frame = Bbox.from_extents(xlim[0], ylim[0], xlim[1], ylim[1])
        to_px = ax.transData
        view_px = ax.bbox
        for art in [*ax.patches, *ax.lines, *ax.collections, *ax.images]:
            if not art.get_visible() or art.get_gid() == MAY_CLIP or not _in_data(art, ax):
                continue
            box = _data_extent(art, ax, (Patch, Line2D, Collection, AxesImage))
            if box is None:
                continue
            px = Bbox(to_px.transform(box.get_points()))
            if outside(px, view_px):
                label = str(art.get_label() or "")
                label = label if label and not label.startswith("_") else type(art).__name__
                out.append(
                    f"axes {ax.get_title()!r}: {label} runs past the axes (data {box.x0:.3g}..{box.x1:.3g} x "
                    f"{box.y0:.3g}..{box.y1:.3g}, view {frame.x0:.3g}..{frame.x1:.3g} x {frame.y0:.3g}..{frame.y1:.3g})"
                )
    return out


def _in_data(artist: Any, ax: Axes) -> bool:
    """The artist is placed in ``ax``'s data coordinates (not axes or figure fractions)."""
    tr = artist.get_transform()
    return bool(tr is ax.transData or tr.contains_branch(ax.transData))  # not ==: affine transforms compare by matrix


def _text_in_data(t: Any, ax: Axes) -> bool:
    """A text (or annotation) anchored at a point in ``ax``'s data coordinates."""
    from matplotlib.text import Annotation

    if isinstance(t, Annotation):
        return bool(t.xycoords == "data" or t.xycoords is ax.transData)
    return _in_data(t, ax)


def _data_extent(art: Any, ax: Axes, kinds: tuple[type, ...]) -> Any:
    """Bounding box (data coordinates) of what ``art`` draws; None when it draws nothing."""
    from matplotlib.collections import Collection
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D
    from matplotlib.transforms import Bbox

    if isinstance(art, AxesImage):
        x0, x1, y0, y1 = art.get_extent()
        return Bbox.from_extents(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))
    if isinstance(art, Line2D):
        xy = np.asarray(art.get_xydata(), dtype=float).reshape(-1, 2)
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) == 0:
            return None
        return Bbox.from_extents(*xy.min(axis=0), *xy.max(axis=0))
    if isinstance(art, Collection):
        box = art.get_datalim(ax.transData)
        if not np.isfinite(box.get_points()).all():
            return None
        return None if box.width == 0 and box.height == 0 and np.asarray(art.get_offsets()).size == 0 else box
    path = art.get_path()
    if len(path.vertices) == 0:
        return None
    verts = art.get_patch_transform().transform(path.vertices)
    verts = verts[np.isfinite(verts).all(axis=1)]
    if len(verts) == 0:
        return None
    return Bbox.from_extents(*verts.min(axis=0), *verts.max(axis=0))
