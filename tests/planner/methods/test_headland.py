"""Headland turns (planner.methods.headland): thesis table 5.2 field, obstacles on 2 or 4 sides."""

import math

import numpy as np
import pytest
import shapely

from planner.geometry.obstacles import ObstacleField
from planner.methods.headland import headland_segments, uncovered_area_m2
from planner.methods.headland_plan import headland_candidates
from planner.mission import Airframe, CameraSpec, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.tour.costs import obstacle_field
from sim.evaluate import CoverageSettings, Trigger, evaluate_plan, pass_stations

AF = Airframe(turn_radius_m=40.0, max_climb_rad=math.radians(30), max_dive_rad=math.radians(30))
FIELD = ((0.0, 0.0), (475.0, 0.0), (475.0, 500.0), (0.0, 500.0))
AREA = 475.0 * 500.0
# the demo camera: 30 m spacing at 20 m with 10 % side overlap
CAMERA = CameraSpec(fov_x_rad=math.radians(79.6111), fov_y_rad=2 * math.atan(0.75 * 0.8333))


def wall(x0, x1, y0, y1, h, name):
    return Obstacle(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), h, name)


def walls(h, sides):
    out = [wall(0, 475, -45, -5, h, "south"), wall(0, 475, 505, 545, h, "north")]
    if sides == 4:
        out += [wall(-45, -5, -45, 545, h, "west"), wall(480, 520, -45, 545, h, "east")]
    return tuple(out)


def mission(h, sides, mode="auto"):
    opts = PlannerOptions(direction=math.pi / 2, headlands=mode)
    return Mission(FIELD, AF, 30.0, 20.0, obstacles=walls(h, sides), options=opts)


def violations(traj, obstacles, ch=5.0, cv=5.0, step=0.5):
    """Samples inside an obstacle's clearance volume, by shapely alone."""
    s = traj.sample(step)
    pts = shapely.points(s.x_m, s.y_m)
    bad = np.zeros(len(s.x_m), dtype=bool)
    for ob in obstacles:
        near = shapely.dwithin(shapely.Polygon(ob.polygon_xy), pts, ch)
        bad |= near & (s.z_m < ob.height_m + cv - 1e-6)
    return bad


@pytest.fixture(scope="module")
def enclosed_400():
    return plan(mission(400.0, 4))


def test_enclosed_by_400m_turns_inside_and_covers(enclosed_400):
    p = enclosed_400
    assert [(s.edge, s.choice) for s in p.headlands.sides] == [(0, "inside"), (2, "inside")]
    # no turn climbs: every sample at coverage altitude, every segment fully covered
    assert float(np.max(p.trajectory.alt_z_m)) == pytest.approx(20.0)
    assert p.covered_fraction == pytest.approx(1.0)
    assert not violations(p.trajectory, p.mission.obstacles).any()
    of = ObstacleField(p.mission.obstacles, 5.0, 5.0)
    assert not of.clearance_violations(p.trajectory.sample(0.5).xyz()).any()
    # only the four corner squares (R + margin)^2 are outside every swath
    assert p.headlands.uncovered_area_m2 == pytest.approx(4 * 45.0**2, rel=1e-6)
    # The corner squares cost 4 (R + margin - 12.5 m)^2 (the camera sees 12.5 m ahead), 1.8 % of
    # the field; the rest depends on where the photos fall against the pass ends: measured
    # 97.6-97.9 % over ten trigger phases, 97.72 % on average.
    covs = [
        evaluate_plan(
            p.trajectory, 17.0, FIELD, CAMERA, trig, CoverageSettings(20.0, obstacles=walls(400, 4))
        ).coverage
        for trig in Trigger(interval_s=0.5).phases(10)
    ]
    assert min(covs) >= 0.975 and float(np.mean(covs)) >= 0.976
    cap = 1.0 - 4 * (45.0 - 12.5) ** 2 / (475.0 * 500.0)  # 98.22 %
    assert max(covs) <= cap
    # A camera fired on the passes, with a photo at both ends of each, takes the plan to the
    # corners' cap at every trigger phase: 98.22 % (the raster adds 2e-5).
    st = pass_stations(p.trajectory, Trigger(interval_s=0.5), 17.0, 20.0)
    cov = evaluate_plan(
        p.trajectory,
        17.0,
        FIELD,
        CAMERA,
        Trigger(stations=st),
        CoverageSettings(20.0, obstacles=walls(400, 4)),
    ).coverage
    assert 0.98 <= cov <= cap + 1e-4 and cov > max(covs)


