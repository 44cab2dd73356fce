"""Wind-aware planning (planner.tour.wind through planner.plan): fallback, feasibility, times."""

import dataclasses
import itertools
import math

import numpy as np
import pytest
import shapely

from planner.curves import trochoid as tr
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.result import PlanningError
from planner.tour import wind as wind_plan
from sim.errors import ScenarioError
from sim.log.plan_io import plan_to_dict
from sim.scenario import parse_scenario

AF = Airframe(turn_radius_m=40.0, max_climb_rad=math.radians(30), max_dive_rad=math.radians(30))
FIELD = ((0.0, 0.0), (200.0, 0.0), (200.0, 120.0), (0.0, 120.0))


def wall(x0, x1, y0, y1, h, name):
    return Obstacle(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), h, name)


TREES = (wall(-35, -5, -60, 180, 20.0, "west"), wall(205, 235, -60, 180, 20.0, "east"))


def mission(wind=(0.0, 0.0), obstacles=(), **opts):
    o = {"direction": 0.0, "wind_enu_mps": wind, **opts}
    return Mission(FIELD, AF, 30.0, 20.0, obstacles=obstacles, options=PlannerOptions(**o))


def test_zero_wind_is_the_still_air_plan_exactly(monkeypatch):
    still = plan(Mission(FIELD, AF, 30.0, 20.0, obstacles=TREES, options=PlannerOptions()))

    def boom(*a, **k):
        raise AssertionError("wind code ran with zero wind")

    for name in ("cost_matrix", "lifted_costs", "maneuver_primitives", "tour_profile"):
        monkeypatch.setattr(wind_plan, name, boom)
    zero = plan(
        Mission(
            FIELD,
            AF,
            30.0,
            20.0,
            obstacles=TREES,
            options=PlannerOptions(wind_enu_mps=(0.0, -0.0)),
        )
    )
    assert zero.trajectory.primitives == still.trajectory.primitives
    np.testing.assert_array_equal(zero.trajectory.alt_s_m, still.trajectory.alt_s_m)
    np.testing.assert_array_equal(zero.trajectory.alt_z_m, still.trajectory.alt_z_m)
    assert zero.cost_m == still.cost_m and zero.length_m == still.length_m
    assert zero.segments == still.segments and zero.maneuvers == still.maneuvers
    # the still-air time is the 3D length over the airspeed
    assert still.time_s == pytest.approx(still.length_m / AF.cruise_airspeed_mps, rel=1e-9)


@pytest.mark.parametrize("wind", [(0.0, -6.0), (6.0, 0.0), (-4.0, 4.0)])
def test_wind_plan_is_chained_timed_and_turns_are_air_relative(wind):
    p = plan(mission(wind, run_in_m=10.0))
    traj = p.trajectory
    prims = traj.primitives
    for a, b in itertools.pairwise(prims):
        x, y, _ = a.end_pose()
        assert math.hypot(x - b.x0_m, y - b.y0_m) < 1e-3
    x, y, _ = prims[-1].end_pose()
    assert math.hypot(x - prims[0].x0_m, y - prims[0].y0_m) < 1e-3  # closed tour
    v = AF.cruise_airspeed_mps
    # time: covering segments at their ground speeds plus the maneuvers' times
    seg_t = sum(
        s.length_m / float(tr.ground_speed(p.yaw_rad + (math.pi if s.reversed else 0.0), v, wind))
        for s in p.segments
    )
    assert p.time_s == pytest.approx(seg_t + sum(m.time_s for m in p.maneuvers), rel=1e-3)
    assert p.cost_m == pytest.approx(v * p.time_s, rel=1e-9)  # nothing lost without obstacles
    # along the ground track the turn the air sees is at most V / R: kappa_g V_g^2 / cos(crab)
    # is the air-relative centripetal acceleration, at most V^2 / R (exact on the trochoid, see
    # test_trochoid; the 1 m arcs fitted to it average kappa over their chord: 2 % allowed)
    smp = traj.sample(0.5)
    vg = tr.ground_speed(smp.yaw_rad, v, wind)
    psi = tr.crab_heading(smp.yaw_rad, v, wind)
    a_air = np.abs(smp.curvature_1pm) * vg**2 / np.cos(psi - smp.yaw_rad)
    assert np.max(a_air) <= v * v / AF.turn_radius_m * 1.02
    assert np.max(a_air) >= v * v / AF.turn_radius_m * 0.98  # and the turns use it
    # and the wind plan is faster to fly than the still-air plan flown in this wind
    still = plan(mission((0.0, 0.0), run_in_m=10.0))
    assert p.time_s < _time_in_wind(still.trajectory, v, wind)


def _time_in_wind(traj, v, wind):
    _, t = wind_plan.time_along(traj, v, wind)
    return float(t[-1])


def test_wind_plan_clears_obstacles_within_air_relative_climb():
    wind = (-7.0, 2.0)
    m = mission(wind, obstacles=TREES)
    p = plan(m)
    s = p.trajectory.sample(0.5)
    pts = shapely.points(s.x_m, s.y_m)
    for ob in TREES:
        near = shapely.dwithin(shapely.Polygon(ob.polygon_xy), pts, 5.0)
        assert np.all(s.z_m[near] >= ob.height_m + 5.0 - 1e-6)
    assert any(mn.lifted for mn in p.maneuvers)
    # the air-relative climb angle: ground slope * V_ground / V within the limits
    v = AF.cruise_airspeed_mps
    ks, kz = p.trajectory.alt_s_m, p.trajectory.alt_z_m
    slope = np.diff(kz) / np.diff(ks)
    mid = 0.5 * (ks[:-1] + ks[1:])
    yaw = p.trajectory.sample_at(mid).yaw_rad
    air_slope = slope * tr.ground_speed(yaw, v, wind) / v
    # (1e-4: sigma is integrated by the trapezoid rule over 0.5 m samples)
    assert np.max(air_slope) <= math.tan(AF.max_climb_rad) + 1e-4
    assert np.min(air_slope) >= -math.tan(AF.max_dive_rad) - 1e-4
    # over the ground, upwind climbs are steeper than the air-relative limit, downwind shallower
    assert np.max(np.abs(slope)) > math.tan(AF.max_climb_rad) * 1.1


