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
import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np
import zstandard

from sim.log.mcap import records as rec
from sim.log.mcap.wire import RecordBlock

MCAP0_MAGIC = b"\x89MCAP0\r\n"  # the file's first and last 8 bytes (https://mcap.dev/spec)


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
        self._zstd = zstandard.ZstdCompressor(level=zstd_level)
        # the serialised records the summary repeats or indexes
        self._schemas: list[bytes] = []
        self._channels: list[bytes] = []
        self._chunk_indexes: list[bytes] = []
        self._attachment_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._counts: dict[int, int] = {}
        self._t_min: int | None = None
        self._t_max = 0
        self._pending: list[tuple[memoryview, np.ndarray, tuple[int, ...], tuple]] = []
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
        r = rec.attachment(0, 0, name, media_type, data)
        offset = self._put(r)
        self._attachment_indexes.append(
            rec.attachment_index(offset, len(r), 0, 0, len(data), name, media_type)
        )

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        r = rec.metadata(name, dict(data))
        offset = self._put(r)
        self._metadata_indexes.append(rec.metadata_index(offset, len(r), name))

    def add_block(self, blk: RecordBlock) -> None:
        """Queue a block's records, finishing chunks of about `chunk_size` bytes (uncompressed,
        split between rows) as they fill."""
        n = blk.t_ns.shape[0]
        mv = memoryview(blk.blob)
        a = 0
        while a < n:
            base = int(blk.row_end[a - 1]) if a else 0
            room = self._chunk_size - self._pending_len
            b = int(np.searchsorted(blk.row_end, base + room, side="right"))
            if b <= a:
                if self._pending_len:
                    self.flush_chunk()
                    continue
                b = a + 1  # a single row larger than a chunk gets a chunk of its own
            end = int(blk.row_end[b - 1])
            shift = self._pending_len - base
            offs = tuple(o[a:b] + shift for o in blk.offsets)
            self._pending.append((mv[base:end], blk.t_ns[a:b], blk.channels, offs))
            self._pending_len += end - base
            a = b
            if self._pending_len >= self._chunk_size:
                self.flush_chunk()

    def flush_chunk(self) -> None:
        """Write the queued records as one chunk and its message indexes."""
        pending, self._pending, self._pending_len = self._pending, [], 0
        if not pending:
            return
        data = b"".join(p[0] for p in pending)
        times: dict[int, list[np.ndarray]] = {}
        offsets: dict[int, list[np.ndarray]] = {}
        for _, t, chans, offs in pending:
            for ch, o in zip(chans, offs, strict=True):
                times.setdefault(ch, []).append(t)
                offsets.setdefault(ch, []).append(o)
        t_all = np.concatenate([p[1] for p in pending])
        t0, t1 = int(t_all.min()), int(t_all.max())
        comp = self._zstd.compress(data)
        kind = b"zstd"
        body = struct.pack("<QQQI", t0, t1, len(data), zlib.crc32(data))
        body += struct.pack("<I", len(kind)) + kind + struct.pack("<Q", len(comp))
        chunk_start = self._f.tell()
        self._f.write(struct.pack("<BQ", rec.CHUNK, len(body) + len(comp)) + body)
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
                compressed_size=len(comp),
                uncompressed_size=len(data),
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
