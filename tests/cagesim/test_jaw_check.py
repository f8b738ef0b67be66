"""Physics jaw check (cagesim/jaw_check.py): every reported grasp of the rope scenarios closes as predicted."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analytic import JawGrasp, Polygon, ReachableSurface, RopeClass, parallel_jaw_grasps
from cagesim.checks.jaw_check import JawVerdict, check_jaw_grasp
from cagesim.cli.paths import SCENARIOS
from cagesim.scenario import load_polygon
from tests.common import L_SHAPE

ROPE_SCENARIOS = sorted((SCENARIOS / "ropes").glob("*.toml"))


@pytest.mark.parametrize("path", ROPE_SCENARIOS, ids=lambda p: p.stem)
def test_every_reported_grasp_passes_the_jaw_check(path) -> None:  # type: ignore[no-untyped-def]
    P = load_polygon(path)
    for g in parallel_jaw_grasps(P):
        r = check_jaw_grasp(P, g)
        assert r.ok, (path.name, (g.ccw.j, g.ccw.source), (g.cw.j, g.cw.source), r)
        assert np.all(r.contact_errors <= 0.01 * P.diameter)


def test_fig1_grasp_of_two_virtual_surfaces_is_held() -> None:
    P = load_polygon(SCENARIOS / "ropes" / "fig1_virtual.toml")
    G = [g for g in parallel_jaw_grasps(P) if g.ccw.virtual and g.cw.virtual]
    assert G
    assert all(check_jaw_grasp(P, g).ok for g in G)


def test_l_shape_grasps_are_held() -> None:
    P = Polygon.from_points(L_SHAPE)
    G = parallel_jaw_grasps(P)
    assert len(G) == 6
    assert all(check_jaw_grasp(P, g).ok for g in G)


def _surface(P: Polygon, j: int, s: int, rope: RopeClass) -> ReachableSurface:
    d = P.vertices[s] - P.vertices[j]
    return ReachableSurface(j, s, rope, True, math.atan2(d[1], d[0]), float(np.hypot(*d)), 1.0)


def test_an_unreachable_surface_is_caught() -> None:
    """A jaw sent down the hidden chamber wall hits the lip on the way in."""
    P = load_polygon(SCENARIOS / "ropes" / "pockets.toml")
    V = P.vertices
    j = int(np.flatnonzero((V == (2.0, 5.0)).all(axis=1))[0])
    s = int(np.flatnonzero((V == (2.0, 8.0)).all(axis=1))[0])
    k = int(np.flatnonzero((V == (10.0, 0.0)).all(axis=1))[0])
    m = int(np.flatnonzero((V == (10.0, 10.0)).all(axis=1))[0])
    a = _surface(P, j, s, RopeClass.CCW)
    b = _surface(P, k, m, RopeClass.CW)
    fake = JawGrasp(ccw=a, cw=b, approach=-math.pi / 2, width=8.0, clearance=1.0)
    r = check_jaw_grasp(P, fake)
    assert r.verdict is JawVerdict.TOUCHED_ON_APPROACH


def test_a_wrong_surface_pair_is_caught() -> None:
    """Predicting contact on an edge the jaw cannot reach first: the first contact is elsewhere."""
    P = load_polygon(SCENARIOS / "ropes" / "pockets.toml")
    V = P.vertices
    idx = {tuple(v): i for i, v in enumerate(V.tolist())}
    # CCW jaw on the left outer wall (x = 0), CW "surface" claimed on the shaft's right wall
    # (x = 6) but the jaw starts outside x = 10 and meets the outer right wall first.
    a = _surface(P, idx[(0.0, 0.0)], idx[(0.0, 10.0)], RopeClass.CCW)
    b = _surface(P, idx[(6.0, 5.0)], idx[(6.0, 10.0)], RopeClass.CW)
    fake = JawGrasp(ccw=a, cw=b, approach=-math.pi / 2, width=6.0, clearance=0.0)
    r = check_jaw_grasp(P, fake)
    assert r.verdict in (JawVerdict.TOUCHED_ON_APPROACH, JawVerdict.WRONG_FIRST_CONTACT)
