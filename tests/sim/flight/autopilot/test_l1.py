"""L1 guidance with curvature feed-forward and the lateral-acceleration integral, closed loop on the
point mass's attitude-command entry (sim.flight.autopilot.l1, sim.flight.pointmass.PointMass)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from planner.curves.trajectory import Primitive, Trajectory
from sim.flight.autopilot.autopilot import Autopilot, AutopilotParams
from sim.flight.autopilot.l1 import L1Controller, L1Input, L1Params
from sim.flight.pointmass import PointMass, PointMassParams

G = 9.80665
V = 17.0
R = 40.0


def _circle(turns: float = 4.0) -> Trajectory:
    p = Primitive(0.0, -R, 0.0, 2 * math.pi * R * turns, 1.0 / R, "maneuver", 0)
    return Trajectory((p,), np.array([0.0, p.length_m]), np.array([50.0, 50.0]))


def _line() -> Trajectory:
    p = Primitive(0.0, 0.0, 0.0, 800.0, 0.0, "cover", 0)
    return Trajectory((p,), np.array([0.0, 800.0]), np.array([50.0, 50.0]))


def _line_then_arc() -> Trajectory:
    a = Primitive(0.0, 0.0, 0.0, 120.0, 0.0, "cover", 0)
    b = Primitive(120.0, 0.0, 0.0, math.pi * R, 1.0 / R, "maneuver", 0)
    c = Primitive(*b.end_pose(), 120.0, 0.0, "cover", 1)
    length = a.length_m + b.length_m + c.length_m
    return Trajectory((a, b, c), np.array([0.0, length]), np.array([50.0, 50.0]))


def _fly(traj, l1: L1Params, plant: PointMassParams | None = None, t_end_s=40.0, dy0_m=0.0):
    """Fly on attitude commands; columns: t, xtrack, accel_ff, accel_i, bank_cmd, s."""
    params = replace(AutopilotParams(), l1=l1)
    m = PointMass(plant or PointMassParams())
    ap = Autopilot(params, traj)
    p0 = traj.primitives[0]
    st = m.reset(p0.x0_m, p0.y0_m + dy0_m, 50.0, p0.yaw0_rad, V)
    n = 2
    dt = n * m.dt_s
    rows = []
    for _ in range(int(t_end_s / dt)):
        a = ap.attitude(dt, st)
        rows.append(
            (
                st.t_s,
                a.path.xtrack_m,
                a.l1.accel_ff_mps2,
                a.l1.accel_i_mps2,
                a.bank_cmd_rad,
                a.path.s_m,
            )
        )
        if a.path.finished:
            break
        st = m.step_attitude(a.bank_cmd_rad, a.pitch_cmd_rad, a.throttle_norm, n)
    return np.array(rows)


def _inp(**kw) -> L1Input:
    base = dict(
        x_m=0.0,
        y_m=0.0,
        vx_mps=V,
        vy_mps=0.0,
        xtrack_m=0.0,
        yaw_path_rad=0.0,
        x_path_m=0.0,
        y_path_m=0.0,
        x_ref_m=20.0,
        y_ref_m=0.0,
        curvature_ff_1pm=0.0,
    )
    base.update(kw)
    return L1Input(**base)


def test_park_law_and_bank_sign_on_a_line():
    prm = L1Params(ff_gain=0.0, accel_i_gain_1ps=0.0, bank_rate_max_radps=100.0)
    l1 = L1Controller(prm)
    L = l1.l1_distance_m(V)
    assert L == pytest.approx(prm.damping * prm.period_s * V / math.pi)
    assert L < 0.7 * R  # well inside the 40 m turn radius
    # Aircraft 5 m left of an eastward line, heading east: turn right (bank > 0).
    ds = l1.reference_offset_m(V, 5.0)
    assert ds == pytest.approx(math.sqrt(L * L - 25.0))
    out = l1.update(0.01, _inp(y_m=5.0, xtrack_m=5.0, x_ref_m=ds, y_ref_m=0.0))
    eta = -math.asin(5.0 / L)
    assert out.accel_l1_mps2 == pytest.approx(4 * prm.damping**2 * V * V / L * math.sin(eta))
    assert out.bank_cmd_rad == pytest.approx(-math.atan(out.accel_l1_mps2 / G))
    assert out.bank_cmd_rad > 0.0
    # On the path and aligned: nothing.
    l1.reset()
    assert l1.update(0.01, _inp()).bank_cmd_rad == pytest.approx(0.0, abs=1e-12)


def test_feed_forward_is_vg2_kappa_and_banks_left_for_left_arc():
    l1 = L1Controller(L1Params(accel_i_gain_1ps=0.0, bank_rate_max_radps=100.0))
    out = l1.update(0.01, _inp(curvature_ff_1pm=1.0 / R, x_ref_m=20.0, y_ref_m=0.0))
    assert out.accel_ff_mps2 == pytest.approx(V * V / R)
    assert out.bank_cmd_rad == pytest.approx(-math.atan(V * V / R / G))  # left wing down


def test_bank_limit_and_rate_limit():
    prm = L1Params(bank_max_rad=math.radians(45.0), bank_rate_max_radps=math.radians(90.0))
    l1 = L1Controller(prm)
    out = l1.update(0.1, _inp(curvature_ff_1pm=-1.0 / 5.0))  # asks for a huge right bank
    assert out.bank_cmd_rad == pytest.approx(math.radians(9.0))  # 90 deg/s for 0.1 s
    for _ in range(20):
        out = l1.update(0.1, _inp(curvature_ff_1pm=-1.0 / 5.0))
    assert out.bank_cmd_rad == pytest.approx(math.radians(45.0))


def test_line_capture_from_20m_offset_without_overshoot():
    rows = _fly(_line(), L1Params(), t_end_s=25.0, dy0_m=20.0)
    t, xt = rows[:, 0], rows[:, 1]
    assert xt[0] == pytest.approx(20.0)
    assert xt.min() > -1.5  # overshoot to the other side (measured 0.6 m)
    assert np.all(np.abs(xt[t > 6.0]) < 1.0)
    assert np.all(np.abs(xt[t > 15.0]) < 0.05)


def test_circle_40m_steady_error_below_1m_calm_air():
    rows = _fly(_circle(), L1Params())
    steady = rows[rows[:, 0] > 10.0]
    assert np.abs(steady[:, 1]).max() < 1.0  # the brief's bound (measured < 0.05 m)
    assert np.abs(steady[:, 1]).max() < 0.1
    # The feed-forward is carrying the turn: V^2 / R = 7.2 m/s^2 to the left.
    assert np.median(steady[:, 2]) == pytest.approx(V * V / R, rel=0.03)


@pytest.mark.parametrize(
    ("ff_gain", "min_offset_m"),
    [(0.0, 3.0), (-1.0, 8.0)],
)
def test_missing_or_wrong_sign_feed_forward_leaves_big_offset(ff_gain, min_offset_m):
    """With the integral off, the arc is only tracked because of the feed-forward: remove it or
    flip its sign and the aircraft sits metres outside the 40 m circle."""
    good = _fly(_circle(), L1Params(accel_i_gain_1ps=0.0))
    bad = _fly(_circle(), L1Params(accel_i_gain_1ps=0.0, ff_gain=ff_gain))
    good_err = np.abs(good[good[:, 0] > 15.0, 1]).mean()
    bad_err = bad[bad[:, 0] > 15.0, 1].mean()
    assert good_err < 0.1
    assert bad_err < -min_offset_m  # outside a left turn is right of path: negative


@pytest.mark.parametrize(
    "closure",
    [L1Params(), L1Params(accel_i_gain_1ps=0.0, xtrack_i_gain_1ps3=0.2)],
    ids=["accel", "xtrack"],
)
def test_integral_removes_outward_offset_of_weak_turning_airframe(closure):
    """turn_efficiency 0.85: bank atan(a/g) turns the aircraft only 85% as tightly (sideslip
    side force, JSBSIM-NOTES): with no closure it sits outside; closing on the measured
    ground-track acceleration (default) or on a cross-track integral puts it on the path."""
    weak = PointMassParams(turn_efficiency=0.85)
    no_i = _fly(_circle(), L1Params(accel_i_gain_1ps=0.0), plant=weak)
    with_i = _fly(_circle(), closure, plant=weak)
    off_no_i = no_i[no_i[:, 0] > 20.0, 1].mean()
    off_i = with_i[with_i[:, 0] > 20.0, 1]
    assert off_no_i < -0.6  # outward (measured -0.92 m)
    assert np.abs(off_i).max() < 0.1  # measured 0.04 m (accel), 0.02 m (xtrack)
    # The integral holds the missing left acceleration: 15% of V^2/R = 1.1 m/s^2 and more.
    assert with_i[-1, 3] == pytest.approx(0.15 / 0.85 * V * V / R, rel=0.1)


def test_feed_forward_lead_reduces_arc_entry_error():
    """The curvature is read ff_lead_s ahead so the roll is in place when the arc begins."""
    lead = _fly(_line_then_arc(), L1Params(), t_end_s=30.0)
    late = _fly(_line_then_arc(), L1Params(ff_lead_s=0.0), t_end_s=30.0)
    err_lead = np.abs(lead[:, 1]).max()
    err_late = np.abs(late[:, 1]).max()
    assert err_lead < 1.0  # measured about 0.6 m
    assert err_late > 2.0 * err_lead
    # The bank starts before the arc (s = 120 m).
    first_bank = lead[np.argmax(lead[:, 4] < -math.radians(5.0)), 5]
    assert 105.0 < first_bank < 120.0


def test_invalid_params_raise():
    with pytest.raises(ValueError, match="period_s"):
        L1Params(period_s=0.0)
    with pytest.raises(ValueError, match="bank_max_rad"):
        L1Params(bank_max_rad=2.0)
    with pytest.raises(ValueError, match="dt_s"):
        L1Controller(L1Params()).update(0.0, _inp())


def test_new_parameters_take_effect_whole():
    """Parameters set on a running L1 controller act at once and in full: from then on it
    commands bit for bit what one made with them does (the gain, L1's factor and the bank
    limit `command` keeps of them follow)."""
    a = L1Params()
    b = replace(a, damping=0.7, period_s=4.0, bank_max_rad=math.radians(30.0))
    old, new, fresh = L1Controller(a), L1Controller(a), L1Controller(b)
    new.params = b
    for i in range(40):
        y = 12.0 - 0.3 * i
        args = (0.05, 10.0 * i, y, 17.0, 0.0, -y, 0.0, 10.0 * i, 0.0, 10.0 * i + 20.0, 0.0, 0.0)
        got, ref, was = new.command(*args), fresh.command(*args), old.command(*args)
        assert got == ref, i
        assert new.l1_distance_m(17.0) == fresh.l1_distance_m(17.0)
    assert got != was
