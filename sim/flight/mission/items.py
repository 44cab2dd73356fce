"""Mission items (MAVLink, geodetic) in the local ENU frame, and the legs they make.

Frames (MAVLink's MAV_FRAME): GLOBAL (0) and GLOBAL_INT (5) give the altitude above mean sea
level, so z = alt - origin alt; GLOBAL_RELATIVE_ALT (3) and its _INT (6) above home, so
z = alt + home AMSL - origin alt; GLOBAL_TERRAIN_ALT (10) and its _INT (11) above the terrain
under the waypoint, so z = alt and `LocalItem.terrain_alt` (the executor adds the terrain the
vehicle knows); MISSION (2) has no position (DO commands). The horizontal
position is `sim.geo.geodesy.LocalFrame.enu_xy` of (lat, lon), the same exact map the plant
and `sim.export` use, so a mission exported from a plan comes back onto the plan's metres.

`mission_path(items)` is the path the NAV items describe, as a `Trajectory`: the legs ArduPlane
flies between positions and, at a loiter that exits towards the next position, the arc from the
tangent in to the tangent out; `mission_length_m` adds the loiters' circles (turns x 2 pi R, one
circle for timed ones) for a flight's time limit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from planner.curves.trajectory import Primitive, Trajectory
from sim.flight.mission.executor import (
    LOITERS_WITH_EXIT,
    NAV_LOITER_TIME,
    NAV_LOITER_TO_ALT,
    NAV_LOITER_TURNS,
    NAV_LOITER_UNLIM,
    LocalItem,
    loiter_radius_param,
    loiter_turns,
)
from sim.flight.mission.params import ArduPlaneParams
from sim.geo.geodesy import LocalFrame, Origin
from sim.log.mavlink_io import MissionItem

ABSOLUTE_FRAMES = frozenset({0, 5})
RELATIVE_FRAMES = frozenset({3, 6})
TERRAIN_FRAMES = frozenset({10, 11})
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
        elif it.frame in TERRAIN_FRAMES:
            z = p[6]
        else:
            raise ValueError(
                f"mission item {k}: frame {it.frame} is not flown (global AMSL 0/5, relative "
                "to home 3/6 or above the terrain 10/11)"
            )
        x, y = frame.enu_xy(p[4], p[5])
        terrain = it.frame in TERRAIN_FRAMES
        out.append(LocalItem(k, int(it.command), p[:4], x, y, z, param5=p[4], terrain_alt=terrain))
    return tuple(out)


def nav_points(items: Sequence[LocalItem]) -> np.ndarray:
    """(K, 3) positions of the NAV items that have one, in order."""
    pts = [
        (it.x_m, it.y_m, it.z_m)
        for it in items
        if it.is_nav and it.command not in NAV_WITHOUT_POSITION
    ]
    return np.asarray(pts, dtype=float).reshape(-1, 3)


def circle_tangent_rad(
    center_xy: tuple[float, float], radius_m: float, ccw: bool, point_xy, outgoing: bool
) -> float:
    """The angle (about the centre, ENU) of the point where a path touches the circle: coming
    from `point_xy` onto it (`outgoing` False) or leaving it towards `point_xy`, travelling
    counter-clockwise when `ccw`. A point inside the circle gives the radial angle to it."""
    vx, vy = point_xy[0] - center_xy[0], point_xy[1] - center_xy[1]
    dist = math.hypot(vx, vy)
    alpha = math.atan2(vy, vx)
    if dist <= radius_m:
        return alpha
    beta = math.acos(radius_m / dist)
    for th in (alpha + beta, alpha - beta):
        tx, ty = center_xy[0] + radius_m * math.cos(th), center_xy[1] + radius_m * math.sin(th)
        ux, uy = (-math.sin(th), math.cos(th)) if ccw else (math.sin(th), -math.cos(th))
        dx, dy = (point_xy[0] - tx, point_xy[1] - ty)
        if (ux * dx + uy * dy) * (1.0 if outgoing else -1.0) > 0.0:
            return th
    return alpha  # unreachable for a point outside the circle


def mission_path(
    items: Sequence[LocalItem], params: ArduPlaneParams | None = None, terrain=None
) -> Trajectory:
    """The path the NAV items describe as a Trajectory (kind "maneuver", index = the leg's
        number) with a linear altitude between positions: straight legs between positions, and at
        a loiter with an exit (NAV_LOITER_TURNS / TIME / TO_ALT) the arc of its circle from where
        the leg before it touches it to where the tangent to the next position leaves it (its full
        turns are in `mission_length_m`). `params` gives WP_LOITER_RAD (default ArduPlane's). A
        single position gives a 1 m line to the east; coincident points are merged. `terrain` (a
    `planner.geometry.terrain.Terrain` or the vehicle's grid) puts the terrain-relative positions
    above it; without it they are refused (ValueError)."""
    params = params or ArduPlaneParams()
    nav = [it for it in items if it.is_nav and it.command not in NAV_WITHOUT_POSITION]
    if any(it.terrain_alt for it in nav):
        if terrain is None:
            raise ValueError("the mission has terrain-relative positions and no terrain")
        nav = [
            replace(it, z_m=it.z_m + float(terrain.height_m(it.x_m, it.y_m)), terrain_alt=False)
            if it.terrain_alt
            else it
            for it in nav
        ]
    if not nav:
        raise ValueError("the mission has no NAV item with a position")
    # the path's vertices: (x, y, z, loiter centre/radius/ccw or None)
    verts: list[tuple[float, float, float]] = []
    arcs: dict[int, tuple[float, float, float, bool]] = {}
    for k, it in enumerate(nav):
        if it.command in LOITERS_WITH_EXIT and 0 < k < len(nav) - 1:
            r_raw = loiter_radius_param(it)
            r_raw = r_raw if r_raw != 0.0 else params.wp_loiter_rad_m
            c = (it.x_m, it.y_m)
            ccw = r_raw < 0.0
            prev, nxt = nav[k - 1], nav[k + 1]
            th_in = circle_tangent_rad(c, abs(r_raw), ccw, (prev.x_m, prev.y_m), False)
            th_out = circle_tangent_rad(c, abs(r_raw), ccw, (nxt.x_m, nxt.y_m), True)
            r = abs(r_raw)
            arcs[len(verts)] = (th_in, th_out, r, ccw)
            verts.append((c[0] + r * math.cos(th_in), c[1] + r * math.sin(th_in), it.z_m))
            verts.append((c[0] + r * math.cos(th_out), c[1] + r * math.sin(th_out), it.z_m))
        else:
            verts.append((it.x_m, it.y_m, it.z_m))
    prims: list[Primitive] = []
    s, alt_s, alt_z = 0.0, [0.0], [verts[0][2]]
    for i in range(len(verts) - 1):
        (x0, y0, _), (x1, y1, z1) = verts[i], verts[i + 1]
        if i in arcs:
            th_in, th_out, r, ccw = arcs[i]
            sweep = (
                (th_out - th_in) % (2.0 * math.pi) if ccw else (th_in - th_out) % (2.0 * math.pi)
            )
            yaw0 = th_in + (math.pi / 2.0 if ccw else -math.pi / 2.0)
            length, kappa = r * sweep, (1.0 if ccw else -1.0) / r
        else:
            length, kappa = math.hypot(x1 - x0, y1 - y0), 0.0
            yaw0 = math.atan2(y1 - y0, x1 - x0)
        if length <= 1e-6:
            continue
        prims.append(Primitive(float(x0), float(y0), float(yaw0), length, kappa, "maneuver", i))
        s += length
        alt_s.append(s)
        alt_z.append(float(z1))
    if not prims:
        x0, y0, z0 = verts[0]
        prims.append(Primitive(float(x0), float(y0), 0.0, 1.0, 0.0, "maneuver", 0))
        alt_s, alt_z = [0.0, 1.0], [z0, z0]
    return Trajectory(tuple(prims), np.asarray(alt_s), np.asarray(alt_z))


def mission_length_m(items: Sequence[LocalItem], params: ArduPlaneParams) -> float:
    """The legs' length plus the loiters' circles (a loiter without an end counts once)."""
    flat = [replace(it, terrain_alt=False) if it.terrain_alt else it for it in items]
    total = mission_path(flat, params).length_m
    for it in items:
        if it.command in (NAV_LOITER_TURNS, NAV_LOITER_TIME, NAV_LOITER_UNLIM, NAV_LOITER_TO_ALT):
            r_raw = loiter_radius_param(it)
            r = abs(r_raw) if r_raw != 0.0 else abs(params.wp_loiter_rad_m)
            turns = max(1.0, loiter_turns(it)) if it.command == NAV_LOITER_TURNS else 1.0
            total += 2.0 * math.pi * r * turns
    return total
