"""The reference method (planner.methods.reference; thesis 2.5 and 5.5, after Xu et al. 2014)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon

from planner.methods.reference import (
    SHARP_WORD,
    LoopRoom,
    facing_edges,
    plan_reference,
    reduced_field_xy,
    shrink_edges,
)
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.result import PlanningError
from sim.scenario import parse_scenario

R = 40.0


def _obstacles(a: float, b: float, sides: str = "nswe", gap: float = 5.0, h: float = 20.0):
    d = 40.0
    rects = {
        "s": ((0, -gap - d), (a, -gap - d), (a, -gap), (0, -gap)),
        "n": ((0, b + gap), (a, b + gap), (a, b + gap + d), (0, b + gap + d)),
        "w": ((-gap - d, 0), (-gap, 0), (-gap, b), (-gap - d, b)),
        "e": ((a + gap, 0), (a + gap + d, 0), (a + gap + d, b), (a + gap, b)),
    }
    return tuple(Obstacle(rects[k], h, k) for k in sides)


def _mission(a: float, method: str, sides: str = "", r: float = R, **opts) -> Mission:
    b = 250000.0 / a
    return Mission(
        field_xy=((0, 0), (a, 0), (a, b), (0, b)),
        airframe=Airframe(r, math.radians(30), math.radians(30)),
        swath_m=30.0,
        coverage_alt_m=20.0,
        obstacles=_obstacles(a, b, sides) if sides else (),
        options=PlannerOptions(method=method, **opts),
    )


# ---------------------------------------------------------------------------- reduced field


@settings(max_examples=25, deadline=None)
@given(a=st.floats(200, 500), r=st.floats(20, 60))
def test_reduced_field_keeps_the_turning_radius_from_every_obstacle_side(a, r):
    m = _mission(a, "reference", "nswe", r=r)
    red = Polygon(reduced_field_xy(m))
    field = Polygon(m.field_xy)
    assert red.within(field.buffer(1e-9))
    for ob in m.obstacles:
        # the obstacles are 5 m from the field: the reduced field is r + 5 m from each
        assert Polygon(ob.polygon_xy).distance(red) == pytest.approx(r + 5.0, abs=1e-6)
    b = 250000.0 / a
    assert red.area == pytest.approx((a - 2 * r) * (b - 2 * r), rel=1e-9)


def test_only_the_sides_with_an_obstacle_in_front_are_reduced():
    m = _mission(500, "reference", "ns")
    xy = reduced_field_xy(m)
    assert xy[:, 0].min() == pytest.approx(0.0) and xy[:, 0].max() == pytest.approx(500.0)
    assert xy[:, 1].min() == pytest.approx(R) and xy[:, 1].max() == pytest.approx(500.0 - R)
    # an obstacle beyond reach (the radius plus the clearance) does not reduce its side
    far = _mission(500, "reference")
    far = Mission(
        far.field_xy, far.airframe, 30.0, 20.0, _obstacles(500, 500, "e", gap=R + 6.0), far.options
    )
    assert np.allclose(np.sort(reduced_field_xy(far)[:, 0]), [0, 0, 500, 500])


def test_low_obstacles_and_no_obstacles_leave_the_field():
    m = _mission(400, "reference")
    assert Polygon(reduced_field_xy(m)).equals(Polygon(m.field_xy))
    low = Mission(m.field_xy, m.airframe, 30.0, 20.0, _obstacles(400, 625, h=10.0), m.options)
    assert Polygon(reduced_field_xy(low)).area == pytest.approx(400 * 625)


def test_facing_edges_ignores_an_obstacle_diagonally_beyond_a_corner():
    sq = np.array([[0, 0], [100, 0], [100, 100], [0, 100]], float)
    corner = [np.array([[105, 105], [140, 105], [140, 140], [105, 140]], float)]
    assert not facing_edges(sq, corner, 45.0).any()
    east = [np.array([[105, 0], [140, 0], [140, 100], [105, 100]], float)]
    assert facing_edges(sq, east, 45.0).tolist() == [False, True, False, False]


def test_shrink_edges_of_a_triangle_and_to_nothing():
    tri = np.array([[0, 0], [100, 0], [0, 100]], float)
    out = shrink_edges(tri, np.array([True, False, False]), 10.0)
    assert Polygon(out).area == pytest.approx(0.5 * 90 * 90)
    assert len(shrink_edges(tri, np.array([True, True, True]), 60.0)) < 3


def test_a_field_reduced_to_nothing_cannot_be_planned():
    m = _mission(500, "reference", "nswe")
    small = Mission(
        ((0, 0), (70, 0), (70, 70), (0, 70)), m.airframe, 30.0, 20.0, _obstacles(70, 70)
    )
    small = Mission(small.field_xy, m.airframe, 30.0, 20.0, small.obstacles, m.options)
    with pytest.raises(PlanningError, match="reduced by the turning radius 40 m"):
        plan(small)


# ------------------------------------------------------------------------------- the order


@pytest.mark.parametrize("method", ["reference", "reference_loops"])
@pytest.mark.parametrize("sides", ["", "nswe"])
def test_order_is_back_and_forth_over_neighbours(method, sides):
    p = plan(_mission(333, method, sides))
    idx = [s.index for s in p.segments]
    n = len(idx)
    assert idx == list(range(n)) or idx == list(range(n - 1, -1, -1))
    rev = [s.reversed for s in p.segments]
    assert all(rev[i] != rev[i + 1] for i in range(n - 1))
    assert p.solver.name == "boustrophedon" and p.solver.chosen == "back_and_forth"
    # neighbours are joined end to the near end: each connection is about one spacing long
    # for sharp corners (the last one closes the tour)
    if method == "reference":
        lens = [mn.length_m for mn in p.maneuvers[:-1]]
        assert np.allclose(lens, p.spacing_m)
        assert {mn.word for mn in p.maneuvers} == {SHARP_WORD}


def test_segments_cover_the_reduced_field_at_the_swath():
    p = plan(_mission(500, "reference", "nswe"))
    # reduced field 420 m x 420 m -> ceil(420 / 30) = 14 passes, 15 m inside its edges
    assert len(p.segments) == 14
    ys = sorted(s.start_xyz[1] for s in p.segments)
    assert ys[0] == pytest.approx(R + 15.0) and ys[-1] == pytest.approx(500 - R - 15.0)
    assert all(s.length_m == pytest.approx(420.0) for s in p.segments)
    assert p.covered_fraction == 1.0
    assert np.allclose(p.trajectory.alt_z_m, 20.0)


# ------------------------------------------------------------------------- the trajectories


def _joints(traj):
    """Position gaps and heading jumps (rad) between consecutive primitives (closing too)."""
    prims = traj.primitives
    gaps, jumps = [], []
    for p, q in zip(prims, prims[1:] + prims[:1], strict=True):
        x, y, yaw = p.end_pose()
        gaps.append(math.hypot(q.x0_m - x, q.y0_m - y))
        jumps.append(abs((q.yaw0_rad - yaw + math.pi) % (2 * math.pi) - math.pi))
    return np.array(gaps), np.array(jumps)


@pytest.mark.parametrize("a", [500, 260, 130])
@pytest.mark.parametrize("sides", ["", "nswe"])
def test_loop_variant_curvature_never_exceeds_one_over_radius(a, sides):
    p = plan(_mission(a, "reference_loops", sides))
    smp = p.trajectory.sample(0.5)
    assert np.max(np.abs(smp.curvature_1pm)) <= 1.0 / R + 1e-12
    assert np.max(np.abs(smp.curvature_1pm)) == pytest.approx(1.0 / R)
    gaps, jumps = _joints(p.trajectory)
    assert gaps.max() < 1e-6 and jumps.max() < 1e-6  # flyable: no corner anywhere


def test_loops_stay_within_one_radius_of_the_reduced_field():
    for a in (500, 260):
        m = _mission(a, "reference_loops", "nswe")
        smp = plan(m).trajectory.sample(0.5)
        assert LoopRoom.around(reduced_field_xy(m), R).contains(smp.x_m, smp.y_m, tol_m=1e-6)
        # so it never comes nearer to an obstacle than the 5 m gap between them and the field
        path = LineString(np.column_stack([smp.x_m, smp.y_m]))
        clear = min(Polygon(ob.polygon_xy).distance(path) for ob in m.obstacles)
        assert clear == pytest.approx(5.0, abs=1e-3)


def test_sharp_variant_has_zero_radius_corners():
    p = plan(_mission(500, "reference"))
    smp = p.trajectory.sample(1.0)
    assert np.all(smp.curvature_1pm == 0.0)
    gaps, jumps = _joints(p.trajectory)
    assert gaps.max() < 1e-9
    # 17 passes: two right-angle corners per turn, and the closing leg's two corners
    assert np.sum(np.isclose(jumps, math.pi / 2)) >= 2 * 16
    # the zig-zag is the shortest tour there is: passes + spacings + the closing leg
    seg = sum(s.length_m for s in p.segments)
    assert p.length_m == pytest.approx(seg + 16 * p.spacing_m + math.hypot(500, 470), rel=1e-9)


def test_plans_are_deterministic_and_keep_the_original_mission():
    m = _mission(400, "reference_loops", "nswe")
    p1, p2 = plan(m), plan(m)
    assert p1.mission == m
    assert p1.length_m == p2.length_m and p1.trajectory.primitives == p2.trajectory.primitives


def test_home_gives_an_open_tour_from_and_to_home():
    for method in ("reference", "reference_loops"):
        p = plan(_mission(400, method, home_xy=(-100.0, -100.0)))
        assert not p.trajectory.closed
        first = p.trajectory.primitives[0]
        assert (first.x0_m, first.y0_m) == pytest.approx((-100.0, -100.0))
        xe, ye, _ = p.trajectory.primitives[-1].end_pose()
        assert (xe, ye) == pytest.approx((-100.0, -100.0), abs=1e-6)
        assert p.maneuvers[0].from_segment == -1 and p.maneuvers[-1].to_segment == -1


def test_plan_reference_refuses_the_thesis_method():
    with pytest.raises(ValueError, match="method must be one of reference, reference_loops"):
        plan_reference(_mission(400, "thesis"))


def test_unknown_method_is_a_planning_error():
    with pytest.raises(PlanningError, match="method must be one of"):
        plan(_mission(400, "zigzag"))


# ------------------------------------------------------------------------- the scenario key

_SCN = """
aircraft: {turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area: {polygon: [[0, 0], [300, 0], [300, 200], [0, 200]]}
coverage_altitude_m: 20
camera: {swath_m: 30}
"""


def test_scenario_key_planner_method():
    assert parse_scenario(_SCN).mission.options.method == "thesis"
    scn = parse_scenario(_SCN + "planner: {method: reference_loops}\n")
    assert scn.mission.options.method == "reference_loops"
    assert plan(scn.mission).solver.name == "boustrophedon"
    with pytest.raises(Exception, match=r"planner.method: must be one of .*did you mean 'refer"):
        parse_scenario(_SCN + "planner: {method: referenc}\n")


def test_independent_plan_check_passes_loops_and_refuses_sharp_corners():
    from sim.evaluate.plan_check import check_plan

    for a in (500, 300):
        assert check_plan(plan(_mission(a, "reference_loops", "nswe"))).ok
        sharp = check_plan(plan(_mission(a, "reference", "nswe")))
        assert not sharp.ok and "heading jumps 90 deg" in sharp.problems[0]
    # one pass left (a 110 m side less 2 x 40 m): no loop back fits in the room, the shortest
    # Dubins path is flown and it cuts into the west obstacle's clearance
    one = plan(_mission(110, "reference_loops", "nswe"))
    assert len(one.segments) == 1 and not check_plan(one).ok
