"""Plan export: WPL, QGC .plan, GeoJSON, KML (sim.export)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString

from planner.curves.trajectory import Primitive
from sim.export import build_mission, export_plan
from sim.export_waypoints import arc_step_rad, plan_waypoints
from sim.geo.geodesy import geodetic_to_enu
from sim.log.mavlink_io import read_wpl
from sim.log.plan_io import trajectory_from_dict

ORIGIN = (50.0771, 14.4178, 250.0)
R_M = 30.0


def chain(specs):
    """Primitives from (length, curvature, kind, index) specs, starting at (0, 0) heading east."""
    x, y, yaw = 0.0, 0.0, 0.0
    out = []
    for ln, k, kind, idx in specs:
        p = Primitive(x, y, yaw, ln, k, kind, idx)
        out.append(p)
        x, y, yaw = p.end_pose()
    return out


def make_plan_doc() -> dict:
    prims = chain(
        [
            (120.0, 0.0, "cover", 0),
            (80.0, 0.0, "cover", 0),  # segment 0 split in two primitives
            (math.pi * R_M, 1.0 / R_M, "maneuver", 0),  # left U-turn
            (200.0, 0.0, "cover", 1),
            (0.5 * math.pi * R_M, -1.0 / R_M, "maneuver", 1),  # right quarter turn
            (50.0, 0.0, "maneuver", 1),
        ]
    )
    total = sum(p.length_m for p in prims)
    return {
        "schema": "skysweep.plan/1",
        "closed": False,
        "primitives": [
            [p.x0_m, p.y0_m, p.yaw0_rad, p.length_m, p.curvature_1pm, p.kind, p.index]
            for p in prims
        ],
        # climb from 30 m to 45 m inside segment 0, back down along segment 1
        "altitude_profile": {
            "s_m": [0.0, 60.0, 110.0, 320.0, 380.0, total],
            "z_m": [30.0, 30.0, 45.0, 45.0, 30.0, 30.0],
        },
        "segments": [
            {"index": 0, "start": [0.0, 0.0, 30.0], "end": [200.0, 0.0, 45.0]},
            {"index": 1, "start": [200.0, 60.0, 45.0], "end": [0.0, 60.0, 30.0]},
        ],
        "trajectory": [],
    }


def _polyline_deviation(doc, wp) -> float:
    traj = trajectory_from_dict(doc)
    smp = traj.sample(0.05)
    line = LineString(np.column_stack([wp.x_m, wp.y_m]))
    pts = shapely.points(smp.x_m, smp.y_m)
    return float(shapely.distance(pts, line).max())


@pytest.mark.parametrize("dev", [0.1, 0.5, 2.0, 10.0])
def test_chords_stay_within_max_deviation(dev):
    doc = make_plan_doc()
    wp = plan_waypoints(doc, max_deviation_m=dev)
    d = _polyline_deviation(doc, wp)
    assert d <= dev + 1e-6
    # and the step is not needlessly small: the worst chord uses > half the allowance
    assert d > 0.5 * min(dev, R_M * (1 - math.cos(math.pi / 4)))


def test_arc_subdivision_count():
    doc = make_plan_doc()
    wp = plan_waypoints(doc, max_deviation_m=0.5)
    step = 2 * math.acos(1 - 0.5 / R_M)
    assert arc_step_rad(R_M, 0.5) == pytest.approx(step)
    assert arc_step_rad(R_M, 100.0) == pytest.approx(math.pi / 2)
    n_u = math.ceil(math.pi / step)
    n_q = math.ceil(0.5 * math.pi / step)
    traj = trajectory_from_dict(doc)
    s0, s1 = traj.s_start_m[2], traj.s_start_m[3]
    inside_u = np.sum((wp.s_m > s0 + 1e-9) & (wp.s_m < s1 - 1e-9))
    assert inside_u == n_u - 1
    s0, s1 = traj.s_start_m[4], traj.s_start_m[5]
    assert np.sum((wp.s_m > s0 + 1e-9) & (wp.s_m < s1 - 1e-9)) == n_q - 1


def test_altitude_profile_is_reproduced_between_waypoints():
    doc = make_plan_doc()
    wp = plan_waypoints(doc, max_deviation_m=2.0)
    traj = trajectory_from_dict(doc)
    s = np.linspace(0.0, traj.length_m, 5001)
    np.testing.assert_allclose(np.interp(s, wp.s_m, wp.z_m), traj.altitude_at(s), atol=1e-9)
    for knot in doc["altitude_profile"]["s_m"]:
        assert np.min(np.abs(wp.s_m - knot)) < 1e-9


def test_wpl_round_trip_with_pymavlink(tmp_path):
    doc = make_plan_doc()
    p = tmp_path / "m.waypoints"
    mission = export_plan(doc, "wpl", p, ORIGIN, max_deviation_m=1.0, trigger_distance_m=12.5)
    assert p.read_text().startswith("QGC WPL 110\n")
    back = read_wpl(p)
    assert back.home.frame == 0 and back.home.command == 16
    assert back.home.params[4:] == pytest.approx(mission.home, abs=1e-7)
    assert back.home.params[6] == pytest.approx(250.0, abs=0.01)
    assert len(back.items) == len(mission.items)
    for a, b in zip(mission.items, back.items, strict=True):
        assert (a.command, a.frame, a.autocontinue) == (b.command, b.frame, b.autocontinue)
        assert abs(a.params[4] - b.params[4]) <= 1e-7
        assert abs(a.params[5] - b.params[5]) <= 1e-7
        assert abs(a.params[6] - b.params[6]) <= 0.01
        assert b.params[:4] == pytest.approx(a.params[:4], abs=1e-6)
    # waypoints land where the plan is: back to ENU within 2 cm
    nav = [it for it in back.items if it.command == 16]
    assert all(it.frame == 3 for it in nav)
    lat = np.array([it.params[4] for it in nav])
    lon = np.array([it.params[5] for it in nav])
    z = np.array([it.params[6] for it in nav])
    x, y, _ = geodetic_to_enu(lat, lon, ORIGIN[2] + z, ORIGIN)
    wp = mission.waypoints
    assert np.max(np.hypot(x - wp.x_m, y - wp.y_m)) < 0.02
    np.testing.assert_allclose(z, wp.z_m, atol=0.01)


def test_camera_trigger_commands_bracket_each_covering_segment():
    doc = make_plan_doc()
    m = build_mission(doc, ORIGIN, trigger_distance_m=12.5)
    cmds = [(it.command, it.params[0]) for it in m.items]
    cam = [(i, d) for i, (c, d) in enumerate(cmds) if c == 206]
    assert [d for _, d in cam] == [12.5, 0.0, 12.5, 0.0]
    traj = trajectory_from_dict(doc)
    nav_s = {}
    k = -1
    for i, it in enumerate(m.items):
        if it.command == 16:
            k += 1
        nav_s[i] = m.waypoints.s_m[k]
    # on after the segment's first waypoint, off after its last: segment 0 spans primitives 0-1
    expect = [traj.s_start_m[0], traj.s_start_m[2], traj.s_start_m[3], traj.s_start_m[4]]
    got = [nav_s[i - 1] for i, _ in cam]
    np.testing.assert_allclose(got, expect, atol=1e-9)
    assert m.items[cam[0][0]].params[2] == 1.0  # trigger once immediately
    # no trigger distance known: no camera commands
    assert all(it.command == 16 for it in build_mission(doc, ORIGIN).items)


def test_qgc_plan_structure(tmp_path):
    doc = make_plan_doc()
    p = tmp_path / "m.plan"
    mission = export_plan(doc, "plan", p, ORIGIN, trigger_distance_m=10.0, cruise_speed_mps=18)
    plan = json.loads(p.read_text())
    # top level, as in QGC's developer guide "Plan File Format"
    assert plan["fileType"] == "Plan"
    assert plan["version"] == 1
    assert isinstance(plan["groundStation"], str) and plan["groundStation"]
    assert set(plan) == {
        "fileType",
        "geoFence",
        "groundStation",
        "mission",
        "rallyPoints",
        "version",
    }
    gf = plan["geoFence"]
    # no Fence given: one inclusion polygon (the track grown by 20 m), no exclusions
    assert gf["version"] == 2 and gf["circles"] == []
    assert [(p["inclusion"], p["version"]) for p in gf["polygons"]] == [(True, 1)]
    assert all(len(v) == 2 for v in gf["polygons"][0]["polygon"])
    # one rally point at home, at the first waypoint's altitude above home (30 m)
    assert plan["rallyPoints"] == {"points": [[*mission.home[:2], 30.0]], "version": 2}
    ms = plan["mission"]
    for key in ("cruiseSpeed", "firmwareType", "hoverSpeed", "items", "plannedHomePosition",
                "vehicleType", "version"):  # fmt: skip
        assert key in ms, key
    assert ms["version"] == 2 and ms["vehicleType"] == 1 and ms["cruiseSpeed"] == 18
    assert ms["firmwareType"] == 3  # MAV_AUTOPILOT_ARDUPILOTMEGA: QGC loads it for ArduPilot
    assert ms["globalPlanAltitudeMode"] == 1
    home = ms["plannedHomePosition"]
    assert len(home) == 3 and home == pytest.approx(list(mission.home))
    assert len(ms["items"]) == len(mission.items) >= 1
    for k, it in enumerate(ms["items"]):
        assert it["type"] == "SimpleItem"
        assert it["doJumpId"] == k + 1
        assert isinstance(it["autoContinue"], bool)
        assert isinstance(it["command"], int) and isinstance(it["frame"], int)
        assert len(it["params"]) == 7
        assert all(isinstance(v, (int, float)) for v in it["params"])
        if it["command"] == 16:
            assert it["frame"] == 3 and it["AltitudeMode"] == 1
            assert it["Altitude"] == it["params"][6]
            assert "AMSLAltAboveTerrain" in it
        else:
            assert it["command"] == 206 and it["frame"] == 2


def test_geojson_and_kml(tmp_path):
    doc = make_plan_doc()
    gj = tmp_path / "t.geojson"
    mission = export_plan(doc, "geojson", gj, ORIGIN, max_deviation_m=1.0)
    fc = json.loads(gj.read_text())
    assert fc["type"] == "FeatureCollection"
    track = next(f for f in fc["features"] if f["geometry"]["type"] == "LineString")
    c = np.array(track["geometry"]["coordinates"])
    assert c.shape == (len(mission.waypoints.s_m), 3)
    x, y, _ = geodetic_to_enu(c[:, 1], c[:, 0], c[:, 2], ORIGIN)  # [lon, lat, alt]
    assert np.max(np.hypot(x - mission.waypoints.x_m, y - mission.waypoints.y_m)) < 1e-3
    np.testing.assert_allclose(c[:, 2], ORIGIN[2] + mission.waypoints.z_m, atol=1e-3)
    segs = next(f for f in fc["features"] if f["geometry"]["type"] == "MultiLineString")
    assert len(segs["geometry"]["coordinates"]) == 2

    kml = tmp_path / "t.kml"
    export_plan(doc, "kml", kml, ORIGIN, max_deviation_m=1.0)
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(kml).getroot()
    ls = root.find(".//k:LineString", ns)
    assert ls.find("k:altitudeMode", ns).text == "absolute"
    pts = [tuple(map(float, t.split(","))) for t in ls.find("k:coordinates", ns).text.split()]
    assert len(pts) == len(mission.waypoints.s_m)
    assert pts[0][0] == pytest.approx(mission.lon_deg[0], abs=1e-9)
    assert pts[0][2] == pytest.approx(ORIGIN[2] + 30.0, abs=1e-3)


def test_exports_over_a_terrain_are_relative_to_home_and_absolute_on_the_map(tmp_path):
    from planner.geometry.terrain import Terrain

    doc = make_plan_doc()
    flat = build_mission(doc, ORIGIN)
    # a slope rising 0.1 m per metre east: the ground under home (the first waypoint)
    xs, ys = np.linspace(-500, 500, 11), np.linspace(-500, 500, 11)
    gx, _ = np.meshgrid(xs, ys)
    slope = Terrain(x0_m=-500.0, y0_m=-500.0, dx_m=100.0, dy_m=100.0, z_m=0.1 * (gx + 500.0))
    wp = flat.waypoints
    h_home = float(slope.height_m(wp.x_m[0], wp.y_m[0]))
    assert h_home > 10.0
    m = build_mission(doc, ORIGIN, terrain=slope)
    assert m.home[2] == pytest.approx(ORIGIN[2] + h_home)
    nav = [it for it in m.items if it.is_nav]
    rel = np.array([it.params[6] for it in nav])
    np.testing.assert_allclose(rel, wp.z_m - h_home, atol=1e-9)  # AMSL = home alt + relative
    np.testing.assert_allclose(m.home[2] + rel, ORIGIN[2] + wp.z_m, atol=1e-9)
    kml = tmp_path / "t.kml"
    export_plan(doc, "kml", kml, ORIGIN, terrain=slope)
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(kml).getroot()
    pts = [
        tuple(map(float, t.split(",")))
        for t in root.find(".//k:LineString/k:coordinates", ns).text.split()
    ]
    np.testing.assert_allclose([p[2] for p in pts], ORIGIN[2] + wp.z_m, atol=1e-3)
    home = root.find(".//k:Point/k:coordinates", ns).text.split(",")
    assert float(home[2]) == pytest.approx(ORIGIN[2] + h_home, abs=1e-3)


def test_bad_input(tmp_path):
    doc = make_plan_doc()
    with pytest.raises(ValueError, match="export format"):
        export_plan(doc, "gpx", tmp_path / "x", ORIGIN)
    with pytest.raises(ValueError, match="max_deviation_m"):
        export_plan(doc, "wpl", tmp_path / "x", ORIGIN, max_deviation_m=0.0)
    with pytest.raises(ValueError, match="primitives"):
        export_plan({"segments": []}, "wpl", tmp_path / "x", ORIGIN)
    with pytest.raises(ValueError, match="trigger_distance_m"):
        export_plan(doc, "wpl", tmp_path / "x", ORIGIN, trigger_distance_m=-1.0)
    assert not (tmp_path / "x").exists()
    (tmp_path / "bad.waypoints").write_text("QGC WPL 110\n0\t1\t0\n")
    with pytest.raises(ValueError, match="not a readable QGC WPL"):
        read_wpl(tmp_path / "bad.waypoints")


def _odometer_photos(m) -> np.ndarray:
    """Where an ArduPilot-like camera fires flying the mission's waypoints in order: the items
    after a waypoint run when it is reached; DO_SET_CAM_TRIGG_DIST(d, _, once) sets the
    odometer to d (0: off) and fires once when once = 1; the odometer fires each time the
    distance flown since the last photo reaches d. Returns the photos' distances along the
    waypoint polyline."""
    wp = m.waypoints
    seg = np.hypot(np.diff(wp.x_m), np.diff(wp.y_m))
    at = np.concatenate([[0.0], np.cumsum(seg)])
    after: dict[int, list] = {}
    k = -1
    for it in m.items:
        if it.command == 16:
            k += 1
        elif it.command == 206:
            after.setdefault(k, []).append(it.params)
    photos, dist, last = [], 0.0, None
    for k in range(len(at)):
        while k > 0 and dist > 0.0 and last is not None and last + dist < at[k] - 1e-9:
            last += dist
            photos.append(last)
        for params in after.get(k, ()):
            dist = params[0]
            if params[2] == 1.0:
                photos.append(at[k])
                last = at[k]
    return np.array(photos)


def test_a_camera_on_the_passes_exports_commands_that_fire_at_its_stations():
    from sim.evaluate import Trigger, pass_stations
    from sim.export import station_commands

    doc = make_plan_doc()
    traj = trajectory_from_dict(doc)
    # the doc's profile climbs 17 deg inside segment 0: a 100 m band and a 30 deg tilt limit
    # keep the whole passes usable
    st = pass_stations(
        traj, Trigger(interval_s=0.5), 17.0, 30.0, alt_band_m=100.0, max_tilt_rad=math.radians(30)
    )
    assert st.n_passes == 2
    cmds = station_commands(st, turn_trigger_distance_m=8.5)
    # two passes, each: off + photo, on every d, off + photo, photo + on in the turn
    assert [c[1][0] == 0.0 for c in cmds] == [True, False, True, False] * 2
    assert [c[1][0] for c in cmds][3::4] == [8.5, 8.5]
    m = build_mission(doc, ORIGIN, stations=st, turn_trigger_distance_m=0.0)
    photos = _odometer_photos(m)
    # every station is photographed within 0.05 m, and (turns off) no photo is anywhere else
    # (the polyline's distance: its chords on the arcs make it a little shorter than the plan)
    wp = m.waypoints
    at = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(wp.x_m), np.diff(wp.y_m)))])
    station_at = np.interp(st.s_m, wp.s_m, at)
    near = np.min(np.abs(photos[:, None] - station_at[None, :]), axis=0)
    assert np.max(near) < 0.05
    # at most one duplicate per pass (where the odometer and the stop command meet)
    assert len(st) <= photos.size <= len(st) + st.n_passes
    with pytest.raises(ValueError, match="not both"):
        build_mission(doc, ORIGIN, stations=st, trigger_distance_m=10.0)


def test_cli_export_of_a_camera_on_the_passes_writes_its_station_commands(tmp_path):
    from pathlib import Path

    from sim.cli import main

    repo = Path(__file__).resolve().parents[2]
    text = (repo / "scenarios" / "demo.yaml").read_text()
    assert "\ncamera:\n" in text
    scn = tmp_path / "demo-passes.yaml"
    scn.write_text(text.replace("\ncamera:\n", "\ncamera:\n  trigger_mode: passes\n", 1))
    out = tmp_path / "out"
    assert main(["plan", str(scn), "-o", str(out)]) == 0
    n_pass = len(json.loads((out / "plan.json").read_text())["segments"])
    wpl = tmp_path / "m.waypoints"
    args = ["export", str(out / "plan.json"), "--format", "wpl", "-o", str(wpl)]
    assert main([*args, "--scenario", str(scn)]) == 0
    cam = [it.params for it in read_wpl(wpl).items if it.command == 206]
    # four per pass: off + photo, every d (8.5 m at most), off + photo, photo + the turns' 8.5 m
    assert len(cam) == 4 * n_pass
    assert all(p[2] == 1.0 for p in cam)
    assert all(0.0 < p[0] <= 0.5 * 17.0 + 1e-6 for p in cam[1::4])
    assert all(p[0] == pytest.approx(0.5 * 17.0) for p in cam[3::4])
    # without the scenario, the plan alone knows no stations: it fires every 8.5 m on the
    # passes (the plan's camera.trigger_distance_m, 0.5 s at 17 m/s), on at each pass's start
    # and off (with one last photo) at its end
    assert main([*args[:-1], str(tmp_path / "bare.waypoints")]) == 0
    bare = [
        it.params[:3] for it in read_wpl(tmp_path / "bare.waypoints").items if it.command == 206
    ]
    assert bare == [(8.5, 0.0, 1.0), (0.0, 0.0, 1.0)] * n_pass


def test_curve_runs_join_a_trochoids_pieces_and_split_at_lines_and_reversals():
    from planner.curves.trajectory import Primitive
    from sim.export_waypoints import curve_runs

    def arc(k, kind="maneuver"):
        return Primitive(0.0, 0.0, 0.0, 2.0, k, kind, 0)

    prims = [
        arc(0.0),  # a line
        *[arc(-0.0130 - 0.0001 * i) for i in range(10)],  # a trochoid's pieces: one run
        arc(0.0182),  # reversal: a new run
        arc(0.0182 * 1.3),  # beyond the 1.25 ratio: a new run
        arc(0.0),
        arc(0.025),
    ]
    assert curve_runs(prims) == [(1, 10), (11, 11), (12, 12), (14, 14)]


def test_a_mission_moves_waypoints_inside_long_turns_towards_the_centre():
    from sim.export_waypoints import ARC_INSET_M, ARC_INSET_MIN_TURN_RAD

    doc = make_plan_doc()
    traj = trajectory_from_dict(doc)
    plain = plan_waypoints(doc, max_deviation_m=0.5)
    moved = plan_waypoints(doc, max_deviation_m=0.5, arc_inset_m=ARC_INSET_M)
    assert np.array_equal(plain.s_m, moved.s_m)  # the same waypoints, some moved
    d = np.hypot(moved.x_m - plain.x_m, moved.y_m - plain.y_m)
    for k, p in enumerate(traj.primitives):
        c = p.center_xy()
        s0, s1 = traj.s_start_m[k], traj.s_start_m[k] + p.length_m
        inside = (plain.s_m > s0 + 1e-6) & (plain.s_m < s1 - 1e-6)
        if c is None or not inside.any():
            continue
        r_plain = np.hypot(plain.x_m[inside] - c[0], plain.y_m[inside] - c[1])
        r_moved = np.hypot(moved.x_m[inside] - c[0], moved.y_m[inside] - c[1])
        if p.length_m * abs(p.curvature_1pm) >= ARC_INSET_MIN_TURN_RAD:
            assert np.allclose(r_moved, r_plain - ARC_INSET_M, atol=1e-6)  # the U-turn
        else:
            assert np.allclose(d[inside], 0.0)  # a short turn keeps its chords
    assert d.max() == pytest.approx(ARC_INSET_M)


def test_learned_offsets_move_the_maneuvers_waypoints_sideways_and_never_the_passes():
    from sim.export_waypoints import TurnOffsets, maneuver_interior

    doc = make_plan_doc()
    traj = trajectory_from_dict(doc)
    plain = plan_waypoints(doc, max_deviation_m=0.5)
    grid = np.arange(0.0, traj.length_m + 1.0, 1.0)
    offsets = TurnOffsets(grid, np.full(grid.shape, 1.5))  # 1.5 m to the left everywhere
    moved = plan_waypoints(doc, max_deviation_m=0.5, offsets=offsets)
    assert np.array_equal(plain.s_m, moved.s_m)
    inside = maneuver_interior(traj, plain.s_m)
    d = np.hypot(moved.x_m - plain.x_m, moved.y_m - plain.y_m)
    assert np.allclose(d[inside], 1.5) and np.allclose(d[~inside], 0.0)
    # the passes' ends (s = 0, 200, 200 + 30 pi, 400 + 30 pi) stay; the U-turn's chords move
    # towards its (left) centre, the right quarter turn's away from its centre
    ends = [0.0, 200.0, 200.0 + math.pi * R_M, 400.0 + math.pi * R_M]
    assert not inside[np.isin(np.round(plain.s_m, 6), np.round(ends, 6))].any()
    u = (plain.s_m > 200.0 + 1e-6) & (plain.s_m < 200.0 + math.pi * R_M - 1e-6)
    c = traj.primitives[2].center_xy()
    r = np.hypot(moved.x_m[u] - c[0], moved.y_m[u] - c[1])
    assert u.sum() >= 3 and np.allclose(r, R_M - 1.5, atol=1e-6)
    q0 = 400.0 + math.pi * R_M
    q = (plain.s_m > q0 + 1e-6) & (plain.s_m <= q0 + 0.5 * math.pi * R_M + 1e-6)
    c = traj.primitives[4].center_xy()
    r = np.hypot(moved.x_m[q] - c[0], moved.y_m[q] - c[1])
    assert q.sum() >= 2 and np.allclose(r, R_M + 1.5, atol=1e-6)
