"""A file → one validated polygon: read, choose a shape, flatten, check, simplify, write.

The only analytic name used is :class:`analytic.Polygon`, built last from the simplified vertices.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import shapely

from analytic import GeometryError, Polygon
from analytic.tolerance import FLOOR, RES, TOL
from cagesim._version import __version__
from cagesim.errors import UsageError
from cagesim.importers import dxf, image, svg
from cagesim.importers.errors import (
    DegenerateOutlineError,
    HolesError,
    NonSimpleOutlineError,
    NoShapeError,
    OpenOutlineError,
    ShapeChoiceError,
    UnsupportedFormatError,
)
from cagesim.importers.outline import FloatArray, Shape, assemble, diameter, extent, simplify

__all__ = ["FORMATS", "ShapeInfo", "ImportedPart", "format_of", "list_shapes", "import_part", "polygon_file_text", "write_polygon_file"]

Reader = Callable[[Path, bytes], tuple[list[Shape], dict[str, int]]]

#: Format name → (suffixes, reader).
FORMATS: dict[str, tuple[tuple[str, ...], Reader]] = {
    "svg": (svg.SUFFIXES, svg.read_svg),
    "dxf": (dxf.SUFFIXES, dxf.read_dxf),
    "image": (image.SUFFIXES, image.read_image),
}

#: Formats whose closed shapes drawn inside a chosen one are its holes (CAD convention).
SEPARATE_HOLES = frozenset({"dxf"})


@dataclass(frozen=True)
class ShapeInfo:
    """One shape of a file, as ``cagesim import --list`` shows it.

    Attributes
    ----------
    index : int
        What ``--index`` takes.
    id : str
        What ``--id`` takes.
    kind : str
    closed : bool
        Whether the file draws it closed.
    gap : float
        Distance between the ends of an open shape (0 when closed; file units).
    rings : int
        Closed rings it consists of (an outline, holes, disjoint pieces).
    bounds : (4,) tuple of float
        ``(xmin, ymin, xmax, ymax)`` of a coarse flattening, file units × scale.
    note : str
    """

    index: int
    id: str
    kind: str
    closed: bool
    gap: float
    rings: int
    bounds: tuple[float, float, float, float]
    note: str = ""


@dataclass(frozen=True)
class ImportedPart:
    """The result of :func:`import_part`.

    Attributes
    ----------
    polygon : analytic.Polygon
        The part, in the file's units × ``scale``.
    source : Path
    sha256 : str
        Hex digest of the file's bytes.
    format : str
        ``svg``, ``dxf`` or ``image``.
    shape : ShapeInfo
        The shape imported.
    shapes : int
        How many shapes the file holds.
    tolerance : float
        Simplification tolerance, fraction of ``D`` (of the flattened outline).
    flatten : float
        Bound on the chord error of the flattening, fraction of ``D`` (0: the shape has no curves,
        or is a traced mask, whose outline is exact).
    hausdorff : float
        Measured Hausdorff distance between the polygon's boundary and the flattened outline
        (units of the polygon).
    diameter : float
        ``D`` of the flattened outline (units of the polygon).
    flattened : (m, 2) float
        The flattened outline the polygon simplifies (units of the polygon; not oriented).
    holes_dropped : int
        Holes left out (only with ``outer=True``).
    pixel : float
        One pixel of a traced mask as a fraction of ``D`` (0 for drawings).
    scale : float
        Factor applied to the file's coordinates.
    """

    polygon: Polygon
    source: Path
    sha256: str
    format: str
    shape: ShapeInfo
    shapes: int
    tolerance: float
    flatten: float
    hausdorff: float
    diameter: float
    flattened: FloatArray
    holes_dropped: int
    pixel: float
    scale: float

    @property
    def hausdorff_relative(self) -> float:
        """:attr:`hausdorff` as a fraction of :attr:`diameter`."""
        return self.hausdorff / self.diameter

    @property
    def flattened_vertices(self) -> int:
        """Vertices of the flattened outline (before simplification)."""
        return len(self.flattened)


def format_of(path: str | Path) -> str:
    """The importer format of ``path`` from its suffix (case-insensitive)."""
    suffix = Path(path).suffix.lower()
    for name, (suffixes, _) in FORMATS.items():
        if suffix in suffixes:
            return name
    raise UnsupportedFormatError(path, [s for suffixes, _ in FORMATS.values() for s in suffixes])


def _read(path: Path) -> tuple[str, bytes, list[Shape], dict[str, int]]:
    fmt = format_of(path)
    data = path.read_bytes()
    shapes, skipped = FORMATS[fmt][1](path, data)
    return fmt, data, shapes, skipped


def _coarse(shape: Shape) -> list[FloatArray]:
    return shape.flatten(RES.flatten_coarse * max(shape.size, FLOOR) if not shape.exact else 1.0)


def _info(shape: Shape, rings: list[FloatArray], scale: float) -> ShapeInfo:
    pts = np.concatenate([r for r in rings if len(r)]) * scale if any(len(r) for r in rings) else np.zeros((1, 2))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    bounds = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    return ShapeInfo(shape.index, shape.id, shape.kind, shape.closed, shape.gap * scale, len(rings), bounds, shape.note)


def _check_scale(scale: float) -> float:
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not (math.isfinite(scale) and scale > 0):
        raise UsageError(f"scale should be a finite number > 0, got {scale!r}")
    return float(scale)


def list_shapes(path: str | Path, *, scale: float = 1.0) -> tuple[list[ShapeInfo], dict[str, int]]:
    """The shapes a file holds (and what it holds that is not read, by kind).

    Raises
    ------
    UnsupportedFormatError, UnreadableOutlineError, MissingExtraError
    """
    scale = _check_scale(scale)
    _, _, shapes, skipped = _read(Path(path))
    return [_info(s, _coarse(s), scale) for s in shapes], skipped


def _choose(path: Path, shapes: list[Shape], index: int | None, shape_id: str | None) -> Shape:
    ids = [s.id for s in shapes]
    if index is not None and shape_id is not None:
        raise UsageError("give the shape by index or by id, not both")
    if index is not None:
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(shapes):
            raise ShapeChoiceError(path, index, len(shapes), ids)
        return shapes[index]
    if shape_id is not None:
        for s in shapes:
            if s.id == shape_id:
                return s
        raise ShapeChoiceError(path, shape_id, len(shapes), ids)
    if len(shapes) > 1:
        raise ShapeChoiceError(path, None, len(shapes), ids)
    return shapes[0]


def _contained(chosen: Shape, ring: FloatArray, shapes: list[Shape], eps: float) -> list[float]:
    """Areas of the other closed shapes drawn inside ``ring`` (holes, in CAD files), flattened to ``eps``."""
    shell = shapely.Polygon(ring)
    areas = []
    for other in shapes:
        if other.index == chosen.index or not other.closed:
            continue
        for r in other.flatten(eps):
            if len(r) >= 3 and shell.contains(shapely.Point(r[0])) and shell.contains(shapely.Polygon(r).representative_point()):
                areas.append(abs(float(shapely.Polygon(r).area)))
                break
    return areas


def import_part(
    path: str | Path,
    *,
    tolerance: float | None = None,
    index: int | None = None,
    shape_id: str | None = None,
    outer: bool = False,
    scale: float = 1.0,
) -> ImportedPart:
    """Import one shape of an SVG, DXF or image file as a simple polygon.

    Parameters
    ----------
    path : str or Path
        ``.svg``, ``.dxf`` or an image mask (``.png`` …); the suffix picks the reader.
    tolerance : float, optional
        Hausdorff error allowed between the polygon and the flattened outline, as a fraction of
        ``D`` (default :attr:`analytic.tolerance.Tolerance.outline`, 1e-3; for a mask at least
        :attr:`~analytic.tolerance.Resolution.mask_pixels` pixels). Curves are flattened to
        :attr:`~analytic.tolerance.Resolution.flatten_share` of it first.
    index, shape_id : optional
        Which shape (see :func:`list_shapes`); needed when the file holds several.
    outer : bool
        Take the outer boundary of a shape with holes (default: refuse it).
    scale : float
        Factor on the file's coordinates (e.g. millimetres per pixel of a mask).

    Returns
    -------
    ImportedPart

    Raises
    ------
    OutlineError
        Its subclasses: a missing extra, an unreadable file, no shape or an ambiguous choice, an
        open curve, holes, disjoint parts, a self-crossing or degenerate outline.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "disc.svg"
    >>> _ = f.write_text('<svg xmlns="http://www.w3.org/2000/svg"><circle cx="0" cy="0" r="10"/></svg>')
    >>> part = import_part(f)
    >>> part.polygon.n, round(part.polygon.diameter, 2), part.hausdorff_relative <= part.tolerance
    (64, 20.0, True)
    """
    T = TOL.outline if tolerance is None else tolerance
    if isinstance(T, bool) or not isinstance(T, (int, float)) or not (0.0 < T < 0.5):
        raise UsageError(f"tolerance should be a fraction of D in (0, 0.5), got {T!r}")
    scale = _check_scale(scale)
    p = Path(path)
    fmt, data, shapes, skipped = _read(p)
    if not shapes:
        raise NoShapeError(p, skipped)
    shape = _choose(p, shapes, index, shape_id)
    coarse = _coarse(shape)
    size = extent(coarse)
    if not size > 0:
        raise DegenerateOutlineError(shape.label, "flattened", sum(len(r) for r in coarse), 0.0, 0.0)
    eps = 0.0 if shape.exact else RES.flatten_share * T * size
    rings = coarse if shape.exact else shape.flatten(eps)
    if shape.gap > T * extent(rings):
        raise OpenOutlineError(shape.label, shape.gap, T * extent(rings))
    ring, holes = assemble(shape.label, rings, outer=outer)
    if fmt in SEPARATE_HOLES:
        inner = _contained(shape, ring, shapes, RES.flatten_share * T * extent([ring]))
        if inner and not outer:
            raise HolesError(shape.label, len(inner), inner)
        holes += len(inner)
    pixel = 1.0 / diameter(ring) if fmt == "image" else 0.0
    if tolerance is None and fmt == "image":
        T = max(T, RES.mask_pixels * pixel)
    outline = simplify(shape.label, ring, T, holes=holes)
    try:
        polygon = Polygon.from_points(outline.vertices * scale)
    except GeometryError as exc:
        if "intersect" in str(exc):
            raise NonSimpleOutlineError(shape.label, "simplified", str(exc), None) from None
        raise DegenerateOutlineError(shape.label, "simplified", len(outline.vertices), 0.0, outline.diameter * scale) from None
    return ImportedPart(
        polygon=polygon,
        source=p,
        sha256=hashlib.sha256(data).hexdigest(),
        format=fmt,
        shape=_info(shape, rings, scale),
        shapes=len(shapes),
        tolerance=float(T),
        flatten=eps / outline.diameter,
        hausdorff=outline.hausdorff * scale,
        diameter=outline.diameter * scale,
        flattened=outline.flattened * scale,
        holes_dropped=outline.holes,
        pixel=pixel,
        scale=scale,
    )


def _toml_string(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)


def _comment(text: str) -> str:
    return " ".join(str(text).split())


def polygon_file_text(part: ImportedPart, *, name: str | None = None) -> str:
    """The polygon file (scenario TOML with only ``[polygon]``) of an imported part, with a header
    recording the source, its hash, the tolerance and the measured error.

    Coordinates are written with ``repr`` (they read back bit for bit).
    """
    s = part.shape
    lines = [
        f"# Polygon file written by `cagesim import` (cagesim {__version__}).",
        f"# source: {_comment(str(part.source))}",
        f"# sha256: {part.sha256}",
        f"# shape: index {s.index} of {part.shapes}, id {_comment(s.id)}, {_comment(s.kind)}" + (f", {_comment(s.note)}" if s.note else ""),
        f"# tolerance: {part.tolerance:.6g} D (Douglas-Peucker); "
        + (f"traced from a mask, one pixel = {part.pixel:.6g} D" if part.format == "image" else f"curves flattened to within {part.flatten:.6g} D"),
        f"# hausdorff error: {part.hausdorff:.6g} = {part.hausdorff_relative:.6g} D (polygon vs flattened outline, D = {part.diameter:.6g})",
        f"# vertices: {part.polygon.n} (flattened outline: {part.flattened_vertices}); holes dropped: {part.holes_dropped}; scale: {part.scale:g}",
        f"name = {_toml_string(name or part.source.stem)}",
        f"description = {_toml_string(f'Imported from {part.source.name} (shape {s.id}).')}",
        "",
        "[polygon]",
        "vertices = [",
    ]
    lines += [f"    [{float(x)!r}, {float(y)!r}]," for x, y in part.polygon.vertices]
    lines.append("]")
    return "\n".join(lines) + "\n"


def write_polygon_file(part: ImportedPart, out: str | Path, *, name: str | None = None) -> Path:
    """Write :func:`polygon_file_text` to ``out`` atomically (a temporary file, then a rename)."""
    target = Path(out)
    text = polygon_file_text(part, name=name)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent if str(target.parent) else ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target
