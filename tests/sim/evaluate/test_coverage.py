"""Coverage evaluator: swath x length, occlusion shadows and usability, computed by hand."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from planner.curves.trajectory import Primitive, Trajectory
from planner.mission import CameraSpec, Obstacle
from sim.evaluate import raster
from sim.evaluate.coverage import CoverageSettings, evaluate_frames, evaluate_log, evaluate_plan
from sim.evaluate.frames import Frames, frames_from_log, frames_from_plan
from sim.evaluate.trigger import Trigger
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog

CAM = CameraSpec(fov_x_rad=math.radians(74.0), fov_y_rad=math.radians(50.0))
H = 20.0
HALF_ACROSS = H * math.tan(math.radians(37.0))  # 15.071 m
HALF_ALONG = H * math.tan(math.radians(25.0))  # 9.326 m
FIELD = ((0.0, 0.0), (200.0, 0.0), (200.0, 60.0), (0.0, 60.0))
RES = 0.5


def make_log(t_s, x, y, z, roll=0.0, pitch=0.0, yaw=0.0) -> FlightLog:
    t_s = np.asarray(t_s, dtype=float)
    n = t_s.shape[0]
    cols = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    cols.update(
        x_m=np.broadcast_to(x, (n,)),
        y_m=np.broadcast_to(y, (n,)),
        z_m=np.broadcast_to(z, (n,)),
        alt_agl_m=np.broadcast_to(z, (n,)),
        roll_rad=np.broadcast_to(roll, (n,)),
        pitch_rad=np.broadcast_to(pitch, (n,)),
        yaw_rad=np.broadcast_to(yaw, (n,)),
    )
    cols["t_ns"] = np.round(t_s * 1e9).astype(np.int64)
    cols["primitive"] = np.zeros(n, dtype=np.int64)
    return FlightLog.from_columns(cols)


def straight_log(x_start=-50.0, x_end=250.0, y=30.0, z=H, speed=20.0, rate_hz=100.0, **att):
    t = np.arange(0.0, (x_end - x_start) / speed + 1e-9, 1.0 / rate_hz)
    return make_log(t, x_start + speed * t, y, z, **att)


def test_trigger_validation():
    with pytest.raises(ValueError, match="exactly one"):
        Trigger()
    with pytest.raises(ValueError, match="exactly one"):
        Trigger(interval_s=1.0, distance_m=5.0)
    with pytest.raises(ValueError, match="positive"):
        Trigger(interval_s=-1.0)


def test_straight_level_pass_covers_swath_times_length():
    res = evaluate_log(
        straight_log(), FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H, resolution_m=RES)
    )
    swath = 2 * HALF_ACROSS  # 30.14 m
    # The pass runs past both ends of the 200 m field: covered = swath x 200 within a cell
    # along each of the four sides of the covered strip.
    assert res.covered_area_m2 == pytest.approx(swath * 200.0, abs=2 * (200 + swath) * RES)
    assert res.field_area_m2 == pytest.approx(200.0 * 60.0)
    assert res.coverage == pytest.approx(swath * 200.0 / 12000.0, abs=0.02)
    assert res.gap_area_m2 == pytest.approx(res.field_area_m2 - res.covered_area_m2)
    # The strip is y in [30 - 15.07, 30 + 15.07]: cell rows with centres 15.25 .. 44.75.
    col = res.count[:, 200]
    yc = res.origin_xy[1] + (np.arange(res.count.shape[0]) + 0.5) * RES
    np.testing.assert_array_equal(col > 0, np.abs(yc - 30.0) <= HALF_ACROSS)
    # Frames 10 m apart with a 18.65 m long footprint: every covered cell seen once or twice.
    assert set(np.unique(res.count[res.count > 0])) <= {1, 2}
    # Two gaps (south and north strips), exactly the uncovered raster area, built at the first
    # read only (a sweep's planned coverage never reads them), then kept.
    assert "gaps" not in vars(res)
    assert len(res.gaps) == 2 and vars(res)["gaps"] is res.gaps
    south, north = sorted(res.gaps, key=lambda g: g.bounds[1])
    assert south.bounds[1] == pytest.approx(res.origin_xy[1]) and north.bounds[3] == pytest.approx(
        res.origin_xy[1] + res.count.shape[0] * RES
    )
    assert sum(g.area for g in res.gaps) == pytest.approx(res.gap_area_m2)
    assert res.n_frames == 31 and res.n_usable_frames == 31
    assert res.footprints_xy.shape == (31, 4, 2)
    # Slivers below the minimum area are dropped from `gaps` but still counted.
    res2 = evaluate_log(
        straight_log(),
        FIELD,
        CAM,
        Trigger(interval_s=0.5),
        CoverageSettings(H, min_gap_area_m2=5000.0),
    )
    assert res2.gaps == () and res2.gap_area_m2 == pytest.approx(res.gap_area_m2)


def test_distance_trigger_frame_count_and_spacing():
    log = straight_log(speed=17.0)  # 100 Hz samples: last x is 299.88 m
    fr = frames_from_log(log, Trigger(distance_m=12.0))
    assert log.x_m[-1] - log.x_m[0] == pytest.approx(299.88)
    assert len(fr) == 25  # s = 0, 12, ..., 288
    np.testing.assert_allclose(np.diff(fr.x_m), 12.0, atol=1e-9)


def test_yaw_is_interpolated_unwrapped():
    # Heading west, yaw jittering across the +-pi seam: no frame may face east.
    t = np.arange(0.0, 10.0, 0.01)
    yaw = np.where(np.arange(t.size) % 2 == 0, math.pi - 0.01, -math.pi + 0.01)
    fr = frames_from_log(make_log(t, 100.0 - 20.0 * t, 30.0, H, yaw=yaw), Trigger(interval_s=0.37))
    assert np.all(np.cos(fr.yaw_rad) < -0.999)


def test_wall_beside_the_path_casts_the_hand_computed_shadow():
    # Camera along y = 0 at 20 m, across-track half angle 45 deg (sees y in [-20, 20]).
    # A wall y in [5, 6], 10 m tall, along the whole pass. The sight line to ground y descends
    # linearly from 20 m, so it is below 10 m over the horizontal distances [y/2, y]; it meets
    # the wall iff [y/2, y] meets [5, 6], i.e. y in [5, 12]. So cells 5 < y < 12 are hidden.
    cam = CameraSpec(fov_x_rad=math.radians(90.0), fov_y_rad=math.radians(50.0))
    field = ((0.0, -20.0), (200.0, -20.0), (200.0, 20.0), (0.0, 20.0))
    wall = Obstacle(((-100.0, 5.0), (300.0, 5.0), (300.0, 6.0), (-100.0, 6.0)), 10.0, "wall")
    log = straight_log(y=0.0)
    res = evaluate_log(
        log, field, cam, Trigger(interval_s=0.5), CoverageSettings(H, obstacles=(wall,))
    )
    yc = res.origin_xy[1] + (np.arange(res.count.shape[0]) + 0.5) * RES
    seen_want = (yc < 5.0) | (yc > 12.0)
    np.testing.assert_array_equal(np.all(res.count > 0, axis=1), seen_want)
    np.testing.assert_array_equal(np.any(res.count > 0, axis=1), seen_want)
    assert res.gap_area_m2 == pytest.approx(7.0 * 200.0)
    # The same wall 10 m below the camera's reach (height 0) hides nothing.
    low = Obstacle(wall.polygon_xy, 0.0)
    assert (
        evaluate_log(
            log, field, cam, Trigger(interval_s=0.5), CoverageSettings(H, obstacles=(low,))
        ).coverage
        == 1
    )


def test_tower_shadow_of_one_frame_by_hand():
    # One frame: camera at (101, 0, 20), heading east. Tower x in [100, 102], y in [8, 10],
    # 10 m tall. A point of the tower's top projects from the camera to the ground at
    # C + 2 (P - C), so its top maps to x in [99, 103], y in [16, 20]; the shadow is the hull of
    # the base and that: vertices (100,8) (102,8) (103,16) (103,20) (99,20) (99,16).
    cam = CameraSpec(fov_x_rad=math.radians(100.0), fov_y_rad=math.radians(90.0))
    tower = Obstacle(((100.0, 8.0), (102.0, 8.0), (102.0, 10.0), (100.0, 10.0)), 10.0)
    field = ((90.0, 0.0), (110.0, 0.0), (110.0, 25.0), (90.0, 25.0))
    log = make_log([0.0, 0.01], [101.0, 101.0], 0.0, H)
    res = evaluate_log(
        log, field, cam, Trigger(interval_s=1.0), CoverageSettings(H, obstacles=(tower,))
    )
    assert res.n_usable_frames == 1

    def seen(x, y):
        i = int((x - res.origin_xy[0]) / RES)
        j = int((y - res.origin_xy[1]) / RES)
        return bool(res.count[j, i] > 0)

    assert not seen(101.25, 12.25)  # behind the tower
    assert not seen(101.25, 9.25)  # under it
    assert not seen(99.75, 17.25)  # in the projected top
    assert not seen(99.75, 12.25)  # edge (100,8)-(99,16) at y = 12.25 is x = 99.47
    assert seen(99.25, 12.25)
    assert seen(101.25, 21.25)  # beyond the top's shadow
    assert seen(98.75, 18.25) and seen(103.75, 18.25)
    assert seen(101.25, 7.25)  # in front of it
    # Shadow area: a trapezoid y 8..16 (width 2 -> 4, 24 m^2) plus a 4 x 4 square = 40 m^2;
    # the raster counts cells whose centres fall in it, exact within half a cell along its
    # ~30 m perimeter.
    hull = 0.5 * abs(
        sum(
            x0 * y1 - x1 * y0
            for (x0, y0), (x1, y1) in zip(
                [(100, 8), (102, 8), (103, 16), (103, 20), (99, 20), (99, 16)],
                [(102, 8), (103, 16), (103, 20), (99, 20), (99, 16), (100, 8)],
                strict=True,
            )
        )
    )
    assert hull == pytest.approx(40.0)
    no_tower = evaluate_log(log, field, cam, Trigger(interval_s=1.0), CoverageSettings(H))
    hidden = no_tower.covered_area_m2 - res.covered_area_m2
    assert hidden == pytest.approx(hull, abs=30.0 * RES / 2)


def test_planned_and_flown_ideal_straight_path_agree():
    line = Primitive(-50.0, 30.0, 0.0, 300.0, 0.0, "cover", 0)
    traj = Trajectory((line,), np.array([0.0, 300.0]), np.array([H, H]))
    log = straight_log(speed=20.0)
    for trig in (Trigger(interval_s=0.5), Trigger(distance_m=7.0)):
        flown = evaluate_log(log, FIELD, CAM, trig, CoverageSettings(H))
        planned = evaluate_plan(traj, 20.0, FIELD, CAM, trig, CoverageSettings(H))
        planned_s = evaluate_plan(traj.sample(2.0), 20.0, FIELD, CAM, trig, CoverageSettings(H))
        assert planned.n_usable_frames == flown.n_usable_frames
        np.testing.assert_array_equal(planned.count, flown.count)
        np.testing.assert_array_equal(planned_s.count, flown.count)
        assert planned.coverage == flown.coverage


def test_planned_attitude_bank_sign_and_pitch():
    # Left turn (kappa > 0) of radius 40 m at 17 m/s: roll = -atan(V^2 / (g R)) = -36.4 deg.
    # Climbing at 5 deg: pitch = gamma.
    arc = Primitive(0.0, 0.0, 0.0, 100.0, 1.0 / 40.0, "maneuver", 0)
    traj = Trajectory(
        (arc,), np.array([0.0, 100.0]), np.array([20.0, 20.0 + 100 * math.tan(0.0873)])
    )
    fr = frames_from_plan(traj, 17.0, Trigger(interval_s=0.5))
    np.testing.assert_allclose(fr.roll_rad, -math.atan(17.0**2 / (9.80665 * 40.0)))
    np.testing.assert_allclose(fr.pitch_rad, 0.0873, atol=1e-9)
    # Time is 3D length over airspeed: last frame no later than length_3d / V.
    assert fr.t_s[-1] <= traj.length_3d_m / 17.0 + 1e-9
    assert len(fr) == int(traj.length_3d_m / 17.0 / 0.5) + 1
    # The level-cruise pitch (trim angle of attack) adds to the flight-path angle.
    trim = math.radians(2.25)
    fr2 = frames_from_plan(traj, 17.0, Trigger(interval_s=0.5), pitch_trim_rad=trim)
    np.testing.assert_allclose(fr2.pitch_rad, 0.0873 + trim, atol=1e-9)
    np.testing.assert_allclose(fr2.roll_rad, fr.roll_rad)
    with pytest.raises(ValueError, match="pitch_trim_rad"):
        frames_from_plan(traj, 17.0, Trigger(interval_s=0.5), pitch_trim_rad=math.radians(40))


def test_planned_frames_in_a_wind_crab_and_fly_at_the_ground_speed():
    """The planned frames of a track flown through a steady wind (issue 12): the air velocity's
    yaw (crab into the wind), the wind triangle's ground speed, the air-relative bank."""
    line = Primitive(0.0, 0.0, 0.0, 300.0, 0.0, "cover", 0)  # east, level
    traj = Trajectory((line,), np.array([0.0, 300.0]), np.array([H, H]))
    trig = Trigger(interval_s=0.5)
    calm = frames_from_plan(traj, 17.0, trig)
    np.testing.assert_array_equal(frames_from_plan(traj, 17.0, trig, 0.0, (0.0, 0.0)).x_m, calm.x_m)
    # air moving south at 5 m/s (wind from the north): crab 17.1 deg to the north of east
    cross = frames_from_plan(traj, 17.0, trig, 0.0, (0.0, -5.0))
    vg = math.sqrt(17.0**2 - 5.0**2)
    np.testing.assert_allclose(cross.yaw_rad, math.asin(5.0 / 17.0), atol=1e-12)
    np.testing.assert_allclose(np.diff(cross.x_m), 0.5 * vg, rtol=1e-9)
    np.testing.assert_allclose(cross.roll_rad, 0.0, atol=1e-12)
    # 5 m/s headwind: frames 0.5 (17 - 5) m apart, no crab
    head = frames_from_plan(traj, 17.0, trig, 0.0, (-5.0, 0.0))
    np.testing.assert_allclose(np.diff(head.x_m), 6.0, rtol=1e-9)
    np.testing.assert_allclose(head.yaw_rad, 0.0, atol=1e-12)
    # a left turn of 40 m ground radius flown downwind needs (V + W)^2 / (g R) of lateral
    # acceleration: more bank than in still air
    arc = Primitive(0.0, 0.0, 0.0, 5.0, 1.0 / 40.0, "maneuver", 0)
    t_arc = Trajectory((arc,), np.array([0.0, 5.0]), np.array([H, H]))
    down = frames_from_plan(t_arc, 17.0, Trigger(interval_s=0.05), 0.0, (5.0, 0.0))
    assert down.roll_rad[0] == pytest.approx(-math.atan(22.0**2 / (9.80665 * 40.0)), abs=1e-9)
    with pytest.raises(ValueError, match="cannot be flown"):
        frames_from_plan(traj, 17.0, trig, 0.0, (0.0, 17.5))
    with pytest.raises(ValueError, match="stops the aircraft"):
        frames_from_plan(traj, 17.0, trig, 0.0, (-18.0, 0.0))


