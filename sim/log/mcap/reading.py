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

A file cut short (a killed writer's `.partial`) is read linearly up to its last complete chunk
when `allow_truncated` is given. `read_flight_mcap_info` returns the metadata records,
attachments, topics and message counts.
"""

from __future__ import annotations

import json
import os
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from google.protobuf.message import DecodeError
from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader

from sim.log.flightlog import FlightLog
from sim.log.mcap.messages import TELEMETRY_COLUMNS, TELEMETRY_TEMPLATE
from sim.log.mcap.schemas import telemetry_class
from sim.log.mcap.telemetry import FORMAT, TELEMETRY_FIELDS, TELEMETRY_SCHEMA

FORMAT_V1 = "skysweep.flightlog/1"
LEGACY_TELEMETRY_SCHEMA = "foxglove.JointStates"


@dataclass(frozen=True)
class FlightMcapInfo:
    """What else a flight MCAP holds: metadata records by name, attachments by name, and the
    schema name of every topic."""

    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    topics: dict[str, str]
    message_counts: dict[str, int]


def read_flight_mcap_info(path: str | os.PathLike) -> FlightMcapInfo:
    path = Path(path)
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:
                raise ValueError(f"{path}: MCAP file has no summary (unfinished file?)")
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
    except (OSError, McapError) as e:
        raise ValueError(f"{path}: not a readable MCAP file ({e})") from None
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    counts = dict.fromkeys(topics, 0)
    if summary.statistics is not None:
        for cid, k in summary.statistics.channel_message_counts.items():
            counts[summary.channels[cid].topic] = int(k)
    return FlightMcapInfo(metadata, attachments, topics, counts)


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


def _integers(values: np.ndarray, what: str) -> np.ndarray:
    if not np.all(np.isfinite(values)) or np.any(values != np.round(values)):
        raise _FormatError(f"{what} holds non-integer values")
    return values.astype(np.int64)


def read_flight_mcap(path: str | os.PathLike, *, allow_truncated: bool = False) -> FlightLog:
    """Rebuild the FlightLog exactly from the `/telemetry` channel of a flight MCAP.

    A file cut short (a killed writer's `.partial`) raises ValueError unless `allow_truncated`,
    in which case the rows up to the last complete chunk are returned.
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
                reader = make_reader(f)
                summary = reader.get_summary()
            except (McapError, EOFError, ValueError, struct.error) as e:
                truncated = e  # no footer: read the records linearly below
            if summary is not None:
                it = reader.iter_messages(topics=["/telemetry"], log_time_order=False)
            else:
                f.seek(0)
                it = NonSeekingReader(f, validate_crcs=True).iter_messages(
                    topics=["/telemetry"], log_time_order=False
                )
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
        except _FormatError as e:
            raise ValueError(f"{path}: {e}") from None
        except (McapError, EOFError, OSError, ValueError, KeyError, struct.error) as e:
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
                f"then {type(truncated).__name__}: {truncated}; the rest of the data, the "
                "summary and the flight metadata are missing; pass allow_truncated=True to keep "
                "the rows read"
            )
        if truncated is None and summary is not None:
            f.seek(0)
            for m in make_reader(f).iter_metadata():
                if m.name == "skysweep.flightlog":
                    if m.metadata.get("format") not in (FORMAT, FORMAT_V1):
                        raise ValueError(f"{path}: flight log format is not {FORMAT!r}")
                    meta = json.loads(m.metadata.get("meta_json", "{}"))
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
