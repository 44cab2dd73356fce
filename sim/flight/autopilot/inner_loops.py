"""Inner attitude loops: bank -> aileron, pitch -> elevator, yaw damper -> rudder.

Small classical laws in the style of PX4's fixed-wing attitude controllers (ecl_roll_controller,
ecl_pitch_controller; Beard and McLain 2012, "Small Unmanned Aircraft", sec. 6.1):

- Roll: aileron = k_p (phi_cmd - phi) + k_i int(phi_cmd - phi) - k_d p (PI on bank, damping on
  the body roll rate p). Aileron + rolls right, bank + right wing down, so the signs agree.
- Pitch: a pitch-angle loop commands a body pitch rate, q_cmd = cos(phi) (theta_cmd - theta) /
  tau_theta + q_turn, with the turn compensation of PX4's pitch controller (Euler kinematics
  theta_dot = q cos(phi) - r sin(phi) with the coordinated-turn yaw rate psi_dot = g tan(phi)/V):
  q_turn = cos(theta) sin(phi) psi_dot, the pitch rate a banked aircraft needs just to hold its
  pitch. Elevator = elevator_trim - (k_ff q_cmd + k_q (q_cmd - q) + k_i int(q_cmd - q)); the
  minus because elevator + is nose down.
- Yaw damper: rudder = k_r r_hp, r_hp the washed-out (high-passed) body yaw rate, so a steady
  turn rate is not opposed. Rudder + yaws left (JSBSim), r + is nose right, so + k_r opposes a
  yaw rate. On an airframe without rudder the command is simply unused.

All outputs are clamped to their normalised ranges; integrators freeze while saturated.
Controllers take `dt_s` explicitly. Units SI, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planner.constants import G_MPS2
from sim.flight.plant import AircraftState, Controls, controls_of


@dataclass(frozen=True)
class RollParams:
    """kp_per_rad [1/rad], ki_per_rad_s [1/(rad s)], kd_per_radps [s/rad]: aileron per bank
    error, per integrated bank error, per roll rate; i_max_norm [-]: integrator clamp (aileron
    units)."""

    kp_per_rad: float = 1.2
    ki_per_rad_s: float = 0.3
    kd_per_radps: float = 0.08
    i_max_norm: float = 0.2


@dataclass(frozen=True)
class PitchParams:
    """tau_theta_s [s]: pitch angle error -> rate command; q_max_radps [rad/s]: rate command
    limit; kff_per_radps [s/rad]: elevator per commanded rate (feed-forward);
    kq_per_radps [s/rad]: elevator per rate error; ki_per_rad [1/rad]: elevator per integrated
    rate error; i_max_norm [-]; elevator_trim_norm [-]: elevator of level cruise;
    turn_compensation [-]: 1 = full coordinated-turn pitch rate, 0 = none;
    airspeed_min_mps [m/s]: floor on V in the turn term."""

    tau_theta_s: float = 0.4
    q_max_radps: float = math.radians(60.0)
    kff_per_radps: float = 0.5
    kq_per_radps: float = 0.3
    ki_per_rad: float = 0.4
    i_max_norm: float = 0.3
    elevator_trim_norm: float = 0.0
    turn_compensation: float = 1.0
    airspeed_min_mps: float = 8.0


@dataclass(frozen=True)
class YawDamperParams:
    """kr_per_radps [s/rad]: rudder per washed-out yaw rate; washout_tau_s [s]."""

    kr_per_radps: float = 0.2
    washout_tau_s: float = 1.0


@dataclass(frozen=True)
class InnerLoopParams:
    roll: RollParams = field(default_factory=RollParams)
    pitch: PitchParams = field(default_factory=PitchParams)
    yaw: YawDamperParams = field(default_factory=YawDamperParams)


@dataclass(frozen=True)
class InnerLoopInput:
    """roll_cmd_rad, pitch_cmd_rad [rad]; roll_rad, pitch_rad [rad]; p_radps, q_radps,
    r_radps [rad/s] body rates; airspeed_mps [m/s]."""

    roll_cmd_rad: float
    pitch_cmd_rad: float
    roll_rad: float
    pitch_rad: float
    p_radps: float
    q_radps: float
    r_radps: float
    airspeed_mps: float


@dataclass(frozen=True)
class InnerLoopOutput:
    """aileron_norm, elevator_norm, rudder_norm [-1..1]; q_cmd_radps [rad/s]."""

    aileron_norm: float
    elevator_norm: float
    rudder_norm: float
    q_cmd_radps: float


_PHI_MAX_RAD = math.radians(80.0)  # the bank the turn compensation uses at most


class InnerLoops:
    """Roll, pitch and yaw-damper loops (state: two integrators, the washout filter)."""

    def __init__(self, params: InnerLoopParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        self.roll_i_norm = 0.0
        self.pitch_i_norm = 0.0
        self._r_lp_radps = 0.0
        self.q_cmd_radps = 0.0

    def update(self, dt_s: float, inp: InnerLoopInput) -> InnerLoopOutput:
        """One step from a record; `command` with the record's fields."""
        ail, elev, rud = self.command(
            dt_s,
            inp.roll_cmd_rad,
            inp.pitch_cmd_rad,
            inp.roll_rad,
            inp.pitch_rad,
            inp.p_radps,
            inp.q_radps,
            inp.r_radps,
            inp.airspeed_mps,
        )
        return InnerLoopOutput(
            aileron_norm=ail, elevator_norm=elev, rudder_norm=rud, q_cmd_radps=self.q_cmd_radps
        )

    def controls(
        self,
        dt_s: float,
        roll_cmd_rad: float,
        pitch_cmd_rad: float,
        throttle_norm: float,
        state: AircraftState,
        airspeed_mps: float,
    ) -> Controls:
        """One step from the aircraft's `state` to the plant's `Controls` (the throttle passed
        through): the call of both autopilots' per-step `controls`."""
        ail, elev, rud = self.command(
            dt_s,
            roll_cmd_rad,
            pitch_cmd_rad,
            state.roll_rad,
            state.pitch_rad,
            state.p_radps,
            state.q_radps,
            state.r_radps,
            airspeed_mps,
        )
        return controls_of(ail, elev, rud, throttle_norm)

    def command(
        self,
        dt_s: float,
        roll_cmd_rad: float,
        pitch_cmd_rad: float,
        roll_rad: float,
        pitch_rad: float,
        p_radps: float,
        q_radps: float,
        r_radps: float,
        airspeed_mps: float,
    ) -> tuple[float, float, float]:
        """One step (arguments as the fields of `InnerLoopInput`): (aileron, elevator, rudder)
        normalised; the pitch-rate command is kept as `q_cmd_radps`."""
        if dt_s <= 0.0:
            raise ValueError("dt_s must be positive")
        rp, pp, yp = self.params.roll, self.params.pitch, self.params.yaw
        # clamps and max written out as conditional expressions: this runs every guidance step.
        # Roll.
        e_phi = roll_cmd_rad - roll_rad
        ail_unc = rp.kp_per_rad * e_phi + self.roll_i_norm - rp.kd_per_radps * p_radps
        ail = -1.0 if ail_unc < -1.0 else 1.0 if ail_unc > 1.0 else ail_unc
        di = rp.ki_per_rad_s * e_phi * dt_s
        if not ((ail_unc >= 1.0 and di > 0) or (ail_unc <= -1.0 and di < 0)):
            v, lim = self.roll_i_norm + di, rp.i_max_norm
            self.roll_i_norm = -lim if v < -lim else lim if v > lim else v
        # Pitch (rate cascade with turn compensation).
        phi_max = _PHI_MAX_RAD
        phi = -phi_max if roll_rad < -phi_max else phi_max if roll_rad > phi_max else roll_rad
        v = pp.airspeed_min_mps if pp.airspeed_min_mps > airspeed_mps else airspeed_mps
        psi_dot = G_MPS2 * math.tan(phi) / v
        q_turn = pp.turn_compensation * math.cos(pitch_rad) * math.sin(phi) * psi_dot
        q_cmd = math.cos(phi) * (pitch_cmd_rad - pitch_rad) / pp.tau_theta_s + q_turn
        lim = pp.q_max_radps
        q_cmd = -lim if q_cmd < -lim else lim if q_cmd > lim else q_cmd
        e_q = q_cmd - q_radps
        nose_up = pp.kff_per_radps * q_cmd + pp.kq_per_radps * e_q + self.pitch_i_norm
        elev_unc = pp.elevator_trim_norm - nose_up
        elev = -1.0 if elev_unc < -1.0 else 1.0 if elev_unc > 1.0 else elev_unc
        dq = pp.ki_per_rad * e_q * dt_s  # + means more nose-up, i.e. more negative elevator
        if not ((elev_unc <= -1.0 and dq > 0) or (elev_unc >= 1.0 and dq < 0)):
            v, lim = self.pitch_i_norm + dq, pp.i_max_norm
            self.pitch_i_norm = -lim if v < -lim else lim if v > lim else v
        # Yaw damper: washout r_hp = r - lowpass(r).
        a = dt_s / (yp.washout_tau_s + dt_s)
        self._r_lp_radps += a * (r_radps - self._r_lp_radps)
        rud = yp.kr_per_radps * (r_radps - self._r_lp_radps)
        rud = -1.0 if rud < -1.0 else 1.0 if rud > 1.0 else rud
        self.q_cmd_radps = q_cmd
        return ail, elev, rud


