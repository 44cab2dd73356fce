"""The closed flight loop: fly a planned trajectory on a plant under the autopilot, and log it.

Guidance (path manager, L1 after Park, Deyst and How 2004 eq. (1), TECS after Lambregts 1983;
see `sim.flight.autopilot`) runs at `guidance_rate_hz` (20 Hz by default); the plant runs at its
own `dt_s` and is stepped `round(1 / (guidance_rate_hz dt_s))` steps per guidance step. The
inner attitude loops run where the plant lets them (issue 22): a plant that flies them itself
(`use_attitude_loops`: JSBSim's X8, its AttitudeLoops channel in aircraft/x8/x8.xml, at the
FDM's 120 Hz) gets the bank, pitch, throttle and airspeed demands (`attitude_commands`) held
over the guidance step; otherwise (the point mass, or `attitude_in_plant=False`) the harness's
loops (`sim.flight.autopilot.inner_loops`, the same laws) turn them into surfaces at the
guidance rate and the surfaces are held. The log is sampled every
`round(guidance_rate_hz / log_rate_hz)` guidance steps.

End conditions, checked each guidance step in this order:
- "completed": the path manager has walked past the end of the last primitive (a closed tour
  is walked once, primitive by primitive, so it ends after the whole length);
- "landed": in the autopilot's glide mode (a motor failure, `sim.flight.autopilot.glide`), touchdown
  (z <= glide.touchdown_z_m) with a sink rate and a bank within the glide parameters' landing
  limits: a forced landing (beyond those limits the glide ends "crashed");
- "crashed": z <= 0 otherwise, a non-finite state, or the plant's own `crashed` attribute;
- "stalled": airspeed below `params.stall_airspeed_mps` for more than `params.stall_hold_s`;
- "timed_out": flight time reached `timeout_s` (None: `default_timeout_s`, 3 x length / cruise
  speed + 60 s);
- "interrupted": a KeyboardInterrupt (from the plant, the autopilot or `progress`) stops the
  flight; what was flown is returned, never lost.

Sensors: a plant that offers `sense(state)` (`sim.flight.faults.FaultyPlant`) gives the autopilot
the measured state (noise, bias; not the attitude, which the loops in the plant read true as
the harness's do); the log and the end conditions keep the true state.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from planner.curves.trajectory import Trajectory
from planner.curves.trochoid import crab_heading
from planner.geometry.obstacles import ObstacleField
from sim.flight.autopilot.autopilot import Autopilot, AutopilotParams
from sim.flight.autopilot.inner_loops import attitude_loop_properties
from sim.flight.autopilot.path_manager import PathPoint
from sim.flight.plant import AircraftState, Controls, Plant
from sim.log.flightlog import FLOAT_COLUMNS, INT_COLUMNS, FlightLog
from sim.testhooks import pause_at


class Guidance(Protocol):
    """What the loop reads of an autopilot: `Autopilot` (the harness's path follower) and
    `sim.flight.mission.autopilot.MissionAutopilot` (ArduPlane's AUTO mode) both offer it."""

    mode: str
    point: PathPoint | None
    mission_primitive: int
    airspeed_cmd_mps: float
    events: list[dict]
    t0_s: float

    @property
    def bank_cmd_rad(self) -> float: ...

    @property
    def pitch_cmd_rad(self) -> float: ...

    def guide(self, dt_s: float, state: AircraftState) -> None:
        """A guidance step: the commands `attitude_commands` then gives, and the path point."""

    def attitude_commands(
        self, dt_s: float, state: AircraftState
    ) -> tuple[float, float, float, float]:
        """(bank_cmd_rad, pitch_cmd_rad, throttle_norm, airspeed_mps) for the attitude loops."""
        ...

    def hold(self, dt_s: float, state: AircraftState) -> Controls:
        """The harness's inner loops on `attitude_commands`: the surfaces."""
        ...


FlightStatus = Literal["completed", "landed", "crashed", "stalled", "timed_out", "interrupted"]


@dataclass(frozen=True)
class FlightResult:
    """log: what was flown; status: how it ended; reason: a one-line explanation."""

    log: FlightLog
    status: FlightStatus
    reason: str


def _finite(st: AircraftState) -> bool:
    # A sum of floats is finite exactly when every term is (a NaN or an infinity propagates;
    # the terms are far too small to overflow).
    return math.isfinite(
        st.x_m + st.y_m + st.z_m + st.vx_mps + st.vy_mps + st.vz_mps + st.airspeed_mps
    )


def start_heading_rad(
    path_yaw_rad: float, airspeed_mps: float, wind_enu_mps: tuple[float, ...]
) -> float:
    """The heading whose ground track runs along `path_yaw_rad` at this airspeed in this steady
    wind (the velocity of the air, east and north): `planner.curves.trochoid.crab_heading`, the
    path's
    direction minus asin(W_left / V). The path's yaw when the crosswind is not below the
    airspeed (no heading holds the line)."""
    wx, wy = float(wind_enu_mps[0]), float(wind_enu_mps[1])
    w_left = wy * math.cos(path_yaw_rad) - wx * math.sin(path_yaw_rad)
    if not (airspeed_mps > 0.0 and abs(w_left) < airspeed_mps):
        return path_yaw_rad
    return float(crab_heading(path_yaw_rad, airspeed_mps, (wx, wy)))


def _landing(st: AircraftState, params: AutopilotParams) -> bool:
    g = params.glide
    return -st.vz_mps <= g.land_sink_max_mps and abs(st.roll_rad) <= g.land_bank_max_rad


def _end_condition(
    state: AircraftState,
    ap: Guidance,
    plant: Plant,
    params: AutopilotParams,
    t_s: float,
    low_speed_s: float,
    timeout_s: float,
) -> tuple[FlightStatus, str] | None:
    """How the flight ends at this guidance step (status, reason), checked in the order of the
    module docstring; None while it goes on."""
    pt = ap.point
    if pt.finished:
        return "completed", f"reached the end of the trajectory at {t_s:.2f} s"
    if not _finite(state):
        return "crashed", f"non-finite aircraft state at {t_s:.2f} s"
    if ap.mode == "glide" and state.z_m <= params.glide.touchdown_z_m:
        if _landing(state, params):
            status: FlightStatus = "landed"
            how = "forced landing"
        else:
            status = "crashed"
            how = "hit the ground gliding"
        reason = (
            f"{how} at {t_s:.2f} s at ({state.x_m:.0f}, {state.y_m:.0f}) m, sink "
            f"{-state.vz_mps:.1f} m/s, bank {math.degrees(abs(state.roll_rad)):.0f} deg, "
            f"{state.airspeed_mps:.1f} m/s"
        )
        return status, reason
    if state.z_m <= 0.0 or bool(getattr(plant, "crashed", False)):
        return "crashed", f"hit the ground at {t_s:.2f} s, s = {pt.s_m:.1f} m"
    if low_speed_s > params.stall_hold_s:
        reason = (
            f"airspeed below {params.stall_airspeed_mps:.1f} m/s for "
            f"{low_speed_s:.2f} s at {t_s:.2f} s"
        )
        return "stalled", reason
    if t_s >= timeout_s - 1e-9:  # the plant's clock is a sum of steps: 1.99999... is 2 s
        return "timed_out", f"flight time reached timeout_s = {timeout_s:.1f} s"
    return None


_COLUMNS = (*INT_COLUMNS, *FLOAT_COLUMNS)
_ROW = struct.Struct(f"{len(_COLUMNS)}d")  # one log row, native doubles as the array's


class LogRecorder:
    """The flight log's rows, recorded during `fly` into a preallocated (capacity, 28) float
    array, in `_COLUMNS` order (t_ns and primitive too: integers are exact in a double below
    2^53, 104 days of nanoseconds). A row is written whole into the array's memory by one
    `struct.pack_into` of its 28 doubles (a single C call, the same bytes as an array
    assignment of those values in half its time) before the row count moves on: a
    KeyboardInterrupt
    (Ctrl-C, or SIGTERM through the CLI's handler) is raised between bytecodes, never inside
    that call, so wherever it lands the rows counted are whole and the columns of equal
    length. (Appending column by column left a row half-written when the signal came between
    two appends, and the interrupted flight's log could not be saved.) A full buffer is copied
    into one twice its size, which replaces it in one assignment."""

    def __init__(self, capacity: int = 1024) -> None:
        """`capacity`: rows of room (`fly` gives a flight's to its timeout, within 65536;
        the pages of the buffer are untouched until written)."""
        self._buf = np.empty((max(int(capacity), 1), len(_COLUMNS)), dtype=float)
        self._n = 0

    def add(self, t_ns: int, st: AircraftState, ap: Guidance, c: Controls) -> None:
        """Record one row at flight time `t_ns` [ns]: the true state `st`, the autopilot's path
        point and commands, and the controls `c` sent to the plant."""
        pt = ap.point
        n = self._n
        if n == self._buf.shape[0]:
            bigger = np.empty((2 * n, len(_COLUMNS)), dtype=float)
            bigger[:n] = self._buf
            self._buf = bigger
        _ROW.pack_into(
            self._buf,  # C-contiguous: row n starts at n x 28 doubles
            n * _ROW.size,
            t_ns,
            # in glide mode: the mission primitive flown when the glide began
            pt.index if ap.mode == "mission" else ap.mission_primitive,
            st.x_m,
            st.y_m,
            st.z_m,
            st.lat_deg,
            st.lon_deg,
            st.alt_agl_m,
            st.roll_rad,
            st.pitch_rad,
            st.yaw_rad,
            st.airspeed_mps,
            math.hypot(st.vx_mps, st.vy_mps),
            st.vx_mps,
            st.vy_mps,
            st.vz_mps,
            c.throttle_norm,
            c.aileron_norm,
            c.elevator_norm,
            c.rudder_norm,
            pt.xtrack_m,
            st.z_m - pt.alt_cmd_m,
            pt.alt_cmd_m,
            ap.bank_cmd_rad,
            ap.pitch_cmd_rad,
            pt.yaw_path_rad,
            ap.airspeed_cmd_mps,
            pt.s_m,
        )
        self._n = n + 1

    def __len__(self) -> int:
        return self._n

    def log(self, meta: dict) -> FlightLog:
        """The rows recorded so far as a `FlightLog` (columns `FLOAT_COLUMNS`, `INT_COLUMNS`)."""
        table = self._buf[: self._n].T.copy()  # one contiguous column per row of the copy
        cols = {name: table[j] for j, name in enumerate(_COLUMNS)}
        for name in INT_COLUMNS:
            cols[name] = cols[name].astype(np.int64)
        return FlightLog.from_columns(cols, meta)


TIMEOUT_LENGTHS = 3.0  # the flight may take this many times the planned length at cruise
TIMEOUT_MARGIN_S = 60.0  # plus this, for the start, the trim and a slow last turn


def default_timeout_s(planned_length_m: float, airspeed_mps: float) -> float:
    """The flight's time limit when none is given: 3 x length / airspeed + 60 s.

    The one default of the project (the scenario's `sim.timeout_s` falls back to it too): three
    times the planned flight time leaves room for headwinds and slow recoveries, and a flight
    that takes longer is lost, not slow."""
    return TIMEOUT_LENGTHS * planned_length_m / airspeed_mps + TIMEOUT_MARGIN_S


def _start(plant: Plant, trajectory: Trajectory, params: AutopilotParams) -> AircraftState:
    """The plant reset as the aircraft arrives in steady flight: at the trajectory's start,
    crabbed into the wind along the path, at the cruise airspeed."""
    p0 = trajectory.primitives[0]
    v = params.cruise_airspeed_mps
    wind = getattr(plant, "wind_enu_mps", (0.0, 0.0))
    z = float(trajectory.altitude_at(0.0))
    return plant.reset(p0.x0_m, p0.y0_m, z, start_heading_rad(p0.yaw0_rad, v, wind), v)


def _step_counts(
    dt_s: float,
    guidance_rate_hz: float,
    log_rate_hz: float,
    timeout_s: float | None,
    length_m: float,
    params: AutopilotParams,
) -> tuple[int, int, float]:
    """`fly`'s arguments checked: plant steps per guidance step, guidance steps per log row,
    the timeout (`default_timeout_s` for None)."""
    if guidance_rate_hz <= 0.0 or log_rate_hz <= 0.0:
        raise ValueError("guidance_rate_hz and log_rate_hz must be positive")
    if log_rate_hz > guidance_rate_hz:
        raise ValueError("log_rate_hz must not exceed guidance_rate_hz")
    if dt_s <= 0.0:
        raise ValueError("plant.dt_s must be positive")
    n_sub = round(1.0 / (guidance_rate_hz * dt_s))
    if n_sub < 1:
        raise ValueError("guidance_rate_hz is faster than the plant rate 1/plant.dt_s")
    if timeout_s is not None and timeout_s <= 0.0:
        raise ValueError("timeout_s must be positive")
    if timeout_s is None:
        timeout_s = default_timeout_s(length_m, params.cruise_airspeed_mps)
    log_every = max(1, round(guidance_rate_hz / log_rate_hz))
    return n_sub, log_every, timeout_s


def fly(
    trajectory: Trajectory,
    plant: Plant,
    params: AutopilotParams,
    *,
    guidance_rate_hz: float = 20.0,
    log_rate_hz: float = 20.0,
    timeout_s: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    obstacles: ObstacleField | None = None,
    autopilot: Guidance | None = None,
    attitude_in_plant: bool = True,
) -> FlightResult:
    """Fly `trajectory` on `plant` and return the log and how the flight ended.

    `autopilot`: the guidance that flies it (default: the harness's `Autopilot` on
    `trajectory` with `params`); a mission autopilot flies its own items, and `trajectory` (its
    legs, `sim.flight.mission.items.mission_path`) then gives the start, the length for the
    default timeout and the progress. An autopilot with `photos` puts them in the log's
    ``meta["photos"]`` ([t_s, x_m, y_m] each).

    `progress(t_s, along_track_m)` is called at every log sample (it may raise
    KeyboardInterrupt to stop the flight). `alt_err_m` in the log is z - alt_cmd (+ above).
    `attitude_in_plant`: a plant that can fly the inner attitude loops itself
    (`use_attitude_loops`, JSBSim's X8 at its FDM rate) does, with `params.inner`'s gains,
    between guidance steps; False (or another plant): the harness's loops
    (`sim.flight.autopilot.inner_loops`) run at the guidance rate and the surfaces are held.
    `obstacles` (with their clearances) are what a forced landing must keep clear of. The
    autopilot's events (a sensor declared faulty, a motor failure) are in the log's
    ``meta["events"]``.
    """
    n_sub, log_every, timeout_s = _step_counts(
        plant.dt_s, guidance_rate_hz, log_rate_hz, timeout_s, trajectory.length_m, params
    )
    dt_g = n_sub * plant.dt_s
    ap: Guidance = Autopilot(params, trajectory, obstacles) if autopilot is None else autopilot
    in_plant = attitude_in_plant and hasattr(plant, "use_attitude_loops")
    if hasattr(plant, "use_attitude_loops"):
        gains = attitude_loop_properties(params.inner) if in_plant else None
        plant.use_attitude_loops(gains)  # type: ignore[attr-defined]
    rec = LogRecorder(min(int(timeout_s / (dt_g * log_every)) + 2, 1 << 16))  # to the timeout
    meta = {
        "guidance_rate_hz": 1.0 / dt_g,
        "attitude_loops": "plant" if in_plant else "harness",
        "log_rate_hz": 1.0 / (dt_g * log_every),
        "plant_dt_s": plant.dt_s,
        "trajectory_length_m": trajectory.length_m,
        "closed": bool(trajectory.closed),
    }
    status: FlightStatus = "timed_out"
    reason = f"flight time reached timeout_s = {timeout_s:.1f} s"
    sense = getattr(plant, "sense", None)
    try:
        state = _start(plant, trajectory, params)
        t0_s = state.t_s
        ap.t0_s = t0_s
        low_speed_s = 0.0
        k = 0
        # the per-step calls, looked up once
        guide, hold, step = ap.guide, ap.hold, plant.step
        attitude, step_attitude = ap.attitude_commands, getattr(plant, "step_attitude", None)
        stall_mps = params.stall_airspeed_mps
        demand = (0.0, 0.0, 0.0, 0.0)
        controls = None
        while True:
            t_s = state.t_s - t0_s
            seen = state if sense is None else sense(state)
            guide(dt_g, seen)
            if in_plant:
                demand = attitude(dt_g, seen)
            else:
                controls = hold(dt_g, seen)
            end = _end_condition(state, ap, plant, params, t_s, low_speed_s, timeout_s)
            ended = end is not None
            if ended:
                status, reason = end
            if ended or k % log_every == 0:
                # with the loops in the plant: the surfaces they last set, the throttle sent now
                sent = controls if controls is not None else plant.surfaces(demand[2])  # type: ignore[attr-defined]
                rec.add(round(t_s * 1e9), state, ap, sent)
                pause_at("flight-row")
                if progress is not None:
                    progress(t_s, ap.point.s_m)
            if ended:
                break
            state = step_attitude(*demand, n_sub) if in_plant else step(controls, n_sub)
            if state.airspeed_mps < stall_mps:
                low_speed_s += dt_g
            else:
                low_speed_s = 0.0
            k += 1
    except KeyboardInterrupt:
        status, reason = "interrupted", "KeyboardInterrupt"
    meta.update(status=status, reason=reason, events=list(ap.events))
    photos = getattr(ap, "photos", None)
    if photos is not None:
        meta["photos"] = [[round(t, 6), round(x, 4), round(y, 4)] for t, x, y in photos]
    return FlightResult(log=rec.log(meta), status=status, reason=reason)
