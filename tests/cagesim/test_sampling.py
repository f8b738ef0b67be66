"""The sampling design: declared uniform share, band shares, points in their bands, determinism."""

from __future__ import annotations

import numpy as np
import shapely

from cagesim.validation.sampling import BAND_EDGES, design_sample, stratified_sample

D = 2.0
REGION = shapely.Polygon([(0, 0), (1, 0), (1, 0.6), (0, 0.6)])
DOMAIN = (-0.5, -0.5, 1.5, 1.1)
EXCLUDED = shapely.Point(0.5, 1.0).buffer(0.2)


def test_band_shares_and_membership() -> None:
    pts, design = design_sample(400, 5, DOMAIN, REGION, EXCLUDED, D, uniform_share=0.3)
    assert pts.shape == (400, 2) and design.total == 400
    assert design.uniform == 120
    assert sum(design.band_counts) == 280 and max(design.band_counts) - min(design.band_counts) <= 1
    d = shapely.distance(REGION.boundary, shapely.points(pts)) / D
    # declared: >= 50 % of the samples within 5 % D of the boundary
    assert (d < 0.05).mean() >= 0.5
    k = design.uniform
    for lo, hi, n in zip(BAND_EDGES[:-1], BAND_EDGES[1:], design.band_counts):
        band = d[k : k + n]
        assert ((band >= lo - 1e-9) & (band < hi + 1e-9)).all()
        k += n
    # band samples avoid the excluded area and stay in the domain; both sides of the boundary are sampled
    bp = pts[design.uniform :]
    assert not shapely.contains_xy(EXCLUDED, bp[:, 0], bp[:, 1]).any()
    assert shapely.contains_xy(shapely.box(*DOMAIN), bp[:, 0], bp[:, 1]).all()
    inside = shapely.contains_xy(REGION, bp[:, 0], bp[:, 1])
    assert 0.2 < inside.mean() < 0.8
    assert "declared" in design.describe()


def test_deterministic_and_uniform_stage_is_the_stratified_sample() -> None:
    a, da = design_sample(200, 9, DOMAIN, REGION, None, D)
    b, db = design_sample(200, 9, DOMAIN, REGION, None, D)
    assert np.array_equal(a, b) and da == db
    assert np.array_equal(a[: da.uniform], stratified_sample(DOMAIN, da.uniform, 9))
    c, _ = design_sample(200, 10, DOMAIN, REGION, None, D)
    assert not np.array_equal(a, c)


def test_empty_region_falls_back_to_uniform() -> None:
    pts, design = design_sample(50, 1, DOMAIN, shapely.Polygon(), None, D)
    assert design.uniform == 50 and sum(design.band_counts) == 0 and design.note
    assert np.array_equal(pts, stratified_sample(DOMAIN, 50, 1))
