"""The bottleneck search behind escape_energy, checked against shapely and against independent escapes.

* :func:`analytic.cage.sublevel.meet` (do two triangles meet, and where is the potential lowest on
  their intersection) against shapely's exact intersection;
* the links of one slice's triangulation against the connected components of the capped free
  set ``F ∩ {U ≤ e}`` computed by shapely, at several levels ``e``;
* ``lower`` never above the cost of escape paths built and checked without the library (straight
  lifts in many directions, rigid turns about each finger followed by a lift), ``upper`` with its
  checked path, on a pentagon resting on two fingers (no closed form there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from analytic import EnergyStatus, Polygon, escape_energy
from analytic.cage.evaluators import Evaluations, ReferenceEvaluator, components
from analytic.cage.scene import Scene
from analytic.cage.sublevel import SublevelSearch, meet
from tests.analytic.cage_checks import hull_escaped, place, swept_collision_free
from tests.analytic.test_energy import check_path


def test_meet_matches_shapely_intersection():
    rng = np.random.default_rng(7)
    A = rng.random((400, 3, 2))
    B = rng.random((400, 3, 2)) * 0.8 + 0.1
    # a few pairs sharing a vertex or an edge, and one touching at a point only
    B[:40, 0] = A[:40, 1]
    B[40:60, :2] = A[40:60, [2, 0]]
    A[60] = [[0, 0], [1, 0], [0, 1]]
    B[60] = [[1, 0], [2, 0], [1.5, 1]]
    u = np.array([0.6, -0.8])
    ok, s, p = meet(A, B, u, 1e-12)
    P = shapely.polygons(np.concatenate([A, A[:, :1]], axis=1))
    Q = shapely.polygons(np.concatenate([B, B[:, :1]], axis=1))
    inter = shapely.intersection(P, Q)
    want = ~shapely.is_empty(inter)
    np.testing.assert_array_equal(ok, want)
    for k in np.flatnonzero(want):
        xy = shapely.get_coordinates(inter[k])
        assert s[k] == pytest.approx(float(np.max(xy @ u)), abs=1e-12)
        assert float(p[k] @ u) == pytest.approx(s[k], abs=1e-15)
        assert shapely.distance(inter[k], shapely.Point(p[k])) < 1e-12


def gear(n: int = 40) -> np.ndarray:
    phi = 2 * math.pi * np.arange(n) / n
    r = 1.0 + 0.08 * np.cos(10 * phi)
    return np.c_[r * np.cos(phi), r * np.sin(phi)]


def _find(parent: dict[int, int], x: int) -> int:
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x


@pytest.mark.parametrize("mode", ["over", "under"])
def test_slice_links_give_the_components_of_the_capped_free_set(mode):
    """Union-find over the triangles and links below a level = shapely's components of F ∩ {U ≤ e}."""
    V = gear()
    fingers = np.array([[-0.58, -0.83], [0.58, -0.83], [0.95, 0.36]])
    scene = Scene.build(V, fingers, 0.0)
    u = np.array([0.0, -1.0])
    s0 = float(u @ scene.start[:2])
    search = SublevelSearch(scene, mode, ReferenceEvaluator(), 0, u, 1.0, s0, Evaluations())
    key = (0.3, 0.3 + 2 * math.pi / 64)
    mesh = search.mesh(key, -math.inf)
    dom = shapely.intersection(search.hull(key), search._boxgeom).difference(search.forbidden(key))
    links = mesh.links
    for e in (0.05, 0.2, 0.35, 0.6, 1.0):
        se = s0 - e
        half = shapely.Polygon([(-50, -se), (50, -se), (50, -60), (-50, -60)])  # u·t ≥ se  ⇔  y ≤ −se
        want = len(components(dom.intersection(half)))
        alive = np.flatnonzero(np.max(mesh.tri @ u, axis=1) >= se)
        parent = {int(t): int(t) for t in alive}
        for t in alive.tolist():
            lo, hi = int(links.indptr[t]), int(links.indptr[t + 1])
            for q in range(lo, hi):
                if links.s[q] >= se:
                    a, b = _find(parent, t), _find(parent, int(links.nbr[q]))
                    parent[a] = b
        got = len({_find(parent, t) for t in parent})
        assert got == want, (mode, e, got, want)


PENTAGON = np.array([[math.cos(a), math.sin(a)] for a in np.linspace(-math.pi / 2, 1.5 * math.pi, 5, endpoint=False)]) * 0.6


