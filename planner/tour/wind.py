"""Wind-aware coverage planning: the planner's costs, maneuvers and profiles in a steady wind.

The maneuvers are minimum-time paths planned in the air-relative frame (McGee and Hedrick 2005;
Techy and Woolsey 2009; `planner.curves.trochoid`), so every turn is flown at the airframe's
air-relative radius and needs the same bank, whichever way the wind blows; their ground tracks
are trochoids. With `PlannerOptions.turns` "continuous" they are continuous-curvature paths in
the air frame instead (`planner.curves.cc_trochoid`: clothoid ramps at the sharpness of the
airframe's roll rate, `still_air.turn_sharpness`; `times_matrix`, `times_pairwise` and
`shortest_paths` pick the family).
The covering segments stay straight ground lines, flown crabbed into the wind at the ground speed
W . e + sqrt(V^2 - W_left^2) along them. The tour kernel calls this module through the
steady-wind maneuver model (`planner.tour.maneuvers.SteadyWind`) when
`PlannerOptions.wind_enu_mps` is not zero; with zero wind nothing here runs and the plan is the
still-air plan of thesis chapter 4.

Costs (GTSP and `CoveragePlan.cost_m`) are times, expressed as air-relative distance V t
(metres flown through the air), so the route solvers see numbers of the same size as in still
air and a zero wind gives the still-air lengths: a maneuver costs V times its trochoid time plus
the run-in and run-out straights at their ground speeds; lost coverage costs k V (lost length /
ground speed along its segment), the time the thesis's eq. 4.7 penalty would have cost.

Climb limits are relative to the air: over the ground the steepest slope is
tan(gamma) V / V_ground. The profile is therefore solved over the air-relative horizontal
distance sigma (d sigma = V / V_ground ds, V times the time), where the limit is the plain
tan(gamma) and `planner.curves.lift.lowest_profile` applies as it is; its knots are mapped back to
ground arc length s. The ground speed along a crabbed ground track depends only on its course,
so sigma is a function of the ground track alone.

Units: metres, seconds, radians; ENU; the wind is the air's velocity (where it blows TOWARD).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planner.curves import cc_trochoid, trochoid
from planner.curves.lift import drop_straight_knots
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import Segments, make_segments
from planner.mission import Mission
from planner.tour.costs import (
    LIFT_CANDIDATES,
    candidate_pairs,
    flag_near_obstacles,
    lifted_maneuver_cost,
)
from planner.tour.nodes import depot_ends, home_headings, segment_nodes
from planner.tour.profile import (
    connection_requirement,
    dilate,
    maneuver_groups,
    tour_lowest_profile,
)
from planner.tour.still_air import turn_sharpness

# Sample step (s, metres of ground) for timing a trajectory.
_TIME_STEP_M = 0.5


def planning_wind(mission: Mission) -> tuple[float, float] | None:
    """The planning wind (m/s, ENU) when it is not zero, else None (still-air planning)."""
    w = getattr(mission.options, "wind_enu_mps", (0.0, 0.0))
    wx, wy = float(w[0]), float(w[1])
    if wx == 0.0 and wy == 0.0:
        return None
    return wx, wy


def check_mission(mission: Mission) -> tuple[float, float, float, float]:
    """(V, R, W_x, W_y) of the mission; ValueError if the wind is at or above the airspeed or
    the air-relative turn needs more than the airframe's bank limit."""
    af = mission.airframe
    return trochoid.check_wind(
        af.cruise_airspeed_mps, af.turn_radius_m, mission.options.wind_enu_mps, af.bank_max_rad
    )


def times_matrix(mission: Mission, start_xy, start_air_yaw, end_xy, end_air_yaw) -> np.ndarray:
    """The maneuvers' minimum times (s) from every start to every end pose (air headings):
    trochoids of Dubins words, or with `PlannerOptions.turns` "continuous" of CC words
    (`planner.curves.cc_trochoid`, at `turn_sharpness`)."""
    v, r, wx, wy = check_mission(mission)
    sigma = turn_sharpness(mission)
    ends = (start_xy, start_air_yaw, end_xy, end_air_yaw)
    if sigma is None:
        return trochoid.times_matrix(*ends, v, r, (wx, wy))[0]
    return cc_trochoid.times_matrix(*ends, v, r, sigma, (wx, wy))[0]


