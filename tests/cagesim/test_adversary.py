"""AdversarialShaker: a controller that replays escape certificates in physics.

Independent checks: a canonical rotation of a unit square in contact with two
robots is solved here in closed form (each contact keeps the robot on the line of
its edge, offset by r: two linear equations per orientation), so the controller
is tested on a path that is known to be exact, without the analytic package.
Certificates from ``escape_motion`` are replayed in ``tests/test_validate.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import GeometryError, Polygon
from cagesim import build_world, run_trial
from cagesim.physics.adversary import OVERSHOOT, AdversarialShaker
from tests.common import SQUARE

R = 0.05
A = np.array([0.5, -R])  # touches the bottom edge
B = np.array([-R, 0.5])  # touches the left edge


def contact_pose(theta: float) -> list[float]:
    """Centroid pose keeping the square's bottom edge on A and left edge on B at orientation θ."""
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    na, nb = rot @ [0.0, -1.0], rot @ [-1.0, 0.0]
    h = 0.5 + R
    p = np.linalg.solve(np.array([na, nb]), [na @ A - h, nb @ B - h])
    return [float(p[0]), float(p[1]), theta]


def rotation(end: float, k: int = 30) -> np.ndarray:
    return np.array([contact_pose(t) for t in np.linspace(0.0, end, k)])


class _Poses:
    """A minimal TrialLogger keeping the logged poses."""

    def __init__(self) -> None:
        self.poses: list[tuple[float, float, float]] = []

    def begin_trial(self, *args: object) -> None:
        pass

    def step(self, t: float, pose: tuple[float, float, float], *rest: object) -> None:
        self.poses.append(pose)

    def end_trial(self, result: object) -> None:
        pass


@pytest.fixture(scope="module")
def square() -> Polygon:
    return Polygon.from_points(SQUARE)


@pytest.mark.parametrize("end", [0.3, -0.3])
def test_follows_contact_rotation_then_escapes(square: Polygon, end: float) -> None:
    world = build_world(square, np.array([A, B]), R)
    shaker = AdversarialShaker(rotation(end), [math.sqrt(0.5), math.sqrt(0.5)])
    res = run_trial(world, shaker, 0, shaker.planned_duration(square, world.settings))
    assert res.outcome.value == "escaped"
    # reached the certificate's orientation (plus the deliberate overshoot), not much beyond
    reached = res.theta_max if end > 0 else -res.theta_min
    assert abs(end) + 0.5 * OVERSHOOT <= reached <= abs(end) + 3 * OVERSHOOT
    assert res.max_penetration <= world.settings.penetration_bound


def test_tracks_the_path_in_contact(square: Polygon) -> None:
    """Mid-rotation the body is close to the reference pose (lag well under 1 % of D)."""
    world = build_world(square, np.array([A, B]), R)
    poses = rotation(0.4)
    shaker = AdversarialShaker(poses, [math.sqrt(0.5), math.sqrt(0.5)])
    rec = _Poses()
    run_trial(world, shaker, 0, 0.3, logger=rec, log_every=5)
    got = np.array(rec.poses)
    assert got[-1, 2] > 0.1  # it is rotating
    # distance from every visited pose to the contact path at the same orientation
    err = [math.hypot(*(np.array(contact_pose(th)[:2]) - xy)) for *xy, th in got]
    assert max(err) < 0.01 * square.diameter


def test_pure_translation(square: Polygon) -> None:
    """One pose: a translation certificate. Along the free direction it escapes; into a robot it does not."""
    world = build_world(square, np.array([(0.5, -R), (0.5, 1 + R)]), R)
    free = AdversarialShaker([0.5, 0.5, 0.0], [1.0, 0.0])
    assert run_trial(world, free, 0, free.planned_duration(square, world.settings)).outcome.value == "escaped"
    blocked = AdversarialShaker([0.5, 0.5, 0.0], [0.0, -1.0])
    res = run_trial(world, blocked, 0, 3.0)
    assert res.outcome.value in ("caged", "immobile")
    assert res.max_penetration <= world.settings.penetration_bound


def test_deterministic(square: Polygon) -> None:
    world = build_world(square, np.array([A, B, (1.2, 1.3)]), R)
    shaker = AdversarialShaker(rotation(0.3), [math.sqrt(0.5), math.sqrt(0.5)])
    r1 = run_trial(world, shaker, 1, 4.0)
    r2 = run_trial(world, shaker, 2, 4.0)  # the seed is ignored: the replay is deterministic
    assert r1.to_dict(wall_time=False) | {"seed": 0} == r2.to_dict(wall_time=False) | {"seed": 0}


@pytest.mark.parametrize(
    "poses, direction",
    [(np.zeros((0, 3)), [1, 0]), (np.zeros((4, 2)), [1, 0]), ([[0, 0, np.nan]], [1, 0]), ([0, 0, 0], [0, 0]), ([0, 0, 0], [1, 0, 0])],
)
def test_bad_certificates_rejected(poses: object, direction: object) -> None:
    with pytest.raises(GeometryError):
        AdversarialShaker(poses, direction)


@pytest.mark.parametrize("kind", ["escape_ab", "escape_ac", "escape_bc", "translation"])
def test_replays_analytic_certificates(kind: str) -> None:
    """Certificates from ``escape_motion`` (every kind, the escape-angle scenario) escape in physics.

    The analytic problem is built at the radius and robot positions the physics uses.
    """
    from analytic.capture import CaptureProblem, Motion, PointCode, classify
    from analytic.escape import escape_motion
    from cagesim import Scenario
    from cagesim.cli.paths import SCENARIOS

    sc = Scenario.load(SCENARIOS / "escape_angle.toml")
    probe = build_world(sc.polygon, np.array([sc.a, sc.b]), sc.radius)
    problem = CaptureProblem(sc.polygon, probe.robots[0], probe.robots[1], radius=probe.radius)
    x0, y0, x1, y1 = sc.sampling["bounds"]
    grid = np.stack(np.meshgrid(np.linspace(x0, x1, 41), np.linspace(y0, y1, 41)), -1).reshape(-1, 2)
    cls = classify(problem, grid)
    code, cap = np.asarray(cls.code), np.asarray(cls.captured)
    if kind == "translation":
        pick = np.flatnonzero(code == PointCode.TRANSLATION)
    else:
        m = Motion[kind.upper()]
        pick = np.flatnonzero((code == PointCode.CANONICAL) & ~cap & ((np.asarray(cls.ccw) == m) | (np.asarray(cls.cw) == m)))
    assert len(pick) > 0
    checked = 0
    order = np.random.default_rng(0).permutation(pick)
    for i in order:
        if checked == 2:
            break
        cert = escape_motion(problem, grid[i])
        if kind != "translation" and cert.kind.name.lower() != kind:
            continue  # the certificate took the other direction's (shorter) escape
        shaker = AdversarialShaker(cert.poses, cert.translation, cert.path)
        world = build_world(sc.polygon, np.array([*probe.robots, grid[i]]), probe.radius, probe.settings)
        res = run_trial(world, shaker, 0, shaker.planned_duration(sc.polygon, world.settings))
        assert res.outcome.value == "escaped", (kind, grid[i], res)
        assert res.max_penetration <= world.settings.penetration_bound
        checked += 1
    assert checked > 0
