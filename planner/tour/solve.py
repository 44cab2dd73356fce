"""The route of a coverage tour: the GTSP over the segments' orientations (thesis 4.5).

`solve_tour` solves the problem by the configured backend (Noon-Bean and LKH-3 by default,
`planner.routing.solvers`), exactly by Held-Karp when there are at most three clusters, and
keeps the better of the solver's tour and the back-and-forth order
(`planner.routing.gtsp.back_and_forth`).
"""

from __future__ import annotations

from planner.mission import Mission
from planner.result import SolverInfo
from planner.routing.gtsp import GtspProblem, back_and_forth, held_karp, tour_cost
from planner.routing.solvers import get_solver


def solve_tour(
    problem: GtspProblem, n_seg: int, mission: Mission
) -> tuple[tuple[int, ...], SolverInfo]:
    """The tour (node order) of `problem` over `n_seg` segments, and how it was found."""
    opts = mission.options
    bf_tour, bf_cost = back_and_forth(problem, n_seg)
    if len(problem.clusters) <= 3:
        tour, cost = held_karp(problem)
        name = "exact"
    else:
        name, solve = get_solver(opts.solver)
        tour = solve(problem, runs=opts.runs, seed=opts.seed, time_limit_s=opts.time_limit_s)
        cost = tour_cost(problem, tour)
    chosen = "solver"
    if bf_cost < cost - 1e-9:
        tour, cost, chosen = bf_tour, bf_cost, "back_and_forth"
    info = SolverInfo(
        name=name,
        runs=opts.runs,
        seed=opts.seed,
        cost_m=float(cost),
        back_and_forth_cost_m=float(bf_cost),
        chosen=chosen,
    )
    return tour, info
