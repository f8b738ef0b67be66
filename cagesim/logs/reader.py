"""Read an MCAP run log back, crash-tolerant (:func:`read_log`); see :mod:`cagesim.logs` for the layout."""

from __future__ import annotations

import io
import json
import math
import struct
import zlib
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
from mcap.stream_reader import CRCValidationError, breakup_chunk

from cagesim.logs.format import MAGIC, TOPICS, CorruptLogError, NotMcapError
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

    Records are read in file order; a record that is incomplete (truncation) ends the read,
    and everything before it is returned with ``truncated=True``, the bytes recovered and a
    description of what was lost (bytes, the incomplete chunk, trials without an end record).

    A file whose bytes were altered is not "cut short": a chunk or attachment whose CRC
    fails, a record that cannot be decoded, or a file that ends with its footer and closing
    magic yet fails the data-section or summary CRC (or whose records do not fit between
    header and footer) raises :class:`~cagesim.logs.format.CorruptLogError`, naming the
    first byte of the altered part.

    Raises
    ------
    FileNotFoundError
    NotMcapError
        The file does not start with the MCAP magic (a file shorter than the magic
        that is a prefix of it counts as truncated, not as foreign).
    CorruptLogError
        A CRC mismatch or an undecodable record (one flipped byte, a disk error).
    """
    p = Path(path)
    data = p.read_bytes()
    n = len(data)
    footer = _footer(data)
    if data[: len(MAGIC)] != MAGIC[: min(n, len(MAGIC))]:
        if footer is not None and n > 2 * len(MAGIC):  # ends like a whole MCAP file: its first bytes were altered
            i = next(i for i in range(len(MAGIC)) if data[i] != MAGIC[i])
            raise CorruptLogError(str(p), i, len(MAGIC), "bad magic", "the opening MCAP magic differs; the file ends with a footer")
        raise NotMcapError(f"{p}: not an MCAP file (starts with {data[:8]!r})")
    collected: list[Any] = []
    recovered = min(n, len(MAGIC))
    problem: str | None = None
    complete = False
    in_summary = False
    if n >= len(MAGIC):
        records, end, problem = _records(data)
        sections = _crc_failures(data, footer) if footer is not None else []
        for opcode, start, rec_end, body in records:
            if opcode == Opcode.DATA_END:
                in_summary = True
            try:
                items = _parse(opcode, body)
                if opcode == Opcode.ATTACHMENT and _u32(body, len(body) - 4) not in (0, zlib.crc32(body[:-4])):
                    raise _AttachmentCrcError
            except (CRCValidationError, _AttachmentCrcError):
                raise CorruptLogError(str(p), start, rec_end, "CRC mismatch", f"{_name(opcode)} (bytes {start}-{rec_end}) fails its CRC") from None
            except Exception as exc:  # noqa: BLE001 - any decoding failure of a whole record is an alteration
                kind = "CRC mismatch" if sections else "bad record"
                raise CorruptLogError(
                    str(p), start, rec_end, kind, f"{_name(opcode)} (bytes {start}-{rec_end}) cannot be decoded ({type(exc).__name__}: {exc})"
                    + ("; the data section fails its CRC" if sections else "")
                ) from None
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
        if footer is not None and (problem is not None or sections):
            last = records[-2][1] if len(records) >= 2 and records[-1][1] >= footer[0] else records[-1][1] if records else end
            _raise_corrupt(str(p), data, footer, sections, end, problem, last)
    else:
        problem = "file ends inside the MCAP magic"
    return _assemble(str(p), collected, n, recovered, problem, in_summary)


class _AttachmentCrcError(Exception):
    """An attachment's CRC (of its preceding fields) fails."""


_FOOTER_LEN = 9 + 20  # opcode, length, summary_start, summary_offset_start, summary_crc


def _u32(data: bytes, at: int) -> int:
    return int(struct.unpack_from("<I", data, at)[0])


