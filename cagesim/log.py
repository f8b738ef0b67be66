"""MCAP run logs: one file per run, Foxglove topics for viewing, JSON topics for the project.

Layout of a log (``LogWriter`` writes it, :func:`read_log` reads it back)::

    attachments   scenario.toml (the scenario's TOML text), settings.json (PhysicsSettings),
                  prediction.json (the analytic prediction, if any), capture_region.json
                  (outline rings of the analytic capture region, if computed)
    metadata      "cagesim": version, scenario name and path, log_every, format version
                  plus any ``metadata=`` / :meth:`LogWriter.add_metadata` records
    /cagesim/scene    foxglove.SceneUpdate (protobuf) at every trial start: entity "polygon"
                      drawn in frame "object", entity "robots" (discs) in frame "world";
                      entity "capture_region" (outlines, frame "world") once, if computed
    /cagesim/tf       foxglove.FrameTransform (protobuf) world → object, every logged step
    /cagesim/trial    JSON {"event": "start", trial, seed, t0, polygon, robots, radius, shaker, ...info}
                      and {"event": "end", trial, result: TrialResult.to_dict()}
    /cagesim/wrench   JSON {trial, t, fx, fy, torque}: the wrench of the logged steps, written only
                      when it changes (see "Wrench records" below)
    /cagesim/metrics  JSON {trial, t, x, y, theta, penetration, kinetic_energy}
    other topics      JSON written with :meth:`LogWriter.write_json` (validation samples, reports)

Encoding choice: Foxglove's own schemas are protobuf (the official
``foxglove-schemas-protobuf`` classes, schemas registered as FileDescriptorSets the
way ``mcap-protobuf-support`` does), so Foxglove renders the scene with no setup.
The project's topics are JSON with a JSON Schema (``message_encoding="json"``):
self-describing, readable with any MCAP tool, plottable in Foxglove, and they can
evolve without regenerating code. Floats are written with ``repr`` (exact round trip).

Wrench records: the wrench a logged step carries is the one applied during the step's
last substep (what :func:`cagesim.trial.run_trial` hands :meth:`LogWriter.step`; the
trial's initial state carries zero). The shakers' wrenches are piecewise constant
(:class:`~cagesim.shakers.RandomWrenchShaker` holds each pulse for many steps), so a
``/cagesim/wrench`` message is written only at a logged step whose wrench differs from
the previous logged step's (``!=`` on a component, or a zero that changed sign: ``-0.0``
is a change from ``0.0``; NaN always counts as a change) — the first
logged step of a trial always — and means "the logged steps carry this wrench from
``t`` on, until the next message". Just before a change, and at the trial's end, the
last logged step that held the old value is written too (the *hold* record), so the
messages are exactly the corners of the per-step wrench curve and a line plot of the
topic (Foxglove's Plot panel) draws the same curve as when every step was written.
:func:`read_log` rebuilds the per-step ``TrialLog.wrenches`` by zero-order hold onto the
logged step times (the ``/cagesim/metrics`` times): the same array as when every step
was written. It is a record of the sampled series, not of every change between logged
steps (with ``--log-every K`` a pulse shorter than K steps may fall between samples,
as before). A shaker whose wrench changes every substep (the adversarial one) gets a
message at every logged step. Format 1 files (a message at every logged step) read the
same way.

Timeline: message times (``log_time`` and the Foxglove timestamps) are the trial's
simulation time plus the trial's start offset ``t0``; trials follow one another,
each starting ``TRIAL_GAP`` time units after the previous one ended. One time unit
is one second on the Foxglove timeline.

Durability: chunks are small (``chunk_size``, 64 KiB by default) and zstd-compressed;
the chunk in progress is closed at the end of every trial, and :meth:`LogWriter.finish`
runs on every exit path of the ``with`` block (exceptions and Ctrl-C too). A process
killed mid-run loses only the chunk in progress; :func:`read_log` reads such a file
up to its last complete record and reports what was lost.

Determinism: nothing depends on the wall clock — wall time is not logged unless
``timing=True`` — so the same run gives a byte-identical file.
"""

from __future__ import annotations

import io
import itertools
import json
import math
import struct
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    Message,
    MessageIndex,
    Metadata,
    Schema,
)
from mcap.stream_reader import breakup_chunk
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from .console import to_jsonable
from .scene import FrameTransformEncoder, region_update, scene_update
from .trial import TrialResult

__all__ = [
    "LogWriter",
    "read_log",
    "LogData",
    "RunInfo",
    "TrialLog",
    "JsonMessage",
    "LogError",
    "NotMcapError",
    "TOPICS",
    "TRIAL_GAP",
]

#: Format version written in the "cagesim" metadata record.
FORMAT_VERSION = "2"  # 2: /cagesim/wrench only when the wrench changes (1: every logged step)
#: Time units between the end of one trial and the start of the next on the timeline.
TRIAL_GAP = 1.0
MAGIC = b"\x89MCAP0\r\n"

