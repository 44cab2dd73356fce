"""The closed racetrack flown by the point-mass flight tests (a test helper shared by
`test_flight_pointmass` and `test_faults`; not itself a test module).

Two straight lines joined by two left 180 degree arcs of radius `TURN_RADIUS_M`, built from the
constant-curvature primitives of `planner.curves.trajectory`. Units SI, radians, ENU.
"""

from __future__ import annotations

import math

import numpy as np

from planner.curves.trajectory import Primitive, Trajectory

TURN_RADIUS_M = 40.0


def racetrack(straight_m: float = 150.0, climb_m: float = 20.0) -> Trajectory:
    """Closed racetrack: line east, left 180 deg arc, line west, left 180 deg arc; climbs
    climb_m along the first line (about 12.5 deg for the default)."""
    r = TURN_RADIUS_M
    prims, x, y, yaw = [], 0.0, 0.0, 0.0
    for i, (length, k) in enumerate(
        [(straight_m, 0.0), (math.pi * r, 1 / r), (straight_m, 0.0), (math.pi * r, 1 / r)]
    ):
        p = Primitive(x, y, yaw, length, k, "cover" if k == 0 else "maneuver", i // 2)
        prims.append(p)
        x, y, yaw = p.end_pose()
    total = 2 * straight_m + 2 * math.pi * r
    return Trajectory(
        tuple(prims),
        np.array([0.0, 40.0, 40.0 + 0.6 * straight_m, total]),
        np.array([50.0, 50.0, 50.0 + climb_m, 50.0 + climb_m]),
        closed=True,
    )
