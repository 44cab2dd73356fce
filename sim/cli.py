"""The `skysweep` command: thin `main(argv)` wrappers over the library functions.

Exit codes: 0 success; 1 a regression check failed; 2 bad input (a one-line message, no
traceback), including a plan that fails the independent check (`sim.evaluate.plan_check`) and
any OSError on input or output (`sim.errors.describe_oserror`: the path and the cause) or an
output folder another run holds (`sim.outdir`); 3 the flight did not complete (crashed,
stalled, timed out); 4 internal error (a bug: one line on stderr, the traceback in a log file,
`sim.errors.write_crash_log`); 130 interrupted (SIGINT or SIGTERM, at any moment: `sim.interrupts`
turns the first into a KeyboardInterrupt at a safe point, so that every output is left whole or
absent, and ignores the rest).
"""

from __future__ import annotations

import os
import sys

from sim import interrupts

if __name__ == "__main__" or os.path.basename(sys.argv[0]) == "skysweep":
    # the program (`skysweep`, `python -m sim.cli`): SIGINT and SIGTERM are handled from here,
    # before any other import, to the process's end (sim.interrupts); a library import of
    # sim.cli leaves them alone, and main() installs them for the command only
    interrupts.install()

import argparse
import math
import time
from collections.abc import Sequence
from pathlib import Path

from sim.cli_figures import add_figures_command
from sim.cli_plans import add_evaluate_and_export
from sim.errors import UserError, describe_oserror, write_crash_log
from sim.outdir import OutputFolder

