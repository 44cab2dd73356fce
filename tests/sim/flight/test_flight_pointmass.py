"""The closed flight loop end to end on the point-mass Plant adapter (sim.flight.loop,
sim.flight.pointmass,
sim.flight.autopilot.inner_loops)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from planner.curves.trajectory import Trajectory
from sim.flight.autopilot.autopilot import AutopilotParams
from sim.flight.autopilot.inner_loops import (
    InnerLoopInput,
    InnerLoopParams,
    InnerLoops,
    PitchParams,
)
from sim.flight.loop import FlightResult, fly
from sim.flight.plant import AircraftState, Controls
from sim.flight.pointmass import PointMass, PointMassParams, PointMassPlant
from sim.log.flightlog import FLOAT_COLUMNS
from tests.sim.flight.racetrack import TURN_RADIUS_M, racetrack

V = 17.0
R = TURN_RADIUS_M


@pytest.fixture(scope="module")
def calm_flight() -> FlightResult:
    return fly(racetrack(), PointMassPlant(), AutopilotParams())


def test_racetrack_completes_with_small_errors(calm_flight):
    res, traj = calm_flight, racetrack()
    lg = res.log
    assert res.status == "completed", res.reason
    assert len(lg) > 500
    xt_rms = float(np.sqrt(np.mean(lg.xtrack_m**2)))
    alt_rms = float(np.sqrt(np.mean(lg.alt_err_m**2)))
    assert xt_rms < 0.5  # measured 0.20 m
    assert np.abs(lg.xtrack_m).max() < 1.5  # measured 0.63 m
    assert alt_rms < 1.5  # measured 0.9 m
    assert np.abs(lg.alt_err_m).max() < 4.0  # measured 2.4 m
    assert np.all(np.abs(lg.airspeed_mps - V) < 1.5)
    # Flown the whole lap, primitive by primitive.
    assert lg.along_track_m[-1] == pytest.approx(traj.length_m, abs=1.0)
    assert np.all(np.diff(lg.along_track_m) >= -1e-9)
    assert set(np.unique(lg.primitive)) == {0, 1, 2, 3}
    assert np.all(np.diff(lg.primitive) >= 0)
    assert lg.t_s[-1] == pytest.approx(traj.length_m / V, rel=0.05)


def test_log_columns_are_filled_and_consistent(calm_flight):
    lg = calm_flight.log
    for name in FLOAT_COLUMNS:
        col = getattr(lg, name)
        assert col.shape == (len(lg),), name
        assert np.all(np.isfinite(col)), name
    assert np.all(np.diff(lg.t_ns) > 0)
    assert lg.meta["log_rate_hz"] == pytest.approx(20.0)
    assert lg.meta["status"] == "completed"
    # Geodetic position moves with the ENU position (north = +lat, east = +lon).
    assert np.corrcoef(lg.y_m, lg.lat_deg)[0, 1] > 0.999
    assert np.corrcoef(lg.x_m, lg.lon_deg)[0, 1] > 0.999
    np.testing.assert_allclose(lg.alt_err_m, lg.z_m - lg.alt_cmd_m)
    np.testing.assert_allclose(lg.groundspeed_mps, np.hypot(lg.vx_mps, lg.vy_mps))
    # Left turns: bank negative (left wing down) on the arcs, commanded and flown.
    on_arc = (lg.primitive % 2 == 1) & (lg.along_track_m > 0)
    assert np.median(lg.roll_cmd_rad[on_arc]) == pytest.approx(
        -math.atan(V * V / R / 9.80665), abs=0.05
    )
    assert np.median(lg.roll_rad[on_arc]) < -0.5
    assert np.all(np.abs(lg.pitch_cmd_rad) <= math.radians(30.0) + 1e-12)


def test_same_inputs_same_log():
    a = fly(racetrack(straight_m=60.0), PointMassPlant(), AutopilotParams(), timeout_s=8.0)
    b = fly(racetrack(straight_m=60.0), PointMassPlant(), AutopilotParams(), timeout_s=8.0)
    assert a.status == b.status == "timed_out"
    for name, col in a.log.columns().items():
        np.testing.assert_array_equal(col, getattr(b.log, name), err_msg=name)


def test_keyboard_interrupt_from_progress_returns_what_was_flown():
    calls = []

    def progress(t_s: float, s_m: float) -> None:
        calls.append((t_s, s_m))
        if t_s >= 3.0:
            raise KeyboardInterrupt

    res = fly(racetrack(), PointMassPlant(), AutopilotParams(), progress=progress)
    assert res.status == "interrupted"
    assert len(res.log) == len(calls) > 50
    assert res.log.t_s[-1] == pytest.approx(3.0, abs=0.06)
    assert res.log.meta["status"] == "interrupted"
    assert np.all(np.isfinite(res.log.x_m))


def test_wind_racetrack_completes():
    """A 2 m/s steady wind from the south (air moving north): the downwind arc needs about
    42 deg of bank at 19 m/s ground speed, inside the 45 deg limit."""
    plant = PointMassPlant(PointMassParams(wind_enu_mps=(0.0, 2.0, 0.0)))
    res = fly(racetrack(), plant, AutopilotParams())
    assert res.status == "completed", res.reason
    lg = res.log
    assert float(np.sqrt(np.mean(lg.xtrack_m**2))) < 1.0
    assert np.abs(lg.xtrack_m).max() < 3.0
    # Air-relative yaw differs from the ground course by the wind-correction angle.
    course = np.arctan2(lg.vy_mps, lg.vx_mps)
    on_east_leg = (lg.primitive == 0) & (lg.along_track_m > 60.0)
    wca = np.angle(np.exp(1j * (lg.yaw_rad[on_east_leg] - course[on_east_leg])))
    assert np.median(wca) == pytest.approx(-math.asin(2.0 / V), abs=0.02)


def test_crash_when_the_profile_goes_underground():
    traj = racetrack()
    low = Trajectory(traj.primitives, np.array([0.0, 100.0]), np.array([20.0, -40.0]), closed=True)
    res = fly(low, PointMassPlant(), AutopilotParams())
    assert res.status == "crashed"
    assert "ground" in res.reason
    assert len(res.log) > 0
    assert res.log.z_m[-1] <= 0.0


class _SlowPlant:
    """A stub that decelerates through the stall speed regardless of controls."""

    dt_s = 1.0 / 120.0

    def reset(self, x_m, y_m, z_m, yaw_rad, airspeed_mps):
        self.t, self.v, self.x, self.y, self.z = 0.0, airspeed_mps, x_m, y_m, z_m
        return self._state()

    def _state(self):
        return AircraftState(
            self.t,
            self.x,
            self.y,
            self.z,
            self.v,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            self.v,
            alt_agl_m=self.z,
        )

    def step(self, controls: Controls, n_steps: int = 1):
        for _ in range(n_steps):
            self.t += self.dt_s
            self.v = max(self.v - 2.0 * self.dt_s, 6.0)
            self.x += self.v * self.dt_s
        return self._state()


def test_stall_after_hold_time_below_stall_speed():
    prm = replace(AutopilotParams(), stall_airspeed_mps=10.0, stall_hold_s=1.0)
    res = fly(racetrack(straight_m=400.0), _SlowPlant(), prm)
    assert res.status == "stalled", res.reason
    # 17 -> 10 m/s at 2 m/s^2 takes 3.5 s, then more than 1 s below.
    assert res.log.t_s[-1] == pytest.approx(4.5, abs=0.1)


def test_timeout_and_bad_arguments():
    res = fly(racetrack(), PointMassPlant(), AutopilotParams(), timeout_s=2.0)
    assert res.status == "timed_out"
    assert res.log.t_s[-1] == pytest.approx(2.0, abs=0.02)
    with pytest.raises(ValueError, match="guidance_rate_hz"):
        fly(racetrack(), PointMassPlant(), AutopilotParams(), guidance_rate_hz=500.0)
    with pytest.raises(ValueError, match="log_rate_hz"):
        fly(racetrack(), PointMassPlant(), AutopilotParams(), log_rate_hz=100.0)


def test_pointmass_wind_is_velocity_of_the_air():
    m = PointMass(PointMassParams(wind_enu_mps=(0.0, 3.0, 0.0)))
    st = m.reset(0.0, 0.0, 50.0, 0.0, V)
    for _ in range(10):
        st = m.step_attitude(0.0, st.pitch_rad, m.trim_throttle(V), 120)
    assert st.y_m == pytest.approx(30.0, abs=0.5)  # drifted north with the air
    assert st.x_m == pytest.approx(170.0, abs=2.0)
    assert st.airspeed_mps == pytest.approx(V, abs=0.1)


def test_inner_loop_signs():
    il = InnerLoops(InnerLoopParams())
    base = dict(
        roll_cmd_rad=0.0,
        pitch_cmd_rad=0.0,
        roll_rad=0.0,
        pitch_rad=0.0,
        p_radps=0.0,
        q_radps=0.0,
        r_radps=0.0,
        airspeed_mps=V,
    )
    assert il.update(0.01, InnerLoopInput(**{**base, "roll_cmd_rad": 0.3})).aileron_norm > 0
    il.reset()
    assert il.update(0.01, InnerLoopInput(**{**base, "pitch_cmd_rad": 0.1})).elevator_norm < 0
    il.reset()
    # Nose swinging right (r > 0): rudder + (yaws left, JSBSim's convention) opposes it.
    assert il.update(0.01, InnerLoopInput(**{**base, "r_radps": 0.3})).rudder_norm > 0
    il.reset()
    # In a right bank at constant pitch, the turn compensation asks for a nose-up rate.
    out = il.update(0.01, InnerLoopInput(**{**base, "roll_cmd_rad": 0.6, "roll_rad": 0.6}))
    assert out.q_cmd_radps == pytest.approx(math.sin(0.6) * 9.80665 * math.tan(0.6) / V)


def _hold_bank(turn_compensation: float) -> float:
    """Max pitch error during a roll into and a 40 deg bank held on the surface plant."""
    prm = InnerLoopParams(pitch=PitchParams(turn_compensation=turn_compensation))
    il = InnerLoops(prm)
    plant = PointMassPlant()
    st = plant.reset(0.0, 0.0, 100.0, 0.0, V)
    theta_cmd = st.pitch_rad
    worst = 0.0
    dt = 2 * plant.dt_s
    for _ in range(int(4.0 / dt)):
        out = il.update(
            dt,
            InnerLoopInput(
                math.radians(40.0),
                theta_cmd,
                st.roll_rad,
                st.pitch_rad,
                st.p_radps,
                st.q_radps,
                st.r_radps,
                st.airspeed_mps,
            ),
        )
        st = plant.step(Controls(out.aileron_norm, out.elevator_norm, out.rudder_norm, 0.3), 2)
        worst = max(worst, abs(st.pitch_rad - theta_cmd))
    assert st.roll_rad == pytest.approx(math.radians(40.0), abs=math.radians(2.0))
    return worst


def test_turn_compensation_holds_pitch_in_a_bank():
    with_tc = _hold_bank(1.0)
    without = _hold_bank(0.0)
    assert with_tc < math.radians(2.0)  # measured 1.5 deg (the roll-in transient)
    assert without > 3.0 * with_tc  # measured 9.6 deg


def test_start_heading_crabs_into_the_crosswind():
    from sim.flight.loop import start_heading_rad

    # path west, air moving south (wind from the north): crab to the north of west
    yaw = start_heading_rad(math.pi, V, (0.0, -5.0, 0.0))
    assert yaw == pytest.approx(math.pi - math.asin(5.0 / V), abs=1e-12)
    # its ground velocity runs along the path
    gx, gy = V * math.cos(yaw) + 0.0, V * math.sin(yaw) - 5.0
    assert math.atan2(gy, gx) == pytest.approx(math.pi, abs=1e-12)
    assert start_heading_rad(0.3, V, (4.0 * math.cos(0.3), 4.0 * math.sin(0.3))) == 0.3  # along
    assert start_heading_rad(0.0, V, (0.0, 20.0)) == 0.0  # no heading holds the line: path yaw


def test_flight_in_a_crosswind_starts_on_the_line():
    """The flight starts crabbed along its first straight (as an aircraft arrives in steady
    flight), so a 5 m/s crosswind does not push it off the line in the first seconds. With the
    path's heading it drifted 4.0 m and banked 43 deg in the first 3 s."""
    plant = PointMassPlant(PointMassParams(wind_enu_mps=(0.0, 5.0, 0.0)))
    res = fly(racetrack(), plant, AutopilotParams(), timeout_s=3.0)
    lg = res.log
    assert np.abs(lg.xtrack_m).max() < 0.2
    assert np.abs(lg.roll_rad).max() < math.radians(3.0)


