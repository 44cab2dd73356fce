"""`fly` and `run` write one MCAP of a flight, read by tools the project did not write.

Each channel is decoded with Foxglove's own protobuf classes (`foxglove_schemas_protobuf`), the
file's schema records are those classes' descriptors, and `/telemetry` is decoded with the
official mcap reader's protobuf decoder from the FileDescriptorSet in the file (not with the
project's class). The `/geojson` features are checked against RFC 7946 (lon, lat order inside
the WGS-84 ranges, closed rings, exteriors counter-clockwise, holes clockwise) with shapely.
"""

from __future__ import annotations

import importlib
import json
import math

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from mcap_protobuf.schema import build_file_descriptor_set
from pyproj import Geod
from shapely.geometry import LinearRing

from sim.cli import main
from sim.geo.geodesy import enu_to_geodetic

SCENARIO = """\
name: barn-on-the-map
seed: 2
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
origin: {lat_deg: 49.5, lon_deg: 15.25, alt_m: 400}
start_time: 2026-03-01T08:30:00+01:00
coverage_altitude_m: 20
camera: {swath_m: 30}
area:
  polygon: [[0, 0], [320, 0], [320, 220], [0, 220]]
  holes: [{name: barn, polygon: [[180, 60], [210, 60], [210, 100], [180, 100]], height_m: 15}]
planner: {min_coverage: 0}
wind: {speed_mps: 0, turbulence: none}
"""
START_NS = 1_772_350_200 * 10**9  # 2026-03-01T07:30:00Z


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("foxglove")
    scn = d / "pond-barn.yaml"
    scn.write_text(SCENARIO)
    # --figures: the map files (flight.geojson, flight.kml) too
    assert main(["fly", str(scn), "-o", str(d / "fly"), "-q", "--figures"]) == 0
    assert main(["run", str(scn), "-o", str(d / "run"), "-q", "--figures"]) == 0
    return d


def _messages(path):
    with open(path, "rb") as f:
        r = make_reader(f)
        summary = r.get_summary()
        msgs = [(s, c, m) for s, c, m in r.iter_messages(log_time_order=False)]
    return summary, msgs


def test_every_channel_decodes_with_foxglove_schemas(runs):
    summary, msgs = _messages(runs / "run" / "flight.mcap")
    for sch in summary.schemas.values():
        if sch.name.startswith("foxglove."):
            cls = getattr(
                importlib.import_module(f"foxglove_schemas_protobuf.{sch.name[9:]}_pb2"),
                sch.name[9:],
            )
            assert sch.data == build_file_descriptor_set(cls).SerializeToString(), sch.name
    n = {}
    for sch, ch, m in msgs:
        assert m.log_time >= START_NS
        n[ch.topic] = n.get(ch.topic, 0) + 1
        if sch.name.startswith("foxglove."):
            mod = importlib.import_module(f"foxglove_schemas_protobuf.{sch.name[9:]}_pb2")
            msg = getattr(mod, sch.name[9:]).FromString(m.data)
            if hasattr(msg, "timestamp") and ch.topic != "/scene":
                assert msg.timestamp.ToNanoseconds() == m.log_time
    assert n["/geojson"] == 2 and n["/scene"] == 2
    assert n["/tf"] == n["/gps"] == n["/telemetry"] > 1000
    assert summary.statistics.message_start_time == START_NS


