"""The `skysweep` command: thin `main(argv)` wrappers over the library functions.

Exit codes: 0 success; 1 a regression check failed; 2 bad input (a one-line message, no
traceback), including a plan that fails the independent check (`sim.evaluate.plan_check`) and
any OSError on input or output (`sim.errors.describe_oserror`: the path and the cause) or an
output folder another run holds (`sim.outdir`); 3 the flight did not complete (crashed,
stalled, timed out); 4 internal error (a bug: one line on stderr, the traceback in a log file,
`sim.errors.write_crash_log`); 130 interrupted (SIGINT, or SIGTERM, which the CLI turns into
the same KeyboardInterrupt so that every output is left whole or absent).
"""

from __future__ import annotations

import signal

if __name__ == "__main__":
    # `python -m sim.cli`: a Ctrl-C before main() has its handling in place (during the
    # imports) stops the start-up quietly, with the default action (nothing is written yet),
    # rather than with a traceback; main() puts the KeyboardInterrupt back
    signal.signal(signal.SIGINT, signal.SIG_DFL)

import argparse
import contextlib
import math
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from sim.errors import UserError, describe_oserror, write_crash_log
from sim.outdir import OutputFolder

DESCRIPTION = """\
skysweep: coverage planning for fixed-wing UAVs, and a flight-simulation harness that proves
the plans are flyable.

  skysweep plan SCENARIO.yaml -o OUTDIR    plan the tour: OUTDIR/plan.json, plan.png
  skysweep fly SCENARIO.yaml -o OUTDIR     plan (or reuse OUTDIR/plan.json) and fly it in JSBSim
  skysweep run SCENARIO.yaml -o OUTDIR     plan, fly, evaluate coverage, write report.md
  skysweep check scenarios/regression      fly the regression scenarios against the baseline
  skysweep sweep SWEEP.yaml                run a parameter sweep (docs/sweeps.md)
  skysweep evaluate FLIGHT.mcap --scenario SCENARIO.yaml  coverage of a recorded flight
  skysweep export plan.json --format wpl|plan|geojson|kml -o FILE   mission for a GCS / GIS

Scenario format: scenarios/README.md. Exit codes: 0 ok, 1 regression, 2 bad input (or a
file system error, or the output folder in use by another run), 3 flight did not complete,
4 internal error (traceback in a log file), 130 interrupted.
"""

EXIT_REGRESSION = 1
EXIT_BAD_INPUT = 2
EXIT_FLIGHT = 3
EXIT_INTERNAL = 4


def _progress_wanted(args: argparse.Namespace) -> bool:
    return not getattr(args, "quiet", False)


def _cmd_plan(args: argparse.Namespace) -> int:
    from sim.log.plan_io import write_plan_json
    from sim.pipeline import make_plan, plan_json_extras, scenario_digest
    from sim.report.figures import plot_plan
    from sim.scenario import load_scenario

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    args.output_folder.take(out)
    t0 = time.perf_counter()
    p = make_plan(scn)
    dt = time.perf_counter() - t0
    write_plan_json(
        p, out / "plan.json", scenario_sha256=scenario_digest(scn), **plan_json_extras(scn)
    )
    plot_plan(p, out / "plan.png")
    print(
        f"planned {len(p.segments)} segments at {math.degrees(p.yaw_rad):.1f} deg: "
        f"length {p.length_m:.1f} m, {100 * p.covered_fraction:.2f} % of the segments at "
        f"coverage altitude ({p.solver.name}, kept {p.solver.chosen}) in {dt:.2f} s"
    )
    print(f"wrote {out / 'plan.json'} and {out / 'plan.png'}")
    return 0


