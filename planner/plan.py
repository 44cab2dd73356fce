"""The coverage planner: field to an ordered, flyable Dubins coverage tour (thesis chapter 4).

Pipeline (thesis 4.1-4.6): candidate directions (the dominant edge direction, every edge
direction, or a fixed one) -> parallel covering segments at the swath spacing -> the matrix of
Dubins maneuvers between all segment ends (thesis 4.2, computed vectorised) -> the GTSP over the
segments' two orientations (thesis 4.5; Noon-Bean and LKH-3, or another backend), keeping the
better of the solver's tour and the back-and-forth order -> the trajectory: segments and
maneuvers as constant-curvature primitives with the altitude profile.

Pure planning: numpy and shapely only (the solver backends import their own libraries).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from planner.curves import dubins
from planner.curves.lift import (
    drop_straight_knots,
    fill_connection_valleys,
    lift_connection,
    lowest_profile,
    round_profile,
    share_above,
)
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import (
    Segments,
    dominant_directions_rad,
    edge_directions_rad,
    make_segments,
)
from planner.mission import Mission
from planner.result import (
    CoveragePlan,
    DirectionResult,
    PlannedManeuver,
    PlannedSegment,
    PlanningError,
    SolverInfo,
)
from planner.routing.gtsp import GtspProblem, back_and_forth, held_karp, tour_cost
from planner.routing.solvers import get_solver
from planner.tour import wind as wind_plan

# Headings tried at a home position (the maneuver to and from it is free in heading there).
_HOME_HEADINGS = 16
# Per segment exit, the cheapest successors whose maneuvers are lifted exactly in the cost
# matrix; other maneuvers near obstacles get a pessimistic estimate (see _lifted_costs).
_LIFT_CANDIDATES = 10
# Sample step of the tour's altitude profile (m); requirements are dilated by one sample.
_PROFILE_STEP_M = 0.5
# Altitude above coverage altitude that counts as "not covering" (m).
_ALT_TOL_M = 1e-3


@dataclass(frozen=True)
class _Nodes:
    """Entry and exit poses of the GTSP nodes (2 per segment, then 1 per home)."""

    entry_xy: np.ndarray
    entry_yaw: np.ndarray
    exit_xy: np.ndarray
    exit_yaw: np.ndarray
    run_m: float
    man_entry_xy: np.ndarray  # where the Dubins part ends: entry moved back by the run-in
    man_exit_xy: np.ndarray  # where the Dubins part starts: exit moved on by the run-out


def _segment_nodes(seg: Segments, run_m: float = 0.0) -> _Nodes:
    n = seg.n
    yaw = seg.yaw_rad
    entry = np.empty((2 * n, 2))
    exit_ = np.empty((2 * n, 2))
    entry[0::2], exit_[0::2] = seg.p1_xy, seg.p2_xy
    entry[1::2], exit_[1::2] = seg.p2_xy, seg.p1_xy
    fwd = np.full(n, yaw)
    # headland (planner.methods.headland.MixedSegments): passes in several directions carry their
    # yaws
    fwd = np.asarray(getattr(seg, "pass_yaw_rad", fwd), dtype=float)
    yaws = np.empty(2 * n)
    yaws[0::2], yaws[1::2] = fwd, fwd + math.pi
    d = np.column_stack([np.cos(yaws), np.sin(yaws)]) * run_m
    return _Nodes(entry, yaws, exit_, yaws.copy(), float(run_m), entry - d, exit_ + d)


def cost_matrix_2d(
    seg: Segments, radius_m: float, home_xy: tuple[float, float] | None, run_m: float = 0.0
):
    """Maneuver lengths between all node exits and entries: (cost (N, N), home headings).

    A maneuver is the run-out straight (`run_m`), the Dubins path, and the run-in straight.
    With a home, node 2n is the home; leaving it and arriving at it take the best of
    `_HOME_HEADINGS` headings, whose indices are returned as (out_heading (N,), in_heading (N,)).
    """
    nodes = _segment_nodes(seg, run_m)
    cost, _ = dubins.lengths_matrix(
        nodes.man_exit_xy, nodes.exit_yaw, nodes.man_entry_xy, nodes.entry_yaw, radius_m
    )
    cost = cost + 2.0 * run_m
    if home_xy is None:
        return cost, None
    hs = np.arange(_HOME_HEADINGS) * (2 * math.pi / _HOME_HEADINGS)
    hxy = np.repeat(np.asarray(home_xy, dtype=float)[None, :], _HOME_HEADINGS, axis=0)
    out_c, _ = dubins.lengths_matrix(hxy, hs, nodes.man_entry_xy, nodes.entry_yaw, radius_m)
    in_c, _ = dubins.lengths_matrix(nodes.man_exit_xy, nodes.exit_yaw, hxy, hs, radius_m)
    m = cost.shape[0]
    full = np.zeros((m + 1, m + 1))
    full[:m, :m] = cost
    full[m, :m] = out_c.min(axis=0) + run_m
    full[:m, m] = in_c.min(axis=1) + run_m
    return full, (out_c.argmin(axis=0), in_c.argmin(axis=1))


def _solve(
    problem: GtspProblem, n_seg: int, mission: Mission
) -> tuple[tuple[int, ...], SolverInfo]:
    opts = mission.options
    bf_tour, bf_cost = back_and_forth(problem, n_seg)
    if len(problem.clusters) <= 3:
        tour, cost = held_karp(problem)
        name = "exact"
    else:
        name, solve = get_solver(opts.solver)
        tour = solve(problem, runs=opts.runs, seed=opts.seed, time_limit_s=opts.time_limit_s)
        cost = tour_cost(problem, tour)
    chosen = "solver"
    if bf_cost < cost - 1e-9:
        tour, cost, chosen = bf_tour, bf_cost, "back_and_forth"
    info = SolverInfo(
        name=name,
        runs=opts.runs,
        seed=opts.seed,
        cost_m=float(cost),
        back_and_forth_cost_m=float(bf_cost),
        chosen=chosen,
    )
    return tour, info


def plan_direction(mission: Mission, yaw_rad: float) -> CoveragePlan:
    """Plan the tour for one fixed sweep direction."""
    # headland: per blocked side, turn outside or inside, by cost (planner.methods.headland)
    if mission.obstacles:
        from planner.methods.headland import plan_direction_headlands

        return plan_direction_headlands(mission, yaw_rad)
    return plan_segments(mission, make_segments(mission.field_array(), yaw_rad, mission.swath_m))


def plan_segments(mission: Mission, seg: Segments, refine=None) -> CoveragePlan:
    """Plan the tour over given covering segments (GTSP, lifted maneuvers, profile).

    refine(mission, seg, cost2d, obst) -> (cost, words): headland (planner.methods.headland)
    replaces
    the obstacle costs (`_lifted_costs`) by its own, which add Dubins words that stay in the
    field's airspace; words (2n, 2n) index into dubins.WORDS, -1 for the shortest path.
    """
    af = mission.airframe
    n = seg.n
    home = mission.options.home_xy
    obst = obstacle_field(mission)
    words = None
    if wind_plan.planning_wind(mission) is not None:  # --- wind (issue 12): costs are times
        nodes = _segment_nodes(seg, mission.options.run_in_m)
        cost, home_h = wind_plan.cost_matrix(seg, mission, nodes)
        if obst is not None:
            cost = wind_plan.lifted_costs(mission, seg, cost, obst, nodes)
    else:
        cost, home_h = cost_matrix_2d(seg, af.turn_radius_m, home, mission.options.run_in_m)
        if obst is not None and refine is not None:  # headland: maneuvers inside the airspace
            cost, words = refine(mission, seg, cost, obst)
        elif obst is not None:
            cost = _lifted_costs(mission, seg, cost, obst)
    clusters = [(2 * i, 2 * i + 1) for i in range(n)]
    if home is not None:
        clusters.append((2 * n,))
    problem = GtspProblem(cost=cost, clusters=tuple(clusters))
    tour, info = _solve(problem, n, mission)
    return _build_plan(mission, seg, tour, cost, home_h, info, obst, words)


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


def _lifted_costs(
    mission: Mission,
    seg: Segments,
    cost2d: np.ndarray,
    obst: ObstacleField,
    candidates: int = _LIFT_CANDIDATES,
) -> np.ndarray:
    """Cost matrix with the maneuvers lifted over obstacles (thesis 4.3, 4.4, eq. 4.7).

    cost = 3D maneuver length + k (coverage lost on the two segments). A Dubins path of length L
    from p to q stays inside the ellipse |x - p| + |x - q| <= L, so a maneuver can only come
    near an obstacle when d(p, O') + d(q, O') <= L (O' the obstacle grown by the horizontal
    clearance); the others keep their 2D length. Of those that can, the `_LIFT_CANDIDATES`
    cheapest successors of every exit are sampled and lifted exactly; the rest get a
    pessimistic estimate: a climb to the highest such obstacle's top plus clearance that starts
    inside the segment, and the descent after it. `candidates` = 0 gives the estimates only.
    """
    nodes = _segment_nodes(seg, mission.options.run_in_m)
    return _lifted_costs_nodes(
        mission, nodes, np.repeat(seg.lengths_m, 2), cost2d, obst, candidates
    )


def _lifted_costs_nodes(
    mission: Mission,
    nodes: _Nodes,
    seg_len: np.ndarray,
    cost2d: np.ndarray,
    obst: ObstacleField,
    candidates: int = _LIFT_CANDIDATES,
) -> np.ndarray:
    """`_lifted_costs` over given nodes (2 per segment: 2i, 2i + 1; `seg_len` per node), so
    nodes of segments in several directions (planner.methods.cells) are lifted the same way."""
    m = len(seg_len)
    c2 = cost2d[:m, :m]
    flagged, est = flag_near_obstacles(mission, nodes, obst, c2, c2)
    out = cost2d.copy()
    out[:m, :m] = np.where(flagged, est, c2)
    pairs = candidate_pairs(c2, flagged, candidates)
    for (a, b), c in zip(
        pairs, _exact_lift_costs(mission, obst, nodes, seg_len, pairs), strict=True
    ):
        out[a, b] = c
    return out


def flag_near_obstacles(
    mission: Mission, nodes: _Nodes, obst: ObstacleField, c2: np.ndarray, reach_m: np.ndarray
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


def maneuver_primitives(
    nodes: _Nodes,
    a_pose,
    b_pose,
    r: float,
    run_out: bool,
    run_in: bool,
    index: int,
    word: str | None = None,
) -> tuple[str, list[Primitive]]:
    """Run-out straight, Dubins path, run-in straight from pose a (an exit) to pose b (an entry).

    Returns (the Dubins word, the primitives, zero-length pieces left out)."""
    prims: list[Primitive] = []
    ax, ay, ayaw = a_pose
    bx, by, byaw = b_pose
    run = nodes.run_m
    if run_out and run > 0:
        prims.append(Primitive(ax, ay, ayaw, run, 0.0, "maneuver", index))
        ax, ay = ax + run * math.cos(ayaw), ay + run * math.sin(ayaw)
    if run_in and run > 0:
        bx, by = bx - run * math.cos(byaw), by - run * math.sin(byaw)
    path = None
    if word is not None:  # headland: a given word (planner.methods.headland)
        path = dubins.path_of_word(ax, ay, ayaw, bx, by, byaw, r, word)
    if path is None:
        path = dubins.shortest_path(ax, ay, ayaw, bx, by, byaw, r)
    prims.extend(path.primitives("maneuver", index))
    if run_in and run > 0:
        prims.append(Primitive(bx, by, byaw, run, 0.0, "maneuver", index))
    return path.word, prims


def _exact_lift_costs(
    mission: Mission,
    obst: ObstacleField,
    nodes: _Nodes,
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
    for a, b in pairs:
        a_pose = (float(nodes.exit_xy[a, 0]), float(nodes.exit_xy[a, 1]), float(nodes.exit_yaw[a]))
        b_pose = (
            float(nodes.entry_xy[b, 0]),
            float(nodes.entry_xy[b, 1]),
            float(nodes.entry_yaw[b]),
        )
        _, mp = maneuver_primitives(nodes, a_pose, b_pose, r, True, True, 0)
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
        z_req = _dilate(z_all[i:j][keep], wrap=False)
        if float(np.max(z_req)) <= z0:
            out.append(sb - sa)
            continue
        lr = lift_connection(
            float(seg_len[a]),
            s_loc[keep],
            z_req,
            float(seg_len[b]),
            z0,
            af.max_climb_rad,
            af.max_dive_rad,
            pull_up_radius_m=af.pull_up_radius_m,
            coverage_band_m=o.coverage_band_m,
            coverage_slopes=mission.coverage_slopes(),
        )
        lost = lr.lost_exit_m + lr.lost_entry_m
        lost += lr.start_excess_m / math.tan(af.max_climb_rad)
        lost += lr.end_excess_m / math.tan(af.max_dive_rad)
        out.append(float(lr.maneuver_length_3d_m + o.penalty_k * lost))
    return out


def _home_pose(mission: Mission, heading_idx: int) -> tuple[float, float, float]:
    hx, hy = mission.options.home_xy  # type: ignore[misc]
    return float(hx), float(hy), heading_idx * 2 * math.pi / _HOME_HEADINGS


def _build_plan(
    mission: Mission,
    seg: Segments,
    tour: tuple[int, ...],
    cost: np.ndarray,
    home_h,
    info: SolverInfo,
    obst: ObstacleField | None = None,
    words: np.ndarray | None = None,
) -> CoveragePlan:
    nodes = _segment_nodes(seg, mission.options.run_in_m)
    n = seg.n
    r = mission.airframe.turn_radius_m
    z = mission.coverage_alt_m
    wind = wind_plan.planning_wind(mission)  # --- wind (issue 12): None in still air
    home_node = 2 * n if mission.options.home_xy is not None else None
    prims: list[Primitive] = []
    segs: list[PlannedSegment] = []
    mans: list[PlannedManeuver] = []

    def pose_exit(v: int, nxt: int) -> tuple[float, float, float]:
        if v == home_node:
            return _home_pose(mission, int(home_h[0][nxt]))
        return float(nodes.exit_xy[v, 0]), float(nodes.exit_xy[v, 1]), float(nodes.exit_yaw[v])

    def pose_entry(v: int, prev: int) -> tuple[float, float, float]:
        if v == home_node:
            return _home_pose(mission, int(home_h[1][prev]))
        return float(nodes.entry_xy[v, 0]), float(nodes.entry_xy[v, 1]), float(nodes.entry_yaw[v])

    k = len(tour)
    closed = home_node is None
    for j, v in enumerate(tour):
        nxt = tour[(j + 1) % k]
        if v != home_node:
            i = v // 2
            x0, y0, yaw0 = pose_entry(v, -1)
            x1, y1, _ = pose_exit(v, -1)
            length = math.hypot(x1 - x0, y1 - y0)
            prims.append(Primitive(x0, y0, yaw0, length, 0.0, "cover", i))
            segs.append(
                PlannedSegment(
                    index=i,
                    reversed=bool(v % 2),
                    start_xyz=(x0, y0, z),
                    end_xyz=(x1, y1, z),
                    length_m=length,
                    covered_length_m=length,
                )
            )
        a = pose_exit(v, nxt)
        b = pose_entry(nxt, v)
        from_i = -1 if v == home_node else v // 2
        to_i = -1 if nxt == home_node else nxt // 2
        if wind is None:
            wi = -1
            if words is not None and v != home_node and nxt != home_node:
                wi = int(words[v, nxt])  # headland: the word chosen by the cost
            w = dubins.WORDS[wi] if wi >= 0 else None
            word, mp = maneuver_primitives(
                nodes, a, b, r, v != home_node, nxt != home_node, from_i, word=w
            )
        else:  # --- wind (issue 12): trochoidal maneuver as dense ground primitives
            word, mp, _ = wind_plan.maneuver_primitives(
                mission, nodes, a, b, v != home_node, nxt != home_node, from_i
            )
        prims.extend(mp)
        man_len = float(sum(q.length_m for q in mp))
        mans.append(
            PlannedManeuver(
                from_segment=from_i,
                to_segment=to_i,
                word=word,
                length_m=man_len,
                length_3d_m=man_len,
                lifted=False,
                max_alt_m=z,
                cost_m=float(cost[v, nxt]),
            )
        )
    if home_node is not None and tour[0] != home_node:
        raise AssertionError("open tour must start at home")
    total = float(sum(p.length_m for p in prims))
    flat = Trajectory(tuple(prims), np.array([0.0, total]), np.array([z, z]), closed=closed)
    if obst is None:
        traj = flat
    else:
        if wind is None:
            s_k, z_k = tour_profile(flat, obst, mission)
        else:  # --- wind (issue 12): climb limits relative to the air
            step = min(mission.options.sample_step_m, _PROFILE_STEP_M)
            s_k, z_k = wind_plan.tour_profile(flat, obst, mission, step)
        traj = Trajectory(tuple(prims), s_k, z_k, closed=closed)
        segs, mans = _apply_profile(
            traj, segs, mans, z, mission.options.coverage_band_m, mission.coverage_slopes()
        )
    length_3d = traj.length_3d_m
    lost = sum(sg.length_m - sg.covered_length_m for sg in segs)
    # --- wind (issue 12): flight times; with wind the cost is a time (air-metres V t)
    v_air = mission.airframe.cruise_airspeed_mps
    mans, time_s = wind_plan.maneuver_times(traj, mans, v_air, wind or (0.0, 0.0))
    if wind is None:
        plan_cost = float(length_3d + mission.options.penalty_k * lost)
    else:
        plan_cost = wind_plan.plan_cost(time_s, segs, seg.yaw_rad, mission)
    return CoveragePlan(
        mission=mission,
        yaw_rad=seg.yaw_rad,
        spacing_m=seg.spacing_m,
        segments=tuple(segs),
        maneuvers=tuple(mans),
        trajectory=traj,
        length_m=length_3d,
        length_2d_m=traj.length_m,
        cost_m=plan_cost,
        solver=info,
        directions=(),
        time_s=time_s,
        wind_enu_mps=wind or (0.0, 0.0),
    )


def tour_profile(
    flat: Trajectory, obst: ObstacleField, mission: Mission
) -> tuple[np.ndarray, np.ndarray]:
    """The lowest altitude profile of the whole tour over the obstacles (thesis 4.3-4.4).

    Required altitude at every sample: the coverage altitude, or an obstacle's top plus the
    vertical clearance within its horizontal clearance. `lowest_profile` gives the lowest
    profile within the climb and dive limits; a closed tour is solved over three laps and the
    middle one kept, so the profile is periodic. Knots where the slope does not change are
    dropped.
    """
    step = min(mission.options.sample_step_m, _PROFILE_STEP_M)
    smp = flat.sample(step)
    s = smp.s_m
    keep = np.concatenate([[True], np.diff(s) > 1e-9])
    s = s[keep]
    z_req = np.maximum(obst.required_alt_m(smp.x_m[keep], smp.y_m[keep]), mission.coverage_alt_m)
    z_req = connection_requirement(flat, smp.primitive[keep], z_req)
    z = tour_lowest_profile(s, z_req, flat.closed, mission.airframe)
    return drop_straight_knots(s, z)


def tour_lowest_profile(
    x: np.ndarray, z_req: np.ndarray, closed: bool, af, round_x: np.ndarray | None = None
) -> np.ndarray:
    """`lowest_profile` along a tour parameterised by x (increasing), rounded to the airframe's
    pull-up radius (`round_profile`) when it has one, over `round_x` (another increasing
    parameter of the same samples, e.g. the true air distance; default x); a closed tour is
    solved over three laps and the middle one kept, so the profile is periodic."""
    rx = x if round_x is None else round_x
    if closed:
        lap, rlap = x[-1] - x[0], rx[-1] - rx[0]
        x3 = np.concatenate([x[:-1] - lap, x[:-1], x + lap])
        r3 = np.concatenate([rx[:-1] - rlap, rx[:-1], rx + rlap])
        z3 = np.concatenate([z_req[:-1], z_req[:-1], z_req])
        zz = lowest_profile(x3, z3, af.max_climb_rad, af.max_dive_rad)
        if af.pull_up_radius_m > 0.0:
            zz = round_profile(r3, zz, af.pull_up_radius_m, af.max_climb_rad, af.max_dive_rad)
        n = len(x) - 1
        return zz[n : 2 * n + 1]
    z = lowest_profile(x, z_req, af.max_climb_rad, af.max_dive_rad)
    if af.pull_up_radius_m > 0.0:
        z = round_profile(rx, z, af.pull_up_radius_m, af.max_climb_rad, af.max_dive_rad)
    return z


def connection_requirement(
    flat: Trajectory, primitive: np.ndarray, z_req: np.ndarray
) -> np.ndarray:
    """The tour's sampled requirement dilated to the samples' neighbours (`_dilate`), then held
    level across every maneuver between its obstacle crossings (`fill_connection_valleys`).
    `primitive`: each sample's primitive index in `flat`."""
    z = _dilate(z_req, wrap=flat.closed)
    cover = np.array([p.kind == "cover" for p in flat.primitives], dtype=bool)
    return fill_connection_valleys(z, cover[primitive], flat.closed)


