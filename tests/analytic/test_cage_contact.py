"""Touching starts (issue 17, item 4): decided, with proofs and paths checked independently.

* placements at the physics floor radius (0.02 D) with every robot moved onto the part's
  boundary are decided (before: undecided on the open L-bracket and S, their searches stopping
  after 36–116 slice evaluations); escape paths pass the dense swept-collision check of
  ``cage_checks`` and end hull-disjoint, capture proofs pass ``check_proof``;
* the exactly checked legs (:mod:`analytic.cage.legs`) never accept a leg the dense check refutes;
* the turning contact-leaving leg (:mod:`analytic.cage.contact`) leaves a start whose
  translations are all blocked;
* ``escape_energy`` of a 64-gon resting on two discs (r = 0.1): bounded with ``lower > 0``,
  bracketing the closed form (before: ``gap`` with ``lower = 0`` after 82 evaluations).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from analytic import CageStatus, EnergyStatus, Polygon, check_proof, escape_energy, verify_cage
from analytic.cage.contact import contact_leaving_leg, scan_twists, separating_twists, start_clearance
from analytic.cage.legs import clearances, leg_free
from analytic.cage.scene import Scene
from cagesim.physics.world import FLOOR_RADIUS_FRACTION
from cagesim.scenario import Scenario
from tests.analytic.cage_checks import hull_escaped, swept_collision_free

REPO = Path(__file__).resolve().parents[2]


def touching(P: Polygon, pts: np.ndarray, r: float) -> np.ndarray:
    """Each point moved onto the boundary of ``P ⊕ disc(r)`` (its disc touches the part)."""
    poly = P.to_shapely()
    ring, grown = poly.exterior, poly.buffer(r, quad_segs=256).exterior
    out = []
    for p in np.asarray(pts, float):
        q = grown.interpolate(grown.project(shapely.Point(*p)))
        x = np.array([q.x, q.y])
        for _ in range(8):
            b = ring.interpolate(ring.project(shapely.Point(*x)))
            w = x - np.array([b.x, b.y])
            x = np.array([b.x, b.y]) + w / np.hypot(*w) * (r + 1e-9 * P.diameter)
        out.append(x)
    return np.array(out)


def scenario_touching(name: str) -> tuple[Polygon, np.ndarray, float]:
    sc = Scenario.load(REPO / "scenarios" / "cage" / f"{name}.toml")
    r = max(float(sc.radius), FLOOR_RADIUS_FRACTION * sc.polygon.diameter)
    return sc.polygon, touching(sc.polygon, sc.robots, r), r


def check_escape(P: Polygon, R: np.ndarray, r: float, path: np.ndarray) -> None:
    ok, why = swept_collision_free(P.vertices, R, r, path, step=5e-4 * P.diameter, slack=P.length_tol("contact"))
    assert ok, why
    assert hull_escaped(P.vertices, R, r, path[-1])
    np.testing.assert_allclose(path[0], [*P.centroid, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    "name,expected",
    [("l_bracket_open", CageStatus.ESCAPES), ("letter_s_open", CageStatus.ESCAPES), ("l_bracket_caged", CageStatus.CAPTURED), ("letter_c_caged", CageStatus.CAPTURED)],
)
def test_touching_placements_are_decided(name: str, expected: CageStatus) -> None:
    P, R, r = scenario_touching(name)
    scene = Scene.build(P, R, r)
    assert abs(start_clearance(scene)) <= 1e-6 * P.diameter  # every robot touches (the least clearance is ~0)
    v = verify_cage(P, R, r, tolerance=0.01, budget=4000)
    assert v.status == expected, (v.status, v.evaluations, v.gap)
    if expected == CageStatus.ESCAPES:
        assert v.path is not None
        check_escape(P, R, r, v.path)
    else:
        assert v.proof is not None and check_proof(P, R, r, v.proof).ok


def test_turning_leg_leaves_a_start_blocked_in_translation() -> None:
    """The S with every robot touching: no straight translation at θ = 0 leaves, a turning leg does."""
    P, R, r = scenario_touching("letter_s_open")
    scene = Scene.build(P, R, r)
    assert len(separating_twists(scene, 2000)) > 0
    leg = contact_leaving_leg(scene, 0.01 * P.diameter)
    assert leg is not None
    end, c = leg
    assert end[2] != 0.0 and c > 0
    assert c == pytest.approx(float(clearances(scene, end[None])[0]))
    check = np.array([scene.start, end])
    ok, why = swept_collision_free(P.vertices, R, r, check, step=1e-4 * P.diameter, slack=P.length_tol("contact"))
    assert ok, why


SQUARE = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
ROBOTS = np.array([[-0.15, 0.5], [1.12, 0.3], [0.5, 1.2]])


@settings(max_examples=25, deadline=None)
@given(
    st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.6, 0.6), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.6, 0.6)
)
def test_leg_free_never_accepts_a_colliding_leg(x0: float, y0: float, t0: float, x1: float, y1: float, t1: float) -> None:
    scene = Scene.build(SQUARE, ROBOTS, 0.05)
    c = scene.start
    a, b = c + np.array([x0, y0, t0]), c + np.array([x1, y1, t1])
    floor = -scene.contact_tol
    if leg_free(scene, a, b, floor):
        ok, why = swept_collision_free(SQUARE.vertices, ROBOTS, 0.05, np.array([a, b]), step=1e-3, slack=SQUARE.length_tol("contact"))
        assert ok, why


def test_leg_free_refuses_a_leg_through_a_robot_and_keeps_a_clearance() -> None:
    scene = Scene.build(SQUARE, ROBOTS, 0.05)
    c = scene.start
    assert not leg_free(scene, c, c + np.array([-0.5, 0.0, 0.0]), -scene.contact_tol)  # into the left robot
    assert leg_free(scene, c, c + np.array([0.0, -0.5, 0.0]), -scene.contact_tol)  # down, nothing there
    # a clearance floor above what the leg has is refused
    g = float(np.min(clearances(scene, np.array([c, c + np.array([0.0, -0.5, 0.0])]))))
    assert not leg_free(scene, c, c + np.array([0.0, -0.5, 0.0]), g + 0.01)


def _leg_free_level_by_level(scene: Scene, a: np.ndarray, b: np.ndarray, floor: float, budget: int) -> bool:
    """The bisection of :func:`leg_free` written out plainly: one :func:`clearances` call per level."""
    from analytic.cage.legs import leg_length
    from analytic.tolerance import RES

    L = leg_length(scene, a, b)
    g0, g1 = clearances(scene, np.stack([a, b]))
    if min(g0, g1) < floor:
        return False
    if L == 0:
        return True
    todo, spent = [(0.0, 1.0, float(g0), float(g1))], 0
    while todo:
        pending = []
        for u0, u1, h0, h1 in todo:
            if 0.5 * (h0 + h1 - L * (u1 - u0)) >= floor:
                continue
            if L * (u1 - u0) < RES.leg_min_piece * scene.D:
                return False
            pending.append((u0, u1, h0, h1))
        if not pending:
            return True
        spent += len(pending)
        if spent > budget:
            return False
        mids = [0.5 * (u0 + u1) for u0, u1, _, _ in pending]
        gm = clearances(scene, a[None, :] + np.array(mids)[:, None] * (b - a)[None, :])
        if np.any(gm < floor):
            return False
        todo = [t for (u0, u1, h0, h1), um, hm in zip(pending, mids, gm.tolist()) for t in ((u0, um, h0, hm), (um, u1, hm, h1))]
    return True


def test_leg_free_decides_as_the_plain_bisection() -> None:
    """Evaluating bisection levels ahead (``RES.leg_lookahead``) changes no decision of :func:`leg_free`:
    random legs near touching robots, clearance floors around the legs' least clearance, small budgets."""
    scene = Scene.build(SQUARE, ROBOTS, 0.05)
    rng = np.random.default_rng(5)
    c = scene.start
    seen = {True: 0, False: 0}
    for _ in range(300):
        a = c + rng.uniform([-0.12, -0.12, -0.4], [0.12, 0.12, 0.4])
        b = a + rng.uniform([-0.4, -0.4, -1.0], [0.4, 0.4, 1.0])
        g = float(np.min(clearances(scene, np.linspace(a, b, 64))))
        floor = float(rng.choice([-scene.contact_tol, 0.5 * g, 0.9 * g, g - 1e-3]))
        budget = int(rng.choice([8, 64, 4096]))
        got = leg_free(scene, a, b, floor, max_evaluations=budget)
        assert got == _leg_free_level_by_level(scene, a, b, floor, budget)
        seen[got] += 1
    assert seen[True] > 20 and seen[False] > 20