def _cmd_fly_mission(args: argparse.Namespace) -> int:
    """fly --mission: the mission file flown as ArduPlane flies it (sim.mission_mode)."""
    from sim.mission_mode import fly_mission, read_mission_items, warn
    from sim.pipeline import flight_metrics, obstacle_field, write_flight_log, write_metrics
    from sim.scenario import load_scenario

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    mission = Path(args.mission)
    params = Path(args.params) if args.params else None
    items, nav, warnings = read_mission_items(mission, scn, params)
    warn(warnings)
    args.output_folder.take(out)
    flight, ap = fly_mission(scn, items, nav, progress=_progress_wanted(args))
    out.mkdir(parents=True, exist_ok=True)
    write_flight_log(out / "flight.mcap", scn, flight.log, None)
    _write_tlog(args, scn, flight.log, out)
    if flight.status == "interrupted":
        print(f"interrupted: wrote what was flown to {out / 'flight.mcap'}", file=sys.stderr)
        raise KeyboardInterrupt
    from sim.flight.mission.items import mission_path
    from sim.mission_mode import mission_summary

    fm = flight_metrics(mission_path(items), flight, obstacle_field(scn))
    write_metrics(
        out / "metrics.json",
        {
            "scenario": scn.name,
            "mode": "mission",
            "flown": fm,
            "mission": mission_summary(ap, items, nav),
        },
    )
    print(
        f"{flight.status}: {flight.reason}; {fm['duration_s']:.1f} s flown in "
        f"{flight.wall_s:.1f} s; {len(ap.photos)} photos; distance from the mission's legs RMS "
        f"{fm['xtrack_rms_m']:.2f} m, max {fm['xtrack_max_m']:.2f} m"
    )
    print(f"wrote {out / 'flight.mcap'} and {out / 'metrics.json'}")
    return 0 if flight.status == "completed" else EXIT_FLIGHT


def _cmd_fly(args: argparse.Namespace) -> int:
    if getattr(args, "mission", None):
        return _cmd_fly_mission(args)
    if getattr(args, "params", None):
        raise UserError("--params goes with --mission (the parameters the mission is flown with)")
    from sim.log.plan_io import plan_to_dict, read_plan_json, trajectory_from_dict, write_plan_json
    from sim.pipeline import (
        flight_metrics,
        fly_trajectory,
        make_plan,
        obstacle_field,
        plan_json_extras,
        scenario_digest,
        write_flight_log,
        write_metrics,
    )
    from sim.scenario import load_scenario

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    args.output_folder.take(out)
    plan_path = out / "plan.json"
    traj = None
    doc = None
    if plan_path.exists():
        doc = read_plan_json(plan_path)
        if doc.get("scenario_sha256") == scenario_digest(scn) and doc.get("mode") != "mission":
            traj = trajectory_from_dict(doc)
            print(f"flying {plan_path} (planned from this scenario)")
    if traj is None:
        p = make_plan(scn)
        write_plan_json(p, plan_path, scenario_sha256=scenario_digest(scn), **plan_json_extras(scn))
        doc = plan_to_dict(p, scenario_sha256=scenario_digest(scn), **plan_json_extras(scn))
        traj = p.trajectory
    flight = fly_trajectory(scn, traj, progress=_progress_wanted(args))
    write_flight_log(out / "flight.mcap", scn, flight.log, doc)
    _write_tlog(args, scn, flight.log, out)
    if flight.status == "interrupted":
        print(f"interrupted: wrote what was flown to {out / 'flight.mcap'}", file=sys.stderr)
        raise KeyboardInterrupt
    fm = flight_metrics(traj, flight, obstacle_field(scn))
    write_metrics(out / "metrics.json", {"scenario": scn.name, "flown": fm})
    print(
        f"{flight.status}: {flight.reason}; {fm['duration_s']:.1f} s flown in "
        f"{flight.wall_s:.1f} s; cross-track RMS {fm['xtrack_rms_m']:.2f} m "
        f"(segments {fm['segments']['xtrack_rms_m']:.2f} m), max {fm['xtrack_max_m']:.2f} m"
    )
    print(f"wrote {out / 'flight.mcap'} and {out / 'metrics.json'}")
    return 0 if flight.status == "completed" else EXIT_FLIGHT


def _write_tlog(args: argparse.Namespace, scn, log, out: Path) -> None:
    if not getattr(args, "tlog", False):
        return
    from sim.log.mavlink_io import write_tlog

    start_s = scn.start_time_ns / 1e9  # the scenario's start_time, as in the MCAP
    write_tlog(out / "flight.tlog", log, scn.origin_lat_lon_alt, start_unix_s=start_s)
    print(f"wrote {out / 'flight.tlog'}")