def _dilate(z_req: np.ndarray, wrap: bool) -> np.ndarray:
    """Each sample takes the requirement of its neighbours too, so the profile, linear between
    samples, is above a requirement that starts or ends between two samples."""
    if wrap:
        # samples 0 and -1 are the same point of a closed tour
        ring = z_req[:-1]
        out = np.maximum(ring, np.maximum(np.roll(ring, 1), np.roll(ring, -1)))
        return np.concatenate([out, out[:1]])
    out = z_req.copy()
    out[1:] = np.maximum(out[1:], z_req[:-1])
    out[:-1] = np.maximum(out[:-1], z_req[1:])
    return out


def _apply_profile(
    traj: Trajectory,
    segs: list[PlannedSegment],
    mans: list[PlannedManeuver],
    z0: float,
    band_m: float = 0.0,
    slopes: tuple[float, float] | None = None,
) -> tuple[list[PlannedSegment], list[PlannedManeuver]]:
    """Covered lengths of the segments and lifted maneuvers, from the tour's profile, exactly:
    between the primitives' starts and the profile's knots z(s) is linear, so the length above
    coverage altitude (+ `band_m`, the camera's altitude band; with `slopes`, also what climbs
    or dives beyond the camera's tilt limit), the 3D length and the highest point of every
    primitive are closed-form."""
    thr = z0 + max(_ALT_TOL_M, band_m)
    total = traj.length_m
    br = np.unique(
        np.concatenate([traj.s_start_m, np.clip(traj.alt_s_m, 0.0, total), [0.0, total]])
    )
    u, v = br[:-1], br[1:]
    keep = v - u > 1e-12
    u, v = u[keep], v[keep]
    zu = np.interp(u, traj.alt_s_m, traj.alt_z_m)
    zv = np.interp(v, traj.alt_s_m, traj.alt_z_m)
    prim = traj.primitive_index_at(0.5 * (u + v))
    # share of each linear piece above the threshold
    frac = share_above(zu, zv, thr, v - u, slopes)
    n_prim = len(traj.primitives)
    lost_per_prim = np.bincount(prim, weights=(v - u) * frac, minlength=n_prim)
    seg_pos = [i for i, p in enumerate(traj.primitives) if p.kind == "cover"]
    out_s = [
        dataclasses.replace(sg, covered_length_m=max(sg.length_m - float(lost_per_prim[pi]), 0.0))
        for sg, pi in zip(segs, seg_pos, strict=True)
    ]
    l3_per_prim = np.bincount(prim, weights=np.hypot(v - u, zv - zu), minlength=n_prim)
    zmax_per_prim = np.full(n_prim, -np.inf)
    np.maximum.at(zmax_per_prim, prim, np.maximum(zu, zv))
    out_m = []
    for mn, g in zip(mans, _maneuver_groups(traj), strict=False):
        if not g:
            out_m.append(mn)
            continue
        zmax = float(zmax_per_prim[g].max())
        out_m.append(
            dataclasses.replace(
                mn,
                length_3d_m=float(l3_per_prim[g].sum()),
                lifted=zmax > z0 + _ALT_TOL_M,
                max_alt_m=zmax,
            )
        )
    return out_s, out_m


