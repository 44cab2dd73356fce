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

import functools
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.log.mcap.records import MESSAGE

_WIRE_VARINT, _WIRE_I64, _WIRE_LEN = 0, 1, 2
_DOUBLE = object()  # placeholder for an 8-byte little-endian double in a template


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


@dataclass(frozen=True)
class Template:
    """A fixed message layout: `data` with zeros where the doubles go, their byte offsets."""

    data: bytes
    slots: tuple[int, ...]
    ts_key: int  # key byte of the Timestamp field appended after the fixed part (0: none)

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

    @functools.cached_property
    def slot_index(self) -> np.ndarray:
        """(S * 8,) byte offsets of the doubles, in slot order."""
        return (np.asarray(self.slots)[:, None] + np.arange(8)).ravel()

    @functools.cached_property
    def const_index(self) -> np.ndarray:
        """Byte offsets of the constant bytes."""
        keep = np.ones(len(self.data), dtype=bool)
        keep[self.slot_index] = False
        return np.flatnonzero(keep)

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


def field_number(cls: Any, name: str) -> int:
    """The field number of `name` in the protobuf message class `cls`."""
    return cls.DESCRIPTOR.fields_by_name[name].number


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


@dataclass(frozen=True)
class RecordBlock:
    """Message records of consecutive log rows: `blob` holds, row after row, one record per
    channel of `channels`; `row_end[i]` is the end offset of row i in `blob`; `offsets[k][i]` the
    offset of row i's record on channel k."""

    blob: bytes
    t_ns: np.ndarray
    row_end: np.ndarray
    channels: tuple[int, ...]
    offsets: tuple[np.ndarray, ...]


def encode_rows(
    t_ns: np.ndarray, seq: np.ndarray, messages: Sequence[tuple[int, Template, np.ndarray]]
) -> RecordBlock:
    """MCAP Message records for N rows: per row one message per (channel, template, values)."""
    n = t_ns.shape[0]
    t = t_ns.astype(np.uint64)
    sec, sec_len = varint_columns(t // np.uint64(1_000_000_000), 5)
    nsec, nsec_len = varint_columns(t % np.uint64(1_000_000_000), 5)
    sec = np.concatenate([np.full((n, 1), 0x08, np.uint8), sec], axis=1)  # seconds = 1, varint
    nsec = np.concatenate([np.full((n, 1), 0x10, np.uint8), nsec], axis=1)  # nanos = 2, varint
    sec_len, nsec_len = sec_len + 1, nsec_len + 1
    ts_len = sec_len + nsec_len
    hdr = np.zeros(n, dtype=_MSG_HEADER)
    hdr["op"] = _OP_MESSAGE
    hdr["seq"] = seq.astype(np.int64) & 0xFFFFFFFF
    hdr["log"] = t
    hdr["pub"] = t
    pieces: list[np.ndarray] = []
    lens: list[np.ndarray | int] = []
    rec_len: list[np.ndarray] = []
    for ch, tpl, values in messages:
        h = hdr.copy()
        h["ch"] = ch
        data_len = len(tpl.data) + 2 + ts_len
        h["len"] = _MSG_FIXED + data_len
        ts_head = np.empty((n, 2), dtype=np.uint8)
        ts_head[:, 0] = tpl.ts_key
        ts_head[:, 1] = ts_len
        pieces += [h.view(np.uint8).reshape(n, -1), tpl.fill(values), ts_head, sec, nsec]
        lens += [_MSG_HEADER.itemsize, len(tpl.data), 2, sec_len, nsec_len]
        rec_len.append(9 + _MSG_FIXED + data_len)
    big = np.concatenate(pieces, axis=1)
    mask = np.concatenate(
        [
            np.ones(p.shape, dtype=bool)
            if isinstance(k, int)
            else np.arange(p.shape[1]) < k[:, None]
            for p, k in zip(pieces, lens, strict=True)
        ],
        axis=1,
    )
    blob = big[mask].tobytes()
    rl = np.stack(rec_len, axis=1).astype(np.int64)  # (N, channels)
    row_end = np.cumsum(rl.sum(axis=1))
    starts = row_end[:, None] - np.cumsum(rl[:, ::-1], axis=1)[:, ::-1]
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
