"""Grasp enumerations: brute force and geometric search held to one contract, sizes on the paper's examples."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from analytic import (
    GraspKind,
    Polygon,
    form_closure_grasps,
    is_form_closure,
    is_form_closure_with_line,
    is_second_order_immobile,
    line_grasps,
    second_order_grasps,
)
from analytic.grasps_examples import (
    fig7_polygon,
    fig9_polygon,
    fig10_polygon,
    rectilinear_polygon,
)
from tests.common import L_SHAPE, RECTANGLE, TRIANGLE, random_convex
from tests.reference_grasps import random_simple_polygon

ENUMERATIONS = {
    "form-closure": form_closure_grasps,
    "second-order": second_order_grasps,
    "line": line_grasps,
}


def _hull_polygon(rng: np.random.Generator, n: int) -> np.ndarray:
    import shapely

    h = shapely.convex_hull(shapely.multipoints(rng.random((3 * n, 2))))
    return np.asarray(h.exterior.coords)[:-1]


def _polygons() -> list[Polygon]:
    rng = np.random.default_rng(21)
    out = [Polygon.from_points(p) for p in (TRIANGLE, RECTANGLE, L_SHAPE)]
    for i in range(10):
        if i % 3 == 0:
            out.append(Polygon.from_points(random_convex(rng, int(rng.integers(5, 9)))))
        elif i % 3 == 1:
            out.append(Polygon.from_points(_hull_polygon(rng, int(rng.integers(5, 9)))))
        else:
            out.append(Polygon.from_points(random_simple_polygon(rng, int(rng.integers(6, 10)))))
    out.append(fig7_polygon(12))
    out.append(rectilinear_polygon(16))
    return out


POLYGONS = _polygons()


@pytest.mark.parametrize("kind", list(ENUMERATIONS))
def test_brute_force_and_search_return_identical_sets(kind: str) -> None:
    f = ENUMERATIONS[kind]
    nonempty = 0
    for P in POLYGONS:
        a, b = f(P, method="brute"), f(P, method="search")
        assert a.tuples == b.tuples, (kind, P.vertices.tolist(), set(a.tuples) ^ set(b.tuples))
        assert a.kind is b.kind is GraspKind(kind)
        nonempty += len(a) > 0
    assert nonempty >= 8


def _check_samples(P: Polygon, kind: str, gs) -> int:  # noqa: ANN001
    n = 0
    for r in gs:
        for g in r.sample(3, seed=n):
            if kind == "form-closure":
                v = is_form_closure(P, g)
            elif kind == "second-order":
                v = is_second_order_immobile(P, g)
            else:
                v = is_form_closure_with_line(P, r.edges[0], g)
            assert v.immobile, (kind, r.edges, g.tolist(), v)
            n += 1
    return n


@pytest.mark.parametrize("kind", list(ENUMERATIONS))
def test_every_sampled_grasp_satisfies_the_predicate(kind: str) -> None:
    total = 0
    for P in POLYGONS[:9]:
        gs = ENUMERATIONS[kind](P)
        if len(gs) > 60:
            sel = np.random.default_rng(0).choice(len(gs), 60, replace=False)
            regions = [gs.region(int(i)) for i in sel]
        else:
            regions = list(gs)
        total += _check_samples(P, kind, regions)
    assert total > 60


def test_random_placements_on_unreported_quadruples_are_never_form_closure() -> None:
    rng = np.random.default_rng(22)
    tried = 0
    for P in POLYGONS[:8]:
        rep = set(form_closure_grasps(P).tuples)
        for q in itertools.combinations_with_replacement(range(P.n), 4):
            if q in rep:
                continue
            for a in rng.uniform(0.01, 0.99, (2, 4)):
                pts = P.vertices[list(q)] + a[:, None] * P.edge_vectors[list(q)]
                if len(set(map(tuple, pts.round(12)))) < 4:
                    continue
                v = is_form_closure(P, pts)
                assert not v.immobile or v.degenerate, (q, pts.tolist())
                tried += 1
    assert tried > 1000


def test_random_placements_on_unreported_triples_are_never_immobile() -> None:
    rng = np.random.default_rng(23)
    tried = 0
    for P in POLYGONS[:10]:
        so = set(second_order_grasps(P).tuples)
        from analytic.slabs import clip_region, slabs_of

        sl = slabs_of(P)
        for t in itertools.combinations(range(P.n), 3):
            if t in so:
                continue
            reg = clip_region(sl, t)
            area = 0.5 * abs(np.sum(reg[:, 0] * np.roll(reg[:, 1], -1) - np.roll(reg[:, 0], -1) * reg[:, 1]))
            if len(reg) < 3 or area < 1e-9:
                continue  # no (robust) concurrent placement exists at all
            # Concurrent placements of an unreported triple (the only candidates) never immobilise.
            q = rng.dirichlet(np.ones(len(reg))) @ reg
            q = reg.mean(axis=0) + 0.9 * (q - reg.mean(axis=0))  # off the slab boundaries
            p = q * P.diameter + P.centroid
            E = P.edge_vectors[list(t)]
            u = E / np.linalg.norm(E, axis=1)[:, None]
            V = P.vertices[list(t)]
            pts = V + (((p - V) * u).sum(axis=1))[:, None] * u
            v = is_second_order_immobile(P, pts)
            assert not v.immobile or v.degenerate, (t, pts.tolist(), v)
            tried += 1
    assert tried > 20


def test_region_contains_exactly_the_form_closure_parameters() -> None:
    """F(e1..e4) as cells: membership agrees with the predicate at random parameters."""
    rng = np.random.default_rng(24)
    P = POLYGONS[4]
    gs = form_closure_grasps(P)
    checked = 0
    for i in rng.choice(len(gs), min(len(gs), 25), replace=False):
        r = gs.region(int(i))
        alpha = rng.uniform(0.01, 0.99, (20, 4))
        inside = r.contains(alpha)
        for a, ins in zip(alpha, inside):
            pts = r.points(a[None])[0]
            if len(set(map(tuple, pts.round(12)))) < 4:
                continue
            v = is_form_closure(P, pts)
            assert v.immobile == ins or v.degenerate
            checked += 1
    assert checked > 200


# --------------------------------------------------------------- the paper's examples
def _growth(ns: list[int], counts: list[int]) -> float:
    return float(np.polyfit(np.log(ns), np.log(counts), 1)[0])


def test_fig7_form_closure_quadruples_grow_like_n4() -> None:
    ns, counts = [], []
    for n in (12, 16, 20, 24):
        P = fig7_polygon(n)
        m = (n - 4) // 4
        g = form_closure_grasps(P)
        chains = [set(range(0, m)), set(range(m + 1, 2 * m + 1)), set(range(2 * m + 2, 3 * m + 2)), set(range(3 * m + 3, 4 * m + 3))]
        one_per_chain = [q for q in g.tuples if all(len(set(q) & c) == 1 for c in chains)]
        assert len(one_per_chain) == m**4  # every placement on four different chains closes
        ns.append(P.n)
        counts.append(len(g))
    assert _growth(ns, counts) > 3.0


def test_fig9_second_order_triples_grow_like_n3() -> None:
    ns = [8, 16, 32]
    counts = [len(second_order_grasps(fig9_polygon(n))) for n in ns]
    assert _growth(ns, counts) > 2.8
    assert counts[-1] > 0.25 * 4960  # a constant fraction of all C(32, 3) triples


def test_fig10_has_constant_output() -> None:
    for n in (9, 33, 129):
        P = fig10_polygon(n)
        so = second_order_grasps(P)
        m = (n - 3) // 2
        assert so.tuples == ((m, n - 2, n - 1),)  # (e_c, e1, e2)
        assert len(line_grasps(P)) <= 3
        assert so.stats["candidates"] <= 2 * n  # only orientation-feasible triples visited


def test_rectilinear_polygon_has_quadratically_many_quadruples() -> None:
    ns, counts = [], []
    for n in (8, 16, 24):
        P = rectilinear_polygon(n)
        g = form_closure_grasps(P)
        ns.append(P.n)
        counts.append(len(g))
        assert len(second_order_grasps(P)) == 0  # four normal directions: no spanning triple
    assert counts[-1] >= (ns[-1] / 4) ** 2
    assert _growth(ns, counts) >= 2.0


def test_rectangle_and_triangle() -> None:
    R = Polygon.from_points(RECTANGLE)
    g = form_closure_grasps(R)
    assert g.tuples == ((0, 1, 2, 3),) and g.cells == 2  # both pinwheel senses
    T = Polygon.from_points(TRIANGLE)
    assert len(form_closure_grasps(T)) == 3  # (0, 0, 1, 2) and its rotations
    assert second_order_grasps(T).tuples == ((0, 1, 2),)


def test_bad_method_is_rejected() -> None:
    from analytic import GeometryError

    with pytest.raises(GeometryError):
        second_order_grasps(Polygon.from_points(TRIANGLE), method="fast")


def test_concave_vertex_grasps_are_faces_of_the_regions() -> None:
    """Two-finger 2nd-order grasps and three-finger form-closure grasps at a concave vertex."""
    from tests.analytic.test_immobility import DART

    P = Polygon.from_points(DART)
    so = second_order_grasps(P)
    i = so.tuples.index((0, 1, 3))  # the two notch edges and the top edge
    reg = so.region(i).vertices
    assert np.min(np.hypot(*(reg - (0.0, 0.0)).T)) < 1e-9  # p = the notch is a region vertex
    # Form closure with a finger in an L-shape's notch: the quadruple is reported and its
    # closed cell contains the face point (α = 1 on edge 2, α = 0 on edge 3: the vertex).
    L = Polygon.from_points(L_SHAPE)
    rng = np.random.default_rng(25)
    fc = form_closure_grasps(L)
    found = 0
    for _ in range(400):
        e = rng.choice([0, 1, 4, 5], 2, replace=False)
        t = rng.uniform(0.05, 0.95, 2)
        pts = np.vstack([(1.0, 1.0), L.vertices[e] + t[:, None] * L.edge_vectors[e]])
        v = is_form_closure(L, pts)
        if not v.immobile or v.degenerate:
            continue
        q = tuple(sorted((2, 3, *[int(x) for x in e])))
        assert q in fc.tuples
        r = fc.region(fc.tuples.index(q))
        alpha = {2: 1.0, 3: 0.0, int(e[0]): t[0], int(e[1]): t[1]}
        assert r.contains(np.array([[alpha[x] for x in r.edges]]))[0]
        found += 1
    assert found > 10


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(deadline=None, max_examples=12)
@given(angle=st.floats(0, 2 * np.pi), scale=st.sampled_from([1e-4, 1.0, 1e4]), shift=st.floats(-1e3, 1e3))
def test_enumerations_invariant_under_similarity(angle: float, scale: float, shift: float) -> None:
    P = POLYGONS[5]
    Q = P.transformed(angle, (shift, 2 * shift), scale)
    for f in (second_order_grasps, line_grasps, form_closure_grasps):
        a, b = f(P), f(Q)
        assert a.tuples == b.tuples or (a.stats["degenerate"] + b.stats["degenerate"]) > 0


@pytest.mark.parametrize("kind", list(ENUMERATIONS))
def test_near_degenerate_inputs_scale_and_agree(kind: str) -> None:
    """A parallelogram whose opposite sides are antiparallel only up to rounding (2.6 − 2 ≠ 0.6)
    gives the same grasps at every scale (hairline spans are degenerate, not reported), and a
    collinear vertex changes nothing but the edge numbering."""
    from tests.common import PARALLELOGRAM, SQUARE, SQUARE_COLLINEAR

    f = ENUMERATIONS[kind]
    ref = f(Polygon.from_points(np.array(PARALLELOGRAM) * 1e7)).tuples  # exactly antiparallel sides
    for scale, shift in ((1.0, 0.0), (1e-5, 3e3), (1e6, -1e9)):
        P = Polygon.from_points(np.array(PARALLELOGRAM) * scale + shift)
        a, b = f(P, method="brute"), f(P, method="search")
        assert a.tuples == b.tuples == ref
    sq, sqc = f(Polygon.from_points(SQUARE)), f(Polygon.from_points(SQUARE_COLLINEAR))
    assert len(sq) <= len(sqc) and (len(sq) == 0) == (len(sqc) == 0)
