"""Shaking trials: the outcomes the theory forces, penetration, invalid settings, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import Polygon
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.trial import Outcome, TrialResult, run_trial
from cagesim.physics.world import build_world
from tests.common import L_SHAPE, TRIANGLE

R = 0.1


def midpoint_robots(P: Polygon, r: float) -> np.ndarray:
    """Discs touching the midpoint of every edge."""
    V = P.vertices
    return (V + np.roll(V, -1, axis=0)) / 2 + r * P.outward_normals


def test_triangle_with_midpoint_robots_is_immobile() -> None:
    # The edge normals at the midpoints meet at the centroid: first-order free rotation,
    # second-order immobile (van der Stappen et al.) — the part must not move.
    P = Polygon.from_points(TRIANGLE)
    w = build_world(P, midpoint_robots(P, R), R)
    for seed in range(3):
        res = run_trial(w, RandomWrenchShaker(), seed, 3.0)
        assert res.outcome is Outcome.IMMOBILE, res
        assert res.max_point_displacement <= w.settings.immobile_bound
        assert res.max_penetration <= w.settings.penetration_bound


def test_two_sided_robots_escape_quickly() -> None:
    P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    w = build_world(P, [(-R, 0.5), (1 + R, 0.5)], R)
    for seed in range(5):
        res = run_trial(w, RandomWrenchShaker(), seed, 10.0)
        assert res.outcome is Outcome.ESCAPED, res
        assert res.escape_time is not None and res.escape_time < 5.0
        # at the escape, the square's hull is clear of the robot discs' hull
        assert w.escaped()


def test_64gon_among_six_robots_never_escapes() -> None:
    P = Polygon.regular(64, 1.0)
    ang = np.arange(6) * 2 * math.pi / 6
    robots = (1.0 + R + 0.3) * np.c_[np.cos(ang), np.sin(ang)]
    gaps = np.linalg.norm(robots - np.roll(robots, 1, axis=0), axis=1) - 2 * R
    assert gaps.max() < P.diameter  # no gap lets it through
    w = build_world(P, robots, R)
    for seed in range(2):
        res = run_trial(w, RandomWrenchShaker(), seed, 6.0)
        assert res.outcome is Outcome.CAGED, res  # it moves (the ring is loose) but stays
        assert res.max_displacement > 0.1
        assert res.max_penetration <= w.settings.penetration_bound


def test_penetration_within_bound_and_measured() -> None:
    P = Polygon.from_points(TRIANGLE)
    robots = midpoint_robots(P, R)[:2]  # touches two edges, shaken against them then free
    w = build_world(P, robots, R)
    res = run_trial(w, RandomWrenchShaker(force_scale=8.0), 1, 4.0)
    assert res.outcome is not Outcome.INVALID
    assert 0.0 <= res.max_penetration <= w.settings.penetration_bound


@pytest.mark.parametrize("factor", [200.0, 5000.0])
def test_huge_time_step_is_invalid_not_escape(factor: float) -> None:
    P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = [(-R, 0.5), (1 + R, 0.5), (0.5, -R), (0.5, 1 + R)]  # immobilised square
    w = build_world(P, robots, R)
    good = run_trial(w, RandomWrenchShaker(), 0, 1.0)
    assert good.outcome is Outcome.IMMOBILE
    bad_settings = w.settings.with_(dt=w.settings.dt * factor)
    bad = build_world(P, robots, R, bad_settings)
    res = run_trial(bad, RandomWrenchShaker(force_scale=20.0), 0, 200 * bad_settings.dt)
    assert res.outcome is Outcome.INVALID, res
    assert res.invalid_reason


def test_determinism_bit_identical() -> None:
    P = Polygon.from_points(L_SHAPE)
    robots = [(-R, 1.0), (2 + R, 0.5), (1.0, 2 + R)]
    w = build_world(P, robots, R)
    a = run_trial(w, RandomWrenchShaker(), 42, 2.0)
    run_trial(w, RandomWrenchShaker(), 7, 1.0)  # another trial in between must not matter
    w2 = build_world(P, robots, R)
    b = run_trial(w2, RandomWrenchShaker(), 42, 2.0)
    assert a == b
    assert a.to_dict(wall_time=False) == b.to_dict(wall_time=False)
    assert math.copysign(1, a.theta_min) == math.copysign(1, b.theta_min)
    c = run_trial(w, RandomWrenchShaker(), 43, 2.0)
    assert c != a


class ConstantPush:
    """A shaker that pushes with a constant world-frame force (a test double of the protocol)."""

    def __init__(self, fx: float, fy: float) -> None:
        self.w = (fx, fy, 0.0)

    def start(self, world, rng) -> None:  # noqa: ANN001 - protocol signature
        pass

    def wrench(self, world, t: float) -> tuple[float, float, float]:  # noqa: ANN001
        return self.w


def test_l_shape_simulates_with_its_exact_shape() -> None:
    # A robot in the notch of the L, inside its convex hull: a hull approximation could not
    # even be built. Pushed diagonally toward it, the L slides until the disc sits in the
    # notch touching both inner edges (x = 1 and y = 1): the contact forces are symmetric
    # about the diagonal through the centroid (5/6, 5/6), so it stops after exactly
    # sqrt(2) (0.4 − r) without turning.
    P = Polygon.from_points(L_SHAPE)
    notch, r = np.array([1.4, 1.4]), 0.3
    assert P.hull().contains([notch])[0]
    w = build_world(P, [notch], r)
    assert len(w.shapes) == 2
    travel = math.sqrt(2) * (0.4 - r)
    res = run_trial(w, ConstantPush(2.0, 2.0), 0, 3.0)
    assert res.outcome is Outcome.CAGED  # blocked by one robot: it moved but never got free
    assert res.max_displacement == pytest.approx(travel, abs=w.settings.penetration_bound)
    assert res.max_rotation < 1e-6
    assert 0.0 <= res.max_penetration <= w.settings.penetration_bound
    x, y, _ = res.final_pose
    assert np.hypot(x - 5 / 6, y - 5 / 6) == pytest.approx(travel, abs=w.settings.penetration_bound)
    # shaken at random it slides off the robot and escapes, never through it
    res = run_trial(w, RandomWrenchShaker(), 3, 5.0)
    assert res.outcome is Outcome.ESCAPED
    assert res.max_penetration <= w.settings.penetration_bound


def test_result_dict_round_trip() -> None:
    P = Polygon.from_points(TRIANGLE)
    w = build_world(P, midpoint_robots(P, R), R)
    res = run_trial(w, RandomWrenchShaker(), 0, 0.2)
    back = TrialResult.from_dict(res.to_dict())
    assert back == res and back.wall_time == res.wall_time
    assert res.steps == math.ceil(0.2 / w.settings.dt - 1e-9)


def test_bad_arguments() -> None:
    P = Polygon.from_points(TRIANGLE)
    w = build_world(P, midpoint_robots(P, R), R)
    with pytest.raises(ValueError):
        run_trial(w, RandomWrenchShaker(), 0, -1.0)
    with pytest.raises(ValueError):
        RandomWrenchShaker(min_duration=0.0)


def test_non_finite_state_is_invalid() -> None:
    P = Polygon.from_points(TRIANGLE)
    w = build_world(P, midpoint_robots(P, R)[:1], R)
    res = run_trial(w, ConstantPush(float("nan"), 0.0), 0, 1.0)
    assert res.outcome is Outcome.INVALID and res.invalid_reason.startswith("non-finite")
    assert all(math.isfinite(v) for v in res.final_pose)  # the last finite pose


@pytest.mark.parametrize("scale", [1e-4, 1e4])
def test_outcomes_are_scale_invariant(scale: float) -> None:
    # settings are derived from D and r, so a part in micrometres or kilometres behaves the same
    ref_P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    ref = run_trial(build_world(ref_P, [(-R, 0.5), (1 + R, 0.5)], R), RandomWrenchShaker(), 0, 5.0)
    P = ref_P.transformed(scale=scale, translation=(3 * scale, -2 * scale))
    robots = np.array([(-R, 0.5), (1 + R, 0.5)]) * scale + (3 * scale, -2 * scale)
    res = run_trial(build_world(P, robots, R * scale), RandomWrenchShaker(), 0, 5.0)
    assert res.outcome is ref.outcome is Outcome.ESCAPED
    assert res.escape_time == pytest.approx(ref.escape_time, abs=0.05)
    T = Polygon.from_points(TRIANGLE).transformed(scale=scale)
    tri = run_trial(build_world(T, midpoint_robots(T, R * scale), R * scale), RandomWrenchShaker(), 0, 2.0)
    assert tri.outcome is Outcome.IMMOBILE


class PoseRecorder:
    """A TrialLogger keeping the logged poses."""

    def __init__(self) -> None:
        self.poses: list[tuple[float, float, float, float]] = []

    def begin_trial(self, *args) -> None:  # noqa: ANN002
        pass

    def step(self, t, pose, wrench, pen, ke) -> None:  # noqa: ANN001
        self.poses.append((t, *pose))

    def end_trial(self, result) -> None:  # noqa: ANN001
        pass


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_escape_time_is_first_step_passing_the_exact_test(seed: int) -> None:
    # robots around a hexagon with one wide gap: it escapes after wandering inside the robots'
    # hull, where run_trial skips the test; every logged step is re-tested here without skipping
    P = Polygon.regular(6, 0.5)
    ang = np.radians([0, 60, 120, 180, 240])
    robots = 0.72 * np.c_[np.cos(ang), np.sin(ang)]
    w = build_world(P, robots, R)
    rec = PoseRecorder()
    res = run_trial(w, RandomWrenchShaker(), seed, 20.0, rec, log_every=1)
    verdicts = [w.escaped_at_pose(x, y, th) for _, x, y, th in rec.poses]
    if res.outcome is Outcome.ESCAPED:
        first = verdicts.index(True)
        assert rec.poses[first][0] == res.escape_time and first == len(verdicts) - 1
    else:
        assert not any(verdicts)


# ------------------------------------------------------------------ the two steppers
def _stepper_cases() -> list[tuple[str, object, object, int, float]]:
    """(name, world, shaker, seed, max_time) covering every outcome and both penetration loops."""
    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    tri = Polygon.from_points(TRIANGLE)
    L = Polygon.from_points(L_SHAPE)
    ring = Polygon.regular(64, 1.0)
    ang = np.arange(6) * 2 * math.pi / 6
    bad = build_world(square, [(-R, 0.5), (1 + R, 0.5)], R).settings
    import dataclasses

    huge = dataclasses.replace(bad, dt=bad.dt * 200.0)
    return [
        ("escaped", build_world(square, [(-R, 0.5), (1 + R, 0.5)], R), RandomWrenchShaker(), 3, 5.0),
        ("immobile", build_world(tri, midpoint_robots(tri, R), R), RandomWrenchShaker(), 1, 1.0),
        ("caged, speed caps", build_world(ring, (1.0 + R + 0.3) * np.c_[np.cos(ang), np.sin(ang)], R), RandomWrenchShaker(force_scale=5.0), 0, 2.0),
        ("two pieces", build_world(L, [(-R, 1.0), (2 + R, 0.5), (1.0, 2 + R)], R), RandomWrenchShaker(), 42, 2.0),
        ("notch, constant push", build_world(L, [np.array([1.4, 1.4])], 0.3), ConstantPush(2.0, 2.0), 0, 1.0),
        ("invalid: time step", build_world(square, [(-R, 0.5), (1 + R, 0.5)], R, huge), RandomWrenchShaker(force_scale=20.0), 0, 200 * huge.dt),
        ("invalid: non-finite", build_world(tri, midpoint_robots(tri, R)[:1], R), ConstantPush(float("nan"), 0.0), 0, 1.0),
        ("no robots", build_world(tri, np.zeros((0, 2)), R), RandomWrenchShaker(), 0, 0.2),
    ] + _field_cases()


def _field_cases() -> list[tuple[str, object, object, int, float]]:
    """Under a field (gravity): shaking, a constant push, and an energy budget (with a path replay)."""
    from cagesim.physics.adversary import AdversarialShaker

    rect = Polygon.from_points([(0, 0), (0.848528, 0.848528), (0.141421, 1.555635), (-0.707107, 0.707107)])
    fingers = [(0.459619, 0.459619), (-0.459619, 0.459619)]
    g = (0.0, -1.0)
    on_fingers = build_world(rect, fingers, 0.0, field=g)
    c = rect.centroid
    path = [(c[0], c[1], 0.0), (c[0] + 0.05, c[1] + 0.1, -0.3), (c[0] + 0.6, c[1] + 0.2, -0.8), (c[0] + 1.5, c[1] + 0.2, -0.8)]
    replay = AdversarialShaker.from_pose_path(path, on_fingers.robots, field=g, energy_budget=0.25)
    return [
        ("field: shaken on two fingers", on_fingers, RandomWrenchShaker(), 5, 2.0),
        ("field: sideways push", build_world(rect, fingers, 0.0, field=(0.3, -1.0)), ConstantPush(0.5, 0.0), 0, 1.0),
        ("field + budget: shaken", on_fingers, (RandomWrenchShaker(), 0.1), 2, 2.0),
        ("field + budget: replay", on_fingers, (replay, 0.25), 0, 3.0),
    ]


@pytest.mark.parametrize("case", range(12))
def test_chipmunk_and_public_pymunk_steppers_are_bit_identical(case: int, tmp_path) -> None:  # noqa: ANN001
    """The fast stepper (Chipmunk through cffi) and the public-API one give the same
    TrialResult and the same log bytes, on every outcome, with and without a field and a budget."""
    from cagesim.logs.writer import LogWriter
    from cagesim.physics._chipmunk import DEFAULT_STEPPER, ChipmunkStepper, PymunkStepper

    assert DEFAULT_STEPPER is ChipmunkStepper
    name, world, shaker, seed, max_time = _stepper_cases()[case]
    budget = None
    if isinstance(shaker, tuple):
        shaker, budget = shaker
    results, files = [], []
    for stepper in (ChipmunkStepper, PymunkStepper):
        path = tmp_path / f"{stepper.__name__}.mcap"
        with LogWriter(path) as log:
            res = run_trial(world, shaker, seed, max_time, log, trial_id=case, log_every=1, stepper=stepper, energy_budget=budget)
            again = run_trial(world, shaker, seed, max_time, trial_id=case, stepper=stepper, energy_budget=budget)  # unlogged: the same
        assert again == res
        results.append(res)
        files.append(path.read_bytes())
    fast, public = results
    assert fast == public, name
    assert repr(fast.to_dict(wall_time=False)) == repr(public.to_dict(wall_time=False))  # signs of zeros too
    assert files[0] == files[1], name
    assert run_trial(world, shaker, seed, max_time, trial_id=case, energy_budget=budget) == fast  # the default is the fast one
    if name.startswith("field"):
        assert fast.max_energy is not None and (fast.budget_clamps is None) == (budget is None)
    expected = {"escaped": Outcome.ESCAPED, "immobile": Outcome.IMMOBILE, "two pieces": None}
    if name.startswith("invalid"):
        assert fast.outcome is Outcome.INVALID
    elif name in expected and expected[name] is not None:
        assert fast.outcome is expected[name]


def test_the_stepper_cases_cover_every_outcome_and_the_caps() -> None:
    outcomes, capped = set(), 0
    for _, world, shaker, seed, max_time in _stepper_cases():
        budget = None
        if isinstance(shaker, tuple):
            shaker, budget = shaker
        res = run_trial(world, shaker, seed, max_time, energy_budget=budget)
        outcomes.add(res.outcome)
        capped += res.capped_steps
    assert outcomes == set(Outcome) and capped > 0
