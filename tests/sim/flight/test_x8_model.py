"""The X8 JSBSim model (aircraft/x8, Gryte et al. ICUAS 2018) measured in flight.

Each figure the planner uses (aircraft/x8/limits.yaml) is measured here from the model itself,
with simple proportional-integral holds written in this file (no autopilot of the project):
level-flight trim, steady-turn radius at the bank limit, sustained climb angle, 30 deg dive,
stall speed; plus the wind sign convention, property names and turbulence determinism. The roll
rate is the one figure measured with the project's inner roll loop (sim.flight.autopilot.x8),
the loop that flies it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import yaml

from sim.flight.autopilot.inner_loops import InnerLoops
from sim.flight.autopilot.x8 import X8_PARAMS
from sim.flight.jsbsim_plant import PROPERTY_NAMES, JSBSimPlant, TrimError
from sim.flight.plant import AircraftState, Controls

pytestmark = pytest.mark.jsbsim

LIMITS = yaml.safe_load(
    (Path(__file__).resolve().parents[3] / "aircraft" / "x8" / "limits.yaml").read_text()
)
V_CRUISE = float(LIMITS["cruise_airspeed_mps"])


def _clip(v: float, lo: float, hi: float) -> float:
    return max(lo, min(hi, v))


def _gamma(st: AircraftState) -> float:
    return math.atan2(st.vz_mps, math.hypot(st.vx_mps, st.vy_mps))


@dataclass
class Hold:
    """Roll hold (PI + rate damping) and one of: altitude, flight-path angle or airspeed on the
    elevator; airspeed on the throttle or a fixed throttle. Positive elevator is nose down."""

    trim: Controls
    dt_s: float
    i_phi: float = 0.0
    i_h: float = 0.0
    i_v: float = 0.0
    i_g: float = 0.0
    gamma_ki: float = 0.0
    theta_ref: float = 0.04

    def __call__(
        self,
        st: AircraftState,
        phi_cmd: float,
        h_cmd: float | None = None,
        gamma_cmd: float | None = None,
        pitch_for_v: float | None = None,
        v_cmd: float | None = None,
        throttle: float | None = None,
    ) -> Controls:
        t = self.trim
        e_phi = phi_cmd - st.roll_rad
        self.i_phi += e_phi * self.dt_s
        ail = t.aileron_norm + 1.5 * e_phi + 1.0 * self.i_phi - 0.3 * st.p_radps
        if gamma_cmd is not None:
            e_g = gamma_cmd - _gamma(st)
            self.i_g += e_g * self.dt_s
            theta_cmd = st.pitch_rad + e_g + self.gamma_ki * self.i_g
        elif pitch_for_v is not None:  # airspeed on the elevator (climb at full throttle)
            self.theta_ref += -0.05 * (pitch_for_v - st.airspeed_mps) * self.dt_s
            theta_cmd = self.theta_ref - 0.05 * (pitch_for_v - st.airspeed_mps)
        else:
            e_h = h_cmd - st.z_m
            self.i_h += e_h * self.dt_s
            theta_cmd = 0.04 + 0.08 * e_h - 0.15 * st.vz_mps + 0.01 * self.i_h
        ele = t.elevator_norm - (2.0 * (theta_cmd - st.pitch_rad) - 0.4 * st.q_radps)
        if throttle is None:
            e_v = v_cmd - st.airspeed_mps
            self.i_v += e_v * self.dt_s
            throttle = t.throttle_norm + 0.1 * e_v + 0.05 * self.i_v
        return Controls(_clip(ail, -1, 1), _clip(ele, -1, 1), 0.0, _clip(throttle, 0, 1))


def _circle_radius(xy: np.ndarray) -> float:
    """Least-squares circle fit (Kasa): radius of the ground track."""
    a = np.c_[2.0 * xy, np.ones(len(xy))]
    cx, cy, c = np.linalg.lstsq(a, (xy**2).sum(axis=1), rcond=None)[0]
    return math.sqrt(c + cx * cx + cy * cy)


@pytest.fixture(scope="module")
def plant() -> JSBSimPlant:
    return JSBSimPlant()


def test_trimmed_level_flight_holds_altitude_for_15_s(plant: JSBSimPlant) -> None:
    """The trim holds level flight open-loop for 15 s; then the lateral mode, unstable with
    G18's inertias once the propeller's excess gyroscopic moment is taken out (aircraft/x8/
    README.md), rolls the wing off: 13 deg after 30 s. Every flight is closed-loop."""
    st0 = plant.reset(0.0, 0.0, 100.0, 0.7, V_CRUISE)
    trim = plant.trim_controls()
    assert 0.3 < trim.throttle_norm < 0.8
    assert abs(trim.elevator_norm) < 0.2 and abs(trim.aileron_norm) < 0.05
    assert st0.yaw_rad == pytest.approx(0.7, abs=1e-9)
    assert st0.vx_mps == pytest.approx(V_CRUISE * math.cos(0.7), abs=1e-6)
    zs = []
    for _ in range(15):
        st = plant.step(trim, n_steps=120)
        zs.append(st.z_m)
    assert max(abs(z - 100.0) for z in zs) < 1.0
    assert st.airspeed_mps == pytest.approx(V_CRUISE, abs=0.3)
    assert not plant.crashed
    # level flight: the body pitch is the trim angle of attack (the planned camera frames use it)
    assert math.degrees(st.pitch_rad) == pytest.approx(LIMITS["cruise_pitch_deg"], abs=0.15)
    assert math.degrees(st.alpha_rad) == pytest.approx(LIMITS["cruise_pitch_deg"], abs=0.15)
    assert abs(math.degrees(st.roll_rad)) < 2.0
    st = plant.step(trim, n_steps=120 * 15)
    assert abs(math.degrees(st.roll_rad)) > 5.0


def test_pull_up_at_min_radius(plant: JSBSimPlant) -> None:
    """From level cruise, the flight-path angle commanded along an arc of the minimum pull-up
    radius (gamma rate V / R) up to the climb limit, at full throttle: the model follows it with
    the simple hold's lag only, far from the stall."""
    r = float(LIMITS["min_pull_up_radius_m"])
    climb = math.radians(LIMITS["max_climb_deg"])
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s, gamma_ki=3.0)
    g_cmd, alpha_max, t_arc = 0.0, -1.0, None
    t_end = climb * r / V_CRUISE + 3.0
    reached = None
    while st.t_s < t_end:
        g_cmd = min(g_cmd + st.airspeed_mps / r * plant.dt_s, climb)
        if g_cmd >= climb and t_arc is None:
            t_arc = st.t_s
        st = plant.step(hold(st, 0.0, gamma_cmd=g_cmd, throttle=1.0))
        alpha_max = max(alpha_max, st.alpha_rad)
        if reached is None and _gamma(st) >= climb - math.radians(1.0):
            reached = st.t_s
    assert reached is not None and reached - t_arc < 0.6  # the hold's own lag, about 0.3 s
    assert math.degrees(alpha_max) < 5.0  # 4.4 measured; C_L peaks at 9.7 deg
    assert st.airspeed_mps > 0.9 * V_CRUISE


