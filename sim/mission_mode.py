"""Mission mode: the exported mission flown as ArduPlane's AUTO mode flies it, beside the
harness's own flight of the same plan (issue 19).

`run_mission_mode(scn, outdir)`: plan (with the mission radius and run-in below), export the
plan as a QGroundControl `.plan` with camera commands and its `.param` file (its turns learned,
below), read that file back, fly it in JSBSim under `sim.flight.mission` (ArduPlane's L1
waypoint navigation, AP_Mission, AP_Camera's distance trigger;
`sim.flight.mission.params.exported_params`), fly the same plan under the harness's path
follower, and evaluate both: coverage from the photos the mission's commands took (mission) and
from the scenario's camera (harness), the largest distance from the planned path, the clearance
to the obstacles.

Why the plan changes in mission mode (measured in reports/mission.md): ArduPlane's L1 law has no
curvature feed-forward and its roll follows a 0.5 s lag (RLL2SRV_TCONST), so an arc needs bank in
reserve for the law's corrections. The mission is planned with the turn radius whose steady bank
is `MISSION_BANK_RESERVE_DEG` below ROLL_LIMIT_DEG, R = V^2 / (g tan(ROLL_LIMIT - 15 deg)) rounded
up to 5 m (55 m for the X8 at 17 m/s and 45 degrees), never below the aircraft's own radius; and
with a run-in of at least `MISSION_RUN_IN_M` before and after every pass, so that each pass
starts with the aircraft converged on its line (1.2 L1 at NAVL1_PERIOD 6 s, NAVL1_DAMPING 1).
In a planning wind `planner.turns: auto` plans Dubins trochoids for the mission: ArduPlane's L1
law flies the waypoints' chords with its own roll whatever the plan's curvature, and on
demo-crosswind the mission of the continuous-curvature plan flew 99.77 % and strayed 3.3 m (the
harness 1.0 m), that of the Dubins plan 100.00 % and 2.0 m (harness 2.7 m). In still air the
continuous turns stay (demo: 99.98 % and 1.6 m against 99.99 % and 1.9 m with Dubins turns).

Learned turns (`fly_learned`): flown on the plan's chords, ArduPlane's navigation still lags
each turn's entry and settles outside it (5.9 m from the demo's plan where the harness stays
within 1.9 m: the roll lag and the airframe's slip, which no ArduPlane parameter removes;
docs/mission.md has the alternatives measured). The turns repeat, so the export learns from its
own flights, as iterative learning control does for a repeated trajectory (Bristow, Tharayil and
Alleyne, "A survey of iterative learning control", IEEE Control Systems 26(3), 2006: the
Q-filtered update u_{j+1}(k) = Q(u_j(k) + L e_j(k + 1))): after each flight, every waypoint
inside a maneuver moves sideways by -LEARN_GAIN times the cross-track error the flight had
LEARN_AHEAD_M (about a second at cruise, measured best of 8, 12 and 16 m) further along the plan
(L = -LEARN_GAIN, the look-ahead as the time shift, Q the clip to +-LEARN_MAX_OFFSET_M); the
passes never move. Of the first export and LEARN_FLIGHTS learned ones, the flight that stays out
of every clearance volume, completes and strays least is kept, and its mission is the one
written. The offsets are learned on this model of the airframe: they pre-compensate its lag, a
real airframe's is checked with `skysweep fly --mission`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from planner.constants import G_MPS2
from planner.curves.trajectory import Trajectory
from planner.mission import Airframe
from sim.atomic import write_text
from sim.errors import UserError
from sim.evaluate import Trigger
from sim.export_waypoints import TurnOffsets, maneuver_interior
from sim.flight.autopilot.path_manager import PathManager
from sim.flight.mission.autopilot import MissionAutopilot
from sim.flight.mission.executor import LocalItem, check_mission
from sim.flight.mission.items import local_items, mission_length_m, mission_path
from sim.flight.mission.params import ArduPlaneParams
from sim.log.flightlog import FlightLog
from sim.mission_export import nav_params_for
from sim.pipeline import Flight, fly_trajectory
from sim.scenario import Scenario

MISSION_BANK_RESERVE_DEG = 15.0
MISSION_RADIUS_STEP_M = 5.0
MISSION_RUN_IN_M = 40.0


def mission_turn_radius_m(airframe: Airframe, nav: ArduPlaneParams) -> float:
    """The planning radius of a mission flown with `nav` (module docstring)."""
    bank = math.radians(nav.roll_limit_deg - MISSION_BANK_RESERVE_DEG)
    if bank <= math.radians(5.0):
        raise UserError(
            f"ROLL_LIMIT_DEG {nav.roll_limit_deg:g} leaves no bank for turns after the "
            f"{MISSION_BANK_RESERVE_DEG:g} degree reserve the L1 law needs"
        )
    v = airframe.cruise_airspeed_mps
    r = v * v / (G_MPS2 * math.tan(bank))
    r = math.ceil(r / MISSION_RADIUS_STEP_M - 1e-9) * MISSION_RADIUS_STEP_M
    return max(airframe.turn_radius_m, r)


def mission_scenario(scn: Scenario, nav: ArduPlaneParams) -> Scenario:
    """`scn` with the mission radius and run-in, and Dubins turns in a planning wind (module
    docstring)."""
    m = scn.mission
    af = dataclasses.replace(m.airframe, turn_radius_m=mission_turn_radius_m(m.airframe, nav))
    opts = dataclasses.replace(m.options, run_in_m=max(m.options.run_in_m, MISSION_RUN_IN_M))
    if opts.turns == "auto" and any(v != 0.0 for v in opts.wind_enu_mps):
        opts = dataclasses.replace(opts, turns="dubins")
    return dataclasses.replace(scn, mission=dataclasses.replace(m, airframe=af, options=opts))


def read_mission_items(
    path: Path, scn: Scenario, params_path: Path | None = None
) -> tuple[tuple[LocalItem, ...], ArduPlaneParams, list[str]]:
    """A mission file (QGC WPL 110 or .plan) in the scenario's frame, the parameters to fly it
    with (`params_path`, else the file beside it with the suffix .param, else ArduPlane's
    defaults with the scenario's airframe), and the warning lines."""
    from sim.log.mission_files import read_mission_file, read_param_file

    mf = read_mission_file(path)
    o = scn.origin
    origin = (o.lat_deg, o.lon_deg, o.alt_m)
    try:
        items = local_items(mf.items, mf.home[2], origin)
        ignored = check_mission(items)
    except ValueError as e:
        raise UserError(f"{path}: {e}") from None
    check_terrain_items(path, items, scn, None, None)
    warnings = []
    if ignored:
        warnings.append(f"{path}: not modelled, ignored: {', '.join(ignored)}")
    if params_path is None and path.with_suffix(".param").is_file():
        params_path = path.with_suffix(".param")
    base = nav_params_for(scn)
    if params_path is None:
        nav = ArduPlaneParams.for_airframe(
            base.airspeed_cruise_mps, base.airspeed_min_mps / 1.2, base.trim_throttle_pct / 100
        )
        warnings.append(f"{path}: no .param file: flying with ArduPlane's defaults")
        return items, nav, warnings
    values = read_param_file(params_path)
    try:
        nav, unknown = ArduPlaneParams.from_mapping(values, base=base)
    except ValueError as e:
        raise UserError(f"{params_path}: {e}") from None
    check_terrain_items(path, items, scn, nav, params_path)
    if unknown:
        shown = ", ".join(unknown[:8]) + (", ..." if len(unknown) > 8 else "")
        warnings.append(f"{params_path}: {len(unknown)} parameters not modelled: {shown}")
    return items, nav, warnings


def check_terrain_items(
    path: Path,
    items: tuple[LocalItem, ...],
    scn: Scenario,
    nav: ArduPlaneParams | None,
    params_path: Path | None,
) -> None:
    """A terrain-relative item (frame 10/11) needs the scenario's terrain to be flown over and,
    in the parameters it is flown with, TERRAIN_ENABLE 1 (without terrain data ArduPlane cannot
    hold a height above it; the fallback is not modelled): UserError naming the first."""
    first = next((it for it in items if it.terrain_alt), None)
    if first is None:
        return
    if scn.mission.terrain is None:
        raise UserError(
            f"{path}: item {first.seq} is terrain-relative (MAV_FRAME_GLOBAL_TERRAIN_ALT) and "
            f"{scn.path or scn.name} has no terrain to fly it over"
        )
    if nav is not None and nav.terrain_enable != 1.0:
        raise UserError(
            f"{params_path}: TERRAIN_ENABLE is {nav.terrain_enable:g} and {path} has "
            f"terrain-relative items (item {first.seq}): set TERRAIN_ENABLE 1"
        )


def mission_terrain(scn: Scenario, nav: ArduPlaneParams):
    """The terrain the vehicle knows (`sim.flight.mission.terrain.vehicle_terrain` at
    TERRAIN_SPACING), None without a terrain."""
    from sim.flight.mission.terrain import vehicle_terrain

    t = scn.mission.terrain
    return None if t is None else vehicle_terrain(t, nav.terrain_spacing_m, scn.origin_lat_lon_alt)


def fly_mission(
    scn: Scenario,
    items: tuple[LocalItem, ...],
    nav: ArduPlaneParams,
    start: Trajectory | None = None,
    *,
    progress: bool = True,
) -> tuple[Flight, MissionAutopilot]:
    """Fly `items` in JSBSim as ArduPlane would; `start` (the plan) gives the start pose, else
    the mission's own legs (`mission_path`)."""
    from sim.flight.autopilot.x8 import params_for

    grid = mission_terrain(scn, nav) if any(it.terrain_alt for it in items) else None
    ap = MissionAutopilot(items, nav, params_for(scn.mission.airframe), terrain=grid)
    path = start if start is not None else mission_path(items, nav, grid)
    length = max(path.length_m, mission_length_m(items, nav))
    flight = fly_trajectory(scn, path, progress=progress, autopilot=ap, length_m=length)
    return flight, ap


def relative_to_plan(log: FlightLog, traj: Trajectory) -> FlightLog:
    """`log` with its path columns (primitive, xtrack_m, alt_cmd_m, alt_err_m, yaw_cmd_rad,
    along_track_m) measured against the planned trajectory, walked forward as the harness's
    path manager walks it, so that two flights of one plan are compared on the same terms."""
    pm = PathManager(traj)
    cols = {n: [] for n in ("primitive", "xtrack_m", "alt_cmd_m", "yaw_cmd_rad", "along_track_m")}
    for x, y in zip(log.x_m.tolist(), log.y_m.tolist(), strict=True):
        pt = pm.update(x, y)
        cols["primitive"].append(pt.index)
        cols["xtrack_m"].append(pt.xtrack_m)
        cols["alt_cmd_m"].append(pt.alt_cmd_m)
        cols["yaw_cmd_rad"].append(pt.yaw_path_rad)
        cols["along_track_m"].append(pt.s_m)
    new = {k: np.asarray(v) for k, v in cols.items()}
    new["primitive"] = new["primitive"].astype(log.primitive.dtype)
    new["alt_err_m"] = np.asarray(log.z_m) - new["alt_cmd_m"]
    meta = dict(log.meta)
    meta["path_columns"] = "relative to the planned trajectory (sim.mission_mode)"
    return dataclasses.replace(log, **new, meta=meta)


def photo_trigger(log: FlightLog) -> Trigger | None:
    """The camera instants a mission flight recorded (log meta "photos"), or None if none."""
    photos = log.meta.get("photos") or []
    if not photos:
        return None
    return Trigger(times_s=tuple(float(p[0]) for p in photos))


def warn(lines: list[str]) -> None:
    for line in lines:
        print(f"skysweep: warning: {line}", file=sys.stderr)


def mission_summary(ap: MissionAutopilot, items, nav: ArduPlaneParams) -> dict[str, Any]:
    """The metrics.json "mission" block: items, photos, the parameters flown."""
    return {
        "items": len(items),
        "nav_items": sum(1 for it in items if it.is_nav),
        "photos": len(ap.photos),
        "params": nav.as_mapping(terrain=any(it.terrain_alt for it in items)),
    }


def coverage_report(scn: Scenario, p, flight: Flight, trigger: Trigger | None, settings):
    """The CoverageReport of one flight of plan `p` (`trigger` None: no photos, no coverage)."""
    from sim.evaluate.metrics import CoverageReport, measure_flight
    from sim.pipeline import evaluate_flown, evaluate_planned, obstacle_field

    planned = evaluate_planned(scn, p, settings=settings)
    flown = None
    if len(flight.log) > 1 and (trigger is not None or photo_trigger(flight.log) is None):
        flown = evaluate_flown(scn, flight.log, trigger=trigger, plan=p, settings=settings)
    metrics = measure_flight(
        p.trajectory, flight.log, flight.status, flight.reason, obstacle_field(scn)
    )
    return CoverageReport(scn.name, scn.seed, p, planned, metrics, flown)


def export_mission_files(
    scn: Scenario,
    p,
    plan_doc: dict,
    out: Path,
    nav: ArduPlaneParams,
    offsets: TurnOffsets | None = None,
    *,
    quiet: bool = False,
    alt_mode: str | None = None,
) -> Path:
    """Write `out`/mission.plan and mission.param as `skysweep export --scenario` writes them
    (the same camera commands, geofence and rally point, `sim.mission_export`), with the
    maneuvers' waypoints moved by `offsets`; returns the mission's path. `quiet`: no warning
    line (a learning flight's export repeats the first one's). `alt_mode`: the waypoints'
    altitudes (`sim.export.build_mission`; default `default_alt_mode`, as `skysweep export`)."""
    from sim.export import export_plan
    from sim.mission_export import FENCE_MARGIN_M, export_camera, export_fence

    path = out / "mission.plan"
    camera, no_camera = export_camera(path, plan_doc, scn, None)
    if no_camera is not None and not quiet:
        warn([no_camera])
    fence, _ = export_fence(scn, FENCE_MARGIN_M)
    try:
        export_plan(
            plan_doc,
            "plan",
            path,
            scn.origin_lat_lon_alt,
            cruise_speed_mps=scn.mission.airframe.cruise_airspeed_mps,
            terrain=scn.mission.terrain,
            fence=fence,
            nav_params=nav,
            offsets=offsets,
            alt_mode=alt_mode or default_alt_mode(scn),
            coverage_band_m=scn.mission.options.coverage_band_m,
            **camera,
        )
    except ValueError as e:
        raise UserError(f"{scn.path or scn.name}: export: {e}") from None
    return path


def default_alt_mode(scn: Scenario) -> str:
    """The export's altitudes by default: above the terrain when the scenario has one, else
    relative to home."""
    return "home" if scn.mission.terrain is None else "terrain"


LEARN_FLIGHTS = 3  # flights that learn the turns' offsets, after the first
LEARN_GAIN = 0.5  # of the flown cross-track error taken off the offsets per flight
LEARN_AHEAD_M = 16.0  # a waypoint's offset learns from the error this far past it
LEARN_MAX_OFFSET_M = 5.0
LEARN_STEP_M = 1.0


def next_offsets(traj: Trajectory, log: FlightLog, offsets: TurnOffsets | None) -> TurnOffsets:
    """One learning step (module docstring): the maneuvers' offsets less LEARN_GAIN times the
    cross-track error the flight `log` (columns relative to `traj`) had LEARN_AHEAD_M further
    along the plan, within +-LEARN_MAX_OFFSET_M; the passes keep 0."""
    grid = np.arange(0.0, traj.length_m + 0.5 * LEARN_STEP_M, LEARN_STEP_M)
    prev = np.zeros_like(grid) if offsets is None else np.interp(grid, offsets.s_m, offsets.left_m)
    s_al = np.asarray(log.along_track_m, dtype=float)
    xt = np.asarray(log.xtrack_m, dtype=float)
    if s_al.size < 2:
        return TurnOffsets(grid, prev)
    order = np.argsort(s_al, kind="stable")
    err = np.interp(grid + LEARN_AHEAD_M, s_al[order], xt[order])
    left = prev - LEARN_GAIN * err * maneuver_interior(traj, grid)
    return TurnOffsets(grid, np.clip(left, -LEARN_MAX_OFFSET_M, LEARN_MAX_OFFSET_M))


@dataclasses.dataclass(frozen=True)
class LearnedMission:
    """The mission chosen by `fly_learned`: its file (`path`, with its .param beside it), items
    and parameters as read back, its flight (path columns relative to the plan) and autopilot,
    the offsets it was exported with, and one record per flight flown (`history`: flight,
    status, xtrack_max_m, min_clearance_m, max_offset_m) with the index `chosen`."""

    path: Path
    items: tuple[LocalItem, ...]
    nav: ArduPlaneParams
    flight: Flight
    autopilot: MissionAutopilot
    offsets: TurnOffsets | None
    history: tuple[dict[str, Any], ...]
    chosen: int
    warnings: tuple[str, ...]


def fly_learned(
    scn: Scenario,
    p,
    plan_doc: dict,
    outdir: Path,
    nav: ArduPlaneParams,
    *,
    flights: int = LEARN_FLIGHTS,
    progress: bool = True,
    alt_mode: str | None = None,
) -> LearnedMission:
    """Export and fly the mission, then `flights` times more with the offsets learned from the
    flight before (`next_offsets`); keep the flight that stays out of every clearance volume,
    completes, and strays least from the plan (ties: the earlier), and leave its mission in
    `outdir`. An interrupted flight ends the learning and is returned as chosen. `alt_mode`:
    the waypoints' altitudes (`export_mission_files`)."""
    from sim.evaluate.metrics import measure_flight
    from sim.pipeline import obstacle_field

    traj = p.trajectory
    clearance = scn.mission.options.clearance_h_m
    offsets: TurnOffsets | None = None
    best: LearnedMission | None = None
    best_key: tuple = ()
    history: list[dict[str, Any]] = []
    warnings: tuple[str, ...] = ()
    for j in range(flights + 1):
        path = export_mission_files(
            scn, p, plan_doc, outdir, nav, offsets, quiet=j > 0, alt_mode=alt_mode
        )
        items, nav_flown, warn_lines = read_mission_items(path, scn)
        warnings = warnings or tuple(warn_lines)
        flight, ap = fly_mission(scn, items, nav_flown, traj, progress=progress)
        flight = Flight(relative_to_plan(flight.log, traj), *dataclasses.astuple(flight)[1:])
        fm = measure_flight(traj, flight.log, flight.status, flight.reason, obstacle_field(scn))
        rec = {
            "flight": j,
            "status": flight.status,
            "xtrack_max_m": round(float(fm.xtrack_max_m or 0.0), 3),
            "min_clearance_m": fm.min_clearance_m,
            "max_offset_m": round(0.0 if offsets is None else offsets.max_abs_m, 3),
        }
        history.append(rec)
        here = LearnedMission(path, items, nav_flown, flight, ap, offsets, (), j, warnings)
        if flight.status == "interrupted":
            return dataclasses.replace(here, history=tuple(history))
        inside = fm.min_clearance_m is not None and fm.min_clearance_m < clearance
        key = (inside, flight.status != "completed", rec["xtrack_max_m"])
        if best is None or key < best_key:
            best, best_key = here, key
        if progress:
            print(
                f"mission flight {j + 1}/{flights + 1}: largest distance from the plan "
                f"{rec['xtrack_max_m']:.1f} m (offsets up to {rec['max_offset_m']:.1f} m)",
                file=sys.stderr,
            )
        if j < flights:
            offsets = next_offsets(traj, flight.log, offsets)
    assert best is not None
    if best.chosen != flights:  # the file on disk is the last flight's: write the chosen one
        export_mission_files(
            scn, p, plan_doc, outdir, nav, best.offsets, quiet=True, alt_mode=alt_mode
        )
    return dataclasses.replace(best, history=tuple(history))


def run_mission_mode(
    scn: Scenario,
    outdir: Path,
    *,
    report: bool = True,
    progress: bool = True,
    learn_flights: int | None = None,
    alt_mode: str | None = None,
) -> dict[str, Any]:
    """Plan, export, fly the export as ArduPlane and the plan under the harness, evaluate both
    and report into `outdir`; returns the metrics (module docstring). `learn_flights`: the
    learning flights after the first (default LEARN_FLIGHTS; 0: the unlearned export);
    `alt_mode` the export's altitudes (default `default_alt_mode`)."""
    from sim.log.plan_io import plan_to_dict
    from sim.pipeline import (
        clean_metrics,
        coverage_settings,
        make_plan,
        plan_json_extras,
        scenario_digest,
        write_flight_log,
        write_interrupted_log,
        write_metrics,
    )

    outdir.mkdir(parents=True, exist_ok=True)
    nav = nav_params_for(scn)
    scn_m = mission_scenario(scn, nav)
    p = make_plan(scn_m)
    digest = scenario_digest(scn)
    # "mode": this plan is the mission radius's and run-in's, not the scenario's own: `skysweep
    # fly` does not reuse it for a harness flight
    plan_doc = {
        **plan_to_dict(p, scenario_sha256=digest, **plan_json_extras(scn)),
        "mode": "mission",
    }
    write_text(outdir / "plan.json", json.dumps(plan_doc, separators=(",", ":")) + "\n")
    flights = LEARN_FLIGHTS if learn_flights is None else learn_flights
    learned = fly_learned(
        scn_m, p, plan_doc, outdir, nav, flights=flights, progress=progress, alt_mode=alt_mode
    )
    warn(list(learned.warnings))
    flight, ap, items, nav_flown = learned.flight, learned.autopilot, learned.items, learned.nav
    if flight.status == "interrupted":
        write_interrupted_log(outdir / "flight.mcap", scn_m, flight.log, plan_doc)
        raise KeyboardInterrupt
    harness = fly_trajectory(scn_m, p.trajectory, progress=progress)
    if harness.status == "interrupted":
        write_interrupted_log(outdir / "harness.mcap", scn_m, harness.log, plan_doc)
        raise KeyboardInterrupt
    settings = coverage_settings(scn_m)
    run_h = coverage_report(scn_m, p, harness, None, settings)
    run_m = coverage_report(scn_m, p, flight, photo_trigger(flight.log), settings)
    for name, fl, run in (("harness.mcap", harness, run_h), ("flight.mcap", flight, run_m)):
        write_flight_log(outdir / name, scn_m, fl.log, plan_doc, run.flown)
    metrics = run_m.metrics()
    metrics["mode"] = "mission"
    metrics["harness"] = run_h.metrics()["flown"]
    metrics["mission"] = mission_summary(ap, items, nav_flown)
    metrics["mission"]["learning"] = {
        "flights": list(learned.history),
        "chosen": learned.chosen,
        "gain": LEARN_GAIN,
        "ahead_m": LEARN_AHEAD_M,
        "max_offset_m": LEARN_MAX_OFFSET_M,
    }
    metrics["mission"]["turn_radius_m"] = scn_m.mission.airframe.turn_radius_m
    metrics["mission"]["run_in_m"] = scn_m.mission.options.run_in_m
    metrics["mission"]["alt_mode"] = alt_mode or default_alt_mode(scn)
    if report:
        from sim.report.mission_report import write_mission_report

        write_mission_report(
            outdir, scn.name, p, harness.log, flight.log, run_h, run_m, clean_metrics(metrics)
        )
    write_metrics(outdir / "metrics.json", metrics)
    return clean_metrics(metrics)
