"""Parts from drawings and images: SVG paths, DXF polylines and splines, binary image masks.

Imports numpy, shapely, :mod:`cagesim.errors` and, from ``analytic``, only :class:`analytic.Polygon`
(built last) and the tolerance objects. The format libraries (svgelements, ezdxf, contourpy) are
the ``import`` extra, imported when a file of their format is read; a missing one raises
:class:`MissingExtraError` naming the extra.

One module per format (:mod:`.svg`, :mod:`.dxf`, :mod:`.image`) turns a file into shapes;
:mod:`.outline` flattens one with a bound, checks it is one simple polygon and simplifies it;
:mod:`.part` chooses the shape and writes the polygon file.
"""

from __future__ import annotations

from cagesim.importers.errors import (
    DegenerateOutlineError,
    DisjointPartsError,
    HolesError,
    MissingExtraError,
    NonSimpleOutlineError,
    NoShapeError,
    OpenOutlineError,
    OutlineError,
    ShapeChoiceError,
    UnreadableOutlineError,
    UnsupportedFormatError,
)
from cagesim.importers.part import (
    FORMATS,
    ImportedPart,
    ShapeInfo,
    format_of,
    import_part,
    list_shapes,
    polygon_file_text,
    write_polygon_file,
)

__all__ = [
    "FORMATS",
    "ImportedPart",
    "ShapeInfo",
    "format_of",
    "import_part",
    "list_shapes",
    "polygon_file_text",
    "write_polygon_file",
    "OutlineError",
    "MissingExtraError",
    "UnsupportedFormatError",
    "UnreadableOutlineError",
    "NoShapeError",
    "ShapeChoiceError",
    "OpenOutlineError",
    "HolesError",
    "DisjointPartsError",
    "NonSimpleOutlineError",
    "DegenerateOutlineError",
]
