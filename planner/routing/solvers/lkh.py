"""LKH-3 (Helsgaun 2017, "An extension of the Lin-Kernighan-Helsgaun TSP solver for constrained
traveling salesman and vehicle routing problems") on the Noon-Bean ATSP, through `elkai`.

The only module that imports elkai. elkai's public `solve_tsp` sets only RUNS; its extension
takes any LKH parameter string, so the solve is seeded (SEED) and bounded (MAX_TRIALS,
TIME_LIMIT) here. LKH-3 and elkai are released for non-commercial use only.
"""

from __future__ import annotations

import math

from planner.routing.gtsp import GtspProblem, gtsp_from_atsp_tour, noon_bean


def solve(
    problem: GtspProblem,
    *,
    runs: int = 5,
    seed: int = 1,
    time_limit_s: float = 3.0,
    effort: float = 1.0,
) -> tuple[int, ...]:
    """Solve the GTSP with LKH-3; returns one node per cluster in tour order.

    `effort` scales the trials of every run (1: the tuned default below; the tour benchmark's
    reference takes 10)."""
    from elkai import _elkai

    n = problem.n_nodes
    if len(problem.clusters) <= 2 or n < 3:
        # Too small for LKH (it wants >= 3 nodes): enumerate.
        from planner.routing.gtsp import held_karp

        return held_karp(problem)[0]
    inst = noon_bean(problem)
    # LKH's default MAX_TRIALS is the dimension; large Noon-Bean instances (hundreds of nodes)
    # need far fewer trials per run for the same tour (SOLVER-NOTES), so the trials shrink
    # with the size: up to 300 nodes at least 50 (small instances need them to be exact),
    # 160 -> 62, 478 -> 20.
    trials = max(50 if n <= 300 else 20, min(n, 10_000 // max(n, 1)))
    trials = max(1, round(trials * float(effort)))
    params = (
        f"RUNS = {max(1, int(runs))}\n"
        f"SEED = {int(seed)}\n"
        f"MAX_TRIALS = {trials}\n"
        f"TIME_LIMIT = {max(0.1, float(time_limit_s)):.3f}\n"
        "PROBLEM_FILE = :stdin:\n"
    )
    rows = "\n".join(" ".join(map(str, row)) for row in inst.matrix.tolist())
    text = (
        f"TYPE : ATSP\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        f"EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n{rows}\n"
    )
    tour = [int(v) - 1 for v in _elkai.solve_problem(params, text)]
    if not tour or any(not math.isfinite(v) for v in tour):
        raise RuntimeError("LKH returned no tour")
    return gtsp_from_atsp_tour(problem, tour)
