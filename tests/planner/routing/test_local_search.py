"""planner.routing.local_search and the solve that uses it: valid tours, never worse, exact
where it can be checked by enumeration, deterministic for a seed."""

from __future__ import annotations

import itertools
import math

import numpy as np

from planner.geometry.segments import make_segments
from planner.routing.gtsp import GtspProblem, check_tour, held_karp, tour_cost
from planner.routing.local_search import (
    best_nodes_for_order,
    improve_tour,
    iterated_improve,
    partner_nodes,
)
from planner.routing.solvers import available, get_solver
from planner.tour.solve import best_tour
from planner.tour.still_air import cost_matrix_2d


def random_problem(rng, k: int) -> GtspProblem:
    c = rng.uniform(1.0, 100.0, (2 * k, 2 * k))
    return GtspProblem(c, tuple((2 * i, 2 * i + 1) for i in range(k)))


def test_improve_tour_is_valid_and_never_worse_on_asymmetric_costs():
    rng = np.random.default_rng(3)
    for _ in range(100):
        k = int(rng.integers(4, 10))
        prob = random_problem(rng, k)
        start = [2 * int(i) + int(rng.integers(2)) for i in rng.permutation(k)]
        tour, cost = improve_tour(prob, start)
        check_tour(prob, tour)
        assert math.isclose(cost, tour_cost(prob, tour), rel_tol=1e-12)
        assert cost <= tour_cost(prob, start) + 1e-9


def test_best_nodes_for_order_is_the_cheapest_choice_for_the_order():
    rng = np.random.default_rng(5)
    for _ in range(30):
        k = int(rng.integers(3, 7))
        prob = random_problem(rng, k)
        order = [int(i) for i in rng.permutation(k)]
        best = min(
            tour_cost(prob, [2 * c + b for c, b in zip(order, bits, strict=True)])
            for bits in itertools.product((0, 1), repeat=k)
        )
        tour, cost = best_nodes_for_order(prob, [2 * c for c in order])
        assert math.isclose(cost, best, rel_tol=1e-12)
        assert sorted(int(v) // 2 for v in tour) == sorted(order)


def test_partner_nodes_swap_the_two_ways_of_a_segment_and_keep_home():
    prob = GtspProblem(np.zeros((5, 5)), ((0, 1), (2, 3), (4,)))
    assert partner_nodes(prob).tolist() == [1, 0, 3, 2, 4]


def test_iterated_search_reaches_the_optimum_of_small_coverage_tours_and_repeats():
    """Still-air Dubins tours of 6 to 9 passes: the local search from the back-and-forth
    order, with its kicks, finds the Held-Karp optimum; the same seed gives the same tour."""
    for side, w in ((150.0, 25.0), (200.0, 30.0), (260.0, 30.0)):
        seg = make_segments(np.array([(0, 0), (side, 0), (side, side), (0, side)]), 0.0, w)
        cost, _ = cost_matrix_2d(seg, 40.0, None)
        prob = GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(seg.n)))
        _, opt = held_karp(prob)
        start = [2 * i + i % 2 for i in range(seg.n)]
        tour, c = iterated_improve(prob, start, kicks=30, seed=1)
        assert c <= opt * (1 + 1e-9)
        assert iterated_improve(prob, start, kicks=30, seed=1) == (tour, c)


def test_best_tour_keeps_the_best_backend_and_beats_back_and_forth():
    seg = make_segments(np.array([(0, 0), (400, 0), (400, 400), (0, 400)]), 0.0, 20.0)
    cost, _ = cost_matrix_2d(seg, 40.0, None)
    prob = GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(seg.n)))
    (tour, c, bf), how = best_tour(prob, seg.n, "all", 2, 1, 2.0)
    check_tour(prob, tour)
    assert how in ("lkh", "ortools")
    assert math.isclose(c, tour_cost(prob, tour), rel_tol=1e-12) and c < bf
    for name in available():
        raw = get_solver(name)[1](prob, runs=2, seed=1, time_limit_s=2.0)
        assert c <= improve_tour(prob, raw)[1] + 1e-9
