"""Reading a flight MCAP back: the exact FlightLog, and the file's metadata and attachments.

`read_flight_mcap` rebuilds the FlightLog of a simulated coverage flight (the thesis's
evaluation flights, 000_1dbc527427ca7ccc ch. 5) bit for bit from the `/telemetry` channel that
`sim.log.mcap.flight` writes:

- format 2 (`FORMAT`, this writer): `skysweep.Telemetry` (`sim.log.mcap.telemetry`), log time
  in UTC; `t_ns` is the message's `flight_time_ns`. This writer's layout (the
  `TELEMETRY_TEMPLATE` fixed part, then only the timestamp) is read with numpy at the known
  offsets; any other valid encoding (e.g. canonical protobuf, which leaves out zero doubles) is
  parsed with protobuf.
- format 1 (`FORMAT_V1`, logs written before format 2): `foxglove.JointStates` with one joint
  per column, log time = `t_ns` since the start; parsed with protobuf.

A file cut short (a killed writer's `.partial`), or with a corrupt chunk, is read linearly up to
the first chunk that cannot be read when `allow_truncated` is given. `read_flight_mcap_info`
returns the metadata records, attachments, topics and message counts.

Every file is untrusted: chunk CRCs are checked (the writer records them), those of the chunks
without /telemetry rows too (the scene's, which the rows' reading never opens), and whatever
the mcap library raises on bytes it cannot parse becomes a ValueError naming the file. That is
not only its McapError: a record cut short raises struct.error or EOFError, a corrupt length or
index ValueError, KeyError or IndexError, a chunk the decompressor refuses zstd's or lz4's own
errors, which derive from Exception alone. So the reading catches Exception around the
library's calls (`_PARSE_ERRORS`), and keeps its own checks outside them.
"""

from __future__ import annotations

import io
import json
import os
import struct
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from google.protobuf.message import DecodeError
from mcap.data_stream import ReadDataStream
from mcap.reader import NonSeekingReader, make_reader
from mcap.records import Chunk
from mcap.stream_reader import get_chunk_data_stream

from sim.errors import describe_exception
from sim.log.flightlog import FlightLog
from sim.log.mcap.messages import TELEMETRY_COLUMNS, TELEMETRY_TEMPLATE
from sim.log.mcap.records import ATTACHMENT
from sim.log.mcap.schemas import telemetry_class
from sim.log.mcap.telemetry import FORMAT, TELEMETRY_FIELDS, TELEMETRY_SCHEMA

FORMAT_V1 = "skysweep.flightlog/1"
LEGACY_TELEMETRY_SCHEMA = "foxglove.JointStates"
# what the mcap library raises on a corrupt file (module docstring): anything
_PARSE_ERRORS = (Exception,)


@dataclass(frozen=True)
class FlightMcapInfo:
    """What else a flight MCAP holds: metadata records by name, attachments by name, and the
    schema name of every topic."""

    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    topics: dict[str, str]
    message_counts: dict[str, int]


