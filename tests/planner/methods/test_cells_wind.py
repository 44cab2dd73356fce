"""The cellular planner in a planning wind (issue 25): trochoidal maneuvers planned air-relative,
the climb limits and the camera's tilt on the AIR-relative flight-path angle, keep-outs refused.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely

from planner.geometry.segments import make_segments_monotone
from planner.geometry.terrain import Terrain
from planner.methods.cells import cell_problem, plan_cells_detailed
from planner.methods.cells_maneuvers import cells_costs
from planner.methods.keepout import path_primitives, sample_xy
from planner.mission import Airframe, Hole, Mission, PlannerOptions
from planner.result import PlanningError
from planner.tour.nodes import Nodes, nodes_of_segment_sets
from planner.tour.terrain_costs import pass_terrain
from planner.tour.wind import coverage_slopes_along
from sim.evaluate.plan_check import check_plan

AF = Airframe(40.0, math.radians(30), math.radians(30))  # V = 17 m/s
# an L of 300 m arms: two cells, a handful of passes
L_FIELD = ((0.0, 0.0), (300.0, 0.0), (300.0, 120.0), (120.0, 120.0), (120.0, 300.0), (0.0, 300.0))
TILT = math.radians(15.0)
PITCH = math.radians(2.25)


def _mission(wind=(0.0, 0.0), field=L_FIELD, holes=(), terrain=None, af=AF, **opts) -> Mission:
    o = PlannerOptions(runs=1, time_limit_s=1.0, run_in_m=15.0, wind_enu_mps=wind, **opts)
    return Mission(field, af, 30.0, 20.0, holes=holes, options=o, terrain=terrain)


def _maneuver_spans(p):
    """(start pose, end pose, primitives) of each maneuver between two passes."""
    prims = p.trajectory.primitives
    out, cur = [], []
    for i, q in enumerate(prims):
        if q.kind == "maneuver":
            cur.append(q)
        elif cur:
            if i - len(cur) - 1 >= 0:
                out.append(cur)
            cur = []
    return out


def test_a_cells_plan_in_a_wind_passes_the_independent_check_with_trochoids():
    m = _mission(wind=(6.0, 0.0))
    p = plan_cells_detailed(m, refine_budget=0).plan
    assert p.wind_enu_mps == (6.0, 0.0) and math.isfinite(p.time_s)
    res = check_plan(p)  # air-relative turn rate within V / R, climbs, continuity
    assert res.ok, res.problems
    assert p.covered_fraction == pytest.approx(1.0)
    # the maneuvers are trochoids: the ground track of each is not the still-air Dubins path
    # between its ends (in a 6 m/s wind the turns drift by tens of metres)
    spans = _maneuver_spans(p)
    assert len(spans) >= 3
    r = AF.turn_radius_m
    for mp in spans:
        a, b = mp[0], mp[-1]
        bx, by, byaw = b.pose_at(np.array([b.length_m]))
        dub = path_primitives(
            (a.x0_m, a.y0_m, a.yaw0_rad),
            (float(bx[0]), float(by[0]), float(byaw[0])),
            r,
            0.0,
            False,
            False,
            None,
            0,
        )[1]
        far = shapely.LineString(np.column_stack(sample_xy(mp, 1.0))).hausdorff_distance(
            shapely.LineString(np.column_stack(sample_xy(dub, 1.0)))
        )
        assert far > 3.0
    # the cost is the tour's time as air distance V t (nothing lost)
    assert p.cost_m == pytest.approx(AF.cruise_airspeed_mps * p.time_s, rel=1e-9)


def test_a_vanishing_wind_gives_the_still_air_costs_and_plan():
    """The wind's costs (air distance V t of trochoids) tend to the still-air lengths: over the
    same cells, every arc within 1e-4 m at 1e-7 m/s, and the plan's cost and length too (the
    L's symmetric passes tie, so the order may differ)."""
    still_m, tiny_m = _mission(), _mission(wind=(1e-7, 0.0))
    res = plan_cells_detailed(still_m, refine_budget=0)
    segs = [
        make_segments_monotone(np.asarray(c.polygon_xy), y, still_m.swath_m)
        for c, y in zip(res.cells, res.cell_yaw_rad, strict=True)
    ]
    nodes, seg_len = nodes_of_segment_sets(segs, 15.0)
    a = cells_costs(cell_problem(still_m), nodes, seg_len).cost
    b = cells_costs(cell_problem(tiny_m), nodes, seg_len).cost
    assert a.shape == b.shape and float(np.max(np.abs(a - b))) < 1e-4
    tiny = plan_cells_detailed(tiny_m, refine_budget=0).plan
    assert tiny.cost_m == pytest.approx(res.plan.cost_m, abs=1e-3)
    assert tiny.length_m == pytest.approx(res.plan.length_m, abs=1e-3)


