"""escape_clearance: certified bounds on the widest escape, against closed forms and independent checks.

Closed form used below (derived in the test docstrings): a centrally symmetric convex part whose
centre must cross the segment between two robot centres ``c`` apart. At that moment the chord of
the part along the segment's line through its centre has length ``2 ρ(φ) ≥ 2 ρ_min`` (``ρ_min``:
the least distance from the centre to the boundary), and with every robot grown by ``ε`` the
robots must stay outside it, so ``2 (ρ_min + ε + r) ≤ c``. Translating through with the
``ρ_min`` direction along the segment attains it. Hence, when the start and the rest of the way
are wider, ``ε* = c / 2 − ρ_min − r``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import (
    ClearanceStatus,
    GeometryError,
    Polygon,
    check_proof,
    escape_clearance,
    path_clearance,
)
from analytic.cage.clearance import grown_obstacles
from tests.analytic.cage_checks import hull_escaped, swept_collision_free
from tests.common import random_star

SQUARE = Polygon.from_points([(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)])


def ring(k: int, Rc: float, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * math.pi * np.arange(k) / k
    return np.c_[Rc * np.cos(a), Rc * np.sin(a)]


def assert_certified(e, polygon: Polygon, robots, radius: float, obstacles=()) -> None:
    """The bounds' certificates, re-checked independently of escape_clearance."""
    V = np.asarray(polygon.vertices)
    D = polygon.diameter
    if e.proof is not None:
        assert e.upper_by in ("proof", "caged")
        assert check_proof(polygon, robots, e.proof_radius, e.proof, obstacles=e.proof_obstacles)
        if e.upper_by == "proof":
            assert e.proof_radius == pytest.approx(radius + e.upper, abs=1e-12)
            # the proof's obstacles lie inside the exact upper-buffers of the obstacles
            exact = shapely.union_all([shapely.Polygon(o).buffer(e.upper, quad_segs=256) for o in obstacles]) if obstacles else None
            for o in e.proof_obstacles:
                if exact is not None:
                    # 1e-5 D: the fine reference is itself inscribed (its chords' sagitta < 4e-6 D here)
                    assert exact.buffer(1e-5 * D).covers(shapely.Polygon(o))
    if e.upper_by == "start":
        assert e.upper == pytest.approx(e.start_clearance)
    if e.path is not None:
        assert math.isfinite(e.lower) and e.lower >= 0
        np.testing.assert_allclose(e.path[0], [*polygon.centroid, 0.0], atol=1e-12)
        # dense independent check: every sampled pose keeps each grown robot clear (step 1e-3 D)
        ok, why = swept_collision_free(V, robots, radius + e.lower, e.path, obstacles=[], step=1e-3 * D, slack=0.0)
        assert ok, why
        for o in obstacles:
            far = min(float(shapely.distance(shapely.Polygon(polygon.placed(q)), shapely.Polygon(o))) for q in e.path)
            assert far >= e.lower - 1e-3 * D  # sampled at the poses (the Lipschitz part is checked for robots above)
        assert hull_escaped(V, robots, radius + e.lower, e.path[-1], obstacles=obstacles)


def test_square_in_a_ring_of_four_discs_matches_the_closed_form() -> None:
    """Square of side 1 at the origin; disc robots (r = 0.05) at 45°, 135°, … on a circle of radius 1.

    The gaps are the vertical/horizontal segments between neighbours, c = √2; ρ_min = 1/2 (the
    flat sides), so ε* = √2/2 − 1/2 − 0.05 ≈ 0.1571. The start is wider: its clearance is
    1 − √2/2 − 0.05 ≈ 0.2429 (the robots face the corners).
    """
    R, r = ring(4, 1.0, math.pi / 4), 0.05
    exact = math.sqrt(2) / 2 - 0.5 - r
    e = escape_clearance(SQUARE, R, r, tolerance=0.01, check=True)
    assert e.status == ClearanceStatus.ESCAPES
    assert e.lower <= exact <= e.upper
    assert e.gap <= 0.01 * SQUARE.diameter
    assert e.upper_by == "proof"
    assert e.start_clearance == pytest.approx(1 - math.sqrt(2) / 2 - r)
    assert e.blocker.startswith("robot")
    assert_certified(e, SQUARE, R, r)