def test_planned_frames_in_a_wind_pitch_on_the_air_relative_climb():
    """A 10 deg ground climb flown east at 17 m/s (issue 25): the vertical speed is
    Vg tan(10 deg), so the pitch is the air-relative angle, tan(gamma_air) = Vg tan(10 deg) / V_h
    with V_h = 17 cos(gamma_air) and Vg = V_h + W: steeper downwind, shallower upwind, the
    ground's in still air."""
    g = math.radians(10.0)
    line = Primitive(0.0, 0.0, 0.0, 300.0, 0.0, "cover", 0)
    traj = Trajectory((line,), np.array([0.0, 300.0]), np.array([H, H + 300.0 * math.tan(g)]))
    trig = Trigger(interval_s=0.5)
    calm = frames_from_plan(traj, 17.0, trig)
    np.testing.assert_allclose(calm.pitch_rad, g, atol=1e-9)
    for w, faster in ((5.0, True), (-5.0, False)):
        fr = frames_from_plan(traj, 17.0, trig, 0.0, (w, 0.0))
        ga = float(np.median(fr.pitch_rad))
        v_h = 17.0 * math.cos(ga)
        assert math.tan(ga) == pytest.approx((v_h + w) * math.tan(g) / v_h, rel=1e-9)
        assert (ga > g) == faster
        np.testing.assert_allclose(fr.pitch_rad, ga, atol=1e-9)
        # the frames are 0.5 s of ground speed apart along the track
        np.testing.assert_allclose(np.diff(fr.x_m), 0.5 * (v_h + w), rtol=1e-6)


