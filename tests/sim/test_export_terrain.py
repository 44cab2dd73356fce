"""The export's altitude modes (issue 25, sim.export `alt_mode`, `skysweep export --alt`):
terrain-relative waypoints (frame 10) with the TERRAIN_ parameters, AMSL waypoints placed by the
camera's band, home-relative as before; read back and flown from the file; the bad inputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from planner.geometry.terrain import Terrain
from sim.export import build_mission, export_plan, param_path
from sim.export_waypoints import ALT_TOLERANCE_M
from sim.flight.mission.items import local_items
from sim.flight.mission.params import exported_params
from sim.log.mission_files import read_mission_file, read_param_file
from sim.log.plan_io import trajectory_from_dict
from tests.sim.test_export import ORIGIN, make_plan_doc

REPO = Path(__file__).resolve().parents[2]


def bump() -> Terrain:
    """A 30 m Gaussian hill (sigma 80 m) at (150, 40) on a 2 m grid, z above the datum."""
    xs = np.arange(-300.0, 700.0, 2.0)
    ys = np.arange(-300.0, 400.0, 2.0)
    gx, gy = np.meshgrid(xs, ys)
    z = 30.0 * np.exp(-((gx - 150.0) ** 2 + (gy - 40.0) ** 2) / (2 * 80.0**2))
    return Terrain(-300.0, -300.0, 2.0, 2.0, z)


def lifted_doc(terrain: Terrain, wave_m: float = 0.0) -> dict:
    """make_plan_doc's track with its profile 20 m above `terrain`, plus a wave of `wave_m`
    (150 m long) in that height (sampled every 2 m)."""
    doc = make_plan_doc()
    traj = trajectory_from_dict(doc)
    s = np.arange(0.0, traj.length_m, 2.0)
    smp = traj.sample_at(s)
    z = terrain.height_m(smp.x_m, smp.y_m) + 20.0 + wave_m * np.sin(2 * np.pi * s / 150.0)
    doc["altitude_profile"] = {"s_m": s.tolist(), "z_m": z.tolist()}
    return doc


def worst_leg_error_m(doc: dict, s_wp: np.ndarray, v_wp: np.ndarray, value) -> float:
    """Largest distance between the straight legs through (s_wp, v_wp) and the plan's `value`
    (z or height above the terrain) sampled every 0.5 m."""
    traj = trajectory_from_dict(doc)
    s = np.arange(0.0, s_wp[-1], 0.5)
    smp = traj.sample_at(s)
    return float(np.max(np.abs(np.interp(s, s_wp, v_wp) - value(smp))))


def test_terrain_waypoints_are_heights_above_the_ground_with_the_terrain_params(tmp_path):
    t = bump()
    doc = lifted_doc(t, wave_m=4.0)
    nav = exported_params(17.0, 10.0, 0.58, terrain=True)
    path = tmp_path / "t.plan"
    m = export_plan(doc, "plan", path, ORIGIN, terrain=t, nav_params=nav, alt_mode="terrain",
                    coverage_band_m=2.0, trigger_distance_m=10.0)  # fmt: skip
    wp = m.waypoints
    nav_items = [it for it in m.items if it.is_nav]
    assert {it.frame for it in nav_items} == {10}
    agl = np.array([it.params[6] for it in nav_items])
    np.testing.assert_allclose(agl, wp.z_m - t.height_m(wp.x_m, wp.y_m), atol=1e-9)
    # 20 +- 4 m above the ground (the waypoints inside a long turn stand 2 m inside it)
    assert agl.min() > 15.0 and agl.max() < 25.0
    # the knots follow the height above the ground: ArduPlane's straight legs in it stay
    # within a quarter of the 2 m band of the plan
    err = worst_leg_error_m(doc, wp.s_m, agl, lambda p: p.z_m - t.height_m(p.x_m, p.y_m))
    assert 0.1 < err <= 0.5 + 1e-6
    # at a constant 20 m above the hill no knot is needed where home-relative ones are
    flat = lifted_doc(t)
    n_t = len(build_mission(flat, ORIGIN, terrain=t, alt_mode="terrain").waypoints.s_m)
    home = export_plan(flat, "plan", tmp_path / "h.plan", ORIGIN, terrain=t, nav_params=nav)
    assert n_t + 10 < len(home.waypoints.s_m)
    # the .param carries what terrain following needs; the home mission's does not
    values = read_param_file(param_path(path))
    assert {k: values[k] for k in values if k.startswith("TERRAIN_")} == {
        "TERRAIN_ENABLE": 1.0,
        "TERRAIN_SPACING": 30.0,
        "TERRAIN_LOOKAHD": 2000.0,
        "TERRAIN_FOLLOW": 0.0,
    }
    assert values["TECS_SPDWEIGHT"] == 0.0  # height first over terrain
    assert not any(k.startswith("TERRAIN_") for k in read_param_file(tmp_path / "h.param"))
    # QGC's terrain frame, and the file reads back as heights above the terrain
    qgc = json.loads(path.read_text())["mission"]
    assert qgc["globalPlanAltitudeMode"] == 4
    assert {it["AltitudeMode"] for it in qgc["items"] if it["command"] == 16} == {4}
    back = read_mission_file(path)
    local = [it for it in local_items(back.items, back.home[2], ORIGIN) if it.is_nav]
    assert all(it.terrain_alt for it in local)
    np.testing.assert_allclose([it.z_m for it in local], agl, atol=1e-6)
    np.testing.assert_allclose([it.x_m for it in local], wp.x_m, atol=0.01)
    # the summary says what the vehicle needs
    text = " ".join(m.notes)
    assert "TERRAIN_SPACING 30 m" in text and "SD card" in text
    assert f"{len(nav_items)} waypoints above the terrain" in text


def test_amsl_waypoints_are_placed_by_the_band(tmp_path):
    t = bump()
    doc = lifted_doc(t)
    counts = {}
    for band in (2.0, 8.0):
        m = build_mission(doc, ORIGIN, terrain=t, alt_mode="amsl", coverage_band_m=band)
        nav = [it for it in m.items if it.is_nav]
        assert {it.frame for it in nav} == {0}
        alt = np.array([it.params[6] for it in nav])
        np.testing.assert_allclose(alt, ORIGIN[2] + m.waypoints.z_m, atol=1e-9)
        err = worst_leg_error_m(doc, m.waypoints.s_m, m.waypoints.z_m, lambda p: p.z_m)
        assert err <= band / 4.0 + 1e-6
        assert m.alt_tol_m == band / 4.0
        counts[band] = len(nav)
    assert counts[8.0] < counts[2.0]  # a wider band needs fewer waypoints
    # home-relative as before: the fixed tolerance, frame 3
    m = build_mission(doc, ORIGIN, terrain=t)
    assert {it.frame for it in m.items if it.is_nav} == {3} and m.alt_tol_m == ALT_TOLERANCE_M


def test_terrain_waypoints_need_a_terrain():
    with pytest.raises(ValueError, match="terrain-relative waypoints need the scenario's terrain"):
        build_mission(make_plan_doc(), ORIGIN, alt_mode="terrain")
    with pytest.raises(ValueError, match="altitude mode must be one of"):
        build_mission(make_plan_doc(), ORIGIN, alt_mode="agl")  # type: ignore[arg-type]


def skysweep(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sim.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
    )


def one_error_line(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1, proc.stderr
    return proc.stderr


def test_bad_inputs_of_terrain_missions_are_one_line_exit_2(tmp_path):
    demo, hill = "scenarios/demo.yaml", "scenarios/terrain/hill25-calm.yaml"
    assert skysweep("plan", demo, "-o", str(tmp_path / "d")).returncode == 0
    # --alt terrain over a scenario without terrain
    out = tmp_path / "d.plan"
    args = ["--format", "plan", "-o", str(out), "--alt", "terrain"]
    err = one_error_line(
        skysweep("export", str(tmp_path / "d" / "plan.json"), "--scenario", demo, *args)
    )
    assert err == (
        f"skysweep: error: --alt terrain: {demo} has no terrain; terrain-relative waypoints "
        "are heights above a terrain (use --alt home or --alt amsl)\n"
    )
    assert not out.exists() and not param_path(out).exists()
    # a terrain mission flown over a scenario without terrain
    assert skysweep("plan", hill, "-o", str(tmp_path / "h")).returncode == 0
    mission = tmp_path / "h.plan"
    proc = skysweep("export", str(tmp_path / "h" / "plan.json"), "--scenario", hill,
                    "--format", "plan", "-o", str(mission))  # fmt: skip
    assert proc.returncode == 0 and "above the terrain" in proc.stdout, proc.stderr
    fly_out = tmp_path / "f"
    err = one_error_line(skysweep("fly", demo, "--mission", str(mission), "-o", str(fly_out)))
    assert err == (
        f"skysweep: error: {mission}: item 1 is terrain-relative (MAV_FRAME_GLOBAL_TERRAIN_ALT) "
        f"and {demo} has no terrain to fly it over\n"
    )
    # a terrain frame the reader does not take: QGC's terrain AltitudeMode on a frame-3 item
    doc = json.loads(mission.read_text())
    doc["mission"]["items"][0]["frame"] = 3
    mission.write_text(json.dumps(doc))
    err = one_error_line(skysweep("fly", hill, "--mission", str(mission), "-o", str(fly_out)))
    assert "item 1 (mission.items[0]): AltitudeMode 4 and frame 3 disagree" in err
    assert not (fly_out / "flight.mcap").exists()
