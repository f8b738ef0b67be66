"""Escape paths a user can replay (issue 17, item 5): cut where the hulls separate, shortened, checked.

Before, the verifier's path ran on to a corner of a box about the scene: 115–781 poses,
2.3–15 D long on the shipped open scenarios. Now it stops at the first hull-disjoint pose
(then a short straight move clears the hulls by the path's clearance), its shortcuts are proved
collision-free, and :attr:`CageVerdict.length` reports ``Σ |Δt| + ρ |Δθ|``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analytic import CageStatus, verify_cage
from analytic.cage.legs import clearances, path_length
from analytic.cage.paths import subdivide
from analytic.cage.scene import Scene
from analytic.cage.shortcut import cut_at_escape, path_clearance, shorten_escape
from analytic.cage.verify import PATH_STEP, verify_scene
from analytic.tolerance import RES
from cagesim.scenario import Scenario
from tests.analytic.cage_checks import hull_escaped, swept_collision_free

REPO = Path(__file__).resolve().parents[2]


def load(name: str):
    sc = Scenario.load(REPO / "scenarios" / "cage" / f"{name}.toml")
    return sc.polygon, np.asarray(sc.robots, float), float(sc.radius)


@pytest.mark.parametrize("name", ["tee_open", "l_bracket_open", "comb_open"])
def test_escape_path_is_cut_short_and_checked(name: str) -> None:
    P, R, r = load(name)
    scene = Scene.build(P, R, r)
    raw = verify_scene(scene, 0.01, 4000)
    v = verify_cage(P, R, r, budget=4000)
    assert raw.status == v.status == CageStatus.ESCAPES
    assert raw.path is not None and v.path is not None
    path = np.asarray(v.path)
    # short: under 100 poses and at most half the raw path's length (which ran to the box corner)
    assert len(path) < 100 and len(path) < len(raw.path)
    assert v.length == pytest.approx(path_length(scene, path)) and v.length <= 0.5 * raw.length
    # replayable: starts at the start, collision-free (dense independent check), ends hull-disjoint
    np.testing.assert_allclose(path[0], scene.start, atol=1e-12)
    ok, why = swept_collision_free(P.vertices, R, r, path, step=5e-4 * P.diameter, slack=P.length_tol("contact"))
    assert ok, why
    assert hull_escaped(P.vertices, R, r, path[-1])
    # cut: before its first hull-disjoint pose nothing is escaped; after it, one straight translation
    first = next(k for k in range(len(path)) if scene.escaped(path[k]))
    tail = path[first:]
    assert np.all(tail[:, 2] == tail[0, 2])
    if len(tail) > 2:
        d = np.diff(tail[:, :2], axis=0)
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        assert np.all(np.abs(cross) <= 1e-9 * P.diameter**2)
    # steps stay within PATH_STEP · D
    d = np.diff(path, axis=0)
    assert np.max(np.hypot(d[:, 0], d[:, 1]) + scene.rho * np.abs(d[:, 2])) <= PATH_STEP * P.diameter * (1 + 1e-9)


def test_shortening_keeps_most_of_the_clearance() -> None:
    """The shortcuts keep the raw path's certified clearance up to RES.shortcut_keep (campaign margins)."""
    P, R, r = load("letter_s_open")
    scene = Scene.build(P, R, r)
    raw = verify_scene(scene, 0.01, 4000)
    assert raw.path is not None
    c_raw = path_clearance(scene, cut_at_escape(scene, raw.path))
    short = shorten_escape(scene, raw.path, PATH_STEP * P.diameter)
    assert c_raw > 0.01 * P.diameter  # this path has room: the check below is not vacuous
    dense = subdivide(short[1:], 1e-3 * P.diameter, scene.rho)  # after the kept first move
    assert float(np.min(clearances(scene, dense))) >= RES.shortcut_keep * c_raw * (1 - 1e-9)
    assert path_length(scene, short) < 0.25 * path_length(scene, raw.path)


