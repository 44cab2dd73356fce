"""planner.tour.terrain_costs: climbs and the coverage the slopes take, in the GTSP and the
direction choice of the cellular planner (issue 25)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.geometry.terrain import Terrain
from planner.methods.cells import plan_cells_detailed
from planner.mission import Airframe, Mission, PlannerOptions
from planner.tour.nodes import Nodes
from planner.tour.terrain_costs import maneuver_terrain_cost, pass_terrain

AF = Airframe(
    turn_radius_m=40.0,
    max_climb_rad=math.radians(30.0),
    max_dive_rad=math.radians(30.0),
    pull_up_radius_m=60.0,
)
X = np.arange(-300.0, 910.0, 10.0)
Y = np.arange(-300.0, 760.0, 10.0)


def _terrain(z_of_x: np.ndarray) -> Terrain:
    return Terrain(-300.0, -300.0, 10.0, 10.0, np.repeat(z_of_x[None, :], len(Y), axis=0))


def _mission(field, terrain: Terrain, k: float = 1.0) -> Mission:
    opts = PlannerOptions(direction=0.0, coverage_band_m=2.0, penalty_k=k)
    return Mission(field, AF, 30.0, 20.0, options=opts, terrain=terrain)


def _nodes(entry: list, exit_: list) -> Nodes:
    e, x = np.asarray(entry, dtype=float), np.asarray(exit_, dtype=float)
    yaw = np.arctan2(*(x - e).T[::-1])
    return Nodes(e, yaw, x, yaw.copy(), 0.0, e, x)


def test_a_pass_up_a_slope_costs_its_3d_length_and_a_too_steep_one_its_lost_length() -> None:
    field = ((0.0, 0.0), (600.0, 0.0), (600.0, 100.0), (0.0, 100.0))
    gentle = _mission(field, _terrain(0.1 * X))  # 5.7 deg: within the limits
    pt = pass_terrain(gentle, _nodes([[0.0, 50.0], [500.0, 50.0]], [[500.0, 50.0], [0.0, 50.0]]))
    np.testing.assert_allclose(pt.cost_m, 500.0 * (math.sqrt(1.01) - 1.0), rtol=1e-9)
    assert np.all(pt.lost_m == 0.0)
    np.testing.assert_allclose(pt.entry_z_m, [20.0, 70.0], atol=1e-9)
    np.testing.assert_allclose(pt.exit_z_m, [70.0, 20.0], atol=1e-9)
    # a 20 m cliff over x = 300..310 m (63 deg): flying east the pass climbs at 30 deg ahead of
    # it, flying west it dives at 30 deg after it; the profile is more than the 2 m band above
    # the ground for 18 / tan(30 deg) = 31.2 m (within the 1 m samples and the 10 m cell)
    cliff = _mission(field, _terrain(np.where(X >= 310.0, 20.0, 0.0)))
    pt = pass_terrain(cliff, _nodes([[0.0, 50.0], [500.0, 50.0]], [[500.0, 50.0], [0.0, 50.0]]))
    np.testing.assert_allclose(pt.lost_m, 18.0 / math.tan(math.radians(30.0)), atol=1.5)
    climb_3d = (20.0 / math.tan(math.radians(30.0))) * (1.0 / math.cos(math.radians(30.0)) - 1)
    np.testing.assert_allclose(pt.cost_m - pt.lost_m, climb_3d, atol=0.2)


def test_a_maneuvers_climb_is_a_slope_or_the_limit_angle_and_the_segments_it_takes() -> None:
    m = _mission(((0.0, 0.0), (1.0, 0.0), (1.0, 1.0)), _terrain(0.0 * X), k=2.0)
    c = maneuver_terrain_cost(m, np.array([0.0, 0.0, 10.0, 5.0]), np.array([10.0, 100.0, 0.0, 5.0]),
                              np.array([100.0, 100.0, 100.0, 100.0]))  # fmt: skip
    assert c[0] == pytest.approx(math.hypot(100.0, 10.0) - 100.0, abs=1e-12)
    need = 100.0 / math.tan(math.radians(30.0))  # 173.2 m at 30 deg, 73.2 m of it on segments
    assert c[1] == pytest.approx(need * (1 / math.cos(math.radians(30.0)) - 1) + 2 * (need - 100))
    assert c[2] == pytest.approx(c[0], abs=1e-12)  # the dive limit is the climb limit here
    assert c[3] == 0.0


def test_flat_ground_gives_exactly_the_plan_without_terrain_costs() -> None:
    field = ((0.0, 0.0), (400.0, 0.0), (400.0, 300.0), (150.0, 200.0), (0.0, 300.0))
    m = _mission(field, _terrain(np.full(X.shape, 7.0)))
    a = plan_cells_detailed(m).plan
    b = plan_cells_detailed(m, terrain_costs=False).plan
    assert a.cost_m == b.cost_m and a.length_m == b.length_m
    np.testing.assert_array_equal(a.trajectory.alt_z_m, b.trajectory.alt_z_m)
    assert [s.start_xyz for s in a.segments] == [s.start_xyz for s in b.segments]
    assert [mn.cost_m for mn in a.maneuvers] == [mn.cost_m for mn in b.maneuvers]


def test_along_a_steep_ridge_wins_by_the_terrain_costs() -> None:
    """A 40 m ridge along y (sigma 30 m, flanks of 39 deg, beyond the 30 deg limits) through a
    600 m x 450 m field. In 2D the passes across it are cheaper (15 passes of 600 m against
    20 of 450 m); across it they leave the band on both flanks and lose 29 % of the field.
    With the terrain in the direction proxy the cell's first choice is along the ridge, and its
    plan is the cheaper one; without, across (refine_budget 0: the proxy alone decides)."""
    field = ((0.0, 0.0), (600.0, 0.0), (600.0, 450.0), (0.0, 450.0))
    m = _mission(field, _terrain(40.0 * np.exp(-((X - 300.0) ** 2) / (2 * 30.0**2))))
    along = plan_cells_detailed(m, refine_budget=0)
    across = plan_cells_detailed(m, refine_budget=0, terrain_costs=False)
    assert math.degrees(along.cell_yaw_rad[0]) == pytest.approx(90.0)
    assert math.degrees(across.cell_yaw_rad[0]) == pytest.approx(0.0)
    assert along.plan.cost_m < across.plan.cost_m - 2000.0  # measured 12127 against 14743 m
    assert along.plan.covered_fraction > 0.98 and across.plan.covered_fraction < 0.75
