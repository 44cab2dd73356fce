"""Strict scenario loader: YAML -> validated `Scenario` (with the planner's `Mission` inside).

The schema is documented, key by key, in ``scenarios/README.md``. The loader is strict: unknown
keys, wrong types, missing required keys, NaN/inf, duplicate keys and impossible geometry are
all a `ScenarioError` whose one-line message names the file, the line, the key path and the
problem (``demo.yaml:12: area.polygn: unknown key (did you mean 'polygon'?)``); the YAML is read
through `sim.scenario.strict_yaml`, which keeps the lines. Keys are checked everywhere first
(`sim.scenario.sections.check_keys`), then the sections in a fixed order: aircraft
(`sim.scenario.limits`), origin, field and obstacles (`sim.scenario.geometry`), camera, planner,
wind, simulation, evaluation, expectations, faults, terrain (`sim.scenario.sections`).

Units: YAML says degrees where a key ends in ``_deg``; everything inside is SI and radians, ENU
(x east, y north, z up). The swath (thesis 000_1dbc527427ca7ccc.txt, eq. 3.1) must not exceed
the field's minimum width (rotating calipers, Shamos 1978: `sim.scenario.geometry.calipers`).
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np

from planner.geometry.obstacles import validate_obstacles
from planner.mission import Mission, Obstacle, PlannerOptions
from sim.paths import AIRCRAFT_ROOT
from sim.scenario.bounds import bounds_of, check_work
from sim.scenario.geometry import GeoInput, geo_origin_default, read_field, read_obstacles
from sim.scenario.keys import CAMERA_KEYS, CLEARANCE_KEYS, EVAL_KEYS, PLANNER_KEYS, TOP_KEYS
from sim.scenario.limits import read_aircraft
from sim.scenario.model import TRIGGER_MODES, EvalSpec, Scenario
from sim.scenario.provenance import file_sha256
from sim.scenario.sections import (
    check_keys,
    read_camera,
    read_eval,
    read_expect,
    read_faults,
    read_origin,
    read_planner,
    read_planner_wind,
    read_sim,
    read_start_time,
    read_terrain,
    read_wind,
)
from sim.scenario.strict_yaml import (
    Ctx,
    MappingNode,
    StrictMap,
    compose,
    describe,
    fmt_number,
    node_line,
    read_text,
)

__all__ = ["load_scenario", "parse_scenario"]


def _default_name(source: str) -> str:
    if source.startswith("<"):
        return "scenario"
    return Path(source).stem


def _read_top(ctx: Ctx, text: str) -> StrictMap:
    """The top-level mapping of `text`, every section's keys checked."""
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise ctx.error(line, None, "not a text file (it contains NUL characters; binary?)")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:  # a lone surrogate: only a str given to parse_scenario
        line = text.count("\n", 0, exc.start) + 1
        raise ctx.error(
            line, None, f"not UTF-8 text (a lone surrogate U+{ord(text[exc.start]):04X})"
        ) from None
    node = compose(ctx, text)
    if not isinstance(node, MappingNode):
        raise ctx.error(
            node_line(node),
            None,
            f"the top level must be a mapping of keys (name:, aircraft:, area:, ...), "
            f"got {describe(node)}",
        )
    top = StrictMap(ctx, node, "", node_line(node), TOP_KEYS)
    check_keys(ctx, top)
    return top


def _check_swath(ctx: Ctx, top: StrictMap, swath_m: float, width: float, field_line: int) -> None:
    if swath_m > width:
        c = top.mapping("camera", CAMERA_KEYS)
        key = "swath_m" if c.has("swath_m") else "fov_deg"
        raise ctx.error(
            c.line_of(key),
            c.sub(key),
            f"the swath {fmt_number(swath_m)} m is wider than the field's minimum width "
            f"{fmt_number(width)} m (area.polygon, line {field_line})",
        )


