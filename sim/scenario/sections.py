"""The scenario's sections besides the geometry and the aircraft: camera, planner options, wind,
simulation rates, evaluation, origin, faults, terrain and the regression thresholds; and
`check_keys`, which refuses unknown, duplicate and misplaced keys everywhere first.

Equations: the spacing of the covering passes follows the thesis (000_1dbc527427ca7ccc.txt),
eq. 3.1, with tan instead of sin, the flat-ground footprint of a down-looking pinhole camera:
w = 2 h tan(fov / 2) (1 - side_overlap) (see `planner.mission.CameraSpec.swath_m`). Given the
spacing w instead, the across-track field of view is fov = 2 atan(w / (2 h (1 - overlap))). The
default along-track field of view is that of a 4:3 sensor: fov_y = 2 atan(0.75 tan(fov_x / 2)).
The wind is meteorological (from_deg: the direction it blows FROM, clockwise from north).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from planner.mission import PLANNER_METHODS, TURN_MODELS, Airframe, CameraSpec, PlannerOptions
from sim.flight.faults import AirspeedFault, FaultSpec, GpsFault, GustFault, MotorFault
from sim.log.flightlog import DEFAULT_START_TIME_NS, start_time_ns
from sim.scenario.bounds import MAX_WIND_FRACTION, bounds_of
from sim.scenario.geometry import MAX_DISTANCE_FROM_ORIGIN_M, GeoInput, read_lonlat
from sim.scenario.keys import (
    AIRCRAFT_KEYS,
    AREA_KEYS,
    CAMERA_KEYS,
    CLEARANCE_KEYS,
    EVAL_KEYS,
    EXPECT_BOUNDS,
    FAULT_KEYS,
    FAULT_SUBKEYS,
    HOLE_KEYS,
    OBSTACLE_KEYS,
    ORIGIN_KEYS,
    PLANNER_KEYS,
    PLANNER_WIND_KEYS,
    SIM_KEYS,
    TERRAIN_KEYS,
    WIND_KEYS,
)
from sim.scenario.model import (
    DEFAULT_ORIGIN_ALT_M,
    DEFAULT_ORIGIN_LAT_DEG,
    DEFAULT_ORIGIN_LON_DEG,
    TURBULENCE_LEVELS,
    EvalSpec,
    GeoOrigin,
    SimSpec,
    WindSpec,
)
from sim.scenario.strict_yaml import (
    PLAIN_NUMBER,
    TAG,
    Ctx,
    Node,
    ScalarNode,
    SequenceNode,
    StrictMap,
    check_range,
    describe,
    fmt_number,
    is_null,
    node_line,
    read_number,
    read_string,
    read_xy,
)

__all__ = [
    "SOLVERS",
    "check_keys",
    "read_camera",
    "read_eval",
    "read_expect",
    "read_faults",
    "read_origin",
    "read_planner",
    "read_planner_wind",
    "read_sim",
    "read_terrain",
    "read_wind",
]

SOLVERS = ("auto", "lkh", "ortools")
_SENSOR_ASPECT = 0.75  # 4:3 sensor: tan(fov_y / 2) = 0.75 tan(fov_x / 2)


def read_camera(
    ctx: Ctx, top: StrictMap, alt_m: float
) -> tuple[CameraSpec, float, float | None, float | None]:
    """`camera:`: the camera, the swath (eq. 3.1) and the trigger interval or distance."""
    c = top.mapping("camera", CAMERA_KEYS)
    overlap = c.number("side_overlap", 0.0, ge=0.0, lt=1.0)
    if c.has("swath_m") and c.has("fov_deg"):
        raise ctx.error(
            c.line_of("fov_deg"),
            c.sub("fov_deg"),
            "give either camera.swath_m or camera.fov_deg, not both",
        )
    if c.has("swath_m"):
        swath = c.number("swath_m", unit="m", gt=0.0, **bounds_of("swath_m"))
        fov_x = 2.0 * math.atan(swath / (2.0 * alt_m * (1.0 - overlap)))
    elif c.has("fov_deg"):
        fov_x = math.radians(c.number("fov_deg", unit="deg", gt=0.0, lt=180.0))
        swath = 2.0 * alt_m * math.tan(fov_x / 2.0) * (1.0 - overlap)
    else:
        raise ctx.error(
            c.line, c.sub("swath_m"), "missing (required: give camera.swath_m or camera.fov_deg)"
        )
    default_fov_y = math.degrees(2.0 * math.atan(_SENSOR_ASPECT * math.tan(fov_x / 2.0)))
    fov_y = math.radians(c.number("fov_along_deg", default_fov_y, unit="deg", gt=0.0, lt=180.0))
    roll = math.radians(c.number("tilt_roll_deg", 0.0, unit="deg", gt=-90.0, lt=90.0))
    pitch = math.radians(c.number("tilt_pitch_deg", 0.0, unit="deg", gt=-90.0, lt=90.0))
    for key, tilt, half, side in (
        ("tilt_roll_deg", roll, fov_x / 2.0, "across-track"),
        ("tilt_pitch_deg", pitch, fov_y / 2.0, "along-track"),
    ):
        if abs(tilt) + half >= math.pi / 2.0:
            raise ctx.error(
                c.line_of(key),
                c.sub(key),
                f"a tilt of {fmt_number(math.degrees(tilt))} deg plus half the {side} field of "
                f"view ({fmt_number(math.degrees(half))} deg) reaches the horizon",
            )
    if c.has("trigger_interval_s") and c.has("trigger_distance_m"):
        raise ctx.error(
            c.line_of("trigger_distance_m"),
            c.sub("trigger_distance_m"),
            "give either camera.trigger_interval_s or camera.trigger_distance_m, not both",
        )
    interval: float | None = None
    distance: float | None = None
    if c.has("trigger_distance_m"):
        distance = c.number(
            "trigger_distance_m", unit="m", gt=0.0, **bounds_of("trigger_distance_m")
        )
    else:
        interval = c.number(
            "trigger_interval_s", 0.5, unit="s", gt=0.0, **bounds_of("trigger_interval_s")
        )
    camera = CameraSpec(
        fov_x_rad=fov_x,
        fov_y_rad=fov_y,
        side_overlap=overlap,
        tilt_roll_rad=roll,
        tilt_pitch_rad=pitch,
    )
    return camera, swath, interval, distance


def _point_near_origin(ctx: Ctx, node: Node, path: str) -> tuple[float, float]:
    x, y = read_xy(ctx, node, path)
    if math.hypot(x, y) > MAX_DISTANCE_FROM_ORIGIN_M:
        raise ctx.error(
            node_line(node),
            path,
            f"point is {fmt_number(math.hypot(x, y) / 1000.0)} km from the origin, more than the "
            f"limit of {fmt_number(MAX_DISTANCE_FROM_ORIGIN_M / 1000.0)} km",
        )
    return x, y


# planner.min_coverage when the scenario does not say (issue 21): the planned coverage a user
# expects without stating one is the field, not what an exchange rate leaves of it; 0.99 and
# not 1, because a barn or tree line inside the field costs climbs beside it that no pass
# pattern avoids (scenarios/fields-pond-barn.yaml: 99.04 % at best), and 1 would refuse such
# fields. penalty_k stays the exchange rate among the plans that meet it; 0 is the thesis.
DEFAULT_MIN_COVERAGE = 0.99


def read_planner(
    ctx: Ctx, top: StrictMap, seed: int, clear_h: float, clear_v: float, geo: GeoInput
) -> PlannerOptions:
    """`planner:` as `PlannerOptions` (direction, solver, home, penalty, headlands, ...)."""
    p = top.mapping("planner", PLANNER_KEYS)
    direction: Any = "auto"
    dnode = p.node("direction")
    if dnode is not None:
        if (
            isinstance(dnode, ScalarNode)
            and dnode.tag == TAG + "str"
            and (dnode.style or not PLAIN_NUMBER.fullmatch(dnode.value))
        ):
            direction = read_string(ctx, dnode, p.sub("direction"), ("auto", "edges"))
        else:
            deg = read_number(
                ctx, dnode, p.sub("direction"), what="auto, edges or a yaw in degrees"
            )
            check_range(ctx, node_line(dnode), p.sub("direction"), deg, unit="deg", ge=-360, le=360)
            direction = math.radians(deg)
    home: tuple[float, float] | None = None
    if p.has("home") and p.has("home_lonlat"):
        raise ctx.error(
            p.line_of("home_lonlat"), p.sub("home_lonlat"), "give home or home_lonlat, not both"
        )
    if p.has("home"):
        home = _point_near_origin(ctx, p.node("home"), p.sub("home"))
    elif p.has("home_lonlat"):
        ll = np.array([read_lonlat(ctx, p.node("home_lonlat"), p.sub("home_lonlat"))])
        hx, hy = geo.to_enu(ll)[0]
        if math.hypot(hx, hy) > MAX_DISTANCE_FROM_ORIGIN_M:
            raise ctx.error(
                p.line_of("home_lonlat"),
                p.sub("home_lonlat"),
                f"point is {fmt_number(math.hypot(hx, hy) / 1000.0)} km from the origin",
            )
        home = (float(hx), float(hy))
    end_xy, free_end = _read_end(ctx, p, home)
    return PlannerOptions(
        direction=direction,
        solver=p.string("solver", "auto", SOLVERS),
        runs=p.integer("runs", 5, ge=1, **bounds_of("runs")),
        seed=p.integer("seed", seed, ge=0),
        time_limit_s=p.number("time_limit_s", 3.0, unit="s", gt=0.0, **bounds_of("time_limit_s")),
        home_xy=home,
        penalty_k=p.number("penalty_k", 1.0, ge=0.0, **bounds_of("penalty_k")),
        min_coverage=p.number("min_coverage", DEFAULT_MIN_COVERAGE, ge=0.0, le=1.0),
        end_xy=end_xy,
        free_end=free_end,
        clearance_h_m=clear_h,
        clearance_v_m=clear_v,
        sample_step_m=p.number(
            "sample_step_m", 1.0, unit="m", gt=0.0, **bounds_of("sample_step_m")
        ),
        run_in_m=p.number("run_in_m", 0.0, unit="m", ge=0.0, **bounds_of("run_in_m")),
        headlands=p.string("headlands", "auto", ("auto", "never", "always")),
        headland_margin_m=p.number(
            "headland_margin_m", 5.0, unit="m", ge=0.0, **bounds_of("headland_margin_m")
        ),
        method=p.string("method", "thesis", PLANNER_METHODS),
        turns=p.string("turns", "auto", TURN_MODELS),
    )


def _read_end(
    ctx: Ctx, p: StrictMap, home: tuple[float, float] | None
) -> tuple[tuple[float, float] | None, bool]:
    """`planner.end`: `[x, y]`, a landing point apart from `home` (needs it), or `free` (the
    tour ends at its last pass); (end_xy, free_end)."""
    node = p.node("end")
    if node is None:
        return None, False
    if isinstance(node, ScalarNode):
        read_string(ctx, node, p.sub("end"), ("free",))
        return None, True
    if home is None:
        raise ctx.error(
            p.line_of("end"), p.sub("end"), "a landing point needs planner.home (the take-off)"
        )
    return _point_near_origin(ctx, node, p.sub("end")), False


def read_planner_wind(
    ctx: Ctx, top: StrictMap, wind: WindSpec, airspeed_mps: float
) -> tuple[float, float]:
    """planner.wind: `scenario` (default: plan for the scenario's wind), `none` (plan in
    still air) or {speed_mps, from_deg} (meteorological, as `wind:`); the air's velocity, ENU."""
    p = top.mapping("planner", PLANNER_KEYS)
    node = p.node("wind")
    if node is None:
        return (wind.east_mps(), wind.north_mps())
    if isinstance(node, ScalarNode):
        choice = read_string(ctx, node, p.sub("wind"), ("scenario", "none"))
        if choice == "none":
            return (0.0, 0.0)
        return (wind.east_mps(), wind.north_mps())
    w = p.mapping("wind", PLANNER_WIND_KEYS)
    speed, from_rad = _wind_speed_from(ctx, w, airspeed_mps)
    spec = WindSpec(speed_mps=speed, from_rad=from_rad)
    return (spec.east_mps(), spec.north_mps())


