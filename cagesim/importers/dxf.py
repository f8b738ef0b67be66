"""DXF drawings → shapes (needs the ``import`` extra: ezdxf).

Each entity of the model space that draws a curve is one shape, in entity order, named by its
handle: ``LWPOLYLINE`` and 2D/3D ``POLYLINE`` (bulges are circular arcs), ``SPLINE``, ``CIRCLE``,
``ELLIPSE`` and ``ARC`` (open: listed, refused when chosen). Coordinates are the drawing's units,
projected on the XY plane; an entity whose plane is not parallel to it is skipped. Lines, arcs and
Bézier segments are flattened with the bounds of :mod:`.outline`; a clamped non-rational spline is
first split exactly into Bézier segments (ezdxf's ``bezier_decomposition``), an unclamped (periodic)
one is sampled over its domain in equal parameter steps from the bound on ``|C''|`` given by the
control points of its second derivative, a rational one is flattened by ezdxf's adaptive
``flattening`` (an estimate, not a bound; the measured simplification error is reported all the same).

In CAD a closed contour drawn inside another is a hole: :func:`cagesim.importers.import_part`
refuses a chosen entity that contains others (unless ``outer``), as it refuses an SVG path with an
inner subpath.

LINE entities are not chained into loops (an outline drawn as separate lines and arcs is skipped:
join it into a polyline in the CAD program).
"""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from cagesim.importers.errors import MissingExtraError, UnreadableOutlineError
from cagesim.importers.outline import FloatArray, Shape, arc_points, bezier_points, bulge_points

__all__ = ["read_dxf", "SUFFIXES"]

SUFFIXES = (".dxf",)

#: Entities read as shapes; any other entity of the model space is counted as skipped.
KINDS = ("LWPOLYLINE", "POLYLINE", "SPLINE", "CIRCLE", "ELLIPSE", "ARC")


def _ezdxf() -> Any:
    try:
        import ezdxf
    except ImportError:
        raise MissingExtraError("DXF", "ezdxf") from None
    return ezdxf


def _planar(extrusion: Any) -> int:
    """+1 / −1 when the extrusion is ±z (the OCS is the WCS, mirrored in x for −1), else 0."""
    x, y, z = (float(c) for c in extrusion)
    n = math.sqrt(x * x + y * y + z * z) or 1.0
    if abs(x) / n < 1e-12 and abs(y) / n < 1e-12:
        return 1 if z > 0 else -1
    return 0


def _ocs(points: FloatArray, sign: int) -> FloatArray:
    return points * np.array([float(sign), 1.0]) if sign < 0 else points


def _size(points: FloatArray) -> float:
    return float((points.max(axis=0) - points.min(axis=0)).max()) if len(points) else 0.0


def _gap(points: FloatArray) -> float:
    return float(np.hypot(*(points[-1] - points[0]))) if len(points) > 1 else 0.0


def _polyline(e: Any, sign: int) -> tuple[Callable[[float], list[FloatArray]], float, float, bool]:
    if e.dxftype() == "LWPOLYLINE":
        xyb = np.array([tuple(p) for p in e.get_points("xyb")], float).reshape(-1, 3)
        closed = bool(e.closed)
    else:
        xyb = np.array([(v.dxf.location[0], v.dxf.location[1], v.dxf.get("bulge", 0.0)) for v in e.vertices], float).reshape(-1, 3)
        closed = bool(e.is_closed)
    pts, bulges = _ocs(xyb[:, :2], sign), xyb[:, 2] * (1.0 if sign > 0 else -1.0)
    gap = 0.0 if closed else _gap(pts)
    if not closed and len(pts) > 2 and gap == 0.0:
        pts, bulges = pts[:-1], bulges[:-1]
    exact = not bool(np.any(bulges))

    def flatten(eps: float) -> list[FloatArray]:
        return [bulge_points(pts, bulges, True, eps)]

    return flatten, _size(pts), gap, exact


def _second_derivative_bound(ctrl: FloatArray, knots: FloatArray, degree: int) -> float:
    """``max |C''|`` of a non-rational B-spline: the largest control point of its second derivative
    (a B-spline too, whose curve lies in their convex hull)."""
    P, u, p = ctrl, knots, degree
    for _ in range(2):
        if p < 1 or len(P) < 2:
            return 0.0
        span = u[p + 1 : p + len(P)] - u[1 : len(P)]
        P = np.where(span[:, None] > 0, p * np.diff(P, axis=0) / np.where(span > 0, span, 1.0)[:, None], 0.0)
        u, p = u[1:-1], p - 1
    return float(np.hypot(*P.T).max()) if len(P) else 0.0


