"""Autopilot parameters for the JSBSim Skywalker X8 (aircraft/x8, after Gryte et al., "Aerodynamic
modeling of the Skywalker X8 Fixed-Wing Unmanned Aerial Vehicle", ICUAS 2018), and
`params_for(airframe)`, which fits them to a planner `Airframe`'s limits.

The laws are those of `sim.flight.autopilot` (Park, Deyst and How 2004 eq. (1) with curvature
feed-forward; Lambregts 1983 TECS; PX4-style inner loops); only the numbers are here. Each was
chosen on the JSBSim model (`sim.flight.jsbsim_plant`, 120 Hz, guidance 60 Hz; since issue 22
the inner loops fly inside JSBSim at 120 Hz under a 20 Hz guidance, the tracking unchanged,
docs/autopilot.md); the reasons and the measured figures are in docs/autopilot.md ("Tuned on
the JSBSim X8"). In short:

- The X8's inertia has a large cross product (Jxz 0.93 kg m^2 against Jx 1.23, Jz 0.88): an
  aileron roll yaws the aircraft about as much as it rolls it and the inertial coupling
  (Jxz (p^2 - r^2) / Jy) kicks the pitch. A stiff roll loop (kp 6, kd 0.6, ki 2 per rad) and a
  bank command rate-limited to 60 deg/s keep the roll overshoot within about 2 degrees
  (10 degrees with the point-mass gains and 90 deg/s).
- On continuous-curvature turns (clothoid ramps, `planner.turns: continuous`) the curvature
  feed-forward leads by 0.3 s instead of 0.9 s, and the acceleration integral expects a 0.1 s
  lag instead of 0.5 s. Measured on the whole calm demo with continuous turns, once the
  propeller's excess gyroscopic moment was out of the model (aircraft/x8/README.md): cross-track
  RMS passes / maneuvers and max, run-in 15 m: lead 0.3 s, lag 0.1 s 0.07 / 0.31 m, 1.02 m;
  0.3 s, 0.2 s 0.07 / 0.34, 1.14 m; 0.25 s 0.10 / 0.36, 1.37 m; 0.35 s 0.05 / 0.38, 1.23 m;
  0.45 s (tuned before that fix) 0.11 / 0.57, 1.68 m; 0.6 s 0.23 / 0.94, 2.64 m; with no run-in,
  0.3 s and 0.1 s give 0.09 / 0.31 m, 1.07 m (the demo's plan flown with each pair of
  `L1Params.for_ramps` values). Dubins turns fly worse with a short lag (0.48 / 1.29 m
  against 0.41 / 1.27 m with 0.3 s), so their values stay.
- A 40 m circle at 17 m/s needs about 39 degrees of bank (sideslip); the bank command is
  limited `bank_margin_rad` below the airframe's bank limit, so the transient overshoot stays
  under the limit.
- TECS feed-forwards come from the model's trim (throttle 0.576, pitch 2.25 deg at 17 m/s) and
  its full-throttle climb (38.7 deg sustained at 17 m/s: 10.6 m/s).
- The pitch limit is above the climb limit by `pitch_margin_rad` (the angle of attack in a
  climb and in a turn), so the flight-path angle, not the pitch, is what limits a planned climb.
- Profiles over terrain (issue 25, reports/terrain.md): the throttle feed-forward is the
  model's measured map (`sim.flight.autopilot.x8_thrust`), never below its most-drag throttle
  (0.35 at 17 m/s: a 2.81 m/s descent; zero throttle gives 1.64 m/s, and the throttles between
  give more drag, so the line of PX4/ArduPilot from idle to full made the aircraft sink below
  the plan over every crest and float above it on every descent). Where the throttle is at that
  floor the pitch holds the height and the airspeed rises (speed weight 0, back to the airspeed
  above 24 m/s, the map's top). The planned vertical curvature leads the pitch by 0.3 s of its
  flight-path angle rate; the height error closes in 2 s; the profile is read 0.15 s ahead.
Units SI, radians.
"""

from __future__ import annotations

import math
from dataclasses import replace

from planner.mission import Airframe
from sim.flight.autopilot.autopilot import AutopilotParams
from sim.flight.autopilot.inner_loops import InnerLoopParams, PitchParams, RollParams
from sim.flight.autopilot.l1 import L1Params
from sim.flight.autopilot.tecs import TECSParams
from sim.flight.autopilot.x8_thrust import X8_THROTTLE_MAP

