"""The harness's jobs over a scenario: plan, fly, evaluate, report; and the metrics they give.

`Scenario -> Mission -> CoveragePlan -> Trajectory -> FlightLog -> CoverageReport` (DESIGN.md):
each step is a function here; the CLI (`sim.cli`) is a thin layer over them.

Metrics (metrics.json): the planned and flown blocks of a run's `CoverageReport`
(`evaluate_run`; keys and units in `sim.evaluate.metrics`), and timings_s: plan, fly, evaluate,
report (wall clock; the only numbers that vary run to run).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from planner.curves.trajectory import Trajectory
from planner.geometry.obstacles import ObstacleField
from planner.mission import Obstacle
from planner.plan import plan
from planner.result import CoveragePlan, PlanningError
from sim import __version__
from sim.atomic import write_text
from sim.errors import UserError
from sim.evaluate import (
    CoverageResult,
    CoverageSettings,
    Trigger,
    evaluate_log,
    evaluate_plan,
    pass_stations,
)
from sim.evaluate.metrics import CoverageReport, measure_flight
from sim.log.flightlog import FlightLog
from sim.progress import terminal_bar
from sim.scenario import Scenario
from sim.testhooks import pause_at


def scenario_digest(scn: Scenario) -> str:
    return hashlib.sha256(scn.text.encode("utf-8")).hexdigest()


def plan_json_extras(scn: Scenario) -> dict[str, Any]:
    """The keyword arguments every plan.json of the scenario is written with: its geodetic
    `origin`, the camera's trigger distance (`Scenario.camera_trigger_distance_m`) and the hash
    of every file it reads (`Scenario.inputs_record`)."""
    return {
        "origin": scn.origin_lat_lon_alt,
        "camera_trigger_distance_m": scn.camera_trigger_distance_m,
        "inputs": scn.inputs_record,
    }


def make_plan(scn: Scenario) -> CoveragePlan:
    """Plan the scenario and check the plan independently (`sim.evaluate.plan_check`) before use.

    A plan that fails the check raises `PlanCheckError` (a `UserError`: one line, exit 2), so it
    is never written or flown; nor is a tour longer than a plan.json may hold (refused first:
    `sim.log.plan_strict.track_length_problem`). Plans of the reference methods (`planner.method:
    reference | reference_loops`, thesis 5.5) are not checked: they are flown to be compared as
    they are, and the sharp corners fail continuity and curvature by design."""
    from sim.evaluate.plan_check import require_valid
    from sim.log.plan_strict import track_length_problem

    pause_at("planning")
    where = str(scn.path or scn.name)
    try:
        p = plan(scn.mission)
    except PlanningError as e:
        raise UserError(f"{where}: cannot plan: {e}") from None
    if problem := track_length_problem(p.trajectory.length_m):
        raise UserError(f"{where}: the planned tour is {problem}: split the field")
    if scn.mission.options.method == "thesis":
        require_valid(p, where)
    return p


def trigger_of(
    scn: Scenario,
    trajectory: Trajectory | None = None,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
) -> Trigger:
    """The scenario's camera trigger; with `camera.trigger_mode: passes`, the stations on the
    covering passes of `trajectory` (planned in `wind_enu_mps`), which it then needs."""
    base = Trigger(interval_s=scn.trigger_interval_s, distance_m=scn.trigger_distance_m)
    if scn.trigger_mode == "continuous":
        return base
    if trajectory is None:
        raise ValueError("camera.trigger_mode passes needs the plan, to place the stations")
    e = scn.evaluation
    m = scn.mission
    stations = pass_stations(
        trajectory,
        base,
        m.airframe.cruise_airspeed_mps,
        m.coverage_alt_m,
        wind_enu_mps=wind_enu_mps,
        alt_band_m=e.altitude_band_m,
        max_tilt_rad=e.max_tilt_rad,
        pitch_trim_rad=m.airframe.cruise_pitch_rad,
        terrain=m.terrain,
        gate_m=0.5 * m.swath_m,
    )
    return Trigger(stations=stations)


def make_plant(scn: Scenario):
    """A JSBSim plant for the scenario's aircraft, wind, turbulence, origin and seed."""
    from sim.flight.jsbsim_plant import JSBSimPlant

    if scn.aircraft_model is None:
        raise UserError(
            f"{scn.path or scn.name}: aircraft.model is needed to fly (a folder under aircraft/)"
        )
    plant = JSBSimPlant(
        model=scn.aircraft_model,
        aircraft_root=scn.aircraft_dir.parent if scn.aircraft_dir else None,
        rate_hz=float(scn.sim.rate_hz),
        origin_lat_deg=scn.origin.lat_deg,
        origin_lon_deg=scn.origin.lon_deg,
        origin_alt_m=scn.origin.alt_m,
        seed=scn.seed,
    )
    if scn.mission.terrain is not None:
        plant.set_terrain(lambda x, y: float(scn.mission.terrain.height_m(x, y)))
    plant.set_wind(scn.wind.east_mps(), scn.wind.north_mps())
    if scn.wind.turbulence != "none":
        plant.set_turbulence(scn.wind.turbulence, max(scn.wind.speed_mps, 1.0))
    if scn.faults.active:
        from sim.flight.faults import FaultyPlant

        return FaultyPlant(
            plant,
            scn.faults,
            seed=scn.seed,
            base_wind_enu_mps=(scn.wind.east_mps(), scn.wind.north_mps(), 0.0),
        )
    return plant