def times_pairwise(mission: Mission, start_xy, start_air_yaw, end_xy, end_air_yaw) -> np.ndarray:
    """`times_matrix` of the pairs start[i] -> end[i], (N,)."""
    v, r, wx, wy = check_mission(mission)
    sigma = turn_sharpness(mission)
    ends = (start_xy, start_air_yaw, end_xy, end_air_yaw)
    if sigma is None:
        return trochoid.times_pairwise(*ends, v, r, (wx, wy))
    return cc_trochoid.times_pairwise(*ends, v, r, sigma, (wx, wy))


def shortest_paths(mission: Mission, start_xy, start_air_yaw, end_xy, end_air_yaw) -> list:
    """The minimum-time paths of the pairs (`trochoid.TrochoidPath` or, continuous turns,
    `cc_trochoid.CCTrochoidPath`; None where none was found)."""
    v, r, wx, wy = check_mission(mission)
    sigma = turn_sharpness(mission)
    ends = (start_xy, start_air_yaw, end_xy, end_air_yaw)
    if sigma is None:
        return trochoid.shortest_trochoids(*ends, v, r, (wx, wy))
    return cc_trochoid.shortest_paths(*ends, v, r, sigma, (wx, wy))


def cost_matrix(seg: Segments, mission: Mission, nodes) -> tuple[np.ndarray, tuple | None]:
    """Wind analogue of `planner.tour.still_air.cost_matrix_2d`: air-metres V t of the maneuvers.

    `nodes` is `planner.tour.nodes.segment_nodes(seg, run_in_m)`. With a home, node 2n is the home,
    left and reached at the best of the home air headings (returned as in cost_matrix_2d).
    """
    return cost_matrix_nodes(mission, nodes)


def cost_matrix_nodes(mission: Mission, nodes) -> tuple[np.ndarray, tuple | None]:
    """`cost_matrix` over given nodes (any directions, e.g. the cells of
    planner.methods.cells; the home, if any, after them)."""
    v, _, wx, wy = check_mission(mission)
    w = (wx, wy)
    run = nodes.run_m
    ex_air = trochoid.crab_heading(nodes.exit_yaw, v, w)
    en_air = trochoid.crab_heading(nodes.entry_yaw, v, w)
    t_out = run / trochoid.ground_speed(nodes.exit_yaw, v, w)  # run-out after each exit
    t_in = run / trochoid.ground_speed(nodes.entry_yaw, v, w)  # run-in before each entry
    t = times_matrix(mission, nodes.man_exit_xy, ex_air, nodes.man_entry_xy, en_air)
    cost = v * (t + t_out[:, None] + t_in[None, :])
    if not mission.options.has_depot:
        return cost, None
    start, arrive = depot_ends(mission)  # None: a free end, no maneuver there
    hs = home_headings()
    m = cost.shape[0]
    full = np.zeros((m + 1, m + 1))
    full[:m, :m] = cost
    out_h = np.zeros(m, dtype=np.int64)
    in_h = np.zeros(m, dtype=np.int64)
    if start is not None:
        hxy = np.repeat(np.asarray(start, dtype=float)[None, :], hs.size, axis=0)
        out_t = times_matrix(mission, hxy, hs, nodes.man_entry_xy, en_air)
        full[m, :m] = v * (out_t.min(axis=0) + t_in)
        out_h = out_t.argmin(axis=0)
    if arrive is not None:
        hxy = np.repeat(np.asarray(arrive, dtype=float)[None, :], hs.size, axis=0)
        in_t = times_matrix(mission, nodes.man_exit_xy, ex_air, hxy, hs)
        full[:m, m] = v * (in_t.min(axis=1) + t_out)
        in_h = in_t.argmin(axis=1)
    return full, (out_h, in_h)


def maneuver_primitives(
    mission: Mission, nodes, a_pose, b_pose, run_out: bool, run_in: bool, index: int
) -> tuple[str, list[Primitive], float]:
    """Wind analogue of `planner.tour.still_air.maneuver_primitives`: run-out straight, the trochoid
    (dense ground primitives), run-in straight, from exit pose a to entry pose b (ground
    courses). Returns (word, primitives, time_s). A home pose's yaw is an air heading."""
    return maneuvers_primitives(mission, nodes, [(a_pose, b_pose, run_out, run_in, index)])[0]


