"""Exact orientation predicates on floating-point input.

``orient(a, b, c)`` returns the sign of the determinant
``(b - a) × (c - a)``: ``+1`` when ``a, b, c`` turn counter-clockwise, ``-1`` when
clockwise, ``0`` when exactly collinear. The sign is *exact* for any finite
double-precision input: a floating-point evaluation is accepted when its
magnitude exceeds a forward error bound (Shewchuk's static filter), and the few
uncertain cases are re-evaluated in exact rational arithmetic.

Examples
--------
>>> import numpy as np
>>> orient([0, 0], [1, 0], [0, 1])
1
>>> orient(np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]]), np.array([[2.0, 2.0]]))
array([0])
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .tolerance import EPS

__all__ = ["orient", "orient_det", "ORIENT_FILTER_COUNT"]

# Shewchuk's error bound for the 2x2 determinant evaluated as in ``orient_det``.
_CCW_ERRBOUND = (3.0 + 16.0 * EPS) * EPS
# Below this magnitude products may have lost relative precision to underflow.
_TINY = 1e-280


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
    return (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        c[..., 0] - a[..., 0]
    )


def _exact_sign(a: Any, b: Any, c: Any) -> int:
    ax, ay = Fraction(float(a[0])), Fraction(float(a[1]))
    bx, by = Fraction(float(b[0])), Fraction(float(b[1]))
    cx, cy = Fraction(float(c[0])), Fraction(float(c[1]))
    det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    return (det > 0) - (det < 0)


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
        errbound = _CCW_ERRBOUND * magnitude
        # Overflow, or underflow into subnormals, voids the error bound: go exact there.
        uncertain = np.atleast_1d((np.abs(det) <= errbound) | ~np.isfinite(magnitude) | (magnitude < _TINY))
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
