"""Clothoids (planner.curves.clothoid, the clothoid Primitive) and continuous-curvature Dubins
paths (planner.curves.ccturns): Fresnel values, continuity of position, heading and curvature,
the sharpness bound, the excess over Dubins, a hand-computed 180 degree turn."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.special
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.curves import ccturns, dubins
from planner.curves.clothoid import clothoid_xy, clothoid_xy_scalar, fresnel_cs
from planner.curves.trajectory import Primitive, Trajectory

R = 40.0
SIGMA = ccturns.sharpness_1pm2(17.0, math.radians(45.0))
CC = ccturns.CCTurn.of(R, SIGMA)
coord = st.floats(-300.0, 300.0, allow_nan=False)
yaw = st.floats(-7.0, 7.0, allow_nan=False)


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def test_fresnel_integrals_match_tabulated_values() -> None:
    # Abramowitz and Stegun table 7.7: C(1) = 0.7798934004, S(1) = 0.4382591474;
    # C(0.5) = 0.4923442259, S(0.5) = 0.0647324328
    c, s = fresnel_cs(np.array([1.0, 0.5, -1.0]))
    assert c == pytest.approx([0.7798934004, 0.4923442259, -0.7798934004], abs=1e-10)
    assert s == pytest.approx([0.4382591474, 0.0647324328, -0.4382591474], abs=1e-10)
    t = np.linspace(-6.0, 6.0, 241)  # many quadrature panels at the ends
    s_ref, c_ref = scipy.special.fresnel(t)
    c, s = fresnel_cs(t)
    assert np.max(np.abs(c - c_ref)) < 1e-13 and np.max(np.abs(s - s_ref)) < 1e-13


def test_clothoid_of_zero_sharpness_is_the_arc_and_scalar_matches_vector() -> None:
    k, s = 0.025, 30.0
    dx, dy = clothoid_xy(0.4, k, 0.0, s)
    assert float(dx) == pytest.approx((math.sin(0.4 + k * s) - math.sin(0.4)) / k, abs=1e-12)
    assert float(dy) == pytest.approx(-(math.cos(0.4 + k * s) - math.cos(0.4)) / k, abs=1e-12)
    v = clothoid_xy(0.3, -0.01, 2e-3, np.array([5.0, 17.0, -8.0]))
    for i, si in enumerate((5.0, 17.0, -8.0)):
        assert clothoid_xy_scalar(0.3, -0.01, 2e-3, si) == pytest.approx(
            (v[0][i], v[1][i]), abs=1e-12
        )


def test_clothoid_primitive_pose_curvature_and_sampling() -> None:
    p = Primitive(10.0, -5.0, 0.7, 16.0, 0.0, "maneuver", 2, sharpness_1pm2=SIGMA)
    x, y, h = p.end_pose()
    assert h == pytest.approx(0.7 + 0.5 * SIGMA * 16.0**2, abs=1e-15)
    assert p.end_curvature_1pm == pytest.approx(SIGMA * 16.0)
    assert p.center_xy() is None
    # chord check by a fine trapezoid of the heading integral
    u = np.linspace(0.0, 16.0, 200001)
    head = 0.7 + 0.5 * SIGMA * u * u
    assert x - 10.0 == pytest.approx(np.trapezoid(np.cos(head), u), abs=1e-8)
    assert y + 5.0 == pytest.approx(np.trapezoid(np.sin(head), u), abs=1e-8)
    arc = Primitive(x, y, h, 20.0, SIGMA * 16.0, "maneuver", 2)
    traj = Trajectory((p, arc), np.array([0.0, 36.0]), np.array([20.0, 20.0]))
    smp = traj.sample(0.5)
    on_ramp = smp.s_m < 16.0
    assert smp.curvature_1pm[on_ramp] == pytest.approx(SIGMA * smp.s_m[on_ramp])
    assert np.all(smp.curvature_1pm[~on_ramp] == SIGMA * 16.0)
    px, _, ph = p.pose_at(smp.s_m[on_ramp])
    assert np.allclose(smp.x_m[on_ramp], px, atol=1e-12)
    assert np.allclose(smp.yaw_rad[on_ramp], ph, atol=1e-15)


def test_turn_constants_and_a_hand_computed_180_degree_turn() -> None:
    # kmax 1/40, sigma 1e-3: ramps of L = 25 m, each turning delta = kmax L / 2 = 0.3125 rad
    cc = ccturns.CCTurn.of(40.0, 1e-3)
    assert cc.ramp_m == pytest.approx(25.0) and cc.delta_rad == pytest.approx(0.3125)
    # Omega from the Fresnel integrals: the ramp ends at sqrt(pi / sigma) (C, S)(L sqrt(sigma/pi))
    a = math.sqrt(math.pi / 1e-3)
    s_f, c_f = scipy.special.fresnel(25.0 / a)
    xo = a * c_f - 40.0 * math.sin(0.3125)
    yo = a * s_f + 40.0 * math.cos(0.3125)
    assert (cc.x_omega_m, cc.y_omega_m) == pytest.approx((xo, yo), abs=1e-10)
    assert cc.mu_rad == pytest.approx(math.atan(xo / yo))
    # a 180 deg turn: 2 L of ramps plus (pi - 2 delta) / kmax of arc = L + 40 pi = 150.6637 m;
    # by symmetry it ends at (0, 2 y_Omega) heading west
    path = ccturns.shortest_path(0.0, 0.0, 0.0, 0.0, 2.0 * yo, math.pi, 40.0, 1e-3)
    assert path.length_m == pytest.approx(25.0 + 40.0 * math.pi, abs=1e-9)
    assert path.length_m == pytest.approx(150.66370614, abs=1e-6)
    assert [p.sharpness_1pm2 for p in path.primitives()] == [1e-3, 0.0, -1e-3]


def test_small_deflections_keep_the_tangent_geometry() -> None:
    th = np.linspace(0.0, 2.0 * CC.delta_rad, 201)
    x, y = clothoid_xy(0.0, 0.0, SIGMA, CC.small_ramp_m(th))
    raw_pad = CC.x_omega_m - x + (CC.y_omega_m - y) * np.tan(th / 2.0)
    assert np.all(raw_pad >= -1e-12)  # the pads are never negative (no clamping needed)
    assert CC.pad_m(np.array([0.0]))[0] == pytest.approx(CC.x_omega_m)
    length = CC.turn_length_m(th)
    assert np.all(np.diff(length) > 0.0)  # monotone up to the full ramps
    assert length[-1] == pytest.approx(2.0 * CC.ramp_m, rel=1e-9)


def check_cc_path(path: ccturns.CCPath, goal: tuple[float, float, float]) -> None:
    """Continuous in position, heading and curvature; |k| <= kmax; |dk/ds| = sigma or 0;
    starts and ends straight; reaches the goal."""
    prims = path.primitives("maneuver", 4)
    x, y, h, k = path.x0_m, path.y0_m, path.yaw0_rad, 0.0
    for p in prims:
        assert math.hypot(p.x0_m - x, p.y0_m - y) < 1e-9
        assert abs(p.yaw0_rad - h) < 1e-12
        assert abs(p.curvature_1pm - k) < 1e-12
        assert abs(p.sharpness_1pm2) in (0.0, pytest.approx(SIGMA, rel=1e-12))
        assert max(abs(p.curvature_1pm), abs(p.end_curvature_1pm)) <= CC.kmax_1pm * (1 + 1e-12)
        x, y, h = p.end_pose()
        k = p.end_curvature_1pm
    assert abs(k) < 1e-12
    assert math.hypot(x - goal[0], y - goal[1]) < 1e-6
    assert abs(wrap(h - goal[2])) < 1e-9
    assert sum(p.length_m for p in prims) == pytest.approx(path.length_m, abs=1e-6)


@settings(max_examples=100, deadline=None)
@given(coord, coord, yaw, coord, coord, yaw)
def test_every_feasible_word_is_a_continuous_curvature_path(x0, y0, h0, x1, y1, h1) -> None:
    for word in ccturns.WORDS:
        path = ccturns.path_of_word(x0, y0, h0, x1, y1, h1, R, SIGMA, word)
        if path is not None:
            check_cc_path(path, (x1, y1, h1))
    best = ccturns.shortest_path(x0, y0, h0, x1, y1, h1, R, SIGMA)
    check_cc_path(best, (x1, y1, h1))
    # a CC path is a path of curvature <= 1/R: never shorter than Dubins
    assert best.length_m >= dubins.shortest_length(x0, y0, h0, x1, y1, h1, R) - 1e-9


def test_sampled_curvature_rate_never_exceeds_sigma() -> None:
    rng = np.random.default_rng(3)
    for _ in range(30):
        x1, y1 = rng.uniform(-200.0, 200.0, 2)
        h0, h1 = rng.uniform(-3.0, 3.0, 2)
        path = ccturns.shortest_path(0.0, 0.0, h0, x1, y1, h1, R, SIGMA)
        smp = Trajectory(path.primitives(), np.array([0.0, path.length_m]), np.zeros(2)).sample(
            0.25
        )
        ds = np.diff(smp.s_m)
        keep = ds > 1e-9
        rate = np.abs(np.diff(smp.curvature_1pm))[keep] / ds[keep]
        assert rate.max() <= SIGMA * (1.0 + 1e-9)
        assert np.max(np.abs(np.diff(smp.yaw_rad))) < 0.25 * CC.kmax_1pm + 1e-9


def test_matrix_matches_the_scalar_paths_and_the_pairwise_lengths() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.uniform(-150.0, 150.0, (7, 2)), rng.uniform(-150.0, 150.0, (6, 2))
    ha, hb = rng.uniform(-4.0, 4.0, 7), rng.uniform(-4.0, 4.0, 6)
    lengths, words = ccturns.lengths_matrix(a, ha, b, hb, R, SIGMA)
    for i in range(7):
        for j in range(6):
            p = ccturns.shortest_path(*a[i], ha[i], *b[j], hb[j], R, SIGMA)
            assert lengths[i, j] == pytest.approx(p.length_m, abs=1e-9)
            assert ccturns.WORDS[words[i, j]] == p.word
    pair = ccturns.lengths_pairwise(a[:6], ha[:6], b, hb, R, SIGMA)
    assert pair == pytest.approx(np.diag(lengths[:6, :6]), abs=1e-9)


def test_far_apart_the_excess_over_dubins_is_bounded() -> None:
    """Hand bound: a CC turn of deflection theta is ell(theta) = 2 L + (theta - 2 delta) R long
    from 2 delta up (L more than the arc R theta) and at most ell(2 delta) = 2 L below (the
    lengths rise with theta, above); the CSC straight between circles whose centres moved by
    eps = |(x_Omega, y_Omega - R)| changes by at most 2 (y_Omega - R) + 2 x_Omega less the
    2 x_Omega it loses, and the turns' angles by at most 2 eps / (d - 4 R_Omega) each. So for
    poses d apart: 0 <= CC - Dubins <= 4 L + 2 (y_Omega - R) + 8 R_Omega eps / (d - 4 R_Omega)."""
    rng = np.random.default_rng(11)
    n = 20000
    a = rng.uniform(-3000.0, 3000.0, (n, 2))
    b = rng.uniform(-3000.0, 3000.0, (n, 2))
    ha, hb = rng.uniform(-4.0, 4.0, n), rng.uniform(-4.0, 4.0, n)
    d = np.hypot(*(a - b).T)
    far = d > 20.0 * R
    cc = ccturns.lengths_pairwise(a, ha, b, hb, R, SIGMA)[far]
    du = dubins.lengths_pairwise(a, ha, b, hb, R)[far]
    eps = math.hypot(CC.x_omega_m, CC.y_omega_m - R)
    bound = 4.0 * CC.ramp_m + 2.0 * (CC.y_omega_m - R)
    bound = bound + 8.0 * CC.r_omega_m * eps / (d[far] - 4.0 * CC.r_omega_m)
    excess = cc - du
    assert excess.min() >= -1e-9
    assert np.all(excess <= bound)
    # measured: at most about 2 L (one ramp's worth per turn)
    assert excess.max() == pytest.approx(2.0 * CC.ramp_m, abs=0.5)


def test_sharpness_from_the_roll_rate() -> None:
    # sigma = g phidot / V^3: 45 deg/s at 17 m/s
    assert SIGMA == pytest.approx(9.80665 * math.radians(45.0) / 17.0**3, rel=1e-4)
    with pytest.raises(ValueError, match="positive"):
        ccturns.sharpness_1pm2(17.0, 0.0)
    with pytest.raises(ValueError, match="more than 90"):
        ccturns.CCTurn.of(40.0, 1e-6)
