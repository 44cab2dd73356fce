"""What the planner returns: the coverage plan and its parts, and the planning error.

`CoveragePlan` is a planned tour (thesis chapter 4): the covering segments in flying order
(`PlannedSegment`), the maneuvers between them (`PlannedManeuver`, thesis 4.2-4.4), the
trajectory with its altitude profile, the route solver's report (`SolverInfo`, thesis 4.5) and
one `DirectionResult` per sweep direction planned (thesis 4.1, 4.6). Plain data, no planning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.curves.trajectory import Trajectory
from planner.mission import Mission


class PlanningError(ValueError):
    """The mission cannot be planned (one-line reason)."""


@dataclass(frozen=True)
class PlannedSegment:
    """A covering segment in flying order: `index` is its position across the field."""

    index: int
    reversed: bool
    start_xyz: tuple[float, float, float]
    end_xyz: tuple[float, float, float]
    length_m: float
    covered_length_m: float
    # Over terrain: the stretches of the pass the profile flies above the camera's altitude band
    # (from_m, to_m along the pass in the flying direction, the largest height above the
    # coverage altitude there, m): where slopes beyond the climb and dive limits or the
    # pull-up arcs made the plan leave the band (`planner.methods.terrain_profile`).
    above_band: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class PlannedManeuver:
    """The maneuver after covering segment `from_segment` (-1: from home) to `to_segment`."""

    from_segment: int
    to_segment: int
    word: str
    length_m: float
    length_3d_m: float
    lifted: bool
    max_alt_m: float
    cost_m: float
    time_s: float = math.nan  # flight time at cruise airspeed (in the planning wind)


@dataclass(frozen=True)
class SolverInfo:
    name: str
    runs: int
    seed: int
    cost_m: float
    back_and_forth_cost_m: float
    chosen: str  # "solver" | "back_and_forth"


@dataclass(frozen=True)
class DirectionResult:
    yaw_rad: float
    n_segments: int
    length_m: float
    cost_m: float
    covered_fraction: float
    time_s: float = math.nan


@dataclass(frozen=True)
class CoveragePlan:
    """A planned tour. Lengths are 3D (along the slopes) unless named `_2d`."""

    mission: Mission
    yaw_rad: float
    spacing_m: float
    segments: tuple[PlannedSegment, ...]
    maneuvers: tuple[PlannedManeuver, ...]
    trajectory: Trajectory
    length_m: float
    length_2d_m: float
    cost_m: float
    solver: SolverInfo
    directions: tuple[DirectionResult, ...]
    # headland: per blocked side, turn outside or inside (planner.methods.headland.HeadlandInfo)
    headlands: object = None
    # --- wind (issue 12): flight time at cruise airspeed in the planning wind, and that wind.
    # With wind, cost_m is a time expressed as air-relative distance V t (planner.tour.wind).
    time_s: float = math.nan
    wind_enu_mps: tuple[float, float] = (0.0, 0.0)

    @property
    def covered_fraction(self) -> float:
        """Covered share of the segments' total length (the planner's own estimate)."""
        total = sum(s.length_m for s in self.segments)
        return sum(s.covered_length_m for s in self.segments) / total if total > 0 else 0.0