def pentagon_problem():
    V = PENTAGON + np.array([0.0, 0.0])
    P = shapely.Polygon(V)
    # fingers touching the two lower edges
    fingers = []
    for a in (-125.0, -55.0):
        d = np.array([math.cos(math.radians(a)), math.sin(math.radians(a))])
        hit = P.exterior.intersection(shapely.LineString([(0, 0), tuple(3 * d)]))
        fingers.append(np.array(hit.coords[0]) + 1e-4 * d)
    return V, np.array(fingers)


def independent_escape_costs(V: np.ndarray, fingers: np.ndarray) -> list[float]:
    """Costs (max rise of the centroid) of escape paths built and checked here, without the library.

    Straight lifts in 9 directions, and rigid turns about each finger (by up to ±60°, the finger
    kept as pivot) followed by a straight lift; every path is checked collision-free by dense
    sampling and must end hull-escaped.
    """
    c0 = np.array(shapely.Polygon(V).centroid.coords[0])
    D = Polygon.from_points(V).diameter
    out = []

    def lift(start: np.ndarray, head: list[np.ndarray]) -> None:
        for a in np.linspace(math.radians(30), math.radians(150), 9):
            d = np.array([math.cos(a), math.sin(a)])
            for s in np.linspace(0.01, 1.5, 150) * D:
                end = start + np.array([d[0] * s, d[1] * s, 0.0])
                if hull_escaped(V, fingers, 0.0, end):
                    break
            else:
                continue
            poses = np.array(head + [start + (end - start) * k for k in np.linspace(0, 1, 40)])
            ok, _ = swept_collision_free(V, fingers, 0.0, poses, step=4e-3 * D, slack=1e-3 * D)
            if ok:
                out.append(float(np.max(poses[:, 1]) - c0[1]))

    start = np.array([c0[0], c0[1], 0.0])
    lift(start, [start])
    for f in fingers:
        for turn in np.radians([-60, -35, 35, 60]):
            head = []
            for t in np.linspace(0.0, turn, 30):
                R = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
                c = f + R @ (c0 - f)
                head.append(np.array([c[0], c[1], t]))
            lift(head[-1], head)
    assert all(np.isfinite(out)) and out
    return out


def test_pentagon_on_two_fingers_bounds_bracket_independent_escapes():
    V, fingers = pentagon_problem()
    res = escape_energy(V, fingers, 0.0, tolerance=0.02)
    assert res.status == EnergyStatus.BOUNDED
    assert 0.0 < res.lower <= res.upper <= res.lower + 0.02 * res.scale
    check_path(V, fingers, 0.0, res)
    costs = independent_escape_costs(V, fingers)
    assert res.lower <= min(costs) + 1e-9
    # the saddle is a pose of the checked path, its placed part touches no finger, and it is not yet escaped
    assert np.any(np.all(res.path == res.saddle, axis=1))
    at_saddle = Polygon.from_points(place(V, res.saddle))
    assert np.all(at_saddle.signed_distance(np.asarray(fingers, dtype=float)) > 0), at_saddle.signed_distance(np.asarray(fingers))
    assert not hull_escaped(V, fingers, 0.0, res.saddle)


def _gear_scene(fingers: int):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from bench_energy import problems

    name, V, F = problems()[fingers - 2]
    return V, F


def test_local_leaks_keep_the_bottleneck_and_tops_are_high_points_of_the_path():
    """The further leaks (``more``) leave the first result as it is, and every slice marked critical holds
    a point of the path (an entry point or the exit) within the window of the path's level.

    Before, every slice the path crossed after its saddle was critical (all reached at the saddle's
    level, downhill of it): the second assertion failed there.
    """
    V, F = _gear_scene(3)
    scene = Scene.build(V, F, 0.0)
    u = np.array([0.0, -1.0])
    s0 = float(u @ scene.start[:2])
    thetas = np.linspace(0.0, 2 * math.pi, 49)
    starts = [(0, scene.start[:2], 0.0), (47, scene.start[:2], 0.0)]
    window = 0.25 * 0.01 * scene.D
    one = SublevelSearch(scene, "over", ReferenceEvaluator(), 3, u, 1.0, s0, Evaluations())
    two = SublevelSearch(scene, "over", ReferenceEvaluator(), 3, u, 1.0, s0, Evaluations())
    first, none = one.search(thetas, starts, window=window)
    again, leaks = two.search(thetas, starts, more=first.level + 0.2, window=window)
    assert none == [] and leaks
    assert again.level == first.level
    assert all(f.level >= first.level for f in leaks)
    assert len({f.chain[0][0] for f in leaks} | {again.chain[-1][0]}) == len(leaks) + 1  # one leak per slice
    level = first.level
    high = {i for q, (i, _, p) in enumerate(first.chain) if -(float(u @ p) - s0) >= level - window}
    high |= {first.chain[q - 1][0] for q, (i, _, p) in enumerate(first.chain) if q and -(float(u @ p) - s0) >= level - window}
    if -(float(u @ first.exit) - s0) >= level - window:
        high.add(first.chain[-1][0])
    assert first.critical and first.critical <= high, (sorted(first.critical), sorted(high))
    crossed = {i for i, _, _ in first.chain}
    assert len(first.critical) < len(crossed)  # the top, not the whole path


