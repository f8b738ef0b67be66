"""Capture regions (analytic.region): empty cases, the disc closed form, invariances, raster/vector consistency.

Independent checks used here: the paper's remarks of Section I (parallelograms and
parallel contact edges cannot be captured), a closed form for a disc derived from the
configuration obstacles, rigid motions / mirror images, and the classifier itself at
pixel centres and along refined edges.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from analytic import (
    CaptureProblem,
    InputShapeError,
    Motion,
    NonFiniteError,
    PointCode,
    Polygon,
    ProblemSizeError,
    Surface,
    capture_region,
    classify,
    translation_region,
)
from analytic.region import surface_of_motion
from tests.common import PARALLELOGRAM, RECTANGLE, random_convex

REPO = Path(__file__).resolve().parents[2]


def edge_point(P: Polygon, i: int, t: float, r: float = 0.0) -> np.ndarray:
    """Point at parameter ``t`` of edge ``i`` of ``P``, pushed out by ``r`` along the edge normal."""
    V = P.vertices
    return V[i % P.n] + t * (V[(i + 1) % P.n] - V[i % P.n]) + r * P.outward_normals[i % P.n]


def problem_on_edges(P: Polygon, i: int, ti: float, j: int, tj: float, r: float = 0.0) -> CaptureProblem:
    return CaptureProblem(P, edge_point(P, i, ti, r), edge_point(P, j, tj, r), r)


# ------------------------------------------------------------------ empty regions (Section I)
@pytest.mark.parametrize("r", [0.0, 0.1])
def test_parallelogram_every_contact_pair_is_empty(r):
    """O'Rourke: a parallelogram always escapes by translating parallel to an edge — for every a, b."""
    P = Polygon.from_points(PARALLELOGRAM)
    rng = np.random.default_rng(1)
    for i in range(4):
        for j in range(4):
            for ti, tj in ((0.5, 0.5), (0.2, 0.8), (0.8, 0.3)):
                if i == j and ti == tj:
                    continue
                pr = problem_on_edges(P, i, ti, j, tj, r)
                region = capture_region(pr, resolution=40)
                assert not region.mask.any(), (i, j, ti, tj)
                assert region.area == 0.0 and region.components == 0
                # and no captured point anywhere near the polygon (beyond the raster)
                lo, hi = np.array(pr.grown.bounds[:2]) - 1.5, np.array(pr.grown.bounds[2:]) + 1.5
                assert not classify(pr, rng.uniform(lo, hi, (2000, 2))).captured.any()
    # contacts at vertices too
    for i in range(4):
        for j in range(4):
            if i != j and r == 0.0:
                pr = CaptureProblem(P, P.vertices[i], edge_point(P, j, 0.5))
                assert not capture_region(pr, resolution=32).mask.any()


def _strip_polygon(rng: np.random.Generator) -> tuple[Polygon, int, int]:
    """A random convex polygon cut by a strip: it has two parallel edges (returned by index)."""
    n = int(rng.integers(5, 11))
    base = shapely.Polygon(random_convex(rng, n, radius=1.0)).convex_hull
    phi = rng.uniform(0, math.pi)
    u = np.array([math.cos(phi), math.sin(phi)])
    t = np.array([-u[1], u[0]])
    proj = np.asarray(base.exterior.coords) @ u
    lo, hi = proj.min(), proj.max()
    top = hi - rng.uniform(0.1, 0.3) * (hi - lo)
    bot = lo + rng.uniform(0.1, 0.3) * (hi - lo)
    strip = shapely.Polygon([top * u - 5 * t, top * u + 5 * t, bot * u + 5 * t, bot * u - 5 * t])
    P = Polygon.from_points(np.asarray(base.intersection(strip).exterior.coords)[:-1])
    normals = P.outward_normals
    i = int(np.argmax(normals @ u))
    j = int(np.argmax(normals @ -u))
    return P, i, j