def _print_run(metrics: dict, out: Path) -> None:
    pl, fl = metrics["planned"], metrics["flown"]
    cov = fl.get("coverage")
    print(
        f"{metrics['scenario']}: {fl['status']}; planned coverage {100 * pl['coverage']:.2f} %, "
        f"flown {'-' if cov is None else f'{100 * cov:.2f} %'}; planned length "
        f"{pl['length_m']:.0f} m, flown {fl['length_m']:.0f} m; cross-track RMS "
        f"{fl['xtrack_rms_m']:.2f} m"
    )
    print(f"wrote {out}/report.md, metrics.json, plan.json, flight.mcap")


def _print_mission_run(metrics: dict, out: Path) -> None:
    pl, fl, hs = metrics["planned"], metrics["flown"], metrics["harness"]

    def pct(v) -> str:
        return "-" if v is None else f"{100 * v:.2f} %"

    print(
        f"{metrics['scenario']} (mission mode): {fl['status']}; planned coverage "
        f"{pct(pl['coverage'])}; flown as the mission {pct(fl.get('coverage'))} "
        f"({metrics['mission']['photos']} photos), by the harness {pct(hs.get('coverage'))}; "
        f"largest distance from the plan {fl['xtrack_max_m']:.1f} m (harness "
        f"{hs['xtrack_max_m']:.1f} m)"
    )
    print(
        f"wrote {out}/report.md, metrics.json, plan.json, mission.plan, mission.param, "
        "flight.mcap (the mission), harness.mcap"
    )


def _cmd_run(args: argparse.Namespace) -> int:
    from sim.pipeline import run_scenario
    from sim.scenario import load_scenario

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    args.output_folder.take(out)
    if getattr(args, "mode", "harness") == "mission":
        from sim.mission_mode import run_mission_mode

        metrics = run_mission_mode(scn, out, progress=_progress_wanted(args))
        _print_mission_run(metrics, out)
        return 0 if metrics["flown"]["status"] == "completed" else EXIT_FLIGHT
    metrics = run_scenario(scn, out, progress=_progress_wanted(args))
    _print_run(metrics, out)
    if getattr(args, "tlog", False):
        from sim.log.load import load_flight_log

        _write_tlog(args, scn, load_flight_log(out / "flight.mcap"), out)
    return 0 if metrics["flown"]["status"] == "completed" else EXIT_FLIGHT


def _cmd_check(args: argparse.Namespace) -> int:
    from sim.regression import check

    ok = check(
        Path(args.folder),
        baseline_path=Path(args.baseline),
        outdir=Path(args.output),
        update_baseline=args.update_baseline,
        progress=_progress_wanted(args),
    )
    return 0 if ok else EXIT_REGRESSION


def _cmd_sweep(args: argparse.Namespace) -> int:
    from sim.studies.catalog import sweep_handlers
    from sim.studies.sweep import main_sweep

    return int(main_sweep(args.rest, sweep_handlers()))


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from sim.attached_scenario import evaluation_scenario
    from sim.log.load import load_flight_log
    from sim.pipeline import evaluate_flown

    path = Path(args.log)
    scn, _ = evaluation_scenario(path, args.scenario, args.force)
    o = scn.origin
    try:
        log = load_flight_log(path, origin=(o.lat_deg, o.lon_deg, o.alt_m))
    except ValueError as e:
        raise UserError(f"{path}: {e}") from None
    trigger = _stations_trigger(scn, path) if scn.trigger_mode == "passes" else None
    cov = evaluate_flown(scn, log, trigger)
    print(
        f"{path}: coverage {100 * cov.coverage:.2f} % of {cov.field_area_m2:.0f} m2, gaps "
        f"{cov.gap_area_m2:.0f} m2; {cov.n_usable_frames} of {cov.n_frames} frames usable"
    )
    return 0