def test_planned_climb_reaches_the_tilt_limit_sooner_with_the_cruise_pitch():
    # A 14 deg climb over the middle of a pass: with gamma alone the frames stay under the
    # 15 deg tilt limit; 2.25 deg of cruise pitch puts the climbing frames over it.
    line = Primitive(0.0, 50.0, 0.0, 100.0, 0.0, "cover", 0)
    t14 = math.tan(math.radians(14.0))
    traj = Trajectory(
        (line,), np.array([0.0, 40.0, 48.0, 100.0]), np.array([20.0, 20.0, 20.0 + 8 * t14, 21.0])
    )
    cs = CoverageSettings(H, alt_band_m=5.0)
    a = evaluate_plan(traj, 17.0, FIELD, CAM, Trigger(distance_m=1.0), cs)
    b = evaluate_plan(
        traj, 17.0, FIELD, CAM, Trigger(distance_m=1.0), cs, pitch_trim_rad=math.radians(2.25)
    )
    assert b.n_usable_frames == a.n_usable_frames - 8  # the 8 frames of the climb


def test_frames_outside_the_altitude_band_are_excluded():
    # 20 m up to x = 100 (frames at x = -50, -40, ..., 100: 16 of them), 25 m after.
    log = straight_log()
    z = np.where(log.x_m <= 100.0 + 1e-9, 20.0, 25.0)
    log = make_log(log.t_s, log.x_m, 30.0, z)
    res = evaluate_log(log, FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H))
    assert res.n_frames == 31 and res.n_usable_frames == 16
    length = 100.0 + HALF_ALONG  # covered along track inside the field
    swath = 2 * HALF_ACROSS
    assert res.covered_area_m2 == pytest.approx(length * swath, abs=2 * (length + swath) * RES)
    # A wider band takes the 25 m frames back.
    wide = evaluate_log(
        log, FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H, alt_band_m=5.0)
    )
    assert wide.n_usable_frames == 31


