"""The load factor of a planned path, measured from its samples (part of `sim.evaluate.plan_check`).

Independent of the planner's code: from the sampled positions and altitudes alone, on a 2 m
grid of horizontal distance flown through the air (the ground distance in still air), it
measures the air heading's rate psi' = d psi / d sigma and the flight-path angle's rate
gamma' = d gamma / d flown, and the load factor of a point mass (Stevens, Lewis and Johnson,
"Aircraft Control and Simulation", 3rd ed., section 2.5):

    n = sqrt((V^2 cos^2(gamma) psi' / g)^2 + (cos(gamma) + V^2 gamma' / g)^2)

In a wind the air heading comes from the wind triangle of each sample interval (ground course,
ground speed Vg, wind w: air velocity = Vg t - w), so the turn term is the air-relative one the
aircraft flies, V times its turn rate.

The grid reads the planner's 0.5 m pull-up arcs at uneven samples with up to 10 % error in
gamma' (see plan_check's vertical-curvature tolerance), which is up to 0.05 g on the X8's
0.49 g pull-up: `LOAD_FACTOR_TOL_G`.
"""

from __future__ import annotations

import numpy as np

from planner.constants import G_MPS2

__all__ = [
    "LOAD_FACTOR_TOL_G",
    "check_load_factor",
    "flight_path_on_grid",
    "max_load_factor",
    "max_vertical_curvature_1pm",
    "wind_triangle",
]

LOAD_FACTOR_TOL_G = 0.05
GRID_M = 2.0


def wind_triangle(
    course_rad: np.ndarray, airspeed_mps: float, wx_mps: float, wy_mps: float
) -> tuple[np.ndarray, np.ndarray]:
    """Ground speed and air heading (rad) of flight along the ground courses `course_rad` at
    `airspeed_mps` in the wind (wx, wy): the air velocity V (cos psi, sin psi) plus the wind is
    along the course, Vg = w . t + sqrt(V^2 - (t x w)^2)."""
    tx, ty = np.cos(course_rad), np.sin(course_rad)
    along = wx_mps * tx + wy_mps * ty
    cross = tx * wy_mps - ty * wx_mps
    vg = along + np.sqrt(np.maximum(airspeed_mps * airspeed_mps - cross * cross, 0.0))
    return vg, np.arctan2(vg * ty - wy_mps, vg * tx - wx_mps)


def flight_path_on_grid(
    sig_m: np.ndarray, z_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """On a `GRID_M` grid u of the distance `sig_m` (increasing, from 0): u, the flight-path
    angle of each grid interval, and its rate per metre flown at the interior grid points
    (None for a path under three grid points)."""
    n_grid = int(sig_m[-1] // GRID_M) + 1
    if n_grid < 3:
        return None
    u = np.arange(n_grid) * GRID_M
    dz = np.diff(np.interp(u, sig_m, z_m))
    gamma = np.arctan2(dz, GRID_M)
    flown = np.hypot(GRID_M, dz)
    return u, gamma, np.diff(gamma) / (0.5 * (flown[:-1] + flown[1:]))


def max_vertical_curvature_1pm(
    s_m: np.ndarray, z_m: np.ndarray, vg_int: np.ndarray | None, airspeed_mps: float
) -> float:
    """Largest change of flight-path angle per metre flown, on the grid of the distance flown
    through the air (the ground distance when `vg_int`, the ground speed of each sample
    interval, is None)."""
    if s_m.size < 3:
        return 0.0
    ds = np.diff(s_m)
    if vg_int is not None:
        ds = ds * airspeed_mps / np.maximum(vg_int, 1e-9)
    grid = flight_path_on_grid(np.concatenate([[0.0], np.cumsum(ds)]), z_m)
    return 0.0 if grid is None else float(np.max(np.abs(grid[2])))


def max_load_factor(
    s_m: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    z_m: np.ndarray,
    airspeed_mps: float,
    wind_enu_mps: tuple[float, float] | None = None,
    with_pull_ups: bool = True,
) -> tuple[float, float, float]:
    """The largest load factor along the samples (g), and the (x, y) where it is reached.

    `s_m`: the samples' ground distance along the path (increasing), `z_m` their altitudes;
    `wind_enu_mps`: the air's velocity, None in still air. `with_pull_ups` False leaves the
    pull-up term out (gamma' = 0): a profile with sharp corners (the thesis's, no pull-up
    radius) has an unbounded one at every corner, and only its turns can be checked."""
    # (each array is let go once used: a 150 km tour's samples are 12 MB an array)
    ds = np.diff(s_m)
    if ds.size < 3:
        return 1.0, float(x_m[0]), float(y_m[0])
    psi = np.arctan2(np.diff(y_m), np.diff(x_m))  # the ground course, chi
    if wind_enu_mps is None:
        d_sig = ds
    else:
        vg, psi = wind_triangle(psi, airspeed_mps, *wind_enu_mps)
        d_sig = ds * airspeed_mps / np.maximum(vg, 1e-9)
        del vg
    del ds
    sig = np.concatenate([[0.0], np.cumsum(d_sig)])
    grid = flight_path_on_grid(sig, z_m)
    if grid is None:
        return 1.0, float(x_m[0]), float(y_m[0])
    u, gamma, gamma_rate = grid
    if not with_pull_ups:
        gamma_rate = np.zeros_like(gamma_rate)
    # air heading at the grid's interval midpoints, its rate at the interior grid points
    keep = d_sig > 1e-9
    del d_sig
    sig_mid = (0.5 * (sig[1:] + sig[:-1]))[keep]
    psi = psi[keep]
    psi_u = np.interp(0.5 * (u[1:] + u[:-1]), sig_mid, np.unwrap(psi))
    psi_rate = np.diff(psi_u) / GRID_M
    g = 0.5 * (gamma[1:] + gamma[:-1])
    v2 = airspeed_mps * airspeed_mps
    n = np.hypot(v2 * np.cos(g) ** 2 * psi_rate / G_MPS2, np.cos(g) + v2 * gamma_rate / G_MPS2)
    i = int(np.argmax(n))
    at = float(u[i + 1])
    return float(n[i]), float(np.interp(at, sig, x_m)), float(np.interp(at, sig, y_m))


def check_load_factor(
    s_m: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    z_m: np.ndarray,
    airspeed_mps: float,
    wind_enu_mps: tuple[float, float] | None,
    pull_up_radius_m: float,
    load_factor_max: float,
    problems: list[str],
) -> float:
    """`max_load_factor` of the samples (the pull-up term only with a pull-up radius), with a
    line in `problems` when it exceeds `load_factor_max` (> 0) by more than
    `LOAD_FACTOR_TOL_G`; 1.0 for a profile that is not finite (already a problem)."""
    if not np.all(np.isfinite(z_m)):
        return 1.0
    n, x, y = max_load_factor(
        s_m, x_m, y_m, z_m, airspeed_mps, wind_enu_mps, pull_up_radius_m > 0.0
    )
    if load_factor_max > 0.0 and n > load_factor_max + LOAD_FACTOR_TOL_G:
        problems.append(
            f"the turn and the pull-up at ({x:.1f}, {y:.1f}) need {n:.3g} g, above the "
            f"load-factor limit {load_factor_max:g} g"
        )
    return n
