"""AP_Mission's sequencing and ArduPlane's waypoint completion (sim.flight.mission.executor)
against ArduPilot's documented behaviour, and AP_Camera's distance trigger."""

from __future__ import annotations

import math

import pytest

from sim.flight.mission.ap_l1 import ApL1, L1Gains
from sim.flight.mission.camera import DistanceCamera
from sim.flight.mission.executor import (
    DO_CHANGE_SPEED,
    DO_JUMP,
    DO_SET_CAM_TRIGG_DIST,
    NAV_LOITER_TO_ALT,
    NAV_LOITER_TURNS,
    NAV_WAYPOINT,
    LocalItem,
    MissionExecutor,
    check_mission,
)
from sim.flight.mission.items import mission_path
from sim.flight.mission.params import ArduPlaneParams

L1_M = 0.75 * 20.0 * 17.0 / math.pi  # 81.169 m at 17 m/s


def wp(seq, x, y, z=50.0, p2=0.0, p3=0.0) -> LocalItem:
    return LocalItem(seq, NAV_WAYPOINT, (0.0, p2, p3, 0.0), x, y, z)


def do(seq, cmd, p1=0.0, p2=0.0, p3=0.0) -> LocalItem:
    return LocalItem(seq, cmd, (p1, p2, p3, 0.0))


def executor(items, **kw) -> MissionExecutor:
    params = ArduPlaneParams(**kw)
    return MissionExecutor(items, params, ApL1(L1Gains(params.navl1_period_s)))


def step(ex, t, x, y, z=50.0, v=(17.0, 0.0)):
    return ex.update(0.1, t, x, y, z, v[0], v[1], math.atan2(v[1], v[0]))


def completed(ex) -> list[str]:
    return [e["detail"].split(" ")[1] for e in ex.events if e["kind"] == "nav_complete"]


def test_first_leg_starts_at_the_aircraft_later_legs_at_the_previous_target():
    ex = executor([wp(1, 0, 0), wp(2, 500, 0), wp(3, 500, 500)])
    ex.start(0.0, -30.0, 20.0, 50.0)
    assert ex.prev_xyz == (-30.0, 20.0, 50.0)  # leg to item 1 from where the aircraft is
    step(ex, 0.0, -1.0, 0.5)  # 1.1 m from item 1: reached (turn distance at 90 deg: L1)
    assert completed(ex) == ["1"]
    assert ex.prev_xyz == (0.0, 0.0, 50.0)  # the leg to item 2 starts at item 1, not here
    assert ex.next_xyz == (500.0, 0.0, 50.0)


def test_waypoint_is_reached_at_the_turn_distance_of_the_next_turn():
    # a 90 deg left turn at item 2: acceptance = min(WP_RADIUS 90, L1 81.17) = 81.17 m
    ex = executor([wp(1, 0, 0), wp(2, 500, 0), wp(3, 500, 500)])
    ex.start(0.0, 0.0, 0.0, 50.0)
    step(ex, 0.0, 0.0, 0.0)
    assert ex.turn_angle_deg == pytest.approx(90.0)
    step(ex, 0.1, 500.0 - L1_M - 1.0, 0.0)
    assert completed(ex) == ["1"]
    step(ex, 0.2, 500.0 - L1_M + 1.0, 0.0)
    assert completed(ex) == ["1", "2"]
    # a 30 deg turn: a third of it, 27.06 m
    ex = executor([wp(1, 0, 0), wp(2, 500, 0), wp(3, 1000, 500 * math.tan(math.radians(30)))])
    ex.start(0.0, 0.0, 0.0, 50.0)
    step(ex, 0.0, 0.0, 0.0)
    assert ex.turn_angle_deg == pytest.approx(30.0)
    step(ex, 0.1, 500.0 - L1_M / 3.0 - 0.5, 0.0)
    assert completed(ex) == ["1"]
    step(ex, 0.2, 500.0 - L1_M / 3.0 + 0.5, 0.0)
    assert completed(ex) == ["1", "2"]


def test_straight_ahead_waypoint_completes_at_the_finish_line_and_wp_radius_caps():
    ex = executor([wp(1, 0, 0), wp(2, 500, 0), wp(3, 1000, 0)], wp_radius_m=20.0)
    ex.start(0.0, 0.0, 0.0, 50.0)
    step(ex, 0.0, 0.0, 0.0)
    assert ex.turn_angle_deg == pytest.approx(0.0)  # acceptance 0: only the finish line
    step(ex, 0.1, 499.9, 30.0)
    assert completed(ex) == ["1"]
    step(ex, 0.2, 500.1, 30.0)  # past the line through item 2 at right angles to the leg
    assert completed(ex) == ["1", "2"]


