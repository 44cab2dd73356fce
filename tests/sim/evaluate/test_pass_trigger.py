"""A camera fired by position on the covering passes (`camera.trigger_mode: passes`):
stations at both ends of every usable stretch of a pass, one roll margin inside each end, none
more than the spacing apart; planned frames at the stations exactly (level at a pass's end,
not interpolated into the turn after it); a flown track fires a station where it crosses it on
that pass; the timer keeps firing in the turns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.curves.trajectory import Primitive, Trajectory
from sim.evaluate.frames import frames_from_log, frames_from_plan
from sim.evaluate.trigger import ROLL_MARGIN_S, Trigger, pass_stations, station_times
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog

V = 17.0
H = 20.0
R = 40.0


def hairpin(z_req_end: float = H) -> Trajectory:
    """Pass 0 east 200 m from the origin, a left half circle (R 40), pass 1 west 200 m; the
    altitude climbs from H to `z_req_end` over the last 40 m of pass 1."""
    p0 = Primitive(0.0, 0.0, 0.0, 200.0, 0.0, "cover", 0)
    arc = Primitive(200.0, 0.0, 0.0, math.pi * R, 1.0 / R, "maneuver", 0)
    p1 = Primitive(200.0, 2 * R, math.pi, 200.0, 0.0, "cover", 1)
    total = 400.0 + math.pi * R
    return Trajectory(
        (p0, arc, p1),
        np.array([0.0, total - 40.0, total]),
        np.array([H, H, z_req_end]),
    )


TIMER = Trigger(interval_s=0.5)


def stations(traj: Trajectory, trig: Trigger = TIMER, **kw):
    return pass_stations(traj, trig, V, H, **kw)


def test_stations_at_both_ends_and_a_roll_margin_inside_them():
    st = stations(hairpin())
    d, m = 0.5 * V, ROLL_MARGIN_S * V  # 8.5 m, 10.2 m
    assert st.n_passes == 2
    for pid, (s0, s1) in enumerate([(0.0, 200.0), (200.0 + math.pi * R, 400.0 + math.pi * R)]):
        s = st.s_m[st.pass_id == pid]
        assert s[0] == pytest.approx(s0, abs=1e-9)
        assert s[-1] == pytest.approx(s1, abs=1e-5)
        assert s[1] - s[0] == pytest.approx(m) and s[-1] - s[-2] == pytest.approx(m, abs=1e-5)
        gaps = np.diff(s[1:-1])
        assert np.all(gaps <= d + 1e-9) and np.ptp(gaps) < 1e-9  # even, within the spacing
        # 2 ends + ceil((200 - 2 m) / d) + 1 between = 2 + 22 + 1
        assert s.size == 2 + math.ceil((200.0 - 2 * m) / d) + 1 == 25
    assert np.allclose(st.yaw_rad[st.pass_id == 1], math.pi)


def test_no_station_where_the_plan_leaves_the_altitude_band():
    # pass 1 climbs 10 m over its last 40 m: above H + 2 m after 8 m of the climb
    st = stations(hairpin(H + 10.0))
    s = st.s_m[st.pass_id == 1]
    start1 = 200.0 + math.pi * R
    assert s[-1] == pytest.approx(start1 + 160.0 + 8.0, abs=0.25)
    assert np.all(s <= start1 + 168.0 + 1e-9)


def test_distance_trigger_spacing_and_wind_ground_speed():
    st = stations(hairpin(), Trigger(distance_m=20.0))
    s = st.s_m[st.pass_id == 0]
    assert np.max(np.diff(s[1:-1])) <= 20.0 + 1e-9 and s.size == 2 + 9 + 1
    # a 5 m/s wind from the west: 22 m/s down pass 0, 12 m/s up pass 1
    st_w = stations(hairpin(), wind_enu_mps=(5.0, 0.0))
    s0, s1 = st_w.s_m[st_w.pass_id == 0], st_w.s_m[st_w.pass_id == 1]
    assert s0[1] - s0[0] == pytest.approx(ROLL_MARGIN_S * 22.0)
    assert s1[1] - s1[0] == pytest.approx(ROLL_MARGIN_S * 12.0)
    assert np.max(np.diff(s1[1:-1])) <= 0.5 * 12.0 + 1e-9


def test_planned_frames_at_stations_are_exact_and_level_at_the_pass_end():
    traj = hairpin()
    st = stations(traj, fire_between=False)
    fr = frames_from_plan(traj, V, Trigger(stations=st))
    assert len(fr) == len(st)
    np.testing.assert_allclose(fr.x_m, st.x_m, atol=1e-6)
    np.testing.assert_allclose(fr.y_m, st.y_m, atol=1e-6)
    # the last station of pass 0 is at the arc's start: level, not interpolated into the turn
    assert np.max(np.abs(fr.roll_rad)) < 1e-9
    with pytest.raises(ValueError, match="needs the planned Trajectory"):
        frames_from_plan(traj.sample(1.0), V, Trigger(stations=st))


def test_timer_keeps_firing_in_the_turn_only():
    traj = hairpin()
    st = stations(traj)
    fr = frames_from_plan(traj, V, Trigger(stations=st))
    turn = (fr.x_m > 200.0 + 1e-6) & (np.abs(fr.roll_rad) > 0.1)
    # the half circle lasts pi R / V = 7.4 s: the 0.5 s timer fires 14 or 15 times in it
    assert 14 <= int(turn.sum()) <= 15
    assert len(fr) == len(st) + int(turn.sum())


def log_of(x, y, t) -> FlightLog:
    n = t.shape[0]
    cols = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    cols.update(x_m=x, y_m=y, z_m=np.full(n, H), alt_agl_m=np.full(n, H))
    cols["t_ns"] = np.round(t * 1e9).astype(np.int64)
    cols["primitive"] = np.zeros(n, dtype=np.int64)
    return FlightLog.from_columns(cols)


def flown(traj: Trajectory, offset_m: float, rate_hz: float = 20.0, reverse: bool = False):
    """The trajectory flown at V, `offset_m` to the left of the path, sampled at rate_hz."""
    t = np.linspace(0.0, traj.length_m / V, math.ceil(traj.length_m / V * rate_hz) + 1)
    smp = traj.sample_at(V * t)
    x = smp.x_m - offset_m * np.sin(smp.yaw_rad)
    y = smp.y_m + offset_m * np.cos(smp.yaw_rad)
    if reverse:
        x, y = x[::-1], y[::-1]
    return t, x, y


def test_a_flown_track_fires_every_station_where_it_crosses_it():
    traj = hairpin()
    st = stations(traj, fire_between=False)
    t, x, y = flown(traj, 3.0)
    tt = station_times(t, x, y, st)
    # 3 m to the side of the path: the stations fire when it draws level with them (within
    # 2 ms at the pass ends, where the offset track already bends with the turn's arc)
    np.testing.assert_allclose(tt, st.s_m / V, atol=2e-3)
    inner = np.concatenate([np.diff(st.pass_id) == 0, [False]]) & np.concatenate(
        [[False], np.diff(st.pass_id) == 0]
    )
    np.testing.assert_allclose(tt[inner], st.s_m[inner] / V, atol=1e-9)
    fr = frames_from_log(log_of(x, y, t), Trigger(stations=st))
    assert len(fr) == len(st)


def test_a_track_off_the_gate_or_the_wrong_way_fires_nothing():
    traj = hairpin()
    st = stations(traj, fire_between=False)
    assert st.gate_m == 15.0
    t, x, y = flown(traj, 16.0)  # outside the 15 m gate on both passes
    assert station_times(t, x, y, st).size == 0
    t, x, y = flown(traj, 0.0, reverse=True)  # along the passes' lines, the wrong way
    assert station_times(t, x, y, st).size == 0


def test_a_pass_joined_late_fires_only_the_stations_it_crosses():
    traj = hairpin()
    st = stations(traj, fire_between=False)
    t, x, y = flown(traj, 0.0)
    late = t >= 50.0 / V  # the track starts 50 m into pass 0
    tt = station_times(t[late], x[late], y[late], st)
    s0 = st.s_m[st.pass_id == 0]
    assert tt.size == len(st) - int(np.sum(s0 < 50.0 - 1e-9))


def test_gps_noise_does_not_break_a_pass_into_pieces():
    # 1.5 m of position noise at 20 Hz flips the direction of single 0.85 m steps; the ground
    # track's direction is taken over 1 s, so every station still fires, near its time
    traj = hairpin()
    st = stations(traj, fire_between=False)
    t, x, y = flown(traj, 0.0)
    # start 20 m before pass 0, as a flight does (the noise may put the first sample past it)
    lead = np.arange(1, 25)[::-1] * (V / 20.0)
    t = np.concatenate([-lead / V, t])
    x, y = np.concatenate([-lead, x]), np.concatenate([np.zeros(lead.size), y])
    rng = np.random.default_rng(3)
    xn, yn = x + rng.normal(0.0, 1.5, x.size), y + rng.normal(0.0, 1.5, y.size)
    on_pass0 = (x[:-1] > 0.0) & (x[:-1] < 200.0) & (y[:-1] == 0.0)
    assert np.mean(np.diff(xn)[on_pass0] < 0.0) > 0.2  # many steps point backwards
    tt = station_times(t, xn, yn, st)
    assert tt.size == len(st)
    assert np.max(np.abs(tt - st.s_m / V)) < 0.5
