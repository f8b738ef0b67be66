"""Adaptive trial length: a trial goes on while the part still enters new cells of its pose grid.

A trial with an :class:`Exploration` (:func:`cagesim.physics.trial.run_trial`'s ``exploration``,
or the ``exploration`` attribute of its shaker, e.g. :class:`Exploring`) records, every
``every`` harness steps, the cell of the pose grid the part is in: cells of side ``cell · D``
in ``(x, y, R·θ)`` (``R`` the circumradius, so a cell's rotation moves a point as far as its
translation). The trial then ends

* at its first step ``t ≥ min_fraction · max_time`` at which no new cell was entered for
  ``patience`` T (the part has stopped exploring: more of the same shaking is unlikely to find
  what it has not), or
* at ``extend · max_time`` at the latest (the cost is bounded),

instead of at ``max_time``.

Restarts. With ``restarts = k > 0`` a stall (no new cell for ``patience`` T, past
``min_fraction · max_time``) does not end the trial while restarts remain: the part is put back,
at rest, at a pose it has visited — the first pose recorded in the least-visited cell, ties going
to the cell farthest from the start in ``(x, y, R·θ)`` (the frontier of what it has explored) —
and the shaker, told through its ``restart(world, t)`` method when it has one, draws fresh
wrenches from there. The trial's clock runs on, and ``extend · max_time`` still caps it. An escape
after a restart is an escape of the start: the pose was reached by the physics from it.

The rule reads only the trial's own physics state — the poses it
visits — and the trial's ``max_time``: it takes no prediction, and a captured sample gets the
same rule as an escaping one (the effort a sample gets depends on what the physics sees).
Deterministic: the cells are a function of the trajectory, which is a function of the seed.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from cagesim.physics.world import World

__all__ = ["Exploration", "Exploring"]


@dataclass(frozen=True)
class Exploration:
    """The adaptive-length rule of a trial (module docstring).

    Attributes
    ----------
    cell : float
        Side of a pose-grid cell, fraction of D (default 0.05).
    patience : float
        T without a new cell after which the trial may stop (default 1.5).
    min_fraction : float
        The trial runs at least ``min_fraction · max_time`` (default 1: only extensions).
    extend : float
        The trial runs at most ``extend · max_time`` (default 2, ≥ ``min_fraction``).
    every : int
        Harness steps between two cell records (default 8).
    restarts : int
        Stalls that restart the part from a visited pose instead of ending the trial (default 0).
    wrap : bool
        Cells of ``θ`` modulo 2π (default False): a part that spins round and round enters no
        new cell after one turn (the configuration repeats), so it counts as stalled.
    """

    cell: float = 0.05
    patience: float = 1.5
    min_fraction: float = 1.0
    extend: float = 2.0
    every: int = 8
    restarts: int = 0
    wrap: bool = False

    def __post_init__(self) -> None:
        for name in ("cell", "patience", "extend"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"exploration {name} should be a finite number > 0, got {v}")
        if not (0 < float(self.min_fraction) <= float(self.extend)):
            raise ValueError(f"exploration needs 0 < min_fraction <= extend, got {self.min_fraction}, {self.extend}")
        if int(self.every) < 1:
            raise ValueError(f"exploration every should be >= 1 step, got {self.every}")
        if int(self.restarts) < 0:
            raise ValueError(f"exploration restarts should be >= 0, got {self.restarts}")

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for logs; ``restarts`` and ``wrap`` only when set, so rules without them log as before)."""
        d = asdict(self)
        for k in ("restarts", "wrap"):
            if not d[k]:
                del d[k]
        return d


class Exploring:
    """A shaker with an adaptive trial length: ``shaker``'s wrenches, and :attr:`exploration`.

    :func:`~cagesim.physics.trial.run_trial` reads :attr:`exploration` (module docstring); the
    wrenches are exactly the wrapped shaker's (its bound ``wrench`` method, no extra call).

    Parameters
    ----------
    shaker : Shaker
        Any shaker.
    exploration : Exploration, optional
        The rule (default :class:`Exploration()`).
    name : str
        The registry name (for logs).
    """

    def __init__(self, shaker: Any, exploration: Exploration | None = None, name: str = "explore") -> None:
        self.shaker = shaker
        self.exploration = exploration or Exploration()
        self.name = name
        # the wrapped shaker's bound method on the instance (it shadows the method below, which
        # states the protocol): the stepper calls it directly, no extra call per substep
        self.wrench = shaker.wrench  # type: ignore[method-assign]
        if hasattr(shaker, "set_budget"):
            self.set_budget = shaker.set_budget

    @property
    def pulses(self) -> Any:
        """The wrapped shaker's pulse history."""
        return getattr(self.shaker, "pulses", [])

    def params(self) -> dict[str, Any]:
        """The wrapped shaker's parameters with the exploration rule (for logs)."""
        inner = self.shaker.params() if hasattr(self.shaker, "params") else {}
        return {"kind": self.name, "shaker": inner, "exploration": self.exploration.to_dict()}

    def start(self, world: World, rng: np.random.Generator) -> None:
        """Start the wrapped shaker with ``rng``."""
        self.shaker.start(world, rng)

    def restart(self, world: World, t: float) -> None:
        """After a restart (module docstring): the wrapped shaker drops its held wrench (and is
        told, through its own ``restart``, when it has one)."""
        inner = getattr(self.shaker, "restart", None)
        if inner is not None:
            inner(world, t)
        elif hasattr(self.shaker, "_end"):
            self.shaker._end = -math.inf

    def wrench(self, world: World, t: float) -> tuple[float, float, float]:
        """The wrapped shaker's wrench (the instance holds its bound method in place of this one)."""
        w: tuple[float, float, float] = self.shaker.wrench(world, t)
        return w