@settings(deadline=None, max_examples=8)
@given(seed=st.integers(0, 10_000), ti=st.floats(0.15, 0.85), tj=st.floats(0.15, 0.85), r=st.sampled_from([0.0, 0.05]))
def test_parallel_contact_edges_are_empty(seed, ti, tj, r):
    """a, b on two parallel edges: P translates along them whatever c does (Section I)."""
    P, i, j = _strip_polygon(np.random.default_rng(seed))
    assert abs(float(P.outward_normals[i] @ P.outward_normals[j]) + 1.0) < 1e-9
    pr = problem_on_edges(P, i, ti, j, tj, r)
    assert translation_region(pr).is_empty
    region = capture_region(pr, resolution=32)
    assert not region.mask.any()
    pts = np.random.default_rng(seed).uniform(-2.5, 2.5, (3000, 2))
    assert not classify(pr, pts).captured.any()


def test_rectangle_opposite_sides_empty():
    P = Polygon.from_points(RECTANGLE)
    pr = problem_on_edges(P, 0, 0.3, 2, 0.6)
    assert translation_region(pr).is_empty
    assert not capture_region(pr, resolution=32).mask.any()


def test_uncapturable_triangle_scenario_is_empty_but_x0_is_not():
    """Fig. 1: X0 is not empty, yet no c captures the triangle."""
    from cagesim.cli.commands.capture import capture_problem
    from cagesim.scenario import Scenario

    pr = capture_problem(Scenario.load(REPO / "scenarios" / "triangle_uncapturable.toml"))
    region = capture_region(pr, resolution=128)
    assert region.x0.area > 0.1
    assert not region.mask.any()
    cls = region.classification
    assert (cls.code == PointCode.CANONICAL).sum() > 1000  # the canonical motions were really followed
    assert set(np.unique(cls.ccw[cls.code == PointCode.CANONICAL])) & {Motion.ESCAPE_AC, Motion.ESCAPE_BC}


