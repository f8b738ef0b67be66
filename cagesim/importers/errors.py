"""Errors of the importers: each an :class:`OutlineError` (a :class:`~cagesim.errors.UsageError`).

Every error carries the offending values as attributes; the CLI prints its message on one line and
exits with code 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from cagesim.errors import UsageError

__all__ = [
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


class OutlineError(UsageError):
    """A drawing or mask cannot be turned into one simple polygon."""


class MissingExtraError(OutlineError):
    """Reading ``format`` needs ``package``, installed with the ``extra`` of cagesim.

    Examples
    --------
    >>> str(MissingExtraError("SVG", "svgelements"))
    "reading SVG needs the optional package svgelements: pip install 'cagesim[import]'"
    """

    def __init__(self, format: str, package: str, extra: str = "import") -> None:
        self.format = format
        self.package = package
        self.extra = extra
        super().__init__(f"reading {format} needs the optional package {package}: pip install 'cagesim[{extra}]'")


class UnsupportedFormatError(OutlineError):
    """``path`` has a suffix no importer reads (``supported`` lists those that are read)."""

    def __init__(self, path: str | Path, supported: Sequence[str]) -> None:
        self.path = Path(path)
        self.suffix = self.path.suffix.lower()
        self.supported = tuple(supported)
        super().__init__(f"{path}: cannot import {self.suffix or 'a file without suffix'} files (supported: {', '.join(self.supported)})")


class UnreadableOutlineError(OutlineError):
    """``path`` is not a valid file of its format (``reason`` says what the parser found)."""

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{path}: {reason}")


class NoShapeError(OutlineError):
    """``path`` holds no shape an importer can read (``skipped``: what it holds instead, by kind)."""

    def __init__(self, path: str | Path, skipped: dict[str, int] | None = None) -> None:
        self.path = Path(path)
        self.skipped = dict(skipped or {})
        held = ", ".join(f"{n} {k}" for k, n in sorted(self.skipped.items()))
        super().__init__(f"{path}: no closed outline found" + (f" (it holds {held})" if held else " (the file is empty)"))


class ShapeChoiceError(OutlineError):
    """The shape asked for (``choice``) is not in ``path``, or the file has several and none was chosen.

    Attributes
    ----------
    path : Path
    choice : int, str or None
        The index or id asked for (``None``: none was given).
    count : int
        Number of shapes in the file.
    ids : tuple of str
        Their ids, in index order.
    """

    def __init__(self, path: str | Path, choice: int | str | None, count: int, ids: Sequence[str]) -> None:
        self.path = Path(path)
        self.choice = choice
        self.count = count
        self.ids = tuple(ids)
        if choice is None:
            msg = f"{path} holds {count} shapes: choose one with --index K (0 to {count - 1}) or --id NAME (see --list)"
        elif isinstance(choice, int):
            msg = f"{path}: no shape with index {choice} (indices 0 to {count - 1}; see --list)"
        else:
            shown = ", ".join(self.ids[:8]) + (" …" if len(self.ids) > 8 else "")
            msg = f"{path}: no shape with id {choice!r} (ids: {shown}; see --list)"
        super().__init__(msg)


class OpenOutlineError(OutlineError):
    """Shape ``shape`` is an open curve: its ends are ``gap`` apart (more than ``allowed``)."""

    def __init__(self, shape: str, gap: float, allowed: float) -> None:
        self.shape = shape
        self.gap = float(gap)
        self.allowed = float(allowed)
        super().__init__(f"{shape} is not closed: its ends are {self.gap:.6g} apart (at most {self.allowed:.3g} counts as closed)")


class HolesError(OutlineError):
    """Shape ``shape`` has ``holes`` holes (areas ``areas``); a caging part is a simple polygon."""

    def __init__(self, shape: str, holes: int, areas: Sequence[float]) -> None:
        self.shape = shape
        self.holes = int(holes)
        self.areas = tuple(float(a) for a in areas)
        super().__init__(
            f"{shape} has {self.holes} hole(s) (largest area {max(self.areas, default=0.0):.6g}); "
            "the verifier needs a simple polygon: use --outer to take its outer boundary only"
        )


class DisjointPartsError(OutlineError):
    """Shape ``shape`` consists of ``parts`` disjoint regions (areas ``areas``), not one polygon."""

    def __init__(self, shape: str, parts: int, areas: Sequence[float]) -> None:
        self.shape = shape
        self.parts = int(parts)
        self.areas = tuple(float(a) for a in areas)
        super().__init__(
            f"{shape} consists of {self.parts} disjoint regions (areas {', '.join(f'{a:.4g}' for a in self.areas[:4])}"
            f"{' …' if len(self.areas) > 4 else ''}), not one polygon: split the drawing into one shape per part"
        )


class NonSimpleOutlineError(OutlineError):
    """The outline of ``shape`` crosses itself at ``where`` (after ``stage``: flattening or simplification)."""

    def __init__(self, shape: str, stage: str, reason: str, where: tuple[float, float] | None) -> None:
        self.shape = shape
        self.stage = stage
        self.reason = reason
        self.where = where
        at = f" near ({where[0]:.6g}, {where[1]:.6g})" if where is not None else ""
        hint = " (try a smaller --tolerance)" if stage == "simplified" else ""
        super().__init__(f"{shape}: the {stage} outline is not a simple polygon: {reason}{at}{hint}")


class DegenerateOutlineError(OutlineError):
    """The outline of ``shape`` is degenerate after ``stage``: ``vertices`` vertices, ``area``, ``diameter``."""

    def __init__(self, shape: str, stage: str, vertices: int, area: float, diameter: float) -> None:
        self.shape = shape
        self.stage = stage
        self.vertices = int(vertices)
        self.area = float(area)
        self.diameter = float(diameter)
        hint = " (try a smaller --tolerance)" if stage == "simplified" else ""
        super().__init__(
            f"{shape}: the {stage} outline is degenerate ({self.vertices} vertices, area {self.area:.3g}, "
            f"diameter {self.diameter:.3g}){hint}"
        )
