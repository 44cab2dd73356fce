"""Point-mass fixed-wing plant for fast closed-loop tests of the guidance and energy laws.

Coordinated-turn point mass (Beard and McLain 2012, "Small Unmanned Aircraft", eq. 9.20 and
sec. 9.3): with airspeed V, air-relative yaw psi (= course through the air) and flight-path
angle gamma,
    psi_dot   = -eta_turn g tan(phi) / V            (ENU yaw, bank + right wing down)
    V_dot     = (T - D) / m - g sin(gamma)
    gamma_dot = (theta - alpha_eq(V, phi, gamma) - gamma) / tau_gamma
    position_dot = V (cos gamma cos psi, cos gamma sin psi, sin gamma) + wind_enu
with drag D = q S (C_D0 + k C_L^2), C_L = n m g / (q S), n = cos(gamma) / cos(phi), alpha_eq =
(C_L - C_L0) / C_Lalpha, thrust T = throttle T_static (1 - V / V_zero_thrust). `turn_efficiency`
below 1 models an airframe that turns less than atan(a/g) promises (sideslip side force), the
steady outward offset on 40 m arcs described in shared/JSBSIM-NOTES.md.

Two entry points:
- `PointMass.step_attitude(bank_cmd, pitch_cmd, throttle)`: first-order bank (rate-limited) and
  pitch responses to attitude commands, for testing L1 and TECS alone.
- `PointMassPlant` (the `sim.flight.plant.Plant` protocol): surfaces drive body rates through first
  order lags (aileron -> p, elevator -> q, elevator + nose down, with a trim offset), and the
  attitude follows from Euler kinematics theta_dot = q cos(phi) - r sin(phi) with the
  coordinated-turn r, so the pitch loop's turn compensation matters. Rudder is ignored (a
  flying wing).

Explicit Euler at `dt_s`. Geodetic position: flat-earth offsets from (lat0_deg, lon0_deg).
Units SI, radians, ENU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from planner.constants import G_MPS2
from sim.flight.plant import AircraftState, Controls

R_EARTH_M = 6_378_137.0


@dataclass(frozen=True)
class PointMassParams:
    """mass_kg [kg], wing_area_m2 [m^2], rho_kgpm3 [kg/m^3]; cd0 [-], k_induced [-]; cl0 [-],
    cl_alpha_1prad [1/rad]; thrust_static_n [N], thrust_zero_speed_mps [m/s];
    bank_tau_s [s], bank_rate_max_radps [rad/s], pitch_tau_s [s] (attitude-command entry);
    gamma_tau_s [s]: flight-path lag behind pitch; turn_efficiency [-];
    wind_enu_mps [m/s]: steady wind (x east, y north, z up), the velocity of the air;
    roll_rate_per_aileron_radps, roll_rate_tau_s, pitch_rate_per_elevator_radps,
    pitch_rate_tau_s, elevator_trim_norm (surface entry); dt_s [s]; lat0_deg, lon0_deg [deg]."""

    mass_kg: float = 3.4
    wing_area_m2: float = 0.75
    rho_kgpm3: float = 1.225
    cd0: float = 0.02
    k_induced: float = 0.067
    cl0: float = 0.087
    cl_alpha_1prad: float = 4.0
    thrust_static_n: float = 40.0
    thrust_zero_speed_mps: float = 45.0
    bank_tau_s: float = 0.25
    bank_rate_max_radps: float = math.radians(120.0)
    pitch_tau_s: float = 0.25
    gamma_tau_s: float = 0.4
    turn_efficiency: float = 1.0
    wind_enu_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    roll_rate_per_aileron_radps: float = 3.0
    roll_rate_tau_s: float = 0.1
    pitch_rate_per_elevator_radps: float = 2.0
    pitch_rate_tau_s: float = 0.1
    elevator_trim_norm: float = -0.05
    dt_s: float = 1.0 / 120.0
    lat0_deg: float = 47.0
    lon0_deg: float = 8.0

    def __post_init__(self) -> None:
        if self.dt_s <= 0.0 or self.mass_kg <= 0.0 or self.wing_area_m2 <= 0.0:
            raise ValueError("PointMassParams dt_s, mass_kg and wing_area_m2 must be positive")
        if len(self.wind_enu_mps) != 3:
            raise ValueError("PointMassParams wind_enu_mps must have 3 components")


@dataclass(frozen=True)
class PointMassState:
    """t_s; x_m, y_m, z_m; airspeed_mps; yaw_rad (air-relative course, ENU); gamma_rad;
    roll_rad, pitch_rad; p_radps, q_radps (body rates, surface entry); throttle_norm."""

    t_s: float
    x_m: float
    y_m: float
    z_m: float
    airspeed_mps: float
    yaw_rad: float
    gamma_rad: float
    roll_rad: float
    pitch_rad: float
    p_radps: float = 0.0
    q_radps: float = 0.0
    throttle_norm: float = 0.0


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class PointMass:
    """The point-mass dynamics with an attitude-command entry point."""

    def __init__(self, params: PointMassParams | None = None) -> None:
        self.params = params or PointMassParams()
        self.dt_s = self.params.dt_s
        self.s: PointMassState | None = None

    # --- aerodynamics -------------------------------------------------------------------
    def _cl(self, v: float, gamma: float, phi: float) -> float:
        p = self.params
        qs = 0.5 * p.rho_kgpm3 * v * v * p.wing_area_m2
        n = math.cos(gamma) / max(math.cos(phi), 0.2)
        return n * p.mass_kg * G_MPS2 / max(qs, 1e-6)

    def alpha_eq_rad(self, v: float, gamma: float, phi: float) -> float:
        p = self.params
        return (self._cl(v, gamma, phi) - p.cl0) / p.cl_alpha_1prad

    def thrust_n(self, v: float, throttle: float) -> float:
        p = self.params
        return max(throttle, 0.0) * p.thrust_static_n * max(1.0 - v / p.thrust_zero_speed_mps, 0.0)

    def drag_n(self, v: float, gamma: float, phi: float) -> float:
        p = self.params
        cl = self._cl(v, gamma, phi)
        return 0.5 * p.rho_kgpm3 * v * v * p.wing_area_m2 * (p.cd0 + p.k_induced * cl * cl)

    def trim_throttle(self, v: float) -> float:
        """Throttle of steady level flight at airspeed v."""
        d = self.drag_n(v, 0.0, 0.0)
        t_full = self.thrust_n(v, 1.0)
        return min(max(d / t_full, 0.0), 1.0) if t_full > 0 else 1.0

    # --- state -------------------------------------------------------------------------
    def reset(
        self, x_m: float, y_m: float, z_m: float, yaw_rad: float, airspeed_mps: float
    ) -> AircraftState:
        """Trimmed level flight at this pose and airspeed."""
        if airspeed_mps <= 0.0:
            raise ValueError("airspeed_mps must be positive")
        alpha = self.alpha_eq_rad(airspeed_mps, 0.0, 0.0)
        self.s = PointMassState(
            t_s=0.0,
            x_m=x_m,
            y_m=y_m,
            z_m=z_m,
            airspeed_mps=airspeed_mps,
            yaw_rad=_wrap(yaw_rad),
            gamma_rad=0.0,
            roll_rad=0.0,
            pitch_rad=alpha,
            throttle_norm=self.trim_throttle(airspeed_mps),
        )
        return self.aircraft_state()

    @property
    def crashed(self) -> bool:
        return self.s is not None and self.s.z_m <= 0.0

    def _require(self) -> PointMassState:
        if self.s is None:
            raise ValueError("point mass not reset: call reset() first")
        return self.s

    def _turn_rate(self, v: float, phi: float) -> float:
        """ENU yaw rate of the coordinated turn (negative for a right bank)."""
        phi = max(-math.radians(80.0), min(math.radians(80.0), phi))
        return -self.params.turn_efficiency * G_MPS2 * math.tan(phi) / max(v, 1.0)

    def _advance(
        self,
        s: PointMassState,
        roll: float,
        pitch: float,
        throttle: float,
        p_radps: float,
        q_radps: float,
    ) -> PointMassState:
        """Translational dynamics over one dt with the attitude already updated."""
        prm = self.params
        dt = prm.dt_s
        v, gam, psi = s.airspeed_mps, s.gamma_rad, s.yaw_rad
        thr = min(max(throttle, 0.0), 1.0)
        vdot = (
            self.thrust_n(v, thr) - self.drag_n(v, gam, roll)
        ) / prm.mass_kg - G_MPS2 * math.sin(gam)
        gdot = (pitch - self.alpha_eq_rad(v, gam, roll) - gam) / prm.gamma_tau_s
        psidot = self._turn_rate(v, roll)
        wx, wy, wz = prm.wind_enu_mps
        return PointMassState(
            t_s=s.t_s + dt,
            x_m=s.x_m + dt * (v * math.cos(gam) * math.cos(psi) + wx),
            y_m=s.y_m + dt * (v * math.cos(gam) * math.sin(psi) + wy),
            z_m=s.z_m + dt * (v * math.sin(gam) + wz),
            airspeed_mps=max(v + dt * vdot, 0.5),
            yaw_rad=_wrap(psi + dt * psidot),
            gamma_rad=max(-1.4, min(1.4, gam + dt * gdot)),
            roll_rad=roll,
            pitch_rad=pitch,
            p_radps=p_radps,
            q_radps=q_radps,
            throttle_norm=thr,
        )

    def step_attitude(
        self, bank_cmd_rad: float, pitch_cmd_rad: float, throttle_norm: float, n_steps: int = 1
    ) -> AircraftState:
        """Hold attitude commands for n_steps of dt_s: first-order, rate-limited bank and
        first-order pitch toward the commands."""
        prm = self.params
        dt = prm.dt_s
        for _ in range(n_steps):
            s = self._require()
            dphi = (bank_cmd_rad - s.roll_rad) / prm.bank_tau_s
            dphi = max(-prm.bank_rate_max_radps, min(prm.bank_rate_max_radps, dphi))
            dth = (pitch_cmd_rad - s.pitch_rad) / prm.pitch_tau_s
            roll = s.roll_rad + dt * dphi
            pitch = s.pitch_rad + dt * dth
            # Body rates consistent with the Euler rates and the coordinated-turn yaw rate.
            r = -self._turn_rate(s.airspeed_mps, roll) * math.cos(pitch) * math.cos(roll)
            q = (dth + r * math.sin(roll)) / max(math.cos(roll), 0.2)
            self.s = self._advance(s, roll, pitch, throttle_norm, dphi, q)
        return self.aircraft_state()

    def step_surfaces(self, controls: Controls, n_steps: int = 1) -> AircraftState:
        """Hold surface commands for n_steps: aileron -> p, elevator -> q (first order), Euler
        kinematics for bank and pitch."""
        prm = self.params
        dt = prm.dt_s
        ail = min(max(controls.aileron_norm, -1.0), 1.0)
        elev = min(max(controls.elevator_norm, -1.0), 1.0)
        for _ in range(n_steps):
            s = self._require()
            p_ss = prm.roll_rate_per_aileron_radps * ail
            q_ss = -prm.pitch_rate_per_elevator_radps * (elev - prm.elevator_trim_norm)
            p = s.p_radps + dt * (p_ss - s.p_radps) / prm.roll_rate_tau_s
            q = s.q_radps + dt * (q_ss - s.q_radps) / prm.pitch_rate_tau_s
            r = (
                -self._turn_rate(s.airspeed_mps, s.roll_rad)
                * math.cos(s.pitch_rad)
                * math.cos(s.roll_rad)
            )
            roll = max(-1.5, min(1.5, s.roll_rad + dt * p))
            pitch = max(
                -1.5,
                min(1.5, s.pitch_rad + dt * (q * math.cos(s.roll_rad) - r * math.sin(s.roll_rad))),
            )
            self.s = self._advance(s, roll, pitch, controls.throttle_norm, p, q)
        return self.aircraft_state()

    def aircraft_state(self) -> AircraftState:
        s = self._require()
        prm = self.params
        wx, wy, wz = prm.wind_enu_mps
        v, gam, psi = s.airspeed_mps, s.gamma_rad, s.yaw_rad
        r = -self._turn_rate(v, s.roll_rad) * math.cos(s.pitch_rad) * math.cos(s.roll_rad)
        lat0 = math.radians(prm.lat0_deg)
        return AircraftState(
            t_s=s.t_s,
            x_m=s.x_m,
            y_m=s.y_m,
            z_m=s.z_m,
            vx_mps=v * math.cos(gam) * math.cos(psi) + wx,
            vy_mps=v * math.cos(gam) * math.sin(psi) + wy,
            vz_mps=v * math.sin(gam) + wz,
            roll_rad=s.roll_rad,
            pitch_rad=s.pitch_rad,
            yaw_rad=psi,
            p_radps=s.p_radps,
            q_radps=s.q_radps,
            r_radps=r,
            airspeed_mps=v,
            alpha_rad=s.pitch_rad - gam,
            beta_rad=0.0,
            lat_deg=prm.lat0_deg + math.degrees(s.y_m / R_EARTH_M),
            lon_deg=prm.lon0_deg + math.degrees(s.x_m / (R_EARTH_M * math.cos(lat0))),
            alt_agl_m=s.z_m,
        )


class PointMassPlant:
    """`sim.flight.plant.Plant` adapter over `PointMass`: control surfaces in, AircraftState out."""

    def __init__(self, params: PointMassParams | None = None) -> None:
        self.model = PointMass(params)
        self.dt_s = self.model.dt_s

    @property
    def crashed(self) -> bool:
        return self.model.crashed

    @property
    def wind_enu_mps(self) -> tuple[float, float, float]:
        """The steady wind of the model's parameters (the air's velocity, east, north, up)."""
        return self.model.params.wind_enu_mps

    def reset(
        self, x_m: float, y_m: float, z_m: float, yaw_rad: float, airspeed_mps: float
    ) -> AircraftState:
        st = self.model.reset(x_m, y_m, z_m, yaw_rad, airspeed_mps)
        self.model.s = replace(self.model._require(), p_radps=0.0, q_radps=0.0)
        return st

    def step(self, controls: Controls, n_steps: int = 1) -> AircraftState:
        if n_steps < 1:
            raise ValueError("n_steps must be at least 1")
        return self.model.step_surfaces(controls, n_steps)
