"""Mission items (MAVLink, geodetic) in the local ENU frame, and the legs they make.

Frames (MAVLink's MAV_FRAME): GLOBAL (0) and GLOBAL_INT (5) give the altitude above mean sea
level, so z = alt - origin alt; GLOBAL_RELATIVE_ALT (3) and its _INT (6) above home, so
z = alt + home AMSL - origin alt; MISSION (2) has no position (DO commands). The horizontal
position is `sim.geo.geodesy.LocalFrame.enu_xy` of (lat, lon), the same exact map the plant
and `sim.export` use, so a mission exported from a plan comes back onto the plan's metres.

`mission_path(items)` is the polyline of the NAV items' positions as a `Trajectory` of line
primitives (the legs ArduPlane flies between them); `mission_length_m` adds the loiters'
circles (turns x 2 pi R, one circle for timed ones) for a flight's time limit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from planner.curves.trajectory import Primitive, Trajectory
from sim.flight.mission.executor import (
    NAV_LOITER_TIME,
    NAV_LOITER_TO_ALT,
    NAV_LOITER_TURNS,
    NAV_LOITER_UNLIM,
    LocalItem,
)
from sim.flight.mission.params import ArduPlaneParams
from sim.geo.geodesy import LocalFrame, Origin
from sim.log.mavlink_io import MissionItem

ABSOLUTE_FRAMES = frozenset({0, 5})
RELATIVE_FRAMES = frozenset({3, 6})
MISSION_FRAME = 2
NAV_WITHOUT_POSITION = frozenset({20, 22})  # return to launch, takeoff


def local_items(
    items: Sequence[MissionItem], home_alt_amsl_m: float, origin: Origin
) -> tuple[LocalItem, ...]:
    """`items` (home excluded; numbered from 1 as in the file) in the ENU frame at `origin`.
    Raises ValueError naming the item for a frame it cannot place."""
    frame = LocalFrame(origin)
    alt0 = float(origin[2])
    out = []
    for k, it in enumerate(items, start=1):
        p = tuple(float(v) for v in it.params)
        if it.command > 99 or it.command in NAV_WITHOUT_POSITION:
            out.append(LocalItem(k, int(it.command), p[:4], param5=p[4]))
            continue
        if it.frame in ABSOLUTE_FRAMES:
            z = p[6] - alt0
        elif it.frame in RELATIVE_FRAMES:
            z = p[6] + home_alt_amsl_m - alt0
        else:
            raise ValueError(
                f"mission item {k}: frame {it.frame} is not flown (global AMSL 0/5 or relative "
                "to home 3/6; terrain-relative frames are not simulated yet)"
            )
        x, y = frame.enu_xy(p[4], p[5])
        out.append(LocalItem(k, int(it.command), p[:4], x, y, z, param5=p[4]))
    return tuple(out)


def nav_points(items: Sequence[LocalItem]) -> np.ndarray:
    """(K, 3) positions of the NAV items that have one, in order."""
    pts = [
        (it.x_m, it.y_m, it.z_m)
        for it in items
        if it.is_nav and it.command not in NAV_WITHOUT_POSITION
    ]
    return np.asarray(pts, dtype=float).reshape(-1, 3)


def mission_path(items: Sequence[LocalItem]) -> Trajectory:
    """The legs between successive NAV positions as a Trajectory of lines (kind "maneuver",
    index = the leg's number) with a linear altitude between them; a single position gives a
    1 m line to the east. Consecutive coincident points are merged."""
    pts = nav_points(items)
    if len(pts) == 0:
        raise ValueError("the mission has no NAV item with a position")
    keep = [0] + [i for i in range(1, len(pts)) if np.hypot(*(pts[i, :2] - pts[i - 1, :2])) > 1e-6]
    pts = pts[keep]
    if len(pts) == 1:
        pts = np.vstack([pts, pts + np.array([1.0, 0.0, 0.0])])
    prims, s, alt_s, alt_z = [], 0.0, [0.0], [float(pts[0, 2])]
    for i in range(len(pts) - 1):
        d = pts[i + 1, :2] - pts[i, :2]
        length = float(np.hypot(*d))
        prims.append(
            Primitive(
                float(pts[i, 0]),
                float(pts[i, 1]),
                float(math.atan2(d[1], d[0])),
                length,
                0.0,
                "maneuver",
                i,
            )
        )
        s += length
        alt_s.append(s)
        alt_z.append(float(pts[i + 1, 2]))
    return Trajectory(tuple(prims), np.asarray(alt_s), np.asarray(alt_z))


def mission_length_m(items: Sequence[LocalItem], params: ArduPlaneParams) -> float:
    """The legs' length plus the loiters' circles (a loiter without an end counts once)."""
    total = mission_path(items).length_m
    for it in items:
        if it.command in (NAV_LOITER_TURNS, NAV_LOITER_TIME, NAV_LOITER_UNLIM, NAV_LOITER_TO_ALT):
            r_raw = it.params[1] if it.command == NAV_LOITER_TO_ALT else it.params[2]
            r = abs(r_raw) if r_raw != 0.0 else abs(params.wp_loiter_rad_m)
            turns = max(1.0, float(int(it.params[0]))) if it.command == NAV_LOITER_TURNS else 1.0
            total += 2.0 * math.pi * r * turns
    return total