def _maneuver_groups(traj: Trajectory) -> list[list[int]]:
    """Primitive indices of each maneuver, in flying order (maneuvers of zero length: empty)."""
    groups: list[list[int]] = []
    cur: list[int] | None = None
    for i, p in enumerate(traj.primitives):
        if p.kind == "maneuver":
            if cur is None:
                cur = []
                groups.append(cur)
            cur.append(i)
        else:
            cur = None
    return groups


# Directions scanned by the "auto" proxy, and how many of the best are planned in full.
_SCAN_DIRECTIONS = 180
_SCAN_KEEP = 2


def back_and_forth_length_2d(mission: Mission, yaw_rad: float) -> float:
    """Quick 2D length of the back-and-forth tour in one direction (segments and turns)."""
    seg = make_segments(mission.field_array(), yaw_rad, mission.swath_m)
    nodes = _segment_nodes(seg)
    n = seg.n
    best = math.inf
    for first in (0, 1):
        v = 2 * np.arange(n) + (first + np.arange(n)) % 2
        w = np.roll(v, -1)
        turns = dubins.lengths_pairwise(
            nodes.exit_xy[v],
            nodes.exit_yaw[v],
            nodes.entry_xy[w],
            nodes.entry_yaw[w],
            mission.airframe.turn_radius_m,
        )
        best = min(best, float(turns.sum()))
    return float(seg.lengths_m.sum()) + best


