"""The Foxglove 3-D scene of a flight MCAP: field, obstacles, plan, flown track, footprints.

`/scene` is one foxglove.SceneUpdate at the first log time of a simulated coverage flight (the
thesis's evaluation flights, 000_1dbc527427ca7ccc ch. 5): the field polygon (line loop at ground
level), the keep-out zones in it (blue line loops, labelled), the obstacles (prisms extruded
from their polygon footprint as triangle lists, any simple polygon, with a name label), the
planned trajectory (`plan_doc["trajectory"]`, line
strip) and covering segments (line list), the flown track (line strip), the camera footprints
of the usable frames (translucent triangles and outlines), and a small aircraft model locked to
the `aircraft` frame. `sim.log.mcap.flight` writes its static part when the file is opened and
the whole scene again (same ids, same time) when it is closed, once the track and footprints
are known. Every message is written here in protobuf's own wire format, without the protobuf
runtime (`sim.log.mcap.wire`'s canonical fields; field numbers from `sim.log.mcap.schema_store`),
the points of a primitive in bulk, without one Python object per point; the tests check the
bytes are what protobuf writes for the message they decode to.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.mission import Obstacle
from sim.log.mcap.messages import AIRCRAFT_FRAME, WORLD_FRAME
from sim.log.mcap.schema_store import FIELDS, LINE_TYPES
from sim.log.mcap.wire import pb_double, pb_message, pb_points, pb_string, pb_varint

_GROUND_LIFT_M = 0.05  # draw ground-level lines just above z = 0 so they do not flicker
_ENTITY = FIELDS["foxglove.SceneEntity"]
_LINE = FIELDS["foxglove.LinePrimitive"]
_TRIANGLES = FIELDS["foxglove.TriangleListPrimitive"]
_TEXT = FIELDS["foxglove.TextPrimitive"]
_POSE = FIELDS["foxglove.Pose"]
_VEC = FIELDS["foxglove.Vector3"]
_QUAT = FIELDS["foxglove.Quaternion"]
_POINT = FIELDS["foxglove.Point3"]
_COLOR = FIELDS["foxglove.Color"]
_STAMP = FIELDS["google.protobuf.Timestamp"]
_POINT_FIELDS = (_POINT["x"], _POINT["y"], _POINT["z"])


def _stamp(t_ns: int) -> bytes:
    """A google.protobuf.Timestamp's fields."""
    return pb_varint(_STAMP["seconds"], t_ns // 1_000_000_000) + pb_varint(
        _STAMP["nanos"], t_ns % 1_000_000_000
    )


def _color(r: float, g: float, b: float, a: float = 1.0) -> bytes:
    return b"".join(pb_double(_COLOR[k], v) for k, v in zip("rgba", (r, g, b, a), strict=True))


def _identity_pose(position_xyz: Sequence[float] | None = None) -> bytes:
    """A foxglove.Pose's fields: the identity orientation, at `position_xyz` when given."""
    pos = b""
    if position_xyz is not None:
        vec = b"".join(
            pb_double(_VEC[k], float(v)) for k, v in zip("xyz", position_xyz, strict=True)
        )
        pos = pb_message(_POSE["position"], vec)
    return pos + pb_message(_POSE["orientation"], pb_double(_QUAT["w"], 1.0))


def _line(kind: str, thickness: float, points: np.ndarray, color: bytes) -> bytes:
    """A foxglove.LinePrimitive's fields (scale-invariant thickness, in pixels)."""
    return b"".join(
        [
            pb_varint(_LINE["type"], LINE_TYPES[kind]),
            pb_double(_LINE["thickness"], thickness),
            pb_varint(_LINE["scale_invariant"], True),
            pb_points(_LINE["points"], points, _POINT_FIELDS),
            pb_message(_LINE["color"], color),
        ]
    )


def _triangles(points: np.ndarray, color: bytes) -> bytes:
    """A foxglove.TriangleListPrimitive's fields: identity pose, the (3T, 3) vertices."""
    return b"".join(
        [
            pb_message(_TRIANGLES["pose"], _identity_pose()),
            pb_points(_TRIANGLES["points"], points, _POINT_FIELDS),
            pb_message(_TRIANGLES["color"], color),
        ]
    )


