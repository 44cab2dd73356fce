"""Planner benchmark: cost matrix, solve and whole-plan time; length against back-and-forth; the
route-solver backends against each other; and the same fields with obstacles.

Fields: 17 segments (500 m square, w = 30 m), 80 and 239 segments (1 km and 3 km squares,
w = 12.6 m); 40 m turn radius. Prints figures; it is not a pass/fail test. Times are CPU
seconds of this process (`time.process_time`), not wall time: the machine is shared, and a
loaded machine stretches wall time far more than CPU time. Targets (one core): 239 segments
planned end to end in under 3 s, the cost matrix in under 100 ms; the permissive backend within
0.5 % of LKH's total length; with 20 m obstacles on two sides, all edge directions: 239 segments
in under 10 s by the thesis's method (`headlands: never`), and with `headlands: auto` (every
inside/outside option per blocked side, screened by lower bounds, issue 21) 239 segments in
under 5 s and 80 in under 2 s.

The option screen is checked in the same run: every `headlands: auto` field is planned again
without it (`plan_convex(..., screen=False)`, every direction and option planned in full), and
the table prints that CPU time, the ratio of the two and whether the plans are the same (they
must be: the screen skips only options whose lower bound exceeds a cost already planned).
`/plain` is the CPU time over that of the same field's obstacle-free one-direction plan in the
first table, measured in the same process, so it holds on a loaded machine too: the 239-segment
targets, 5 s with obstacles and 3 s without, are a ratio of 1.67. The continuous-curvature
turns (`turns: continuous`, at the default 45 deg/s roll rate) against Dubins's on the same
fields, as ratios: cost matrix time, plan time, tour length; and in a 5 m/s crosswind (CC
trochoids against Dubins trochoids, the tour's cost in air-metres V t).

    .venv/bin/python benchmarks/plan_bench.py [--repeat 3] [--skip-obstacles] [--skip-plain]
        [--skip-turns]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from planner.geometry.segments import make_segments
from planner.methods.convex import plan_convex
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.routing.gtsp import GtspProblem, back_and_forth, tour_cost
from planner.routing.solvers import available, get_solver
from planner.tour.nodes import segment_nodes
from planner.tour.still_air import cost_matrix_2d, turn_sharpness
from planner.tour.wind import cost_matrix as wind_cost_matrix

FIELDS = [
    ("500 m square, w=30", 500.0, 30.0),
    ("1 km square, w=12.6", 1000.0, 12.6),
    ("3 km square, w=12.6", 3000.0, 12.6),
]
AF = Airframe(40.0, math.radians(30), math.radians(30))


def square(side: float) -> tuple[tuple[float, float], ...]:
    return ((0.0, 0.0), (side, 0.0), (side, side), (0.0, side))


def walls(side: float) -> tuple[Obstacle, ...]:
    """20 m tree lines 5 m beyond the west and east sides (across the passes at 0 deg)."""
    w = ((-35.0, -50.0), (-5.0, -50.0), (-5.0, side + 50), (-35.0, side + 50))
    e = ((side + 5, -50.0), (side + 35, -50.0), (side + 35, side + 50), (side + 5, side + 50))
    return (Obstacle(w, 20.0, "west"), Obstacle(e, 20.0, "east"))


def best_of(fn, repeat: int) -> tuple[float, object]:
    """The least CPU time (s) of `repeat` runs of fn, and its result."""
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        best = min(best, time.process_time() - t0)
    return best, out


def obstacle_mission(side: float, w: float, mode: str) -> Mission:
    """The square between two tree lines, every edge direction, headlands `mode`."""
    return Mission(
        square(side),
        AF,
        w,
        20.0,
        obstacles=walls(side),
        options=PlannerOptions(
            direction="edges", clearance_h_m=5.0, clearance_v_m=5.0, headlands=mode
        ),
    )


def same_plan(a, b) -> bool:
    """The same tour: primitives, altitude profile and cost."""
    ta, tb = a.trajectory, b.trajectory
    return (
        ta.primitives == tb.primitives
        and bool(np.array_equal(ta.alt_s_m, tb.alt_s_m))
        and bool(np.array_equal(ta.alt_z_m, tb.alt_z_m))
        and a.cost_m == b.cost_m
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-obstacles", action="store_true")
    ap.add_argument("--skip-turns", action="store_true")
    ap.add_argument("--skip-plain", action="store_true", help="no backend table (no /plain)")
    args = ap.parse_args()
    if not args.skip_turns:
        turns_table(args.repeat)
    backends = available()
    print(f"backends: {', '.join(backends)}; CPU s, best of {args.repeat} runs (solves: 1 run)")
    plain: dict[float, float] = {}
    if not args.skip_plain:
        plain = backend_table(backends, args.repeat)
    if args.skip_obstacles:
        return
    print("\nwith 20 m obstacles 5 m beyond the west and east sides, direction: edges")
    print(
        f"{'field':22s} {'headlands':>9s} {'segs':>5s} {'plan s':>7s} {'length m':>10s} "
        f"{'covered':>8s} {'planned':>7s} {'all s':>7s} {'/all':>6s} {'same':>5s} {'/plain':>7s}"
    )
    for label, side, w in FIELDS:
        for mode in ("never", "auto"):
            m = obstacle_mission(side, w, mode)
            t_plan, p = best_of(lambda mm=m: plan(mm), args.repeat if mode == "auto" else 1)
            n_opt = len(p.directions) + (len(p.headlands.options) - 1 if p.headlands else 0)
            row = (
                f"{label:22s} {mode:>9s} {len(p.segments):5d} {t_plan:7.2f} {p.length_m:10.1f} "
                f"{100 * p.covered_fraction:7.2f}% {n_opt:7d}"
            )
            if mode == "auto":
                t_all, q = best_of(lambda mm=m: plan_convex(mm, screen=False), 1)
                row += f" {t_all:7.2f} {t_plan / t_all:6.3f} {same_plan(p, q)!s:>5s}"
                if side in plain:
                    row += f" {t_plan / plain[side]:7.2f}"
            print(row, flush=True)


def backend_table(backends: list[str], repeat: int) -> dict[float, float]:
    """The obstacle-free table; returns each field's CPU plan time by the first backend."""
    print(
        f"{'field':22s} {'segs':>5s} {'matrix ms':>10s} {'backend':>8s} {'solve s':>8s} "
        f"{'plan s':>7s} {'length m':>10s} {'b&f m':>10s} {'/b&f':>7s} {'/lkh':>7s}"
    )
    plain: dict[float, float] = {}
    for label, side, w in FIELDS:
        seg = make_segments(square(side), 0.0, w)
        t_mat, (cost, _) = best_of(lambda s=seg: cost_matrix_2d(s, 40.0, None), repeat)
        prob = GtspProblem(cost, tuple((2 * i, 2 * i + 1) for i in range(seg.n)))
        _, bf = back_and_forth(prob, seg.n)
        seglen = float(seg.lengths_m.sum())
        ref = None
        for name in backends:
            _, solve = get_solver(name)
            t_solve, tour = best_of(lambda p=prob, f=solve: f(p, runs=5, seed=1), 1)
            m = Mission(
                square(side), AF, w, 20.0, options=PlannerOptions(direction=0.0, solver=name)
            )
            t_plan, p = best_of(lambda mm=m: plan(mm), 1)
            plain.setdefault(side, t_plan)
            total = seglen + tour_cost(prob, tour)
            ref = total if ref is None else ref
            print(
                f"{label:22s} {seg.n:5d} {t_mat * 1e3:10.1f} {name:>8s} {t_solve:8.2f} "
                f"{t_plan:7.2f} {p.length_m:10.1f} {seglen + bf:10.1f} "
                f"{p.length_m / (seglen + bf):7.4f} {total / ref:7.4f}"
            )
    return plain


