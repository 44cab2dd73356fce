"""Flight logs as MCAP files for replay in Foxglove, and their exact reading back.

The flown track, attitude and controller telemetry of a simulated coverage flight (the thesis's
evaluation flights, 000_1dbc527427ca7ccc ch. 5) are written with the `mcap` library, every
channel in protobuf encoding with one of Foxglove's well-known `foxglove.*` schemas (from
`foxglove-schemas-protobuf`), so Foxglove shows the file with no extension.

Channels (log time = the FlightLog's `t_ns`, nanoseconds since the flight's start):

- `/tf` foxglove.FrameTransform, parent `world`, child `aircraft`, one per log row;
- `/pose` foxglove.PoseInFrame, the same pose in frame `world`, one per row;
- `/gps` foxglove.LocationFix, latitude/longitude from the log, altitude = origin alt_m + z_m
  (ground is flat at the origin's height), one per row;
- `/telemetry` foxglove.JointStates, one per row: one "joint" per FlightLog column (every column
  but `t_ns`, which is the log time), `name` = the column name, `position` = the value as a
  double. The Plot panel reads it with a filter, e.g.
  `/telemetry.joints[:]{name=="airspeed_mps"}.position` (`.@degrees` for angles). This channel
  is also the lossless store: doubles and the uint64 log time carry every column exactly
  (`primitive` is an integer below 2^53), so `read_flight_mcap` rebuilds the FlightLog bit for
  bit from it. A foxglove schema that carries named numbers is used rather than a custom one
  because every channel's schema must be a `foxglove.*` schema.
- `/scene` foxglove.SceneUpdate at the first log time: field polygon (line loop at ground
  level), obstacles (prisms extruded from their polygon footprint as triangle lists, any simple
  polygon, with a name label), the planned trajectory (`plan_doc["trajectory"]`, line strip) and
  covering segments (line list), the flown track (line strip), the camera footprints of usable
  frames (translucent triangles and outlines), and a small aircraft model locked to the
  `aircraft` frame. The static part is written when the file is opened; the whole scene is
  written again (same ids, same time) when it is closed, once the track and footprints are known.

Metadata records: `skysweep` (the caller's `metadata` plus `software_version`, `git_revision`
when known, and the origin), `skysweep.flightlog` (`format`, `columns`, `n_rows`, `status`
"complete" or "interrupted: <exception>", `meta_json` = the FlightLog's meta dict as JSON).
Attachments: `scenario.yaml` (the scenario text) and `plan.json` (the plan document).

Frames. World is ENU (x east, y north, z up). The aircraft frame is FLU (x forward, y left wing,
z up), the ROS / Foxglove body convention. The log's attitude is aviation: roll + right wing
down, pitch + nose up, yaw ENU counter-clockwise from east. In FLU a right-wing-down roll is a
positive rotation about +x (it lifts the left wing, +y, toward +z), a nose-up pitch is a
*negative* rotation about +y (a positive one takes +x toward -z), and the ENU yaw is a positive
rotation about +z. So, intrinsic z-y-x:

    R_world<-aircraft = Rz(yaw) Ry(-pitch) Rx(roll),   q = qz(yaw) qy(-pitch) qx(roll),

which equals the FRD body-to-ENU matrix of `sim.evaluate.camera.body_to_enu` times
diag(1, -1, -1) (FRD -> FLU); tests pin that.

Encoding (issue 6: logging must cost well under 20 % of the flight's wall time). The four
per-row messages have a fixed layout, so they are not built as protobuf objects: for a block of
rows, numpy writes the protobuf wire format directly (a byte template per message with the
doubles put in at fixed offsets, then the Timestamp field, whose two varints are the only
variable bytes; every field is written, zeros included, and the timestamp comes last -- both
valid protobuf, parsed exactly like the canonical form, which the tests check against the
protobuf parser), and the MCAP Message records around them. `_McapFile` writes the MCAP file
itself (chunked, zstd level 1, CRCs, Message Index per chunk, full summary with Chunk /
Attachment / Metadata indexes and Statistics, the layout `mcap.writer.Writer` produces) because
that writer's per-message Python call was most of the old cost. Every channel keeps every row
(no decimation: the display channels cost little once encoded in bulk). Measured by
`benchmarks/mcap_bench.py`: ~11 ms per 1000 rows for a whole log, 12x the protobuf-object +
`mcap.Writer` implementation; a 14 000-row demo flight writes in ~0.15 s. `read_flight_mcap`
reads this writer's /telemetry layout with numpy and any other valid encoding with protobuf.

Incremental writing: `FlightMcapWriter` is a context manager; rows go in with `add_sample` (one
row) or `add_rows` (a chunk); they are buffered and encoded 200 rows (10 s at 20 Hz) at a time,
and written to the file (and flushed to the OS) a chunk of ~1 MiB (~1000 rows) at a time.
`close()` runs on leaving the `with` block whatever happened, KeyboardInterrupt included, writes
the buffered rows, the summary, and renames `<path>.partial` over `path`, so an interrupted
flight still leaves a complete, readable file (status "interrupted: ..."). A process killed
outright leaves `<path>.partial` with every chunk finished so far, readable with
`read_flight_mcap(..., allow_truncated=True)`.
"""

