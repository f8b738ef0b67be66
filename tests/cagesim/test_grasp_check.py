"""Physics check of immobilizing grasps (short trials)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analytic import (
    Polygon,
    form_closure_grasps,
    is_form_closure,
    is_second_order_immobile,
    second_order_grasps,
)
from analytic.grasps_examples import fig9_polygon
from cagesim.checks.grasp_check import check_grasp, finger_discs
from cagesim.cli.main import main
from cagesim.cli.paths import REPO_ROOT
from tests.common import RECTANGLE, TRIANGLE

GRASPS = REPO_ROOT / "scenarios" / "grasps"


def test_discs_touch_at_the_fingers() -> None:
    P = Polygon.from_points(RECTANGLE)
    f = np.array([(0.5, 0.0), (2.0, 0.3)])
    c = finger_discs(P, f, 0.05)
    assert np.allclose(c, [(0.5, -0.05), (2.05, 0.3)])
    assert np.allclose(P.boundary_distance(c), 0.05)


@pytest.mark.parametrize("polygon", [RECTANGLE, TRIANGLE, "random"])
def test_sampled_form_closure_grasps_stay_immobile(polygon) -> None:  # noqa: ANN001
    if isinstance(polygon, str):
        rng = np.random.default_rng(31)
        t = np.sort(rng.uniform(0, 2 * np.pi, 7))
        P = Polygon.from_points(np.c_[np.cos(t), 0.7 * np.sin(t)])
    else:
        P = Polygon.from_points(polygon)
    grasps = form_closure_grasps(P).sample(3, seed=1)
    for edges, fingers in grasps:
        res = check_grasp(P, fingers, trials=1, max_time=1.5)
        assert res.placeable and res.immobile, (edges, fingers.tolist(), res)


def test_sampled_second_order_grasps_stay_immobile() -> None:
    for P in (Polygon.from_points(TRIANGLE), fig9_polygon(8)):
        for edges, fingers in second_order_grasps(P).sample(2, seed=2):
            assert not is_form_closure(P, fingers).immobile
            res = check_grasp(P, fingers, trials=1, max_time=1.5)
            assert res.placeable and res.immobile, (edges, fingers.tolist(), res)


def test_random_non_immobilizing_four_finger_placements_move() -> None:
    rng = np.random.default_rng(33)
    P = Polygon.from_points(np.c_[np.cos(np.linspace(0, 2 * np.pi, 7)[:-1]), np.sin(np.linspace(0, 2 * np.pi, 7)[:-1])])
    moved = tried = 0
    while tried < 4:
        e = rng.integers(P.n, size=4)
        f = P.vertices[e] + rng.uniform(0.1, 0.9, 4)[:, None] * P.edge_vectors[e]
        v = is_second_order_immobile(P, f)
        if v.immobile or v.degenerate:
            continue
        res = check_grasp(P, f, trials=1, max_time=1.5)
        if not res.placeable:
            continue
        tried += 1
        moved += not res.immobile
    assert moved == tried


def test_lemma1_counterexample_moves_in_physics() -> None:
    from cagesim.scenario import Scenario

    P = Scenario.load(GRASPS / "trident.toml").polygon
    r3 = np.sqrt(3.0)
    f = np.array([(0.0, -1.0), (r3, -1.0), (-r3, -1.0)])
    v = is_second_order_immobile(P, f)
    assert v.lemma1 and not v.immobile
    res = check_grasp(P, f, trials=2, max_time=2.0)
    assert res.placeable and not res.immobile


def test_cli_grasps_json_and_bad_input(capsys, tmp_path) -> None:  # noqa: ANN001
    rc = main(["grasps", str(GRASPS / "rectangle.toml"), "--json", "--check", "--sample", "2", "--png", str(tmp_path / "g.png")])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tuples"] == 1 and out["cells"] == 2
    assert all(s["check"]["immobile"] for s in out["samples"])
    assert (tmp_path / "g.png").stat().st_size > 1000
    rc = main(["grasps", str(GRASPS / "triangle.toml"), "--kind", "line", "--json", "--no-png"])
    assert rc == 0 and json.loads(capsys.readouterr().out)["tuples"] == 3
    assert main(["grasps", str(tmp_path / "missing.toml")]) == 2
    assert main(["grasps", str(GRASPS / "triangle.toml"), "--sample", "-1"]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err


def test_two_finger_concave_vertex_grasp_is_immobile_in_physics() -> None:
    from tests.analytic.test_immobility import DART

    P = Polygon.from_points(DART)
    res = check_grasp(P, [(0.0, 0.0), (0.0, 2.0)], trials=2, max_time=1.5)
    assert res.placeable and res.immobile