def _random_scene(rng: np.random.Generator, with_obstacle: bool = False) -> Scene:
    """A seeded star-shaped part, 1–4 robots outside it (radius 0, or a small disc), an obstacle or not."""
    from analytic import Polygon

    n = int(rng.integers(3, 14))
    ang = (np.arange(n) + rng.uniform(0.1, 0.9, n)) * 2 * np.pi / n
    rad = rng.uniform(0.4, 1.0, n)
    P = Polygon.from_points(np.c_[rad * np.cos(ang), rad * np.sin(ang)] + rng.uniform(-3, 3, 2))
    R = P.centroid + rng.uniform(-2.0, 2.0, (int(rng.integers(1, 5)), 2))
    R = R[P.signed_distance(R) > 0.25]
    if not len(R):
        R = P.centroid[None, :] + np.array([[2.0, 0.0]])
    obstacles = []
    if with_obstacle:
        c = P.centroid + np.array([0.0, -2.5])
        obstacles = [c + np.array([[-0.5, -0.2], [0.5, -0.2], [0.5, 0.2], [-0.5, 0.2]])]
    return Scene.build(P, R, float(rng.choice([0.0, 0.05, 0.2])), obstacles)


def _touching_poses(rng: np.random.Generator, scene: Scene, count: int) -> np.ndarray:
    """Poses whose part hull vertex sits exactly at distance 0 or ``r`` from a vertex of the robots' hull
    (ties of :meth:`Scene.escaped`), or whose hull edge passes through one."""
    H, B = scene.hulls
    out = []
    for _ in range(count):
        th = float(rng.uniform(-7, 7))
        c, s = np.cos(th), np.sin(th)
        j = int(rng.integers(len(H)))
        v = H[j] if rng.random() < 0.5 else 0.5 * (H[j] + H[(j + 1) % len(H)])  # a vertex or an edge midpoint
        w = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])
        u = rng.normal(size=2)
        u /= np.hypot(*u)
        gap = float(rng.choice([0.0, scene.radius]))
        out.append([*(B[int(rng.integers(len(B)))] + gap * u - w), th])
    return np.array(out)


@pytest.mark.parametrize("seed", range(6))
def test_escaped_many_answers_as_escaped_pose_by_pose(seed: int) -> None:
    """The vectorised escape test (separating axes + vertex–edge distances) gives :meth:`Scene.escaped`'s
    answer on random poses and on touching ones (hull gap exactly 0 or ``r``)."""
    rng = np.random.default_rng(seed)
    for k in range(5):
        scene = _random_scene(rng, with_obstacle=k == 4)
        c = scene.polygon.centroid
        Q = np.vstack([np.c_[c + rng.uniform(-3, 3, (150, 2)), rng.uniform(-7, 7, 150)], _touching_poses(rng, scene, 80)])
        got = scene.escaped_many(Q)
        want = np.array([scene.escaped(q) for q in Q])
        assert got.dtype == bool and got.shape == (len(Q),)
        assert np.array_equal(got, want), np.flatnonzero(got != want)
        assert 0 < int(want.sum()) < len(Q)  # both answers occur


def test_hull_separation_figures() -> None:
    """Separating-axis gap and distance of a unit square from a point, a segment and a triangle."""
    from analytic.cage.scene import hull_separation, hull_vertices

    A = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    sat, d = hull_separation(A, hull_vertices([[3.0, 0.5]]))
    assert sat[0] == pytest.approx(2.0) and d[0] == pytest.approx(2.0)
    sat, d = hull_separation(A, hull_vertices([[2.0, 2.0], [3.0, 3.0]]))  # diagonal: the gap is along (1, 1)
    assert 0 < sat[0] <= d[0] and d[0] == pytest.approx(np.sqrt(2.0))
    # a segment crossing the square, no vertex inside the other: overlapping (sat ≤ 0), distances positive
    sat, d = hull_separation(A, hull_vertices([[-1.0, 0.5], [2.0, 0.5]]))
    assert sat[0] < 0
    sat, _ = hull_separation(A, hull_vertices([[1.5, -1.0], [1.5, 2.0], [3.0, 0.5]]))
    assert sat[0] == pytest.approx(0.5)


def test_cut_at_escape_is_the_first_escaped_pose() -> None:
    """:func:`cut_at_escape` stops at the first pose (after the start) that :meth:`Scene.escaped` accepts."""
    rng = np.random.default_rng(11)
    for _ in range(8):
        scene = _random_scene(rng)
        c = scene.polygon.centroid
        path = np.c_[c + np.cumsum(rng.normal(0, 0.3, (60, 2)), axis=0), np.cumsum(rng.normal(0, 0.2, 60))]
        flags = [scene.escaped(q) for q in path]
        cut = cut_at_escape(scene, path)
        first = next((k for k in range(1, len(path)) if flags[k]), None)
        assert len(cut) == (len(path) if first is None else first + 1)
        np.testing.assert_array_equal(cut, path[: len(cut)])


