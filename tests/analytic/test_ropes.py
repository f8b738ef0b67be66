"""Convex ropes, reachable surfaces and parallel-jaw grasps (analytic/ropes.py, analytic/jaws.py).

The stack algorithm is held to an independent brute force (tests/reference_ropes.py:
symbolically perturbed rays and rational ray shooting) on thousands of random simple
polygons with pockets, folds, collinear and near-collinear vertices.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import analytic.ropes as ropes_mod
from analytic import (
    GeometryError,
    Polygon,
    ProblemSizeError,
    RopeClass,
    convex_ropes,
    parallel_jaw_grasps,
    reachable_surfaces,
)
from analytic.predicates import orient
from tests.common import CONVEX_SHAPES, L_SHAPE, random_convex
from tests.reference_ropes import random_simple_polygon, reference_ropes

# ------------------------------------------------------------------------- generators


def _variant(rng: np.random.Generator, pts: np.ndarray, kind: int) -> np.ndarray:
    """0: as is; 1: collinear midpoints inserted; 2: near-collinear midpoints (1e-12 off)."""
    if kind == 0:
        return pts
    out = []
    n = len(pts)
    for i in range(n):
        out.append(pts[i])
        if rng.random() < 0.4:
            a, b = pts[i], pts[(i + 1) % n]
            m = 0.5 * (a + b)
            if kind == 2:
                e = b - a
                m = m + 1e-12 * rng.choice([-1.0, 1.0]) * np.array([-e[1], e[0]])
            out.append(m)
    return np.array(out)


def _random_polygons(seed: int, count: int) -> list[Polygon]:
    rng = np.random.default_rng(seed)
    out: list[Polygon] = []
    while len(out) < count:
        n = int(rng.integers(3, 9))
        style = rng.integers(0, 4)
        if style == 3:
            pts = random_convex(rng, n) * 3.0
        else:
            pts = random_simple_polygon(rng, n, grid=[5, 9, None][style])
            if pts is None:
                continue
        pts = _variant(rng, pts, int(rng.integers(0, 3)))
        try:
            out.append(Polygon.from_points(pts))
        except GeometryError:
            continue
    return out


def _simple(rng: np.random.Generator, lo: int, hi: int, grid: int | None) -> Polygon:
    while True:
        pts = random_simple_polygon(rng, int(rng.integers(lo, hi)), grid=grid)
        if pts is None:
            continue
        try:
            return Polygon.from_points(pts)
        except GeometryError:
            continue


def _compare(P: Polygon) -> None:
    R = convex_ropes(P)
    ref = reference_ropes(P.vertices)
    msg = f"polygon {P.vertices.tolist()}"
    np.testing.assert_array_equal(R.visible, ref.visible, err_msg=msg)
    np.testing.assert_array_equal(R.ccw_source, ref.ccw_source, err_msg=msg)
    np.testing.assert_array_equal(R.cw_source, ref.cw_source, err_msg=msg)
    np.testing.assert_array_equal(R.ccw_shadow, ref.ccw_shadow, err_msg=msg)
    np.testing.assert_array_equal(R.cw_shadow, ref.cw_shadow, err_msg=msg)
    tol = 1e-9 * P.diameter
    for got, want in ((R.ccw_clearance, ref.ccw_clearance), (R.cw_clearance, ref.cw_clearance)):
        finite = np.isfinite(want)
        np.testing.assert_array_equal(np.isfinite(got), finite, err_msg=msg)
        np.testing.assert_allclose(got[finite], want[finite], atol=tol, rtol=0, err_msg=msg)
    # View range: directions to the two sources; its interior is free (checked by the
    # reference's perturbation), its width in (0, 2π).
    V = P.vertices
    for j in np.flatnonzero(ref.visible):
        a = V[ref.ccw_source[j]] - V[j]
        b = V[ref.cw_source[j]] - V[j]
        assert math.isclose(R.view_range[j, 0], math.atan2(a[1], a[0]), abs_tol=1e-15)
        assert math.isclose(R.view_range[j, 1], math.atan2(b[1], b[0]), abs_tol=1e-15)
    w = R.view_width[R.visible]
    assert np.all((w > 0) & (w < 2 * np.pi))
    assert np.all(np.isnan(R.view_range[~R.visible]))


# ------------------------------------------------------------------ against brute force
@pytest.mark.parametrize("chunk", range(8))
def test_matches_brute_force_on_random_polygons(chunk: int) -> None:
    """2000 random simple polygons (250 per chunk): identical results."""
    for P in _random_polygons(1000 + chunk, 250):
        _compare(P)


@pytest.mark.parametrize("name", sorted(CONVEX_SHAPES))
def test_convex_every_vertex_visible_and_ropes_follow_hull(name: str) -> None:
    P = Polygon.from_points(CONVEX_SHAPES[name])
    R = convex_ropes(P)
    assert R.visible.all()
    _compare(P)
    hull = [int(i) for i in P.hull_indices]
    for j in hull:
        cyc = R.cardioid_hull(j)
        assert sorted(cyc) == sorted(hull)  # the cardioid hull of a hull vertex is the hull
    # Collinear vertices sit on a hull edge: the rope skips them (farthest-source convention).
    if name == "square_collinear":
        assert R.ccw_source[2] == 0 and R.cw_source[0] == 2


def test_notch_example() -> None:
    P = Polygon.from_points([(0, 0), (4, 0), (4, 3), (2, 1), (0, 3)])
    R = convex_ropes(P)
    assert R.ccw_rope(3) == (0, 1, 2, 3)
    assert R.cw_rope(3) == (0, 4, 3)
    assert R.cardioid_hull(3) == (0, 1, 2, 3, 4)
    assert R.ccw_clearance[3] == 0.0  # the reflex bottom: the finger must stop there
    _compare(P)


def test_hidden_vertices_in_a_chamber() -> None:
    # A chamber under a lip, open through a shaft at the top: its far corners are hidden.
    V = [(0, 0), (10, 0), (10, 10), (6, 10), (6, 5), (2, 5), (2, 8), (4.5, 8), (4.5, 10), (0, 10)]
    P = Polygon.from_points(V)
    R = convex_ropes(P)
    hidden = {tuple(P.vertices[j]) for j in np.flatnonzero(~R.visible)}
    assert hidden == {(2.0, 5.0), (2.0, 8.0)}
    _compare(P)


# ------------------------------------------------------------------------- invariances
def _same_up_to_motion(
    P: Polygon, Q: Polygon, R: "ropes_mod.ConvexRopes", S: "ropes_mod.ConvexRopes", f, swap: bool, scale: float = 1.0
) -> None:
    """Q's vertices are f(P's vertices): compare per vertex via the map, sources mapped too."""
    FP = f(P.vertices)
    index = {}
    for i, q in enumerate(Q.vertices):
        d = np.hypot(*(FP - q).T)
        index[int(np.argmin(d))] = i
    assert len(index) == P.n
    for j in range(P.n):
        k = index[j]
        assert bool(R.visible[j]) == bool(S.visible[k])
        if not R.visible[j]:
            continue
        a, b = (S.cw_source, S.ccw_source) if swap else (S.ccw_source, S.cw_source)
        assert index[int(R.ccw_source[j])] == int(a[k])
        assert index[int(R.cw_source[j])] == int(b[k])
        ca, cb = (S.cw_clearance, S.ccw_clearance) if swap else (S.ccw_clearance, S.cw_clearance)
        for x, y in ((R.ccw_clearance[j], ca[k]), (R.cw_clearance[j], cb[k])):
            x = x * scale
            assert (math.isinf(x) and math.isinf(y)) or math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-9 * Q.diameter)


@settings(deadline=None, max_examples=40)
@given(
    seed=st.integers(0, 10**6),
    quarter=st.integers(0, 3),
    shift=st.tuples(st.integers(-8, 8), st.integers(-8, 8)),
    mirror=st.booleans(),
    reverse=st.booleans(),
)
def test_exact_rigid_motions_mirror_and_reversal(seed: int, quarter: int, shift: tuple[int, int], mirror: bool, reverse: bool) -> None:
    """Grid polygons (full of collinearities) under exact motions: identical results."""
    P = _simple(np.random.default_rng(seed), 4, 10, 7)
    rot = np.array([[1, 0], [0, 1]], float)
    for _ in range(quarter):
        rot = np.array([[0, -1], [1, 0]], float) @ rot

    def f(v: np.ndarray) -> np.ndarray:
        w = v.copy()
        if mirror:
            w[:, 1] = -w[:, 1]
        return w @ rot.T + np.array(shift, float)

    raw = f(P.vertices)
    Q = Polygon.from_points(raw[::-1] if reverse else raw)
    _same_up_to_motion(P, Q, convex_ropes(P), convex_ropes(Q), f, swap=mirror)


@settings(deadline=None, max_examples=25)
@given(seed=st.integers(0, 10**6), theta=st.floats(0, 2 * math.pi), scale=st.floats(0.01, 100.0))
def test_general_rotations_in_general_position(seed: int, theta: float, scale: float) -> None:
    """Float polygons in general position: any rotation and scale leaves the ropes unchanged."""
    P = _simple(np.random.default_rng(seed), 4, 11, None)
    c, s = math.cos(theta), math.sin(theta)

    def f(v: np.ndarray) -> np.ndarray:
        return scale * v @ np.array([[c, -s], [s, c]]).T + np.array([3.0, -1.0])

    Q = Polygon.from_points(f(P.vertices))
    _same_up_to_motion(P, Q, convex_ropes(P), convex_ropes(Q), f, swap=False, scale=scale)


# -------------------------------------------------------------------- surfaces, grasps
def test_reachable_surfaces_classes_and_virtual_flags() -> None:
    P = Polygon.from_points([(0, 0), (4, 0), (4, 3), (2, 1), (0, 3)])
    S = reachable_surfaces(P)
    assert len(S) == 2 * P.n
    assert sum(s.rope is RopeClass.CCW for s in S) == P.n
    virtual = {(s.j, s.source) for s in S if s.virtual}
    assert virtual == {(4, 2), (2, 4)}  # the lid of the notch, from both classes
    for s in S:
        d = P.vertices[s.source] - P.vertices[s.j]
        assert math.isclose(s.direction, math.atan2(d[1], d[0]))
    # A hull edge with a collinear vertex is one real surface (farthest source).
    Q = Polygon.from_points(CONVEX_SHAPES["square_collinear"])
    real = {(s.j, s.source) for s in reachable_surfaces(Q) if not s.virtual}
    assert (2, 0) in real and len(real) == 2 * Q.n


def _ray_free(P: Polygon, a: np.ndarray, u: np.ndarray) -> bool:
    """Exact: does the open ray from a in direction u avoid the polygon's interior crossings?"""
    far = a + u
    V = P.vertices
    for e in range(P.n):
        p, q = V[e], V[(e + 1) % P.n]
        o1, o2 = orient(a, far, p), orient(a, far, q)
        o3, o4 = orient(p, q, a), orient(p, q, far)
        if o1 * o2 < 0 and o3 * o4 < 0:
            return False
    return True


