"""Flight logs as MCAP files for replay in Foxglove, and their exact reading back.

The flown track, attitude and controller telemetry of a simulated coverage flight (the thesis's
evaluation flights, 000_1dbc527427ca7ccc ch. 5) are written in MCAP, every channel in protobuf
encoding with one of Foxglove's well-known `foxglove.*` schemas (from
`foxglove-schemas-protobuf`, stored in `sim.log.mcap.schema_store`: writing imports no
protobuf), so Foxglove shows the file with no extension.

Channels (log time = UTC: the flight's `start_time_ns`, from the scenario's `start_time`,
plus the FlightLog's `t_ns`, so Foxglove shows the date and time of day): `/tf`, `/gps`
and `/telemetry`, one message each per log row (`sim.log.mcap.messages`); `/scene`, the
3-D scene at the first log time (`sim.log.mcap.scene`); `/geojson` (foxglove.GeoJSON, for the
Map panel), the caller's FeatureCollection (field, holes, obstacles, planned path) at the first
log time, and again at close with the features added after evaluation (coverage gaps) when
there are any (the caller may give the features' JSON texts instead: `_check_geojson`).
`/telemetry` is `skysweep.Telemetry` (`sim.log.mcap.telemetry`), a schema of our own with one
named double per column, so the Plot panel reads `/telemetry.airspeed_mps`
(`.@degrees` for angles). It is also the lossless store: doubles carry every column exactly
(the integer ones below 2^53), so `sim.log.mcap.reading.read_flight_mcap` rebuilds the
FlightLog bit for bit from it.

Metadata records: `skysweep` (the caller's `metadata` plus `software_version`, `git_revision`
when known, the origin, `start_time_utc` and `start_time_ns`), `skysweep.flightlog`
(`format`, `columns`, `n_rows`, `status` "complete" or "interrupted: <exception>",
`meta_json` = the FlightLog's meta dict as JSON).
Attachments: `scenario.yaml` (the scenario text) and `plan.json` (the plan document as compact
JSON: the caller's `plan_json` when it has that text, plan.json's, else encoded here).

Encoding (issue 6: logging must cost well under 20 % of the flight's wall time). The three
per-row messages are not built as protobuf objects: numpy writes their wire format and the MCAP
Message records around them for a block of rows at once (`sim.log.mcap.wire`; the tests check
the bytes against the protobuf parser), and `sim.log.mcap.container.McapFile` writes the MCAP
file itself. Every channel keeps every row (no decimation: the display channels cost little
once encoded in bulk). What is sent twice is encoded once: the static /scene entities (field,
obstacles, plan) at open, re-sent at close before the track and footprints
(`sim.log.mcap.scene.scene_update_bytes`), and each /geojson feature, joined into the compact
JSON of the collection (`_collection_json`, the text json.dumps gives). Measured by
`benchmarks/mcap_bench.py`: ~2.5 ms per 1000 rows for a whole log, ~19x the protobuf-object
+ `mcap.Writer` implementation in the same run; a 14 000-row demo flight writes in ~0.03 s.

Incremental writing: `FlightMcapWriter` is a context manager; rows go in with `add_sample` (one
row) or `add_rows` (a chunk); they are buffered until a chunk's worth (~1 MiB, ~2000 rows) is
there, then encoded and written to the file (and flushed to the OS) as one chunk.
`close()` runs on leaving the `with` block whatever happened, KeyboardInterrupt included, writes
the buffered rows, the summary, and renames its temporary file over `path`, so an interrupted
flight still leaves a complete, readable file (status "interrupted: ..."). The temporary file
is `.<name>.<pid>.<random>.partial` beside `path`, its own for each writer (two runs into one
folder never share one); a `close` that fails (a full disk) removes it. A process killed
outright leaves it with every chunk finished so far, readable with
`read_flight_mcap(..., allow_truncated=True)`. The same inputs give the same bytes.
"""

from __future__ import annotations

