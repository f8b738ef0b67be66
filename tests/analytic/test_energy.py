"""escape_energy: closed forms, the caged and field-free limits, certificates checked independently."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import (
    CageStatus,
    EnergyStatus,
    InputShapeError,
    NonFiniteError,
    Polygon,
    escape_energy,
    verify_cage,
)
from tests.analytic.cage_checks import hull_escaped, swept_collision_free

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
CAGE4 = np.array([[-0.1, 0.5], [1.1, 0.5], [0.5, -0.1], [0.5, 1.1]])
TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.8]])


def tilted_rectangle(w: float, h: float, t: float) -> tuple[np.ndarray, np.ndarray, float]:
    """A w × h rectangle standing on a corner in the V of two point fingers, and its escape energy.

    The corner V is at the origin; the long edge (length w) leaves it at +45°, the short edge
    (length h ≤ w) at +135°. The fingers touch the two edges at distance t from V, so both are at
    height ``y_f = t/√2`` and ``x = ±a``, ``a = t/√2``; the centroid is at
    ``c₀ = ((w − h)/(2√2), (w + h)/(2√2))``. Gravity is ``(0, −1)``.

    Closed form: ``E = y_f + h/2 − c₀_y``, valid for ``w/2 ≤ t ≤ h`` and ``t√2 < h``.

    *Lower bound.* The disc of radius ``h/2`` about the centroid lies in the part at every pose,
    so the centroid stays outside the two discs of radius ``h/2`` about the fingers; they overlap
    (``2a < h``), so on the lines ``x = ±a`` the centroid is at ``|y − y_f| ≥ h/2`` and, inside
    the strip ``|x| < a``, it stays above their union (where it starts, ``|c₀_x| < a``). An
    escape pose (part hull disjoint from the segment between the fingers) inside the strip needs
    ``y ≥ y_f + h/2``, else the inscribed disc contains the point ``(x, y_f)`` of the segment;
    leaving the strip means crossing ``x = ±a`` at ``y ≥ y_f + h/2``. So ``E ≥ y_f + h/2 − c₀_y``.

    *Upper bound (the lift-off path).* Turn the part clockwise about the right finger, which stays
    on the long edge at distance ``t ≥ w/2`` from V, i.e. at or beyond the foot of the
    perpendicular from the centroid (the edge's midpoint). With the edge at angle α (45° → 0) the
    centroid is at height ``y_f + (h/2) cos α − (t − w/2) sin α``, increasing to ``y_f + h/2``
    at α = 0. The left finger, turned counter-clockwise about the pivot in the part's frame, stays
    outside the short edge's line (signed distance ``2a (1 − cos φ − sin φ)/√2 < 0``). At α = 0
    the long edge is horizontal at the fingers' height; sliding right at constant height, then
    away, is an escape. So ``E ≤ y_f + h/2 − c₀_y``.
    """
    u = np.array([1.0, 1.0]) / math.sqrt(2.0)
    v = np.array([-1.0, 1.0]) / math.sqrt(2.0)
    V = np.array([[0.0, 0.0], w * u, w * u + h * v, h * v])
    fingers = np.array([t * u, t * v])
    c0 = 0.5 * (w * u + h * v)
    assert w / 2 <= t <= h and t * math.sqrt(2) < h
    return V, fingers, t / math.sqrt(2.0) + h / 2 - float(c0[1])


def check_path(V: np.ndarray, robots: np.ndarray, r: float, res, field=(0.0, -1.0), obstacles=()) -> None:
    """The upper bound's path is collision-free, ends at an escape pose and its potential peaks at upper."""
    path = np.asarray(res.path)
    P = Polygon.from_points(V)
    np.testing.assert_allclose(path[0], [*P.centroid, 0.0], atol=1e-12)
    ok, why = swept_collision_free(V, robots, r, path, obstacles=obstacles, step=2e-3 * P.diameter, slack=P.tol.contact * P.diameter)
    assert ok, why
    assert hull_escaped(V, robots, r, path[-1], obstacles)
    U = -(path[:, :2] @ np.asarray(field, float))
    assert math.isclose(float(U.max() - U[0]), res.upper, rel_tol=1e-9, abs_tol=1e-12)
    assert any(np.allclose(res.saddle, p) for p in path)


@pytest.mark.parametrize("w,h,t", [(1.2, 1.0, 0.65), (1.0, 1.0, 0.6), (1.3, 1.0, 0.68)])
def test_rectangle_on_two_fingers_closed_form(w, h, t):
    V, fingers, E = tilted_rectangle(w, h, t)
    res = escape_energy(V, fingers, 0.0, tolerance=0.05)
    assert res.status == EnergyStatus.BOUNDED
    assert res.lower <= E + 1e-9 <= res.upper + 2e-9
    assert res.upper - res.lower <= 0.05 * res.scale
    check_path(V, fingers, 0.0, res)


def test_rectangle_closed_form_mirrored_and_turned_with_the_field():
    """A rigid motion or mirror image of the whole scene, field included, keeps the escape energy."""
    V, fingers, E = tilted_rectangle(1.2, 1.0, 0.65)
    mirror = np.diag([-1.0, 1.0])
    Vm = (V @ mirror)[::-1]
    res = escape_energy(Vm, fingers @ mirror, 0.0, tolerance=0.05)
    assert res.lower <= E + 1e-9 <= res.upper + 2e-9
    a = 0.7
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    f = R @ np.array([0.0, -1.0])
    off = np.array([300.0, -200.0])  # far from the origin (the cap's half-plane is built beside the scene)
    res = escape_energy(V @ R.T + off, fingers @ R.T + off, 0.0, field=f, tolerance=0.05)
    assert res.lower <= E + 1e-9 <= res.upper + 2e-9
    assert res.upper - res.lower <= 0.05 * res.scale
    check_path(V @ R.T + off, fingers @ R.T + off, 0.0, res, field=f)


def test_energy_scales_with_g():
    """Doubling g doubles the escape energy: both bracketings hold the same value."""
    V, fingers, E = tilted_rectangle(1.2, 1.0, 0.65)
    one = escape_energy(V, fingers, field=(0.0, -1.0), tolerance=0.05)
    two = escape_energy(V, fingers, field=(0.0, -2.0), tolerance=0.05)
    assert two.scale == pytest.approx(2 * one.scale)
    assert max(one.lower, two.lower / 2) <= min(one.upper, two.upper / 2) + 1e-12
    assert two.lower <= 2 * E + 1e-9 <= two.upper + 2e-9


def test_convex_part_on_one_finger_costs_nothing():
    """A triangle on one point finger: the robots' hull is the finger itself, so any lift separates.

    Closed form ``E = 0`` (a lift by ε is an escape pose, costing ε): the bounds give
    ``lower = 0`` and ``upper`` below the tolerance.
    """
    res = escape_energy(TRIANGLE, [(0.4, 0.0)], 0.0, tolerance=0.01)
    assert res.status == EnergyStatus.BOUNDED
    assert res.lower == 0.0 and 0.0 <= res.upper <= 0.01 * res.scale
    check_path(TRIANGLE, np.array([(0.4, 0.0)]), 0.0, res)


def test_fully_caged_part_is_infinite():
    for f in [(0.0, -1.0), (0.3, 0.2), (-5.0, 0.0)]:
        res = escape_energy(SQUARE, CAGE4, 0.0, field=f)
        assert res.status == EnergyStatus.INFINITE
        assert math.isinf(res.lower) and math.isinf(res.upper) and res.path is None
        assert res.verdict.status == CageStatus.CAPTURED


@pytest.mark.parametrize(
    "V,robots,r",
    [
        (SQUARE, CAGE4, 0.0),
        (SQUARE, np.array([(-0.2, 0.5)]), 0.0),
        (SQUARE, np.array([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)]), 0.05),
        (tilted_rectangle(1.2, 1.0, 0.65)[0], tilted_rectangle(1.2, 1.0, 0.65)[1], 0.0),
    ],
)
def test_zero_field_is_verify_cage(V, robots, r):
    res = escape_energy(V, robots, r, field=(0.0, 0.0))
    v = verify_cage(V, robots, r)
    expect = {CageStatus.CAPTURED: EnergyStatus.INFINITE, CageStatus.ESCAPES: EnergyStatus.BOUNDED, CageStatus.UNDECIDED: EnergyStatus.GAP}
    assert res.status == expect[v.status]
    if v.status == CageStatus.ESCAPES:
        assert res.lower == res.upper == 0.0
        check_path(V, robots, r, res, field=(0.0, 0.0))


