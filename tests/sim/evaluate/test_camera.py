"""Camera footprints: attitude conventions and corners computed by hand (pinhole over z = 0)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.mission import CameraSpec
from sim.evaluate.camera import body_to_enu, corner_rays_body, ground_footprints

CAM = CameraSpec(fov_x_rad=math.radians(74.0), fov_y_rad=math.radians(50.0))


def test_body_axes_in_enu_for_heading_north():
    # yaw = pi/2 (ENU) is heading north: body x forward -> north, body y right -> east,
    # body z down -> -up.
    r = body_to_enu(0.0, 0.0, math.pi / 2)[0]
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(r @ [0, 1, 0], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(r @ [0, 0, 1], [0, 0, -1], atol=1e-12)


def test_roll_right_wing_down_lowers_right_wing_and_nose_up_raises_nose():
    r = body_to_enu(math.radians(30.0), 0.0, 0.0)[0]  # heading east, right wing = south
    right_wing = r @ [0, 1, 0]
    assert right_wing[2] == pytest.approx(-math.sin(math.radians(30.0)))
    r = body_to_enu(0.0, math.radians(20.0), 0.0)[0]
    nose = r @ [1, 0, 0]
    assert nose[2] == pytest.approx(math.sin(math.radians(20.0)))
    assert nose[0] == pytest.approx(math.cos(math.radians(20.0)))


@settings(max_examples=50, deadline=None)
@given(
    st.floats(-1.5, 1.5),
    st.floats(-1.5, 1.5),
    st.floats(-10.0, 10.0),
)
def test_rotation_is_proper_orthonormal(roll, pitch, yaw):
    r = body_to_enu(roll, pitch, yaw)[0]
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_level_footprint_is_the_swath_rectangle():
    h = 20.0
    fp, ok = ground_footprints(CAM, 100.0, 50.0, h, 0.0, 0.0, 0.0)
    assert ok[0]
    half_across = h * math.tan(math.radians(37.0))  # 15.07 m: swath 30.14 m
    half_along = h * math.tan(math.radians(25.0))
    # Heading east: forward-right, forward-left, back-left, back-right (CCW from above).
    want = [
        [100 + half_along, 50 - half_across],
        [100 + half_along, 50 + half_across],
        [100 - half_along, 50 + half_across],
        [100 - half_along, 50 - half_across],
    ]
    np.testing.assert_allclose(fp[0], want, atol=1e-9)
    assert 2 * half_across == pytest.approx(CAM.swath_m(h))


def test_roll_shifts_footprint_out_of_the_turn_by_hand():
    # Heading east, roll phi right wing down: in the body y-z plane the right edge ray leans
    # a - phi from the vertical (towards the right = south), the left edge ray a + phi (north).
    h, phi, a = 20.0, math.radians(10.0), math.radians(37.0)
    fp, _ = ground_footprints(CAM, 0.0, 0.0, h, phi, 0.0, 0.0)
    ys = np.sort(np.unique(np.round(fp[0, :, 1], 9)))
    assert ys[0] == pytest.approx(-h * math.tan(a - phi))
    assert ys[-1] == pytest.approx(h * math.tan(a + phi))


def test_footprint_under_roll_pitch_yaw_matches_hand_trigonometry():
    h, x0, y0 = 25.0, 10.0, -5.0
    phi, theta, yaw = math.radians(8.0), math.radians(-5.0), math.radians(30.0)
    cam = CameraSpec(fov_x_rad=math.radians(60.0), fov_y_rad=math.radians(40.0))
    ta, tb = math.tan(math.radians(30.0)), math.tan(math.radians(20.0))
    fp, ok = ground_footprints(cam, x0, y0, h, phi, theta, yaw)
    assert ok[0]
    want = []
    for sf, sr in [(1, 1), (1, -1), (-1, -1), (-1, 1)]:
        # Corner ray in body FRD: (forward, right, down) = (sf tb, sr ta, 1).
        f, rt, d = sf * tb, sr * ta, 1.0
        # Roll about the forward axis (right wing down): right -> r cos phi - d sin phi ...
        f1, r1, d1 = (
            f,
            rt * math.cos(phi) - d * math.sin(phi),
            rt * math.sin(phi) + d * math.cos(phi),
        )
        # Pitch about the right axis (nose up): forward gains the down part.
        f2 = f1 * math.cos(theta) + d1 * math.sin(theta)
        r2 = r1
        d2 = -f1 * math.sin(theta) + d1 * math.cos(theta)
        # Hit the ground at depth h: horizontal offsets forward and right.
        fwd, right = h * f2 / d2, h * r2 / d2
        # ENU: forward = (cos yaw, sin yaw), right = (sin yaw, -cos yaw).
        want.append(
            [
                x0 + fwd * math.cos(yaw) + right * math.sin(yaw),
                y0 + fwd * math.sin(yaw) - right * math.cos(yaw),
            ]
        )
    np.testing.assert_allclose(fp[0], want, atol=1e-9)


def test_nose_up_moves_footprint_forward():
    h, th = 20.0, math.radians(10.0)
    fp, _ = ground_footprints(CAM, 0.0, 0.0, h, 0.0, th, math.pi / 2)  # heading north
    b = math.radians(25.0)
    assert fp[0, :, 1].max() == pytest.approx(h * math.tan(b + th))
    assert fp[0, :, 1].min() == pytest.approx(-h * math.tan(b - th))


def test_mount_tilt_composes_like_attitude():
    tilted = CameraSpec(CAM.fov_x_rad, CAM.fov_y_rad, tilt_roll_rad=0.1, tilt_pitch_rad=-0.05)
    a, _ = ground_footprints(tilted, 0.0, 0.0, 20.0, 0.0, 0.0, 0.3)
    b, _ = ground_footprints(CAM, 0.0, 0.0, 20.0, 0.1, -0.05, 0.3)
    np.testing.assert_allclose(a, b, atol=1e-9)
    rays = corner_rays_body(tilted)
    assert rays.shape == (4, 3)


def test_ray_at_horizon_invalidates_frame_and_ground_level_camera():
    # Across-track half angle 37 deg: a roll of 53 deg puts the left edge ray on the horizon.
    fp, ok = ground_footprints(
        CAM, [0, 0, 0, 0], [0, 0, 0, 0], [20, 20, 20, 0], [0.5, math.radians(53), 1.2, 0], 0, 0
    )
    assert ok.tolist() == [True, False, False, False]
    assert np.all(np.isnan(fp[~ok]))
    assert np.all(np.isfinite(fp[ok]))


@settings(max_examples=50, deadline=None)
@given(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(-7.0, 7.0), st.floats(5.0, 200.0))
def test_footprints_are_ccw_and_contain_the_boresight_point(roll, pitch, yaw, h):
    fp, ok = ground_footprints(CAM, 3.0, -2.0, h, roll, pitch, yaw)
    assert ok[0]
    x, y = fp[0, :, 0], fp[0, :, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area > 0
    # Level footprint area scales with h^2 (and tilting only enlarges it).
    level = (2 * h * math.tan(math.radians(37))) * (2 * h * math.tan(math.radians(25)))
    assert area >= level * (1 - 1e-9)
    # The boresight (body z) hits the ground inside the footprint.
    d = body_to_enu(roll, pitch, yaw)[0] @ [0, 0, 1]
    bx, by = 3.0 + h * d[0] / -d[2], -2.0 + h * d[1] / -d[2]
    ex, ey = np.roll(x, -1) - x, np.roll(y, -1) - y
    assert np.all(ex * (by - y) - ey * (bx - x) > 0)
