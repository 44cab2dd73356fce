"""Still-air maneuvers of the coverage tour: Dubins paths, their lengths as costs (thesis 4.2).

A maneuver from a segment's exit to the next one's entry is the run-out straight, the shortest
Dubins path of the airframe's turning radius (Dubins 1957; thesis 3.3, 4.2), and the run-in
straight. With `PlannerOptions.turns` "continuous" the path is the shortest continuous-curvature
one instead (`planner.curves.ccturns`, at the sharpness `turn_sharpness` of the airframe's roll
rate); every function takes it as `sigma_1pm2` (None: Dubins).

`cost_matrix_2d` gives the lengths between all node exits and entries at once
(vectorised, `planner.curves.dubins.lengths_matrix`), `maneuver_primitives` the flown
primitives of one, `back_and_forth_length_2d` the quick length of a back-and-forth tour that
ranks sweep directions (thesis 4.1; `back_and_forth_lengths_2d` for many directions in one
vectorised call, the same numbers). The steady-wind analogues are in `planner.tour.wind`.

Units: metres and radians, ENU, yaw counter-clockwise from +x.
"""

from __future__ import annotations

import math

import numpy as np

from planner.curves import ccturns, dubins
from planner.curves.trajectory import Primitive
from planner.geometry.segments import Segments, make_segments
from planner.mission import Mission
from planner.tour.nodes import HOME_HEADINGS, Nodes, segment_nodes


def turn_sharpness(mission: Mission) -> float | None:
    """The sharpness (1/m^2) of the mission's continuous-curvature turns; None for Dubins.

    ValueError for "auto": `planner.plan.plan` resolves it (`planner.plan.resolve_turns`) before
    any method plans, and a method called directly with it would plan Dubins turns where
    `plan` plans continuous ones."""
    if mission.options.turns == "auto":
        raise ValueError(
            "PlannerOptions.turns 'auto' reached a planning method: resolve it first "
            "(planner.plan.resolve_turns, as planner.plan.plan does)"
        )
    if mission.options.turns != "continuous":
        return None
    af = mission.airframe
    return ccturns.sharpness_1pm2(af.cruise_airspeed_mps, af.roll_rate_max_rad_s)


def lengths_matrix(start_xy, start_yaw, end_xy, end_yaw, radius_m, sigma_1pm2=None):
    """`dubins.lengths_matrix`, or `ccturns.lengths_matrix` at sharpness `sigma_1pm2`."""
    if sigma_1pm2 is None:
        return dubins.lengths_matrix(start_xy, start_yaw, end_xy, end_yaw, radius_m)
    return ccturns.lengths_matrix(start_xy, start_yaw, end_xy, end_yaw, radius_m, sigma_1pm2)


def lengths_pairwise(start_xy, start_yaw, end_xy, end_yaw, radius_m, sigma_1pm2=None):
    """`dubins.lengths_pairwise`, or `ccturns.lengths_pairwise` at sharpness `sigma_1pm2`."""
    if sigma_1pm2 is None:
        return dubins.lengths_pairwise(start_xy, start_yaw, end_xy, end_yaw, radius_m)
    return ccturns.lengths_pairwise(start_xy, start_yaw, end_xy, end_yaw, radius_m, sigma_1pm2)


def turn_path(a_pose, b_pose, radius_m: float, word: str | None, sigma_1pm2: float | None):
    """The path from pose a to pose b: the shortest (`word` None) or the one of `word` (None
    where that word is infeasible), Dubins or continuous-curvature at `sigma_1pm2`."""
    if sigma_1pm2 is None:
        if word is None:
            return dubins.shortest_path(*a_pose, *b_pose, radius_m)
        return dubins.path_of_word(*a_pose, *b_pose, radius_m, word)
    if word is None:
        return ccturns.shortest_path(*a_pose, *b_pose, radius_m, sigma_1pm2)
    return ccturns.path_of_word(*a_pose, *b_pose, radius_m, sigma_1pm2, word)


def cost_matrix_2d(
    seg: Segments,
    radius_m: float,
    home_xy: tuple[float, float] | None,
    run_m: float = 0.0,
    *,
    depot: tuple | None = None,
    sigma_1pm2: float | None = None,
):
    """Maneuver lengths between all node exits and entries: (cost (N, N), home headings).

    A maneuver is the run-out straight (`run_m`), the Dubins path, and the run-in straight.
    With a home, node 2n is the home; leaving it and arriving at it take the best of
    `HOME_HEADINGS` headings, whose indices are returned as (out_heading (N,), in_heading (N,)).
    `depot` = (start, arrive) (`planner.tour.nodes.depot_ends`) replaces the home for an open
    tour: node 2n is left from `start` and reached at `arrive`; None there is a free end, which
    costs nothing (the tour begins or ends at the pass itself).
    """
    nodes = segment_nodes(seg, run_m)
    cost, _ = lengths_matrix(
        nodes.man_exit_xy, nodes.exit_yaw, nodes.man_entry_xy, nodes.entry_yaw, radius_m, sigma_1pm2
    )
    cost = cost + 2.0 * run_m
    start, arrive = depot if depot is not None else (home_xy, home_xy)
    if depot is None and home_xy is None:
        return cost, None
    hs = np.arange(HOME_HEADINGS) * (2 * math.pi / HOME_HEADINGS)
    m = cost.shape[0]
    full = np.zeros((m + 1, m + 1))
    full[:m, :m] = cost
    out_h = np.zeros(m, dtype=np.int64)
    in_h = np.zeros(m, dtype=np.int64)
    if start is not None:
        hxy = np.repeat(np.asarray(start, dtype=float)[None, :], HOME_HEADINGS, axis=0)
        out_c, _ = lengths_matrix(
            hxy, hs, nodes.man_entry_xy, nodes.entry_yaw, radius_m, sigma_1pm2
        )
        full[m, :m] = out_c.min(axis=0) + run_m
        out_h = out_c.argmin(axis=0)
    if arrive is not None:
        hxy = np.repeat(np.asarray(arrive, dtype=float)[None, :], HOME_HEADINGS, axis=0)
        in_c, _ = lengths_matrix(nodes.man_exit_xy, nodes.exit_yaw, hxy, hs, radius_m, sigma_1pm2)
        full[:m, m] = in_c.min(axis=1) + run_m
        in_h = in_c.argmin(axis=1)
    return full, (out_h, in_h)


