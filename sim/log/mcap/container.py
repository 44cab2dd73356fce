"""The MCAP container of a flight log: a chunked, indexed MCAP file written from record blocks.

`McapFile` writes the MCAP file itself (https://mcap.dev/spec: chunked, zstd level -1, CRCs,
Message Index per chunk, full summary with Chunk / Attachment / Metadata indexes and
Statistics, the layout `mcap.writer.Writer` produces) because that writer's per-message Python
call was most of the cost of logging a flight (issue 6: logging must cost well under 20 % of the
flight's wall time). The Message records come ready-made, a block of rows at a time, from
`sim.log.mcap.wire.encode_rows`. The small records are serialised by `sim.log.mcap.records`
(the bytes `mcap.records` writes, without importing it). Measured by
`benchmarks/mcap_bench.py`.
"""

from __future__ import annotations

import struct
import threading
import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np
import zstandard

from sim.log.mcap import records as rec
from sim.log.mcap.wire import RecordBlock

MCAP0_MAGIC = b"\x89MCAP0\r\n"  # the file's first and last 8 bytes (https://mcap.dev/spec)


_LOCAL = threading.local()


def compressor(level: int) -> zstandard.ZstdCompressor:
    """This thread's zstd compressor of `level`, made once: a new one allocates its tables and
    window afresh, memory the kernel maps page by page at every log (a ZstdCompressor may be
    reused, not shared between threads; a chunk is compressed within one `flush_chunk`)."""
    cache = _LOCAL.__dict__.setdefault("zstd", {})
    if level not in cache:
        cache[level] = zstandard.ZstdCompressor(level=level)
    return cache[level]


SCRATCH_MIN = 1 << 20  # the chunk buffer's least size, in bytes


def scratch(size: int) -> memoryview:
    """`size` bytes of this thread's buffer for a chunk's records, kept from chunk to chunk and
    log to log (a fresh buffer at every chunk is memory the kernel maps page by page). It is
    not zeroed (numpy's empty), so the kernel maps only the pages a chunk writes: the chunks
    that come here are those of several blocks (the scene's, a log's last), a few hundred KiB
    (a full chunk of rows is compressed where it was encoded). At least `SCRATCH_MIN`, grown to
    the largest chunk asked for: sized to the chunk, the later logs of a process took ~380 page
    faults each, 0 with a MiB (the demo's 120 s flight, `getrusage`; the memory the allocator
    hands back and takes again differs)."""
    buf = _LOCAL.__dict__.get("scratch")
    if buf is None or buf.shape[0] < size:
        buf = _LOCAL.scratch = np.empty(max(size, SCRATCH_MIN), dtype=np.uint8)
    return memoryview(buf)[:size]


