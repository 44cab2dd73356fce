"""The `skysweep` commands that read a plan or a flight someone gives: `evaluate` and `export`.

Split from `sim.cli` (which registers them) and thin like it: each plan it reads is read as an
untrusted document, strictly, checked for provenance against `--scenario` and by the
independent check (`sim.plan_trust`); an MCAP's attached plan is read as strictly.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.errors import UserError


def cmd_evaluate(args: argparse.Namespace) -> int:
    from sim.attached_scenario import evaluation_scenario
    from sim.log.load import load_flight_log
    from sim.pipeline import evaluate_flown

    path = Path(args.log)
    if args.allow_truncated and args.scenario is None:
        raise UserError(
            f"{path}: --allow-truncated needs --scenario SCENARIO.yaml (the scenario attached to "
            "a cut MCAP is not read)"
        )
    scn, att = evaluation_scenario(path, args.scenario, args.force)
    o = scn.origin
    try:
        log = load_flight_log(
            path, origin=(o.lat_deg, o.lon_deg, o.alt_m), allow_truncated=args.allow_truncated
        )
    except ValueError as e:
        raise UserError(str(e)) from None  # its message names the file
    trigger = _stations_trigger(scn, path, att.plan_doc) if scn.trigger_mode == "passes" else None
    cov = evaluate_flown(scn, log, trigger)
    print(
        f"{path}: coverage {100 * cov.coverage:.2f} % of {cov.field_area_m2:.0f} m2, gaps "
        f"{cov.gap_area_m2:.0f} m2; {cov.n_usable_frames} of {cov.n_frames} frames usable"
    )
    return 0


def _stations_trigger(scn, log_path: Path, doc: dict | None):
    """The trigger of a camera fired on the passes: the stations of the plan the flight flew
    (`doc`, its MCAP's plan.json attachment, strictly read and checked: `sim.plan_trust`), else
    of the scenario planned again (deterministic)."""
    from sim.pipeline import make_plan, trigger_of
    from sim.plan_trust import checked_trajectory

    try:
        if doc is not None:
            traj = checked_trajectory(doc, scn, f"{log_path}[plan.json]")
            w = doc.get("wind_enu_mps") or (0.0, 0.0)
            return trigger_of(scn, traj, (float(w[0]), float(w[1])))
        p = make_plan(scn)
        return trigger_of(scn, p.trajectory, p.wind_enu_mps)
    except ValueError as e:
        raise UserError(f"{log_path}: the camera's stations: {e}") from None


def cmd_export(args: argparse.Namespace) -> int:
    from sim import mission_export as mx
    from sim.export import export_plan, param_path
    from sim.log.plan_io import read_plan_json
    from sim.plan_trust import checked_trajectory, require_current
    from sim.scenario import load_scenario

    mx.check_export_paths(args.plan, args.output, args.format)
    doc = read_plan_json(args.plan)
    scn = load_scenario(args.scenario) if args.scenario else None
    if scn is not None:
        mx.check_export_inputs(args.output, args.format, scn)
        require_current(doc, scn, args.plan, args.force)
    checked_trajectory(doc, scn, args.plan)
    origin = mx.export_origin(args.plan, doc, scn, args.scenario)
    mission_fmt = args.format in ("wpl", "plan")
    camera: dict = {}
    if mission_fmt:
        camera, warning = mx.export_camera(args.plan, doc, scn, args.trigger_distance_m)
        if warning:
            print(f"skysweep: warning: {warning}", file=sys.stderr)
    fence, notes = None, []
    if args.format == "plan":
        fence, notes = mx.export_fence(scn, args.fence_margin_m)
    params, comments = None, []
    alt_mode = mx.export_alt_mode(args.alt, scn, args.scenario)
    if mission_fmt:
        params, comments = mx.export_params(doc, scn, args.plan, args.scenario, args.output)
        params = mx.with_terrain_spacing(params, args.terrain_spacing_m)
    try:
        mission = export_plan(
            doc,
            args.format,
            args.output,
            origin,
            max_deviation_m=args.max_deviation_m,
            cruise_speed_mps=17.0 if scn is None else scn.mission.airframe.cruise_airspeed_mps,
            terrain=None if scn is None else scn.mission.terrain,
            fence=fence,
            nav_params=params,
            param_comment_lines=comments,
            gis=mx.export_gis(scn, args.format),
            alt_mode=alt_mode,
            coverage_band_m=None if scn is None else scn.mission.options.coverage_band_m,
            **camera,
        )
    except ValueError as e:
        raise UserError(f"{args.plan}: {e}") from None
    for note in (*notes, *mission.notes):
        print(f"note: {note}")
    extra = f" and {param_path(args.output)}" if mission_fmt else ""
    print(f"wrote {args.output} ({args.format}, {len(mission.items)} mission items){extra}")
    return 0


def add_evaluate_and_export(sub) -> None:
    """evaluate and export."""
    p = sub.add_parser(
        "evaluate",
        help="coverage of a recorded flight",
        description="Compute the flown coverage of a recorded flight log against a scenario: "
        "--scenario, else the scenario (and plan) attached to an MCAP of skysweep fly/run.",
    )
    p.add_argument(
        "log", help="flight log: .mcap (skysweep fly/run), .npz, MAVLink .tlog, ArduPilot .bin"
    )
    p.add_argument(
        "--scenario",
        help="the scenario the flight belongs to (default: the one attached to an MCAP of "
        "skysweep fly/run); refused when its sha256 is not the one the MCAP records",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="evaluate with --scenario even when the MCAP records another scenario's sha256",
    )
    p.add_argument(
        "--allow-truncated",
        action="store_true",
        help="evaluate the complete part of a log cut short (a killed run's .mcap, a tlog or "
        ".bin whose last record is cut); needs --scenario",
    )
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser(
        "export",
        help="export a plan as a mission (QGC WPL, QGroundControl .plan, GeoJSON, KML)",
        description="Export plan.json for ground stations and GIS tools; see docs/export.md. "
        "Coordinates go through the plan's geodetic origin (or the scenario's, for a plan "
        "that has none). A wpl or plan mission gets a .param file beside it (same stem), the "
        "ArduPlane parameters it is to be flown with; a .plan gets a geofence and a rally "
        "point at home.",
    )
    p.add_argument("plan", help="plan.json written by skysweep plan/run")
    p.add_argument("--format", required=True, choices=["wpl", "plan", "geojson", "kml"])
    p.add_argument("-o", "--output", required=True, help="file to write")
    p.add_argument(
        "--scenario",
        help="the scenario (for the geodetic origin and camera); the plan must have been "
        "planned from it as it is now (its text and every file it reads), and pass the "
        "independent check against its limits and obstacles",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="export a plan that was not planned from --scenario as it is now",
    )
    p.add_argument(
        "--max-deviation-m",
        type=float,
        default=2.0,
        help="largest distance between a Dubins arc and its waypoint chords (default 2 m)",
    )
    p.add_argument(
        "--trigger-distance-m",
        type=float,
        default=None,
        help="camera trigger distance on the covering segments (default: the plan's camera, "
        "else the scenario's; a scenario with camera.trigger_mode passes exports its stations "
        "on the passes)",
    )
    p.add_argument(
        "--fence-margin-m",
        type=float,
        default=20.0,  # sim.mission_export.FENCE_MARGIN_M (not imported: the CLI imports lazily)
        help=".plan geofence: the margin around the field and the planned track (default 20 m)",
    )
    p.add_argument(
        "--alt",
        choices=["terrain", "amsl", "home"],
        default=None,
        help="the waypoints' altitudes (wpl, plan): terrain = the planned height above the "
        "ground in MAV_FRAME_GLOBAL_TERRAIN_ALT (frame 10), with TERRAIN_ENABLE, "
        "TERRAIN_SPACING, TERRAIN_LOOKAHD and TERRAIN_FOLLOW in the .param (the vehicle needs "
        "terrain data at that spacing, on its SD card or from the ground station); amsl = "
        "above mean sea level (frame 0), waypoints dense enough that ArduPlane's straight "
        "altitude legs keep the camera's band; home = relative to home (frame 3). Default: "
        "terrain when --scenario has a terrain, else home",
    )
    p.add_argument(
        "--terrain-spacing-m",
        type=float,
        default=30.0,  # sim.flight.mission.params.EXPORT_TERRAIN_SPACING_M (lazy imports)
        help="with --alt terrain: TERRAIN_SPACING, the grid of terrain data the vehicle holds "
        "(default 30 m, SRTM1; ArduPilot's own default is 100 m)",
    )
    p.set_defaults(func=cmd_export)