def run_ends(run: float, a_pose, b_pose, run_out: bool, run_in: bool, index: int):
    """The maneuver's ends past the run-out and before the run-in straights of length `run`
    (ax, ay, ayaw, bx, by, byaw), and those straights' primitives (before, after)."""
    ax, ay, ayaw = a_pose
    bx, by, byaw = b_pose
    before: list[Primitive] = []
    after: list[Primitive] = []
    if run_out and run > 0:
        before.append(Primitive(ax, ay, ayaw, run, 0.0, "maneuver", index))
        ax, ay = ax + run * math.cos(ayaw), ay + run * math.sin(ayaw)
    if run_in and run > 0:
        bx, by = bx - run * math.cos(byaw), by - run * math.sin(byaw)
        after.append(Primitive(bx, by, byaw, run, 0.0, "maneuver", index))
    return (ax, ay, ayaw, bx, by, byaw), before, after


def maneuver_primitives(
    nodes: Nodes,
    a_pose,
    b_pose,
    r: float,
    run_out: bool,
    run_in: bool,
    index: int,
    word: str | None = None,
    sigma_1pm2: float | None = None,
) -> tuple[str, list[Primitive]]:
    """Run-out straight, Dubins path, run-in straight from pose a (an exit) to pose b (an entry).

    Returns (the Dubins word, the primitives, zero-length pieces left out)."""
    ends, before, after = run_ends(nodes.run_m, a_pose, b_pose, run_out, run_in, index)
    # a given word (headland turns, planner.methods.headland), else or where it is infeasible
    # the shortest
    path = None if word is None else turn_path(ends[:3], ends[3:], r, word, sigma_1pm2)
    if path is None:
        path = turn_path(ends[:3], ends[3:], r, None, sigma_1pm2)
    return path.word, [*before, *path.primitives("maneuver", index), *after]


def shortest_maneuvers(
    nodes: Nodes, poses, r: float, sigma_1pm2: float | None = None
) -> list[list[Primitive]]:
    """`maneuver_primitives` (run-out and run-in straights, the shortest path) of each pair
    (a_pose, b_pose) of `poses`, index 0: the Dubins paths of all pairs in one vectorised call
    (`planner.curves.dubins.shortest_paths`, the same paths)."""
    parts = [run_ends(nodes.run_m, a, b, True, True, 0) for a, b in poses]
    if sigma_1pm2 is None:
        cols = list(zip(*(e for e, _, _ in parts), strict=True)) if parts else [()] * 6
        paths = dubins.shortest_paths(*cols, r)
    else:
        paths = [ccturns.shortest_path(*e, r, sigma_1pm2) for e, _, _ in parts]
    return [
        [*before, *path.primitives("maneuver", 0), *after]
        for (_, before, after), path in zip(parts, paths, strict=True)
    ]


def back_and_forth_length_2d(mission: Mission, yaw_rad: float) -> float:
    """Quick 2D length of the back-and-forth tour in one direction (segments and turns)."""
    return float(back_and_forth_lengths_2d(mission, [yaw_rad])[0])


def back_and_forth_lengths_2d(mission: Mission, yaws_rad) -> np.ndarray:
    """`back_and_forth_length_2d` of each direction, the turns of all directions and of both
    first segments in one vectorised length call (the per-call cost of the continuous-curvature
    lengths is most of a scan's time); each direction's turns are summed as their own array,
    so every length equals the one-direction function's."""
    r = mission.airframe.turn_radius_m
    sigma = turn_sharpness(mission)
    seg_m: list[float] = []
    ends: list[tuple[np.ndarray, ...]] = []
    for yaw in yaws_rad:
        seg = make_segments(mission.field_array(), float(yaw), mission.swath_m)
        nodes = segment_nodes(seg)
        n = seg.n
        seg_m.append(float(seg.lengths_m.sum()))
        for first in (0, 1):
            v = 2 * np.arange(n) + (first + np.arange(n)) % 2
            w = np.roll(v, -1)
            ends.append(
                (nodes.exit_xy[v], nodes.exit_yaw[v], nodes.entry_xy[w], nodes.entry_yaw[w])
            )
    if not ends:
        return np.zeros(0)
    cols = [np.concatenate([e[k] for e in ends]) for k in range(4)]
    turns = lengths_pairwise(*cols, r, sigma)
    stops = np.cumsum([len(e[1]) for e in ends])[:-1]
    sums = [float(t.sum()) for t in np.split(np.ascontiguousarray(turns), stops)]
    return np.array([seg_m[i] + min(sums[2 * i], sums[2 * i + 1]) for i in range(len(seg_m))])
