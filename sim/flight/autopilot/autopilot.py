"""The autopilot that flies a planned trajectory: path manager, L1 lateral guidance, TECS, and
the inner attitude loops, composed (`AutopilotParams`, `Autopilot`).

Lateral: Park, Deyst and How 2004, eq. (1) with curvature feed-forward (`sim.flight.autopilot.l1`).
Longitudinal: Lambregts 1983 total energy control as structured in PX4's TECS
(`sim.flight.autopilot.tecs`). Inner loops: `sim.flight.autopilot.inner_loops`. Path:
`sim.flight.autopilot.path_manager`. Monitors: `sim.flight.autopilot.monitors`; forced landing:
`sim.flight.autopilot.glide`.

`Autopilot.attitude(dt_s, state)` gives the attitude commands (bank, pitch, throttle) only, for
plants that take those; `Autopilot.update(dt_s, state)` adds the inner loops and returns control
surfaces for a `sim.flight.plant.Plant`; `Autopilot.controls(dt_s, state)` is the same step without
the detail records (the flight loop's per-step call). Defaults are for a ~3.4 kg flying wing
(Skywalker X8-like) at 17 m/s with a 40 m minimum turn radius and 30 degree climb/dive, tuned on
a point mass; the JSBSim X8's tuning is `X8_PARAMS`, fitted to a planner `Airframe` by
`params_for(airframe)` (`sim.flight.autopilot.x8`). See docs/autopilot.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from planner.curves.trajectory import Trajectory
from sim.flight.autopilot.glide import GlideParams, GlidePlan, plan_glide
from sim.flight.autopilot.inner_loops import (
    InnerLoopInput,
    InnerLoopOutput,
    InnerLoopParams,
    InnerLoops,
)
from sim.flight.autopilot.l1 import L1Controller, L1Output, L1Params
from sim.flight.autopilot.monitors import (
    AirspeedMonitor,
    AirspeedMonitorParams,
    ThrustMonitor,
    ThrustMonitorParams,
)
from sim.flight.autopilot.path_manager import PathManager, PathPoint
from sim.flight.autopilot.tecs import TECS, TECSOutput, TECSParams
from sim.flight.plant import AircraftState, Controls

if TYPE_CHECKING:
    from planner.geometry.obstacles import ObstacleField


@dataclass(frozen=True)
class AutopilotParams:
    """cruise_airspeed_mps [m/s]: airspeed demand and start speed; stall_airspeed_mps [m/s] and
    stall_hold_s [s]: `sim.flight.loop` declares a stall below that airspeed for longer than that;
    profile_lead_s [s]: TECS reads the altitude profile (z and planned gamma) this far ahead at
    the ground speed, so a climb starts as the planned ramp does, not a response lag after it;
    climb_lead_s [s] (None: profile_lead_s): the lead used instead where the profile ahead is
    not lower than here (climbs and level flight; descents keep profile_lead_s). On a profile
    rounded to a pull-up radius the full lead starts the climb early, out of the camera's
    altitude band before the plan leaves it (X8: 4.3 m early with 0.5 s, 4.2 m late with 0);
    "ahead" is the farther of the two reads; curvature_window_m [m] (0: none): TECS is fed the
    profile's vertical curvature d gamma / ds, its mean over +- this window about the point
    read (`PathManager.vertical_curvature_at`), for the pull-up feed-forward
    (`TECSParams.pitch_lead_s`, `alpha_per_g_rad`, `throttle_lead_s`);
    l1, tecs, inner: the nested law parameters; airspeed_monitor, thrust_monitor: the sensor
    cross-check and the motor-failure detector (`sim.flight.autopilot.monitors`); glide: the forced
    landing flown after a motor failure (`sim.flight.autopilot.glide`)."""

    cruise_airspeed_mps: float = 17.0
    stall_airspeed_mps: float = 10.0
    stall_hold_s: float = 1.0
    profile_lead_s: float = 0.5
    climb_lead_s: float | None = None
    curvature_window_m: float = 0.0
    l1: L1Params = field(default_factory=L1Params)
    tecs: TECSParams = field(default_factory=TECSParams)
    inner: InnerLoopParams = field(default_factory=InnerLoopParams)
    airspeed_monitor: AirspeedMonitorParams = field(default_factory=AirspeedMonitorParams)
    thrust_monitor: ThrustMonitorParams = field(default_factory=ThrustMonitorParams)
    glide: GlideParams = field(default_factory=GlideParams)

    def __post_init__(self) -> None:
        if self.cruise_airspeed_mps <= 0.0:
            raise ValueError("AutopilotParams cruise_airspeed_mps must be positive")
        for name in ("profile_lead_s", "climb_lead_s", "curvature_window_m"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"AutopilotParams {name} must be finite and >= 0, got {v}")
        if not 0.0 <= self.stall_airspeed_mps < self.cruise_airspeed_mps:
            raise ValueError("AutopilotParams stall_airspeed_mps must be in [0, cruise)")


@dataclass(frozen=True)
class AttitudeCommand:
    """bank_cmd_rad, pitch_cmd_rad [rad], throttle_norm [0..1], airspeed_cmd_mps [m/s];
    path: where the aircraft is on the trajectory; l1, tecs: the law outputs."""

    bank_cmd_rad: float
    pitch_cmd_rad: float
    throttle_norm: float
    airspeed_cmd_mps: float
    path: PathPoint
    l1: L1Output
    tecs: TECSOutput


@dataclass(frozen=True)
class AutopilotOutput:
    """controls: surfaces for the plant; attitude: the commands they track; inner: loop detail."""

    controls: Controls
    attitude: AttitudeCommand
    inner: InnerLoopOutput


class Autopilot:
    """Flies one trajectory: owns the path manager and the controllers' state.

    Modes: "mission" flies the trajectory; "glide" (after the thrust monitor declares a motor
    failure) flies the forced-landing path of `sim.flight.autopilot.glide`, chosen clear of
    `obstacles` (an `ObstacleField`; None: no obstacles known), with the pitch holding the
    best-glide airspeed and a flare near the ground. Every mode change and sensor verdict is
    appended to `events` (dicts with t_s, kind, detail)."""

    def __init__(
        self,
        params: AutopilotParams,
        trajectory: Trajectory,
        obstacles: ObstacleField | None = None,
    ) -> None:
        self.params = params
        self.path = PathManager(trajectory)
        l1p = params.l1
        if any(p.sharpness_1pm2 != 0.0 for p in trajectory.primitives):
            l1p = l1p.for_ramps()  # continuous curvature: follow the ramps, not lead steps
        self.l1 = L1Controller(l1p)
        self.tecs = TECS(params.tecs)
        self.inner = InnerLoops(params.inner)
        self.point: PathPoint | None = None
        self.obstacles = obstacles
        self.airspeed = AirspeedMonitor(params.airspeed_monitor)
        self.thrust = ThrustMonitor(params.thrust_monitor)
        self.mode = "mission"
        self.glide: GlidePlan | None = None
        self.mission_primitive = 0
        self.airspeed_cmd_mps = params.cruise_airspeed_mps
        self.airspeed_used_mps = 0.0
        self.events: list[dict] = []
        self.t0_s = 0.0  # plant time of the flight's start: events carry flight time

    @property
    def bank_cmd_rad(self) -> float:
        """The bank command of the last guidance step [rad] (+ right wing down)."""
        return self.l1.bank_cmd_rad

    @property
    def pitch_cmd_rad(self) -> float:
        """The pitch command of the last guidance step [rad] (+ nose up)."""
        return self.tecs.pitch_cmd_rad

    def _monitor(self, dt_s: float, state: AircraftState) -> float:
        """Run the monitors on this step's measurements; the airspeed to fly on."""
        mon = self.airspeed
        declared = mon.declared_at_s
        v = mon.update(
            state.t_s, state.airspeed_mps, state.vx_mps, state.vy_mps, state.vz_mps, state.yaw_rad
        )
        if declared is None and mon.declared_at_s is not None:
            we, wn = mon.wind_en_mps
            self.events.append(
                {
                    "t_s": state.t_s - self.t0_s,
                    "kind": "airspeed_bias",
                    "detail": (
                        f"airspeed sensor disagrees with GPS: bias {mon.bias_mps:+.1f} m/s "
                        f"(+-{mon.bias_std_mps:.2f}), wind ({we:.1f}, {wn:.1f}) m/s; flying on "
                        "the corrected airspeed"
                    ),
                }
            )
        if self.mode == "mission" and self.thrust.update(
            state.t_s,
            dt_s,
            self.tecs.throttle_norm,
            state.vz_mps,
            v,
            self.tecs.airspeed_rate_mps2,
        ):
            self._start_glide(state)
        return v

    def _start_glide(self, state: AircraftState) -> None:
        g = self.params.glide
        plan = plan_glide(state.x_m, state.y_m, state.z_m, state.yaw_rad, self.obstacles, g)
        self.glide = plan
        self.mode = "glide"
        self.mission_primitive = self.point.index if self.point is not None else 0
        self.path = PathManager(plan.trajectory)
        self.tecs.params = replace(
            self.tecs.params, speed_weight=2.0, throttle_min_norm=0.0, throttle_max_norm=0.0
        )
        self.airspeed_cmd_mps = g.airspeed_mps
        self.tecs.pitch_i_rad = self.tecs.throttle_i_norm = 0.0
        tx, ty = plan.touchdown_xy
        self.events.append(
            {
                "t_s": state.t_s - self.t0_s,
                "kind": "motor_failure",
                "detail": (
                    f"no thrust at full throttle (energy rate {self.thrust.ste_rate_m2ps3:.0f} "
                    f"m^2/s^3): gliding from z = {state.z_m:.1f} m, turn "
                    f"{math.degrees(plan.turn_rad):+.0f} deg to a touchdown near "
                    f"({tx:.0f}, {ty:.0f}), "
                    + (
                        f"clear of the obstacles (min {plan.min_clearance_m:.1f} m)"
                        if plan.clear
                        else "NO clear glide path: the least bad one"
                    )
                ),
            }
        )

    def _guidance(self, dt_s: float, state: AircraftState) -> PathPoint:
        """Path, L1 and TECS for this guidance step; the commands are left in the controllers
        (`l1.bank_cmd_rad`, `tecs.pitch_cmd_rad`, `tecs.throttle_norm`)."""
        v_air = self._monitor(dt_s, state)
        self.airspeed_used_mps = v_air
        x, y, vx, vy = state.x_m, state.y_m, state.vx_mps, state.vy_mps
        path, l1, params = self.path, self.l1, self.params
        pt = path.update(x, y)
        s_m = pt.s_m
        vg = math.hypot(vx, vy)
        x_ref, y_ref, _ = path.pose_at(s_m + l1.reference_offset_m(vg, pt.xtrack_m))
        kappa_ff = path.curvature_at(s_m + l1.ff_lead_m(vg))
        l1.command(
            dt_s,
            x,
            y,
            vx,
            vy,
            pt.xtrack_m,
            pt.yaw_path_rad,
            pt.x_path_m,
            pt.y_path_m,
            x_ref,
            y_ref,
            kappa_ff,
        )
        lead = params.profile_lead_s
        alt_cmd, gamma_cmd = path.profile_at(s_m + lead * vg)
        climb_lead = params.climb_lead_s
        if climb_lead is not None and climb_lead != lead:
            # the profile here is the path point's (the same numbers as profile_at(s_m) short
            # of a closed tour's end), and is the climb lead's read when that lead is 0
            here = (pt.alt_cmd_m, pt.gamma_cmd_rad) if s_m < path.length_m else path.profile_at(s_m)
            s_c = s_m + climb_lead * vg
            z_c, g_c = here if s_c == s_m else path.profile_at(s_c)
            z_far = alt_cmd if lead > climb_lead else z_c
            if z_far >= here[0]:  # not descending ahead: the climb lead
                alt_cmd, gamma_cmd = z_c, g_c
                lead = climb_lead
        h = params.curvature_window_m
        kappa_v = path.vertical_curvature_at(s_m + lead * vg, h) if h > 0.0 else 0.0
        self.tecs.command(
            dt_s,
            state.z_m,
            state.vz_mps,
            v_air,
            vg,
            alt_cmd,
            gamma_cmd,
            self.airspeed_cmd_mps,
            kappa_v,
        )
        if self.mode == "glide" and state.z_m < params.glide.flare_agl_m:
            g = params.glide
            self.tecs.pitch_cmd_rad = g.flare_pitch_rad
            self.l1.bank_cmd_rad = max(
                -g.flare_bank_rad, min(g.flare_bank_rad, self.l1.bank_cmd_rad)
            )
        self.point = pt
        return pt

    def attitude(self, dt_s: float, state: AircraftState) -> AttitudeCommand:
        """Path, L1 and TECS: bank, pitch and throttle commands for this guidance step."""
        pt = self._guidance(dt_s, state)
        return AttitudeCommand(
            bank_cmd_rad=self.l1.bank_cmd_rad,
            pitch_cmd_rad=self.tecs.pitch_cmd_rad,
            throttle_norm=self.tecs.throttle_norm,
            airspeed_cmd_mps=self.airspeed_cmd_mps,
            path=pt,
            l1=self.l1.output(),
            tecs=self.tecs.output(),
        )

    def guide(self, dt_s: float, state: AircraftState) -> None:
        """One guidance step (path, L1, TECS): the commands `attitude_commands` gives are left in
        the controllers, the path point in `self.point`."""
        self._guidance(dt_s, state)

    def attitude_commands(
        self, dt_s: float, state: AircraftState
    ) -> tuple[float, float, float, float]:
        """What the attitude loops fly on: (bank_cmd_rad, pitch_cmd_rad, throttle_norm,
        airspeed_mps), the last guidance step's (the airspeed: the monitor's, for the turn
        compensation). Run in the plant when it flies them (`sim.flight.jsbsim_plant`), else by
        `hold`."""
        return (
            self.l1.bank_cmd_rad,
            self.tecs.pitch_cmd_rad,
            self.tecs.throttle_norm,
            self.airspeed_used_mps,
        )

    def hold(self, dt_s: float, state: AircraftState) -> Controls:
        """The inner loops (`sim.flight.autopilot.inner_loops`) on `attitude_commands`."""
        bank, pitch, throttle, airspeed = self.attitude_commands(dt_s, state)
        return self.inner.controls(dt_s, bank, pitch, throttle, state, airspeed)

    def controls(self, dt_s: float, state: AircraftState) -> Controls:
        """One guidance step to control surfaces, without the detail records of `update`:
        `guide`, then `hold`."""
        self._guidance(dt_s, state)
        return self.hold(dt_s, state)

    def update(self, dt_s: float, state: AircraftState) -> AutopilotOutput:
        """One guidance step: attitude commands, then the inner loops to control surfaces."""
        att = self.attitude(dt_s, state)
        inner = self.inner.update(
            dt_s,
            InnerLoopInput(
                roll_cmd_rad=att.bank_cmd_rad,
                pitch_cmd_rad=att.pitch_cmd_rad,
                roll_rad=state.roll_rad,
                pitch_rad=state.pitch_rad,
                p_radps=state.p_radps,
                q_radps=state.q_radps,
                r_radps=state.r_radps,
                airspeed_mps=self.airspeed_used_mps,
            ),
        )
        controls = Controls(
            aileron_norm=inner.aileron_norm,
            elevator_norm=inner.elevator_norm,
            rudder_norm=inner.rudder_norm,
            throttle_norm=att.throttle_norm,
        )
        return AutopilotOutput(controls=controls, attitude=att, inner=inner)
