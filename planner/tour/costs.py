"""Maneuver costs over obstacles: lifted maneuvers and the coverage they cost (thesis 4.3, 4.4).

cost = 3D maneuver length + k (coverage lost on the two segments) (thesis eq. 4.7). Only the
obstacles whose top plus clearance is above coverage altitude matter (`obstacle_field`). A
maneuver that may come near one is flagged by an ellipse bound (`flag_near_obstacles`); of the
flagged, each exit's `LIFT_CANDIDATES` cheapest successors (`candidate_pairs`) are sampled and
lifted exactly (`planner.curves.lift.lift_connection`, priced by `lifted_maneuver_cost`), the
rest keep a pessimistic estimate. The steady-wind costs (`planner.tour.wind`) use the same
pieces in air-metres.

Units: metres and radians, ENU.
"""

from __future__ import annotations

import math

import numpy as np

from planner.curves.lift import lift_connection
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import Segments
from planner.mission import Mission
from planner.tour.nodes import Nodes, segment_nodes
from planner.tour.profile import dilate
from planner.tour.still_air import shortest_maneuvers, turn_sharpness

# Per segment exit, the cheapest successors whose maneuvers are lifted exactly in the cost
# matrix; other maneuvers near obstacles get a pessimistic estimate (see lifted_costs).
LIFT_CANDIDATES = 10


def obstacle_field(mission: Mission) -> ObstacleField | None:
    """The obstacles that can matter: those whose top plus clearance is above coverage altitude."""
    o = mission.options
    tall = tuple(
        ob
        for ob in mission.obstacles
        if ob.height_m + o.plan_clearance_v_m > mission.coverage_alt_m
    )
    if not tall:
        return None
    return ObstacleField(tall, o.clearance_h_m, o.plan_clearance_v_m)


def lifted_costs(
    mission: Mission,
    seg: Segments,
    cost2d: np.ndarray,
    obst: ObstacleField,
    candidates: int = LIFT_CANDIDATES,
) -> np.ndarray:
    """Cost matrix with the maneuvers lifted over obstacles (thesis 4.3, 4.4, eq. 4.7).

    cost = 3D maneuver length + k (coverage lost on the two segments). A Dubins path of length L
    from p to q stays inside the ellipse |x - p| + |x - q| <= L, so a maneuver can only come
    near an obstacle when d(p, O') + d(q, O') <= L (O' the obstacle grown by the horizontal
    clearance); the others keep their 2D length. Of those that can, the `LIFT_CANDIDATES`
    cheapest successors of every exit are sampled and lifted exactly; the rest get a
    pessimistic estimate: a climb to the highest such obstacle's top plus clearance that starts
    inside the segment, and the descent after it. `candidates` = 0 gives the estimates only.
    """
    nodes = segment_nodes(seg, mission.options.run_in_m)
    return lifted_costs_nodes(mission, nodes, np.repeat(seg.lengths_m, 2), cost2d, obst, candidates)


def lifted_costs_nodes(
    mission: Mission,
    nodes: Nodes,
    seg_len: np.ndarray,
    cost2d: np.ndarray,
    obst: ObstacleField,
    candidates: int = LIFT_CANDIDATES,
) -> np.ndarray:
    """`lifted_costs` over given nodes (2 per segment: 2i, 2i + 1; `seg_len` per node), so
    nodes of segments in several directions (planner.methods.cells) are lifted the same way."""
    m = len(seg_len)
    c2 = cost2d[:m, :m]
    flagged, est = flag_near_obstacles(mission, nodes, obst, c2, c2)
    out = cost2d.copy()
    out[:m, :m] = np.where(flagged, est, c2)
    pairs = candidate_pairs(c2, flagged, candidates)
    for (a, b), c in zip(
        pairs, exact_lift_costs(mission, obst, nodes, seg_len, pairs), strict=True
    ):
        out[a, b] = c
    return out


