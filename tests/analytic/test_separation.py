"""Separation of convex hulls (analytic/separation.py) against independent references:
shapely's hull distance, and the separation maximised over every direction where it can peak."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic.errors import InputShapeError, NonFiniteError
from analytic.separation import Hull, hull_gap, hull_halfplanes, hulls_gap
from tests.common import gap_all_directions


def test_hull_gap_is_distance_between_hulls() -> None:
    rng = np.random.default_rng(5)
    for _ in range(30):
        A = rng.normal(size=(6, 2))
        B = rng.normal(size=(4, 2)) + rng.normal(scale=4, size=2)
        ref = shapely.MultiPoint(A).convex_hull.distance(shapely.MultiPoint(B).convex_hull)
        g = hull_gap(A, B)
        if ref > 0:
            assert g == pytest.approx(ref, rel=1e-9, abs=1e-12)
        else:
            assert g <= 1e-12


def _point_set(kind: str, rng: np.random.Generator, n: int) -> np.ndarray:
    if kind == "point":
        return np.repeat(rng.normal(size=(1, 2)), n, axis=0)  # one point, repeated
    if kind == "collinear":
        return rng.normal(size=2) + rng.normal(size=(n, 1)) * rng.normal(size=2)
    if kind == "grid":  # duplicates and collinear triples
        return rng.integers(-2, 3, size=(n, 2)).astype(float)
    return rng.normal(size=(n, 2))


@settings(deadline=None, max_examples=60)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["generic", "point", "collinear", "grid"]),
    st.sampled_from(["generic", "point", "collinear", "grid"]),
    st.integers(1, 9),
    st.integers(1, 6),
    st.floats(0.0, 4.0),
)
def test_hull_gap_matches_all_directions(seed: int, ka: str, kb: str, m: int, k: int, shift: float) -> None:
    rng = np.random.default_rng(seed)
    A = _point_set(ka, rng, m)
    B = _point_set(kb, rng, k) + shift * rng.normal(size=2)
    assert hull_gap(A, B) == pytest.approx(gap_all_directions(A, B), rel=1e-9, abs=1e-9)




def test_hull_of_degenerate_point_sets() -> None:
    point = Hull.of_points([(1.0, 2.0)] * 3)
    assert point.dim == 0 and point.vertices.tolist() == [[1.0, 2.0]] and len(point.normals) == 0
    seg = Hull.of_points([(0, 0), (2, 2), (1, 1), (2, 2)])  # collinear, duplicates: the two extremes
    assert seg.dim == 1 and seg.vertices.tolist() == [[0.0, 0.0], [2.0, 2.0]]
    assert np.allclose(seg.normals, [[math.sqrt(0.5), -math.sqrt(0.5)], [-math.sqrt(0.5), math.sqrt(0.5)]])
    square = Hull.of_points([(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)])
    assert square.dim == 2 and len(square.vertices) == 4
    # counter-clockwise, outward normals: every vertex satisfies n·v <= offset
    assert (square.vertices @ square.normals.T <= square.offsets + 1e-15).all()
    assert hulls_gap(point, square) == pytest.approx(math.hypot(0, 1.0))


def test_crossing_and_touching_segments() -> None:
    assert hull_gap([(0, -1), (0, 1)], [(-1, 0), (1, 0)]) == pytest.approx(-1.0)  # crossing: overlap along a normal
    assert hull_gap([(0, 0), (1, 0)], [(1, 0), (2, 0)]) == 0.0  # collinear, touching
    assert hull_gap([(0, 0), (1, 0)], [(0, 1), (1, 1)]) == pytest.approx(1.0)  # parallel


def test_halfplanes_describe_the_hull() -> None:
    rng = np.random.default_rng(3)
    P = rng.normal(size=(12, 2))
    planes = hull_halfplanes(P)
    hull = shapely.MultiPoint(P).convex_hull
    assert len(planes) == len(hull.exterior.coords) - 1
    N = np.array([p[:2] for p in planes])
    off = np.array([p[2] for p in planes])
    assert np.allclose(np.hypot(N[:, 0], N[:, 1]), 1.0)
    Q = rng.normal(scale=2.0, size=(500, 2))
    inside = (Q @ N.T <= off).all(axis=1)
    assert (inside == shapely.contains_xy(hull, Q[:, 0], Q[:, 1])).all()
    assert hull_halfplanes([(0, 0), (1, 1)]) == [] and hull_halfplanes([(0, 0), (1, 1), (2, 2)]) == []


def test_bad_input() -> None:
    with pytest.raises(InputShapeError):
        hull_gap(np.zeros((0, 2)), [(0, 0)])
    with pytest.raises(NonFiniteError):
        hull_gap([(0, math.nan)], [(0, 0)])
