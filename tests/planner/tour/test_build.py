"""The tour kernel (planner.tour): nodes, the tour walker, the maneuver models, plan_segments."""

import math

import numpy as np

from planner.curves.trajectory import Primitive
from planner.geometry.segments import make_segments
from planner.methods.convex import plan_direction
from planner.mission import Airframe, Mission, PlannerOptions
from planner.tour.build import plan_segments, walk_tour
from planner.tour.maneuvers import SteadyWind, StillAir, maneuver_model
from planner.tour.nodes import HOME_HEADINGS, home_headings, segment_nodes

AF = Airframe(turn_radius_m=40.0, max_climb_rad=math.radians(30), max_dive_rad=math.radians(30))
SQUARE = ((0.0, 0.0), (300.0, 0.0), (300.0, 300.0), (0.0, 300.0))


def mission(**opts):
    return Mission(
        field_xy=SQUARE,
        swath_m=30.0,
        coverage_alt_m=100.0,
        airframe=AF,
        options=PlannerOptions(**opts),
    )


def test_segment_nodes_two_orientations_and_run_in():
    seg = make_segments(np.asarray(SQUARE), 0.0, 30.0)
    nodes = segment_nodes(seg, 5.0)
    assert nodes.entry_xy.shape == (2 * seg.n, 2)
    np.testing.assert_array_equal(nodes.entry_xy[0::2], seg.p1_xy)
    np.testing.assert_array_equal(nodes.entry_xy[1::2], seg.p2_xy)
    np.testing.assert_allclose(nodes.entry_yaw[1::2] - nodes.entry_yaw[0::2], math.pi)
    d = np.hypot(*(nodes.entry_xy - nodes.man_entry_xy).T)
    np.testing.assert_allclose(d, 5.0)
    assert home_headings().shape == (HOME_HEADINGS,)


def test_walk_tour_segments_maneuvers_and_costs():
    poses = {
        0: ((0.0, 0.0, 0.0), (10.0, 0.0, 0.0)),
        1: ((10.0, 0.0, math.pi), (0.0, 0.0, math.pi)),
        2: ((0.0, 5.0, 0.0), (10.0, 5.0, 0.0)),
        3: ((10.0, 5.0, math.pi), (0.0, 5.0, math.pi)),
    }
    cost = np.arange(16.0).reshape(4, 4)

    def connect(v, nxt, from_i):
        return "S", [Primitive(0.0, 0.0, 0.0, 3.0, 0.0, "maneuver", from_i)]

    prims, segs, mans = walk_tour((0, 3), None, poses.__getitem__, connect, cost, 50.0)
    assert [p.kind for p in prims] == ["cover", "maneuver", "cover", "maneuver"]
    assert [(s.index, s.reversed) for s in segs] == [(0, False), (1, True)]
    assert segs[1].start_xyz == (10.0, 5.0, 50.0) and segs[1].length_m == 10.0
    assert [(m.from_segment, m.to_segment, m.cost_m) for m in mans] == [(0, 1, 3.0), (1, 0, 12.0)]
    assert all(m.length_m == 3.0 and m.max_alt_m == 50.0 for m in mans)
    # with a home node: its maneuvers are from / to segment -1
    _, segs_h, mans_h = walk_tour((4, 0), 4, poses.__getitem__, connect, np.zeros((5, 5)), 50.0)
    assert len(segs_h) == 1
    assert [(m.from_segment, m.to_segment) for m in mans_h] == [(-1, 0), (0, -1)]


def test_maneuver_model_by_wind():
    still = maneuver_model(mission())
    assert isinstance(still, StillAir) and still.wind_enu_mps == (0.0, 0.0)
    windy = maneuver_model(mission(wind_enu_mps=(3.0, 1.0)))
    assert isinstance(windy, SteadyWind) and windy.wind_enu_mps == (3.0, 1.0)


def test_plan_segments_is_the_direction_plan_without_obstacles():
    m = mission(seed=1)
    seg = make_segments(m.field_array(), 0.0, m.swath_m)
    a = plan_segments(m, seg)
    b = plan_direction(m, 0.0)
    assert a.cost_m == b.cost_m and a.length_m == b.length_m
    assert [s.index for s in a.segments] == [s.index for s in b.segments]


def test_back_and_forth_scan_in_one_call_is_each_directions_length():
    """The batched scan gives each direction what its own segments and turns sum to (a
    rectangle, so directions differ; both first segments tried, the shorter kept)."""
    from planner.curves import ccturns, dubins
    from planner.tour import still_air

    rect = ((0.0, 0.0), (420.0, 0.0), (420.0, 180.0), (0.0, 180.0))
    yaws = [0.0, 0.4, math.pi / 2, 2.5]
    for turns in ("dubins", "continuous"):
        m = Mission(
            field_xy=rect,
            swath_m=30.0,
            coverage_alt_m=100.0,
            airframe=AF,
            options=PlannerOptions(turns=turns),
        )
        sigma = still_air.turn_sharpness(m)
        want = []
        for yaw in yaws:
            seg = make_segments(m.field_array(), yaw, m.swath_m)
            nodes = segment_nodes(seg)
            n = np.arange(seg.n)
            best = math.inf
            for first in (0, 1):
                v = 2 * n + (first + n) % 2
                w = np.roll(v, -1)
                ends = (nodes.exit_xy[v], nodes.exit_yaw[v], nodes.entry_xy[w], nodes.entry_yaw[w])
                t = (
                    dubins.lengths_pairwise(*ends, 40.0)
                    if sigma is None
                    else ccturns.lengths_pairwise(*ends, 40.0, sigma)
                )
                best = min(best, float(t.sum()))
            want.append(float(seg.lengths_m.sum()) + best)
        got = still_air.back_and_forth_lengths_2d(m, yaws)
        np.testing.assert_array_equal(got, want)
        assert len(set(want)) == len(want)  # the directions do differ
        assert still_air.back_and_forth_length_2d(m, yaws[1]) == want[1]


def test_shortest_maneuvers_are_each_pairs_maneuver_primitives():
    """The batched maneuvers (exact lifted costs) are `maneuver_primitives` pair by pair, run-out
    and run-in straights included, for Dubins and continuous-curvature turns."""
    from planner.tour import still_air

    seg = make_segments(np.asarray(SQUARE), 0.3, 30.0)
    nodes = segment_nodes(seg, 15.0)
    pairs = [
        (a, b) for a in range(0, 2 * seg.n, 3) for b in range(1, 2 * seg.n, 4) if a // 2 != b // 2
    ]
    poses = [
        (
            (nodes.exit_xy[a, 0], nodes.exit_xy[a, 1], nodes.exit_yaw[a]),
            (nodes.entry_xy[b, 0], nodes.entry_xy[b, 1], nodes.entry_yaw[b]),
        )
        for a, b in pairs
    ]
    for sigma in (None, 0.002):
        many = still_air.shortest_maneuvers(nodes, poses, 40.0, sigma)
        assert len(many) == len(pairs) > 10
        for (a_pose, b_pose), prims in zip(poses, many, strict=True):
            _, one = still_air.maneuver_primitives(
                nodes, a_pose, b_pose, 40.0, True, True, 0, sigma_1pm2=sigma
            )
            assert prims == one
            assert prims[0].length_m == 15.0 and prims[-1].length_m == 15.0