def test_pull_up_at_the_load_factor_limit(plant: JSBSimPlant) -> None:
    """From level cruise, the flight-path angle commanded at the rate that loads the model to
    limits.yaml's load_factor_max, g (n - cos gamma) / V, up to the climb limit at full
    throttle: the angle of attack peaks far below the C_L peak; the 1.2 stall margin the limit
    is set by (V >= 1.2 V_s sqrt(n)) absorbs the simple hold's overshoot of the load."""
    n_max = float(LIMITS["load_factor_max"])
    assert V_CRUISE >= 1.2 * LIMITS["stall_speed_mps"] * math.sqrt(n_max)
    climb = math.radians(LIMITS["max_climb_deg"])
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s, gamma_ki=3.0)
    g_cmd, alpha_max, v_min, n_peak = 0.0, -1.0, V_CRUISE, 0.0
    while st.t_s < 6.0:
        rate = 9.80665 * (n_max - math.cos(g_cmd)) / st.airspeed_mps
        g_cmd = min(g_cmd + rate * plant.dt_s, climb)
        st = plant.step(hold(st, 0.0, gamma_cmd=g_cmd, throttle=1.0))
        alpha_max = max(alpha_max, st.alpha_rad)
        v_min = min(v_min, st.airspeed_mps)
        n_peak = max(n_peak, plant.get_property("forces/load-factor"))
    assert _gamma(st) > climb - math.radians(2.0)
    measured = LIMITS["measured"]
    assert math.degrees(alpha_max) == pytest.approx(measured["pull_up_alpha_deg"], abs=0.3)
    assert math.degrees(alpha_max) < 9.7 - 3.0  # C_L peaks at 9.7 deg
    # the simple hold lags the command and then overshoots it: the peak, not the command
    assert n_peak == pytest.approx(measured["pull_up_load_factor_peak"], abs=0.1)
    stall_at_peak = LIMITS["stall_speed_mps"] * math.sqrt(n_peak)
    assert v_min > 1.05 * stall_at_peak  # 1.08 measured: the overshoot eats most of the margin