X8_PARAMS = AutopilotParams(
    cruise_airspeed_mps=17.0,
    profile_lead_s=0.15,
    curvature_window_m=5.0,
    l1=L1Params(
        period_s=8.5,
        bank_max_rad=math.radians(48.0),
        bank_rate_max_radps=math.radians(60.0),
        ff_lead_s=0.9,
        ff_lead_ramp_s=0.3,
        accel_model_tau_ramp_s=0.1,
        accel_model_tau_s=0.5,
    ),
    tecs=TECSParams(
        climb_max_rad=math.radians(30.0),
        dive_max_rad=math.radians(30.0),
        pitch_max_rad=math.radians(40.0),
        pitch_min_rad=math.radians(-35.0),
        pitch_trim_rad=math.radians(2.25),
        throttle_cruise_norm=0.576,
        climb_rate_full_throttle_mps=10.6,
        pitch_rate_max_radps=math.radians(50.0),
        time_const_s=2.0,
        throttle_map=X8_THROTTLE_MAP,
        speed_weight_at_floor=0.0,
        overspeed_mps=24.0,
        pitch_lead_s=0.3,
    ),
    inner=InnerLoopParams(
        roll=RollParams(kp_per_rad=6.0, ki_per_rad_s=2.0, kd_per_radps=0.6),
        pitch=PitchParams(
            tau_theta_s=0.3,
            kff_per_radps=0.5,
            kq_per_radps=0.8,
            ki_per_rad=1.0,
            elevator_trim_norm=0.033,
        ),
    ),
)
"""The JSBSim X8 tuning at its own limits (17 m/s, 50 deg bank, 30 deg climb and dive)."""


def params_for(
    airframe: Airframe,
    base: AutopilotParams = X8_PARAMS,
    *,
    bank_margin_rad: float = math.radians(2.0),
    pitch_margin_rad: float = math.radians(10.0),
) -> AutopilotParams:
    """`base` with the airframe's cruise airspeed, bank limit and climb/dive limits.

    With a pull-up radius (the planner rounds every change of flight-path angle to it), no lead
    into climbs (`AutopilotParams.climb_lead_s` = 0): a rounded climb is followed a little behind
    and stays in the camera's altitude band until the plan leaves it (with the 0.5 s lead it
    left 4 m early at every pass's end; the climb's top is reached within 0.15 m either way).
    Descents keep the lead, so the aircraft is back at coverage altitude when the plan is.

    Bank command limit: `airframe.bank_max_rad - bank_margin_rad` (the roll loop's transient
    overshoot stays under the airframe limit). TECS flight-path limits: the airframe's climb and
    dive angles; pitch limits: those plus `pitch_margin_rad` (the angle of attack), so that the
    planned flight-path angle can be flown rather than being cut by a pitch limit.
    """
    for name, v in (
        ("airframe.cruise_airspeed_mps", airframe.cruise_airspeed_mps),
        ("airframe.bank_max_rad", airframe.bank_max_rad),
        ("airframe.max_climb_rad", airframe.max_climb_rad),
        ("airframe.max_dive_rad", airframe.max_dive_rad),
    ):
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} must be positive and finite, got {v}")
    if not 0.0 <= bank_margin_rad < airframe.bank_max_rad:
        raise ValueError(f"bank_margin_rad must be in [0, bank_max_rad), got {bank_margin_rad}")
    if not 0.0 <= pitch_margin_rad < math.radians(30.0):
        raise ValueError(f"pitch_margin_rad must be in [0, 30 deg), got {pitch_margin_rad}")
    if base.stall_airspeed_mps >= airframe.cruise_airspeed_mps:
        raise ValueError("airframe.cruise_airspeed_mps must be above base.stall_airspeed_mps")
    return replace(
        base,
        cruise_airspeed_mps=airframe.cruise_airspeed_mps,
        climb_lead_s=0.0 if airframe.pull_up_radius_m > 0.0 else base.climb_lead_s,
        l1=replace(base.l1, bank_max_rad=airframe.bank_max_rad - bank_margin_rad),
        tecs=replace(
            base.tecs,
            climb_max_rad=airframe.max_climb_rad,
            dive_max_rad=airframe.max_dive_rad,
            pitch_max_rad=min(airframe.max_climb_rad + pitch_margin_rad, math.radians(60.0)),
            pitch_min_rad=-min(airframe.max_dive_rad + pitch_margin_rad / 2.0, math.radians(60.0)),
        ),
    )
