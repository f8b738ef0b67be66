"""The direct (translation-only) escape of issue 17's query speed: escapes found without a slice evaluation are
collision-free (the independent dense swept check), end hull-disjoint, are cut where the hulls first separate,
and give the verdict the slice search gives on the same placements; a cage is never "escaped" that way.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from analytic import CageStatus, Polygon, check_proof, verify_cage
from analytic.cage import Part, Scene
from analytic.cage.legs import path_length
from analytic.cage.verify import PATH_STEP, direct_escape, verify_scene
from tests.analytic.test_cage import check_escape

ROOT = Path(__file__).resolve().parents[2]
SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
CAGE4 = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]


def _ninegon_scenes(count: int, seed: int = 7) -> tuple[Polygon, list[np.ndarray]]:
    """The nine-gon of scenarios/ninegon.toml, robots a and b touching it, c drawn in its sampling box."""
    d = tomllib.loads((ROOT / "scenarios" / "ninegon.toml").read_text())
    P = Polygon.from_points(d["polygon"]["vertices"])
    a, b, box = np.array(d["robots"]["a"]), np.array(d["robots"]["b"]), d["sampling"]["bounds"]
    rng = np.random.default_rng(seed)
    out: list[np.ndarray] = []
    while len(out) < count:
        c = rng.uniform(box[:2], box[2:])
        if P.signed_distance(c[None, :])[0] > 1e-6 * P.diameter:
            out.append(np.array([a, b, c]))
    return P, out


# ------------------------------------------------------------------------------ direct escapes
def test_a_direct_escape_is_collision_free_cut_and_needs_no_slice() -> None:
    """Three robots touching three sides of a square: the part translates out through the fourth, found
    without slice evaluations (the old code needed at least 4); the path passes the dense swept check."""
    robots = np.array([(-0.0, 0.5), (1.0, 0.5), (0.5, 0.0)])
    v = verify_cage(SQUARE, robots)
    assert v.status == CageStatus.ESCAPES and v.evaluations == 0
    check_escape(SQUARE, robots, 0.0, v)
    assert np.all(v.path[:, 2] == 0.0)  # translations only
    assert len(v.path) < 100
    assert v.length == pytest.approx(path_length(Scene.build(SQUARE, robots), v.path))
    # cut where the hulls first separate: every pose before the cleared end still overlaps the robots' hull
    scene = Scene.build(SQUARE, robots)
    esc = scene.escaped_many(v.path)
    first = int(np.argmax(esc))
    assert esc[first] and not np.any(esc[:first]) and np.all(esc[first:])


def test_two_leg_direct_escapes_bend_and_pass_the_swept_check() -> None:
    """Nine-gon placements whose single straight translations are all blocked (the old code refined to 20
    slices for them) escape through a bent two-leg translation, exactly checked."""
    P, scenes = _ninegon_scenes(6)
    part = Part(P, 0.0)
    bent = 0
    for R in scenes:
        scene = Scene.build(part, R)
        path = direct_escape(scene, PATH_STEP * scene.D)
        if path is None:
            continue
        v = verify_cage(part, R)
        assert v.status == CageStatus.ESCAPES and v.evaluations == 0
        check_escape(P, R, 0.0, v)
        # up to its first escape pose (before the clearing move) a one-leg path runs straight
        esc = scene.escaped_many(v.path)
        legs = v.path[: int(np.argmax(esc)) + 1, :2]
        d = np.diff(legs, axis=0)
        heading = np.arctan2(d[:, 1], d[:, 0])
        bent += int(np.ptp(heading) > 1e-6)
    assert bent >= 2


def test_direct_escapes_give_the_verdicts_of_the_slice_search() -> None:
    """On 24 nine-gon placements (captured and escaping ones), the public query (direct escape first) and the
    slice search alone (``shorten=False`` does not try it) agree wherever both decide; capture proofs pass."""
    P, scenes = _ninegon_scenes(24, seed=11)
    part = Part(P, 0.0)
    statuses = set()
    for R in scenes:
        v = verify_cage(part, R)
        s = verify_scene(Scene.build(part, R), 0.01)
        if v.decided and s.decided:
            assert v.status == s.status, R.tolist()
        statuses.add(v.status)
        if v.status == CageStatus.CAPTURED:
            assert check_proof(P, R, 0.0, v.proof)
        elif v.status == CageStatus.ESCAPES:
            check_escape(P, R, 0.0, v)
    assert {CageStatus.CAPTURED, CageStatus.ESCAPES} <= statuses


def test_no_direct_escape_out_of_a_cage() -> None:
    scene = Scene.build(SQUARE, CAGE4)
    assert direct_escape(scene, PATH_STEP * scene.D) is None
    assert verify_cage(SQUARE, CAGE4).status == CageStatus.CAPTURED


def test_direct_escape_with_an_obstacle_and_disc_robots() -> None:
    """Disc robots touching the square and a wall beside it: a one-leg escape clear of the wall, or none."""
    r = 0.05
    robots = np.array([(-r, 0.5), (0.5, -r)])
    wall = np.array([(1.3, -1.0), (1.6, -1.0), (1.6, 2.0), (1.3, 2.0)])
    v = verify_cage(SQUARE, robots, r, obstacles=[wall])
    assert v.status == CageStatus.ESCAPES
    check_escape(SQUARE, robots, r, v, (wall,))
