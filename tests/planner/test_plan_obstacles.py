"""Planning around obstacles: lifted maneuvers, prolongation, penalty (thesis 4.3, 4.4, 4.6)."""

import math

import numpy as np
import pytest
import shapely

from planner.methods.convex import direction_bound_m
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.plan import plan

AF = Airframe(turn_radius_m=40.0, max_climb_rad=math.radians(30), max_dive_rad=math.radians(30))
SQUARE = ((0.0, 0.0), (500.0, 0.0), (500.0, 500.0), (0.0, 500.0))


def wall(x0, x1, y0, y1, h, name):
    return Obstacle(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), h, name)


# 20 m tree lines 5 m beyond the west and east sides: across the dominant direction (passes run
# east-west, so every turn is over them).
ACROSS = (wall(-35, -5, -50, 550, 20.0, "west"), wall(505, 535, -50, 550, 20.0, "east"))


def mission(obstacles=ACROSS, **opts):
    o = {"clearance_h_m": 5.0, "clearance_v_m": 5.0, "direction": 0.0, **opts}
    return Mission(SQUARE, AF, 30.0, 20.0, obstacles=obstacles, options=PlannerOptions(**o))


def independent_violations(traj, obstacles, ch, cv, step=0.5):
    """Samples inside an obstacle's clearance volume, by shapely alone (not the planner's code)."""
    s = traj.sample(step)
    pts = shapely.points(s.x_m, s.y_m)
    bad = np.zeros(len(s.x_m), dtype=bool)
    for ob in obstacles:
        poly = shapely.Polygon(ob.polygon_xy)
        near = shapely.dwithin(poly, pts, ch)
        bad |= near & (s.z_m < ob.height_m + cv - 1e-6)
    return bad


def test_no_sample_inside_clearance_and_climbs_within_limits():
    p = plan(mission())
    traj = p.trajectory
    assert not independent_violations(traj, ACROSS, 5.0, 5.0).any()
    s = traj.sample(0.5)
    slope = np.diff(s.z_m) / np.maximum(np.diff(s.s_m), 1e-9)
    assert slope.max() <= math.tan(math.radians(30)) + 1e-6
    assert slope.min() >= -math.tan(math.radians(30)) - 1e-6
    assert any(m.lifted for m in p.maneuvers)
    assert max(m.max_alt_m for m in p.maneuvers) == pytest.approx(25.0, abs=1e-6)
    # The turns start 5 m from the obstacle's clearance zone: the climb to 25 m must begin
    # inside the segment, so coverage is lost: 5 / tan 30 per end, plus at most one profile
    # sample (0.5 m) of margin and twice the 0.25 m resolution of the measure.
    lost = np.array([sg.length_m - sg.covered_length_m for sg in p.segments])
    per_end = 5 / math.tan(math.radians(30))
    assert np.all(lost >= 2 * per_end - 1e-6)
    assert np.all(lost <= 2 * (per_end + 0.5 + 0.5) + 1e-6)
    assert p.covered_fraction < 1.0
    # 3D length counts the slopes
    assert p.length_m > p.length_2d_m


def test_obstacles_beside_the_passes_change_nothing():
    beside = (wall(-50, 550, -35, -5, 20.0, "south"), wall(-50, 550, 505, 535, 20.0, "north"))
    free = plan(mission(obstacles=()))
    p = plan(mission(obstacles=beside))
    assert not independent_violations(p.trajectory, beside, 5.0, 5.0).any()
    assert p.covered_fraction == pytest.approx(1.0)
    assert p.length_m == pytest.approx(free.length_m, abs=1e-6)


def test_low_obstacles_are_ignored():
    low = (wall(-35, -5, -50, 550, 10.0, "hedge"),)
    p = plan(mission(obstacles=low))
    assert p.covered_fraction == 1.0
    assert not any(m.lifted for m in p.maneuvers)


def test_penalty_makes_edges_choose_the_unblocked_direction():
    # 500 x 550 (thesis fig. 4.10): obstacles block the dominant direction; with a large k the
    # other edge direction (full coverage, longer) wins, with k = 0 the shorter blocked one.
    field = ((0.0, 0.0), (550.0, 0.0), (550.0, 500.0), (0.0, 500.0))
    obs = (wall(-35, -5, -50, 550, 20.0, "west"), wall(555, 585, -50, 550, 20.0, "east"))

    def m(k):
        return Mission(
            field,
            AF,
            30.0,
            20.0,
            obstacles=obs,
            options=PlannerOptions(direction="edges", penalty_k=k),
        )

    cheap, strict = plan(m(0.0)), plan(m(50.0))
    assert cheap.yaw_rad == pytest.approx(0.0)  # the blocked direction wins with k = 0
    assert strict.yaw_rad == pytest.approx(math.pi / 2)
    # a direction left out of a plan's was screened: its lower bound exceeds the plan's cost
    for k, p in ((0.0, cheap), (50.0, strict)):
        for yaw in (0.0, math.pi / 2):
            if all(abs(d.yaw_rad - yaw) > 1e-9 for d in p.directions):
                assert direction_bound_m(m(k), yaw) > p.cost_m
    assert strict.covered_fraction == pytest.approx(1.0)
    assert cheap.covered_fraction < 1.0
    assert strict.length_m > cheap.length_m


def test_turns_beyond_the_trees_hold_their_height():
    """A turn that crosses a tree line, turns beyond it and crosses back holds its height between
    the crossings (`planner.curves.lift.fill_connection_valleys`): the lowest profile alone dives
    into
    the gap beyond the trees (to coverage altitude when the turn is wide enough) and pulls up
    again in the middle of a banked turn. Pinned on the narrow trees of the wind report, whose
    bulb turns reach ~80 m beyond the field: no maneuver dips, and the passes lose what they
    lost before (the fill raises nothing outside the first and last crossing)."""
    narrow = (wall(-35, -5, -50, 550, 20.0, "west"), wall(505, 535, -50, 550, 20.0, "east"))
    p = plan(mission(obstacles=narrow))
    traj = p.trajectory
    s = traj.sample(0.5)
    kinds = np.array([traj.primitives[i].kind for i in s.primitive])
    idx = np.array([traj.primitives[i].index for i in s.primitive])
    dips = []
    for m in set(idx[kinds == "maneuver"].tolist()):
        z = s.z_m[(kinds == "maneuver") & (idx == m)]
        dips.append(
            float(
                np.max(
                    np.minimum(np.maximum.accumulate(z), np.maximum.accumulate(z[::-1])[::-1]) - z
                )
            )
        )
    assert max(dips) < 1e-6
    # every maneuver is at the lifted height where it leaves the field and where it returns
    assert any(m.lifted for m in p.maneuvers)
    assert min(m.max_alt_m for m in p.maneuvers if m.lifted) == pytest.approx(25.0, abs=1e-6)
