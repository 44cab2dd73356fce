"""A lower bound on a still-air coverage tour's cost, to screen options before planning them.

The thesis's cost of a plan (eq. 4.7) is its 3D length plus k times the coverage it loses;
its length is at least the 2D length, which is the covering segments plus, for every pass, the
maneuver that leaves it. Every maneuver is at least the shortest Dubins path between its poses
(Dubins 1957; the lifted, headland and keep-out maneuvers fly other or higher paths between the
same poses, thesis 4.2-4.4), with the run-out and run-in straights: the entries of
`planner.tour.still_air.cost_matrix_2d`. A tour leaves every cluster once, and enters every
cluster once, so

    cost >= sum of the segments + max(sum over clusters of its cheapest way out,
                                      sum over clusters of its cheapest way in)

(the assignment relaxation's two halves; Balas and Toth 1985 for the TSP). The bound needs no
lifting, no solve and no trajectory: one vectorised Dubins matrix. It is a bound only in still
air: in a wind the costs are times, and downwind a turn can take less time than its air length
(so `tour_lower_bound_m` returns None there).

To it is added k times a lower bound on the coverage lost to climbs over obstacles
(`lost_lower_bound_m`), which is what makes an option that turns outside over tall obstacles
screen out: the climb a maneuver cannot avoid starts inside the pass.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.geometry.segments import Segments
from planner.mission import Mission
from planner.tour.costs import obstacle_field
from planner.tour.nodes import depot_ends, segment_nodes
from planner.tour.still_air import cost_matrix_2d
from planner.tour.wind import planning_wind


def tour_lower_bound_m(mission: Mission, seg: Segments) -> float | None:
    """A lower bound on the cost (3D length + k lost, metres) of any still-air plan that flies
    `seg` in `mission` (see module doc); None in a planning wind or on terrain."""
    if planning_wind(mission) is not None or mission.terrain is not None:
        return None
    o = mission.options
    depot = depot_ends(mission) if o.has_depot else None
    cost, _ = cost_matrix_2d(
        seg, mission.airframe.turn_radius_m, o.home_xy, o.run_in_m, depot=depot
    )
    n = seg.n
    k = cost.shape[0]
    cluster = np.minimum(np.arange(k) // 2, n)  # node 2n (the home) is cluster n
    c = np.where(cluster[:, None] == cluster[None, :], np.inf, cost)
    if len(np.unique(cluster)) < 2:
        return float(seg.lengths_m.sum())
    out_node, in_node = c.min(axis=1), c.min(axis=0)
    out_cl = np.full(n + 1, np.inf)
    in_cl = np.full(n + 1, np.inf)
    np.minimum.at(out_cl, cluster, out_node)
    np.minimum.at(in_cl, cluster, in_node)
    used = np.unique(cluster)
    turns = max(float(out_cl[used].sum()), float(in_cl[used].sum()))
    lost = lost_lower_bound_m(mission, seg)
    return float(seg.lengths_m.sum()) + turns + o.penalty_k * lost


def lost_lower_bound_m(mission: Mission, seg: Segments) -> float:
    """A lower bound on the covering length a closed still-air tour over `seg` loses to climbs
    over the obstacles (thesis 4.4, eq. 4.7), 0 when none can be shown.

    A maneuver leaving a pass end whose successors all lie behind it (not ahead along the
    pass) must turn through 90 degrees before it comes back, and a path of curvature at most
    1/R advances at least R while it does: it crosses every line across the pass at a forward
    distance f < R within R of the pass's line. If such a line lies inside one obstacle grown
    by the horizontal clearance, the aircraft is at its top plus the vertical clearance, h,
    after at most f of maneuver, so it has climbed on the pass for (h - alt - band) / tan(climb)
    - f at least, all of it above the coverage band; arriving at a pass end likewise, with the
    dive. Per pass the cheaper of its two directions counts, never more than its length."""
    obst = obstacle_field(mission)
    if obst is None or mission.options.has_depot:
        return 0.0
    af, o = mission.airframe, mission.options
    r = af.turn_radius_m
    floor = mission.coverage_alt_m + o.coverage_band_m
    grown = [
        (Polygon(ob.polygon_xy).buffer(obst.clearance_h_m), ob.height_m + obst.clearance_v_m)
        for ob in obst.obstacles
        if ob.height_m + obst.clearance_v_m > floor
    ]
    if not grown or seg.n < 2:
        return 0.0
    nodes = segment_nodes(seg)
    n2 = 2 * seg.n
    cl = np.arange(n2) // 2
    other = cl[:, None] != cl[None, :]
    t_ex = np.column_stack([np.cos(nodes.exit_yaw), np.sin(nodes.exit_yaw)])
    t_en = np.column_stack([np.cos(nodes.entry_yaw), np.sin(nodes.entry_yaw)])
    ahead = np.einsum("vuk,vk->vu", nodes.entry_xy[None, :, :] - nodes.exit_xy[:, None, :], t_ex)
    ok_exit = np.all(np.where(other, ahead <= 1e-9, True), axis=1)
    behind = np.einsum("uvk,uk->uv", nodes.exit_xy[None, :, :] - nodes.entry_xy[:, None, :], t_en)
    ok_entry = np.all(np.where(other, behind >= -1e-9, True), axis=1)
    f = np.arange(0.0, r, 1.0)
    loss_exit = _line_losses(nodes.exit_xy, t_ex, ok_exit, f, r, grown, floor, af.max_climb_rad)
    loss_entry = _line_losses(nodes.entry_xy, -t_en, ok_entry, f, r, grown, floor, af.max_dive_rad)
    per_node = np.minimum(np.repeat(seg.lengths_m, 2), loss_exit + loss_entry)
    return float(np.sum(np.minimum(per_node[0::2], per_node[1::2])))


def _line_losses(xy, t, ok, f, r, grown, floor_m, angle_rad) -> np.ndarray:
    """Per node: the most (h - floor) / tan(angle) - f over the lines across at forward
    distance f (along t, within r of the pass's line) that lie inside one grown obstacle."""
    out = np.zeros(len(xy))
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return out
    nrm = np.column_stack([-t[idx, 1], t[idx, 0]])
    mid = xy[idx, None, :] + f[None, :, None] * t[idx, None, :]  # (m, F, 2)
    a = mid - r * nrm[:, None, :]
    b = mid + r * nrm[:, None, :]
    lines = shapely.linestrings(np.stack([a, b], axis=2).reshape(-1, 2, 2))
    tan_a = math.tan(angle_rad)
    for poly, h in grown:
        shapely.prepare(poly)
        inside = shapely.within(lines, poly).reshape(len(idx), len(f))
        gain = np.where(inside, (h - floor_m) / tan_a - f[None, :], 0.0)
        out[idx] = np.maximum(out[idx], np.max(np.maximum(gain, 0.0), axis=1))
    return out
