"""The scenario schema: the known keys of each section of a scenario file.

Every section's keys are listed here, in the order the messages list them ("expected one of:
..."); `sim.scenario.sections.check_keys` refuses unknown, duplicate and misplaced keys
everywhere before any value is judged. The schema is documented key by key in
``scenarios/README.md`` (a test checks that every key here is). The aircraft's limits.yaml keys
are `sim.scenario.limits.LIMIT_KEYS`. No equation is implemented here.
"""

from __future__ import annotations

__all__ = [
    "AIRCRAFT_KEYS",
    "AREA_KEYS",
    "CAMERA_KEYS",
    "CLEARANCE_KEYS",
    "EVAL_KEYS",
    "EXPECT_BOUNDS",
    "FAULT_KEYS",
    "FAULT_SUBKEYS",
    "HOLE_KEYS",
    "OBSTACLE_KEYS",
    "ORIGIN_KEYS",
    "PLANNER_KEYS",
    "PLANNER_WIND_KEYS",
    "SIM_KEYS",
    "TERRAIN_KEYS",
    "TOP_KEYS",
    "WIND_KEYS",
]

TOP_KEYS = (
    "name",
    "seed",
    "aircraft",
    "area",
    "coverage_altitude_m",
    "camera",
    "planner",
    "obstacles",
    "clearance",
    "wind",
    "sim",
    "evaluation",
    "origin",
    "expect",
    "faults",
    "terrain",
    "start_time",
)
AIRCRAFT_KEYS = (
    "model",
    "turn_radius_m",
    "max_climb_deg",
    "max_dive_deg",
    "cruise_airspeed_mps",
    "bank_max_deg",
    "pull_up_radius_m",
    "cruise_pitch_deg",
    "load_factor_max",
)
CAMERA_KEYS = (
    "swath_m",
    "fov_deg",
    "fov_along_deg",
    "side_overlap",
    "tilt_roll_deg",
    "tilt_pitch_deg",
    "trigger_interval_s",
    "trigger_distance_m",
    "trigger_mode",
)
PLANNER_KEYS = (
    "direction",
    "solver",
    "runs",
    "seed",
    "time_limit_s",
    "home",
    "home_lonlat",
    "end",
    "penalty_k",
    "min_coverage",
    "sample_step_m",
    "run_in_m",
    "coverage_band_m",
    "coverage_max_tilt_deg",
    "headlands",
    "headland_margin_m",
    "method",
    "turns",
    "wind",
)
PLANNER_WIND_KEYS = ("speed_mps", "from_deg")
OBSTACLE_KEYS = ("name", "polygon", "polygon_lonlat", "file", "height_m")
AREA_KEYS = ("polygon", "polygon_lonlat", "file", "holes")
HOLE_KEYS = ("name", "polygon", "polygon_lonlat", "height_m", "keep_out")
TERRAIN_KEYS = ("file", "step_m")
CLEARANCE_KEYS = ("horizontal_m", "vertical_m", "tracking_margin_m")
WIND_KEYS = ("speed_mps", "from_deg", "turbulence")
SIM_KEYS = ("rate_hz", "guidance_rate_hz", "timeout_s")
EVAL_KEYS = ("resolution_m", "altitude_band_m", "max_tilt_deg")
ORIGIN_KEYS = ("lat_deg", "lon_deg", "alt_m")
FAULT_KEYS = ("gps", "airspeed", "gust", "motor")
# faults.<kind>: the keys of each kind of fault (`sim.flight.faults`)
FAULT_SUBKEYS = {
    "gps": ("noise_m", "vertical_noise_m", "velocity_noise_mps", "correlation_s"),
    "airspeed": ("bias_mps", "noise_mps"),
    "gust": ("at_s", "duration_s", "speed_mps", "from_deg", "up_mps"),
    "motor": ("fails_at_s",),
}
# expect: the regression thresholds a scenario may give, and the range of each
EXPECT_BOUNDS: dict[str, dict[str, float]] = {
    "min_flown_coverage": {"ge": 0.0, "le": 1.0},
    "min_planned_coverage": {"ge": 0.0, "le": 1.0},
    "max_xtrack_rms_m": {"ge": 0.0},
    "max_xtrack_max_m": {"ge": 0.0},
    "min_clearance_m": {},
}
