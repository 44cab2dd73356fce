"""Route-solver benchmark: each GTSP backend's total tour length and time on the benchmark fields.

Fields as in plan_bench.py: 17 segments (500 m square, w = 30 m), 80 and 239 segments (1 km
and 3 km squares, w = 12.6 m); 40 m turn radius; sweep along x; closed tour. Total length = segment
lengths + Dubins maneuvers. Prints, per field and backend, the total, the solve time and the
ratio to the first backend (LKH when installed). With PyVRP installed (`pip install pyvrp`, MIT)
it is measured too, as a comparison only: depot = node 0, one required mutually exclusive client
group per other segment, stopped after the same wall time (so it is not reproducible).

    .venv/bin/python benchmarks/solver_bench.py [--runs 5] [--seed 1] [--time-limit 3]
"""

from __future__ import annotations

import argparse
import time
from importlib.util import find_spec

import numpy as np

from planner.geometry.segments import make_segments
from planner.routing.gtsp import GtspProblem, back_and_forth, check_tour, tour_cost
from planner.routing.solvers import available, get_solver
from planner.tour.still_air import cost_matrix_2d

FIELDS = [
    ("500 m square, w=30", 500.0, 30.0),
    ("1 km square, w=12.6", 1000.0, 12.6),
    ("3 km square, w=12.6", 3000.0, 12.6),
]
RADIUS_M = 40.0


def pyvrp_solve(problem: GtspProblem, time_limit_s: float, seed: int) -> tuple[int, ...]:
    """PyVRP (Wouda, Lan and Kool 2024) on the GTSP: node 0 is the depot, its partner dropped."""
    from pyvrp import Model
    from pyvrp.stop import MaxRuntime

    nodes = [0, *range(2, problem.n_nodes)]
    sub = problem.cost[np.ix_(nodes, nodes)]
    scaled = np.rint(sub * (1e9 / float(sub.max()))).astype(np.int64)
    m = Model()
    locs = [m.add_location(0.0, 0.0) for _ in nodes]
    depot = m.add_depot(locs[0])
    m.add_vehicle_type(1, start_depot=depot, end_depot=depot)
    at = {v: i for i, v in enumerate(nodes)}
    for members in problem.clusters[1:]:
        group = m.add_client_group(required=True)
        for v in members:
            m.add_client(locs[at[v]], required=False, group=group)
    for i in range(len(nodes)):
        for j in range(len(nodes)):
            if i != j:
                m.add_edge(locs[i], locs[j], distance=int(scaled[i, j]))
    res = m.solve(MaxRuntime(time_limit_s), seed=seed, display=False)
    route = res.best.routes()[0]
    return (0, *(nodes[a.idx + 1] for a in route if a.is_client()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=3.0)
    args = ap.parse_args()
    names = available()
    backends = [(n, get_solver(n)[1]) for n in names]
    if find_spec("pyvrp") is not None:
        backends.append(
            ("pyvrp", lambda p, runs, seed, time_limit_s: pyvrp_solve(p, time_limit_s, seed))
        )
    print(f"runs={args.runs} seed={args.seed} time_limit_s={args.time_limit}")
    print(
        f"{'field':20s} {'segs':>4s} {'backend':>8s} {'total m':>10s} {'turns m':>9s} "
        f"{'time s':>7s} {'ratio':>7s} {'b&f ratio':>9s}"
    )
    for label, side, w in FIELDS:
        field = np.array([(0.0, 0.0), (side, 0.0), (side, side), (0.0, side)])
        seg = make_segments(field, 0.0, w)
        cost, _ = cost_matrix_2d(seg, RADIUS_M, None)
        prob = GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(seg.n)))
        seg_m = float(seg.lengths_m.sum())
        _, bf = back_and_forth(prob, seg.n)
        ref = None
        for name, solve in backends:
            t0 = time.perf_counter()
            tour = solve(prob, runs=args.runs, seed=args.seed, time_limit_s=args.time_limit)
            dt = time.perf_counter() - t0
            check_tour(prob, tour)
            turns = tour_cost(prob, tour)
            total = seg_m + turns
            ref = total if ref is None else ref
            print(
                f"{label:20s} {seg.n:4d} {name:>8s} {total:10.1f} {turns:9.1f} {dt:7.2f} "
                f"{total / ref:7.4f} {total / (seg_m + bf):9.4f}"
            )


if __name__ == "__main__":
    main()
