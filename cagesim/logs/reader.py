"""Read an MCAP run log back, crash-tolerant (:func:`read_log`); see :mod:`cagesim.logs` for the layout."""

from __future__ import annotations

import io
import json
import math
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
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
    Metadata,
    Schema,
)
from mcap.stream_reader import breakup_chunk

from cagesim.logs.format import MAGIC, TOPICS, NotMcapError
from cagesim.physics.trial import TrialResult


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

    @property
    def field(self) -> tuple[float, float]:
        """The constant field of the trial (``(0.0, 0.0)`` when the start record has none)."""
        f = self.start.get("field")
        if isinstance(f, list) and len(f) == 2:
            return (float(f[0]), float(f[1]))
        return (0.0, 0.0)

    @property
    def energy_budget(self) -> float | None:
        """``E_inject`` per unit mass of the trial, None when it ran without a budget."""
        b = self.start.get("energy_budget")
        return float(b) if isinstance(b, (int, float)) and not isinstance(b, bool) else None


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
    records : int
        Records recovered (header, schemas, channels, messages, ...); 0 for an empty file
        or one holding only (part of) the magic — see :attr:`empty`.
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
    records: int = 0

    @property
    def empty(self) -> bool:
        """No record at all could be read (an empty file, the magic only, a cut header)."""
        return self.records == 0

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
    out: list[tuple[int, int, int, bytes]] = []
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
    """The :class:`LogData` of the records read (``problem``: why reading stopped early, if it did)."""
    c = _Collector()
    for rec in items:
        c.add(rec)
    trials = c.trials()
    truncated = problem is not None
    lost = None
    if truncated:
        lost = _lost(total, recovered, problem, data_complete, [t.trial_id for t in trials if not t.complete], c.undecodable)
    return LogData(
        path=path,
        run=_run_info(c.header, c.metadata, c.attachments),
        trials=tuple(trials),
        topics=c.topics,
        message_counts=c.counts,
        truncated=truncated,
        recovered_bytes=recovered,
        total_bytes=total,
        lost=lost,
        records=len(items),
    )


def _lost(total: int, recovered: int, problem: str | None, data_complete: bool, open_trials: list[int], undecodable: int) -> str:
    """What a truncated file lost, in words."""
    parts = [f"{total - recovered} of {total} bytes after offset {recovered} unread ({problem})"]
    if data_complete:
        parts.append("the data section is complete (only the summary/index is missing)")
    else:
        parts.append("messages of the chunk in progress are lost")
    if open_trials:
        parts.append(f"trial(s) {', '.join(map(str, open_trials))} have no end record")
    if undecodable:
        parts.append(f"{undecodable} message(s) could not be decoded")
    return "; ".join(parts)


class _Collector:
    """Sorts the records of a file as they come: run info, JSON topics, steps and trial records."""

    def __init__(self) -> None:
        self.channels: dict[int, Channel] = {}
        self.header: Header | None = None
        self.metadata: dict[str, dict[str, str]] = {}
        self.attachments: dict[str, bytes] = {}
        self.topics: dict[str, list[JsonMessage]] = {}
        self.counts: dict[str, int] = {}
        self.starts: dict[int, dict[str, Any]] = {}
        self.ends: dict[int, TrialResult] = {}
        self.order: list[int] = []
        self.steps: dict[int, dict[str, list[list[float]]]] = {}
        self.undecodable = 0

    def add(self, rec: Any) -> None:
        if isinstance(rec, Header):
            self.header = rec
        elif isinstance(rec, Channel):
            self.channels[rec.id] = rec
        elif isinstance(rec, Metadata):
            self.metadata[rec.name] = dict(rec.metadata)
        elif isinstance(rec, Attachment):
            self.attachments[rec.name] = bytes(rec.data)
        elif isinstance(rec, Message):
            self._message(rec)

    def _message(self, rec: Message) -> None:
        ch = self.channels.get(rec.channel_id)
        if ch is None:
            self.undecodable += 1
            return
        self.counts[ch.topic] = self.counts.get(ch.topic, 0) + 1
        if ch.message_encoding != "json":
            return
        try:
            obj = json.loads(rec.data)
        except ValueError:
            self.undecodable += 1
            return
        if ch.topic in (TOPICS["wrench"], TOPICS["metrics"]) and isinstance(obj, dict):
            self._step(ch.topic, obj)
            return
        self.topics.setdefault(ch.topic, []).append(JsonMessage(rec.log_time, obj))
        if ch.topic == TOPICS["trial"] and isinstance(obj, dict) and isinstance(obj.get("trial"), int):
            self._trial_record(obj)

    def _step(self, topic: str, obj: dict[str, Any]) -> None:
        k = obj.get("trial")
        if not isinstance(k, int):
            return
        s = self.steps.setdefault(k, {"poses": [], "wrenches": [], "metrics": []})
        f = _float
        if topic == TOPICS["wrench"]:
            s["wrenches"].append([f(obj.get("t")), f(obj.get("fx")), f(obj.get("fy")), f(obj.get("torque"))])
        else:
            s["poses"].append([f(obj.get("t")), f(obj.get("x")), f(obj.get("y")), f(obj.get("theta"))])
            s["metrics"].append([f(obj.get("t")), f(obj.get("penetration")), f(obj.get("kinetic_energy"))])

    def _trial_record(self, obj: dict[str, Any]) -> None:
        k = obj["trial"]
        if obj.get("event") == "start":
            if k not in self.starts:
                self.order.append(k)
            self.starts[k] = obj
        elif obj.get("event") == "end" and isinstance(obj.get("result"), dict):
            try:
                self.ends[k] = TrialResult.from_dict(obj["result"])
            except (KeyError, TypeError, ValueError):
                self.undecodable += 1

    def trials(self) -> list[TrialLog]:
        """Every trial with a start record, in the order of those records."""
        out = []
        for k in self.order:
            s = self.steps.get(k, {"poses": [], "wrenches": [], "metrics": []})
            start = self.starts[k]
            poses = np.array(s["poses"], dtype=float).reshape(-1, 4)
            records = np.array(s["wrenches"], dtype=float).reshape(-1, 4)
            out.append(
                TrialLog(
                    trial_id=k,
                    seed=start.get("seed") if isinstance(start.get("seed"), int) else None,
                    start=start,
                    result=self.ends.get(k),
                    poses=poses,
                    wrenches=_hold(records, poses[:, 0]),
                    metrics=np.array(s["metrics"], dtype=float).reshape(-1, 3),
                    wrench_records=records,
                )
            )
        return out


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