import datetime as dt
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from planner.mission import Obstacle
from sim.atomic import check_target
from sim.geo.geodesy import DEFAULT_ORIGIN, Origin, check_origin
from sim.log.flightlog import DEFAULT_START_TIME_NS, FLOAT_COLUMNS, FlightLog
from sim.log.mcap.container import McapFile
from sim.log.mcap.messages import (
    ALL_COLUMNS,
    FIX_TEMPLATE,
    TELEMETRY_COLUMNS,
    TELEMETRY_TEMPLATE,
    TF_TEMPLATE,
    attitude_quaternion,
)
from sim.log.mcap.scene import (
    flight_entities,
    scene_update_bytes,
    static_entities,
    triangulate_polygon,
)
from sim.log.mcap.schema_store import FIELDS, SCHEMAS
from sim.log.mcap.telemetry import FORMAT, TELEMETRY_SCHEMA
from sim.log.mcap.wire import encode_rows, pb_string, record_size, single_record
from sim.log.provenance import git_revision, software_version

_MAX_T_NS = 2**53  # flight_time_ns is a double: exact below this (104 days)
# Each topic's schema (its FileDescriptorSet stored in sim.log.mcap.schema_store), in order.
CHANNEL_SCHEMAS: dict[str, str] = {
    "/tf": "foxglove.FrameTransform",
    "/gps": "foxglove.LocationFix",
    "/telemetry": TELEMETRY_SCHEMA,
    "/scene": "foxglove.SceneUpdate",
    "/geojson": "foxglove.GeoJSON",
}


# --------------------------------------------------------------------------- writer


def _check_metadata(metadata: Mapping[str, str] | None) -> dict[str, str]:
    md = dict(metadata or {})
    bad = [k for k, v in md.items() if not isinstance(k, str) or not isinstance(v, str)]
    if bad:
        raise ValueError(f"metadata keys and values must be strings: {bad!r}")
    return md


def _json(value: Any) -> str:
    """Compact JSON (no spaces), NaN and infinities refused."""
    return json.dumps(value, separators=(",", ":"), allow_nan=False)


# A FeatureCollection as compact JSON in parts: (key, value) JSON texts of its members in
# order, the value None for "features"; and the JSON text of each feature.
GeoJsonParts = tuple[list[tuple[str, str | None]], list[str]]
_EMPTY_COLLECTION: GeoJsonParts = ([('"type"', '"FeatureCollection"'), ('"features"', None)], [])


def _check_geojson(doc: Mapping[str, Any] | Sequence[str] | None) -> GeoJsonParts | None:
    """A GeoJSON FeatureCollection (RFC 7946 section 3.3) as compact JSON parts, or None; or
    the JSON text of each of its Features, encoded by the caller (`sim.gis_export.
    flight_map_features_json`, which writes a planned path's positions faster than json).

    Each feature is encoded once, here; `_collection_json` joins the parts into the text
    json.dumps gives the whole collection (the same characters: compact JSON is its members'
    texts joined by commas), so a collection sent twice, or with features added, is not
    encoded again."""
    if doc is None:
        return None
    if isinstance(doc, list | tuple):
        bad = [i for i, f in enumerate(doc) if not str(f).startswith('{"type":"Feature",')]
        if bad:
            raise ValueError(f"geojson features {bad} are not the JSON of GeoJSON Features")
        return _EMPTY_COLLECTION[0], list(doc)
    if doc.get("type") != "FeatureCollection" or not isinstance(doc.get("features"), list):
        raise ValueError("geojson must be a FeatureCollection with a list of features")
    bad = [
        i
        for i, f in enumerate(doc["features"])
        if not (isinstance(f, Mapping) and f.get("type") == "Feature")
    ]
    if bad:
        raise ValueError(f"geojson features {bad} are not GeoJSON Features")
    try:
        members: list[tuple[str, str | None]] = [
            (_json({k: 0})[1:-3], None if k == "features" else _json(v)) for k, v in doc.items()
        ]
        return members, [_json(f) for f in doc["features"]]
    except (TypeError, ValueError) as e:
        raise ValueError(f"geojson is not JSON-serialisable: {e}") from None


def _collection_json(parts: GeoJsonParts, more: Sequence[str] = ()) -> str:
    """The compact JSON of a collection from its parts, with the features `more` appended."""
    members, feats = parts
    feats_json = "[" + ",".join([*feats, *more]) + "]"
    body = ",".join(f"{k}:{feats_json if v is None else v}" for k, v in members)
    return "{" + body + "}"


# the /telemetry table's first columns, before TELEMETRY_COLUMNS: the row's time in s and in ns
# (as doubles), filled when the rows are buffered so that the table is the message's values
_TIMES = 2


