"""Immobility predicates against independent formulations (LP, finite motions) and the paper's examples."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    ConvexVertexContactError,
    DuplicatePointsError,
    NotHullEdgeError,
    PointNotOnBoundaryError,
    Polygon,
    Reason,
    contacts,
    is_form_closure,
    is_form_closure_with_line,
    is_second_order_immobile,
)
from analytic.slabs import clip_region, slabs_of
from tests.common import L_SHAPE, RECTANGLE, TRIANGLE, random_convex, regular
from tests.reference_grasps import escape_margin, lp_form_closure, random_simple_polygon


def _hull_polygon(rng: np.random.Generator, n: int) -> np.ndarray:
    import shapely

    h = shapely.convex_hull(shapely.multipoints(rng.random((3 * n, 2))))
    return np.asarray(h.exterior.coords)[:-1]


def _star(rng: np.random.Generator, n: int, depth: float = 0.6) -> np.ndarray:
    """A simple star-shaped polygon: jittered angles (gaps < π), random radii."""
    t = 2 * np.pi * (np.arange(n) + rng.uniform(-0.35, 0.35, n)) / n
    r = 1.0 - depth * rng.random(n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def _random_polygon(rng: np.random.Generator) -> Polygon:
    kind = rng.integers(4)
    n = int(rng.integers(4, 11))
    if kind == 0:
        pts = random_convex(rng, n)
    elif kind == 1:
        pts = _hull_polygon(rng, n)
    elif kind == 2:
        pts = _star(rng, n + 2)
    else:
        pts = random_simple_polygon(rng, n + 2)
    return Polygon.from_points(pts)


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _random_fingers(rng: np.random.Generator, P: Polygon, k: int) -> np.ndarray:
    e = rng.integers(P.n, size=k)
    t = rng.uniform(0.02, 0.98, size=k)
    return P.vertices[e] + t[:, None] * P.edge_vectors[e]


def _lp(P: Polygon, pts: np.ndarray) -> bool:
    cs = contacts(P, pts)
    return lp_form_closure(np.array([c.point for c in cs]), np.array([c.normal for c in cs]), P.centroid, P.diameter)[0]


# ------------------------------------------------------------------ form closure vs LP
def test_form_closure_matches_lp_on_thousands_of_random_grasps() -> None:
    rng = np.random.default_rng(5)
    agree = disagree_degenerate = closed = 0
    for _ in range(150):
        P = _random_polygon(rng)
        for _ in range(14):
            k = int(rng.integers(3, 7))
            pts = _random_fingers(rng, P, k)
            v = is_form_closure(P, pts)
            ref = _lp(P, pts)
            if v.immobile == ref:
                agree += 1
            else:
                assert v.degenerate, (P.vertices.tolist(), pts.tolist(), v, ref)
                disagree_degenerate += 1
            closed += v.immobile
    assert agree >= 2000 and closed > 200  # both answers well represented
    assert disagree_degenerate <= 2


def test_form_closure_with_concave_vertex_matches_lp() -> None:
    rng = np.random.default_rng(6)
    hits = 0
    for _ in range(60):
        P = Polygon.from_points(_star(rng, int(rng.integers(6, 12))))
        reflex = P.reflex_vertices
        if len(reflex) == 0:
            continue
        for _ in range(10):
            vtx = P.vertices[rng.choice(reflex)]
            pts = np.vstack([vtx, _random_fingers(rng, P, int(rng.integers(1, 4)))])
            v = is_form_closure(P, pts)
            assert v.immobile == _lp(P, pts) or v.degenerate
            hits += v.immobile
    assert hits > 5


def test_rectangle_pinwheel_is_form_closure_and_midpoints_are_not() -> None:
    R = Polygon.from_points(RECTANGLE)
    pin = [(1.5, 0.0), (2.0, 0.25), (0.5, 1.0), (0.0, 0.75)]
    v = is_form_closure(R, pin)
    assert v.immobile and not v.degenerate and v.reason is Reason.FORM_CLOSURE
    mids = [(1.0, 0.0), (2.0, 0.5), (1.0, 1.0), (0.0, 0.5)]
    v = is_form_closure(R, mids)
    # Every normal line passes through the centre: critical, exactly not closed.
    assert not v.immobile and v.degenerate
    assert np.allclose(v.center, (1.0, 0.5))
    # Two fingers on each long edge: parallel normals never close, and robustly so.
    v = is_form_closure(R, [(0.5, 0), (1.5, 0), (0.5, 1), (1.5, 1)])
    assert not v.immobile and not v.degenerate


def test_disc_like_64gon_sampled_grasps_are_never_form_closure() -> None:
    # Every normal passes within a hair of the centre: no strict closure (or degenerate).
    P = Polygon.regular(64)
    rng = np.random.default_rng(7)
    for _ in range(60):
        v = is_form_closure(P, _random_fingers(rng, P, 4))
        # A regular 64-gon does admit closure in principle, but only with tiny margins.
        assert v.margin < 0.05


# ---------------------------------------------------------------- second-order immobility
def test_equilateral_midpoints_second_order_but_not_form_closure() -> None:
    T = Polygon.from_points(TRIANGLE)
    mids = (T.vertices + np.roll(T.vertices, -1, axis=0)) / 2
    assert not is_form_closure(T, mids).immobile
    v = is_second_order_immobile(T, mids)
    assert v.immobile and v.reason is Reason.SECOND_ORDER and v.lemma1
    assert np.allclose(v.center, T.centroid)


def _concurrent_grasp(rng: np.random.Generator, P: Polygon) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    sl = slabs_of(P)
    for _ in range(50):
        e = np.sort(rng.choice(P.n, 3, replace=False))
        n = sl.normal[e]
        lam = [_cross(n[1], n[2]), _cross(n[2], n[0]), _cross(n[0], n[1])]
        if not (all(x > 1e-6 for x in lam) or all(x < -1e-6 for x in lam)):
            continue
        reg = clip_region(sl, tuple(int(x) for x in e))
        if len(reg) < 3:
            continue
        w = rng.dirichlet(np.ones(len(reg)))
        p = (w @ reg) * P.diameter + P.centroid
        V, E = P.vertices[e], P.edge_vectors[e]
        u = E / np.linalg.norm(E, axis=1)[:, None]
        t = ((p - V) * u).sum(axis=1)
        pts = V + t[:, None] * u
        return pts, -P.outward_normals[e], p
    return None


def test_second_order_matches_finite_motion_escape_check() -> None:
    """Rimon–Burdick condition vs an explicit search for an escaping rotation + translation."""
    rng = np.random.default_rng(8)
    seen = {True: 0, False: 0}
    lemma1_only = 0
    for it in range(700):
        P = _random_polygon(rng) if it % 3 == 0 else Polygon.from_points(random_simple_polygon(rng, int(rng.integers(7, 13))))
        g = _concurrent_grasp(rng, P)
        if g is None:
            continue
        pts, normals, p = g
        v = is_second_order_immobile(P, pts)
        if v.degenerate:
            continue
        theta = 2e-3
        esc = max(escape_margin(pts, normals, p, th) for th in (theta, -theta))
        assert abs(esc) > 1e-6 * P.diameter * theta**2
        assert v.immobile == (esc < 0), (P.vertices.tolist(), pts.tolist(), v, esc)
        seen[v.immobile] += 1
        if v.immobile:
            assert v.lemma1  # Lemma 1 is necessary...
        lemma1_only += bool(v.lemma1) and not v.immobile  # ...but not sufficient
    assert seen[True] > 100 and seen[False] > 15
    assert lemma1_only > 0


def test_lemma1_counterexample_is_mobile() -> None:
    """Three concurrent fingers, p on l⁺ of one only, edge lines with no inner triangle: mobile.

    A 'trident' part: finger 1 pushes up on a central prong, fingers 2, 3 push outwards on
    inner walls of the outer prongs; all normals meet at the origin.
    """
    r3 = np.sqrt(3.0)
    a, b = 2 / r3, 5 / r3
    # A bar on top, a central prong down to y = -1 (finger 1 below it pushes up) and two legs
    # whose inner walls (inward normals at 210° and 330°) pass through fingers 2 and 3.
    P = Polygon.from_points(
        [
            (-3.5, -2.0), (-a, -2.0), (-b, 1.0), (-0.5, 1.0), (-0.5, -1.0), (0.5, -1.0), (0.5, 1.0),
            (b, 1.0), (a, -2.0), (3.5, -2.0), (3.5, 2.0), (-3.5, 2.0),
        ]
    )
    pts = np.array([(0.0, -1.0), (r3, -1.0), (-r3, -1.0)])
    v = is_second_order_immobile(P, pts)
    assert v.lemma1 is True  # the paper's condition holds...
    assert not v.immobile and not v.degenerate  # ...but the part escapes
    normals = np.array([c.normal for c in v.contacts])
    esc = max(escape_margin(pts, normals, np.zeros(2), th) for th in (2e-3, -2e-3))
    assert esc > 0


def test_convex_parts_lemma1_and_rimon_burdick_agree() -> None:
    rng = np.random.default_rng(9)
    n = 0
    for _ in range(200):
        P = Polygon.from_points(_hull_polygon(rng, 8))
        g = _concurrent_grasp(rng, P)
        if g is None:
            continue
        v = is_second_order_immobile(P, g[0])
        if not v.degenerate:
            assert v.immobile and v.lemma1
            n += 1
    assert n > 50


def test_form_closure_implies_second_order() -> None:
    rng = np.random.default_rng(10)
    for _ in range(200):
        P = _random_polygon(rng)
        pts = _random_fingers(rng, P, 4)
        v = is_form_closure(P, pts)
        if v.immobile and not v.degenerate:
            assert is_second_order_immobile(P, pts).immobile


def test_two_random_fingers_are_never_immobile() -> None:
    rng = np.random.default_rng(11)
    for _ in range(100):
        P = _random_polygon(rng)
        pts = _random_fingers(rng, P, 2)
        assert not is_second_order_immobile(P, pts).immobile


# ---------------------------------------------------------------------------- line
def test_line_predicate_matches_lemma2() -> None:
    """Lemma 2: spanning directions and l(a) ∩ l(a') inside the open slab(e)."""
    rng = np.random.default_rng(12)
    from analytic import hull_edges

    checked = closed = 0
    for _ in range(300):
        P = _random_polygon(rng)
        if not hull_edges(P):
            continue
        h = int(rng.choice(hull_edges(P)))
        others = [i for i in range(P.n) if i != h]
        e = rng.choice(others, 2, replace=False)
        t = rng.uniform(0.02, 0.98, 2)
        pts = P.vertices[e] + t[:, None] * P.edge_vectors[e]
        v = is_form_closure_with_line(P, h, pts)
        n = -P.outward_normals[[h, *e]]
        lam = [_cross(n[1], n[2]), _cross(n[2], n[0]), _cross(n[0], n[1])]
        span = all(x > 0 for x in lam) or all(x < 0 for x in lam)
        A = np.array([[n[1, 1], -n[1, 0]], [n[2, 1], -n[2, 0]]])
        if abs(np.linalg.det(A)) < 1e-9:
            continue
        q = np.linalg.solve(A, [A[0] @ pts[0], A[1] @ pts[1]])
        u = P.edge_vectors[h] / np.linalg.norm(P.edge_vectors[h])
        inside = u @ P.vertices[h] < u @ q < u @ P.vertices[(h + 1) % P.n]
        ref = span and inside
        if v.degenerate:
            continue
        assert v.immobile == ref
        checked += 1
        closed += ref
    assert checked > 250 and closed > 20


def test_line_must_be_hull_edge() -> None:
    P = Polygon.from_points(L_SHAPE)
    with pytest.raises(NotHullEdgeError) as exc:
        is_form_closure_with_line(P, 2, [(0.0, 0.5)])
    assert exc.value.edge == 2


# ---------------------------------------------------------------------------- bad input
def test_bad_input_raises_named_errors() -> None:
    P = Polygon.from_points(L_SHAPE)
    with pytest.raises(PointNotOnBoundaryError) as e1:
        is_form_closure(P, [(0.5, 0.5), (1.0, 0.0)])
    assert e1.value.index == 0 and e1.value.distance == pytest.approx(0.5)
    with pytest.raises(ConvexVertexContactError) as e2:
        is_form_closure(P, [(0.5, 0.0), (2.0, 0.0)])
    assert e2.value.index == 1 and e2.value.vertex == 1
    with pytest.raises(DuplicatePointsError) as e3:
        is_second_order_immobile(P, [(0.5, 0.0), (0.5, 0.0), (0.0, 1.0)])
    assert e3.value.indices == (0, 1)
    # The concave vertex (1, 1) is a legal contact with two constraints.
    cs = contacts(P, [(1.0, 1.0)])
    assert len(cs) == 2 and {c.edge for c in cs} == {2, 3}


@settings(deadline=None, max_examples=25)
@given(
    angle=st.floats(0, 2 * np.pi),
    scale=st.sampled_from([1e-6, 1.0, 1e6]),
    shift=st.floats(-1e3, 1e3),
    mirror=st.booleans(),
)
def test_verdicts_invariant_under_similarity(angle: float, scale: float, shift: float, mirror: bool) -> None:
    P = Polygon.from_points(regular(7))
    rng = np.random.default_rng(3)
    grasps = [_random_fingers(rng, P, 4) for _ in range(6)]
    for pts in grasps:
        v0 = is_form_closure(P, pts)
        Q = P.transformed(angle, (shift, -shift), scale, mirror)
        q = pts.copy()
        if mirror:
            q[:, 1] = -q[:, 1]
        c, s = np.cos(angle), np.sin(angle)
        q = scale * q @ np.array([[c, -s], [s, c]]).T + np.array([shift, -shift])
        v1 = is_form_closure(Q, q)
        assert v0.immobile == v1.immobile or v0.degenerate or v1.degenerate


DART = [(-2, -1), (0, 0), (2, -1), (1, 2), (-1, 2)]  # reflex vertex at the origin, flat top


def test_two_fingers_with_a_concave_vertex_immobilise_to_second_order() -> None:
    P = Polygon.from_points(DART)
    f = [(0.0, 0.0), (0.0, 2.0)]  # notch (two constraints) + the top edge's midpoint
    v = is_second_order_immobile(P, f)
    assert v.immobile and v.reason is Reason.SECOND_ORDER and not v.degenerate
    assert np.allclose(v.center, (0.0, 0.0))
    assert not is_form_closure(P, f).immobile
    # Moving the top finger off the notch's normal line frees the part.
    assert not is_second_order_immobile(P, [(0.0, 0.0), (0.3, 2.0)]).immobile
