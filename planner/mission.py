"""Planner inputs: the mission in SI units and a local ENU frame (x east, y north, z up).

Everything the planner needs, and nothing of the simulator. Built from a validated scenario
(`sim.scenario.load_scenario`) or directly in code and tests.

Frames and units: metres, radians; yaw is counter-clockwise from +x (east). Altitudes are above
the ground: the flat plane z = 0, or, when `Mission.terrain` is given, the terrain under the
aircraft (`planner.geometry.terrain.Terrain`, heights in the ENU frame, z = 0 at the origin).

Fields may be non-convex and have holes (`Mission.holes`): a hole is a barn (an obstacle inside
the field with a height, flown over or around) or a keep-out zone (never entered, at any
height); `planner.plan.plan` sends such missions to `planner.methods.cells.plan_cells`
(boustrophedon
cellular decomposition, Choset 2000).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np


@dataclass(frozen=True)
class Airframe:
    """The limits of the aircraft that the plan must respect (Dubins airplane, Owen et al. 2014)."""

    turn_radius_m: float
    max_climb_rad: float
    max_dive_rad: float
    cruise_airspeed_mps: float = 17.0
    bank_max_rad: float = math.radians(45.0)
    # Radius of the pull-up and push-over arcs in the vertical plane
    # (planner.curves.lift.round_profile);
    # 0 is the thesis's model, where the flight-path angle may jump.
    pull_up_radius_m: float = 0.0
    # Largest load factor (lift / weight, in g) a turn and a pull-up may combine to
    # (planner.curves.load_factor); 0 is no limit (the thesis's model).
    load_factor_max: float = 0.0
    # Body pitch in level cruise (the trim angle of attack); the planned camera frames add it.
    cruise_pitch_rad: float = 0.0
    # The fastest roll the planner may ask for: the sharpness of the continuous-curvature turns
    # (`PlannerOptions.turns`, planner.curves.ccturns.sharpness_1pm2); the X8's measured limit.
    roll_rate_max_rad_s: float = math.radians(45.0)


@dataclass(frozen=True)
class CameraSpec:
    """A down-looking pinhole camera.

    `fov_x_rad` is across track (the swath direction), `fov_y_rad` along track. `tilt_*` are
    fixed mounting offsets of the camera from straight down, in the body frame.
    """

    fov_x_rad: float
    fov_y_rad: float
    side_overlap: float = 0.0
    tilt_roll_rad: float = 0.0
    tilt_pitch_rad: float = 0.0

    def swath_m(self, altitude_m: float) -> float:
        """Spacing between parallel passes: w = 2 h tan(fov/2) (1 - overlap).

        The thesis's eq. 3.1 writes r = 2 z sin(alpha/2), which is the chord of a sphere, not the
        width of a flat footprint; tan is the physically right form for a pinhole over flat ground.
        """
        return 2.0 * altitude_m * math.tan(self.fov_x_rad / 2.0) * (1.0 - self.side_overlap)


@dataclass(frozen=True)
class Obstacle:
    """A vertical prism: a polygon footprint (ENU metres) with a height above ground."""

    polygon_xy: tuple[tuple[float, float], ...]
    height_m: float
    name: str = ""


@dataclass(frozen=True)
class Hole:
    """A hole in the field (ENU metres, inside the field's outer ring), not to be covered.

    keep_out True: a zone the planned path never enters, at any height (its `height_m` is
    ignored). Otherwise a barn: an obstacle of `height_m` above its own ground, which the tour
    is lifted over (when its top plus clearance reaches the coverage altitude) or goes around.
    """

    polygon_xy: tuple[tuple[float, float], ...]
    height_m: float = 0.0
    keep_out: bool = False
    name: str = ""


Direction = Literal["auto", "edges"] | float
# PlannerOptions.method: the proposed method (chapter 4) or the reference of 2.5 / 5.5.
PLANNER_METHODS = ("thesis", "reference", "reference_loops")
# PlannerOptions.turns: Dubins's turns (curvature jumps, the thesis), continuous-curvature ones,
# or "auto": continuous where the planner builds them (`planner.plan.continuous_blocker`), else
# Dubins.
TURN_MODELS = ("dubins", "continuous", "auto")


@dataclass(frozen=True)
class PlannerOptions:
    """How to plan.

    direction: "auto" (fewest segments over the polygon-edge directions, thesis 4.1), "edges"
    (plan every edge direction and keep the cheapest tour, thesis 4.6) or a fixed yaw in radians.
    solver: "auto" | "lkh" | "ortools" (see planner.routing.solvers). runs / seed / time_limit_s go
    to
    the solver. home: where an open tour starts and ends; None means a closed tour (thesis).
    run_in_m: a straight flown before and after every covering segment, outside the field, so
    that the aircraft is level (its camera usable) over the whole segment; 0 is the thesis's
    pattern (turns start at the field's edge).
    headlands: per blocked side (obstacles too tall to turn over at coverage altitude), "auto"
    chooses by cost between turning outside (lifted over the obstacles, the thesis) and turning
    inside over a headland strip covered by its own passes (planner.methods.headland); "never" is
    the
    thesis's method, "always" turns inside at every blocked side. headland_margin_m: how far
    headland turns keep from the obstacles' clearance volumes (room for the flown path to
    overshoot; in wind it overshoots more, see reports/thesis/headland.md).
    method: "thesis" (this planner, thesis chapter 4), "reference" (boustrophedon with sharp
    corners over the field reduced by the turning radius on its obstacle sides, thesis 2.5 and
    5.5) or "reference_loops" (the same with a Dubins loop at each segment end); see
    planner.methods.reference.
    wind_enu_mps: the planning wind, the air's velocity (east, north) in m/s; (0, 0) plans in
    still air (thesis), anything else plans the turns air-relative (planner.tour.wind).
    tracking_margin_v_m: height the plan keeps above the clearance volume, for the aircraft's
    altitude tracking error (the planner lifts to obstacle top + clearance_v_m + this; the
    clearance volume itself, what flights are judged by, stays clearance_v_m).
    coverage_band_m: how far above the coverage altitude a covering segment still counts as
    covered (the camera's altitude band): the lost length of eq. 4.7 is what is flown higher.
    0 is the thesis (any climb inside a segment loses it). coverage_max_tilt_rad: the camera's
    tilt limit; where a climb or dive pitches the body (flight-path angle + the airframe's
    cruise pitch) beyond it, the length counts as lost too, whatever the altitude. None: no
    tilt limit (the thesis).
    min_coverage: the planned coverage (`CoveragePlan.covered_fraction`) the plan must reach
    (issue 21): `planner.plan.plan` raises penalty_k from its value, which stays the exchange
    rate between path and coverage among the plans that meet it, until the plan does (so
    lifting, prolonging, headland turns and direction are chosen for the coverage), or raises
    a `PlanningError` naming the best coverage reachable and what blocks the rest. None: no
    target, penalty_k alone decides (the thesis, and the default of code that builds a Mission
    itself; scenarios default to 0.99, see scenarios/README.md).
    end_xy: where an open tour from `home_xy` ends (a landing point apart from home; needs
    home_xy); None: back at home. free_end: the tour ends at the exit of its last pass (an open
    tour for comparison with planners that report one); without home_xy it starts free too, at
    its first pass (`has_depot`, `planner.tour.nodes.depot_ends`).
    turns: "dubins" (the thesis: arcs entered and left with a step of curvature) or
    "continuous" (every change of curvature a clothoid at the sharpness of the airframe's roll
    rate, planner.curves.ccturns; still air, the thesis's method, no headland turns) or "auto"
    (continuous where those hold, else Dubins; the plan's mission says which).
    """

    direction: Direction = "auto"
    solver: str = "auto"
    runs: int = 5
    seed: int = 1
    time_limit_s: float = 3.0
    home_xy: tuple[float, float] | None = None
    penalty_k: float = 1.0
    clearance_h_m: float = 5.0
    clearance_v_m: float = 5.0
    sample_step_m: float = 1.0
    run_in_m: float = 0.0
    headlands: str = "auto"  # "auto" | "never" | "always" (planner.methods.headland)
    headland_margin_m: float = 5.0  # headland turns keep this far inside the field's airspace
    method: str = "thesis"
    wind_enu_mps: tuple[float, float] = (0.0, 0.0)
    tracking_margin_v_m: float = 0.0
    coverage_band_m: float = 0.0
    coverage_max_tilt_rad: float | None = None
    min_coverage: float | None = None
    end_xy: tuple[float, float] | None = None
    free_end: bool = False
    turns: str = "dubins"

    @property
    def has_depot(self) -> bool:
        """True when the tour is open: it starts at home, ends at `end_xy`, or is free at an end
        (node 2n of the GTSP, a one-node cluster); False for the thesis's closed tour."""
        return self.home_xy is not None or self.end_xy is not None or self.free_end

    @property
    def plan_clearance_v_m(self) -> float:
        """The vertical clearance the planner lifts to: clearance_v_m + tracking_margin_v_m."""
        return self.clearance_v_m + self.tracking_margin_v_m


@dataclass(frozen=True)
class Mission:
    """A planning problem: field, obstacles around it, airframe, spacing and altitude."""

    field_xy: tuple[tuple[float, float], ...]
    airframe: Airframe
    swath_m: float
    coverage_alt_m: float
    obstacles: tuple[Obstacle, ...] = ()
    options: PlannerOptions = field(default_factory=PlannerOptions)
    holes: tuple[Hole, ...] = ()
    terrain: Any = (
        None  # planner.geometry.terrain.Terrain | None (Any: no import cycle, no numpy eq)
    )

    def coverage_slopes(self) -> tuple[float, float] | None:
        """(climb, dive) ground slopes beyond which a covering segment is lost to the camera's
        tilt limit: tan(tilt - cruise pitch) up, tan(tilt + cruise pitch) down; None without a
        tilt limit."""
        tilt = self.options.coverage_max_tilt_rad
        if tilt is None:
            return None
        pitch = self.airframe.cruise_pitch_rad
        up = math.tan(tilt - pitch) if tilt - pitch > 0.0 else 0.0
        return up, math.tan(min(tilt + pitch, math.radians(89.0)))

    def field_array(self) -> np.ndarray:
        """Field vertices as an (N, 2) float array, counter-clockwise, not repeating the first."""
        return np.asarray(self.field_xy, dtype=float)

    def is_simple_convex(self) -> bool:
        """True for a convex field without holes and without terrain (the thesis's case)."""
        if self.holes or self.terrain is not None:
            return False
        xy = self.field_array()
        e_in = xy - np.roll(xy, 1, axis=0)
        e_out = np.roll(xy, -1, axis=0) - xy
        cross = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
        scale = np.hypot(*e_in.T) * np.hypot(*e_out.T)
        area2 = float(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))
        sense = 1.0 if area2 >= 0.0 else -1.0
        return bool(np.all(sense * cross >= -1e-9 * scale))
