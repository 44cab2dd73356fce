"""Timing of planner.geometry.obstacles queries and planner.curves.lift profiles (thesis 4.3, 4.4).

Run: .venv/bin/python benchmarks/obstacles_lift_bench.py
Prints wall-clock figures; not a test.
"""

from __future__ import annotations

import math
import time

import numpy as np

from planner.curves.lift import lift_connection, lowest_profile, round_profile, thesis_envelope
from planner.geometry.obstacles import ObstacleField
from planner.mission import Obstacle


def _best(fn, repeat: int = 5) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    rng = np.random.default_rng(0)
    obstacles = []
    for _ in range(10):
        cx, cy = rng.uniform(-500, 500, 2)
        ang = np.arange(6) * np.pi / 3 + rng.uniform(0, 0.8, 6)
        rad = rng.uniform(10, 40, 6)
        ring = tuple(zip(cx + rad * np.cos(ang), cy + rad * np.sin(ang), strict=True))
        obstacles.append(Obstacle(ring, float(rng.uniform(5, 40))))
    field = ObstacleField(tuple(obstacles), 5.0, 5.0)
    n = 1_000_000
    xyz = np.column_stack(
        [rng.uniform(-600, 600, n), rng.uniform(-600, 600, n), rng.uniform(0, 60, n)]
    )
    print(f"10 hexagon obstacles, {n:.0e} uniform points over 1.2 km x 1.2 km:")
    print(
        f"  required_alt_m        {_best(lambda: field.required_alt_m(xyz[:, 0], xyz[:, 1])):.3f} s"
    )
    print(f"  clearance_violations  {_best(lambda: field.clearance_violations(xyz)):.3f} s")
    print(f"  min_clearance_m       {_best(lambda: field.min_clearance_m(xyz), 3):.3f} s")

    c30 = math.radians(30)
    s = np.arange(0.0, 301.0)
    req = np.zeros_like(s)
    req[100:140] = 45.0
    t1 = _best(lambda: [lift_connection(100.0, s, req, 100.0, 20.0, c30, c30) for _ in range(1000)])
    print(f"lift_connection, 300 m maneuver at 1 m steps: {t1 / 1000 * 1e6:.0f} us per call")
    t1r = _best(
        lambda: [
            lift_connection(100.0, s, req, 100.0, 20.0, c30, c30, pull_up_radius_m=60.0)
            for _ in range(200)
        ]
    )
    print(
        f"  same with 60 m pull-up arcs: {t1r / 200 * 1e6:.0f} us per call "
        f"({t1r / 200 / (t1 / 1000):.1f} x)"
    )
    t2 = _best(lambda: [lowest_profile(s, req, c30, c30) for _ in range(1000)])
    print(f"lowest_profile, 301 samples: {t2 / 1000 * 1e6:.0f} us per call")
    t3 = _best(lambda: [thesis_envelope(s, req, c30, c30) for _ in range(100)])
    print(f"thesis_envelope (Python loop), 301 samples: {t3 / 100 * 1e6:.0f} us per call")
    big_s = np.cumsum(rng.uniform(0.5, 1.5, n))
    big_r = rng.uniform(0, 30, n)
    t4 = _best(lambda: lowest_profile(big_s, big_r, c30, c30))
    print(f"lowest_profile, 1e6 samples: {t4:.3f} s")
    tour_s = np.arange(0.0, 20000.0, 0.5)  # a 20 km tour at the planner's 0.5 m profile step
    tour_r = np.where((tour_s % 520.0) > 500.0, 27.0, 20.0)
    tour_f = lowest_profile(tour_s, tour_r, c30, c30)
    t5 = _best(lambda: round_profile(tour_s, tour_f, 60.0, c30, c30), 3)
    t5l = _best(lambda: lowest_profile(tour_s, tour_r, c30, c30), 3)
    print(
        f"round_profile, 20 km tour at 0.5 m (40 000 samples, R 60 m): {t5 * 1e3:.0f} ms "
        f"(lowest_profile {t5l * 1e3:.1f} ms, {t5 / t5l:.0f} x)"
    )
    batch = rng.uniform(0, 30, (1000, 301))
    tb = _best(lambda: lowest_profile(s, batch, c30, c30))
    print(f"lowest_profile, batch of 1000 x 301: {tb * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
