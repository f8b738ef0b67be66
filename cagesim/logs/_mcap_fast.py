"""A fast path for appending Message records to an open mcap chunk (byte-identical to ``Writer.add_message``)."""

from __future__ import annotations

import itertools
import struct
from typing import Any, Sequence

from mcap.opcode import Opcode
from mcap.records import (
    MessageIndex,
)
from mcap.writer import Writer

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