def read_flight_mcap_info(path: str | os.PathLike) -> FlightMcapInfo:
    """The metadata, attachments, topics and message counts of an MCAP file (its summary and
    the records it indexes; ValueError naming the file when it cannot be read)."""
    path = Path(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise ValueError(f"{path}: cannot open ({e})") from None
    with f:
        try:
            reader = make_reader(f, validate_crcs=True)
            summary = reader.get_summary()
            if summary is not None:
                metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
                attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
        except _PARSE_ERRORS as e:
            why = describe_exception(e)
            raise ValueError(f"{path}: not a readable MCAP file ({why})") from None
        if summary is None:
            raise ValueError(f"{path}: MCAP file has no summary (unfinished file?)")
        _check_attachment_crcs(f, summary.attachment_indexes, path)
    topics: dict[str, str] = {}
    for c in summary.channels.values():
        if c.schema_id != 0 and c.schema_id not in summary.schemas:
            raise ValueError(
                f"{path}: corrupt MCAP summary: channel {c.topic!r} names schema {c.schema_id}, "
                "which the file does not hold"
            )
        topics[c.topic] = summary.schemas[c.schema_id].name if c.schema_id else ""
    counts = dict.fromkeys(topics, 0)
    if summary.statistics is not None:
        for cid, k in summary.statistics.channel_message_counts.items():
            if cid not in summary.channels:
                raise ValueError(
                    f"{path}: corrupt MCAP summary: message counts of channel {cid}, which the "
                    "file does not hold"
                )
            counts[summary.channels[cid].topic] = int(k)
    return FlightMcapInfo(metadata, attachments, topics, counts)


def _check_attachment_crcs(f, indexes, path: Path) -> None:
    """ValueError when an attachment's record is not where its index says, or its CRC (the
    CRC-32 of its fields before it, https://mcap.dev/spec#attachment-op0x09; 0 = not recorded)
    does not match its bytes: the mcap library reads attachments without checking it."""
    for ix in indexes:
        f.seek(ix.offset)
        raw = f.read(ix.length)
        ok = len(raw) == ix.length >= 13 and raw[0] == ATTACHMENT
        if ok:
            (crc,) = struct.unpack_from("<I", raw, len(raw) - 4)
            ok = crc == 0 or zlib.crc32(raw[9:-4]) == crc
        if not ok:
            raise ValueError(
                f"{path}: corrupt MCAP: the CRC of attachment {ix.name!r} does not match"
            )


def _check_other_chunks(f, summary, path: Path) -> None:
    """ValueError when a chunk that holds no /telemetry message (the scene's: the rows' reading
    never opens it) does not decompress, or not to its CRC: every chunk of the file is checked,
    not only those the FlightLog comes from."""
    ids = {cid for cid, ch in summary.channels.items() if ch.topic == "/telemetry"}
    for ix in summary.chunk_indexes:
        if ids & set(ix.message_index_offsets):
            continue
        try:
            f.seek(ix.chunk_start_offset)
            stream = ReadDataStream(io.BytesIO(f.read(ix.chunk_length)))
            stream.read1()  # the opcode and the length, which the index has given
            stream.read8()
            get_chunk_data_stream(Chunk.read(stream), validate_crc=True)
        except _PARSE_ERRORS as e:
            raise ValueError(
                f"{path}: corrupt MCAP: the chunk at byte {ix.chunk_start_offset} (no /telemetry "
                f"rows) cannot be read: {describe_exception(e)}"
            ) from None


class _FormatError(Exception):
    pass


def _decode_telemetry(datas: Sequence[bytes]) -> np.ndarray:
    """(N, len(TELEMETRY_FIELDS)) values of skysweep.Telemetry messages (module docstring)."""
    n, k = len(datas), len(TELEMETRY_TEMPLATE.data)
    table = np.empty((n, len(TELEMETRY_FIELDS)), dtype=float)
    if n == 0:
        return table
    lens = np.fromiter(map(len, datas), dtype=np.int64, count=n)
    head = np.zeros((n, k + 2), dtype=np.uint8)
    fits = lens >= k + 2
    if fits.any():
        joined = b"".join(d[: k + 2] for d, ok in zip(datas, fits.tolist(), strict=True) if ok)
        head[fits] = np.frombuffer(joined, dtype=np.uint8).reshape(-1, k + 2)
    tpl = np.frombuffer(TELEMETRY_TEMPLATE.data, dtype=np.uint8)
    fast = (
        fits
        & np.all(
            head[:, TELEMETRY_TEMPLATE.const_index] == tpl[TELEMETRY_TEMPLATE.const_index], axis=1
        )
        & (head[:, k] == TELEMETRY_TEMPLATE.ts_key)
        & (lens == k + 2 + head[:, k + 1].astype(np.int64))
    )
    table[fast] = (
        head[fast][:, TELEMETRY_TEMPLATE.slot_index].copy().view("<f8").reshape(-1, table.shape[1])
    )
    cls = telemetry_class()
    for i in np.flatnonzero(~fast).tolist():
        msg = cls.FromString(datas[i])
        table[i] = [getattr(msg, name) for name in TELEMETRY_FIELDS]
    return table


def _decode_legacy(datas: Sequence[bytes], log_times: Sequence[int]) -> np.ndarray:
    """The same table from format-1 foxglove.JointStates messages (t_ns = the log time)."""
    names = list(TELEMETRY_COLUMNS)
    table = np.empty((len(datas), len(TELEMETRY_FIELDS)), dtype=float)
    for i, d in enumerate(datas):
        js = JointStates.FromString(d)
        if [j.name for j in js.joints] != names:
            raise _FormatError("/telemetry joints are not the FlightLog columns")
        table[i, 2:] = [j.position for j in js.joints]
    table[:, 1] = np.asarray(log_times, dtype=np.int64)  # exact below 2^53 ns
    return table


def _flightlog_meta(reader, path: Path) -> dict:
    """The FlightLog's meta dict, from the file's `skysweep.flightlog` metadata record ({}
    without one); ValueError for another format, or a meta_json that is not a JSON object."""
    try:
        records = [m for m in reader.iter_metadata() if m.name == "skysweep.flightlog"]
    except _PARSE_ERRORS as e:
        raise ValueError(f"{path}: corrupt MCAP metadata ({describe_exception(e)})") from None
    if not records:
        return {}
    md = records[0].metadata
    if md.get("format") not in (FORMAT, FORMAT_V1):
        raise ValueError(f"{path}: flight log format is not {FORMAT!r}")
    try:
        meta = json.loads(md.get("meta_json", "{}"))
    except ValueError as e:
        raise ValueError(f"{path}: the flight log's meta_json is not JSON ({e})") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{path}: the flight log's meta_json is not a JSON object")
    return meta


def _integers(values: np.ndarray, what: str) -> np.ndarray:
    if not np.all(np.isfinite(values)) or np.any(values != np.round(values)):
        raise _FormatError(f"{what} holds non-integer values")
    return values.astype(np.int64)


def _collect(it, t_list: list[int], datas: list[bytes], schemas: set[str]) -> None:
    """The /telemetry messages of a reader's iteration: their log times, data and schemas."""
    for schema, _channel, msg in it:
        name = None if schema is None else schema.name
        if name not in (TELEMETRY_SCHEMA, LEGACY_TELEMETRY_SCHEMA):
            raise _FormatError(
                f"/telemetry is {name or 'schemaless'}, neither {TELEMETRY_SCHEMA} "
                f"nor (older logs) {LEGACY_TELEMETRY_SCHEMA}: not a skysweep flight log"
            )
        schemas.add(name)
        t_list.append(msg.log_time)
        datas.append(msg.data)


def read_flight_mcap(path: str | os.PathLike, *, allow_truncated: bool = False) -> FlightLog:
    """Rebuild the FlightLog exactly from the `/telemetry` channel of a flight MCAP.

    A file cut short (a killed writer's `.partial`) or with a corrupt chunk raises ValueError
    unless `allow_truncated`, in which case the rows before the first chunk that cannot be read
    are returned.
    """
    path = Path(path)
    t_list: list[int] = []
    datas: list[bytes] = []
    schemas: set[str] = set()
    meta: dict = {}
    try:
        f = open(path, "rb")
    except OSError as e:
        raise ValueError(f"{path}: cannot open ({e})") from None
    with f:
        truncated = None
        try:
            summary = None
            try:
                reader = make_reader(f, validate_crcs=True)
                summary = reader.get_summary()
            except _PARSE_ERRORS as e:
                truncated = e  # no footer: read the records linearly below
            if summary is not None:
                try:
                    it = reader.iter_messages(topics=["/telemetry"], log_time_order=False)
                    _collect(it, t_list, datas, schemas)
                except _PARSE_ERRORS as e:
                    # a corrupt chunk: the seeking reader keeps none of the rows before it
                    truncated, summary = e, None
                    t_list.clear()
                    datas.clear()
                    schemas.clear()
            if summary is None:  # read the records linearly, up to the first one that fails
                f.seek(0)
                it = NonSeekingReader(f, validate_crcs=True).iter_messages(
                    topics=["/telemetry"], log_time_order=False
                )
                _collect(it, t_list, datas, schemas)
        except _FormatError as e:
            raise ValueError(f"{path}: {e}") from None
        except _PARSE_ERRORS as e:
            truncated = e
        try:
            if len(schemas) > 1:
                raise _FormatError("/telemetry mixes two schemas")
            if LEGACY_TELEMETRY_SCHEMA in schemas:
                table = _decode_legacy(datas, t_list)
            else:
                table = _decode_telemetry(datas)
        except (_FormatError, DecodeError) as e:
            raise ValueError(f"{path}: {e}") from None
        if truncated is not None and not allow_truncated:
            t0, t1 = (table[0, 1] * 1e-9, table[-1, 1] * 1e-9) if t_list else (0.0, 0.0)
            span = f" (t = {t0:.2f} .. {t1:.2f} s)" if t_list else ""
            raise ValueError(
                f"{path}: truncated or corrupt MCAP: read {len(t_list)} telemetry rows{span}, "
                f"then {describe_exception(truncated)}; the rest of the data, the summary and "
                "the flight metadata are missing (allowing a truncated log keeps the rows read: "
                "allow_truncated=True, skysweep evaluate --allow-truncated)"
            )
        if truncated is None and summary is not None:
            meta = _flightlog_meta(reader, path)
            _check_attachment_crcs(f, summary.attachment_indexes, path)
            _check_other_chunks(f, summary, path)
    if not t_list:
        raise ValueError(f"{path}: no /telemetry rows could be read")
    try:
        cols: dict[str, np.ndarray] = {"t_ns": _integers(table[:, 1], "flight_time_ns")}
        for j, name in enumerate(TELEMETRY_FIELDS[2:], start=2):
            cols[name] = table[:, j]
        cols["primitive"] = _integers(cols["primitive"], "primitive column")
    except _FormatError as e:
        raise ValueError(f"{path}: {e}") from None
    return FlightLog.from_columns(cols, meta)
