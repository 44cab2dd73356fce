"""The inner attitude loops flown inside JSBSim (the X8's AttitudeLoops channel,
aircraft/x8/x8.xml) against the harness's own (`sim.flight.autopilot.inner_loops`): the same
laws, so the same surfaces from the same state, step by step, integrators and saturation
included; and the plant's guards around them."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from planner.mission import Airframe
from sim.flight.autopilot.inner_loops import InnerLoops, attitude_loop_properties
from sim.flight.autopilot.x8 import params_for
from sim.flight.faults import FaultSpec, FaultyPlant, MotorFault
from sim.flight.jsbsim_plant import JSBSimPlant

AF = Airframe(turn_radius_m=40.0, max_climb_rad=math.radians(30.0), max_dive_rad=math.radians(30.0))


def _plant(inner):
    plant = JSBSimPlant(rate_hz=120.0)
    plant.use_attitude_loops(attitude_loop_properties(inner))
    return plant


def _expected(ref: InnerLoops, dt_s: float, bank: float, pitch: float, st, airspeed_mps: float):
    """The harness's loops' (aileron, elevator, rudder) on state `st`."""
    return ref.command(
        dt_s,
        bank,
        pitch,
        st.roll_rad,
        st.pitch_rad,
        st.p_radps,
        st.q_radps,
        st.r_radps,
        airspeed_mps,
    )


@pytest.mark.parametrize(
    "bank_deg, pitch_deg, airspeed_mps",
    [(0.0, 2.0, 17.0), (35.0, 6.0, 17.0), (-45.0, -8.0, 15.0), (80.0, 25.0, 9.0)],
)
def test_the_fdm_loops_give_the_harness_loops_surfaces_step_by_step(
    bank_deg, pitch_deg, airspeed_mps
):
    """Each FDM step's surfaces are the Python loops' for the state that step ends in
    (JSBSim integrates the motion first, then runs its flight control on the new state, whose
    surfaces act in the next step's forces), for 1.5 s of a bank and
    pitch step: the integrators, their clamps, the saturation (80 deg, 25 deg: the aileron
    and elevator at their limits, their integrators frozen) and the washout agree to 1e-12."""
    inner = params_for(AF).inner
    plant = _plant(inner)
    st = plant.reset(0.0, 0.0, 300.0, 0.3, 17.0)
    ref = InnerLoops(inner)
    bank, pitch = math.radians(bank_deg), math.radians(pitch_deg)
    saturated = 0
    for _ in range(180):
        st = plant.step_attitude(bank, pitch, 0.6, airspeed_mps)
        ail, ele, rud = _expected(ref, plant.dt_s, bank, pitch, st, airspeed_mps)
        got = plant.surfaces()
        assert got.aileron_norm == pytest.approx(ail, abs=1e-12)
        assert got.elevator_norm == pytest.approx(ele, abs=1e-12)
        assert got.rudder_norm == pytest.approx(rud, abs=1e-12)
        assert got.throttle_norm == 0.6
        saturated += abs(ail) >= 1.0 or abs(ele) >= 1.0
    if bank_deg == 80.0:
        assert saturated > 0  # the saturated case is really exercised
    # and the aircraft rolled toward the bank (held level for 0)
    assert abs(st.roll_rad - bank) < (0.8 * abs(bank) if bank else math.radians(0.5))


def test_the_loops_restart_from_zero_at_each_reset_and_fly_level():
    """A reset zeroes the integrators and the washout (the same surfaces as a fresh Python
    loop), and holding the trimmed attitude keeps the X8 level within 0.5 deg over 10 s."""
    inner = params_for(AF).inner
    plant = _plant(inner)
    st = plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    for _ in range(240):
        st = plant.step_attitude(math.radians(40.0), 0.1, 0.7, 17.0)
    st = plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    ref = InnerLoops(inner)
    theta0 = st.pitch_rad
    st = plant.step_attitude(0.0, theta0, plant.trim_controls().throttle_norm, 17.0)
    ail, ele, rud = _expected(ref, plant.dt_s, 0.0, theta0, st, 17.0)
    got = plant.surfaces()
    assert (got.aileron_norm, got.elevator_norm, got.rudder_norm) == pytest.approx(
        (ail, ele, rud), abs=1e-12
    )
    rolls = []
    for _ in range(1200):
        st = plant.step_attitude(0.0, theta0, plant.trim_controls().throttle_norm, 17.0)
        rolls.append(st.roll_rad)
    assert np.max(np.abs(rolls)) < math.radians(0.5)


def test_the_plant_guards_its_two_modes():
    inner = params_for(AF).inner
    plant = _plant(inner)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    assert plant.flies_attitude
    with pytest.raises(RuntimeError, match="step_attitude"):
        plant.step(plant.trim_controls())
    plant.use_attitude_loops(None)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    assert not plant.flies_attitude
    with pytest.raises(RuntimeError, match="use_attitude_loops"):
        plant.step_attitude(0.0, 0.0, 0.5, 17.0)
    plant.step(plant.trim_controls())  # the harness's surfaces again
    with pytest.raises(ValueError, match="finite"):
        plant.use_attitude_loops({"ap/roll-kp-per-rad": math.nan})
    with pytest.raises(ValueError, match="no attitude loop property"):
        plant.use_attitude_loops({"ap/no-such-gain": 1.0})


def test_a_failed_motor_gets_no_throttle_through_the_attitude_path():
    """FaultyPlant's motor failure holds for plants that fly the attitude: the throttle sent
    after the failure time is 0 whatever the guidance asks."""
    inner = params_for(AF).inner
    plant = FaultyPlant(_plant(inner), FaultSpec(motor=MotorFault(fails_at_s=0.5)), seed=1)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    for _ in range(120):
        plant.step_attitude(0.0, 0.05, 0.8, 17.0)
    assert plant.motor_failed
    assert plant.surfaces().throttle_norm == 0.0


def test_changed_gains_reach_the_fdm():
    """A different roll gain in InnerLoopParams is the gain JSBSim flies (not the X8's)."""
    inner = params_for(AF).inner
    stiff = replace(inner, roll=replace(inner.roll, kp_per_rad=2.0 * inner.roll.kp_per_rad))
    plant = _plant(stiff)
    theta0 = plant.reset(0.0, 0.0, 300.0, 0.0, 17.0).pitch_rad
    st = plant.step_attitude(0.02, theta0, 0.5, 17.0)
    for params, same in ((stiff, True), (inner, False)):
        ail, _, _ = _expected(InnerLoops(params), plant.dt_s, 0.02, theta0, st, 17.0)
        assert (plant.surfaces().aileron_norm == pytest.approx(ail, abs=1e-12)) is same
