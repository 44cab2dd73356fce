"""The protobuf wire format and MCAP Message records of a flight MCAP, built in bulk with numpy.

The per-row messages (/tf, /pose, /gps, /telemetry; `sim.log.mcap.messages`) have a fixed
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

    __slots__ = ("const_index", "data", "slot_index", "slots", "ts_key")

    def __init__(self, data: bytes, slots: tuple[int, ...], ts_key: int) -> None:
        self.data, self.slots, self.ts_key = data, slots, ts_key
        # (S * 8,) byte offsets of the doubles, in slot order; those of the constant bytes
        self.slot_index = (np.asarray(slots, dtype=np.int64)[:, None] + np.arange(8)).ravel()
        keep = np.ones(len(data), dtype=bool)
        keep[self.slot_index] = False
        self.const_index = np.flatnonzero(keep)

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

    def fill(self, values: np.ndarray) -> np.ndarray:
        """(N, len(data)) uint8: the template with the (N, S) doubles written in."""
        n = values.shape[0]
        out = np.empty((n, len(self.data)), dtype=np.uint8)
        out[:] = np.frombuffer(self.data, dtype=np.uint8)
        v = np.ascontiguousarray(values, dtype="<f8").view(np.uint8).reshape(n, -1)
        out[:, self.slot_index] = v
        return out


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
_MSG_HEADER = np.dtype(
    [("op", "u1"), ("len", "<u8"), ("ch", "<u2"), ("seq", "<u4"), ("log", "<u8"), ("pub", "<u8")]
)
_MSG_FIXED = _MSG_HEADER.itemsize - 9  # channel id .. publish time, counted in the record length
_OP_MESSAGE = MESSAGE


class RecordBlock:
    """Message records of consecutive log rows: `blob` holds, row after row, one record per
    channel of `channels`; `t_ns[i]` is row i's log time, `row_end[i]` the end offset of row i
    in `blob`; `offsets[k][i]` the offset of row i's record on channel k."""

    __slots__ = ("blob", "channels", "offsets", "row_end", "t_ns")

    def __init__(
        self,
        blob: bytes,
        t_ns: np.ndarray,
        row_end: np.ndarray,
        channels: tuple[int, ...],
        offsets: tuple[np.ndarray, ...],
    ) -> None:
        self.blob, self.t_ns, self.row_end = blob, t_ns, row_end
        self.channels, self.offsets = channels, offsets


def encode_rows(
    t_ns: np.ndarray, seq: np.ndarray, messages: Sequence[tuple[int, Template, np.ndarray]]
) -> RecordBlock:
    """MCAP Message records for N rows: per row one message per (channel, template, values).

    A row's bytes differ in length only by its timestamp's two varints, so the rows are
    written group by group of equal varint lengths (a handful: the nanoseconds take 1 to 5
    bytes), each piece a column slice of one (N, longest row) array, and the blob is the runs
    of consecutive rows of one length, each copied once: no per-byte mask."""
    n = t_ns.shape[0]
    t = t_ns.astype(np.uint64)
    sec, sec_len = varint_columns(t // np.uint64(1_000_000_000), 5)
    nsec, nsec_len = varint_columns(t % np.uint64(1_000_000_000), 5)
    ts_len = sec_len + nsec_len + 2  # seconds = 1 and nanos = 2: a key byte and a varint each
    fixed = [9 + _MSG_FIXED + len(tpl.data) + 2 for _, tpl, _ in messages]
    rec_len = np.array(fixed)[None, :] + ts_len[:, None]  # (N, channels)
    row_len = rec_len.sum(axis=1)
    out = np.zeros((n, int(row_len.max())), dtype=np.uint8)
    hdr = np.zeros(n, dtype=_MSG_HEADER)
    hdr["op"] = _OP_MESSAGE
    hdr["seq"] = seq.astype(np.int64) & 0xFFFFFFFF
    hdr["log"] = t
    hdr["pub"] = t
    filled = [tpl.fill(values) for _, tpl, values in messages]
    key = sec_len * 8 + nsec_len  # the group: both varint lengths
    for k in np.flatnonzero(np.bincount(key)):  # (np.unique imports numpy.ma: 13 ms, once)
        rows = np.flatnonzero(key == k)
        m, ls, ln = len(rows), int(sec_len[rows[0]]), int(nsec_len[rows[0]])
        ts = np.empty((m, ls + ln + 2), dtype=np.uint8)
        ts[:, 0] = 0x08  # seconds = 1, varint
        ts[:, 1 : 1 + ls] = sec[rows, :ls]
        ts[:, 1 + ls] = 0x10  # nanos = 2, varint
        ts[:, 2 + ls :] = nsec[rows, :ln]
        h = hdr[rows]
        pieces = []
        for (ch, tpl, _), body, size in zip(messages, filled, fixed, strict=True):
            h["ch"] = ch
            h["len"] = size - 9 + ts.shape[1]
            head = np.array([tpl.ts_key, ts.shape[1]], dtype=np.uint8)
            pieces += [
                h.view(np.uint8).reshape(m, -1).copy(),
                body[rows],
                np.tile(head, (m, 1)),
                ts,
            ]
        dense = np.concatenate(pieces, axis=1)
        out[rows, : dense.shape[1]] = dense
    cuts = np.flatnonzero(np.diff(row_len)) + 1
    bounds = zip([0, *cuts.tolist()], [*cuts.tolist(), n], strict=True)
    blob = b"".join(out[a:b, : row_len[a]].tobytes() for a, b in bounds)
    row_end = np.cumsum(row_len)
    starts = row_end[:, None] - np.cumsum(rec_len[:, ::-1], axis=1)[:, ::-1]
    return RecordBlock(
        blob,
        t_ns.astype(np.int64),
        row_end,
        tuple(ch for ch, _, _ in messages),
        tuple(starts[:, k].copy() for k in range(len(messages))),
    )


def single_record(ch: int, t_ns: int, seq: int, data: bytes) -> RecordBlock:
    """One Message record (channel `ch`, log and publish time `t_ns`) holding `data`."""
    rec = struct.pack("<BQHIQQ", _OP_MESSAGE, _MSG_FIXED + len(data), ch, seq, t_ns, t_ns) + data
    return RecordBlock(
        rec, np.array([t_ns], np.int64), np.array([len(rec)]), (ch,), (np.zeros(1, np.int64),)
    )