# ------------------------------------------------------------------ the disc closed form
def disc_slacks(R: float, o: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """(m, 4) slacks of the disc closed form; c is captured iff all four are > 0.

    Columns: ``2R − |c − a|``, ``2R − |c − b|``, ``MEC(a, b, c) − R`` (radius of the
    smallest disc enclosing a, b, c) and the signed distance of c from the line ab,
    positive on the side of the centre o. Each is 1-Lipschitz in c, so a slack of
    ``m`` puts c at distance ≥ m from the boundary of that condition.
    """
    c = np.atleast_2d(c)
    dab = float(np.linalg.norm(a - b))
    dac = np.linalg.norm(c - a, axis=1)
    dbc = np.linalg.norm(c - b, axis=1)
    sides = np.stack([np.full(len(c), dab), dac, dbc], axis=1)
    u = b - a
    cross = u[0] * (c[:, 1] - a[1]) - u[1] * (c[:, 0] - a[0])
    sq = sides**2
    right_or_obtuse = 2 * sq.max(axis=1) >= sq.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        circumradius = np.prod(sides, axis=1) / (2 * np.abs(cross))
    mec = np.where(right_or_obtuse, sides.max(axis=1) / 2, circumradius)
    o_side = np.sign(u[0] * (o[1] - a[1]) - u[1] * (o[0] - a[0]))
    return np.stack([2 * R - dac, 2 * R - dbc, mec - R, o_side * cross / dab], axis=1)


@pytest.mark.parametrize(
    "ia,ib,r,res",
    [(35, 61, 0.0, 160), (40, 58, 0.0, 128), (33, 50, 0.0, 128), (36, 62, 0.15, 48)],
)
def test_regular_64gon_matches_disc_closed_form(ia, ib, r, res):
    """A regular 64-gon ≈ a disc of radius R: its capture region is the disc's closed form.

    Closed form (derived from the configuration obstacles). For a disc ``P`` of radius
    ``R`` centred at ``o`` (for robots of radius ``r`` use ``R + r``: the analysis runs
    on ``P ⊕ disc(r)``), every rotation maps ``P`` onto itself, so the obstacles do not
    depend on θ: ``A``, ``B``, ``C`` are the discs of radius ``R`` about ``a``, ``b``,
    ``c`` (the reference point may not enter their interiors, the open discs). The
    canonical rotation is then a full turn in place, so ``c`` captures iff the
    θ = 0 slice has a pocket holding the initial position ``o``:

    * the open discs pairwise overlap: ``|ab|, |ac|, |bc| < 2R``;
    * they have no common point: the smallest disc enclosing ``a, b, c`` has radius
      ``MEC(a, b, c) ≥ R``;
    * the pocket is on the initial position's side: ``o`` is a corner of the lens
      ``A ∩ B`` and the pocket sits at the lens corner nearest to ``c``; the two
      corners are mirror images in the line ``ab``, so ``c`` must lie strictly on
      ``o``'s side of ``ab``.

    The 64-gon differs from its circumscribed disc by ``ε = R (1 − cos(π/64))``;
    its obstacles, second-order obstacles and contact placements move by a few ε
    as it turns, so the region must agree with the closed form at every pixel
    centre whose four slacks all exceed ``4 ε``.
    """
    R_poly = 1.0
    P = Polygon.regular(64, R_poly)
    pr = problem_on_edges(P, ia, 0.5, ib, 0.5, r)
    eps = R_poly * (1 - math.cos(math.pi / 64))
    # equivalent disc: between the in-radius and the circum-radius, grown by r
    R = R_poly - eps / 2 + r
    region = capture_region(pr, resolution=res)
    centres = region.pixel_centres().reshape(-1, 2)
    S = disc_slacks(R, np.zeros(2), pr.a, pr.b, centres)
    closed = np.all(S > 0, axis=1)
    decided = np.all(np.abs(S) > 4 * eps, axis=1)
    got = region.mask.ravel()
    assert decided.sum() > 0.8 * len(centres)
    assert closed[decided].sum() > 150, "closed-form region too small to test"
    mismatch = np.flatnonzero(decided & (got != closed))
    assert len(mismatch) == 0, centres[mismatch[:5]]


# ------------------------------------------------------------------ invariances
def _random_problem(seed: int, r: float) -> CaptureProblem:
    rng = np.random.default_rng(seed)
    P = Polygon.from_points(random_convex(rng, int(rng.integers(6, 10))))
    i = int(rng.integers(P.n))
    j = (i + int(rng.integers(2, P.n - 1))) % P.n
    return problem_on_edges(P, i, float(rng.uniform(0.2, 0.8)), j, float(rng.uniform(0.2, 0.8)), r)


def _transform(pr: CaptureProblem, rot: float, shift: np.ndarray, mirror: bool) -> tuple[CaptureProblem, callable]:
    c, s = math.cos(rot), math.sin(rot)
    M = np.array([[c, -s], [s, c]]) @ (np.diag([1.0, -1.0]) if mirror else np.eye(2))

    def f(p: np.ndarray) -> np.ndarray:
        return np.asarray(p, dtype=float) @ M.T + shift

    P2 = Polygon.from_points(f(pr.polygon.vertices))
    return CaptureProblem(P2, f(pr.a), f(pr.b), pr.radius), f


@settings(deadline=None, max_examples=6)
@given(
    seed=st.integers(0, 10_000),
    rot=st.floats(-math.pi, math.pi),
    dx=st.floats(-50, 50),
    dy=st.floats(-50, 50),
    mirror=st.booleans(),
    r=st.sampled_from([0.0, 0.04]),
)
# X⁰ a sliver 0.0026 × 0.015 near one vertex (D ≈ 2; escape cone of a and b ≈ 158°; checked
# against brute-force translation sweeps): the default bounds are 0.016 wide, narrower than
# four 2e-3·D probes, so the probe step must follow the sampled box.
@example(seed=1396, rot=0.0, dx=0.0, dy=0.0, mirror=False, r=0.04)
@example(seed=1396, rot=2.0, dx=-7.5, dy=3.25, mirror=True, r=0.04)
def test_rigid_motions_and_mirror_images_map_the_region(seed, rot, dx, dy, mirror, r):
    """Moving (and mirroring) the whole problem moves the region; a mirror swaps ccw and cw."""
    pr = _random_problem(seed, r)
    pr2, f = _transform(pr, rot, np.array([dx, dy]), mirror)
    reg1 = capture_region(pr, resolution=96)
    reg2 = capture_region(pr2, resolution=96)
    px = max(reg1.pixel_size)
    # the vector regions coincide up to the pixel-level detail the raster cannot resolve
    g1 = shapely.transform(reg1.polygons(), f) if not reg1.polygons().is_empty else reg1.polygons()
    g2 = reg2.polygons()
    perimeter = max(g1.length, g2.length, 1e-12)
    assert g1.symmetric_difference(g2).area <= 2 * px * perimeter + 1e-12
    assert reg1.components == reg2.components or abs(reg1.area - reg2.area) < 4 * px * perimeter
    # X0 maps exactly
    # with r > 0 the circumscribed arcs of P ⊕ disc(r) are not rotation-equivariant
    band = pr.polygon.offset_error(pr.radius)[1] if pr.radius > 0 else 1e-9
    if reg1.x0.is_empty:
        assert reg2.x0.is_empty
    else:
        x0m = shapely.transform(reg1.x0, f)
        assert x0m.symmetric_difference(reg2.x0).area < 2 * band * reg1.x0.length + 1e-12
    # point by point, away from boundaries: same verdicts; mirrored ccw ↔ cw with angles negated
    rng = np.random.default_rng(seed + 1)
    lo, hi = np.array(reg1.bounds[:2]), np.array(reg1.bounds[2:])
    pts = rng.uniform(lo, hi, (400, 2))
    D = pr.grown.diameter
    k1 = classify(pr, pts)
    k2 = classify(pr2, f(pts))
    # "Away from boundaries": probes 2e-3·D apart, or 2 % of the sampled box when the box is
    # small (a sliver X⁰), but never closer than twice the arc band by which the rotated
    # P ⊕ disc(r) may differ.
    step = max(min(2e-3 * D, 0.02 * float(np.min(hi - lo))), 2 * band)
    stable = np.ones(len(pts), dtype=bool)
    for d in ((1, 0), (0, 1), (-1, 0), (0, -1)):
        kd = classify(pr, pts + step * np.array(d))
        stable &= (kd.code == k1.code) & (kd.ccw == k1.ccw) & (kd.cw == k1.cw)
    assert stable.sum() > 200
    s = stable
    assert np.array_equal(k1.code[s], k2.code[s])
    assert np.array_equal(k1.captured[s], k2.captured[s])
    ccw2, cw2 = (k2.cw, k2.ccw) if mirror else (k2.ccw, k2.cw)
    assert np.array_equal(k1.ccw[s], ccw2[s]) and np.array_equal(k1.cw[s], cw2[s])
    canon = s & (k1.code == PointCode.CANONICAL)
    a2 = (-k2.cw_angle, -k2.ccw_angle) if mirror else (k2.ccw_angle, k2.cw_angle)
    np.testing.assert_allclose(k1.ccw_angle[canon], a2[0][canon], atol=1e-6)
    np.testing.assert_allclose(k1.cw_angle[canon], a2[1][canon], atol=1e-6)


# ------------------------------------------------------------------ raster / vector consistency
@pytest.fixture(scope="module")
def ninegon_region():
    from cagesim.cli.commands.capture import capture_problem
    from cagesim.scenario import Scenario

    pr = capture_problem(Scenario.load(REPO / "scenarios" / "ninegon.toml"))
    return capture_region(pr, resolution=128)


SCENARIO_PROBLEMS = ["ninegon.toml", "ninegon_disc.toml", "escape_angle.toml", "disc64.toml", "triangle_uncapturable.toml"]


@pytest.mark.parametrize("name", SCENARIO_PROBLEMS)
def test_region_is_inside_x0(name):
    """X ⊆ X0, and the geometric X0 agrees with classify's translation test."""
    from cagesim.cli.commands.capture import capture_problem
    from cagesim.scenario import Scenario

    pr = capture_problem(Scenario.load(REPO / "scenarios" / name))
    region = capture_region(pr, resolution=96)
    px = max(region.pixel_size)
    assert not region.x0.is_empty
    # the refined outline's chords may cut across the (convex) polygon between two boundary
    # points, so the vector region lies in X0 up to a pixel
    assert region.polygons().difference(region.x0.buffer(px)).area <= 1e-12
    centres = region.pixel_centres().reshape(-1, 2)
    # with r > 0, P ⊕ disc(r) is a polygon with circumscribed arcs: classify measures overlap
    # against the exact offset, X0 is cut by the polygonal one — they differ within that band
    band = pr.polygon.offset_error(pr.radius)[1] + pr.polygon.length_tol("contact")
    inside = shapely.contains_xy(region.x0.buffer(band), centres[:, 0], centres[:, 1])
    assert np.all(inside[region.mask.ravel()])
    inside = shapely.contains_xy(region.x0, centres[:, 0], centres[:, 1])
    # classify's X0 (CANONICAL) equals the polygon X0 away from its boundary
    far = shapely.distance(region.x0.boundary, shapely.points(centres)) > band + 1e-6 * pr.grown.diameter
    canon = region.classification.code == PointCode.CANONICAL
    assert np.array_equal(canon[far], inside[far])
    assert px > 0


def test_mask_equals_classify_at_pixel_centres(ninegon_region):
    reg = ninegon_region
    N = reg.resolution
    xmin, ymin, xmax, ymax = reg.bounds
    rng = np.random.default_rng(0)
    j = rng.integers(0, N, 3000)
    i = rng.integers(0, N, 3000)
    # include every captured pixel's row/column neighbourhood too
    jj, ii = np.nonzero(reg.mask)
    j = np.r_[j, jj]
    i = np.r_[i, ii]
    x = xmin + (i + 0.5) * (xmax - xmin) / N  # row 0 is ymin
    y = ymin + (j + 0.5) * (ymax - ymin) / N
    cls = classify(reg.problem, np.c_[x, y])
    assert np.array_equal(cls.captured, reg.mask[j, i])
    assert np.array_equal(surface_of_motion(cls.ccw, cls.code), reg.surface_ccw[j, i])
    assert np.array_equal(surface_of_motion(cls.cw, cls.code), reg.surface_cw[j, i])
    # Lemma 4: captured iff both first surfaces are P* or Π
    ok = {int(Surface.P_STAR), int(Surface.PI)}
    both = np.isin(reg.surface_ccw, list(ok)) & np.isin(reg.surface_cw, list(ok))
    assert np.array_equal(both, reg.mask)


def test_vector_region_within_one_pixel_of_raster(ninegon_region):
    reg = ninegon_region
    geom = reg.polygons()
    dx, dy = reg.pixel_size
    diag = math.hypot(dx, dy)
    centres = reg.pixel_centres().reshape(-1, 2)
    pts = shapely.points(centres)
    inside = shapely.contains(geom, pts)
    near = shapely.distance(geom.boundary, pts) <= diag
    assert np.all((inside == reg.mask.ravel()) | near)
    # the union of captured pixel squares is within one pixel (Hausdorff) of the vector region
    jj, ii = np.nonzero(reg.mask)
    xmin, ymin = reg.bounds[:2]
    boxes = shapely.box(xmin + ii * dx, ymin + jj * dy, xmin + (ii + 1) * dx, ymin + (jj + 1) * dy)
    raster = shapely.union_all(boxes)
    assert shapely.hausdorff_distance(raster.boundary, geom.boundary) <= diag
    assert abs(raster.area - geom.area) < 0.02 * geom.area
    assert reg.components == 1 and reg.area == pytest.approx(geom.area)


def test_refined_vertices_lie_on_the_classifier_boundary(ninegon_region):
    """Each vertex is within ``refine_tolerance`` of a verdict change along its lattice edge."""
    reg = ninegon_region
    xmin, ymin, xmax, ymax = reg.bounds
    # the vertices on lattice edges (the chord-normal vertices are checked by the area below)
    V = shapely.get_coordinates(reg.polygons())
    col = ((V[:, 0] - xmin) / reg.pixel_size[0] - 0.5) % 1.0
    row = ((V[:, 1] - ymin) / reg.pixel_size[1] - 0.5) % 1.0
    lattice = (np.minimum(col, 1 - col) < 1e-6) | (np.minimum(row, 1 - row) < 1e-6)
    V = V[lattice]
    interior = (V[:, 0] > xmin + 1e-9) & (V[:, 0] < xmax - 1e-9) & (V[:, 1] > ymin + 1e-9) & (V[:, 1] < ymax - 1e-9)
    V = V[interior]
    h = 2 * reg.refine_tolerance
    dx, dy = reg.pixel_size
    # a vertex on a horizontal lattice edge has y on a pixel-centre row; else x on a column
    on_row = np.isclose(((V[:, 1] - ymin) / dy - 0.5) % 1.0, 0.0, atol=1e-6) | np.isclose(
        ((V[:, 1] - ymin) / dy - 0.5) % 1.0, 1.0, atol=1e-6
    )
    step = np.where(on_row[:, None], np.array([[h, 0.0]]), np.array([[0.0, h]]))
    c1 = classify(reg.problem, V - step).captured
    c2 = classify(reg.problem, V + step).captured
    assert np.mean(c1 != c2) > 0.99
    # the area converges: at 4× the resolution it moves by less than two pixels' area
    fine = capture_region(reg.problem, resolution=4 * reg.resolution)
    assert abs(reg.area - fine.area) < 2 * dx * dy


def test_explicit_bounds_clip_the_region(ninegon_region):
    reg = ninegon_region
    xmin, ymin, xmax, ymax = reg.x0.bounds
    box = (xmin, ymin, 0.5 * (xmin + xmax), ymax)
    clipped = capture_region(reg.problem, resolution=64, bounds=box)
    assert clipped.bounds == box and clipped.mask.shape == (64, 64)
    assert clipped.polygons().difference(shapely.box(*box)).area < 1e-12
    full = reg.polygons().intersection(shapely.box(*box))
    assert abs(clipped.area - full.area) < 0.05 * full.area


def test_bad_arguments(ninegon_region):
    pr = ninegon_region.problem
    with pytest.raises(InputShapeError):
        capture_region(pr, resolution=1)
    with pytest.raises(InputShapeError):
        capture_region(pr, resolution=2.5)  # type: ignore[arg-type]
    with pytest.raises(ProblemSizeError):
        capture_region(pr, resolution=100_000)
    with pytest.raises(InputShapeError):
        capture_region(pr, bounds=(0, 0, 1))
    with pytest.raises(InputShapeError):
        capture_region(pr, bounds=(1, 0, 0, 1))
    with pytest.raises(NonFiniteError):
        capture_region(pr, bounds=(0, 0, math.nan, 1))


# ------------------------------------------------------------------ Fig. 6: Ω(n²) critical orientations
def _fig6():
    sys.path.insert(0, str(REPO / "scenarios"))
    try:
        import fig6_quadratic
    finally:
        sys.path.pop(0)
    return fig6_quadratic


def test_fig6_critical_orientations_grow_quadratically():
    fig6 = _fig6()
    rows = [fig6.count_critical(m) for m in (4, 8, 16, 32)]
    n = np.array([r["n"] for r in rows], dtype=float)
    total = np.array([r["total"] for r in rows], dtype=float)
    # each far edge makes a sweep the k = m near vertices twice: ≥ 2·k·m ≈ n²/2 events
    for r, m in zip(rows, (4, 8, 16, 32)):
        assert r["total"] >= 2 * m * m
    slope = np.polyfit(np.log(n), np.log(total), 1)[0]
    assert slope > 1.8
    assert total[-1] / total[-2] > 3.5
    # a regular polygon of the same size has only O(n) events: the construction is what makes it quadratic
    P = Polygon.regular(int(n[-1]))
    pr = problem_on_edges(P, 0, 0.5, int(n[-1]) // 2, 0.5)
    from analytic import critical_orientations

    assert critical_orientations(pr).count < 8 * n[-1]


def test_regular_polygon_surface_codes_cover_lemma4(ninegon_region):
    present = set(np.unique(ninegon_region.surface_ccw).tolist())
    assert {int(Surface.A_STAR), int(Surface.P_STAR), int(Surface.NONE)} <= present
    assert Surface.PI_PRIME.label == "Π′" and Surface.A_STAR.label == "A*"


def test_escape_angle_scenario_shows_pi_prime():
    """Fig. 7 third case: |ab| exceeds the width, both directions have an escape angle (Π′ visible)."""
    from analytic import critical_orientations
    from cagesim.cli.commands.capture import capture_problem
    from cagesim.scenario import Scenario

    pr = capture_problem(Scenario.load(REPO / "scenarios" / "escape_angle.toml"))
    widths = [float(np.ptp(pr.polygon.vertices @ nrm)) for nrm in pr.polygon.outward_normals]
    assert np.linalg.norm(pr.a - pr.b) > min(widths)
    co = critical_orientations(pr)
    assert co.ccw.escape_angle is not None and co.cw.escape_angle is not None
    region = capture_region(pr, resolution=96)
    # some points of X0 reach the escape angle first (Π′ visible in the surface map)
    assert (region.surface_ccw == Surface.PI_PRIME).any() or (region.surface_cw == Surface.PI_PRIME).any()
    assert region.components >= 1


# ------------------------------------------------------------------ scenario files
CAPTURE_SCENARIOS = {
    # file: (region empty?, escape angles expected?)
    "ninegon.toml": (False, False),
    "ninegon_disc.toml": (False, False),
    "triangle_uncapturable.toml": (True, False),
    "escape_angle.toml": (False, True),
    "parallelogram.toml": (True, None),
    "disc64.toml": (False, False),
}


@pytest.mark.parametrize("name", sorted(CAPTURE_SCENARIOS))
def test_capture_scenarios_load_and_render(name, tmp_path):
    from PIL import Image

    from cagesim.cli.commands.capture import summarize
    from cagesim.scenario import Scenario

    empty, escapes = CAPTURE_SCENARIOS[name]
    scn = Scenario.load(REPO / "scenarios" / name)
    summary, region, crit = summarize(scn, resolution=64, png=tmp_path / "x.png")
    with Image.open(summary["png"]) as im:
        assert im.size[0] > 800 and im.size[1] > 300
    assert (summary["area"] == 0.0) == empty and region.mask.any() != empty
    if escapes is not None:
        assert all(s is not None for s in crit.escape_angles) == escapes
    if name == "ninegon.toml":
        assert "bounds" in scn.sampling and summary["components"] == 1
        sx0, sy0, sx1, sy1 = scn.sampling["bounds"]
        x0 = region.x0.bounds
        assert sx0 <= x0[0] and sy0 <= x0[1] and sx1 >= x0[2] and sy1 >= x0[3]
    if name == "ninegon_disc.toml":
        assert scn.radius == pytest.approx(0.05 * scn.polygon.diameter, rel=1e-3)


def test_default_scenario_is_the_ninegon():
    from cagesim.cli.paths import default_scenario

    assert default_scenario().name == "ninegon.toml" and default_scenario().exists()


def test_fig7_script_writes_its_picture(tmp_path):
    sys.path.insert(0, str(REPO / "scenarios"))
    try:
        import fig7
    finally:
        sys.path.pop(0)
    path = fig7.main(tmp_path, resolution=48)
    assert path.exists() and path.stat().st_size > 10_000


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("kind", ["edges", "vertex", "disc"])
def test_x0_polygon_agrees_with_classify_translation_test(seed, kind):
    """The geometric X0 (Lemma 3 via second-order obstacles) equals classify's CANONICAL set."""
    rng = np.random.default_rng(100 + seed)
    P = Polygon.from_points(random_convex(rng, int(rng.integers(5, 10))))
    i = int(rng.integers(P.n))
    j = (i + int(rng.integers(2, P.n - 1))) % P.n
    r = 0.07 if kind == "disc" else 0.0
    if kind == "vertex":
        pr = CaptureProblem(P, P.vertices[i], edge_point(P, j, float(rng.uniform(0.2, 0.8))))
    else:
        pr = problem_on_edges(P, i, float(rng.uniform(0.2, 0.8)), j, float(rng.uniform(0.2, 0.8)), r)
    x0 = translation_region(pr)
    xmin, ymin, xmax, ymax = pr.grown.bounds
    D = pr.grown.diameter
    pts = rng.uniform([xmin - D, ymin - D], [xmax + D, ymax + D], (20000, 2))
    canon = classify(pr, pts).code == PointCode.CANONICAL
    if x0.is_empty:
        assert not canon.any()
        return
    band = pr.polygon.offset_error(r)[1] + pr.polygon.length_tol("contact") + 1e-9 * D
    far = shapely.distance(x0.boundary, shapely.points(pts)) > band
    inside = shapely.contains_xy(x0, pts[:, 0], pts[:, 1])
    assert np.array_equal(canon[far], inside[far])


def test_outline_machinery_on_a_known_shape(monkeypatch):
    """Marching squares, saddles, holes and both bisections, with a classifier whose region is known.

    The fake classifier captures the annulus 0.3 < |p| < 0.8 plus a small disc (a second
    component), so the exact area and topology are known.
    """
    import types

    import analytic.region as region_mod

    def fake_classify(problem, points):
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        rr = np.hypot(p[:, 0], p[:, 1])
        cap = ((rr > 0.3) & (rr < 0.8)) | (np.hypot(p[:, 0] - 1.2, p[:, 1] - 1.2) < 0.15)
        m = len(p)
        motion = np.where(cap, int(Motion.BLOCKED), int(Motion.ESCAPE_AC)).astype(np.int8)
        return types.SimpleNamespace(
            points=p, code=np.zeros(m, dtype=np.int8), captured=cap, ccw=motion, cw=motion,
            ccw_angle=np.ones(m), cw_angle=-np.ones(m), translation=np.full(m, -1, dtype=np.int8),
        )

    monkeypatch.setattr(region_mod, "classify", fake_classify)
    monkeypatch.setattr(region_mod, "translation_region", lambda problem: shapely.box(-1.5, -1.5, 1.5, 1.5))
    exact = math.pi * (0.8**2 - 0.3**2) + math.pi * 0.15**2
    for N in (48, 97, 200):
        reg = region_mod.capture_region(None, resolution=N, bounds=(-1.5, -1.5, 1.5, 1.5))  # type: ignore[arg-type]
        geom = reg.polygons()
        assert geom.is_valid and reg.components == 2 and reg.specks == 0
        parts = sorted(getattr(geom, "geoms", [geom]), key=lambda g: g.area)
        assert len(parts[1].interiors) == 1 and len(parts[0].interiors) == 0
        dx = 3.0 / N
        # vertices sit on the true circles (to the bisection tolerance + the chord sagitta between them)
        ext = np.asarray(parts[1].exterior.coords)
        hole = np.asarray(parts[1].interiors[0].coords)
        assert np.abs(np.hypot(*ext.T) - 0.8).max() < 1e-3 * dx + reg.refine_tolerance
        assert np.abs(np.hypot(*hole.T) - 0.3).max() < 1e-3 * dx + reg.refine_tolerance
        # orientation: shells counter-clockwise, holes clockwise
        assert shapely.LinearRing(ext).is_ccw and not shapely.LinearRing(hole).is_ccw
        # area error only from the chords between boundary points: second order in the pixel
        # size (measured ≈ 0.0012 · dx · perimeter at N = 48, 0.0002 at N = 200)
        assert abs(reg.area - exact) < 0.005 * dx * geom.length
        assert abs(reg.raster_area - exact) < 0.1 * dx * geom.length
