"""``plan_cage``: deterministic per seed; every returned quality re-proved independently."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import shapely

from analytic import GeometryError, Polygon, check_proof, path_clearance, verify_cage
from analytic.cage.plan import EVALS_PER_UNIT, all_robot_margin, plan_cage, ring_position

SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
R = 0.05


@pytest.fixture(scope="module")
def plan():
    return plan_cage(SQUARE, 4, R, budget=6, seed=1, top=3)


def test_deterministic_per_seed(plan):
    again = plan_cage(SQUARE, 4, R, budget=6, seed=1, top=3)
    assert [p.robots.tobytes() for p in plan.placements] == [p.robots.tobytes() for p in again.placements]
    assert [p.score for p in plan.placements] == [p.score for p in again.placements]
    assert plan.scored == again.scored and plan.evaluations == again.evaluations
    assert 0 < plan.evaluations <= 1.5 * 6 * EVALS_PER_UNIT  # the budget: B · EVALS_PER_UNIT slice evaluations (a run may end a round past it)
    other = plan_cage(SQUARE, 4, R, budget=3, seed=2, top=3)
    assert [p.robots.tobytes() for p in other.placements] != [p.robots.tobytes() for p in plan.placements]


def test_margin_reproved_at_moved_placements(plan):
    best = plan.best
    assert best is not None and best.status.value == "captured" and best.lower > 0
    keys = [(0 if p.status.value == "captured" else 1, -p.score) for p in plan.placements]
    assert keys == sorted(keys)
    rng = np.random.default_rng(5)
    m = best.lower
    k = len(best.robots)
    done = 0
    for trial in range(12):
        a = rng.uniform(0, 2 * math.pi, k)
        length = np.full(k, 0.98 * m) if trial % 2 == 0 else 0.98 * m * rng.uniform(0, 1, k)  # every robot at once
        moved = best.robots + np.c_[np.cos(a), np.sin(a)] * length[:, None]
        flip = SQUARE.signed_distance(moved) < R  # the claim is for collision-free moves: turn those robots round
        moved[flip] = (best.robots - np.c_[np.cos(a), np.sin(a)] * length[:, None])[flip]
        if np.any(SQUARE.signed_distance(moved) < R):
            continue
        v = verify_cage(SQUARE, moved, R, tolerance=0.005)
        assert v.status.value == "captured", (trial, moved)
        done += 1
    assert done >= 3


def test_all_robot_margin_matches_ladder():
    ring = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]
    v, m, refuted = all_robot_margin(SQUARE, ring, R)
    assert v.status.value == "captured" and 0 < m < refuted
    # erosion ≥ the refuted step is not proved: a capture at radius r + ... is not claimed
    v2, m2, _ = all_robot_margin(SQUARE, [(-0.5, 0.5), (1.5, 0.5)], R)
    assert v2.status.value == "escapes" and m2 == 0


def test_clearance_plan_reverified():
    p = plan_cage(SQUARE, 3, R, measure="clearance", budget=3, seed=0, top=3)
    assert p.placements
    ups = [q.score for q in p.placements]
    assert ups == sorted(ups)
    checked = 0
    for q in p.placements:
        ec = q.clearance
        assert ec is not None
        if ec.status.value == "caged":
            continue
        checked += 1
        if math.isfinite(ec.lower):
            # halved finely: a shortened escape path may hug a robot, where the default bound is too coarse
            pc = path_clearance(SQUARE, q.robots, R, ec.path, resolution=1e-7)
            assert pc.escaped and pc.value >= ec.lower - 1e-9
        if ec.upper_by == "proof":
            assert check_proof(SQUARE, q.robots, ec.proof_radius, ec.proof, obstacles=ec.proof_obstacles)
    assert checked >= 1


def test_translation_escape_is_certified():
    p = plan_cage(SQUARE, 1, R, budget=1, seed=0, top=2)
    q = p.placements[0]
    assert q.status.value == "escapes" and q.verdict is None and q.escape_path is not None
    pc = path_clearance(SQUARE, q.robots, R, q.escape_path)
    assert pc.escaped and pc.value > 0


def test_region_ring_and_bad_input():
    region = [(-1, -1), (2, -1), (2, 0.5), (-1, 0.5)]  # robots only in the lower half
    p = plan_cage(SQUARE, 2, R, budget=2, seed=0, region=region, measure="clearance")
    for q in p.placements:
        assert np.all(q.robots[:, 1] <= 0.5)
    pt = ring_position(SQUARE, R, 0.3, 0.02)
    assert abs(SQUARE.signed_distance(pt[None, :])[0] - (R + 0.02)) < 1e-3
    for kw, word in (({"k": 0}, "k should"), ({"measure": "width"}, "measure"), ({"measure": "energy"}, "field"), ({"budget": 0}, "budget")):
        args = {"k": 3, **kw}
        with pytest.raises(GeometryError, match=word):
            plan_cage(SQUARE, args.pop("k"), R, **args)


def test_a_part_anywhere_in_the_plane():
    """No probe robot: a part covering the point a far-away probe would have used is planned like any other."""
    P = Polygon.from_points([(5470.0, -1.0), (5474.0, -1.0), (5474.0, 1.0), (5470.0, 1.0)])   # covers (1000(1 + D), 0), D = √20
    assert P.to_shapely().contains(shapely.Point(1000 * (1 + P.diameter), 0.0))
    p = plan_cage(P, 3, 0.05 * P.diameter, budget=2, seed=0, top=1)
    assert len(p.placements) == 1


def test_letter_s_reaches_the_grid_cage():
    """The letter S with four robots: the best cage of the exhaustive grid (every 4-subset of 8 ring
    positions at r + 1 % D; ``benchmarks/bench_plan.py``: subset (1, 2, 6, 7)) pinches the two bowls,
    a pattern the old spread sets ranked by blocking depth never reached (0.63 % D against 3.49 % D).
    The plan must reach 90 % of that cage's certified margin, and its own margin is re-proved."""
    d = tomllib.loads((Path(__file__).resolve().parents[2] / "scenarios" / "cage" / "letter_s_open.toml").read_text())
    S = Polygon.from_points(d["polygon"]["vertices"])
    r = float(d["robots"]["radius"])
    D = S.diameter
    grid = np.array([ring_position(S, r, j / 8, 0.01 * D) for j in (1, 2, 6, 7)])
    _, grid_m, _ = all_robot_margin(S, grid, r)
    assert grid_m > 0.02 * D
    plan = plan_cage(S, 4, r, budget=12, seed=0, top=1)
    best = plan.best
    assert best is not None and best.status.value == "captured"
    assert best.lower >= 0.9 * grid_m, (best.lower / D, grid_m / D)
    v, again, _ = all_robot_margin(S, best.robots, r, ladder=[best.lower])  # an independent run at that erosion
    assert v.status.value == "captured" and again == best.lower


