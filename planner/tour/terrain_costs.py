"""What the terrain adds to the tour's costs: climbing, and the coverage lost to the slopes.

The GTSP's arc costs (thesis 3.7-3.16, 4.5) and the direction choice price a maneuver by its
length plus k times the covering length it makes the segments lose (thesis eq. 4.7). Over
terrain (`Mission.terrain`) each pass is flown at the coverage altitude above the ground within
the climb and dive limits, so it costs more than its 2D length:

- the pass itself (`PassTerrain`, computed once per set of segments, i.e. per direction): its
  profile is the lowest one over ground + coverage altitude within the limits
  (`planner.curves.lift.lowest_profile`, sampled every `STEP_M`, in the sense it is flown);
  it costs its 3D length minus its 2D length, plus k times the length flown more than the
  camera's band above the coverage altitude (what must leave the band where the ground is
  steeper than the limits) or pitched beyond the camera's tilt limit (climbing a slope
  steeper than tilt - cruise pitch, `Mission.coverage_slopes`);
- the maneuver from node a to node b climbs (or descends) from the height where a ends to the
  height where b starts, dz, over its horizontal length L: at a constant slope when that is
  within the limits, which costs hypot(L, dz) - L; else at the limit angle gamma over
  d = |dz| / tan(gamma) > L, of which d - L inside the segments (lost, eq. 4.7), costing
  d (1/cos(gamma) - 1) + k (d - L).

In a planning wind (`PlannerOptions.wind_enu_mps`) the costs are air distances V t, as the
steady-wind model prices its maneuvers (`planner.tour.wind`): a pass's profile is solved over
its air distance (V / V_ground per ground metre on its course, so the climb limits are relative
to the air), costs its 3D air length over its air distance plus k times the air distance lost,
and the camera's tilt follows the AIR-relative flight-path angle on its course
(`planner.tour.wind.coverage_slopes_along`); the maneuvers' climbs are priced over their air
distance (the cost matrix's V t).

An estimate for the choices (the pull-up arcs and the ground under the turns are not in it);
the plan's profile and what it loses are exact (`planner.methods.terrain_profile`). On flat
ground every term is exactly 0, so the costs, and the plan, are those without terrain.

Units: metres, ENU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.curves import trochoid
from planner.curves.lift import lowest_profile
from planner.mission import Mission
from planner.tour import wind
from planner.tour.nodes import Nodes

__all__ = [
    "STEP_M",
    "PassTerrain",
    "back_and_forth_terrain_cost",
    "maneuver_terrain_cost",
    "pass_terrain",
    "terrain_cost",
]

# Sample step of the passes' profiles in the costs (m).
STEP_M = 1.0


@dataclass(frozen=True)
class PassTerrain:
    """Per GTSP node v (its pass flown from entry_xy[v] to exit_xy[v]): the extra cost of the
    pass over its 2D length (3D length - 2D length + k lost), the length lost, and the
    profile's height at the pass's entry and exit (ENU z)."""

    cost_m: np.ndarray
    lost_m: np.ndarray
    entry_z_m: np.ndarray
    exit_z_m: np.ndarray


def pass_terrain(mission: Mission, nodes: Nodes, n_nodes: int | None = None) -> PassTerrain:
    """`PassTerrain` of the first `n_nodes` nodes (default: all of them; 2 per segment)."""
    m = len(nodes.entry_xy) if n_nodes is None else n_nodes
    t = mission.terrain
    o = mission.options
    af = mission.airframe
    a, b = nodes.entry_xy[:m], nodes.exit_xy[:m]
    length = np.hypot(*(b - a).T)
    counts = np.maximum(np.ceil(length / STEP_M).astype(np.int64), 1) + 1
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    idx = np.arange(int(counts.sum())) - np.repeat(starts, counts)
    frac = idx / np.repeat(counts - 1, counts)
    xy = np.repeat(a, counts, axis=0) + frac[:, None] * np.repeat(b - a, counts, axis=0)
    z_req = t.height_m(xy[:, 0], xy[:, 1]) + mission.coverage_alt_m
    thr = max(o.coverage_band_m, 1e-3)
    air, slopes = _pass_air(mission, nodes.entry_yaw[:m])
    cost, lost = np.zeros(m), np.zeros(m)
    z_in, z_out = np.empty(m), np.empty(m)
    for v in range(m):
        sl = slice(starts[v], starts[v] + counts[v])
        s = frac[sl] * length[v]
        r = z_req[sl]
        if length[v] <= 0.0:
            z_in[v] = z_out[v] = r[0]
            continue
        # in a wind, over the air distance (the climb limits relative to the air)
        x = s if air is None else s * air[v]
        z = lowest_profile(x, r, af.max_climb_rad, af.max_dive_rad, check=False)
        dx, dz = np.diff(x), np.diff(z)
        ex = z - r
        bad = (ex[:-1] > thr) | (ex[1:] > thr)
        if slopes is not None:  # pitched beyond the camera's tilt limit (a steep slope too)
            slope = dz / np.diff(s)
            bad |= (slope > slopes[0][v] + 1e-9) | (slope < -slopes[1][v] - 1e-9)
        lost[v] = float(np.sum(np.diff(s)[bad]))
        lost_x = lost[v] if air is None else float(np.sum(dx[bad]))
        cost[v] = float(np.sum(np.hypot(dx, dz)) - np.sum(dx)) + o.penalty_k * lost_x
        z_in[v], z_out[v] = z[0], z[-1]
    return PassTerrain(cost, lost, z_in, z_out)


def _pass_air(mission: Mission, course_rad: np.ndarray):
    """Per pass (ground course): the air distance per ground metre V / V_ground, and the
    (climb, dive) tilt-limit slopes; in still air (None, the mission's slopes)."""
    w = wind.planning_wind(mission)
    if w is None:
        slopes = mission.coverage_slopes()
        if slopes is None:
            return None, None
        n = len(course_rad)
        return None, (np.full(n, slopes[0]), np.full(n, slopes[1]))
    v = mission.airframe.cruise_airspeed_mps
    air = v / trochoid.ground_speed(course_rad, v, w)
    return air, wind.coverage_slopes_along(mission, course_rad)


def maneuver_terrain_cost(
    mission: Mission, exit_z_m: np.ndarray, entry_z_m: np.ndarray, length_m: np.ndarray
) -> np.ndarray:
    """The climb's extra cost of maneuvers of horizontal length `length_m` from the heights
    `exit_z_m` to `entry_z_m` (broadcast; module docstring): 3D length over 2D length, and k
    times the length of the segments the climb beyond the maneuver takes."""
    af = mission.airframe
    dz = np.asarray(entry_z_m, dtype=float) - np.asarray(exit_z_m, dtype=float)
    length = np.maximum(np.asarray(length_m, dtype=float), 0.0)
    up = dz > 0.0
    tan_g = np.where(up, math.tan(af.max_climb_rad), math.tan(af.max_dive_rad))
    sec_g = np.where(up, 1.0 / math.cos(af.max_climb_rad), 1.0 / math.cos(af.max_dive_rad))
    need = np.abs(dz) / tan_g
    fits = need <= length
    extra = np.where(fits, np.hypot(length, dz) - length, need * (sec_g - 1.0))
    lost = np.where(fits, 0.0, need - length)
    return extra + mission.options.penalty_k * lost


def terrain_cost(
    mission: Mission, nodes: Nodes, cost2d: np.ndarray, n_nodes: int
) -> tuple[np.ndarray, np.ndarray]:
    """What the terrain adds to a cost matrix over `n_nodes` segment nodes (2 per segment,
    then an optional home row and column): (per arc a -> b its maneuver's climb,
    `maneuver_terrain_cost` with the 2D cost as the maneuver's length; per node b the cost of
    its pass, which the GTSP adds to every arc into b, 0 for the home). Zeros on flat ground,
    exactly."""
    pt = pass_terrain(mission, nodes, n_nodes)
    m = n_nodes
    arcs = np.zeros_like(cost2d, dtype=float)
    arcs[:m, :m] = maneuver_terrain_cost(
        mission, pt.exit_z_m[:, None], pt.entry_z_m[None, :], cost2d[:m, :m]
    )
    node = np.zeros(cost2d.shape[1])
    node[:m] = pt.cost_m
    return arcs, node


def back_and_forth_terrain_cost(
    mission: Mission, nodes: Nodes, order: np.ndarray, turns_m: np.ndarray
) -> float:
    """The terrain's cost of flying the nodes `order` one after the other (a cell's
    back-and-forth), the maneuvers between them `turns_m` long: every pass's cost and every
    maneuver's climb."""
    pt = pass_terrain(mission, nodes)
    a, b = order[:-1], order[1:]
    climbs = maneuver_terrain_cost(mission, pt.exit_z_m[a], pt.entry_z_m[b], turns_m)
    return float(pt.cost_m[order].sum() + climbs.sum())
