"""The flight MCAP's protobuf written without protobuf (issue 22): the stored schemas and field
numbers against protobuf's own, the canonical fields and bulk points against SerializeToString,
the bulk Message records against a record-by-record encoder, and the map's drawn path."""

from __future__ import annotations

import html
import math
import struct

import numpy as np
import pytest
import shapely
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from google.protobuf import descriptor_pb2

from sim.gis_export import MAP_PATH_TOLERANCE_M, escape, map_path_xyz, map_plan_doc
from sim.log.mcap import schema_store, schemas
from sim.log.mcap.messages import FIX_TEMPLATE, TELEMETRY_TEMPLATE, TF_TEMPLATE
from sim.log.mcap.wire import (
    encode_rows,
    pb_double,
    pb_message,
    pb_points,
    pb_string,
    pb_varint,
    varint,
)
from sim.log.plan_io import trajectory_from_dict
from tests.sim.test_export import make_plan_doc


def test_the_stored_field_numbers_are_the_installed_schemas():
    assert schema_store.FIELDS == schemas.encoded_fields()
    line_type = LinePrimitive.DESCRIPTOR.enum_types_by_name["Type"]
    assert schema_store.LINE_TYPES == {v.name: v.number for v in line_type.values}


def test_the_stored_schemas_are_what_protobuf_builds():
    """Each stored FileDescriptorSet parses and names its message; with the version it was
    generated from installed, the store is this module's output byte for byte (else run
    `python -m sim.log.mcap.schemas` after checking the field numbers test above)."""
    live = schemas.channel_schemas()
    assert set(schema_store.SCHEMAS) == set(live)
    for name, data in schema_store.SCHEMAS.items():
        fds = descriptor_pb2.FileDescriptorSet.FromString(data)
        package, _, message = name.rpartition(".")
        last = fds.file[-1]
        assert last.package == package and message in [m.name for m in last.message_type]
    if schemas.installed_version() == schema_store.FOXGLOVE_SCHEMAS_VERSION:
        assert schemas.STORE_PATH.read_text(encoding="utf-8") == schemas.store_text()
        assert schema_store.SCHEMAS == live


@pytest.mark.parametrize("v", [0.0, -0.0, 1.5, -2.25e-300, math.inf, 5e-324])
def test_canonical_scalars_are_protobufs(v):
    assert pb_double(1, v) + pb_double(4, v) == Color(r=v, a=v).SerializeToString()
    assert (v == 0.0 and math.copysign(1, v) > 0) == (pb_double(1, v) == b"")


def test_canonical_fields_of_a_text_primitive():
    text = "barn (ü 12 m)"
    want = TextPrimitive(billboard=True, font_size=14.0, text=text)
    want.color.a = 1.0
    got = b"".join(
        [
            pb_varint(2, True),
            pb_double(3, 14.0),
            pb_varint(4, False),
            pb_message(5, pb_double(4, 1.0)),
            pb_string(6, text),
        ]
    )
    assert got == want.SerializeToString()
    assert pb_string(6, "") == pb_varint(1, 0) == b""
    assert varint(300) == b"\xac\x02"  # the protobuf documentation's example


def test_bulk_points_leave_out_zero_coordinates_as_protobuf_does():
    pts = np.array(
        [[0.0, 0.0, 0.0], [1.0, 0.0, -0.0], [0.0, -3.5, 0.0], [1e-300, 2.0, 3.0], [7, 8, 9]]
    )
    want = LinePrimitive(type=LinePrimitive.LINE_LOOP)
    for x, y, z in pts:
        want.points.append(Point3(x=x, y=y, z=z))
    got = pb_varint(1, LinePrimitive.LINE_LOOP) + pb_points(5, pts)
    assert got == want.SerializeToString()
    assert pb_points(5, np.zeros((0, 3))) == b""
    assert LinePrimitive.FromString(got).points[1].z == 0.0  # -0.0 written, read back


def _varint5(v: int) -> bytes:
    """A varint of exactly 5 bytes (redundant continuation bytes for a smaller value)."""
    return bytes((v >> 7 * k) & 0x7F | (0x80 if k < 4 else 0) for k in range(5))