def _spline(e: Any) -> tuple[Callable[[float], list[FloatArray]], float, float, bool]:
    ct = e.construction_tool()
    p = int(ct.degree)
    ctrl = np.array([tuple(c)[:2] for c in ct.control_points], float)
    knots = np.array(ct.knots(), float)
    lo, hi = float(knots[p]), float(knots[len(ctrl)])  # the curve's domain (all of it when clamped)
    pieces: list[FloatArray] | None = None
    if not ct.is_rational and ct.is_clamped:
        pieces = [np.array([tuple(c)[:2] for c in piece], float) for piece in ct.bezier_decomposition()]
    ends = np.array([tuple(ct.point(lo))[:2], tuple(ct.point(hi))[:2]], float)
    gap = _gap(ends)

    def flatten(eps: float) -> list[FloatArray]:
        if pieces is not None:  # exact Bézier pieces, each flattened with its own bound
            pts = np.concatenate([pieces[0][:1]] + [bezier_points(c, eps)[1:] for c in pieces])
        elif not ct.is_rational:  # unclamped (periodic): equal steps from the global bound on |C''|
            bound = _second_derivative_bound(ctrl, knots, p)
            n = max(len(ctrl), math.ceil((hi - lo) * math.sqrt(bound / (8.0 * eps))))
            pts = np.array([tuple(c)[:2] for c in ct.points(np.linspace(lo, hi, n + 1))], float)
        else:  # rational: ezdxf's adaptive flattening (an estimate; the measured error is reported)
            pts = np.array([tuple(c)[:2] for c in ct.flattening(eps, segments=8)], float)
        if len(pts) > 1 and float(np.hypot(*(pts[-1] - pts[0]))) <= eps:
            pts = pts[:-1]
        return [pts]

    return flatten, _size(ctrl), gap, False


def _conic(e: Any, sign: int) -> tuple[Callable[[float], list[FloatArray]], float, float, bool]:
    kind = e.dxftype()
    if kind in ("CIRCLE", "ARC"):
        c = _ocs(np.array([tuple(e.dxf.center)[:2]], float), sign)[0]
        r = float(e.dxf.radius)
        u, v = np.array([r * sign, 0.0]), np.array([0.0, r])  # the OCS of extrusion −z mirrors x
        if kind == "CIRCLE":
            t0, sweep = 0.0, 2.0 * math.pi
        else:
            a0, a1 = math.radians(float(e.dxf.start_angle)), math.radians(float(e.dxf.end_angle))
            t0, sweep = a0, (a1 - a0) % (2.0 * math.pi) or 2.0 * math.pi
    else:  # ELLIPSE, in world coordinates
        c = np.array(tuple(e.dxf.center)[:2], float)
        major = np.array(tuple(e.dxf.major_axis), float)
        normal = np.array(tuple(e.dxf.extrusion), float)
        minor3 = np.cross(normal / np.linalg.norm(normal), major) * float(e.dxf.ratio)
        u, v = major[:2], minor3[:2]
        t0 = float(e.dxf.start_param)
        sweep = (float(e.dxf.end_param) - t0) % (2.0 * math.pi) or 2.0 * math.pi
    full = abs(sweep - 2.0 * math.pi) < 1e-12
    ends = arc_points(c, u, v, t0, sweep, math.inf)[[0, -1]]
    gap = 0.0 if full else _gap(ends)

    def flatten(eps: float) -> list[FloatArray]:
        pts = arc_points(c, u, v, t0, sweep, eps)
        return [pts[:-1] if full else pts]

    size = 2.0 * max(float(np.hypot(*u)), float(np.hypot(*v)))
    return flatten, size, gap, False


def read_dxf(path: Path, data: bytes) -> tuple[list[Shape], dict[str, int]]:
    """The shapes of a DXF drawing's model space.

    Parameters
    ----------
    path : Path
        Names the file in errors.
    data : bytes
        Its contents (ASCII or binary DXF).

    Returns
    -------
    shapes : list of Shape
    skipped : dict
        Entities that are not read, by DXF type (``LINE``, ``TEXT`` …; ``… (not in XY)`` for tilted ones).
    """
    ezdxf = _ezdxf()
    try:
        if data[:22] == b"AutoCAD Binary DXF\r\n\x1a\x00":
            doc = ezdxf.read(io.BytesIO(data))  # pragma: no cover - binary DXF is rare
        else:
            from ezdxf import recover

            doc, _ = recover.read(io.BytesIO(data))
    except Exception as exc:  # noqa: BLE001 - ezdxf raises structure, value and IO errors alike
        raise UnreadableOutlineError(path, f"not a readable DXF drawing ({type(exc).__name__}: {exc})") from None
    shapes: list[Shape] = []
    skipped: dict[str, int] = {}
    for e in doc.modelspace():
        kind = e.dxftype()
        if kind not in KINDS or (kind == "POLYLINE" and not (e.is_2d_polyline or e.is_3d_polyline)):
            skipped[kind] = skipped.get(kind, 0) + 1
            continue
        sign = _planar(e.dxf.get("extrusion", (0.0, 0.0, 1.0)))
        if sign == 0:
            skipped[f"{kind} (not in XY)"] = skipped.get(f"{kind} (not in XY)", 0) + 1
            continue
        if kind in ("LWPOLYLINE", "POLYLINE"):
            flatten, size, gap, exact = _polyline(e, sign)
        elif kind == "SPLINE":
            flatten, size, gap, exact = _spline(e)
        else:
            flatten, size, gap, exact = _conic(e, sign)
        layer = str(e.dxf.get("layer", "0"))
        shapes.append(Shape(len(shapes), str(e.dxf.handle), kind, gap, flatten, size, exact, note=f"layer {layer}"))
    return shapes, skipped
