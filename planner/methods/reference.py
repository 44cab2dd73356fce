"""The reference coverage method of thesis sections 2.5 and 5.5 (after Xu, Viriyasuthee and
Rekleitis 2014, "Efficient complete coverage of a known arbitrary environment with applications
to aerial operations", Autonomous Robots 36(4)).

What the thesis compares against (000_1dbc527427ca7ccc.txt, 2.5 and figures 2.11, 2.12):
the field is swept by a lawn-mowing (boustrophedon) pattern, the covering segments flown
back and forth over neighbours 0, 1, ..., n - 1 in alternating orientation. Two connections:

- ``reference``: the end of segment i is joined to the start of segment i + 1 by a straight line
  (figure 2.11): a zig-zag with *sharp* corners, heading jumps that a fixed-wing aircraft cannot
  follow. Represented as consecutive line primitives with a heading jump between them (zero
  radius corners); the autopilot has to cope.
- ``reference_loops``: the aircraft flies a loop at each segment end so it can follow (figure
  2.12): here the shortest Dubins path of the minimum turning radius rho between the two ends
  (a "bulb" turn when the spacing is below 2 rho). Curvature never exceeds 1 / rho.

The method does not avoid obstacles (it plans in 2D at the coverage altitude): thesis 5.5
reduces the field instead, by the minimum turning radius rho on the sides that face an
obstacle, so that the turns stay away from them. `reduced_field_xy` moves every field edge with
an obstacle in front of it (an obstacle tall enough to matter, within rho + the horizontal
clearance of the edge, in the strip in front of it) inward by rho; the other edges stay.

Shared with the proposed method (`planner.methods.convex`): the covering segments
(`make_segments`, thesis 3.2), the segment nodes (`planner.tour.nodes`), the back-and-forth order
over a `GtspProblem` (`planner.routing.gtsp.back_and_forth`) and the tour walker
(`planner.tour.build.walk_tour`). The altitude profile is flat at the coverage altitude.

Units: metres and radians, ENU, yaw counter-clockwise from +x.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.curves import dubins
from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.segments import (
    Segments,
    dominant_directions_rad,
    edge_directions_rad,
    make_segments,
)
from planner.mission import PLANNER_METHODS, Mission
from planner.result import CoveragePlan, DirectionResult, PlanningError, SolverInfo
from planner.routing.gtsp import GtspProblem, back_and_forth
from planner.tour.build import walk_tour
from planner.tour.costs import obstacle_field
from planner.tour.nodes import segment_nodes

REFERENCE_METHODS = tuple(m for m in PLANNER_METHODS if m != "thesis")
# The word of a sharp (straight-line) connection in PlannedManeuver.word.
SHARP_WORD = "S"
_AREA_EPS_M2 = 1e-6


def _ccw(xy: np.ndarray) -> np.ndarray:
    x, y = xy[:, 0], xy[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    return xy if area > 0 else xy[::-1]


def facing_edges(
    field_xy: np.ndarray, obstacle_polygons: list[np.ndarray], reach_m: float
) -> np.ndarray:
    """Which edges of the convex field have an obstacle in front of them: (k,) bool.

    Edge k runs from vertex k to vertex k + 1 of the counter-clockwise field; an obstacle is in
    front of it when its footprint overlaps (with positive area) the strip of depth `reach_m`
    on the edge's outer side, between the normals through its two ends.
    """
    from shapely.geometry import Polygon

    ring = _ccw(np.asarray(field_xy, dtype=float))
    e = np.roll(ring, -1, axis=0) - ring
    lengths = np.linalg.norm(e, axis=1)
    t = e / lengths[:, None]
    n_out = np.column_stack([t[:, 1], -t[:, 0]])
    obst = [Polygon(p) for p in obstacle_polygons]
    out = np.zeros(len(ring), dtype=bool)
    for k in range(len(ring)):
        v0, v1 = ring[k], ring[(k + 1) % len(ring)]
        strip = Polygon([v0, v1, v1 + reach_m * n_out[k], v0 + reach_m * n_out[k]])
        out[k] = any(strip.intersection(o).area > _AREA_EPS_M2 for o in obst)
    return out


def shrink_edges(field_xy: np.ndarray, edges: np.ndarray, by_m: float) -> np.ndarray:
    """The convex field with the chosen edges moved inward by `by_m` (Sutherland-Hodgman
    clipping by the half-planes n_out . (p - v_k) <= -by_m). Counter-clockwise; may have fewer
    than 3 vertices when nothing is left."""
    ring = _ccw(np.asarray(field_xy, dtype=float))
    e = np.roll(ring, -1, axis=0) - ring
    t = e / np.linalg.norm(e, axis=1)[:, None]
    n_out = np.column_stack([t[:, 1], -t[:, 0]])
    poly = [tuple(p) for p in ring]
    for k in np.flatnonzero(edges):
        nk, c = n_out[k], float(n_out[k] @ ring[k]) - by_m  # keep n . p <= c
        out: list[tuple[float, float]] = []
        for j in range(len(poly)):
            p, q = np.array(poly[j]), np.array(poly[(j + 1) % len(poly)])
            dp, dq = float(nk @ p) - c, float(nk @ q) - c
            if dp <= 0:
                out.append((float(p[0]), float(p[1])))
            if (dp < 0 < dq) or (dq < 0 < dp):
                s = dp / (dp - dq)
                x = p + s * (q - p)
                out.append((float(x[0]), float(x[1])))
        poly = out
        if len(poly) < 3:
            return np.array(poly, dtype=float).reshape(-1, 2)
    return np.array(poly, dtype=float)


def reduced_field_xy(mission: Mission) -> np.ndarray:
    """The field the reference covers (thesis 5.5): each edge with an obstacle in front of it
    (`facing_edges`, reach rho + horizontal clearance) moved inward by the turning radius rho.

    Only obstacles that matter to the planner count (`planner.tour.costs.obstacle_field`: top plus
    vertical clearance above the coverage altitude). Without such obstacles: the field itself.
    Raises PlanningError when the reduction leaves no field."""
    xy = _ccw(mission.field_array())
    obst = obstacle_field(mission)
    if obst is None:
        return xy
    r = mission.airframe.turn_radius_m
    polys = [np.asarray(o.polygon_xy, dtype=float) for o in obst.obstacles]
    edges = facing_edges(xy, polys, r + mission.options.clearance_h_m)
    out = shrink_edges(xy, edges, r)
    if len(out) < 3 or _area(out) <= _AREA_EPS_M2:
        raise PlanningError(
            f"the field reduced by the turning radius {r:g} m on its {int(edges.sum())} "
            "obstacle sides is empty"
        )
    return out


def _area(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return abs(0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


def _directions(mission: Mission, area_xy: np.ndarray) -> list[float]:
    """auto: the dominant directions of the reduced field (fewest segments, thesis 4.1);
    edges: every edge direction; a number: that direction."""
    d = mission.options.direction
    if d == "auto":
        return dominant_directions_rad(area_xy, mission.swath_m)
    if d == "edges":
        return [float(a) for a in edge_directions_rad(area_xy)]
    return [float(np.mod(float(d), math.pi))]


Pose = tuple[float, float, float]
Connect = Callable[[Pose, Pose, int], tuple[str, list[Primitive]]]


def connect_sharp(a: Pose, b: Pose, index: int) -> tuple[str, list[Primitive]]:
    """The straight line from a's position to b's (headings ignored: a corner at each end)."""
    d = math.hypot(b[0] - a[0], b[1] - a[1])
    if d <= 0:
        return SHARP_WORD, []
    yaw = math.atan2(b[1] - a[1], b[0] - a[0])
    return SHARP_WORD, [Primitive(a[0], a[1], yaw, d, 0.0, "maneuver", index)]


@dataclass(frozen=True)
class LoopRoom:
    """Where a loop may fly: the convex polygon {p : n_k . p <= c_k for every k} (the covered
    field grown by the turning radius on every side)."""

    normals: np.ndarray  # (k, 2) outward unit normals
    offsets_m: np.ndarray  # (k,)

    @staticmethod
    def around(area_xy: np.ndarray, margin_m: float) -> LoopRoom:
        ring = _ccw(np.asarray(area_xy, dtype=float))
        e = np.roll(ring, -1, axis=0) - ring
        t = e / np.linalg.norm(e, axis=1)[:, None]
        nrm = np.column_stack([t[:, 1], -t[:, 0]])
        return LoopRoom(nrm, np.einsum("ij,ij->i", nrm, ring) + margin_m)

    def contains(self, x_m: np.ndarray, y_m: np.ndarray, tol_m: float = 1e-6) -> bool:
        d = np.outer(x_m, self.normals[:, 0]) + np.outer(y_m, self.normals[:, 1])
        return bool(np.all(d <= self.offsets_m[None, :] + tol_m))


# Sample step (m) of a loop's check against its room.
_LOOP_CHECK_STEP_M = 1.0


def connect_loop(
    a: Pose, b: Pose, index: int, radius_m: float, room: LoopRoom | None
) -> tuple[str, list[Primitive]]:
    """A loop from pose a to pose b: the shortest Dubins path of radius rho that stays in
    `room` (so the loop at a segment end uses no more than the turning radius beyond the end,
    the room the reduced field leaves); the shortest path of all when none does or `room` is
    None. For a spacing below 2 rho the shortest (a bulb, RLR / LRL) reaches about 2.5 rho
    beyond the end; the loop kept is then a circle-like LSL / RSR of two 270 deg turns."""
    best: dubins.DubinsPath | None = None
    if room is not None:
        for word in dubins.WORDS:
            p = dubins.path_of_word(*a, *b, radius_m, word)
            if p is None or (best is not None and p.length_m >= best.length_m):
                continue
            smp = p.sample(_LOOP_CHECK_STEP_M)
            if room.contains(smp.x_m, smp.y_m):
                best = p
    if best is None:
        best = dubins.shortest_path(*a, *b, radius_m)
    return best.word, list(best.primitives("maneuver", index))


def _node_poses(seg: Segments) -> tuple[list[Pose], list[Pose]]:
    nodes = segment_nodes(seg)
    ex = np.column_stack([nodes.exit_xy, nodes.exit_yaw]).tolist()
    en = np.column_stack([nodes.entry_xy, nodes.entry_yaw]).tolist()
    return [tuple(p) for p in ex], [tuple(p) for p in en]


def _home_leg_poses(
    home_xy: tuple[float, float], to_xy: tuple[float, float], outbound: bool
) -> Pose:
    """The home pose of a leg: heading straight at the first entry (out) / from the last exit."""
    hx, hy = float(home_xy[0]), float(home_xy[1])
    dx, dy = to_xy[0] - hx, to_xy[1] - hy
    yaw = math.atan2(dy, dx) if outbound else math.atan2(-dy, -dx)
    return hx, hy, yaw


def _connection_costs(
    seg: Segments, home_xy: tuple[float, float] | None, connect: Connect
) -> np.ndarray:
    """Connection lengths between node exits and entries (and a home node) for the pairs a
    back-and-forth tour can use (neighbouring segments, first and last); inf elsewhere."""
    n = seg.n
    ex, en = _node_poses(seg)
    m = 2 * n + (home_xy is not None)
    cost = np.full((m, m), np.inf)
    for u in range(2 * n):
        for v in range(2 * n):
            i, j = u // 2, v // 2
            if abs(i - j) == 1 or {i, j} == {0, n - 1} or n == 1:
                _, prims = connect(ex[u], en[v], 0)
                cost[u, v] = sum(p.length_m for p in prims)
    if home_xy is not None:
        for u in range(2 * n):
            _, out = connect(_home_leg_poses(home_xy, en[u][:2], True), en[u], 0)
            _, back = connect(ex[u], _home_leg_poses(home_xy, ex[u][:2], False), 0)
            cost[2 * n, u] = sum(p.length_m for p in out)
            cost[u, 2 * n] = sum(p.length_m for p in back)
    return cost


def _build(
    mission: Mission,
    seg: Segments,
    tour: tuple[int, ...],
    cost: np.ndarray,
    info: SolverInfo,
    connect: Connect,
) -> CoveragePlan:
    """The tour's trajectory: covering segments and connections, flat at coverage altitude."""
    ex, en = _node_poses(seg)
    n = seg.n
    z = mission.coverage_alt_m
    home = mission.options.home_xy
    home_node = 2 * n if home is not None else None

    def connect_nodes(v: int, nxt: int, from_i: int) -> tuple[str, list[Primitive]]:
        b = en[nxt] if nxt != home_node else _home_leg_poses(home, ex[v][:2], False)
        a = ex[v] if v != home_node else _home_leg_poses(home, en[nxt][:2], True)
        return connect(a, b, from_i)

    prims, segs, mans = walk_tour(tour, home_node, lambda v: (en[v], ex[v]), connect_nodes, cost, z)
    total = float(sum(p.length_m for p in prims))
    traj = Trajectory(
        tuple(prims), np.array([0.0, total]), np.array([z, z]), closed=home_node is None
    )
    return CoveragePlan(
        mission=mission,
        yaw_rad=seg.yaw_rad,
        spacing_m=seg.spacing_m,
        segments=tuple(segs),
        maneuvers=tuple(mans),
        trajectory=traj,
        length_m=traj.length_3d_m,
        length_2d_m=traj.length_m,
        cost_m=traj.length_3d_m,
        solver=info,
        directions=(),
    )