TOPICS = {
    "scene": "/cagesim/scene",
    "tf": "/cagesim/tf",
    "trial": "/cagesim/trial",
    "wrench": "/cagesim/wrench",
    "metrics": "/cagesim/metrics",
}

_NUM = {"type": "number"}
_SCHEMAS: dict[str, dict[str, Any]] = {
    TOPICS["trial"]: {
        "title": "cagesim.Trial",
        "description": "Trial start (seed, robots, prediction) and end (outcome and metrics) records",
        "type": "object",
        "properties": {"event": {"type": "string", "enum": ["start", "end"]}, "trial": {"type": "integer"}},
        "required": ["event", "trial"],
    },
    TOPICS["wrench"]: {
        "title": "cagesim.Wrench",
        "description": (
            "Wrench at the centroid (world frame) applied during the last substep of the logged step at t; "
            "written only when it differs from the previous logged step's (and at the last step before a "
            "change and at trial end): the logged steps carry it from t until the next message"
        ),
        "type": "object",
        "properties": {"trial": {"type": "integer"}, "t": _NUM, "fx": _NUM, "fy": _NUM, "torque": _NUM},
    },
    TOPICS["metrics"]: {
        "title": "cagesim.Metrics",
        "description": "Pose, deepest penetration and kinetic energy at the end of the step",
        "type": "object",
        "properties": {
            "trial": {"type": "integer"},
            "t": _NUM,
            "x": _NUM,
            "y": _NUM,
            "theta": _NUM,
            "penetration": _NUM,
            "kinetic_energy": _NUM,
        },
    },
}


class LogError(ValueError):
    """A log cannot be read (the message says why)."""


class NotMcapError(LogError):
    """The input is not an MCAP file (bad magic)."""


def _num(v: float) -> str:
    """A float as exact JSON (``repr``), ``null`` when not finite."""
    return repr(float(v)) if math.isfinite(v) else "null"


#: A Message record's head: opcode, record length (22 + data), channel id, sequence, log time, publish time.
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")


class _PackedMessageIndex(MessageIndex):
    """A chunk's MessageIndex record written with one ``struct.pack`` for all its (time, offset)
    pairs instead of two calls per message (mcap's ``MessageIndex.write``); same bytes."""

    def write(self, stream: Any) -> None:
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        n = len(self.records)
        stream.write4(n * 16)
        if n:
            stream.write(struct.pack(f"<{2 * n}Q", *itertools.chain.from_iterable(self.records)))
        stream.finish_record()


class _MessageAppender:
    """Append Message records to an ``mcap.writer.Writer``'s open chunk at a fraction of the cost
    of ``Writer.add_message`` (about 3 µs per message in mcap 1.6, the bulk of a logged step).

    It does exactly what ``Writer.add_message`` does on a chunked writer — the same file
    statistics, the same chunk message index entries and time range, the same record
    bytes (one pre-compiled ``struct`` head instead of five packs, a placeholder and two
    seeks), and the same "close the chunk once it exceeds ``chunk_size``" check after
    every message; the chunk's message indices of its channels are
    :class:`_PackedMessageIndex` (written in one pack). Files are byte-identical to the
    public path's (tested). It
    reaches into the writer's private state, so :meth:`bind` checks that state is there
    and returns None otherwise (another mcap version): callers then use ``add_message``.
    """

    __slots__ = ("_stats", "_chunk", "_limit", "_finalize")

    def __init__(self, stats: Any, chunk: Any, limit: int, finalize: Any) -> None:
        self._stats, self._chunk, self._limit, self._finalize = stats, chunk, limit, finalize

    @classmethod
    def bind(cls, writer: Writer) -> "_MessageAppender | None":
        try:
            stats = writer._Writer__statistics  # type: ignore[attr-defined]
            chunk = writer._Writer__chunk_builder  # type: ignore[attr-defined]
            limit = int(writer._Writer__chunk_size)  # type: ignore[attr-defined]
            finalize = writer._Writer__maybe_finalize_chunk  # type: ignore[attr-defined]
        except AttributeError:
            return None
        needed = (
            (stats, ("message_count", "message_start_time", "message_end_time", "channel_message_counts")),
            (chunk, ("num_messages", "message_start_time", "message_end_time", "message_indices", "record_writer")),
        )
        if chunk is None or Opcode.MESSAGE != 0x05 or not all(hasattr(o, a) for o, names in needed for a in names):
            return None
        if not hasattr(chunk.record_writer, "_buffer"):
            return None
        return cls(stats, chunk, limit, finalize)

    def add_step(self, ns: int, items: Sequence[tuple[int, bytes]]) -> None:
        """:meth:`add` of the messages of a logged step (all at ``ns``), in one write when the
        chunk cannot close before the last of them (it closes only after a message that takes
        it past the limit) and every channel already has an index in the chunk."""
        chunk = self._chunk
        buf = chunk.record_writer._buffer
        pos = buf.tell()
        head = _MESSAGE_HEAD.pack
        indices = chunk.message_indices
        records = []
        offsets = []
        last = p = pos
        for ch, data in items:
            index = indices.get(ch)
            if not index:
                break
            rec = head(0x05, 22 + len(data), ch, 0, ns, ns) + data
            records.append(rec)
            offsets.append((index, p))
            last = p
            p += len(rec)
        if last > self._limit or len(records) != len(items):  # a chunk boundary or a new index: one by one
            self.add(ns, items)
            return
        n = len(items)
        stats = self._stats
        if stats.message_count == 0 or ns < stats.message_start_time:
            stats.message_start_time = ns
        if ns > stats.message_end_time:
            stats.message_end_time = ns
        counts = stats.channel_message_counts
        for ch, _ in items:
            counts[ch] += 1
        stats.message_count += n
        if ns < chunk.message_start_time:  # the chunk has messages (its indices exist)
            chunk.message_start_time = ns
        if ns > chunk.message_end_time:
            chunk.message_end_time = ns
        for index, off in offsets:
            index.records.append((ns, off))
        chunk.num_messages += n
        buf.write(b"".join(records))
        if buf.tell() > self._limit:
            self._finalize()

    def add(self, ns: int, items: Sequence[tuple[int, bytes]]) -> None:
        """Append ``(channel id, data)`` messages, all with log and publish time ``ns`` (sequence 0)."""
        stats, chunk, limit, head = self._stats, self._chunk, self._limit, _MESSAGE_HEAD.pack
        counts = stats.channel_message_counts
        for ch, data in items:
            # Writer.add_message: statistics
            if stats.message_count == 0 or ns < stats.message_start_time:
                stats.message_start_time = ns
            if ns > stats.message_end_time:
                stats.message_end_time = ns
            counts[ch] += 1
            stats.message_count += 1
            # ChunkBuilder.add_message: time range, message index, record
            if chunk.num_messages == 0 or ns < chunk.message_start_time:
                chunk.message_start_time = ns
            if ns > chunk.message_end_time:
                chunk.message_end_time = ns
            index = chunk.message_indices.get(ch)
            if not index:
                index = chunk.message_indices[ch] = _PackedMessageIndex(channel_id=ch, records=[])
            buf = chunk.record_writer._buffer  # replaced whenever a chunk is closed
            index.records.append((ns, buf.tell()))
            chunk.num_messages += 1
            buf.write(head(0x05, 22 + len(data), ch, 0, ns, ns) + data)
            if buf.tell() > limit:  # Writer.__maybe_finalize_chunk
                self._finalize()