def test_steady_turn_radius_at_bank_limit(plant: JSBSimPlant) -> None:
    bank = math.radians(LIMITS["bank_max_deg"])
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s)
    xy, phis = [], []
    for k in range(120 * 30):
        st = plant.step(hold(st, bank, h_cmd=100.0, v_cmd=V_CRUISE))
        if k >= 120 * 12:
            xy.append((st.x_m, st.y_m))
            phis.append(st.roll_rad)
    radius_m = _circle_radius(np.array(xy))
    assert np.mean(phis) == pytest.approx(bank, abs=math.radians(1.0))
    assert abs(st.z_m - 100.0) < 2.0 and abs(st.airspeed_mps - V_CRUISE) < 0.5
    # Right bank turns right: clockwise seen from above, so yaw decreases.
    assert st.r_radps > 0.3
    # The planning radius leaves bank to spare; the measured radius matches limits.yaml.
    assert radius_m < 0.9 * LIMITS["min_turn_radius_m"]
    assert radius_m == pytest.approx(LIMITS["measured"]["turn_radius_at_bank_max_m"], abs=1.0)


def _steady_turn(plant: JSBSimPlant, bank_rad: float) -> tuple[float, float, float]:
    """Ground radius, mean sideslip (deg) and mean elevator command of a steady level turn at
    `bank_rad`, held by the simple holds for 25 s (the last 13 s measured)."""
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s)
    xy, beta, ele = [], [], []
    for k in range(120 * 25):
        c = hold(st, bank_rad, h_cmd=100.0, v_cmd=V_CRUISE)
        st = plant.step(c)
        if k >= 120 * 12:
            xy.append((st.x_m, st.y_m))
            beta.append(plant.get_property("aero/beta-deg"))
            ele.append(c.elevator_norm)
    return _circle_radius(np.array(xy)), float(np.mean(beta)), float(np.mean(ele))


def test_turns_both_ways_alike(plant: JSBSimPlant) -> None:
    """Left and right turns at the same bank fly alike (issue 20's turn asymmetry). With the
    propeller's full 2.5e-3 kg m2 gyroscopic moment (engine/x8_prop14.xml, five times the real
    rotor's) the 41 deg right turn flew a 40.4 m circle with 7.2 deg of sideslip and the left one
    34.2 m with 0.4 deg, the elevator 0.24 apart; the model takes the excess back out
    (x8.xml's propeller-gyro moments), leaving the real rotor's effect: 38.0 / 36.8 m,
    4.8 / 3.4 deg, 0.05 apart."""
    r_right, b_right, e_right = _steady_turn(plant, math.radians(41.0))
    r_left, b_left, e_left = _steady_turn(plant, math.radians(-41.0))
    assert abs(r_right - r_left) < 2.0
    assert b_right > 0.0 > b_left  # the flying wing slips outward, both ways
    assert abs(abs(b_right) - abs(b_left)) < 2.0
    assert abs(e_right - e_left) < 0.08