@pytest.mark.parametrize("shape", ["rectangle", "virtual", "l_shape"])
def test_parallel_jaw_grasps_are_parallel_opposite_classes_and_squeeze(shape: str) -> None:
    pts = {
        "rectangle": CONVEX_SHAPES["rectangle"],
        "virtual": [(0, 0.4), (0.5, 0), (2, 0.8), (3.5, 0), (4, 0.4), (4, 1.6), (3.5, 2), (2, 1.2), (0.5, 2), (0, 1.6)],
        "l_shape": L_SHAPE,
    }[shape]
    P = Polygon.from_points(pts)
    G = parallel_jaw_grasps(P)
    assert G
    V = P.vertices
    for g in G:
        assert g.ccw.rope is RopeClass.CCW and g.cw.rope is RopeClass.CW
        assert math.isclose(math.cos(g.ccw.direction - g.cw.direction), 1.0, abs_tol=1e-12)
        u = np.array([math.cos(g.ccw.direction), math.sin(g.ccw.direction)])
        n_right = np.array([u[1], -u[0]])
        # Matter distribution: the CW jaw line lies on the part's side of the CCW one, at the
        # opening width; near each jaw's contacts the part is on the inner side.
        other = float((V[g.cw.j] - V[g.ccw.j]) @ n_right)
        assert math.isclose(other, g.width, rel_tol=1e-12)
        for s, sign in ((g.ccw, 1.0), (g.cw, -1.0)):
            for k in (s.j, s.source) if s.clearance > 0 else (s.source,):
                for nb in ((k - 1) % P.n, (k + 1) % P.n):
                    assert sign * float((V[nb] - V[k]) @ n_right) >= -1e-12 * P.diameter
        # Each jaw (along the line j, source, out to the palm) crosses no edge.
        for s in (g.ccw, g.cw):
            assert _ray_free(P, V[s.j], V[s.source] - V[s.j])
            assert np.isfinite(g.jaw_lines(P)).all()
    if shape == "rectangle":
        assert sorted(round(g.width, 9) for g in G) == [1.0, 1.0, 2.0, 2.0]
    if shape == "virtual":
        # Fig. 1: a grasp whose two surfaces are both virtual.
        assert any(g.ccw.virtual and g.cw.virtual and math.isclose(g.width, 2.0) for g in G)