class LogWriter:
    """Write one run to an MCAP file.

    Parameters
    ----------
    path : str or Path
        Output file (parent folders are created).
    scenario : cagesim.Scenario, optional
        Its TOML text is attached (``scenario.toml``); name and path go to metadata.
    settings : PhysicsSettings or mapping, optional
        Attached as ``settings.json``.
    prediction : JSON-ready object, optional
        The analytic prediction of the run, attached as ``prediction.json``.
    metadata : mapping of str to str, optional
        Extra key/values in the "cagesim" metadata record.
    chunk_size : int
        Uncompressed bytes per chunk (default 64 KiB; the mcap default of 1 MiB would
        keep up to a megabyte in memory only).
    timing : bool
        Also log each trial's wall time in its end record (makes files non-reproducible).
    log_every : int
        Recorded in the metadata (the decimation the caller uses in :func:`run_trial`).

    Use as a context manager; :meth:`finish` also runs when the block raises or is
    interrupted. Methods :meth:`begin_trial`, :meth:`step`, :meth:`end_trial` are what
    :func:`cagesim.trial.run_trial` calls; :meth:`write_json`, :meth:`add_attachment`
    and :meth:`add_metadata` serve other writers (validation campaigns).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        scenario: Any = None,
        settings: Any = None,
        prediction: Any = None,
        metadata: Mapping[str, str] | None = None,
        chunk_size: int = 64 * 1024,
        timing: bool = False,
        log_every: int | None = None,
    ) -> None:
        from . import __version__

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")
        self._finished = False
        self.timing = bool(timing)
        try:
            self._w = Writer(
                self._file, chunk_size=int(chunk_size), compression=CompressionType.ZSTD, enable_data_crcs=True
            )
            self._w.start(profile="", library=f"cagesim {__version__}")
            self._channels: dict[str, int] = {}
            self._json_schema_ids: dict[str, int] = {}
            scene_schema = self._protobuf_schema(SceneUpdate)
            tf_schema = self._protobuf_schema(FrameTransform)
            self._scene = self._w.register_channel(TOPICS["scene"], "protobuf", scene_schema)
            self._tf = self._w.register_channel(TOPICS["tf"], "protobuf", tf_schema)
            for key in ("trial", "wrench", "metrics"):
                self._json_channel(TOPICS[key])
            self._trial_ch = self._channels[TOPICS["trial"]]
            self._wrench_ch = self._channels[TOPICS["wrench"]]
            self._metrics_ch = self._channels[TOPICS["metrics"]]
            meta = {"version": str(__version__), "format": FORMAT_VERSION}
            if log_every is not None:
                meta["log_every"] = str(int(log_every))
            if scenario is not None:
                meta["scenario"] = str(getattr(scenario, "name", ""))
                if getattr(scenario, "path", None):
                    meta["scenario_path"] = str(scenario.path)
                if getattr(scenario, "source", ""):
                    self.add_attachment("scenario.toml", scenario.source, "application/toml")
            meta.update({str(k): str(v) for k, v in (metadata or {}).items()})
            self.add_metadata("cagesim", meta)
            if settings is not None:
                data = settings.to_dict() if hasattr(settings, "to_dict") else dict(settings)
                self.add_attachment("settings.json", json.dumps(to_jsonable(data), indent=1), "application/json")
            if prediction is not None:
                self.add_attachment("prediction.json", json.dumps(to_jsonable(prediction), indent=1), "application/json")
            self._w.flush()  # schemas and channels in the first chunk, on disk now
        except BaseException:
            self._file.close()
            raise
        self._tf_encoder = FrameTransformEncoder()
        self._appender = _MessageAppender.bind(self._w)
        self._mesh: tuple[Any, np.ndarray, list[tuple[int, int, int]]] | None = None
        self._step_formats = ("", "")
        self._next_t0_ns = 0
        self._t0_ns = 0
        self._trial: int | None = None
        self._trial_seq = 0
        # wrench of the previous logged step of the trial: None at trial start, else
        # (fx, fy, torque), its t, its ns, and whether its /cagesim/wrench message was written
        self._wrench_prev: tuple[float, float, float] | None = None
        self._wrench_prev_t = 0.0
        self._wrench_prev_ns = 0
        self._wrench_prev_written = True

    # ------------------------------------------------------------ registration
    def _protobuf_schema(self, cls: Any) -> int:
        fds = build_file_descriptor_set(cls)
        return self._w.register_schema(cls.DESCRIPTOR.full_name, "protobuf", fds.SerializeToString())

    def _json_channel(self, topic: str, schema: Mapping[str, Any] | None = None) -> int:
        if topic not in self._channels:
            spec = dict(schema) if schema is not None else _SCHEMAS.get(topic, {"type": "object"})
            name = str(spec.get("title", topic.strip("/").replace("/", ".")))
            sid = self._w.register_schema(name, "jsonschema", json.dumps(spec, sort_keys=True).encode())
            self._channels[topic] = self._w.register_channel(topic, "json", sid)
        return self._channels[topic]

    # --------------------------------------------------------------- generic
    def write_json(self, topic: str, obj: Any, log_time_ns: int, *, schema: Mapping[str, Any] | None = None) -> None:
        """Write one JSON message on ``topic`` at ``log_time_ns`` (registered on first use).

        ``obj`` goes through :func:`cagesim.console.to_jsonable` (numpy, enums, dataclasses,
        NaN → null). ``schema`` (a JSON Schema) is used when the topic is new.
        """
        ch = self._json_channel(topic, schema)
        data = json.dumps(to_jsonable(obj), separators=(",", ":"), allow_nan=False).encode()
        self._w.add_message(ch, int(log_time_ns), data, int(log_time_ns))

    def add_attachment(self, name: str, data: bytes | str, media_type: str = "application/octet-stream") -> None:
        """Attach a file (written immediately, outside chunks)."""
        raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
        self._w.add_attachment(0, 0, name, media_type, raw)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Add a metadata record (string keys and values)."""
        self._w.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def add_region(self, rings: Sequence[Any], description: str = "") -> None:
        """Store the analytic capture region: attachment ``capture_region.json`` and an entity
        ``capture_region`` on ``/cagesim/scene`` (world frame) at the next trial's start time.

        ``rings`` are ``(m, 2)`` closed outlines (exteriors and holes) in world coordinates.
        """
        rings = [np.asarray(r, dtype=float).reshape(-1, 2) for r in rings]
        doc = {"rings": [r.tolist() for r in rings], "description": description}
        self.add_attachment("capture_region.json", json.dumps(to_jsonable(doc)), "application/json")
        ns = self._next_t0_ns
        self._w.add_message(self._scene, ns, region_update(rings, ns).SerializeToString(), ns)

    def flush(self) -> None:
        """Close the chunk in progress and flush the file to the OS."""
        self._w.flush()

    @property
    def next_start_ns(self) -> int:
        """Timeline time (ns) at which the next trial will start."""
        return self._next_t0_ns

    # --------------------------------------------------------------- trials
    def _polygon_mesh(self, P: Any) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
        """``V − centroid`` and the triangulation of polygon ``P`` (:func:`_polygon_mesh`)."""
        cached = self._mesh
        if cached is not None and cached[0] is P:
            return cached[1], cached[2]
        local, tris = _polygon_mesh(P)
        self._mesh = (P, local, tris)
        return local, tris

    def begin_trial(
        self, trial_id: int, seed: int, world: Any, shaker: Any = None, info: Mapping[str, Any] | None = None
    ) -> None:
        """Start record and scene (robots, polygon) of a trial at the next free timeline slot."""
        self._t0_ns = self._next_t0_ns
        self._trial = int(trial_id)
        k = self._trial
        self._step_formats = (  # the per-step JSON records, trial id filled in, floats as %r (= repr)
            '{"trial":%d,"t":%%r,"fx":%%r,"fy":%%r,"torque":%%r}' % k,
            '{"trial":%d,"t":%%r,"x":%%r,"y":%%r,"theta":%%r,"penetration":%%r,"kinetic_energy":%%r}' % k,
        )
        self._wrench_prev = None
        self._wrench_prev_written = True
        P = world.polygon
        local, tris = self._polygon_mesh(P)
        labels = _robot_labels(len(world.robots), info)
        update = scene_update(local, tris, world.robots, world.radius, self._t0_ns, labels)
        self._w.add_message(self._scene, self._t0_ns, update.SerializeToString(), self._t0_ns)
        record: dict[str, Any] = {
            "event": "start",
            "trial": int(trial_id),
            "seed": int(seed),
            "t0": self._t0_ns / 1e9,
            "polygon": P.vertices.tolist(),
            "robots": np.asarray(world.robots).tolist(),
            "radius": float(world.radius),
            "initial_pose": list(world.pose()),
        }
        if shaker is not None and hasattr(shaker, "params"):
            record["shaker"] = shaker.params()
        for k, v in (info or {}).items():
            record.setdefault(k, v)
        self.write_json(TOPICS["trial"], record, self._t0_ns)

    def step(
        self,
        t: float,
        pose: tuple[float, float, float],
        wrench: tuple[float, float, float],
        penetration: float,
        kinetic_energy: float,
    ) -> None:
        """Log one step at time ``t``: the transform world → object, the metrics, and the wrench
        when it differs from the previous logged step's (module docstring, "Wrench records")."""
        ns = self._t0_ns + int(round(t * 1e9))
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        t, fx, fy, tq = float(t), float(wrench[0]), float(wrench[1]), float(wrench[2])
        pen, ke = float(penetration), float(kinetic_energy)
        tf = self._tf_encoder.encode(ns, x, y, th)
        wrench_fmt, metrics_fmt = self._step_formats
        w = (fx, fy, tq)
        prev = self._wrench_prev
        changed = prev is None or w != prev or (0.0 in w and _zero_signs(w) != _zero_signs(prev))
        if math.isfinite(t + x + y + th + pen + ke):  # all finite: %r is repr, exact JSON
            me = (metrics_fmt % (t, x, y, th, pen, ke)).encode()
        else:  # NaN/inf as null
            me = (metrics_fmt.replace("%r", "%s") % tuple(map(_num, (t, x, y, th, pen, ke)))).encode()
        if changed:
            if prev is not None and not self._wrench_prev_written:
                self._write_hold()
            items: tuple[tuple[int, bytes], ...] = (
                (self._tf, tf),
                (self._wrench_ch, self._wrench_record(t, w)),
                (self._metrics_ch, me),
            )
        else:
            items = ((self._tf, tf), (self._metrics_ch, me))
        self._wrench_prev, self._wrench_prev_t, self._wrench_prev_ns = w, t, ns
        self._wrench_prev_written = changed
        if self._appender is not None:
            self._appender.add_step(ns, items)
        else:
            for ch, data in items:
                self._w.add_message(ch, ns, data, ns)

    def _wrench_record(self, t: float, w: tuple[float, float, float]) -> bytes:
        fmt = self._step_formats[0]
        fx, fy, tq = w
        if math.isfinite(t + fx + fy + tq):
            return (fmt % (t, fx, fy, tq)).encode()
        return (fmt.replace("%r", "%s") % tuple(map(_num, (t, fx, fy, tq)))).encode()

    def _write_hold(self) -> None:
        """The wrench message of the previous logged step (its value, time and log time), which
        was not written because it repeated the one before: the end of a constant stretch."""
        assert self._wrench_prev is not None
        ns = self._wrench_prev_ns
        data = self._wrench_record(self._wrench_prev_t, self._wrench_prev)
        if self._appender is not None:
            self._appender.add(ns, ((self._wrench_ch, data),))
        else:
            self._w.add_message(self._wrench_ch, ns, data, ns)
        self._wrench_prev_written = True

    def end_trial(self, result: TrialResult) -> None:
        """End record with the result (after the hold record of the last logged step's wrench, if
        it was not written); closes the chunk so the trial is on disk."""
        if self._wrench_prev is not None and not self._wrench_prev_written:
            self._write_hold()
        self._wrench_prev = None
        ns = self._t0_ns + int(round(result.sim_time * 1e9))
        record = {"event": "end", "trial": int(result.trial_id), "result": result.to_dict(wall_time=self.timing)}
        self.write_json(TOPICS["trial"], record, ns)
        self._next_t0_ns = ns + int(round(TRIAL_GAP * 1e9))
        self._trial = None
        self._w.flush()

    # -------------------------------------------------------------- closing
    def finish(self) -> None:
        """Write the summary and close the file (idempotent)."""
        if self._finished:
            return
        self._finished = True
        try:
            self._w.finish()
        finally:
            self._file.close()

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.finish()