def turns_table(repeat: int) -> None:
    """Continuous-curvature turns against Dubins's: matrix and plan time, tour length."""
    print("continuous-curvature turns / Dubins turns (direction 0, default solver)")
    print(
        f"{'field':22s} {'segs':>5s} {'matrix x':>9s} {'plan x':>7s} {'dubins m':>10s} "
        f"{'contin. m':>10s} {'length x':>9s}"
    )
    for label, side, w in FIELDS:
        seg = make_segments(square(side), 0.0, w)
        plans, times, mats = {}, {}, {}
        for turns in ("dubins", "continuous"):
            m = Mission(
                square(side), AF, w, 20.0, options=PlannerOptions(direction=0.0, turns=turns)
            )
            sigma = turn_sharpness(m)
            mats[turns], _ = best_of(
                lambda s=seg, sg=sigma: cost_matrix_2d(s, 40.0, None, sigma_1pm2=sg), repeat
            )
            times[turns], plans[turns] = best_of(lambda mm=m: plan(mm), 1)
        d, c = plans["dubins"].length_m, plans["continuous"].length_m
        print(
            f"{label:22s} {seg.n:5d} {mats['continuous'] / mats['dubins']:9.2f} "
            f"{times['continuous'] / times['dubins']:7.2f} {d:10.1f} {c:10.1f} {c / d:9.4f}"
        )
    wind_turns_rows(repeat)
    print()


def wind_turns_rows(repeat: int, wind=(0.0, -5.0)) -> None:
    """The same in a 5 m/s planning wind across the passes (CC trochoids, planner.curves.
    cc_trochoid, against Dubins trochoids): cost matrix (`planner.tour.wind.cost_matrix`) and plan
    time, and the
    tour's cost (air-metres V t) in place of its length. The 3 km field is left out (its CC time
    matrix alone takes minutes)."""
    for label, side, w in FIELDS[:2]:
        seg = make_segments(square(side), 0.0, w)
        nodes = segment_nodes(seg)
        plans, times, mats = {}, {}, {}
        for turns in ("dubins", "continuous"):
            opts = PlannerOptions(direction=0.0, turns=turns, wind_enu_mps=wind)
            m = Mission(square(side), AF, w, 20.0, options=opts)
            mats[turns], _ = best_of(
                lambda mm=m, s=seg, n=nodes: wind_cost_matrix(s, mm, n), repeat
            )
            times[turns], plans[turns] = best_of(lambda mm=m: plan(mm), 1)
        d, c = plans["dubins"].cost_m, plans["continuous"].cost_m
        print(
            f"{label + ', 5 m/s wind':22s} {seg.n:5d} {mats['continuous'] / mats['dubins']:9.2f} "
            f"{times['continuous'] / times['dubins']:7.2f} {d:10.1f} {c:10.1f} {c / d:9.4f}"
        )


if __name__ == "__main__":
    main()