from __future__ import annotations

import functools
import json
import os
import struct
import subprocess
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import zstandard
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.JointState_pb2 import JointState
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.LocationFix_pb2 import LocationFix
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.message import DecodeError
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.data_stream import RecordBuilder
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import NonSeekingReader, make_reader
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC
from mcap_protobuf.schema import build_file_descriptor_set
from shapely.geometry import Polygon

from planner.mission import Obstacle
from sim.geo.geodesy import DEFAULT_ORIGIN, Origin, check_origin
from sim.log.flightlog import FLOAT_COLUMNS, INT_COLUMNS, FlightLog

FORMAT = "skysweep.flightlog/1"
WORLD_FRAME = "world"
AIRCRAFT_FRAME = "aircraft"
# Columns carried by /telemetry, in this order (t_ns is the log time).
TELEMETRY_COLUMNS: tuple[str, ...] = ("primitive", *FLOAT_COLUMNS)
ALL_COLUMNS: tuple[str, ...] = (*INT_COLUMNS, *FLOAT_COLUMNS)
_GROUND_LIFT_M = 0.05  # draw ground-level lines just above z = 0 so they do not flicker


# --------------------------------------------------------------------------- attitude


def attitude_quaternion(
    roll_rad: np.ndarray | float, pitch_rad: np.ndarray | float, yaw_rad: np.ndarray | float
) -> np.ndarray:
    """(N, 4) quaternions (x, y, z, w) of the FLU aircraft frame in ENU, see module docstring."""
    r = np.atleast_1d(np.asarray(roll_rad, dtype=float)) / 2.0
    p = -np.atleast_1d(np.asarray(pitch_rad, dtype=float)) / 2.0
    y = np.atleast_1d(np.asarray(yaw_rad, dtype=float)) / 2.0
    r, p, y = np.broadcast_arrays(r, p, y)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    # qz(y) * qy(p) * qx(r), Hamilton product
    w = cy * cp * cr + sy * sp * sr
    x = cy * cp * sr - sy * sp * cr
    yy = cy * sp * cr + sy * cp * sr
    z = sy * cp * cr - cy * sp * sr
    return np.stack([x, yy, z, w], axis=-1)


