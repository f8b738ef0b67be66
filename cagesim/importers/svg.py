"""SVG drawings → shapes (needs the ``import`` extra: svgelements).

Every shape element (``path``, ``rect``, ``circle``, ``ellipse``, ``polygon``, ``polyline``,
``line``) is one shape, in document order, named by its ``id`` (else ``kind#index``). svgelements
parses the document, resolves ``use`` references, units and CSS, and applies every ``transform``;
the root ``viewBox`` scaling is undone, so coordinates are the drawing's user units (a drawing
made in millimetres with ``viewBox="0 0 100 50"`` gives millimetres), with the y axis flipped to
point up (the part looks as drawn). Lines, quadratic and cubic Béziers and elliptic arcs are
flattened with the bounds of :mod:`.outline`. Each subpath is one ring; a subpath left open whose
ends meet is closed.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from cagesim.importers.errors import MissingExtraError, UnreadableOutlineError
from cagesim.importers.outline import FloatArray, Shape, arc_points, bezier_points

__all__ = ["read_svg", "SUFFIXES"]

SUFFIXES = (".svg",)

_FLIP = np.array([1.0, -1.0])


def _svgelements() -> Any:
    try:
        import svgelements
    except ImportError:
        raise MissingExtraError("SVG", "svgelements") from None
    return svgelements


def _xy(p: Any) -> FloatArray:
    return np.array([float(p.x), float(p.y)])


#: One segment after its start point: ("L", end) | ("B", control points) | ("A", centre, u, v, t0, sweep, end).
Segment = tuple[Any, ...]


def _segments(se: Any, path: Any) -> list[tuple[FloatArray, list[Segment], bool]]:
    """The subpaths of a reified svgelements Path as plain arrays: ``(start, segments, closed)``.

    Read once per shape (svgelements' arc parameters are slow to derive), flattened many times.
    """
    out: list[tuple[FloatArray, list[Segment], bool]] = []
    for sub in path.as_subpaths():
        segs = list(sub)
        if not segs:
            continue
        first = segs[0].end if isinstance(segs[0], se.Move) else segs[0].start
        if first is None:
            continue
        items: list[Segment] = []
        closed = False
        for seg in segs:
            if isinstance(seg, se.Close):
                closed = True
            elif isinstance(seg, se.Move):
                continue
            elif isinstance(seg, se.Line):
                items.append(("L", _xy(seg.end)))
            elif isinstance(seg, se.QuadraticBezier):
                items.append(("B", np.array([_xy(seg.start), _xy(seg.control), _xy(seg.end)])))
            elif isinstance(seg, se.CubicBezier):
                items.append(("B", np.array([_xy(seg.start), _xy(seg.control1), _xy(seg.control2), _xy(seg.end)])))
            elif isinstance(seg, se.Arc):
                if seg.start == seg.end and not seg.sweep:
                    continue
                c = _xy(seg.center)
                items.append(("A", c, _xy(seg.prx) - c, _xy(seg.pry) - c, float(seg.get_start_t()), float(seg.sweep), _xy(seg.end)))
            else:
                raise UnreadableOutlineError("<svg>", f"unknown path segment {type(seg).__name__}")
        out.append((_xy(first), items, closed))
    return out


def _flatten(subpaths: list[tuple[FloatArray, list[Segment], bool]], eps: float) -> list[FloatArray]:
    """Rings of the subpaths, y up (each implicitly closed), curves within ``eps``."""
    rings: list[FloatArray] = []
    for start, items, _ in subpaths:
        pts = [start[None, :]]
        for item in items:
            if item[0] == "L":
                pts.append(item[1][None, :])
            elif item[0] == "B":
                pts.append(bezier_points(item[1], eps)[1:])
            else:
                _, c, u, v, t0, sweep, end = item
                arc = arc_points(c, u, v, t0, sweep, eps)
                arc[-1] = end
                pts.append(arc[1:])
        ring = np.concatenate(pts) * _FLIP
        if len(ring) > 1 and np.array_equal(ring[-1], ring[0]):
            ring = ring[:-1]
        rings.append(ring)
    return rings


def _gap(subpaths: list[tuple[FloatArray, list[Segment], bool]]) -> float:
    """Largest distance between the ends of a subpath without ``Z`` (0 when all are closed)."""
    gap = 0.0
    for start, items, closed in subpaths:
        if closed or not items:
            continue
        last = items[-1]
        end = last[1][-1] if last[0] == "B" else last[-1]
        gap = max(gap, float(np.hypot(*(end - start))))
    return gap


def _control_size(subpaths: list[tuple[FloatArray, list[Segment], bool]]) -> float:
    """``max(width, height)`` of the control points (arcs: their ellipse's bounding square)."""
    pts: list[FloatArray] = []
    for start, items, _ in subpaths:
        pts.append(start[None, :])
        for item in items:
            if item[0] == "L":
                pts.append(item[1][None, :])
            elif item[0] == "B":
                pts.append(item[1])
            else:
                reach = float(np.hypot(*item[2])) + float(np.hypot(*item[3]))
                pts.append(item[1][None, :] + np.array([[-reach, -reach], [reach, reach]]))
    allp = np.concatenate(pts)
    return float((allp.max(axis=0) - allp.min(axis=0)).max())


def read_svg(path: Path, data: bytes) -> tuple[list[Shape], dict[str, int]]:
    """The shapes of an SVG document.

    Parameters
    ----------
    path : Path
        Names the file in errors.
    data : bytes
        Its contents.

    Returns
    -------
    shapes : list of Shape
    skipped : dict
        Elements that are not shapes (text, images), by kind.
    """
    se = _svgelements()
    try:
        svg = se.SVG.parse(io.BytesIO(data), reify=True)
    except Exception as exc:  # noqa: BLE001 - svgelements raises XML, value and attribute errors alike
        raise UnreadableOutlineError(path, f"not a readable SVG document ({type(exc).__name__}: {exc})") from None
    undo = ~se.Matrix(svg.viewbox_transform) if getattr(svg, "viewbox_transform", None) else None
    shapes: list[Shape] = []
    skipped: dict[str, int] = {}
    for element in svg.elements():
        if isinstance(element, (se.SVG, se.Group)):
            continue
        if not isinstance(element, se.Shape):
            kind = type(element).__name__.lower()
            if kind in ("text", "image", "svgtext", "svgimage"):
                skipped[kind.removeprefix("svg")] = skipped.get(kind.removeprefix("svg"), 0) + 1
            continue
        kind = "line" if isinstance(element, se.SimpleLine) else type(element).__name__.lower()
        p = se.Path(element)
        if undo is not None:
            p *= undo
        p.reify()
        subpaths = _segments(se, p)
        if not any(items for _, items, _ in subpaths):
            continue
        index = len(shapes)
        ident = element.id if getattr(element, "id", None) else f"{kind}#{index}"
        exact = all(item[0] == "L" for _, items, _ in subpaths for item in items)

        def flatten(eps: float, _subpaths: list[tuple[FloatArray, list[Segment], bool]] = subpaths) -> list[FloatArray]:
            return _flatten(_subpaths, eps)

        shapes.append(Shape(index, str(ident), kind, _gap(subpaths), flatten, _control_size(subpaths), exact))
    return shapes, skipped