def _time_to_bank_s(plant: JSBSimPlant, bank_rad: float) -> float:
    """Seconds from level cruise to `bank_rad` (signed) with the autopilot's inner roll loop
    given a step command to it (pitch held level)."""
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    trim = plant.trim_controls()
    inner = InnerLoops(X8_PARAMS.inner)
    for _ in range(120 * 3):
        ail, ele, rud = inner.command(
            plant.dt_s,
            bank_rad,
            math.radians(LIMITS["cruise_pitch_deg"]),
            st.roll_rad,
            st.pitch_rad,
            st.p_radps,
            st.q_radps,
            st.r_radps,
            st.airspeed_mps,
        )
        st = plant.step(Controls(ail, ele, rud, trim.throttle_norm))
        if math.copysign(1.0, bank_rad) * st.roll_rad >= abs(bank_rad):
            return st.t_s
    raise AssertionError(f"never reached {math.degrees(bank_rad):.0f} deg of bank in 3 s")


def test_roll_rate_from_level_to_40_deg(plant: JSBSimPlant) -> None:
    """The mean roll rate from level to 40 deg of bank, both ways: the slower keeps 30 % above
    the planner's roll_rate_max_deg_s (the sharpness of continuous-curvature turns)."""
    rates = [40.0 / _time_to_bank_s(plant, math.radians(s * 40.0)) for s in (1.0, -1.0)]
    slower = min(rates)
    assert slower == pytest.approx(LIMITS["measured"]["roll_rate_0_40_deg_s"], abs=3.0)
    assert LIMITS["roll_rate_max_deg_s"] <= 0.72 * slower
    # both ways alike (72.7 and 69.6) since the propeller's excess gyroscopic moment is gone;
    # with it, 89 to the right and 63 to the left (issue 20's asymmetry)
    assert max(rates) < 1.1 * slower


def test_sustained_climb_at_full_throttle_exceeds_max_climb(plant: JSBSimPlant) -> None:
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s, theta_ref=st.pitch_rad)
    gammas = []
    for k in range(120 * 25):
        st = plant.step(hold(st, 0.0, pitch_for_v=V_CRUISE, throttle=1.0))
        if k >= 120 * 15:
            gammas.append(_gamma(st))
    gamma_deg = math.degrees(float(np.mean(gammas)))
    assert abs(st.airspeed_mps - V_CRUISE) < 0.3  # steady: sustained, not a zoom
    assert gamma_deg >= LIMITS["max_climb_deg"] + 3.0
    assert gamma_deg == pytest.approx(LIMITS["measured"]["sustained_climb_deg"], abs=1.0)


def test_climb_and_dive_at_30_deg_clear_40_m(plant: JSBSimPlant) -> None:
    climb = math.radians(LIMITS["max_climb_deg"])
    st = plant.reset(0.0, 0.0, 50.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s)
    v_min = 99.0
    while st.z_m < 90.0 and st.t_s < 20.0:
        st = plant.step(hold(st, 0.0, gamma_cmd=climb, throttle=1.0))
        v_min = min(v_min, st.airspeed_mps)
    assert st.z_m >= 90.0 and st.t_s < 6.0  # 40 m gained at 30 deg in under 6 s
    assert v_min > 0.95 * V_CRUISE  # airspeed does not bleed off
    dive = -math.radians(LIMITS["max_dive_deg"])
    st = plant.reset(0.0, 0.0, 90.0, 0.0, V_CRUISE)
    hold = Hold(plant.trim_controls(), plant.dt_s, gamma_ki=1.5)  # speed grows: integral
    gammas = []
    while st.z_m > 50.0:
        st = plant.step(hold(st, 0.0, gamma_cmd=dive, throttle=0.0))
        gammas.append(_gamma(st))
    assert np.mean(gammas[120:]) == pytest.approx(dive, abs=math.radians(4.0))
    assert st.airspeed_mps == pytest.approx(LIMITS["measured"]["dive_40m_airspeed_mps"], abs=1.0)


def test_stall_speed_is_the_slowest_level_trim(plant: JSBSimPlant) -> None:
    def trims(v: float) -> bool:
        try:
            plant.reset(0.0, 0.0, 100.0, 0.0, v)
        except TrimError:
            return False
        return True

    lo, hi = 8.0, 14.0
    assert trims(hi) and not trims(lo)
    while hi - lo > 0.05:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if trims(mid) else (mid, hi)
    assert 9.0 < hi < 12.5
    assert hi == pytest.approx(LIMITS["stall_speed_mps"], abs=0.2)
    # Just above it the wing flies level with the trimmed controls; well below it, it cannot.
    plant.reset(0.0, 0.0, 100.0, 0.0, hi + 0.3)
    st = plant.step(plant.trim_controls(), n_steps=120 * 5)
    assert abs(st.z_m - 100.0) < 2.0