def test_field_away_from_the_fingers_costs_nothing():
    """Gravity pointing up pulls the rectangle off its fingers: escape energy 0."""
    V, fingers, _ = tilted_rectangle(1.2, 1.0, 0.65)
    res = escape_energy(V, fingers, field=(0.0, 1.0), tolerance=0.02)
    assert res.status == EnergyStatus.BOUNDED and res.lower == 0.0 and res.upper <= 0.02 * res.scale


def test_lower_bound_below_every_sampled_escape():
    """Independent of the graph: escape paths found by a dumb sampler never cost less than lower.

    The straight lift of the tilted rectangle until its corner clears the fingers' segment is
    checked collision-free and escaping by the independent checks; lower may not exceed its cost.
    """
    V, fingers, E = tilted_rectangle(1.2, 1.0, 0.65)
    res = escape_energy(V, fingers, tolerance=0.05)
    c0 = Polygon.from_points(V).centroid
    # straight lift until the corner clears the segment between the fingers
    lift = float(fingers[0, 1] - V[:, 1].min()) + 1e-6
    poses = np.array([[c0[0], c0[1] + s, 0.0] for s in np.linspace(0.0, lift, 200)])
    ok, why = swept_collision_free(V, fingers, 0.0, poses, step=1e-3, slack=1e-9)
    assert ok, why
    assert hull_escaped(V, fingers, 0.0, poses[-1])
    assert res.lower <= lift + 1e-12
    assert E < lift  # the turn is cheaper than the straight lift