class McapFile:
    """A chunked, indexed MCAP file (https://mcap.dev/spec) written from message blocks.

    Layout: magic, Header, Schemas, Channels, Attachments, then Chunks (zstd), each followed by
    its Message Index records, then Metadata, Data End, and the summary (Schemas, Channels,
    Statistics, Chunk / Attachment / Metadata Indexes, Summary Offsets), Footer, magic -- what
    `mcap.writer.Writer` writes, with the records of a chunk built in bulk (`RecordBlock`)
    instead of one Python call per message. The small records are serialised by
    `sim.log.mcap.records`. Each chunk is flushed to the OS when written, so a killed process leaves
    every finished chunk readable.
    """

    def __init__(self, f: Any, *, library: str, chunk_size: int, zstd_level: int = -1) -> None:
        self._f = f
        self._chunk_size = int(chunk_size)
        self._zstd = compressor(zstd_level)
        # the serialised records the summary repeats or indexes
        self._schemas: list[bytes] = []
        self._channels: list[bytes] = []
        self._chunk_indexes: list[bytes] = []
        self._attachment_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._counts: dict[int, int] = {}
        self._t_min: int | None = None
        self._t_max = 0
        self._pending: list[tuple[RecordBlock, int]] = []  # (block, its offset in the chunk)
        self._pending_len = 0
        f.write(MCAP0_MAGIC)
        self._put(rec.header("", library))

    def _put(self, record: bytes) -> int:
        """Write a record at the end of the file; return its offset."""
        offset = self._f.tell()
        self._f.write(record)
        return offset

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        sid = len(self._schemas) + 1
        self._schemas.append(rec.schema(sid, name, encoding, data))
        self._put(self._schemas[-1])
        return sid

    def add_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        cid = len(self._channels) + 1
        self._channels.append(rec.channel(cid, schema_id, topic, message_encoding, {}))
        self._counts[cid] = 0
        self._put(self._channels[-1])
        return cid

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        parts = rec.attachment_parts(0, 0, name, media_type, data)
        offset = self._f.tell()
        for part in parts:
            self._f.write(part)
        length = sum(len(part) for part in parts)
        self._attachment_indexes.append(
            rec.attachment_index(offset, length, 0, 0, len(data), name, media_type)
        )

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        r = rec.metadata(name, dict(data))
        offset = self._put(r)
        self._metadata_indexes.append(rec.metadata_index(offset, len(r), name))

    def add_block(self, blk: RecordBlock) -> None:
        """Queue a block's records; the queued ones go out as a chunk first when this block
        would take them past `chunk_size` bytes (uncompressed), and with it when it fills the
        chunk (a block bigger than `chunk_size` makes a chunk of its own: `FlightMcapWriter`
        encodes blocks of at most a chunk); a block of no rows adds nothing."""
        if not blk.t_ns.shape[0]:
            return
        if self._pending_len and self._pending_len + blk.size > self._chunk_size:
            self.flush_chunk()
        self._pending.append((blk, self._pending_len))
        self._pending_len += blk.size
        if self._pending_len >= self._chunk_size:
            self.flush_chunk()

    def flush_chunk(self) -> None:
        """Write the queued records as one chunk and its message indexes: a lone block of one
        part (a chunk's worth of rows, `FlightMcapWriter`'s) is compressed where it is, the
        parts of several copied once, into this thread's `scratch` buffer, and compressed from
        there."""
        pending, self._pending = self._pending, []
        size, self._pending_len = self._pending_len, 0
        if not pending:
            return
        times: dict[int, list[np.ndarray]] = {}
        offsets: dict[int, list[np.ndarray]] = {}
        for blk, shift in pending:
            for ch, o in zip(blk.channels, blk.offsets, strict=True):
                times.setdefault(ch, []).append(blk.t_ns)
                offsets.setdefault(ch, []).append(o + shift)
        if len(pending) == 1 and len(pending[0][0].parts) == 1:
            data = pending[0][0].parts[0]
        else:
            data = scratch(size)
            pos = 0
            for blk, _ in pending:
                for part in blk.parts:
                    end = pos + len(part)
                    data[pos:end] = part
                    pos = end
        comp = self._zstd.compress(data)
        comp_len = len(comp)
        crc = zlib.crc32(data)
        t0 = min(int(blk.t_ns[0]) for blk, _ in pending)  # each block's times ascend
        t1 = max(int(blk.t_ns[-1]) for blk, _ in pending)
        kind = b"zstd"
        body = struct.pack("<QQQI", t0, t1, size, crc)
        body += struct.pack("<I", len(kind)) + kind + struct.pack("<Q", comp_len)
        chunk_start = self._f.tell()
        self._f.write(struct.pack("<BQ", rec.CHUNK, len(body) + comp_len) + body)
        self._f.write(comp)
        index_start = self._f.tell()
        index_offsets: dict[int, int] = {}
        out = []
        pos = index_start
        counts = {}
        for ch in sorted(times):
            t = np.concatenate(times[ch])
            o = np.concatenate(offsets[ch])
            pairs = np.column_stack([t, o]).astype("<u8").tobytes()
            r = struct.pack("<BQHI", rec.MESSAGE_INDEX, 6 + len(pairs), ch, len(pairs)) + pairs
            index_offsets[ch] = pos
            pos += len(r)
            out.append(r)
            counts[ch] = t.shape[0]
        self._f.write(b"".join(out))
        self._f.flush()
        self._chunk_indexes.append(
            rec.chunk_index(
                message_start_time=t0,
                message_end_time=t1,
                chunk_start_offset=chunk_start,
                chunk_length=index_start - chunk_start,
                message_index_offsets=index_offsets,
                message_index_length=pos - index_start,
                compression=kind.decode(),
                compressed_size=comp_len,
                uncompressed_size=size,
            )
        )
        for ch, k in counts.items():
            self._counts[ch] += k
        self._t_min = t0 if self._t_min is None else min(self._t_min, t0)
        self._t_max = max(self._t_max, t1)

    def finish(self) -> None:
        """Write the last chunk, Data End, the summary and the footer."""
        self.flush_chunk()
        self._put(rec.data_end(0))
        summary_start = self._f.tell()
        stats = rec.statistics(
            message_count=sum(self._counts.values()),
            schema_count=len(self._schemas),
            channel_count=len(self._channels),
            attachment_count=len(self._attachment_indexes),
            metadata_count=len(self._metadata_indexes),
            chunk_count=len(self._chunk_indexes),
            message_start_time=self._t_min or 0,
            message_end_time=self._t_max,
            channel_message_counts=dict(self._counts),
        )
        parts: list[bytes] = []
        offsets: list[bytes] = []
        size = 0
        for opcode, group in (
            (rec.SCHEMA, self._schemas),
            (rec.CHANNEL, self._channels),
            (rec.STATISTICS, [stats]),
            (rec.CHUNK_INDEX, self._chunk_indexes),
            (rec.ATTACHMENT_INDEX, self._attachment_indexes),
            (rec.METADATA_INDEX, self._metadata_indexes),
        ):
            length = sum(len(r) for r in group)
            offsets.append(rec.summary_offset(opcode, summary_start + size, length))
            parts += group
            size += length
        summary_offset_start = summary_start + size
        summary = b"".join(parts + offsets)
        crc = zlib.crc32(summary)
        crc = zlib.crc32(
            struct.pack("<BQQQ", rec.FOOTER, 20, summary_start, summary_offset_start), crc
        )
        self._f.write(summary)
        self._put(rec.footer(summary_start, summary_offset_start, crc))
        self._f.write(MCAP0_MAGIC)