#: Meshes of live polygons, by ``id``: (weak reference to the polygon, V − centroid, triangles).
_MESHES: dict[int, tuple[Any, np.ndarray, list[tuple[int, int, int]]]] = {}


def _polygon_mesh(P: Any) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """``V − centroid`` (read-only) and the triangulation (indices into ``P.vertices``) of polygon
    ``P``, computed once per polygon object for the whole process: polygons are immutable, and
    the writers of one process (a run's trials, a campaign's files) usually share one. The
    entry goes when the polygon is garbage-collected."""
    entry = _MESHES.get(id(P))
    if entry is not None and entry[0]() is P:
        return entry[1], entry[2]
    from analytic.decompose import triangulate

    local = P.vertices - P.centroid
    local.setflags(write=False)
    strict = np.flatnonzero(P.turns != 0)
    tris = [(int(strict[i]), int(strict[j]), int(strict[k])) for i, j, k in triangulate(P)]
    key = id(P)
    try:
        ref = weakref.ref(P, lambda _r, key=key: _MESHES.pop(key, None))
    except TypeError:  # not weakly referenceable: no process-wide cache
        return local, tris
    _MESHES[key] = (ref, local, tris)
    return local, tris


def _zero_signs(w: tuple[float, float, float]) -> tuple[float, float, float]:
    """Signs of the components (``copysign``): tells ``-0.0`` from ``0.0``, which ``==`` does not."""
    return (math.copysign(1.0, w[0]), math.copysign(1.0, w[1]), math.copysign(1.0, w[2]))