#: escape_energy of the benchmark gear problems at tolerance 5 % and 2 % with the code before the
#: refinement and search changes (d30c859): (lower, upper).
OLD_GEAR = {
    (2, 0.05): (0.14111944441563862, 0.2259622027008951),
    (3, 0.05): (0.14995557508375032, 0.23153141414163103),
    (4, 0.05): (0.8104275537419198, 0.8947095251032228),
    (2, 0.02): (0.1499749485162926, 0.19045613148441903),
    (3, 0.02): (0.15431633858006594, 0.19397595174558102),
    (4, 0.02): (0.8192530896448615, 0.8597811025841801),
    (4, 0.01): (0.8238247581885548, 0.8436191047799301),
}


@pytest.mark.parametrize("fingers,tol", [(2, 0.05), (3, 0.05), (4, 0.05), (3, 0.02)])
def test_gear_bounds_bracket_the_old_searchs(fingers, tol):
    """Both searches bound the same escape energy: the intervals meet, and the new one closes its gap with a checked path."""
    V, F = _gear_scene(fingers)
    res = escape_energy(V, F, 0.0, tolerance=tol)
    lo, hi = OLD_GEAR[(fingers, tol)]
    assert res.status == EnergyStatus.BOUNDED
    assert res.upper - res.lower <= tol * res.scale
    assert max(res.lower, lo) <= min(res.upper, hi) + 1e-12, (res.lower, res.upper, lo, hi)
    check_path(V, F, 0.0, res)


def test_gear_with_four_fingers_at_one_percent_closes_with_a_shaved_path():
    """The benchmark's miss (issue 17): 705 evaluations and 262 slices before the escape path's top
    was shaved by checked legs; now the under-approximation's path, shaved, closes the gap at the
    partition of 128 slices. The interval meets the old code's and the path passes the dense check."""
    V, F = _gear_scene(4)
    res = escape_energy(V, F, 0.0, tolerance=0.01)
    lo, hi = OLD_GEAR[(4, 0.01)]
    assert res.status == EnergyStatus.BOUNDED and res.upper - res.lower <= 0.01 * res.scale
    assert max(res.lower, lo) <= min(res.upper, hi) + 1e-12, (res.lower, res.upper, lo, hi)
    assert res.evaluations <= 400, res.evaluations
    check_path(V, F, 0.0, res)


def test_shave_cuts_a_detour_over_the_top_with_a_checked_leg():
    """A square between three robots (left, right, below) escapes upwards. Under a sideways field
    (``U = x − x₀``) a path that swerves to ``x = 0.55`` on its way up is cut by the straight leg
    under that top (free between the side robots), after the path is cut at its first escape
    point (on the leg into its first escape pose): its highest pose is then that end. Shaving
    keeps the first two poses, ends at an escape pose, stays collision-free, and does not cut
    a path already within ``target`` of ``floor``."""
    from analytic.cage.energy import shave

    V = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    R = np.array([[-0.1, 0.5], [1.1, 0.5], [0.5, -0.1]])
    scene = Scene.build(V, R, 0.0)
    path = np.array([[0.5, 0.5, 0.0], [0.5, 0.55, 0.0], [0.55, 0.8, 0.0], [0.5, 1.06, 0.0]])
    assert hull_escaped(V, R, 0.0, path[-1]) and not hull_escaped(V, R, 0.0, path[2])
    assert swept_collision_free(V, R, 0.0, path, step=1e-3, slack=0.0)[0]

    def level(q):
        return float(q[0]) - 0.5

    out = shave(scene, path, level, 0.0, 0.01)
    U = out[:, 0] - 0.5
    # the first escape point on the last leg: the square's bottom just above the side robots
    assert 0.5 < out[-1, 1] - 0.5 < 0.5 + 1e-3 and hull_escaped(V, R, 0.0, out[-1])
    assert math.isclose(float(U.max()), float(U[-1]), abs_tol=1e-12) and float(U.max()) < 0.02
    np.testing.assert_array_equal(out[:2], path[:2])
    ok, why = swept_collision_free(V, R, 0.0, out, step=1e-3, slack=0.0)
    assert ok, why
    # a floor at the path's own top: its top stays
    assert math.isclose(max(level(q) for q in shave(scene, path, level, 0.05, 0.01)), 0.05, abs_tol=1e-12)
