"""Escape paths a user can replay (issue 17, item 5): cut where the hulls separate, shortened, checked.

Before, the verifier's path ran on to a corner of a box about the scene: 115–781 poses,
2.3–15 D long on the shipped open scenarios. Now it stops at the first hull-disjoint pose
(then a short straight move clears the hulls by the path's clearance), its shortcuts are proved
collision-free, and :attr:`CageVerdict.length` reports ``Σ |Δt| + ρ |Δθ|``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analytic import CageStatus, verify_cage
from analytic.cage.legs import clearances, path_length
from analytic.cage.paths import subdivide
from analytic.cage.scene import Scene
from analytic.cage.shortcut import cut_at_escape, path_clearance, shorten_escape
from analytic.cage.verify import PATH_STEP, verify_scene
from analytic.tolerance import RES
from cagesim.scenario import Scenario
from tests.analytic.cage_checks import hull_escaped, swept_collision_free

REPO = Path(__file__).resolve().parents[2]


def load(name: str):
    sc = Scenario.load(REPO / "scenarios" / "cage" / f"{name}.toml")
    return sc.polygon, np.asarray(sc.robots, float), float(sc.radius)


@pytest.mark.parametrize("name", ["tee_open", "l_bracket_open", "comb_open"])
def test_escape_path_is_cut_short_and_checked(name: str) -> None:
    P, R, r = load(name)
    scene = Scene.build(P, R, r)
    raw = verify_scene(scene, 0.01, 4000)
    v = verify_cage(P, R, r, budget=4000)
    assert raw.status == v.status == CageStatus.ESCAPES
    assert raw.path is not None and v.path is not None
    path = np.asarray(v.path)
    # short: under 100 poses and at most half the raw path's length (which ran to the box corner)
    assert len(path) < 100 and len(path) < len(raw.path)
    assert v.length == pytest.approx(path_length(scene, path)) and v.length <= 0.5 * raw.length
    # replayable: starts at the start, collision-free (dense independent check), ends hull-disjoint
    np.testing.assert_allclose(path[0], scene.start, atol=1e-12)
    ok, why = swept_collision_free(P.vertices, R, r, path, step=5e-4 * P.diameter, slack=P.length_tol("contact"))
    assert ok, why
    assert hull_escaped(P.vertices, R, r, path[-1])
    # cut: before its first hull-disjoint pose nothing is escaped; after it, one straight translation
    first = next(k for k in range(len(path)) if scene.escaped(path[k]))
    tail = path[first:]
    assert np.all(tail[:, 2] == tail[0, 2])
    if len(tail) > 2:
        d = np.diff(tail[:, :2], axis=0)
        cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
        assert np.all(np.abs(cross) <= 1e-9 * P.diameter**2)
    # steps stay within PATH_STEP · D
    d = np.diff(path, axis=0)
    assert np.max(np.hypot(d[:, 0], d[:, 1]) + scene.rho * np.abs(d[:, 2])) <= PATH_STEP * P.diameter * (1 + 1e-9)


def test_shortening_keeps_most_of_the_clearance() -> None:
    """The shortcuts keep the raw path's certified clearance up to RES.shortcut_keep (campaign margins)."""
    P, R, r = load("letter_s_open")
    scene = Scene.build(P, R, r)
    raw = verify_scene(scene, 0.01, 4000)
    assert raw.path is not None
    c_raw = path_clearance(scene, cut_at_escape(scene, raw.path))
    short = shorten_escape(scene, raw.path, PATH_STEP * P.diameter)
    assert c_raw > 0.01 * P.diameter  # this path has room: the check below is not vacuous
    dense = subdivide(short[1:], 1e-3 * P.diameter, scene.rho)  # after the kept first move
    assert float(np.min(clearances(scene, dense))) >= RES.shortcut_keep * c_raw * (1 - 1e-9)
    assert path_length(scene, short) < 0.25 * path_length(scene, raw.path)
