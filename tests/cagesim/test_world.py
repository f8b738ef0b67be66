"""The pymunk world: placement, settings derivation, penetration and the escape test."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon as ShapelyPolygon

from analytic import Polygon, RobotInsidePolygonError
from cagesim.physics.world import PhysicsSettings, build_world, polar_moment
from tests.common import L_SHAPE, NINEGON, TRIANGLE, gap_all_directions, random_convex, regular


def test_pose_matches_analytic_configuration() -> None:
    P = Polygon.from_points(L_SHAPE)
    w = build_world(P, [(3.0, 0.5)], 0.1)
    assert w.pose() == pytest.approx(P.initial_configuration)
    w.body.position = (5.0, -1.0)
    w.body.angle = 0.7
    w.space.reindex_shapes_for_body(w.body)
    placed = P.placed((5.0, -1.0, 0.7))
    # the body's shapes, mapped to the world, are the analytically placed polygon
    world_pieces = [[w.body.local_to_world(v) for v in s.get_vertices()] for s in w.shapes]
    union = shapely.union_all([ShapelyPolygon(p) for p in world_pieces])
    assert union.symmetric_difference(ShapelyPolygon(placed)).area < 1e-12
    w.reset()
    assert w.pose() == pytest.approx(P.initial_configuration)


def test_settings_scale_with_diameter() -> None:
    P = Polygon.from_points(NINEGON)
    big = P.transformed(scale=1000.0)
    s1 = PhysicsSettings.derive(P, 0.1)
    s2 = PhysicsSettings.derive(big, 100.0)
    for name in ("radius", "floor_radius", "max_speed", "collision_slop", "penetration_bound", "immobile_bound"):
        assert getattr(s2, name) == pytest.approx(1000.0 * getattr(s1, name))
    assert s2.dt == pytest.approx(s1.dt)  # time unit: D / max_speed
    assert s2.max_angular_speed == pytest.approx(s1.max_angular_speed)
    # the documented no-tunnelling bound: one substep moves any point at most step_fraction * r
    R = float(np.max(np.linalg.norm(P.vertices - P.centroid, axis=1)))
    assert (s1.max_speed + s1.max_angular_speed * R) * s1.h == pytest.approx(s1.step_fraction * s1.radius)
    assert s1.penetration_bound < s1.radius and s1.collision_slop < s1.penetration_bound


def test_settings_overrides_and_errors() -> None:
    P = Polygon.from_points(TRIANGLE)
    s = PhysicsSettings.derive(P, 0.1, max_speed=2.0, substeps=8)
    assert s.max_speed == 2.0 and s.substeps == 8
    assert s.h == pytest.approx(PhysicsSettings.derive(P, 0.1, max_speed=2.0).h)
    with pytest.raises(TypeError, match="unknown physics"):
        PhysicsSettings.derive(P, 0.1, gravity=9.81)
    with pytest.raises(ValueError):
        PhysicsSettings.derive(P, 0.1, dt=0.0)
    assert PhysicsSettings.from_dict(s.to_dict()) == s


def test_floor_radius_and_point_robots_pushed_out() -> None:
    P = Polygon.from_points(TRIANGLE)
    a = np.array([0.5, 0.0])  # a point robot touching the bottom edge
    w = build_world(P, [a, (0.5, 2.0)], 0.0)
    assert w.radius == w.settings.floor_radius == pytest.approx(0.02 * P.diameter)
    assert w.robots[0] == pytest.approx([0.5, -w.radius])
    assert w.robots[1] == pytest.approx([0.5, 2.0])  # far robot unchanged
    assert abs(w.penetration()) < 1e-12
    # a vertex contact is pushed along the bisector of the adjacent normals
    w2 = build_world(P, [(0.0, 0.0)], 0.0)
    assert np.linalg.norm(w2.robots[0]) == pytest.approx(w2.radius)
    assert w2.robots[0][0] < 0 and w2.robots[0][1] < 0


def test_bad_robots_rejected() -> None:
    P = Polygon.from_points(TRIANGLE)
    with pytest.raises(RobotInsidePolygonError) as info:
        build_world(P, [(0.5, 0.3)], 0.1)
    assert info.value.robot == 0
    with pytest.raises(RobotInsidePolygonError):
        build_world(P, [(0.5, -0.05)], 0.1)  # overlaps by 0.05


def test_penetration_measures_depth() -> None:
    P = Polygon.from_points(L_SHAPE)
    w = build_world(P, [(1.5, 1.1), (3.0, 3.0)], 0.1)  # robot 0 touches the step of the L from above
    assert w.penetration() == pytest.approx(0.0, abs=1e-12)
    w.body.position = (w.body.position[0], w.body.position[1] + 0.03)
    w.space.reindex_shapes_for_body(w.body)
    w.space.step(1e-9)
    assert w.penetration() == pytest.approx(0.03, rel=1e-6)


def test_polar_moment_matches_pymunk_for_convex() -> None:
    import pymunk

    rng = np.random.default_rng(3)
    for _ in range(5):
        P = Polygon.from_points(random_convex(rng, 7))
        ref = pymunk.moment_for_poly(2.0, [tuple(v) for v in P.vertices - P.centroid])
        assert polar_moment(P, 2.0) == pytest.approx(ref, rel=1e-9)
    # L-shape: two unit... squares of a 2x2 with one removed: sum of parts by the parallel-axis theorem
    L = Polygon.from_points(L_SHAPE)
    c = L.centroid
    parts = [((0.5, 0.5)), ((1.5, 0.5)), ((0.5, 1.5))]
    ref = sum(1 / 3 * (1 / 6 + ((np.array(p) - c) ** 2).sum()) for p in parts)
    assert polar_moment(L, 1.0) == pytest.approx(ref, rel=1e-12)


def test_escaped_exact_threshold() -> None:
    P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    r = 0.1
    w = build_world(P, [(-r, 0.5), (1 + r, 0.5)], r)
    assert not w.escaped()
    # slide up: the square's hull separates from the segment of robot discs once its bottom
    # edge is above y = 0.5 + r
    for dy, expected in ((0.5 + r - 1e-3, False), (0.5 + r + 1e-3, True)):
        w.body.position = (0.5, 0.5 + dy)
        assert w.escaped() is expected
    # no robots at all: free
    assert build_world(P, np.zeros((0, 2)), r).escaped()


def test_escaped_with_surrounding_robots() -> None:
    P = Polygon.regular(6, 1.0)
    ang = np.arange(3) * 2 * math.pi / 3 + math.pi / 6
    robots = 1.5 * np.c_[np.cos(ang), np.sin(ang)]
    w = build_world(P, robots, 0.1)
    assert not w.escaped()
    w.body.position = (10.0, 0.0)
    assert w.escaped()
    w.body.position = (1.6, 0.0)  # centroid outside the robots' hull, but the hexagon still overlaps it
    assert not w.escaped()


def _placed_hull(w, x: float, y: float, th: float) -> np.ndarray:  # noqa: ANN001
    c, s = math.cos(th), math.sin(th)
    return w.hull_local @ np.array([[c, s], [-s, c]]) + (x, y)


@pytest.mark.parametrize("shape", ["ninegon", "64-gon"])
def test_escape_check_exact_and_its_budgets_sound(shape: str) -> None:
    # The trial loop skips escape tests on the strength of the budgets _escape_check returns;
    # check its verdict against the brute-force gap, and that a pose reached by moving less
    # than a budget is, by the brute force, still not escaped.
    P = Polygon.from_points(NINEGON) if shape == "ninegon" else Polygon.from_points(regular(64))
    rng = np.random.default_rng(11)
    D = P.diameter
    c0 = P.centroid
    ang = rng.uniform(0, 2 * math.pi, 3)
    robots = c0 + (0.5 * D + 0.1) * np.c_[np.cos(ang), np.sin(ang)]
    w = build_world(P, robots, 0.05 * D)
    t = w._escape_threshold
    Rc = w.circumradius
    kinds = {"centroid": 0, "point": 0, "escaped": 0, "near": 0}
    for _ in range(300):
        x, y = c0 + rng.uniform(-1.2 * D, 1.2 * D, 2)
        th = rng.uniform(-math.pi, math.pi)
        g = gap_all_directions(_placed_hull(w, x, y, th), w.robots)
        escaped, cb, pb = w._escape_check(x, y, th)
        if abs(g - t) > 1e-9 * D:
            assert escaped is (g > t)
        kinds["near"] += 0 < g <= 2 * t  # the vertex-to-edge distance branch
        if escaped:
            kinds["escaped"] += 1
            continue
        if cb <= 0 and pb <= 0:
            continue  # no promise made
        kinds["centroid" if cb > 0 else "point"] += 1
        for _ in range(5):
            frac = rng.uniform(0.0, 0.999)
            if cb > 0:  # move the centroid less than cb, rotate freely
                u = rng.normal(size=2)
                x2, y2 = np.array([x, y]) + frac * cb * u / np.linalg.norm(u)
                th2 = rng.uniform(-math.pi, math.pi)
            else:  # move every point less than pb: translation d plus rotation with d + R|dθ| < pb
                split = rng.uniform()
                u = rng.normal(size=2)
                x2, y2 = np.array([x, y]) + split * frac * pb * u / np.linalg.norm(u)
                th2 = th + rng.choice([-1, 1]) * (1 - split) * frac * pb / Rc
            assert gap_all_directions(_placed_hull(w, x2, y2, th2), w.robots) <= t
    assert min(kinds.values()) > 0, kinds  # every branch exercised