def test_widest_path_search_closes_the_square_ring_in_one_capture_run() -> None:
    """The widened escape path is within the target of ε* (closed form above), so the search needs
    one capture-only run (the bisection took several verifier runs); a certified straight escape
    makes the placement's own verifier run unneeded (it ran before: two runs)."""
    R, r = ring(4, 1.0, math.pi / 4), 0.05
    exact = math.sqrt(2) / 2 - 0.5 - r
    e = escape_clearance(SQUARE, R, r, tolerance=0.01)
    assert e.status == ClearanceStatus.ESCAPES
    assert e.runs == 1
    assert exact - 0.01 * SQUARE.diameter <= e.lower <= exact <= e.upper
    assert check_proof(SQUARE, R, e.proof_radius, e.proof, obstacles=e.proof_obstacles)


def test_widen_path_raises_a_straight_ray_to_the_closed_form_and_keeps_its_ends() -> None:
    """A straight translation of the square at θ = 0 straight into a robot (colliding: the robots' signed
    distance pushes it out) widens to a path through a gap of clearance close to ε* = √2/2 − 1/2 − r, certified."""
    from analytic.cage.clearance import _Clearances, _path_certificate, widen_path

    R, r = ring(4, 1.0, math.pi / 4), 0.05
    exact = math.sqrt(2) / 2 - 0.5 - r
    D = SQUARE.diameter
    C = _Clearances(SQUARE, R, r, ())
    a = math.pi / 4 + 0.05  # nearly at robot 0
    ray = np.array([[0.0, 0.0, 0.0], [4 * math.cos(a), 4 * math.sin(a), 0.0]])
    raw = _path_certificate(C, ray, 1e-4 * D, D)
    W = widen_path(C, ray, D, 0.01 * D)
    np.testing.assert_allclose(W[0], ray[0])
    np.testing.assert_allclose(W[-1], ray[-1])
    pc = _path_certificate(C, W, 1e-4 * D, D)
    assert raw.value < 0 < pc.value
    assert pc.escaped
    assert exact - 0.005 * D <= pc.value <= exact + 1e-9
    ok, why = swept_collision_free(np.asarray(SQUARE.vertices), R, r + pc.value, pc.poses, obstacles=[], step=1e-3 * D, slack=0.0)
    assert ok, why


def test_prove_capture_gives_proofs_check_proof_accepts_and_declines_an_escape() -> None:
    """The capture-only prover: a caged ring is proved (re-checked), an open one is not (None)."""
    from analytic.cage.capture_only import prove_capture
    from analytic.cage.scene import Scene

    R = [(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)]
    sq = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    proof, n, th = prove_capture(Scene.build(sq, R, 0.0), 0.005 * sq.diameter, 2000)
    assert proof is not None and n > 0 and th[0] == 0.0
    assert check_proof(sq, R, 0.0, proof)
    open_, _, _ = prove_capture(Scene.build(sq, R[:3], 0.0), 0.005 * sq.diameter, 2000)
    assert open_ is None


def test_dyadic_thetas_have_exact_equal_widths_and_respect_the_gap() -> None:
    """The capture-only prover's first partition: 0 to 2π, strictly increasing, at most two
    distinct half-widths bit for bit (so the turned shapes are cached once per level, halvings
    included), every slice's gap within the bound, and the coarsest such dyadic level."""
    from analytic.cage.capture_only import dyadic_thetas
    from analytic.cage.scene import Scene

    sc = Scene.build(SQUARE, ring(4, 0.9), 0.05)
    D = SQUARE.diameter
    for g in (1.0, 0.01 * D, 0.004 * D, 0.001 * D):
        th = dyadic_thetas(sc, g)
        d = np.diff(th)
        assert th[0] == 0.0 and th[-1] == 2 * math.pi and np.all(d > 0)
        assert len(set((0.5 * d).tolist())) <= 2
        assert np.all(2 * sc.part.delta(0.5 * d) <= g) or len(th) <= 14
        halves = set((0.5 * np.diff([0.5 * (a + b) for a, b in zip(th[:-1], th[1:])])).tolist())
        h = float(np.max(d))
        assert 2 * sc.part.delta(h) > g or len(th) <= 14  # one level coarser would break the bound
        assert len(halves) <= 4  # midpoints of a dyadic grid stay exact


