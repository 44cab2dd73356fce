"""The protobuf wire format and MCAP Message records of a flight MCAP, built in bulk with numpy.

The per-row messages (/tf, /gps, /telemetry; `sim.log.mcap.messages`) have a fixed
layout: constant strings and doubles, plus a Timestamp. They are encoded here for a whole block
of rows at once with numpy (protobuf encoding spec,
https://protobuf.dev/programming-guides/encoding/): a fixed part (a byte `Template` with the
doubles written in at known offsets) followed by the `timestamp` field, whose two varints are
the only variable-length bytes. Every field is written, zeros included (valid protobuf, parsed
like the canonical form); the timestamp goes last (fields may come in any order), which keeps
the fixed part at fixed offsets for the fast reader. `encode_rows` then puts the MCAP Message
records (https://mcap.dev/spec, opcode 0x05) around them, one per row and channel, as one
`RecordBlock` for `sim.log.mcap.container.McapFile` (issue 6: logging must cost well under 20 %
of the flight's wall time).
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


def varint_columns(v: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Varints of non-negative integers (< 2^(7 width)): (N, width) bytes and (N,) lengths."""
    v = np.asarray(v, dtype=np.uint64)
    groups = v[:, None] >> (np.uint64(7) * np.arange(width, dtype=np.uint64))
    lens = np.maximum(np.count_nonzero(groups, axis=1), 1)
    cont = np.arange(width) < (lens - 1)[:, None]
    out = (groups & np.uint64(0x7F)).astype(np.uint8) | (cont * np.uint8(0x80)).astype(np.uint8)
    return out, lens


# MCAP Message record header: opcode, record length, channel id, sequence, log/publish time
_MSG_HEADER = struct.Struct("<BQHIQQ")
_MSG_FIXED = _MSG_HEADER.size - 9  # channel id .. publish time, counted in the record length
_SEQ_AT, _LOG_TIME_AT = 11, 15  # byte offsets in the header: after opcode, length, channel id
_OP_MESSAGE = MESSAGE


