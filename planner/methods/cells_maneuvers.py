"""The cellular planner's maneuvers in the mission's maneuver model: costs, proxy, primitives.

`planner.methods.cells` prices and flies its maneuvers here, in still air or a steady wind
(`planner.tour.maneuvers`: `StillAir` or `SteadyWind`, the models the convex method plans in):

- still air: run-out, the shortest Dubins path (or continuous-curvature path,
  `PlannerOptions.turns`, `planner.curves.ccturns`), run-in, costs as lengths (thesis 4.2),
  keep-out zones avoided by the other Dubins words (`planner.methods.keepout`);
- a planning wind (`PlannerOptions.wind_enu_mps`): air-relative minimum-time maneuvers whose
  ground tracks are trochoids (McGee and Hedrick 2005; Techy and Woolsey 2009; with
  "continuous", continuous-curvature trochoids, `planner.curves.cc_trochoid`), costs as the air
  distance V t (`planner.tour.wind`: the maneuvers, the home legs, the lifting over obstacles,
  the climbs of the terrain over the air distance). Keep-out zones in a wind are refused
  (`check_wind`): their rerouting is still-air geometry.

Either way the costs are lifted over obstacles (thesis 4.3, 4.4, eq. 4.7), and over terrain the
climbs and the coverage the slopes take are added (`planner.tour.terrain_costs`). `cell_proxies`
is the quick back-and-forth cost of one cell in one direction that ranks its directions (its
length, or in a wind its time).

Units: metres, seconds, radians, ENU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.curves import trochoid
from planner.curves.trajectory import Primitive
from planner.geometry.decompose import Cell
from planner.geometry.segments import make_segments_monotone
from planner.methods.keepout import (
    INFEASIBLE_M,
    keepout_costs,
    keepout_home,
    path_primitives,
    sample_xy,
)
from planner.mission import Mission
from planner.result import PlanningError
from planner.tour import wind
from planner.tour.costs import lifted_costs_nodes
from planner.tour.nodes import HOME_HEADINGS, Nodes, depot_ends, node_pose, nodes_of_segment_sets
from planner.tour.still_air import lengths_matrix, lengths_pairwise, turn_sharpness
from planner.tour.terrain_costs import back_and_forth_terrain_cost, pass_terrain, terrain_cost

__all__ = ["CellCosts", "cell_proxies", "cells_costs", "check_wind", "connections"]


@dataclass(frozen=True)
class CellCosts:
    """The GTSP's arc costs of one set of cells' segments, and how to fly them."""

    cost: np.ndarray
    words: dict[tuple[int, int], str]  # maneuvers not flown by the shortest word
    home_out: np.ndarray | None  # heading index leaving home toward each node
    home_in: np.ndarray | None
    node_m: np.ndarray | None = None  # the GTSP's extra cost of entering each node (terrain)


def check_wind(mission: Mission, keepout_names: tuple[str, ...]) -> tuple[float, float] | None:
    """The planning wind (None: still air); PlanningError (one line) for a wind the airframe
    cannot fly in, or keep-out zones in a wind (their rerouting is still-air geometry)."""
    w = wind.planning_wind(mission)
    if w is None:
        return None
    try:
        wind.check_mission(mission)
    except ValueError as e:
        raise PlanningError(str(e)) from None
    if keepout_names:
        raise PlanningError(
            f"keep-out zones ({', '.join(keepout_names)}) are planned in still air only (their "
            f"rerouting is still-air geometry); this mission has a planning wind of "
            f"{math.hypot(*w):.3g} m/s: set planner.wind: none to fly a still-air plan in that wind"
        )
    return w


def _still_air_costs(pb, nodes: Nodes):
    """Still air: lengths of run-out, Dubins (or CC) path and run-in; the home legs at the best
    of `HOME_HEADINGS` headings. (cost, c2 (the costs before lifting), home_out, home_in,
    out_c, in_c)."""
    m = pb.mission
    o = m.options
    r = m.airframe.turn_radius_m
    run = o.run_in_m
    sigma = turn_sharpness(m)
    ends = (nodes.man_exit_xy, nodes.exit_yaw, nodes.man_entry_xy, nodes.entry_yaw)
    c2 = lengths_matrix(*ends, r, sigma)[0] + 2.0 * run
    k = c2.shape[0]
    home_out = home_in = None
    out_c = in_c = None
    if o.has_depot:
        start, arrive = depot_ends(m)  # None: a free end, priced 0
        hs = np.arange(HOME_HEADINGS) * (2 * math.pi / HOME_HEADINGS)
        out_c = np.zeros((HOME_HEADINGS, k))
        in_c = np.zeros((k, HOME_HEADINGS))
        if start is not None:
            hxy = np.repeat(np.asarray(start, dtype=float)[None, :], HOME_HEADINGS, axis=0)
            out_c, _ = lengths_matrix(hxy, hs, nodes.man_entry_xy, nodes.entry_yaw, r, sigma)
            out_c = out_c + run
        if arrive is not None:
            hxy = np.repeat(np.asarray(arrive, dtype=float)[None, :], HOME_HEADINGS, axis=0)
            in_c, _ = lengths_matrix(nodes.man_exit_xy, nodes.exit_yaw, hxy, hs, r, sigma)
            in_c = in_c + run
        home_out, home_in = out_c.argmin(axis=0), in_c.argmin(axis=1)
        full = np.zeros((k + 1, k + 1))
        full[:k, :k] = c2
        full[k, :k] = out_c.min(axis=0)
        full[:k, k] = in_c.min(axis=1)
        c2 = full
    return c2, home_out, home_in, out_c, in_c


def cells_costs(pb, nodes: Nodes, seg_len: np.ndarray) -> CellCosts:
    """The arc costs between all nodes (and the home) of the cellular planner's problem `pb`
    (its `mission`, `keepout`, `obst_rel`, `terrain_costs`): the maneuvers of the mission's
    model, lifted over the obstacles, keep-outs avoided, the terrain's climbs and passes."""
    m = pb.mission
    o = m.options
    k = len(nodes.exit_yaw)
    words: dict[tuple[int, int], str] = {}
    if wind.planning_wind(m) is not None:  # air-metres V t (keep-outs refused: check_wind)
        c2, home_h = wind.cost_matrix_nodes(m, nodes)
        home_out, home_in = (None, None) if home_h is None else home_h
        cost = c2.copy()
        if pb.obst_rel is not None:
            cost = wind.lifted_costs_nodes(m, nodes, seg_len, cost, pb.obst_rel)
    else:
        c2, home_out, home_in, out_c, in_c = _still_air_costs(pb, nodes)
        cost = c2.copy()
        if pb.obst_rel is not None:
            cost = lifted_costs_nodes(m, nodes, seg_len, cost, pb.obst_rel)
        if pb.keepout is not None:
            cost = keepout_costs(pb, nodes, c2, cost, words)
            if o.home_xy is not None and o.end_xy is None and not o.free_end:
                home_out, home_in = keepout_home(pb, nodes, cost, out_c, in_c, home_out, home_in)
            # (legs to a landing point or a free end are judged with the tour: check_keepout)
    if m.terrain is None or not pb.terrain_costs:
        return CellCosts(cost, words, home_out, home_in)
    extra, node_m = terrain_cost(m, nodes, c2, k)  # climbs into the arcs, passes per node
    return CellCosts(cost + extra, words, home_out, home_in, node_m)


