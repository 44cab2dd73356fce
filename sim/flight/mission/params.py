"""ArduPlane's parameters that decide how a mission is flown, by their ArduPlane 4.5 names.

The names, units and defaults follow ArduPilot's published parameter documentation
(ardupilot.org/plane/docs/parameters.html; AP_L1_Control's, AP_TECS's, AP_Camera's and
ArduPlane's own parameter tables): NAVL1_PERIOD 20 s, NAVL1_DAMPING 0.75, NAVL1_XTRACK_I 0.02;
WP_RADIUS 90 m, WP_LOITER_RAD 60 m; ROLL_LIMIT_DEG 45, PTCH_LIM_MAX_DEG 20, PTCH_LIM_MIN_DEG
-25; TECS_CLMB_MAX 5 m/s, TECS_SINK_MIN 2 m/s, TECS_SINK_MAX 5 m/s, TECS_TIME_CONST 5 s,
TECS_SPDWEIGHT 1; RLL2SRV_TCONST 0.5 s (the roll controller's time constant); CAM_MAX_ROLL 0
(no limit), CAM1_INTRVAL_MIN 0 s; AP_Terrain's TERRAIN_ENABLE 1 ("enable terrain data ... stored
on the SD card ... requested from the ground station"), TERRAIN_SPACING 100 m ("distance between
terrain grid points"), and ArduPlane's TERRAIN_LOOKAHD 2000 m ("how far ahead the terrain
following code looks ... will never extend beyond the next waypoint when in AUTO mode") and
TERRAIN_FOLLOW 0 (a bitmask of the modes that hold height above terrain; "this option does not
affect mission items, which have a per-waypoint flag", MAV_FRAME_GLOBAL_TERRAIN_ALT). The
TERRAIN_ ones are written only for a terrain-relative mission (`as_mapping(terrain=True)`).
TECS's damping and integrator gains (TECS_THR_DAMP,
TECS_INTEG_GAIN, TECS_PTCH_DAMP) are not here: our TECS normalises its gains differently, so
a number under those names would claim what was not verified; the X8's own tuning is flown.
The airframe's own numbers (AIRSPEED_CRUISE, AIRSPEED_MIN,
AIRSPEED_MAX, TRIM_THROTTLE) have no sensible universal default: `ArduPlaneParams.for_airframe`
takes them from the aircraft we fly.

`ArduPlaneParams` is a frozen record of those numbers; `from_mapping` reads a parameter file's
{NAME: value} (unknown names are returned for a warning, never guessed), `as_mapping` writes
them back. `sim.flight.mission.autopilot` turns them into the laws' parameters.
Units: as ArduPlane's (degrees where the name says DEG or the docs say deg, m, m/s, s, percent).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace

# name -> (field, lower bound, upper bound): the documented ranges, widened where ArduPlane
# accepts more; a value outside is refused, not clipped.
PARAM_FIELDS: dict[str, tuple[str, float, float]] = {
    "NAVL1_PERIOD": ("navl1_period_s", 1.0, 60.0),
    "NAVL1_DAMPING": ("navl1_damping", 0.6, 1.0),
    "NAVL1_XTRACK_I": ("navl1_xtrack_i", 0.0, 0.1),
    "WP_RADIUS": ("wp_radius_m", 1.0, 32767.0),
    "WP_MAX_RADIUS": ("wp_max_radius_m", 0.0, 32767.0),
    "WP_LOITER_RAD": ("wp_loiter_rad_m", -32767.0, 32767.0),
    "ROLL_LIMIT_DEG": ("roll_limit_deg", 0.0, 90.0),
    "PTCH_LIM_MAX_DEG": ("ptch_lim_max_deg", 0.0, 90.0),
    "PTCH_LIM_MIN_DEG": ("ptch_lim_min_deg", -90.0, 0.0),
    "AIRSPEED_CRUISE": ("airspeed_cruise_mps", 1.0, 100.0),
    "AIRSPEED_MIN": ("airspeed_min_mps", 1.0, 100.0),
    "AIRSPEED_MAX": ("airspeed_max_mps", 1.0, 100.0),
    "TRIM_THROTTLE": ("trim_throttle_pct", 0.0, 100.0),
    "THR_MAX": ("thr_max_pct", 0.0, 100.0),
    "THR_MIN": ("thr_min_pct", -100.0, 100.0),
    "TECS_CLMB_MAX": ("tecs_clmb_max_mps", 0.1, 20.0),
    "TECS_SINK_MIN": ("tecs_sink_min_mps", 0.1, 10.0),
    "TECS_SINK_MAX": ("tecs_sink_max_mps", 0.0, 20.0),
    "TECS_TIME_CONST": ("tecs_time_const_s", 1.0, 10.0),
    "TECS_SPDWEIGHT": ("tecs_spdweight", 0.0, 2.0),
    "RLL2SRV_TCONST": ("rll2srv_tconst_s", 0.2, 1.0),
    "CAM_MAX_ROLL": ("cam_max_roll_deg", 0.0, 180.0),
    "CAM1_INTRVAL_MIN": ("cam_interval_min_s", 0.0, 10.0),
    "TERRAIN_ENABLE": ("terrain_enable", 0.0, 1.0),
    "TERRAIN_SPACING": ("terrain_spacing_m", 1.0, 1000.0),
    "TERRAIN_LOOKAHD": ("terrain_lookahd_m", 0.0, 10000.0),
    "TERRAIN_FOLLOW": ("terrain_follow", 0.0, 8191.0),
}
TERRAIN_PARAMS = ("TERRAIN_ENABLE", "TERRAIN_SPACING", "TERRAIN_LOOKAHD", "TERRAIN_FOLLOW")


@dataclass(frozen=True)
class ArduPlaneParams:
    """The mission-relevant parameters; each field's unit is in its name (see PARAM_FIELDS for
    the ArduPlane name of each). Defaults are ArduPlane's, except the airframe's numbers, which
    are the JSBSim X8's (`for_airframe` sets them from a planner Airframe)."""

    navl1_period_s: float = 20.0
    navl1_damping: float = 0.75
    navl1_xtrack_i: float = 0.02
    wp_radius_m: float = 90.0
    wp_max_radius_m: float = 0.0
    wp_loiter_rad_m: float = 60.0
    roll_limit_deg: float = 45.0
    ptch_lim_max_deg: float = 20.0
    ptch_lim_min_deg: float = -25.0
    airspeed_cruise_mps: float = 17.0
    airspeed_min_mps: float = 12.0
    airspeed_max_mps: float = 24.0
    trim_throttle_pct: float = 58.0
    thr_max_pct: float = 100.0
    thr_min_pct: float = 0.0
    tecs_clmb_max_mps: float = 5.0
    tecs_sink_min_mps: float = 2.0
    tecs_sink_max_mps: float = 5.0
    tecs_time_const_s: float = 5.0
    tecs_spdweight: float = 1.0
    rll2srv_tconst_s: float = 0.5
    cam_max_roll_deg: float = 0.0
    cam_interval_min_s: float = 0.0
    terrain_enable: float = 1.0
    terrain_spacing_m: float = 100.0
    terrain_lookahd_m: float = 2000.0
    terrain_follow: float = 0.0

    def __post_init__(self) -> None:
        for name, (fld, lo, hi) in PARAM_FIELDS.items():
            v = getattr(self, fld)
            if not (isinstance(v, int | float) and math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{name} must be a number in [{lo:g}, {hi:g}], got {v!r}")
        if not self.airspeed_min_mps <= self.airspeed_cruise_mps <= self.airspeed_max_mps:
            raise ValueError(
                "AIRSPEED_CRUISE must lie between AIRSPEED_MIN and AIRSPEED_MAX, got "
                f"{self.airspeed_cruise_mps:g} outside [{self.airspeed_min_mps:g}, "
                f"{self.airspeed_max_mps:g}]"
            )
        if self.thr_min_pct >= self.thr_max_pct:
            raise ValueError("THR_MIN must be below THR_MAX")
        for name in ("TERRAIN_ENABLE", "TERRAIN_FOLLOW"):
            if getattr(self, PARAM_FIELDS[name][0]) % 1.0 != 0.0:
                raise ValueError(f"{name} must be a whole number")

    @property
    def navl1_distance_factor_s(self) -> float:
        """L1 distance per metre/second of ground speed: damping * period / pi (AP_L1_Control)."""
        return self.navl1_damping * self.navl1_period_s / math.pi

    def as_mapping(self, terrain: bool = False) -> dict[str, float]:
        """{ArduPlane name: value}, in PARAM_FIELDS order; the TERRAIN_ parameters only with
        `terrain` (a mission with terrain-relative waypoints: the others leave them as the
        vehicle has them)."""
        return {
            name: float(getattr(self, fld))
            for name, (fld, _, _) in PARAM_FIELDS.items()
            if terrain or name not in TERRAIN_PARAMS
        }

    @classmethod
    def from_mapping(
        cls, values: Mapping[str, float], base: ArduPlaneParams | None = None
    ) -> tuple[ArduPlaneParams, tuple[str, ...]]:
        """`base` (default: ArduPlane's defaults) with the known names of `values` set; returns
        the record and the names it does not model (sorted), for the caller's warning."""
        known = {name: fld for name, (fld, _, _) in PARAM_FIELDS.items()}
        changes = {known[k]: float(v) for k, v in values.items() if k in known}
        unknown = tuple(sorted(k for k in values if k not in known))
        return replace(base or cls(), **changes), unknown

    @classmethod
    def for_airframe(
        cls,
        cruise_airspeed_mps: float,
        stall_airspeed_mps: float,
        trim_throttle_norm: float,
        base: ArduPlaneParams | None = None,
    ) -> ArduPlaneParams:
        """`base` (ArduPlane's defaults) with an airframe's cruise speed, a minimum airspeed 20 %
        above its stall speed (ArduPlane's guidance for AIRSPEED_MIN) and its trim throttle."""
        b = base or cls()
        v_min = min(1.2 * stall_airspeed_mps, cruise_airspeed_mps)
        return replace(
            b,
            airspeed_cruise_mps=float(cruise_airspeed_mps),
            airspeed_min_mps=float(v_min),
            airspeed_max_mps=float(max(b.airspeed_max_mps, cruise_airspeed_mps)),
            trim_throttle_pct=float(100.0 * trim_throttle_norm),
        )


FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(ArduPlaneParams))