def _star(n: int, seed: int) -> Polygon:
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + rng.uniform(0.2, 0.8, n)) * (2 * math.pi / n)
    rr = 1.0 - 0.35 * (0.5 + 0.5 * np.sin(5 * t + rng.uniform(0, 0.3, n)))
    return Polygon.from_points(np.c_[rr * np.cos(t), rr * np.sin(t)])


@pytest.mark.parametrize(("seed", "k", "gap"), [(0, 3, 0.12), (1, 4, 0.25), (2, 3, 0.2)])
def test_every_returned_proof_passes_check_proof_on_star_placements(seed: int, k: int, gap: float) -> None:
    """Non-convex 24-vertex stars in rings of 3–4 point robots (as the benchmark's): each result's
    capture proof is re-checked by check_proof at radius + upper, the path independently, and the
    gap reaches the tolerance (1 % D here, to keep the re-check short)."""
    P = _star(24, seed)
    c = np.asarray(P.centroid)
    phase = 0.3 * seed
    R = np.array([c + (1.0 + gap * P.diameter) * np.array([math.cos(a), math.sin(a)]) for a in phase + 2 * math.pi * np.arange(k) / k])
    e = escape_clearance(P, R, 0.0, tolerance=0.01)  # coarser than the default: a quicker re-check
    assert e.status == ClearanceStatus.ESCAPES
    assert e.upper - e.lower <= 0.01 * P.diameter
    assert e.upper_by == "proof" and e.proof is not None
    assert_certified(e, P, R, 0.0)  # check_proof at radius + upper, and the path


def test_regular_64gon_in_a_ring_of_three_points_minds_the_polygonisation() -> None:
    """Regular 64-gon of circumradius 1 (vertex at angle 0), point robots on a circle of radius 1.35.

    ρ_min is the inradius cos(π/64) (the part turns freely in the ring, so the flat direction can
    always face the gap), c = 2 · 1.35 · sin(π/3): ε* = 1.35 sin(π/3) − cos(π/64).
    """
    P = Polygon.regular(64, 1.0)
    R = ring(3, 1.35, math.pi / 3)
    exact = 1.35 * math.sin(math.pi / 3) - math.cos(math.pi / 64)
    e = escape_clearance(P, R, 0.0, tolerance=0.02)
    assert e.status == ClearanceStatus.ESCAPES
    assert e.lower <= exact <= e.upper
    assert e.gap <= 0.02 * P.diameter
    assert_certified(e, P, R, 0.0)


def test_the_start_is_the_bottleneck_between_two_robots() -> None:
    """Two disc robots on either side of a 64-gon: moving away widens every distance, so ε* = d₀ (upper by the start)."""
    P = Polygon.regular(64, 1.0)
    R, r = np.array([(-1.3, 0.0), (1.3, 0.0)]), 0.1
    d0 = 1.3 - 1.0 - r  # the robots face vertices
    e = escape_clearance(P, R, r, tolerance=0.01)
    assert e.status == ClearanceStatus.ESCAPES
    assert e.upper_by == "start" and e.upper == pytest.approx(d0)
    assert d0 - 0.01 * P.diameter <= e.lower <= d0
    assert_certified(e, P, R, r)


@pytest.mark.slow
def test_a_slot_in_a_wall_obstacle() -> None:
    """Square of side 1 in a C-shaped wall (a box of thickness 0.2) whose top has a slot of width 1.4.

    The centre must cross the slot's mouth, 1.4 wide: ε* = (1.4 − 1) / 2 = 0.2. The start is 0.5
    from the wall; one point robot far below (clearance large).
    """
    wall = [(-1.2, -1.2), (1.2, -1.2), (1.2, 1.2), (0.7, 1.2), (0.7, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0), (-0.7, 1.0), (-0.7, 1.2), (-1.2, 1.2)]
    R = [(0.0, -3.0)]
    e = escape_clearance(SQUARE, R, 0.0, obstacles=[wall], tolerance=0.08)
    assert e.status == ClearanceStatus.ESCAPES
    assert e.lower <= 0.2 <= e.upper
    assert e.gap <= 0.08 * SQUARE.diameter
    assert e.blocker.startswith("obstacle")
    assert_certified(e, SQUARE, R, 0.0, [wall])