def maneuvers_primitives(
    mission: Mission, nodes, maneuvers: list
) -> list[tuple[str, list[Primitive], float]]:
    """`maneuver_primitives` of each (a_pose, b_pose, run_out, run_in, index) of `maneuvers`,
    their trochoids solved together (one `shortest_paths` call: a tour's maneuvers at once)."""
    v, _, wx, wy = check_mission(mission)
    w = (wx, wy)
    run = nodes.run_m
    ends = []
    for (ax, ay, ayaw), (bx, by, byaw), run_out, run_in, _ in maneuvers:
        a_air = float(trochoid.crab_heading(ayaw, v, w)) if run_out else float(ayaw)
        b_air = float(trochoid.crab_heading(byaw, v, w)) if run_in else float(byaw)
        if run_out and run > 0:
            ax, ay = ax + run * math.cos(ayaw), ay + run * math.sin(ayaw)
        if run_in and run > 0:
            bx, by = bx - run * math.cos(byaw), by - run * math.sin(byaw)
        ends.append(((ax, ay), a_air, (bx, by), b_air))
    if not ends:
        return []
    cols = list(zip(*ends, strict=True))
    paths = shortest_paths(mission, list(cols[0]), list(cols[1]), list(cols[2]), list(cols[3]))
    out = []
    for (a_pose, b_pose, run_out, run_in, index), e, path in zip(
        maneuvers, ends, paths, strict=True
    ):
        if path is None:
            raise ValueError("no maneuver path found between the poses in the wind")
        prims: list[Primitive] = []
        time_s = 0.0
        if run_out and run > 0:
            prims.append(Primitive(*a_pose, run, 0.0, "maneuver", index))
            time_s += run / float(trochoid.ground_speed(a_pose[2], v, w))
        prims.extend(path.ground_primitives("maneuver", index))
        time_s += path.time_s
        if run_in and run > 0:
            (bx, by), byaw = e[2], b_pose[2]
            prims.append(Primitive(bx, by, byaw, run, 0.0, "maneuver", index))
            time_s += run / float(trochoid.ground_speed(byaw, v, w))
        out.append((path.word, prims, time_s))
    return out


def air_distance(
    s_m: np.ndarray,
    yaw_rad: np.ndarray,
    airspeed_mps: float,
    wind_enu_mps: tuple[float, float],
    *,
    conservative: bool = False,
) -> np.ndarray:
    """sigma (m): air-relative horizontal distance V t at ground arc lengths s_m, given the
    ground course there (trapezoid rule on V / V_ground). sigma[0] = 0.

    `conservative`: each interval counts as flown at the highest ground speed it can reach
    (the larger end's, plus the bound B dchi^2 / 8 on how much higher V_ground(chi) can rise
    between its ends, B >= |d^2 V_ground / d chi^2| = W + W^2 V^2 / (V^2 - W^2)^(3/2)). A
    profile whose slope over this sigma is at most tan(gamma) is then at most gamma
    relative to the air at every point of every interval, not only on average (profiles)."""
    vg = trochoid.ground_speed(yaw_rad, airspeed_mps, wind_enu_mps)
    ds = np.diff(s_m)
    if conservative:
        w = math.hypot(*wind_enu_mps)
        v2 = airspeed_mps * airspeed_mps
        bound = w + w * w * v2 / (v2 - w * w) ** 1.5
        dchi = np.diff(np.asarray(yaw_rad, dtype=float))
        dchi = (dchi + math.pi) % (2.0 * math.pi) - math.pi
        vmax = np.maximum(vg[:-1], vg[1:]) + bound * dchi * dchi / 8.0
        return np.concatenate([[0.0], np.cumsum(ds * airspeed_mps / vmax)])
    inv = airspeed_mps / vg
    return np.concatenate([[0.0], np.cumsum(ds * 0.5 * (inv[:-1] + inv[1:]))])