def _check_obstacles(
    ctx: Ctx,
    top: StrictMap,
    clearance: StrictMap,
    field_xy: tuple[tuple[float, float], ...],
    obstacles: tuple[Obstacle, ...],
    clear_m: tuple[float, float],
    alt_m: float,
) -> None:
    """`planner.geometry.obstacles.validate_obstacles` with the (horizontal, vertical)
    clearances `clear_m`, its error moved to the obstacle's line."""
    clear_h, clear_v = clear_m
    try:
        validate_obstacles(field_xy, obstacles, clear_h, clear_v, alt_m)
    except ValueError as e:
        node = top.node("obstacles")
        line, key = node_line(node), "obstacles"
        hit = re.search(r"\(index (\d+)\)", str(e))
        if hit and int(hit.group(1)) < len(node.value):
            i = int(hit.group(1))
            line, key = node_line(node.value[i]), f"obstacles[{i}]"
        elif str(e).startswith("clearances leave nothing"):
            line, key = clearance.line_of("horizontal_m"), "clearance.horizontal_m"
        raise ctx.error(line, key, str(e)) from None


def _check_work(ctx, top, field_xy, swath_m, airframe, options, evaluation, trigger) -> None:
    """`sim.scenario.bounds.check_work`, its error at the key to change."""
    xy = np.asarray(field_xy, dtype=float)
    interval, distance = trigger
    spacing = distance if distance is not None else interval * airframe.cruise_airspeed_mps
    hit = check_work(
        tuple(float(v) for v in np.ptp(xy, axis=0)),
        swath_m,
        airframe.turn_radius_m,
        options.run_in_m,
        options.sample_step_m,
        evaluation.resolution_m,
        spacing,
    )
    if hit is None:
        return
    what, message = hit
    section, keys = {
        "swath": ("camera", CAMERA_KEYS),
        "sample_step_m": ("planner", PLANNER_KEYS),
        "resolution_m": ("evaluation", EVAL_KEYS),
        "trigger": ("camera", CAMERA_KEYS),
    }[what]
    m = top.mapping(section, keys)
    wanted = {
        "swath": ("swath_m", "fov_deg"),
        "trigger": ("trigger_distance_m", "trigger_interval_s"),
    }.get(what, (what,))
    key = next((k for k in wanted if m.has(k)), None)
    if key is None:
        raise ctx.error(top.key_line(section), section, message)
    raise ctx.error(m.line_of(key), m.sub(key), message)


def _coverage_options(top: StrictMap, options: PlannerOptions, evaluation: EvalSpec):
    """`options` with planner.coverage_band_m and coverage_max_tilt_deg (default: the
    evaluation's band and tilt; a tilt of 0 means no tilt limit)."""
    planner_map = top.mapping("planner", PLANNER_KEYS)
    band = planner_map.number("coverage_band_m", evaluation.altitude_band_m, unit="m", ge=0.0)
    tilt_deg = planner_map.number(
        "coverage_max_tilt_deg",
        math.degrees(evaluation.max_tilt_rad),
        unit="deg",
        ge=0.0,
        lt=90.0,
    )
    return dataclasses.replace(
        options,
        coverage_band_m=band,
        coverage_max_tilt_rad=None if tilt_deg == 0.0 else math.radians(tilt_deg),
    )