def test_keep_out_zones_in_a_wind_are_a_clear_planning_error():
    zone = Hole(
        ((40.0, 40.0), (70.0, 40.0), (70.0, 70.0), (40.0, 70.0)), keep_out=True, name="pond"
    )
    with pytest.raises(PlanningError, match=r"^keep-out zones \(pond\) are planned in still air"):
        plan_cells_detailed(_mission(wind=(5.0, 0.0), holes=(zone,)))
    with pytest.raises(PlanningError, match=r"^wind 20 m/s is at or above the airspeed 17 m/s"):
        plan_cells_detailed(_mission(wind=(20.0, 0.0)))


def test_the_tilt_limit_slope_is_scaled_by_horizontal_airspeed_over_ground_speed():
    af = dataclasses.replace(AF, cruise_pitch_rad=PITCH)
    m = _mission(wind=(5.0, 0.0), af=af, coverage_max_tilt_rad=TILT)
    up, down = coverage_slopes_along(m, np.array([0.0, math.pi, math.pi / 2]))
    g_up, g_dn = TILT - PITCH, TILT + PITCH
    va_up, va_dn = 17.0 * math.cos(g_up), 17.0 * math.cos(g_dn)
    # east: downwind, Vg = Va_h + 5; west: upwind, Va_h - 5; north: across, sqrt(Va_h^2 - 25)
    for got, g, va in ((up, g_up, va_up), (down, g_dn, va_dn)):
        want = [va / (va + 5.0), va / (va - 5.0), va / math.sqrt(va * va - 25.0)]
        np.testing.assert_allclose(got, math.tan(g) * np.array(want), rtol=1e-12)
    assert up[0] < math.tan(g_up) < up[1]  # downwind climbs steeper through the air


def test_upwind_the_camera_keeps_a_slope_it_loses_downwind():
    """Ground rising east at 14 deg under two east-west passes. In still air the eastward climb
    pitches the camera 14 + 2.25 deg (beyond its 15 deg tilt limit) and is lost. In a 5 m/s
    wind from the east the eastward climb is flown upwind, where the limit slope is
    tan(12.75 deg) 16.58 / 11.58 (18.0 deg): covered; the westward descent, downwind, may be
    at most tan(17.25 deg) 16.23 / 21.23 (13.3 deg): lost instead. A wind from the west
    loses the eastward climb, as still air does."""
    x = np.arange(-300.0, 710.0, 10.0)
    y = np.arange(-300.0, 410.0, 10.0)
    z = (math.tan(math.radians(14.0)) * x)[None, :].repeat(len(y), axis=0)
    terrain = Terrain(-300.0, -300.0, 10.0, 10.0, z)
    af = dataclasses.replace(AF, cruise_pitch_rad=PITCH, pull_up_radius_m=60.0)
    field = ((0.0, 0.0), (400.0, 0.0), (400.0, 60.0), (0.0, 60.0))
    opts = dict(direction=0.0, coverage_band_m=2.0, min_coverage=0.0, coverage_max_tilt_rad=TILT)
    for wind, lost_east in (((0.0, 0.0), True), ((-5.0, 0.0), False), ((5.0, 0.0), True)):
        m = _mission(wind=wind, field=field, terrain=terrain, af=af, **opts)
        p = plan_cells_detailed(m, refine_budget=0).plan
        east = [sg.end_xyz[0] > sg.start_xyz[0] for sg in p.segments]
        assert len(east) == 2 and any(east) and not all(east)
        for sg, e in zip(p.segments, east, strict=True):
            lost = e == lost_east
            assert sg.covered_length_m == pytest.approx(0.0 if lost else sg.length_m, abs=15.0)
        assert check_plan(p).ok