def _stations_trigger(scn, log_path: Path):
    """The trigger of a camera fired on the passes: the stations of the plan the flight flew,
    from its MCAP's plan.json attachment, else of the scenario planned again (deterministic)."""
    import json

    from sim.log.plan_io import trajectory_and_wind
    from sim.pipeline import make_plan, trigger_of

    doc = None
    if log_path.suffix == ".mcap":
        from sim.log.mcap.reading import read_flight_mcap_info

        with contextlib.suppress(ValueError):
            raw = read_flight_mcap_info(log_path).attachments.get("plan.json")
            doc = json.loads(raw) if raw else None
    try:
        if doc is not None:
            return trigger_of(scn, *trajectory_and_wind(doc))
        p = make_plan(scn)
        return trigger_of(scn, p.trajectory, p.wind_enu_mps)
    except ValueError as e:
        raise UserError(f"{log_path}: the camera's stations: {e}") from None


def _cmd_export(args: argparse.Namespace) -> int:
    from sim import mission_export as mx
    from sim.export import export_plan, param_path
    from sim.log.plan_io import read_plan_json
    from sim.scenario import load_scenario

    mx.check_export_paths(args.plan, args.output, args.format)
    doc = read_plan_json(args.plan)
    scn = load_scenario(args.scenario) if args.scenario else None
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
    if mission_fmt:
        params, comments = mx.export_params(doc, scn, args.plan, args.scenario, args.output)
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
            **camera,
        )
    except ValueError as e:
        raise UserError(f"{args.plan}: {e}") from None
    for note in (*notes, *mission.notes):
        print(f"note: {note}")
    extra = f" and {param_path(args.output)}" if mission_fmt else ""
    print(f"wrote {args.output} ({args.format}, {len(mission.items)} mission items){extra}")
    return 0


def _scenario_cmd(sub, name: str, help_: str, desc: str, func) -> argparse.ArgumentParser:
    """Add a command that takes a scenario and an output folder."""
    p = sub.add_parser(name, help=help_, description=desc)
    p.add_argument("scenario", help="scenario YAML file (see scenarios/README.md)")
    p.add_argument("-o", "--output", required=True, help="output folder (created if missing)")
    p.set_defaults(func=func)
    return p


def _add_scenario_commands(sub) -> None:
    """plan, fly and run."""
    _scenario_cmd(
        sub,
        "plan",
        "plan the coverage tour of a scenario",
        "Plan the coverage tour: segments in the dominant (or given) direction, Dubins "
        "maneuvers lifted over obstacles, order by GTSP. Writes OUTDIR/plan.json and plan.png.",
        _cmd_plan,
    )
    for name, help_, desc, func in (
        (
            "fly",
            "fly the plan in JSBSim",
            "Plan (or reuse OUTDIR/plan.json when it was planned from this scenario) and fly "
            "it in JSBSim under the L1/TECS autopilot, in the scenario's wind and turbulence. "
            "Writes OUTDIR/flight.mcap (Foxglove) and metrics.json; exits 3 if the flight did "
            "not complete.",
            _cmd_fly,
        ),
        (
            "run",
            "plan, fly, evaluate and report",
            "Plan, fly and evaluate the coverage really achieved by the camera; writes "
            "plan.json, flight.mcap, metrics.json and report.md with figures.",
            _cmd_run,
        ),
    ):
        p = _scenario_cmd(sub, name, help_, desc, func)
        if name == "fly":
            p.add_argument(
                "--mission",
                help="fly this mission file (QGC WPL 110 .waypoints or QGroundControl .plan) as "
                "ArduPlane's AUTO mode flies it, instead of the plan with the harness's path "
                "follower (the scenario gives the aircraft, wind, origin and camera)",
            )
            p.add_argument(
                "--params",
                help="ArduPilot .param file to fly the mission with (default: the .param beside "
                "the mission, else ArduPlane's defaults)",
            )
        else:
            p.add_argument(
                "--mode",
                choices=["harness", "mission"],
                default="harness",
                help="harness (default): fly the plan with the harness's path follower; "
                "mission: plan for ArduPlane, export mission.plan and mission.param, fly the "
                "export as ArduPlane's AUTO mode and the plan with the harness, and report both",
            )
        p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
        p.add_argument(
            "--tlog",
            action="store_true",
            help="also write OUTDIR/flight.tlog, a MAVLink telemetry log for QGroundControl / "
            "MAVExplorer",
        )


