"""Path manager: projection signs, along-track walking, no short-cuts on tours that pass near
themselves, helix unwrapping (sim.flight.autopilot.path_manager)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.curves.trajectory import Primitive, Trajectory
from sim.flight.autopilot.path_manager import PathManager, project_onto_primitive


def _chain(pieces, z=50.0, closed=False, x0=0.0, y0=0.0, yaw0=0.0):
    prims, x, y, yaw = [], x0, y0, yaw0
    for i, (length, k) in enumerate(pieces):
        p = Primitive(x, y, yaw, length, k, "cover" if k == 0 else "maneuver", i)
        prims.append(p)
        x, y, yaw = p.end_pose()
    total = sum(length for length, _ in pieces)
    return Trajectory(tuple(prims), np.array([0.0, total]), np.array([z, z]), closed=closed)


def test_line_projection_sign_left_positive():
    p = Primitive(0.0, 0.0, 0.0, 100.0, 0.0, "cover", 0)
    s, xt = project_onto_primitive(p, 30.0, 4.0)
    assert s == pytest.approx(30.0)
    assert xt == pytest.approx(4.0)  # north of an eastward line is left
    s, xt = project_onto_primitive(p, 30.0, -4.0)
    assert xt == pytest.approx(-4.0)


def test_arc_projection_signs():
    left = Primitive(0.0, 0.0, 0.0, 60.0, 1.0 / 40.0, "maneuver", 0)  # centre (0, 40)
    _, xt_in = project_onto_primitive(left, 0.0, 5.0)  # inside a left turn is left
    _, xt_out = project_onto_primitive(left, 0.0, -5.0)
    assert xt_in == pytest.approx(5.0)
    assert xt_out == pytest.approx(-5.0)
    right = Primitive(0.0, 0.0, 0.0, 60.0, -1.0 / 40.0, "maneuver", 0)  # centre (0, -40)
    _, xt_in = project_onto_primitive(right, 0.0, -5.0)  # inside a right turn is right
    assert xt_in == pytest.approx(-5.0)


@settings(max_examples=200, deadline=None)
@given(
    yaw0=st.floats(-math.pi, math.pi),
    radius=st.floats(40.0, 400.0),
    sign=st.sampled_from([-1.0, 0.0, 1.0]),
    frac=st.floats(0.0, 1.0),
    off_frac=st.floats(-0.45, 0.45),
)
def test_offset_point_projects_back(yaw0, radius, sign, frac, off_frac):
    """A point d to the left of pose(s) projects to exactly (s, d) on lines and arcs."""
    k = sign / radius
    length = 1.5 * math.pi * radius if sign else 300.0
    p = Primitive(3.0, -7.0, yaw0, length, k, "maneuver", 0)
    s = frac * length
    d = off_frac * radius
    x, y, yaw = (float(v) for v in p.pose_at(s))
    px, py = x - d * math.sin(yaw), y + d * math.cos(yaw)
    # guess within half a turn of the truth, as the walker's previous estimate is
    s_hat, d_hat = project_onto_primitive(p, px, py, s_guess_m=max(s - 0.3 * radius, 0.0))
    assert s_hat == pytest.approx(s, abs=1e-6)
    assert d_hat == pytest.approx(d, abs=1e-6)


def _figure_with_repeat() -> Trajectory:
    """Line east, U-turn, line west, U-turn, then along the first line again: a tour whose
    fifth primitive lies exactly on top of the first."""
    r = 40.0
    return _chain(
        [(200.0, 0.0), (math.pi * r, 1 / r), (200.0, 0.0), (math.pi * r, 1 / r), (150.0, 0.0)]
    )


def test_walk_matches_samples_and_never_jumps_to_overlapping_primitive():
    traj = _figure_with_repeat()
    pm = PathManager(traj)
    smp = traj.sample(0.5)
    idx = []
    for x, y, s in zip(smp.x_m[:-1], smp.y_m[:-1], smp.s_m[:-1], strict=True):
        pt = pm.update(float(x), float(y))
        assert pt.s_m == pytest.approx(float(s), abs=1e-6)
        assert abs(pt.xtrack_m) < 1e-6
        idx.append(pt.index)
    idx = np.array(idx)
    assert np.all(np.diff(idx) >= 0)
    assert np.all(np.diff(idx) <= 1)
    # While on the first line, the coincident fifth primitive is never chosen.
    assert np.all(idx[smp.s_m[:-1] < 200.0] == 0)
    assert not pm.finished
    pt = pm.update(*traj.primitives[-1].end_pose()[:2])
    assert pt.finished


def test_closed_tour_starts_at_zero_and_finishes_after_whole_length():
    r = 40.0
    traj = _chain(
        [(100.0, 0.0), (math.pi * r, 1 / r), (100.0, 0.0), (math.pi * r, 1 / r)], closed=True
    )
    pm = PathManager(traj)
    # The start point is also the end point: the walker must read s = 0, not the end.
    pt = pm.update(0.0, 0.0)
    assert pt.index == 0 and pt.s_m == pytest.approx(0.0) and not pt.finished
    for s in np.arange(0.0, traj.length_m, 1.0):
        x, y, _ = pm.pose_at(float(s))
        pt = pm.update(x, y)
        assert not pt.finished
    pt = pm.update(0.5, 0.0)  # just past the start/end point, after a full lap
    assert pt.finished
    # Lookahead wraps around a closed tour.
    x, y, _ = pm.pose_at(traj.length_m + 10.0)
    assert (x, y) == pytest.approx((10.0, 0.0), abs=1e-9)
    assert pm.curvature_at(traj.length_m + 120.0) == pytest.approx(1 / r)


def test_open_end_extends_tangent_and_zero_curvature():
    traj = _chain([(50.0, 0.0), (40.0, 1 / 40.0)])
    pm = PathManager(traj)
    xe, ye, yawe = traj.primitives[-1].end_pose()
    x, y, _ = pm.pose_at(traj.length_m + 5.0)
    assert (x, y) == pytest.approx((xe + 5 * math.cos(yawe), ye + 5 * math.sin(yawe)))
    assert pm.curvature_at(traj.length_m + 1.0) == 0.0


def test_helix_unwraps_past_two_pi():
    r = 40.0
    length = 2.5 * 2 * math.pi * r
    p = Primitive(0.0, 0.0, 0.0, length, 1 / r, "maneuver", 0)
    traj = Trajectory((p,), np.array([0.0, length]), np.array([20.0, 120.0]))
    pm = PathManager(traj)
    for s in np.arange(0.0, length - 1.0, 2.0):
        x, y, _ = p.pose_at(float(s))
        pt = pm.update(float(x), float(y))
        assert pt.s_m == pytest.approx(float(s), abs=1e-6)
        assert pt.alt_cmd_m == pytest.approx(20.0 + 100.0 * s / length)
        assert pt.gamma_cmd_rad == pytest.approx(math.atan(100.0 / length))


def test_skips_zero_length_primitive():
    traj = _chain([(50.0, 0.0), (0.0, 0.0), (50.0, 0.0)])
    pm = PathManager(traj)
    pm.update(10.0, 0.0)
    pt = pm.update(60.0, 1.0)
    assert pt.index == 2
    assert pt.s_m == pytest.approx(60.0)
    assert pt.xtrack_m == pytest.approx(1.0)


def test_empty_trajectory_raises():
    with pytest.raises(ValueError, match="no primitives"):
        PathManager(Trajectory((), np.array([0.0, 1.0]), np.array([0.0, 0.0])))


def test_vertical_curvature_is_the_profiles_over_the_window():
    """Over the top of a circle of radius 60 m in (s, z), sampled every 0.5 m: -1/60 (pushing
    over); on a straight climb 0."""
    r = 60.0
    s = np.arange(70.0, 130.01, 0.5)
    z = 50.0 + np.sqrt(r * r - (s - 100.0) ** 2) - r
    line = Primitive(0.0, 0.0, 0.0, 200.0, 0.0, "cover", 0)
    pm = PathManager(Trajectory((line,), s, z))
    assert pm.vertical_curvature_at(100.0, 5.0) == pytest.approx(-1.0 / r, rel=0.01)
    climb = Trajectory((line,), np.array([0.0, 200.0]), np.array([20.0, 40.0]))
    assert PathManager(climb).vertical_curvature_at(100.0, 5.0) == 0.0


@pytest.mark.parametrize("closed", [False, True])
def test_profile_reads_are_the_interpolated_knots_and_their_slopes(closed):
    """profile_at (one bisection) is np.interp of the knots and the atan of the slope of the
    segment holding s (right-continuous), wrapped on a closed tour, held past an open end; the
    path point's profile is the same read."""
    traj = _chain([(100.0, 0.0), (50.0, 1.0 / 40.0), (100.0, 0.0)], closed=closed)
    s_k = np.array([0.0, 40.0, 90.0, 90.5, 200.0, traj.length_m])
    z_k = np.array([50.0, 50.0, 70.0, 70.0, 40.0, 50.0])
    traj = Trajectory(traj.primitives, s_k, z_k, closed=closed)
    pm = PathManager(traj)
    slopes = np.arctan(np.diff(z_k) / np.diff(s_k))
    for s in (-30.0, 0.0, 20.0, 40.0, 65.0, 90.0, 90.25, 150.0, 249.0, traj.length_m, 300.0):
        sw = s % traj.length_m if closed else min(max(s, 0.0), traj.length_m)
        z, g = pm.profile_at(s)
        assert z == pytest.approx(np.interp(sw, s_k, z_k), abs=1e-12)
        i = min(max(int(np.searchsorted(s_k, sw, side="right")) - 1, 0), len(slopes) - 1)
        assert g == pytest.approx(slopes[i], abs=1e-12)
    pt = pm.update(65.0, 0.0)
    assert (pt.alt_cmd_m, pt.gamma_cmd_rad) == pm.profile_at(65.0)
    assert pt.alt_cmd_m == pytest.approx(60.0) and pt.gamma_cmd_rad == pytest.approx(slopes[1])