def _telemetry_table(t_ns: np.ndarray, primitive: Any) -> np.ndarray:
    """The /telemetry table of rows at `t_ns`: their time in s and ns and their `primitive`
    filled, the float columns (from column `_TIMES` + 1 on) left for the caller."""
    table = np.empty((t_ns.shape[0], _TIMES + len(TELEMETRY_COLUMNS)), dtype=float)
    table[:, 0] = t_ns * 1e-9
    table[:, 1] = t_ns
    table[:, _TIMES] = primitive
    return table


# the bytes of a log row's three records
_ROW_BYTES = sum(record_size(t) for t in (TF_TEMPLATE, FIX_TEMPLATE, TELEMETRY_TEMPLATE))


class FlightMcapWriter:
    """Write a flight to MCAP row by row (see the module docstring).

    with FlightMcapWriter(path, plan_doc=doc, field_xy=field, obstacles=obs, geojson=fc) as w:
        for row in flight: w.add_sample(row)        # or w.add_rows(columns_chunk)
        w.set_footprints(result.footprints_xy)     # optional, any time before close
        w.add_geojson_features(gap_features)       # optional, any time before close

    Rows are buffered until a chunk's worth (`chunk_size` bytes uncompressed, ~2000 rows, 100 s
    at 20 Hz) is there, then encoded in one block and written as a chunk: the file gets its
    rows a chunk at a time whatever the buffering, and a block's encoding costs a fixed ~0.3
    ms, so it is paid once a chunk; `close` writes all.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        plan_doc: Mapping[str, Any] | None = None,
        plan_json: str | None = None,
        field_xy: Sequence[Sequence[float]] | np.ndarray | None = None,
        obstacles: Sequence[Obstacle] = (),
        keep_out: Sequence[tuple[Sequence[Sequence[float]], str]] = (),
        scenario_text: str | None = None,
        metadata: Mapping[str, str] | None = None,
        log_meta: Mapping[str, Any] | None = None,
        origin: Origin = DEFAULT_ORIGIN,
        start_time_ns: int = DEFAULT_START_TIME_NS,
        geojson: Mapping[str, Any] | Sequence[str] | None = None,
        chunk_size: int = 1 << 20,
    ) -> None:
        self.path = Path(path)
        self.origin = check_origin(origin)
        if not (isinstance(start_time_ns, int) and 0 <= start_time_ns < 2**62):
            raise ValueError(
                f"start_time_ns must be an integer in [0, 2^62), got {start_time_ns!r}"
            )
        self.start_time_ns = start_time_ns
        self._geojson = _check_geojson(geojson)
        self._geojson_more: list[str] = []  # compact JSON of each feature
        self._metadata = _check_metadata(metadata)
        self._log_meta = dict(log_meta or {})
        try:
            json.dumps(self._log_meta)
        except (TypeError, ValueError) as e:
            raise ValueError(f"log meta is not JSON-serialisable: {e}") from None
        if not (isinstance(chunk_size, int) and chunk_size > 0):
            raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
        # rows buffered, then encoded in blocks, a chunk's worth at most (a block never spans
        # chunks)
        self._block_rows = max(1, min(4096, chunk_size // _ROW_BYTES))
        self._plan_doc = dict(plan_doc) if plan_doc is not None else None
        self._field_xy = None if field_xy is None else np.asarray(field_xy, dtype=float)
        if self._field_xy is not None and (
            self._field_xy.ndim != 2 or self._field_xy.shape[1] != 2
        ):
            raise ValueError(f"field_xy must have shape (N, 2), got {self._field_xy.shape}")
        self._obstacles = tuple(obstacles)
        self._keep_out = tuple((np.asarray(r, dtype=float).reshape(-1, 2), n) for r, n in keep_out)
        for ob in self._obstacles:
            triangulate_polygon(ob.polygon_xy)  # validate early
        self._footprints: np.ndarray | None = None
        self._static_scene: tuple[int, list[bytes]] | None = None  # (t0, entities)
        self._track: list[np.ndarray] = []
        self._samples: list[tuple] = []  # rows from add_sample, after those in _blocks
        self._blocks: list[tuple[np.ndarray, np.ndarray]] = []  # validated (t_ns, table)
        self._n_buffered = 0
        self._n_rows = 0  # rows encoded (not counting buffered samples)
        self._t0_ns: int | None = None
        self._last_t_ns = -1
        self._closed = False

        check_target(self.path)  # the rename at close writes over a regular file only
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.partial_path = self.path.with_name(
            f".{self.path.name}.{os.getpid()}.{os.urandom(4).hex()}.partial"
        )
        self._f = open(self.partial_path, "wb")
        try:
            self._m = McapFile(
                self._f, library=f"skysweep {software_version()}", chunk_size=chunk_size
            )
            self._ch: dict[str, int] = {}
            for topic, name in CHANNEL_SCHEMAS.items():
                sid = self._m.add_schema(name, "protobuf", SCHEMAS[name])
                self._ch[topic] = self._m.add_channel(topic, "protobuf", sid)
            if scenario_text is not None:
                self._m.add_attachment(
                    "scenario.yaml", "application/yaml", scenario_text.encode("utf-8")
                )
            if self._plan_doc is not None:
                if plan_json is None:
                    plan_json = json.dumps(self._plan_doc, separators=(",", ":"))
                self._m.add_attachment("plan.json", "application/json", plan_json.encode("utf-8"))
            self._f.flush()
        except BaseException:
            self._f.close()
            self.partial_path.unlink(missing_ok=True)
            raise

    # context manager ------------------------------------------------------------------

    def __enter__(self) -> FlightMcapWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        status = "complete" if exc_type is None else f"interrupted: {exc_type.__name__}"
        self.close(status=status)

    # rows -------------------------------------------------------------------------------

    def add_sample(self, row: Mapping[str, float | int]) -> None:
        """One log row: a mapping with every FlightLog column name to a scalar."""
        if self._closed:
            raise ValueError("FlightMcapWriter is closed")
        missing = [c for c in ALL_COLUMNS if c not in row]
        if missing:
            raise ValueError(f"flight log row is missing columns: {', '.join(missing)}")
        t, prim = row["t_ns"], row["primitive"]
        if not isinstance(t, int | np.integer) or isinstance(t, bool):
            raise ValueError(f"t_ns must be an integer, got {t!r}")
        if not isinstance(prim, int | np.integer) or isinstance(prim, bool):
            raise ValueError(f"primitive must be an integer, got {prim!r}")
        t = int(t)
        if t < max(self._last_t_ns, 0):
            raise ValueError("t_ns must be non-negative and non-decreasing across rows")
        vals = tuple(float(row[c]) for c in FLOAT_COLUMNS)  # ValueError / TypeError if not
        if self._t0_ns is None:
            self._start(t)
        self._samples.append((t, int(prim), vals))
        self._last_t_ns = t
        self._n_buffered += 1
        if self._n_buffered >= self._block_rows:
            self._flush_buffer()

    def add_log(self, log: FlightLog) -> None:
        self.add_rows(log.columns())

    def add_rows(self, cols: Mapping[str, np.ndarray]) -> None:
        """A chunk of rows: every FlightLog column as an (n,) array, t_ns non-decreasing."""
        if self._closed:
            raise ValueError("FlightMcapWriter is closed")
        missing = [c for c in ALL_COLUMNS if c not in cols]
        if missing:
            raise ValueError(f"flight log row is missing columns: {', '.join(missing)}")
        t = np.asarray(cols["t_ns"])
        if t.ndim != 1 or not np.issubdtype(t.dtype, np.integer):
            raise ValueError("t_ns must be a 1-D integer array")
        n = t.shape[0]
        if n == 0:
            return
        t = t.astype(np.int64)
        if t[0] < max(self._last_t_ns, 0) or np.any(np.diff(t) < 0):
            raise ValueError("t_ns must be non-negative and non-decreasing across rows")
        prim = np.asarray(cols["primitive"])
        if not np.issubdtype(prim.dtype, np.integer):
            raise ValueError("primitive must be an integer column")
        floats = [np.asarray(cols[c]) for c in FLOAT_COLUMNS]
        bad = [
            c for c, a in zip(TELEMETRY_COLUMNS, [prim, *floats], strict=True) if a.shape != (n,)
        ]
        if bad:
            raise ValueError(f"flight log columns of unequal length: {', '.join(bad)}")
        table = _telemetry_table(t, prim)
        for j, a in enumerate(floats, start=_TIMES + 1):
            table[:, j] = a
        if self._t0_ns is None:
            self._start(int(t[0]))
        self._samples_to_block()
        self._blocks.append((t, table))
        self._last_t_ns = int(t[-1])
        self._n_buffered += n
        if self._n_buffered >= self._block_rows:
            self._flush_buffer()

    def _start(self, t0_ns: int) -> None:
        self._t0_ns = t0_ns
        self._write_scene(final=False)
        self._write_geojson(final=False)

    def _samples_to_block(self) -> None:
        if not self._samples:
            return
        rows, self._samples = self._samples, []
        t = np.array([r[0] for r in rows], dtype=np.int64)
        table = _telemetry_table(t, [r[1] for r in rows])
        table[:, _TIMES + 1 :] = [r[2] for r in rows]
        self._blocks.append((t, table))

    def _flush_buffer(self) -> None:
        """Encode every buffered row."""
        self._samples_to_block()
        blocks, self._blocks, self._n_buffered = self._blocks, [], 0
        if len(blocks) == 1:
            self._encode(*blocks[0])
        elif blocks:
            self._encode(
                np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks])
            )

    def _encode(self, t: np.ndarray, table: np.ndarray) -> None:
        """Encode rows (t_ns, and the /telemetry table: the time in s and ns, then the
        TELEMETRY_COLUMNS) in blocks of at most a chunk's rows."""
        col = {c: j for j, c in enumerate(TELEMETRY_COLUMNS, start=_TIMES)}
        k = self._block_rows
        for a in range(0, t.shape[0], k):
            tb, tab = t[a : a + k], table[a : a + k]
            if int(tb[-1]) >= _MAX_T_NS:
                raise ValueError(f"t_ns must be below 2^53 ns (104 days), got {int(tb[-1])}")
            xyz = tab[:, [col["x_m"], col["y_m"], col["z_m"]]]
            q = attitude_quaternion(
                tab[:, col["roll_rad"]], tab[:, col["pitch_rad"]], tab[:, col["yaw_rad"]]
            )
            pose = np.concatenate([xyz, q], axis=1)
            fix = np.column_stack(
                [tab[:, col["lat_deg"]], tab[:, col["lon_deg"]], self.origin[2] + xyz[:, 2]]
            )
            seq = self._n_rows + np.arange(tb.shape[0])
            blk = encode_rows(
                tb + self.start_time_ns,
                seq,
                [
                    (self._ch["/tf"], TF_TEMPLATE, pose),
                    (self._ch["/gps"], FIX_TEMPLATE, fix),
                    (self._ch["/telemetry"], TELEMETRY_TEMPLATE, tab),
                ],
            )
            self._m.add_block(blk)
            if tb.shape[0] == k:  # a full block is a chunk: out now, its buffers freed
                self._m.flush_chunk()
            self._track.append(xyz)
            self._n_rows += tb.shape[0]

    def set_footprints(self, footprints_xy: np.ndarray | None) -> None:
        """Camera footprints (K, 4, 2) of the usable frames, drawn in the final scene."""
        if footprints_xy is None:
            self._footprints = None
            return
        fp = np.asarray(footprints_xy, dtype=float)
        if fp.size and (fp.ndim != 3 or fp.shape[1:] != (4, 2)):
            raise ValueError(f"footprints_xy must have shape (K, 4, 2), got {fp.shape}")
        self._footprints = fp.reshape(-1, 4, 2)

    # closing ------------------------------------------------------------------------------

    def add_geojson_features(self, features: Sequence[Mapping[str, Any]]) -> None:
        """GeoJSON Features known only after the flight (the coverage gaps): at close, /geojson
        gets a second message, the FeatureCollection given at open plus these."""
        more = _check_geojson({"type": "FeatureCollection", "features": list(features)})
        self._geojson_more += more[1] if more else []

    def _t0_utc_ns(self) -> int:
        return self.start_time_ns + (self._t0_ns if self._t0_ns is not None else 0)

    def _write_geojson(self, *, final: bool) -> None:
        if self._geojson is None and not self._geojson_more:
            return
        if final and not self._geojson_more:
            return  # nothing new since the first message
        text = _collection_json(
            self._geojson or _EMPTY_COLLECTION, self._geojson_more if final else ()
        )
        msg = pb_string(FIELDS["foxglove.GeoJSON"]["geojson"], text)
        self._m.add_block(single_record(self._ch["/geojson"], self._t0_utc_ns(), int(final), msg))

    def _write_scene(self, *, final: bool) -> None:
        """/scene: the static entities (encoded once, at the first message), then, in the
        final message, the flown track and the footprints; the aircraft model in both."""
        t0 = self._t0_utc_ns()
        if self._static_scene is None or self._static_scene[0] != t0:
            ents = static_entities(
                t0,
                field_xy=self._field_xy,
                obstacles=self._obstacles,
                keep_out=self._keep_out,
                plan_doc=self._plan_doc,
            )
            self._static_scene = (t0, ents)
        track = np.concatenate(self._track) if (final and self._track) else None
        more = flight_entities(
            t0, track_xyz=track, footprints_xy=self._footprints if final else None
        )
        scene = scene_update_bytes(self._static_scene[1] + more)
        self._m.add_block(single_record(self._ch["/scene"], t0, int(final), scene))

    def close(self, status: str = "complete") -> None:
        """Finish the file (summary, metadata) and move it into place. Idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self._finish_file(status)
        except OSError as e:
            self.partial_path.unlink(missing_ok=True)  # nothing half-written (a full disk)
            raise OSError(e.errno, e.strerror, str(self.path)) from e
        except BaseException:
            self.partial_path.unlink(missing_ok=True)
            raise

    def _finish_file(self, status: str) -> None:
        """Write the buffered rows and the summary, and rename the file into place."""
        try:
            self._flush_buffer()
            if self._t0_ns is None:
                self._write_geojson(final=False)  # no rows: the map still shows the field
            self._write_scene(final=True)
            self._write_geojson(final=True)
            self._m.flush_chunk()
            lat, lon, alt = self.origin
            start = dt.datetime.fromtimestamp(self.start_time_ns // 10**9, dt.UTC)
            info = {
                **self._metadata,
                "software_version": self._metadata.get("software_version", software_version()),
                "origin_lat_deg": repr(lat),
                "origin_lon_deg": repr(lon),
                "origin_alt_m": repr(alt),
                "start_time_utc": start.isoformat().replace("+00:00", "Z"),
                "start_time_ns": str(self.start_time_ns),
            }
            rev = self._metadata.get("git_revision") or git_revision()
            if rev:
                info["git_revision"] = rev
            self._m.add_metadata("skysweep", info)
            self._m.add_metadata(
                "skysweep.flightlog",
                {
                    "format": FORMAT,
                    "columns": ",".join(ALL_COLUMNS),
                    "n_rows": str(self._n_rows),
                    "status": status,
                    "meta_json": json.dumps(self._log_meta, sort_keys=True),
                },
            )
            self._m.finish()
            self._f.flush()
            os.fsync(self._f.fileno())
        finally:
            self._f.close()
        os.replace(self.partial_path, self.path)


def write_flight_mcap(
    path: str | os.PathLike,
    log: FlightLog,
    *,
    plan_doc: Mapping[str, Any] | None = None,
    plan_json: str | None = None,
    field_xy: Sequence[Sequence[float]] | np.ndarray | None = None,
    obstacles: Sequence[Obstacle] = (),
    keep_out: Sequence[tuple[Sequence[Sequence[float]], str]] = (),
    footprints_xy: np.ndarray | None = None,
    scenario_text: str | None = None,
    metadata: Mapping[str, str] | None = None,
    origin: Origin = DEFAULT_ORIGIN,
    start_time_ns: int = DEFAULT_START_TIME_NS,
    geojson: Mapping[str, Any] | Sequence[str] | None = None,
    geojson_after: Sequence[Mapping[str, Any]] = (),
) -> None:
    """Write a whole FlightLog as an MCAP file (atomically; see the module docstring);
    `geojson_after`: the Features `add_geojson_features` adds (coverage gaps)."""
    with FlightMcapWriter(
        path,
        plan_doc=plan_doc,
        plan_json=plan_json,
        field_xy=field_xy,
        obstacles=obstacles,
        keep_out=keep_out,
        scenario_text=scenario_text,
        metadata=metadata,
        log_meta=log.meta,
        origin=origin,
        start_time_ns=start_time_ns,
        geojson=geojson,
    ) as w:
        w.add_log(log)
        w.set_footprints(footprints_xy)
        w.add_geojson_features(geojson_after)
