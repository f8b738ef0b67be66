"""cage_quality: the quality record's margins hold (independent re-checks at moved placements)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import (
    CageStatus,
    ClearanceStatus,
    EnergyStatus,
    Polygon,
    cage_quality,
    check_proof,
    verify_cage,
)

SQUARE = Polygon.from_points([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])


def ring(k: int, Rc: float, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * math.pi * np.arange(k) / k
    return np.c_[Rc * np.cos(a), Rc * np.sin(a)]


def moved(R: np.ndarray, m: float, seed: int) -> np.ndarray:
    """Every robot moved by 0.98 m, at random outward or along the tangent of its circle about the origin
    (so the placements stay valid: the margin speaks of displacements that leave the start collision-free)."""
    rng = np.random.default_rng(seed)
    radial = R / np.hypot(R[:, 0], R[:, 1])[:, None]
    tangent = np.c_[-radial[:, 1], radial[:, 0]] * rng.choice([-1.0, 1.0], len(R))[:, None]
    d = np.where(rng.random(len(R))[:, None] < 0.5, radial, tangent)
    return R + 0.98 * m * d


def test_captured_margin_holds_for_all_robots_at_once() -> None:
    R, r = np.array([(-0.75, 0.0), (0.75, 0.0), (0.0, -0.75), (0.0, 0.75)]), 0.2
    q = cage_quality(SQUARE, R, r, each=False, tolerance=0.01)
    assert q.status == CageStatus.CAPTURED
    assert q.clearance.status == ClearanceStatus.CAGED
    assert 0 < q.margin <= r
    assert q.margin_proof is not None and q.margin_radius == pytest.approx(r - q.margin)
    assert check_proof(SQUARE, R, q.margin_radius, q.margin_proof)
    np.testing.assert_allclose(q.robot_margins, q.margin)
    for seed in range(3):
        v = verify_cage(SQUARE, moved(R, q.margin, seed), r)
        assert v.status in (CageStatus.CAPTURED, CageStatus.UNDECIDED)
    assert q.energy is None


def test_escape_margin_is_the_widest_path_clearance() -> None:
    """Square in the ring of four discs (closed form ε* ≈ 0.1571, see test_clearance): robots moved by up to the margin still let it out."""
    R, r = ring(4, 1.0, math.pi / 4), 0.05
    q = cage_quality(SQUARE, R, r, tolerance=0.01, field=(0.0, -1.0))
    assert q.status == CageStatus.ESCAPES
    exact = math.sqrt(2) / 2 - 0.5 - r
    assert q.clearance.lower <= exact <= q.clearance.upper
    assert 0 < q.margin <= q.clearance.upper
    assert q.margin >= q.clearance.lower - 1e-9  # the robots are all that bound the widest path here
    assert np.all(q.robot_margins >= q.margin)
    for seed in range(3):
        v = verify_cage(SQUARE, moved(R, q.margin, seed), r)
        assert v.status in (CageStatus.ESCAPES, CageStatus.UNDECIDED)
    assert q.energy is not None and q.energy.status in (EnergyStatus.BOUNDED, EnergyStatus.GAP)
    assert q.energy.lower <= q.energy.upper
    text = q.explain()
    assert "placement margin" in text and "escape clearance" in text and "escape energy" in text


def test_one_at_a_time_margins_of_a_capture() -> None:
    R = np.array([(-0.6, 0.0), (0.6, 0.0), (0.0, -0.6), (0.0, 0.6)])
    q = cage_quality(SQUARE, R, 0.0, tolerance=0.01)
    assert q.status == CageStatus.CAPTURED
    assert q.margin == 0.0  # point robots: no all-at-once shrink exists
    assert "point robots" in q.margin_basis
    assert np.all(q.robot_margins > 0)
    i = 2
    for seed in range(2):
        Rm = R.copy()
        Rm[i] = moved(R[i : i + 1], float(q.robot_margins[i]), seed)[0]
        assert verify_cage(SQUARE, Rm, 0.0).status in (CageStatus.CAPTURED, CageStatus.UNDECIDED)
