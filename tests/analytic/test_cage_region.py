"""cage_region: the raster agrees with Erickson's classifier and with cold verify_cage queries."""

from __future__ import annotations

import numpy as np
import pytest

from analytic import CageStatus, CaptureProblem, PointCode, Polygon, cage_region, classify, verify_cage
from analytic.errors import InputShapeError, ProblemSizeError
from tests.analytic.test_cage import _scenario


@pytest.fixture(scope="module")
def ninegon():
    P, a, b, r, box = _scenario("ninegon.toml")
    return P, a, b, r, box


@pytest.mark.slow
def test_region_agrees_with_erickson_where_decided(ninegon):
    P, a, b, r, box = ninegon
    N = 12
    calls = []
    reg = cage_region(P, [a, b], r, bounds=box, resolution=N, progress=lambda d, t: calls.append((d, t)))
    assert reg.mask.shape == reg.undecided.shape == reg.invalid.shape == (N, N)
    assert calls and calls[-1][0] == calls[-1][1]
    centres = reg.pixel_centres().reshape(-1, 2)
    cls = classify(CaptureProblem(P, a, b, radius=r), centres)
    cap = np.asarray(cls.captured).reshape(N, N)
    inv = (np.asarray(cls.code) == PointCode.INVALID).reshape(N, N)
    assert np.array_equal(inv, reg.invalid)
    decided = ~(reg.undecided | reg.invalid)
    assert np.array_equal(reg.mask[decided], cap[decided])
    assert reg.mask.any() and reg.escapes.any()
    assert reg.undecided.sum() <= 0.1 * (~reg.invalid).sum()
    assert reg.queries < (~reg.invalid).sum()  # incremental: fewer queries than pixels
    # row 0 is at ymin: a captured pixel's centre has a captured cold query
    j, i = np.argwhere(reg.mask)[0]
    c = reg.pixel_centres()[j, i]
    assert verify_cage(P, [a, b, c], r).status == CageStatus.CAPTURED


def test_free_index_and_pool_give_the_same_raster():
    sq = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = np.array([[-0.1, 0.5], [1.1, 0.5], [0.5, -0.1], [0.5, 1.1]])
    box = (0.3, 1.05, 0.7, 1.85)
    one = cage_region(sq, robots[:3], 0.0, bounds=box, resolution=4)
    alt = cage_region(sq, robots, 0.0, free=3, bounds=box, resolution=4, workers=2)
    assert np.array_equal(one.mask, alt.mask) and np.array_equal(one.undecided, alt.undecided)
    assert one.mask.any() and one.escapes.any()  # near the top edge it cages, far above it does not
    for j, i in np.argwhere(one.mask | one.escapes)[::3]:
        c = one.pixel_centres()[j, i]
        v = verify_cage(sq, np.vstack([robots[:3], c]))
        if v.status != CageStatus.UNDECIDED:
            assert (v.status == CageStatus.CAPTURED) == bool(one.mask[j, i])


def test_bad_region_arguments():
    sq = [(0, 0), (1, 0), (1, 1), (0, 1)]
    with pytest.raises(InputShapeError):
        cage_region(sq, [(2, 2)], resolution=1)
    with pytest.raises(ProblemSizeError):
        cage_region(sq, [(2, 2)], resolution=5000)
    with pytest.raises(InputShapeError):
        cage_region(sq, [(2, 2)], bounds=(1, 1, 0, 0))
    with pytest.raises(InputShapeError):
        cage_region(sq, [(2, 2)], free=3)
