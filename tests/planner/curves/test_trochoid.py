"""Minimum-time paths in a steady wind (planner.curves.trochoid): kinematics, bounds, zero-wind
limit."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.curves import dubins
from planner.curves import trochoid as tr
from planner.curves.trajectory import Trajectory

V, R = 17.0, 40.0


def rk4_end(path: tr.TrochoidPath, dt_s: float = 2e-3) -> np.ndarray:
    """Integrate x' = V cos psi + Wx, y' = V sin psi + Wy, psi' = u piece by piece (RK4)."""
    wx, wy = path.wind_enu_mps
    v, r = path.airspeed_mps, path.radius_m

    def f(s, u):
        return np.array([v * math.cos(s[2]) + wx, v * math.sin(s[2]) + wy, u])

    s = np.array([path.x0_m, path.y0_m, path.air_yaw0_rad])
    for letter, seg in zip(path.word, path.segment_lengths_m, strict=True):
        u = {"L": v / r, "R": -v / r, "S": 0.0}[letter]
        dur = seg / v
        n = max(1, round(dur / dt_s))
        h = dur / n
        for _ in range(n):
            k1 = f(s, u)
            k2 = f(s + h / 2 * k1, u)
            k3 = f(s + h / 2 * k2, u)
            k4 = f(s + h * k3, u)
            s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return s


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


poses = st.tuples(st.floats(-150, 150), st.floats(-150, 150), st.floats(-math.pi, math.pi))
winds = st.tuples(st.floats(0.0, 8.0), st.floats(-math.pi, math.pi)).map(
    lambda sw: (sw[0] * math.cos(sw[1]), sw[0] * math.sin(sw[1]))
)


@settings(max_examples=25, deadline=None)
@given(a=poses, b=poses, w=winds)
def test_ground_track_is_the_integrated_kinematic_model(a, b, w):
    path = tr.shortest_trochoid(a[0], a[1], a[2], b[0], b[1], b[2], V, R, w)
    end = rk4_end(path)
    assert math.hypot(end[0] - b[0], end[1] - b[1]) < 0.5
    assert abs(math.degrees(wrap(end[2] - b[2]))) < 0.5
    # the dense ground primitives end there too, with the ground course of the crabbed heading
    prims = path.ground_primitives()
    if not prims:  # start = goal: the empty path
        assert path.time_s == 0.0
        return
    xe, ye, yawe = prims[-1].end_pose()
    course = math.atan2(V * math.sin(b[2]) + w[1], V * math.cos(b[2]) + w[0])
    assert math.hypot(xe - b[0], ye - b[1]) < 0.5
    assert abs(math.degrees(wrap(yawe - course))) < 0.5
    # and they are chained: each starts where the previous ended
    for p, q in itertools.pairwise(prims):
        x, y, _ = p.end_pose()
        assert math.hypot(x - q.x0_m, y - q.y0_m) < 1e-6


@settings(max_examples=15, deadline=None)
@given(a=poses, b=poses, w=winds)
def test_air_turn_rate_within_v_over_r_and_ground_curvature_formula(a, b, w):
    path = tr.shortest_trochoid(a[0], a[1], a[2], b[0], b[1], b[2], V, R, w)
    smp = path.sample(0.01)
    assert np.max(np.abs(smp.air_turn_rate_radps)) <= V / R * (1 + 1e-12)
    # ground curvature = course rate / ground speed, by finite differences
    t = smp.t_s
    ok = np.diff(t) > 1e-6
    dcourse = np.diff(np.unwrap(smp.course_rad))[ok] / np.diff(t)[ok]
    mid_k = 0.5 * (smp.curvature_1pm[:-1] + smp.curvature_1pm[1:])[ok]
    mid_v = 0.5 * (smp.groundspeed_mps[:-1] + smp.groundspeed_mps[1:])[ok]
    same_piece = (np.diff(smp.air_turn_rate_radps) == 0)[ok]
    np.testing.assert_allclose(
        dcourse[same_piece] / mid_v[same_piece], mid_k[same_piece], atol=2e-4
    )


def test_arc_fit_is_within_its_tolerance_of_the_true_track():
    w = (0.0, -8.0)
    a0 = float(tr.crab_heading(0.0, V, w))
    a1 = float(tr.crab_heading(math.pi, V, w))
    for tol in (0.05, 0.01, 0.002):
        path = tr.shortest_trochoid(0.0, 0.0, a0, 0.0, 30.0, a1, V, R, w)
        prims = path.ground_primitives(tol_m=tol)
        traj = Trajectory(prims, np.array([0.0, 1.0]), np.zeros(2))
        # dense truth, distance to the primitive chain (nearest sample of a 1 cm sampling)
        truth = path.sample(0.002)
        fit = traj.sample(0.01)
        d = np.min(
            np.hypot(truth.x_m[:, None] - fit.x_m[None, :], truth.y_m[:, None] - fit.y_m[None, :]),
            axis=1,
        )
        assert np.max(d) <= tol + 0.01
    # a tighter tolerance takes more primitives
    assert len(path.ground_primitives(tol_m=0.002)) >= len(path.ground_primitives(tol_m=0.05))


