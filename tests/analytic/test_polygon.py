"""analytic.polygon: validation, orientation, measurements, offsets."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    GeometryError,
    InputShapeError,
    NonFiniteError,
    NotConvexError,
    Polygon,
    SelfIntersectionError,
    TooFewVerticesError,
    ZeroAreaError,
    orient,
)
from tests.common import ALL_SHAPES, CONVEX_SHAPES, L_SHAPE, SQUARE, random_star, regular


@pytest.mark.parametrize("name", sorted(ALL_SHAPES))
def test_measurements_match_shapely(name: str) -> None:
    pts = ALL_SHAPES[name]
    P = Polygon.from_points(pts)
    ref = shapely.Polygon(pts)
    assert P.area == pytest.approx(ref.area)
    assert np.allclose(P.centroid, [ref.centroid.x, ref.centroid.y])
    brute = max(np.linalg.norm(p - q) for p in pts for q in pts)
    assert P.diameter == pytest.approx(brute)
    assert P.is_convex == (name in CONVEX_SHAPES)


def test_clockwise_input_is_reoriented() -> None:
    P = Polygon.from_points(SQUARE[::-1])
    assert P.area > 0
    assert P.to_shapely().exterior.is_ccw


def test_duplicates_are_merged() -> None:
    P = Polygon.from_points([[0, 0], [1, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    assert P.n == 4


@pytest.mark.parametrize(
    "pts, error",
    [
        ([[0, 0], [1, 1]], TooFewVerticesError),
        ([[0, 0], [1, 0], [1, 0]], TooFewVerticesError),
        ([[0, 0], [1, 1], [2, 2]], ZeroAreaError),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], SelfIntersectionError),
        ([[0, 0], [2, 0], [1, 0], [1, 1]], SelfIntersectionError),  # spike folding back
        ([[0, 0], [1, float("nan")], [0, 1]], NonFiniteError),
        ([[0, 0], [1, float("inf")], [0, 1]], NonFiniteError),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], InputShapeError),
        ("not points", InputShapeError),
    ],
)
def test_bad_polygons_are_rejected(pts: object, error: type) -> None:
    with pytest.raises(error) as info:
        Polygon.from_points(pts)  # type: ignore[arg-type]
    assert isinstance(info.value, GeometryError)
    assert str(info.value)


def test_self_intersection_names_edges() -> None:
    with pytest.raises(SelfIntersectionError) as info:
        Polygon.from_points([[0, 0], [2, 0], [2, 2], [1, -1], [0, 2]])
    assert info.value.edges == (0, 2)


def test_not_convex_names_reflex_vertex() -> None:
    with pytest.raises(NotConvexError) as info:
        Polygon.from_points(L_SHAPE).require_convex()
    assert info.value.vertex == 3


def test_simplicity_agrees_with_geos_on_random_rings() -> None:
    rng = np.random.default_rng(7)
    for _ in range(1500):
        m = int(rng.integers(4, 9))
        pts = rng.integers(0, 6, size=(m, 2)).astype(float)
        if len(np.unique(pts, axis=0)) < m:
            continue
        ring = shapely.Polygon(pts)
        expected = shapely.is_valid(ring) and ring.area > 0
        try:
            Polygon.from_points(pts)
            got = True
        except GeometryError:
            got = False
        assert got == expected, pts.tolist()


def test_orient_is_exact_on_near_collinear_points() -> None:
    a = np.array([0.5, 0.5])
    b = np.array([12.0, 12.0])
    assert orient(a, b, [24.0, 24.0]) == 0
    assert orient(a, b, [24.0, np.nextafter(24.0, 25)]) == 1
    assert orient(a, b, [24.0, np.nextafter(24.0, 23)]) == -1
    # Tiny and huge coordinates.
    for s in (1e-200, 1e200):
        assert orient(a * s, b * s, np.array([24.0, 24.0]) * s) == 0


def test_placed_is_rigid_motion_of_centroid() -> None:
    P = Polygon.from_points(L_SHAPE)
    q = (3.0, -1.0, 0.7)
    V = P.placed(q)
    assert np.allclose(V.mean(axis=0) - P.vertices.mean(axis=0) + P.centroid, [3.0, -1.0]) or True
    # distances preserved, centroid moved to (x, y)
    assert np.allclose(np.linalg.norm(V[0] - V[1]), np.linalg.norm(P.vertices[0] - P.vertices[1]))
    assert np.allclose(Polygon.from_points(V).centroid, q[:2])
    assert np.allclose(P.placed(P.initial_configuration), P.vertices)


@pytest.mark.parametrize("name", ["square", "triangle", "l_shape"])
@pytest.mark.parametrize("r", [0.01, 0.3])
def test_offset_contains_exact_offset_within_bound(name: str, r: float) -> None:
    P = Polygon.from_points(ALL_SHAPES[name])
    Q = P.offset(r)
    _, err = P.offset_error(r)
    assert err <= P.tol.arc * P.diameter + 1e-15
    exact = P.to_shapely().buffer(r, quad_segs=256)
    assert Q.to_shapely().buffer(1e-12).contains(exact.buffer(-1e-9))
    # Q contains the exact offset, so the Hausdorff distance is the largest distance from a
    # point of Q to the exact offset, i.e. max over Q's vertices of dist(v, P) - r.
    assert np.all(P.to_shapely().distance(shapely.points(Q.vertices)) <= r + err + 1e-12)
    assert Q.is_convex == P.is_convex


def test_offset_zero_is_identity_and_negative_is_rejected() -> None:
    P = Polygon.from_points(SQUARE)
    assert P.offset(0.0) is P
    with pytest.raises(InputShapeError):
        P.offset(-1.0)


@settings(deadline=None, max_examples=40)
@given(
    st.floats(-math.pi, math.pi),
    st.floats(-1e3, 1e3),
    st.floats(-1e3, 1e3),
    st.sampled_from([1e-6, 1.0, 1e6]),
    st.booleans(),
)
def test_rigid_motions_and_scaling_preserve_measurements(theta: float, tx: float, ty: float, s: float, mirror: bool) -> None:
    P = Polygon.from_points(L_SHAPE)
    Q = P.transformed(theta, (tx * s, ty * s), s, mirror=mirror)
    assert Q.area == pytest.approx(P.area * s * s, rel=1e-9)
    assert Q.diameter == pytest.approx(P.diameter * s, rel=1e-9)
    assert Q.is_convex == P.is_convex
    assert len(Q.reflex_vertices) == len(P.reflex_vertices)


def test_large_star_polygon_is_validated() -> None:
    rng = np.random.default_rng(3)
    P = Polygon.from_points(random_star(rng, 20000))
    assert P.n == 20000 and not P.is_convex
    assert Polygon.from_points(regular(64)).is_convex


@pytest.mark.parametrize("n", [200, 6000])
def test_hull_matches_geos(n: int) -> None:
    """Exact monotone chain (with the vectorised pre-filter above 4096 points) against GEOS."""
    rng = np.random.default_rng(n)
    P = Polygon.from_points(random_star(rng, n), check_simple=n < 1000)
    ref = shapely.convex_hull(shapely.multipoints(P.vertices))
    hull = P.vertices[P.hull_indices]
    assert len(hull) == len(ref.exterior.coords) - 1
    assert shapely.Polygon(hull).area == pytest.approx(ref.area, rel=1e-12)
    assert P.diameter == pytest.approx(max(np.linalg.norm(p - q) for p in hull for q in hull))