# The navigation tuning the exported missions are verified with (reports/mission.md measures
# it against ArduPlane's defaults): a short L1 period, so that L1 = 1.0 x 6 x 17 / pi = 32 m at
# the X8's 17 m/s is below the planned turn radius and the chords of an arc are followed
# rather than cut; WP_RADIUS above that L1, so that every waypoint switches at ArduPlane's
# turn distance (L1 scaled by the turn angle, a lead into each chord); the roll limit and the
# roll controller's time constant at ArduPlane's defaults.
EXPORT_NAVL1_PERIOD_S = 6.0
# 1.0, the top of ArduPilot's documented range (0.6 to 1.0): at 0.75 the X8 left each turn
# with a roll oscillation of about 3 s that lasted the whole of a 300 m pass (docs/mission.md)
EXPORT_NAVL1_DAMPING = 1.0
EXPORT_WP_RADIUS_M = 40.0
EXPORT_TECS_TIME_CONST_S = 3.0  # the X8's own TECS tuning (sim.flight.autopilot.x8)
# AP_Terrain's grid for terrain-relative missions: 30 m, the SRTM1 resolution ArduPilot's docs
# name ("30 meter data available in the SRTM database"; terrain.ardupilot.org offers 30 m and
# 100 m grids). At the default 100 m a hill of the terrain set (sigma 140 m) is cut by up to
# h'' s^2 / 8, about 3 m on the 45 m hill, more than the camera's band.
EXPORT_TERRAIN_SPACING_M = 30.0
TERRAIN_TECS_SPDWEIGHT = 0.0  # a survey over terrain: pitch holds the height (`exported_params`)