def test_telemetry_named_fields_through_the_file_schema(runs):
    with open(runs / "run" / "flight.mcap", "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        tel = [(m, d) for _, _, m, d in r.iter_decoded_messages(topics=["/telemetry"])]
    names = [fd.name for fd in tel[0][1].DESCRIPTOR.fields]
    assert names[:4] == ["timestamp", "flight_time_s", "flight_time_ns", "primitive"]
    units = ("_m", "_deg", "_rad", "_mps", "_norm", "_s", "_ns")
    assert all(n.endswith(units) for n in names[1:] if n != "primitive"), names
    m, d = tel[500]
    assert m.log_time == START_NS + int(d.flight_time_ns)
    assert d.flight_time_s == pytest.approx(d.flight_time_ns * 1e-9)
    speeds = np.array([d.airspeed_mps for _, d in tel])
    assert 10.0 < np.median(speeds) < 30.0  # the x8's cruise, in m/s


def _check_rfc7946_ring(ring, exterior):
    assert ring[0] == ring[-1] and len(ring) >= 4
    for lon, lat, *_ in ring:
        assert -180.0 <= lon <= 180.0 and -90.0 <= lat <= 90.0
    ccw = LinearRing([p[:2] for p in ring]).is_ccw
    assert ccw == exterior


def _features(path):
    with open(path, "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        return [json.loads(d.geojson) for *_, d in r.iter_decoded_messages(topics=["/geojson"])]


def test_geojson_field_holes_obstacles_plan_and_gaps(runs):
    first, final = _features(runs / "run" / "flight.mcap")
    assert first["type"] == final["type"] == "FeatureCollection"
    for doc in (first, final):
        for f in doc["features"]:
            g = f["geometry"]
            if g["type"] == "Polygon":
                for k, ring in enumerate(g["coordinates"]):
                    _check_rfc7946_ring(ring, exterior=k == 0)
    kinds = {f["properties"]["kind"]: f for f in first["features"]}
    assert set(kinds) == {"field", "barn", "planned path", "covering segments"}
    assert len(kinds["field"]["geometry"]["coordinates"]) == 2  # outline, barn
    barn = kinds["barn"]["properties"]
    assert barn["height_m"] == 15.0 and barn["top_amsl_m"] == 415.0
    assert barn["clearance_h_m"] == barn["clearance_v_m"] == 5.0
    # the field's south-west corner is the origin: lon, lat order
    lon, lat = kinds["field"]["geometry"]["coordinates"][0][0]
    assert (lat, lon) == pytest.approx((49.5, 15.25), abs=1e-9)
    # the planned path at origin alt + z
    path = np.array(kinds["planned path"]["geometry"]["coordinates"])
    assert np.median(path[:, 2]) == pytest.approx(420.0, abs=1.0)
    gaps = [f for f in final["features"] if f["properties"]["kind"] == "coverage gap"]
    assert final["features"][: len(first["features"])] == first["features"]
    assert len(final["features"]) == len(first["features"]) + len(gaps) and gaps
    metrics = json.loads((runs / "run" / "metrics.json").read_text())
    gap_area = sum(f["properties"]["area_m2"] for f in gaps)
    assert 0.0 < gap_area <= metrics["flown"]["gap_area_m2"] + 1.0
    # the geodesic area on WGS-84 (pyproj) is the ENU area of the gap polygon
    ring = np.array(gaps[0]["geometry"]["coordinates"][0])
    area, _ = Geod(ellps="WGS84").polygon_area_perimeter(ring[:, 0], ring[:, 1])
    assert area == pytest.approx(gaps[0]["properties"]["area_m2"], rel=5e-4)  # > 0: CCW


def test_the_run_on_the_map_as_geojson(runs):
    """flight.geojson: the MCAP's final /geojson features and the flown track."""
    _, final = _features(runs / "run" / "flight.mcap")
    doc = json.loads((runs / "run" / "flight.geojson").read_text())
    assert doc["features"][:-1] == final["features"]
    track = doc["features"][-1]
    assert track["properties"]["kind"] == "flown track"
    pts = np.array(track["geometry"]["coordinates"])
    with open(runs / "run" / "flight.mcap", "rb") as f:
        n = make_reader(f).get_summary().statistics.channel_message_counts
    rows = max(n.values())
    assert len(pts) == (rows + 9) // 10 + ((rows - 1) % 10 != 0)  # every 10th row, the last
    assert np.all((np.abs(pts[:, 0] - 15.25) < 0.01) & (np.abs(pts[:, 1] - 49.5) < 0.01))
    assert np.median(pts[:, 2]) == pytest.approx(420.0, abs=1.0)  # AMSL: origin 400 m + 20 m
    fly = json.loads((runs / "fly" / "flight.geojson").read_text())
    kinds = [f["properties"]["kind"] for f in fly["features"]]
    assert "coverage gap" not in kinds and kinds[-1] == "flown track"


def test_the_run_on_the_map_as_kml_read_by_gdal(runs):
    """flight.kml, read by GDAL's KML driver (pyogrio): a Placemark per GeoJSON feature, with
    the same kinds; the barn extruded to its top, the flown track at its AMSL altitudes."""
    import pyogrio
    import shapely

    doc = json.loads((runs / "run" / "flight.geojson").read_text())
    meta, _, wkb, cols = pyogrio.raw.read(runs / "run" / "flight.kml")
    col = dict(zip(meta["fields"], cols, strict=True))
    geoms = shapely.from_wkb(wkb)
    assert list(col["kind"]) == [f["properties"]["kind"] for f in doc["features"]]
    barn = list(col["kind"]).index("barn")
    assert int(col["extrude"][barn]) == 1
    assert set(shapely.get_coordinates(geoms[barn], include_z=True)[:, 2]) == {415.0}
    track = shapely.get_coordinates(geoms[-1], include_z=True)
    assert col["kind"][-1] == "flown track" and np.median(track[:, 2]) == pytest.approx(420, abs=1)


def test_fly_and_run_write_the_same_flight(runs):
    _, fly = _messages(runs / "fly" / "flight.mcap")
    _, run = _messages(runs / "run" / "flight.mcap")
    by_topic = {}
    for name, msgs in (("fly", fly), ("run", run)):
        for _, ch, m in msgs:
            by_topic.setdefault((name, ch.topic), []).append((m.log_time, m.data))
    for topic in ("/tf", "/gps", "/telemetry"):
        assert by_topic[("fly", topic)] == by_topic[("run", topic)], topic
    # the static scene and map are the same; run adds what its evaluation found
    assert by_topic[("fly", "/scene")][0] == by_topic[("run", "/scene")][0]
    assert by_topic[("fly", "/geojson")] == by_topic[("run", "/geojson")][:1]


def test_layout_is_the_scenarios(runs):
    for d in ("fly", "run"):
        doc = json.loads((runs / d / "foxglove-layout.json").read_text())
        m = doc["configById"]["map!skysweep"]
        assert m["center"] == {"lat": 49.5, "lon": 15.25}
        # the field reaches 320 m east of the origin: a 640 m wide view (+20 %) fits in 400 px
        m_per_px = 156_543.03392 * math.cos(math.radians(49.5)) / 2 ** m["zoomLevel"]
        assert m_per_px * 400 >= 1.2 * 640 > m_per_px * 400 / 2
        paths = [
            p["value"]
            for k, v in doc["configById"].items()
            if k.startswith("Plot!")
            for p in v["paths"]
        ]
        assert "/telemetry.airspeed_mps" in paths


def test_lat_lon_of_gps_match_the_geodesy(runs):
    with open(runs / "fly" / "flight.mcap", "rb") as f:
        r = make_reader(f, decoder_factories=[DecoderFactory()])
        pairs = list(r.iter_decoded_messages(topics=["/gps", "/tf"], log_time_order=True))
    tf = [d for _, c, _, d in pairs if c.topic == "/tf"][300]
    fix = [d for _, c, _, d in pairs if c.topic == "/gps"][300]
    lat, lon, _ = enu_to_geodetic(
        [tf.translation.x], [tf.translation.y], [0.0], (49.5, 15.25, 400.0)
    )
    assert (fix.latitude, fix.longitude) == pytest.approx((lat[0], lon[0]), abs=1e-6)
    assert fix.altitude == pytest.approx(400.0 + tf.translation.z)