def _robot_labels(k: int, info: Mapping[str, Any] | None) -> list[str]:
    if info and isinstance(info.get("labels"), list):
        return [str(s) for s in info["labels"]][:k]
    return [str(i) for i in range(k)]


# ======================================================================= reading
@dataclass(frozen=True)
class JsonMessage:
    """One decoded JSON message: ``log_time`` (ns on the timeline) and ``data``."""

    log_time: int
    data: Any


@dataclass(frozen=True)
class TrialLog:
    """One trial as logged.

    Attributes
    ----------
    trial_id : int
    seed : int or None
    start : dict
        The start record (robots, radius, t0, shaker, and any ``info`` fields: ``c``,
        ``prediction``, ``labels``...).
    result : TrialResult or None
        None when the log ends before the trial's end record (crash, truncation).
    poses : (m, 4) float
        ``t, x, y, θ`` of the logged steps (t: trial simulation time).
    wrenches : (m, 4) float
        ``t, fx, fy, torque`` of every logged step (the ``poses`` times): the wrench records
        held onto the steps (zero-order hold; NaN for a step before any wrench record).
    metrics : (m, 3) float
        ``t, penetration, kinetic_energy``.
    wrench_records : (k, 4) float
        ``t, fx, fy, torque`` of the ``/cagesim/wrench`` messages as logged (only where the
        wrench changes, plus hold records; every step in format 1 files).
    """

    trial_id: int
    seed: int | None
    start: dict[str, Any]
    result: TrialResult | None
    poses: np.ndarray
    wrenches: np.ndarray
    metrics: np.ndarray
    wrench_records: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    @property
    def complete(self) -> bool:
        return self.result is not None

    @property
    def t0(self) -> float:
        """Start of the trial on the log's timeline (time units)."""
        return float(self.start.get("t0", 0.0))