def _wind_speed_from(ctx: Ctx, w: StrictMap, airspeed_mps: float) -> tuple[float, float]:
    """(speed_mps, from_rad) of a wind mapping; a wind at or above the airspeed is an error."""
    speed = w.number("speed_mps", 0.0, unit="m/s", ge=0.0)
    if airspeed_mps > speed > MAX_WIND_FRACTION * airspeed_mps:
        raise ctx.error(
            w.line_of("speed_mps"),
            w.sub("speed_mps"),
            f"{fmt_number(speed)} m/s is more than {100 * MAX_WIND_FRACTION:.0f} % of the cruise "
            f"airspeed {fmt_number(airspeed_mps)} m/s (aircraft.cruise_airspeed_mps): the "
            "planner's turns in so strong a wind are not flyable",
        )
    if speed >= airspeed_mps:
        raise ctx.error(
            w.line_of("speed_mps"),
            w.sub("speed_mps"),
            f"{fmt_number(speed)} m/s is at or above the cruise airspeed "
            f"{fmt_number(airspeed_mps)} m/s "
            "(aircraft.cruise_airspeed_mps): the aircraft could not make headway",
        )
    from_deg = w.number("from_deg", 270.0, unit="deg", ge=0.0, le=360.0)
    return speed, math.radians(from_deg)


