"""The maneuver model of a tour: still air (Dubins paths) or a steady wind (trochoids).

The tour kernel (`planner.tour.build`) and the convex method ask the model of the mission
(`maneuver_model`) for the maneuvers' costs, their flown primitives, the altitude profile and
the plan's cost, instead of branching on the wind:

- `StillAir`: shortest Dubins paths (thesis 4.2, `planner.tour.still_air`), or continuous-
  curvature ones with `PlannerOptions.turns` "continuous" (`planner.curves.ccturns`), costs
  are lengths,
  the plan's cost is the 3D length plus k times the coverage lost (thesis eq. 4.7).
- `SteadyWind`: minimum-time paths planned air-relative, whose ground tracks are trochoids
  (McGee and Hedrick 2005; Techy and Woolsey 2009; `planner.tour.wind`), of Dubins or, with
  "continuous", of continuous-curvature words (`planner.curves.cc_trochoid`), costs are times
  as air-relative distance V t, climb limits relative to the air.

Each method calls exactly the functions the kernel called before, so plans are unchanged.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from planner.curves.trajectory import Primitive, Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.geometry.segments import Segments
from planner.mission import Mission
from planner.result import PlannedSegment
from planner.tour import still_air, wind
from planner.tour.costs import lifted_costs
from planner.tour.nodes import Nodes, depot_ends
from planner.tour.profile import PROFILE_STEP_M, tour_profile


class ManeuverModel(Protocol):
    """How the maneuvers of one mission are flown and priced (the tour kernel's questions)."""

    #: the planning wind (m/s, ENU): (0, 0) in still air
    wind_enu_mps: tuple[float, float]

    def check(self) -> None:
        """ValueError when the mission cannot be flown in this model (e.g. too much wind)."""

    def cost_matrix(self, seg: Segments, nodes: Nodes) -> tuple[np.ndarray, tuple | None]:
        """Costs between all node exits and entries (and a home), and the home headings."""

    def obstacle_costs(
        self, seg: Segments, cost: np.ndarray, obst: ObstacleField, nodes: Nodes, refine
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The costs with the maneuvers lifted over the obstacles, and the Dubins words chosen
        (None: the shortest everywhere)."""

    def primitives(
        self, nodes: Nodes, a_pose, b_pose, run_out: bool, run_in: bool, index: int, word
    ) -> tuple[str, list[Primitive]]:
        """The flown maneuver from exit pose a to entry pose b: (word, primitives)."""

    def tour_profile(self, flat: Trajectory, obst: ObstacleField) -> tuple[np.ndarray, ...]:
        """The tour's lowest altitude profile over the obstacles: knots (s_m, z_m)."""

    def plan_cost(
        self, length_3d_m: float, lost_m: float, time_s: float, segs: list[PlannedSegment], yaw
    ) -> float:
        """`CoveragePlan.cost_m` of a tour."""

    def back_and_forth_costs(self, yaws_rad: np.ndarray) -> np.ndarray:
        """The quick back-and-forth cost of every direction (ranks the sweep directions)."""


class StillAir:
    """Still air: Dubins maneuvers, costs as lengths (thesis chapter 4)."""

    wind_enu_mps = (0.0, 0.0)

    def __init__(self, mission: Mission) -> None:
        self.mission = mission

    def check(self) -> None:
        return None

    def cost_matrix(self, seg: Segments, nodes: Nodes) -> tuple[np.ndarray, tuple | None]:
        m = self.mission
        depot = depot_ends(m) if m.options.has_depot else None
        return still_air.cost_matrix_2d(
            seg,
            m.airframe.turn_radius_m,
            m.options.home_xy,
            m.options.run_in_m,
            depot=depot,
            sigma_1pm2=still_air.turn_sharpness(m),
        )

    def obstacle_costs(self, seg, cost, obst, nodes, refine):
        if refine is not None:  # headland: maneuvers inside the airspace
            return refine(self.mission, seg, cost, obst)
        return lifted_costs(self.mission, seg, cost, obst), None

    def primitives(self, nodes, a_pose, b_pose, run_out, run_in, index, word):
        r = self.mission.airframe.turn_radius_m
        sigma = still_air.turn_sharpness(self.mission)
        return still_air.maneuver_primitives(
            nodes, a_pose, b_pose, r, run_out, run_in, index, word=word, sigma_1pm2=sigma
        )

    def tour_profile(self, flat, obst):
        return tour_profile(flat, obst, self.mission)

    def plan_cost(self, length_3d_m, lost_m, time_s, segs, yaw):
        return float(length_3d_m + self.mission.options.penalty_k * lost_m)

    def back_and_forth_costs(self, yaws_rad):
        m = self.mission
        return still_air.back_and_forth_lengths_2d(m, [float(a) for a in yaws_rad])


class SteadyWind:
    """A steady wind: trochoidal maneuvers, costs as air-relative times V t (planner.tour.wind)."""

    def __init__(self, mission: Mission, wind_enu_mps: tuple[float, float]) -> None:
        self.mission = mission
        self.wind_enu_mps = wind_enu_mps

    def check(self) -> None:
        wind.check_mission(self.mission)

    def cost_matrix(self, seg, nodes):
        return wind.cost_matrix(seg, self.mission, nodes)

    def obstacle_costs(self, seg, cost, obst, nodes, refine):
        # `refine` (headland's words) is a still-air refinement: headland plans its inside
        # turns in a still-air mission, so it never reaches this model
        return wind.lifted_costs(self.mission, seg, cost, obst, nodes), None

    def primitives(self, nodes, a_pose, b_pose, run_out, run_in, index, word):
        word, prims, _ = wind.maneuver_primitives(
            self.mission, nodes, a_pose, b_pose, run_out, run_in, index
        )
        return word, prims

    def tour_profile(self, flat, obst):
        # climb limits relative to the air
        step = min(self.mission.options.sample_step_m, PROFILE_STEP_M)
        return wind.tour_profile(flat, obst, self.mission, step)

    def plan_cost(self, length_3d_m, lost_m, time_s, segs, yaw):
        return wind.plan_cost(time_s, segs, yaw, self.mission)

    def back_and_forth_costs(self, yaws_rad):
        return wind.back_and_forth_costs(self.mission, yaws_rad)


def maneuver_model(mission: Mission) -> StillAir | SteadyWind:
    """The mission's model: `SteadyWind` when its planning wind is not zero, else `StillAir`."""
    w = wind.planning_wind(mission)
    return StillAir(mission) if w is None else SteadyWind(mission, w)