def test_zero_wind_is_dubins():
    rng = np.random.default_rng(3)
    n = 40
    sxy, exy = rng.uniform(-200, 200, (n, 2)), rng.uniform(-200, 200, (n, 2))
    syaw, eyaw = rng.uniform(-3, 3, n), rng.uniform(-3, 3, n)
    t, _ = tr.times_matrix(sxy, syaw, exy, eyaw, V, R, (0.0, 0.0))
    length, _ = dubins.lengths_matrix(sxy, syaw, exy, eyaw, R)
    np.testing.assert_allclose(t * V, length, rtol=0, atol=1e-9)
    path = tr.shortest_trochoid(*sxy[0], syaw[0], *exy[1], eyaw[1], V, R, (0.0, 0.0))
    ref = dubins.shortest_path(*sxy[0], syaw[0], *exy[1], eyaw[1], R)
    assert path.word == ref.word
    assert path.time_s * V == pytest.approx(ref.length_m, abs=1e-9)


def test_matrix_pairwise_and_single_agree_and_bound_below():
    rng = np.random.default_rng(5)
    n = 12
    sxy, exy = rng.uniform(-120, 120, (n, 2)), rng.uniform(-120, 120, (n, 2))
    syaw, eyaw = rng.uniform(-3, 3, n), rng.uniform(-3, 3, n)
    w = (4.0, -5.0)
    t, _ = tr.times_matrix(sxy, syaw, exy, eyaw, V, R, w)
    tp = tr.times_pairwise(sxy, syaw, exy, eyaw, V, R, w)
    np.testing.assert_allclose(np.diag(t), tp, rtol=1e-12)
    for i in range(3):
        p = tr.shortest_trochoid(*sxy[i], syaw[i], *exy[i], eyaw[i], V, R, w)
        assert p.time_s == pytest.approx(tp[i], abs=1e-6)  # roots to 1 micrometre
    # no path is faster than flying the straight line at the best ground speed
    d = np.hypot(*(exy - sxy).T)
    assert np.all(tp >= d / (V + math.hypot(*w)) - 1e-9)


def test_straight_along_the_wind_is_exact():
    w = (5.0, 0.0)
    # crabbed heading along +x is 0: downwind 100 m at 22 m/s, upwind at 12 m/s
    assert tr.shortest_trochoid(0, 0, 0.0, 100, 0, 0.0, V, R, w).time_s == pytest.approx(100 / 22)
    t_up = tr.shortest_trochoid(100, 0, math.pi, 0, 0, math.pi, V, R, w).time_s
    assert t_up == pytest.approx(100 / 12)


def test_crab_heading_flies_the_course_at_the_ground_speed():
    w = (3.0, -6.0)
    chi = np.linspace(-math.pi, math.pi, 37)
    psi = tr.crab_heading(chi, V, w)
    vx, vy = V * np.cos(psi) + w[0], V * np.sin(psi) + w[1]
    np.testing.assert_allclose(np.arctan2(vy, vx), np.arctan2(np.sin(chi), np.cos(chi)), atol=1e-12)
    np.testing.assert_allclose(np.hypot(vx, vy), tr.ground_speed(chi, V, w), rtol=1e-12)


def test_bad_input_raises_one_line_value_errors():
    cases = [
        dict(wind_enu_mps=(17.0, 0.0)),  # at the airspeed
        dict(wind_enu_mps=(12.0, 13.0)),  # above it
        dict(wind_enu_mps=(float("nan"), 0.0)),
        dict(bank_max_rad=math.radians(30.0)),  # 40 m at 17 m/s needs 36.4 deg
        dict(radius_m=0.0),
        dict(airspeed_mps=-1.0),
    ]
    for c in cases:
        kw = dict(airspeed_mps=V, radius_m=R, wind_enu_mps=(3.0, 0.0), bank_max_rad=None)
        kw.update(c)
        with pytest.raises(ValueError) as e:
            tr.shortest_trochoid(0, 0, 0, 100, 0, 0, **kw)
        assert "\n" not in str(e.value)
    with pytest.raises(ValueError, match="at or above the airspeed"):
        tr.times_matrix(np.zeros((1, 2)), [0.0], np.ones((1, 2)), [0.0], V, R, (0.0, 17.0))
    with pytest.raises(ValueError, match="shape"):
        tr.times_matrix(np.zeros((1, 3)), [0.0], np.ones((1, 2)), [0.0], V, R, (0.0, 1.0))
    # the bank the air-relative turn needs is independent of the wind: 36.4 deg passes at 40 deg
    tr.check_wind(V, R, (8.0, 0.0), math.radians(40.0))


def test_pairwise_calls_refuse_sides_of_different_length():
    import numpy as np

    from planner.curves import trochoid

    a_xy, b_xy = np.zeros((2, 2)), np.array([[100.0, 0.0], [0.0, 100.0], [50.0, 50.0]])
    a_yaw, b_yaw = np.zeros(2), np.zeros(3)
    for fn, name in (
        (trochoid.times_pairwise, "times_pairwise"),
        (trochoid.shortest_trochoids, "shortest_trochoids"),
    ):
        with pytest.raises(ValueError, match=f"{name} needs arrays of one length N"):
            fn(a_xy, a_yaw, b_xy, b_yaw, 17.0, 40.0, (3.0, 0.0))
