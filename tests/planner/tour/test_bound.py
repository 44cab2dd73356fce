"""planner.tour.bound: the screen's lower bound is below the cost of every option it screens,
and the screen leaves the plan as planning every option gives it (issue 21)."""

from __future__ import annotations

import math

import pytest

from planner.methods.headland import inside_costs
from planner.methods.headland_plan import headland_candidates
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.tour.bound import lost_lower_bound_m, tour_lower_bound_m
from planner.tour.build import plan_segments

AF = Airframe(40.0, math.radians(30), math.radians(30))
SIDE = 400.0
WALLS = (
    Obstacle(((-35.0, -50.0), (-5.0, -50.0), (-5.0, SIDE + 50), (-35.0, SIDE + 50)), 20.0, "w"),
    Obstacle(
        ((SIDE + 5, -50.0), (SIDE + 35, -50.0), (SIDE + 35, SIDE + 50), (SIDE + 5, SIDE + 50)),
        20.0,
        "e",
    ),
)


def mission(**opts) -> Mission:
    o = PlannerOptions(runs=1, time_limit_s=1.0, **opts)
    field = ((0.0, 0.0), (SIDE, 0.0), (SIDE, SIDE), (0.0, SIDE))
    return Mission(field, AF, 30.0, 20.0, obstacles=WALLS, options=o)


@pytest.mark.parametrize("k", [1.0, 6.0])
def test_the_bound_is_below_every_options_cost(k):
    m = mission(penalty_k=k)
    for yaw in (0.0, math.pi / 2):
        for inside, m_plan, seg, area, lb in headland_candidates(m, yaw):
            refine = None
            if inside:

                def refine(ms, sg, c, ob):
                    return inside_costs(ms, sg, c, ob, m.options.headland_margin_m, True)

            p = plan_segments(m_plan, seg, refine=refine)
            cost = p.cost_m + k * area / m.swath_m
            assert lb <= cost + 1e-6, (yaw, inside, lb, cost)
            lost = sum(s.length_m - s.covered_length_m for s in p.segments)
            assert lost_lower_bound_m(m_plan, seg) <= lost + 1e-6


def test_the_lost_bound_sees_the_walls_and_nothing_in_a_wind_or_with_a_home():
    m = mission()
    seg = headland_candidates(m, 0.0)[0][2]  # every turn outside, over the walls
    # 25 m to reach at 30 deg; the clearance volume begins at the pass ends, the first line
    # across wholly inside it is 1 m out (the lines are 1 m apart): 5 / tan 30 - 1 m an end
    per_end_m = 5.0 / math.tan(AF.max_climb_rad) - 1.0
    assert lost_lower_bound_m(m, seg) == pytest.approx(seg.n * 2 * per_end_m)
    assert tour_lower_bound_m(mission(wind_enu_mps=(3.0, 0.0)), seg) is None
    assert lost_lower_bound_m(mission(home_xy=(-100.0, -100.0)), seg) == 0.0