def attitude_loop_properties(params: InnerLoopParams) -> dict[str, float]:
    """The gains of `params` as the JSBSim properties of the X8's AttitudeLoops channel
    (aircraft/x8/x8.xml), which runs these same laws at the FDM rate when the plant flies the
    attitude itself (`sim.flight.jsbsim_plant.JSBSimPlant.use_attitude_loops`)."""
    rp, pp, yp = params.roll, params.pitch, params.yaw
    return {
        "ap/roll-kp-per-rad": rp.kp_per_rad,
        "ap/roll-ki-per-rad-s": rp.ki_per_rad_s,
        "ap/roll-kd-per-radps": rp.kd_per_radps,
        "ap/roll-i-max-norm": rp.i_max_norm,
        "ap/pitch-tau-s": pp.tau_theta_s,
        "ap/pitch-q-max-radps": pp.q_max_radps,
        "ap/pitch-kff-per-radps": pp.kff_per_radps,
        "ap/pitch-kq-per-radps": pp.kq_per_radps,
        "ap/pitch-ki-per-rad": pp.ki_per_rad,
        "ap/pitch-i-max-norm": pp.i_max_norm,
        "ap/elevator-trim-norm": pp.elevator_trim_norm,
        "ap/turn-compensation": pp.turn_compensation,
        "ap/airspeed-min-mps": pp.airspeed_min_mps,
        "ap/yaw-kr-per-radps": yp.kr_per_radps,
        "ap/yaw-washout-tau-s": yp.washout_tau_s,
    }