def test_acceptance_radius_param2_overrides_the_turn_distance():
    ex = executor([wp(1, 0, 0), wp(2, 500, 0, p2=5.0), wp(3, 500, 500)])
    ex.start(0.0, 0.0, 0.0, 50.0)
    step(ex, 0.0, 0.0, 0.0)
    step(ex, 0.1, 494.0, 0.0)
    assert completed(ex) == ["1"]
    step(ex, 0.2, 496.0, 0.0)
    assert completed(ex) == ["1", "2"]


def test_do_commands_run_after_the_nav_item_before_them_in_order():
    items = [
        wp(1, 0, 0),
        wp(2, 500, 0),
        do(3, DO_SET_CAM_TRIGG_DIST, 10.0, 0.0, 1.0),
        do(4, DO_CHANGE_SPEED, 0.0, 20.0),
        do(5, DO_SET_CAM_TRIGG_DIST, 0.0),
        wp(6, 500, 500),
    ]
    ex = executor(items)
    ex.start(0.0, 0.0, 0.0, 50.0)
    step(ex, 0.0, 0.0, 0.0)
    for k in range(1, 30):  # fly east at 17 m/s, 10 Hz
        step(ex, 0.1 * k, min(17.0 * 0.1 * k + 400.0, 499.0), 0.0)
    seq = [(e["t_s"], e["kind"], e["detail"].split(" ")[1]) for e in ex.events]
    t_done = next(t for t, kind, s in seq if kind == "nav_complete" and s == "2")
    dos = [(round(t - t_done, 6), s) for t, kind, s in seq if kind == "do_command"]
    # the first in the completing update, then one update later, then every second update
    assert dos == [(0.0, "3"), (0.1, "4"), (0.3, "5")]
    assert ex.airspeed_mps == 20.0
    assert ex.camera.distance_m == 0.0
    assert len(ex.camera.photos) == 1  # the trigger-now photo of item 3


def test_flight_changing_commands_are_refused_and_others_listed():
    with pytest.raises(ValueError, match="item 2: command 177"):
        check_mission([wp(1, 0, 0), do(2, DO_JUMP, 1.0, 3.0), wp(3, 10, 0)])
    assert check_mission([wp(1, 0, 0), do(2, 183), wp(3, 10, 0)]) == ("item 2 (command 183)",)
    with pytest.raises(ValueError, match="no NAV command"):
        check_mission([do(1, DO_SET_CAM_TRIGG_DIST, 5.0)])


def test_loiter_turns_complete_after_the_turns_from_the_circle():
    ex = executor([LocalItem(1, NAV_LOITER_TURNS, (2.0, 0.0, 60.0, 0.0), 0.0, 0.0, 50.0)])
    ex.start(0.0, 0.0, 60.0, 50.0)
    t, n = 0.0, 0
    # fly the 60 m clockwise circle exactly at 17 m/s: 2 turns take 2 * 2 pi 60 / 17 = 44.35 s
    while not ex.finished and n < 1000:
        th = math.pi / 2.0 - 17.0 / 60.0 * t  # clockwise from north
        x, y = 60.0 * math.cos(th), 60.0 * math.sin(th)
        v = (17.0 * math.sin(th), -17.0 * math.cos(th))
        step(ex, t, x, y, v=v)
        t += 0.1
        n += 1
    assert ex.finished
    assert t == pytest.approx(2 * 2 * math.pi * 60.0 / 17.0, abs=0.25)


def test_altitude_slides_along_the_leg():
    ex = executor([wp(1, 0, 0, 50.0), wp(2, 400, 0, 90.0), wp(3, 400, 400, 90.0)])
    ex.start(0.0, 0.0, 0.0, 50.0)
    step(ex, 0.0, 0.0, 0.0, 50.0)
    tgt = step(ex, 0.1, 100.0, 0.0, 55.0)  # a quarter along: 50 + 40 / 4
    assert tgt.alt_m == pytest.approx(60.0)
    assert tgt.gamma_rad == pytest.approx(math.atan2(40.0, 400.0))


def test_camera_distance_trigger_and_roll_limit():
    cam = DistanceCamera(max_roll_deg=15.0)
    cam.set_trigger_distance(10.0, True, 0.0, 0.0, 0.0)
    assert len(cam.photos) == 1
    cam.update(0.5, 9.9, 0.0, 0.0)
    assert len(cam.photos) == 1
    cam.update(0.6, 10.1, 0.0, math.radians(20.0))  # banked past CAM_MAX_ROLL: skipped
    assert len(cam.photos) == 1
    cam.update(0.7, 11.0, 0.0, math.radians(5.0))  # level again: taken here
    assert cam.photos[-1] == (0.7, 11.0, 0.0)
    cam.set_trigger_distance(0.0, False, 1.0, 12.0, 0.0)
    cam.update(1.1, 100.0, 0.0, 0.0)
    assert len(cam.photos) == 2
    with pytest.raises(ValueError):
        cam.set_trigger_distance(-1.0, False, 1.0, 0.0, 0.0)