def test_wind_moves_the_air_toward_east_north(plant: JSBSimPlant) -> None:
    plant.set_wind(4.0, -3.0)
    try:
        st = plant.reset(0.0, 0.0, 100.0, math.pi / 2.0, V_CRUISE)  # heading north
        assert plant.get_property("atmosphere/wind-east-fps") * 0.3048 == pytest.approx(4.0)
        assert plant.get_property("atmosphere/wind-north-fps") * 0.3048 == pytest.approx(-3.0)
        assert st.airspeed_mps == pytest.approx(V_CRUISE, abs=0.05)
        assert st.vx_mps == pytest.approx(4.0, abs=0.05)
        assert st.vy_mps == pytest.approx(V_CRUISE - 3.0, abs=0.05)
        st = plant.step(plant.trim_controls(), n_steps=120 * 10)
        assert st.x_m > 30.0  # drifted downwind, east
        assert st.airspeed_mps == pytest.approx(V_CRUISE, abs=0.3)
    finally:
        plant.set_wind(0.0, 0.0)


def test_control_signs(plant: JSBSimPlant) -> None:
    plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    t = plant.trim_controls()
    st = plant.step(Controls(t.aileron_norm + 0.2, t.elevator_norm, 0.0, t.throttle_norm), 30)
    assert st.p_radps > 0.2 and st.roll_rad > 0.02  # positive aileron rolls right
    plant.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
    st = plant.step(Controls(t.aileron_norm, t.elevator_norm + 0.2, 0.0, t.throttle_norm), 30)
    assert st.q_radps < -0.1  # positive elevator pitches nose down


def test_every_property_exists(plant: JSBSimPlant) -> None:
    catalog = {entry.split(" ")[0] for entry in plant._fdm.get_property_catalog()}
    missing = [name for name in PROPERTY_NAMES if name not in catalog]
    assert not missing


def test_turbulence_is_deterministic_per_seed() -> None:
    def fly(seed: int) -> np.ndarray:
        p = JSBSimPlant(seed=seed)
        p.set_turbulence("moderate", 6.0)
        p.reset(0.0, 0.0, 100.0, 0.0, V_CRUISE)
        return np.array([vars(p.step(p.trim_controls(), 12)).get("roll_rad") for _ in range(100)])

    a, b, c = fly(3), fly(3), fly(4)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    assert np.std(a) > 1e-3  # the turbulence does shake the wing


def test_bad_input_raises() -> None:
    with pytest.raises(ValueError, match="no JSBSim model"):
        JSBSimPlant(model="nope")
    p = JSBSimPlant()
    with pytest.raises(ValueError, match="z_m"):
        p.reset(0.0, 0.0, 0.0, 0.0, V_CRUISE)
    with pytest.raises(ValueError, match="turbulence kind"):
        p.set_turbulence("wild", 3.0)  # type: ignore[arg-type]


@pytest.mark.parametrize(("throttle", "airspeed_mps"), [(0.0, 17.0), (0.35, 17.0), (0.8, 19.0)])
def test_throttle_map_matches_the_model(plant: JSBSimPlant, throttle, airspeed_mps) -> None:
    """The steady climb rates of sim.flight.autopilot.x8_thrust, re-measured as they were made:
    straight, the airspeed held on the elevator, averaged over 12 to 20 s."""
    from sim.flight.autopilot.x8_thrust import AIRSPEEDS_MPS, CLIMB_MPS, THROTTLES_NORM

    st = plant.reset(0.0, 0.0, 400.0, 0.0, airspeed_mps)
    hold = Hold(plant.trim_controls(), plant.dt_s, theta_ref=st.pitch_rad)
    vz = []
    for k in range(120 * 20):
        st = plant.step(hold(st, 0.0, pitch_for_v=airspeed_mps, throttle=throttle))
        if k >= 120 * 12:
            vz.append(st.vz_mps)
    table = CLIMB_MPS[AIRSPEEDS_MPS.index(airspeed_mps)][THROTTLES_NORM.index(throttle)]
    assert float(np.mean(vz)) == pytest.approx(table, abs=0.02)