def _clearances_by_shapely(scene: Scene, poses: np.ndarray) -> np.ndarray:
    """The robots' clearance by shapely on the placed part: signed centre distance less ``r``."""
    import shapely

    parts = shapely.polygons(scene.part.placed_many(poses))
    pts = shapely.points(scene.robots)
    d = shapely.distance(shapely.get_exterior_ring(parts)[:, None], pts[None, :])
    inside = shapely.contains(parts[:, None], pts[None, :])
    return np.min(np.where(inside, -d, d), axis=1) - scene.radius


@pytest.mark.parametrize("seed", range(4))
def test_clearances_match_shapely(seed: int) -> None:
    """The vectorised clearance (robots turned into the part's frame) equals shapely's on the placed part,
    robots inside the part included (negative), to rounding."""
    rng = np.random.default_rng(100 + seed)
    for _ in range(6):
        scene = _random_scene(rng)
        c = scene.polygon.centroid
        Q = np.c_[c + rng.uniform(-1.5, 1.5, (300, 2)), rng.uniform(-7, 7, 300)]
        got, want = clearances(scene, Q), _clearances_by_shapely(scene, Q)
        assert np.any(want < -scene.radius)  # some robot centres inside the part
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * scene.D)


def test_triangle_adjacency_as_with_np_unique() -> None:
    """The shared edges of a cell's triangulation, grouped by a stable lexicographic sort, come out as
    with ``np.unique(axis=0)`` and a stable sort of its inverse (same pairs, same order: the path
    search visits triangles in that order)."""
    import shapely

    from analytic.cage.paths import cell_triangles, triangle_adjacency

    def reference(tris: np.ndarray) -> dict:
        a, b = tris, np.roll(tris, -1, axis=1)
        swap = (a[:, :, 0] > b[:, :, 0]) | ((a[:, :, 0] == b[:, :, 0]) & (a[:, :, 1] > b[:, :, 1]))
        lo = np.where(swap[:, :, None], b, a).reshape(-1, 2)
        hi = np.where(swap[:, :, None], a, b).reshape(-1, 2)
        owner = np.repeat(np.arange(len(tris)), 3)
        _, inv, counts = np.unique(np.c_[lo, hi], axis=0, return_inverse=True, return_counts=True)
        inv = inv.reshape(-1)
        order = np.argsort(inv, kind="stable")
        adj: dict = {}
        for e0, e1 in order[counts[inv[order]] == 2].reshape(-1, 2).tolist():
            mid = 0.5 * (lo[e0] + hi[e0])
            adj.setdefault(int(owner[e0]), []).append((int(owner[e1]), mid))
            adj.setdefault(int(owner[e1]), []).append((int(owner[e0]), mid))
        return adj

    rng = np.random.default_rng(4)
    for _ in range(6):
        box = shapely.box(-3, -3, 3, 3)
        holes = shapely.union_all([shapely.Point(*rng.uniform(-2, 2, 2)).buffer(float(rng.uniform(0.2, 0.6)), quad_segs=4) for _ in range(5)])
        tris = cell_triangles(box.difference(holes))
        got, want = triangle_adjacency(tris), reference(tris)
        assert got.keys() == want.keys() and len(got) > 10
        for k in want:
            assert [n for n, _ in got[k]] == [n for n, _ in want[k]]
            np.testing.assert_array_equal(np.array([m for _, m in got[k]]), np.array([m for _, m in want[k]]))


def test_subdivide_as_leg_by_leg() -> None:
    """:func:`subdivide` inserts, on a leg split into ``m`` steps, the poses at ``1/m, 2/m, …, 1`` of it
    (as building each leg's fractions one by one), and no point moves more than the step."""
    from analytic.cage.part import pose_steps

    rng = np.random.default_rng(0)
    for _ in range(50):
        P = np.cumsum(rng.normal(size=(int(rng.integers(2, 40)), 3)), axis=0)
        n = np.maximum(1, np.ceil(pose_steps(P, 1.3) / 0.05).astype(int))
        d = np.diff(P, axis=0)
        want = np.vstack([P[:1]] + [P[i] + d[i] * (np.arange(1, m + 1) / m)[:, None] for i, m in enumerate(n.tolist())])
        got = subdivide(P, 0.05, 1.3)
        np.testing.assert_array_equal(got, want)
        assert np.max(pose_steps(got, 1.3)) <= 0.05 * (1 + 1e-9)
