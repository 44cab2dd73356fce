"""The tour's altitude profile over the obstacles, and what it costs (thesis 4.3, 4.4).

The whole tour (segments and maneuvers end to end) is sampled; the required altitude at every
sample is the coverage altitude, or an obstacle's top plus the vertical clearance within its
horizontal clearance; `planner.curves.lift.lowest_profile` gives the lowest profile within the
climb and dive limits (thesis 4.3), rounded to the pull-up radius. `apply_profile` then reads
from the profile, exactly, the covering length lost on every segment (thesis eq. 4.7) and the
lifted maneuvers' 3D lengths and highest points.

Units: metres, ENU.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from planner.curves.lift import (
    drop_straight_knots,
    fill_connection_valleys,
    lowest_profile,
    round_profile,
    share_above,
)
from planner.curves.trajectory import Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.mission import Mission
from planner.result import PlannedManeuver, PlannedSegment

# Sample step of the tour's altitude profile (m); requirements are dilated by one sample.
PROFILE_STEP_M = 0.5
# Altitude above coverage altitude that counts as "not covering" (m).
ALT_TOL_M = 1e-3


def tour_profile(
    flat: Trajectory, obst: ObstacleField, mission: Mission
) -> tuple[np.ndarray, np.ndarray]:
    """The lowest altitude profile of the whole tour over the obstacles (thesis 4.3-4.4).

    Required altitude at every sample: the coverage altitude, or an obstacle's top plus the
    vertical clearance within its horizontal clearance. `lowest_profile` gives the lowest
    profile within the climb and dive limits; a closed tour is solved over three laps and the
    middle one kept, so the profile is periodic. Knots where the slope does not change are
    dropped.
    """
    step = min(mission.options.sample_step_m, PROFILE_STEP_M)
    s, x, y, _, _, prim = flat.ground_at(flat.sample_s(step))  # the altitude is to be found
    keep = np.concatenate([[True], np.diff(s) > 1e-9])
    s = s[keep]
    z_req = np.maximum(obst.required_alt_m(x[keep], y[keep]), mission.coverage_alt_m)
    z_req = connection_requirement(flat, prim.astype(np.int64)[keep], z_req)
    # s strictly increasing (samples kept 1e-9 apart), z_req finite: no checks over millions
    z = tour_lowest_profile(s, z_req, flat.closed, mission.airframe, check=False)
    return drop_straight_knots(s, z)


def tour_lowest_profile(
    x: np.ndarray,
    z_req: np.ndarray,
    closed: bool,
    af,
    round_x: np.ndarray | None = None,
    check: bool = True,
) -> np.ndarray:
    """`lowest_profile` along a tour parameterised by x (increasing), rounded to the airframe's
    pull-up radius (`round_profile`) when it has one, over `round_x` (another increasing
    parameter of the same samples, e.g. the true air distance; default x); a closed tour is
    solved over three laps and the middle one kept, so the profile is periodic. `check` False
    skips `lowest_profile`'s input checks (x built strictly increasing, z_req finite)."""
    rx = x if round_x is None else round_x
    if closed:
        lap, rlap = x[-1] - x[0], rx[-1] - rx[0]
        x3 = np.concatenate([x[:-1] - lap, x[:-1], x + lap])
        z3 = np.concatenate([z_req[:-1], z_req[:-1], z_req])
        zz = lowest_profile(x3, z3, af.max_climb_rad, af.max_dive_rad, check=check)
        if af.pull_up_radius_m > 0.0:
            r3 = np.concatenate([rx[:-1] - rlap, rx[:-1], rx + rlap])
            zz = round_profile(r3, zz, af.pull_up_radius_m, af.max_climb_rad, af.max_dive_rad)
        n = len(x) - 1
        return zz[n : 2 * n + 1]
    z = lowest_profile(x, z_req, af.max_climb_rad, af.max_dive_rad, check=check)
    if af.pull_up_radius_m > 0.0:
        z = round_profile(rx, z, af.pull_up_radius_m, af.max_climb_rad, af.max_dive_rad)
    return z