DESCRIPTION = """\
skysweep: coverage planning for fixed-wing UAVs, and a flight-simulation harness that proves
the plans are flyable.

  skysweep plan SCENARIO.yaml -o OUTDIR    plan the tour: OUTDIR/plan.json, plan.png
  skysweep fly SCENARIO.yaml -o OUTDIR     plan (or reuse OUTDIR/plan.json) and fly it in JSBSim
  skysweep run SCENARIO.yaml -o OUTDIR     plan, fly, evaluate coverage, write report.md
                                           (--figures: with its figures and map files)
  skysweep figures OUTDIR                  draw a run's figures and map files afterwards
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
    from sim.report.figures import load_pyplot, plot_plan
    from sim.report.markdown import above_band_summary
    from sim.scenario import load_scenario

    load_pyplot()  # no import left to the interruptible part (sim.interrupts)

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    args.output_folder.take(out, inputs=scn.files_read())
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
        f"coverage altitude, {p.mission.options.turns} turns ({p.solver.name}, kept "
        f"{p.solver.chosen}) in {dt:.2f} s"
    )
    band = above_band_summary(p)
    if band is not None:
        print(band)
    print(f"wrote {out / 'plan.json'} and {out / 'plan.png'}")
    return 0


def _cmd_fly_mission(args: argparse.Namespace) -> int:
    """fly --mission: the mission file flown as ArduPlane flies it (sim.mission_mode)."""
    from sim.mission_mode import fly_mission, read_mission_items, warn
    from sim.pipeline import flight_metrics, obstacle_field, write_metrics
    from sim.scenario import load_scenario

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    mission = Path(args.mission)
    params = Path(args.params) if args.params else None
    items, nav, warnings = read_mission_items(mission, scn, params)
    warn(warnings)
    args.output_folder.take(out, inputs=scn.files_read())
    flight, ap = fly_mission(scn, items, nav, progress=_progress_wanted(args))
    out.mkdir(parents=True, exist_ok=True)
    _write_flight_logs(args, scn, flight, out, None)
    from sim.flight.mission.items import mission_path
    from sim.mission_mode import mission_summary

    fm = flight_metrics(mission_path(items, nav), flight, obstacle_field(scn))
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
    from sim.log.plan_io import plan_to_dict, write_plan_doc
    from sim.pipeline import (
        flight_metrics,
        fly_trajectory,
        make_plan,
        obstacle_field,
        plan_json_extras,
        scenario_digest,
        write_metrics,
    )
    from sim.plan_trust import reusable_plan
    from sim.scenario import load_scenario

    scn = load_scenario(args.scenario)
    out = Path(args.output)
    args.output_folder.take(out, inputs=scn.files_read())
    plan_path = out / "plan.json"
    traj = None
    reused = reusable_plan(plan_path, scn)
    if reused is not None:
        doc, traj = reused
        print(f"flying {plan_path} (planned from this scenario and the files it reads)")
    else:
        p = make_plan(scn)
        doc = plan_to_dict(p, scenario_sha256=scenario_digest(scn), **plan_json_extras(scn))
        write_plan_doc(doc, plan_path)
        traj = p.trajectory
    flight = fly_trajectory(scn, traj, progress=_progress_wanted(args))
    _write_flight_logs(args, scn, flight, out, doc)
    fm = flight_metrics(traj, flight, obstacle_field(scn))
    write_metrics(out / "metrics.json", {"scenario": scn.name, "flown": fm})
    print(
        f"{flight.status}: {flight.reason}; {fm['duration_s']:.1f} s flown in "
        f"{flight.wall_s:.1f} s; cross-track RMS {fm['xtrack_rms_m']:.2f} m "
        f"(segments {fm['segments']['xtrack_rms_m']:.2f} m), max {fm['xtrack_max_m']:.2f} m"
    )
    print(f"wrote {out / 'flight.mcap'} and {out / 'metrics.json'}")
    return 0 if flight.status == "completed" else EXIT_FLIGHT


def _learn_flights(text: str) -> int:
    """--learn-flights: a whole number of flights from 0 to 10 (argparse type)."""
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n <= 10:
        raise argparse.ArgumentTypeError(f"a whole number of flights from 0 to 10, got {text!r}")
    return n


def _write_flight_logs(args: argparse.Namespace, scn, flight, out: Path, doc) -> None:
    """flight.mcap (and the tlog if asked) of a flight; an interrupted one is written when it
    logged enough to be read back, said in one line, then the interrupt goes on."""
    from sim.pipeline import write_flight_log, write_interrupted_log

    maps = bool(getattr(args, "figures", False))
    if flight.status != "interrupted":
        write_flight_log(out / "flight.mcap", scn, flight.log, doc, map_files=maps)
        _write_tlog(args, scn, flight.log, out)
        return
    if write_interrupted_log(out / "flight.mcap", scn, flight.log, doc, map_files=maps):
        _write_tlog(args, scn, flight.log, out)
        print(f"interrupted: wrote what was flown to {out / 'flight.mcap'}", file=sys.stderr)
    else:
        print("interrupted before the flight logged two rows: no flight.mcap", file=sys.stderr)
    raise KeyboardInterrupt


def _write_tlog(args: argparse.Namespace, scn, log, out: Path) -> None:
    if not getattr(args, "tlog", False):
        return
    from sim.log.mavlink_io import write_tlog

    start_s = scn.start_time_ns / 1e9  # the scenario's start_time, as in the MCAP
    write_tlog(
        out / "flight.tlog",
        log,
        scn.origin_lat_lon_alt,
        start_unix_s=start_s,
        photo_times_s=_photo_times_s(scn, log),
    )
    print(f"wrote {out / 'flight.tlog'}")


def _photo_times_s(scn, log) -> tuple[float, ...]:
    """When the camera fired in a flight: a mission's own photos (log meta "photos"), else the
    scenario's interval or distance trigger over the whole flight (a camera fired at the
    passes' stations needs the plan: none then)."""
    photos = log.meta.get("photos") or []
    if photos:
        return tuple(float(p[0]) for p in photos)
    if scn.trigger_mode == "passes" or len(log) == 0:
        return ()
    from sim.evaluate.trigger import track_distance_m, trigger_times
    from sim.pipeline import trigger_of

    s_m = track_distance_m(log.x_m, log.y_m)
    return tuple(float(t) for t in trigger_times(log.t_s, s_m, trigger_of(scn)))


