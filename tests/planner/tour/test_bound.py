"""planner.tour.bound: the screen's lower bound is below the cost of every option it screens,
and the screen leaves the plan as planning every option gives it (issue 21)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import MultiPoint
from shapely.geometry.polygon import orient

from planner.geometry.segments import Segments, edge_directions_rad
from planner.methods.convex import plan_convex
from planner.methods.headland import MixedSegments, inside_costs
from planner.methods.headland_plan import headland_candidates
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.routing.gtsp import GtspProblem, held_karp
from planner.tour.bound import lost_lower_bound_m, tour_lower_bound_m, turns_lower_bound_m
from planner.tour.build import plan_segments
from planner.tour.still_air import cost_matrix_2d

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


def _random_segments(rng, n: int, mixed: bool):
    """n parallel passes across a field, or (mixed) with some passes in other directions."""
    yaw = float(rng.uniform(0.0, math.pi))
    t = np.array([math.cos(yaw), math.sin(yaw)])
    nrm = np.array([-t[1], t[0]])
    off = np.sort(rng.uniform(0.0, 300.0, n))
    lo, hi = rng.uniform(-50.0, 0.0, n), rng.uniform(100.0, 400.0, n)
    p1 = off[:, None] * nrm + lo[:, None] * t
    p2 = off[:, None] * nrm + hi[:, None] * t
    if not mixed:
        return Segments(yaw, 30.0, p1, p2, off)
    pass_yaw = np.full(n, yaw)
    other = rng.random(n) < 0.4
    pass_yaw[other] = rng.uniform(0.0, 2 * math.pi, int(other.sum()))
    d = np.column_stack([np.cos(pass_yaw), np.sin(pass_yaw)]) * (hi - lo)[:, None]
    return MixedSegments(yaw, 30.0, p1, p1 + d, off, pass_yaw, np.where(other, 0, -1))


@pytest.mark.parametrize("seed", range(24))
def test_the_turn_bound_is_below_the_best_tour(seed):
    """The parity cut under every labelling is a relaxation: below the exact GTSP optimum
    (Held-Karp) on Dubins costs with and without a home, and on arbitrary asymmetric costs."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    seg = _random_segments(rng, n, mixed=seed % 3 == 2)
    home = (float(rng.uniform(-100, 100)), float(rng.uniform(-100, 100))) if seed % 2 else None
    cost, _ = cost_matrix_2d(seg, 40.0, home, 5.0)
    if seed % 4 == 3:
        cost = rng.uniform(0.0, 500.0, cost.shape)  # any costs: the bound assumes nothing
    k = cost.shape[0]
    home_cl = ((2 * n,),) if k > 2 * n else ()
    clusters = tuple((2 * i, 2 * i + 1) for i in range(n)) + home_cl
    _, best = held_karp(GtspProblem(cost, clusters))
    lb = turns_lower_bound_m(cost, seg)
    assert lb is not None and lb <= best + 1e-6, (lb, best)


def test_the_parity_cut_prices_the_crossing_an_odd_count_of_passes_needs():
    """Five parallel 1 km passes 30 m apart: a closed tour reverses its direction an even
    number of times, so with five passes one maneuver flies from one end of the field to the
    other: the bound has it (about a kilometre more than every pass's cheapest turn)."""
    off = np.arange(5) * 30.0
    p1 = np.column_stack([off, np.zeros(5)])
    p2 = np.column_stack([off, np.full(5, 1000.0)])
    seg = Segments(math.pi / 2, 30.0, p1, p2, off)
    cost, _ = cost_matrix_2d(seg, 40.0, None, 0.0)
    c = cost.copy()
    for i in range(5):
        c[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = np.inf
    no_parity = max(c.min(axis=1).reshape(5, 2).min(axis=1).sum(), 0.0)
    lb = turns_lower_bound_m(cost, seg)
    _, best = held_karp(GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(5))))
    assert lb - no_parity > 950.0
    assert lb <= best + 1e-6