def connection_requirement(
    flat: Trajectory, primitive: np.ndarray, z_req: np.ndarray
) -> np.ndarray:
    """The tour's sampled requirement dilated to the samples' neighbours (`dilate`), then held
    level across every maneuver between its obstacle crossings (`fill_connection_valleys`).
    `primitive`: each sample's primitive index in `flat`."""
    z = dilate(z_req, wrap=flat.closed)
    cover = np.array([p.kind == "cover" for p in flat.primitives], dtype=bool)
    return fill_connection_valleys(z, cover[primitive], flat.closed)


def dilate(z_req: np.ndarray, wrap: bool) -> np.ndarray:
    """Each sample takes the requirement of its neighbours too, so the profile, linear between
    samples, is above a requirement that starts or ends between two samples."""
    if wrap:
        # samples 0 and -1 are the same point of a closed tour
        ring = z_req[:-1]
        out = np.maximum(ring, np.maximum(np.roll(ring, 1), np.roll(ring, -1)))
        return np.concatenate([out, out[:1]])
    out = z_req.copy()
    out[1:] = np.maximum(out[1:], z_req[:-1])
    out[:-1] = np.maximum(out[:-1], z_req[1:])
    return out


def apply_profile(
    traj: Trajectory,
    segs: list[PlannedSegment],
    mans: list[PlannedManeuver],
    z0: float,
    band_m: float = 0.0,
    slopes: tuple[float, float] | None = None,
) -> tuple[list[PlannedSegment], list[PlannedManeuver]]:
    """Covered lengths of the segments and lifted maneuvers, from the tour's profile, exactly:
    between the primitives' starts and the profile's knots z(s) is linear, so the length above
    coverage altitude (+ `band_m`, the camera's altitude band; with `slopes`, also what climbs
    or dives beyond the camera's tilt limit), the 3D length and the highest point of every
    primitive are closed-form."""
    thr = z0 + max(ALT_TOL_M, band_m)
    total = traj.length_m
    br = np.unique(
        np.concatenate([traj.s_start_m, np.clip(traj.alt_s_m, 0.0, total), [0.0, total]])
    )
    u, v = br[:-1], br[1:]
    keep = v - u > 1e-12
    u, v = u[keep], v[keep]
    zu = np.interp(u, traj.alt_s_m, traj.alt_z_m)
    zv = np.interp(v, traj.alt_s_m, traj.alt_z_m)
    prim = traj.primitive_index_at(0.5 * (u + v))
    # share of each linear piece above the threshold
    frac = share_above(zu, zv, thr, v - u, slopes)
    n_prim = len(traj.primitives)
    lost_per_prim = np.bincount(prim, weights=(v - u) * frac, minlength=n_prim)
    seg_pos = [i for i, p in enumerate(traj.primitives) if p.kind == "cover"]
    out_s = [
        dataclasses.replace(sg, covered_length_m=max(sg.length_m - float(lost_per_prim[pi]), 0.0))
        for sg, pi in zip(segs, seg_pos, strict=True)
    ]
    l3_per_prim = np.bincount(prim, weights=np.hypot(v - u, zv - zu), minlength=n_prim)
    zmax_per_prim = np.full(n_prim, -np.inf)
    np.maximum.at(zmax_per_prim, prim, np.maximum(zu, zv))
    out_m = []
    for mn, g in zip(mans, maneuver_groups(traj), strict=False):
        if not g:
            out_m.append(mn)
            continue
        zmax = float(zmax_per_prim[g].max())
        out_m.append(
            dataclasses.replace(
                mn,
                length_3d_m=float(l3_per_prim[g].sum()),
                lifted=zmax > z0 + ALT_TOL_M,
                max_alt_m=zmax,
            )
        )
    return out_s, out_m


def maneuver_groups(traj: Trajectory) -> list[list[int]]:
    """Primitive indices of each maneuver, in flying order (maneuvers of zero length: empty)."""
    groups: list[list[int]] = []
    cur: list[int] | None = None
    for i, p in enumerate(traj.primitives):
        if p.kind == "maneuver":
            if cur is None:
                cur = []
                groups.append(cur)
            cur.append(i)
        else:
            cur = None
    return groups
