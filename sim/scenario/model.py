"""The validated scenario: frozen dataclasses of what a scenario file says (`Scenario` and its
parts), built by `sim.scenario.load.parse_scenario`.

Units: SI and radians inside, ENU (x east, y north, z up), yaw counter-clockwise from east. The
wind is given meteorologically (the direction it blows FROM, clockwise from north) and
converted by `WindSpec.east_mps` / `WindSpec.north_mps` to the velocity of the air. The default
flight timeout is 3 x the planned length / airspeed + 60 s (`SimSpec.timeout_for_s`). No
equation of the thesis is implemented here (the camera's swath is `sim.scenario.sections`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from planner.mission import CameraSpec, Mission
from sim.flight.faults import FaultSpec
from sim.flight.loop import default_timeout_s
from sim.geo.geodesy import DEFAULT_ORIGIN
from sim.log.flightlog import DEFAULT_START_TIME_NS
from sim.scenario.provenance import inputs_record

__all__ = [
    "DEFAULT_ORIGIN_ALT_M",
    "DEFAULT_ORIGIN_LAT_DEG",
    "DEFAULT_ORIGIN_LON_DEG",
    "TRIGGER_MODES",
    "TURBULENCE_LEVELS",
    "EvalSpec",
    "GeoOrigin",
    "Scenario",
    "SimSpec",
    "WindSpec",
]

# The project's one default origin (sim.geo.geodesy.DEFAULT_ORIGIN: Prague, Czech Technical
# University, Charles Square campus, home of the thesis's AI Center).
DEFAULT_ORIGIN_LAT_DEG, DEFAULT_ORIGIN_LON_DEG, DEFAULT_ORIGIN_ALT_M = DEFAULT_ORIGIN

TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")
# camera.trigger_mode: over the whole flight, or at stations on the covering passes only
TRIGGER_MODES = ("continuous", "passes")

# --------------------------------------------------------------------------------------------
# Result types


@dataclass(frozen=True)
class WindSpec:
    """A steady wind plus a turbulence level.

    `from_rad` is meteorological: the direction the wind blows FROM, clockwise from north, in
    radians (YAML ``from_deg: 270`` is a west wind, blowing toward the east). `turbulence` is
    one of `TURBULENCE_LEVELS` (JSBSim's Milspec/Tustin model severities).
    """

    speed_mps: float = 0.0
    from_rad: float = math.radians(270.0)
    turbulence: str = "none"

    def east_mps(self) -> float:
        """East component of the air's velocity (where it moves TOWARD), m/s."""
        return -self.speed_mps * math.sin(self.from_rad)

    def north_mps(self) -> float:
        """North component of the air's velocity (where it moves TOWARD), m/s."""
        return -self.speed_mps * math.cos(self.from_rad)


@dataclass(frozen=True)
class SimSpec:
    """Simulation rates. `timeout_s` None means `sim.flight.loop.default_timeout_s` of the
    planned trajectory."""

    rate_hz: int = 120
    guidance_rate_hz: int = 20
    timeout_s: float | None = None

    def timeout_for_s(self, planned_length_m: float, airspeed_mps: float) -> float:
        """The timeout to use: `timeout_s` if given, else `sim.flight.loop.default_timeout_s`
        (3 x length / airspeed + 60 s)."""
        if self.timeout_s is not None:
            return self.timeout_s
        return default_timeout_s(planned_length_m, airspeed_mps)


@dataclass(frozen=True)
class EvalSpec:
    """Coverage evaluation: grid cell size, altitude tolerance, and the steepest usable tilt."""

    resolution_m: float = 0.5
    altitude_band_m: float = 2.0
    max_tilt_rad: float = math.radians(15.0)


@dataclass(frozen=True)
class GeoOrigin:
    """Geodetic origin of the local ENU frame (WGS-84 latitude/longitude, altitude above MSL)."""

    lat_rad: float = math.radians(DEFAULT_ORIGIN_LAT_DEG)
    lon_rad: float = math.radians(DEFAULT_ORIGIN_LON_DEG)
    alt_m: float = DEFAULT_ORIGIN_ALT_M

    @property
    def lat_deg(self) -> float:
        return math.degrees(self.lat_rad)

    @property
    def lon_deg(self) -> float:
        return math.degrees(self.lon_rad)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. `mission` is what the planner takes; the rest drives the harness.

    `path` is the file it came from (None for text parsed without a file name); `text` is the
    YAML exactly as read. `expect` holds only the regression thresholds the file gives (keys as
    in the YAML: min_flown_coverage, min_planned_coverage, max_xtrack_rms_m, max_xtrack_max_m,
    min_clearance_m). `start_time_ns`: when the flight starts, ns since 1970 UTC (the file's
    `start_time`, default `sim.log.flightlog.DEFAULT_START_TIME`). Exactly one of
    `trigger_interval_s` / `trigger_distance_m` is set;
    `trigger_mode` (`TRIGGER_MODES`) says whether the camera fires on them over the whole
    flight ("continuous", a camera on its own timer) or only on the covering passes, with a
    photo at both ends of each ("passes", `sim.evaluate.pass_stations`).
    """

    path: Path | None
    name: str
    seed: int
    aircraft_model: str | None
    aircraft_dir: Path | None
    mission: Mission
    camera: CameraSpec
    trigger_interval_s: float | None
    trigger_distance_m: float | None
    trigger_mode: str
    wind: WindSpec
    sim: SimSpec
    evaluation: EvalSpec
    origin: GeoOrigin
    expect: dict[str, float] = field(default_factory=dict)
    text: str = ""
    faults: FaultSpec = field(default_factory=FaultSpec)
    # the files the scenario reads besides its text: (name, sha256), sim.scenario.provenance
    inputs: tuple[tuple[str, str], ...] = ()
    start_time_ns: int = DEFAULT_START_TIME_NS  # UTC of the flight's start, for the logs

    @property
    def origin_lat_lon_alt(self) -> tuple[float, float, float]:
        """The geodetic origin as (lat_deg, lon_deg, alt_m), as plan.json and the exports
        take it."""
        o = self.origin
        return (o.lat_deg, o.lon_deg, o.alt_m)

    def files_read(self) -> list[tuple[Path, str]]:
        """The files this scenario was read from, with what each is: its own file, and those
        it names (a field's GeoJSON, a terrain GeoTIFF: `inputs`, named relative to the
        scenario's folder); none for a scenario parsed from text."""
        if self.path is None:
            return []
        folder = Path(self.path).parent
        named = [(folder / name, f"a file the scenario reads ({name})") for name, _ in self.inputs]
        return [(Path(self.path), "the scenario"), *named]

    @property
    def inputs_record(self) -> dict:
        """plan.json's ``inputs``: the hash of the text and every file read
        (`sim.scenario.provenance.inputs_record`)."""
        return inputs_record(self.text, self.inputs)

    @property
    def camera_trigger_distance_m(self) -> float:
        """The camera's distance between photos: `trigger_distance_m`, or the trigger interval
        times the cruise airspeed (the distance flown between photos in still air)."""
        if self.trigger_distance_m is not None:
            return float(self.trigger_distance_m)
        interval = self.trigger_interval_s if self.trigger_interval_s is not None else 0.0
        return float(interval) * self.mission.airframe.cruise_airspeed_mps
