"""The route of a coverage tour: the GTSP over the segments' orientations (thesis 4.5).

`best_tour` solves the problem exactly by Held-Karp when there are at most three clusters, else
by the configured backend (`planner.routing.solvers`; "auto": LKH-3 on the Noon-Bean ATSP when
elkai is installed, else OR-tools), or with solver "all" by every installed one in turn (issue
21: on a hexagon OR-tools alone was 0.75 % longer than LKH, on the 239-segment field LKH 0.4 %
longer than OR-tools; "all" costs both backends' time, and the search below already brings
either within 0.1 % of the best, so "auto" stays one backend). Every tour
is polished by 2-opt and or-opt with orientation flips and gets the best node of each cluster
for its order (`planner.routing.local_search.improve_tour`); the best of them and of the
back-and-forth order (`planner.routing.gtsp.back_and_forth`) goes through a seeded iterated
local search (`planner.routing.local_search.iterated_improve`). Figures:
benchmarks/tour_bench.py. `solve_tour` wraps it with the mission's options and reports a
`SolverInfo`.
"""

from __future__ import annotations

from planner.mission import Mission
from planner.result import SolverInfo
from planner.routing.gtsp import GtspProblem, back_and_forth, held_karp
from planner.routing.local_search import improve_tour, iterated_improve, kicks_for
from planner.routing.solvers import available, get_solver


def backends_of(solver: str) -> list[str]:
    """The backends a solver name runs: "all": every installed one (LKH first); "auto": LKH
    when elkai is installed, else OR-tools; else the one named."""
    if solver != "all":
        return [get_solver(solver)[0]]
    have = available()
    return have if have else [get_solver("auto")[0]]  # get_solver raises the install hint


def best_tour(
    problem: GtspProblem, n_seg: int, solver: str, runs: int, seed: int, time_limit_s: float
) -> tuple[tuple[tuple[int, ...], float, float], str]:
    """((tour, cost, back-and-forth cost), the backend whose tour won: "exact", "lkh",
    "ortools", or "back_and_forth" when that order was the cheapest).

    Every backend of `solver` (`backends_of`) solves independently (their tours differ in kind:
    LKH's Noon-Bean ATSP, OR-tools' disjunctions); each tour is polished (`improve_tour`), the
    best then goes through the iterated local search (`iterated_improve`, seeded by `seed`)."""
    bf_tour, bf_cost = back_and_forth(problem, n_seg)
    if len(problem.clusters) <= 3:
        tour, cost = held_karp(problem)
        return (tour, cost, bf_cost), "exact"
    found = []
    for name in backends_of(solver):
        solve = get_solver(name)[1]
        raw = solve(problem, runs=runs, seed=seed, time_limit_s=time_limit_s)
        found.append((*improve_tour(problem, raw), name))
    found.append((bf_tour, bf_cost, "back_and_forth"))
    tour, cost, name = min(found, key=lambda f: f[1])  # the first wins ties: LKH's
    tour, cost = iterated_improve(problem, tour, kicks_for(len(problem.clusters)), seed)
    if name == "back_and_forth" and cost < bf_cost - 1e-9:
        name = found[0][2]  # the search left the back-and-forth order: a solver's tour
    return (tour, cost, bf_cost), name


def solve_tour(
    problem: GtspProblem, n_seg: int, mission: Mission
) -> tuple[tuple[int, ...], SolverInfo]:
    """The tour (node order) of `problem` over `n_seg` segments, and how it was found."""
    opts = mission.options
    (tour, cost, bf_cost), how = best_tour(
        problem, n_seg, opts.solver, opts.runs, opts.seed, opts.time_limit_s
    )
    chosen = "back_and_forth" if how == "back_and_forth" else "solver"
    name = how if chosen == "solver" else backends_of(opts.solver)[0]
    if len(problem.clusters) <= 3:
        name = "exact"
    info = SolverInfo(
        name=name,
        runs=opts.runs,
        seed=opts.seed,
        cost_m=float(cost),
        back_and_forth_cost_m=float(bf_cost),
        chosen=chosen,
    )
    return tour, info
