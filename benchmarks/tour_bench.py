"""Tour-quality benchmark (issue 21): the planner's solve against the best tour either backend
finds with ten times the budget.

Fields (closed tours, 40 m turn radius, the still-air GTSP of `planner.tour.still_air`): the
benchmark squares of plan_bench.py (17, 80 and 239 segments), a regular hexagon swept along an
edge, a square rotated by 30 degrees swept along its edge, and seeded random convex fields
(the hull of 7 to 12 random points, 300 to 900 m across, swath 15 to 35 m, swept along a random
edge). For each field it prints the total tour length (segments plus maneuvers) of

- `lkh` and `ortools`: each backend's own tour at the default budget (runs 5, seed 1);
- `solve:lkh`, `solve:ortools`, `solve:all`: what the planner makes of them
  (`planner.tour.solve.best_tour` with that solver: polish, iterated local search; "all"
  runs both backends and keeps the best; "auto", the default, is `solve:lkh` when elkai is
  installed);
- the reference: the best of both backends at ten times the budget (`effort` 10: ten times
  LKH's trials per run and OR-tools' search and guided-local-search work, ten times the time
  cap),

as ratios to the reference, and the time of each. Targets: the default solve within 0.1 % of
the reference on every field, `solve:ortools` (OR-tools without LKH) within 0.5 %.

    .venv/bin/python benchmarks/tour_bench.py [--random 12] [--skip-big]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
import shapely
from shapely.geometry import MultiPoint

from planner.geometry.segments import edge_directions_rad, make_segments
from planner.routing.gtsp import GtspProblem, check_tour, tour_cost
from planner.routing.solvers import available, get_solver
from planner.tour.solve import best_tour
from planner.tour.still_air import cost_matrix_2d

RADIUS_M = 40.0


def square(side: float) -> np.ndarray:
    return np.array([(0.0, 0.0), (side, 0.0), (side, side), (0.0, side)])


def hexagon(r_m: float) -> np.ndarray:
    a = np.arange(6) * math.pi / 3
    return np.column_stack([r_m * np.cos(a), r_m * np.sin(a)])


def rotated(xy: np.ndarray, deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return xy @ np.array([[c, s], [-s, c]])


def random_field(seed: int) -> tuple[np.ndarray, float, float]:
    rng = np.random.default_rng(seed)
    size = rng.uniform(300.0, 900.0)
    pts = rng.uniform(0.0, size, (int(rng.integers(7, 13)), 2))
    hull = shapely.geometry.polygon.orient(MultiPoint([tuple(p) for p in pts]).convex_hull, 1.0)
    xy = np.asarray(hull.exterior.coords)[:-1]
    dirs = edge_directions_rad(xy)
    return xy, float(dirs[int(rng.integers(len(dirs)))]), float(rng.uniform(15.0, 35.0))


def fields(n_random: int, big: bool) -> list[tuple[str, np.ndarray, float, float]]:
    out = [
        ("500 m square, w=30", square(500.0), 0.0, 30.0),
        ("1 km square, w=12.6", square(1000.0), 0.0, 12.6),
    ]
    if big:
        out.append(("3 km square, w=12.6", square(3000.0), 0.0, 12.6))
    out += [
        ("hexagon r=400, w=30", hexagon(400.0), 0.0, 30.0),
        ("hexagon r=600, w=20", hexagon(600.0), math.pi / 3, 20.0),
        ("square 800 rot 30, w=25", rotated(square(800.0), 30.0), math.radians(30.0), 25.0),
    ]
    for k in range(n_random):
        xy, yaw, w = random_field(k)
        out.append((f"random {k}, w={w:.0f}", xy, yaw, w))
    return out


def problem_of(xy: np.ndarray, yaw: float, w: float) -> tuple[GtspProblem, float]:
    seg = make_segments(xy, yaw, w)
    cost, _ = cost_matrix_2d(seg, RADIUS_M, None)
    return GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(seg.n))), float(
        seg.lengths_m.sum()
    )


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--random", type=int, default=12, help="random fields (default 12)")
    ap.add_argument("--skip-big", action="store_true", help="leave out the 239-segment field")
    args = ap.parse_args()
    names = available()
    print(f"backends: {', '.join(names)}; runs 5, seed 1; reference: best of both at effort 10")
    cols = (*names, *(f"solve:{n}" for n in (*names, "all")))
    print(
        f"{'field':26s} {'segs':>4s} {'ref m':>10s} "
        + " ".join(f"{n:>13s} {'s':>5s}" for n in cols)
        + f" {'ref s':>6s}"
    )
    worst = dict.fromkeys(cols, 1.0)
    for label, xy, yaw, w in fields(args.random, not args.skip_big):
        prob, seg_m = problem_of(xy, yaw, w)
        n_seg = len(prob.clusters)
        results = {}
        for n in names:
            solve = get_solver(n)[1]
            tour, dt = timed(lambda s=solve, p=prob: s(p, runs=5, seed=1, time_limit_s=3.0))
            check_tour(prob, tour)
            results[n] = (seg_m + tour_cost(prob, tour), dt)
        for n in (*names, "all"):
            (tour_c, _how), dt = timed(lambda p=prob, k=n_seg, s=n: best_tour(p, k, s, 5, 1, 3.0))
            check_tour(prob, tour_c[0])
            results[f"solve:{n}"] = (seg_m + tour_cost(prob, tour_c[0]), dt)
        t_ref = 0.0
        ref = math.inf
        for n in names:
            solve = get_solver(n)[1]
            tour, dt = timed(
                lambda s=solve, p=prob: s(p, runs=5, seed=1, time_limit_s=30.0, effort=10.0)
            )
            t_ref += dt
            ref = min(ref, seg_m + tour_cost(prob, tour))
        ref = min(ref, *(v[0] for v in results.values()))
        cells = []
        for n, (total, dt) in results.items():
            worst[n] = max(worst[n], total / ref)
            cells.append(f"{total / ref:13.5f} {dt:5.2f}")
        print(f"{label:26s} {n_seg:4d} {ref:10.1f} " + " ".join(cells) + f" {t_ref:6.1f}")
    print("worst ratio to the reference: " + ", ".join(f"{n} {v:.5f}" for n, v in worst.items()))


if __name__ == "__main__":
    main()