def test_frames_over_the_tilt_limit_are_excluded():
    log = straight_log(roll=math.radians(20.0))
    with pytest.raises(ValueError, match=r"31 over the tilt limit 15\.0 deg"):
        evaluate_log(log, FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H))
    res = evaluate_log(
        log, FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H, max_tilt_rad=math.radians(25))
    )
    assert res.n_usable_frames == 31
    # Banked right, the footprint moves left (north of the track at heading east).
    ys = res.footprints_xy[:, :, 1]
    assert ys.max() == pytest.approx(30.0 + H * math.tan(math.radians(57.0)))


def test_no_usable_frames_is_an_error_not_zero_percent():
    with pytest.raises(ValueError, match=r"31 outside the altitude band \[48.00, 52.00\] m"):
        evaluate_log(straight_log(), FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(50.0))
    with pytest.raises(ValueError, match="no usable camera frames"):
        evaluate_log(
            straight_log(z=20.5),
            FIELD,
            CAM,
            Trigger(interval_s=0.5),
            CoverageSettings(H, alt_band_m=0.1),
        )


def test_track_not_overlapping_the_field_is_an_error():
    with pytest.raises(ValueError, match="do not overlap the field"):
        evaluate_log(
            straight_log(y=5000.0), FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H)
        )
    # Beside the field but seeing into it is fine: partial coverage, no error.
    res = evaluate_log(
        straight_log(y=-10.0), FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H)
    )
    assert 0.0 < res.coverage < 0.1