@dataclass(frozen=True)
class RunInfo:
    """What the run was: header, metadata and attachments.

    Attributes
    ----------
    library, profile : str
        From the MCAP header.
    metadata : dict of str to dict of str
    attachments : dict of str to bytes
    scenario_toml : str or None
    settings : dict or None
    prediction : object or None
    version : str or None
        cagesim version that wrote the file.
    """

    library: str = ""
    profile: str = ""
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    scenario_toml: str | None = None
    settings: dict[str, Any] | None = None
    prediction: Any = None
    version: str | None = None
    #: Outline rings of the capture region ((m, 2) lists), when the log stores one.
    region: list[list[list[float]]] | None = None


@dataclass(frozen=True)
class LogData:
    """Everything :func:`read_log` recovered from a file.

    Attributes
    ----------
    path : str
    run : RunInfo
    trials : tuple of TrialLog
        In file order.
    topics : dict of str to list of JsonMessage
        Every JSON topic except the per-step ``/cagesim/wrench`` and ``/cagesim/metrics``
        (those are in ``trials``), e.g. ``/cagesim/trial`` and validation topics.
    message_counts : dict of str to int
        Messages read per topic (all encodings).
    truncated : bool
        The file does not end with a complete footer.
    recovered_bytes : int
        Bytes up to the end of the last complete, valid record.
    total_bytes : int
    lost : str or None
        What was lost, in words (None for a complete file).
    """

    path: str
    run: RunInfo
    trials: tuple[TrialLog, ...]
    topics: dict[str, list[JsonMessage]]
    message_counts: dict[str, int]
    truncated: bool
    recovered_bytes: int
    total_bytes: int
    lost: str | None

    @property
    def runs(self) -> tuple[RunInfo, ...]:
        """The runs in the file (one per file)."""
        return (self.run,)

    def trial(self, trial_id: int) -> TrialLog:
        """The trial with this id (KeyError if absent)."""
        for t in self.trials:
            if t.trial_id == trial_id:
                return t
        raise KeyError(trial_id)


