"""The cellular planner's altitude profile over terrain and obstacles (thesis 4.3, 4.4).

The altitude required along the tour is the terrain plus the coverage altitude, or an
obstacle's top (its height above the highest ground under it, plus the vertical clearance)
near it; `planner.tour.profile.tour_lowest_profile` gives the tour's profile within the climb
and dive limits (thesis 4.3), and the covering length flown above the required coverage
altitude (or pitched beyond the camera's tilt limit from straight down, as the evaluator
counts it: a climb up a slope steeper than tilt - cruise pitch too) is lost (thesis eq. 4.7).
Each segment says where: `PlannedSegment.above_band`, the stretches along the pass and the
largest height above the coverage altitude in each (plan.json, `skysweep plan`'s summary).
In a planning wind the climb limits are relative to the air (the profile over the air distance,
`planner.tour.wind.air_profile`, as the convex method's steady-wind model lifts over obstacles)
and the tilt limit is on the air-relative flight-path angle of each pass's course
(`planner.tour.wind.coverage_slopes_along`: tan(gamma_air) = (V_ground / V_air,h) tan(slope)).
Used by `planner.methods.cells`.

Units: metres, ENU.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planner.curves.lift import drop_straight_knots
from planner.curves.trajectory import Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.mission import Mission
from planner.tour import wind
from planner.tour.profile import (
    ALT_TOL_M,
    PROFILE_STEP_M,
    connection_requirement,
    maneuver_groups,
    tour_lowest_profile,
)


def coverage_alt_at(mission: Mission, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Altitude (ENU z) of the covering passes at each point: terrain plus coverage altitude."""
    if mission.terrain is None:
        return np.full(np.shape(x_m), mission.coverage_alt_m)
    return mission.terrain.height_m(x_m, y_m) + mission.coverage_alt_m


def terrain_tour_profile(
    flat: Trajectory, obst_abs: ObstacleField | None, m: Mission
) -> tuple[np.ndarray, np.ndarray]:
    """Lowest profile over the required altitude: terrain + h, obstacles' tops (thesis 4.3).
    `obst_abs`: the obstacles with their absolute tops (over the terrain), or None."""
    step = min(m.options.sample_step_m, PROFILE_STEP_M)
    smp = flat.sample(step)
    keep = np.concatenate([[True], np.diff(smp.s_m) > 1e-9])
    s = smp.s_m[keep]
    x, y = smp.x_m[keep], smp.y_m[keep]
    z_req = coverage_alt_at(m, x, y)
    if obst_abs is not None:
        z_req = np.maximum(z_req, obst_abs.required_alt_m(x, y))
    z_req = connection_requirement(flat, smp.primitive[keep], z_req)
    if wind.planning_wind(m) is not None:  # the climb limits relative to the air
        return wind.air_profile(flat, s, smp.yaw_rad[keep], z_req, m)
    z = tour_lowest_profile(s, z_req, flat.closed, m.airframe)
    return drop_straight_knots(s, z)


def apply_terrain_profile(traj: Trajectory, segs, mans, m: Mission):
    """Covered lengths (flown at the coverage altitude above the ground) and lifted maneuvers."""
    smp = traj.sample(0.25)
    z_cov = coverage_alt_at(m, smp.x_m, smp.y_m)
    tol = ALT_TOL_M
    if m.terrain is not None:
        # the profile lies on the requirement dilated by one profile sample
        # (`planner.tour.profile.dilate`)
        tol = 0.05 + math.tan(m.terrain.max_slope_rad()) * PROFILE_STEP_M * 1.01
    # covered: within the camera's altitude band (PlannerOptions.coverage_band_m) of it
    high = smp.z_m > z_cov + max(tol, m.options.coverage_band_m)
    ds = np.diff(smp.s_m)
    mid_high = high[:-1] | high[1:]
    slopes = _tilt_slopes(m, smp)
    if slopes is not None:  # pitched beyond the camera's tilt limit (from straight down, as
        # the evaluator counts it, `sim.evaluate.coverage`): over a slope too
        slope = np.diff(smp.z_m) / np.maximum(ds, 1e-12)
        mid_high |= (slope > slopes[0] + 1e-9) | (slope < -slopes[1] - 1e-9)
    seg_pos = [i for i, p in enumerate(traj.primitives) if p.kind == "cover"]
    out_s = []
    for sg, pi in zip(segs, seg_pos, strict=True):
        sel = smp.primitive[:-1] == pi
        lost = float(np.sum(ds[sel & mid_high]))
        above = _stretches(smp.s_m - traj.s_start_m[pi], smp.z_m - z_cov, sel & mid_high)
        z_here = smp.z_m[smp.primitive == pi]
        z_start = float(z_here[0]) if z_here.size else sg.start_xyz[2]
        z_end = float(z_here[-1]) if z_here.size else sg.end_xyz[2]
        out_s.append(
            dataclasses.replace(
                sg,
                start_xyz=(sg.start_xyz[0], sg.start_xyz[1], z_start),
                end_xyz=(sg.end_xyz[0], sg.end_xyz[1], z_end),
                covered_length_m=max(sg.length_m - lost, 0.0),
                above_band=above,
            )
        )
    out_m = []
    starts = traj.s_start_m
    for mn, g in zip(mans, maneuver_groups(traj), strict=False):
        if not g:
            out_m.append(mn)
            continue
        a, b = starts[g[0]], starts[g[-1] + 1]
        sel = (smp.s_m >= a) & (smp.s_m <= b)
        zs, ss = smp.z_m[sel], smp.s_m[sel]
        l3 = float(np.sum(np.hypot(np.diff(ss), np.diff(zs))))
        lifted = bool(np.any(zs > z_cov[sel] + tol))
        out_m.append(
            dataclasses.replace(mn, length_3d_m=l3, lifted=lifted, max_alt_m=float(zs.max()))
        )
    out_m.extend(mans[len(out_m) :])
    return out_s, out_m


def _tilt_slopes(m: Mission, smp):
    """The (climb, dive) slopes beyond the camera's tilt limit: the mission's in still air; in
    a wind per sample interval, on the AIR-relative flight-path angle of the interval's
    ground course (`planner.tour.wind.coverage_slopes_along`). None without a limit."""
    if wind.planning_wind(m) is None:
        return m.coverage_slopes()
    course = np.asarray(smp.yaw_rad, dtype=float)
    # an interval's course: its start's (the passes are straight, so one course each)
    return wind.coverage_slopes_along(m, course[:-1])


def _stretches(
    u_m: np.ndarray, excess_m: np.ndarray, lost: np.ndarray, join_m: float = 1.0
) -> tuple[tuple[float, float, float], ...]:
    """(from_m, to_m, largest excess) of the runs of `lost` sample intervals (interval k is
    [u_k, u_k+1]), runs less than `join_m` apart joined; rounded to centimetres."""
    idx = np.flatnonzero(lost)
    if idx.size == 0:
        return ()
    breaks = np.flatnonzero(u_m[idx[1:]] - u_m[idx[:-1] + 1] > join_m)
    firsts = np.concatenate([[idx[0]], idx[breaks + 1]])
    lasts = np.concatenate([idx[breaks], [idx[-1]]])
    return tuple(
        (
            round(float(u_m[a]), 2),
            round(float(u_m[b + 1]), 2),
            round(float(np.max(excess_m[a : b + 2])), 2),
        )
        for a, b in zip(firsts, lasts, strict=True)
    )