def test_bad_inputs():
    log = straight_log()
    with pytest.raises(ValueError, match="field_xy"):
        evaluate_log(log, ((0, 0), (1, 1)), CAM, Trigger(interval_s=0.5), CoverageSettings(H))
    with pytest.raises(ValueError, match="resolution_m"):
        evaluate_log(
            log, FIELD, CAM, Trigger(interval_s=0.5), CoverageSettings(H, resolution_m=0.0)
        )
    with pytest.raises(ValueError, match="airspeed_mps"):
        frames_from_plan(Trajectory((), np.array([0.0]), np.array([H])), 0.0, Trigger(1.0))


def _random_frames(rng: np.random.Generator, n: int) -> Frames:
    return Frames(
        t_s=np.arange(n, dtype=float),
        x_m=rng.uniform(-10.0, 90.0, n),
        y_m=rng.uniform(-10.0, 70.0, n),
        z_m=rng.uniform(18.5, 21.5, n),
        roll_rad=rng.uniform(-0.25, 0.25, n),
        pitch_rad=rng.uniform(-0.25, 0.25, n),
        yaw_rad=rng.uniform(-4.0, 4.0, n),
    )


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_raster_counts_match_shapely_point_in_quad(seed, monkeypatch):
    rng = np.random.default_rng(seed)
    frames = _random_frames(rng, 40)
    field = ((0.0, 0.0), (80.0, 0.0), (60.0, 60.0), (10.0, 50.0))
    res = evaluate_frames(frames, field, CAM, CoverageSettings(H, resolution_m=1.0))
    ny, nx = res.count.shape
    xc = res.origin_xy[0] + (np.arange(nx) + 0.5) * 1.0
    yc = res.origin_xy[1] + (np.arange(ny) + 0.5) * 1.0
    want = np.zeros((ny, nx), dtype=int)
    for quad in res.footprints_xy:
        want += shapely.intersects_xy(Polygon(quad), xc[None, :], yc[:, None])
    np.testing.assert_array_equal(res.count, want)
    np.testing.assert_array_equal(
        res.in_field, shapely.contains_xy(Polygon(field), xc[None, :], yc[:, None])
    )
    # Small chunks give the same raster (chunking and padding are invisible).
    monkeypatch.setattr(raster, "CELL_BUDGET", 3000)
    small = evaluate_frames(frames, field, CAM, CoverageSettings(H, resolution_m=1.0))
    np.testing.assert_array_equal(small.count, res.count)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-30, 30),
    st.floats(-30, 30),
    st.floats(0.5, 60),
    st.floats(-30, 30),
    st.floats(-30, 30),
    st.floats(0.5, 40),
)
def test_occlusion_matches_exact_segment_polygon_test(cx, cy, cz, px, py, height):
    # L-shaped (non-convex) prism. The sight line is below the top from Q = C + t_H (P - C),
    # t_H = (z - H) / z, to P; it is blocked iff that 2D segment meets the polygon.
    ring_xy = [(-5, -5), (10, -5), (10, 0), (0, 0), (0, 12), (-5, 12)]
    ring = np.array([*ring_xy, ring_xy[0]], dtype=float)
    got = raster.occluded(np.array([[cx, cy, cz]]), np.array([px]), np.array([py]), ring, height)[0]
    th = min(max((cz - height) / cz, 0.0), 1.0)
    q = (cx + th * (px - cx), cy + th * (py - cy))
    seg = LineString([q, (px, py)]) if q != (px, py) else Point(px, py)
    poly = Polygon(ring_xy)
    if seg.distance(poly.exterior) < 1e-6:
        return  # grazing an edge: either answer is right to a raster cell
    assert got == seg.intersects(poly)


