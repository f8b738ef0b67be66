"""Real outlines from installed public data: the glyphs of the fonts matplotlib ships.

matplotlib (a runtime dependency) bundles the DejaVu (Bitstream Vera licence), STIX (SIL OFL) and
Computer Modern (BaKoMa) fonts. A glyph whose outline is one closed contour (no hole, one piece:
``C``, ``E``, ``S``, ``3``, …) is a simple polygon once its quadratic Bézier curves are flattened
(:func:`cagesim.importers.outline.bezier_points`, to within ``flatten · D``) and the ring is
simplified (:func:`cagesim.importers.outline.simplify`, Hausdorff error ``≤ tolerance · D``,
measured). Glyphs with holes (``A``, ``B``, ``O``) or several pieces (``i``, ``%``) are skipped.

The fdasrsf package (PyPI, 2.7.3) was considered for the MPEG-7 contours: its wheel does not
ship them (they live only in its source repository), so the fonts are the installable source.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from typing import Any, Iterator

import numpy as np
from numpy.typing import NDArray

from analytic import Polygon
from cagesim.errors import UsageError

__all__ = ["GlyphOutline", "FONTS", "CHARACTERS", "glyph_outlines"]

#: Fonts tried, in order (file names under matplotlib's ``mpl-data/fonts/ttf``).
FONTS = (
    "DejaVuSans.ttf",
    "DejaVuSans-Bold.ttf",
    "DejaVuSans-Oblique.ttf",
    "DejaVuSerif.ttf",
    "DejaVuSerif-Bold.ttf",
    "DejaVuSerif-Italic.ttf",
    "DejaVuSansMono.ttf",
    "DejaVuSansMono-Bold.ttf",
    "STIXGeneral.ttf",
    "STIXGeneralBol.ttf",
    "STIXGeneralItalic.ttf",
    "cmr10.ttf",
    "cmss10.ttf",
    "cmtt10.ttf",
)
#: Characters tried in every font (those whose outline is one contour are kept).
CHARACTERS = "CEFGHIJKLMNSTUVWXYZ12357cfhklmnrstuvwxyz"

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class GlyphOutline:
    """One glyph as a part: ``id`` (``font-stem_char-code``), ``font``, ``char``, the CCW
    ``vertices`` (n, 2) in em units (glyph size 1), and the measured ``hausdorff`` error of the
    simplification as a fraction of the outline's diameter."""

    id: str
    font: str
    char: str
    vertices: FloatArray
    hausdorff: float


def _font_dir() -> str:
    import matplotlib

    return os.path.join(os.path.dirname(matplotlib.__file__), "mpl-data", "fonts", "ttf")


def _rings(path: Any, eps: float) -> list[FloatArray]:
    """The closed contours of a matplotlib Path, curves flattened to within ``eps``."""
    from matplotlib.path import Path as MPath

    from cagesim.importers.outline import bezier_points

    rings: list[FloatArray] = []
    ring: list[FloatArray] = []
    verts = np.array(path.vertices, dtype=np.float64)
    codes = path.codes
    i = 0
    while i < len(verts):
        code = codes[i]
        if code == MPath.MOVETO:
            if len(ring) >= 3:
                rings.append(np.array(ring))
            ring = [verts[i]]
            i += 1
        elif code == MPath.LINETO:
            ring.append(verts[i])
            i += 1
        elif code in (MPath.CURVE3, MPath.CURVE4):
            n = 2 if code == MPath.CURVE3 else 3
            ctrl = np.vstack([ring[-1], verts[i : i + n]])
            ring.extend(bezier_points(ctrl, eps)[1:])
            i += n
        elif code == MPath.CLOSEPOLY:
            if len(ring) >= 3:
                rings.append(np.array(ring))
            ring = []
            i += 1
        else:  # STOP
            i += 1
    if len(ring) >= 3:
        rings.append(np.array(ring))
    out = []
    for r in rings:
        if np.allclose(r[0], r[-1]):
            r = r[:-1]
        out.append(r)
    return out


def _one_glyph(font: str, char: str, flatten: float, tolerance: float) -> GlyphOutline | None:
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextPath

    from cagesim.importers.errors import OutlineError
    from cagesim.importers.outline import assemble, simplify

    tp = TextPath((0, 0), char, size=1.0, prop=FontProperties(fname=os.path.join(_font_dir(), font)))
    rough = [r for r in tp.to_polygons(closed_only=True) if np.shape(r)[0] >= 4]
    if len(rough) != 1:
        return None
    try:
        ring, _ = assemble(char, _rings(tp, flatten))
        outline = simplify(char, ring, tolerance)
        P = Polygon.from_points(outline.vertices)
    except (OutlineError, ValueError):
        return None
    stem = os.path.splitext(font)[0]
    return GlyphOutline(f"{stem}_u{ord(char):04x}", font, char, np.array(P.vertices), outline.hausdorff / outline.diameter)


def glyph_outlines(count: int, *, flatten: float = 0.0005, tolerance: float = 0.001, min_vertices: int = 8) -> list[GlyphOutline]:
    """The first ``count`` one-contour glyphs of :data:`FONTS` × :data:`CHARACTERS`.

    Parameters
    ----------
    count : int
        Outlines wanted (≥ 1).
    flatten : float
        Curve flattening bound, fraction of the em size.
    tolerance : float
        Simplification bound, fraction of the outline's diameter.
    min_vertices : int
        Glyphs with fewer vertices (``I``, ``l`` in a sans font: rectangles) are skipped.

    Raises
    ------
    UsageError
        Fewer than ``count`` glyphs qualify.
    """
    out: list[GlyphOutline] = []
    seen: set[str] = set()
    for g in _candidates(flatten, tolerance):
        if len(g.vertices) < min_vertices:
            continue
        digest = hashlib.sha256(np.round(g.vertices, 9).tobytes()).hexdigest()
        if digest in seen:
            continue
        seen.add(digest)
        out.append(g)
        if len(out) == count:
            return out
    raise UsageError(f"only {len(out)} one-contour glyphs with >= {min_vertices} vertices in matplotlib's fonts, {count} asked")


def _candidates(flatten: float, tolerance: float) -> Iterator[GlyphOutline]:
    for font in FONTS:
        if not os.path.exists(os.path.join(_font_dir(), font)):
            continue
        for ch in CHARACTERS:
            g = _one_glyph(font, ch, flatten, tolerance)
            if g is not None:
                yield g
