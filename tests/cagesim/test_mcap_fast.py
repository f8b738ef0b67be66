"""The mcap fast path (:mod:`cagesim.logs._mcap_fast`) against mcap's public writer: same bytes.

:class:`~cagesim.logs.writer.LogWriter` appends its step records to the open chunk itself
(``_MessageAppender``) and falls back to ``mcap.writer.Writer.add_message`` when the writer's
internals are not what it expects (``_MessageAppender.bind`` returns ``None``); both paths run here.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from mcap.writer import Writer

from cagesim.logs._mcap_fast import _MessageAppender
from cagesim.logs.reader import read_log
from cagesim.logs.writer import LogWriter
from cagesim.physics.trial import Outcome
from cagesim.physics.world import build_world
from cagesim.scenario import Scenario

SCENARIO = """name = "square-two"
description = "A square between two robots."
[polygon]
vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
[robots]
radius = 0.1
a = [-0.1, 0.5]
b = [1.1, 0.5]
"""


def _steps_via(path: Path, fast: bool, chunk_size: int) -> None:
    sc = Scenario.loads(SCENARIO, path="square-two.toml")
    w = build_world(sc.polygon, sc.robots, sc.radius)
    rng = np.random.default_rng(4)
    with LogWriter(path, scenario=sc, settings=w.settings, chunk_size=chunk_size) as log:
        if not fast:
            log._appender = None  # the public mcap Writer.add_message path
        for k in range(3):
            log.begin_trial(k, k, w, None, {"labels": ["a", "b"]})
            wrench = (0.0, 0.0, 0.0)
            for i in range(400):
                vals = rng.normal(size=8)
                if i % 97 == 5:
                    vals[rng.choice([0, 1, 3, 4, 5, 6, 7])] = rng.choice([np.nan, np.inf, -np.inf])  # θ stays finite (the transform needs sin θ)
                if rng.random() < 0.3 or i % 97 == 5:  # wrenches held for a few steps (hold records, sparse topic)
                    wrench = tuple(vals[3:6])
                log.step(i * 0.004, tuple(vals[:3]), wrench, float(vals[6]), float(vals[7]))
            log.write_json("/other", {"k": k}, log.next_start_ns)
            if k < 2:
                log.end_trial(_result(k))
            else:
                log.flush()


def _result(k: int):  # noqa: ANN202
    from cagesim.physics.trial import TrialResult

    return TrialResult(
        outcome=Outcome.CAGED, escape_time=None, steps=400, sim_time=1.6, theta_min=0.0, theta_max=0.0,
        max_displacement=0.0, max_rotation=0.0, max_point_displacement=0.0, max_penetration=0.0, seed=k,
        trial_id=k, invalid_reason=None, final_pose=(0.0, 0.0, 0.0), capped_steps=0, wall_time=None,
    )


@pytest.mark.parametrize("chunk_size", [700, 16 * 1024])
def test_mcap_fast_path_writes_the_same_bytes_as_the_public_mcap_writer(tmp_path: Path, chunk_size: int) -> None:
    # LogWriter.step appends its records to the chunk itself (_MessageAppender); the file must be
    # byte-for-byte what mcap's own Writer.add_message produces, across chunk boundaries and
    # with non-finite values (written as null)
    fast, slow = tmp_path / "fast.mcap", tmp_path / "slow.mcap"
    _steps_via(fast, True, chunk_size)
    _steps_via(slow, False, chunk_size)
    assert fast.read_bytes() == slow.read_bytes()
    data = read_log(fast)
    assert not data.truncated and [t.trial_id for t in data.trials] == [0, 1, 2]
    assert all(len(t.poses) == 400 for t in data.trials)
    from mcap.reader import make_reader

    with open(fast, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        n = sum(1 for _ in reader.iter_messages())
        stats = reader.get_summary().statistics
    n_wrench = sum(len(t.wrench_records) for t in data.trials)
    assert 3 * 400 / 2 < n_wrench < 3 * 400  # sparse, but more than the changes alone (hold records)
    # scene, start, tf + metrics per step, wrench records, /other, end records of trials 0 and 1
    assert n == stats.message_count == 3 * (2 + 2 * 400 + 1) + n_wrench + 2




def test_mcap_fast_path_binds_only_to_a_chunked_writer() -> None:
    """The fallback condition: no open chunk to append to (an unchunked writer) → no fast path."""
    assert _MessageAppender.bind(Writer(io.BytesIO(), use_chunking=False)) is None
    chunked = Writer(io.BytesIO())
    chunked.start()
    assert isinstance(_MessageAppender.bind(chunked), _MessageAppender)
