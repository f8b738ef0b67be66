"""The half-width key of the part's turned-shape caches (issue 17's query speed): the half-width the turned
shapes are built for is rounded **up** (never down) by at most 2^-29 of itself, so that ulp-different
half-widths share one cached shape, and the shapes stay sound: the swept (under) shape holds every turn of
``G`` within the exact half-width, the common (over) shape lies inside every such turn.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from analytic import Polygon
from analytic.cage import Part
from analytic.cage.part import HALF_BITS, shape_half

SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])


# ------------------------------------------------------------------------------ the half-width key
def test_shape_half_rounds_up_by_at_most_its_bits() -> None:
    rng = np.random.default_rng(3)
    hs = np.r_[math.pi / 2 ** np.arange(1, 20), rng.uniform(1e-6, math.pi, 200)]
    for h in hs.tolist():
        k = shape_half(h)
        assert h <= k <= h * (1.0 + 2.0 ** (1 - HALF_BITS))
        assert shape_half(k) == k  # a grid value keys itself
        # ulp neighbours share the key (none of these lies within an ulp above a grid value)
        assert shape_half(float(np.nextafter(h, 0.0))) == k
        if k != h:
            assert shape_half(float(np.nextafter(h, 4.0))) == k
    assert shape_half(0.0) == 0.0


def test_linspace_and_midpoint_half_widths_share_one_cached_shape() -> None:
    """Half-widths reached by different floating-point boundaries (the verifier's midpoint partitions) hit one
    cache entry of the part, for both modes."""
    part = Part(SQUARE, 0.05)
    t = np.linspace(0.0, 2.0 * math.pi, 9)
    mids = [0.5 * (t[i] + t[i + 1]) for i in range(8)]
    halves = {0.5 * (b - a) for a, b in zip(t[:-1], t[1:])} | {0.5 * (m - a) for a, m in zip(t[:-1], mids)} | {
        0.5 * (b - m) for m, b in zip(mids, t[1:])
    }
    assert len(halves) > 2  # the ulp spread the key absorbs
    for mode in ("over", "under"):
        shapes = {id(part.robot_shape(mode, h)) for h in halves}
        assert len(shapes) == len({shape_half(h) for h in halves}) <= 3


@pytest.mark.parametrize("radius", [0.0, 0.05])
def test_shapes_keyed_by_the_rounded_half_width_stay_sound(radius: float) -> None:
    """The under (swept) shape holds ``R(φ) G`` for every sampled ``|φ| ≤ h`` (the ends included); the over
    (common) shape lies inside each of them (the margin on the safe side)."""
    P = Polygon.from_points([(0, 0), (1.2, 0), (1.0, 0.7), (0.3, 1.0), (-0.1, 0.5)])
    part = Part(P, radius)
    G = part.grown("over")
    for h in (math.pi / 8, float(np.nextafter(math.pi / 16, 1.0)), 0.5 * (math.pi / 4 - 0.0) + 1e-17):
        under = shapely.MultiPolygon([shapely.Polygon(s, hs) for s, hs in part.robot_shape("under", h)])
        over = shapely.MultiPolygon([shapely.Polygon(s, hs) for s, hs in part.robot_shape("over", h)])
        slack = 1e-9 * P.diameter
        for phi in np.r_[np.linspace(-h, h, 41), -h, h].tolist():
            c, s = math.cos(phi), math.sin(phi)
            turned = shapely.affinity.affine_transform(G, [c, -s, s, c, 0.0, 0.0])
            assert under.buffer(slack).covers(turned), (h, phi)
            assert turned.buffer(slack).covers(over), (h, phi)


import shapely.affinity  # noqa: E402
