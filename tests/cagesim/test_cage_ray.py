"""cage_region's tiles on a real local Ray instance give the serial raster (the RayExecutor)."""

from __future__ import annotations

import numpy as np
import pytest

from analytic import Polygon, cage_region

ray = pytest.importorskip("ray")


def test_cage_region_on_ray_equals_serial() -> None:
    from cagesim.validation.backends import RayBackend

    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    fixed = np.array([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)])
    kw = dict(bounds=(-0.4, 1.0, 1.4, 1.5), resolution=17)  # a 17 × 17 raster above the part: 4 tiles
    serial = cage_region(square, fixed, 0.0, **kw)
    backend = RayBackend(workers=2)
    try:
        done: list[int] = []
        got = cage_region(square, fixed, 0.0, executor=backend.executor(), progress=lambda d, t: done.append(d), **kw)
    finally:
        backend.close()
    assert np.array_equal(got.mask, serial.mask) and np.array_equal(got.invalid, serial.invalid)
    assert np.array_equal(got.undecided, serial.undecided) and got.queries == serial.queries
    assert done == list(range(1, len(done) + 1)) and len(done) >= 2
    assert serial.mask.any() and serial.escapes.any()  # both verdicts occur: the comparison means something