def lifted_costs(
    mission: Mission, seg: Segments, cost: np.ndarray, obst: ObstacleField, nodes
) -> np.ndarray:
    """Wind analogue of `planner.tour.costs.lifted_costs` (thesis 4.3, 4.4, eq. 4.7), air-metres.

    A maneuver of time T stays within ground distance (V + |W|) T of its ends, so only those
    with d(p, O') + d(q, O') <= (V + |W|) T can come near an obstacle. The pessimistic estimate
    is the still-air one in air-metres (a climb of dz costs dz / tan(gamma) of air distance on
    the segment, whatever the ground speed); the `LIFT_CANDIDATES` cheapest successors of every
    exit are lifted exactly over sigma.
    """
    return lifted_costs_nodes(mission, nodes, np.repeat(seg.lengths_m, 2), cost, obst)


def lifted_costs_nodes(
    mission: Mission, nodes, seg_len: np.ndarray, cost: np.ndarray, obst: ObstacleField
) -> np.ndarray:
    """`lifted_costs` over given nodes (2 per segment: 2i, 2i + 1; `seg_len` per node), so
    nodes of segments in several directions (planner.methods.cells) are lifted the same way."""
    v, _, wx, wy = check_mission(mission)
    m = len(seg_len)
    c2 = cost[:m, :m]
    reach = c2 * (v + math.hypot(wx, wy)) / v  # ground reach of a maneuver of time c2 / V
    flagged, est = flag_near_obstacles(mission, nodes, obst, c2, reach)
    out = cost.copy()
    out[:m, :m] = np.where(flagged, est, c2)
    pairs = candidate_pairs(c2, flagged, LIFT_CANDIDATES)
    if pairs:
        aa = np.array([p[0] for p in pairs])
        bb = np.array([p[1] for p in pairs])
        w = (wx, wy)
        paths = shortest_paths(
            mission,
            nodes.man_exit_xy[aa],
            trochoid.crab_heading(nodes.exit_yaw[aa], v, w),
            nodes.man_entry_xy[bb],
            trochoid.crab_heading(nodes.entry_yaw[bb], v, w),
        )
        for (a, b), path in zip(pairs, paths, strict=True):
            if path is not None:
                out[a, b] = _exact_lift_cost(mission, obst, nodes, seg_len, a, b, path)
    return out


def _maneuver_samples(path, nodes, a: int, b: int, v: float, w, step_m):
    """(s, x, y, course, time_s) of run-out, trochoid and run-in, at most about step_m apart."""
    run = nodes.run_m
    xs, ys, cs, ss = [], [], [], []
    s0 = 0.0
    if run > 0:
        k = max(1, math.ceil(run / step_m))
        u = np.linspace(0.0, run, k, endpoint=False)
        yaw = float(nodes.exit_yaw[a])
        xs.append(nodes.exit_xy[a, 0] + u * math.cos(yaw))
        ys.append(nodes.exit_xy[a, 1] + u * math.sin(yaw))
        cs.append(np.full(k, yaw))
        ss.append(u)
        s0 = run
    g = path.sample(step_m / (v + math.hypot(*w)))
    sg = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(g.x_m), np.diff(g.y_m)))])
    xs.append(g.x_m)
    ys.append(g.y_m)
    cs.append(g.course_rad)
    ss.append(s0 + sg)
    t = path.time_s
    if run > 0:
        k = max(1, math.ceil(run / step_m))
        u = np.linspace(0.0, run, k + 1)[1:]
        yaw = float(nodes.entry_yaw[b])
        xs.append(g.x_m[-1] + u * math.cos(yaw))
        ys.append(g.y_m[-1] + u * math.sin(yaw))
        cs.append(np.full(k, yaw))
        ss.append(s0 + sg[-1] + u)
        t += run / float(trochoid.ground_speed(float(nodes.exit_yaw[a]), v, w))
        t += run / float(trochoid.ground_speed(yaw, v, w))
    s = np.concatenate(ss)
    keep = np.concatenate([[True], np.diff(s) > 1e-9])
    return (
        s[keep],
        np.concatenate(xs)[keep],
        np.concatenate(ys)[keep],
        np.concatenate(cs)[keep],
        t,
    )


def _exact_lift_cost(mission, obst, nodes, seg_len, a: int, b: int, path) -> float:
    o = mission.options
    v, _, wx, wy = check_mission(mission)
    w = (wx, wy)
    s, xs, ys, yaw, time_s = _maneuver_samples(path, nodes, a, b, v, w, min(o.sample_step_m, 1.0))
    z_req = dilate(obst.required_alt_m(xs, ys), wrap=False)
    if float(np.max(z_req)) <= mission.coverage_alt_m:
        return v * time_s
    sigma = air_distance(s, yaw, v, w, conservative=True)
    vg_a = float(trochoid.ground_speed(nodes.exit_yaw[a], v, w))
    vg_b = float(trochoid.ground_speed(nodes.entry_yaw[b], v, w))
    return lifted_maneuver_cost(
        mission, float(seg_len[a]) * v / vg_a, sigma, z_req, float(seg_len[b]) * v / vg_b
    )