def triangulate_polygon(polygon_xy: Sequence[Sequence[float]]) -> np.ndarray:
    """(T, 3, 2) triangles exactly covering a simple polygon (constrained Delaunay)."""
    poly = Polygon(polygon_xy)
    if not poly.is_valid or poly.area <= 0.0:
        raise ValueError(f"obstacle polygon is not a valid simple polygon: {polygon_xy!r}")
    tris = shapely.constrained_delaunay_triangles(poly)
    out = [np.asarray(t.exterior.coords, dtype=float)[:3] for t in tris.geoms]
    return np.asarray(out, dtype=float).reshape(-1, 3, 2)


def prism_triangles(polygon_xy: Sequence[Sequence[float]], height_m: float) -> np.ndarray:
    """(T, 3, 3) triangles of a vertical prism: the top face and the side walls."""
    top2 = triangulate_polygon(polygon_xy)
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


def _entity(
    stamp: bytes,
    eid: str,
    frame: str = WORLD_FRAME,
    *,
    frame_locked: bool = False,
    lines: Sequence[bytes] = (),
    triangles: Sequence[bytes] = (),
    texts: Sequence[bytes] = (),
) -> bytes:
    """A serialized foxglove.SceneEntity of these primitives' fields."""
    return b"".join(
        [
            pb_message(_ENTITY["timestamp"], stamp),
            pb_string(_ENTITY["frame_id"], frame),
            pb_string(_ENTITY["id"], eid),
            pb_varint(_ENTITY["frame_locked"], frame_locked),
            *(pb_message(_ENTITY["lines"], x) for x in lines),
            *(pb_message(_ENTITY["triangles"], x) for x in triangles),
            *(pb_message(_ENTITY["texts"], x) for x in texts),
        ]
    )


def _ground_loop(ring_xy: np.ndarray, color: bytes) -> bytes:
    """A closed line just above the ground along an (N, 2) ring."""
    r = np.asarray(ring_xy, dtype=float)
    return _line("LINE_LOOP", 3.0, np.column_stack([r, np.full(len(r), _GROUND_LIFT_M)]), color)


def _label(xyz: Sequence[float], text: str, color: bytes) -> bytes:
    """A foxglove.TextPrimitive's fields: a billboard label at `xyz`."""
    return b"".join(
        [
            pb_message(_TEXT["pose"], _identity_pose([float(v) for v in xyz])),
            pb_varint(_TEXT["billboard"], True),
            pb_double(_TEXT["font_size"], 14.0),
            pb_varint(_TEXT["scale_invariant"], True),
            pb_message(_TEXT["color"], color),
            pb_string(_TEXT["text"], text),
        ]
    )


def _field_entity(stamp: bytes, field_xy: np.ndarray) -> bytes:
    return _entity(stamp, "field", lines=[_ground_loop(field_xy, _color(0.1, 0.8, 0.2))])


def _keep_out_entity(stamp: bytes, i: int, ring_xy: np.ndarray, name: str) -> bytes:
    cx, cy = np.asarray(ring_xy, dtype=float).mean(axis=0)
    return _entity(
        stamp,
        f"keep_out/{i}",
        lines=[_ground_loop(ring_xy, _color(0.2, 0.45, 0.9))],
        texts=[_label((cx, cy, 2.0), name or f"keep-out zone {i}", _color(0.6, 0.8, 1.0))],
    )


def _obstacle_entity(stamp: bytes, i: int, ob: Obstacle) -> bytes:
    tris = prism_triangles(ob.polygon_xy, ob.height_m).reshape(-1, 3)
    c = np.asarray(ob.polygon_xy, dtype=float).mean(axis=0)
    label = _label(
        (c[0], c[1], float(ob.height_m) + 2.0),
        f"{ob.name or f'obstacle {i}'} ({ob.height_m:g} m)",
        _color(1.0, 1.0, 1.0),
    )
    return _entity(
        stamp,
        f"obstacle/{i}",
        triangles=[_triangles(tris, _color(0.85, 0.2, 0.15, 0.7))],
        texts=[label],
    )


