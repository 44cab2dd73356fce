"""planner.methods.cells: non-convex fields, holes (keep-out zones, barns), the baselines."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from planner.methods.cells import (
    fixed_order_plan,
    hull_mission,
    plan_cells_detailed,
    region_of,
    wasted_length_m,
)
from planner.mission import Airframe, Hole, Mission, PlannerOptions
from planner.plan import plan

AF = Airframe(40.0, math.radians(30), math.radians(30))
L_FIELD = ((0.0, 0.0), (500.0, 0.0), (500.0, 200.0), (200.0, 200.0), (200.0, 500.0), (0.0, 500.0))


def _mission(field=L_FIELD, holes=(), **opts) -> Mission:
    o = PlannerOptions(runs=1, time_limit_s=1.0, **opts)
    return Mission(
        field_xy=field, airframe=AF, swath_m=30.0, coverage_alt_m=20.0, holes=holes, options=o
    )


def _cover_points(p, step=2.0):
    smp = p.trajectory.sample(step)
    kinds = np.array([p.trajectory.primitives[i].kind for i in smp.primitive])
    return smp, kinds == "cover"


def test_l_shape_goes_to_cells_and_covers_only_the_field():
    m = _mission(run_in_m=15.0)
    p = plan(m)  # the dispatch in plan(): non-convex -> plan_cells
    assert p.solver.name != "fixed_order" and p.directions
    field = Polygon(L_FIELD)
    smp, cover = _cover_points(p)
    inside = shapely.contains_xy(field.buffer(1e-6), smp.x_m[cover], smp.y_m[cover])
    assert inside.all()
    assert p.covered_fraction == pytest.approx(1.0)
    # the passes' total length is the field's area over the spacing, within a pass per cell
    total = sum(s.length_m for s in p.segments)
    assert abs(total - field.area / 30.0) < 3 * 500.0


def test_gain_over_hull_and_fixed_order():
    m = _mission(run_in_m=15.0)
    res = plan_cells_detailed(m, refine_budget=1)
    cells = res.plan
    hull = plan(hull_mission(m))
    fixed = fixed_order_plan(res)
    # the hull's passes waste length over the L's missing quarter; the cells' waste nothing
    assert wasted_length_m(cells, m) < 1e-6
    # the hull adds the triangle (300 x 300 / 2 m^2) between the arms: about 1500 m of passes
    assert wasted_length_m(hull, m) > 0.8 * (300 * 300 / 2) / 30.0
    assert cells.length_m < hull.length_m
    assert cells.cost_m <= fixed.cost_m + 1e-6
    assert len(fixed.segments) == len(cells.segments)


def test_keep_out_zone_is_never_entered():
    pond = Hole(
        ((200.0, 150.0), (300.0, 170.0), (280.0, 260.0), (190.0, 240.0)), keep_out=True, name="pond"
    )
    square = ((0.0, 0.0), (500.0, 0.0), (500.0, 420.0), (0.0, 420.0))
    m = _mission(field=square, holes=(pond,), run_in_m=15.0, clearance_h_m=5.0)
    p = plan(m)
    smp = p.trajectory.sample(0.5)
    d = Polygon(pond.polygon_xy).distance(shapely.points(smp.x_m, smp.y_m))
    assert float(np.min(d)) >= 5.0 - 0.05
    # cells go around the zone's rectangle; nothing is flown over it
    region = region_of(m, p.yaw_rad)
    assert not region.contains(Polygon(pond.polygon_xy).centroid)


def test_barn_is_cut_out_and_flown_over_above_its_top():
    barn = Hole(
        ((220.0, 180.0), (280.0, 180.0), (280.0, 230.0), (220.0, 230.0)), height_m=18.0, name="barn"
    )
    square = ((0.0, 0.0), (500.0, 0.0), (500.0, 420.0), (0.0, 420.0))
    m = _mission(field=square, holes=(barn,), run_in_m=15.0)
    p = plan(m)
    smp = p.trajectory.sample(0.5)
    near = Polygon(barn.polygon_xy).buffer(5.0)
    over = shapely.contains_xy(near, smp.x_m, smp.y_m)
    assert np.all(smp.z_m[over] >= 18.0 + 5.0 - 1e-6)  # top + vertical clearance
    # no covering pass over the barn's footprint
    smp2, cover = _cover_points(p, 1.0)
    assert not np.any(
        shapely.contains_xy(Polygon(barn.polygon_xy), smp2.x_m[cover], smp2.y_m[cover])
    )


def test_low_barn_is_flown_over_like_open_ground():
    barn = Hole(((220.0, 180.0), (280.0, 180.0), (280.0, 230.0), (220.0, 230.0)), height_m=5.0)
    square = ((0.0, 0.0), (500.0, 0.0), (500.0, 420.0), (0.0, 420.0))
    m = _mission(field=square, holes=(barn,))
    region = region_of(m)
    assert region.area == pytest.approx(500.0 * 420.0)  # not cut out: 5 + 5 m < 20 m


def test_a_planning_wind_is_planned_in_that_wind():
    # until issue 25 the cellular planner refused a planning wind (its turns were still-air
    # Dubins paths); now plan() plans it with air-relative trochoids (tests/planner/methods/
    # test_cells_wind.py), timed in that wind, the cost a time V t larger than still air's
    windy = plan(_mission(wind_enu_mps=(5.0, 0.0)))
    still = plan(_mission(wind_enu_mps=(0.0, 0.0)))
    assert windy.wind_enu_mps == (5.0, 0.0) and still.wind_enu_mps == (0.0, 0.0)
    assert windy.covered_fraction > 0.9 and still.covered_fraction > 0.9
    assert windy.time_s > still.length_m / AF.cruise_airspeed_mps
    assert windy.cost_m == pytest.approx(AF.cruise_airspeed_mps * windy.time_s, rel=1e-9)


def _curvature_steps_1pm(p) -> float:
    """The largest jump of curvature between consecutive primitives of a plan."""
    prims = p.trajectory.primitives
    ends = np.array([q.curvature_1pm + q.sharpness_1pm2 * q.length_m for q in prims[:-1]])
    starts = np.array([q.curvature_1pm for q in prims[1:]])
    return float(np.max(np.abs(starts - ends)))


@pytest.mark.parametrize("holes", [(), "pond"])
def test_continuous_turns_on_cells_fields(holes):
    """Continuous-curvature turns by the cellular planner (`planner.turns: auto` on a
    non-convex field, a keep-out zone too): no curvature step anywhere, every ramp within the
    roll-rate sharpness, each maneuver no shorter than the Dubins path between its ends, and
    the keep-out zone never entered."""
    from planner.curves import dubins
    from planner.tour.still_air import turn_sharpness

    field, hl = L_FIELD, ()
    if holes == "pond":
        field = ((0.0, 0.0), (500.0, 0.0), (500.0, 420.0), (0.0, 420.0))
        hl = (
            Hole(
                ((200.0, 150.0), (300.0, 170.0), (280.0, 260.0), (190.0, 240.0)),
                keep_out=True,
                name="pond",
            ),
        )
    p = plan(_mission(field=field, holes=hl, clearance_h_m=5.0, turns="auto"))
    dub = plan(_mission(field=field, holes=hl, clearance_h_m=5.0, turns="dubins"))
    assert (p.mission.options.turns, dub.mission.options.turns) == ("continuous", "dubins")
    assert _curvature_steps_1pm(p) < 1e-9
    assert _curvature_steps_1pm(dub) > 0.02  # the Dubins plan steps to 1/40 1/m
    sigma = turn_sharpness(p.mission)
    ramps = [q.sharpness_1pm2 for q in p.trajectory.primitives if q.sharpness_1pm2 != 0.0]
    assert ramps and max(abs(v) for v in ramps) <= sigma * (1 + 1e-9)
    prims = p.trajectory.primitives
    for mv in range(len(p.segments)):
        ps = [q for q in prims if q.kind == "maneuver" and q.index == mv]
        if not ps:
            continue
        a, b = ps[0], ps[-1]
        bx, by, byaw = (float(v) for v in b.end_pose())
        d = dubins.shortest_path(a.x0_m, a.y0_m, a.yaw0_rad, bx, by, byaw, 40.0).length_m
        assert sum(q.length_m for q in ps) >= d - 1e-6
    if hl:
        smp = p.trajectory.sample(0.5)
        dist = Polygon(hl[0].polygon_xy).distance(shapely.points(smp.x_m, smp.y_m))
        assert float(np.min(dist)) >= 5.0 - 0.05


def test_a_continuous_turn_that_enters_a_keep_out_takes_another_word():
    """`keepout.avoiding_maneuver` with continuous-curvature turns: a zone on the shortest
    CC path's arc sends the turn round by another word, which stays out and is longer."""
    from planner.curves import ccturns
    from planner.geometry.obstacles import Obstacle, ObstacleField
    from planner.methods.keepout import avoiding_maneuver, enters, path_primitives

    sigma = ccturns.sharpness_1pm2(17.0, math.radians(45.0))
    a, b = (0.0, 0.0, 0.0), (0.0, 120.0, math.pi)  # a U-turn to the left: LSL is shortest
    word, prims = path_primitives(a, b, 40.0, 0.0, False, False, None, 0, sigma)
    assert word == "LSL"
    x, y, _ = (float(v) for v in prims[len(prims) // 2].pose_at(0.0))
    zone = ((x - 5, y - 5), (x + 5, y - 5), (x + 5, y + 5), (x - 5, y + 5))
    ko = ObstacleField((Obstacle(zone, 1.0, "pond"),), 2.0, 0.0)
    assert enters(ko, prims)
    alt_word, alt_len = avoiding_maneuver(ko, a, b, 40.0, 0.0, False, False, 0, sigma)
    assert alt_word != "LSL"
    _, alt = path_primitives(a, b, 40.0, 0.0, False, False, alt_word, 0, sigma)
    assert not enters(ko, alt)
    assert alt_len == pytest.approx(sum(q.length_m for q in alt))
    assert alt_len > sum(q.length_m for q in prims)
    assert any(q.sharpness_1pm2 != 0.0 for q in alt)  # still a continuous-curvature path


def test_a_method_called_with_turns_auto_says_resolve_it_first():
    """`turns: auto` is resolved by `planner.plan.plan`; a method called with it directly would
    plan Dubins turns where plan() plans continuous ones, so it is refused with what to do."""
    from planner.plan import resolve_turns

    m = _mission(turns="auto")
    with pytest.raises(ValueError, match="resolve_turns"):
        plan_cells_detailed(m, refine_budget=0)
    assert resolve_turns(m).options.turns == "continuous"
    assert plan_cells_detailed(resolve_turns(m), refine_budget=0).plan.mission.options.turns == (
        "continuous"
    )