def parse_scenario(
    text: str,
    source: str = "<string>",
    base_dir: Path | None = None,
    *,
    aircraft_root: Path | None = None,
) -> Scenario:
    """Validate scenario YAML `text` into a `Scenario`; raise `ScenarioError` on any problem.

    `source` names the text in messages (a file name; ``"<string>"`` when there is none) and
    gives the default `name` (its stem). `base_dir` is the folder that relative file paths
    (`area.file`, `obstacles[].file`, `terrain.file`) are resolved in, and must stay inside;
    without it, file keys are an error. The aircraft
    model folder is looked up under `aircraft_root` (default: `sim.paths.AIRCRAFT_ROOT`, the
    repository's ``aircraft/``).
    """
    root = AIRCRAFT_ROOT if aircraft_root is None else Path(aircraft_root)
    ctx = Ctx(source)
    top = _read_top(ctx, text)

    name = top.string("name", _default_name(source))
    seed = top.integer("seed", 1, ge=0)
    airframe, model, aircraft_dir = read_aircraft(ctx, top, root)
    origin = read_origin(ctx, top, geo_origin_default(ctx, top, base_dir))
    geo = GeoInput(base_dir, origin)
    field_xy, holes, width, field_line = read_field(ctx, top, geo)
    alt_m = top.number("coverage_altitude_m", unit="m", gt=0.0, **bounds_of("coverage_altitude_m"))
    camera, swath_m, interval, distance = read_camera(ctx, top, alt_m)
    trigger_mode = top.mapping("camera", CAMERA_KEYS).string(
        "trigger_mode", "continuous", TRIGGER_MODES
    )
    _check_swath(ctx, top, swath_m, width, field_line)
    clearance = top.mapping("clearance", CLEARANCE_KEYS)
    clear_h = clearance.number("horizontal_m", 5.0, unit="m", ge=0.0, **bounds_of("clearance"))
    clear_v = clearance.number("vertical_m", 5.0, unit="m", ge=0.0, **bounds_of("clearance"))
    margin_v = clearance.number(
        "tracking_margin_m", 2.0, unit="m", ge=0.0, **bounds_of("clearance")
    )
    options = read_planner(ctx, top, seed, clear_h, clear_v, geo)
    options = dataclasses.replace(options, tracking_margin_v_m=margin_v)
    obstacles = read_obstacles(ctx, top, geo)
    if obstacles:
        _check_obstacles(ctx, top, clearance, field_xy, obstacles, (clear_h, clear_v), alt_m)
    wind = read_wind(ctx, top, airframe.cruise_airspeed_mps)
    plan_wind = read_planner_wind(ctx, top, wind, airframe.cruise_airspeed_mps)
    if plan_wind != (0.0, 0.0):
        options = dataclasses.replace(options, wind_enu_mps=plan_wind)
    sim = read_sim(ctx, top)
    evaluation = read_eval(ctx, top)
    options = _coverage_options(top, options, evaluation)
    expect = read_expect(ctx, top)
    _check_work(ctx, top, field_xy, swath_m, airframe, options, evaluation, (interval, distance))
    faults = read_faults(ctx, top, airframe.cruise_airspeed_mps)
    terrain = read_terrain(ctx, top, geo, field_xy, airframe, options)
    start_ns = read_start_time(ctx, top)

    mission = Mission(
        field_xy=field_xy,
        airframe=airframe,
        swath_m=swath_m,
        coverage_alt_m=alt_m,
        obstacles=obstacles,
        options=options,
        holes=holes,
        terrain=terrain,
    )
    return Scenario(
        path=None if source.startswith("<") else Path(source),
        name=name,
        seed=seed,
        aircraft_model=model,
        aircraft_dir=aircraft_dir,
        mission=mission,
        camera=camera,
        trigger_interval_s=interval,
        trigger_distance_m=distance,
        trigger_mode=trigger_mode,
        wind=wind,
        sim=sim,
        evaluation=evaluation,
        origin=origin,
        expect=expect,
        text=text,
        faults=faults,
        inputs=tuple(_aircraft_input(aircraft_dir, model) + geo.files),
        start_time_ns=start_ns,
    )


def _aircraft_input(folder: Path | None, model: str | None) -> list[tuple[str, str]]:
    """The aircraft model's limits.yaml as a provenance entry (`sim.scenario.provenance`)."""
    if folder is None or model is None:
        return []
    return [(f"aircraft/{model}/limits.yaml", file_sha256(folder / "limits.yaml"))]


def load_scenario(path: str | Path, *, aircraft_root: Path | None = None) -> Scenario:
    """Read and validate the scenario file at `path` (see `parse_scenario`)."""
    p = Path(path)
    source = str(path)
    text = read_text(p, source)
    return parse_scenario(text, source=source, base_dir=p.parent, aircraft_root=aircraft_root)
