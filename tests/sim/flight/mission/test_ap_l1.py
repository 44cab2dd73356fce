"""AP_L1_Control's waypoint and loiter law against hand-computed cases (sim.flight.mission.ap_l1).

Numbers for NAVL1_PERIOD 20 s, NAVL1_DAMPING 0.75 at a ground speed of 17 m/s:
L1 = 0.75 * 20 * 17 / pi = 81.1690 m, K = 4 * 0.75^2 = 2.25, K V^2 / L1 = 2.25 * 289 / 81.1690
= 8.01106 m/s^2 (the acceleration at sin(Nu) = 1).
"""

from __future__ import annotations

import math

import pytest

from sim.flight.mission.ap_l1 import ApL1, L1Gains, bank_for_accel_rad

L1_M = 81.1690
A_MAX = 8.01106
EAST = (17.0, 0.0)


def law(xtrack_i: float = 0.0) -> ApL1:
    return ApL1(L1Gains(period_s=20.0, damping=0.75, xtrack_i_gain=xtrack_i))


def test_l1_distance_and_line_capture_10_m_right_of_the_track():
    a = law()
    # 10 m south (right) of an eastbound leg, flying east: sin(Nu1) = -10 / 81.169 = -0.123200,
    # Nu = -0.123514 rad (turn left, towards the track), a = 8.01106 * -0.123200 = -0.98696
    acc = a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, -10.0, *EAST, 0.0)
    assert a.l1_dist_m == pytest.approx(L1_M, abs=1e-3)
    assert a.xtrack_left_m == pytest.approx(-10.0)
    assert a.nu_rad == pytest.approx(-0.123514, abs=1e-5)
    assert acc == pytest.approx(-0.98696, abs=1e-4)


def test_capture_angle_is_limited_to_45_degrees():
    a = law()
    for dy in (-200.0, -5000.0):  # far right of the track: Nu1 = -45 deg either way
        acc = a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, dy, *EAST, 0.0)
        assert a.nu_rad == pytest.approx(-math.pi / 4.0, abs=1e-9)
        assert acc == pytest.approx(-A_MAX * math.sqrt(0.5), abs=1e-4)  # -5.66466
    # 200 m left of the track the capture asks +45 deg (right); already heading 30 deg right of
    # the track's direction, Nu2 = -30 deg: Nu = 15 deg, a = 8.01106 * sin(15 deg) = 2.07341
    v = (17.0 * math.cos(math.radians(-30.0)), 17.0 * math.sin(math.radians(-30.0)))
    acc = a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, 200.0, *v, 0.0)
    assert a.nu_rad == pytest.approx(math.radians(15.0), abs=1e-9)
    assert acc == pytest.approx(2.07341, abs=1e-4)


def test_behind_a_flies_to_a():
    a = law()
    # 200 m west of A (more than L1 from A, along-track / distance = -1), flying north: A is
    # due east, 90 deg to the right: Nu = +pi/2, a = +8.01106
    acc = a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), -200.0, 0.0, 0.0, 17.0, math.pi / 2)
    assert a.nu_rad == pytest.approx(math.pi / 2.0)
    assert acc == pytest.approx(A_MAX, abs=1e-4)
    # within L1 of A, the same place behind it is flown as the line (Nu1 = 0, Nu2 = -90 deg)
    acc = a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), -50.0, 0.0, 0.0, 17.0, math.pi / 2)
    assert a.nu_rad == pytest.approx(math.pi / 2.0)  # the velocity is 90 deg left of the track


