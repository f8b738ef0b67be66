"""``cagesim import``: a part from an SVG or DXF drawing or a binary image mask, as a polygon file."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

from cagesim.cli.console import console, err_console, print_json, table
from cagesim.errors import UsageError
from cagesim.importers import ImportedPart, import_part, list_shapes, polygon_file_text, write_polygon_file

__all__ = ["register", "run"]


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a fraction of D in (0, 0.5), got {text!r}") from None
    if not (math.isfinite(value) and 0.0 < value < 0.5):
        raise argparse.ArgumentTypeError(f"expected a fraction of D in (0, 0.5), got {text}")
    return value


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text}")
    return value


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "import",
        help="import a part from an SVG or DXF drawing or an image mask as a polygon file",
        description=(
            "Read one closed shape of an SVG drawing (paths and basic shapes, transforms applied), a "
            "DXF drawing (closed LWPOLYLINE/POLYLINE with bulges, SPLINE, CIRCLE, ELLIPSE) or a binary "
            "image mask (PNG; boundary traced by marching squares), flatten its curves, simplify the "
            "outline (Douglas-Peucker) to within --tolerance × D and write it as a polygon file that "
            "every command reading a polygon accepts. The measured Hausdorff error is reported. "
            "Holes, open curves, self-crossing or degenerate outlines are refused (exit 2). "
            "Without --out the polygon file is printed on stdout and the summary on stderr. "
            "Needs the optional extra: pip install 'cagesim[import]'."
        ),
    )
    p.add_argument("file", type=Path, help="drawing or mask: .svg, .dxf, .png (or another image format)")
    p.add_argument("--out", type=Path, metavar="POLYGON.toml", help="polygon file to write (default: print it on stdout)")
    p.add_argument("--tolerance", type=_fraction, metavar="T", help="Hausdorff error allowed, fraction of D (default 0.001; masks: at least 1 pixel)")
    choice = p.add_mutually_exclusive_group()
    choice.add_argument("--index", type=int, metavar="K", help="the shape to import, by index (see --list)")
    choice.add_argument("--id", metavar="NAME", help="the shape to import, by id (SVG id, DXF handle, mask cK)")
    p.add_argument("--outer", action="store_true", help="take the outer boundary of a shape with holes (default: refuse it)")
    p.add_argument("--scale", type=_positive, default=1.0, metavar="S", help="multiply coordinates by S (e.g. mm per pixel; default 1)")
    p.add_argument("--name", metavar="NAME", help="name recorded in the polygon file (default: the file's stem)")
    p.add_argument("--list", action="store_true", help="list the shapes of the file and exit")
    p.add_argument("--json", action="store_true", help="print JSON on stdout")
    p.set_defaults(func=run)
    return p


def _summary(part: ImportedPart, out: Path | None, seconds: float) -> dict[str, Any]:
    P = part.polygon
    return {
        "source": str(part.source),
        "sha256": part.sha256,
        "format": part.format,
        "shape": part.shape,
        "shapes": part.shapes,
        "tolerance": part.tolerance,
        "flatten": part.flatten,
        "hausdorff": part.hausdorff,
        "hausdorff_relative": part.hausdorff_relative,
        "diameter": part.diameter,
        "flattened_vertices": part.flattened_vertices,
        "vertices": P.n,
        "area": P.area,
        "holes_dropped": part.holes_dropped,
        "pixel": part.pixel,
        "scale": part.scale,
        "seconds": seconds,
        "out": str(out) if out else None,
        "polygon": P.vertices,
    }


def _list(args: argparse.Namespace) -> int:
    shapes, skipped = list_shapes(args.file, scale=args.scale)
    if args.json:
        print_json({"source": str(args.file), "shapes": shapes, "skipped": skipped})
        return 0
    rows = [
        [s.index, s.id, s.kind, "yes" if s.closed else f"gap {s.gap:.3g}", s.rings, f"{s.bounds[0]:.4g},{s.bounds[1]:.4g}", f"{s.bounds[2] - s.bounds[0]:.4g}x{s.bounds[3] - s.bounds[1]:.4g}", s.note]
        for s in shapes
    ]
    cols = ["index", "id", "kind", "closed", "rings", "xmin,ymin", "size", "note"]
    if not any(s.note for s in shapes):
        cols, rows = cols[:-1], [r[:-1] for r in rows]
    console.print(table(f"shapes of {args.file.name}", cols, rows))
    if skipped:
        console.print("not read: " + ", ".join(f"{n} {k}" for k, n in sorted(skipped.items())))
    return 0


def run(args: argparse.Namespace) -> int:
    if args.list:
        if args.out or args.index is not None or args.id is not None or args.outer:
            raise UsageError("--list takes no --out, --index, --id or --outer")
        return _list(args)
    t0 = time.perf_counter()
    part = import_part(args.file, tolerance=args.tolerance, index=args.index, shape_id=args.id, outer=args.outer, scale=args.scale)
    seconds = time.perf_counter() - t0
    if args.out:
        write_polygon_file(part, args.out, name=args.name)
    summary = _summary(part, args.out, seconds)
    if args.json:
        print_json(summary)
        return 0
    if not args.out:
        sys.stdout.write(polygon_file_text(part, name=args.name))
        sys.stdout.flush()
    s = part.shape
    rows = [[f"{s.index} {s.id}", part.flattened_vertices, part.polygon.n, part.tolerance, part.hausdorff_relative, part.diameter, round(seconds, 3)]]
    cols = ["shape", "flattened", "vertices", "tol / D", "error / D", "D", "seconds"]
    out_console = console if args.out else err_console
    out_console.print(table(f"{args.file.name} ({part.format}, {part.shapes} shape(s))", cols, rows))
    if part.holes_dropped:
        out_console.print(f"{part.holes_dropped} hole(s) left out (--outer)")
    if args.out:
        console.print(f"polygon file: {args.out}")
    return 0