@pytest.mark.parametrize("seed", range(8))
def test_the_bound_is_below_every_options_cost_on_random_fields(seed):
    """Seeded random convex fields with tall tree lines beside two random sides, random k,
    with or without a home: every headland option's bound is below its planned cost."""
    rng = np.random.default_rng(100 + seed)
    hull = orient(MultiPoint(rng.uniform(-250.0, 250.0, (6, 2))).convex_hull, 1.0)
    field = tuple((float(x), float(y)) for x, y in hull.exterior.coords[:-1])
    ne = len(field)
    obs = []
    for e in rng.choice(ne, 2, replace=False):
        a, b = np.array(field[e]), np.array(field[(e + 1) % ne])
        t = (b - a) / np.linalg.norm(b - a)
        out = np.array([t[1], -t[0]])  # outward: the field is counter-clockwise
        quad = [a - 60 * t + 5 * out, b + 60 * t + 5 * out, b + 60 * t + 35 * out]
        quad.append(a - 60 * t + 35 * out)
        obs.append(Obstacle(tuple(map(tuple, quad)), float(rng.uniform(15.0, 30.0)), f"o{e}"))
    k = float(rng.choice([0.0, 1.0, 4.0]))
    home = (0.0, 0.0) if seed % 2 else None
    o = PlannerOptions(runs=1, time_limit_s=1.0, penalty_k=k, home_xy=home)
    m = Mission(field, AF, 30.0, 20.0, obstacles=tuple(obs), options=o)
    dirs = edge_directions_rad(np.array(field))
    yaw = float(dirs[seed % len(dirs)])
    for inside, m_plan, seg, area, lb in headland_candidates(m, yaw):
        exact = len(inside) < 2
        refine = None
        if inside:

            def refine(ms, sg, c, ob, ex=exact):
                return inside_costs(ms, sg, c, ob, m.options.headland_margin_m, ex)

        p = plan_segments(m_plan, seg, refine=refine)
        assert lb <= p.cost_m + k * area / m.swath_m + 1e-6, (inside, lb, p.cost_m)


@pytest.mark.parametrize("side, swath", [(250.0, 30.0), (230.0, 26.0)])
def test_the_screen_gives_the_plan_of_the_exhaustive_search(side, swath):
    """Square fields between two tree lines, headlands auto, every edge direction: the screened
    option search plans fewer options and returns the same plan as planning them all."""
    field = ((0.0, 0.0), (side, 0.0), (side, side), (0.0, side))
    walls = (
        Obstacle(((-35.0, -50.0), (-5.0, -50.0), (-5.0, side + 50), (-35.0, side + 50)), 20.0),
        Obstacle(
            ((side + 5, -50.0), (side + 35, -50.0), (side + 35, side + 50), (side + 5, side + 50)),
            20.0,
        ),
    )
    o = PlannerOptions(runs=1, time_limit_s=1.0, direction="edges", clearance_h_m=5.0)
    m = Mission(field, AF, swath, 20.0, obstacles=walls, options=o)
    fast, full = plan_convex(m), plan_convex(m, screen=False)
    assert fast.trajectory.primitives == full.trajectory.primitives
    assert np.array_equal(fast.trajectory.alt_s_m, full.trajectory.alt_s_m)
    assert np.array_equal(fast.trajectory.alt_z_m, full.trajectory.alt_z_m)
    assert (fast.cost_m, fast.segments, fast.maneuvers, fast.headlands.sides) == (
        full.cost_m,
        full.segments,
        full.maneuvers,
        full.headlands.sides,
    )
    planned = {(d.yaw_rad, d.cost_m) for d in fast.directions}
    assert planned <= {(d.yaw_rad, d.cost_m) for d in full.directions}
    n_fast = len(fast.directions) + len(fast.headlands.options)
    assert n_fast < len(full.directions) + len(full.headlands.options)
