"""Timing of planner.curves.dubins.lengths_matrix (the planner's cost matrix) and the scalar paths.

Prints figures; not a test. Run: .venv/bin/python benchmarks/dubins_bench.py
"""

from __future__ import annotations

import time

import numpy as np

from planner.curves import dubins, dubins_airplane


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    rng = np.random.default_rng(0)
    n = 478  # 239 covering segments x 2 ends
    xy = rng.uniform(-1000.0, 1000.0, (n, 2))
    yaw = rng.uniform(-np.pi, np.pi, n)
    t = best_of(lambda: dubins.lengths_matrix(xy, yaw, xy, yaw, 40.0), 7)
    print(f"lengths_matrix {n}x{n}: {t * 1e3:.1f} ms best of 7 ({t / n / n * 1e9:.0f} ns/pair)")
    small = rng.uniform(-100.0, 100.0, (n, 2))  # every pair within reach of the CCC words
    t = best_of(lambda: dubins.lengths_matrix(small, yaw, small, yaw, 40.0), 7)
    print(f"lengths_matrix {n}x{n}, all pairs close: {t * 1e3:.1f} ms best of 7")
    m = 300
    pts = rng.uniform(-300.0, 300.0, (m, 4))
    yw = rng.uniform(-np.pi, np.pi, (m, 2))
    t0 = time.perf_counter()
    for i in range(m):
        dubins.shortest_path(pts[i, 0], pts[i, 1], yw[i, 0], pts[i, 2], pts[i, 3], yw[i, 1], 40.0)
    t = (time.perf_counter() - t0) / m
    print(f"scalar shortest_path: {t * 1e6:.0f} us per call; matrix is {t * n * n:.1f} s as a loop")
    z = rng.uniform(-300.0, 300.0, (m, 2))
    cases: dict[str, list[float]] = {"low": [], "medium": [], "high": []}
    for i in range(m):
        t0 = time.perf_counter()
        p = dubins_airplane.shortest_path(
            pts[i, 0], pts[i, 1], z[i, 0], yw[i, 0], pts[i, 2], pts[i, 3], z[i, 1], yw[i, 1],
            40.0, 0.25,
        )  # fmt: skip
        cases[p.case].append(time.perf_counter() - t0)
    for case, ts in cases.items():
        if ts:
            print(
                f"dubins_airplane.shortest_path {case:>6}: {len(ts):3d} calls, "
                f"median {np.median(ts) * 1e3:.2f} ms, max {max(ts) * 1e3:.1f} ms"
            )


if __name__ == "__main__":
    main()
