"""`skysweep fly --mission`: a mission file flown as ArduPlane flies it, and its bad inputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from sim.geo.geodesy import LocalFrame
from sim.log.mavlink_io import MissionItem, wpl_text
from sim.scenario import load_scenario

DEMO = "scenarios/demo.yaml"


def skysweep(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sim.cli", *args], capture_output=True, text=True, timeout=300
    )


def write_wpl(path: Path, extra: list[MissionItem] = ()) -> None:
    o = load_scenario(DEMO).origin
    frame = LocalFrame((o.lat_deg, o.lon_deg, o.alt_m))
    items = []
    for x, y in ((0.0, 0.0), (250.0, 0.0), (250.0, 250.0)):
        lat, lon = frame.latlon(x, y)
        items.append(MissionItem(16, 3, (0.0, 0.0, 0.0, 0.0, lat, lon, 40.0)))
        if x == 0.0:
            items.append(MissionItem(206, 2, (10.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)))
    items[2:2] = list(extra)
    path.write_text(wpl_text((o.lat_deg, o.lon_deg, o.alt_m), items))


def one_error_line(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    return proc.stderr


def test_a_file_that_is_no_mission_exits_2_with_one_line(tmp_path: Path):
    bad = tmp_path / "notes.waypoints"
    bad.write_text("hello\n")
    err = one_error_line(skysweep("fly", DEMO, "--mission", str(bad), "-o", str(tmp_path / "o")))
    assert "not a QGC WPL 110 or QGroundControl .plan mission" in err


def test_do_jump_is_refused_because_it_changes_the_flight(tmp_path: Path):
    m = tmp_path / "m.waypoints"
    write_wpl(m, [MissionItem(177, 2, (1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0))])
    err = one_error_line(skysweep("fly", DEMO, "--mission", str(m), "-o", str(tmp_path / "o")))
    assert "command 177 changes the flight" in err


def test_unmodelled_command_is_one_warning_and_the_mission_flies(tmp_path: Path):
    m = tmp_path / "m.waypoints"
    write_wpl(m, [MissionItem(183, 2, (9.0, 1500.0, 0.0, 0.0, 0.0, 0.0, 0.0))])  # DO_SET_SERVO
    out = tmp_path / "o"
    proc = skysweep("fly", DEMO, "--mission", str(m), "-o", str(out), "-q")
    assert proc.returncode == 0, proc.stderr
    warns = [ln for ln in proc.stderr.splitlines() if "warning" in ln]
    assert any("not modelled, ignored: item 3 (command 183)" in w for w in warns)
    assert any("no .param file" in w for w in warns)  # flown with ArduPlane's defaults
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["mode"] == "mission" and metrics["flown"]["status"] == "completed"
    # the camera on from the first waypoint (a photo at once, then every 10 m) to the end: the
    # two 250 m legs less the corner's cut and the last waypoint's acceptance, 35 to 51 photos
    assert 35 <= metrics["mission"]["photos"] <= 51
    assert metrics["mission"]["params"]["NAVL1_PERIOD"] == 20.0
    assert (out / "flight.mcap").stat().st_size > 10_000
