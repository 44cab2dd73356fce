"""TECS closed loop on the point mass's energy model (sim.flight.autopilot.tecs,
sim.flight.pointmass)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from sim.flight.autopilot.tecs import TECS, TECSInput, TECSParams
from sim.flight.pointmass import PointMass, PointMassParams

V = 17.0
LIM = math.radians(30.0)


def _fly(
    params: TECSParams, alt_cmd, gamma_cmd, t_end_s=30.0, plant: PointMassParams | None = None
):
    """Wings level on attitude commands; columns: t, z, V, pitch, pitch_cmd, throttle, x."""
    m = PointMass(plant or PointMassParams())
    st = m.reset(0.0, 0.0, 50.0, 0.0, V)
    tecs = TECS(params)
    n = 2
    dt = n * m.dt_s
    rows = []
    for k in range(int(t_end_s / dt)):
        t = k * dt
        out = tecs.update(
            dt,
            TECSInput(
                alt_m=st.z_m,
                alt_rate_mps=st.vz_mps,
                airspeed_mps=st.airspeed_mps,
                groundspeed_mps=math.hypot(st.vx_mps, st.vy_mps),
                alt_cmd_m=alt_cmd(t, st),
                gamma_cmd_rad=gamma_cmd(t, st),
                airspeed_cmd_mps=V,
            ),
        )
        rows.append(
            (t, st.z_m, st.airspeed_mps, st.pitch_rad, out.pitch_cmd_rad, out.throttle_norm, st.x_m)
        )
        st = m.step_attitude(0.0, out.pitch_cmd_rad, out.throttle_norm, n)
    return np.array(rows)


def test_holds_level_cruise_at_trim():
    r = _fly(TECSParams(), lambda t, s: 50.0, lambda t, s: 0.0, t_end_s=20.0)
    assert np.abs(r[:, 1] - 50.0).max() < 0.3
    assert np.abs(r[:, 2] - V).max() < 0.2
    # The throttle integrator finds the plant's trim throttle.
    assert r[-1, 5] == pytest.approx(PointMass().trim_throttle(V), abs=0.02)


def test_20m_climb_step_reaches_height_holds_speed_within_limits():
    r = _fly(TECSParams(), lambda t, s: 50.0 if t < 1.0 else 70.0, lambda t, s: 0.0)
    t, z, v, pitch, pitch_cmd, thr = r[:, 0], r[:, 1], r[:, 2], r[:, 3], r[:, 4], r[:, 5]
    t_reach = t[np.argmax(z >= 69.0)] - 1.0
    assert 4.0 < t_reach < 12.0  # first order with time_const_s = 3 s: about 9 s
    assert z.max() - 70.0 < 0.5  # overshoot (measured none)
    assert abs(z[-1] - 70.0) < 0.1
    assert np.all((v > V - 1.0) & (v < V + 2.0))  # measured 17.0 .. 18.4 m/s
    assert np.all(np.abs(pitch_cmd) <= LIM + 1e-12)
    assert np.all(np.abs(pitch) <= LIM + 1e-9)
    # Energy is added by the throttle, not borrowed from speed.
    assert thr[(t > 1.0) & (t < 4.0)].mean() > 2.0 * thr[0]


def _ramp(deg: float, ff: bool, lead_s: float = 0.5):
    """A 20 m climb at `deg` starting at x = 50 m, read lead_s ahead at 17 m/s as
    `sim.flight.autopilot.autopilot.Autopilot` reads it (profile_lead_s). Returns the error
    z - z_plan(x)."""
    g = math.radians(deg)
    x_end = 50.0 + 20.0 / math.tan(g)

    def alt(t, s):
        return 50.0 + min(max((s.x_m + lead_s * V - 50.0) * math.tan(g), 0.0), 20.0)

    def gam(t, s):
        return g if ff and 50.0 <= s.x_m + lead_s * V < x_end else 0.0

    r = _fly(TECSParams(), alt, gam, t_end_s=20.0)
    z_plan = 50.0 + np.clip((r[:, 6] - 50.0) * math.tan(g), 0.0, 20.0)
    return r, r[:, 1] - z_plan


def test_planned_30deg_climb_feed_forward_tracks_the_ramp():
    """A 20 m climb at the 30 degree limit: the planned flight-path angle is fed forward, so the
    aircraft follows the ramp (behind it by the pitch and path lags, and by pitch trim: the
    pitch limit is 30 deg, so gamma tops out near 27.5 deg) and never exceeds the pitch limit."""
    r, err = _ramp(30.0, ff=True)
    assert err.min() > -5.0  # measured -4.1 m
    assert err.max() < 1.5  # measured 0.9 m
    assert abs(err[-1]) < 0.4
    assert np.all(np.abs(r[:, 3]) <= LIM + 1e-9)
    assert np.all(np.abs(r[:, 4]) <= LIM + 1e-12)
    assert np.all((r[:, 2] > V - 1.0) & (r[:, 2] < V + 3.0))  # measured 17.0 .. 19.4 m/s
    _, err_no_ff = _ramp(30.0, ff=False)
    assert err_no_ff.min() < -10.0  # measured -12.2 m: the feed-forward is doing the work


def test_planned_20deg_climb_within_a_metre_below():
    r, err = _ramp(20.0, ff=True)
    assert err.min() > -1.0  # measured -0.6 m
    assert err.max() < 3.0  # measured 2.7 m (ahead of the ramp: the lead)
    assert np.all((r[:, 2] > V - 1.5) & (r[:, 2] < V + 2.0))


def test_20m_descent_step_within_dive_limit():
    r = _fly(TECSParams(), lambda t, s: 50.0 if t < 1.0 else 30.0, lambda t, s: 0.0)
    assert (r[:, 1] - 30.0).min() > -0.5
    assert abs(r[-1, 1] - 30.0) < 0.1
    assert np.all(np.abs(r[:, 4]) <= LIM + 1e-12)
    assert np.all((r[:, 2] > V - 1.0) & (r[:, 2] < V + 2.5))
    assert r[:, 5].min() == pytest.approx(0.0)  # idle during the descent


def test_anti_windup_after_unreachable_climb_demand():
    """A weak engine cannot follow a 150 m climb demand: throttle and the climb saturate for
    15 s. Then the demand becomes "hold this height": the aircraft must settle there without a
    windup overshoot; integrators stay within their clamps throughout."""
    prm = TECSParams()
    m = PointMass(PointMassParams(thrust_static_n=12.0))
    st = m.reset(0.0, 0.0, 50.0, 0.0, V)
    tecs = TECS(prm)
    dt = 2 * m.dt_s
    thr_i_at_switch = None
    z_hold = None
    zs = []
    vmin = V
    for k in range(int(35.0 / dt)):
        t = k * dt
        if t >= 15.0 and z_hold is None:
            z_hold = st.z_m
            thr_i_at_switch = tecs.throttle_i_norm
        alt_cmd = 200.0 if z_hold is None else z_hold
        out = tecs.update(dt, TECSInput(st.z_m, st.vz_mps, st.airspeed_mps, V, alt_cmd, 0.0, V))
        assert abs(tecs.throttle_i_norm) <= prm.throttle_i_max_norm + 1e-12
        assert abs(tecs.pitch_i_rad) <= prm.pitch_i_max_rad + 1e-12
        st = m.step_attitude(0.0, out.pitch_cmd_rad, out.throttle_norm, 2)
        if z_hold is not None:
            zs.append(st.z_m)
        vmin = min(vmin, st.airspeed_mps)
    assert vmin > 12.5  # underspeed protection (measured 13.7 m/s; 9.1 m/s without it)
    assert thr_i_at_switch < 0.05  # frozen while the throttle was saturated
    zs = np.array(zs)
    assert zs.max() - z_hold < 2.0
    assert abs(zs[-1] - z_hold) < 0.3


def test_underspeed_protection_keeps_airspeed_on_unreachable_climb():
    def vmin(prm):
        m = PointMass(PointMassParams(thrust_static_n=12.0))
        st = m.reset(0.0, 0.0, 50.0, 0.0, V)
        tecs = TECS(prm)
        v = V
        for _ in range(int(15.0 / (2 * m.dt_s))):
            out = tecs.update(
                2 * m.dt_s, TECSInput(st.z_m, st.vz_mps, st.airspeed_mps, V, 200.0, 0.0, V)
            )
            st = m.step_attitude(0.0, out.pitch_cmd_rad, out.throttle_norm, 2)
            v = min(v, st.airspeed_mps)
        return v

    assert vmin(TECSParams()) > 12.5
    assert vmin(TECSParams(underspeed_mps=0.0)) < 10.5


def test_speed_weight_two_holds_speed_by_pitch():
    prm = replace(TECSParams(), speed_weight=2.0)
    r = _fly(
        prm,
        lambda t, s: 50.0,
        lambda t, s: 0.0,
        t_end_s=10.0,
        plant=PointMassParams(thrust_static_n=30.0),
    )
    assert np.abs(r[:, 2] - V).max() < 0.5


def test_invalid_input_raises():
    with pytest.raises(ValueError, match="dt_s"):
        TECS(TECSParams()).update(0.0, TECSInput(50.0, 0.0, V, V, 50.0, 0.0, V))
    with pytest.raises(ValueError, match="pitch_min_rad"):
        TECSParams(pitch_min_rad=0.5, pitch_max_rad=0.1)
    with pytest.raises(ValueError, match="speed_weight"):
        TECSParams(speed_weight=3.0)


def _step(tecs: TECS, n: int = 1, **kw) -> None:
    args = (
        dict(alt_m=50.0, alt_rate_mps=0.0, airspeed_mps=V, groundspeed_mps=V, alt_cmd_m=50.0)
        | {"gamma_cmd_rad": 0.0, "airspeed_cmd_mps": V}
        | kw
    )
    for _ in range(n):
        tecs.update(0.02, TECSInput(**args))


def test_throttle_map_gives_the_feed_forward_and_never_goes_below_its_floor():
    from sim.flight.autopilot.x8_thrust import X8_THROTTLE_MAP as MAP

    with_map = TECS(TECSParams(throttle_map=MAP))
    _step(with_map)
    assert with_map.throttle_norm == pytest.approx(MAP.throttle_for(0.0, V), abs=1e-9)
    line = TECS(TECSParams())
    for t in (with_map, line):  # a dive far below any steady descent
        _step(t, 50, alt_cmd_m=0.0, gamma_cmd_rad=-0.5)
    assert with_map.throttle_norm == pytest.approx(MAP.floor_norm(V))
    assert line.throttle_norm == 0.0


def test_vertical_curvature_leads_the_pitch_by_its_flight_path_angle_rate():
    kappa = 1.0 / 60.0
    p = TECSParams(pitch_lead_s=0.3, alpha_per_g_rad=0.04)
    a, b = TECS(p), TECS(p)
    _step(a)
    _step(b, kappa_v_cmd_1pm=kappa)
    gamma_rate = kappa * V
    assert b.pitch_cmd_rad - a.pitch_cmd_rad == pytest.approx(
        gamma_rate * (0.3 + 0.04 * V / 9.80665), rel=1e-9
    )
    assert b.throttle_norm == a.throttle_norm  # no throttle lead by default
    c = TECS(replace(p, throttle_lead_s=0.5))
    _step(c, kappa_v_cmd_1pm=kappa)
    assert c.throttle_norm > a.throttle_norm


def test_height_first_while_the_throttle_is_at_its_floor_up_to_the_overspeed():
    from sim.flight.autopilot.x8_thrust import X8_THROTTLE_MAP as MAP

    base = TECSParams(throttle_map=MAP, overspeed_mps=24.0)
    floor_w = replace(base, speed_weight_at_floor=0.0)
    height_only = replace(base, speed_weight=0.0)

    def pitch(params, airspeed, **kw):
        t = TECS(params)
        _step(t, 2, airspeed_mps=airspeed, **kw)
        return t.pitch_cmd_rad

    descent = {"alt_cmd_m": 30.0, "gamma_cmd_rad": -0.3}  # throttle pinned at the floor
    assert pitch(floor_w, 19.0, **descent) == pytest.approx(pitch(height_only, 19.0, **descent))
    assert pitch(floor_w, 19.0, **descent) != pytest.approx(pitch(base, 19.0, **descent))
    # over the overspeed: the airspeed counts again as with the normal weight
    assert pitch(floor_w, 25.0, **descent) == pytest.approx(pitch(base, 25.0, **descent))
    # not at the floor (level): the normal weight
    assert pitch(floor_w, 18.0) == pytest.approx(pitch(base, 18.0))


def test_new_parameters_take_effect_whole():
    """Parameters set on a running TECS (the glide replaces them) act at once and in full:
    from then on it commands bit for bit what a TECS made with them does from the same state,
    and not what it did before (the limits and gains `command` keeps of them follow)."""
    a = TECSParams()
    b = replace(
        a,
        climb_max_rad=math.radians(12.0),
        climb_rate_full_throttle_mps=5.0,
        sink_rate_idle_mps=3.0,
        throttle_lead_s=0.4,
        dive_max_rad=math.radians(10.0),
    )
    old, new, fresh = TECS(a), TECS(a), TECS(b)
    new.params = b
    for i in range(40):
        args = (0.05, 20.0 + 0.1 * i, 0.5, 16.0, 16.5, 60.0, 0.05, 17.0, 0.002)
        got, ref, was = new.command(*args), fresh.command(*args), old.command(*args)
        assert got == ref, i
    assert got != was