def test_enclosed_cost_is_the_cheapest_option_and_beats_the_thesis(enclosed_400):
    h = enclosed_400.headlands
    costs = {o.inside_edges: o.cost_m for o in h.options}
    assert (0, 2) in costs
    assert enclosed_400.cost_m == pytest.approx(min(costs.values()))
    # the options not planned were screened: their lower bounds exceed the plan's cost
    bounds = {c[0]: c[4] for c in headland_candidates(mission(400.0, 4), enclosed_400.yaw_rad)}
    assert set(bounds) == {(), (0,), (2,), (0, 2)}
    assert all(bounds[o] > enclosed_400.cost_m for o in set(bounds) - set(costs))
    # the thesis's assignment (all outside) loses most of the field to the climbs
    thesis = plan(mission(400.0, 4, "never"))
    assert thesis.headlands.sides[0].choice == "outside"
    assert thesis.covered_fraction < 0.05
    assert bounds[()] <= thesis.cost_m + 1e-6
    assert costs.get((), thesis.cost_m) == pytest.approx(thesis.cost_m)


def test_low_obstacles_still_turn_outside():
    # 22 m obstacles: a 7 m lift over them costs less than the headland passes
    p = plan(mission(22.0, 2))
    assert [s.choice for s in p.headlands.sides] == ["outside", "outside"]
    costs = {o.inside_edges: o.cost_m for o in p.headlands.options}
    # turning inside is dearer: planned and costlier, or screened out by its lower bound
    bound = {c[0]: c[4] for c in headland_candidates(mission(22.0, 2), p.yaw_rad)}
    assert costs[()] < costs.get((0, 2), bound[(0, 2)])
    never = plan(mission(22.0, 2, "never"))
    assert p.length_m == pytest.approx(never.length_m)
    # always: turns inside even so, and is dearer
    always = plan(mission(22.0, 2, "always"))
    assert [s.choice for s in always.headlands.sides] == ["inside", "inside"]
    assert always.cost_m > p.cost_m
    assert not violations(always.trajectory, always.mission.obstacles).any()


def test_with_pull_up_arcs_and_the_camera_band_the_choice_still_goes_both_ways():
    # The X8's limits (60 m pull-up arcs, 2.25 deg cruise pitch) and the camera's (2 m band,
    # 15 deg tilt), enclosed on four sides: over 16 m obstacles (a 3 m lift) lifting loses
    # little and is chosen; over 20 m (7 m) the arcs lose more than the headlands cost.
    import dataclasses

    def x8_like(h):
        m = mission(h, 4)
        af = dataclasses.replace(
            m.airframe, pull_up_radius_m=60.0, cruise_pitch_rad=math.radians(2.25)
        )
        o = dataclasses.replace(
            m.options, penalty_k=6.0, coverage_band_m=2.0, coverage_max_tilt_rad=math.radians(15)
        )
        return dataclasses.replace(m, airframe=af, options=o)

    low = plan(x8_like(16.0))
    assert [s.choice for s in low.headlands.sides] == ["outside", "outside"]
    assert low.covered_fraction > 0.95
    high = plan(x8_like(20.0))
    assert [s.choice for s in high.headlands.sides] == ["inside", "inside"]
    costs = {o.inside_edges: o.cost_m for o in high.headlands.options}
    assert costs[(0, 2)] < costs[()]


def test_obstacles_below_coverage_altitude_are_not_blocked_sides():
    # 10 m obstacles + 5 m clearance stay under the 20 m coverage altitude
    p = plan(mission(10.0, 4))
    assert p.headlands.sides == ()
    bare = plan(Mission(FIELD, AF, 30.0, 20.0, options=PlannerOptions(direction=math.pi / 2)))
    assert bare.headlands is None
    assert p.length_m == pytest.approx(bare.length_m)


