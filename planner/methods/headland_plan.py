"""One sweep direction with headlands: per blocked side, turn outside or inside, by cost.

The choice of `planner.methods.headland` (inside turns over a headland strip covered by its own
passes, or the thesis's outside turns lifted over the obstacles, thesis 4.3-4.4, priced by eq.
4.7 plus k times the area no pass reaches over the swath) over every inside/outside
assignment, with a screen (issue 21): the assignments are planned in the order of a lower
bound on their cost (`planner.tour.bound`, still air), and one whose bound exceeds the best
cost planned so far cannot win and is not planned; the plan is the one planning them all
would give.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np

from planner.geometry.segments import make_segments
from planner.methods.headland import (
    HEADLAND_MODES,
    MAX_ENUMERATED,
    HeadlandInfo,
    HeadlandOption,
    HeadlandSide,
    blocked_sides,
    field_edges,
    headland_depth_m,
    headland_segments,
    in_the_wind,
    inside_costs,
    tops_near_edges,
    uncovered_area_m2,
    wind_safe_mission,
)
from planner.mission import Mission
from planner.tour import wind as wind_plan
from planner.tour.bound import tour_lower_bound_m
from planner.tour.build import plan_segments
from planner.tour.costs import obstacle_field

# A candidate is screened out when its lower bound exceeds the best cost by this (relative).
_SCREEN_TOL = 1e-9


def _key(bound: float | None) -> float:
    return -math.inf if bound is None else bound


def assignments(mode: str, blocked: list[int]) -> list[tuple[int, ...]]:
    """The inside/outside assignments `plan_direction_headlands` plans: the sides turned inside."""
    if mode == "never" or not blocked:
        return [()]
    if mode == "always":
        return [tuple(blocked)]
    if len(blocked) <= MAX_ENUMERATED:
        return [
            tuple(e for e, on in zip(blocked, bits, strict=True) if on)
            for bits in itertools.product((False, True), repeat=len(blocked))
        ]
    return [(), tuple(blocked)]


def headland_candidates(
    mission: Mission, yaw_rad: float, margin_m: float | None = None, bounds: bool = True
):
    """Per assignment of `plan_direction_headlands`, in its order: (sides inside, the mission
    it is planned in, its segments, the area no pass reaches, a lower bound on its cost or None
    (`planner.tour.bound.tour_lower_bound_m` plus k area / w; None too when not `bounds`));
    field-too-small ones left out."""
    if margin_m is None:
        margin_m = mission.options.headland_margin_m
    xy = mission.field_array()
    obst = obstacle_field(mission)
    blocked = blocked_sides(mission, yaw_rad, obst)
    wind = wind_plan.planning_wind(mission)
    m_in = mission if wind is None else wind_safe_mission(mission)
    k, w = mission.options.penalty_k, mission.swath_m
    out = []
    for inside in assignments(mission.options.headlands, blocked):
        if inside:
            seg = headland_segments(m_in, yaw_rad, inside, obst, margin_m)
            if seg.n == 0:
                continue  # the field is too small for headlands on these sides
        else:
            seg = make_segments(xy, yaw_rad, w)
        area = uncovered_area_m2(xy, seg.p1_xy, seg.p2_xy, w)
        lb = tour_lower_bound_m(m_in if inside else mission, seg) if bounds else None
        out.append(
            (
                inside,
                m_in if inside else mission,
                seg,
                area,
                lb if lb is None else lb + k * area / w,
            )
        )
    return out


def plan_direction_headlands(
    mission: Mission,
    yaw_rad: float,
    margin_m: float | None = None,
    cutoff_m: float = math.inf,
    *,
    candidates: list | None = None,
    screen: bool = True,
):
    """Plan one direction, choosing per blocked side between turning outside and inside.

    Returns the cheapest `planner.result.CoveragePlan` with `headlands` set to a `HeadlandInfo`
    and `cost_m` including k * uncovered_area_m2 / swath. Without blocked sides it is the
    thesis's plan (`planner.tour.build.plan_segments`), unchanged but for the empty `headlands`
    record. Screen (issue 21): the assignments are planned in the order of their lower bounds
    (`headland_candidates`), and one whose bound exceeds the best cost so far, or `cutoff_m`
    (the best of other directions), is not planned: it cannot win, so the plan is the same;
    `HeadlandInfo.options` lists the planned ones. None when every one is screened out.
    `candidates`: `headland_candidates(mission, yaw_rad, margin_m)` when the caller has them;
    `screen` False plans every assignment (the exhaustive search the screen must agree with).
    """
    mode = mission.options.headlands
    if margin_m is None:
        margin_m = mission.options.headland_margin_m
    if mode not in HEADLAND_MODES:
        raise ValueError(f"headlands must be one of {HEADLAND_MODES}, got {mode!r}")
    if not (math.isfinite(margin_m) and margin_m >= 0.0):
        raise ValueError(f"margin_m must be finite and >= 0, got {margin_m!r}")
    blocked = blocked_sides(mission, yaw_rad, obstacle_field(mission))
    k = mission.options.penalty_k
    w = mission.swath_m
    wind = wind_plan.planning_wind(mission)
    m_in = mission if wind is None else wind_safe_mission(mission)
    depth = headland_depth_m(m_in, margin_m)
    if candidates is None:
        several = len(assignments(mode, blocked)) > 1 or math.isfinite(cutoff_m)
        candidates = headland_candidates(mission, yaw_rad, margin_m, bounds=screen and several)
    cands = candidates
    order = sorted(range(len(cands)), key=lambda i: (_key(cands[i][4]), i))
    planned: dict[int, tuple] = {}
    best_cost = cutoff_m
    for i in order:
        inside, m_plan, seg, area, lb = cands[i]
        if screen and lb is not None and lb > best_cost + _SCREEN_TOL * max(1.0, abs(best_cost)):
            continue  # cannot beat what is planned already
        if inside:
            # all sides inside: no turn is flown outside, the lift estimates are enough
            exact = len(inside) < len(blocked)
            p = plan_segments(
                m_plan,
                seg,
                refine=lambda ms, sg, c, ob, ex=exact: inside_costs(ms, sg, c, ob, margin_m, ex),
            )
            if wind is not None:
                p = in_the_wind(p, mission, wind)
        else:  # the thesis's plan: every turn outside, lifted over the obstacles
            p = plan_segments(mission, seg)
        planned[i] = (p.cost_m + k * area / w, p)
        best_cost = min(best_cost, planned[i][0])
    if not planned:
        return None
    best = None
    options: list[HeadlandOption] = []
    for i in sorted(planned):  # the choice as without the screen: the first of the cheapest
        cost, p = planned[i]
        inside, _, seg, area, _ = cands[i]
        options.append(
            HeadlandOption(
                inside_edges=inside,
                length_m=p.length_m,
                cost_m=cost,
                uncovered_area_m2=area,
                covered_fraction=p.covered_fraction,
            )
        )
        if best is None or cost < best[0] - 1e-9:
            best = (cost, p, inside, seg, area)
    cost, p, inside, seg, area = best
    sides = blocked_side_records(mission, blocked, inside, seg, depth)
    info = HeadlandInfo(
        mode=mode,
        margin_m=float(margin_m),
        sides=sides,
        uncovered_area_m2=area,
        options=tuple(options),
    )
    return dataclasses.replace(p, cost_m=cost, headlands=info)


def blocked_side_records(
    mission: Mission, blocked: list[int], inside: tuple[int, ...], seg, depth_m: float
) -> tuple[HeadlandSide, ...]:
    """The `HeadlandSide` of every blocked side of the chosen assignment (`inside`, `seg`)."""
    a, b = field_edges(mission.field_array())
    tops = tops_near_edges(mission, obstacle_field(mission))
    return tuple(
        HeadlandSide(
            edge=e,
            edge_xy=(tuple(map(float, a[e])), tuple(map(float, b[e]))),
            choice="inside" if e in inside else "outside",
            depth_m=depth_m if e in inside else 0.0,
            n_passes=int(np.sum(getattr(seg, "headland_edge", np.zeros(0)) == e)),
            obstacle_top_m=float(tops[e]),
        )
        for e in blocked
    )