def wind_warning(scn: Scenario) -> str | None:
    """A one-line warning when the wind (plus a gust's peak) is too strong for the plan's turns.

    `sim.flight.faults.wind_turn_check`: downwind the turns need atan((V + W)^2 / (g R)) x 1.2 of
    bank; above the airframe's bank_max they are flown wide (cross-track error in the turns).
    A warning, not an error: the flight is still safe where the turns have room.
    """
    from sim.flight.faults import wind_turn_check

    af = scn.mission.airframe
    w = scn.wind.speed_mps + (scn.faults.gust.speed_mps if scn.faults.gust else 0.0)
    if w <= 0.0:
        return None
    pw = scn.mission.options.wind_enu_mps
    if (
        scn.faults.gust is None
        and math.hypot(pw[0] - scn.wind.east_mps(), pw[1] - scn.wind.north_mps()) < 1e-6
    ):
        return None  # planned for this wind: the turns are air-relative (planner.tour.wind)
    chk = wind_turn_check(af.cruise_airspeed_mps, w, af.turn_radius_m, af.bank_max_rad)
    return None if chk.ok else f"{scn.path or scn.name}: {chk.message()}"


@dataclass(frozen=True)
class Flight:
    log: FlightLog
    status: str
    reason: str
    wall_s: float


class _Progress:
    """A tqdm bar over the planned length when stderr is a terminal; silent otherwise."""

    def __init__(self, total_m: float, label: str) -> None:
        self.bar = terminal_bar(round(total_m), unit="m", desc=label, leave=False)
        self.last = 0

    def __call__(self, t_s: float, along_m: float) -> None:
        if self.bar is not None:
            s = int(min(max(along_m, 0.0), self.bar.total))
            if s > self.last:
                self.bar.update(s - self.last)
                self.last = s

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def fly_trajectory(
    scn: Scenario,
    traj: Trajectory,
    *,
    progress: bool = True,
    autopilot=None,
    length_m: float | None = None,
) -> Flight:
    """Fly the trajectory in JSBSim under the autopilot (sim.flight.loop); `autopilot` (a
    `sim.flight.loop.Guidance`, e.g. a mission autopilot) flies instead of the harness's path
    follower, from the trajectory's start; `length_m` (default the trajectory's) sets the time
    limit and the progress bar."""
    from sim.flight.autopilot.x8 import params_for
    from sim.flight.loop import fly

    warn = wind_warning(scn)
    if warn is not None:
        print(f"skysweep: warning: {warn}", file=sys.stderr)
    plant = make_plant(scn)
    params = params_for(scn.mission.airframe)
    length = traj.length_m if length_m is None else float(length_m)
    bar = _Progress(length, "flying") if progress else None
    t0 = time.perf_counter()
    try:
        res = fly(
            traj,
            plant,
            params,
            guidance_rate_hz=float(scn.sim.guidance_rate_hz),
            log_rate_hz=20.0,
            timeout_s=scn.sim.timeout_for_s(length, scn.mission.airframe.cruise_airspeed_mps),
            progress=bar,
            obstacles=obstacle_field(scn),
            autopilot=autopilot,
        )
    finally:
        if bar is not None:
            bar.close()
    return Flight(res.log, res.status, res.reason, time.perf_counter() - t0)


def software_metadata(scn: Scenario) -> dict[str, str]:
    """MCAP metadata of a flight: scenario name, sha256 and path, seed, software version."""
    md = {
        "scenario": scn.name,
        "scenario_sha256": scenario_digest(scn),
        "seed": str(scn.seed),
        "software_version": __version__,
    }
    if scn.path is not None:
        # where the attached scenario's relative files are (`sim.attached_scenario`)
        md["scenario_path"] = str(scn.path.resolve())
    return md