def flag_near_obstacles(
    mission: Mission, nodes: Nodes, obst: ObstacleField, c2: np.ndarray, reach_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Which maneuvers can come near an obstacle, and a pessimistic cost for those.

    A path of ground length L from p to q stays inside the ellipse |x - p| + |x - q| <= L, so
    it can only come near an obstacle when d(p, O') + d(q, O') <= L (O' the obstacle grown by
    the horizontal clearance); `reach_m` bounds L. Returns (flagged (m, m) bool, estimate
    (m, m): c2 plus a climb to the highest such top that starts inside the segment, the descent
    after it, and k times the coverage lost)."""
    o = mission.options
    af = mission.airframe
    m = c2.shape[0]
    k_obs = len(obst.obstacles)
    d_exit = np.empty((m, k_obs))
    d_entry = np.empty((m, k_obs))
    for j in range(k_obs):
        d_exit[:, j] = obst.horizontal_distance_m(j, nodes.exit_xy[:, 0], nodes.exit_xy[:, 1])
        d_entry[:, j] = obst.horizontal_distance_m(j, nodes.entry_xy[:, 0], nodes.entry_xy[:, 1])
    d_exit = np.maximum(d_exit - o.clearance_h_m, 0.0)
    d_entry = np.maximum(d_entry - o.clearance_h_m, 0.0)
    near = d_exit[:, None, :] + d_entry[None, :, :] <= reach_m[:, :, None] + 1e-6  # (m, m, k)
    tops = obst.tops_m
    worst_top = np.max(np.where(near, tops[None, None, :], -np.inf), axis=2)
    flagged = np.isfinite(worst_top)
    tc, td = math.tan(af.max_climb_rad), math.tan(af.max_dive_rad)
    dz = np.maximum(worst_top - mission.coverage_alt_m, 0.0)
    extra = dz * (1 / math.sin(af.max_climb_rad) - 1 / tc + 1 / math.sin(af.max_dive_rad) - 1 / td)
    lost = dz / tc + dz / td
    return flagged, c2 + extra + o.penalty_k * lost


def candidate_pairs(c2: np.ndarray, flagged: np.ndarray, candidates: int) -> list[tuple[int, int]]:
    """The flagged pairs among each exit's `candidates` cheapest successors (another node of
    the same segment is no successor, unless there is only one segment)."""
    m = c2.shape[0]
    n_seg = m // 2
    order = np.argsort(c2, axis=1, kind="stable")
    pairs: list[tuple[int, int]] = []
    for a in range(m):
        done = 0
        for b in order[a]:
            if done >= candidates:
                break
            if b // 2 == a // 2 and n_seg > 1:
                continue
            done += 1
            if flagged[a, b]:
                pairs.append((a, int(b)))
    return pairs


def exact_lift_costs(
    mission: Mission,
    obst: ObstacleField,
    nodes: Nodes,
    seg_len: np.ndarray,
    pairs: list[tuple[int, int]],
) -> list[float]:
    """Exact lifted costs of the maneuvers a -> b: all of them sampled in one vectorised pass
    (their primitives laid end to end in one Trajectory), then lifted one by one."""
    if not pairs:
        return []
    o = mission.options
    af = mission.airframe
    r = af.turn_radius_m
    z0 = mission.coverage_alt_m
    prims: list[Primitive] = []
    spans: list[tuple[float, float]] = []
    s0 = 0.0
    sigma = turn_sharpness(mission)
    poses = [
        (
            (float(nodes.exit_xy[a, 0]), float(nodes.exit_xy[a, 1]), float(nodes.exit_yaw[a])),
            (float(nodes.entry_xy[b, 0]), float(nodes.entry_xy[b, 1]), float(nodes.entry_yaw[b])),
        )
        for a, b in pairs
    ]
    for mp in shortest_maneuvers(nodes, poses, r, sigma):
        length = float(sum(q.length_m for q in mp))
        prims.extend(mp)
        spans.append((s0, s0 + length))
        s0 += length
    big = Trajectory(tuple(prims), np.array([0.0, max(s0, 1e-9)]), np.zeros(2))
    smp = big.sample(min(o.sample_step_m, 1.0))
    z_all = obst.required_alt_m(smp.x_m, smp.y_m)
    lo = np.searchsorted(smp.s_m, [sp[0] for sp in spans], side="left")
    # a span's end point is sampled as the next span's start pose (another place): leave it out
    hi = np.searchsorted(smp.s_m, [sp[1] for sp in spans], side="left")
    out = []
    for (a, b), (sa, sb), i, j in zip(pairs, spans, lo, hi, strict=True):
        if sb - sa <= 0 or j - i < 2:
            out.append(sb - sa)
            continue
        s_loc = smp.s_m[i:j] - sa
        keep = np.concatenate([[True], np.diff(s_loc) > 1e-9])
        z_req = dilate(z_all[i:j][keep], wrap=False)
        if float(np.max(z_req)) <= z0:
            out.append(sb - sa)
            continue
        out.append(
            lifted_maneuver_cost(mission, float(seg_len[a]), s_loc[keep], z_req, float(seg_len[b]))
        )
    return out


def lifted_maneuver_cost(
    mission: Mission, exit_len_m: float, s_m: np.ndarray, z_req_m: np.ndarray, entry_len_m: float
) -> float:
    """The cost of one maneuver lifted over its requirement (thesis 4.4, eq. 4.7): its 3D length
    plus k times the coverage lost, on the segment before (of length `exit_len_m`) and after
    (`entry_len_m`), to the climb and descent (`lift_connection`; a climb or descent that
    starts beyond a segment's end costs its horizontal run at the limit angle too). `s_m`: the
    maneuver's sample positions from its start; `z_req_m`: the altitude required there."""
    o = mission.options
    af = mission.airframe
    lr = lift_connection(
        exit_len_m,
        s_m,
        z_req_m,
        entry_len_m,
        mission.coverage_alt_m,
        af.max_climb_rad,
        af.max_dive_rad,
        pull_up_radius_m=af.pull_up_radius_m,
        coverage_band_m=o.coverage_band_m,
        coverage_slopes=mission.coverage_slopes(),
    )
    lost = lr.lost_exit_m + lr.lost_entry_m
    lost += lr.start_excess_m / math.tan(af.max_climb_rad)
    lost += lr.end_excess_m / math.tan(af.max_dive_rad)
    return float(lr.maneuver_length_3d_m + o.penalty_k * lost)