def tour_profile(
    flat: Trajectory, obst: ObstacleField, mission: Mission, step_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Wind analogue of `planner.tour.profile.tour_profile`: the lowest profile over sigma,
    knots in s."""
    smp = flat.sample(step_m)
    keep = np.concatenate([[True], np.diff(smp.s_m) > 1e-9])
    z_req = np.maximum(obst.required_alt_m(smp.x_m[keep], smp.y_m[keep]), mission.coverage_alt_m)
    z_req = connection_requirement(flat, smp.primitive[keep], z_req)
    return air_profile(flat, smp.s_m[keep], smp.yaw_rad[keep], z_req, mission)


def air_profile(
    flat: Trajectory, s_m: np.ndarray, yaw_rad: np.ndarray, z_req: np.ndarray, mission: Mission
) -> tuple[np.ndarray, np.ndarray]:
    """The lowest profile over the requirement `z_req` at the tour's samples (s_m strictly
    increasing, their ground courses `yaw_rad`) with the climb limits relative to the air:
    solved over the conservative sigma, rounded over the true one; knots in s."""
    v, _, wx, wy = check_mission(mission)
    sigma = air_distance(s_m, yaw_rad, v, (wx, wy), conservative=True)
    # Slopes over the conservative sigma (the climb limit holds at every point); the pull-up
    # arcs over the true air distance, which is what the aircraft's flight-path angle turns on.
    sigma_true = air_distance(s_m, yaw_rad, v, (wx, wy))
    z = tour_lowest_profile(sigma, z_req, flat.closed, mission.airframe, round_x=sigma_true)
    return drop_straight_knots(s_m, z)


def coverage_slopes_along(mission: Mission, course_rad) -> tuple[np.ndarray, np.ndarray] | None:
    """(climb, dive) ground slopes beyond which a pass flown on the ground course `course_rad`
    (array) in the planning wind is lost to the camera's tilt limit; None without a limit.

    The pitch follows the AIR-relative flight-path angle: on a ground slope tan(g) flown at
    ground speed Vg and horizontal airspeed Va_h, tan(gamma_air) = (Vg / Va_h) tan(g). At the
    limit gamma_air is the still-air limit angle (`Mission.coverage_slopes`: tilt - cruise
    pitch up, tilt + cruise pitch down), so Va_h = V cos(gamma_air), Vg is the ground speed at
    that horizontal airspeed, and the ground slope is tan(gamma_air) Va_h / Vg: shallower than
    still air's when flown downwind, steeper upwind."""
    slopes = mission.coverage_slopes()
    if slopes is None:
        return None
    v, _, wx, wy = check_mission(mission)
    out = []
    for tan_g in slopes:
        va_h = v * math.cos(math.atan(tan_g))
        if va_h <= math.hypot(wx, wy):  # too steep to hold any course: beyond any real slope
            out.append(np.full(np.shape(course_rad), math.inf))
            continue
        vg = trochoid.ground_speed(np.asarray(course_rad, dtype=float), va_h, (wx, wy))
        out.append(tan_g * va_h / vg)
    return out[0], out[1]