def _interrupt_at_opcode(k: int, code):
    """A trace function that raises KeyboardInterrupt at the k-th bytecode executed inside
    `code` (where a signal handler's exception would surface), once."""
    seen = [0]

    def tracer(frame, event, arg):
        if frame.f_code is not code:
            return None
        frame.f_trace_opcodes = True

        def local(frame, event, arg):
            if event == "opcode":
                seen[0] += 1
                if seen[0] == k:
                    raise KeyboardInterrupt
            return local

        return local

    return tracer, seen


@pytest.mark.parametrize("capacity", [None, 4])
def test_an_interrupt_anywhere_in_a_log_row_leaves_the_log_whole(capacity):
    """A SIGINT/SIGTERM lands between any two bytecodes; wherever it lands while a log row is
    being recorded, the flight returns "interrupted" with columns of equal length (the CLI
    then saves them). Column-by-column appends failed this at the opcodes between appends.
    capacity 4: the fifth row is the one that grows the recorder's buffer."""
    import sys

    from sim.flight.loop import LogRecorder

    real_add, real_init = LogRecorder.add, LogRecorder.__init__
    code = real_add.__code__

    def init(self, cap=1024):
        real_init(self, cap if capacity is None else capacity)

    def fly_tracing_the_fifth_row(k: int):
        """Fly, tracing the fifth call to add with an interrupt at its k-th opcode."""
        calls = [0]
        traced = {"seen": [0]}

        def add(self, *a):
            calls[0] += 1
            if calls[0] == 5:
                tracer, traced["seen"] = _interrupt_at_opcode(k, code)
                sys.settrace(tracer)
            try:
                real_add(self, *a)
            finally:
                sys.settrace(None)

        LogRecorder.add, LogRecorder.__init__ = add, init
        try:
            res = fly(racetrack(straight_m=60.0), PointMassPlant(), AutopilotParams())
        finally:
            LogRecorder.add, LogRecorder.__init__ = real_add, real_init
        return res, traced["seen"][0]

    whole, per_row = fly_tracing_the_fifth_row(10**9)
    assert whole.status == "completed" and 30 < per_row < 1000
    for k in range(1, per_row + 1, 2):
        res, _ = fly_tracing_the_fifth_row(k)
        assert res.status == "interrupted", (k, res.reason)
        assert len(res.log) in (4, 5), k
        lengths = {len(c) for c in res.log.columns().values()}
        assert lengths == {len(res.log)}, k
        # the rows kept are the uninterrupted flight's first rows, value for value
        for name, col in res.log.columns().items():
            assert np.array_equal(col, whole.log.columns()[name][: len(res.log)]), (k, name)


