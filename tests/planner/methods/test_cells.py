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
from planner.result import PlanningError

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


def test_a_planning_wind_is_refused_with_what_to_do_instead():
    # the cellular planner's turns are still-air Dubins paths: in a 5 m/s wind they would turn
    # faster than V / R through the air, which the independent check refuses
    with pytest.raises(PlanningError, match=r"planning wind of 5 m/s: set planner.wind: none"):
        plan(_mission(wind_enu_mps=(5.0, 0.0)))
    assert plan(_mission(wind_enu_mps=(0.0, 0.0))).covered_fraction > 0.9
