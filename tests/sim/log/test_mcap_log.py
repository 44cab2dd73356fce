"""Flight MCAP writing and exact reading back (sim.log.mcap)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader
from shapely.geometry import Polygon

from planner.mission import Obstacle
from sim.evaluate.camera import body_to_enu
from sim.log.flightlog import DEFAULT_START_TIME_NS, FLOAT_COLUMNS, FlightLog
from sim.log.mcap.flight import FlightMcapWriter, write_flight_mcap
from sim.log.mcap.messages import attitude_quaternion, quaternion_matrix
from sim.log.mcap.reading import read_flight_mcap, read_flight_mcap_info
from sim.log.mcap.scene import prism_triangles

FIELD = [(0.0, 0.0), (200.0, 0.0), (200.0, 150.0), (0.0, 150.0)]
L_SHAPE = ((50.0, 50.0), (90.0, 50.0), (90.0, 70.0), (70.0, 70.0), (70.0, 100.0), (50.0, 100.0))
OBSTACLES = (
    Obstacle(polygon_xy=L_SHAPE, height_m=25.0, name="hall"),
    Obstacle(polygon_xy=((120.0, 20.0), (140.0, 20.0), (140.0, 40.0), (120.0, 40.0)), height_m=12),
)
PLAN = {
    "schema": "skysweep.plan/1",
    "trajectory": [[0.0, 10.0, 30.0], [200.0, 10.0, 30.0], [200.0, 40.0, 30.0]],
    "segments": [{"index": 0, "start": [0.0, 10.0, 30.0], "end": [200.0, 10.0, 30.0]}],
}


def make_log(n: int, seed: int = 0) -> FlightLog:
    rng = np.random.default_rng(seed)
    cols = {c: rng.normal(size=n) * 10.0 for c in FLOAT_COLUMNS}
    cols["t_ns"] = np.arange(n, dtype=np.int64) * 20_000_000 + 7
    cols["primitive"] = (np.arange(n) // 37).astype(np.int64) - 1
    return FlightLog.from_columns(cols, {"seed": seed, "note": "synthetic"})


def assert_same_log(a: FlightLog, b: FlightLog) -> None:
    ca, cb = a.columns(), b.columns()
    assert ca.keys() == cb.keys()
    for k in ca:
        assert ca[k].dtype == cb[k].dtype, k
        # bitwise: NaN == NaN and -0.0 != 0.0 here
        assert ca[k].tobytes() == cb[k].tobytes(), k


def test_round_trip_is_bitwise_exact(tmp_path):
    log = make_log(400)
    cols = log.columns()
    cols["roll_rad"][5] = np.nan
    cols["x_m"][6] = -0.0
    cols["y_m"][7] = 1e-300
    log = FlightLog.from_columns(cols, log.meta)
    p = tmp_path / "f.mcap"
    write_flight_mcap(
        p,
        log,
        plan_doc=PLAN,
        field_xy=FIELD,
        obstacles=OBSTACLES,
        footprints_xy=np.zeros((3, 4, 2)) + np.arange(4)[None, :, None],
        scenario_text="name: demo\n",
        metadata={"scenario": "demo", "seed": "3"},
    )
    back = read_flight_mcap(p)
    assert_same_log(log, back)
    assert back.meta == {"seed": 0, "note": "synthetic"}
    assert not (tmp_path / "f.mcap.partial").exists()


def test_channels_schemas_metadata_attachments(tmp_path):
    log = make_log(50)
    p = tmp_path / "f.mcap"
    write_flight_mcap(
        p,
        log,
        plan_doc=PLAN,
        field_xy=FIELD,
        obstacles=OBSTACLES,
        scenario_text="name: demo\n",
        metadata={"scenario": "demo", "seed": "3"},
        origin=(48.0, 11.0, 500.0),
    )
    info = read_flight_mcap_info(p)
    assert info.topics == {
        "/tf": "foxglove.FrameTransform",
        "/gps": "foxglove.LocationFix",
        "/telemetry": "skysweep.Telemetry",
        "/scene": "foxglove.SceneUpdate",
        "/geojson": "foxglove.GeoJSON",
    }
    for t in ("/tf", "/gps", "/telemetry"):
        assert info.message_counts[t] == 50
    assert info.message_counts["/scene"] == 2  # static part at open, full scene at close
    assert info.message_counts["/geojson"] == 0  # no GeoJSON given
    md = info.metadata["skysweep"]
    assert md["scenario"] == "demo" and md["seed"] == "3"
    assert md["software_version"]
    assert float(md["origin_alt_m"]) == 500.0
    assert md["start_time_utc"] == "2026-06-21T10:00:00Z"
    assert int(md["start_time_ns"]) == DEFAULT_START_TIME_NS == 1_782_036_000 * 10**9
    fl = info.metadata["skysweep.flightlog"]
    assert fl["status"] == "complete" and fl["n_rows"] == "50"
    assert fl["format"] == "skysweep.flightlog/2"
    assert info.attachments["scenario.yaml"] == b"name: demo\n"
    assert json.loads(info.attachments["plan.json"]) == PLAN


def _decoded(path, topic):
    from mcap_protobuf.decoder import DecoderFactory

    with open(path, "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(m.log_time, d) for _, _, m, d in r.iter_decoded_messages(topics=[topic])]


def test_display_channels_carry_the_pose(tmp_path):
    log = make_log(20)
    p = tmp_path / "f.mcap"
    write_flight_mcap(p, log, origin=(48.0, 11.0, 500.0))
    tfs = _decoded(p, "/tf")
    gps = _decoded(p, "/gps")
    tel = _decoded(p, "/telemetry")
    i = 13
    t, tf = tfs[i]
    utc = DEFAULT_START_TIME_NS + int(log.t_ns[i])
    assert t == utc
    assert tf.timestamp.seconds * 10**9 + tf.timestamp.nanos == utc
    assert (tf.parent_frame_id, tf.child_frame_id) == ("world", "aircraft")
    assert (tf.translation.x, tf.translation.y, tf.translation.z) == (
        log.x_m[i],
        log.y_m[i],
        log.z_m[i],
    )
    q = attitude_quaternion(log.roll_rad[i], log.pitch_rad[i], log.yaw_rad[i])[0]
    assert [tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w] == pytest.approx(q)
    fix = gps[i][1]
    assert (fix.latitude, fix.longitude) == (log.lat_deg[i], log.lon_deg[i])
    assert fix.altitude == pytest.approx(500.0 + log.z_m[i])
    msg = tel[i][1]
    assert msg.airspeed_mps == log.airspeed_mps[i] and msg.roll_cmd_rad == log.roll_cmd_rad[i]
    assert msg.primitive == log.primitive[i]
    assert msg.flight_time_ns == log.t_ns[i] and msg.flight_time_s == log.t_ns[i] * 1e-9
    assert msg.timestamp.ToNanoseconds() == utc


def test_scene_has_field_obstacles_plan_track_footprints(tmp_path):
    log = make_log(30)
    fp = np.array([[[0, 0], [4, 0], [4, 3], [0, 3]], [[10, 0], [14, 0], [14, 3], [10, 3]]], float)
    p = tmp_path / "f.mcap"
    pond = [(150.0, 100.0), (180.0, 100.0), (180.0, 130.0)]
    write_flight_mcap(
        p,
        log,
        plan_doc=PLAN,
        field_xy=FIELD,
        obstacles=OBSTACLES,
        keep_out=[(pond, "pond")],
        footprints_xy=fp,
    )
    scenes = _decoded(p, "/scene")
    assert [t for t, _ in scenes] == [DEFAULT_START_TIME_NS + int(log.t_ns[0])] * 2
    first: SceneUpdate = scenes[0][1]
    final: SceneUpdate = scenes[-1][1]
    ids_first = {e.id for e in first.entities}
    ents = {e.id: e for e in final.entities}
    assert ids_first == {
        "field",
        "keep_out/0",
        "obstacle/0",
        "obstacle/1",
        "plan",
        "aircraft_model",
    }
    assert set(ents) == ids_first | {"flown_track", "footprints"}
    assert len(ents["field"].lines[0].points) == 4
    ko = ents["keep_out/0"]
    assert [(q.x, q.y) for q in ko.lines[0].points] == pond and ko.texts[0].text == "pond"
    assert len(ents["flown_track"].lines[0].points) == 30
    assert len(ents["plan"].lines[0].points) == 3
    assert len(ents["footprints"].triangles[0].points) == 2 * 2 * 3
    assert ents["aircraft_model"].frame_id == "aircraft" and ents["aircraft_model"].frame_locked
    # the L-shaped hall: top area equals the polygon's, walls reach 25 m
    pts = np.array([[q.x, q.y, q.z] for q in ents["obstacle/0"].triangles[0].points])
    assert pts[:, 2].max() == 25.0 and pts[:, 2].min() == 0.0
    assert "hall" in ents["obstacle/0"].texts[0].text


def test_prism_triangles_cover_nonconvex_polygon():
    tris = prism_triangles(L_SHAPE, 10.0)
    top = tris[np.all(tris[:, :, 2] == 10.0, axis=1)]
    a = top[:, 1, :2] - top[:, 0, :2]
    b = top[:, 2, :2] - top[:, 0, :2]
    area = 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum()
    assert area == pytest.approx(Polygon(L_SHAPE).area, rel=1e-12)
    # every triangle of the top lies inside the polygon (the concave notch is not filled)
    centroids = top[:, :, :2].mean(axis=1)
    poly = Polygon(L_SHAPE)
    from shapely.geometry import Point

    assert all(poly.contains(Point(*c)) for c in centroids)
    assert len(tris) == len(top) + 2 * len(L_SHAPE)
    with pytest.raises(ValueError, match="obstacle polygon"):
        prism_triangles([(0, 0), (1, 1), (1, 0), (0, 1)], 5.0)


def test_attitude_quaternion_matches_the_frd_convention():
    rng = np.random.default_rng(4)
    roll, pitch, yaw = rng.uniform(-1.5, 1.5, (3, 200))
    r = quaternion_matrix(attitude_quaternion(roll, pitch, yaw))
    frd_to_flu = np.diag([1.0, -1.0, -1.0])
    np.testing.assert_allclose(r, body_to_enu(roll, pitch, yaw) @ frd_to_flu, atol=1e-12)
    # explicit cases: yaw 90 deg points the nose north; roll + raises the left wing
    m = quaternion_matrix(attitude_quaternion(0.0, 0.0, math.pi / 2))[0]
    np.testing.assert_allclose(m[:, 0], [0.0, 1.0, 0.0], atol=1e-15)
    m = quaternion_matrix(attitude_quaternion(0.3, 0.0, 0.0))[0]
    assert m[2, 1] == pytest.approx(math.sin(0.3))  # left wing (+y) goes up
    m = quaternion_matrix(attitude_quaternion(0.0, 0.2, 0.0))[0]
    assert m[2, 0] == pytest.approx(math.sin(0.2))  # nose (+x) goes up


def test_keyboard_interrupt_leaves_a_readable_file(tmp_path):
    log = make_log(300)
    cols = log.columns()
    p = tmp_path / "run" / "flight.mcap"
    with pytest.raises(KeyboardInterrupt):
        with FlightMcapWriter(p, field_xy=FIELD, log_meta={"k": 1}) as w:
            for i in range(120):
                w.add_sample({k: v[i] for k, v in cols.items()})
            w.add_rows({k: v[120:200] for k, v in cols.items()})
            raise KeyboardInterrupt
    back = read_flight_mcap(p)
    assert len(back) == 200
    for k, v in cols.items():
        assert np.array_equal(getattr(back, k), v[:200], equal_nan=True), k
    assert back.meta == {"k": 1}
    assert read_flight_mcap_info(p).metadata["skysweep.flightlog"]["status"] == (
        "interrupted: KeyboardInterrupt"
    )
    assert not p.with_name("flight.mcap.partial").exists()


def test_truncated_file(tmp_path):
    log = make_log(3000)
    p = tmp_path / "f.mcap"
    with FlightMcapWriter(p, chunk_size=32 * 1024) as w:
        w.add_log(log)
    data = p.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(ValueError, match="truncated"):
        read_flight_mcap(cut)
    part = read_flight_mcap(cut, allow_truncated=True)
    assert 0 < len(part) < len(log)
    for k, v in log.columns().items():
        assert np.array_equal(getattr(part, k), v[: len(part)]), k
    with pytest.raises(ValueError, match="not a readable MCAP"):
        read_flight_mcap_info(cut)


def test_bad_input(tmp_path):
    log = make_log(10)
    cols = log.columns()
    with FlightMcapWriter(tmp_path / "a.mcap") as w:
        with pytest.raises(ValueError, match="missing columns: x_m"):
            w.add_rows({k: v for k, v in cols.items() if k != "x_m"})
        w.add_rows({k: v[5:] for k, v in cols.items()})
        with pytest.raises(ValueError, match="non-decreasing"):
            w.add_rows({k: v[:5] for k, v in cols.items()})
    with pytest.raises(ValueError, match="footprints_xy"):
        write_flight_mcap(tmp_path / "b.mcap", log, footprints_xy=np.zeros((2, 3, 2)))
    with pytest.raises(ValueError, match="metadata"):
        FlightMcapWriter(tmp_path / "c.mcap", metadata={"seed": 3})
    with pytest.raises(ValueError, match="latitude"):
        FlightMcapWriter(tmp_path / "d.mcap", origin=(95.0, 0.0, 0.0))
    (tmp_path / "e.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match=r"e\.mcap: truncated or corrupt"):
        read_flight_mcap(tmp_path / "e.mcap")


def test_layout_refers_to_written_topics_and_columns():
    import re
    from pathlib import Path

    from sim.log.mcap.messages import AIRCRAFT_FRAME
    from sim.log.mcap.telemetry import TELEMETRY_FIELDS

    doc = json.loads((Path(__file__).parents[3] / "foxglove/skysweep-layout.json").read_text())
    cfg = doc["configById"]

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(doc["layout"])) == sorted(cfg)
    three_d = next(v for k, v in cfg.items() if k.startswith("3D!"))
    assert three_d["followTf"] == AIRCRAFT_FRAME and three_d["topics"]["/scene"]["visible"]
    assert next(v for k, v in cfg.items() if k.startswith("map!"))["followTopic"] == "/gps"
    paths = [p["value"] for k, v in cfg.items() if k.startswith("Plot!") for p in v["paths"]]
    assert len(paths) >= 12
    for p in paths:
        m = re.fullmatch(r"/telemetry\.(\w+)(\.@degrees)?", p)
        assert m and m.group(1) in TELEMETRY_FIELDS, p
        assert (m.group(2) is not None) == m.group(1).endswith("_rad"), p
    # the committed layout is the one generated for the demo scenario
    from sim.log.mcap.layout import foxglove_layout
    from sim.scenario import load_scenario

    demo = load_scenario(Path(__file__).parents[3] / "scenarios/demo.yaml")
    assert doc == foxglove_layout(demo.origin_lat_lon_alt[:2], demo.mission.field_xy)


def test_map_zoom_fits_the_field():
    from sim.log.mcap.layout import MAP_FIT_PX, field_extent_m, map_zoom

    assert field_extent_m([(0, 0), (500, 0), (500, 500), (0, 500)]) == 1000.0
    assert field_extent_m([(-300, -10), (200, 40)]) == 600.0
    for lat, extent in ((50.0771, 1000.0), (0.0, 250.0), (-33.9, 4000.0), (65.0, 80.0)):
        z = map_zoom(lat, extent)
        m_per_px = 156_543.03392 * math.cos(math.radians(lat)) / 2**z
        assert m_per_px * MAP_FIT_PX >= 1.2 * extent  # fits
        assert m_per_px / 2 * MAP_FIT_PX < 1.2 * extent or z == 19  # one level more does not
    assert map_zoom(50.0, 1000.0) == 15 and map_zoom(50.0, 1e7) == 3


# ------------------------------------------------------------------ the bulk encoder


def _raw(path, topic):
    with open(path, "rb") as f:
        return [(m.log_time, m.data) for _, _, m in make_reader(f).iter_messages(topics=[topic])]


def test_hand_encoded_messages_parse_as_the_protobuf_ones(tmp_path):
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.LocationFix_pb2 import LocationFix
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
    from google.protobuf.timestamp_pb2 import Timestamp

    from sim.log.mcap.schemas import telemetry_class
    from sim.log.mcap.telemetry import TELEMETRY_FIELDS

    Telemetry = telemetry_class()
    # log times from 1970 (start_time_ns=0): varint edge cases: 0, 1-byte/2-byte boundaries,
    # nanos 999999999, 2**40 ns; and the largest flight time, 2**53 - 1 ns
    t = np.array(
        [0, 127, 128, 16_383, 16_384, 999_999_999, 10**9, 127 * 10**9 + 1, 128 * 10**9, 2**40],
        dtype=np.int64,
    )
    t = np.append(t, 2**53 - 1)
    log = make_log(len(t), seed=3)
    cols = log.columns()
    cols["t_ns"] = t
    cols["x_m"][0] = 0.0  # zeros: written explicitly here, left out by protobuf
    cols["y_m"][1] = -0.0
    cols["z_m"][2] = np.inf
    cols["primitive"][3] = -(2**40)
    log = FlightLog.from_columns(cols)
    p = tmp_path / "f.mcap"
    write_flight_mcap(p, log, origin=(48.0, 11.0, 500.0), start_time_ns=0)
    q = attitude_quaternion(log.roll_rad, log.pitch_rad, log.yaw_rad)
    raw = {topic: _raw(p, topic) for topic in ("/tf", "/gps", "/telemetry")}
    for i, ti in enumerate(t.tolist()):
        st = Timestamp(seconds=ti // 10**9, nanos=ti % 10**9)
        tr = Vector3(x=log.x_m[i], y=log.y_m[i], z=log.z_m[i])
        rot = Quaternion(x=q[i, 0], y=q[i, 1], z=q[i, 2], w=q[i, 3])
        want = {
            "/tf": FrameTransform(
                timestamp=st,
                parent_frame_id="world",
                child_frame_id="aircraft",
                translation=tr,
                rotation=rot,
            ),
            "/gps": LocationFix(
                timestamp=st,
                frame_id="aircraft",
                latitude=log.lat_deg[i],
                longitude=log.lon_deg[i],
                altitude=500.0 + log.z_m[i],
            ),
            "/telemetry": Telemetry(
                flight_time_s=ti * 1e-9,
                flight_time_ns=float(ti),
                **{c: float(getattr(log, c)[i]) for c in TELEMETRY_FIELDS[2:]},
            ),
        }
        want["/telemetry"].timestamp.FromNanoseconds(ti)  # its own pool's Timestamp
        for topic, msg in want.items():
            log_time, data = raw[topic][i]
            assert log_time == ti
            got = type(msg).FromString(data)
            assert got == msg, (topic, i)
            # re-serialised canonically, the hand encoding gives protobuf's own bytes
            assert got.SerializeToString(deterministic=True) == msg.SerializeToString(
                deterministic=True
            )
    assert_same_log(log, read_flight_mcap(p))
    with pytest.raises(ValueError, match="2\\^53"):
        write_flight_mcap(p, FlightLog.from_columns({**cols, "t_ns": t + 1}))


def test_padded_varints_are_the_values_in_five_bytes_that_protobuf_reads_back():
    """A Timestamp's varints, 5 bytes whatever the value: the bytes worked out by hand (7-bit
    groups, least significant first, the continuation bit on all but the last), and protobuf
    parses them to the values, which it writes back in the fewest bytes."""
    from google.protobuf.timestamp_pb2 import Timestamp

    from sim.log.mcap.wire import padded_varint_columns, varint

    v = np.array([0, 1, 127, 128, 300, 2**28, 999_999_999, 2**35 - 1], dtype=np.uint64)
    got = [bytes(row).hex(" ") for row in padded_varint_columns(v, 5)]
    assert got == [
        "80 80 80 80 00",
        "81 80 80 80 00",
        "ff 80 80 80 00",
        "80 81 80 80 00",
        "ac 82 80 80 00",  # 300 = 0b10_0101100: 0x2c, then 0x02
        "80 80 80 80 01",
        "ff 93 eb dc 03",  # 999999999 = 0x3b9ac9ff
        "ff ff ff ff 7f",
    ]
    rng = np.random.default_rng(0)
    sec = rng.integers(0, 2**35, 100).astype(np.uint64)
    nsec = rng.integers(0, 10**9, 100).astype(np.uint64)
    sec[:3], nsec[:3] = [0, 1, 2**35 - 1], [0, 999_999_999, 1]
    s5, n5 = padded_varint_columns(sec, 5), padded_varint_columns(nsec, 5)
    for k in range(100):
        ts = Timestamp.FromString(b"\x08" + bytes(s5[k]) + b"\x10" + bytes(n5[k]))
        assert (ts.seconds, ts.nanos) == (int(sec[k]), int(nsec[k]))
        canonical = (b"\x08" + varint(ts.seconds) if ts.seconds else b"") + (
            b"\x10" + varint(ts.nanos) if ts.nanos else b""
        )
        assert ts.SerializeToString() == canonical


def test_file_passes_the_mcap_readers_crc_and_index_checks(tmp_path):
    import io
    import struct

    import zstandard
    from mcap.data_stream import ReadDataStream
    from mcap.reader import NonSeekingReader
    from mcap.records import Chunk, MessageIndex
    from mcap.stream_reader import StreamReader

    log = make_log(700)
    p = tmp_path / "f.mcap"
    with FlightMcapWriter(p, chunk_size=64 * 1024, field_xy=FIELD, scenario_text="a: 1\n") as w:
        w.add_log(log)
    with open(p, "rb") as f:
        recs = list(NonSeekingReader(f, validate_crcs=True).iter_messages())
    assert len(recs) == 3 * 700 + 2
    with open(p, "rb") as f:
        r = make_reader(f)
        s = r.get_summary()
        assert s.statistics.chunk_count == len(s.chunk_indexes) > 5
        assert s.statistics.message_count == 3 * 700 + 2
        utc = log.t_ns + DEFAULT_START_TIME_NS
        assert s.statistics.message_start_time == utc[0]
        assert s.statistics.message_end_time == utc[-1]
        # time-window queries go through the chunk and message indexes
        a, b = int(utc[100]), int(utc[199])
        window = r.iter_messages(topics=["/gps"], starting_at=a, ending_before=b + 1)
        assert [m.log_time for _, _, m in window] == utc[100:200].tolist()
        seq = [m.sequence for _, _, m in r.iter_messages(topics=["/tf"])]
        assert seq == list(range(700))
        times = [m.log_time for _, _, m in r.iter_messages(log_time_order=True)]
        assert times == sorted(times)
        chunk_indexes = s.chunk_indexes
    # every Message Index entry points at a Message record of its channel and log time, and the
    # Chunk Indexes point at the chunks and their Message Index records
    with open(p, "rb") as f:
        recs = list(StreamReader(f, skip_magic=False, emit_chunks=True).records)
    chunks = [r for r in recs if isinstance(r, Chunk)]
    assert len(chunks) == len(chunk_indexes)
    data = p.read_bytes()
    n_entries = 0
    for chunk, ci in zip(chunks, chunk_indexes, strict=True):
        assert data[ci.chunk_start_offset] == 0x06 and ci.compression == chunk.compression
        raw = zstandard.ZstdDecompressor().decompress(chunk.data, chunk.uncompressed_size)
        for ch, off in ci.message_index_offsets.items():
            assert data[off] == 0x07
            (length,) = struct.unpack_from("<Q", data, off + 1)
            mi = MessageIndex.read(ReadDataStream(io.BytesIO(data[off + 9 : off + 9 + length])))
            assert mi.channel_id == ch
            for t, o in mi.records:
                op, _, cid, _, lt = struct.unpack_from("<BQHIQ", raw, o)
                assert (op, cid, lt) == (0x05, ch, t)
                n_entries += 1
    assert n_entries == 3 * 700 + 2


def test_reads_canonical_protobuf_telemetry(tmp_path):
    """A /telemetry written by protobuf itself (zeros left out, timestamp first) reads back."""
    from mcap.writer import Writer

    from sim.log.mcap.schemas import telemetry_class, telemetry_descriptor_set
    from sim.log.mcap.telemetry import TELEMETRY_FIELDS

    Telemetry = telemetry_class()
    log = make_log(30)
    cols = log.columns()
    cols["x_m"][:10] = 0.0
    log = FlightLog.from_columns(cols)
    p = tmp_path / "canon.mcap"
    with open(p, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("skysweep.Telemetry", "protobuf", telemetry_descriptor_set())
        ch = w.register_channel("/telemetry", "protobuf", sid)
        for i, ti in enumerate(log.t_ns.tolist()):
            m = Telemetry(flight_time_ns=float(ti), **{c: cols[c][i] for c in TELEMETRY_FIELDS[2:]})
            m.timestamp.FromNanoseconds(ti + 10**18)
            w.add_message(ch, ti + 10**18, m.SerializeToString(), ti + 10**18)
        w.finish()
    assert_same_log(log, read_flight_mcap(p))


def test_reads_a_format_1_log(tmp_path):
    """Logs written before skysweep.Telemetry (/telemetry foxglove.JointStates, one joint per
    column, log time = t_ns since the start) still read back exactly."""
    from foxglove_schemas_protobuf.JointState_pb2 import JointState
    from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
    from mcap.writer import Writer
    from mcap_protobuf.schema import register_schema

    from sim.log.mcap.messages import TELEMETRY_COLUMNS

    log = make_log(30)
    cols = log.columns()
    p = tmp_path / "v1.mcap"
    with open(p, "wb") as f:
        w = Writer(f)
        w.start()
        ch = w.register_channel("/telemetry", "protobuf", register_schema(w, JointStates))
        for i, ti in enumerate(log.t_ns.tolist()):
            js = JointStates(
                joints=[JointState(name=c, position=float(cols[c][i])) for c in TELEMETRY_COLUMNS]
            )
            js.timestamp.FromNanoseconds(ti)
            w.add_message(ch, ti, js.SerializeToString(), ti)
        w.add_metadata("skysweep.flightlog", {"format": "skysweep.flightlog/1", "meta_json": "{}"})
        w.finish()
    assert_same_log(log, read_flight_mcap(p))
    # a /telemetry of another schema is refused in one line
    q = tmp_path / "other.mcap"
    with open(q, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("foo.Bar", "jsonschema", b"{}")
        ch = w.register_channel("/telemetry", "json", sid)
        w.add_message(ch, 0, b"{}", 0)
        w.finish()
    with pytest.raises(ValueError, match=r"other\.mcap: /telemetry is foo\.Bar, neither"):
        read_flight_mcap(q)


def test_batched_samples_small_chunks_and_a_killed_writer(tmp_path):
    log = make_log(1000, seed=5)
    cols = log.columns()
    p = tmp_path / "f.mcap"
    w = FlightMcapWriter(p, chunk_size=4096)
    for i in range(450):  # more than one sample batch
        w.add_sample({k: v[i] for k, v in cols.items()})
    w.add_rows({k: v[450:451] for k, v in cols.items()})
    w.add_rows({k: v[451:900] for k, v in cols.items()})
    # the writer is killed here: the .partial holds the chunks written so far
    part = tmp_path / "killed.mcap"
    part.write_bytes(w.partial_path.read_bytes())
    with pytest.raises(ValueError, match=r"truncated or corrupt MCAP: read \d+ telemetry rows"):
        read_flight_mcap(part)
    got = read_flight_mcap(part, allow_truncated=True)
    assert 0 < len(got) <= 900
    for k, v in cols.items():
        assert np.array_equal(getattr(got, k), v[: len(got)]), k
    for i in range(900, 1000):
        w.add_sample({k: v[i] for k, v in cols.items()})
    w.close()
    assert_same_log(log, read_flight_mcap(p))
    info = read_flight_mcap_info(p)
    assert info.message_counts["/telemetry"] == 1000
    with pytest.raises(ValueError, match="closed"):
        w.add_sample({k: v[0] for k, v in cols.items()})
    with pytest.raises(ValueError, match="chunk_size"):
        FlightMcapWriter(tmp_path / "z.mcap", chunk_size=0)


def test_every_channel_decodes_and_the_bulk_parts_are_what_protobuf_and_json_write(tmp_path):
    """A full file (every channel, scene with track and footprints, /geojson sent twice) read
    with the official reader and the mcap_protobuf decoder: every message of every channel
    decodes with its schema; the schemas are mcap_protobuf's FileDescriptorSets byte for byte;
    the /scene messages, assembled from entities encoded once, are the bytes protobuf writes
    for the decoded message; the /geojson texts, assembled from features encoded once, are
    json.dumps of the collection (given, then with the features added after the flight)."""
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.GeoJSON_pb2 import GeoJSON
    from foxglove_schemas_protobuf.LocationFix_pb2 import LocationFix
    from mcap_protobuf.decoder import DecoderFactory
    from mcap_protobuf.schema import build_file_descriptor_set

    from sim.log.mcap.schemas import telemetry_descriptor_set

    log = make_log(120)
    doc = {
        "type": "FeatureCollection",
        "name": "tour: ü",
        "features": [
            {"type": "Feature", "properties": {"k": i, "x": 0.1 * i}, "geometry": None}
            for i in range(3)
        ],
        "crs_note": [1.5, None, True],
    }
    gaps = [{"type": "Feature", "properties": {"kind": "gap"}, "geometry": None}]
    fp = np.array([[[0, 0], [4, 0], [4, 3], [0, 3]]], float)
    p = tmp_path / "f.mcap"
    write_flight_mcap(
        p,
        log,
        plan_doc=PLAN,
        field_xy=FIELD,
        obstacles=OBSTACLES,
        keep_out=[([(150.0, 100.0), (180.0, 100.0), (180.0, 130.0)], "pond")],
        footprints_xy=fp,
        geojson=doc,
        geojson_after=gaps,
    )
    want_schema = {
        "/tf": build_file_descriptor_set(FrameTransform).SerializeToString(),
        "/gps": build_file_descriptor_set(LocationFix).SerializeToString(),
        "/telemetry": telemetry_descriptor_set(),
        "/scene": build_file_descriptor_set(SceneUpdate).SerializeToString(),
        "/geojson": build_file_descriptor_set(GeoJSON).SerializeToString(),
    }
    counts: dict[str, int] = {}
    with open(p, "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, msg, decoded in r.iter_decoded_messages(log_time_order=False):
            assert schema.data == want_schema[channel.topic], channel.topic
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/scene":
                assert msg.data == decoded.SerializeToString()
            if channel.topic == "/geojson":
                feats = doc["features"] + (gaps if msg.sequence == 1 else [])
                want = json.dumps({**doc, "features": feats}, separators=(",", ":"))
                assert decoded.geojson == want
    assert counts == {
        "/tf": 120,
        "/gps": 120,
        "/telemetry": 120,
        "/scene": 2,
        "/geojson": 2,
    }
    assert_same_log(log, read_flight_mcap(p))