def test_bad_field():
    with pytest.raises(InputShapeError):
        escape_energy(SQUARE, CAGE4, field=(1.0, 2.0, 3.0))
    with pytest.raises(NonFiniteError):
        escape_energy(SQUARE, CAGE4, field=(0.0, math.nan))
    with pytest.raises(InputShapeError):
        escape_energy(SQUARE, CAGE4, field="down")
    with pytest.raises(InputShapeError):
        escape_energy(SQUARE, CAGE4, tolerance=0.0)


def test_energy_map_matches_single_queries():
    """Each pixel of the map brackets the same value as a cold escape_energy at that placement."""
    from analytic import escape_energy_map

    fixed = CAGE4[:3]
    box = (0.3, 1.0, 0.7, 1.6)
    calls: list[tuple[int, int]] = []
    m = escape_energy_map(SQUARE, fixed, 0.0, bounds=box, resolution=2, tolerance=0.05, progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1][0] == calls[-1][1]
    assert m.status.shape == (2, 2) and m.lower.shape == (2, 2)
    assert m.caged.any() and not m.caged.all()
    c = m.pixel_centres()
    for j in range(2):
        for i in range(2):
            one = escape_energy(SQUARE, np.vstack([fixed, c[j, i]]), 0.0, tolerance=0.05)
            if math.isinf(one.lower):
                assert m.caged[j, i]
            else:
                assert max(one.lower, m.lower[j, i]) <= min(one.upper, m.upper[j, i]) + 1e-9
    freed = escape_energy_map(SQUARE, CAGE4, 0.0, free=3, bounds=box, resolution=2, tolerance=0.05, workers=2)
    np.testing.assert_array_equal(freed.status, m.status)
