"""The exported mission keeps the plan's promises (sim.export, sim.mission_export, issue 19):
read back with sim.log.mission_files it is the same items; the .plan's fences hold the field,
the track and the obstacles; a .param file sits beside every mission; plan.json carries the
origin and the camera, and a plan without an origin is refused instead of placed at a default."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LineString, Polygon

from sim.cli import main
from sim.export import Fence, export_plan, param_path
from sim.flight.mission.params import ArduPlaneParams
from sim.geo.geodesy import geodetic_to_enu
from sim.log.mission_files import read_mission_file, read_param_file
from sim.log.plan_io import trajectory_from_dict
from tests.sim.test_export import ORIGIN, make_plan_doc

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scenarios" / "demo.yaml"


def enu_polygon(ring) -> Polygon:
    lat = np.array([p[0] for p in ring])
    lon = np.array([p[1] for p in ring])
    x, y, _ = geodetic_to_enu(lat, lon, np.full(len(ring), ORIGIN[2]), ORIGIN)
    return Polygon(np.column_stack([x, y]))


def test_a_wpl_export_reads_back_as_the_same_items_with_its_param_file(tmp_path):
    doc = make_plan_doc()
    nav = ArduPlaneParams.for_airframe(17.0, 10.0, 0.576)
    p = tmp_path / "m.waypoints"
    mission = export_plan(doc, "wpl", p, ORIGIN, trigger_distance_m=12.5, nav_params=nav,
                          param_comment_lines=["plan: test"])  # fmt: skip
    back = read_mission_file(p)
    assert back.fmt == "wpl" and back.home == pytest.approx(mission.home, abs=1e-7)
    assert len(back.items) == len(mission.items) == 2 * 2 + sum(it.is_nav for it in back.items)
    for a, b in zip(mission.items, back.items, strict=True):
        assert (a.command, a.frame, a.autocontinue) == (b.command, b.frame, b.autocontinue)
        assert b.params[:4] == pytest.approx(a.params[:4], abs=1e-6)
        assert b.params[4:6] == pytest.approx(a.params[4:6], abs=1e-8)  # 8 decimals: 1.1 mm
        assert b.params[6] == pytest.approx(a.params[6], abs=1e-6)
    # the camera: on with one photo after a segment's first waypoint, off with one photo
    # after its last, as QGC's Survey writes a transect
    cams = [it.params[:3] for it in back.items if it.command == 206]
    assert cams == [(12.5, 0.0, 1.0), (0.0, 0.0, 1.0)] * 2
    assert param_path(p) == tmp_path / "m.param"
    assert read_param_file(param_path(p)) == pytest.approx(nav.as_mapping(), rel=1e-9)
    assert param_path(p).read_text().startswith("# plan: test\nNAVL1_PERIOD,20\n")


def test_a_plan_export_round_trip_fences_contain_the_track_and_obstacles(tmp_path):
    doc = make_plan_doc()
    track = trajectory_from_dict(doc).sample(0.5)
    track_line = LineString(np.column_stack([track.x_m, track.y_m]))
    field = ((0.0, -10.0), (200.0, -10.0), (200.0, 70.0), (0.0, 70.0))
    shed = ((60.0, 150.0), (90.0, 150.0), (90.0, 170.0), (60.0, 170.0))  # clear of the track
    trees = ((100.0, -5.0), (110.0, -5.0), (110.0, 5.0), (100.0, 5.0))  # under segment 0
    fence = Fence(field, (shed, trees), ("shed", "trees"), clearance_h_m=5.0, margin_m=20.0)
    p = tmp_path / "m.plan"
    mission = export_plan(doc, "plan", p, ORIGIN, trigger_distance_m=10.0, fence=fence)
    assert mission.notes == (
        "no exclusion fence for 'trees': the plan is lifted over it (polygon fences have no "
        "height)",
    )
    back = read_mission_file(p)
    assert back.fmt == "plan" and back.home == mission.home
    assert back.items == mission.items  # JSON keeps every float exactly
    (inc,) = back.fence_inclusion
    inc_xy = enu_polygon(inc)
    # the field and the whole ground track, turns included, with the 20 m margin (to 1 cm)
    assert inc_xy.contains(track_line.buffer(20.0 - 0.01))
    assert inc_xy.contains(Polygon(field).buffer(20.0 - 0.01))
    assert not inc_xy.exterior.is_ccw  # QGC's clockwise winding
    assert len(inc) < 80  # simplified, not a 16-segments-per-quarter buffer
    (exc,) = back.fence_exclusion
    exc_xy = enu_polygon(exc)
    assert exc_xy.contains(Polygon(shed).buffer(5.0 - 0.01))
    assert not exc_xy.intersects(track_line)
    assert exc_xy.area < Polygon(shed).buffer(5.0 + 1.0).area  # not needlessly large
    # one rally point at home, at the plan's first altitude above home
    assert back.rally == ((mission.home[0], mission.home[1], 30.0),)


def test_a_mission_beyond_65535_items_is_refused_before_its_items_are_built(tmp_path):
    doc = make_plan_doc()
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="more than MAVLink's limit of 65,535 mission items"):
        export_plan(doc, "wpl", tmp_path / "m.waypoints", ORIGIN, max_deviation_m=1e-9)
    assert time.perf_counter() - t0 < 2.0
    assert list(tmp_path.iterdir()) == []


def test_a_plan_without_an_origin_is_refused_by_the_library_too(tmp_path):
    doc = make_plan_doc()
    with pytest.raises(ValueError, match="no geodetic origin"):
        export_plan(doc, "kml", tmp_path / "t.kml")
    doc["origin"] = {"lat_deg": ORIGIN[0], "lon_deg": ORIGIN[1], "alt_m": ORIGIN[2]}
    a = export_plan(doc, "kml", tmp_path / "t.kml")
    assert a.home == export_plan(doc, "kml", tmp_path / "u.kml", ORIGIN).home


# --------------------------------------------------------------------------- the CLI


@pytest.fixture(scope="module")
def demo_plan(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demo")
    assert main(["plan", str(DEMO), "-o", str(out)]) == 0
    return out / "plan.json"


def export(plan: Path, out: Path, capsys, *extra: str) -> tuple[int, str, str]:
    fmt = "plan" if out.suffix == ".plan" else "wpl"
    rc = main(["export", str(plan), "--format", fmt, "-o", str(out), *extra])
    got = capsys.readouterr()
    return rc, got.out, got.err


def test_plan_json_records_the_origin_and_the_camera(demo_plan):
    doc = json.loads(demo_plan.read_text())
    assert doc["origin"] == {"lat_deg": 50.0771, "lon_deg": 14.4178, "alt_m": 0.0}
    assert doc["camera"] == {"trigger_distance_m": 8.5}  # 0.5 s at 17 m/s


def test_cli_export_takes_origin_and_camera_from_the_plan_and_writes_a_param_file(
    demo_plan, tmp_path, capsys
):
    out = tmp_path / "m.plan"
    rc, stdout, err = export(demo_plan, out, capsys)
    assert rc == 0 and err == ""
    assert "note: no --scenario: the geofence is the planned track grown by 20 m" in stdout
    m = read_mission_file(out)
    n_pass = len(json.loads(demo_plan.read_text())["segments"])
    cams = [it.params[:3] for it in m.items if it.command == 206]
    assert cams == [(8.5, 0.0, 1.0), (0.0, 0.0, 1.0)] * n_pass
    header = [ln for ln in param_path(out).read_text().splitlines() if ln.startswith("#")]
    sha = json.loads(demo_plan.read_text())["scenario_sha256"]
    assert header[1] == f"# plan: {demo_plan}; scenario sha256: {sha}"
    assert header[2].startswith(f"# verified with skysweep fly --mission {out}")
    assert "no --scenario: ArduPlaneParams' defaults" in header[3]
    # with the scenario: the same origin, the field in the fence, the aircraft's numbers
    rc, stdout, _ = export(demo_plan, tmp_path / "s.plan", capsys, "--scenario", str(DEMO))
    assert rc == 0 and "note:" not in stdout
    s = read_mission_file(tmp_path / "s.plan")
    assert s.home == m.home
    nav = [it for it in s.items if it.command != 206]
    assert nav == [it for it in m.items if it.command != 206]  # the same waypoints
    # the demo's camera fires over the whole flight: on at the first waypoint (the first pass's
    # start), restarted with a photo at both ends of every other pass end, off after the last
    scams = [it.params[:3] for it in s.items if it.command == 206]
    assert scams == [(8.5, 0.0, 1.0)] * (2 * n_pass) + [(0.0, 0.0, 1.0)]
    assert s.items[1].command == 206 and s.items[-1].command == 206
    field = Polygon([(0, 0), (500, 0), (500, 500), (0, 500)])
    assert enu_polygon(s.fence_inclusion[0]).contains(field.buffer(19.99))
    assert read_param_file(param_path(tmp_path / "s.plan"))["AIRSPEED_CRUISE"] == 17.0


def one_error(rc: int, err: str) -> str:
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def test_cli_export_refuses_a_plan_without_origin_or_with_another_one(demo_plan, tmp_path, capsys):
    doc = json.loads(demo_plan.read_text())
    del doc["origin"]
    old = tmp_path / "old.json"
    old.write_text(json.dumps(doc))
    out = tmp_path / "m.waypoints"
    rc, _, err = export(old, out, capsys)
    assert one_error(rc, err) == (
        f"skysweep: error: {old}: the plan records no geodetic origin (planned before "
        "plan.json kept one); give --scenario SCENARIO.yaml, the scenario it was planned from\n"
    )
    assert not out.exists() and not param_path(out).exists()
    rc, _, _ = export(old, out, capsys, "--scenario", str(DEMO))
    assert rc == 0 and out.exists()
    moved = tmp_path / "moved.yaml"
    moved.write_text(DEMO.read_text() + "origin:\n  lat_deg: 50.08\n  lon_deg: 14.4178\n")
    rc, _, err = export(demo_plan, tmp_path / "x.waypoints", capsys, "--scenario", str(moved))
    assert "not planned from" in one_error(rc, err)  # another scenario text (sim.plan_trust)
    rc, _, err = export(
        demo_plan, tmp_path / "x.waypoints", capsys, "--scenario", str(moved), "--force"
    )
    assert "the plan's origin (50.077100000, 14.417800000, 0.000 m) is not the origin of " in (
        one_error(rc, err)
    )
    assert f"{moved} (50.080000000, 14.417800000, 0.000 m)" in err
    assert not (tmp_path / "x.waypoints").exists()


def test_cli_export_never_writes_over_its_plan_nor_past_65535_items(demo_plan, tmp_path, capsys):
    before = demo_plan.read_bytes()
    rc, _, err = export(demo_plan, demo_plan, capsys)
    assert one_error(rc, err) == (
        f"skysweep: error: {demo_plan}: this is the input plan; write the export elsewhere\n"
    )
    assert demo_plan.read_bytes() == before
    # a plan named like the .param file beside the mission
    odd = tmp_path / "p.param"
    odd.write_bytes(before)
    rc, _, err = export(odd, tmp_path / "p.plan", capsys)
    assert "p.param: this is the input plan" in one_error(rc, err)
    rc, _, err = export(demo_plan, tmp_path / "m.param", capsys)
    assert "a mission file cannot end in .param" in one_error(rc, err)
    assert odd.read_bytes() == before
    odd.unlink()
    t0 = time.perf_counter()
    rc, _, err = export(demo_plan, tmp_path / "big.waypoints", capsys, "--max-deviation-m", "1e-9")
    assert "more than MAVLink's limit of 65,535 mission items" in one_error(rc, err)
    assert time.perf_counter() - t0 < 5.0
    assert list(tmp_path.iterdir()) == []


def test_cli_export_without_any_camera_warns_in_one_line(demo_plan, tmp_path, capsys):
    doc = json.loads(demo_plan.read_text())
    doc["camera"] = {"trigger_distance_m": None}
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(doc))
    out = tmp_path / "m.waypoints"
    rc, _, err = export(bare, out, capsys)
    assert rc == 0
    assert err == (
        f"skysweep: warning: the mission has no camera commands: {bare} records no camera "
        "trigger distance; give --trigger-distance-m or --scenario\n"
    )
    assert not any(it.command == 206 for it in read_mission_file(out).items)


def test_bad_export_input_in_a_real_process(tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text('{"schema": "skysweep.plan/1", "primitives": []}')
    proc = subprocess.run(
        [sys.executable, "-m", "sim.cli", "export", str(plan), "--format", "plan", "-o",
         str(tmp_path / "m.plan")],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    # the strict reading comes first (sim.log.plan_strict)
    assert proc.stderr == f"skysweep: error: {plan}: primitives: missing or empty\n"


def test_exported_params_are_the_verified_tuning_with_the_airframes_numbers():
    from sim.flight.mission.params import exported_params

    p = exported_params(17.0, 10.8, 0.576)
    assert p.airspeed_cruise_mps == 17.0
    assert p.airspeed_min_mps == pytest.approx(12.96)  # 20 % above the stall speed
    assert p.trim_throttle_pct == pytest.approx(57.6)
    # the navigation verified in reports/mission.md; ArduPlane's roll limit kept
    assert (p.navl1_period_s, p.wp_radius_m, p.roll_limit_deg) == (6.0, 40.0, 45.0)
    # 30 deg climbs and dives at 17 m/s: 8.5 m/s (ArduPlane's 5 m/s would cut them to 17 deg)
    assert (p.tecs_clmb_max_mps, p.tecs_sink_max_mps) == (8.5, 8.5)
    assert (p.ptch_lim_max_deg, p.ptch_lim_min_deg) == (40.0, -40.0)


def test_cli_export_writes_over_no_fifo_nor_folder_and_leaves_no_param(demo_plan, tmp_path, capsys):
    """The rename of an atomic write replaces whatever is at the target: -o /dev/full made the
    device a regular file (as root). A FIFO or a folder at the mission's or the .param's name
    is refused before either file is written, and stays what it was."""
    fifo = tmp_path / "m.waypoints"
    os.mkfifo(fifo)
    rc, _, err = export(demo_plan, fifo, capsys)
    assert one_error(rc, err) == (
        f"skysweep: error: {fifo}: is a FIFO (named pipe), not a regular file: not written over\n"
    )
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    (tmp_path / "n.param").mkdir()
    rc, _, err = export(demo_plan, tmp_path / "n.waypoints", capsys)
    assert (
        one_error(rc, err) == f"skysweep: error: {tmp_path / 'n.param'}: is a folder, not a file\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.waypoints", "n.param"]
    rc, _, err = export(demo_plan, tmp_path / "ok.waypoints", capsys)
    assert rc == 0 and (tmp_path / "ok.param").is_file()


def test_cli_export_refuses_a_fence_margin_that_fences_nothing(demo_plan, tmp_path, capsys):
    """--fence-margin-m 1e12 wrote an inclusion fence whose corners went round the globe
    (latitudes of +-40 deg, longitudes all round); NaN and 0 said "must be positive" from deep
    inside the fence code, after the mission was built."""
    out = tmp_path / "m.plan"
    rc, _, err = export(demo_plan, out, capsys, "--fence-margin-m", "1e12")
    assert one_error(rc, err) == (
        "skysweep: error: --fence-margin-m: at most 10000 m, got 1e+12 (a geofence more than "
        "10 km beyond the field and the track keeps the aircraft near neither)\n"
    )
    for bad in ("0", "-5", "nan"):
        rc, _, err = export(demo_plan, out, capsys, "--fence-margin-m", bad)
        assert one_error(rc, err) == (
            f"skysweep: error: --fence-margin-m: must be a positive number of metres, got "
            f"{float(bad):g}\n"
        )
    assert list(tmp_path.iterdir()) == []
    rc, _, err = export(demo_plan, out, capsys, "--fence-margin-m", "1e4")
    assert rc == 0, err
    fence = json.loads(out.read_text())["geoFence"]["polygons"][0]["polygon"]
    lat = [p[0] for p in fence]
    assert max(lat) - min(lat) < 0.3  # 10 km round a field at 50 deg N: a fifth of a degree


def test_cli_export_holds_the_trigger_distance_to_the_scenario_camera_range(
    demo_plan, tmp_path, capsys
):
    """--trigger-distance-m 1e12 exported one photo a pass without a word; the scenario's own
    camera is held to [0.1, 10000] m (sim.scenario.bounds), and so is the export's."""
    for bad in ("1e12", "0.01"):
        rc, _, err = export(
            demo_plan, tmp_path / "m.waypoints", capsys, "--trigger-distance-m", bad
        )
        assert f"trigger_distance_m must be in [0.1, 10000] m, got {float(bad):g}" in (
            one_error(rc, err)
        )
    assert list(tmp_path.iterdir()) == []
    rc, _, err = export(demo_plan, tmp_path / "m.waypoints", capsys, "--trigger-distance-m", "1e4")
    assert rc == 0, err
    assert any(
        it.command == 206 and it.params[0] == 1e4
        for it in read_mission_file(tmp_path / "m.waypoints").items
    )