class RecordBlock:
    """Message records of consecutive log rows: `parts`, buffers of whole rows, hold row after
    row one record per channel of `channels` (copied once, into the chunk: not joined here);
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


def _group_bytes(
    rows: np.ndarray,
    varint_lens: tuple[int, int],
    t: np.ndarray,
    seq32: np.ndarray,
    varints: tuple[np.ndarray, np.ndarray],
    messages: Sequence[tuple[int, Template, np.ndarray]],
) -> np.ndarray:
    """(m, width) bytes: the records of the `rows`, whose timestamps' seconds and nanoseconds
    varints have the lengths `varint_lens`, so that every row has the same layout: a row of
    constant bytes (opcodes, lengths, channel ids, the templates, the Timestamp's keys) copied
    into each, then each varying column (sequence, times, doubles, varint bytes) written by one
    strided copy."""
    ls, ln = varint_lens
    ts_size = ls + ln + 2  # seconds = 1 and nanos = 2: a key byte and a varint each
    const, starts = bytearray(), []
    for ch, tpl, _ in messages:
        starts.append(len(const))
        size = _MSG_FIXED + len(tpl.data) + 2 + ts_size
        const += _MSG_HEADER.pack(_OP_MESSAGE, size, ch, 0, 0, 0) + tpl.data
        const += bytes((tpl.ts_key, ts_size, 0x08, *bytes(ls), 0x10, *bytes(ln)))
    m, width = rows.shape[0], len(const)
    buf = np.empty((m, width), dtype=np.uint8)
    buf[:] = np.frombuffer(bytes(const), dtype=np.uint8)
    t_rows, seq_rows = t[rows], seq32[rows]
    sec, nsec = varints[0][rows, :ls], varints[1][rows, :ln]
    for (_, tpl, values), o in zip(messages, starts, strict=True):
        _strided(buf, "<u4", o + _SEQ_AT, (m,), (width,))[:] = seq_rows
        _strided(buf, "<u8", o + _LOG_TIME_AT, (m, 2), (width, 8))[:] = t_rows[:, None]  # log, pub
        body = o + _MSG_HEADER.size
        v = values[rows]
        for first, step, j, count in tpl.slot_runs:
            _strided(buf, "<f8", body + first, (m, count), (width, step))[:] = v[:, j : j + count]
        ts = body + len(tpl.data) + 3  # after the Timestamp's key and length, and key 0x08
        buf[:, ts : ts + ls] = sec
        buf[:, ts + ls + 1 : ts + ls + 1 + ln] = nsec
    return buf


def encode_rows(
    t_ns: np.ndarray, seq: np.ndarray, messages: Sequence[tuple[int, Template, np.ndarray]]
) -> RecordBlock:
    """MCAP Message records for N rows: per row one message per (channel, template, values),
    the values (N, len(template.slots)) doubles.

    A row's bytes differ in length only by its timestamp's two varints, so the rows are
    written group by group of equal varint lengths (a handful: the nanoseconds take 1 to 5
    bytes; `_group_bytes`), and the block's parts are the runs of consecutive rows of one
    group, slices of those (not joined here: the container copies them once, into the chunk
    it compresses)."""
    n = t_ns.shape[0]
    vals = []
    for ch, tpl, values in messages:
        v = np.asarray(values, dtype=float)
        if v.shape != (n, len(tpl.slots)):
            raise ValueError(f"channel {ch}: values of shape {v.shape}, not {(n, len(tpl.slots))}")
        vals.append((ch, tpl, v))
    t = t_ns.astype(np.uint64)
    sec, sec_len = varint_columns(t // np.uint64(1_000_000_000), 5)
    nsec, nsec_len = varint_columns(t % np.uint64(1_000_000_000), 5)
    seq32 = (seq.astype(np.int64) & 0xFFFFFFFF).astype("<u4")
    key = sec_len * 8 + nsec_len  # the group: both varint lengths
    rank = np.empty(n, dtype=np.int64)  # a row's index in its group
    groups = {}
    for k in np.flatnonzero(np.bincount(key)).tolist():  # (np.unique imports numpy.ma: 13 ms)
        rows = np.flatnonzero(key == k)
        rank[rows] = np.arange(rows.shape[0])
        lens = (int(sec_len[rows[0]]), int(nsec_len[rows[0]]))
        groups[k] = _group_bytes(rows, lens, t, seq32, (sec, nsec), vals)
    # the parts: the runs of consecutive rows of one group, each a slice of its group's bytes
    cuts = (np.flatnonzero(np.diff(key)) + 1).tolist()
    views = {k: (memoryview(g).cast("B"), g.shape[1]) for k, g in groups.items()}
    parts = []
    for a, b in zip([0, *cuts], [*cuts, n], strict=True):
        mv, width = views[int(key[a])]
        first = int(rank[a]) * width
        parts.append(mv[first : first + (b - a) * width])
    ts_len = sec_len + nsec_len + 2
    fixed = [9 + _MSG_FIXED + len(tpl.data) + 2 for _, tpl, _ in vals]
    rec_len = np.array(fixed)[None, :] + ts_len[:, None]  # (N, channels)
    row_end = np.cumsum(rec_len.sum(axis=1))
    starts = row_end[:, None] - np.cumsum(rec_len[:, ::-1], axis=1)[:, ::-1]
    return RecordBlock(
        parts,
        t_ns.astype(np.int64),
        row_end,
        tuple(ch for ch, _, _ in vals),
        tuple(starts[:, k].copy() for k in range(len(vals))),
    )


def max_record_size(tpl: Template) -> int:
    """The most bytes a Message record of `tpl` takes: header, fixed part, the Timestamp's key
    and length, and its two varints at 1 + 5 bytes each."""
    return _MSG_HEADER.size + len(tpl.data) + 2 + 12


def single_record(ch: int, t_ns: int, seq: int, data: bytes) -> RecordBlock:
    """One Message record (channel `ch`, log and publish time `t_ns`) holding `data`."""
    rec = _MSG_HEADER.pack(_OP_MESSAGE, _MSG_FIXED + len(data), ch, seq, t_ns, t_ns) + data
    return RecordBlock(
        (rec,), np.array([t_ns], np.int64), np.array([len(rec)]), (ch,), (np.zeros(1, np.int64),)
    )