def _name(opcode: int) -> str:
    try:
        return f"the {Opcode(opcode).name.lower().replace('_', ' ')} record"
    except ValueError:
        return f"a record of unknown opcode 0x{opcode:02x}"


def _footer(data: bytes) -> tuple[int, int] | None:
    """``(footer start, summary start)`` when the file ends like a whole MCAP file: the closing
    magic (or a footer record, opcode and length intact, right before 8 final bytes); else None."""
    n = len(data)
    at = n - len(MAGIC) - _FOOTER_LEN
    if at < len(MAGIC):
        return None
    opcode, length, summary_start = struct.unpack_from("<BQQ", data, at)
    if data[-len(MAGIC):] != MAGIC and not (opcode == Opcode.FOOTER and length == 20):
        return None
    return at, int(summary_start)


def _crc_failures(data: bytes, footer: tuple[int, int]) -> list[tuple[int, int, str]]:
    """The sections of a whole-looking file whose CRC fails: ``[(start, end, what)]`` (data
    section, data end record, summary, footer, closing magic)."""
    n = len(data)
    at, summary_start = footer
    out: list[tuple[int, int, str]] = []
    opcode, length = struct.unpack_from("<BQ", data, at)
    if opcode != Opcode.FOOTER or length != 20:
        out.append((at, at + 9, f"the footer record header (bytes {at}-{at + 9}) is not a footer's"))
    if data[-len(MAGIC):] != MAGIC:
        i = next(i for i in range(len(MAGIC)) if data[n - len(MAGIC) + i] != MAGIC[i])
        out.append((n - len(MAGIC) + i, n, "the closing MCAP magic differs"))
    summary_crc = _u32(data, at + 9 + 16)
    summary_bad = False
    if summary_start:
        if not len(MAGIC) + 13 <= summary_start <= at:
            out.append((at + 9, at + 17, f"the footer's summary start {summary_start} lies outside the file"))
            return out
        if summary_crc and zlib.crc32(data[summary_start : at + 9 + 16]) != summary_crc:
            summary_bad = True
            out.append((summary_start, at + _FOOTER_LEN, f"the summary section and footer (bytes {summary_start}-{at + _FOOTER_LEN}) fail their CRC"))
        end_at = summary_start - 13
    else:
        end_at = at - 13
    opcode, length = struct.unpack_from("<BQ", data, end_at)
    if opcode != Opcode.DATA_END or length != 4:
        if summary_bad:  # the footer's summary start (covered by the summary CRC) points at the wrong place
            return [(at + 9, at + 17, f"the footer's summary start ({summary_start}) fails the summary CRC and points at no data end record")]
        out.append((end_at, end_at + 13, f"no data end record at byte {end_at}, where the footer puts it"))
    else:
        data_crc = _u32(data, end_at + 9)
        if data_crc and zlib.crc32(data[:end_at]) != data_crc:
            out.append((0, end_at + 13, f"the data section (bytes 0-{end_at}) fails its CRC"))
    return out


def _raise_corrupt(
    path: str, data: bytes, footer: tuple[int, int], sections: list[tuple[int, int, str]], end: int, problem: str | None, last: int
) -> None:
    """A file that ends with its footer cannot be cut short: name where it was altered
    (``end``: where the records stopped lining up, ``last``: the start of the last record read)."""
    if problem is not None and end < footer[0]:  # the records do not lead to the footer: a length or opcode was altered
        last = min(last, end)
        what = (
            f"the records stop lining up at byte {end} ({problem}), yet the file ends with a footer at byte {footer[0]}: "
            f"the record at byte {last} (or its length) was altered"
        )
        kind = "CRC mismatch" if sections else "bad record"
        raise CorruptLogError(path, last, footer[0], kind, what)
    start, stop, what = min(sections, key=lambda s: s[1] - s[0]) if sections else (end, len(data), str(problem))
    kind = "bad magic" if "magic" in what else "CRC mismatch"
    raise CorruptLogError(path, start, stop, kind, what)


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
