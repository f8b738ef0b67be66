"""The constant field (gravity or any constant acceleration): one parser, one error.

Every place that takes a field — :func:`analytic.escape_energy`, :func:`analytic.escape_energy_map`,
the physics world, the adversarial shaker, the energy campaign, the scenario's ``[energy] field``
and the ``--field`` options of the CLI — goes through :func:`parse_field`, so a bad field gets
the same :class:`FieldError` (a :class:`~analytic.errors.InputShapeError`, hence a
:class:`ValueError`) wherever it was given, naming where it came from.

Accepted: two finite numbers, as a sequence (``(0, -1)``, ``[0.0, -9.81]``, a ``(2,)`` array)
or as the text ``"X,Y"`` (spaces allowed; negative numbers too: ``"-1.5,0"``).

When no field is given, commands that need one use :data:`DEFAULT_FIELD`, ``(0, -1)``: unit
gravity pointing down (``cagesim energy`` and ``cagesim validate --field`` alike).

Examples
--------
>>> parse_field("0,-1")
(0.0, -1.0)
>>> parse_field([0.5, 2])
(0.5, 2.0)
>>> parse_field("1", where="--field")
Traceback (most recent call last):
...
analytic.field.FieldError: --field: expected two finite numbers X,Y, got '1' (1 value)
"""

from __future__ import annotations

import math
from typing import Any

from .errors import InputShapeError, NonFiniteError

__all__ = ["DEFAULT_FIELD", "FieldError", "NonFiniteFieldError", "parse_field"]

#: The field used when none is given: unit gravity along −y.
DEFAULT_FIELD: tuple[float, float] = (0.0, -1.0)


class FieldError(InputShapeError):
    """A field is not two finite numbers (or is zero where a non-zero one is needed).

    Attributes
    ----------
    where : str
        Where the field came from (``"field"``, ``"--field"``, ``"energy.field"``).
    value : Any
        The value given.
    reason : str
        What is wrong, without ``where`` (scenario errors put it after file and key).
    """

    where: str
    value: Any
    reason: str

    def __init__(self, where: str, value: Any, reason: str) -> None:
        super().__init__(f"{where}: {reason}", expected="two finite numbers X,Y", got=repr(value), where=where, value=value, reason=reason)


class NonFiniteFieldError(FieldError, NonFiniteError):
    """A field component is NaN or infinite (``index`` of the first such component)."""

    index: int

    def __init__(self, where: str, value: Any, reason: str, index: int) -> None:
        super().__init__(where, value, reason)
        self.index = index
        self.values["index"] = index


def _count(n: int) -> str:
    return f"{n} value" + ("" if n == 1 else "s")


def parse_field(value: Any, *, where: str = "field", nonzero: bool = False) -> tuple[float, float]:
    """``value`` as a field ``(fx, fy)`` of two finite floats.

    Parameters
    ----------
    value : str ``"X,Y"`` or a sequence / array of two numbers
    where : str
        Named in the error (an option, a scenario key, an argument name).
    nonzero : bool
        Refuse ``(0, 0)`` (an energy bound needs a direction).

    Returns
    -------
    (fx, fy) : tuple of float
        ``-0.0`` is returned as ``0.0``.

    Raises
    ------
    FieldError
        Not two values, a value that is not a number, or zero with ``nonzero``;
        :class:`NonFiniteFieldError` (also a :class:`~analytic.errors.NonFiniteError`) for a
        NaN or infinite component.
    """
    if isinstance(value, str):
        parts = [p.strip() for p in value.split(",")]
        if len(parts) != 2:
            raise FieldError(where, value, f"expected two finite numbers X,Y, got {value!r} ({_count(len(parts))})")
        try:
            items = [float(p) for p in parts]
        except ValueError:
            raise FieldError(where, value, f"expected two finite numbers X,Y, got {value!r}") from None
    else:
        try:
            seq = list(value.reshape(-1)) if hasattr(value, "reshape") else list(value)
        except TypeError:
            raise FieldError(where, value, f"expected two finite numbers X,Y, got {value!r:.40}") from None
        if len(seq) != 2:
            raise FieldError(where, value, f"expected two finite numbers X,Y, got {_count(len(seq))}")
        items = []
        for v in seq:
            if isinstance(v, bool) or isinstance(v, str):
                raise FieldError(where, value, f"expected two finite numbers X,Y, got {v!r}")
            try:
                items.append(float(v))
            except (TypeError, ValueError):
                raise FieldError(where, value, f"expected two finite numbers X,Y, got {v!r:.40}") from None
    for k, v in enumerate(items):
        if not math.isfinite(v):
            raise NonFiniteFieldError(where, value, f"component {k} is {v}, expected a finite number", k)
    fx, fy = items[0] + 0.0, items[1] + 0.0
    if nonzero and fx == 0.0 and fy == 0.0:
        raise FieldError(where, value, "the field is zero; an escape energy needs a non-zero field (e.g. 0,-1)")
    return (fx, fy)