def _nodes(entry: list, exit_: list) -> Nodes:
    e, x = np.asarray(entry, dtype=float), np.asarray(exit_, dtype=float)
    yaw = np.arctan2(*(x - e).T[::-1])
    return Nodes(e, yaw, x, yaw.copy(), 0.0, e, x)


def test_a_passes_climb_limit_is_relative_to_the_air():
    """A 20 m cliff at x = 300 m under a pass flown east and one flown west, in a 5 m/s wind
    toward the east: the profile climbs (or dives) at 30 deg through the air, so over the
    ground at tan(30 deg) V / Vg: 18 / that is out of the band, longer downwind (Vg 22 m/s)
    than upwind (12 m/s); still air's 31.2 m between them."""
    xs = np.arange(-300.0, 910.0, 10.0)
    z = np.repeat(np.where(xs >= 310.0, 20.0, 0.0)[None, :], 106, axis=0)
    terrain = Terrain(-300.0, -300.0, 10.0, 10.0, z)
    field = ((0.0, 0.0), (600.0, 0.0), (600.0, 100.0), (0.0, 100.0))
    nodes = _nodes([[0.0, 50.0], [500.0, 50.0]], [[500.0, 50.0], [0.0, 50.0]])
    opts = dict(direction=0.0, coverage_band_m=2.0, penalty_k=1.0)
    pt = pass_terrain(_mission(wind=(5.0, 0.0), field=field, terrain=terrain, **opts), nodes)
    t30 = math.tan(math.radians(30.0))
    np.testing.assert_allclose(
        pt.lost_m, [18.0 / (t30 * 17 / 22), 18.0 / (t30 * 17 / 12)], atol=1.5
    )
    # costs in air metres: the lost length k V / Vg, the climb's 3D excess over the air distance
    climb = (20.0 / t30) * (1.0 / math.cos(math.radians(30.0)) - 1)
    np.testing.assert_allclose(
        pt.cost_m - pt.lost_m * np.array([17 / 22, 17 / 12]), climb, atol=0.3
    )


def test_a_tall_barn_in_a_wind_is_lifted_over_relative_to_the_air():
    """A 30 m barn (blocking: 30 + 5 m clearance above the 20 m coverage altitude) in a 5 m/s
    wind: the cells go around it, the maneuvers that cross it are lifted, and the whole
    profile passes the independent check, whose climbs are air-relative in a wind."""
    square = ((0.0, 0.0), (300.0, 0.0), (300.0, 240.0), (0.0, 240.0))
    barn = Hole(((120.0, 90.0), (180.0, 90.0), (180.0, 150.0), (120.0, 150.0)), height_m=30.0)
    m = _mission(wind=(0.0, 5.0), field=square, holes=(barn,))
    p = plan_cells_detailed(m, refine_budget=0).plan
    res = check_plan(p)
    assert res.ok, res.problems
    assert any(mn.lifted for mn in p.maneuvers)
    assert max(mn.max_alt_m for mn in p.maneuvers) >= 30.0 + 5.0 - 1e-6


def test_home_legs_in_a_wind_leave_and_reach_the_home():
    m = _mission(wind=(4.0, 3.0), home_xy=(-80.0, -60.0))
    p = plan_cells_detailed(m, refine_budget=0).plan
    assert check_plan(p).ok
    first, last = p.trajectory.primitives[0], p.trajectory.primitives[-1]
    assert (first.x0_m, first.y0_m) == pytest.approx((-80.0, -60.0), abs=1e-9)
    x, y, _ = last.pose_at(np.array([last.length_m]))
    assert (float(x[0]), float(y[0])) == pytest.approx((-80.0, -60.0), abs=0.05)
    # the home legs are priced (and flown) in the wind: the tour's time is its cost
    assert p.cost_m == pytest.approx(AF.cruise_airspeed_mps * p.time_s, rel=1e-9)
