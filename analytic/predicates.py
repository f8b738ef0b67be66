"""Exact orientation predicates on floating-point input.

``orient(a, b, c)`` returns the sign of the determinant
``(b - a) × (c - a)``: ``+1`` when ``a, b, c`` turn counter-clockwise, ``-1`` when
clockwise, ``0`` when exactly collinear. The sign is *exact* for any finite
double-precision input: a floating-point evaluation is accepted when its
magnitude exceeds a forward error bound (Shewchuk's static filter), and the few
uncertain cases are re-evaluated in exact rational arithmetic.

This module holds the one orientation kernel of :mod:`analytic`: the filter
constants (:data:`ORIENT_ERRBOUND`, :data:`ORIENT_TINY`, :data:`ORIENT_HUGE`), the
rational fallback :func:`orient_exact` and the scalar kernel :func:`orient_xy`
built from them; the vectorised :func:`orient` applies the same filter to arrays.
The convex-rope pass (:mod:`analytic.ropes`) writes the filter test inline in its
two hottest loops (a Python call per test costs about a third of its time) but
takes the constants and the fallback from here, so there is one definition.

Examples
--------
>>> import numpy as np
>>> orient([0, 0], [1, 0], [0, 1])
1
>>> orient(np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]]), np.array([[2.0, 2.0]]))
array([0])
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .tolerance import EPS

__all__ = [
    "orient",
    "orient_det",
    "orient_exact",
    "orient_xy",
    "ORIENT_FILTER_COUNT",
    "ORIENT_ERRBOUND",
    "ORIENT_TINY",
    "ORIENT_HUGE",
]

#: Shewchuk's static error bound (ccwerrboundA) for the 2x2 determinant evaluated as
#: ``left - right`` with ``left = (bx - ax)(cy - ay)``, ``right = (by - ay)(cx - ax)``: its
#: float sign is certain when ``|det| > ORIENT_ERRBOUND * (|left| + |right|)``.
ORIENT_ERRBOUND = (3.0 + 16.0 * EPS) * EPS
#: The bound holds only when ``ORIENT_TINY < |left| + |right| < ORIENT_HUGE``: below, the
#: products may have lost relative precision to underflow; ``ORIENT_HUGE`` (infinity) rejects
#: any overflow (and NaN fails both comparisons). Outside, the test is decided exactly.
ORIENT_TINY = 1e-280
ORIENT_HUGE = math.inf


class _Counter:
    """Counts predicate evaluations (the ropes benchmark reports tests per vertex)."""

    def __init__(self) -> None:
        self.calls = 0
        self.exact = 0

    def reset(self) -> None:
        self.calls = 0
        self.exact = 0


#: Global evaluation counter: ``calls`` orientation tests, ``exact`` of them resolved exactly.
ORIENT_FILTER_COUNT = _Counter()


def orient_det(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> NDArray[np.float64]:
    """Floating-point value of ``(b - a) × (c - a)`` (broadcasts over leading axes)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = np.asarray(c, dtype=float)
    return cast("NDArray[np.float64]", (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        c[..., 0] - a[..., 0]
    ))


def orient_exact(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> int:
    """Sign of ``(b - a) × (c - a)`` in exact rational arithmetic (the filter's fallback).

    Examples
    --------
    >>> orient_exact(0.0, 0.0, 1.0, 1.0, 2.0, 2.0), orient_exact(0.1, 0.2, 0.3, 0.4, 0.5, 0.6 + 1e-16)
    (0, 1)
    """
    fx, fy = Fraction(ax), Fraction(ay)
    det = (Fraction(bx) - fx) * (Fraction(cy) - fy) - (Fraction(by) - fy) * (Fraction(cx) - fx)
    return (det > 0) - (det < 0)


def orient_xy(ax: float, ay: float, bx: float, by: float, cx: float, cy: float, counter: list[int]) -> int:
    """Exact sign of ``(b - a) × (c - a)`` for one triple of coordinates (the scalar kernel).

    The float determinant is accepted when Shewchuk's static filter certifies its
    sign; otherwise :func:`orient_exact` decides. ``counter[0]`` gains one test and
    ``counter[1]`` one more when the exact fallback ran.

    Examples
    --------
    >>> c = [0, 0]
    >>> orient_xy(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, c), orient_xy(0.0, 0.0, 1.0, 1.0, 3.0, 3.0, c), c
    (1, 0, [2, 1])
    """
    counter[0] += 1
    left = (bx - ax) * (cy - ay)
    right = (by - ay) * (cx - ax)
    det = left - right
    mag = (left if left > 0 else -left) + (right if right > 0 else -right)
    bound = ORIENT_ERRBOUND * mag
    if ORIENT_TINY < mag < ORIENT_HUGE:
        if det > bound:
            return 1
        if -det > bound:
            return -1
    counter[1] += 1
    return orient_exact(ax, ay, bx, by, cx, cy)


def _exact_sign(a: Any, b: Any, c: Any) -> int:
    return orient_exact(float(a[0]), float(a[1]), float(b[0]), float(b[1]), float(c[0]), float(c[1]))


def orient(a: ArrayLike, b: ArrayLike, c: ArrayLike) -> Any:
    """Exact sign of the orientation of ``a, b, c``.

    Parameters
    ----------
    a, b, c : (..., 2) float
        Points; leading axes broadcast.

    Returns
    -------
    int or (...) int array
        ``+1`` counter-clockwise, ``-1`` clockwise, ``0`` collinear. A plain
        ``int`` when all inputs are single points.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = np.asarray(c, dtype=float)
    scalar = a.ndim == 1 and b.ndim == 1 and c.ndim == 1
    a, b, c = np.broadcast_arrays(a, b, c)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        detleft = (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1])
        detright = (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
        det = detleft - detright
        magnitude = np.abs(detleft) + np.abs(detright)
        errbound = ORIENT_ERRBOUND * magnitude
        # Overflow, or underflow into subnormals, voids the error bound: go exact there.
        certified = (ORIENT_TINY < magnitude) & (magnitude < ORIENT_HUGE) & (np.abs(det) > errbound)
        uncertain = np.atleast_1d(~certified)
        sign = np.atleast_1d(np.where(uncertain, 0, np.sign(np.nan_to_num(det))).astype(np.int64))
    a2, b2, c2 = (np.reshape(v, sign.shape + (2,)) for v in (a, b, c))
    ORIENT_FILTER_COUNT.calls += int(det.size)
    if np.any(uncertain):
        idx = np.argwhere(uncertain)
        ORIENT_FILTER_COUNT.exact += len(idx)
        for i in idx:
            t = tuple(i)
            sign[t] = _exact_sign(a2[t], b2[t], c2[t])
    if scalar:
        return int(sign[0])
    return sign.reshape(det.shape)