def plan_reference_direction(
    mission: Mission, area_xy: np.ndarray, yaw_rad: float, loops: bool
) -> CoveragePlan:
    """The reference tour of `area_xy` in one sweep direction: back and forth over neighbours,
    sharp corners (`loops=False`) or loops at the segment ends (`loops=True`, `connect_loop`
    within the area grown by the turning radius). No run-in straights: the connections start at
    the segment ends."""
    o = mission.options
    seg = make_segments(area_xy, yaw_rad, mission.swath_m)
    n = seg.n
    r = mission.airframe.turn_radius_m
    if loops:
        room = LoopRoom.around(area_xy, r)

        def connect(a: Pose, b: Pose, index: int) -> tuple[str, list[Primitive]]:
            return connect_loop(a, b, index, r, room)
    else:
        connect = connect_sharp
    cost = _connection_costs(seg, o.home_xy, connect)
    clusters = [(2 * i, 2 * i + 1) for i in range(n)]
    if o.home_xy is not None:
        clusters.append((2 * n,))
    tour, c = back_and_forth(GtspProblem(cost=cost, clusters=tuple(clusters)), n)
    info = SolverInfo(
        name="boustrophedon",
        runs=0,
        seed=o.seed,
        cost_m=float(c),
        back_and_forth_cost_m=float(c),
        chosen="back_and_forth",
    )
    return _build(mission, seg, tour, cost, info, connect)


def plan_reference(mission: Mission) -> CoveragePlan:
    """Plan `mission` by the reference method named in `mission.options.method`
    ("reference": sharp corners, "reference_loops": Dubins loops at the ends) over the field
    reduced by the turning radius on its obstacle sides; the shortest tour over the candidate
    directions is kept. `CoveragePlan.segments` are the reduced field's segments; the plan's
    mission is the original one."""
    method = mission.options.method
    if method not in REFERENCE_METHODS:
        raise ValueError(f"method must be one of {', '.join(REFERENCE_METHODS)}, got {method!r}")
    loops = method == "reference_loops"
    area = reduced_field_xy(mission)
    best: CoveragePlan | None = None
    results: list[DirectionResult] = []
    for yaw in _directions(mission, area):
        p = plan_reference_direction(mission, area, yaw, loops)
        results.append(
            DirectionResult(p.yaw_rad, len(p.segments), p.length_m, p.cost_m, p.covered_fraction)
        )
        if best is None or p.cost_m < best.cost_m - 1e-9:
            best = p
    if best is None:
        raise PlanningError("no sweep direction to plan")
    return dataclasses.replace(best, directions=tuple(results))
