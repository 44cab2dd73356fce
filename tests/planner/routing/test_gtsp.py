"""GTSP: exact Held-Karp against brute force, Noon-Bean + LKH against Held-Karp."""

import itertools
import math

import numpy as np
import pytest

from planner.routing.gtsp import (
    GtspProblem,
    back_and_forth,
    gtsp_from_atsp_tour,
    held_karp,
    noon_bean,
    tour_cost,
)
from planner.routing.solvers import get_solver


def random_problem(rng, k, home=False):
    n = 2 * k + (1 if home else 0)
    pts = rng.uniform(0, 100, (n, 2))
    c = np.linalg.norm(pts[:, None] - pts[None], axis=2) + rng.uniform(0, 30, (n, n))
    clusters = [(2 * i, 2 * i + 1) for i in range(k)] + ([(2 * k,)] if home else [])
    return GtspProblem(c, tuple(clusters))


def brute_force(p):
    best = math.inf
    first, *rest = range(len(p.clusters))
    for perm in itertools.permutations(rest):
        order = (first, *perm)
        for choice in itertools.product(*(p.clusters[c] for c in order)):
            best = min(best, tour_cost(p, choice))
    return best


@pytest.mark.parametrize("seed", range(12))
def test_held_karp_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    p = random_problem(rng, k=2 + seed % 4, home=bool(seed % 2))
    tour, cost = held_karp(p)
    assert cost == pytest.approx(brute_force(p), abs=1e-9)
    assert cost == pytest.approx(tour_cost(p, tour), abs=1e-9)


def test_noon_bean_optimal_atsp_tour_maps_to_optimal_gtsp_tour():
    # Brute-force the ATSP itself on a tiny instance: its optimum, read back, is the GTSP optimum.
    rng = np.random.default_rng(7)
    p = random_problem(rng, k=3)
    inst = noon_bean(p)
    m = inst.matrix
    best, best_t = math.inf, None
    for perm in itertools.permutations(range(1, p.n_nodes)):
        t = (0, *perm)
        c = sum(int(m[t[i], t[(i + 1) % len(t)]]) for i in range(len(t)))
        if c < best:
            best, best_t = c, t
    tour = gtsp_from_atsp_tour(p, list(best_t))
    assert tour_cost(p, tour) == pytest.approx(held_karp(p)[1], abs=1e-6)
    # exactly k inter-cluster arcs, each carrying big-M
    assert best // inst.big_m == len(p.clusters)


@pytest.mark.parametrize("seed", range(20))
def test_lkh_equals_exact_on_random_instances(seed):
    rng = np.random.default_rng(100 + seed)
    p = random_problem(rng, k=3 + seed % 6, home=seed % 3 == 0)
    _, solve = get_solver("lkh")
    tour = solve(p, runs=5, seed=1)
    assert tour_cost(p, tour) == pytest.approx(held_karp(p)[1], rel=1e-6, abs=1e-3)


def test_back_and_forth_alternates_orientation():
    rng = np.random.default_rng(3)
    p = random_problem(rng, k=5)
    tour, cost = back_and_forth(p, 5)
    assert [v // 2 for v in tour] in ([0, 1, 2, 3, 4], [4, 3, 2, 1, 0])
    assert len({v % 2 for v in tour[::2]}) == 1
    assert all(tour[i] % 2 != tour[i + 1] % 2 for i in range(4))
    assert cost == pytest.approx(tour_cost(p, tour))
