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


def _segment_points(se: Any, seg: Any, eps: float) -> FloatArray | None:
    """Points of one segment after its start (``None`` for a Move/Close, which add no curve)."""
    if isinstance(seg, (se.Move, se.Close)):
        return None
    if isinstance(seg, se.Line):
        return _xy(seg.end)[None, :]
    if isinstance(seg, se.QuadraticBezier):
        return bezier_points(np.array([_xy(seg.start), _xy(seg.control), _xy(seg.end)]), eps)[1:]
    if isinstance(seg, se.CubicBezier):
        return bezier_points(np.array([_xy(seg.start), _xy(seg.control1), _xy(seg.control2), _xy(seg.end)]), eps)[1:]
    if isinstance(seg, se.Arc):
        if seg.start == seg.end and not seg.sweep:
            return None
        c = _xy(seg.center)
        u = _xy(seg.prx) - c
        v = _xy(seg.pry) - c
        pts = arc_points(c, u, v, float(seg.get_start_t()), float(seg.sweep), eps)
        pts[-1] = _xy(seg.end)
        return pts[1:]
    raise UnreadableOutlineError("<svg>", f"unknown path segment {type(seg).__name__}")


def _flatten_path(se: Any, path: Any, eps: float) -> list[FloatArray]:
    """Rings of a reified svgelements Path, y up (each subpath implicitly closed)."""
    rings: list[FloatArray] = []
    for sub in path.as_subpaths():
        segs = list(sub)
        start = _start(se, segs)
        if start is None:
            continue
        pts = [_xy(start)[None, :]]
        for seg in segs:
            more = _segment_points(se, seg, eps)
            if more is not None:
                pts.append(more)
        ring = np.concatenate(pts) * _FLIP
        if len(ring) > 1 and np.array_equal(ring[-1], ring[0]):
            ring = ring[:-1]
        rings.append(ring)
    return rings


def _start(se: Any, segs: list[Any]) -> Any:
    if not segs:
        return None
    return segs[0].end if isinstance(segs[0], se.Move) else segs[0].start


def _gap(se: Any, path: Any) -> float:
    """Largest distance between the ends of a subpath without ``Z`` (0 when all are closed)."""
    gap = 0.0
    for sub in path.as_subpaths():
        segs = list(sub)
        start = _start(se, segs)
        if start is None or any(isinstance(s, se.Close) for s in segs):
            continue
        end = segs[-1].end
        gap = max(gap, float(np.hypot(*(_xy(end) - _xy(start)))))
    return gap


def _control_size(path: Any) -> float:
    box = path.bbox()
    if box is None:
        return 0.0
    x0, y0, x1, y1 = (float(b) for b in box)
    return max(x1 - x0, y1 - y0)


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
        if not any(not isinstance(s, (se.Move, se.Close)) for s in p):
            continue
        index = len(shapes)
        ident = element.id if getattr(element, "id", None) else f"{kind}#{index}"
        exact = all(isinstance(s, (se.Move, se.Close, se.Line)) for s in p)

        def flatten(eps: float, _p: Any = p) -> list[FloatArray]:
            return _flatten_path(se, _p, eps)

        shapes.append(Shape(index, str(ident), kind, _gap(se, p), flatten, _control_size(p), exact))
    return shapes, skipped
