"""MCAP logs: round trip, official readers and schemas, determinism, truncation and damage."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.opcode import Opcode

from analytic import Polygon
from cagesim.logs.format import TOPICS, TRIAL_GAP, CorruptLogError, NotMcapError
from cagesim.logs.reader import _records, read_log
from cagesim.logs.writer import LogWriter
from cagesim.physics.shakers import RandomWrenchShaker
from cagesim.physics.trial import Outcome, run_trial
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


class Recorder:
    """Wraps a LogWriter and remembers what run_trial handed it."""

    def __init__(self, inner: LogWriter) -> None:
        self.inner = inner
        self.steps: list[tuple[float, ...]] = []

    def begin_trial(self, *args, **kw):  # noqa: ANN002, ANN003, ANN201
        return self.inner.begin_trial(*args, **kw)

    def step(self, t, pose, wrench, pen, ke):  # noqa: ANN001, ANN201
        self.steps.append((t, *pose, *wrench, pen, ke))
        return self.inner.step(t, pose, wrench, pen, ke)

    def end_trial(self, result):  # noqa: ANN001, ANN201
        return self.inner.end_trial(result)


def write_run(path: Path, seeds=(1, 2, 3), log_every: int = 1, max_time: float = 1.5, chunk_size: int = 16 * 1024):
    sc = Scenario.loads(SCENARIO, path="square-two.toml")
    w = build_world(sc.polygon, sc.robots, sc.radius)
    results, recorded = [], []
    with LogWriter(
        path, scenario=sc, settings=w.settings, prediction={"captured": False}, metadata={"who": "test"},
        chunk_size=chunk_size, log_every=log_every,
    ) as log:
        for k, seed in enumerate(seeds):
            rec = Recorder(log)
            info = {"c": None, "prediction": "escaped", "labels": ["a", "b"]}
            results.append(run_trial(w, RandomWrenchShaker(), seed, max_time, rec, trial_id=k, log_every=log_every, info=info))
            recorded.append(np.array(rec.steps).reshape(-1, 9))
        log.write_json("/validation/sample", {"c": [0.5, 2.0], "captured": np.bool_(False), "x": float("nan")}, 123)
    return sc, w, results, recorded


def check_wrench_records(records: np.ndarray, steps: np.ndarray) -> None:
    """The /cagesim/wrench messages of a trial, against the (m, 4) per-step wrenches it was given:
    a record at a step exactly when the step's wrench differs from the previous step's (a
    component differs, NaN always does, or a zero changed sign), at the step before a change,
    and at the last step; nothing else. Computed here from the steps, independently of log.py."""
    m = len(steps)
    if m == 0:
        assert len(records) == 0
        return
    w = np.asarray(steps[:, 1:], dtype=float)
    differs = np.any(w[1:] != w[:-1], axis=1) | np.any(np.signbit(w[1:]) != np.signbit(w[:-1]), axis=1)
    change = [True, *differs.tolist()]
    keep = [change[i] or i == m - 1 or change[i + 1] for i in range(m)]
    expected = steps[np.array(keep)]
    assert records.shape == expected.shape
    assert records.tobytes() == expected.tobytes()  # same values and signs of zeros, in time order


@pytest.fixture(scope="module")
def run(tmp_path_factory):  # noqa: ANN001, ANN201
    path = tmp_path_factory.mktemp("log") / "run.mcap"
    return (path, *write_run(path))


def test_round_trip(run) -> None:  # noqa: ANN001
    path, sc, w, results, recorded = run
    data = read_log(path)
    assert not data.truncated and data.lost is None and data.recovered_bytes == data.total_bytes
    assert data.run.scenario_toml == sc.source
    assert data.run.settings == w.settings.to_dict()
    assert data.run.prediction == {"captured": False}
    assert data.run.metadata["cagesim"]["who"] == "test"
    assert data.run.version and data.run.library.startswith("cagesim")
    assert [t.trial_id for t in data.trials] == [0, 1, 2]
    for t, res, rec in zip(data.trials, results, recorded):
        assert t.result == res  # every field but wall_time (not logged)
        assert t.result.wall_time is None
        assert t.seed == res.seed and t.start["prediction"] == "escaped" and t.start["labels"] == ["a", "b"]
        assert t.start["robots"] == w.robots.tolist()
        np.testing.assert_array_equal(t.poses, rec[:, [0, 1, 2, 3]])
        np.testing.assert_array_equal(t.wrenches, rec[:, [0, 4, 5, 6]])  # rebuilt by zero-order hold
        check_wrench_records(t.wrench_records, rec[:, [0, 4, 5, 6]])
        np.testing.assert_array_equal(t.metrics, rec[:, [0, 7, 8]])
    assert [m.data for m in data.topics["/validation/sample"]] == [{"c": [0.5, 2.0], "captured": False, "x": None}]
    assert data.topics["/validation/sample"][0].log_time == 123
    assert len(data.topics[TOPICS["trial"]]) == 6
    n_steps = sum(len(r) for r in recorded)
    n_wrench = data.message_counts[TOPICS["wrench"]]
    assert n_wrench == sum(len(t.wrench_records) for t in data.trials)
    assert n_wrench < n_steps / 3  # pulses last many steps: the topic is sparse


def test_wrench_records_are_exact_with_signed_zeros_and_nan(tmp_path: Path) -> None:
    # held values, -0.0 after 0.0, NaN and inf (logged as null, read back as NaN), a change at
    # the last step; the per-step wrenches come back exactly (signs of zeros included)
    sc = Scenario.loads(SCENARIO, path="square-two.toml")
    w = build_world(sc.polygon, sc.robots, sc.radius)
    series = [(0.0, 0.0, 0.0)] * 3 + [(-0.0, 0.0, 0.0)] * 2 + [(1.5, -2.0, 0.25)] * 4 + [(1.5, -2.0, -0.0)]
    series += [(np.nan, 1.0, 0.0)] * 3 + [(np.inf, 1.0, 0.0)] + [(3.0, 1.0, 0.0)] * 3 + [(3.0, 1.0, 7.0)]
    steps = np.array([(0.004 * i, *wr) for i, wr in enumerate(series)])
    with LogWriter(tmp_path / "w.mcap", scenario=sc, settings=w.settings, chunk_size=200) as log:
        log.begin_trial(0, 0, w, None)
        for row in steps:
            log.step(float(row[0]), (0.1, 0.2, 0.3), tuple(row[1:]), 0.0, 1.0)
        log.begin_trial(1, 1, w, None)  # a trial cut off (no end record): its last step is held anyway
        for row in steps[:5]:
            log.step(float(row[0]), (0.1, 0.2, 0.3), tuple(row[1:]), 0.0, 1.0)
    data = read_log(tmp_path / "w.mcap")
    t0, t1 = data.trials
    expected = np.where(np.isinf(steps), np.nan, steps)  # inf is written as null
    assert t0.wrenches.tobytes() == expected.tobytes()
    check_wrench_records(t0.wrench_records, expected)
    assert np.signbit(t0.wrenches[3:5, 1]).all() and not np.signbit(t0.wrenches[:3, 1]).any()
    assert t1.wrenches.tobytes() == expected[:5].tobytes()
    # trial 1 has no end record, so its last constant stretch (steps 3-4) has no hold record
    assert t1.wrench_records.tobytes() == expected[[0, 2, 3]].tobytes()


def test_adversarial_shaker_logs_every_step(tmp_path: Path) -> None:
    # the adversarial shaker's wrench changes every substep: a wrench record at every logged step
    import math

    from cagesim.physics.adversary import AdversarialShaker

    sc = Scenario.loads(SCENARIO, path="square-two.toml")
    w = build_world(sc.polygon, sc.robots, sc.radius)
    shaker = AdversarialShaker([0.5, 0.5, 0.0], [math.sqrt(0.5), math.sqrt(0.5)])
    with LogWriter(tmp_path / "adv.mcap") as log:
        rec = Recorder(log)
        run_trial(w, shaker, 0, 0.4, rec, log_every=3)
    steps = np.array(rec.steps)[:, [0, 4, 5, 6]]
    t = read_log(tmp_path / "adv.mcap").trials[0]
    np.testing.assert_array_equal(t.wrenches, steps)
    check_wrench_records(t.wrench_records, steps)
    assert len(t.wrench_records) >= len(steps) - 2  # only the initial zero may repeat


def test_timeline_trials_follow_each_other(run) -> None:  # noqa: ANN001
    path, *_ = run
    data = read_log(path)
    for prev, nxt in zip(data.trials, data.trials[1:]):
        assert nxt.t0 == pytest.approx(prev.t0 + prev.result.sim_time + TRIAL_GAP)
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        times = [m.log_time for _, _, m in make_reader(f).iter_messages(log_time_order=False) if m.log_time != 123]
    assert times == sorted(times)


def test_official_readers_validate_crcs(run) -> None:  # noqa: ANN001
    path, *_ = run
    from mcap.reader import make_reader
    from mcap.records import DataEnd
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        n = sum(1 for _ in reader.iter_messages())
        summary = reader.get_summary()
    assert summary is not None and n == summary.statistics.message_count
    with open(path, "rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)  # checks chunk and data-section CRCs
    ends = [r for r in records if isinstance(r, DataEnd)]
    assert len(ends) == 1 and ends[0].data_section_crc != 0


def test_foxglove_messages_decode_with_official_classes(run) -> None:  # noqa: ANN001
    path, sc, w, results, recorded = run
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    tfs, scenes, dynamic = [], [], []
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=[TOPICS["tf"], TOPICS["scene"]]):
            assert channel.message_encoding == "protobuf"
            if channel.topic == TOPICS["tf"]:
                assert schema.name == "foxglove.FrameTransform"
                tfs.append(FrameTransform.FromString(message.data))
            else:
                assert schema.name == "foxglove.SceneUpdate"
                scenes.append(SceneUpdate.FromString(message.data))
    with open(path, "rb") as f:  # the schema stored in the file decodes them too (what Foxglove does)
        for _, _, _, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(topics=[TOPICS["tf"]]):
            dynamic.append((msg.translation.x, msg.translation.y))
    # world → object at every logged step, plus one at each trial's start and end (issue 10:
    # the polygon is drawable at any playhead, also between logged steps and with log_every 0)
    assert len(scenes) == 3 and len(tfs) == sum(len(r) + 2 for r in recorded) == len(dynamic)
    poses = np.concatenate(
        [np.vstack([r[:1, 1:4], r[:, 1:4], [res.final_pose]]) for r, res in zip(recorded, results)]
    )
    assert len(poses) == len(tfs)
    for tf, (x, y, th) in zip(tfs, poses):
        assert (tf.parent_frame_id, tf.child_frame_id) == ("world", "object")
        assert (tf.translation.x, tf.translation.y) == (x, y)
        assert np.arctan2(tf.rotation.z, tf.rotation.w) * 2 == pytest.approx(th, abs=1e-12)
    ents = {e.id: e for e in scenes[0].entities}
    poly = ents["polygon"]
    assert poly.frame_id == "object"
    local = sc.polygon.vertices - sc.polygon.centroid
    np.testing.assert_allclose([(p.x, p.y) for p in poly.lines[0].points], local)
    rob = ents["robots"]
    assert rob.frame_id == "world" and len(rob.cylinders) == 2
    assert rob.cylinders[0].size.x == pytest.approx(2 * w.radius)
    assert [t.text for t in rob.texts] == ["a", "b"]
    # the first trial's transforms are stamped with its simulation time
    first = tfs[0].timestamp.seconds + tfs[0].timestamp.nanos * 1e-9
    assert first == 0.0


def test_log_bytes_are_deterministic(tmp_path: Path) -> None:
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    write_run(a, seeds=(5, 6), max_time=1.0)
    write_run(b, seeds=(5, 6), max_time=1.0)
    assert a.read_bytes() == b.read_bytes()


def test_decimation_and_summary_only(tmp_path: Path) -> None:
    _, w, results, _ = write_run(tmp_path / "k.mcap", seeds=(1,), log_every=10, max_time=1.0)
    t = read_log(tmp_path / "k.mcap").trials[0]
    steps = results[0].steps
    expected = 1 + steps // 10 + (1 if results[0].outcome is Outcome.ESCAPED and steps % 10 else 0)
    assert len(t.poses) == expected
    assert np.all(np.diff(t.poses[:, 0]) > 0)
    write_run(tmp_path / "s.mcap", seeds=(1, 2), log_every=0, max_time=1.0)
    data = read_log(tmp_path / "s.mcap")
    assert [len(t.poses) for t in data.trials] == [0, 0]
    assert all(t.complete for t in data.trials)
    # no step transforms, but one at each trial's start and end (the polygon stays drawable)
    assert data.message_counts.get(TOPICS["tf"], 0) == 2 * 2


def test_finished_on_exception_and_interrupt(tmp_path: Path) -> None:
    P = Polygon.from_points([(0, 0), (1, 0), (1, 1), (0, 1)])
    w = build_world(P, [(-0.1, 0.5), (1.1, 0.5)], 0.1)

    class Boom(RandomWrenchShaker):
        def __init__(self, exc: BaseException) -> None:
            super().__init__()
            self.exc = exc

        def wrench(self, world, t):  # noqa: ANN001, ANN201
            if t > 0.2:
                raise self.exc
            return super().wrench(world, t)

    for exc in (RuntimeError("boom"), KeyboardInterrupt()):
        path = tmp_path / f"{type(exc).__name__}.mcap"
        with pytest.raises(type(exc)):
            with LogWriter(path) as log:
                run_trial(w, RandomWrenchShaker(), 0, 0.5, log, trial_id=0)
                run_trial(w, Boom(exc), 1, 5.0, log, trial_id=1)
        data = read_log(path)
        assert not data.truncated  # footer written
        assert [t.complete for t in data.trials] == [True, False]
        assert len(data.trials[1].poses) > 0


def test_not_mcap_and_empty(tmp_path: Path) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"hello, this is not a log at all")
    with pytest.raises(NotMcapError):
        read_log(junk)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    data = read_log(empty)
    assert data.truncated and data.trials == () and data.recovered_bytes == 0
    with pytest.raises(FileNotFoundError):
        read_log(tmp_path / "missing.mcap")


def test_a_flipped_byte_in_a_chunk_is_corrupt_not_truncated(run, tmp_path: Path) -> None:  # noqa: ANN001
    """Issue 20: one flipped byte in the middle of the file is "corrupt (CRC mismatch) at byte N"
    (the chunk holding it), not a file cut short."""
    path, *_ = run
    raw = bytearray(path.read_bytes())
    middle = len(raw) // 2
    raw[middle] ^= 0x10
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(raw))
    with pytest.raises(CorruptLogError, match=r"corrupt \(CRC mismatch\) at byte \d+: the chunk record") as err:
        read_log(bad)
    assert err.value.kind == "CRC mismatch" and err.value.offset <= middle < err.value.end
    assert str(err.value).startswith(f"{bad}: corrupt (CRC mismatch) at byte {err.value.offset}: ")


@settings(deadline=None, max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(where=st.floats(0.0, 1.0, exclude_max=True), bit=st.integers(0, 7))
def test_one_flipped_bit_anywhere_is_named(run, tmp_path: Path, where: float, bit: int) -> None:  # noqa: ANN001
    """Whatever byte is altered (chunks, attachments, metadata, index, footer, either magic),
    the reader refuses the file with the bytes that hold the alteration; never a silent read."""
    path, *_ = run
    raw = bytearray(path.read_bytes())
    pos = int(where * len(raw))
    raw[pos] ^= 1 << bit
    bad = tmp_path / "flipped.mcap"
    bad.write_bytes(bytes(raw))
    with pytest.raises(CorruptLogError) as err:
        read_log(bad)
    e = err.value
    assert e.kind in ("CRC mismatch", "bad magic") and e.offset <= pos < e.end, (pos, str(e))


@pytest.mark.parametrize("pos", [0, 3, -1, -8, -20, -37])
def test_flips_at_the_ends_are_named_exactly(run, tmp_path: Path, pos: int) -> None:  # noqa: ANN001
    """The magics and the footer: both magics give the exact byte; the footer its record."""
    path, *_ = run
    raw = bytearray(path.read_bytes())
    at = pos % len(raw)
    raw[at] ^= 0x01
    bad = tmp_path / "ends.mcap"
    bad.write_bytes(bytes(raw))
    with pytest.raises(CorruptLogError) as err:
        read_log(bad)
    assert err.value.offset <= at < err.value.end
    if pos in (0, 3, -1, -8):
        assert err.value.kind == "bad magic" and err.value.offset == at


def test_cut_short_after_a_flip_is_still_corrupt(run, tmp_path: Path) -> None:  # noqa: ANN001
    """A chunk failing its own CRC is corrupt even in a file that was also cut short."""
    path, *_ = run
    full = read_log(path)
    raw = bytearray(path.read_bytes())
    chunks = [start for opcode, start, _e, _b in _records(bytes(raw))[0] if opcode == Opcode.CHUNK]
    raw[chunks[0] + 80] ^= 0x04
    bad = tmp_path / "both.mcap"
    bad.write_bytes(bytes(raw[: chunks[-1] + 10]))
    with pytest.raises(CorruptLogError, match=f"at byte {chunks[0]}: "):
        read_log(bad)
    short = tmp_path / "short.mcap"  # the same cut without the flip: truncated, read to the last complete chunk
    short.write_bytes(path.read_bytes()[: chunks[-1] + 10])
    data = read_log(short)
    assert data.truncated and data.recovered_bytes == chunks[-1] and "needs" in (data.lost or "")
    assert [t.trial_id for t in data.trials] == [t.trial_id for t in full.trials][: len(data.trials)] and data.trials


def test_review_says_corrupt_on_one_line(run, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    """`cagesim review` of a flipped byte: exit 2, one line "corrupt (CRC mismatch) at byte N"."""
    from cagesim.cli.main import main

    path, *_ = run
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 2] ^= 0x10
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(raw))
    capsys.readouterr()
    assert main(["review", str(bad)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1, err
    assert "corrupt (CRC mismatch) at byte " in err and "truncated" not in err
    short = tmp_path / "short.mcap"
    short.write_bytes(path.read_bytes()[: len(raw) // 2])
    assert main(["review", str(short)]) == 0
    assert "truncated" in capsys.readouterr().out


@settings(deadline=None, max_examples=40, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fraction=st.floats(0.0, 1.0))
def test_truncated_anywhere(run, tmp_path: Path, fraction: float) -> None:  # noqa: ANN001
    path, *_ = run
    raw = path.read_bytes()
    full = read_log(path)
    cut = int(fraction * len(raw))
    short = tmp_path / "short.mcap"
    short.write_bytes(raw[:cut])
    data = read_log(short)
    assert data.truncated == (cut < len(raw))
    assert data.recovered_bytes <= cut
    if data.truncated:
        assert data.lost and f"{cut - data.recovered_bytes} of {cut} bytes" in data.lost
    for t in data.trials:  # whatever survived is exactly what was written
        ref = full.trial(t.trial_id)
        if t.complete:
            assert t.result == ref.result
        np.testing.assert_array_equal(t.poses, ref.poses[: len(t.poses)])
        # a step's wrench record precedes its metrics record, so the held wrenches survive too
        np.testing.assert_array_equal(t.wrenches, ref.wrenches[: len(t.wrenches)])
    if cut > len(raw) // 2:
        assert data.run.scenario_toml == full.run.scenario_toml  # attachments come first
        assert len(data.trials) >= 1


def test_trial_records_are_json_with_schema(run) -> None:  # noqa: ANN001
    path, *_ = run
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=[TOPICS["trial"], TOPICS["metrics"]]):
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            json.loads(schema.data)
            json.loads(message.data)


def test_foxglove_layout_uses_logged_topics() -> None:
    from cagesim.cli.paths import REPO_ROOT

    layout = json.loads((REPO_ROOT / "foxglove" / "cagesim-layout.json").read_text())
    topics = set(TOPICS.values())
    for panel_id, cfg in layout["configById"].items():
        for p in cfg.get("paths", []):
            topic, field_name = p["value"].split(".", 1)
            assert topic in topics, panel_id
            if topic == TOPICS["metrics"]:
                assert field_name in {"x", "y", "theta", "penetration", "kinetic_energy"}
        for t in cfg.get("topics", {}):
            assert t in topics
    assert TOPICS["scene"] in layout["configById"]["3D!cagesim"]["topics"]


@settings(deadline=None, max_examples=40)
@given(junk=st.binary(max_size=400))
def test_garbage_after_magic_never_crashes(tmp_path_factory, junk: bytes) -> None:  # noqa: ANN001
    from cagesim.logs.format import MAGIC

    p = tmp_path_factory.mktemp("junk") / "j.mcap"
    p.write_bytes(MAGIC + junk)
    try:
        data = read_log(p)
    except CorruptLogError as exc:  # a whole record that does not decode: an alteration, named
        assert len(MAGIC) <= exc.offset < exc.end <= len(MAGIC) + len(junk)
        return
    assert data.truncated and data.recovered_bytes <= len(MAGIC) + len(junk)


@settings(deadline=None, max_examples=60)
@given(
    ns=st.integers(0, 10**15),
    x=st.floats(allow_nan=False, allow_infinity=False),
    y=st.sampled_from([0.0, -0.0, 1.5, -2.25e-300]),
    th=st.floats(-50, 50),
)
def test_fast_frame_transform_encoding_matches_official(ns: int, x: float, y: float, th: float) -> None:
    from cagesim.logs.scene import FrameTransformEncoder, frame_transform

    enc = FrameTransformEncoder()
    enc.encode(123, 1.0, 2.0, 3.0)  # reused object: earlier values must not leak
    assert enc.encode(ns, x, y, th) == frame_transform(ns, x, y, th).SerializeToString()


def test_polygon_mesh_is_computed_once_per_polygon_and_fills_it(tmp_path: Path, monkeypatch) -> None:  # noqa: ANN001
    """The scene's fill is triangulated once per polygon object for the process (not per writer),
    and each polygon gets its own fill: the triangles' areas sum to the polygon's area (shoelace)."""
    import gc

    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from mcap.reader import make_reader

    import analytic.decompose as decompose

    calls = []
    real = decompose.triangulate
    monkeypatch.setattr(decompose, "triangulate", lambda P: calls.append(P.n) or real(P))

    def fill_area(path: Path) -> list[float]:
        out = []
        with open(path, "rb") as f:
            for _, _, message in make_reader(f).iter_messages(topics=[TOPICS["scene"]]):
                ent = {e.id: e for e in SceneUpdate.FromString(message.data).entities}["polygon"]
                p = np.array([(q.x, q.y) for q in ent.triangles[0].points]).reshape(-1, 3, 2)
                e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
                out.append(float((0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])).sum()))
        return out

    def shoelace(P: Polygon) -> float:
        x, y = P.vertices.T
        return 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum())

    for i, pts in enumerate([[(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], [(0, 0), (3, 0), (3, 1), (0, 1)]] * 2):
        P = Polygon.from_points(pts)  # a new object each time (the previous one may have its id)
        w = build_world(P, [(-0.1, 0.5)], 0.1)
        for j in range(2):  # two writers, two trials each, one polygon
            path = tmp_path / f"m{i}{j}.mcap"
            with LogWriter(path) as log:
                for k in range(2):
                    run_trial(w, RandomWrenchShaker(), k, 0.05, log, trial_id=k, log_every=0)
            assert fill_area(path) == pytest.approx([shoelace(P)] * 2, rel=1e-12)
        del P, w
        gc.collect()
    assert calls == [6, 4, 6, 4]  # once per polygon object, not per writer or trial