def read_wind(ctx: Ctx, top: StrictMap, airspeed_mps: float) -> WindSpec:
    """`wind:`: a steady wind below the cruise airspeed, and a turbulence level."""
    w = top.mapping("wind", WIND_KEYS)
    speed, from_rad = _wind_speed_from(ctx, w, airspeed_mps)
    turbulence = w.string("turbulence", "none", TURBULENCE_LEVELS)
    return WindSpec(speed_mps=speed, from_rad=from_rad, turbulence=turbulence)


GUIDANCE_MIN_HZ = 20
"""The slowest guidance rate a scenario may ask (issue 22: 30 Hz flies the regression scenarios
within the check's tolerances, 4 JSBSim steps per guidance step at 120 Hz)."""


def read_sim(ctx: Ctx, top: StrictMap) -> SimSpec:
    """`sim:`: the simulation and guidance rates (the second divides the first), the timeout."""
    s = top.mapping("sim", SIM_KEYS)
    rate = s.integer("rate_hz", 120, ge=100, **bounds_of("rate_hz"))
    guidance = s.integer("guidance_rate_hz", 20, ge=GUIDANCE_MIN_HZ)
    if guidance > rate or rate % guidance:
        raise ctx.error(
            s.line_of("guidance_rate_hz"),
            s.sub("guidance_rate_hz"),
            f"{guidance} Hz must divide sim.rate_hz ({rate} Hz)",
        )
    timeout = s.number("timeout_s", None, unit="s", gt=0.0, **bounds_of("timeout_s"))
    return SimSpec(rate_hz=rate, guidance_rate_hz=guidance, timeout_s=timeout)


