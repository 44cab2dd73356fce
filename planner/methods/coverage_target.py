"""A coverage target (`PlannerOptions.min_coverage`, issue 21) over the thesis's cost, eq. 4.7.

The thesis prices coverage by an exchange rate: a maneuver costs its 3D length plus k times
the covering length it loses (eq. 4.7, `penalty_k`), so with k = 1 a plan gives up a metre of
coverage for every metre of path it saves: lifting over trees beside the field (climbing
inside the pass, thesis 4.4) wins over turning inside a headland, or over a longer way round.
A user states the coverage they need instead. For a target c, this module plans with the
user's k and, while the plan's planned coverage (`CoveragePlan.covered_fraction`) is below c,
with k multiplied by `PENALTY_STEP` (up to `PENALTY_STEPS` times): eq. 4.7 is then a
Lagrangian relaxation of "cheapest plan with coverage >= c", k its multiplier, and every method
already chooses by that cost between lifting, prolonging, headland turns
(`planner.methods.headland`) and, with direction "auto" or "edges", the direction. The first
plan that meets c is returned (the least k that meets it, so the cheapest of those tried:
raising k only buys coverage with path); with direction "auto", the last try plans every edge
direction (thesis 4.6). A plan that cannot meet c is a `PlanningError` naming the best coverage
reached and what takes the rest: the obstacles nearest to the passes' ends that are flown above
the coverage altitude, or the terrain.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import shapely
from shapely.geometry import Point, Polygon

from planner.mission import Mission
from planner.result import CoveragePlan, PlanningError

# Each retry multiplies penalty_k by this, at most PENALTY_STEPS times (k = 1: 8 ... 4096, a
# metre of coverage then worth 4 km of path).
PENALTY_STEP = 8.0
PENALTY_STEPS = 4
# A plan meets the target within this fraction (rounding of lengths over kilometres of passes).
COVERAGE_TOL = 1e-6


def meets(plan: CoveragePlan, target: float) -> bool:
    """True when the plan's planned coverage reaches `target` (within `COVERAGE_TOL`)."""
    return plan.covered_fraction >= target - COVERAGE_TOL


def retries(mission: Mission) -> list[Mission]:
    """The missions tried after the user's, in order: penalty_k raised step by step, then, with
    direction "auto", every edge direction at the last k."""
    o = mission.options
    k0 = max(o.penalty_k, 1.0)
    out = [
        dataclasses.replace(mission, options=dataclasses.replace(o, penalty_k=k0 * PENALTY_STEP**j))
        for j in range(1, PENALTY_STEPS + 1)
    ]
    if o.direction == "auto":
        edges = dataclasses.replace(out[-1].options, direction="edges")
        out.append(dataclasses.replace(mission, options=edges))
    return out


def blockers(plan: CoveragePlan) -> str:
    """What takes the coverage a plan loses: the obstacles (and barns) nearest to the ends of
    the passes it flies above coverage altitude, most often first, or the terrain."""
    m = plan.mission
    lossy = [s for s in plan.segments if s.length_m - s.covered_length_m > 1e-6]
    if not lossy:
        return "nothing (the plan covers all its passes)"
    shapes = [
        (ob.name or f"obstacle {i}", Polygon(ob.polygon_xy)) for i, ob in enumerate(m.obstacles)
    ]
    shapes += [
        (h.name or f"hole {i}", Polygon(h.polygon_xy))
        for i, h in enumerate(m.holes)
        if not h.keep_out and h.height_m > 0
    ]
    count: dict[str, int] = {}
    near_m = 4.0 * m.airframe.turn_radius_m + m.options.run_in_m
    for s in lossy:
        for xyz in (s.start_xyz, s.end_xyz):
            pt = Point(xyz[0], xyz[1])
            dist = [(float(shapely.distance(pt, g)), name) for name, g in shapes]
            if dist and min(dist)[0] <= near_m:
                name = min(dist)[1]
                count[name] = count.get(name, 0) + 1
    lost_m = sum(s.length_m - s.covered_length_m for s in lossy)
    where = f"{lost_m:.0f} m of {len(lossy)} passes"
    if count:
        names = sorted(count, key=lambda n: (-count[n], n))
        shown = ", ".join(repr(n) for n in names[:3]) + (" and others" if len(names) > 3 else "")
        return f"climbs over {shown} ({where} flown above coverage altitude)"
    if m.terrain is not None:
        return f"the terrain's slopes beyond the climb and dive limits ({where})"
    return f"climbs inside the passes ({where})"


def plan_for_coverage(mission: Mission, plan_fn: Callable[[Mission], CoveragePlan]) -> CoveragePlan:
    """`plan_fn(mission)`, or the plan of the first of `retries(mission)` that meets
    `min_coverage` (see module doc); `PlanningError` when none does."""
    target = mission.options.min_coverage
    first = plan_fn(mission)
    if target is None or meets(first, target):
        return first
    tried = [first]
    for m in retries(mission):
        p = plan_fn(m)
        if meets(p, target):
            return p
        tried.append(p)
    best = max(tried, key=lambda p: (p.covered_fraction, -p.length_m))
    o = best.mission.options
    raise PlanningError(
        f"planner.min_coverage {_pct(target)} cannot be met: the best plan covers "
        f"{_pct(best.covered_fraction)} (penalty_k {o.penalty_k:g}, headlands {o.headlands}); "
        f"the rest is lost to {blockers(best)}: lower planner.min_coverage, or give the turns "
        "room (headlands, a smaller turn radius)"
    )


def _pct(x: float) -> str:
    return f"{100.0 * x:.2f} %" if math.isfinite(x) else str(x)
