"""Fault injection (sim.flight.faults): the Plant decorator's sensor noise, bias, gust and motor
failure,
seeded; the log keeps the true state; the pre-flight wind check; the faults: section."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import sim.scenario
from sim.flight.autopilot.autopilot import AutopilotParams
from sim.flight.faults import (
    AirspeedFault,
    FaultSpec,
    FaultyPlant,
    GpsFault,
    GustFault,
    MotorFault,
    wind_turn_check,
)
from sim.flight.loop import fly
from sim.flight.plant import AircraftState, Controls
from sim.flight.pointmass import PointMassPlant
from sim.scenario import load_scenario, parse_scenario
from tests.sim.flight.racetrack import racetrack

REPO = Path(__file__).resolve().parents[3]
FAULTS = REPO / "scenarios" / "faults"


@dataclass
class StubPlant:
    """A plant that flies east at 17 m/s and records what it is told."""

    dt_s: float = 0.01
    t_s: float = 0.0
    winds: list[tuple[float, float, tuple[float, float, float]]] = field(default_factory=list)
    throttles: list[tuple[float, float]] = field(default_factory=list)

    def _state(self) -> AircraftState:
        return AircraftState(
            self.t_s, 17.0 * self.t_s, 0.0, 50.0, 17.0, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 17.0
        )

    def reset(self, x_m, y_m, z_m, yaw_rad, airspeed_mps) -> AircraftState:
        self.t_s = 0.0
        return self._state()

    def step(self, controls: Controls, n_steps: int = 1) -> AircraftState:
        self.throttles.append((self.t_s, controls.throttle_norm))
        self.t_s += n_steps * self.dt_s
        return self._state()

    def set_wind(self, east_mps: float, north_mps: float, up_mps: float = 0.0) -> None:
        self.winds.append((self.t_s, 0.0, (east_mps, north_mps, up_mps)))


def _run(plant: FaultyPlant, seconds: float) -> list[AircraftState]:
    st = plant.reset(0, 0, 50, 0, 17)
    sensed = [plant.sense(st)]
    while st.t_s < seconds:
        st = plant.step(Controls(throttle_norm=0.6), 2)
        sensed.append(plant.sense(st))
    return sensed


def test_motor_failure_forces_throttle_to_zero_from_its_time() -> None:
    stub = StubPlant()
    p = FaultyPlant(stub, FaultSpec(motor=MotorFault(fails_at_s=1.0)), seed=1)
    _run(p, 2.0)
    before = [th for t, th in stub.throttles if t < 1.0 - 1e-9]
    after = [th for t, th in stub.throttles if t >= 1.0 - 1e-9]
    assert before and all(th == 0.6 for th in before)
    assert after and all(th == 0.0 for th in after)
    assert p.motor_failed


def test_gust_is_one_minus_cosine_on_top_of_the_wind_then_restored() -> None:
    stub = StubPlant()
    g = GustFault(at_s=1.0, duration_s=2.0, speed_mps=6.0, from_rad=0.0)  # from the north
    p = FaultyPlant(stub, FaultSpec(gust=g), seed=1, base_wind_enu_mps=(3.0, 0.0, 0.0))
    _run(p, 4.0)
    ts = np.array([t for t, _, _ in stub.winds])
    w = np.array([v for _, _, v in stub.winds])
    assert w[0] == pytest.approx((3.0, 0.0, 0.0))  # reset restores the base wind
    # air moving south, peak 6 m/s half-way through; east component untouched
    assert w[:, 0] == pytest.approx(np.full(len(w), 3.0))
    assert w[:, 1].min() == pytest.approx(-6.0, abs=0.01)
    assert ts[np.argmin(w[:, 1])] == pytest.approx(2.0, abs=0.03)
    assert w[-1] == pytest.approx((3.0, 0.0, 0.0))  # back to the steady wind after it
    assert g.wind_at(0.99) == (0.0, 0.0, 0.0) and g.wind_at(3.01) == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="set_wind"):
        FaultyPlant(PointMassPlant(), FaultSpec(gust=g), seed=1)


def test_gps_noise_has_its_sigma_correlation_and_seed() -> None:
    gps = GpsFault(noise_m=3.0, vertical_noise_m=1.0, velocity_noise_mps=0.5, correlation_s=0.0)
    a = _run(FaultyPlant(StubPlant(), FaultSpec(gps=gps), seed=4), 60.0)
    b = _run(FaultyPlant(StubPlant(), FaultSpec(gps=gps), seed=4), 60.0)
    c = _run(FaultyPlant(StubPlant(), FaultSpec(gps=gps), seed=5), 60.0)
    ex = np.array([s.x_m - 17.0 * s.t_s for s in a])
    ey = np.array([s.y_m for s in a])
    ez = np.array([s.z_m - 50.0 for s in a])
    assert [s.x_m for s in a] == [s.x_m for s in b]  # same seed, same noise
    assert [s.x_m for s in a] != [s.x_m for s in c]
    assert np.std(ex) == pytest.approx(3.0, rel=0.1)
    assert np.std(ey) == pytest.approx(3.0, rel=0.1)
    assert np.std(ez) == pytest.approx(1.0, rel=0.1)
    assert abs(np.corrcoef(ex[:-1], ex[1:])[0, 1]) < 0.1  # white
    gm = GpsFault(noise_m=3.0, correlation_s=2.0)
    d = _run(FaultyPlant(StubPlant(), FaultSpec(gps=gm), seed=4), 200.0)
    ed = np.array([s.y_m for s in d])
    # Gauss-Markov at dt = 0.02 s, tau = 2 s: lag-one correlation exp(-0.01)
    assert np.corrcoef(ed[:-1], ed[1:])[0, 1] == pytest.approx(math.exp(-0.01), abs=0.01)
    assert np.std(ed) == pytest.approx(3.0, rel=0.25)


def test_airspeed_bias_is_what_the_autopilot_reads() -> None:
    p = FaultyPlant(StubPlant(), FaultSpec(airspeed=AirspeedFault(bias_mps=-2.5)), seed=1)
    s = _run(p, 1.0)
    assert all(x.airspeed_mps == pytest.approx(14.5) for x in s)
    assert all(x.x_m == pytest.approx(17.0 * x.t_s) for x in s)  # position untouched


def test_the_log_keeps_the_true_state_while_the_autopilot_sees_noise() -> None:
    traj = racetrack()
    noisy = FaultyPlant(PointMassPlant(), FaultSpec(gps=GpsFault(noise_m=4.0)), seed=2)
    res = fly(traj, noisy, AutopilotParams())
    lg = res.log
    assert res.status == "completed", res.reason
    # a white 4 m error would jump metres between log rows; the true track moves < 1 m
    step = np.hypot(np.diff(lg.x_m), np.diff(lg.y_m))
    assert step.max() < 17.0 * 0.05 * 1.3
    # what the autopilot believed (its cross-track) is noisy; the truth is not as bad
    assert np.std(np.diff(lg.xtrack_m)) > 1.0
    again = fly(traj, FaultyPlant(PointMassPlant(), noisy.faults, seed=2), AutopilotParams())
    np.testing.assert_array_equal(again.log.x_m, lg.x_m)


def test_wind_turn_check_numbers() -> None:
    # 17 m/s + 8 m/s on a 40 m circle: atan(25^2 / (9.80665 * 40)) = 57.9 deg, x 1.2 = 69.5
    c = wind_turn_check(17.0, 8.0, 40.0, math.radians(50.0))
    assert math.degrees(c.bank_coordinated_rad) == pytest.approx(57.88, abs=0.01)
    assert math.degrees(c.bank_needed_rad) == pytest.approx(69.46, abs=0.02)
    assert not c.ok
    assert "8 m/s wind is too strong" in c.message() and "\n" not in c.message()
    calm = wind_turn_check(17.0, 0.0, 40.0, math.radians(50.0))
    assert calm.ok and math.degrees(calm.bank_needed_rad) == pytest.approx(43.66, abs=0.01)
    # the threshold for the X8 plan: about 1.7 m/s
    assert wind_turn_check(17.0, 1.6, 40.0, math.radians(50.0)).ok
    assert not wind_turn_check(17.0, 1.8, 40.0, math.radians(50.0)).ok
    with pytest.raises(ValueError, match="wind_mps"):
        wind_turn_check(17.0, -1.0, 40.0, 1.0)


def test_every_fault_scenario_loads_with_its_fault() -> None:
    files = {p.stem: load_scenario(p) for p in sorted(FAULTS.glob("*.yaml"))}
    assert {f"wind_8_from_{d}" for d in "nesw"} <= set(files)
    for d, deg in zip("nesw", (0, 90, 180, 270), strict=True):
        w = files[f"wind_8_from_{d}"].wind
        assert (w.speed_mps, math.degrees(w.from_rad)) == (8.0, deg)
    assert files["turbulence_moderate"].wind.turbulence == "moderate"
    assert files["turbulence_severe"].wind.turbulence == "severe"
    assert files["gust"].faults.gust is not None
    assert files["gps_noise"].faults.gps == GpsFault(3.0, 2.0, 0.3, 2.0)
    assert files["airspeed_bias_high"].faults.airspeed == AirspeedFault(3.0, 0.0)
    assert files["motor_failure"].faults.motor == MotorFault(60.0)
    assert not files["none"].faults.active


def test_the_faults_section_is_documented_and_strict() -> None:
    readme = (REPO / "scenarios" / "README.md").read_text()
    for sub, keys in sim.scenario.keys.FAULT_SUBKEYS.items():
        assert f"`{sub}`" in readme
        for k in keys:
            assert k in readme, k
    base = (FAULTS / "none.yaml").read_text()
    with pytest.raises(sim.scenario.ScenarioError, match=r"faults\.gps\.noise: unknown key"):
        parse_scenario(base + "faults:\n  gps: {noise: 3}\n")
    with pytest.raises(sim.scenario.ScenarioError, match=r"faults\.motor\.fails_at_s: must be at"):
        parse_scenario(base + "faults:\n  motor: {fails_at_s: -1}\n")
    assert not parse_scenario(base + "faults:\n  motor:\n").faults.active


@pytest.mark.jsbsim
def test_a_motor_failure_in_jsbsim_is_detected_and_glided_to_a_clear_landing() -> None:
    from planner.geometry.obstacles import ObstacleField
    from sim.studies.faults import fly_fault

    scn = load_scenario(FAULTS / "motor_failure.yaml")
    row, log = fly_fault(scn)
    assert row.status == "landed", row.reason
    assert "motor failed at 60 s on a covering segment" in row.reason
    (ev,) = log.meta["events"]
    assert ev["kind"] == "motor_failure"
    assert 60.0 < ev["t_s"] < 65.5  # declared within 5.5 s (measured 4.6 s)
    assert "clear of the obstacles" in ev["detail"]
    before = log.t_s < 60.0
    alt_err = np.abs(log.z_m - log.alt_cmd_m)[before & (log.t_s > 5)]
    assert alt_err.max() < 8.0  # measured 6.1 m (the climbs over the trees), before the failure
    # the glide never enters an obstacle's clearance volume and touches down slowly
    o = scn.mission.options
    obst = ObstacleField(scn.mission.obstacles, o.clearance_h_m, o.clearance_v_m)
    glide = log.t_s >= ev["t_s"]
    xyz = np.column_stack([log.x_m, log.y_m, log.z_m])[glide]
    assert not obst.clearance_violations(xyz).any()
    assert float(np.min(obst.min_clearance_m(xyz))) > o.clearance_h_m
    assert np.all(log.throttle_norm[glide] == 0.0)
    assert -log.vz_mps[-1] < 3.0 and log.airspeed_mps[-1] > 10.0
    assert log.z_m[-1] <= 0.3


@pytest.mark.jsbsim
def test_an_airspeed_sensor_reading_high_is_caught_and_the_flight_stays_clear() -> None:
    from sim.studies.faults import fly_fault

    row, log = fly_fault(load_scenario(FAULTS / "airspeed_bias_high.yaml"))
    assert row.status == "completed", row.reason
    (ev,) = log.meta["events"]
    assert ev["kind"] == "airspeed_bias"
    assert "bias +2." in ev["detail"] or "bias +3." in ev["detail"]  # injected +3 m/s
    assert ev["t_s"] < 60.0  # after the first turns (measured 31.5 s)
    assert row.min_clearance_m is not None and row.min_clearance_m > 0.0
    # once corrected the true airspeed is held near cruise (it fell to stall before)
    after = log.t_s > ev["t_s"] + 10.0
    assert abs(float(np.median(log.airspeed_mps[after])) - 17.0) < 1.0


@pytest.mark.jsbsim
@pytest.mark.parametrize("name", ["none", "wind_8_from_w", "turbulence_severe", "gps_noise"])
def test_no_fault_is_declared_where_there_is_none(name: str) -> None:
    from sim.studies.faults import fly_fault

    row, log = fly_fault(load_scenario(FAULTS / f"{name}.yaml"))
    assert row.status == "completed"
    assert log.meta["events"] == []


@pytest.mark.jsbsim
def test_a_still_air_plan_in_a_strong_wind_is_flagged_before_the_flight() -> None:
    from sim.pipeline import wind_warning
    from sim.studies.faults import fly_fault

    scn = load_scenario(FAULTS / "wind_8_from_w_still_air_plan.yaml")
    msg = wind_warning(scn)
    assert msg is not None and "need about 69 deg of bank" in msg and "bank_max 50 deg" in msg
    planned_for_it = load_scenario(FAULTS / "wind_8_from_w.yaml")
    assert wind_warning(planned_for_it) is None
    row, _ = fly_fault(scn)
    assert row.wind_check == "WARNING: needs 69 deg of 50"
    assert fly_fault(planned_for_it)[0].wind_check.startswith("ok: planned for this wind")