def _add_check_and_sweep(sub) -> None:
    """check and sweep (the sweep command parses its own arguments)."""
    p = sub.add_parser(
        "check",
        help="fly the regression scenarios and compare with the baseline",
        description="Run every scenario in FOLDER and compare flown coverage and cross-track "
        "RMS with the baseline: fails (exit 1) when coverage falls by more than 0.5 "
        "percentage points, cross-track RMS grows by more than 20 %, a flight does not "
        "complete, or a scenario's expect: threshold is missed.",
    )
    p.add_argument("folder", help="folder of scenario YAML files")
    p.add_argument("--baseline", default="reports/baseline.json", help="baseline JSON file")
    p.add_argument("-o", "--output", default="runs/check", help="where the runs go")
    p.add_argument(
        "--update-baseline", action="store_true", help="rewrite the baseline from this run"
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser(
        "sweep",
        help="run a parameter sweep (plan, or plan-fly-evaluate) on a process pool or Dask",
        description="Expand a sweep file into runs and execute them; see docs/sweeps.md. "
        "Arguments after SWEEP.yaml: [--workers N | --scheduler ADDRESS] [-o OUTDIR] "
        "[--retry-failed] [-q].",
        add_help=False,
    )
    p.add_argument("rest", nargs=argparse.REMAINDER, help="SWEEP.yaml and its options")
    p.set_defaults(func=_cmd_sweep)


def _add_evaluate_and_export(sub) -> None:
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
    p.set_defaults(func=_cmd_evaluate)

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
    p.add_argument("--scenario", help="the scenario (for the geodetic origin and camera)")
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
    p.set_defaults(func=_cmd_export)


def build_parser() -> argparse.ArgumentParser:
    """The `skysweep` argument parser: the commands in the order of `DESCRIPTION`."""
    ap = argparse.ArgumentParser(
        prog="skysweep",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_scenario_commands(sub)
    _add_check_and_sweep(sub)
    _add_evaluate_and_export(sub)
    return ap


def raise_interrupt(signum: int, frame: object) -> None:
    """The SIGTERM handler while a command runs: raises KeyboardInterrupt, as SIGINT does, so
    that a terminated command leaves every output whole or absent (exit 130)."""
    raise KeyboardInterrupt(f"signal {signum}")


@contextlib.contextmanager
def _sigterm_interrupts():
    """SIGTERM raises KeyboardInterrupt (as SIGINT does) while the command runs."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.getsignal(signal.SIGTERM)
    try:
        signal.signal(signal.SIGTERM, raise_interrupt)
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def main(argv: Sequence[str] | None = None) -> int:
    # the interrupt is caught outside the SIGTERM handler's set-up and restore too: a signal
    # that lands there (as `signal.signal` returns) must not escape as a traceback
    try:
        if threading.current_thread() is threading.main_thread() and (
            signal.getsignal(signal.SIGINT) is signal.SIG_DFL
        ):
            signal.signal(signal.SIGINT, signal.default_int_handler)
        with _sigterm_interrupts():
            return _main(argv)
    except KeyboardInterrupt:
        print("skysweep: interrupted", file=sys.stderr)
        return 130


def _main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = None
    try:
        if argv[:1] == ["sweep"]:
            # the sweep command parses its own arguments (and its own --help)
            from sim.studies.catalog import sweep_handlers
            from sim.studies.sweep import main_sweep

            return int(main_sweep(argv[1:], sweep_handlers()))
        args = build_parser().parse_args(argv)
        with OutputFolder() as args.output_folder:
            try:
                return int(args.func(args))
            except (UserError, OSError):
                raise
            except Exception as e:  # the log goes into the folder before it is released
                return internal_error(e, getattr(args, "output", None))
    except UserError as e:
        print(f"skysweep: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:
        print(f"skysweep: error: {describe_oserror(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as e:
        return internal_error(e, getattr(args, "output", None))


def internal_error(exc: Exception, output: str | None) -> int:
    """A bug: one line on stderr, the traceback in a log file (in the output folder when there
    is one and it is writable, else a temporary file); exit `EXIT_INTERNAL`."""
    folder = Path(output) if output else None
    log = write_crash_log(exc, folder)
    where = "not written" if log is None else f"in {log}"
    msg = " ".join(f"{type(exc).__name__}: {exc}".split())
    print(f"skysweep: internal error: {msg} (traceback {where})", file=sys.stderr)
    return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