def test_grown_obstacles_lie_inside_the_exact_buffer() -> None:
    """Inscribed polygonisation within the error; a buffer that closes a notch falls back on edge capsules."""
    # a bottle-shaped cavity (1 x 0.6) behind a mouth 0.2 wide: a buffer of 0.15 closes the mouth, not the cavity
    comb = [(0, 0), (3, 0), (3, 1), (2.1, 1), (2.1, 0.8), (2.5, 0.8), (2.5, 0.2), (1.5, 0.2), (1.5, 0.8), (1.9, 0.8), (1.9, 1), (0, 1)]
    for amount, holes in ((0.05, False), (0.15, True)):
        exact = shapely.Polygon(comb).buffer(amount, quad_segs=512)
        assert bool(shapely.Polygon(comb).buffer(amount, quad_segs=4).interiors) is holes
        pieces = grown_obstacles([comb], amount, 1e-3)
        assert (len(pieces) > 1) is holes
        union = shapely.union_all([shapely.Polygon(p) for p in pieces])
        assert exact.buffer(2e-6).covers(union)  # 2e-6: the fine reference is itself inscribed (sagitta < 1e-6)
        assert union.buffer(1e-3 + 1e-9).covers(exact)  # within the error of the exact buffer
        for p in pieces:
            Polygon.from_points(p)  # each a simple polygon
    assert grown_obstacles([comb], 0.0, 1e-3)[0].shape == (12, 2)


def test_caged_placement_is_caged_with_a_proof() -> None:
    R = [(-0.6, 0.0), (0.6, 0.0), (0.0, -0.6), (0.0, 0.6)]
    e = escape_clearance(SQUARE, R)
    assert e.status == ClearanceStatus.CAGED
    assert e.lower == e.upper == -math.inf and e.value == -math.inf
    assert e.path is None and e.upper_by == "caged"
    assert_certified(e, SQUARE, R, 0.0)


def test_gap_exactly_closed_is_zero_within_tolerance() -> None:
    """The same ring as the first test with r = √2/2 − 1/2: ε* = 0 (only a squeeze through contact)."""
    R, r = ring(4, 1.0, math.pi / 4), math.sqrt(2) / 2 - 0.5
    e = escape_clearance(SQUARE, R, r, tolerance=0.01)
    assert e.status in (ClearanceStatus.NARROW, ClearanceStatus.ESCAPES, ClearanceStatus.CAGED)
    if e.status != ClearanceStatus.CAGED:
        assert e.upper <= 0.01 * SQUARE.diameter
        assert e.value <= e.upper
    assert_certified(e, SQUARE, R, r)


def test_too_few_runs_is_honest() -> None:
    """With one verifier run only (and a small budget), whatever is reported is still proved, and the
    status says whether the gap is open (a certified straight escape needs no verdict run: the one
    run may be the capture probe, which can close the gap)."""
    R, r = ring(4, 1.0, math.pi / 4), 0.05
    exact = math.sqrt(2) / 2 - 0.5 - r
    e = escape_clearance(SQUARE, R, r, tolerance=0.002, runs=1, budget=200)
    assert e.runs <= 1
    assert e.status in (ClearanceStatus.UNDECIDED, ClearanceStatus.ESCAPES)
    assert (e.gap <= 0.002 * SQUARE.diameter) == (e.status == ClearanceStatus.ESCAPES)
    assert e.lower <= exact <= e.upper
    assert_certified(e, SQUARE, R, r)


