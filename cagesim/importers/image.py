"""Binary image masks → shapes (Pillow reads the image; contourpy traces it).

The image is made binary first: with an alpha channel that is not fully opaque, a pixel is
foreground when its alpha is ≥ 50 %; otherwise when its luminance is ≥ 50 % (white on black, as
the MPEG-7 shape set). The background is what touches the border: when most border pixels are
foreground the mask is inverted (a black part on white paper).

Each connected foreground region is one shape (``c0``, ``c1`` … by decreasing area), its boundary
traced by marching squares at level ½ between pixel centres (contourpy's filled contours: the
outer ring and the rings of its holes come grouped, so holes are known exactly). Pixel centres are
at integer coordinates, x to the right and y up (row 0 is the top of the picture), one unit per
pixel (``scale`` multiplies). The traced boundary runs within half a pixel of the pixel edges.

contourpy is a C++ library that matplotlib (a dependency of cagesim) already requires; it is
declared in the ``import`` extra all the same.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cagesim.importers.errors import MissingExtraError, UnreadableOutlineError
from cagesim.importers.outline import FloatArray, Shape

__all__ = ["read_image", "binary_mask", "SUFFIXES"]

SUFFIXES = (".png", ".bmp", ".gif", ".tif", ".tiff", ".pbm", ".pgm", ".ppm")


def _contourpy() -> Any:
    try:
        import contourpy
    except ImportError:
        raise MissingExtraError("image masks", "contourpy") from None
    return contourpy


def binary_mask(image: Any) -> NDArray[np.bool_]:
    """The foreground of a Pillow image as an ``(h, w)`` bool array (see the module docstring)."""
    if image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info:
        alpha = np.asarray(image.convert("RGBA"))[:, :, 3]
        if int(alpha.min()) < 255:
            fg = alpha >= 128
            return _background_out(fg)
    fg = np.asarray(image.convert("L")) >= 128
    return _background_out(fg)


def _background_out(fg: NDArray[np.bool_]) -> NDArray[np.bool_]:
    border = np.concatenate([fg[0], fg[-1], fg[1:-1, 0], fg[1:-1, -1]])
    return ~fg if 2 * int(border.sum()) > len(border) else fg


def read_image(path: Path, data: bytes) -> tuple[list[Shape], dict[str, int]]:
    """The connected foreground regions of a mask image, largest first.

    Parameters
    ----------
    path : Path
        Names the file in errors.
    data : bytes
        Its contents (any format Pillow reads; PNG is the one to use).

    Returns
    -------
    shapes : list of Shape
    skipped : dict
        Always empty.
    """
    contourpy = _contourpy()
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(io.BytesIO(data)) as im:
            im.load()
            mask = binary_mask(im)
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise UnreadableOutlineError(path, f"not a readable image ({type(exc).__name__}: {exc})") from None
    h = mask.shape[0]
    z = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2))
    z[1:-1, 1:-1] = mask  # a zero frame closes the regions that touch the border
    gen = contourpy.contour_generator(z=z, name="serial", fill_type=contourpy.FillType.OuterOffset)
    points, offsets = gen.filled(0.5, 1.5)
    regions: list[tuple[float, list[FloatArray]]] = []
    for pts, off in zip(points, offsets):
        xy = np.column_stack([pts[:, 0] - 1.0, (h - 1.0) - (pts[:, 1] - 1.0)])
        rings = [xy[int(a) : int(b) - 1] for a, b in zip(off[:-1], off[1:])]  # contourpy repeats the first point
        outer = rings[0]
        area = 0.5 * abs(float(np.dot(outer[:, 0], np.roll(outer[:, 1], -1)) - np.dot(outer[:, 1], np.roll(outer[:, 0], -1))))
        regions.append((area, rings))
    regions.sort(key=lambda t: -t[0])
    shapes = []
    for i, (_, rings) in enumerate(regions):
        size = float((rings[0].max(axis=0) - rings[0].min(axis=0)).max())

        def flatten(eps: float, _rings: list[FloatArray] = rings) -> list[FloatArray]:
            return [r.copy() for r in _rings]

        kind = "component" if len(rings) == 1 else f"component, {len(rings) - 1} hole(s)"
        shapes.append(Shape(i, f"c{i}", kind, 0.0, flatten, size, exact=True))
    return shapes, {}