def ngon_on_two_discs(R: float = 1.0, r: float = 0.1, a: float = 0.3658, n: int = 64) -> tuple[np.ndarray, np.ndarray, float, float]:
    """A regular n-gon (circumradius R, a vertex at the bottom) resting on two discs at ``(±a, −h)``.

    ``h`` is found so that each disc touches the polygon. Gravity ``(0, −1)``.

    Closed form (bracket). *Lower:* the inscribed disc (radius ``ρ_in = R cos(π/n)``) lies in the
    part at every pose, so the centroid stays outside the discs of radius ``ρ_in + r`` about the
    robots, which overlap (``a < ρ_in + r``); an escape pose (hull disjoint from the segment of
    centres grown by ``r``) needs the centroid at distance ``> ρ_in + r`` from that segment, so
    above ``y = −h + ρ_in + r`` inside the strip ``|x| ≤ a``, and leaving the strip crosses
    ``x = ±a`` outside those discs, above the same height: ``E ≥ −h + ρ_in + r``.
    *Upper:* translate the part straight up. It is convex, so the distance from a robot centre to
    it is convex in the lift, and it starts to grow (each contact normal points down): no
    collision. Once the lift exceeds ``R − h + r`` the whole part lies above ``y = −h + r``, more
    than ``r`` from the segment of centres: hull-disjoint. So ``E ≤ −h + R + r``. The two bounds
    differ by ``R (1 − cos(π/n)) ≈ 0.0012 R``.
    """
    ang = 2 * math.pi * np.arange(n) / n - math.pi / 2
    V = R * np.c_[np.cos(ang), np.sin(ang)]
    P = Polygon.from_points(V)
    lo, hi = 0.0, R + r
    for _ in range(200):
        h = 0.5 * (lo + hi)
        if float(P.signed_distance(np.array([[a, -h]]))[0]) < r:
            lo = h
        else:
            hi = h
    h = hi
    return V, np.array([[-a, -h], [a, -h]]), -h + R * math.cos(math.pi / n) + r, -h + R + r


