"""A coverage tour from its route: segments and maneuvers in flying order (thesis 4.2-4.6).

`walk_tour` walks a tour's node order (thesis 4.5: node 2i flies segment i from p1 to p2,
2i + 1 back, node 2n is the home) into covering primitives, `PlannedSegment`s and
`PlannedManeuver`s; every method's plan builder uses it with its own connections.
`plan_segments` is the thesis's kernel over given covering segments: the cost matrix of the
mission's maneuver model (`planner.tour.maneuvers`), the lifted costs over obstacles (thesis
4.3, 4.4), the GTSP (thesis 4.5), and `build_plan`: the trajectory, its altitude profile and
the plan's cost (thesis eq. 4.7).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from planner.curves import dubins
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import Segments
from planner.mission import Mission
from planner.result import CoveragePlan, PlannedManeuver, PlannedSegment, SolverInfo
from planner.routing.gtsp import GtspProblem
from planner.tour.costs import obstacle_field
from planner.tour.maneuvers import ManeuverModel, maneuver_model
from planner.tour.nodes import depot_ends, end_pose, home_pose, segment_nodes
from planner.tour.profile import apply_profile
from planner.tour.solve import solve_tour
from planner.tour.wind import maneuver_times

Pose = tuple[float, float, float]


def walk_tour(
    tour: tuple[int, ...],
    home_node: int | None,
    cover_poses: Callable[[int], tuple[Pose, Pose]],
    connect: Callable[[int, int, int], tuple[str, list[Primitive]]],
    cost: np.ndarray,
    z_m: float,
) -> tuple[list[Primitive], list[PlannedSegment], list[PlannedManeuver]]:
    """The tour's primitives, covering segments and maneuvers, flat at altitude `z_m`.

    For every node v of `tour` (then the next node, cyclically): the covering primitive of
    segment v // 2 from `cover_poses(v)` = (entry pose, exit pose) unless v is `home_node`,
    then the maneuver `connect(v, next, from_segment)` = (word, primitives) priced
    `cost[v, next]` (from_segment / to_segment -1 at the home); a maneuver without primitives
    to or from the home is a free end of an open tour and is left out."""
    prims: list[Primitive] = []
    segs: list[PlannedSegment] = []
    mans: list[PlannedManeuver] = []
    k = len(tour)
    for j, v in enumerate(tour):
        nxt = tour[(j + 1) % k]
        if v != home_node:
            i = v // 2
            (x0, y0, yaw0), (x1, y1, _) = cover_poses(v)
            length = math.hypot(x1 - x0, y1 - y0)
            prims.append(Primitive(x0, y0, yaw0, length, 0.0, "cover", i))
            segs.append(
                PlannedSegment(
                    index=i,
                    reversed=bool(v % 2),
                    start_xyz=(x0, y0, z_m),
                    end_xyz=(x1, y1, z_m),
                    length_m=length,
                    covered_length_m=length,
                )
            )
        from_i = -1 if v == home_node else v // 2
        word, mp = connect(v, nxt, from_i)
        if not mp and home_node in (v, nxt):
            continue  # a free end of an open tour: no maneuver there
        prims.extend(mp)
        man_len = float(sum(q.length_m for q in mp))
        mans.append(
            PlannedManeuver(
                from_segment=from_i,
                to_segment=-1 if nxt == home_node else nxt // 2,
                word=word,
                length_m=man_len,
                length_3d_m=man_len,
                lifted=False,
                max_alt_m=z_m,
                cost_m=float(cost[v, nxt]),
            )
        )
    return prims, segs, mans


def plan_segments(mission: Mission, seg: Segments, refine=None) -> CoveragePlan:
    """Plan the tour over given covering segments (GTSP, lifted maneuvers, profile).

    refine(mission, seg, cost2d, obst) -> (cost, words): headland (planner.methods.headland)
    replaces the obstacle costs (`planner.tour.costs.lifted_costs`) by its own, which add Dubins
    words that stay in the field's airspace; words (2n, 2n) index into dubins.WORDS, -1 for the
    shortest path. Still air only (headland plans its inside turns in a still-air mission).
    """
    n = seg.n
    obst = obstacle_field(mission)
    model = maneuver_model(mission)
    words = None
    nodes = segment_nodes(seg, mission.options.run_in_m)
    cost, home_h = model.cost_matrix(seg, nodes)
    if obst is not None:
        cost, words = model.obstacle_costs(seg, cost, obst, nodes, refine)
    clusters = [(2 * i, 2 * i + 1) for i in range(n)]
    if mission.options.has_depot:
        clusters.append((2 * n,))
    problem = GtspProblem(cost=cost, clusters=tuple(clusters))
    tour, info = solve_tour(problem, n, mission)
    return build_plan(mission, seg, tour, cost, home_h, info, obst, words)


def build_plan(
    mission: Mission,
    seg: Segments,
    tour: tuple[int, ...],
    cost: np.ndarray,
    home_h,
    info: SolverInfo,
    obst: ObstacleField | None = None,
    words: np.ndarray | None = None,
) -> CoveragePlan:
    """The plan of a solved tour: the trajectory of its segments and the maneuvers of the
    mission's maneuver model, the altitude profile over `obst`, times and cost. `home_h`: the
    home headings of the cost matrix; `words`: the Dubins words chosen (headland) or None."""
    model = maneuver_model(mission)
    nodes = segment_nodes(seg, mission.options.run_in_m)
    z = mission.coverage_alt_m
    home_node = 2 * seg.n if mission.options.has_depot else None
    start, arrive = depot_ends(mission)

    def pose_exit(v: int, nxt: int) -> Pose:
        if v == home_node:
            return home_pose(mission, int(home_h[0][nxt]))
        return float(nodes.exit_xy[v, 0]), float(nodes.exit_xy[v, 1]), float(nodes.exit_yaw[v])

    def pose_entry(v: int, prev: int) -> Pose:
        if v == home_node:
            return end_pose(mission, int(home_h[1][prev]))
        return float(nodes.entry_xy[v, 0]), float(nodes.entry_xy[v, 1]), float(nodes.entry_yaw[v])

    def connect(v: int, nxt: int, from_i: int) -> tuple[str, list[Primitive]]:
        if (v == home_node and start is None) or (nxt == home_node and arrive is None):
            return "", []  # a free end
        wi = -1
        if words is not None and v != home_node and nxt != home_node:
            wi = int(words[v, nxt])  # headland: the word chosen by the cost
        w = dubins.WORDS[wi] if wi >= 0 else None
        a, b = pose_exit(v, nxt), pose_entry(nxt, v)
        return model.primitives(nodes, a, b, v != home_node, nxt != home_node, from_i, w)

    prims, segs, mans = walk_tour(
        tour, home_node, lambda v: (pose_entry(v, -1), pose_exit(v, -1)), connect, cost, z
    )
    if home_node is not None and tour[0] != home_node:
        raise AssertionError("open tour must start at home")
    closed = home_node is None
    total = float(sum(p.length_m for p in prims))
    flat = Trajectory(tuple(prims), np.array([0.0, total]), np.array([z, z]), closed=closed)
    if obst is None:
        traj = flat
    else:
        s_k, z_k = model.tour_profile(flat, obst)
        traj = Trajectory(tuple(prims), s_k, z_k, closed=closed)
        segs, mans = apply_profile(
            traj, segs, mans, z, mission.options.coverage_band_m, mission.coverage_slopes()
        )
    return _finish(mission, model, seg, traj, segs, mans, info)


def _finish(
    mission: Mission,
    model: ManeuverModel,
    seg: Segments,
    traj: Trajectory,
    segs: list[PlannedSegment],
    mans: list[PlannedManeuver],
    info: SolverInfo,
) -> CoveragePlan:
    """The plan of a profiled tour: flight times and the model's cost."""
    length_3d = traj.length_3d_m
    lost = sum(sg.length_m - sg.covered_length_m for sg in segs)
    # flight times; with wind the cost is a time (air-metres V t)
    v_air = mission.airframe.cruise_airspeed_mps
    mans, time_s = maneuver_times(traj, mans, v_air, model.wind_enu_mps)
    plan_cost = model.plan_cost(length_3d, lost, time_s, segs, seg.yaw_rad)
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
        wind_enu_mps=model.wind_enu_mps,
    )