LAYOUT_NAME = "foxglove-layout.json"


MIN_LOG_ROWS = 2  # what `evaluate` needs of a log


def write_interrupted_log(
    path: Path,
    scn: Scenario,
    log: FlightLog,
    plan_doc: dict[str, Any] | None,
    *,
    map_files: bool = True,
    plan_json: str | None = None,
) -> bool:
    """An interrupted flight's MCAP (`write_flight_log`, with its `map_files` and `plan_json`),
    only when it logged the MIN_LOG_ROWS rows `evaluate` needs: an interrupt before them
    leaves no file rather than one that cannot be read back. Returns whether it was written."""
    if len(log) < MIN_LOG_ROWS:
        return False
    write_flight_log(path, scn, log, plan_doc, map_files=map_files, plan_json=plan_json)
    return True


def write_flight_log(
    path: Path,
    scn: Scenario,
    log: FlightLog,
    plan_doc: dict[str, Any] | None,
    flown: CoverageResult | None = None,
    *,
    map_files: bool = True,
    plan_json: str | None = None,
) -> None:
    """The flight as MCAP (Foxglove schemas; lossless FlightLog; written atomically): the one
    writer of `fly`, `run` and `run --mode mission`, so the same flight gives the same file. Log
    times start at the scenario's `start_time` (UTC); /geojson holds the field, holes, obstacles
    and plan (`sim.gis_export.flight_map_geojson`), its path drawn from its primitives to within
    centimetres, as in /scene (`sim.gis_export.map_plan_doc`). With `flown`, the flight's
    evaluated coverage (`run`), the final /scene adds the camera footprints and /geojson a
    second message with the coverage gaps; without (`fly`, which does not evaluate), the file is
    the same less those two messages. Beside it go `LAYOUT_NAME`, the Foxglove layout of this
    scenario (`sim.log.mcap.layout`: the map on its origin, zoomed to its field), and the same
    map for GIS tools as GeoJSON and KML (`path` with suffix .geojson, .kml): the features of
    /geojson, the gaps included, and the flown track (`sim.gis_export.write_map_files`), with
    `map_files` (the most costly part of a log, for a plan of many points: not for sweeps; `run`
    and `fly` with --figures). `plan_json`: the compact JSON of `plan_doc`, plan.json's text
    (`sim.log.plan_io.write_plan_doc` returns it), attached as it is rather than encoded
    again."""
    from sim.gis_export import (
        flight_map_features_json,
        flight_map_geojson,
        gap_features,
        map_plan_doc,
        scenario_gis_scene,
        write_map_files,
    )
    from sim.log.mcap.flight import write_flight_mcap
    from sim.log.mcap.layout import foxglove_layout
    from sim.log.plan_io import plan_doc_json

    origin = scn.origin_lat_lon_alt
    barns = [h for h in scn.mission.holes if not h.keep_out and h.height_m > 0]  # all_obstacles
    scene = scenario_gis_scene(scn)
    gaps = [] if flown is None else gap_features(flown.gaps, origin)
    drawn = None if plan_doc is None else map_plan_doc(plan_doc)
    if plan_doc is not None and plan_json is None:
        plan_json = plan_doc_json(plan_doc)  # the writer attaches plan.json's text
    write_flight_mcap(
        path,
        log,
        plan_doc=drawn,
        plan_json=plan_json,
        field_xy=scn.mission.field_xy,
        obstacles=all_obstacles(scn),
        keep_out=[(h.polygon_xy, h.name) for h in scn.mission.holes if h not in barns],
        footprints_xy=None if flown is None else flown.footprints_xy,
        scenario_text=scn.text,
        metadata=software_metadata(scn),
        origin=origin,
        start_time_ns=scn.start_time_ns,
        geojson=flight_map_features_json(scene, drawn, origin),
        geojson_after=gaps,
    )
    layout = foxglove_layout(origin[:2], scn.mission.field_xy)
    # compact: json's C encoder (indented JSON is written by its Python one, ~1.5 ms a log)
    write_text(path.with_name(LAYOUT_NAME), json.dumps(layout, separators=(",", ":")) + "\n")
    if map_files:
        doc = flight_map_geojson(scene, drawn, origin)
        write_map_files(path, f"{scn.name}: {path.stem}", log, doc, gaps, origin)


def flight_metrics(
    traj: Trajectory, flight: Flight, obstacles: ObstacleField | None
) -> dict[str, Any]:
    """The metrics.json "flown" block of a flight, without the coverage
    (`sim.evaluate.metrics.measure_flight`)."""
    return measure_flight(traj, flight.log, flight.status, flight.reason, obstacles).as_dict()


