"""The GTSP of `planner.routing.gtsp` (thesis 3.7-3.16, 4.5) with Google OR-tools routing
(Apache-2.0).

The GTSP goes to the OR-tools vehicle router directly, without the Noon-Bean transformation:
one mandatory disjunction per cluster (exactly one of its nodes is visited: `AddDisjunction`
with no penalty, the generalized TSP of Laporte and Nobert 1983) and one vehicle whose depot is
a node of the tour. Arc costs are the cost matrix scaled to int64 (1e9 for the longest arc:
micrometres for a field in metres). Each search starts from the better of the back-and-forth
order and the cheapest-arc path, descends greedily to a local optimum (lean operators: relocate,
exchange, cross, 2-opt, or-opt, Lin-Kernighan, swap-active), then, on models of at most
_GLS_MAX_NODES nodes, runs a bounded guided local search (Voudouris and Tsang 1999) with the
default operators (whose 2-opt with shortest path re-picks orientations of reversed stretches).

Depot. A closed tour has no depot, and a dummy depot with zero-cost arcs would make the router
solve the open path (it drops the arc that closes the tour). So the depot is a node the tour
surely visits: the home (the last single-node cluster) when there is one, else a node a of
cluster 0, whose partner node is left out of the model. Fixing a loses nothing when the matrix
has the reversal symmetry of Dubins maneuvers, cost[u, v] = cost[rev v, rev u] with rev the
other node of the same two-node cluster (a path flown backwards joins the reversed poses): every
tour through the partner, reversed, is a tour through a of the same cost. Without that symmetry
both choices of a are solved.

Reproducibility. A time-limited GLS stops wherever the clock says, so two runs differ. Here no
phase is stopped by the clock: the descent stops at its local optimum by itself, and the GLS
after a number of accepted solutions, ceil(_GLS_WORK / n_nodes**2) (one GLS step scans about
n_nodes**2 moves, so this is roughly constant work). `runs` is the number of independent
searches, min(runs, _RUN_NODE_BUDGET // n_nodes) and at least 1; each relabels the nodes of the
model with a permutation drawn from `seed`, which changes the router's tie-breaking; the best
tour is kept. `time_limit_s` is only a safety cap over all searches, reached only on a slow or
overloaded machine; then, and only then, the result may vary from run to run.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from planner.routing.gtsp import GtspProblem, check_tour, held_karp, rotate_to_start, tour_cost

# Longest arc after scaling to integers: leaves a factor of 1e9 of int64 headroom for sums.
_MAX_ARC_INT = 1_000_000_000
# Independent searches (each a differently seeded relabelling): min(runs, _RUN_NODE_BUDGET //
# n_nodes), at least 1. Guided local search after each descent: ceil(_GLS_WORK / n_nodes**2)
# accepted solutions (one GLS step scans neighbourhoods of about n_nodes**2 moves), and only up to
# _GLS_MAX_NODES: beyond that one scan of the 2-opt-with-shortest-path neighbourhood takes seconds.
_RUN_NODE_BUDGET = 350
_GLS_WORK = 120_000
_GLS_MAX_NODES = 300
# Relative tolerance of the reversal-symmetry test.
_SYMMETRY_RTOL = 1e-9


@dataclass(frozen=True)
class SearchBound:
    """How `solve` is bounded: independent searches, GLS solutions accepted in each, and the
    wall-clock safety cap over all of them."""

    searches: int
    gls_solution_limit: int
    time_limit_s: float


def search_bound(
    problem: GtspProblem, runs: int, time_limit_s: float, effort: float = 1.0
) -> SearchBound:
    """The GLS solution limit and time cap `solve` uses for this problem (before any split);
    `effort` scales the searches' node budget and the GLS work (1: the defaults above)."""
    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    if not time_limit_s > 0:
        raise ValueError(f"time_limit_s must be positive, got {time_limit_s}")
    n = problem.n_nodes
    searches = min(int(runs), max(1, int(_RUN_NODE_BUDGET * effort) // max(n, 1)))
    gls = math.ceil(_GLS_WORK * effort / max(n, 1) ** 2) if n <= _GLS_MAX_NODES else 0
    return SearchBound(searches=searches, gls_solution_limit=gls, time_limit_s=float(time_limit_s))


def _partner(problem: GtspProblem) -> np.ndarray:
    """The other node of each two-node cluster (itself for single-node clusters), -1 else."""
    out = np.full(problem.n_nodes, -1, dtype=np.int64)
    for nodes in problem.clusters:
        if len(nodes) == 1:
            out[nodes[0]] = nodes[0]
        elif len(nodes) == 2:
            out[nodes[0]], out[nodes[1]] = nodes[1], nodes[0]
    return out


def reversal_symmetric(problem: GtspProblem) -> bool:
    """True when cost[u, v] == cost[rev v, rev u] between all nodes of different clusters."""
    rev = _partner(problem)
    if np.any(rev < 0):
        return False
    cl = problem.cluster_of()
    other = cl[:, None] != cl[None, :]
    c = problem.cost
    mirrored = c[rev][:, rev].T
    scale = float(np.max(np.abs(c[other]))) if np.any(other) else 1.0
    return bool(np.all(np.abs(c - mirrored)[other] <= _SYMMETRY_RTOL * max(scale, 1e-300)))


def _integer_costs(problem: GtspProblem) -> np.ndarray:
    cl = problem.cluster_of()
    other = cl[:, None] != cl[None, :]
    vals = problem.cost[other]
    if not np.all(np.isfinite(vals)):
        raise ValueError("cost must be finite between nodes of different clusters")
    if np.any(vals < 0):
        raise ValueError("cost must be non-negative between nodes of different clusters")
    top = float(vals.max()) if vals.size else 0.0
    scale = _MAX_ARC_INT / top if top > 0 else 1.0
    out = np.zeros(problem.cost.shape, dtype=np.int64)
    out[other] = np.rint(problem.cost[other] * scale).astype(np.int64)
    return out


def _back_and_forth_order(problem: GtspProblem, model_nodes: list[int]) -> list[int] | None:
    """Back-and-forth tour (as in `gtsp.back_and_forth`) over the model's nodes, if the problem
    has the planner's layout: clusters (2i, 2i + 1) for the segments, then single nodes."""
    n_seg = sum(1 for nodes in problem.clusters if len(nodes) == 2)
    if any(problem.clusters[i] != (2 * i, 2 * i + 1) for i in range(n_seg)):
        return None
    if any(len(nodes) != 1 for nodes in problem.clusters[n_seg:]):
        return None
    allowed = set(model_nodes)
    extra = [nodes[0] for nodes in problem.clusters[n_seg:]]
    best: tuple[list[int] | None, float] = (None, math.inf)
    for order in (range(n_seg), range(n_seg - 1, -1, -1)):
        for first in (0, 1):
            seq = extra + [2 * i + ((first + j) % 2) for j, i in enumerate(order)]
            if not set(seq) <= allowed:
                continue
            cost = tour_cost(problem, seq)
            if cost < best[1]:
                best = (seq, cost)
    return best[0]


def _operators(params, *, rich: bool) -> None:
    """Lean operator set (cheap, predictable scans); rich adds the default set, whose 2-opt
    with shortest path re-picks the orientation of reversed stretches (costly on big models)."""
    if rich:
        return
    ops = params.local_search_operators
    for field in ops.DESCRIPTOR.fields:
        setattr(ops, field.name, _BOOL_FALSE)
    for name in _LEAN_OPERATORS:
        setattr(ops, name, _BOOL_TRUE)


# OptionalBoolean values of OR-tools' protos.
_BOOL_FALSE, _BOOL_TRUE = 2, 3
_LEAN_OPERATORS = (
    "use_relocate",
    "use_exchange",
    "use_cross",
    "use_two_opt",
    "use_or_opt",
    "use_lin_kernighan",
    "use_swap_active",
)


def _search_parameters(*, guided: bool, solution_limit: int, time_limit_s: float, rich: bool):
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    meta = routing_enums_pb2.LocalSearchMetaheuristic
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = meta.GUIDED_LOCAL_SEARCH if guided else meta.GREEDY_DESCENT
    params.solution_limit = int(solution_limit)
    params.time_limit.FromMilliseconds(max(1, round(time_limit_s * 1000)))
    _operators(params, rich=rich)
    return params


def _route(
    problem: GtspProblem,
    cost_int: np.ndarray,
    depot: int,
    model_nodes: list[int],
    bound: SearchBound,
) -> tuple[int, ...]:
    """One OR-tools solve over model_nodes (depot first) visiting one node per cluster:
    start, greedy descent to a local optimum, then a bounded guided local search."""
    from ortools.constraint_solver import pywrapcp

    t0 = time.perf_counter()
    nodes = np.asarray(model_nodes, dtype=np.int64)
    sub = cost_int[np.ix_(nodes, nodes)]
    manager = pywrapcp.RoutingIndexManager(len(model_nodes), 1, 0)
    routing = pywrapcp.RoutingModel(manager)
    transit = routing.RegisterTransitMatrix(sub.tolist())
    routing.SetArcCostEvaluatorOfAllVehicles(transit)
    pos = {int(v): i for i, v in enumerate(model_nodes)}
    cl = problem.cluster_of()
    for c, members in enumerate(problem.clusters):
        if c == cl[depot]:
            continue
        idx = [manager.NodeToIndex(pos[v]) for v in members if v in pos]
        routing.AddDisjunction(idx)  # no penalty: exactly one of them is visited

    no_limit = 2**62
    first = _search_parameters(
        guided=False, solution_limit=1, time_limit_s=bound.time_limit_s, rich=False
    )
    routing.CloseModelWithParameters(first)
    sol = routing.SolveWithParameters(first)  # the cheapest-arc path
    bf = _back_and_forth_order(problem, model_nodes)
    if bf is not None:
        k = bf.index(depot)
        init = routing.ReadAssignmentFromRoutes([[pos[v] for v in bf[k + 1 :] + bf[:k]]], True)
        if init is not None and (sol is None or init.ObjectiveValue() < sol.ObjectiveValue()):
            sol = init
    if sol is None:
        raise RuntimeError("OR-tools found no first tour")

    left = bound.time_limit_s - (time.perf_counter() - t0)
    descent = _search_parameters(
        guided=False, solution_limit=no_limit, time_limit_s=max(left, 1e-3), rich=False
    )
    sol = routing.SolveFromAssignmentWithParameters(sol, descent) or sol
    left = bound.time_limit_s - (time.perf_counter() - t0)
    if bound.gls_solution_limit > 0 and left > 0:
        guided = _search_parameters(
            guided=True,
            solution_limit=bound.gls_solution_limit,
            time_limit_s=left,
            rich=True,
        )
        sol = routing.SolveFromAssignmentWithParameters(sol, guided) or sol

    idx = routing.Start(0)
    tour = []
    while not routing.IsEnd(idx):
        tour.append(int(model_nodes[manager.IndexToNode(idx)]))
        idx = sol.Value(routing.NextVar(idx))
    return tuple(tour)


def solve(
    problem: GtspProblem,
    *,
    runs: int = 5,
    seed: int = 1,
    time_limit_s: float = 3.0,
    effort: float = 1.0,
) -> tuple[int, ...]:
    """Solve the GTSP with OR-tools routing; returns one node per cluster in tour order, rotated
    with `rotate_to_start`. Same problem, runs and seed give the same tour (see module doc).
    `effort` scales the work (`search_bound`; the tour benchmark's reference takes 10)."""
    bound = search_bound(problem, runs, time_limit_s, effort)
    if len(problem.clusters) <= 2:
        return held_karp(problem)[0]
    t0 = time.perf_counter()
    cost_int = _integer_costs(problem)
    rng = np.random.default_rng(int(seed))
    singles = [nodes[0] for nodes in problem.clusters if len(nodes) == 1]
    if singles:
        anchors = [singles[-1]]
    elif reversal_symmetric(problem):
        anchors = [problem.clusters[0][0]]
    else:
        anchors = list(problem.clusters[0])
    n_search = max(bound.searches, len(anchors))
    cl = problem.cluster_of()
    best: tuple[tuple[int, ...], float] = ((), math.inf)
    for r in range(n_search):
        depot = anchors[r % len(anchors)]
        rest = [v for v in range(problem.n_nodes) if cl[v] != cl[depot]]
        rest = [rest[i] for i in rng.permutation(len(rest))]
        left = bound.time_limit_s - (time.perf_counter() - t0)
        if r > 0 and left <= 0:
            break
        share = SearchBound(
            searches=1,
            gls_solution_limit=bound.gls_solution_limit,
            time_limit_s=max(left, 1e-3) / (n_search - r),
        )
        tour = _route(problem, cost_int, depot, [depot, *rest], share)
        check_tour(problem, tour)
        cost = tour_cost(problem, tour)
        if cost < best[1]:
            best = (tour, cost)
    return rotate_to_start(best[0], problem)