def read_eval(ctx: Ctx, top: StrictMap) -> EvalSpec:
    """`evaluation:`: the coverage grid, the altitude band and the steepest usable tilt."""
    e = top.mapping("evaluation", EVAL_KEYS)
    return EvalSpec(
        resolution_m=e.number("resolution_m", 0.5, unit="m", gt=0.0, **bounds_of("resolution_m")),
        altitude_band_m=e.number("altitude_band_m", 2.0, unit="m", gt=0.0),
        max_tilt_rad=math.radians(e.number("max_tilt_deg", 15.0, unit="deg", gt=0.0, lt=90.0)),
    )


def read_origin(
    ctx: Ctx, top: StrictMap, default_lonlat: tuple[float, float] | None = None
) -> GeoOrigin:
    """`origin:`, the geodetic origin of the ENU frame (default: `default_lonlat` if given,
    else Prague)."""
    o = top.mapping("origin", ORIGIN_KEYS)
    d_lon, d_lat = default_lonlat or (DEFAULT_ORIGIN_LON_DEG, DEFAULT_ORIGIN_LAT_DEG)
    lat = o.number("lat_deg", d_lat, unit="deg", ge=-90.0, le=90.0)
    lon = o.number("lon_deg", d_lon, unit="deg", ge=-180.0, le=180.0)
    alt = o.number("alt_m", DEFAULT_ORIGIN_ALT_M, unit="m", ge=-500.0, le=10_000.0)
    return GeoOrigin(lat_rad=math.radians(lat), lon_rad=math.radians(lon), alt_m=alt)


