"""The generalized TSP over covering segments (thesis 3.7-3.16 and 4.5).

Each covering segment is a cluster of two nodes: node 2i flies segment i from p1 to p2, node
2i + 1 from p2 to p1 (thesis eq. 3.3-3.4). `cost[a, b]` is the cost of the maneuver from the exit
of node a to the entry of node b (thesis 3.11; the segments themselves cost the same either way
and are left out). A tour visits exactly one node of every cluster; optional extra clusters of
one node (a home position) make the tour start and end there.

This module holds the problem, its cost, the exact Held-Karp solver (Held and Karp 1962, over
clusters and the chosen node; for tests and tiny fields), the back-and-forth baseline and the
Noon-Bean transformation (Noon and Bean 1993, "An efficient transformation of the generalized
traveling salesman problem") to an asymmetric TSP over integer costs, which
`planner.routing.solvers`
hand to a TSP solver. Costs are asymmetric: Dubins distance is not a metric.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GtspProblem:
    """cost: (N, N) float, finite between nodes of different clusters; clusters: node tuples."""

    cost: np.ndarray
    clusters: tuple[tuple[int, ...], ...]

    @property
    def n_nodes(self) -> int:
        return int(self.cost.shape[0])

    def cluster_of(self) -> np.ndarray:
        out = np.full(self.n_nodes, -1, dtype=np.int64)
        for c, nodes in enumerate(self.clusters):
            out[list(nodes)] = c
        return out


def tour_cost(problem: GtspProblem, tour: tuple[int, ...] | list[int]) -> float:
    """Cost of a closed tour (node sequence, last returns to first)."""
    t = np.asarray(tour, dtype=np.int64)
    return float(problem.cost[t, np.roll(t, -1)].sum())


def check_tour(problem: GtspProblem, tour: tuple[int, ...] | list[int]) -> None:
    """Raise ValueError unless the tour visits exactly one node of every cluster."""
    cl = problem.cluster_of()
    seen = sorted(int(cl[v]) for v in tour)
    if seen != list(range(len(problem.clusters))):
        raise ValueError(f"tour does not visit every cluster exactly once: {list(tour)}")


def rotate_to_start(tour: list[int] | tuple[int, ...], problem: GtspProblem) -> tuple[int, ...]:
    """Rotate a closed tour so it starts at the node of the last single-node cluster (home) if
    there is one, else at its node of cluster 0."""
    tour = list(tour)
    cl = problem.cluster_of()
    singles = [c for c, nodes in enumerate(problem.clusters) if len(nodes) == 1]
    target = singles[-1] if singles else 0
    i = next(k for k, v in enumerate(tour) if cl[v] == target)
    return tuple(int(v) for v in tour[i:] + tour[:i])


def held_karp(problem: GtspProblem) -> tuple[tuple[int, ...], float]:
    """Exact GTSP by dynamic programming over (visited clusters, last node); small problems."""
    k = len(problem.clusters)
    if k > 12:
        raise ValueError(f"held_karp is for at most 12 clusters, got {k}")
    c = problem.cost
    if k == 1:
        best = min(problem.clusters[0], key=lambda v: float(c[v, v]))
        return (int(best),), float(c[best, best])
    start_cluster = 0
    best_cost = math.inf
    best_tour: tuple[int, ...] = ()
    others = list(range(1, k))
    for s in problem.clusters[start_cluster]:
        # dp[(mask, v)] = (cost, prev) for paths from s through clusters in mask ending at v
        dp: dict[tuple[int, int], tuple[float, int]] = {}
        for ci in others:
            for v in problem.clusters[ci]:
                dp[(1 << ci, v)] = (float(c[s, v]), s)
        for size in range(2, k):
            for combo in itertools.combinations(others, size):
                mask = sum(1 << ci for ci in combo)
                for ci in combo:
                    prev_mask = mask & ~(1 << ci)
                    for v in problem.clusters[ci]:
                        cand = (math.inf, -1)
                        for cj in combo:
                            if cj == ci:
                                continue
                            for u in problem.clusters[cj]:
                                val = dp[(prev_mask, u)][0] + float(c[u, v])
                                if val < cand[0]:
                                    cand = (val, u)
                        dp[(mask, v)] = cand
        full = sum(1 << ci for ci in others)
        for ci in others:
            for v in problem.clusters[ci]:
                val = dp[(full, v)][0] + float(c[v, s])
                if val < best_cost:
                    # reconstruct
                    seq = [v]
                    mask, cur = full, v
                    while True:
                        prev = dp[(mask, cur)][1]
                        if prev == s:
                            break
                        mask &= ~(1 << int(problem.cluster_of()[cur]))
                        seq.append(prev)
                        cur = prev
                    best_cost = val
                    best_tour = (int(s), *reversed(seq))
    return rotate_to_start(best_tour, problem), best_cost


def back_and_forth(problem: GtspProblem, n_segments: int) -> tuple[tuple[int, ...], float]:
    """The boustrophedon order: segments 0..n-1 across the field, alternating orientation.

    Both starting orientations are tried, and, with a home cluster, both sweep senses.
    """
    extra = [nodes[0] for nodes in problem.clusters[n_segments:]]
    best: tuple[tuple[int, ...], float] = ((), math.inf)
    for order in (range(n_segments), range(n_segments - 1, -1, -1)):
        for first in (0, 1):
            seq = [2 * i + ((first + j) % 2) for j, i in enumerate(order)]
            tour = tuple(extra + seq)
            cost = tour_cost(problem, tour)
            if cost < best[1]:
                best = (tour, cost)
    return rotate_to_start(best[0], problem), best[1]


@dataclass(frozen=True)
class AtspInstance:
    """Noon-Bean ATSP: integer matrix, the big-M added to every inter-cluster arc, the scale."""

    matrix: np.ndarray  # (N, N) int64
    big_m: int
    scale_per_unit: float


# Keep every arc, times LKH's internal PRECISION (100), inside a signed 32-bit int.
_MAX_ARC = 10_000_000


def noon_bean(problem: GtspProblem) -> AtspInstance:
    """Noon-Bean transformation of the GTSP to an ATSP with integer costs.

    Within each cluster the nodes are put on a zero-cost cycle v1 -> v2 -> ... -> v1; an arc from
    node u to a node w of another cluster gets the original cost of the arc from succ(u) (the
    node of u's cluster that the tour entered and so visited) to w, plus big-M, so an optimal
    ATSP tour visits every cluster's nodes consecutively. M is larger than any tour's total
    original cost, and costs are scaled to integers so that M stays well within int32.
    """
    n = problem.n_nodes
    k = len(problem.clusters)
    cl = problem.cluster_of()
    finite = problem.cost[cl[:, None] != cl[None, :]]
    max_cost = float(np.max(finite)) if finite.size else 1.0
    max_cost = max(max_cost, 1e-6)
    # big-M = (k + 1) * max_scaled + 1 and forbidden = 2 big-M + max must fit in _MAX_ARC.
    scale = (_MAX_ARC / (2.0 * (k + 2))) / max_cost
    scaled = np.rint(problem.cost * scale)
    max_scaled = int(np.max(scaled[cl[:, None] != cl[None, :]])) if finite.size else 1
    big_m = (k + 1) * max_scaled + 1
    forbidden = 2 * big_m + max_scaled
    succ = np.arange(n)
    for nodes in problem.clusters:
        for i, v in enumerate(nodes):
            succ[v] = nodes[(i + 1) % len(nodes)]
    out = np.full((n, n), forbidden, dtype=np.int64)
    other = cl[:, None] != cl[None, :]
    trans = scaled[succ, :] + big_m
    out[other] = trans[other].astype(np.int64)
    for nodes in problem.clusters:
        if len(nodes) > 1:
            for i, v in enumerate(nodes):
                out[v, nodes[(i + 1) % len(nodes)]] = 0
    np.fill_diagonal(out, 0)
    return AtspInstance(matrix=out, big_m=big_m, scale_per_unit=scale)


def gtsp_from_atsp_tour(problem: GtspProblem, atsp_tour: list[int]) -> tuple[int, ...]:
    """Read the GTSP tour back: the node through which each cluster was entered."""
    cl = problem.cluster_of()
    t = list(atsp_tour)
    if len(t) > 1 and t[0] == t[-1]:
        t = t[:-1]
    n = len(t)
    if n != problem.n_nodes or sorted(t) != list(range(n)):
        raise ValueError("solver returned a tour that is not a permutation of the ATSP nodes")
    visited = [t[i] for i in range(n) if cl[t[i]] != cl[t[i - 1]]]
    if len(visited) != len(problem.clusters) and len(problem.clusters) > 1:
        raise ValueError("solver tour does not visit the clusters consecutively")
    if len(problem.clusters) == 1:
        visited = [t[0]]
    tour = tuple(int(v) for v in visited)
    check_tour(problem, tour)
    return rotate_to_start(tour, problem)