def _ramped_turn():
    """A line, a clothoid into a 40 m arc, the arc, the clothoid out, a line."""
    k, ramp = 1.0 / 40.0, 30.0
    sig = k / ramp
    specs = [(50.0, 0.0, 0.0), (ramp, 0.0, sig), (40.0, k, 0.0), (ramp, k, -sig), (50.0, 0.0, 0.0)]
    prims, x, y, yaw = [], 0.0, 0.0, 0.3
    for i, (length, k0, s) in enumerate(specs):
        p = Primitive(x, y, yaw, length, k0, "maneuver", i, sharpness_1pm2=s)
        prims.append(p)
        x, y, yaw = (float(v) for v in p.pose_at(length))
    total = sum(length for length, _, _ in specs)
    return Trajectory(tuple(prims), np.array([0.0, total]), np.array([50.0, 50.0]))


def test_answers_do_not_depend_on_the_queries_in_between():
    """The poses an arc or a clothoid remembers (the last two distances asked) are the poses:
    a walker queried between its updates (pose_at, curvature_at, profile_at ahead and behind,
    as the guidance does, and more) gives bit for bit the path points of one that is not, and
    both give the primitive's own pose_at at the projection."""
    traj = _ramped_turn()
    quiet, busy = PathManager(traj), PathManager(traj)
    smp = traj.sample_at(np.arange(400) * 0.5)
    for j in range(400):
        x, y, yaw = float(smp.x_m[j]), float(smp.y_m[j]), float(smp.yaw_rad[j])
        x, y = x - 3.0 * math.sin(yaw), y + 3.0 * math.cos(yaw)  # 3 m left of the path
        a, b = quiet.update(x, y), busy.update(x, y)
        assert vars(a) == vars(b), j
        for ds in (25.0, 5.0, -2.0, 0.0, 25.0):
            busy.pose_at(b.s_m + ds)
            busy.curvature_at(b.s_m + ds)
        prim = traj.primitives[a.index]
        s_clip = min(max(a.s_local_m, 0.0), prim.length_m)
        xp, yp, _ = prim.pose_at(s_clip)
        assert (a.x_path_m, a.y_path_m) == pytest.approx((float(xp), float(yp)), abs=1e-9)
        assert a.xtrack_m == pytest.approx(3.0, abs=0.05)
    assert quiet.pose_at(77.0) == busy.pose_at(77.0) == PathManager(traj).pose_at(77.0)