def test_disc_robots_energy_is_bounded_with_a_positive_lower_bound() -> None:
    V, robots, e_lo, e_hi = ngon_on_two_discs()
    assert 0.0625 < e_lo < 0.0627 < e_hi < 0.0640  # the figures of the issue (exact ≈ 0.0626)
    res = escape_energy(V, robots, 0.1, tolerance=0.01)
    assert res.status == EnergyStatus.BOUNDED, (res.status, res.lower, res.upper, res.evaluations)
    assert res.lower > 0.0
    assert res.lower <= e_hi + 1e-9 and res.upper >= e_lo - 1e-9  # both bracket the true energy
    assert res.upper - res.lower <= 0.01 * res.scale
    assert res.lower >= e_lo - 0.01 * res.scale  # close to the closed form
    assert res.path is not None
    ok, why = swept_collision_free(V, robots, 0.1, np.asarray(res.path), step=2e-3 * 2.0, slack=1e-6 * 2.0)
    assert ok, why


def test_scan_twists_as_the_sample_by_sample_scan() -> None:
    """The vectorised scan of the contact-leaving twists picks what the outward scan, sample by sample, picks:
    stop before the first sample below the floor or once the best reaches the target; ties keep the first."""
    rng = np.random.default_rng(9)
    g = np.round(rng.normal(0.0, 1.0, (400, 8)), 1)  # rounded: many ties
    g[::7, 0] = -5.0  # some twists blocked at once
    floor, target = -0.5, 1.2
    at, best, ok = scan_twists(g, floor, target)
    for w in range(len(g)):
        b, a = -math.inf, -1
        for s in range(g.shape[1]):
            if g[w, s] < floor:
                break
            if g[w, s] > b:
                b, a = float(g[w, s]), s
            if b >= target:
                break
        assert ok[w] == (a >= 0 and b > 0)
        if ok[w]:
            assert (at[w], best[w]) == (a, b)
    assert 0 < int(ok.sum()) < len(g)


