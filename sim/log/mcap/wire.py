"""The protobuf wire format and MCAP Message records of a flight MCAP, built in bulk with numpy.

The per-row messages (/tf, /gps, /telemetry; `sim.log.mcap.messages`) have a fixed
layout: constant strings and doubles, plus a Timestamp. They are encoded here for a whole block
of rows at once with numpy (protobuf encoding spec,
https://protobuf.dev/programming-guides/encoding/): a fixed part (a byte `Template` with the
doubles written in at known offsets) followed by the `timestamp` field, whose two varints are
written 5 bytes long whatever their value (redundant continuation bytes, `padded_varint_columns`),
so that every message of a channel has the same length. Every field is written, zeros included
(valid protobuf, parsed like the canonical form); the timestamp goes last (fields may come in
any order), which keeps the fixed part at fixed offsets for the fast reader. `encode_rows` then
puts the MCAP Message records (https://mcap.dev/spec, opcode 0x05) around them, one per row and
channel, as one `RecordBlock` of rows of equal width for `sim.log.mcap.container.McapFile`
(issue 6: logging must cost well under 20 % of the flight's wall time; issue 22: under 10 %).
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Any

import numpy as np

from sim.log.mcap.records import MESSAGE

_WIRE_VARINT, _WIRE_I64, _WIRE_LEN = 0, 1, 2
_DOUBLE = object()  # placeholder for an 8-byte little-endian double in a template
_ZERO8 = bytes(8)


def varint(v: int) -> bytes:
    """The protobuf varint of a non-negative integer (7 bits a byte, least significant first)."""
    out = bytearray()
    while True:
        b, v = v & 0x7F, v >> 7
        if not v:
            out.append(b)
            return bytes(out)
        out.append(b | 0x80)


def field_key(field_no: int, wire: int) -> bytes:
    """The key of a field: its number and wire type as one varint."""
    return varint(field_no << 3 | wire)


def _size(parts: Sequence[Any]) -> int:
    return sum(8 if p is _DOUBLE else len(p) for p in parts)


def double_field(field_no: int) -> list[Any]:
    """Template parts of a double field: its key and a slot for the 8-byte value."""
    return [field_key(field_no, _WIRE_I64), _DOUBLE]


def string_field(field_no: int, s: str) -> list[Any]:
    """Template parts of a constant string field."""
    b = s.encode("utf-8")
    return [field_key(field_no, _WIRE_LEN) + varint(len(b)) + b]


def message_field(field_no: int, parts: list[Any]) -> list[Any]:
    """Template parts of a sub-message field made of `parts` (its length is fixed)."""
    return [field_key(field_no, _WIRE_LEN) + varint(_size(parts)), *parts]


class Template:
    """A fixed message layout: `data` with zeros where the doubles go, their byte offsets
    `slots`, and `ts_key`, the key byte of the Timestamp field appended after the fixed part
    (0: none). (A plain class: a frozen dataclass costs ~0.8 ms to define, paid at every
    process's first flight log, issue 22.)"""

    __slots__ = ("const_index", "data", "slot_index", "slot_runs", "slots", "ts_key")

    def __init__(self, data: bytes, slots: tuple[int, ...], ts_key: int) -> None:
        self.data, self.slots, self.ts_key = data, slots, ts_key
        # (S * 8,) byte offsets of the doubles, in slot order; those of the constant bytes
        self.slot_index = (np.asarray(slots, dtype=np.int64)[:, None] + np.arange(8)).ravel()
        keep = np.ones(len(data), dtype=bool)
        keep[self.slot_index] = False
        self.const_index = np.flatnonzero(keep)
        self.slot_runs = slot_runs(slots)

    @classmethod
    def of(cls, parts: list[Any], ts_field: int | None) -> Template:
        data, slots = bytearray(), []
        for p in parts:
            if p is _DOUBLE:
                slots.append(len(data))
                data += bytes(8)
            else:
                data += p
        key = field_key(ts_field, _WIRE_LEN) if ts_field is not None else b"\0"
        assert len(key) == 1
        return cls(bytes(data), tuple(slots), key[0])


def slot_runs(slots: Sequence[int]) -> tuple[tuple[int, int, int, int], ...]:
    """The double slots as runs of equal spacing: (first byte offset, spacing in bytes, index of
    its first slot, number of slots), each written by one strided copy (a key byte and a double
    make 9 bytes, 10 from field number 16 on)."""
    runs, j = [], 0
    while j < len(slots):
        k = j + 1
        step = slots[k] - slots[j] if k < len(slots) else 8
        while k < len(slots) and slots[k] - slots[k - 1] == step:
            k += 1
        runs.append((slots[j], step, j, k - j))
        j = k
    return tuple(runs)


def vector3_field(field_no: int) -> list[Any]:
    """Template parts of a foxglove.Vector3 {x, y, z} field."""
    return message_field(field_no, [*double_field(1), *double_field(2), *double_field(3)])


def quaternion_field(field_no: int) -> list[Any]:
    """Template parts of a foxglove.Quaternion {x, y, z, w} field."""
    return message_field(
        field_no, [*double_field(1), *double_field(2), *double_field(3), *double_field(4)]
    )


# --------------------------------------------------------------------------- canonical fields
# What protobuf's SerializeToString writes for a proto3 message (implicit presence): a scalar
# field only when it is not its zero (a double: not all-zero bits, so -0.0 is written), a
# sub-message field whenever it is set (an empty one too), the fields in field-number order.
# The /scene and /geojson messages are built from these, with no protobuf runtime.


def pb_double(field_no: int, v: float) -> bytes:
    b = struct.pack("<d", v)
    return b"" if b == _ZERO8 else field_key(field_no, _WIRE_I64) + b


def pb_varint(field_no: int, v: int) -> bytes:
    """A bool, enum or non-negative integer field."""
    return field_key(field_no, _WIRE_VARINT) + varint(int(v)) if v else b""


def pb_string(field_no: int, s: str) -> bytes:
    b = s.encode("utf-8")
    return field_key(field_no, _WIRE_LEN) + varint(len(b)) + b if b else b""


def pb_message(field_no: int, body: bytes) -> bytes:
    """A set sub-message field (written even when empty)."""
    return field_key(field_no, _WIRE_LEN) + varint(len(body)) + body


def pb_points(field_no: int, xyz: np.ndarray, fields: Sequence[int] = (1, 2, 3)) -> bytes:
    """A repeated {x, y, z} double message field (foxglove.Point3) of the (N, 3) points, as
    protobuf writes it (each zero coordinate left out), in bulk: one row of bytes a point."""
    p = np.ascontiguousarray(np.asarray(xyz, dtype="<f8").reshape(-1, 3))
    n = p.shape[0]
    if n == 0:
        return b""
    key = field_key(field_no, _WIRE_LEN)
    if len(key) != 1 or any(len(field_key(k, _WIRE_I64)) != 1 for k in fields):
        raise ValueError("pb_points: field numbers must have one-byte keys")
    raw = p.view(np.uint8).reshape(n, 3, 8)
    present = raw.any(axis=2)  # (n, 3): not all-zero bits
    rows = np.empty((n, 2 + 27), dtype=np.uint8)
    rows[:, 0] = key[0]
    rows[:, 1] = 9 * present.sum(axis=1)
    coords = rows[:, 2:].reshape(n, 3, 9)
    coords[:, :, 0] = [field_key(k, _WIRE_I64)[0] for k in fields]
    coords[:, :, 1:] = raw
    mask = np.ones((n, 2 + 27), dtype=bool)
    mask[:, 2:] = np.repeat(present, 9, axis=1)
    return rows[mask].tobytes()


def padded_varint_columns(v: np.ndarray, width: int) -> np.ndarray:
    """(N, width) bytes: each non-negative integer (< 2^(7 width)) as a varint of exactly
    `width` bytes, the continuation bit set on all but the last, so a value that needs fewer
    bytes carries redundant ones (0 as 80 80 80 80 00 at width 5). Protobuf parsers read such a
    varint as the value itself (the encoding spec's varints are 7-bit groups, least significant
    first, until a byte without the continuation bit: nothing asks for the fewest bytes,
    https://github.com/protocolbuffers/protobuf/issues/1530); Perfetto's protozero writes its
    nested messages' lengths so (`proto_utils::WriteRedundantVarInt`), to reserve their bytes
    before it knows them."""
    v = np.asarray(v, dtype=np.uint64)
    groups = v[:, None] >> (np.uint64(7) * np.arange(width, dtype=np.uint64))
    out = (groups & np.uint64(0x7F)).astype(np.uint8)
    out[:, :-1] |= np.uint8(0x80)
    return out


# MCAP Message record header: opcode, record length, channel id, sequence, log/publish time
_MSG_HEADER = struct.Struct("<BQHIQQ")
_MSG_FIXED = _MSG_HEADER.size - 9  # channel id .. publish time, counted in the record length
_SEQ_AT, _LOG_TIME_AT = 11, 15  # byte offsets in the header: after opcode, length, channel id
_OP_MESSAGE = MESSAGE


class RecordBlock:
    """Message records of consecutive log rows: `parts`, buffers of whole rows, hold row after
    row one record per channel of `channels` (not joined here: the container compresses a lone
    part as it is and copies several once, into the chunk);
    `t_ns[i]` is row i's log time, `row_end[i]` the end offset of row i in the block (`size`,
    the last); `offsets[k][i]` the offset of row i's record on channel k."""

    __slots__ = ("channels", "offsets", "parts", "row_end", "size", "t_ns")

    def __init__(
        self,
        parts: Sequence[Any],
        t_ns: np.ndarray,
        row_end: np.ndarray,
        channels: tuple[int, ...],
        offsets: tuple[np.ndarray, ...],
    ) -> None:
        self.parts, self.t_ns, self.row_end = tuple(parts), t_ns, row_end
        self.channels, self.offsets = channels, offsets
        self.size = int(row_end[-1]) if row_end.shape[0] else 0


def _strided(buf: np.ndarray, dtype: str, offset: int, shape: tuple, strides: tuple) -> np.ndarray:
    """A writable view of `buf`'s bytes as `dtype` items (unaligned) at these byte strides."""
    return np.ndarray(shape, dtype=dtype, buffer=buf, offset=offset, strides=strides)


# a Timestamp's seconds and nanoseconds, each a varint of 5 bytes (`padded_varint_columns`):
# 35 bits hold the seconds of every uint64 of nanoseconds (< 1.9e10 s), and the nanoseconds
_TS_VARINT = 5
_TS_SIZE = 2 + 2 * _TS_VARINT  # the two keys (seconds = 1, nanos = 2) and their varints


def encode_rows(
    t_ns: np.ndarray, seq: np.ndarray, messages: Sequence[tuple[int, Template, np.ndarray]]
) -> RecordBlock:
    """MCAP Message records for N rows: per row one message per (channel, template, values),
    the values (N, len(template.slots)) doubles.

    Every record of a channel has the same bytes but its sequence number, times and doubles:
    the Timestamp's two varints take 5 bytes each whatever their value
    (`padded_varint_columns`), so the rows are one (N, width) array of bytes: a row of
    constant bytes (opcodes, lengths, channel ids, the templates, the Timestamp's keys) copied
    into each, then each varying column (sequence, times, doubles, varint bytes) written by one
    strided copy. That array is the block's one part, which the container compresses as it is
    when the block makes a chunk alone."""
    n = t_ns.shape[0]
    vals = []
    for ch, tpl, values in messages:
        v = np.asarray(values, dtype=float)
        if v.shape != (n, len(tpl.slots)):
            raise ValueError(f"channel {ch}: values of shape {v.shape}, not {(n, len(tpl.slots))}")
        vals.append((ch, tpl, v))
    if n == 0:
        none = np.zeros(0, dtype=np.int64)
        return RecordBlock((), none, none, tuple(ch for ch, _, _ in vals), (none,) * len(vals))
    t = t_ns.astype(np.uint64)
    sec = padded_varint_columns(t // np.uint64(1_000_000_000), _TS_VARINT)
    nsec = padded_varint_columns(t % np.uint64(1_000_000_000), _TS_VARINT)
    seq32 = (seq.astype(np.int64) & 0xFFFFFFFF).astype("<u4")
    const, starts = bytearray(), []
    for ch, tpl, _ in vals:
        starts.append(len(const))
        size = record_size(tpl) - (_MSG_HEADER.size - _MSG_FIXED)  # after opcode and length
        const += _MSG_HEADER.pack(_OP_MESSAGE, size, ch, 0, 0, 0) + tpl.data
        const += bytes((tpl.ts_key, _TS_SIZE, 0x08, *bytes(_TS_VARINT), 0x10, *bytes(_TS_VARINT)))
    width = len(const)
    buf = np.empty((n, width), dtype=np.uint8)
    buf[:] = np.frombuffer(bytes(const), dtype=np.uint8)
    for (_, tpl, v), o in zip(vals, starts, strict=True):
        _strided(buf, "<u4", o + _SEQ_AT, (n,), (width,))[:] = seq32
        _strided(buf, "<u8", o + _LOG_TIME_AT, (n, 2), (width, 8))[:] = t[:, None]  # log, pub
        body = o + _MSG_HEADER.size
        for first, step, j, count in tpl.slot_runs:
            _strided(buf, "<f8", body + first, (n, count), (width, step))[:] = v[:, j : j + count]
        ts = body + len(tpl.data) + 3  # after the Timestamp's key and length, and key 0x08
        buf[:, ts : ts + _TS_VARINT] = sec
        buf[:, ts + _TS_VARINT + 1 : ts + 2 * _TS_VARINT + 1] = nsec
    row_start = np.arange(n, dtype=np.int64) * width
    return RecordBlock(
        (memoryview(buf).cast("B"),),
        t_ns.astype(np.int64),
        row_start + width,
        tuple(ch for ch, _, _ in vals),
        tuple(row_start + o for o in starts),
    )


def record_size(tpl: Template) -> int:
    """The bytes of every Message record of `tpl` that `encode_rows` writes: header, fixed
    part, the Timestamp's key and length, and its two varints of 1 + 5 bytes each."""
    return _MSG_HEADER.size + len(tpl.data) + 2 + _TS_SIZE


def single_record(ch: int, t_ns: int, seq: int, data: bytes) -> RecordBlock:
    """One Message record (channel `ch`, log and publish time `t_ns`) holding `data`."""
    rec = _MSG_HEADER.pack(_OP_MESSAGE, _MSG_FIXED + len(data), ch, seq, t_ns, t_ns) + data
    return RecordBlock(
        (rec,), np.array([t_ns], np.int64), np.array([len(rec)]), (ch,), (np.zeros(1, np.int64),)
    )