def connections(pb, nodes: Nodes, maneuvers: list) -> list[tuple[str, list[Primitive]]]:
    """The flown maneuvers (word, primitives) of each (a_pose, b_pose, run_out, run_in, word,
    index) of `maneuvers`, from exit pose a to entry pose b. In a wind the minimum-time
    trochoids, solved together (a home pose's yaw is an air heading, as `wind.cost_matrix`
    prices it), else the Dubins (or CC) path of `word` (None: the shortest)."""
    m = pb.mission
    if wind.planning_wind(m) is not None:
        flown = wind.maneuvers_primitives(m, nodes, [(*q[:4], q[5]) for q in maneuvers])
        return [(w, prims) for w, prims, _ in flown]
    r = m.airframe.turn_radius_m
    sigma = turn_sharpness(m)
    out = []
    for a, b, run_out, run_in, word, index in maneuvers:
        res = path_primitives(a, b, r, m.options.run_in_m, run_out, run_in, word, index, sigma)
        assert res is not None
        out.append(res)
    return out


def _turn_samples(pb, nodes: Nodes, pairs: list) -> list:
    """Points (x, y) along the maneuver from node x's exit to node y's entry of each (x, y) of
    `pairs` (None: no path); in a wind the trochoids solved together."""
    m = pb.mission
    poses = [
        (node_pose(nodes.exit_xy, nodes.exit_yaw, x), node_pose(nodes.entry_xy, nodes.entry_yaw, y))
        for x, y in pairs
    ]
    if wind.planning_wind(m) is not None:
        flown = wind.maneuvers_primitives(m, nodes, [(a, b, True, True, 0) for a, b in poses])
        all_prims = [q[1] for q in flown]
    else:
        all_prims = []
        for ap, bp in poses:
            # the Dubins path stands for a CC turn here (a proxy; exact: `keepout_costs`)
            res = path_primitives(
                ap, bp, m.airframe.turn_radius_m, m.options.run_in_m, True, True, None, 0
            )
            all_prims.append(None if res is None or not res[1] else res[1])
    return [
        None if prims is None else sample_xy([p for p in prims if p.length_m > 0] or prims, 2.0)
        for prims in all_prims
    ]