def test_letter_s_three_robots_within_the_default_budget():
    """The letter S with three robots, at the CLI's default budget (15): the exhaustive grid of
    ``benchmarks/bench_plan.py`` (every 3-subset of 8 ring positions at r + 1 % D) holds one cage,
    subset (1, 5, 6), of a small margin; the old search found no cage at all. The plan must find a
    cage whose margin is at least 90 % of what that grid cage is proved to have on the low ladder
    steps, and its own margin is re-proved by an independent run."""
    d = tomllib.loads((Path(__file__).resolve().parents[2] / "scenarios" / "cage" / "letter_s_open.toml").read_text())
    S = Polygon.from_points(d["polygon"]["vertices"])
    r = float(d["robots"]["radius"])
    D = S.diameter
    plan = plan_cage(S, 3, r, budget=15, seed=0, top=1)
    best = plan.best
    assert best is not None and best.status.value == "captured" and best.lower > 0, plan.search
    grid = np.array([ring_position(S, r, j / 8, 0.01 * D) for j in (1, 5, 6)])
    low = [0.002 * D * 1.1**j for j in range(4)]  # the grid cage's margin is 0.22 % D (bench_plan); these steps bracket it
    v, grid_m, _ = all_robot_margin(S, grid, r, ladder=low)
    assert v.status.value == "captured" and grid_m > 0
    assert best.lower >= 0.9 * grid_m, (best.lower / D, grid_m / D)
    again, m, _ = all_robot_margin(S, best.robots, r, ladder=[best.lower])
    assert again.status.value == "captured" and m == best.lower