def test_log_columns_are_the_named_quantities():
    res = fly(racetrack(straight_m=60.0), PointMassPlant(), AutopilotParams(), timeout_s=6.0)
    lg = res.log
    np.testing.assert_allclose(lg.groundspeed_mps, np.hypot(lg.vx_mps, lg.vy_mps))
    np.testing.assert_allclose(lg.alt_err_m, lg.z_m - lg.alt_cmd_m)
    assert np.all(np.diff(lg.t_ns) == 50_000_000)
    assert np.all(np.diff(lg.along_track_m) > 0.0)
    assert lg.airspeed_cmd_mps.min() > 10.0 and abs(lg.roll_cmd_rad).max() < 1.0
    assert lg.primitive.dtype == np.int64 and lg.t_ns.dtype == np.int64


def test_one_timeout_default_for_the_library_and_the_scenario():
    """`fly` without a timeout and a scenario without `sim.timeout_s` allow the same time:
    3 x length / airspeed + 60 s (1700 m at 17 m/s: 360 s)."""
    from sim.flight.loop import default_timeout_s
    from sim.scenario.model import SimSpec

    assert default_timeout_s(1700.0, 17.0) == pytest.approx(360.0)
    for length_m, v_mps in ((1700.0, 17.0), (12114.0, 17.0), (250.0, 12.5)):
        assert SimSpec().timeout_for_s(length_m, v_mps) == default_timeout_s(length_m, v_mps)
    assert SimSpec(timeout_s=42.0).timeout_for_s(1700.0, 17.0) == 42.0
