"""The planner end to end: fields to tours (thesis 4.1-4.6)."""

import math

import numpy as np
import pytest
import shapely

from planner.geometry.segments import make_segments
from planner.methods.convex import plan_direction
from planner.mission import Airframe, Mission, PlannerOptions
from planner.plan import plan
from planner.routing.gtsp import GtspProblem, back_and_forth, held_karp
from planner.tour.still_air import cost_matrix_2d

AF = Airframe(turn_radius_m=40.0, max_climb_rad=math.radians(30), max_dive_rad=math.radians(30))
SQUARE = ((0.0, 0.0), (500.0, 0.0), (500.0, 500.0), (0.0, 500.0))


def mission(field=SQUARE, swath=30.0, **opts):
    return Mission(field, AF, swath, 20.0, options=PlannerOptions(**opts))


def test_square_500_has_17_segments_and_a_closed_continuous_tour():
    p = plan(mission())
    assert len(p.segments) == 17
    assert sorted(s.index for s in p.segments) == list(range(17))
    traj = p.trajectory
    assert traj.closed
    s = traj.sample(1.0)
    steps = np.hypot(np.diff(s.x_m), np.diff(s.y_m))
    assert steps.max() <= 1.0 + 1e-9
    # closes on itself: end pose equals start pose
    assert math.hypot(s.x_m[-1] - s.x_m[0], s.y_m[-1] - s.y_m[0]) < 1e-6
    # every primitive starts where the previous ended (position and heading)
    for a, b in zip(traj.primitives, traj.primitives[1:], strict=False):
        x, y, yaw = a.end_pose()
        assert math.hypot(x - b.x0_m, y - b.y0_m) < 1e-6
        assert abs(math.remainder(yaw - b.yaw0_rad, 2 * math.pi)) < 1e-9
    assert np.all(np.abs(s.curvature_1pm) <= 1 / 40.0 + 1e-12)
    # 17 x 500 m of segments plus the turns
    assert p.length_m == pytest.approx(17 * 500 + sum(m.length_m for m in p.maneuvers))
    assert p.length_m < 17 * 500 + 17 * 2 * math.pi * 40


def random_convex(rng, n_pts=8, size=(60, 260)):
    while True:
        pts = rng.uniform(0, rng.uniform(*size), (n_pts, 2))
        h = shapely.MultiPoint(pts).convex_hull
        if h.geom_type == "Polygon" and h.area > 2000:
            return tuple(map(tuple, np.asarray(h.exterior.coords)[:-1]))


@pytest.mark.parametrize("seed", range(100))
def test_lkh_plan_equals_exact_on_small_random_fields(seed):
    rng = np.random.default_rng(seed)
    field = np.asarray(random_convex(rng))
    yaw = float(rng.uniform(0, math.pi))
    while make_segments(field, yaw, 30.0).n > 8:
        field = field * 0.8
    m = mission(tuple(map(tuple, field)), swath=30.0, solver="lkh")
    p = plan_direction(m, yaw)
    seg = make_segments(m.field_array(), yaw, 30.0)
    assert len(p.segments) == seg.n <= 8
    cost, _ = cost_matrix_2d(seg, 40.0, None)
    prob = GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(seg.n)))
    exact = held_karp(prob)[1]
    assert p.solver.cost_m == pytest.approx(exact, rel=1e-6, abs=0.05)
    assert p.solver.cost_m <= back_and_forth(prob, seg.n)[1] + 1e-9


@pytest.mark.parametrize("seed", range(5))
def test_plan_never_longer_than_back_and_forth(seed):
    rng = np.random.default_rng(1000 + seed)
    field = random_convex(rng, size=(300, 700))
    p = plan(mission(field, swath=25.0))
    assert p.solver.cost_m <= p.solver.back_and_forth_cost_m + 1e-9


@pytest.mark.parametrize("seed", range(3))
def test_chosen_direction_no_worse_than_50_random_directions(seed):
    rng = np.random.default_rng(2000 + seed)
    field = random_convex(rng, size=(200, 500))
    m = mission(field, swath=30.0, direction="auto")
    best = plan(m)
    for yaw in rng.uniform(0, math.pi, 50):
        other = plan_direction(m, float(yaw))
        assert best.cost_m <= other.cost_m + 1e-6


def test_open_tour_from_home_starts_and_ends_there():
    p = plan(mission(home_xy=(-100.0, -100.0)))
    s = p.trajectory.sample(1.0)
    assert not p.trajectory.closed
    assert math.hypot(s.x_m[0] + 100, s.y_m[0] + 100) < 1e-6
    assert math.hypot(s.x_m[-1] + 100, s.y_m[-1] + 100) < 1e-6
    assert p.maneuvers[0].from_segment == -1 and p.maneuvers[-1].to_segment == -1
    assert len(p.segments) == 17


def test_fixed_direction_is_respected_and_plan_is_deterministic():
    m = mission(direction=math.radians(30))
    a, b = plan(m), plan(m)
    assert a.yaw_rad == pytest.approx(math.radians(30))
    assert a.length_m == b.length_m
    assert [s.index for s in a.segments] == [s.index for s in b.segments]
