"""Convex decomposition: pieces are convex, interiors disjoint, union equals the polygon."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon as ShapelyPolygon

from analytic import Polygon
from analytic.decompose import convex_decomposition, triangulate
from tests.common import ALL_SHAPES, L_SHAPE, random_star

COMB = np.array([[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float)
#: L-shape with collinear vertices on its long edges.
L_COLLINEAR = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2], [0, 1]], float)


def check_decomposition(P: Polygon) -> tuple[np.ndarray, ...]:
    pieces = convex_decomposition(P)
    D2 = P.diameter**2
    total = 0.0
    for piece in pieces:
        Q = Polygon.from_points(piece)
        assert Q.is_convex
        # every piece vertex is a polygon vertex (no new coordinates)
        assert all((np.abs(P.vertices - v).sum(axis=1) == 0).any() for v in piece)
        total += Q.area
    union = shapely.union_all([ShapelyPolygon(p) for p in pieces])
    assert abs(total - P.area) <= 1e-12 * D2  # disjoint interiors
    assert union.symmetric_difference(P.to_shapely()).area <= 1e-12 * D2
    return pieces


@pytest.mark.parametrize("name", sorted(ALL_SHAPES))
def test_standard_shapes(name: str) -> None:
    check_decomposition(Polygon.from_points(ALL_SHAPES[name]))


def test_convex_is_one_piece_and_l_shape_two() -> None:
    assert len(convex_decomposition(Polygon.regular(9))) == 1
    assert len(check_decomposition(Polygon.from_points(L_SHAPE))) == 2
    assert len(check_decomposition(Polygon.from_points(L_COLLINEAR))) == 2


def test_comb_needs_one_piece_per_tooth() -> None:
    pieces = check_decomposition(Polygon.from_points(COMB))
    # three teeth: at least 3 convex pieces; Hertel–Mehlhorn is within 4x of optimal
    assert 3 <= len(pieces) <= 12


def test_triangulation_has_n_minus_2_triangles() -> None:
    P = Polygon.from_points(COMB)
    assert len(triangulate(P)) == P.n - 2


@settings(deadline=None, max_examples=40)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(3, 40), scale=st.sampled_from([1e-6, 1.0, 1e6]))
def test_random_star_polygons(seed: int, n: int, scale: float) -> None:
    rng = np.random.default_rng(seed)
    P = Polygon.from_points(scale * random_star(rng, n) + scale * 3.0)
    check_decomposition(P)
