"""`Trajectory.chord_s`: the points a map draws of a path, the polyline through them within a
tolerance of the path (the sagitta of a chord, k ds^2 / 8), on lines, arcs and clothoids."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from planner.curves.trajectory import Primitive, Trajectory


def _path() -> Trajectory:
    """A 200 m pass, a clothoid into a 40 m left turn, the turn, a clothoid out, a pass back;
    a climb of 8 m over 32 m in the middle of the turn's arc."""
    r, ramp = 40.0, 20.0
    prims = [Primitive(0.0, 0.0, 0.0, 200.0, 0.0, "cover", 0)]
    for length, k, sharp in ((ramp, 0.0, 1 / r / ramp), (100.0, 1 / r, 0.0)):
        x, y, yaw = prims[-1].end_pose()
        prims.append(Primitive(x, y, yaw, length, k, "maneuver", 0, sharp))
    x, y, yaw = prims[-1].end_pose()
    prims.append(Primitive(x, y, yaw, ramp, 1 / r, "maneuver", 0, -1 / r / ramp))
    x, y, yaw = prims[-1].end_pose()
    prims.append(Primitive(x, y, yaw, 200.0, 0.0, "cover", 1))
    return Trajectory(
        tuple(prims),
        alt_s_m=np.array([0.0, 251.0, 283.0, 540.0]),
        alt_z_m=np.array([30.0, 30.0, 38.0, 38.0]),
    )


def test_the_polyline_stays_within_the_tolerance():
    traj = _path()
    tol = 0.02
    s = traj.chord_s(tol)
    assert s[0] == 0.0 and s[-1] == traj.length_m and np.all(np.diff(s) > 0)
    assert set(traj.s_start_m.tolist()) <= set(s.tolist())  # every primitive start
    assert {251.0, 283.0} <= set(s.tolist())  # and the altitude knots
    drawn = traj.sample_at(s).xyz()
    dense = traj.sample(0.01).xyz()
    d_xy = shapely.distance(shapely.points(dense[:, :2]), shapely.LineString(drawn[:, :2]))
    assert d_xy.max() <= tol
    assert d_xy.max() > tol / 2  # not needlessly dense either
    # the altitude: linear between the drawn points, so the profile is drawn exactly
    z = np.interp(traj.sample(0.01).s_m, s, drawn[:, 2])
    assert np.abs(z - dense[:, 2]).max() < 1e-9
    # the passes take their ends only; the 100 m of 40 m arc in ceil(100 / sqrt(8 tol r)) =
    # ceil(100 / 2.53) = 40 chords of 2.5 m (and the two knots)
    on_arc = s[(s >= traj.s_start_m[2]) & (s <= traj.s_start_m[3])]
    assert math.sqrt(8 * tol * 40.0) == pytest.approx(2.53, abs=0.005)
    assert len(on_arc) == 41 + 2 and np.median(np.diff(on_arc)) == pytest.approx(2.5)
    assert not np.any((s > 0.0) & (s < 200.0))
    assert len(s) < 130


def test_a_tighter_tolerance_draws_more_points_and_bad_ones_are_refused():
    traj = _path()
    assert len(traj.chord_s(0.005)) > 1.8 * len(traj.chord_s(0.02))
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="tolerance_m"):
            traj.chord_s(bad)
