"""verify_cage / check_proof: against Erickson et al., certificates re-checked independently,
invariance under rigid motions and mirror images, bad input."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    CageStatus,
    CaptureProblem,
    GeometryError,
    InputShapeError,
    NonFiniteError,
    PointCode,
    Polygon,
    RobotInsidePolygonError,
    SelfIntersectionError,
    capture_region,
    check_proof,
    classify,
    verify_cage,
)
from analytic.cage.scene import Scene
from analytic.errors import NoRobotsError
from tests.analytic.cage_checks import hull_escaped, swept_collision_free

REPO = Path(__file__).resolve().parents[2]
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
CAGE4 = np.array([[-0.1, 0.5], [1.1, 0.5], [0.5, -0.1], [0.5, 1.1]])
U_SHAPE = np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], dtype=float)


def _scenario(name: str) -> tuple[Polygon, np.ndarray, np.ndarray, float, tuple[float, ...]]:
    d = tomllib.loads((REPO / "scenarios" / name).read_text())
    P = Polygon.from_points(d["polygon"]["vertices"])
    r = d["robots"]
    return P, np.array(r["a"], float), np.array(r["b"], float), float(r.get("radius", 0.0)), tuple(d["sampling"]["bounds"])


def check_escape(P: Polygon, robots: np.ndarray, r: float, v, obstacles=()) -> None:
    """The escape path starts at the start pose and passes the independent swept and hull checks."""
    assert v.status == CageStatus.ESCAPES and v.path is not None
    path = np.asarray(v.path)
    assert path.ndim == 2 and path.shape[1] == 3
    np.testing.assert_allclose(path[0], [*P.centroid, 0.0], atol=1e-12)
    D = P.diameter
    ok, why = swept_collision_free(
        P.vertices, robots, r, path, obstacles=obstacles, step=2e-3 * D, slack=P.tol.contact * D
    )
    assert ok, why
    assert hull_escaped(P.vertices, robots, r, path[-1], obstacles)


# ---------------------------------------------------------------------------- 1. Erickson
@pytest.mark.slow
@pytest.mark.parametrize("name,samples", [("ninegon.toml", 70), ("ninegon_disc.toml", 40)])
def test_agrees_with_erickson_where_decided(name, samples):
    P, a, b, r, box = _scenario(name)
    problem = CaptureProblem(P, a, b, radius=r)
    region = capture_region(problem, resolution=96)
    geom = region.polygons()
    D = P.diameter
    rng = np.random.default_rng(12)
    pts = rng.uniform(box[:2], box[2:], (4 * samples, 2))
    cls = classify(problem, pts)
    valid = np.asarray(cls.code) != PointCode.INVALID
    margin = np.asarray(shapely.distance(geom.boundary, shapely.points(pts))) if not geom.is_empty else np.full(len(pts), np.inf)
    far = valid & (margin >= 0.01 * D)
    idx = np.flatnonzero(far)[:samples]
    captured = np.asarray(cls.captured)
    assert captured[idx].any() and (~captured[idx]).any()  # both verdicts exercised
    decided = proofs = 0
    for i in idx:
        v = verify_cage(P, [a, b, pts[i]], r)
        if v.status == CageStatus.UNDECIDED:
            continue
        decided += 1
        if v.status == CageStatus.CAPTURED and proofs < 3:
            proofs += 1
            assert check_proof(P, [a, b, pts[i]], r, v.proof)
        elif v.status == CageStatus.ESCAPES and i % 5 == 0:
            check_escape(P, np.array([a, b, pts[i]]), r, v)
        assert (v.status == CageStatus.CAPTURED) == bool(captured[i]), (pts[i].tolist(), v.status, cls.explain(int(i)))
    assert decided >= math.ceil(0.99 * len(idx)), f"decided {decided} of {len(idx)}"


# ---------------------------------------------------------------------------- 2. certificates
def test_square_in_four_robots_is_captured_with_a_checked_proof():
    v = verify_cage(SQUARE, CAGE4)
    assert v.status == CageStatus.CAPTURED and v.proof is not None and v.path is None
    assert check_proof(SQUARE, CAGE4, 0.0, v.proof)
    assert v.clearance >= 0


def test_corrupted_proofs_fail():
    v = verify_cage(SQUARE, CAGE4)
    proof = v.proof
    assert proof is not None
    reached = np.flatnonzero(proof.reached())
    assert len(reached) >= 2

    class Fake:
        def __init__(self, thetas, cells):
            self.thetas, self.cells = thetas, cells

    # (a) a reached slice loses its cells
    cells = list(proof.cells)
    cells[int(reached[len(reached) // 2])] = shapely.Polygon()
    assert not check_proof(SQUARE, CAGE4, 0.0, Fake(proof.thetas, cells))
    # (b) a cell shrunk: its boundary is no longer forbidden
    cells = list(proof.cells)
    k = int(reached[0])
    cells[k] = cells[k].buffer(-0.2 * math.sqrt(np.mean([c.area for c in proof.cells if not c.is_empty])))
    assert not check_proof(SQUARE, CAGE4, 0.0, Fake(proof.thetas, cells))
    # (c) a robot taken away: the same cells no longer hold the part
    assert not check_proof(SQUARE, CAGE4[:3], 0.0, proof)
    # (d) a gap in the partition
    assert not check_proof(SQUARE, CAGE4, 0.0, Fake(proof.thetas[:-1], list(proof.cells)[:-1]))
    # the untouched proof still holds
    assert check_proof(SQUARE, CAGE4, 0.0, proof)


@pytest.mark.parametrize(
    "robots,r",
    [
        ([(-0.1, 0.5)], 0.0),
        ([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)], 0.0),  # open at the top
        ([(-0.05, 0.5), (1.05, 0.5), (0.5, -0.05)], 0.05),  # discs touching, open at the top
        ([(0.5, -0.3), (-0.3, 0.5)], 0.3),  # two discs touching
    ],
)
def test_escape_paths_pass_the_swept_check(robots, r):
    robots = np.array(robots, float)
    v = verify_cage(SQUARE, robots, r)
    check_escape(Polygon.from_points(SQUARE), robots, r, v)


def test_nonconvex_part_uses_the_part_not_its_hull():
    # a robot inside the U's cavity: it lies inside the hull, yet the U slides off it
    P = Polygon.from_points(U_SHAPE)
    robots = np.array([[1.5, 2.0]])
    v = verify_cage(P, robots)
    check_escape(P, robots, 0.0, v)
    # the cavity robot plus robots round the outside that keep the U from sliding up or sideways
    robots = np.array([[1.5, 2.0], [-0.2, 1.5], [3.2, 1.5], [1.5, -0.2], [0.5, 3.2], [2.5, 3.2]])
    v = verify_cage(P, robots)
    assert v.status == CageStatus.CAPTURED
    assert check_proof(P, robots, 0.0, v.proof)


def test_obstacles_walls_cage_and_an_opening_lets_out():
    # a square in a box of four walls
    walls = [
        [(-0.3, -0.3), (1.3, -0.3), (1.3, -0.1), (-0.3, -0.1)],
        [(-0.3, 1.1), (1.3, 1.1), (1.3, 1.3), (-0.3, 1.3)],
        [(-0.3, -0.1), (-0.1, -0.1), (-0.1, 1.1), (-0.3, 1.1)],
        [(1.1, -0.1), (1.3, -0.1), (1.3, 1.1), (1.1, 1.1)],
    ]
    robots = np.array([[2.0, 2.0]])  # one robot far outside: the walls do the caging
    v = verify_cage(SQUARE, robots, obstacles=walls)
    assert v.status == CageStatus.CAPTURED
    assert check_proof(SQUARE, robots, 0.0, v.proof, obstacles=walls)
    # without the right wall the square slides out
    v = verify_cage(SQUARE, robots, obstacles=walls[:3])
    check_escape(Polygon.from_points(SQUARE), robots, 0.0, v, obstacles=walls[:3])


# ---------------------------------------------------------------------------- 3. invariance
SCENES = {
    "captured": (SQUARE, CAGE4, 0.0),
    "escapes": (SQUARE, CAGE4[:3], 0.0),
    "u_captured": (U_SHAPE, np.array([[1.5, 2.0], [-0.2, 1.5], [3.2, 1.5], [1.5, -0.2], [0.5, 3.2], [2.5, 3.2]]), 0.0),
    "u_escapes": (U_SHAPE, np.array([[1.5, 2.0], [-0.2, 1.5], [3.2, 1.5]]), 0.0),
}
BASE = {k: verify_cage(*v).status for k, v in SCENES.items()}


@settings(deadline=None, max_examples=12)
@given(
    name=st.sampled_from(sorted(SCENES)),
    rot=st.floats(-math.pi, math.pi),
    dx=st.floats(-50, 50),
    dy=st.floats(-50, 50),
    mirror=st.booleans(),
)
def test_rigid_motions_and_mirror_images_keep_the_verdict(name, rot, dx, dy, mirror):
    V, R, r = SCENES[name]

    def f(p):
        p = np.array(p, float)
        if mirror:
            p = p * [1.0, -1.0]
        c, s = math.cos(rot), math.sin(rot)
        return p @ np.array([[c, s], [-s, c]]) + [dx, dy]

    assert BASE[name] != CageStatus.UNDECIDED
    v = verify_cage(f(V), f(R), r)
    assert v.status == BASE[name]
    if v.status == CageStatus.CAPTURED:
        assert check_proof(f(V), f(R), r, v.proof)
    else:
        check_escape(Polygon.from_points(f(V)), f(R), r, v)


# ---------------------------------------------------------------------------- 4. bad input
def test_bad_input_raises_geometry_errors_naming_the_values():
    with pytest.raises(RobotInsidePolygonError) as e:
        verify_cage(SQUARE, [(0.5, 0.5), (2, 2)])
    assert e.value.robot == 0 and e.value.depth > 0
    with pytest.raises(RobotInsidePolygonError) as e:
        verify_cage(SQUARE, [(2, 2), (1.05, 0.5)], radius=0.1)
    assert e.value.robot == 1 and e.value.depth == pytest.approx(0.05)
    with pytest.raises(SelfIntersectionError) as e:
        verify_cage([(0, 0), (1, 1), (1, 0), (0, 1)], [(2, 2)])
    assert e.value.edges is not None
    with pytest.raises(NoRobotsError) as e:
        verify_cage(SQUARE, [])
    assert e.value.count == 0
    with pytest.raises(NonFiniteError) as e:
        verify_cage(SQUARE, [(2, 2), (float("nan"), 0)])
    assert e.value.index == 1
    with pytest.raises(NonFiniteError):
        verify_cage(SQUARE, [(2, 2)], radius=float("inf"))
    with pytest.raises(NonFiniteError):
        verify_cage([(0, 0), (1, 0), (float("inf"), 1)], [(2, 2)])
    with pytest.raises(InputShapeError):
        verify_cage(SQUARE, [(2, 2)], radius=-1)
    with pytest.raises(InputShapeError):
        verify_cage(SQUARE, [(2, 2)], tolerance=0)
    with pytest.raises(InputShapeError):
        verify_cage(SQUARE, [(2, 2)], budget=0)
    for err in (RobotInsidePolygonError, SelfIntersectionError, NoRobotsError, NonFiniteError, InputShapeError):
        assert issubclass(err, GeometryError)


def test_contact_at_the_start_is_not_collision():
    # four robots touching the square's edge midpoints: any turn pushes a corner half into a
    # robot, any translation into one: captured (immobile), with touching robots
    robots = np.array([[0.0, 0.5], [1.0, 0.5], [0.5, 0.0], [0.5, 1.0]])
    v = verify_cage(SQUARE, robots)
    assert v.status == CageStatus.CAPTURED
    assert check_proof(SQUARE, robots, 0.0, v.proof)
    # one robot touching only: it escapes, and its first move leaves the contact
    v = verify_cage(SQUARE, robots[:1])
    check_escape(Polygon.from_points(SQUARE), robots[:1], 0.0, v)


def test_translations_free_answers_as_translation_free_one_by_one() -> None:
    """The batched start-move check gives :func:`translation_free`'s answer for every target, with point
    robots and discs touching the part (contact allowed), an obstacle, and a zero move."""
    from analytic.cage.verify import translation_free, translations_free

    rng = np.random.default_rng(3)
    sq = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    wall = [np.array([[-0.5, -0.6], [1.5, -0.6], [1.5, -0.4], [-0.5, -0.4]])]
    for r, obstacles in ((0.0, []), (0.05, []), (0.05, wall)):
        robots = np.array([[-r, 0.5], [1.0 + r, 0.3], [0.5, 1.0 + r]])  # each touching an edge
        scene = Scene.build(sq, robots, r, obstacles)
        t0 = scene.start[:2]
        T = np.vstack([t0[None, :], t0 + rng.uniform(-0.8, 0.8, (120, 2)), t0 + 0.01 * rng.normal(size=(40, 2))])
        got = translations_free(scene, t0, T)
        want = np.array([translation_free(scene, t0, p) for p in T])
        assert np.array_equal(got, want)
        assert got[0] and 0 < int(got.sum()) < len(T)
