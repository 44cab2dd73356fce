"""Benchmark of the coverage evaluator (sim.evaluate.coverage, footprints of thesis eq. 3.1 in
their pinhole form): a lawnmower over a 500 m x 500 m field, 17 passes 30 m apart at 20 m,
camera fov 74 deg across track (swath 30.1 m), frames at 2 Hz, 0.5 m raster.

Prints wall times (best of 3) for evaluate_log on a synthetic flown log (50 Hz, ideal attitude
plus seeded noise) and the first read of its gaps (their polygons, built then),
evaluate_plan on the trajectory, and evaluate_log with two obstacles next to
the field (occlusion cost). Run: .venv/bin/python benchmarks/eval_bench.py
"""

from __future__ import annotations

import math
import time

import numpy as np

from planner.constants import G_MPS2
from planner.curves.trajectory import Primitive, Trajectory
from planner.mission import CameraSpec, Obstacle
from sim.evaluate.coverage import CoverageSettings, evaluate_log, evaluate_plan
from sim.evaluate.trigger import Trigger, pass_stations, station_times
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog

FIELD = ((0.0, 0.0), (500.0, 0.0), (500.0, 500.0), (0.0, 500.0))
ALT_M = 20.0
SPACING_M = 30.0
AIRSPEED_MPS = 14.0
CAMERA = CameraSpec(fov_x_rad=math.radians(74.0), fov_y_rad=math.radians(50.0))
OBSTACLES = (
    Obstacle(((-15.0, 100.0), (-5.0, 100.0), (-5.0, 400.0), (-15.0, 400.0)), 10.0, "tree row"),
    Obstacle(((240.0, 502.0), (270.0, 502.0), (270.0, 520.0), (240.0, 520.0)), 30.0, "building"),
)


def lawnmower(n_passes: int = 17, width_m: float = 500.0) -> Trajectory:
    prims = []
    x_lo, x_hi, r = -20.0, width_m + 20.0, SPACING_M / 2.0
    for k in range(n_passes):
        y = 15.0 + SPACING_M * k
        east = k % 2 == 0
        x0, yaw = (x_lo, 0.0) if east else (x_hi, math.pi)
        prims.append(Primitive(x0, y, yaw, x_hi - x_lo, 0.0, "cover", k))
        if k < n_passes - 1:
            xe = x_hi if east else x_lo
            kappa = 1.0 / r if east else -1.0 / r
            prims.append(Primitive(xe, y, yaw, math.pi * r, kappa, "maneuver", k))
    length = sum(p.length_m for p in prims)
    return Trajectory(tuple(prims), np.array([0.0, length]), np.array([ALT_M, ALT_M]))


def flown_log(traj: Trajectory, rate_hz: float, rng: np.random.Generator) -> FlightLog:
    smp = traj.sample(AIRSPEED_MPS / rate_hz)
    n = smp.s_m.shape[0]
    t = smp.s_m / AIRSPEED_MPS
    cols = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    z = smp.z_m + rng.normal(0.0, 0.3, n)
    cols.update(
        x_m=smp.x_m + rng.normal(0.0, 0.2, n),
        y_m=smp.y_m + rng.normal(0.0, 0.2, n),
        z_m=z,
        alt_agl_m=z,
        roll_rad=-np.arctan(AIRSPEED_MPS**2 * smp.curvature_1pm / G_MPS2)
        + rng.normal(0.0, 0.02, n),
        pitch_rad=smp.gamma_rad + rng.normal(0.0, 0.02, n),
        yaw_rad=np.angle(np.exp(1j * smp.yaw_rad)),  # wrapped, as a real log would be
    )
    cols["t_ns"] = np.round(t * 1e9).astype(np.int64)
    cols["primitive"] = smp.primitive
    return FlightLog.from_columns(cols)


def best_of(fn, n: int = 3):
    best, out = math.inf, None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    traj = lawnmower()
    log = flown_log(traj, 50.0, np.random.default_rng(7))
    trig = Trigger(interval_s=0.5)
    print(f"trajectory {traj.length_m:.0f} m, flight {log.t_s[-1]:.0f} s, log {len(log)} rows")
    print(f"swath at {ALT_M:.0f} m: {CAMERA.swath_m(ALT_M):.2f} m, pass spacing {SPACING_M} m")

    t_log, res = best_of(lambda: evaluate_log(log, FIELD, CAMERA, trig, CoverageSettings(ALT_M)))
    t0 = time.perf_counter()
    gaps = res.gaps  # built at the first read
    t_gaps = time.perf_counter() - t0
    print(
        f"evaluate_log   : {t_log:6.3f} s  frames {res.n_frames} usable {res.n_usable_frames} "
        f"raster {res.count.shape[1]}x{res.count.shape[0]}  coverage {100 * res.coverage:.3f} % "
        f"gaps {len(gaps)} ({res.gap_area_m2:.1f} m2; their polygons at the first read "
        f"{t_gaps:.3f} s)"
    )
    t_plan, res_p = best_of(
        lambda: evaluate_plan(traj, AIRSPEED_MPS, FIELD, CAMERA, trig, CoverageSettings(ALT_M))
    )
    print(
        f"evaluate_plan  : {t_plan:6.3f} s  frames {res_p.n_frames} usable "
        f"{res_p.n_usable_frames}  coverage {100 * res_p.coverage:.3f} %"
    )
    t_obs, res_o = best_of(
        lambda: evaluate_log(log, FIELD, CAMERA, trig, CoverageSettings(ALT_M, obstacles=OBSTACLES))
    )
    print(
        f"with obstacles : {t_obs:6.3f} s  coverage {100 * res_o.coverage:.3f} %  "
        f"(occlusion cost x{t_obs / t_log:.2f})"
    )
    print(f"budget 2 s: evaluate_log uses {100 * t_log / 2.0:.0f} % of it")

    # a camera fired on the passes (camera.trigger_mode: passes)
    t_st, st = best_of(lambda: pass_stations(traj, trig, AIRSPEED_MPS, ALT_M))
    t_pl, res_s = best_of(
        lambda: evaluate_log(log, FIELD, CAMERA, Trigger(stations=st), CoverageSettings(ALT_M))
    )
    print(
        f"passes trigger : stations {t_st:6.3f} s ({len(st)} on {st.n_passes} passes), "
        f"evaluate_log {t_pl:6.3f} s (x{t_pl / t_log:.2f} the timer's)  coverage "
        f"{100 * res_s.coverage:.3f} %"
    )
    # firing the stations scales with passes x log rows: a 2 km square, 67 passes, 20 Hz
    big = lawnmower(67, 2000.0)
    big_log = flown_log(big, 20.0, np.random.default_rng(7))
    big_st = pass_stations(big, trig, AIRSPEED_MPS, ALT_M)
    t_big, fired = best_of(
        lambda: station_times(big_log.t_s, big_log.x_m, big_log.y_m, big_st), n=1
    )
    print(
        f"station_times  : {t_big:6.3f} s on a 2 km square ({big_st.n_passes} passes, "
        f"{len(big_log)} rows): {fired.size} of {len(big_st)} stations fired"
    )


if __name__ == "__main__":
    main()