def _records(data: bytes) -> tuple[list[tuple[int, int, int, bytes]], int, str | None]:
    """Split the top-level records: ``[(opcode, start, end, body)]``, end of the last complete one, problem."""
    out = []
    pos = len(MAGIC)
    n = len(data)
    while True:
        if pos + 9 > n:
            return out, pos, None if pos == n else f"{n - pos} trailing bytes of an incomplete record header"
        opcode, length = struct.unpack_from("<BQ", data, pos)
        end = pos + 9 + length
        if end > n:
            return out, pos, f"record (opcode 0x{opcode:02x}) at offset {pos} needs {length} bytes, {n - pos - 9} present"
        out.append((opcode, pos, end, data[pos + 9 : end]))
        pos = end
        if opcode == Opcode.FOOTER:
            return out, pos, None


def _parse(opcode: int, body: bytes) -> list[Any]:
    s = ReadDataStream(io.BytesIO(body))
    if opcode == Opcode.CHUNK:
        return list(breakup_chunk(Chunk.read(s), validate_crc=True))
    if opcode == Opcode.MESSAGE:
        return [Message.read(s, len(body))]
    for op, cls in (
        (Opcode.HEADER, Header),
        (Opcode.SCHEMA, Schema),
        (Opcode.CHANNEL, Channel),
        (Opcode.ATTACHMENT, Attachment),
        (Opcode.METADATA, Metadata),
        (Opcode.DATA_END, DataEnd),
        (Opcode.FOOTER, Footer),
    ):
        if opcode == op:
            return [cls.read(s)]
    return []  # indexes, statistics, summary offsets: not needed to recover content


def read_log(path: str | Path) -> LogData:
    """Read a cagesim MCAP log, complete or cut short.

    Records are read in file order; a record that is incomplete (truncation) or
    invalid (CRC mismatch, undecodable) ends the read, and everything before it
    is returned with ``truncated=True``, the bytes recovered and a description of
    what was lost (bytes, the incomplete chunk, trials without an end record).

    Raises
    ------
    FileNotFoundError
    NotMcapError
        The file does not start with the MCAP magic (a file shorter than the magic
        that is a prefix of it counts as truncated, not as foreign).
    """
    p = Path(path)
    data = p.read_bytes()
    n = len(data)
    if data[: len(MAGIC)] != MAGIC[: min(n, len(MAGIC))]:
        raise NotMcapError(f"{p}: not an MCAP file (starts with {data[:8]!r})")
    collected: list[Any] = []
    recovered = min(n, len(MAGIC))
    problem: str | None = None
    complete = False
    in_summary = False
    if n >= len(MAGIC):
        records, end, problem = _records(data)
        for opcode, start, rec_end, body in records:
            if opcode == Opcode.DATA_END:
                in_summary = True
            try:
                items = _parse(opcode, body)
            except Exception as exc:  # noqa: BLE001 - any decoding failure ends the read
                problem = f"invalid record (opcode 0x{opcode:02x}) at offset {start}: {type(exc).__name__}: {exc}"
                break
            if not in_summary or opcode in (Opcode.DATA_END, Opcode.FOOTER):
                collected.extend(items)
            recovered = rec_end
            if opcode == Opcode.FOOTER:
                complete = data[rec_end:] == MAGIC
                if not complete:
                    problem = "footer not followed by the closing magic"
                else:
                    recovered = n
        else:
            if problem is None and not complete:
                problem = "file ends before the footer"
    else:
        problem = "file ends inside the MCAP magic"
    return _assemble(str(p), collected, n, recovered, problem, in_summary)


