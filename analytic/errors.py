"""Errors of the analytic layer.

Every problem with the caller's input raises a subclass of :class:`GeometryError`
(itself a :class:`ValueError`). Each subclass names the problem in its message and
keeps the offending values as attributes, so scripts can react without parsing text.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "GeometryError",
    "InputShapeError",
    "NonFiniteError",
    "TooFewVerticesError",
    "ZeroAreaError",
    "SelfIntersectionError",
    "NotConvexError",
    "NotInContactError",
    "CoincidentRobotsError",
    "RobotInsidePolygonError",
    "PointNotOnBoundaryError",
    "ConvexVertexContactError",
    "DuplicatePointsError",
    "ProblemSizeError",
    "NotHullEdgeError",
    "NoRobotsError",
    "ObstacleOverlapError",
]


class GeometryError(ValueError):
    """Root of every input error raised by :mod:`analytic`."""

    def __init__(self, message: str, **values: Any) -> None:
        super().__init__(message)
        self.values: dict[str, Any] = dict(values)
        for key, value in values.items():
            setattr(self, key, value)


class InputShapeError(GeometryError):
    """An array argument has the wrong shape or dtype (``expected``, ``got``)."""


class NonFiniteError(GeometryError):
    """An input coordinate is NaN or infinite (``index`` of the first bad row)."""


class TooFewVerticesError(GeometryError):
    """Fewer than three distinct vertices remain (``count``)."""


class ZeroAreaError(GeometryError):
    """The polygon's area is zero within tolerance (``area``, ``tolerance``)."""


class SelfIntersectionError(GeometryError):
    """Two non-adjacent edges meet (``edges``: the pair of edge indices, ``point``)."""


class NotConvexError(GeometryError):
    """A convex polygon was required; ``vertex`` is the index of a reflex vertex."""


class NotInContactError(GeometryError):
    """A robot that must touch the polygon does not (``robot``, ``gap``, ``tolerance``)."""


class CoincidentRobotsError(GeometryError):
    """Two robots are at the same place (``robots``, ``distance``)."""


class RobotInsidePolygonError(GeometryError):
    """A robot lies inside the polygon (``robot``, ``depth``)."""


class PointNotOnBoundaryError(GeometryError):
    """A contact point is not on the polygon's boundary (``index``, ``distance``)."""


class ConvexVertexContactError(GeometryError):
    """A finger was placed at a convex vertex, which is not a contact location (``index``, ``vertex``)."""


class DuplicatePointsError(GeometryError):
    """Two contact points coincide (``indices``)."""


class ProblemSizeError(GeometryError):
    """The input exceeds a documented size limit (``size``, ``limit``)."""


class NotHullEdgeError(GeometryError):
    """A line contact was asked along an edge that is not a convex-hull edge (``edge``, ``hull_edges``)."""


class NoRobotsError(GeometryError):
    """A cage query was given no robots (``count``)."""


class ObstacleOverlapError(GeometryError):
    """A fixed obstacle overlaps the part at the start (``obstacle``, ``area``)."""
