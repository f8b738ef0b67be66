"""Ctrl-C for real: a ``cagesim`` subprocess sent SIGINT stops within 2 s with exit 130, its
pool shut down and its output valid or absent; ``cage --region --resume`` continues from the
tiles saved and gives the raster of an uninterrupted run.

The SIGINT goes to the child's whole process group, as a terminal's Ctrl-C does.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from analytic import Polygon, cage_region

REPO = Path(__file__).resolve().parents[2]
#: Exit within this long of Ctrl-C (issue 20, row "Ctrl-C").
LIMIT = 2.0

SQUARE = """name = "square"
[polygon]
vertices = [[0, 0], [1, 0], [1, 1], [0, 1]]
[robots]
radius = 0
a = [-0.1, 0.5]
b = [1.1, 0.5]
c = [0.5, -0.1]
"""


def _start(argv: list[str], cwd: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen(
        [sys.executable, "-m", "cagesim", *argv], cwd=cwd, env=env, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
    )


def _interrupt(proc: subprocess.Popen[str], ready: Callable[[], bool], timeout: float = 240.0) -> tuple[float, str, str]:
    """Wait until ``ready()`` (or the process ends), SIGINT its group; seconds to exit, stdout, stderr."""
    t0 = time.monotonic()
    while not ready() and proc.poll() is None and time.monotonic() - t0 < timeout:
        time.sleep(0.1)
    assert proc.poll() is None, f"the command ended before it could be interrupted: {proc.stderr.read() if proc.stderr else ''}"
    t = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f"no exit within 60 s of SIGINT; stderr: {err[-2000:]}")
    return time.monotonic() - t, out, err


def _no_children_left(pid: int) -> bool:
    """No process of the interrupted command's group is alive (the pool's workers included)."""
    try:
        os.killpg(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.mark.slow
def test_ctrl_c_stops_cage_region_on_a_pool_at_once(tmp_path: Path) -> None:
    # the case: letter_g_open's region, two workers; expensive tiles (minutes each)
    tiles = tmp_path / "logs" / "cage_region_letter_g_open.tiles"
    proc = _start(["cage", str(REPO / "scenarios/cage/letter_g_open.toml"), "--region", "48", "--workers", "2", "--no-png"], tmp_path)
    seconds, out, err = _interrupt(proc, lambda: len(list(tiles.glob("tile-*.npz"))) >= 1)
    print(f"cage --region 48 --workers 2: exit {proc.returncode} {seconds:.2f} s after SIGINT")
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err
    assert seconds < LIMIT
    assert out == ""  # no partial report
    time.sleep(0.5)
    assert _no_children_left(proc.pid), "a pool worker outlived the interrupted command"
    for f in tiles.glob("tile-*.npz"):  # every tile kept is complete (written atomically)
        with np.load(f) as z:
            assert z["r2"].shape[0] > 0
    assert not list(tiles.glob("*.tmp"))


@pytest.mark.slow
def test_cage_region_resume_after_sigint_gives_the_uninterrupted_raster(tmp_path: Path) -> None:
    scen = tmp_path / "square.toml"
    scen.write_text(SQUARE)
    tiles = tmp_path / "logs" / "cage_region_square.tiles"
    argv = ["cage", str(scen), "--region", "64", "--workers", "2", "--no-png", "--json"]
    proc = _start(argv, tmp_path)
    seconds, out, _ = _interrupt(proc, lambda: len(list(tiles.glob("tile-*.npz"))) >= 2)
    assert proc.returncode == 130 and seconds < LIMIT and out == ""
    kept = len(list(tiles.glob("tile-*.npz")))
    assert 2 <= kept < 16
    resumed = subprocess.run([sys.executable, "-m", "cagesim", *argv, "--resume"], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                             env={**os.environ, "PYTHONPATH": str(REPO)})
    assert resumed.returncode == 0, resumed.stderr
    got = json.loads(resumed.stdout)["region"]
    assert got["resumed_tiles"] >= kept
    assert not tiles.exists()  # a finished raster removes its tile folder
    fresh = subprocess.run([sys.executable, "-m", "cagesim", *argv], cwd=tmp_path, capture_output=True, text=True, timeout=600,
                           env={**os.environ, "PYTHONPATH": str(REPO)})
    want = json.loads(fresh.stdout)["region"]
    assert want["resumed_tiles"] == 0
    for key in ("captured", "undecided", "invalid", "queries", "bounds"):
        assert got[key] == want[key], key


def test_resume_keeps_tiles_and_equals_an_uninterrupted_raster(tmp_path: Path) -> None:
    """Library level: tiles finished before an interrupt are stored; the resumed raster is the
    uninterrupted one, pixel for pixel."""
    from cagesim.validation.tiles import TileRunner, TileStore

    square = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    fixed = np.array([(-0.1, 0.5), (1.1, 0.5), (0.5, -0.1)])
    kw = dict(bounds=(-0.4, 1.0, 1.4, 1.5), resolution=17)  # 4 tiles (16 x 16 down to 1 x 1) above the part
    want = cage_region(square, fixed, 0.0, **kw)

    def stop_after_two(done: int, total: int) -> None:
        if done == 2:
            raise KeyboardInterrupt

    store = TileStore(tmp_path / "tiles", resume=False)
    with pytest.raises(KeyboardInterrupt), TileRunner(1, store=store) as runner:
        cage_region(square, fixed, 0.0, executor=runner, progress=stop_after_two, **kw)
    assert store.tiles() == 2
    store = TileStore(tmp_path / "tiles", resume=True)
    with TileRunner(1, store=store) as runner:
        got = cage_region(square, fixed, 0.0, executor=runner, **kw)
    assert store.reused == 2
    for name in ("mask", "undecided", "invalid"):
        assert np.array_equal(getattr(got, name), getattr(want, name)), name
    assert got.queries == want.queries and want.mask.any() and want.escapes.any()
    # tiles of other inputs are never mixed in
    with pytest.raises(ValueError, match="other inputs"), TileRunner(1, store=TileStore(tmp_path / "tiles", resume=True)) as runner:
        cage_region(square, fixed, 0.0, executor=runner, **{**kw, "resolution": 16})
    # nor tiles of another layout (the tile size is not among the tile function's arguments)
    laid = TileStore(tmp_path / "laid", resume=False, layout=("tile", 8))
    with pytest.raises(KeyboardInterrupt), TileRunner(1, store=laid) as runner:
        cage_region(square, fixed, 0.0, executor=runner, progress=stop_after_two, **kw)
    with pytest.raises(ValueError, match="tile layout"), TileRunner(1, store=TileStore(tmp_path / "laid", resume=True, layout=("tile", 16))) as runner:
        cage_region(square, fixed, 0.0, executor=runner, **kw)


def test_resume_without_saved_tiles_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    from cagesim.cli.main import main

    scen = tmp_path / "square.toml"
    scen.write_text(SQUARE)
    monkeypatch.chdir(tmp_path)
    assert main(["cage", str(scen), "--region", "8", "--resume", "--no-png"]) == 2
    err = capsys.readouterr().err
    assert "cage_region_square.tiles" in err and "nothing to resume" in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_ctrl_c_stops_a_validate_campaign_on_a_pool(tmp_path: Path) -> None:
    log = tmp_path / "v.mcap"
    proc = _start(["validate", str(REPO / "scenarios/ninegon.toml"), "--workers", "2", "--samples", "200", "--log", str(log), "--report", str(tmp_path / "rep")], tmp_path)
    seconds, _, err = _interrupt(proc, lambda: log.exists() and log.stat().st_size > 20_000)
    print(f"validate --workers 2: exit {proc.returncode} {seconds:.2f} s after SIGINT")
    assert proc.returncode == 130 and seconds < LIMIT and "Traceback" not in err
    time.sleep(0.5)
    assert _no_children_left(proc.pid)
    from cagesim.logs.reader import read_log

    assert read_log(log) is not None  # the partial log is finalised and readable


@pytest.mark.slow
def test_ctrl_c_stops_an_energy_map_on_a_pool(tmp_path: Path) -> None:
    # 64 × 64: on an idle machine a 24 × 24 map finished (3 s) before the interrupt came
    proc = _start(["energy", str(REPO / "scenarios/energy/u_hanging.toml"), "--map", "64", "--workers", "2", "--no-png"], tmp_path)
    started = time.monotonic()
    seconds, out, err = _interrupt(proc, lambda: time.monotonic() - started > 8)
    print(f"energy --map 64 --workers 2: exit {proc.returncode} {seconds:.2f} s after SIGINT")
    assert proc.returncode == 130 and seconds < LIMIT and out == "" and "Traceback" not in err
    time.sleep(0.5)
    assert _no_children_left(proc.pid)


@pytest.mark.slow
def test_ctrl_c_stops_cage_region_on_ray_at_once(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    tiles = tmp_path / "logs" / "cage_region_letter_g_open.tiles"
    proc = _start(["cage", str(REPO / "scenarios/cage/letter_g_open.toml"), "--region", "48", "--ray", "--no-png"], tmp_path)
    seconds, out, err = _interrupt(proc, lambda: len(list(tiles.glob("tile-*.npz"))) >= 1)
    print(f"cage --region 48 --ray: exit {proc.returncode} {seconds:.2f} s after SIGINT")
    assert proc.returncode == 130 and seconds < LIMIT and out == "" and "Traceback" not in err
    # the private local instance's processes (raylet, gcs, workers) stop with the driver (within a
    # minute: on a loaded machine, e.g. beside another test's Ray instance under xdist, a monitor
    # process has been seen to take over 20 s)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        left = subprocess.run(["pgrep", "-f", f"session_[0-9_-]*_{proc.pid}/"], capture_output=True, text=True).stdout.split()
        if not left:
            break
        time.sleep(0.5)
    assert not left, subprocess.run(["ps", "-o", "pid,etime,cmd", "-p", ",".join(left)], capture_output=True, text=True).stdout[:2000]