def obstacle_field(scn: Scenario) -> ObstacleField | None:
    """All obstacles (`all_obstacles`) with the clearances, tops on the terrain (z above the
    datum); None without obstacles."""
    obstacles = all_obstacles(scn)
    if not obstacles:
        return None
    if scn.mission.terrain is not None:
        t = scn.mission.terrain
        obstacles = tuple(
            dataclasses.replace(ob, height_m=ob.height_m + t.max_under_m(ob.polygon_xy))
            for ob in obstacles
        )
    o = scn.mission.options
    return ObstacleField(obstacles, o.clearance_h_m, o.clearance_v_m)


def all_obstacles(scn: Scenario) -> tuple[Obstacle, ...]:
    """The obstacles around the field and the barns inside it (holes with a height)."""
    barns = tuple(
        Obstacle(h.polygon_xy, h.height_m, h.name)
        for h in scn.mission.holes
        if not h.keep_out and h.height_m > 0
    )
    return (*scn.mission.obstacles, *barns)


def coverage_settings(scn: Scenario) -> CoverageSettings:
    """The evaluator's settings of the scenario: its coverage altitude, `evaluation:` block,
    obstacles (`all_obstacles`), holes and terrain."""
    e = scn.evaluation
    return CoverageSettings(
        coverage_alt_m=scn.mission.coverage_alt_m,
        alt_band_m=e.altitude_band_m,
        max_tilt_rad=e.max_tilt_rad,
        resolution_m=e.resolution_m,
        obstacles=all_obstacles(scn),
        holes_xy=tuple(h.polygon_xy for h in scn.mission.holes),
        terrain=scn.mission.terrain,
    )


def evaluate_planned(
    scn: Scenario,
    p: CoveragePlan,
    trigger: Trigger | None = None,
    settings: CoverageSettings | None = None,
) -> CoverageResult:
    """The plan's camera coverage flown ideally in its planning wind (`evaluate_trajectory`)."""
    return evaluate_trajectory(scn, p.trajectory, p.wind_enu_mps, trigger, settings)


def evaluate_trajectory(
    scn: Scenario,
    trajectory: Trajectory,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
    trigger: Trigger | None = None,
    settings: CoverageSettings | None = None,
) -> CoverageResult:
    """Camera coverage of a planned trajectory flown ideally at the scenario's airspeed in the
    given wind, with the scenario's camera, trigger (or `trigger`) and evaluation settings (or
    `settings`, `coverage_settings`)."""
    try:
        return evaluate_plan(
            trajectory,
            scn.mission.airframe.cruise_airspeed_mps,
            scn.mission.field_xy,
            scn.camera,
            trigger or trigger_of(scn, trajectory, wind_enu_mps),
            settings or coverage_settings(scn),
            pitch_trim_rad=scn.mission.airframe.cruise_pitch_rad,
            wind_enu_mps=wind_enu_mps,
        )
    except ValueError as e:
        raise UserError(f"{scn.path or scn.name}: planned coverage: {e}") from None


def evaluate_flown(
    scn: Scenario,
    log: FlightLog,
    trigger: Trigger | None = None,
    plan: CoveragePlan | None = None,
    settings: CoverageSettings | None = None,
) -> CoverageResult:
    """The flown log's camera coverage; `plan` (the plan flown) places the stations of a
    `camera.trigger_mode: passes` camera, unless `trigger` is given; `settings`: as in
    `evaluate_trajectory`."""
    try:
        if trigger is None:
            trigger = (
                trigger_of(scn)
                if plan is None
                else trigger_of(scn, plan.trajectory, plan.wind_enu_mps)
            )
        return evaluate_log(
            log,
            scn.mission.field_xy,
            scn.camera,
            trigger,
            settings or coverage_settings(scn),
        )
    except ValueError as e:
        raise UserError(f"{scn.path or scn.name}: flown coverage: {e}") from None


def evaluate_run(
    scn: Scenario,
    p: CoveragePlan,
    flight: Flight,
    settings: CoverageSettings | None = None,
) -> CoverageReport:
    """The `CoverageReport` of a flight of the plan `p`: planned and flown coverage with the
    scenario's (or the given) settings, the flight's metrics and clearance to the obstacles
    (`obstacle_field`)."""
    settings = settings or coverage_settings(scn)
    obst = obstacle_field(scn)
    planned_cov = evaluate_planned(scn, p, settings=settings)
    flown_cov = (
        evaluate_flown(scn, flight.log, plan=p, settings=settings) if len(flight.log) > 1 else None
    )
    return CoverageReport(
        scenario=scn.name,
        seed=scn.seed,
        plan=p,
        planned=planned_cov,
        flight=measure_flight(p.trajectory, flight.log, flight.status, flight.reason, obst),
        flown=flown_cov,
    )


