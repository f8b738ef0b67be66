"""``quality_map``: per-pixel certified bounds of escape clearance, free-robot margin and escape energy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import GeometryError, Polygon, escape_clearance, path_clearance, verify_cage
from analytic.cage.quality_map import SIMPLIFY_SLACK, PixelStatus, quality_map
from analytic.tolerance import TOL

SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
#: left, right, bottom fixed; the fourth robot (top) is the free one
ROBOTS = [(-0.2, 0.5), (1.2, 0.5), (0.5, -0.2), (0.5, 1.2)]
R = 0.1
BOX = (-0.6, -0.6, 1.6, 1.6)


@pytest.fixture(scope="module")
def cmap():
    return quality_map(SQUARE, ROBOTS, R, measure="clearance", resolution=5, bounds=BOX, tolerance=0.01)


def test_clearance_bounds_bracket_escape_clearance(cmap):
    D = SQUARE.diameter
    assert cmap.lower.shape == (5, 5) and cmap.measure == "clearance"
    checked = 0
    for j, i in [(0, 0), (4, 4), (4, 1), (3, 0), (4, 2)]:
        if cmap.status[j, i] == PixelStatus.INVALID:
            continue
        ec = escape_clearance(SQUARE, cmap.placement(j, i), R, tolerance=0.01)
        if cmap.status[j, i] == PixelStatus.CAGED:
            assert ec.status.value == "caged"
            continue
        # both intervals contain the true escape clearance: they must meet
        slack = TOL.length(D, "contact")
        assert cmap.lower[j, i] <= ec.upper + slack
        assert ec.lower <= cmap.upper[j, i] + slack
        assert cmap.lower[j, i] <= cmap.upper[j, i]
        checked += 1
    assert checked >= 3


def test_clearance_lower_is_a_real_path(cmap):
    # the lower bound of a pixel closed by path reuse is the certified clearance of some escape path:
    # the fixed robots' own widest path re-checked with the pixel's robot is one candidate
    fixed = np.array(ROBOTS[:3])
    base = escape_clearance(SQUARE, fixed, R, tolerance=0.01)
    j, i = 0, 0
    pc = path_clearance(SQUARE, cmap.placement(j, i), R, base.path)
    assert pc.escaped
    # (reused paths are thinned first, losing at most SIMPLIFY_SLACK of the target gap)
    assert cmap.lower[j, i] >= max(0.0, pc.value) - SIMPLIFY_SLACK * cmap.target - 1e-12
    # and the upper bound never exceeds the fixed robots' own (adding a robot only narrows escapes)
    ok = np.isfinite(cmap.upper)
    assert np.all(cmap.upper[ok] <= base.upper + 1e-12)


def test_caged_pixels_are_caged(cmap):
    js, is_ = np.nonzero(cmap.status == PixelStatus.CAGED)
    for j, i in list(zip(js, is_))[:2]:
        assert verify_cage(SQUARE, cmap.placement(j, i), R).status.value == "captured"
        assert cmap.lower[j, i] == -math.inf


def test_invalid_pixels():
    box = (-0.6, 0.1, 0.2, 0.9)  # pitch 0.2: centres x -0.5 … 0.1, y 0.2 … 0.8
    m = quality_map(SQUARE, ROBOTS[:3] + [(0, 0)], R, free=3, measure="clearance", resolution=4, bounds=box, tolerance=0.02)
    c = m.pixel_centres().reshape(-1, 2)
    D = SQUARE.diameter
    part = SQUARE.signed_distance(c) < R - TOL.length(D, "contact")
    fixed = np.array(ROBOTS[:3])
    near = np.min(np.hypot(c[:, None, 0] - fixed[None, :, 0], c[:, None, 1] - fixed[None, :, 1]), axis=1) < 2 * R
    want = (part | near).reshape(4, 4)
    assert part.any() and near.any() and not want.all()
    np.testing.assert_array_equal(m.invalid, want)
    assert np.all(np.isnan(m.lower[want])) and not np.any(np.isnan(m.lower[~want]))


def test_one_worker_equals_two():
    # 9 × 9 pixels = 4 tiles of MAP_TILE = 8; a wide box, so most pixels are closed by path reuse
    box = (-2.5, -2.5, 3.5, 3.5)
    a = quality_map(SQUARE, ROBOTS, R, measure="clearance", resolution=9, bounds=box, tolerance=0.05, workers=1)
    b = quality_map(SQUARE, ROBOTS, R, measure="clearance", resolution=9, bounds=box, tolerance=0.05, workers=2)
    assert a.reused > 0 and a.runs > 0
    np.testing.assert_array_equal(a.lower, b.lower)
    np.testing.assert_array_equal(a.upper, b.upper)
    np.testing.assert_array_equal(a.status, b.status)


def test_margin_map_is_certified():
    seen: list[int] = []
    m = quality_map(SQUARE, ROBOTS, R, measure="margin", resolution=4, bounds=BOX, progress=lambda d, t: seen.append(d))
    assert seen[-1] == 16 and seen == sorted(seen)
    valid = ~m.invalid
    assert np.all(m.lower[valid] >= 0) and np.all(m.upper[valid] >= m.lower[valid])
    rng = np.random.default_rng(0)
    cen = m.pixel_centres()
    for j, i in zip(*np.nonzero(valid & (m.lower > 0))):
        v0 = m.verdict[j, i]
        for _ in range(2):
            a = rng.uniform(0, 2 * math.pi)
            q = cen[j, i] + 0.95 * m.lower[j, i] * np.array([math.cos(a), math.sin(a)])
            if SQUARE.signed_distance(q[None, :])[0] < R:
                continue
            R2 = m.placement(j, i)
            R2[m.free] = q
            st = verify_cage(SQUARE, R2, R).status.value
            assert st != ("escapes" if v0 == 1 else "captured"), (j, i, q)


def test_energy_map_and_bad_input():
    e = quality_map(SQUARE, ROBOTS, R, measure="energy", field=(0, -1), resolution=2, bounds=BOX, tolerance=0.05)
    ok = ~e.invalid
    assert np.all(e.lower[ok] <= e.upper[ok])
    with pytest.raises(GeometryError, match="measure"):
        quality_map(SQUARE, ROBOTS, R, measure="width", resolution=2)
    with pytest.raises(GeometryError, match="free"):
        quality_map(SQUARE, ROBOTS, R, free=7, resolution=2)
    with pytest.raises(GeometryError, match="field"):
        quality_map(SQUARE, ROBOTS, R, field=(0, -1), resolution=2)
