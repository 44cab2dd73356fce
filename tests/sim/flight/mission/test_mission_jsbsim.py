"""A small mission flown closed-loop in JSBSim under the mission-mode autopilot
(sim.flight.mission.autopilot through sim.mission_mode.fly_mission)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.flight.mission.executor import DO_SET_CAM_TRIGG_DIST, NAV_WAYPOINT, LocalItem
from sim.flight.mission.params import exported_params
from sim.mission_mode import fly_mission
from sim.scenario import load_scenario

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def square_mission() -> tuple[LocalItem, ...]:
    """A 300 m square at 60 m, the camera on along the first side."""
    pts = [(0, 0), (300, 0), (300, 300), (0, 300), (0, 0)]
    items, seq = [], 1
    for i, (x, y) in enumerate(pts):
        items.append(LocalItem(seq, NAV_WAYPOINT, (0.0, 0.0, 0.0, 0.0), x, y, 60.0))
        seq += 1
        if i in (0, 1):
            d = 20.0 if i == 0 else 0.0
            items.append(LocalItem(seq, DO_SET_CAM_TRIGG_DIST, (d, 0.0, 1.0, 0.0)))
            seq += 1
    return tuple(items)


def test_square_mission_flies_its_legs_and_fires_where_told():
    scn = load_scenario("scenarios/demo.yaml")
    nav = exported_params(17.0, 10.0, 0.576)
    items = square_mission()
    flight, ap = fly_mission(scn, items, nav, progress=False)
    log = flight.log
    assert flight.status == "completed", flight.reason
    done = [e["detail"].split(" ")[1] for e in ap.events if e["kind"] == "nav_complete"]
    assert done == ["1", "3", "5", "6", "7"]  # every NAV item, in order
    # on the straight middle of each side the aircraft is within 2 m of the leg
    mid = (log.x_m > 80) & (log.x_m < 220) & (log.y_m < 20)
    assert mid.sum() > 50
    assert np.max(np.abs(log.y_m[mid])) < 2.0
    assert np.max(np.abs(log.z_m[mid] - 60.0)) < 2.0
    # photos: one at the start (trigger now), every ~20 m to x = 300 - turn distance, one at
    # the stop command (trigger now), none after it
    ph = np.asarray(ap.photos)
    assert 14 <= len(ph) <= 17
    assert np.all(np.abs(ph[:, 2]) < 5.0)
    gaps = np.diff(ph[1:-1, 1])
    assert np.all((gaps > 19.0) & (gaps < 22.0))
    # the 90 deg corners are cut by about the turn distance, never by more than L1 = 24 m
    corner = np.hypot(log.x_m - 300.0, log.y_m - 0.0).min()
    assert 2.0 < corner < 0.75 * 6.0 * 17.0 / math.pi + 1.0
    assert math.degrees(np.max(np.abs(log.roll_rad))) < 48.0


def test_a_terrain_frame_mission_holds_its_height_over_a_hill():
    # 20 m above the terrain across the 25 m hill of the terrain set (its crest at x = 300),
    # flown with the parameters of a survey over terrain (TECS_SPDWEIGHT 0, TERRAIN_SPACING 30)
    scn = load_scenario("scenarios/terrain/hill25-calm.yaml")
    nav = exported_params(17.0, 10.0, 0.576, terrain=True)
    items = tuple(
        LocalItem(k + 1, NAV_WAYPOINT, (0.0, 0.0, 0.0, 0.0), x, 250.0, 20.0, terrain_alt=True)
        for k, x in enumerate((-100.0, 150.0, 450.0, 700.0))
    )
    flight, ap = fly_mission(scn, items, nav, progress=False)
    log = flight.log
    assert flight.status == "completed", flight.reason
    over = (log.x_m > 50.0) & (log.x_m < 600.0)
    assert over.sum() > 300
    rise = float(np.ptp(np.asarray(log.z_m)[over]))
    assert rise > 20.0  # it climbed over the hill ...
    agl = np.asarray(log.alt_agl_m)[over]
    assert np.max(np.abs(agl - 20.0)) < 1.5  # ... 20 m above it, within the camera's band
    assert ap.executor.lookahead_m == 0.0  # the hill is gentler than half the climb rate
