"""reports/faults.md's true cross-track error (`sim.studies.faults.true_xtrack_m`) on a line, an
arc and a clothoid (the ramps of continuous-curvature turns): points put at a known distance
along the normal of each are read back at that distance."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from planner.curves.trajectory import Primitive, Trajectory
from sim.studies.faults import true_xtrack_m


class _Log(SimpleNamespace):
    """The FlightLog columns true_xtrack_m reads."""

    def __len__(self) -> int:
        return len(self.x_m)


def _chain() -> Trajectory:
    line = Primitive(0.0, 0.0, 0.0, 50.0, 0.0, "cover", 0)
    sig = 1.0 / (40.0 * 30.0)  # 0 to 1/40 1/m over 30 m
    x1, y1, h1 = (float(v) for v in line.end_pose())
    ramp = Primitive(x1, y1, h1, 30.0, 0.0, "maneuver", 0, sharpness_1pm2=sig)
    x2, y2, h2 = (float(v) for v in ramp.end_pose())
    arc = Primitive(x2, y2, h2, 40.0, 1.0 / 40.0, "maneuver", 0)
    prims = (line, ramp, arc)
    total = sum(p.length_m for p in prims)
    return Trajectory(prims, np.array([0.0, total]), np.array([20.0, 20.0]))


def test_true_cross_track_on_lines_arcs_and_clothoids() -> None:
    traj = _chain()
    rows = []  # (primitive, s on it, offset left of the path)
    for i, p in enumerate(traj.primitives):
        for s_local, off in (
            (0.2 * p.length_m, 3.0),
            (0.5 * p.length_m, -2.0),
            (0.9 * p.length_m, 1.25),
        ):
            rows.append((i, s_local, off))
    xs, ys, idx, along, want = [], [], [], [], []
    for i, s_local, off in rows:
        p = traj.primitives[i]
        x, y, h = (float(v) for v in p.pose_at(s_local))
        xs.append(x - off * np.sin(h))
        ys.append(y + off * np.cos(h))
        idx.append(i)
        along.append(traj.s_start_m[i] + s_local + 0.7)  # the path manager's estimate, a bit off
        want.append(off)
    log = _Log(
        x_m=np.array(xs), y_m=np.array(ys), primitive=np.array(idx), along_track_m=np.array(along)
    )
    got = true_xtrack_m(traj, log)
    np.testing.assert_allclose(got, want, atol=1e-6)