def test_contact_leaving_leg_as_with_every_sample_evaluated() -> None:
    """Sampling only the twists whose scan goes on gives the leg that evaluating every sample gives,
    on touching placements of three shipped outlines at the physics floor radius."""
    from analytic.cage.contact import twists
    from analytic.tolerance import RES

    def reference(scene: Scene, target: float):
        start = scene.start
        T = np.vstack([separating_twists(scene, RES.contact_samples)[: RES.contact_best], twists(scene.rho)])
        reach = np.asarray(RES.contact_reach, dtype=float) * scene.D
        poses = start[None, None, :] + reach[None, :, None] * T[:, None, :]
        g = clearances(scene, poses.reshape(-1, 3)).reshape(len(T), len(reach))
        at, best, ok = scan_twists(g, -scene.contact_tol, target)
        cands = sorted((-min(b, target), float(reach[a]), w, a) for w, (a, b, y) in enumerate(zip(at.tolist(), best.tolist(), ok.tolist())) if y)
        g0 = float(clearances(scene, start[None])[0])
        for _, _, w, a in cands[: RES.contact_tries]:
            if leg_free(scene, start, poses[w, a], -scene.contact_tol, ends=(g0, float(g[w, a]))):
                return poses[w, a], float(g[w, a])
        return None

    found = 0
    for name in ("l_bracket_open", "letter_s_open", "tee_caged"):
        sc = Scenario.load(REPO / "scenarios" / "cage" / f"{name}.toml")
        P = sc.polygon
        r = FLOOR_RADIUS_FRACTION * P.diameter
        scene = Scene.build(P, touching(P, np.asarray(sc.robots, float), r), r)
        got, want = contact_leaving_leg(scene, 0.01 * P.diameter), reference(scene, 0.01 * P.diameter)
        assert (got is None) == (want is None)
        if got is not None:
            found += 1
            np.testing.assert_array_equal(got[0], want[0])
            assert got[1] == want[1]
    assert found >= 1


def test_a_passage_narrower_than_the_tolerance_is_refined_until_decided() -> None:
    """``l_bracket_caged`` with robot 3 moved 1 % D (issue 17: 2 of 16 such moves undecided): its
    leak passes below the tolerance, so the loop at ``tolerance = 0.01`` runs out of slices to
    split and stops undecided after a few hundred evaluations, the budget far from spent.
    ``verify_cage`` refines on below the tolerance (``deepen``) and proves the capture; the
    plain loop (``deepen=False``, what raster tiles run) stays as it was."""
    from analytic.cage.verify import verify_scene

    sc = Scenario.load(REPO / "scenarios" / "cage" / "l_bracket_caged.toml")
    P = sc.polygon
    R = np.asarray(sc.robots, dtype=float).copy()
    k = len(R)
    a = 2 * math.pi * (3 + 0.5 * 3 / k) / 4
    R[3] += 0.01 * P.diameter * np.array([math.cos(a), math.sin(a)])
    plain = verify_scene(Scene.build(P, R, sc.radius), 0.01, 4000)
    assert plain.status == CageStatus.UNDECIDED and plain.evaluations < 1000 and plain.gap <= 0.01 * P.diameter
    v = verify_cage(P, R, sc.radius, tolerance=0.01, budget=4000)
    assert v.status == CageStatus.CAPTURED and v.evaluations <= 4000
    assert v.proof is not None and check_proof(P, R, sc.radius, v.proof).ok
    # the budget still bounds it (checked between refinement rounds): too small a one leaves it undecided
    short = verify_cage(P, R, sc.radius, tolerance=0.01, budget=600)
    assert short.status == CageStatus.UNDECIDED and 600 <= short.evaluations < v.evaluations


def test_deepen_changes_nothing_where_the_plain_loop_decides() -> None:
    """The extra refinement runs only where the loop would stop undecided: on other 1 % D moves of
    ``l_bracket_caged`` (decided by the plain loop) ``verify_cage`` gives the same verdict after the
    same partition and the same number of evaluations."""
    from analytic.cage.verify import verify_scene

    sc = Scenario.load(REPO / "scenarios" / "cage" / "l_bracket_caged.toml")
    P = sc.polygon
    R0 = np.asarray(sc.robots, dtype=float)
    k = len(R0)
    for i, j in [(0, 0), (1, 2), (2, 3), (3, 2)]:
        a = 2 * math.pi * (j + 0.5 * i / k) / 4
        R = R0.copy()
        R[i] += 0.01 * P.diameter * np.array([math.cos(a), math.sin(a)])
        plain = verify_scene(Scene.build(P, R, sc.radius), 0.01, 4000)
        assert plain.decided
        v = verify_cage(P, R, sc.radius, tolerance=0.01, budget=4000)
        assert (v.status, v.slices, v.evaluations) == (plain.status, plain.slices, plain.evaluations)
