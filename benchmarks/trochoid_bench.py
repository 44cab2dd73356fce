"""Timing of planner.curves.trochoid.times_matrix (the wind planner's GTSP time matrix), and of
its continuous-curvature analogue planner.curves.cc_trochoid.times_matrix.

McGee and Hedrick 2005 / Techy and Woolsey 2009 minimum-time paths in wind, per-word roots
vectorised with numpy; the CC lines give the ratio to the Dubins trochoids in the same run.
Prints figures and ratios; not a test.
Run: .venv/bin/python benchmarks/trochoid_bench.py
"""

from __future__ import annotations

import time

import numpy as np

from planner.curves import cc_trochoid, ccturns, dubins, trochoid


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
    t_d = best_of(lambda: dubins.lengths_matrix(xy, yaw, xy, yaw, 40.0), 3)
    print(f"dubins.lengths_matrix {n}x{n}: {t_d:.3f} s")
    sigma = ccturns.sharpness_1pm2(17.0, np.radians(45.0))  # the X8's roll rate
    t_cc = best_of(lambda: ccturns.lengths_matrix(xy, yaw, xy, yaw, 40.0, sigma), 3)
    print(f"ccturns.lengths_matrix {n}x{n}: {t_cc:.3f} s ({t_cc / t_d:.1f} x Dubins)")
    for w in ((0.0, 0.0), (3.0, 0.0), (0.0, -5.0), (-5.7, 5.7)):
        t = best_of(lambda w=w: trochoid.times_matrix(xy, yaw, xy, yaw, 17.0, 40.0, w), 2)
        print(f"trochoid.times_matrix {n}x{n} wind {w}: {t:.3f} s ({t / t_d:.1f} x Dubins)")
        # CC in the wind on the first 120 ends (its matrix of 478 takes minutes), against the
        # Dubins trochoids on the same ends in this run
        k = 120
        sub = (xy[:k], yaw[:k], xy[:k], yaw[:k])
        td = best_of(lambda w=w, e=sub: trochoid.times_matrix(*e, 17.0, 40.0, w), 2)
        tc = best_of(lambda w=w, e=sub: cc_trochoid.times_matrix(*e, 17.0, 40.0, sigma, w), 2)
        print(
            f"cc_trochoid.times_matrix {k}x{k} wind {w}: {tc:.3f} s "
            f"({tc / td:.1f} x the Dubins trochoids' {td:.3f} s)"
        )
    small = rng.uniform(-100.0, 100.0, (n, 2))  # every pair close: the hard cases
    t = best_of(lambda: trochoid.times_matrix(small, yaw, small, yaw, 17.0, 40.0, (0, -5)), 2)
    print(f"trochoid.times_matrix {n}x{n}, all pairs close, 5 m/s: {t:.3f} s")


if __name__ == "__main__":
    main()
