"""Issue 20, part 2: long commands show progress advanced from the work itself.

Before: ``energy`` was silent (145 s on parallel_jaw), ``cage`` drew no bar for its verdict,
grasp enumeration showed only a spinner, ``ropes`` nothing, and the region bar advanced by
tiles in tile order (so its ETA was wrong).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analytic import Polygon, cage_region, convex_ropes, form_closure_grasps, parallel_jaw_grasps
from cagesim.cli.main import main

REPO = Path(__file__).resolve().parents[2]


def _monotone_to_the_end(calls: list[tuple[int, int]]) -> None:
    assert calls, "no progress reported"
    done = [d for d, _ in calls]
    assert done == sorted(done) and len({t for _, t in calls}) == 1
    assert calls[-1][0] == calls[-1][1]


def test_form_closure_enumeration_reports_candidates_decided() -> None:
    from analytic.grasps_examples import fig9_polygon

    calls: list[tuple[int, int]] = []
    gs = form_closure_grasps(fig9_polygon(16), progress=lambda d, t: calls.append((d, t)))
    _monotone_to_the_end(calls)
    assert calls[-1][1] >= len(gs) > 0


def test_ropes_and_jaws_report_their_steps() -> None:
    P = Polygon.from_points([(0, 0), (4, 0), (4, 3), (3, 3), (3, 1), (1, 1), (1, 3), (0, 3)])
    calls: list[tuple[int, int]] = []
    R = convex_ropes(P, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(k * P.n, 4 * P.n) for k in range(1, 5)]
    jaw: list[tuple[int, int]] = []
    parallel_jaw_grasps(R, progress=lambda d, t: jaw.append((d, t)))
    _monotone_to_the_end(jaw)


def test_the_region_bar_advances_by_pixels_as_tiles_finish() -> None:
    from analytic.cage.region import TILE
    from cagesim.validation.tiles import TileRunner, tile_pixels

    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    N = 17
    calls: list[tuple[int, int]] = []
    with TileRunner(1, pixels=tile_pixels(N, TILE), total=N * N, progress=lambda d, t: calls.append((d, t))) as runner:
        cage_region(square, np.array([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)]), 0.0, bounds=(-0.4, 1.0, 1.4, 1.5), resolution=N, executor=runner)
    # one task per tile in tile order, each adding its pixels (edge tiles are smaller): with TILE 8,
    # 8x8, 8x8, 8x1, 8x8, 8x8, 8x1, 1x8, 1x8, 1x1
    from analytic.cage.raster import tile_origins

    sizes = [tile_pixels(N, TILE)(o) for o in tile_origins(N, TILE)]
    assert [d for d, _ in calls] == np.cumsum(sizes).tolist() and calls[-1][0] == N * N
    assert sorted(set(sizes)) == [1, TILE, TILE * TILE]  # whole, edge (TILE x 1, 1 x TILE) and corner tiles
    assert {t for _, t in calls} == {N * N}


@pytest.mark.parametrize(
    ("argv", "bar"),
    [
        (["energy", str(REPO / "scenarios/energy/rectangle_two_fingers.toml"), "--no-png", "--budget", "300"], "escape_energy"),
        (["energy", str(REPO / "scenarios/energy/rectangle_two_fingers.toml"), "--no-png", "--budget", "60", "--map", "4"], "energy map 4x4"),
        (["cage", str(REPO / "scenarios/cage/tee_open.toml"), "--no-png"], "verify_cage"),
        (["grasps", str(REPO / "scenarios/grasps/triangle.toml"), "--no-png"], "form closure, n = 3"),
        (["ropes", str(REPO / "scenarios/ropes/comb.toml"), "--grasps", "--no-png"], "parallel-jaw grasps"),
    ],
    ids=["energy", "energy-map", "cage", "grasps", "ropes"],
)
def test_commands_draw_a_bar_on_stderr(capsys: pytest.CaptureFixture[str], argv: list[str], bar: str) -> None:
    assert main(argv) in (0, 1)
    err = capsys.readouterr().err
    assert bar in err and "ETA" in err, err


def test_the_gif_reports_every_frame(tmp_path: Path) -> None:
    """``review --gif`` showed only a spinner (16 s on a long trial): the animation counts its frames."""
    from cagesim.plots.trajectory import animate_trajectory

    V = np.array([(0.0, 0.0), (1.0, 0.0), (0.5, 1.0)])
    poses = np.c_[np.linspace(0, 1, 40), np.zeros(40), np.linspace(0, 0.5, 40)]
    calls: list[tuple[int, int]] = []
    out = animate_trajectory(tmp_path / "t.gif", V, np.array([(2.0, 2.0)]), 0.05, poses, frames=12,
                             progress=lambda d, t: calls.append((d, t)))
    assert out.exists()
    _monotone_to_the_end(calls)
    assert calls[-1] == (13, 13) and len(calls) == 13   # 12 frames, then the file written


def test_a_small_energy_map_advances_in_several_steps() -> None:
    """``energy --map 8`` jumped 0 → 64/64 (one 8×8 tile): small maps are cut into at least 16 tiles."""
    from analytic import escape_energy_map
    from analytic.cage.energy_map import energy_tile

    calls: list[tuple[int, int]] = []
    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    m = escape_energy_map(square, np.array([(0.3, -0.1), (0.7, -0.1)]), 0.0, field=(0.0, -1.0), resolution=4,
                          tolerance=0.1, budget=400, progress=lambda d, t: calls.append((d, t)))
    assert energy_tile(4) == 1 and len(calls) == 16
    _monotone_to_the_end(calls)
    assert m.lower.shape == (4, 4)


def test_check_proof_reports_its_slices() -> None:
    """``cage`` on a large part re-checked its proof for minutes behind a spinner: check_proof counts slices."""
    from analytic import check_proof, verify_cage

    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    robots = np.array([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1), (0.5, 1.1)])
    v = verify_cage(square, robots, 0.0)
    assert v.proof is not None
    calls: list[tuple[int, int]] = []
    assert check_proof(square, robots, 0.0, v.proof, progress=lambda d, t: calls.append((d, t)))
    m = len(v.proof.cells)
    assert calls == [(d, 3 * m) for d in range(1, 3 * m + 1)]
