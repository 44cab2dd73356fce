"""The terrain an ArduPlane knows and its terrain-relative target (sim.flight.mission.terrain,
the executor's terrain frame) against hand-computed cases: a grid and a point, a slope and a
lookahead, a target above the terrain under the aircraft."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.geometry.terrain import Terrain
from sim.flight.mission.ap_l1 import ApL1, L1Gains
from sim.flight.mission.executor import NAV_WAYPOINT, LocalItem, MissionExecutor
from sim.flight.mission.items import local_items, mission_path
from sim.flight.mission.params import ArduPlaneParams
from sim.flight.mission.terrain import (
    grid_anchor_xy,
    lookahead_adjustment_m,
    vehicle_terrain,
)
from sim.log.mavlink_io import MissionItem

ORIGIN_ON_DEGREES = (50.0, 14.0, 300.0)  # AP_Terrain's grid starts here: nodes at k x spacing


def fine(fn, half_m: float = 600.0, step_m: float = 1.0) -> Terrain:
    """The scenario's terrain: fn(x, y) on a fine grid around the origin."""
    xs = np.arange(-half_m, half_m + step_m, step_m)
    gx, gy = np.meshgrid(xs, xs)
    return Terrain(-half_m, -half_m, step_m, step_m, fn(gx, gy))


def test_the_grid_starts_on_integer_degrees():
    assert grid_anchor_xy(ORIGIN_ON_DEGREES) == pytest.approx((0.0, 0.0), abs=1e-6)
    ax, ay = grid_anchor_xy((50.0771, 14.4178, 300.0))
    # 0.0771 deg of latitude south, 0.4178 deg of longitude west at cos(50.0386 deg), as
    # ArduPilot measures them (111318.845 m a degree): 8582.68 m and 29844.6 m
    assert ay == pytest.approx(-0.0771 * 111318.845, abs=0.01)
    assert ax == pytest.approx(-0.4178 * 111318.845 * math.cos(math.radians(50.03855)), abs=0.01)


def test_a_point_between_nodes_is_the_bilinear_of_the_four_nodes():
    # z = x^2 / 100 + 0.5 y, sampled every 10 m from (0, 0): at (5, 2.5) the nodes (0, 0),
    # (10, 0), (0, 10), (10, 10) hold 0, 1, 5, 6, so the vehicle knows
    # 0.75 * 0.5 * (0 + 1) + 0.25 * 0.5 * (5 + 6) = 0.375 + 1.375 = 1.75 where the ground is
    # 0.25 + 1.25 = 1.5
    t = fine(lambda x, y: x * x / 100.0 + 0.5 * y)
    g = vehicle_terrain(t, 10.0, ORIGIN_ON_DEGREES)
    assert float(t.height_m(5.0, 2.5)) == pytest.approx(1.5, abs=1e-9)
    assert float(g.height_m(5.0, 2.5)) == pytest.approx(1.75, abs=1e-9)
    # on a node the grid is the terrain
    assert float(g.height_m(30.0, -20.0)) == pytest.approx(9.0 - 10.0, abs=1e-9)
    # a spacing the grid does not hold is refused
    with pytest.raises(ValueError, match="TERRAIN_SPACING"):
        vehicle_terrain(t, 0.0, ORIGIN_ON_DEGREES)


def test_lookahead_on_a_slope_steeper_than_half_the_climb_rate():
    # the ground rises 0.3 m per metre to the east; climbing 0.25 per metre the aircraft falls
    # behind by 0.05 m per metre: 10 steps of 10 m ahead it needs 5 m more
    g = vehicle_terrain(fine(lambda x, y: 0.3 * x), 10.0, ORIGIN_ON_DEGREES)
    assert g.lookahead_m(0.0, 0.0, 0.0, 100.0, 0.25) == pytest.approx(5.0, abs=1e-9)
    # AP_Terrain steps while distance > 0: 95 m is still 10 steps
    assert g.lookahead_m(0.0, 0.0, 0.0, 95.0, 0.25) == pytest.approx(5.0, abs=1e-9)
    # ... and any distance at all is one step: 0.5 m ahead it looks 10 m on
    assert g.lookahead_m(0.0, 0.0, 0.0, 0.5, 0.25) == pytest.approx(0.5, abs=1e-9)
    # going west the ground falls away; climbing faster than the slope needs nothing
    assert g.lookahead_m(0.0, 0.0, math.pi, 100.0, 0.25) == 0.0
    assert g.lookahead_m(0.0, 0.0, 0.0, 100.0, 0.35) == 0.0
    # Plane: half of TECS_CLMB_MAX 8.5 m/s at 17 m/s ground speed is 0.25; the next waypoint
    # 60 m ahead limits the look to 6 steps (3 m); a descending glide slope of -1 m takes 1 m
    args = (g, 0.0, 0.0, 0.0)
    assert lookahead_adjustment_m(*args, 60.0, 2000.0, 8.5, 17.0) == pytest.approx(3.0)
    assert lookahead_adjustment_m(*args, 600.0, 40.0, 8.5, 17.0) == pytest.approx(2.0)
    assert lookahead_adjustment_m(*args, 60.0, 2000.0, 8.5, 17.0, -1.0) == pytest.approx(2.0)
    assert lookahead_adjustment_m(*args, 60.0, 0.0, 8.5, 17.0) == 0.0  # TERRAIN_LOOKAHD 0
    assert lookahead_adjustment_m(*args, 60.0, 2000.0, 8.5, 0.5) == 0.0  # not moving


