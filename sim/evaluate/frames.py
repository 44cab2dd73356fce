"""Camera poses at the trigger instants, from a flown log or from a planned trajectory.

A flown log gives the poses as flown (position and attitude interpolated to the trigger
instants, `sim.evaluate.trigger`). A planned trajectory gives them flown ideally, the
thesis's (000_1dbc527427ca7ccc, ch. 3 and sec. 5.3) coverage judged from what a camera would see.

Planned frames take the ideal attitude of a coordinated turn with no wind: bank
phi = -atan(V^2 kappa / g) (kappa + is a left turn, roll + is right wing down, so a left turn
has negative roll), pitch = the flight-path angle gamma plus the aircraft's level-cruise pitch
(its trim angle of attack, `pitch_trim_rad`; a body-fixed camera looks that much forward even
in level flight, and reaches the tilt limit that much earlier in a climb), yaw = the path's yaw,
with V the cruise airspeed along the 3D path (time advances by the 3D length over V).

In a steady wind W (the plan's, `wind_enu_mps`), the planned frames are those of the same ground
track flown at airspeed V through the moving air (issue 12: covering segments are flown along
the ground line crabbed into the wind): with t the track's direction and V_h = V cos(gamma_air)
the horizontal airspeed, the ground speed is V_g = W.t + sqrt(V_h^2 - (W x t)^2) (the wind
triangle), time advances by the horizontal length over V_g, the yaw is the air velocity's
direction (V_g t - W; the crab angle), and the bank is that of the turn rate the air-relative
path needs, phi = -atan(V_g^2 kappa / (g cos(crab))) (the ground track's lateral acceleration
is the part of the air-relative one at right angles to the ground velocity). The pitch follows
the AIR-relative flight-path angle (issue 25): the ground track's climb tan(gamma) is a vertical
speed V_g tan(gamma), so tan(gamma_air) = V_g tan(gamma) / V_h, shallower upwind and steeper
downwind than over the ground (V_h and V_g solved together, `_air_climb`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.constants import G_MPS2
from planner.curves.trajectory import Trajectory, TrajectorySamples
from planner.curves.trochoid import crab_heading, ground_speed
from sim.evaluate.trigger import Trigger, station_fires, track_distance_m, trigger_times
from sim.log.flightlog import FlightLog

# Horizontal sampling step when a whole Trajectory is given to evaluate_plan.
_PLAN_STEP_M = 1.0
# Fixed-point steps of the air-relative flight-path angle in a wind (at most; `_air_climb`).
_AIR_CLIMB_STEPS = 50


@dataclass(frozen=True, eq=False)
class Frames:
    """Camera poses at the trigger instants; every array has shape (N,). ENU metres, radians;
    roll + right wing down, pitch + nose up, yaw counter-clockwise from east (unwrapped)."""

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    yaw_rad: np.ndarray

    def __len__(self) -> int:
        return int(self.t_s.shape[0])


def _frames_from_track(
    t_s: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    z_m: np.ndarray,
    roll_rad: np.ndarray,
    pitch_rad: np.ndarray,
    yaw_rad: np.ndarray,
    trigger: Trigger,
    s_track_m: np.ndarray | None = None,
) -> Frames:
    """Frames at the trigger instants. With stations: a planned track (`s_track_m`, its
    samples' distance along the trajectory) fires at the stations' s, a flown one where it
    crosses them (`station_times`)."""
    if t_s.shape[0] < 2:
        raise ValueError("a track needs at least two samples to trigger frames")
    if np.any(np.diff(t_s) <= 0.0):
        raise ValueError("track times must be strictly increasing")
    st = trigger.stations
    s_m = track_distance_m(x_m, y_m)
    if st is None:
        tt = trigger_times(t_s, s_m, trigger)
    else:
        if s_track_m is not None:
            tt = np.interp(st.s_m, s_track_m, t_s)
            ends = np.array(
                [
                    (tt[st.pass_id == i].min(), tt[st.pass_id == i].max())
                    for i in np.unique(st.pass_id)
                ]
            ).reshape(-1, 2)
        else:
            tt, ends = station_fires(t_s, x_m, y_m, st)
        if st.between is not None:  # the timer (or odometer) keeps firing in the turns
            tb = trigger_times(t_s, s_m, st.between)
            on_pass = np.any(
                (tb[:, None] >= ends[None, :, 0]) & (tb[:, None] <= ends[None, :, 1]), 1
            )
            tt = np.sort(np.concatenate([tt, tb[~on_pass]]))

    def at(v: np.ndarray) -> np.ndarray:
        return np.interp(tt, t_s, v)

    return Frames(
        t_s=tt,
        x_m=at(x_m),
        y_m=at(y_m),
        z_m=at(z_m),
        roll_rad=at(np.unwrap(roll_rad)),
        pitch_rad=at(pitch_rad),
        yaw_rad=at(np.unwrap(yaw_rad)),
    )


def frames_from_log(log: FlightLog, trigger: Trigger) -> Frames:
    """Camera poses at the trigger instants of a flown log (linear interpolation; roll and yaw
    unwrapped first). Uses the ENU position (z above the flat ground) and the attitude. A
    trigger by stations fires where the flown track crosses them (`station_times`)."""
    return _frames_from_track(
        log.t_s,
        np.asarray(log.x_m, dtype=float),
        np.asarray(log.y_m, dtype=float),
        np.asarray(log.z_m, dtype=float),
        np.asarray(log.roll_rad, dtype=float),
        np.asarray(log.pitch_rad, dtype=float),
        np.asarray(log.yaw_rad, dtype=float),
        trigger,
    )


def _air_climb(v: float, gamma: np.ndarray, yaw: np.ndarray, wx: float, wy: float):
    """(V_h, V_g, gamma_air) of a ground track of course `yaw` climbing at the ground
    flight-path angle `gamma`, flown at airspeed v in the wind (module docstring): the vertical
    speed V_g tan(gamma) and the horizontal airspeed sqrt(v^2 - V_z^2) found together (fixed
    point, converged to 1e-12 rad within a few steps on slopes a survey flies)."""
    w_left = wy * np.cos(yaw) - wx * np.sin(yaw)
    tan_g = np.tan(gamma)
    gamma_air = gamma
    for _ in range(_AIR_CLIMB_STEPS):
        v_h = v * np.cos(gamma_air)
        if np.any(np.abs(w_left) >= v_h):
            raise ValueError(
                f"a wind of {math.hypot(wx, wy):.1f} m/s blows across the path at or above the "
                f"horizontal airspeed ({float(v_h.min()):.1f} m/s): the path cannot be flown"
            )
        vg = ground_speed(yaw, v_h, (wx, wy))
        if np.any(vg <= 0.0):
            raise ValueError(
                f"a wind of {math.hypot(wx, wy):.1f} m/s stops the aircraft on the path"
            )
        new = np.arctan(tan_g * vg / v_h)
        done = float(np.max(np.abs(new - gamma_air), initial=0.0)) < 1e-12
        gamma_air = new
        if done:
            break
    v_h = v * np.cos(gamma_air)
    return v_h, ground_speed(yaw, v_h, (wx, wy)), gamma_air


def frames_from_plan(
    samples_or_trajectory: TrajectorySamples | Trajectory,
    airspeed_mps: float,
    trigger: Trigger,
    pitch_trim_rad: float = 0.0,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
) -> Frames:
    """Camera poses at the trigger instants of a planned path flown ideally at `airspeed_mps`:
    bank from the curvature, pitch = flight-path angle + `pitch_trim_rad` (the level-cruise
    pitch), yaw = path yaw; in a steady wind (east, north m/s; the air's velocity) the ground
    speed, crab and bank of the wind triangle (module docstring)."""
    if not (math.isfinite(airspeed_mps) and airspeed_mps > 0.0):
        raise ValueError(f"airspeed_mps must be positive, got {airspeed_mps}")
    st = trigger.stations
    if isinstance(samples_or_trajectory, Trajectory):
        smp = samples_or_trajectory.sample(_PLAN_STEP_M)
        if st is not None:  # the stations are samples: their frames are not interpolated
            smp = samples_or_trajectory.sample_at(np.union1d(smp.s_m, st.s_m))
    elif st is not None:
        raise ValueError("a trigger by stations needs the planned Trajectory, not samples")
    elif isinstance(samples_or_trajectory, TrajectorySamples):
        smp = samples_or_trajectory
    else:
        raise ValueError("evaluate_plan needs a Trajectory or TrajectorySamples")
    x = np.asarray(smp.x_m, dtype=float)
    y = np.asarray(smp.y_m, dtype=float)
    z = np.asarray(smp.z_m, dtype=float)
    # Drop repeated samples (zero-length steps), then time = 3D length / airspeed.
    step = np.hypot(np.hypot(np.diff(x), np.diff(y)), np.diff(z))
    keep = np.concatenate([[True], step > 1e-9])
    x, y, z = x[keep], y[keep], z[keep]
    kappa = np.asarray(smp.curvature_1pm, dtype=float)[keep]
    if not (math.isfinite(pitch_trim_rad) and abs(pitch_trim_rad) < math.pi / 6):
        raise ValueError(f"pitch_trim_rad must be within +-30 deg, got {pitch_trim_rad}")
    gamma = np.asarray(smp.gamma_rad, dtype=float)[keep]
    pitch = gamma + pitch_trim_rad
    yaw = np.asarray(smp.yaw_rad, dtype=float)[keep]
    wx, wy = (float(w) for w in wind_enu_mps[:2])
    if not (math.isfinite(wx) and math.isfinite(wy)):
        raise ValueError(f"wind_enu_mps must be finite, got {wind_enu_mps}")
    if wx == 0.0 and wy == 0.0:
        t = np.concatenate([[0.0], np.cumsum(step[keep[1:]])]) / airspeed_mps
        roll = -np.arctan(airspeed_mps**2 * kappa / G_MPS2)
        return _frames_from_track(t, x, y, z, roll, pitch, yaw, trigger, smp.s_m[keep])
    v_h, vg, gamma_air = _air_climb(airspeed_mps, gamma, yaw, wx, wy)
    pitch = gamma_air + pitch_trim_rad
    dh = np.hypot(np.diff(x), np.diff(y))
    t = np.concatenate([[0.0], np.cumsum(dh / (0.5 * (vg[1:] + vg[:-1])))])
    head = crab_heading(yaw, v_h, (wx, wy))
    roll = -np.arctan(vg**2 * kappa / (G_MPS2 * np.cos(head - yaw)))
    return _frames_from_track(
        t, x, y, z, roll, pitch, np.unwrap(head), trigger, np.asarray(smp.s_m, dtype=float)[keep]
    )