def quaternion_matrix(q_xyzw: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotation matrices of unit quaternions (x, y, z, w)."""
    q = np.atleast_2d(np.asarray(q_xyzw, dtype=float))
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


# --------------------------------------------------------------------------- helpers


@functools.lru_cache(maxsize=1)
def software_version() -> str:
    try:
        from importlib.metadata import version

        return version("skysweep")
    except Exception:
        return "0.1.0"


@functools.lru_cache(maxsize=1)
def git_revision() -> str | None:
    """HEAD of the repository this module lives in, None when unknown."""
    try:
        out = subprocess.run(
            ["git", "-C", str(Path(__file__).resolve().parent), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    rev = out.stdout.strip()
    return rev if out.returncode == 0 and len(rev) == 40 else None


def _stamp(t_ns: int) -> Timestamp:
    return Timestamp(seconds=t_ns // 1_000_000_000, nanos=t_ns % 1_000_000_000)


def _color(r: float, g: float, b: float, a: float = 1.0) -> Color:
    return Color(r=r, g=g, b=b, a=a)


def _prim(cls: Any, *, points: np.ndarray, **kw: Any) -> Any:
    """A Line/TriangleList primitive with (N, 3) `points`, merged in from their wire encoding
    (the same message as `points=[Point3(...), ...]`, without N Python objects)."""
    prim = cls(**kw)
    xyz = np.asarray(points, dtype=float).reshape(-1, 3)
    tpl = _point_template(_field_no(cls, "points"))
    prim.MergeFromString(tpl.fill(xyz).tobytes())
    return prim


def _triangulate(polygon_xy: Sequence[Sequence[float]]) -> np.ndarray:
    """(T, 3, 2) triangles exactly covering a simple polygon (constrained Delaunay)."""
    poly = Polygon(polygon_xy)
    if not poly.is_valid or poly.area <= 0.0:
        raise ValueError(f"obstacle polygon is not a valid simple polygon: {polygon_xy!r}")
    tris = shapely.constrained_delaunay_triangles(poly)
    out = [np.asarray(t.exterior.coords, dtype=float)[:3] for t in tris.geoms]
    return np.asarray(out, dtype=float).reshape(-1, 3, 2)


def prism_triangles(polygon_xy: Sequence[Sequence[float]], height_m: float) -> np.ndarray:
    """(T, 3, 3) triangles of a vertical prism: the top face and the side walls."""
    top2 = _triangulate(polygon_xy)
    top = np.concatenate([top2, np.full((*top2.shape[:2], 1), float(height_m))], axis=-1)
    ring = np.asarray(Polygon(polygon_xy).exterior.coords, dtype=float)[:-1]
    a = ring
    b = np.roll(ring, -1, axis=0)
    z0 = np.zeros((len(a), 1))
    z1 = np.full((len(a), 1), float(height_m))
    a0, a1 = np.hstack([a, z0]), np.hstack([a, z1])
    b0, b1 = np.hstack([b, z0]), np.hstack([b, z1])
    walls = np.concatenate([np.stack([a0, b0, b1], 1), np.stack([a0, b1, a1], 1)], axis=0)
    return np.concatenate([top, walls], axis=0)


def _aircraft_model() -> np.ndarray:
    """(T, 3, 3) a flat glider in the FLU aircraft frame: 4 m span, 2.5 m long."""
    return np.array(
        [
            [[1.2, 0.0, 0.0], [-0.2, 2.0, 0.0], [-0.2, -2.0, 0.0]],  # wing
            [[1.5, 0.0, 0.0], [-1.3, 0.15, 0.0], [-1.3, -0.15, 0.0]],  # fuselage
            [[-0.9, 0.0, 0.0], [-1.3, 0.7, 0.0], [-1.3, -0.7, 0.0]],  # tailplane
            [[-0.9, 0.0, 0.0], [-1.3, 0.0, 0.6], [-1.3, 0.0, 0.0]],  # fin
        ]
    )


# --------------------------------------------------------------------------- scene


def _scene_update(
    t_ns: int,
    *,
    field_xy: np.ndarray | None,
    obstacles: Sequence[Obstacle],
    plan_doc: Mapping[str, Any] | None,
    track_xyz: np.ndarray | None,
    footprints_xy: np.ndarray | None,
) -> SceneUpdate:
    stamp = _stamp(t_ns)
    ents: list[SceneEntity] = []

    def entity(eid: str, frame: str = WORLD_FRAME, **kw: Any) -> SceneEntity:
        return SceneEntity(timestamp=stamp, frame_id=frame, id=eid, **kw)

    if field_xy is not None and len(field_xy) >= 3:
        f = np.asarray(field_xy, dtype=float)
        line = _prim(
            LinePrimitive,
            type=LinePrimitive.LINE_LOOP,
            thickness=3.0,
            scale_invariant=True,
            points=np.column_stack([f, np.full(len(f), _GROUND_LIFT_M)]),
            color=_color(0.1, 0.8, 0.2),
        )
        ents.append(entity("field", lines=[line]))
    for i, ob in enumerate(obstacles):
        tris = prism_triangles(ob.polygon_xy, ob.height_m).reshape(-1, 3)
        c = np.asarray(ob.polygon_xy, dtype=float).mean(axis=0)
        label = TextPrimitive(
            pose=Pose(
                position=Vector3(x=float(c[0]), y=float(c[1]), z=float(ob.height_m) + 2.0),
                orientation=Quaternion(w=1.0),
            ),
            billboard=True,
            font_size=14.0,
            scale_invariant=True,
            color=_color(1.0, 1.0, 1.0),
            text=f"{ob.name or f'obstacle {i}'} ({ob.height_m:g} m)",
        )
        ents.append(
            entity(
                f"obstacle/{i}",
                triangles=[
                    _prim(
                        TriangleListPrimitive,
                        pose=Pose(orientation=Quaternion(w=1.0)),
                        points=tris,
                        color=_color(0.85, 0.2, 0.15, 0.7),
                    )
                ],
                texts=[label],
            )
        )
    if plan_doc is not None:
        traj = np.asarray(plan_doc.get("trajectory") or [], dtype=float).reshape(-1, 3)
        lines = []
        if len(traj) >= 2:
            lines.append(
                _prim(
                    LinePrimitive,
                    type=LinePrimitive.LINE_STRIP,
                    thickness=2.0,
                    scale_invariant=True,
                    points=traj,
                    color=_color(0.2, 0.5, 1.0, 0.9),
                )
            )
        segs = plan_doc.get("segments") or []
        if segs:
            ends = np.array([[s["start"], s["end"]] for s in segs], dtype=float).reshape(-1, 3)
            lines.append(
                _prim(
                    LinePrimitive,
                    type=LinePrimitive.LINE_LIST,
                    thickness=4.0,
                    scale_invariant=True,
                    points=ends,
                    color=_color(1.0, 0.85, 0.1, 0.9),
                )
            )
        if lines:
            ents.append(entity("plan", lines=lines))
    if track_xyz is not None and len(track_xyz) >= 2:
        ok = np.all(np.isfinite(track_xyz), axis=1)
        line = _prim(
            LinePrimitive,
            type=LinePrimitive.LINE_STRIP,
            thickness=2.0,
            scale_invariant=True,
            points=track_xyz[ok],
            color=_color(1.0, 0.4, 0.9),
        )
        ents.append(entity("flown_track", lines=[line]))
    if footprints_xy is not None and len(footprints_xy) > 0:
        fp = np.asarray(footprints_xy, dtype=float)
        if fp.ndim != 3 or fp.shape[1:] != (4, 2):
            raise ValueError(f"footprints_xy must have shape (K, 4, 2), got {fp.shape}")
        fp3 = np.concatenate([fp, np.full((*fp.shape[:2], 1), 2 * _GROUND_LIFT_M)], axis=-1)
        tris = fp3[:, [0, 1, 2, 0, 2, 3], :].reshape(-1, 3)
        edges = fp3[:, [0, 1, 1, 2, 2, 3, 3, 0], :].reshape(-1, 3)
        ents.append(
            entity(
                "footprints",
                triangles=[
                    _prim(
                        TriangleListPrimitive,
                        pose=Pose(orientation=Quaternion(w=1.0)),
                        points=tris,
                        color=_color(0.3, 0.9, 1.0, 0.12),
                    )
                ],
                lines=[
                    _prim(
                        LinePrimitive,
                        type=LinePrimitive.LINE_LIST,
                        thickness=1.0,
                        scale_invariant=True,
                        points=edges,
                        color=_color(0.3, 0.9, 1.0, 0.5),
                    )
                ],
            )
        )
    ents.append(
        entity(
            "aircraft_model",
            frame=AIRCRAFT_FRAME,
            frame_locked=True,
            triangles=[
                _prim(
                    TriangleListPrimitive,
                    pose=Pose(orientation=Quaternion(w=1.0)),
                    points=_aircraft_model().reshape(-1, 3),
                    color=_color(1.0, 0.6, 0.0),
                )
            ],
        )
    )
    return SceneUpdate(entities=ents)


# --------------------------------------------------------------------------- protobuf wire format

# The per-row messages (/tf, /pose, /gps, /telemetry) have a fixed layout: constant strings and
# doubles, plus a Timestamp. They are encoded here for a whole block of rows at once with numpy
# (protobuf encoding spec, https://protobuf.dev/programming-guides/encoding/): a fixed part (a
# byte template with the doubles written in at known offsets) followed by the `timestamp` field,
# whose two varints are the only variable-length bytes. Every field is written, zeros included
# (valid protobuf, parsed like the canonical form); the timestamp goes last (fields may come in
# any order), which keeps the fixed part at fixed offsets for the fast reader.

_WIRE_VARINT, _WIRE_I64, _WIRE_LEN = 0, 1, 2
_DOUBLE = object()  # placeholder for an 8-byte little-endian double in a template


def _varint(v: int) -> bytes:
    out = bytearray()
    while True:
        b, v = v & 0x7F, v >> 7
        if not v:
            out.append(b)
            return bytes(out)
        out.append(b | 0x80)


def _key(field_no: int, wire: int) -> bytes:
    return _varint(field_no << 3 | wire)


def _size(parts: Sequence[Any]) -> int:
    return sum(8 if p is _DOUBLE else len(p) for p in parts)


def _f_double(field_no: int) -> list[Any]:
    return [_key(field_no, _WIRE_I64), _DOUBLE]


def _f_str(field_no: int, s: str) -> list[Any]:
    b = s.encode("utf-8")
    return [_key(field_no, _WIRE_LEN) + _varint(len(b)) + b]


def _f_msg(field_no: int, parts: list[Any]) -> list[Any]:
    return [_key(field_no, _WIRE_LEN) + _varint(_size(parts)), *parts]


@dataclass(frozen=True)
class _Template:
    """A fixed message layout: `data` with zeros where the doubles go, their byte offsets."""

    data: bytes
    slots: tuple[int, ...]
    ts_key: int  # key byte of the Timestamp field appended after the fixed part (0: none)

    @classmethod
    def of(cls, parts: list[Any], ts_field: int | None) -> _Template:
        data, slots = bytearray(), []
        for p in parts:
            if p is _DOUBLE:
                slots.append(len(data))
                data += bytes(8)
            else:
                data += p
        key = _key(ts_field, _WIRE_LEN) if ts_field is not None else b"\0"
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


def _vec3(field_no: int) -> list[Any]:
    return _f_msg(field_no, [*_f_double(1), *_f_double(2), *_f_double(3)])


def _quat(field_no: int) -> list[Any]:
    return _f_msg(field_no, [*_f_double(1), *_f_double(2), *_f_double(3), *_f_double(4)])


def _field_no(cls: Any, name: str) -> int:
    return cls.DESCRIPTOR.fields_by_name[name].number


@functools.lru_cache(maxsize=4)
def _point_template(field_no: int) -> _Template:
    """One foxglove.Point3 {x, y, z} as field `field_no` of its parent."""
    return _Template.of(
        _f_msg(field_no, [p for n in "xyz" for p in _f_double(_field_no(Point3, n))]), ts_field=None
    )


# foxglove.FrameTransform: parent, child, translation (x, y, z), rotation (x, y, z, w)
_TF = _Template.of(
    [
        *_f_str(_field_no(FrameTransform, "parent_frame_id"), WORLD_FRAME),
        *_f_str(_field_no(FrameTransform, "child_frame_id"), AIRCRAFT_FRAME),
        *_vec3(_field_no(FrameTransform, "translation")),
        *_quat(_field_no(FrameTransform, "rotation")),
    ],
    _field_no(FrameTransform, "timestamp"),
)
# foxglove.PoseInFrame: frame, pose {position (x, y, z), orientation (x, y, z, w)}
_POSE = _Template.of(
    [
        *_f_str(_field_no(PoseInFrame, "frame_id"), WORLD_FRAME),
        *_f_msg(
            _field_no(PoseInFrame, "pose"),
            [*_vec3(_field_no(Pose, "position")), *_quat(_field_no(Pose, "orientation"))],
        ),
    ],
    _field_no(PoseInFrame, "timestamp"),
)
# foxglove.LocationFix: frame, latitude, longitude, altitude (covariance type UNKNOWN = 0)
_FIX = _Template.of(
    [
        *_f_str(_field_no(LocationFix, "frame_id"), AIRCRAFT_FRAME),
        *_f_double(_field_no(LocationFix, "latitude")),
        *_f_double(_field_no(LocationFix, "longitude")),
        *_f_double(_field_no(LocationFix, "altitude")),
    ],
    _field_no(LocationFix, "timestamp"),
)
# foxglove.JointStates: one JointState {name, position} per telemetry column
_TEL = _Template.of(
    [
        p
        for name in TELEMETRY_COLUMNS
        for p in _f_msg(
            _field_no(JointStates, "joints"),
            [
                *_f_str(_field_no(JointState, "name"), name),
                *_f_double(_field_no(JointState, "position")),
            ],
        )
    ],
    _field_no(JointStates, "timestamp"),
)


def _varint_cols(v: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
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
_OP_MESSAGE, _OP_MESSAGE_INDEX, _OP_CHUNK = Opcode.MESSAGE, Opcode.MESSAGE_INDEX, Opcode.CHUNK


@dataclass(frozen=True)
class _Block:
    """Message records of consecutive log rows: `blob` holds, row after row, one record per
    channel of `channels`; `row_end[i]` is the end offset of row i in `blob`; `offsets[k][i]` the
    offset of row i's record on channel k."""

    blob: bytes
    t_ns: np.ndarray
    row_end: np.ndarray
    channels: tuple[int, ...]
    offsets: tuple[np.ndarray, ...]


def _encode_rows(
    t_ns: np.ndarray, seq: np.ndarray, messages: Sequence[tuple[int, _Template, np.ndarray]]
) -> _Block:
    """MCAP Message records for N rows: per row one message per (channel, template, values)."""
    n = t_ns.shape[0]
    t = t_ns.astype(np.uint64)
    sec, sec_len = _varint_cols(t // np.uint64(1_000_000_000), 5)
    nsec, nsec_len = _varint_cols(t % np.uint64(1_000_000_000), 5)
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
    return _Block(
        blob,
        t_ns.astype(np.int64),
        row_end,
        tuple(ch for ch, _, _ in messages),
        tuple(starts[:, k].copy() for k in range(len(messages))),
    )


def _one_record(ch: int, t_ns: int, seq: int, data: bytes) -> _Block:
    rec = struct.pack("<BQHIQQ", _OP_MESSAGE, _MSG_FIXED + len(data), ch, seq, t_ns, t_ns) + data
    return _Block(
        rec, np.array([t_ns], np.int64), np.array([len(rec)]), (ch,), (np.zeros(1, np.int64),)
    )


# --------------------------------------------------------------------------- MCAP file writer


class _McapFile:
    """A chunked, indexed MCAP file (https://mcap.dev/spec) written from message blocks.

    Layout: magic, Header, Schemas, Channels, Attachments, then Chunks (zstd), each followed by
    its Message Index records, then Metadata, Data End, and the summary (Schemas, Channels,
    Statistics, Chunk / Attachment / Metadata Indexes, Summary Offsets), Footer, magic -- what
    `mcap.writer.Writer` writes, with the records of a chunk built in bulk (`_Block`) instead of
    one Python call per message. The small records are serialised by `mcap.records`. Each chunk
    is flushed to the OS when written, so a killed process leaves every finished chunk readable.
    """

    def __init__(self, f: Any, *, library: str, chunk_size: int, zstd_level: int = 1) -> None:
        self._f = f
        self._chunk_size = int(chunk_size)
        self._zstd = zstandard.ZstdCompressor(level=zstd_level)
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._t_min: int | None = None
        self._t_max = 0
        self._pending: list[tuple[memoryview, np.ndarray, tuple[int, ...], tuple]] = []
        self._pending_len = 0
        self._rb = RecordBuilder()
        f.write(MCAP0_MAGIC)
        self._put(Header(profile="", library=library))

    def _put(self, *records: Any) -> int:
        """Write records at the end of the file; return the offset of the first."""
        offset = self._f.tell()
        for r in records:
            r.write(self._rb)
        self._f.write(self._rb.end())
        return offset

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        s = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(s)
        self._put(s)
        return s.id

    def add_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        c = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=message_encoding,
            schema_id=schema_id,
            metadata={},
        )
        self._channels.append(c)
        self._counts[c.id] = 0
        self._put(c)
        return c.id

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        a = Attachment(create_time=0, log_time=0, name=name, media_type=media_type, data=data)
        offset = self._put(a)
        self._attachment_indexes.append(
            AttachmentIndex(
                offset=offset,
                length=self._f.tell() - offset,
                create_time=0,
                log_time=0,
                data_size=len(data),
                name=name,
                media_type=media_type,
            )
        )

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        offset = self._put(Metadata(name=name, metadata=dict(data)))
        self._metadata_indexes.append(
            MetadataIndex(offset=offset, length=self._f.tell() - offset, name=name)
        )

    def add_block(self, blk: _Block) -> None:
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
        self._f.write(struct.pack("<BQ", _OP_CHUNK, len(body) + len(comp)) + body)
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
            rec = struct.pack("<BQHI", _OP_MESSAGE_INDEX, 6 + len(pairs), ch, len(pairs)) + pairs
            index_offsets[ch] = pos
            pos += len(rec)
            out.append(rec)
            counts[ch] = t.shape[0]
        self._f.write(b"".join(out))
        self._f.flush()
        self._chunk_indexes.append(
            ChunkIndex(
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
        self._put(DataEnd(data_section_crc=0))
        summary_start = self._f.tell()
        rb = RecordBuilder()
        offsets: list[SummaryOffset] = []
        stats = Statistics(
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
        for opcode, group in (
            (Opcode.SCHEMA, self._schemas),
            (Opcode.CHANNEL, self._channels),
            (Opcode.STATISTICS, [stats]),
            (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.ATTACHMENT_INDEX, self._attachment_indexes),
            (Opcode.METADATA_INDEX, self._metadata_indexes),
        ):
            start = rb.count
            for r in group:
                r.write(rb)
            offsets.append(SummaryOffset(opcode, summary_start + start, rb.count - start))
        summary_offset_start = summary_start + rb.count
        for so in offsets:
            so.write(rb)
        summary = rb.end()
        crc = zlib.crc32(summary)
        crc = zlib.crc32(
            struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, summary_offset_start), crc
        )
        self._f.write(summary)
        self._put(Footer(summary_start, summary_offset_start, crc))
        self._f.write(MCAP0_MAGIC)


# --------------------------------------------------------------------------- writer


def _check_metadata(metadata: Mapping[str, str] | None) -> dict[str, str]:
    md = dict(metadata or {})
    bad = [k for k, v in md.items() if not isinstance(k, str) or not isinstance(v, str)]
    if bad:
        raise ValueError(f"metadata keys and values must be strings: {bad!r}")
    return md


_BATCH_ROWS = 200  # rows are buffered and encoded this many at a time (10 s at 20 Hz)


class FlightMcapWriter:
    """Write a flight to MCAP row by row (see the module docstring).

    with FlightMcapWriter(path, plan_doc=doc, field_xy=field, obstacles=obs) as w:
        for row in flight: w.add_sample(row)        # or w.add_rows(columns_chunk)
        w.set_footprints(result.footprints_xy)     # optional, any time before close

    Rows are buffered and encoded `_BATCH_ROWS` (or a bigger `add_rows` chunk) at a time, then
    reach the file a chunk (`chunk_size` bytes, uncompressed) at a time; `close` writes all.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        plan_doc: Mapping[str, Any] | None = None,
        field_xy: Sequence[Sequence[float]] | np.ndarray | None = None,
        obstacles: Sequence[Obstacle] = (),
        scenario_text: str | None = None,
        metadata: Mapping[str, str] | None = None,
        log_meta: Mapping[str, Any] | None = None,
        origin: Origin = DEFAULT_ORIGIN,
        chunk_size: int = 1 << 20,
    ) -> None:
        self.path = Path(path)
        self.origin = check_origin(origin)
        self._metadata = _check_metadata(metadata)
        self._log_meta = dict(log_meta or {})
        try:
            json.dumps(self._log_meta)
        except (TypeError, ValueError) as e:
            raise ValueError(f"log meta is not JSON-serialisable: {e}") from None
        if not (isinstance(chunk_size, int) and chunk_size > 0):
            raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
        self._plan_doc = dict(plan_doc) if plan_doc is not None else None
        self._field_xy = None if field_xy is None else np.asarray(field_xy, dtype=float)
        if self._field_xy is not None and (
            self._field_xy.ndim != 2 or self._field_xy.shape[1] != 2
        ):
            raise ValueError(f"field_xy must have shape (N, 2), got {self._field_xy.shape}")
        self._obstacles = tuple(obstacles)
        for ob in self._obstacles:
            _triangulate(ob.polygon_xy)  # validate early
        self._footprints: np.ndarray | None = None
        self._track: list[np.ndarray] = []
        self._samples: list[tuple] = []  # rows from add_sample, after those in _blocks
        self._blocks: list[tuple[np.ndarray, np.ndarray]] = []  # validated (t_ns, table)
        self._n_buffered = 0
        self._n_rows = 0  # rows encoded (not counting buffered samples)
        self._t0_ns: int | None = None
        self._last_t_ns = -1
        self._closed = False

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.partial_path = self.path.with_name(self.path.name + ".partial")
        self._f = open(self.partial_path, "wb")
        try:
            self._m = _McapFile(
                self._f, library=f"skysweep {software_version()}", chunk_size=chunk_size
            )
            self._ch: dict[str, int] = {}
            for topic, cls in (
                ("/tf", FrameTransform),
                ("/pose", PoseInFrame),
                ("/gps", LocationFix),
                ("/telemetry", JointStates),
                ("/scene", SceneUpdate),
            ):
                sid = self._m.add_schema(
                    cls.DESCRIPTOR.full_name,
                    "protobuf",
                    build_file_descriptor_set(cls).SerializeToString(),
                )
                self._ch[topic] = self._m.add_channel(topic, "protobuf", sid)
            if scenario_text is not None:
                self._m.add_attachment(
                    "scenario.yaml", "application/yaml", scenario_text.encode("utf-8")
                )
            if self._plan_doc is not None:
                data = json.dumps(self._plan_doc, separators=(",", ":")).encode("utf-8")
                self._m.add_attachment("plan.json", "application/json", data)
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
        if self._n_buffered >= _BATCH_ROWS:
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
        table = np.empty((n, len(TELEMETRY_COLUMNS)), dtype=float)
        table[:, 0] = prim
        for j, a in enumerate(floats, start=1):
            table[:, j] = a
        if self._t0_ns is None:
            self._start(int(t[0]))
        self._samples_to_block()
        self._blocks.append((t, table))
        self._last_t_ns = int(t[-1])
        self._n_buffered += n
        if self._n_buffered >= _BATCH_ROWS:
            self._flush_buffer()

    def _start(self, t0_ns: int) -> None:
        self._t0_ns = t0_ns
        self._write_scene(final=False)

    def _samples_to_block(self) -> None:
        if not self._samples:
            return
        rows, self._samples = self._samples, []
        t = np.array([r[0] for r in rows], dtype=np.int64)
        table = np.empty((len(rows), len(TELEMETRY_COLUMNS)), dtype=float)
        table[:, 0] = [r[1] for r in rows]
        table[:, 1:] = [r[2] for r in rows]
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
        """Encode rows (t_ns, TELEMETRY_COLUMNS table) in blocks of at most 4096 rows."""
        col = {c: j for j, c in enumerate(TELEMETRY_COLUMNS)}
        for a in range(0, t.shape[0], 4096):
            tb, tab = t[a : a + 4096], table[a : a + 4096]
            xyz = tab[:, [col["x_m"], col["y_m"], col["z_m"]]]
            q = attitude_quaternion(
                tab[:, col["roll_rad"]], tab[:, col["pitch_rad"]], tab[:, col["yaw_rad"]]
            )
            pose = np.concatenate([xyz, q], axis=1)
            fix = np.column_stack(
                [tab[:, col["lat_deg"]], tab[:, col["lon_deg"]], self.origin[2] + xyz[:, 2]]
            )
            seq = self._n_rows + np.arange(tb.shape[0])
            blk = _encode_rows(
                tb,
                seq,
                [
                    (self._ch["/tf"], _TF, pose),
                    (self._ch["/pose"], _POSE, pose),
                    (self._ch["/gps"], _FIX, fix),
                    (self._ch["/telemetry"], _TEL, tab),
                ],
            )
            self._m.add_block(blk)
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

    def _write_scene(self, *, final: bool) -> None:
        t0 = self._t0_ns if self._t0_ns is not None else 0
        track = np.concatenate(self._track) if (final and self._track) else None
        scene = _scene_update(
            t0,
            field_xy=self._field_xy,
            obstacles=self._obstacles,
            plan_doc=self._plan_doc,
            track_xyz=track,
            footprints_xy=self._footprints if final else None,
        )
        self._m.add_block(
            _one_record(self._ch["/scene"], t0, int(final), scene.SerializeToString())
        )

    def close(self, status: str = "complete") -> None:
        """Finish the file (summary, metadata) and move it into place. Idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self._flush_buffer()
            self._write_scene(final=True)
            self._m.flush_chunk()
            lat, lon, alt = self.origin
            info = {
                **self._metadata,
                "software_version": self._metadata.get("software_version", software_version()),
                "origin_lat_deg": repr(lat),
                "origin_lon_deg": repr(lon),
                "origin_alt_m": repr(alt),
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
    field_xy: Sequence[Sequence[float]] | np.ndarray | None = None,
    obstacles: Sequence[Obstacle] = (),
    footprints_xy: np.ndarray | None = None,
    scenario_text: str | None = None,
    metadata: Mapping[str, str] | None = None,
    origin: Origin = DEFAULT_ORIGIN,
) -> None:
    """Write a whole FlightLog as an MCAP file (atomically; see the module docstring)."""
    with FlightMcapWriter(
        path,
        plan_doc=plan_doc,
        field_xy=field_xy,
        obstacles=obstacles,
        scenario_text=scenario_text,
        metadata=metadata,
        log_meta=log.meta,
        origin=origin,
    ) as w:
        w.add_log(log)
        w.set_footprints(footprints_xy)


# --------------------------------------------------------------------------- reading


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
    """(N, len(TELEMETRY_COLUMNS)) values of /telemetry JointStates messages.

    Messages in this writer's layout (the `_TEL` fixed part, then only the timestamp) are read
    with numpy at the known offsets; any other valid encoding (e.g. canonical protobuf, which
    leaves out zero doubles) is parsed with protobuf.
    """
    n, k = len(datas), len(_TEL.data)
    table = np.empty((n, len(TELEMETRY_COLUMNS)), dtype=float)
    if n == 0:
        return table
    lens = np.fromiter(map(len, datas), dtype=np.int64, count=n)
    head = np.zeros((n, k + 2), dtype=np.uint8)
    fits = lens >= k + 2
    if fits.any():
        joined = b"".join(d[: k + 2] for d, ok in zip(datas, fits.tolist(), strict=True) if ok)
        head[fits] = np.frombuffer(joined, dtype=np.uint8).reshape(-1, k + 2)
    tpl = np.frombuffer(_TEL.data, dtype=np.uint8)
    fast = (
        fits
        & np.all(head[:, _TEL.const_index] == tpl[_TEL.const_index], axis=1)
        & (head[:, k] == _TEL.ts_key)
        & (lens == k + 2 + head[:, k + 1].astype(np.int64))
    )
    table[fast] = head[fast][:, _TEL.slot_index].copy().view("<f8").reshape(-1, table.shape[1])
    names = list(TELEMETRY_COLUMNS)
    for i in np.flatnonzero(~fast).tolist():
        js = JointStates.FromString(datas[i])
        if [j.name for j in js.joints] != names:
            raise _FormatError("/telemetry joints are not the FlightLog columns")
        table[i] = [j.position for j in js.joints]
    return table


def read_flight_mcap(path: str | os.PathLike, *, allow_truncated: bool = False) -> FlightLog:
    """Rebuild the FlightLog exactly from the `/telemetry` channel of a flight MCAP.

    A file cut short (a killed writer's `.partial`) raises ValueError unless `allow_truncated`,
    in which case the rows up to the last complete chunk are returned.
    """
    path = Path(path)
    t_list: list[int] = []
    datas: list[bytes] = []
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
                if schema is None or schema.name != "foxglove.JointStates":
                    raise _FormatError("/telemetry is not foxglove.JointStates")
                t_list.append(msg.log_time)
                datas.append(msg.data)
        except _FormatError as e:
            raise ValueError(f"{path}: {e}") from None
        except (McapError, EOFError, OSError, ValueError, KeyError, struct.error) as e:
            truncated = e
        try:
            table = _decode_telemetry(datas)
        except (_FormatError, DecodeError) as e:
            raise ValueError(f"{path}: {e}") from None
        if truncated is not None and not allow_truncated:
            span = f" (t = {t_list[0] * 1e-9:.2f} .. {t_list[-1] * 1e-9:.2f} s)" if t_list else ""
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
                    if m.metadata.get("format") != FORMAT:
                        raise ValueError(f"{path}: flight log format is not {FORMAT!r}")
                    meta = json.loads(m.metadata.get("meta_json", "{}"))
    if not t_list:
        raise ValueError(f"{path}: no /telemetry rows could be read")
    cols: dict[str, np.ndarray] = {"t_ns": np.asarray(t_list, dtype=np.int64)}
    for j, name in enumerate(TELEMETRY_COLUMNS):
        cols[name] = table[:, j]
    prim = cols["primitive"]
    if not np.all(np.isfinite(prim)) or np.any(prim != np.round(prim)):
        raise ValueError(f"{path}: primitive column holds non-integer values")
    cols["primitive"] = prim.astype(np.int64)
    return FlightLog.from_columns(cols, meta)
