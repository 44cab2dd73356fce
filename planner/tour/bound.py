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

(the assignment relaxation's two halves; Balas and Toth 1985 for the TSP), strengthened by a
parity cut (issue 21): label every node +1 or -1 (a pass flown along the sweep direction +1,
against it -1: `labellings`). Around a closed tour the label changes an even number of times,
so the number of arcs between nodes of the same label has the parity of the number of
clusters. Between parallel passes a same-label arc keeps the flying direction, so it crosses
the field: with an odd number of passes one maneuver flies from one end of the field to the
other (a pass length, about 3 km of the 239-segment benchmark's 4.5 km between this bound and
its plan without the cut). Per cluster the cheaper of its cheapest same-label and other-label
arc is taken, and when their count has the wrong parity, the least difference is added
(`parity_half_m`): exact for that relaxation, and a lower bound under any labelling, so the
best of a few is kept (passes in other directions, headland passes, and a home take either
label). The bound needs no lifting, no solve and no trajectory: one vectorised Dubins matrix.
It is a bound only in still air: in a wind the costs are times, and downwind a turn can take
less time than its air length (so `tour_lower_bound_m` returns None there).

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
    turns = turns_lower_bound_m(cost, seg)
    if turns is None:
        return float(seg.lengths_m.sum())
    lost = lost_lower_bound_m(mission, seg)
    return float(seg.lengths_m.sum()) + turns + o.penalty_k * lost


def turns_lower_bound_m(cost: np.ndarray, seg: Segments) -> float | None:
    """A lower bound on the maneuvers of any tour over the clusters of `cost` (2 nodes per
    segment of `seg`, then the home, if any): the larger of the two halves of the assignment
    relaxation with the parity cut (`parity_half_m`) under every labelling of `labellings`;
    None with fewer than two clusters."""
    n = seg.n
    k = cost.shape[0]
    cluster = np.minimum(np.arange(k) // 2, n)  # node 2n (the home) is cluster n
    if len(np.unique(cluster)) < 2:
        return None
    c = np.where(cluster[:, None] == cluster[None, :], np.inf, cost)
    labs = np.array(labellings(seg, k))
    fixed = np.all(labs == labs[0][None, :], axis=0)  # nodes labelled alike in every labelling
    var = np.flatnonzero(~fixed)
    best = 0.0
    for half in (c, c.T):  # arcs leaving each node, then arcs entering it
        m_fix = {sign: _row_min(half[:, fixed & (labs[0] == sign)]) for sign in (1.0, -1.0)}
        h_var = half[:, var]
        for lab in labs:
            m = {
                sign: np.minimum(m_fix[sign], _row_min(h_var[:, lab[var] == sign]))
                for sign in (1.0, -1.0)
            }
            same = np.where(lab > 0, m[1.0], m[-1.0])
            other = np.where(lab > 0, m[-1.0], m[1.0])
            best = max(best, parity_half_m(same, other, cluster))
    return best


def _row_min(a: np.ndarray) -> np.ndarray:
    return a.min(axis=1) if a.shape[1] else np.full(a.shape[0], np.inf)


def parity_half_m(same: np.ndarray, other: np.ndarray, cluster: np.ndarray) -> float:
    """The least sum, over the clusters, of one arc at each, given every node's cheapest arc to
    (or from) a node of its own label, `same`, and of the other label, `other`, and that the
    number of arcs between nodes of one label has the parity of the number of clusters (see
    module doc): per cluster the cheaper of its cheapest same-label and other-label arcs, and
    when their count has the wrong parity, the least difference added (the cheapest cluster to
    switch)."""
    n_cl = int(cluster.max()) + 1
    b = np.full(n_cl, np.inf)
    d = np.full(n_cl, np.inf)
    np.minimum.at(b, cluster, same)
    np.minimum.at(d, cluster, other)
    total = float(np.minimum(b, d).sum())
    if int(np.count_nonzero(b < d)) % 2 == n_cl % 2:
        return total
    gap = np.abs(b - d)
    fix = float(np.min(np.where(np.isfinite(gap), gap, np.inf)))
    return total + fix if math.isfinite(fix) else total


def labellings(seg: Segments, k: int) -> list[np.ndarray]:
    """Labels (+1 / -1 per node of a `k`-node matrix) under which the parity cut is tried.

    A pass flown along the sweep direction is +1, against it -1 (a tour that keeps its
    direction from one pass to the next crosses the field on the way). Passes in another
    direction (headland passes, `planner.methods.headland.MixedSegments`) are labelled, both
    nodes alike, by which end of the field they lie at along the sweep (-1 at the end the +1
    passes leave from, so that a turn into them is no same-label arc), or the other way, or
    all +1, or all -1; the home takes either label."""
    n = seg.n
    t = np.array([math.cos(seg.yaw_rad), math.sin(seg.yaw_rad)])
    yaw = np.asarray(getattr(seg, "pass_yaw_rad", np.full(n, seg.yaw_rad)), dtype=float)
    along = np.cos(yaw - seg.yaw_rad)
    parallel = np.abs(along) > math.cos(math.radians(30.0))
    base = np.where(along >= 0.0, 1.0, -1.0)
    variants = [base]
    if not np.all(parallel):
        mid = 0.5 * (seg.p1_xy + seg.p2_xy) @ t
        centre = float(np.mean(mid[parallel])) if np.any(parallel) else float(np.mean(mid))
        side = np.where(mid > centre, -1.0, 1.0)
        for other in (side, -side, np.ones(n), -np.ones(n)):
            variants.append(np.where(parallel, base, other))
    out = []
    for v in variants:
        lab = np.empty(k)
        lab[0 : 2 * n : 2] = v
        lab[1 : 2 * n : 2] = np.where(parallel, -v, v)
        if k > 2 * n:
            for home in (1.0, -1.0):
                lab2 = lab.copy()
                lab2[2 * n :] = home
                out.append(lab2)
        else:
            out.append(lab)
    return out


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
    tan_a = math.tan(angle_rad)
    pts = shapely.points(xy[idx])
    for poly, h in grown:
        # a line inside the polygon has its midpoint, at f < r from the node, inside it too
        sub = idx[shapely.distance(pts, poly) < r]
        if sub.size == 0:
            continue
        nrm = np.column_stack([-t[sub, 1], t[sub, 0]])
        mid = xy[sub, None, :] + f[None, :, None] * t[sub, None, :]  # (m, F, 2)
        a = mid - r * nrm[:, None, :]
        b = mid + r * nrm[:, None, :]
        shapely.prepare(poly)
        if poly.area >= poly.convex_hull.area * (1.0 - 1e-12):
            # convex: a segment whose two ends are inside the polygon is inside it (both ends
            # strictly inside: where one lies on the boundary the line counts as outside,
            # which only lowers the bound)
            a2, b2 = a.reshape(-1, 2), b.reshape(-1, 2)
            inside = shapely.contains_xy(poly, a2[:, 0], a2[:, 1])
            inside &= shapely.contains_xy(poly, b2[:, 0], b2[:, 1])
            inside = inside.reshape(len(sub), len(f))
        else:
            lines = shapely.linestrings(np.stack([a, b], axis=2).reshape(-1, 2, 2))
            inside = shapely.within(lines, poly).reshape(len(sub), len(f))
        gain = np.where(inside, (h - floor_m) / tan_a - f[None, :], 0.0)
        out[sub] = np.maximum(out[sub], np.max(np.maximum(gain, 0.0), axis=1))
    return out