@pytest.mark.parametrize("wind", [(0.0, -4.0), (-7.0, 2.0), (5.0, 5.0)])
def test_wind_climbs_are_within_the_limit_at_every_point_not_only_on_average(wind):
    # The profile is solved over the air distance sigma; between two samples a turn's ground
    # speed varies, so with the trapezoid sigma a ramp at the limit came out 30.02 deg
    # air-relative at its fastest point (the fault scenario turbulence_moderate failed the
    # independent plan check). sigma is now counted at each interval's highest ground speed.
    from sim.evaluate.plan_check import check_plan

    p = plan(mission(wind, obstacles=TREES, penalty_k=1.0))
    chk = check_plan(p)
    assert chk.ok, chk.problems
    s = p.trajectory.sample(0.25)
    slope = np.diff(s.z_m) / np.maximum(np.diff(s.s_m), 1e-12)
    yaw = np.angle(np.exp(1j * s.yaw_rad[:-1]) + np.exp(1j * s.yaw_rad[1:]))  # mid course
    air = np.arctan(slope * tr.ground_speed(yaw, AF.cruise_airspeed_mps, wind) / 17.0)
    assert float(np.max(air)) <= AF.max_climb_rad + 1e-6
    assert float(np.min(air)) >= -AF.max_dive_rad - 1e-6


def test_direction_choice_compares_times():
    # A long thin field along x; with a strong wind along x the passes along the wind are slow
    # upwind, yet the direction with the lower total time must be kept and reported.
    m = mission((8.0, 0.0), direction="edges")
    p = plan(m)
    assert len(p.directions) >= 2
    best = min(p.directions, key=lambda d: d.cost_m)
    assert p.yaw_rad == pytest.approx(best.yaw_rad)
    for d in p.directions:
        assert d.cost_m == pytest.approx(AF.cruise_airspeed_mps * d.time_s, rel=1e-9)


def test_bad_wind_raises_one_line_value_error():
    with pytest.raises(ValueError, match="at or above the airspeed") as e:
        plan(mission((0.0, 17.0)))
    assert isinstance(e.value, PlanningError) and "\n" not in str(e.value)
    steep = dataclasses.replace(AF, bank_max_rad=math.radians(30.0))
    m = Mission(FIELD, steep, 30.0, 20.0, options=PlannerOptions(wind_enu_mps=(3.0, 0.0)))
    with pytest.raises(ValueError, match=r"needs 36\.38 deg of bank, above the limit 30 deg") as e:
        plan(m)
    assert "\n" not in str(e.value)


BASE = """
aircraft: {turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area: {polygon: [[0, 0], [200, 0], [200, 120], [0, 120]]}
coverage_altitude_m: 20
camera: {swath_m: 30}
wind: {speed_mps: 5, from_deg: 0}
"""


def test_scenario_planner_wind_key():
    s = parse_scenario(BASE)
    assert s.mission.options.wind_enu_mps == pytest.approx((0.0, -5.0), abs=1e-12)
    s = parse_scenario(BASE + "planner: {wind: scenario}\n")
    assert s.mission.options.wind_enu_mps == pytest.approx((0.0, -5.0), abs=1e-12)
    s = parse_scenario(BASE + "planner: {wind: none}\n")
    assert s.mission.options.wind_enu_mps == (0.0, 0.0)
    s = parse_scenario(BASE + "planner: {wind: {speed_mps: 4, from_deg: 270}}\n")
    assert s.mission.options.wind_enu_mps == pytest.approx((4.0, 0.0), abs=1e-12)
    for bad, msg in (
        ("planner: {wind: {speed_mps: 17}}\n", "at or above the cruise airspeed"),
        ("planner: {wind: sideways}\n", "must be one of scenario, none"),
        ("planner: {wind: {speed: 3}}\n", "unknown key"),
    ):
        with pytest.raises(ScenarioError, match=msg) as e:
            parse_scenario(BASE + bad)
        assert "\n" not in str(e.value)


def test_plan_json_reports_time():
    p = plan(mission((0.0, -5.0)))
    d = plan_to_dict(p)
    assert d["time_s"] == pytest.approx(p.time_s, abs=1e-3)
    assert d["wind_enu_mps"] == [0.0, -5.0]
    assert all(m["time_s"] > 0 for m in d["maneuvers"])


def test_still_air_time_is_the_3d_length_over_the_airspeed():
    import math

    from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
    from planner.plan import plan

    wall = Obstacle(((-35.0, -50.0), (-5.0, -50.0), (-5.0, 200.0), (-35.0, 200.0)), 20.0, "w")
    m = Mission(
        ((0.0, 0.0), (300.0, 0.0), (300.0, 140.0), (0.0, 140.0)),
        Airframe(40.0, math.radians(30), math.radians(30), cruise_airspeed_mps=17.0),
        30.0,
        20.0,
        obstacles=(wall,),
        options=PlannerOptions(direction=0.0, headlands="never"),
    )
    p = plan(m)
    assert any(mn.lifted for mn in p.maneuvers)
    assert p.time_s == pytest.approx(p.length_m / 17.0, rel=1e-9)
    assert sum(mn.time_s for mn in p.maneuvers) == pytest.approx(
        sum(mn.length_3d_m for mn in p.maneuvers) / 17.0, rel=1e-6
    )