def candidate_directions(mission: Mission) -> list[float]:
    """Directions to plan in full.

    "auto": the thesis's dominant direction (fewest segments over the edge directions, 4.1)
    plus the best `_SCAN_KEEP` of `_SCAN_DIRECTIONS` evenly spread directions by the length of
    their back-and-forth tour, so a field whose best sweep is not along an edge is not missed.
    "edges": every edge direction (thesis 4.6). A number: that direction.
    """
    d = mission.options.direction
    xy = mission.field_array()
    if d == "auto":
        dom = dominant_directions_rad(xy, mission.swath_m)
        scan = np.arange(_SCAN_DIRECTIONS) * (math.pi / _SCAN_DIRECTIONS)
        if wind_plan.planning_wind(mission) is None:
            proxy = np.array([back_and_forth_length_2d(mission, float(a)) for a in scan])
        else:  # --- wind (issue 12): the proxy is the back-and-forth time
            proxy = wind_plan.back_and_forth_costs(mission, scan)
        extra = [float(scan[i]) for i in np.argsort(proxy, kind="stable")[:_SCAN_KEEP]]
        out = list(dom)
        for a in extra:
            if all(min(abs(a - b), math.pi - abs(a - b)) > 1e-9 for b in out):
                out.append(a)
        return out
    if d == "edges":
        return [float(a) for a in edge_directions_rad(xy)]
    return [float(np.mod(float(d), math.pi))]


