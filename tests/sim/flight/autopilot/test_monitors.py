"""The autopilot's monitors (sim.flight.autopilot.monitors) and the forced-landing glide planner
(sim.flight.autopilot.glide), on synthetic data with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.geometry.obstacles import ObstacleField
from planner.mission import Obstacle
from sim.flight.autopilot.glide import GlideParams, plan_glide
from sim.flight.autopilot.monitors import (
    AirspeedMonitor,
    AirspeedMonitorParams,
    ThrustMonitor,
    ThrustMonitorParams,
)


def _fly_circuit(mon: AirspeedMonitor, bias: float, wind: tuple[float, float], t_end: float = 120):
    """A racetrack at 17 m/s true airspeed: 20 s straight, a 180 deg turn in 8 s, repeated;
    the monitor reads airspeed + bias and the exact ground velocity. Returns the airspeeds
    it gave back, per 0.1 s."""
    v_true, out = 17.0, []
    yaw = 0.0
    for k in range(int(t_end / 0.1)):
        t = k * 0.1
        phase = t % 56.0
        if 20.0 <= phase < 28.0 or phase >= 48.0:
            yaw += math.pi / 80.0  # 180 deg in 8 s
        vx = v_true * math.cos(yaw) + wind[0]
        vy = v_true * math.sin(yaw) + wind[1]
        out.append(mon.update(t, v_true + bias, vx, vy, 0.0, yaw))
    return np.array(out)


@pytest.mark.parametrize("bias", [3.0, -3.0, 2.5])
def test_airspeed_bias_is_found_after_a_turn_and_corrected(bias: float) -> None:
    mon = AirspeedMonitor()
    used = _fly_circuit(mon, bias, (4.0, -3.0))
    assert mon.declared_at_s is not None
    assert 20.0 < mon.declared_at_s < 35.0  # unobservable on the first straight, found in the turn
    assert mon.bias_mps == pytest.approx(bias, abs=0.05)
    assert mon.wind_en_mps == pytest.approx((4.0, -3.0), abs=0.05)
    assert used[-1] == pytest.approx(17.0, abs=0.05)  # the corrected airspeed is the true one


def test_wind_alone_or_a_small_bias_is_not_a_fault() -> None:
    for wind, bias in (((8.0, 0.0), 0.0), ((0.0, -6.0), 1.0), ((0.0, 0.0), -1.2)):
        mon = AirspeedMonitor()
        used = _fly_circuit(mon, bias, wind)
        assert mon.declared_at_s is None, (wind, bias)
        assert mon.bias_mps == pytest.approx(bias, abs=0.05)
        assert used[-1] == 17.0 + bias  # the sensor's own reading, untouched


def test_on_a_straight_line_a_bias_is_never_declared() -> None:
    # along one heading a bias and a head wind are the same thing: nothing is observable
    mon = AirspeedMonitor()
    for k in range(1200):
        mon.update(k * 0.1, 20.0, 17.0, 0.0, 0.0, 0.0)
    assert mon.declared_at_s is None
    p = AirspeedMonitorParams()
    assert p.z_score * mon.bias_std_mps > 2.5  # never certain enough: the prior's 3 m/s, shrunk
    assert abs(mon.bias_mps) < 0.5  # a head wind explains the data as well: the prior keeps 0


def test_disabled_monitor_passes_the_sensor_through() -> None:
    mon = AirspeedMonitor(AirspeedMonitorParams(enabled=False))
    used = _fly_circuit(mon, 3.0, (0.0, 0.0))
    assert mon.declared_at_s is None and np.all(used == 20.0)


def test_thrust_monitor_needs_full_throttle_and_falling_energy_for_the_hold_time() -> None:
    dt = 1.0 / 60.0
    mon = ThrustMonitor()
    # full throttle in a climb (energy rising): never a failure
    for k in range(600):
        assert not mon.update(k * dt, dt, 1.0, 5.0, 17.0, 0.0)
    # idle throttle descending: not a failure either (the throttle is not asking for thrust)
    for k in range(600, 1200):
        assert not mon.update(k * dt, dt, 0.0, -3.0, 17.0, -0.2)
    # full throttle, sinking 1.2 m/s and slowing: declared after the filter and the 2 s hold
    t_fail = 1200 * dt
    k = 1200
    while not mon.update(k * dt, dt, 1.0, -1.2, 15.0, -0.3):
        k += 1
        assert k < 1200 + 600
    assert mon.declared_at_s == pytest.approx(t_fail + ThrustMonitorParams().hold_s, abs=0.6)


def _tree(x0, y0, x1, y1, h=20.0) -> Obstacle:
    return Obstacle(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), h, "trees")


def test_glide_goes_straight_when_the_way_ahead_is_clear() -> None:
    g = plan_glide(0.0, 0.0, 20.0, 0.0, None)
    assert g.turn_rad == 0.0 and g.clear
    p = GlideParams()
    assert g.touchdown_xy == pytest.approx((20.0 * p.glide_ratio, 0.0), abs=1e-6)
    z = g.trajectory.altitude_at(np.array([0.0, 110.0, 220.0, 400.0]))
    assert z == pytest.approx([20.0, 10.0, 0.0, 0.0])


def test_glide_turns_away_from_trees_ahead_and_stays_out_of_their_volume() -> None:
    # trees 100 m ahead across the whole width: straight on or a small turn reaches them
    field = ObstacleField((_tree(100.0, -400.0, 140.0, 400.0),), 5.0, 5.0)
    g = plan_glide(0.0, 0.0, 20.0, 0.0, field)
    assert g.clear
    assert abs(g.turn_rad) > math.radians(60.0)  # measured 80 deg, 23 m from the trees
    assert g.min_clearance_m > 20.0
    s = np.arange(0.0, 400.0, 1.0)
    smp = g.trajectory.sample_at(s)
    xyz = np.column_stack([smp.x_m, smp.y_m, smp.z_m])
    assert not field.clearance_violations(xyz).any()
    # the turn's ground radius is V^2 / (g tan 30 deg)
    k = g.trajectory.primitives[0].curvature_1pm
    assert 1.0 / abs(k) == pytest.approx(14.0**2 / (9.80665 * math.tan(math.radians(30))))


def test_glide_boxed_in_reports_no_clear_path() -> None:
    ring = (
        _tree(60.0, -100.0, 100.0, 100.0),
        _tree(-100.0, -100.0, -60.0, 100.0),
        _tree(-100.0, 60.0, 100.0, 100.0),
        _tree(-100.0, -100.0, 100.0, -60.0),
    )
    g = plan_glide(0.0, 0.0, 20.0, 0.0, ObstacleField(ring, 5.0, 5.0))
    assert not g.clear
    assert math.isfinite(g.min_clearance_m)
