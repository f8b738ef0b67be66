"""What a new user runs into: bad input exits 2 with one line on stderr, never 1 or 0.

Each case failed before its fix (issue 10): a negative seed, a malformed Ray address and
a directory as a log exited 1 with an internal error; an empty log, or one holding only
the MCAP magic, was reviewed with exit 0 as "scenario ?".
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cagesim.cli.main import main
from cagesim.cli.paths import SCENARIOS
from cagesim.logs.format import MAGIC

NINEGON = str(SCENARIOS / "ninegon.toml")
TRIANGLE = str(SCENARIOS / "grasps" / "triangle.toml")


def one_line_error(capsys: pytest.CaptureFixture[str], *words: str) -> str:
    err = capsys.readouterr().err.strip()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines and lines[-1].startswith("cagesim: error:"), err
    assert "Traceback" not in err and "internal error" not in err, err
    for w in words:
        assert w in lines[-1], err
    return lines[-1]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["simulate", NINEGON, "--seed", "-1", "--trials", "1"], ["--seed", "-1"]),
        (["simulate", NINEGON, "--seed", "2**70"], ["--seed"]),
        (["grasps", TRIANGLE, "--seed", "-1", "--check"], ["--seed", "-1"]),
        (["validate", NINEGON, "--seed", "-3", "--samples", "4"], ["--seed", "-3"]),
        (["validate", NINEGON, "--samples", "4", "--ray", "notahost"], ["--ray notahost", "HOST:PORT"]),
        (["validate", NINEGON, "--samples", "4", "--ray", ":6379"], ["--ray :6379"]),
    ],
)
def test_bad_options_exit_2(argv: list[str], words: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    extra = ["--log", str(tmp_path / "x.mcap")] if argv[0] in ("simulate", "validate") else []
    if argv[0] == "validate":
        extra += ["--report", str(tmp_path / "r")]
    assert main([*argv, *extra]) == 2
    one_line_error(capsys, *words)
    assert not (tmp_path / "x.mcap").exists()


@pytest.mark.ray
def test_malformed_ray_address_exits_2_with_ray_already_running(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """With a Ray instance already up in the process (an earlier test, a notebook), a malformed
    --ray address used to be ignored and the campaign ran on that instance (exit 0)."""
    ray = pytest.importorskip("ray")
    started = not ray.is_initialized()
    if started:
        ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        for address in ("notahost", ":6379"):
            log = tmp_path / f"{address.strip(':')}.mcap"
            assert main(["validate", NINEGON, "--samples", "4", "--ray", address, "--log", str(log)]) == 2
            # (Ray's own logging handler may still point at an earlier test's captured stream and
            # complain on stderr first; the command's message is the last line)
            last = capsys.readouterr().err.strip().splitlines()[-1]
            assert last.startswith("cagesim: error:") and f"--ray {address}" in last, last
            assert not log.exists()
    finally:
        if started:
            ray.shutdown()


def test_review_of_a_directory_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["review", str(tmp_path)]) == 2
    one_line_error(capsys, "is a directory", str(tmp_path))


@pytest.mark.parametrize("content", [b"", MAGIC, MAGIC[:5], MAGIC + b"\x01\x05"])
def test_review_of_a_file_without_records_exits_2(content: bytes, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "nothing.mcap"
    p.write_bytes(content)
    assert main(["review", str(p)]) == 2
    line = one_line_error(capsys, "no records", str(p))
    assert "scenario ?" not in line
    assert capsys.readouterr().out == ""


def test_read_log_of_an_empty_file_is_empty(tmp_path: Path) -> None:
    from cagesim.logs.reader import read_log

    p = tmp_path / "e.mcap"
    p.write_bytes(MAGIC)
    data = read_log(p)
    assert data.empty and data.truncated and data.trials == ()


@pytest.mark.parametrize("scale", [1e150, 1e200, 1e-200])
def test_capture_at_extreme_scale_exits_2_without_warnings(
    scale: float, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    import tomllib

    d = tomllib.loads((SCENARIOS / "ninegon.toml").read_text())
    v = [[x * scale for x in p] for p in d["polygon"]["vertices"]]
    a = [x * scale for x in d["robots"]["a"]]
    b = [x * scale for x in d["robots"]["b"]]
    p = tmp_path / "scaled.toml"
    p.write_text(f'name = "scaled"\n[polygon]\nvertices = {v}\n[robots]\nradius = 0.0\na = {a}\nb = {b}\n')
    assert main(["capture", str(p), "--no-png"]) == 2
    err = capfd.readouterr().err
    assert "Warning" not in err and "out of range" in err and len(err.strip().splitlines()) == 1, err