def clean_metrics(v: Any) -> Any:
    """JSON-ready: floats rounded to 1e-6, non-finite to null."""
    if isinstance(v, dict):
        return {k: clean_metrics(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [clean_metrics(x) for x in v]
    if isinstance(v, float | np.floating):
        f = float(v)
        return round(f, 6) if math.isfinite(f) else None
    if isinstance(v, np.integer):
        return int(v)
    return v


def write_metrics(path: Path, metrics: dict[str, Any]) -> None:
    write_text(path, json.dumps(clean_metrics(metrics), indent=2, sort_keys=False) + "\n")


def expect_failures(expect: dict[str, float], metrics: dict[str, Any]) -> list[str]:
    """The scenario's `expect:` thresholds that the metrics miss (one line each)."""
    fl, pl = metrics.get("flown", {}), metrics.get("planned", {})
    checks = {
        "min_flown_coverage": (fl.get("coverage"), ">="),
        "min_planned_coverage": (pl.get("coverage"), ">="),
        "max_xtrack_rms_m": (fl.get("xtrack_rms_m"), "<="),
        "max_xtrack_max_m": (fl.get("xtrack_max_m"), "<="),
        "min_clearance_m": (fl.get("min_clearance_m"), ">="),
    }
    out = []
    for key, limit in expect.items():
        value, op = checks[key]
        if value is None:
            if key == "min_clearance_m":
                continue  # no obstacles: nothing to clear
            out.append(f"{key}: no value measured")
        elif (op == ">=" and value < limit) or (op == "<=" and value > limit):
            out.append(f"{key}: {value:.4g} {'<' if op == '>=' else '>'} {limit:.4g}")
    return out


def run_scenario(
    scn: Scenario,
    outdir: Path,
    *,
    report: bool = True,
    figures: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Plan, fly, evaluate and report one scenario into `outdir`; returns the metrics.

    `report`: also write report.md (`skysweep run`). `figures` (`run --figures`): also draw
    plan.png and the report's figures, and write the flight's map files (`write_map_files`);
    a figure costs about half a second a run and matplotlib's import a second a process, the
    map files a few 10 ms, so without it a run writes neither, and removes a plan.png it finds
    (an earlier run's, of a plan this one has replaced). Sweeps, the regression check and the
    studies pass `report=False` and no figures: plan.json, flight.mcap (with its Foxglove
    layout) and metrics.json only."""
    from sim.log.plan_io import plan_to_dict, write_plan_doc

    outdir.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    p = make_plan(scn)
    timings["plan"] = time.perf_counter() - t0
    digest = scenario_digest(scn)
    plan_doc = plan_to_dict(p, scenario_sha256=digest, **plan_json_extras(scn))
    plan_json = write_plan_doc(plan_doc, outdir / "plan.json")
    if figures:
        from sim.report.figures import plot_plan

        plot_plan(p, outdir / "plan.png")
    else:
        (outdir / "plan.png").unlink(missing_ok=True)
    flight = fly_trajectory(scn, p.trajectory, progress=progress)
    timings["fly"] = flight.wall_s
    if flight.status == "interrupted":
        path = outdir / "flight.mcap"
        write_interrupted_log(
            path, scn, flight.log, plan_doc, map_files=figures, plan_json=plan_json
        )
        raise KeyboardInterrupt
    t0 = time.perf_counter()
    run = evaluate_run(scn, p, flight)
    timings["evaluate"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    write_flight_log(
        outdir / "flight.mcap",
        scn,
        flight.log,
        plan_doc,
        run.flown,
        map_files=figures,
        plan_json=plan_json,
    )
    timings["log"] = time.perf_counter() - t0
    metrics = run.metrics()  # the edge: from here on the report is its metrics.json form
    if scn.mission.terrain is not None:
        metrics["terrain_vertical_datum"] = scn.mission.terrain.vertical_datum
    if report:
        from sim.report.run_report import write_report

        t0 = time.perf_counter()
        write_report(
            outdir,
            title=scn.name,
            plan=p,
            log=flight.log,
            planned_cov=run.planned,
            flown_cov=run.flown,
            metrics=clean_metrics(metrics),
            flight_status=flight.status,
            figures=figures,
        )
        timings["report"] = time.perf_counter() - t0
    metrics["timings_s"] = timings
    write_metrics(outdir / "metrics.json", metrics)
    return clean_metrics(metrics)