def _assemble(
    path: str, items: Sequence[Any], total: int, recovered: int, problem: str | None, data_complete: bool
) -> LogData:
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    header: Header | None = None
    metadata: dict[str, dict[str, str]] = {}
    attachments: dict[str, bytes] = {}
    topics: dict[str, list[JsonMessage]] = {}
    counts: dict[str, int] = {}
    starts: dict[int, dict[str, Any]] = {}
    ends: dict[int, TrialResult] = {}
    order: list[int] = []
    steps: dict[int, dict[str, list[list[float]]]] = {}
    undecodable = 0
    for rec in items:
        if isinstance(rec, Header):
            header = rec
        elif isinstance(rec, Schema):
            schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            channels[rec.id] = rec
        elif isinstance(rec, Metadata):
            metadata[rec.name] = dict(rec.metadata)
        elif isinstance(rec, Attachment):
            attachments[rec.name] = bytes(rec.data)
        elif isinstance(rec, Message):
            ch = channels.get(rec.channel_id)
            if ch is None:
                undecodable += 1
                continue
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
            if ch.message_encoding != "json":
                continue
            try:
                obj = json.loads(rec.data)
            except ValueError:
                undecodable += 1
                continue
            if ch.topic in (TOPICS["wrench"], TOPICS["metrics"]) and isinstance(obj, dict):
                k = obj.get("trial")
                if not isinstance(k, int):
                    continue
                s = steps.setdefault(k, {"poses": [], "wrenches": [], "metrics": []})
                f = _float
                if ch.topic == TOPICS["wrench"]:
                    s["wrenches"].append([f(obj.get("t")), f(obj.get("fx")), f(obj.get("fy")), f(obj.get("torque"))])
                else:
                    s["poses"].append([f(obj.get("t")), f(obj.get("x")), f(obj.get("y")), f(obj.get("theta"))])
                    s["metrics"].append([f(obj.get("t")), f(obj.get("penetration")), f(obj.get("kinetic_energy"))])
                continue
            topics.setdefault(ch.topic, []).append(JsonMessage(rec.log_time, obj))
            if ch.topic == TOPICS["trial"] and isinstance(obj, dict) and isinstance(obj.get("trial"), int):
                k = obj["trial"]
                if obj.get("event") == "start":
                    if k not in starts:
                        order.append(k)
                    starts[k] = obj
                elif obj.get("event") == "end" and isinstance(obj.get("result"), dict):
                    try:
                        ends[k] = TrialResult.from_dict(obj["result"])
                    except (KeyError, TypeError, ValueError):
                        undecodable += 1
    trials = []
    for k in order:
        s = steps.get(k, {"poses": [], "wrenches": [], "metrics": []})
        start = starts[k]
        poses = np.array(s["poses"], dtype=float).reshape(-1, 4)
        records = np.array(s["wrenches"], dtype=float).reshape(-1, 4)
        trials.append(
            TrialLog(
                trial_id=k,
                seed=start.get("seed") if isinstance(start.get("seed"), int) else None,
                start=start,
                result=ends.get(k),
                poses=poses,
                wrenches=_hold(records, poses[:, 0]),
                metrics=np.array(s["metrics"], dtype=float).reshape(-1, 3),
                wrench_records=records,
            )
        )
    run = _run_info(header, metadata, attachments)
    truncated = problem is not None
    lost = None
    if truncated:
        parts = [f"{total - recovered} of {total} bytes after offset {recovered} unread ({problem})"]
        if data_complete:
            parts.append("the data section is complete (only the summary/index is missing)")
        else:
            parts.append("messages of the chunk in progress are lost")
        open_trials = [t.trial_id for t in trials if not t.complete]
        if open_trials:
            parts.append(f"trial(s) {', '.join(map(str, open_trials))} have no end record")
        if undecodable:
            parts.append(f"{undecodable} message(s) could not be decoded")
        lost = "; ".join(parts)
    return LogData(
        path=path,
        run=run,
        trials=tuple(trials),
        topics=topics,
        message_counts=counts,
        truncated=truncated,
        recovered_bytes=recovered,
        total_bytes=total,
        lost=lost,
    )


def _hold(records: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Zero-order hold of wrench records ``(k, 4)`` (t, fx, fy, torque) onto step ``times`` (m,):
    ``(m, 4)`` rows ``times[i]`` and the values of the last record (in file order among equal
    times) with ``t <= times[i]``; NaN where there is none."""
    out = np.full((len(times), 4), np.nan)
    out[:, 0] = times
    if len(records) and len(times):
        order = np.argsort(records[:, 0], kind="stable")
        rt = records[order, 0]
        i = np.searchsorted(rt, times, side="right") - 1
        ok = i >= 0
        out[ok, 1:] = records[order[i[ok]], 1:]
    return out


def _float(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _run_info(header: Header | None, metadata: dict[str, dict[str, str]], attachments: dict[str, bytes]) -> RunInfo:
    def load_json(name: str) -> Any:
        raw = attachments.get(name)
        if raw is None:
            return None
        try:
            return json.loads(raw)
        except ValueError:
            return None

    toml = attachments.get("scenario.toml")
    try:
        scenario_toml = toml.decode("utf-8") if toml is not None else None
    except UnicodeDecodeError:
        scenario_toml = None
    settings = load_json("settings.json")
    region = load_json("capture_region.json")
    rings = region.get("rings") if isinstance(region, dict) else None
    return RunInfo(
        library=header.library if header else "",
        profile=header.profile if header else "",
        metadata=metadata,
        attachments=attachments,
        scenario_toml=scenario_toml,
        settings=settings if isinstance(settings, dict) else None,
        prediction=load_json("prediction.json"),
        version=metadata.get("cagesim", {}).get("version"),
        region=rings if isinstance(rings, list) else None,
    )