def read_start_time(ctx: Ctx, top: StrictMap) -> int:
    """`start_time:` an ISO-8601 date-time with a zone, as ns since 1970 UTC (default
    `DEFAULT_START_TIME`); quoted or not (YAML reads an unquoted one as a timestamp)."""
    node = top.node("start_time")
    if node is None:
        return DEFAULT_START_TIME_NS
    if not (isinstance(node, ScalarNode) and node.tag in (TAG + "str", TAG + "timestamp")):
        raise ctx.error(
            node_line(node), "start_time", f"expected a date-time, got {describe(node)}"
        )
    try:
        return start_time_ns(node.value)
    except ValueError as e:
        raise ctx.error(node_line(node), "start_time", str(e)) from None


def read_faults(ctx: Ctx, top: StrictMap, airspeed_mps: float) -> FaultSpec:
    """`faults:`: the injected sensor, gust and motor faults (`sim.flight.faults`)."""
    f = top.mapping("faults", FAULT_KEYS)
    gps = airspeed = gust = motor = None
    if f.has("gps"):
        g = f.mapping("gps", FAULT_SUBKEYS["gps"])
        gps = GpsFault(
            noise_m=g.number("noise_m", 0.0, unit="m", ge=0.0, le=100.0),
            vertical_noise_m=g.number("vertical_noise_m", 0.0, unit="m", ge=0.0, le=100.0),
            velocity_noise_mps=g.number("velocity_noise_mps", 0.0, unit="m/s", ge=0.0, le=10.0),
            correlation_s=g.number("correlation_s", 0.0, unit="s", ge=0.0),
        )
    if f.has("airspeed"):
        a = f.mapping("airspeed", FAULT_SUBKEYS["airspeed"])
        lim = 0.5 * airspeed_mps
        airspeed = AirspeedFault(
            bias_mps=a.number("bias_mps", 0.0, unit="m/s", ge=-lim, le=lim),
            noise_mps=a.number("noise_mps", 0.0, unit="m/s", ge=0.0, le=lim),
        )
    if f.has("gust"):
        u = f.mapping("gust", FAULT_SUBKEYS["gust"])
        gust = GustFault(
            at_s=u.number("at_s", unit="s", ge=0.0),
            duration_s=u.number("duration_s", unit="s", gt=0.0),
            speed_mps=u.number("speed_mps", unit="m/s", gt=0.0, lt=airspeed_mps),
            from_rad=math.radians(u.number("from_deg", 270.0, unit="deg", ge=0.0, le=360.0)),
            up_mps=u.number("up_mps", 0.0, unit="m/s", ge=-10.0, le=10.0),
        )
    if f.has("motor"):
        m = f.mapping("motor", FAULT_SUBKEYS["motor"])
        motor = MotorFault(fails_at_s=m.number("fails_at_s", unit="s", ge=0.0))
    return FaultSpec(gps=gps, airspeed=airspeed, gust=gust, motor=motor)


