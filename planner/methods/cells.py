"""Coverage of non-convex fields with holes: one GTSP over all boustrophedon cells.

The field minus its blocking holes is decomposed into boustrophedon cells
(`planner.geometry.decompose`,
Choset 2000; Xu, Viriyasuthee and Rekleitis 2014), each monotone in the decomposition's slice
direction. Each cell gets parallel covering segments (`make_segments_monotone`) in a direction
of its own: the slice direction (always valid) or one of the cell's edge directions in which
the cell is monotone too. All segments of all cells are the clusters of one generalized TSP
(thesis 3.7-3.16, 4.5; two nodes per segment, the two ways of flying it), whose arc costs are
the maneuvers of the convex planner (thesis 4.2-4.4, `planner.tour`): run-out, shortest Dubins
path (or continuous-curvature path, `PlannerOptions.turns`, `planner.curves.ccturns`), run-in,
lifted over obstacles and barns with the coverage lost priced by eq. 4.7
(`planner.tour.costs.lifted_costs_nodes`); in a planning wind the convex planner's steady-wind
model instead (air-relative minimum-time maneuvers with trochoidal ground tracks, costs as air
distance V t, the climb limits and the camera's tilt relative to the air;
`planner.methods.cells_maneuvers`, `planner.tour.wind`). Keep-out zones are infinitely tall
obstacles (in still air only: a planning wind with keep-outs is a PlanningError): a
maneuver that enters one (grown by the horizontal clearance) is replaced by the shortest of the
other Dubins words that does not (Dubins 1957: the optimum is one of six words, so these are
the candidates), and is priced `INFEASIBLE_M` when none does (`planner.methods.keepout`).

Direction choice, inside the optimisation by iteration: each cell starts with the direction of
least proxy cost (its back-and-forth length plus penalties for turns that enter keep-out zones
or must climb over barns), then, cell by cell, the next-best directions are tried in the whole
GTSP and kept when the tour gets cheaper (at most `_MAX_REFINE` extra solves). With `auto`, the
decomposition itself is tried along the field's edge directions and the best `_KEEP_DECOMP`
by proxy are planned in full.

Holes: a barn whose top plus vertical clearance reaches the coverage altitude blocks (cells go
around it and the maneuvers over it are lifted); a lower barn is flown over (no cells around
it). Keep-out zones always block; the planned path stays out of them grown by the horizontal
clearance, and a tour that cannot is a `PlanningError`.

Terrain (`Mission.terrain`): the altitude required along the tour is the terrain plus the
coverage altitude, or an obstacle's top (its height above the highest ground under it, plus
the vertical clearance) near it; `lowest_profile` gives the tour's profile within the climb and
dive limits, and the covering length flown above the required coverage altitude is lost. The
GTSP's arc costs see obstacles at their heights above local ground, and the terrain's climbs
and the coverage its slopes take (`planner.tour.terrain_costs`, in the GTSP and the direction
proxy); the final profile is exact over the sampled terrain (`planner.methods.terrain_profile`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import MultiPolygon, Polygon

from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.decompose import Cell, decompose, is_monotone
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import make_segments_monotone, principal_directions_rad
from planner.methods.cells_maneuvers import (
    CellCosts,
    cell_proxies,
    cells_costs,
    check_wind,
    connections,
)
from planner.methods.keepout import INFEASIBLE_M, check_keepout, tour_cost_infeasible
from planner.methods.terrain_profile import apply_terrain_profile, terrain_tour_profile
from planner.mission import Mission, Obstacle
from planner.result import CoveragePlan, DirectionResult, PlanningError
from planner.routing.gtsp import GtspProblem
from planner.tour import wind
from planner.tour.build import walk_tour
from planner.tour.nodes import (
    Nodes,
    depot_ends,
    end_pose,
    home_pose,
    node_pose,
    nodes_of_segment_sets,
)
from planner.tour.solve import solve_tour

__all__ = [
    "CellsResult",
    "blocking_holes",
    "cell_directions",
    "cell_problem",
    "fixed_order_plan",
    "hull_mission",
    "plan_cells",
    "plan_cells_detailed",
    "region_of",
    "wasted_length_m",
]

# Extra GTSP solves spent trying other directions for the cells.
_MAX_REFINE = 3
# Decompositions planned in full with direction "auto".
_KEEP_DECOMP = 2


@dataclass(frozen=True)
class CellsResult:
    """What plan_cells did: the cells, each cell's direction, and the baselines' costs."""

    plan: CoveragePlan
    cells: tuple[Cell, ...]
    cell_yaw_rad: tuple[float, ...]
    segment_cell: tuple[int, ...]  # cell of each covering segment (by PlannedSegment.index)
    decomposition_yaw_rad: float
    solves: int


@dataclass(frozen=True)
class _Problem:
    """Geometry shared by every GTSP of one mission."""

    mission: Mission
    keepout: ObstacleField | None  # keep-out zones, height 1, clearance c_h (required_alt > 0)
    keepout_names: tuple[str, ...]
    obst_rel: ObstacleField | None  # obstacles and blocking barns, heights above local ground
    obst_abs: ObstacleField | None  # the same with absolute tops (terrain) for the profile
    cache: dict = dataclasses.field(default_factory=dict, compare=False)  # keep-out checks
    terrain_costs: bool = True  # the terrain in the costs (False: only in the final profile)


def blocking_holes(mission: Mission) -> tuple[int, ...]:
    """Indices of the holes that cells go around: keep-outs, and barns reaching coverage alt."""
    o = mission.options
    return tuple(
        i
        for i, h in enumerate(mission.holes)
        if h.keep_out or h.height_m + o.plan_clearance_v_m > mission.coverage_alt_m
    )


def region_of(mission: Mission, yaw_rad: float = 0.0) -> Polygon | MultiPolygon:
    """The part of the field to put covering segments in, for slices along `yaw_rad`.

    The field minus the blocking holes. A barn is cut out as it is. A keep-out zone, grown by
    the horizontal clearance, is cut out as its bounding rectangle in the slice frame: then
    the cells beside it have straight sides along and across the slices, their segments run
    parallel to those sides and end on the cells beyond, where the turns are flown, instead of
    pointing at the zone (a fixed-wing cannot turn back within less than its turn radius, so a
    pass that ends at a keep-out zone has no legal maneuver). What lies between the zone and
    its rectangle is left to the neighbouring passes' camera footprints; to reach further into
    it, the rectangle is drawn in by w/2 - 1 m (`_shrink_m`), so the passes beside it run 1 m
    outside the bounding box (the keep-out checks still see the zone itself)."""
    field = Polygon(mission.field_array())
    if not field.is_valid or field.area <= 0:
        raise PlanningError("the field is not a valid simple polygon with area")
    c_h = mission.options.clearance_h_m
    cut = []
    for i in blocking_holes(mission):
        h = mission.holes[i]
        p = Polygon(np.asarray(h.polygon_xy, dtype=float))
        if h.keep_out:
            if c_h > 0:
                p = p.buffer(c_h, join_style="mitre")
            rot = affinity.rotate(p, -yaw_rad, origin=(0.0, 0.0), use_radians=True)
            x0, y0, x1, y1 = rot.bounds
            d = min(_shrink_m(mission), 0.45 * (x1 - x0), 0.45 * (y1 - y0))
            rect = shapely.box(x0 + d, y0 + d, x1 - d, y1 - d)
            p = affinity.rotate(rect, yaw_rad, origin=(0.0, 0.0), use_radians=True)
        cut.append(p)
    region = field.difference(shapely.union_all(cut)) if cut else field
    region = shapely.make_valid(region)
    polys = [g for g in getattr(region, "geoms", [region]) if isinstance(g, Polygon)]
    polys = [g for g in polys if g.area > 1e-6 * field.area]
    if not polys:
        raise PlanningError("nothing of the field is left to cover once the holes are cut out")
    return polys[0] if len(polys) == 1 else MultiPolygon(polys)


def _shrink_m(mission: Mission) -> float:
    """How far a keep-out's rectangle is drawn in from its bounding box: the passes beside it
    (w/2 from the cell's side) then run 1 m outside the bounding box, and their footprints
    reach into the corners between the zone and its rectangle."""
    return max(0.0, mission.swath_m / 2.0 - 1.0)


def cell_problem(mission: Mission, terrain_costs: bool = True) -> _Problem:
    """The geometry shared by every GTSP of the mission (keep-outs, obstacles, terrain)."""
    o = mission.options
    t = mission.terrain
    ko = [h for h in mission.holes if h.keep_out]
    keepout = None
    if ko:
        keepout = ObstacleField(
            tuple(Obstacle(h.polygon_xy, 1.0, h.name) for h in ko), o.clearance_h_m, 0.0
        )
    barns = tuple(
        Obstacle(h.polygon_xy, h.height_m, h.name or f"hole {i}")
        for i, h in enumerate(mission.holes)
        if not h.keep_out and h.height_m > 0
    )
    tall = tuple(
        ob
        for ob in (*mission.obstacles, *barns)
        if ob.height_m + o.plan_clearance_v_m > mission.coverage_alt_m
    )
    rel = ObstacleField(tall, o.clearance_h_m, o.plan_clearance_v_m) if tall else None
    every = (*mission.obstacles, *barns)
    if t is None:
        absf = rel
    else:
        lifted = tuple(
            dataclasses.replace(ob, height_m=ob.height_m + t.max_under_m(ob.polygon_xy))
            for ob in every
        )
        lifted = tuple(ob for ob in lifted if ob.height_m > 0)
        absf = ObstacleField(lifted, o.clearance_h_m, o.plan_clearance_v_m) if lifted else None
    names = tuple(h.name or "keep-out" for h in ko)
    return _Problem(mission, keepout, names, rel, absf, terrain_costs=terrain_costs)


# ------------------------------------------------------------------------------- directions


def cell_directions(cell: Cell) -> list[float]:
    """The slice direction first, then the cell's edge directions it is monotone in."""
    out = [cell.yaw_rad]
    for a in principal_directions_rad([cell.polygon_xy]):
        if all(min(abs(a - b), math.pi - abs(a - b)) > 1e-6 for b in out) and is_monotone(
            cell.polygon_xy, float(a)
        ):
            out.append(float(a))
    return out


# ------------------------------------------------------------------------------- solving


@dataclass(frozen=True)
class _Solved:
    plan: CoveragePlan
    yaws: tuple[float, ...]
    seg_cell: tuple[int, ...]


def _solve_with(pb: _Problem, cells: tuple[Cell, ...], yaws: list[float], decomp_yaw: float):
    m = pb.mission
    segs = [
        make_segments_monotone(np.asarray(c.polygon_xy), y, m.swath_m)
        for c, y in zip(cells, yaws, strict=True)
    ]
    seg_cell = tuple(i for i, s in enumerate(segs) for _ in range(s.n))
    nodes, seg_len = nodes_of_segment_sets(segs, m.options.run_in_m)
    n = len(seg_len) // 2
    costs = cells_costs(pb, nodes, seg_len)
    clusters = [(2 * i, 2 * i + 1) for i in range(n)]
    if m.options.has_depot:
        clusters.append((2 * n,))
    cost = costs.cost if costs.node_m is None else costs.cost + costs.node_m[None, :]
    problem = GtspProblem(cost=cost, clusters=tuple(clusters))
    tour, info = solve_tour(problem, n, m)
    plan = _build(pb, segs, nodes, tour, costs, info, decomp_yaw)
    return _Solved(plan, tuple(yaws), seg_cell), problem, tour


def _initial(pb: _Problem, region, decomp_yaw: float):
    """The cells, each cell's directions ranked by proxy, and the GTSP with the best of each."""
    cells = decompose(region, decomp_yaw)
    options = []
    for c in cells:
        dirs = cell_directions(c)
        proxy = cell_proxies(pb, c, dirs)
        order = np.argsort(proxy, kind="stable")
        options.append([(dirs[i], proxy[i]) for i in order])
    yaws = [opt[0][0] for opt in options]
    sol, _, _ = _solve_with(pb, cells, yaws, decomp_yaw)
    return cells, options, sol


def _refine(pb: _Problem, cells, options, best: _Solved, decomp_yaw: float, budget: int):
    """Coordinate descent over the cells' next-best directions, most promising first."""
    trials = sorted(
        (
            (opt[j][1] - opt[0][1], ci, opt[j][0])
            for ci, opt in enumerate(options)
            for j in range(1, len(opt))
        ),
        key=lambda t: t[0],
    )
    solves = 0
    for _, ci, y in trials[:budget]:
        cand = list(best.yaws)
        cand[ci] = y
        sol, _, _ = _solve_with(pb, cells, cand, decomp_yaw)
        solves += 1
        if sol.plan.cost_m < best.plan.cost_m - 1e-6:
            best = sol
    return best, solves


def _decomposition_yaws(mission: Mission) -> list[float]:
    """A fixed direction, or the edge directions of the field, of its blocking holes and of the
    keep-out zones' minimum rotated rectangles."""
    d = mission.options.direction
    if d not in ("auto", "edges"):
        return [float(np.mod(float(d), math.pi))]
    rings = [mission.field_array()]
    for i in blocking_holes(mission):
        h = np.asarray(mission.holes[i].polygon_xy, dtype=float)
        rings.append(h)
        if mission.holes[i].keep_out:
            mrr = Polygon(h).minimum_rotated_rectangle
            rings.append(np.asarray(mrr.exterior.coords)[:-1])
    return principal_directions_rad(rings)  # a many-sided field: its main directions only


def plan_cells_detailed(
    mission: Mission, refine_budget: int = _MAX_REFINE, terrain_costs: bool = True
) -> CellsResult:
    """Plan a non-convex field with holes; the plan plus the cells and their directions.

    `refine_budget`: how many extra GTSP solves may try other directions for the cells (0: each
    cell keeps the direction of least proxy cost). `terrain_costs` False leaves the terrain out
    of the costs (only the final profile sees it; for comparison). In a planning wind the
    maneuvers are trochoids (`planner.methods.cells_maneuvers`); keep-out zones in a wind are a
    PlanningError (`check_wind`)."""
    pb = cell_problem(mission, terrain_costs)
    check_wind(mission, pb.keepout_names)
    yaws = _decomposition_yaws(mission)
    if len(yaws) > _KEEP_DECOMP and mission.options.direction == "auto":
        proxy = []
        for y in yaws:
            cells = decompose(region_of(mission, y), y)
            proxy.append(sum(min(cell_proxies(pb, c, cell_directions(c))) for c in cells))
        yaws = [yaws[i] for i in np.argsort(proxy, kind="stable")[:_KEEP_DECOMP]]
    best = None
    results = []
    total_solves = 0
    for y in yaws:
        cells, options, sol = _initial(pb, region_of(mission, y), y)
        total_solves += 1
        p = sol.plan
        results.append(
            DirectionResult(y, len(p.segments), p.length_m, p.cost_m, p.covered_fraction)
        )
        if best is None or p.cost_m < best[0].plan.cost_m - 1e-9:
            best = (sol, cells, y, options)
    assert best is not None
    sol, cells, y, options = best
    sol, solves = _refine(pb, cells, options, sol, y, refine_budget)
    total_solves += solves
    if sol.plan.cost_m >= INFEASIBLE_M:
        raise PlanningError(
            "no tour stays out of the keep-out zones "
            f"({', '.join(pb.keepout_names)}): widen the field around them or reduce turn_radius_m"
        )
    check_keepout(pb, sol.plan.trajectory)
    plan = dataclasses.replace(sol.plan, directions=tuple(results))
    return CellsResult(plan, cells, sol.yaws, sol.seg_cell, y, total_solves)


def plan_cells(mission: Mission) -> CoveragePlan:
    """The coverage plan of a field that is non-convex, has holes, or lies on terrain."""
    return plan_cells_detailed(mission).plan


# ------------------------------------------------------------------------------- the plan


def _build(pb, segs, nodes: Nodes, tour, costs: CellCosts, info, decomp_yaw) -> CoveragePlan:
    m = pb.mission
    n = len(nodes.exit_yaw) // 2
    home_node = 2 * n if m.options.has_depot else None
    start, arrive = depot_ends(m)
    z0 = m.coverage_alt_m

    def cover_poses(v: int):
        return node_pose(nodes.entry_xy, nodes.entry_yaw, v), node_pose(
            nodes.exit_xy, nodes.exit_yaw, v
        )

    def ends(v: int, nxt: int):
        if (v == home_node and start is None) or (nxt == home_node and arrive is None):
            return None  # a free end
        if v == home_node:
            a = home_pose(m, int(costs.home_out[nxt]))
        else:
            a = node_pose(nodes.exit_xy, nodes.exit_yaw, v)
        if nxt == home_node:
            b = end_pose(m, int(costs.home_in[v]))
        else:
            b = node_pose(nodes.entry_xy, nodes.entry_yaw, nxt)
        from_i = -1 if v == home_node else v // 2
        return a, b, v != home_node, nxt != home_node, costs.words.get((v, nxt)), from_i

    arcs = [(v, tour[(j + 1) % len(tour)]) for j, v in enumerate(tour)]
    asked = [(arc, e) for arc in arcs if (e := ends(*arc)) is not None]
    paths = connections(pb, nodes, [q[1] for q in asked])
    flown = dict(zip([q[0] for q in asked], paths, strict=True))

    def connect(v: int, nxt: int, from_i: int) -> tuple[str, list[Primitive]]:
        return flown.get((v, nxt), ("", []))

    prims, out_s, out_m = walk_tour(tour, home_node, cover_poses, connect, costs.cost, z0)
    closed = home_node is None
    total = float(sum(p.length_m for p in prims))
    flat = Trajectory(tuple(prims), np.array([0.0, total]), np.array([z0, z0]), closed=closed)
    if pb.obst_abs is None and m.terrain is None:
        traj = flat
    else:
        s_k, z_k = terrain_tour_profile(flat, pb.obst_abs, m)
        traj = Trajectory(tuple(prims), s_k, z_k, closed=closed)
        out_s, out_m = apply_terrain_profile(traj, out_s, out_m, m)
    lost = sum(sg.length_m - sg.covered_length_m for sg in out_s)
    spacing = min((s.spacing_m for s in segs if s.spacing_m > 0), default=0.0)
    w = wind.planning_wind(m)
    if w is None:
        cost, timing = float(traj.length_3d_m + m.options.penalty_k * lost), {}
    else:  # a time, as air distance V t (planner.tour.wind.plan_cost)
        out_m, time_s = wind.maneuver_times(traj, out_m, m.airframe.cruise_airspeed_mps, w)
        courses = [float(nodes.entry_yaw[2 * sg.index + int(sg.reversed)]) for sg in out_s]
        cost = wind.plan_cost_courses(time_s, out_s, courses, m)
        timing = {"time_s": time_s, "wind_enu_mps": w}
    return CoveragePlan(
        mission=m,
        yaw_rad=float(decomp_yaw),
        spacing_m=float(spacing),
        segments=tuple(out_s),
        maneuvers=tuple(out_m),
        trajectory=traj,
        length_m=traj.length_3d_m,
        length_2d_m=traj.length_m,
        cost_m=cost + (INFEASIBLE_M if tour_cost_infeasible(costs.cost, tour) else 0.0),
        solver=info,
        directions=(),
        **timing,
    )


# ------------------------------------------------------------------------------- baselines


def fixed_order_plan(result: CellsResult) -> CoveragePlan:
    """Baseline: the same cells and directions, each cell covered by its own back-and-forth,
    the cells in their sweep order (index), each entered at whichever of its four corners'
    passes is cheapest to reach from where the last one ended; maneuvers priced as in
    `plan_cells` (lifted, keep-outs avoided)."""
    m = result.plan.mission
    pb = cell_problem(m)
    segs = [
        make_segments_monotone(np.asarray(c.polygon_xy), y, m.swath_m)
        for c, y in zip(result.cells, result.cell_yaw_rad, strict=True)
    ]
    nodes, seg_len = nodes_of_segment_sets(segs, m.options.run_in_m)
    costs = cells_costs(pb, nodes, seg_len)
    n = len(seg_len) // 2
    home = 2 * n if m.options.has_depot else None
    tour: list[int] = [home] if home is not None else []
    first = 0
    for s in segs:
        idx = np.arange(first, first + s.n)
        first += s.n
        best = None
        for order in (idx, idx[::-1]):
            for o0 in (0, 1):
                seq = [2 * int(i) + (o0 + j) % 2 for j, i in enumerate(order)]
                c = float(costs.cost[tour[-1], seq[0]]) if tour else 0.0
                if best is None or c < best[0]:
                    best = (c, seq)
        tour.extend(best[1])
    info = dataclasses.replace(result.plan.solver, name="fixed_order", chosen="fixed_order")
    p = _build(pb, segs, nodes, tuple(tour), costs, info, result.decomposition_yaw_rad)
    try:  # the arcs it is forced through were priced unchecked: judge the tour itself
        check_keepout(pb, p.trajectory)
    except PlanningError:
        return p
    lost = sum(s.length_m - s.covered_length_m for s in p.segments)
    return dataclasses.replace(p, cost_m=float(p.length_m + m.options.penalty_k * lost))


def hull_mission(mission: Mission) -> Mission:
    """Baseline: the same mission over the field's convex hull, without holes (what a convex
    planner would be given)."""
    hull = Polygon(mission.field_array()).convex_hull
    xy = np.asarray(hull.exterior.coords, dtype=float)[:-1]
    return dataclasses.replace(mission, field_xy=tuple(map(tuple, xy)), holes=())


def wasted_length_m(plan: CoveragePlan, mission: Mission) -> float:
    """Covering length of `plan` flown over what is not `mission`'s field (outside it or over a
    hole)."""
    region = Polygon(mission.field_array(), [np.asarray(h.polygon_xy) for h in mission.holes])
    total = 0.0
    for s in plan.segments:
        line = shapely.LineString([s.start_xyz[:2], s.end_xyz[:2]])
        total += line.length - line.intersection(region).length
    return float(total)
