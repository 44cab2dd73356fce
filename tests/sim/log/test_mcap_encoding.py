"""The flight MCAP's protobuf written without protobuf (issue 22): the stored schemas and field
numbers against protobuf's own, the canonical fields and bulk points against SerializeToString,
the bulk Message records against a record-by-record encoder, and the map's simplified path."""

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

from sim.gis_export import escape, map_path_xyz
from sim.log.mcap import schema_store, schemas
from sim.log.mcap.messages import FIX_TEMPLATE, POSE_TEMPLATE, TELEMETRY_TEMPLATE, TF_TEMPLATE
from sim.log.mcap.wire import (
    encode_rows,
    pb_double,
    pb_message,
    pb_points,
    pb_string,
    pb_varint,
    varint,
)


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


def _record(ch: int, t_ns: int, seq: int, data: bytes, ts_key: int) -> bytes:
    """One Message record the slow way: the message, its timestamp, the record around it."""
    sec, nsec = divmod(t_ns, 1_000_000_000)
    ts = b"\x08" + varint(sec) + b"\x10" + varint(nsec)
    body = data + bytes([ts_key]) + varint(len(ts)) + ts
    return struct.pack("<BQHIQQ", 5, 2 + 4 + 8 + 8 + len(body), ch, seq, t_ns, t_ns) + body


def test_bulk_records_are_the_record_by_record_ones():
    """Timestamps whose seconds (below 2^62 ns) and nanoseconds take 1 to 5 varint bytes, in
    runs and alone."""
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
    vals[POSE_TEMPLATE] = vals[TF_TEMPLATE]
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
    assert blk.channels == (1, 2, 3, 4)


def _profile(p: np.ndarray) -> np.ndarray:
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p[:, :2], axis=0).T))])
    return np.column_stack([s, p[:, 2]])


def test_the_map_path_keeps_turns_and_climbs_within_twice_its_tolerance():
    """A pass, a 40 m turn sampled every metre, a climb of 8 m over 30 m on a straight
    stretch, a pass back: every dropped vertex within 2 tol of the simplified path on the
    ground and in the profile; the straight parts collapse."""
    tol = 0.02
    x1 = np.arange(0.0, 200.0, 1.0)
    a = np.linspace(-math.pi / 2, math.pi / 2, 126)
    turn = np.column_stack([200 + 40 * np.cos(a), 40 + 40 * np.sin(a)])
    x2 = np.arange(200.0, -1.0, -1.0)
    xy = np.vstack([np.column_stack([x1, 0 * x1]), turn, np.column_stack([x2, 80 + 0 * x2])])
    z = np.full(len(xy), 30.0)
    k = len(x1) + len(turn) + 50
    z[k : k + 31] = 30 + 8 * (1 - np.cos(np.linspace(0, math.pi, 31))) / 2
    z[k + 31 : k + 61] = 38.0
    p = np.column_stack([xy, z])
    m = map_path_xyz(p, tol)
    assert len(m) < len(p) / 5
    assert np.array_equal(m[0], p[0]) and np.array_equal(m[-1], p[-1])
    kept = np.array([np.flatnonzero((p == q).all(axis=1))[0] for q in m])
    assert np.all(np.diff(kept) > 0)  # original vertices, in order
    d_xy = shapely.distance(shapely.points(p[:, :2]), shapely.linestrings(m[:, :2]))
    prof = _profile(p)
    d_z = shapely.distance(shapely.points(prof), shapely.linestrings(prof[kept]))
    assert d_xy.max() <= 2 * tol and d_z.max() <= 2 * tol
    assert m[:, 2].max() == 38.0  # the climb is there
    assert len(map_path_xyz(np.column_stack([x1, 0 * x1, 0 * x1 + 5]), tol)) == 2


def test_xml_escape_is_htmls():
    s = "a & b < c > d \"e\" 'f' &amp;"
    assert escape(s) == html.escape(s, quote=False)