def terrain_wp(seq, x, y, agl) -> LocalItem:
    return LocalItem(seq, NAV_WAYPOINT, (0.0, 0.0, 0.0, 0.0), x, y, agl, terrain_alt=True)


def test_a_terrain_target_is_the_height_above_the_terrain_under_the_aircraft():
    # ground 0.1 m per metre to the east (gentler than half the climb rate: no lookahead)
    g = vehicle_terrain(fine(lambda x, y: 0.1 * x + 10.0, 1000.0), 10.0, ORIGIN_ON_DEGREES)
    params = ArduPlaneParams(tecs_clmb_max_mps=8.5)
    items = [terrain_wp(1, 400.0, 0.0, 20.0), terrain_wp(2, 800.0, 0.0, 20.0)]
    ex = MissionExecutor(items, params, ApL1(L1Gains(params.navl1_period_s)), g)
    ex.start(0.0, 0.0, 0.0, 30.0)  # 20 m above the ground at x = 0
    tgt = ex.update(0.1, 0.0, 0.0, 0.0, 30.0, 17.0, 0.0, 0.0)
    assert tgt.alt_m == pytest.approx(30.0, abs=1e-6)  # 10 + 0 + 20
    assert tgt.gamma_rad == pytest.approx(math.atan(0.1), abs=1e-9)  # the terrain's slope
    tgt = ex.update(0.1, 10.0, 170.0, 0.0, 47.0, 17.0, 0.0, 0.0)
    assert tgt.alt_m == pytest.approx(10.0 + 17.0 + 20.0, abs=1e-6)
    assert ex.lookahead_m == 0.0
    # a leg from 20 m to 30 m above the terrain slides linearly: at 3/4 of the way 27.5 m
    items = [terrain_wp(1, 400.0, 0.0, 20.0), terrain_wp(2, 800.0, 0.0, 30.0)]
    ex = MissionExecutor(items, params, ApL1(L1Gains(params.navl1_period_s)), g)
    ex.start(0.0, 380.0, 0.0, 10.0 + 38.0 + 20.0)
    ex.update(0.1, 0.0, 380.0, 0.0, 68.0, 17.0, 0.0, 0.0)
    ex.update(0.1, 0.1, 401.0, 0.0, 70.1, 17.0, 0.0, 0.0)  # past the first: leg 2
    tgt = ex.update(0.1, 0.2, 700.0, 0.0, 100.0, 17.0, 0.0, 0.0)
    assert tgt.alt_m == pytest.approx(10.0 + 70.0 + 27.5, abs=1e-6)


def test_terrain_items_need_a_terrain_and_come_back_from_the_file():
    params = ArduPlaneParams()
    with pytest.raises(ValueError, match="terrain-relative items and no terrain"):
        MissionExecutor([terrain_wp(1, 100.0, 0.0, 20.0)], params, ApL1(L1Gains(20.0)))
    # frame 10 reads back as a height above the terrain, frame 3 above home
    lat, lon = 50.0009, 14.0
    items = local_items(
        [
            MissionItem(16, 10, (0, 0, 0, 0, lat, lon, 25.0)),  # type: ignore[arg-type]
            MissionItem(16, 3, (0, 0, 0, 0, lat, lon, 25.0)),  # type: ignore[arg-type]
        ],
        310.0,
        ORIGIN_ON_DEGREES,
    )
    assert items[0].terrain_alt and items[0].z_m == 25.0
    assert items[0].y_m == pytest.approx(100.1, abs=0.5)  # 0.0009 deg of latitude
    assert not items[1].terrain_alt and items[1].z_m == pytest.approx(35.0)
    # the mission's path stands on the terrain it is given
    g = vehicle_terrain(fine(lambda x, y: 0.1 * y), 10.0, ORIGIN_ON_DEGREES)
    path = mission_path(items[:1], params, g)
    assert path.alt_z_m[0] == pytest.approx(25.0 + 0.1 * items[0].y_m, abs=1e-6)
    with pytest.raises(ValueError, match="no terrain"):
        mission_path(items[:1], params)