def plan(mission: Mission) -> CoveragePlan:
    """Plan the mission: every candidate direction, keep the cheapest (thesis 4.1 and 4.6).

    `mission.options.method` other than "thesis" plans by the reference method instead
    (`planner.methods.reference`, thesis 2.5 and 5.5)."""
    if mission.options.method != "thesis":
        from planner.methods.reference import plan_reference  # it imports this module

        try:
            return plan_reference(mission)
        except ValueError as e:
            raise PlanningError(str(e)) from None
    # --- fields (issue 9): non-convex fields, holes and terrain go to the cellular planner
    if not mission.is_simple_convex():
        from planner.methods.cells import plan_cells

        return plan_cells(mission)
    # --- end fields
    best: CoveragePlan | None = None
    results: list[DirectionResult] = []
    if wind_plan.planning_wind(mission) is not None:  # --- wind (issue 12): refuse bad wind
        try:
            wind_plan.check_mission(mission)
        except ValueError as e:
            raise PlanningError(str(e)) from None
    for yaw in candidate_directions(mission):
        p = plan_direction(mission, yaw)
        results.append(
            DirectionResult(
                yaw_rad=p.yaw_rad,
                n_segments=len(p.segments),
                length_m=p.length_m,
                cost_m=p.cost_m,
                covered_fraction=p.covered_fraction,
                time_s=p.time_s,
            )
        )
        if best is None or p.cost_m < best.cost_m - 1e-9:
            best = p
    if best is None:
        raise PlanningError("no sweep direction to plan")
    return dataclasses.replace(best, directions=tuple(results))
