"""The mission-mode autopilot: a mission flown as ArduPlane's AUTO mode flies it.

Composition, at ArduPlane's rates (its scheduler: navigation at 10 Hz, speed and height at
50 Hz, attitude at the loop rate):
- `sim.flight.mission.executor` (AP_Mission and ArduPlane's waypoint logic) and
  `sim.flight.mission.ap_l1` (AP_L1_Control) every 1 / nav_rate_hz: the navigation roll
  atan(a / g) within ROLL_LIMIT_DEG, the altitude target of the glide slope and its slope;
- the roll demand shaped as ArduPlane's roll controller shapes it (its rate demand is the roll
  error over RLL2SRV_TCONST, so the roll follows a first-order lag of that time constant; our
  inner roll loop is faster, so the demand it gets is that lag's output);
- TECS (`sim.flight.autopilot.tecs`, Lambregts 1983) every guidance step, parameterised by
  ArduPlane's names where the meaning is the same: TECS_TIME_CONST, TECS_CLMB_MAX and
  TECS_SINK_MAX (as flight-path limits asin(rate / AIRSPEED_CRUISE)), TECS_SPDWEIGHT,
  PTCH_LIM_MAX_DEG / PTCH_LIM_MIN_DEG, TRIM_THROTTLE, THR_MIN / THR_MAX, AIRSPEED_CRUISE; its
  gains are the aircraft's own tuning (`sim.flight.autopilot.x8`);
- the inner loops of `sim.flight.autopilot.inner_loops` (the aircraft's, as on a tuned plane);
- the camera's distance trigger every guidance step.

The object offers what `sim.flight.loop.fly` reads of an autopilot: `controls(dt_s, state)`,
`point` (a `PathPoint` relative to the active leg: index = the active item's number, s_m the
planned distance flown along the legs, xtrack_m + left of the leg), `mode` ("mission"),
`bank_cmd_rad`, `pitch_cmd_rad`, `airspeed_cmd_mps`, `events`, `mission_primitive`, `t0_s`.
No monitors and no forced landing: ArduPlane has neither of ours.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

from sim.flight.autopilot.autopilot import AutopilotParams
from sim.flight.autopilot.inner_loops import InnerLoops
from sim.flight.autopilot.path_manager import PathPoint
from sim.flight.autopilot.tecs import TECS, TECSParams
from sim.flight.mission.ap_l1 import ApL1, L1Gains, bank_for_accel_rad
from sim.flight.mission.executor import LocalItem, MissionExecutor
from sim.flight.mission.params import ArduPlaneParams
from sim.flight.mission.terrain import TerrainGrid
from sim.flight.plant import AircraftState, Controls

NAV_RATE_HZ = 10.0


def tecs_params(p: ArduPlaneParams, base: TECSParams) -> TECSParams:
    """`base` (the aircraft's tuning) with the ArduPlane parameters that mean the same."""
    v = p.airspeed_cruise_mps
    return replace(
        base,
        time_const_s=p.tecs_time_const_s,
        climb_max_rad=math.asin(min(1.0, p.tecs_clmb_max_mps / v)),
        dive_max_rad=math.asin(min(1.0, max(p.tecs_sink_max_mps, 0.1) / v)),
        speed_weight=p.tecs_spdweight,
        pitch_max_rad=math.radians(p.ptch_lim_max_deg),
        pitch_min_rad=math.radians(p.ptch_lim_min_deg),
        throttle_cruise_norm=p.trim_throttle_pct / 100.0,
        throttle_min_norm=max(0.0, p.thr_min_pct / 100.0),
        throttle_max_norm=p.thr_max_pct / 100.0,
        # ArduPlane's throttle line from THR_MIN, not the harness's measured map
        throttle_map=None,
        speed_weight_at_floor=None,
    )


class MissionAutopilot:
    """Flies `items` (LocalItem) with ArduPlane's laws and `nav_params`; `base` gives the
    aircraft's own TECS gains and inner loops (`sim.flight.autopilot.x8.params_for`);
    `terrain` the terrain the vehicle knows, for terrain-relative items
    (`sim.flight.mission.terrain.vehicle_terrain`)."""

    mode = "mission"

    def __init__(
        self,
        items: Sequence[LocalItem],
        nav_params: ArduPlaneParams,
        base: AutopilotParams,
        *,
        nav_rate_hz: float = NAV_RATE_HZ,
        terrain: TerrainGrid | None = None,
    ) -> None:
        if not (math.isfinite(nav_rate_hz) and nav_rate_hz > 0.0):
            raise ValueError(f"nav_rate_hz must be positive, got {nav_rate_hz}")
        self.nav_params = nav_params
        self.l1 = ApL1(
            L1Gains(nav_params.navl1_period_s, nav_params.navl1_damping, nav_params.navl1_xtrack_i)
        )
        self.executor = MissionExecutor(items, nav_params, self.l1, terrain)
        self.tecs = TECS(tecs_params(nav_params, base.tecs))
        self.inner = InnerLoops(base.inner)
        self.nav_dt_s = 1.0 / nav_rate_hz
        self.roll_limit_rad = math.radians(nav_params.roll_limit_deg)
        self.nav_roll_rad = 0.0
        self.bank_cmd_rad = 0.0
        self.alt_cmd_m = 0.0
        self.gamma_cmd_rad = 0.0
        self.airspeed_cmd_mps = nav_params.airspeed_cruise_mps
        self.point: PathPoint | None = None
        self.mission_primitive = 0
        self.t0_s = 0.0
        self.started = False
        self.next_nav_t_s = 0.0

    @property
    def events(self) -> list[dict]:
        return self.executor.events

    @property
    def pitch_cmd_rad(self) -> float:
        return self.tecs.pitch_cmd_rad

    @property
    def photos(self) -> list[tuple[float, float, float]]:
        """(t_s since the flight's start, x_m, y_m) of every photo the mission took."""
        return [(t - self.t0_s, x, y) for t, x, y in self.executor.camera.photos]

    def _navigate(self, t_s: float, st: AircraftState) -> None:
        ex = self.executor
        tgt = ex.update(
            self.nav_dt_s, t_s, st.x_m, st.y_m, st.z_m, st.vx_mps, st.vy_mps, st.yaw_rad
        )
        if tgt is None:
            return
        a = self.l1.lat_accel_right_mps2
        self.nav_roll_rad = bank_for_accel_rad(a, self.roll_limit_rad)
        self.alt_cmd_m, self.gamma_cmd_rad = tgt.alt_m, tgt.gamma_rad
        self.airspeed_cmd_mps = tgt.airspeed_mps

    def _path_point(self) -> PathPoint:
        ex = self.executor
        tgt = ex.target
        if tgt is None:
            yaw = 0.0
            xy = (0.0, 0.0)
        elif tgt.kind == "leg":
            yaw = math.atan2(tgt.b_xy[1] - tgt.a_xy[1], tgt.b_xy[0] - tgt.a_xy[0])
            xy = tgt.b_xy
        else:
            yaw = 0.0
            xy = tgt.b_xy
        seq = ex.items[ex.nav_index].seq if ex.nav_index >= 0 else 0
        return PathPoint(
            index=seq,
            s_m=ex.done_m + ex.leg_along_m,
            s_local_m=ex.leg_along_m,
            xtrack_m=self.l1.xtrack_left_m,
            x_path_m=xy[0],
            y_path_m=xy[1],
            yaw_path_rad=yaw,
            curvature_1pm=0.0,
            alt_cmd_m=self.alt_cmd_m,
            gamma_cmd_rad=self.gamma_cmd_rad,
            finished=ex.finished,
        )

    def guide(self, dt_s: float, state: AircraftState) -> None:
        """One guidance step: navigation when due (every 1 / nav_rate_hz), TECS, the path point.
        The camera, the roll shaping and the attitude loops follow (`attitude_commands`)."""
        t = state.t_s
        if not self.started:
            self.executor.start(t, state.x_m, state.y_m, state.z_m)
            self.alt_cmd_m = state.z_m
            self.nav_roll_rad = self.bank_cmd_rad = state.roll_rad
            self.next_nav_t_s = t
            self.started = True
        if t >= self.next_nav_t_s - 1e-9:
            self._navigate(t, state)
            self.next_nav_t_s += self.nav_dt_s
            if self.next_nav_t_s <= t:
                self.next_nav_t_s = t + self.nav_dt_s
        vg = math.hypot(state.vx_mps, state.vy_mps)
        self.tecs.command(
            dt_s,
            state.z_m,
            state.vz_mps,
            state.airspeed_mps,
            vg,
            self.alt_cmd_m,
            self.gamma_cmd_rad,
            self.airspeed_cmd_mps,
        )
        self.point = self._path_point()

    def attitude_commands(
        self, dt_s: float, state: AircraftState
    ) -> tuple[float, float, float, float]:
        """One attitude step's demands: the camera's trigger, the roll demand shaped as
        ArduPlane's roll controller shapes it (over dt_s), TECS's pitch and throttle; (bank_cmd_rad,
        pitch_cmd_rad, throttle_norm, airspeed_mps)."""
        self.executor.camera.update(state.t_s, state.x_m, state.y_m, state.roll_rad)
        tau = self.nav_params.rll2srv_tconst_s
        self.bank_cmd_rad += (self.nav_roll_rad - self.bank_cmd_rad) * min(1.0, dt_s / tau)
        return (
            self.bank_cmd_rad,
            self.tecs.pitch_cmd_rad,
            self.tecs.throttle_norm,
            state.airspeed_mps,
        )

    def hold(self, dt_s: float, state: AircraftState) -> Controls:
        """The inner loops on `attitude_commands`."""
        bank, pitch, throttle, airspeed = self.attitude_commands(dt_s, state)
        return self.inner.controls(dt_s, bank, pitch, throttle, state, airspeed)

    def controls(self, dt_s: float, state: AircraftState) -> Controls:
        """One step of both: `guide`, then `hold`."""
        self.guide(dt_s, state)
        return self.hold(dt_s, state)
