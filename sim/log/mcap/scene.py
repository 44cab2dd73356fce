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
are known. Points are merged into the Line/TriangleList primitives from their wire encoding
(`sim.log.mcap.wire`), without one Python object per point.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import shapely
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from shapely.geometry import Polygon

from planner.mission import Obstacle
from sim.log.mcap.messages import AIRCRAFT_FRAME, WORLD_FRAME
from sim.log.mcap.wire import (
    Template,
    double_field,
    field_key,
    field_number,
    message_field,
    varint,
)

_GROUND_LIFT_M = 0.05  # draw ground-level lines just above z = 0 so they do not flicker


def _stamp(t_ns: int) -> Timestamp:
    return Timestamp(seconds=t_ns // 1_000_000_000, nanos=t_ns % 1_000_000_000)


def _color(r: float, g: float, b: float, a: float = 1.0) -> Color:
    return Color(r=r, g=g, b=b, a=a)


def _prim(cls: Any, *, points: np.ndarray, **kw: Any) -> Any:
    """A Line/TriangleList primitive with (N, 3) `points`, merged in from their wire encoding
    (the same message as `points=[Point3(...), ...]`, without N Python objects)."""
    prim = cls(**kw)
    xyz = np.asarray(points, dtype=float).reshape(-1, 3)
    tpl = point3_template(field_number(cls, "points"))
    prim.MergeFromString(tpl.fill(xyz).tobytes())
    return prim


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


@functools.lru_cache(maxsize=4)
def point3_template(field_no: int) -> Template:
    """One foxglove.Point3 {x, y, z} as field `field_no` of its parent."""
    return Template.of(
        message_field(field_no, [p for n in "xyz" for p in double_field(field_number(Point3, n))]),
        ts_field=None,
    )


# --------------------------------------------------------------------------- scene


def _entity(stamp: Timestamp, eid: str, frame: str = WORLD_FRAME, **kw: Any) -> SceneEntity:
    return SceneEntity(timestamp=stamp, frame_id=frame, id=eid, **kw)


def _ground_loop(ring_xy: np.ndarray, color: Color) -> LinePrimitive:
    """A closed line just above the ground along an (N, 2) ring."""
    r = np.asarray(ring_xy, dtype=float)
    return _prim(
        LinePrimitive,
        type=LinePrimitive.LINE_LOOP,
        thickness=3.0,
        scale_invariant=True,
        points=np.column_stack([r, np.full(len(r), _GROUND_LIFT_M)]),
        color=color,
    )


def _label(xyz: Sequence[float], text: str, color: Color) -> TextPrimitive:
    x, y, z = (float(v) for v in xyz)
    return TextPrimitive(
        pose=Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(w=1.0)),
        billboard=True,
        font_size=14.0,
        scale_invariant=True,
        color=color,
        text=text,
    )


def _field_entity(stamp: Timestamp, field_xy: np.ndarray) -> SceneEntity:
    return _entity(stamp, "field", lines=[_ground_loop(field_xy, _color(0.1, 0.8, 0.2))])


def _keep_out_entity(stamp: Timestamp, i: int, ring_xy: np.ndarray, name: str) -> SceneEntity:
    cx, cy = np.asarray(ring_xy, dtype=float).mean(axis=0)
    return _entity(
        stamp,
        f"keep_out/{i}",
        lines=[_ground_loop(ring_xy, _color(0.2, 0.45, 0.9))],
        texts=[_label((cx, cy, 2.0), name or f"keep-out zone {i}", _color(0.6, 0.8, 1.0))],
    )


def _obstacle_entity(stamp: Timestamp, i: int, ob: Obstacle) -> SceneEntity:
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


def _plan_entities(stamp: Timestamp, plan_doc: Mapping[str, Any]) -> list[SceneEntity]:
    """The planned trajectory and covering segments: one entity, or none if both are empty."""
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
    return [_entity(stamp, "plan", lines=lines)] if lines else []


def _track_entity(stamp: Timestamp, track_xyz: np.ndarray) -> SceneEntity:
    ok = np.all(np.isfinite(track_xyz), axis=1)
    line = _prim(
        LinePrimitive,
        type=LinePrimitive.LINE_STRIP,
        thickness=2.0,
        scale_invariant=True,
        points=track_xyz[ok],
        color=_color(1.0, 0.4, 0.9),
    )
    return _entity(stamp, "flown_track", lines=[line])


def _footprints_entity(stamp: Timestamp, footprints_xy: np.ndarray) -> SceneEntity:
    fp = np.asarray(footprints_xy, dtype=float)
    if fp.ndim != 3 or fp.shape[1:] != (4, 2):
        raise ValueError(f"footprints_xy must have shape (K, 4, 2), got {fp.shape}")
    fp3 = np.concatenate([fp, np.full((*fp.shape[:2], 1), 2 * _GROUND_LIFT_M)], axis=-1)
    tris = fp3[:, [0, 1, 2, 0, 2, 3], :].reshape(-1, 3)
    edges = fp3[:, [0, 1, 1, 2, 2, 3, 3, 0], :].reshape(-1, 3)
    return _entity(
        stamp,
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


def _aircraft_entity(stamp: Timestamp) -> SceneEntity:
    return _entity(
        stamp,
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
    ents: list[SceneEntity] = []
    if field_xy is not None and len(field_xy) >= 3:
        ents.append(_field_entity(stamp, field_xy))
    for i, (ring, name) in enumerate(keep_out):
        ents.append(_keep_out_entity(stamp, i, ring, name))
    for i, ob in enumerate(obstacles):
        ents.append(_obstacle_entity(stamp, i, ob))
    if plan_doc is not None:
        ents += _plan_entities(stamp, plan_doc)
    return [e.SerializeToString() for e in ents]


def flight_entities(
    t_ns: int, *, track_xyz: np.ndarray | None, footprints_xy: np.ndarray | None
) -> list[bytes]:
    """The serialized entities that follow the static ones: the flown track and the
    footprints (when given and long enough to draw), and the aircraft model, always there."""
    stamp = _stamp(t_ns)
    ents: list[SceneEntity] = []
    if track_xyz is not None and len(track_xyz) >= 2:
        ents.append(_track_entity(stamp, track_xyz))
    if footprints_xy is not None and len(footprints_xy) > 0:
        ents.append(_footprints_entity(stamp, footprints_xy))
    ents.append(_aircraft_entity(stamp))
    return [e.SerializeToString() for e in ents]


def scene_update_bytes(entities: Sequence[bytes]) -> bytes:
    """The serialized foxglove.SceneUpdate of these serialized entities, in order: each one
    the `entities` field's key, its length, its bytes (what SerializeToString writes for the
    message holding them), so an entity encoded once is sent again without encoding."""
    key = field_key(field_number(SceneUpdate, "entities"), 2)
    return b"".join(key + varint(len(e)) + e for e in entities)