def exported_params(
    cruise_airspeed_mps: float,
    stall_airspeed_mps: float,
    trim_throttle_norm: float,
    climb_max_rad: float = math.radians(30.0),
    dive_max_rad: float = math.radians(30.0),
    terrain: bool = False,
) -> ArduPlaneParams:
    """The parameters an exported mission is verified with, for an airframe: ArduPlane's defaults
    with the airframe's speeds and trim, NAVL1_PERIOD 6 s, NAVL1_DAMPING 1.0, WP_RADIUS 40
    m, TECS_TIME_CONST 3 s (the X8's tuning), TERRAIN_SPACING 30 m (written only with
    terrain-relative waypoints), and climb and sink rate limits that allow the
    plan's climb and dive angles at cruise speed (TECS_CLMB_MAX = V sin(climb) rounded up to
    0.1 m/s: ArduPlane's default 5 m/s would cut a 30 degree climb over an obstacle to 17
    degrees), the pitch limits 10 degrees beyond them. `terrain` (a survey over terrain):
    TECS_SPDWEIGHT 0, height first (AP_TECS: "setting it to 0.0 will cause the pitch control to
    control height and ignore speed errors. This will normally improve height accuracy but give
    larger airspeed errors"): at 1 the X8 at idle descends a 10 degree slope at about 7 degrees
    and leaves the camera's band on every hill (reports/terrain_mission.md)."""
    base = ArduPlaneParams.for_airframe(cruise_airspeed_mps, stall_airspeed_mps, trim_throttle_norm)
    v = cruise_airspeed_mps
    return replace(
        base,
        navl1_period_s=EXPORT_NAVL1_PERIOD_S,
        navl1_damping=EXPORT_NAVL1_DAMPING,
        wp_radius_m=EXPORT_WP_RADIUS_M,
        tecs_time_const_s=EXPORT_TECS_TIME_CONST_S,
        terrain_spacing_m=EXPORT_TERRAIN_SPACING_M,
        tecs_clmb_max_mps=math.ceil(10.0 * v * math.sin(climb_max_rad)) / 10.0,
        tecs_sink_max_mps=math.ceil(10.0 * v * math.sin(dive_max_rad)) / 10.0,
        ptch_lim_max_deg=min(90.0, math.degrees(climb_max_rad) + 10.0),
        ptch_lim_min_deg=max(-90.0, -math.degrees(dive_max_rad) - 10.0),
        tecs_spdweight=TERRAIN_TECS_SPDWEIGHT if terrain else base.tecs_spdweight,
    )
