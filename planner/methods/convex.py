"""The thesis's method on a convex field: the cheapest tour over candidate sweep directions.

Thesis chapter 4: candidate directions (the dominant edge direction, every edge direction, or a
fixed one; thesis 4.1, 4.6) -> parallel covering segments at the swath spacing (thesis 3.2) ->
the tour kernel (`planner.tour.build.plan_segments`: maneuver costs, lifted over obstacles,
GTSP, trajectory and profile; thesis 4.2-4.5) -> the cheapest direction's plan. With obstacles,
each direction chooses per blocked side between turning outside and inside
(`planner.methods.headland`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planner.geometry.segments import dominant_directions_rad, edge_directions_rad, make_segments
from planner.methods.headland_plan import headland_candidates, plan_direction_headlands
from planner.mission import Mission
from planner.result import CoveragePlan, DirectionResult, PlanningError
from planner.tour.bound import tour_lower_bound_m
from planner.tour.build import plan_segments
from planner.tour.maneuvers import maneuver_model

# Directions scanned by the "auto" proxy, and how many of the best are planned in full.
SCAN_DIRECTIONS = 180
SCAN_KEEP = 2
DOMINANT_KEEP = 4  # tied dominant directions planned in full (a round field ties them all)


def plan_direction(
    mission: Mission,
    yaw_rad: float,
    cutoff_m: float = math.inf,
    *,
    candidates: list | None = None,
    screen: bool = True,
) -> CoveragePlan | None:
    """Plan the tour for one fixed sweep direction; None when a lower bound shows that it cannot
    cost less than `cutoff_m` (`planner.tour.bound`). `candidates`: its headland candidates
    (`headland_candidates`) when the caller has them; `screen` False plans every headland
    option."""
    # headland: per blocked side, turn outside or inside, by cost (planner.methods.headland)
    if mission.obstacles:
        return plan_direction_headlands(
            mission, yaw_rad, cutoff_m=cutoff_m, candidates=candidates, screen=screen
        )
    seg = make_segments(mission.field_array(), yaw_rad, mission.swath_m)
    lb = tour_lower_bound_m(mission, seg) if math.isfinite(cutoff_m) else None
    if lb is not None and lb > cutoff_m * (1.0 + 1e-9):
        return None
    return plan_segments(mission, seg)


def direction_bound_m(
    mission: Mission, yaw_rad: float, candidates: list | None = None
) -> float | None:
    """A lower bound on the cost of `plan_direction` (the least of its headland options', from
    `candidates` when given), or None in a wind."""
    if mission.obstacles:
        cands = candidates if candidates is not None else headland_candidates(mission, yaw_rad)
        bounds = [c[4] for c in cands]
    else:
        seg = make_segments(mission.field_array(), yaw_rad, mission.swath_m)
        bounds = [tour_lower_bound_m(mission, seg)]
    if not bounds or any(b is None for b in bounds):
        return None
    return min(bounds)


def candidate_directions(mission: Mission) -> list[float]:
    """Directions to plan in full.

    "auto": the thesis's dominant direction (fewest segments over the edge directions, 4.1; of
    more than `DOMINANT_KEEP` tied, as every edge of a round field is, the `DOMINANT_KEEP`
    whose back-and-forth tour costs least) plus the best `SCAN_KEEP` of `SCAN_DIRECTIONS`
    evenly spread directions by the cost of their back-and-forth tour (its length, or in a wind
    its time), so a field whose best sweep is not along an edge is not missed.
    "edges": every edge direction (thesis 4.6). A number: that direction.
    """
    d = mission.options.direction
    xy = mission.field_array()
    if d == "auto":
        dom = dominant_directions_rad(xy, mission.swath_m)
        model = maneuver_model(mission)
        if len(dom) > DOMINANT_KEEP:  # a round field: every edge ties; keep the cheapest few
            if len(dom) > SCAN_DIRECTIONS:  # first one per degree (in edge order) is ranked
                bins = np.floor(np.asarray(dom) / (math.pi / SCAN_DIRECTIONS)).astype(int)
                dom = [dom[i] for i in sorted(np.unique(bins, return_index=True)[1].tolist())]
            cost = model.back_and_forth_costs(np.asarray(dom, dtype=float))
            keep = sorted(np.argsort(cost, kind="stable")[:DOMINANT_KEEP].tolist())
            dom = [dom[i] for i in keep]
        scan = np.arange(SCAN_DIRECTIONS) * (math.pi / SCAN_DIRECTIONS)
        proxy = model.back_and_forth_costs(scan)
        extra = [float(scan[i]) for i in np.argsort(proxy, kind="stable")[:SCAN_KEEP]]
        out = list(dom)
        for a in extra:
            if all(min(abs(a - b), math.pi - abs(a - b)) > 1e-9 for b in out):
                out.append(a)
        return out
    if d == "edges":
        return [float(a) for a in edge_directions_rad(xy)]
    return [float(np.mod(float(d), math.pi))]


def _bound_key(bound: float | None) -> float:
    return -math.inf if bound is None else bound


def plan_convex(mission: Mission, screen: bool = True) -> CoveragePlan:
    """Plan a simple convex field: every candidate direction, keep the cheapest (thesis 4.1 and
    4.6). PlanningError when the planning wind is too strong for the airframe. `screen` False
    plans every direction and headland option (the exhaustive search; the same plan)."""
    best: CoveragePlan | None = None
    results: list[DirectionResult] = []
    try:  # refuse bad wind
        maneuver_model(mission).check()
    except ValueError as e:
        raise PlanningError(str(e)) from None
    dirs = candidate_directions(mission)
    # screen (issue 21): plan the directions by their lower bounds, skip those that cannot win.
    # Not with headlands "never", the thesis's method, whose every direction's cost is a result
    # (thesis 4.6 and table 5.3: `directions`, which the chapter 5 sweeps record).
    by_dir = screen and len(dirs) > 1 and mission.options.headlands != "never"
    cands = [
        headland_candidates(mission, y) if by_dir and mission.obstacles else None for y in dirs
    ]
    bounds = [
        direction_bound_m(mission, y, c) if by_dir else None
        for y, c in zip(dirs, cands, strict=True)
    ]
    order = sorted(range(len(dirs)), key=lambda i: (_bound_key(bounds[i]), i))
    planned: dict[int, CoveragePlan] = {}
    cutoff = math.inf
    for i in order:
        if bounds[i] is not None and bounds[i] > cutoff * (1.0 + 1e-9):
            continue
        p = plan_direction(
            mission, dirs[i], cutoff if by_dir else math.inf, candidates=cands[i], screen=screen
        )
        if p is not None:
            planned[i] = p
            cutoff = min(cutoff, p.cost_m)
    for i in sorted(planned):  # the choice as without the screen: the first of the cheapest
        p = planned[i]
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