def time_along(
    traj: Trajectory, airspeed_mps: float, wind_enu_mps: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """(s_m, t_s): the flight time from the start to ground arc length s (samples at most
    _TIME_STEP_M apart, altitude knots included): dt = sqrt(d sigma^2 + dz^2) / V. With zero
    wind t(end) = length_3d_m / V."""
    knots = np.clip(traj.alt_s_m, 0.0, traj.length_m)
    if math.hypot(*wind_enu_mps) == 0.0:
        # still air: sigma = s and z is linear between knots, so the primitives' starts and the
        # altitude knots give t(s) exactly there (and linearly between them)
        s = np.unique(np.concatenate([traj.s_start_m, knots]))
        z = np.interp(s, traj.alt_s_m, traj.alt_z_m)
        dt = np.hypot(np.diff(s), np.diff(z)) / airspeed_mps
        return s, np.concatenate([[0.0], np.cumsum(dt)])
    base = traj.sample(_TIME_STEP_M).s_m
    s = np.unique(np.concatenate([base, knots]))
    smp = traj.sample_at(s)
    sigma = air_distance(s, smp.yaw_rad, airspeed_mps, wind_enu_mps)
    dt = np.hypot(np.diff(sigma), np.diff(smp.z_m)) / airspeed_mps
    return s, np.concatenate([[0.0], np.cumsum(dt)])


def maneuver_times(
    traj: Trajectory, mans: list, airspeed_mps: float, wind_enu_mps: tuple[float, float]
) -> tuple[list, float]:
    """The maneuvers with `time_s` set from the trajectory, and the whole tour's time (s)."""
    s, t = time_along(traj, airspeed_mps, wind_enu_mps)
    starts = traj.s_start_m
    out = []
    for mn, g in zip(mans, maneuver_groups(traj), strict=False):
        if g:
            a, b = starts[g[0]], starts[g[-1] + 1]
            mn = dataclasses.replace(mn, time_s=float(np.interp(b, s, t) - np.interp(a, s, t)))
        out.append(mn)
    out.extend(mans[len(out) :])
    return out, float(t[-1])


def plan_cost(traj_time_s: float, segs: list, seg_yaw_rad: float, mission: Mission) -> float:
    """CoveragePlan.cost_m in wind: V (time + k sum lost_i / V_ground,i), air-metres."""
    courses = [seg_yaw_rad + (math.pi if sg.reversed else 0.0) for sg in segs]
    return plan_cost_courses(traj_time_s, segs, courses, mission)


def plan_cost_courses(traj_time_s: float, segs: list, course_rad: list, mission: Mission) -> float:
    """`plan_cost` of segments flown on the ground courses `course_rad` (one each; segments
    in several directions, planner.methods.cells)."""
    v, _, wx, wy = check_mission(mission)
    pen = 0.0
    for sg, yaw in zip(segs, course_rad, strict=True):
        vg = float(trochoid.ground_speed(yaw, v, (wx, wy)))
        pen += (sg.length_m - sg.covered_length_m) / vg
    return v * (traj_time_s + mission.options.penalty_k * pen)


def back_and_forth_costs(mission: Mission, yaws_rad) -> np.ndarray:
    """Wind analogue of `planner.tour.still_air.back_and_forth_length_2d` for many directions at
    once (one vectorised trochoid solve over all their turns): air-metres V t, shape
    (len(yaws),)."""
    v, _, wx, wy = check_mission(mission)
    w = (wx, wy)
    sx, sy, ex, ey, owner = [], [], [], [], []
    n_dir = len(yaws_rad)
    leg_t = np.zeros((n_dir, 2))
    for d, yaw in enumerate(yaws_rad):
        seg = make_segments(mission.field_array(), float(yaw), mission.swath_m)
        nodes = segment_nodes(seg)
        n = seg.n
        for first in (0, 1):
            vv = 2 * np.arange(n) + (first + np.arange(n)) % 2
            ww = np.roll(vv, -1)
            sx.append(nodes.exit_xy[vv])
            sy.append(nodes.exit_yaw[vv])
            ex.append(nodes.entry_xy[ww])
            ey.append(nodes.entry_yaw[ww])
            owner.append(np.full(n, 2 * d + first))
            leg_t[d, first] = float(
                np.sum(seg.lengths_m / trochoid.ground_speed(nodes.entry_yaw[vv], v, w))
            )
    turns = times_pairwise(
        mission,
        np.concatenate(sx),
        trochoid.crab_heading(np.concatenate(sy), v, w),
        np.concatenate(ex),
        trochoid.crab_heading(np.concatenate(ey), v, w),
    )
    per = np.bincount(np.concatenate(owner), weights=turns, minlength=2 * n_dir).reshape(n_dir, 2)
    return v * np.min(per + leg_t, axis=1)


def back_and_forth_cost(mission: Mission, yaw_rad: float) -> float:
    """Wind analogue of `planner.tour.still_air.back_and_forth_length_2d`: air-metres V t."""
    return float(back_and_forth_costs(mission, [yaw_rad])[0])
