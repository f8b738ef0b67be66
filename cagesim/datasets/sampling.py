"""Sampling designs for robot placements around a part (deterministic for a seed).

``around``
    Each robot uniform in the part's bounding box grown by ``AROUND_MARGIN · D`` on every side,
    rejected when its disc would overlap the part (closer than ``r`` plus the contact tolerance)
    or another robot (centres closer than ``2 r`` plus it): the partial-caging style "tools
    around the part".
``near-contact``
    Each robot on the boundary of the part grown by ``r + δ``, ``δ`` uniform in
    ``[NEAR_MIN, NEAR_MAX] · D``, at a uniform position along it (same rejection of overlapping
    robots).

A placement's random stream is seeded by ``(seed, part hash, k, row)`` alone, so a row does not
depend on the other rows, the shard it falls in, the worker that computed it or the order of the
parts on the command line.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray

from analytic import Polygon
from analytic.tolerance import TOL
from cagesim.errors import UsageError

__all__ = ["DESIGNS", "AROUND_MARGIN", "NEAR_MIN", "NEAR_MAX", "place", "row_rng"]

DESIGNS = ("around", "near-contact")
AROUND_MARGIN = 0.25
NEAR_MIN = 0.001
NEAR_MAX = 0.05
#: Rejection sampling gives up after this many tries per robot (a radius too large for the box).
MAX_TRIES = 10_000


def row_rng(seed: int, part_key: int, k: int, row: int) -> np.random.Generator:
    """The random stream of one placement."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(part_key), int(k), int(row)]))


def place(polygon: Polygon, k: int, radius: float, design: str, rng: np.random.Generator) -> NDArray[np.float64]:
    """``(k, 2)`` robot centres drawn by ``design`` (see the module docstring)."""
    if design not in DESIGNS:
        raise UsageError(f"--design should be one of {', '.join(DESIGNS)}, got {design!r}")
    D = polygon.diameter
    shape = polygon.to_shapely()
    slack = TOL.contact * D
    lo = polygon.vertices.min(axis=0) - AROUND_MARGIN * D
    hi = polygon.vertices.max(axis=0) + AROUND_MARGIN * D
    robots: list[NDArray[np.float64]] = []
    for _ in range(k):
        for _try in range(MAX_TRIES):
            if design == "around":
                c = rng.uniform(lo, hi)
            else:
                delta = rng.uniform(NEAR_MIN, NEAR_MAX) * D
                ring = shape.buffer(radius + delta, 32).exterior
                p = shapely.line_interpolate_point(ring, float(rng.uniform()), normalized=True)
                c = np.array([p.x, p.y])
            if shape.distance(shapely.Point(c)) <= radius + slack:
                continue
            if any(float(np.hypot(*(c - o))) <= 2 * radius + slack for o in robots):
                continue
            robots.append(c)
            break
        else:
            raise UsageError(f"cannot place {k} robots of radius {radius:g} by the {design} design (part diameter {D:g})")
    return np.array(robots)