# ------------------------------------------------------------------------- bad input
def test_bad_input_and_size_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(GeometryError):
        convex_ropes(Polygon.from_points([(0, 0), (1, 1), (0, 1), (1, 0)]))  # bow tie
    monkeypatch.setattr(ropes_mod, "MAX_ROPE_VERTICES", 5)
    with pytest.raises(ProblemSizeError) as info:
        convex_ropes(Polygon.regular(6))
    assert info.value.size == 6 and info.value.limit == 5


def test_orientation_tests_are_counted_and_scenarios_match_brute_force() -> None:
    from cagesim.cli.paths import SCENARIOS
    from cagesim.scenario import load_polygon

    R = convex_ropes(Polygon.regular(200), clearances=False)
    assert 2 * 200 <= R.orientation_tests <= 12 * 200
    for path in sorted((SCENARIOS / "ropes").glob("*.toml")):
        P = load_polygon(path)
        if P.n <= 60:
            _compare(P)


def _rope_figures():  # type: ignore[no-untyped-def]
    """scenarios/ropes/figures.py (a script, not a package) loaded as a module."""
    import importlib.util

    from cagesim.cli.paths import SCENARIOS

    spec = importlib.util.spec_from_file_location("rope_figures", SCENARIOS / "ropes" / "figures.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_fig10_comb_is_quadratic_and_matches_brute_force() -> None:
    """The comb of Fig. 10 (figures.py:comb_polygon): the rope winds round every facet of the
    knob and unwinds again once per tooth, so tests per vertex grow with n (counts are
    deterministic, no timing); small combs are still computed exactly right."""
    comb = _rope_figures().comb_polygon
    per_vertex = {}
    for teeth in (8, 54):  # n = 61 and 245: four times the vertices
        P = comb(teeth)
        tests = convex_ropes(P, clearances=False).orientation_tests
        # Each tooth pops every facet (≥ 1 test each) and re-attaches it by path patching
        # (≥ 2 tests each): at least 3 · teeth · facets.
        assert tests >= 3 * teeth * (2 * teeth)
        per_vertex[P.n] = tests / P.n
    assert per_vertex[245] >= 2.5 * per_vertex[61]
    for teeth, facets in ((2, None), (3, 7)):
        P = comb(teeth, facets)
        _compare(P)
        m = facets or 2 * teeth
        slots = m + 3 + 2 * np.arange(teeth + 1)  # root, knob (m + 1), bridge, then G_0, H_0, G_1, …
        R = convex_ropes(P)
        assert R.visible[slots[:-1] + 1].all()  # every tooth tip is seen …
        assert not R.visible[slots[:-1]].any()  # … no slot bottom between two teeth is
