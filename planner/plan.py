"""The coverage planner's entry point: a mission to an ordered, flyable coverage tour.

`plan(mission)` picks the method: the reference method of thesis 2.5 and 5.5 when
`PlannerOptions.method` names it (`planner.methods.reference`); the cellular planner for
non-convex fields, holes and terrain (`planner.methods.cells`); else the thesis's method on a
convex field (thesis chapter 4, `planner.methods.convex`); a coverage target
(`PlannerOptions.min_coverage`) re-plans with a higher penalty_k until it is met
(`planner.methods.coverage_target`). Each plans its maneuvers in the
mission's maneuver model, still air or a steady wind (`planner.tour.maneuvers`). Nothing in
planner imports this module.

Pure planning: numpy and shapely only (the solver backends import their own libraries).
"""

from __future__ import annotations

import dataclasses

from planner.methods.cells import plan_cells
from planner.methods.convex import plan_convex
from planner.methods.coverage_target import plan_for_coverage
from planner.methods.reference import plan_reference
from planner.mission import Mission
from planner.result import CoveragePlan, PlanningError


def plan(mission: Mission) -> CoveragePlan:
    """Plan the mission: every candidate direction, keep the cheapest (thesis 4.1 and 4.6).

    `mission.options.method` other than "thesis" plans by the reference method instead
    (`planner.methods.reference`, thesis 2.5 and 5.5), as it is. With
    `mission.options.min_coverage`, the cheapest plan that meets it
    (`planner.methods.coverage_target`)."""
    o = mission.options
    if o.end_xy is not None and o.home_xy is None:
        raise PlanningError("planner.end is a landing point after a take-off from planner.home")
    mission = resolve_turns(mission)
    o = mission.options
    if o.turns == "continuous":
        check_continuous(mission)
    if mission.options.method != "thesis":
        if o.end_xy is not None or o.free_end:
            raise PlanningError(f"planner.end is not planned by the {o.method} method")
        try:
            return plan_reference(mission)
        except ValueError as e:
            raise PlanningError(str(e)) from None
    return plan_for_coverage(mission, plan_method)


def resolve_turns(mission: Mission) -> Mission:
    """The mission with `PlannerOptions.turns` "auto" resolved as `plan` resolves it: continuous
    where `continuous_blocker` has no objection, else Dubins (other values as they are)."""
    o = mission.options
    if o.turns != "auto":
        return mission
    turns = "dubins" if continuous_blocker(mission) else "continuous"
    return dataclasses.replace(mission, options=dataclasses.replace(o, turns=turns))


def continuous_blocker(mission: Mission) -> str | None:
    """Why continuous-curvature turns are not planned for this mission (None: they are): they
    need the thesis's method and no headland turns; any field (convex, or by the cellular planner
    with holes, keep-outs and terrain) in still air or a planning wind
    (`planner.curves.cc_trochoid`; the cellular planner refuses keep-outs in a wind)."""
    o = mission.options
    if o.method != "thesis":
        return f"planner.turns: continuous is not planned by the {o.method} method"
    if mission.obstacles and o.headlands != "never":
        return (
            "planner.turns: continuous does not plan headland turns yet (give planner.headlands: "
            "never)"
        )
    return None


def check_continuous(mission: Mission) -> None:
    """PlanningError unless continuous-curvature turns are planned for this mission
    (`continuous_blocker`)."""
    why = continuous_blocker(mission)
    if why is not None:
        raise PlanningError(why)


def plan_method(mission: Mission) -> CoveragePlan:
    """One plan by the thesis's method for the mission's field, at its penalty_k."""
    # --- fields (issue 9): non-convex fields, holes and terrain go to the cellular planner
    if not mission.is_simple_convex():
        return plan_cells(mission)
    return plan_convex(mission)
