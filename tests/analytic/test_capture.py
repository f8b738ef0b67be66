"""Tests of the per-point capture analysis (analytic.capture, analytic.calipers, analytic.escape).

Independent checks used here (the large brute-force comparison of ``classify`` lives in
``test_capture_reference.py``):

* critical orientations against a dense-θ re-solution of the two-contact placement with
  shapely (intersection of ``∂G`` and ``∂(G − L u)``), nearest-chord continuation;
* X0 (Lemma 3) against a translation planner in configuration space (visibility graph among
  the vertices of the three obstacles ``r − G``);
* escape certificates replayed with shapely (contacts kept, ``c`` never penetrated, the
  translation path and final ray swept free);
* blocked motions end with the polygon touching ``c``;
* invariance under rigid motions and mirror images (hypothesis), the paper's empty cases.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    CaptureProblem,
    CoincidentRobotsError,
    InputShapeError,
    Motion,
    NoEscapePathError,
    NotConvexError,
    NotInContactError,
    PointCode,
    Polygon,
    RobotInsidePolygonError,
    Translation,
    classify,
    contact_pose,
    critical_orientations,
    escape_motion,
    orientation_bounds,
)
from analytic.escape import _translation_path
from tests.common import (
    L_SHAPE,
    NINEGON,
    PARALLELOGRAM,
    RECTANGLE,
    SQUARE,
    SQUARE_COLLINEAR,
    random_convex,
    regular,
)


def cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def on_edge(P: Polygon, i: int, t: float, r: float = 0.0) -> np.ndarray:
    """A point at parameter ``t`` of edge ``i``, pushed out by ``r`` along the edge normal."""
    V = P.vertices
    return V[i] + t * (V[(i + 1) % P.n] - V[i]) + r * P.outward_normals[i]


def ninegon_problem(r: float = 0.0) -> CaptureProblem:
    P = Polygon.from_points(NINEGON)
    return CaptureProblem(P, on_edge(P, 0, 0.5, r), on_edge(P, 4, 0.7, r), r)


def random_problem(seed: int, squash: float = 1.0, vertex_a: bool = False) -> CaptureProblem:
    rng = np.random.default_rng(seed)
    P = Polygon.from_points(random_convex(rng, int(rng.integers(4, 9))) * np.array([1.0, squash]))
    i, j = rng.choice(P.n, 2, replace=False)
    ta = 0.0 if vertex_a else float(rng.uniform(0.15, 0.85))
    return CaptureProblem(P, on_edge(P, int(i), ta), on_edge(P, int(j), float(rng.uniform(0.15, 0.85))))


def triangle_problem() -> CaptureProblem:
    """A triangle whose edges are longer than |ab|: every event of its sweep is a slide."""
    P = Polygon.from_points(regular(3))
    return CaptureProblem(P, on_edge(P, 1, 0.0897), on_edge(P, 0, 0.3475))


def sample_points(pr: CaptureProblem, m: int, seed: int = 0, margin: float = 0.6) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = pr.polygon.bounds
    D = pr.polygon.diameter
    return rng.uniform([x0 - margin * D, y0 - margin * D], [x1 + margin * D, y1 + margin * D], (m, 2))


# ----------------------------------------------------------------------------- validation
def test_non_convex_polygon_names_reflex_vertex() -> None:
    P = Polygon.from_points(L_SHAPE)
    with pytest.raises(NotConvexError) as info:
        CaptureProblem(P, [1.0, 0.0], [0.0, 1.0])
    assert info.value.vertex == int(P.reflex_vertices[0])


def test_robot_not_in_contact_reports_gap() -> None:
    P = Polygon.from_points(SQUARE)
    with pytest.raises(NotInContactError) as info:
        CaptureProblem(P, [0.5, -0.01], [1.0, 0.5])
    assert info.value.robot == "a"
    assert info.value.gap == pytest.approx(0.01)
    CaptureProblem(P, [0.5, -0.1], [1.1, 0.5], radius=0.1)  # both touch: no error
    with pytest.raises(NotInContactError) as info:
        CaptureProblem(P, [0.5, 0.0], [1.1, 0.5], radius=0.1)
    assert info.value.robot == "a" and info.value.gap == pytest.approx(-0.1)


def test_coincident_and_inside_robots() -> None:
    P = Polygon.from_points(SQUARE)
    with pytest.raises(CoincidentRobotsError):
        CaptureProblem(P, [0.5, 0.0], [0.5, 0.0])
    with pytest.raises(RobotInsidePolygonError) as info:
        CaptureProblem(P, [0.5, 0.5], [1.0, 0.5])
    assert info.value.robot == "a"
    with pytest.raises(InputShapeError):
        CaptureProblem(P, [0.5, 0.0, 1.0], [1.0, 0.5])
    with pytest.raises(InputShapeError):
        CaptureProblem(P, [0.5, 0.0], [1.0, 0.5], radius=-1.0)


def test_invalid_points_and_single_point_input() -> None:
    pr = ninegon_problem()
    cl = classify(pr, [[0.0, 0.0], pr.a.tolist(), [5.0, 5.0]])
    assert cl.code.tolist() == [PointCode.INVALID, PointCode.INVALID, PointCode.TRANSLATION]
    assert classify(pr, [5.0, 5.0]).code.shape == (1,)
    assert np.isnan(cl.ccw_angle[0]) and cl.ccw[0] == -1
    with pytest.raises(RobotInsidePolygonError):
        escape_motion(pr, [0.0, 0.0])
    pr_r = ninegon_problem(0.1)
    near_a = pr_r.a + np.array([0.15, 0.0])  # discs of radius 0.1 overlap
    assert classify(pr_r, near_a).code[0] == PointCode.INVALID


# ------------------------------------------------------------- critical orientations (dense θ)
def _dense_chords(pr: CaptureProblem, direction: int, thetas: np.ndarray) -> np.ndarray:
    """(k, 2, 2) chords a'(θ), b'(θ) by intersecting ∂G with ∂(G − L u(θ)) (shapely).

    The chords of length L in direction u are the two roots of the concave chord-length
    function; the canonical motion keeps the same root (rank by offset across u), which is
    continuous in θ even where the contact jumps along an edge (a slide).
    """
    G = np.array(pr.grown.vertices)
    a, b = pr._geo.a_world, pr._geo.b_world
    L = float(np.hypot(*(b - a)))
    e = (b - a) / L
    ring = shapely.LinearRing(G)
    out = np.full((len(thetas), 2, 2), np.nan)
    rank = None
    for k, th in enumerate(np.r_[0.0, thetas]):
        c, s = math.cos(th), math.sin(th)
        u = np.array([c * e[0] + s * e[1], -s * e[0] + c * e[1]])
        pts = shapely.get_coordinates(ring.intersection(shapely.LinearRing(G - L * u)))
        if len(pts) == 0:
            break
        h = pts @ np.array([-u[1], u[0]])
        pts = pts[np.argsort(h)]
        if rank is None:
            rank = 0 if abs(pts[0] @ [-u[1], u[0]] - a @ [-u[1], u[0]]) <= abs(pts[-1] @ [-u[1], u[0]] - a @ [-u[1], u[0]]) else 1
            continue
        ap = pts[0] if rank == 0 else pts[-1]
        out[k - 1] = (ap, ap + L * u)
    return out


def _edge_index(G: np.ndarray, p: np.ndarray) -> tuple[int, float]:
    E = np.roll(G, -1, axis=0) - G
    t = np.clip(((p - G) * E).sum(axis=1) / (E * E).sum(axis=1), 0, 1)
    d = np.hypot(*(G + t[:, None] * E - p).T)
    k = int(np.argmin(d))
    return k, float(min(np.hypot(*(G - p).T)))


@pytest.mark.parametrize(
    "make",
    [lambda: ninegon_problem(), lambda: random_problem(1), lambda: random_problem(4, 0.4), lambda: random_problem(7, 0.5, True),
     lambda: CaptureProblem(Polygon.from_points(SQUARE_COLLINEAR), [0.25, 0.0], [1.0, 0.6]), lambda: triangle_problem(),
     lambda: CaptureProblem(Polygon.from_points(regular(4)), regular(4)[3], regular(4)[2])],
    ids=["ninegon", "random1", "thin4", "vertex7", "square_collinear", "triangle_slides", "square_edge_ends"],
)
def test_critical_orientations_match_dense_theta(make) -> None:  # type: ignore[no-untyped-def]
    pr = make()
    co = critical_orientations(pr)
    G = np.array(pr.grown.vertices)
    D = pr.grown.diameter
    assert co.count == co.ccw.count + co.cw.count
    for sw in (co.ccw, co.cw):
        assert len(sw.best_effort) == 0
        d = sw.direction
        assert np.all(np.diff(np.abs(sw.breaks)) >= -1e-12)
        end = abs(sw.end_angle)
        thetas = d * np.linspace(1e-4, end - 1e-4, 1500)
        chords = _dense_chords(pr, d, thetas)
        checked = 0
        for th, (ap, bp) in zip(thetas, chords):
            if np.isnan(ap[0]):
                continue
            near_event = np.min(np.abs(np.abs(sw.angles) - abs(th)), initial=np.inf) < 2e-3
            if near_event or (sw.escape_angle is not None and abs(abs(th) - end) < 2e-2):
                continue
            pose = contact_pose(pr, d, [th])[0]
            # the pose maps a', b' of the reference chord onto a, b: compare body-frame contact points
            k = int(np.searchsorted(np.abs(sw.breaks), abs(th), side="right") - 1)
            i, j = sw.edges[k]
            ia, da = _edge_index(G, ap)
            ib, db = _edge_index(G, bp)
            if da > 1e-6 * D and db > 1e-6 * D:
                assert (ia, ib) == (i, j), f"θ = {th}: dense edges {(ia, ib)}, sweep edges {(i, j)}"
                checked += 1
            body = np.linalg.solve(np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]),
                                   pr._geo.a_world - (pose[:2] - np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]) @ (pr._geo.centroid + pr._geo.origin)))
            assert np.hypot(*(body - ap)) < 1e-7 * D, f"θ = {th}: contact a' differs from the dense chord"
            world = pr.polygon.placed(pose)
            Pw = shapely.Polygon(world)
            assert Pw.distance(shapely.Point(pr.a)) < 1e-7 * D
            assert Pw.distance(shapely.Point(pr.b)) < 1e-7 * D
        assert checked > 100


def test_slides_keep_both_robots_on_one_edge() -> None:
    """At a slide an edge of G lies on a and b; the polygon translates along it at fixed θ."""
    pr = triangle_problem()
    co = critical_orientations(pr)
    for sw in (co.ccw, co.cw):
        assert len(sw.slide_angles) >= 2
        for th, shift, _k in zip(sw.slide_angles, sw.slide_shift, sw.slide_interval):
            before = contact_pose(pr, sw.direction, [th - sw.direction * 1e-9])[0]
            after = contact_pose(pr, sw.direction, [th])[0]
            assert np.allclose(after[:2] - before[:2], shift, atol=1e-6)
            for q in (before, after):
                Pw = pr.polygon.placed(q)
                # a and b both on one edge line of the placed polygon
                E = np.roll(Pw, -1, axis=0) - Pw
                on = [abs(cross(E[i], pr.a - Pw[i])) / np.hypot(*E[i]) < 1e-6
                      and abs(cross(E[i], pr.b - Pw[i])) / np.hypot(*E[i]) < 1e-6 for i in range(len(Pw))]
                assert any(on)
            # the shift is parallel to ab
            assert abs(cross(shift, pr.b - pr.a)) < 1e-9 * np.hypot(*shift) * np.hypot(*(pr.b - pr.a)) + 1e-12


def test_escape_angle_when_ab_exceeds_width() -> None:
    """|ab| between the width and the diameter: an escape angle exists (Fig. 7, third polygon)."""
    P = Polygon.from_points(np.array([[0, 0], [4, 0], [4.6, 0.7], [3.2, 1.1], [0.4, 1.0]], float))
    a, b = on_edge(P, 4, 0.5), on_edge(P, 1, 0.5)
    pr = CaptureProblem(P, a, b)
    co = critical_orientations(pr)
    L = float(np.hypot(*(b - a)))
    for sig, d in ((co.ccw.escape_angle, 1), (co.cw.escape_angle, -1)):
        assert sig is not None and sig * d > 0
        G = np.array(pr.grown.vertices)
        # at σ the width of G across the normal of u(σ) direction ... equals L: the chord just fits
        e = (b - a) / L
        for th, fits in ((sig - d * 1e-6, True), (sig + d * 1e-6, False)):
            c, s = math.cos(th), math.sin(th)
            u = np.array([c * e[0] + s * e[1], -s * e[0] + c * e[1]])
            inter = shapely.LinearRing(G).intersection(shapely.LinearRing(G - L * u))
            assert (not inter.is_empty) == fits


# ------------------------------------------------------------------ the paper's empty cases
GRID = np.stack(np.meshgrid(np.linspace(-3, 5, 90), np.linspace(-3, 5, 90)), axis=-1).reshape(-1, 2)


@pytest.mark.parametrize("shape", [PARALLELOGRAM, RECTANGLE], ids=["parallelogram", "rectangle"])
def test_parallelogram_never_captured(shape: np.ndarray) -> None:
    P = Polygon.from_points(shape)
    for i in range(4):
        for j in range(4):
            for ti, tj in ((0.3, 0.6), (0.0, 0.5)):
                a, b = on_edge(P, i, ti), on_edge(P, j, tj)
                if np.allclose(a, b):
                    continue
                cl = classify(CaptureProblem(P, a, b), GRID)
                assert not cl.captured.any(), (i, j, ti, tj)


def test_parallel_edges_and_same_edge_give_empty_region() -> None:
    P = Polygon.from_points(regular(8))  # edges k and k + 4 are parallel
    for ta, tb in ((0.3, 0.6), (0.5, 0.5), (0.1, 0.9)):
        cl = classify(CaptureProblem(P, on_edge(P, 0, ta), on_edge(P, 4, tb)), GRID / 2)
        assert not cl.captured.any()
        assert not (cl.code == PointCode.CANONICAL).any()
    cl = classify(CaptureProblem(P, on_edge(P, 2, 0.2), on_edge(P, 2, 0.8)), GRID / 2)
    assert not (cl.code == PointCode.CANONICAL).any()
    # and a non-degenerate pair of the same polygon does capture somewhere
    assert classify(CaptureProblem(P, on_edge(P, 0, 0.5), on_edge(P, 3, 0.5)), GRID / 2).captured.any()


# ------------------------------------------------------------------- X0 against a planner
@pytest.mark.parametrize("seed,vertex", [(1, False), (4, False), (5, True), (9, False), (12, True)])
def test_x0_agrees_with_translation_planner(seed: int, vertex: bool) -> None:
    """Lemma 3 vs configuration space: c ∉ X0 ⇔ a translation path to infinity exists at θ = 0."""
    pr = random_problem(seed, 0.7, vertex)
    pts = sample_points(pr, 60, seed)
    pts = np.r_[pts, sample_points(pr, 600, seed + 1)[classify(pr, sample_points(pr, 600, seed + 1)).code == 0][:15]]
    cl = classify(pr, pts)
    rng = np.random.default_rng(seed)
    D = pr.polygon.diameter
    compared = 0
    for k in range(len(pts)):
        if cl.code[k] == PointCode.INVALID:
            continue
        jitter = classify(pr, pts[k] + 3e-3 * D * rng.normal(size=(6, 2)))
        if not np.all(jitter.code == cl.code[k]):
            continue  # too close to the boundary of X0 for the tolerant planner
        try:
            _translation_path(pr, pts[k], np.array([*pr.polygon.centroid, 0.0]))
            escapes = True
        except NoEscapePathError:
            escapes = False
        assert escapes == (cl.code[k] == PointCode.TRANSLATION), cl.explain(k)
        compared += 1
    assert compared >= 30


# ----------------------------------------------------------------------------- invariance
@settings(deadline=None, max_examples=6)
@given(
    seed=st.integers(0, 10_000),
    angle=st.floats(-math.pi, math.pi),
    tx=st.floats(-50, 50),
    ty=st.floats(-50, 50),
    mirror=st.booleans(),
    scale=st.sampled_from([1.0, 1e-3, 1e4]),
)
def test_rigid_motion_and_mirror_invariance(seed: int, angle: float, tx: float, ty: float, mirror: bool, scale: float) -> None:
    """Rigid motions, uniform scaling and mirror images map the classification (mirror swaps ccw and cw)."""
    pr = random_problem(seed, 0.6)
    pts = np.r_[sample_points(pr, 150, seed), sample_points(pr, 2000, seed + 1)[:0]]
    cand = sample_points(pr, 3000, seed + 2)
    pts = np.r_[pts, cand[classify(pr, cand).code == PointCode.CANONICAL][:60]]

    def tf(p: np.ndarray) -> np.ndarray:
        p = np.array(p, dtype=float).reshape(-1, 2).copy()
        if mirror:
            p[:, 1] = -p[:, 1]
        c, s = math.cos(angle), math.sin(angle)
        return scale * p @ np.array([[c, -s], [s, c]]).T + np.array([tx, ty])

    P2 = pr.polygon.transformed(rotation=angle, translation=(tx, ty), scale=scale, mirror=mirror)
    pr2 = CaptureProblem(P2, tf(pr.a)[0], tf(pr.b)[0])
    c1 = classify(pr, pts)
    c2 = classify(pr2, tf(pts))
    D = pr.polygon.diameter
    rng = np.random.default_rng(seed)
    stable = np.ones(len(pts), dtype=bool)
    for _ in range(3):
        j = classify(pr, pts + 2e-4 * D * rng.normal(size=pts.shape))
        stable &= (j.code == c1.code) & (j.ccw == c1.ccw) & (j.cw == c1.cw)
    assert stable.sum() >= len(pts) // 2
    s = stable
    np.testing.assert_array_equal(c1.code[s], c2.code[s])
    np.testing.assert_array_equal(c1.captured[s], c2.captured[s])
    np.testing.assert_array_equal(c1.translation[s], c2.translation[s])
    ccw2, cw2, a_ccw2, a_cw2 = (c2.cw, c2.ccw, -c2.cw_angle, -c2.ccw_angle) if mirror else (c2.ccw, c2.cw, c2.ccw_angle, c2.cw_angle)
    np.testing.assert_array_equal(c1.ccw[s], ccw2[s])
    np.testing.assert_array_equal(c1.cw[s], cw2[s])
    np.testing.assert_allclose(c1.ccw_angle[s], a_ccw2[s], atol=1e-6, equal_nan=True)
    np.testing.assert_allclose(c1.cw_angle[s], a_cw2[s], atol=1e-6, equal_nan=True)


# --------------------------------------------------------------------------- certificates
def _replay(pr: CaptureProblem, c: np.ndarray) -> None:
    cert = escape_motion(pr, c)
    assert cert is not None
    r = pr.radius
    D = pr.polygon.diameter
    _, err = pr.polygon.offset_error(r)
    tol = err + 1e-6 * D
    robots = [shapely.Point(*pr.a), shapely.Point(*pr.b), shapely.Point(*c)]
    assert cert.angles[0] == 0.0 and cert.angles[-1] == pytest.approx(cert.end_angle)
    assert len(cert.poses) == len(cert.angles)
    if cert.direction:
        crit = critical_orientations(pr).sweep(cert.direction).angles
        inside = crit[np.abs(crit) < abs(cert.end_angle)]
        assert np.all(np.isin(inside, cert.angles))
    for q in cert.poses:
        Pw = shapely.Polygon(pr.polygon.placed(q))
        assert abs(Pw.distance(robots[0]) - r) <= tol
        assert abs(Pw.distance(robots[1]) - r) <= tol
        assert Pw.distance(robots[2]) >= r - tol
    for q0, q1 in zip(cert.poses[:-1], cert.poses[1:]):
        if q0[2] == q1[2]:  # a slide: a translation at fixed θ, swept region must miss c
            hull = shapely.convex_hull(shapely.multipoints(np.r_[pr.polygon.placed(q0), pr.polygon.placed(q1)]))
            assert hull.distance(robots[2]) >= r - tol
    th = cert.poses[-1, 2]
    assert np.allclose(cert.path[0], cert.poses[-1, :2])
    placed = [pr.polygon.placed((x, y, th)) for x, y in cert.path]
    far = pr.polygon.placed((*(cert.path[-1] + 100 * D * cert.translation), th))
    sweeps = [np.r_[p, q] for p, q in zip(placed[:-1], placed[1:])] + [np.r_[placed[-1], far]]
    for pts in sweeps:
        hull = shapely.convex_hull(shapely.multipoints(pts))
        for rb in robots:
            assert hull.distance(rb) >= r - tol, "translation sweeps through a robot"
    assert abs(np.hypot(*cert.translation) - 1) < 1e-12 and cert.clearance > 0


@pytest.mark.parametrize("make", [lambda: ninegon_problem(), lambda: ninegon_problem(0.08), lambda: random_problem(4, 0.4),
                                  lambda: triangle_problem(), lambda: random_problem(17, 0.7, True)],
                         ids=["ninegon", "ninegon_r", "thin4", "triangle_slides", "vertex17"])
def test_escape_certificates_replay(make) -> None:  # type: ignore[no-untyped-def]
    pr = make()
    pts = sample_points(pr, 3000, 3)
    cl = classify(pr, pts)
    rng = np.random.default_rng(0)
    picked = []
    for kind in (Motion.ESCAPE_AB, Motion.ESCAPE_AC, Motion.ESCAPE_BC):
        idx = np.flatnonzero((cl.code == PointCode.CANONICAL) & ~cl.captured & ((cl.ccw == kind) | (cl.cw == kind)))
        picked += list(rng.permutation(idx)[:2])
    for t in (Translation.ESCAPE_AC, Translation.ESCAPE_BC, Translation.CLEAR):
        picked += list(rng.permutation(np.flatnonzero(cl.translation == t))[:1])
    assert len(picked) >= 5
    for k in picked:
        _replay(pr, pts[k])
    for k in np.flatnonzero(cl.captured)[:2]:
        assert escape_motion(pr, pts[k]) is None


@pytest.mark.parametrize("make", [lambda: ninegon_problem(), lambda: random_problem(1), lambda: ninegon_problem(0.08)],
                         ids=["ninegon", "random1", "ninegon_r"])
def test_blocked_motion_ends_touching_c_and_bounds(make) -> None:  # type: ignore[no-untyped-def]
    pr = make()
    pts = sample_points(pr, 4000, 5)
    cl = classify(pr, pts)
    D = pr.polygon.diameter
    _, err = pr.polygon.offset_error(pr.radius)
    tol = err + 1e-6 * D
    r = pr.radius
    blocked = np.flatnonzero((cl.ccw == Motion.BLOCKED) | (cl.cw == Motion.BLOCKED))
    assert len(blocked) >= 5
    for k in blocked[:: max(1, len(blocked) // 8)]:
        for d, mo, ang in ((1, cl.ccw, cl.ccw_angle), (-1, cl.cw, cl.cw_angle)):
            if mo[k] != Motion.BLOCKED:
                continue
            th = np.linspace(0, ang[k], 60)
            poses = contact_pose(pr, d, th)
            dist = np.array([shapely.Polygon(pr.polygon.placed(q)).distance(shapely.Point(pts[k])) for q in poses])
            assert abs(dist[-1] - r) <= tol + 1e-7 * D, "blocked motion must end touching c"
            if r == 0:  # the event equations are solved to rounding error
                assert dist[-1] <= 1e-12 * D
            assert np.all(dist >= r - tol - 1e-7 * D)
        ob = orientation_bounds(pr, pts[k])
        if cl.captured[k]:
            lo, hi = ob
            assert lo == pytest.approx(cl.cw_angle[k] if cl.cw[k] == Motion.BLOCKED else -math.inf, abs=1e-12)
            assert hi == pytest.approx(cl.ccw_angle[k] if cl.ccw[k] == Motion.BLOCKED else math.inf, abs=1e-12)
            assert lo <= 0 <= hi
        else:
            assert ob is None
    full = np.flatnonzero(cl.captured & (cl.ccw == Motion.FULL_TURN))
    for k in full[:2]:
        assert orientation_bounds(pr, pts[k]) == (-math.inf, math.inf)


def test_explain_mentions_outcomes() -> None:
    pr = ninegon_problem()
    pts = sample_points(pr, 2000, 1)
    cl = classify(pr, pts)
    k = int(np.flatnonzero(cl.ccw == Motion.ESCAPE_AC)[0])
    assert "through ac" in cl.explain(k)
    k = int(np.flatnonzero(cl.captured)[0])
    assert "is captured" in cl.explain(k)
    k = int(np.flatnonzero(cl.code == PointCode.TRANSLATION)[0])
    assert "translation" in cl.explain(k)
    assert Motion.ESCAPE_BC.label == "escape_bc" and PointCode.INVALID.label == "invalid"


def test_far_from_origin_gives_the_same_classification() -> None:
    """Huge world coordinates (1e6 · D away): the local frame keeps event angles to ~1e-8 rad."""
    pr = ninegon_problem()
    pts = sample_points(pr, 4000, 8)
    off = np.array([1e6, -2e6])
    pr2 = CaptureProblem(pr.polygon.transformed(translation=off), pr.a + off, pr.b + off)
    c1, c2 = classify(pr, pts), classify(pr2, pts + off)
    assert (c1.code != c2.code).sum() <= 2 and (c1.captured != c2.captured).sum() <= 2
    same = (c1.ccw == c2.ccw) & (c1.code == PointCode.CANONICAL)
    assert np.nanmax(np.abs(c1.ccw_angle[same] - c2.ccw_angle[same])) < 1e-6


def test_docstring_examples() -> None:
    import doctest

    import analytic.capture

    assert doctest.testmod(analytic.capture).failed == 0


@pytest.mark.parametrize("seed", range(5))
def test_widths_match_brute_force(seed: int) -> None:
    from analytic.capture import _widths

    rng = np.random.default_rng(seed)
    P = Polygon.from_points(random_convex(rng, int(rng.integers(3, 40))))
    if seed == 4:
        P = Polygon.from_points(SQUARE_COLLINEAR).offset(0.2)
    V, N = np.array(P.vertices), np.array(P.outward_normals)
    proj = V @ N.T
    np.testing.assert_allclose(_widths(V, N), proj.max(axis=0) - proj.min(axis=0), atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_difference_body_and_radial_queries(seed: int) -> None:
    """Q = G ⊕ −G by merging edge vectors equals the hull of all vertex differences; ray queries agree with shapely."""
    from analytic.capture import _minkowski_difference, _RadialPolygon

    rng = np.random.default_rng(seed)
    P = Polygon.from_points(random_convex(rng, int(rng.integers(3, 30))))
    if seed == 3:
        P = Polygon.from_points(SQUARE_COLLINEAR).offset(0.1)
    V = np.array(P.vertices)
    ref = shapely.convex_hull(shapely.multipoints((V[:, None] - V[None]).reshape(-1, 2)))
    Q = _minkowski_difference(V)
    assert shapely.Polygon(Q).symmetric_difference(ref).area < 1e-9 * ref.area
    pts = rng.uniform(-2.5, 2.5, (3000, 2))
    far = ref.exterior.distance(shapely.points(pts)) > 1e-9
    for poly, shape in ((_RadialPolygon.of(Q, np.zeros(2)), ref), (_RadialPolygon.of(V, V.mean(axis=0)), shapely.Polygon(V))):
        far = shape.exterior.distance(shapely.points(pts)) > 1e-9
        inside = poly.edge_offset(pts) <= 0
        np.testing.assert_array_equal(inside[far], shapely.contains_xy(shape, pts[far, 0], pts[far, 1]))