def test_headland_geometry_enclosed_and_open_ends():
    m4 = mission(400.0, 4)
    seg = headland_segments(m4, math.pi / 2, (0, 2), obstacle_field(m4))
    interior = seg.headland_edge == -1
    assert int(interior.sum()) == 16
    # interior passes stop R + margin = 45 m short of the south and north edges
    ys = np.concatenate([seg.p1_xy[interior, 1], seg.p2_xy[interior, 1]])
    assert sorted(set(np.round(ys, 6))) == [45.0, 455.0]
    # two headland passes per side, 15 and 45 m in (contiguous swaths: the second one lies over
    # the interior passes' ends), stopping 45 m short of west and east
    south = seg.headland_edge == 0
    assert sorted(np.round(seg.p1_xy[south, 1], 6)) == [15.0, 45.0]
    xs = np.concatenate([seg.p1_xy[south, 0], seg.p2_xy[south, 0]])
    assert sorted(set(np.round(xs, 6))) == [45.0, 430.0]
    # with west and east open, the headland passes run edge to edge (their turns go outside)
    m2 = mission(400.0, 2)
    seg2 = headland_segments(m2, math.pi / 2, (0, 2), obstacle_field(m2))
    south2 = seg2.headland_edge == 0
    xs2 = np.concatenate([seg2.p1_xy[south2, 0], seg2.p2_xy[south2, 0]])
    assert sorted(set(np.round(xs2, 6))) == [0.0, 475.0]
    assert uncovered_area_m2(np.array(FIELD), seg2.p1_xy, seg2.p2_xy, 30.0) == pytest.approx(
        0.0, abs=1e-6
    )


def test_bad_mode_is_a_value_error():
    with pytest.raises(ValueError, match="headlands"):
        plan(mission(400.0, 4, "sometimes"))


def test_wind_safe_mission_scales_every_limit_for_the_fastest_ground_speed():
    # At ground speed V + W the air distance is V / (V + W) of the ground distance: the ground
    # turn and pull-up radii grow by ((V + W) / V)^2 and the ground slopes shrink by V / (V + W).
    import dataclasses

    from planner.methods.headland import wind_safe_mission

    m = mission(400.0, 4)
    af = dataclasses.replace(m.airframe, pull_up_radius_m=60.0)
    m = dataclasses.replace(
        m, airframe=af, options=dataclasses.replace(m.options, wind_enu_mps=(3.0, 4.0))
    )
    safe = wind_safe_mission(m)
    k = (17.0 + 5.0) / 17.0
    assert safe.options.wind_enu_mps == (0.0, 0.0)
    assert safe.airframe.turn_radius_m == pytest.approx(40.0 * k * k)
    assert safe.airframe.pull_up_radius_m == pytest.approx(60.0 * k * k)
    assert math.tan(safe.airframe.max_climb_rad) == pytest.approx(math.tan(af.max_climb_rad) / k)
    assert math.tan(safe.airframe.max_dive_rad) == pytest.approx(math.tan(af.max_dive_rad) / k)


def test_headlands_in_a_wind_turn_inside_on_wind_safe_circles():
    # A 5 m/s wind across the passes, the field enclosed by 400 m walls. The wind plans lift their
    # turns over obstacles they cannot clear; headland turns must stay inside, as ground
    # circles of R ((V + W) / V)^2, and the independent check (air-relative) must pass.
    import dataclasses

    from planner.methods.headland import wind_safe_radius_m
    from sim.evaluate.plan_check import check_plan

    m = mission(400.0, 4)
    m = dataclasses.replace(m, options=dataclasses.replace(m.options, wind_enu_mps=(5.0, 0.0)))
    r_w = wind_safe_radius_m(m)
    assert r_w == pytest.approx(40.0 * (22.0 / 17.0) ** 2)
    p = plan(m)
    assert [s.choice for s in p.headlands.sides] == ["inside", "inside"]
    assert p.mission.options.wind_enu_mps == (5.0, 0.0) and p.wind_enu_mps == (5.0, 0.0)
    arcs = [q for q in p.trajectory.primitives if abs(q.curvature_1pm) > 1e-12]
    assert min(1.0 / abs(q.curvature_1pm) for q in arcs) >= r_w - 1e-6
    assert float(np.max(p.trajectory.alt_z_m)) == pytest.approx(20.0)  # nothing lifted
    assert not violations(p.trajectory, p.mission.obstacles).any()
    chk = check_plan(p)
    assert chk.ok, chk.problems
    # its time is the wind's: longer than the still-air length at the airspeed would give
    assert math.isfinite(p.time_s) and p.time_s > p.length_m / 17.0 * 0.99
    assert p.covered_fraction == pytest.approx(1.0)