def _print_run(metrics: dict, out: Path) -> None:
    pl, fl = metrics["planned"], metrics["flown"]
    cov = fl.get("coverage")
    print(
        f"{metrics['scenario']}: {fl['status']}; planned coverage {100 * pl['coverage']:.2f} %, "
        f"flown {'-' if cov is None else f'{100 * cov:.2f} %'}; planned length "
        f"{pl['length_m']:.0f} m, flown {fl['length_m']:.0f} m; cross-track RMS "
        f"{fl['xtrack_rms_m']:.2f} m"
    )
    figs = ", the figures and map files" if metrics.get("figures") else ""
    print(f"wrote {out}/report.md, metrics.json, plan.json, flight.mcap{figs}")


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

    figures = bool(getattr(args, "figures", False)) or getattr(args, "mode", "") == "mission"
    if figures:
        from sim.report.figures import load_pyplot

        load_pyplot()  # no import left to the interruptible part (sim.interrupts)

    if getattr(args, "learn_flights", None) is not None and args.mode != "mission":
        raise UserError("--learn-flights: the learning flights are mission mode's (--mode mission)")
    scn = load_scenario(args.scenario)
    out = Path(args.output)
    args.output_folder.take(out, inputs=scn.files_read())
    if getattr(args, "mode", "harness") == "mission":
        from sim.mission_mode import run_mission_mode

        metrics = run_mission_mode(
            scn, out, progress=_progress_wanted(args), learn_flights=args.learn_flights
        )
        _print_mission_run(metrics, out)
        return 0 if metrics["flown"]["status"] == "completed" else EXIT_FLIGHT
    metrics = run_scenario(scn, out, figures=figures, progress=_progress_wanted(args))
    _print_run({**metrics, "figures": figures}, out)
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
            "Plan (or reuse OUTDIR/plan.json when it was planned from this scenario and the "
            "files it reads as they are now, and passes the checks of sim.plan_trust) and fly "
            "it in JSBSim under the L1/TECS autopilot, in the scenario's wind and turbulence. "
            "Writes OUTDIR/flight.mcap (Foxglove) and metrics.json; exits 3 if the flight did "
            "not complete.",
            _cmd_fly,
        ),
        (
            "run",
            "plan, fly, evaluate and report",
            "Plan, fly and evaluate the coverage really achieved by the camera; writes "
            "plan.json, flight.mcap, metrics.json and report.md (with --figures, its figures "
            "too; `skysweep figures OUTDIR` draws them afterwards).",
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
            p.add_argument(
                "--learn-flights",
                type=_learn_flights,
                default=None,
                metavar="N",
                help="with --mode mission: flights after the first that learn the turns' "
                "waypoint offsets (0 to 10, default 3; 0: the unlearned export, as `export` "
                "writes it)",
            )
        p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
        p.add_argument(
            "--figures",
            action="store_true",
            help=(
                "also draw plan.png and the report's figures (top_view.png, altitude.png, "
                "errors.png; --mode mission draws its own always) and write the flight's map "
                "for GIS tools (flight.geojson, flight.kml)"
                if name == "run"
                else "also write the flight's map for GIS tools (flight.geojson, flight.kml)"
            ),
        )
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


def build_parser() -> argparse.ArgumentParser:
    """The `skysweep` argument parser: the commands in the order of `DESCRIPTION`."""
    ap = argparse.ArgumentParser(
        prog="skysweep",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_scenario_commands(sub)
    add_figures_command(sub)
    _add_check_and_sweep(sub)
    add_evaluate_and_export(sub)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    # the interrupt is caught outside the handlers' set-up and restore too (sim.interrupts)
    old: dict = {}
    try:
        try:
            old = interrupts.handlers()
            interrupts.begin()
            return _main(argv)
        finally:
            interrupts.end(old)
    except KeyboardInterrupt:
        print(interrupts.MESSAGE, file=sys.stderr)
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