def test_past_b_by_three_seconds_flies_back_to_b():
    a = law()
    # B at x = 100; 3 s at 17 m/s is 51 m: at x = 161, 5 m north, flying east, the law turns
    # back to B, the short way (right, B is a little south of the reversed course): Nu limited
    acc = a.update_waypoint(0.1, (0.0, 0.0), (100.0, 0.0), 161.0, 5.0, *EAST, 0.0)
    assert a.nu_rad == pytest.approx(math.pi / 2.0)
    assert acc == pytest.approx(A_MAX, abs=1e-4)
    # at x = 150 (less than 3 s past B) the line is still flown: 5 m left -> turn right a bit
    acc = a.update_waypoint(0.1, (0.0, 0.0), (100.0, 0.0), 150.0, 5.0, *EAST, 0.0)
    assert a.nu_rad == pytest.approx(math.asin(5.0 / L1_M), abs=1e-5)


def test_cross_track_integrator_only_near_the_track():
    a = law(xtrack_i=0.02)
    # 2 m left: Nu1 = asin(2 / 81.169) = 0.024642 rad (< 5 deg): the integrator adds
    # 0.02 * 0.024642 * 0.1 = 4.9284e-5 rad per 0.1 s update
    a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, 2.0, *EAST, 0.0)
    assert a.xtrack_i_rad == pytest.approx(4.9284e-5, rel=1e-3)
    a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, 2.0, *EAST, 0.0)
    assert a.xtrack_i_rad == pytest.approx(2 * 4.9284e-5, rel=1e-3)
    # 10 m off (Nu1 = 7.1 deg): no integration
    a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, 10.0, *EAST, 0.0)
    assert a.xtrack_i_rad == pytest.approx(2 * 4.9284e-5, rel=1e-3)


def test_turn_distance_scales_with_the_turn_angle():
    a = law()
    a.update_waypoint(0.1, (0.0, 0.0), (1000.0, 0.0), 100.0, 0.0, *EAST, 0.0)
    assert a.turn_distance_m(90.0, 120.0) == pytest.approx(L1_M, abs=1e-3)  # min(90, L1)
    assert a.turn_distance_m(90.0, -45.0) == pytest.approx(L1_M / 2.0, abs=1e-3)
    assert a.turn_distance_m(30.0, 30.0) == pytest.approx(10.0)
    assert a.turn_distance_m(30.0, 0.0) == 0.0


def test_loiter_on_the_circle_is_the_centripetal_demand():
    a = law()
    # on a 60 m clockwise circle, north of the centre, flying east: a = V^2 / R = 4.81667 right
    acc = a.update_loiter((0.0, 0.0), 60.0, 1, 0.0, 60.0, *EAST, 0.0)
    assert a.on_circle
    assert acc == pytest.approx(289.0 / 60.0, abs=1e-6)
    # the same place counter-clockwise (flying west): left
    acc = a.update_loiter((0.0, 0.0), 60.0, -1, 0.0, 60.0, -17.0, 0.0, math.pi)
    assert acc == pytest.approx(-289.0 / 60.0, abs=1e-6)
    # 10 m outside, still tangent: PD adds Kx e = (2 pi / 20)^2 * 10 = 0.98696, centripetal
    # 289 / 70 = 4.12857: 5.11553 right (the capture law asks more, 8.01106, so the circle's)
    acc = a.update_loiter((0.0, 0.0), 60.0, 1, 0.0, 70.0, *EAST, 0.0)
    assert acc == pytest.approx(0.98696 + 289.0 / 70.0, abs=1e-4)


def test_loiter_capture_from_far_outside_heads_for_the_centre():
    a = law()
    # 500 m east of the centre flying west, straight at it: Nu = 0, capture demand 0 < circle's
    acc = a.update_loiter((0.0, 0.0), 60.0, 1, 500.0, 0.0, -17.0, 0.0, math.pi)
    assert not a.on_circle
    assert acc == pytest.approx(0.0, abs=1e-9)


def test_bank_is_atan_of_the_demand_within_the_roll_limit():
    assert bank_for_accel_rad(9.80665, math.radians(60)) == pytest.approx(math.pi / 4)
    assert bank_for_accel_rad(-100.0, math.radians(45)) == pytest.approx(-math.pi / 4)