def _record(ch: int, t_ns: int, seq: int, data: bytes, ts_key: int) -> bytes:
    """One Message record the slow way: the message, its timestamp (both varints 5 bytes
    long), the record around it."""
    sec, nsec = divmod(t_ns, 1_000_000_000)
    ts = b"\x08" + _varint5(sec) + b"\x10" + _varint5(nsec)
    body = data + bytes([ts_key]) + varint(len(ts)) + ts
    return struct.pack("<BQHIQQ", 5, 2 + 4 + 8 + 8 + len(body), ch, seq, t_ns, t_ns) + body


def test_bulk_records_are_the_record_by_record_ones():
    """Timestamps whose seconds (below 2^62 ns) and nanoseconds would take 1 to 5 varint bytes,
    in runs and alone: every record of a channel is as long as the others."""
    rng = np.random.default_rng(7)
    t = np.sort(
        np.concatenate(
            [
                [0, 1, 127, 128, 999_999_999, 1_000_000_000, 128 * 10**9, 2**62 - 1],
                rng.integers(0, 2**40 * 10**9 // 2**10, 200),
                1_700_000_000 * 10**9 + np.arange(60) * 50_000_000,
            ]
        )
    ).astype(np.int64)
    n = len(t)
    seq = np.arange(n) + 2**32 - 5  # wraps at 2^32
    vals = {tpl: rng.normal(size=(n, len(tpl.slots))) for tpl in (TF_TEMPLATE, TELEMETRY_TEMPLATE)}
    vals[FIX_TEMPLATE] = rng.normal(size=(n, 3))
    msgs = [(k + 1, tpl, v) for k, (tpl, v) in enumerate(vals.items())]
    blk = encode_rows(t, seq, msgs)
    rows, ends, offs = [], [], [[] for _ in msgs]
    pos = 0
    for i in range(n):
        for k, (ch, tpl, v) in enumerate(msgs):
            data = bytearray(tpl.data)
            for j, slot in enumerate(tpl.slots):
                data[slot : slot + 8] = struct.pack("<d", v[i, j])
            rec = _record(ch, int(t[i]), int(seq[i]) % 2**32, bytes(data), tpl.ts_key)
            offs[k].append(pos)
            rows.append(rec)
            pos += len(rec)
        ends.append(pos)
    assert b"".join(blk.parts) == b"".join(rows)
    assert blk.size == pos
    assert blk.row_end.tolist() == ends
    assert [o.tolist() for o in blk.offsets] == offs
    assert blk.channels == (1, 2, 3)
    none = encode_rows(t[:0], seq[:0], [(ch, tpl, v[:0]) for ch, tpl, v in msgs])
    assert (none.size, none.parts, none.channels) == (0, (), (1, 2, 3))


def test_the_map_path_is_the_plans_path_within_its_tolerance():
    """The planned path a log draws: points on the plan's own primitives (a U-turn, a quarter
    turn, climbs inside the passes), the polyline within MAP_PATH_TOLERANCE_M of the path on
    the ground and exact in the profile; a document without primitives drawn as its points."""
    doc = make_plan_doc()
    m = map_path_xyz(doc)
    traj = trajectory_from_dict(doc)
    dense = traj.sample(0.02)
    line = shapely.linestrings(m[:, :2])
    d_xy = shapely.distance(shapely.points(dense.x_m, dense.y_m), line)
    assert d_xy.max() <= MAP_PATH_TOLERANCE_M
    s = traj.chord_s(MAP_PATH_TOLERANCE_M)  # where the points are along the path
    assert np.array_equal(m, traj.sample_at(s).xyz())
    assert np.abs(np.interp(dense.s_m, s, m[:, 2]) - dense.z_m).max() < 1e-9
    assert {30.0, 45.0} <= set(m[:, 2].tolist())  # the climbs' knots are drawn
    assert len(m) < traj.length_m / 5  # the passes collapse to their ends
    hand = {"trajectory": [[0.0, 0.0, 30.0], [100.0, 0.0, 30.0]], "segments": []}
    assert map_path_xyz(hand).tolist() == hand["trajectory"]
    drawn = map_plan_doc(doc)
    assert np.array_equal(drawn["trajectory"], m)
    assert {k: v for k, v in drawn.items() if k != "trajectory"} == {
        k: v for k, v in doc.items() if k != "trajectory"
    }


def test_xml_escape_is_htmls():
    s = "a & b < c > d \"e\" 'f' &amp;"
    assert escape(s) == html.escape(s, quote=False)