def _plan_entities(stamp: bytes, plan_doc: Mapping[str, Any]) -> list[bytes]:
    """The planned trajectory and covering segments: one entity, or none if both are empty."""
    traj = plan_doc.get("trajectory")  # lists, or an array (`sim.pipeline.write_flight_log`)
    traj = np.asarray([] if traj is None else traj, dtype=float).reshape(-1, 3)
    lines = []
    if len(traj) >= 2:
        lines.append(_line("LINE_STRIP", 2.0, traj, _color(0.2, 0.5, 1.0, 0.9)))
    segs = plan_doc.get("segments") or []
    if segs:
        ends = np.array([[s["start"], s["end"]] for s in segs], dtype=float).reshape(-1, 3)
        lines.append(_line("LINE_LIST", 4.0, ends, _color(1.0, 0.85, 0.1, 0.9)))
    return [_entity(stamp, "plan", lines=lines)] if lines else []


def _track_entity(stamp: bytes, track_xyz: np.ndarray) -> bytes:
    ok = np.all(np.isfinite(track_xyz), axis=1)
    line = _line("LINE_STRIP", 2.0, track_xyz[ok], _color(1.0, 0.4, 0.9))
    return _entity(stamp, "flown_track", lines=[line])


def _footprints_entity(stamp: bytes, footprints_xy: np.ndarray) -> bytes:
    fp = np.asarray(footprints_xy, dtype=float)
    if fp.ndim != 3 or fp.shape[1:] != (4, 2):
        raise ValueError(f"footprints_xy must have shape (K, 4, 2), got {fp.shape}")
    fp3 = np.concatenate([fp, np.full((*fp.shape[:2], 1), 2 * _GROUND_LIFT_M)], axis=-1)
    tris = fp3[:, [0, 1, 2, 0, 2, 3], :].reshape(-1, 3)
    edges = fp3[:, [0, 1, 1, 2, 2, 3, 3, 0], :].reshape(-1, 3)
    return _entity(
        stamp,
        "footprints",
        triangles=[_triangles(tris, _color(0.3, 0.9, 1.0, 0.12))],
        lines=[_line("LINE_LIST", 1.0, edges, _color(0.3, 0.9, 1.0, 0.5))],
    )


def _aircraft_entity(stamp: bytes) -> bytes:
    return _entity(
        stamp,
        "aircraft_model",
        frame=AIRCRAFT_FRAME,
        frame_locked=True,
        triangles=[_triangles(_aircraft_model().reshape(-1, 3), _color(1.0, 0.6, 0.0))],
    )


def static_entities(
    t_ns: int,
    *,
    field_xy: np.ndarray | None,
    obstacles: Sequence[Obstacle],
    keep_out: Sequence[tuple[np.ndarray, str]] = (),
    plan_doc: Mapping[str, Any] | None,
) -> list[bytes]:
    """The serialized entities of the /scene message at log time `t_ns` known before the
    flight: field, keep-out zones (ring (N, 2), name), obstacles, plan; a part whose input is
    None (or too short to draw) is left out."""
    stamp = _stamp(t_ns)
    ents: list[bytes] = []
    if field_xy is not None and len(field_xy) >= 3:
        ents.append(_field_entity(stamp, field_xy))
    for i, (ring, name) in enumerate(keep_out):
        ents.append(_keep_out_entity(stamp, i, ring, name))
    for i, ob in enumerate(obstacles):
        ents.append(_obstacle_entity(stamp, i, ob))
    if plan_doc is not None:
        ents += _plan_entities(stamp, plan_doc)
    return ents


def flight_entities(
    t_ns: int, *, track_xyz: np.ndarray | None, footprints_xy: np.ndarray | None
) -> list[bytes]:
    """The serialized entities that follow the static ones: the flown track and the
    footprints (when given and long enough to draw), and the aircraft model, always there."""
    stamp = _stamp(t_ns)
    ents: list[bytes] = []
    if track_xyz is not None and len(track_xyz) >= 2:
        ents.append(_track_entity(stamp, track_xyz))
    if footprints_xy is not None and len(footprints_xy) > 0:
        ents.append(_footprints_entity(stamp, footprints_xy))
    ents.append(_aircraft_entity(stamp))
    return ents


def scene_update_bytes(entities: Sequence[bytes]) -> bytes:
    """The serialized foxglove.SceneUpdate of these serialized entities, in order (what
    SerializeToString writes for the message holding them), so an entity encoded once is sent
    again without encoding."""
    key = FIELDS["foxglove.SceneUpdate"]["entities"]
    return b"".join(pb_message(key, e) for e in entities)
