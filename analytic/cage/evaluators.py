"""The slice evaluator seam: one orientation slice → its configuration obstacles and free cells.

Every search of :mod:`analytic.cage` asks the same question of a slice ``[θ₀, θ₁]`` in a mode
(``"over"`` / ``"under"``, see :mod:`.slices`): what is forbidden there, and what are the
connected components of what is left? A :class:`SliceEvaluator` answers it:

* :meth:`SliceEvaluator.forbidden` — the union of the configuration obstacles (the bottleneck
  searches of :mod:`.sublevel` triangulate its complement);
* :meth:`SliceEvaluator.cells` — a :class:`SliceCells`: that union, the bounded free cells (the
  holes of the union, minus what lies inside them) and the filled outer obstacles whose
  outside is the unbounded cell (:class:`~analytic.cage.slices.SliceGraph` links them).

Both take ``extra`` (per-robot extra erosion / growth, for proofs that hold for every robot
within that distance) and ``fixed`` (the first ``fixed`` robots' union, with the obstacles',
is cached on the :class:`~analytic.cage.part.Part`: cage regions and energy maps vary the last
robot only).

:class:`ReferenceEvaluator` is the implementation every verdict so far was computed with
(shapely unions of rotated, pre-turned part shapes), and the default. :class:`~analytic.cage.fast.FastEvaluator`
(``"fast"``) computes the same cells with the unions that cannot form a hole skipped or deferred;
it gives the reference verdicts on the corpus of ``tests/analytic/test_cage_evaluators.py``, which
runs every registered evaluator, but on the benchmark queries (where a slice's pieces nearly always
overlap in one component) it is no faster, so it is not the default. :func:`evaluator_of` turns the
``evaluator=`` keyword of the public queries into an instance: ``None``, ``"reference"``,
``"fast"`` or an instance.

:class:`Evaluations` counts slice evaluations against a budget and reports ``progress(done,
total)``.
"""

from __future__ import annotations

from typing import Callable, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ..errors import InputShapeError
from .fast import FastEvaluator
from .pieces import PieceGroup, SliceCells, cells_of_parts, components, forbidden_pieces, forbidden_set, piece_groups, slice_cells
from .scene import Scene

__all__ = [
    "EVALUATORS",
    "Evaluations",
    "FastEvaluator",
    "ReferenceEvaluator",
    "SliceCells",
    "SliceEvaluator",
    "cells_of_parts",
    "components",
    "evaluator_of",
    "forbidden_pieces",
    "forbidden_set",
    "PieceGroup",
    "piece_groups",
    "slice_cells",
]

FloatArray = NDArray[np.float64]


class Evaluations:
    """A count of slice evaluations, shared by the graphs and searches of one query.

    Parameters
    ----------
    total : int
        The query's evaluation budget (the ``total`` reported to ``progress``).
    progress : callable(done, total), optional
        Called after every evaluation with ``done = min(count, total)``.
    """

    __slots__ = ("count", "total", "progress")

    def __init__(self, total: int = 0, progress: Callable[[int, int], None] | None = None) -> None:
        self.count = 0
        self.total = int(total)
        self.progress = progress

    def add(self) -> None:
        """Count one evaluation (and report it)."""
        self.count += 1
        if self.progress is not None:
            self.progress(min(self.count, self.total), self.total)

    def __repr__(self) -> str:
        return f"Evaluations({self.count} of {self.total})"

@runtime_checkable
class SliceEvaluator(Protocol):
    """What the slice graph, the bottleneck searches and the raster tiles ask of a slice.

    Implementations must be picklable (tiles run in worker processes) and pure: the same
    scene, interval, mode, ``extra`` and ``fixed`` give the same geometry whoever asks first
    (their caches, if any, live on the scene's :class:`~analytic.cage.part.Part`).
    """

    #: Name of the implementation (the ``evaluator=`` keyword accepts it).
    name: str

    def forbidden(self, scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> BaseGeometry:
        """The union of the configuration obstacles of slice ``[a, b]`` in ``mode``."""
        ...

    def cells(self, scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> SliceCells:
        """The union and the free cells of slice ``[a, b]`` in ``mode``."""
        ...

class ReferenceEvaluator:
    """The reference :class:`SliceEvaluator`: shapely unions of the rotated, pre-turned part shapes.

    The robots' pieces are the part's cached common (over) / swept (under) grown shapes
    (:meth:`~analytic.cage.part.Part.robot_shape`) reflected, rotated to the slice's mid-angle
    and placed at each robot; obstacles are exact Minkowski sums with the turned ``P₀``. The
    free cells are the holes of the union (:func:`slice_cells`).
    """

    name = "reference"

    def forbidden(self, scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> BaseGeometry:
        return forbidden_set(scene, a, b, mode, extra, fixed)

    def cells(self, scene: Scene, a: float, b: float, mode: str, extra: FloatArray | None = None, fixed: int = 0) -> SliceCells:
        return slice_cells(scene, a, b, mode, extra, fixed)

    def __repr__(self) -> str:
        return "ReferenceEvaluator()"


#: The evaluators the ``evaluator=`` keyword knows by name (the first is the default).
EVALUATORS: dict[str, Callable[[], SliceEvaluator]] = {"reference": ReferenceEvaluator, "fast": FastEvaluator}


def evaluator_of(evaluator: SliceEvaluator | str | None) -> SliceEvaluator:
    """The :class:`SliceEvaluator` of an ``evaluator=`` keyword: None (the default), a name of
    :data:`EVALUATORS`, or an instance (used as it is).

    Raises
    ------
    InputShapeError
        An unknown name, or an object without ``forbidden`` and ``cells``.
    """
    if evaluator is None:
        return next(iter(EVALUATORS.values()))()
    if isinstance(evaluator, str):
        make = EVALUATORS.get(evaluator)
        if make is None:
            raise InputShapeError(f"evaluator should be one of {sorted(EVALUATORS)}, got {evaluator!r}", expected=sorted(EVALUATORS), got=evaluator)
        return make()
    if not (callable(getattr(evaluator, "cells", None)) and callable(getattr(evaluator, "forbidden", None))):  # a quicker check than
        # isinstance with the runtime-checkable protocol (this runs once per query)
        raise InputShapeError(
            f"evaluator should be a SliceEvaluator (forbidden, cells) or one of {sorted(EVALUATORS)}, got {type(evaluator).__name__}",
            expected="SliceEvaluator",
            got=type(evaluator).__name__,
        )
    return evaluator