def test_trigger_phase_shifts_the_frames_and_phases_spread_them():
    line = Primitive(0.0, 0.0, 0.0, 100.0, 0.0, "cover", 0)
    traj = Trajectory((line,), np.array([0.0, 100.0]), np.array([H, H]))
    base = frames_from_plan(traj, 10.0, Trigger(interval_s=1.0))
    half = frames_from_plan(traj, 10.0, Trigger(interval_s=1.0, phase=0.5))
    np.testing.assert_allclose(base.x_m, 10.0 * np.arange(11))
    np.testing.assert_allclose(half.x_m, 5.0 + 10.0 * np.arange(10))
    by_d = frames_from_plan(traj, 10.0, Trigger(distance_m=10.0, phase=0.25))
    np.testing.assert_allclose(by_d.x_m, 2.5 + 10.0 * np.arange(10))
    ph = Trigger(interval_s=0.5).phases(4)
    assert [t.phase for t in ph] == [0.0, 0.25, 0.5, 0.75]
    assert all(t.interval_s == 0.5 for t in ph)
    with pytest.raises(ValueError, match="phase"):
        Trigger(interval_s=0.5, phase=1.0)
    with pytest.raises(ValueError, match="at least 1"):
        Trigger(interval_s=0.5).phases(0)


def test_field_raster_kept_for_the_next_evaluation_and_each_caller_gets_its_own_mask():
    """The planned and the flown evaluation of a run rasterise one field: the second gets the
    first's raster, the same cells as computing it anew, in an array of its own."""
    from sim.evaluate.raster import field_raster

    field = Polygon([(0, 0), (40.3, 0), (52.0, 31.7), (3.0, 25.0)], [[(10, 5), (20, 5), (15, 12)]])
    grid, mask = field_raster(field, 0.5)
    assert (grid.nx, grid.ny) == (104, 64) and 0 < mask.sum() < mask.size
    xc = grid.x0 + (np.arange(grid.nx) + 0.5) * grid.r
    yc = grid.y0 + (np.arange(grid.ny) + 0.5) * grid.r
    want = np.array([[field.contains(Point(x, y)) for x in xc] for y in yc])
    assert np.array_equal(mask, want)
    mask[:] = False  # a caller's own array
    grid2, mask2 = field_raster(Polygon(field.exterior, field.interiors), 0.5)
    assert grid2 == grid and np.array_equal(mask2, want)