@settings(max_examples=3, deadline=None)
@given(
    angle=st.floats(0, 2 * math.pi),
    shift=st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
    scale=st.floats(0.01, 100),
)
def test_rigid_motions_and_scale(angle: float, shift: tuple[float, float], scale: float) -> None:
    """The square in the ring, moved and scaled: the bounds still hold the (moved, scaled) closed form."""
    c, s = math.cos(angle), math.sin(angle)
    Rm = np.array([[c, -s], [s, c]])
    t = np.array(shift)
    P = Polygon.from_points(scale * np.asarray(SQUARE.vertices) @ Rm.T + t)
    R = scale * ring(4, 1.0, math.pi / 4) @ Rm.T + t
    r = 0.05 * scale
    exact = scale * (math.sqrt(2) / 2 - 0.5 - 0.05)
    e = escape_clearance(P, R, r, tolerance=0.02)
    assert e.status == ClearanceStatus.ESCAPES
    assert e.lower <= exact * (1 + 1e-9) and exact <= e.upper * (1 + 1e-9)
    assert e.gap <= 0.02 * P.diameter * (1 + 1e-9)


def test_path_clearance_of_a_known_translation() -> None:
    """Square sliding right past a point robot 0.3 above its top edge: the clearance is 0.3 (edge facing it)."""
    path = np.array([[-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    P = Polygon.from_points(np.asarray(SQUARE.vertices) + [-2.0, 0.0])
    pc = path_clearance(P, [(0.0, 0.8)], 0.0, path, tail=False)
    assert 0.3 - 1e-3 <= pc.value <= 0.3
    assert pc.sampled == pytest.approx(0.3)
    assert pc.blocker == "robot 0"
    # a robot in the way: the bound is negative (overlap cannot be excluded)
    hit = path_clearance(P, [(0.0, 0.2)], 0.0, path, tail=False)
    assert hit.value < 0
    # turning in place next to a robot: the corner comes within √2/2 of the centre
    turn = np.array([[-2.0, 0.0, 0.0], [-2.0, 0.0, math.pi / 2]])
    pt = path_clearance(P, [(-2.0, 0.9)], 0.0, turn, tail=False)
    assert 0.9 - math.sqrt(2) / 2 - 1e-3 <= pt.value <= 0.9 - math.sqrt(2) / 2 + 1e-9


def test_bad_input() -> None:
    R = ring(4, 1.0, math.pi / 4)
    with pytest.raises(GeometryError, match="tolerance"):
        escape_clearance(SQUARE, R, tolerance=2.0)
    with pytest.raises(GeometryError, match="runs"):
        escape_clearance(SQUARE, R, runs=0)
    with pytest.raises(GeometryError):
        escape_clearance(SQUARE, [(0.0, 0.0)])  # robot inside the part
    with pytest.raises(GeometryError, match="path"):
        path_clearance(SQUARE, R, 0.0, [[0.0, 0.0]])


# ------------------------------------------------------------------------------ straight-translation shortcut
def _random_star(rng: np.random.Generator, n: int) -> Polygon:
    # random_star's jittered angles stay strictly increasing inside [0, 2π); sorted uniform angles
    # nudged apart could pass 2π and wrap (seed 391 drew a self-intersecting "star").
    return Polygon.from_points(random_star(rng, n, depth=0.5))


def _full_search(monkeypatch: pytest.MonkeyPatch, *args, **kwargs):
    """escape_clearance without the straight-translation screen (the search as it was before it)."""
    import analytic.cage.clearance as cl

    with monkeypatch.context() as m:
        m.setattr(cl, "straight_escapes", lambda C, D: [])
        return escape_clearance(*args, **kwargs)


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 10_000))
def test_hull_separated_start_has_clearance_exactly_d0_as_the_full_search_bounds(seed: int) -> None:
    """Robots all on one side of a random star (the hulls of the part and of the robot centres
    disjoint): translating along the separating direction never brings a part point closer to a
    centre, so ε* = d₀. The shortcut returns lower = d₀ (less the float guard) = upper with no
    verifier run, and the full search (without the shortcut) brackets the same value."""
    rng = np.random.default_rng(seed)
    P = _random_star(rng, int(rng.integers(8, 30)))
    k = int(rng.integers(1, 5))
    a = rng.uniform(0, 2 * math.pi)
    u = np.array([math.cos(a), math.sin(a)])
    side = np.array([-u[1], u[0]])
    c = np.asarray(P.centroid)
    R = c + (1.2 + rng.uniform(0.0, 0.6, k))[:, None] * u[None, :] + rng.uniform(-0.4, 0.4, k)[:, None] * side[None, :]
    r = float(rng.uniform(0.0, 0.05))
    hull_gap = shapely.distance(shapely.MultiPoint(P.vertices).convex_hull, shapely.MultiPoint(R).convex_hull)
    d0 = float(np.min(shapely.distance(P.to_shapely(), shapely.points(R)))) - r
    if hull_gap <= 0 or d0 <= 0.01 * P.diameter:
        return  # not a hull-separated start wider than the target (rare with these draws)
    e = escape_clearance(P, R, r, tolerance=0.01)
    assert e.status == ClearanceStatus.ESCAPES and e.runs == 0 and e.upper_by == "start"
    assert e.upper == pytest.approx(d0, abs=1e-12)
    assert d0 - 1e-8 * P.diameter <= e.lower <= d0
    assert_certified(e, P, R, r)
    full = _full_search(pytest.MonkeyPatch(), P, R, r, tolerance=0.01)
    assert full.status == ClearanceStatus.ESCAPES
    assert full.lower <= e.upper + 1e-12 and e.lower <= full.upper + 1e-12  # both certified: the intervals meet
    assert full.upper == pytest.approx(d0, abs=1e-12)


def test_straight_escape_shortcut_agrees_with_the_full_search_on_random_placements(monkeypatch: pytest.MonkeyPatch) -> None:
    """Random stars and 3–4 disc robots around them: whenever the shortcut closes the bounds (no
    verifier run), the full search's certified interval overlaps it, the verdict (computed on
    first access) says escapes, and the result pickles before that access."""
    import pickle

    rng = np.random.default_rng(5)
    closed = 0
    for _ in range(12):
        P = _random_star(rng, 16)
        c = np.asarray(P.centroid)
        k = int(rng.integers(3, 5))
        a = rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.arange(k) / k + rng.uniform(-0.4, 0.4, k)
        R = c + rng.uniform(1.1, 1.6, k)[:, None] * np.c_[np.cos(a), np.sin(a)]
        e = escape_clearance(P, R, 0.02, tolerance=0.01)
        if e.runs:
            continue
        closed += 1
        assert e.status == ClearanceStatus.ESCAPES and e.gap <= 0.01 * P.diameter
        assert_certified(e, P, R, 0.02)
        again = pickle.loads(pickle.dumps(e))
        assert again.verdict.status.value == "escapes" and e.verdict.status.value == "escapes"
        full = _full_search(monkeypatch, P, R, 0.02, tolerance=0.01)
        assert full.lower <= e.upper + 1e-12 and e.lower <= full.upper + 1e-12
    assert closed >= 3  # the shortcut is exercised


def test_part_given_shares_caches_and_gives_the_same_result() -> None:
    """escape_clearance on a Part (as the dataset builder passes) equals the call on its polygon."""
    from analytic.cage import Part

    P = _star(24, 1)
    c = np.asarray(P.centroid)
    R = np.array([c + (1.0 + 0.1 * P.diameter) * np.array([math.cos(a), math.sin(a)]) for a in 2 * math.pi * np.arange(4) / 4])
    part = Part(P, 0.0)
    a = escape_clearance(part, R, 0.0, tolerance=0.01)
    b = escape_clearance(P, R, 0.0, tolerance=0.01)
    assert (a.status, a.lower, a.upper, a.upper_by, a.runs) == (b.status, b.lower, b.upper, b.upper_by, b.runs)
    assert part.cached > 0
    with pytest.raises(GeometryError, match="radius"):
        escape_clearance(part, R, 0.1)


def test_resample_inserts_the_same_poses_as_a_loop() -> None:
    """The vectorised resampling of widen_path equals the straightforward per-segment loop bit for bit."""
    from analytic.cage.clearance import _resample

    class _C:
        rho = 0.7

    rng = np.random.default_rng(3)
    for _ in range(50):
        poses = rng.normal(size=(int(rng.integers(1, 20)), 3))
        d = np.diff(poses, axis=0)
        L = np.hypot(d[:, 0], d[:, 1]) + 0.7 * np.abs(d[:, 2])
        out = [poses[:1]]
        for a, dd, n in zip(poses[:-1], d, np.maximum(1, np.ceil(L / 0.05)).astype(int)):
            out.append(a + dd * (np.arange(1, n + 1)[:, None] / n))
        np.testing.assert_array_equal(_resample(_C(), poses, 0.05), np.vstack(out))


def test_colliding_translation_is_never_certified() -> None:
    """A straight translation straight through a point robot measures distance 0 (unsigned distances
    cannot tell crossing from touching): it must not count as an escape of clearance 0. The square
    held by four point robots 0.1 from its sides is caged, although the +x translation's robot
    chord ``distance`` is 0 (an earlier version of the pre-verdict screens reported ``escapes``)."""
    from analytic.cage.clearance import _Clearances, straight_escapes

    R = np.array([(-0.6, 0.0), (0.6, 0.0), (0.0, -0.6), (0.0, 0.6)])
    C = _Clearances(SQUARE, R, 0.0, ())
    best = straight_escapes(C, SQUARE.diameter)[0]
    assert best[0] <= 0.0  # every translation hits a robot
    e = escape_clearance(SQUARE, R, tolerance=0.01)
    assert e.status == ClearanceStatus.CAGED and e.path is None


@pytest.mark.parametrize("seed", [1, 2])
def test_screen_paths_are_collision_free_and_scored_exactly(seed: int) -> None:
    """The two-leg and turn-then-translate screens: every candidate scoring above 0 is collision-free
    (dense signed sampling) and its certified path clearance is close to its score (the
    translations' scores are exact; a turn's is its arc chords')."""
    from analytic.cage.clearance import _Clearances, bent_escapes, turned_escapes

    P = _star(40, seed)
    rng = np.random.default_rng(seed)
    c = np.asarray(P.centroid)
    a = rng.uniform(0, 2 * math.pi) + 2 * math.pi * np.arange(3) / 3
    R = c + (0.55 + 0.1 * rng.uniform(size=3))[:, None] * P.diameter * np.c_[np.cos(a), np.sin(a)]
    r = 0.02 * P.diameter
    C = _Clearances(P, R, r, ())
    D = P.diameter
    bends = bent_escapes(C, D, 0.0)
    cands = bends + turned_escapes(C, D, 0.0, [Q[1] for _, Q in bends])
    assert cands, "the screens found nothing to check"
    for score, Q in cands:
        assert score > 0
        ok, why = swept_collision_free(P.vertices, R, r, Q, step=1e-3 * D, slack=1e-9)
        assert ok, why
        pc = path_clearance(P, R, r, Q)
        assert pc.escaped
        assert pc.value <= score + 1e-9 * D
        assert pc.value >= score - 0.02 * D


def test_a_given_verdict_is_shared_and_a_function_called_only_when_needed() -> None:
    """``verdict=``: a caged placement takes the caller's capture proof with no run of its own; a
    function is called only when the search needs a verdict (not when a straight escape is
    certified first); the bounds equal those of the search's own run."""
    from analytic import verify_cage

    caged = [(-0.6, 0.0), (0.6, 0.0), (0.0, -0.6), (0.0, 0.6)]
    v = verify_cage(SQUARE, caged, 0.0, tolerance=0.01)
    assert v.status.value == "captured"
    calls = []

    def give() -> object:
        calls.append(1)
        return v

    e = escape_clearance(SQUARE, caged, tolerance=0.01, verdict=give)
    assert calls == [1] and e.status == ClearanceStatus.CAGED and e.runs == 0 and e.proof is v.proof
    assert check_proof(SQUARE, caged, 0.0, e.proof)
    own = escape_clearance(SQUARE, caged, tolerance=0.01)
    assert own.status == ClearanceStatus.CAGED and own.runs == 1
    # a straight escape is certified first: the function is never called (the one run is the capture probe)
    far = ring(4, 1.5, math.pi / 4)
    calls.clear()
    e = escape_clearance(SQUARE, far, 0.05, tolerance=0.01, verdict=give)
    assert calls == [] and e.runs <= 1 and e.status == ClearanceStatus.ESCAPES
    with pytest.raises(GeometryError, match="verdict"):
        escape_clearance(SQUARE, caged, tolerance=0.01, verdict=lambda: "caged")