def fly_circle_cw(ex, radius_m=60.0, z=50.0, t_max=60.0):
    """Fly the clockwise circle about the origin from its top, at 17 m/s, until the executor
    leaves its NAV item; returns the time it left and the event list."""
    t, start = 0.0, ex.nav_index
    w = 17.0 / radius_m
    while ex.nav_index == start and not ex.finished and t < t_max:
        th = math.pi / 2.0 - w * t
        x, y = radius_m * math.cos(th), radius_m * math.sin(th)
        v = (17.0 * math.sin(th), -17.0 * math.cos(th))
        step(ex, t, x, y, z, v=v)
        t += 0.1
    return t - 0.1


def loiter_to_alt(seq, xtrack: float) -> LocalItem:
    # heading required 0 here on purpose: ArduPlane's plane code exits on the heading anyway
    return LocalItem(seq, NAV_LOITER_TO_ALT, (0.0, 60.0, 0.0, xtrack), 0.0, 0.0, 50.0)


def test_loiter_leaves_when_the_course_points_at_the_next_waypoint():
    # clockwise from the top of a 60 m circle; the next waypoint 500 m west of the bottom point:
    # the course lines up within 10 degrees at about 10.1 degrees before the bottom (the
    # bearing to the far point is 0.1 degrees off the tangent there), i.e. after
    # (180 - 10.1) / (17 / 60 rad/s in degrees) = 10.47 s; ArduPlane's plane code checks the
    # heading whatever param1 says (Plane::verify_loiter_heading)
    ex = executor([loiter_to_alt(1, 1.0), wp(2, -500.0, -60.0)])
    ex.start(0.0, 0.0, 60.0, 50.0)
    t = fly_circle_cw(ex)
    assert 10.35 <= t <= 10.65
    # xtrack 1: the leg to the waypoint starts where the aircraft left the circle
    th = math.pi / 2.0 - 17.0 / 60.0 * t
    assert ex.prev_xyz[:2] == pytest.approx((60.0 * math.cos(th), 60.0 * math.sin(th)))


def test_loiter_without_xtrack_starts_the_next_leg_at_the_centre():
    ex = executor([loiter_to_alt(1, 0.0), wp(2, -500.0, -60.0)])
    ex.start(0.0, 0.0, 60.0, 50.0)
    t = fly_circle_cw(ex)
    assert 10.35 <= t <= 10.65
    assert ex.prev_xyz[:2] == (0.0, 0.0)


def test_loiter_leaves_at_once_when_the_next_point_is_inside_1_05_wp_loiter_rad():
    # the next waypoint 62 m from the centre: within 1.05 x WP_LOITER_RAD (60 m) = 63 m
    ex = executor([loiter_to_alt(1, 1.0), wp(2, -62.0, 0.0)])
    ex.start(0.0, 0.0, 60.0, 50.0)
    assert fly_circle_cw(ex) <= 0.25  # reached, condition met, out
    ex = executor([loiter_to_alt(1, 1.0), wp(2, -64.0, 0.0)], wp_loiter_rad_m=60.0)
    ex.start(0.0, 0.0, 60.0, 50.0)
    assert fly_circle_cw(ex) > 5.0  # 64 m: outside, so it waits for the heading


def test_loiter_turns_zero_means_leave_on_the_heading_not_after_a_turn():
    ex = executor(
        [
            LocalItem(1, NAV_LOITER_TURNS, (0.0, 0.0, 60.0, 1.0), 0.0, 0.0, 50.0),
            wp(2, -500.0, -60.0),
        ]
    )
    ex.start(0.0, 0.0, 60.0, 50.0)
    assert 10.35 <= fly_circle_cw(ex) <= 10.65


def test_mission_path_flies_a_loiter_from_tangent_to_tangent():
    items = [wp(1, -200.0, 60.0), loiter_to_alt(2, 1.0), wp(3, -500.0, -60.0)]
    path = mission_path(items)
    # east along y = 60 to the circle's top, half the clockwise circle, west along y = -60
    assert path.length_m == pytest.approx(200.0 + math.pi * 60.0 + 500.0)
    arc = path.primitives[1]
    assert (arc.x0_m, arc.y0_m) == pytest.approx((0.0, 60.0), abs=1e-9)
    assert arc.curvature_1pm == pytest.approx(-1.0 / 60.0)
    assert path.primitives[2].x0_m == pytest.approx(0.0, abs=1e-9)
    assert path.primitives[2].y0_m == pytest.approx(-60.0)