def _turns(pb, jobs: list) -> list[np.ndarray]:
    """The maneuvers' costs between consecutive passes of each (nodes, order) of `jobs` (a
    back-and-forth: length, or in a wind air distance V t); in a wind all jobs' turns in one
    trochoid solve."""
    m = pb.mission
    w = wind.planning_wind(m)
    ends = []
    for nodes, order in jobs:
        a, b = order[:-1], order[1:]
        ends.append(
            (nodes.man_exit_xy[a], nodes.exit_yaw[a], nodes.man_entry_xy[b], nodes.entry_yaw[b])
        )
    if w is None:
        r, sigma = m.airframe.turn_radius_m, turn_sharpness(m)
        return [
            lengths_pairwise(*e, r, sigma) + 2.0 * m.options.run_in_m if len(e[1]) else np.zeros(0)
            for e in ends
        ]
    v = m.airframe.cruise_airspeed_mps
    run = m.options.run_in_m
    x0, y0, x1, y1 = (np.concatenate([e[k] for e in ends]) for k in range(4))
    if x0.shape[0] == 0:
        return [np.zeros(0) for _ in ends]
    t = wind.times_pairwise(
        m, x0, trochoid.crab_heading(y0, v, w), x1, trochoid.crab_heading(y1, v, w)
    )
    turns = v * (t + run / trochoid.ground_speed(y0, v, w) + run / trochoid.ground_speed(y1, v, w))
    return np.split(turns, np.cumsum([len(e[1]) for e in ends])[:-1])


def cell_proxies(pb, cell: Cell, yaws: list[float]) -> list[float]:
    """Back-and-forth cost of one cell in each direction of `yaws` (its length, or in a wind its
    time as air distance V t, the better of the two first passes' senses), with the turns that
    enter keep-outs barred and the climbs over obstacles priced as coverage lost (thesis
    eq. 4.7). In a wind every direction's turns in one trochoid solve."""
    m = pb.mission
    firsts = (0,) if wind.planning_wind(m) is None else (0, 1)
    jobs = []
    for yaw in yaws:
        seg = make_segments_monotone(np.asarray(cell.polygon_xy), yaw, m.swath_m)
        nodes, _ = nodes_of_segment_sets([seg], m.options.run_in_m)
        for f in firsts:
            jobs.append((seg, nodes, 2 * np.arange(seg.n) + (f + np.arange(seg.n)) % 2))
    turns = _turns(pb, [(nodes, order) for _, nodes, order in jobs])
    costs = [_proxy_from(pb, *job, t) for job, t in zip(jobs, turns, strict=True)]
    k = len(firsts)
    return [min(costs[i * k : (i + 1) * k]) for i in range(len(yaws))]


def _proxy_from(pb, seg, nodes: Nodes, v: np.ndarray, turns: np.ndarray) -> float:
    """`cell_proxies` of the passes flown in the order `v`, the maneuvers between them
    `turns`."""
    m = pb.mission
    terrain = m.terrain is not None and pb.terrain_costs
    w = wind.planning_wind(m)
    if w is None:
        total = float(seg.lengths_m.sum())
    else:  # the passes' times at their ground speeds
        va = m.airframe.cruise_airspeed_mps
        total = float(np.sum(va * seg.lengths_m / trochoid.ground_speed(nodes.entry_yaw[v], va, w)))
    if seg.n == 1:
        return total + (float(pass_terrain(m, nodes, 2).cost_m[v[0]]) if terrain else 0.0)
    total += float(turns.sum())
    if terrain:
        total += back_and_forth_terrain_cost(m, nodes, v, turns)
    if pb.keepout is None and pb.obst_rel is None:
        return total
    af = m.airframe
    tc, td = math.tan(af.max_climb_rad), math.tan(af.max_dive_rad)
    a, b = v[:-1], v[1:]
    # both senses of the back-and-forth flip every turn; check the turn at each end
    pairs = [q for i in range(len(a)) for q in ((a[i], b[i]), (a[i] ^ 1, b[i] ^ 1))]
    for xy in _turn_samples(pb, nodes, [(int(x), int(y)) for x, y in pairs]):
        if xy is None:
            continue
        sx, sy = xy
        if pb.keepout is not None and np.any(pb.keepout.required_alt_m(sx, sy) > 0):
            total += 0.5 * INFEASIBLE_M / max(seg.n, 1)
        if pb.obst_rel is not None:
            dz = float(np.max(pb.obst_rel.required_alt_m(sx, sy))) - m.coverage_alt_m
            if dz > 0:
                total += 0.5 * m.options.penalty_k * (dz / tc + dz / td)
    return total