def read_terrain(ctx: Ctx, top: StrictMap, geo: GeoInput, field_xy, airframe: Airframe, options):
    """The terrain (a GeoTIFF next to the scenario) over the field and its turns, or None."""
    if not top.has("terrain"):
        return None
    t = top.mapping("terrain", TERRAIN_KEYS)
    if not t.has("file"):
        raise t.missing("file")
    step = t.number("step_m", None, unit="m", gt=0.0)
    from sim.geo.geotiff import load_geotiff, step_problem

    margin = 4.0 * airframe.turn_radius_m + 2.0 * options.run_in_m + 50.0
    if step is not None and (problem := step_problem(np.asarray(field_xy), margin, step)):
        raise ctx.error(t.line_of("step_m"), t.sub("step_m"), problem)
    path = geo.file(ctx, t, "file")
    o = (geo.origin.lat_deg, geo.origin.lon_deg, geo.origin.alt_m)
    try:
        terrain = load_geotiff(path, o, np.asarray(field_xy), margin, step)
    except ValueError as e:
        raise ctx.error(t.line_of("file"), t.sub("file"), str(e)) from None
    climb = min(airframe.max_climb_rad, airframe.max_dive_rad)
    slope = terrain.max_slope_rad()
    if slope >= climb:
        raise ctx.error(
            t.line_of("file"),
            t.sub("file"),
            f"the terrain is {fmt_number(math.degrees(slope))} deg steep somewhere, as steep as "
            f"the aircraft's climb or dive limit ({fmt_number(math.degrees(climb))} deg)",
        )
    return terrain


def read_expect(ctx: Ctx, top: StrictMap) -> dict[str, float]:
    """`expect:`: the regression thresholds the file gives, each in its range."""
    e = top.mapping("expect", tuple(EXPECT_BOUNDS))
    return {k: e.number(k, **b) for k, b in EXPECT_BOUNDS.items() if e.has(k)}


def check_keys(ctx: Ctx, top: StrictMap) -> None:
    """Refuse unknown, duplicate and misplaced keys everywhere before judging any value."""
    sections = {
        "aircraft": AIRCRAFT_KEYS,
        "area": AREA_KEYS,
        "terrain": TERRAIN_KEYS,
        "camera": CAMERA_KEYS,
        "planner": PLANNER_KEYS,
        "clearance": CLEARANCE_KEYS,
        "wind": WIND_KEYS,
        "sim": SIM_KEYS,
        "evaluation": EVAL_KEYS,
        "origin": ORIGIN_KEYS,
        "expect": tuple(EXPECT_BOUNDS),
        "faults": FAULT_KEYS,
    }
    for knode, _ in sorted(top.items.values(), key=lambda kv: kv[0].start_mark.index):
        key = knode.value
        if key in sections:
            sec = top.mapping(key, sections[key])
            if key == "faults":
                for sub in sec.items:
                    sec.mapping(sub, FAULT_SUBKEYS[sub])
        elif key == "obstacles":
            node = top.node(key)
            if isinstance(node, SequenceNode):
                for i, item in enumerate(node.value):
                    if not is_null(item):
                        StrictMap(ctx, item, f"obstacles[{i}]", node_line(item), OBSTACLE_KEYS)
        if key == "area":
            holes = top.mapping("area", AREA_KEYS).node("holes")
            if isinstance(holes, SequenceNode):
                for i, item in enumerate(holes.value):
                    if not is_null(item):
                        StrictMap(ctx, item, f"area.holes[{i}]", node_line(item), HOLE_KEYS)
