"""`skysweep figures RUN_DIR`: a run's figures and map files drawn afterwards, from its folder.

`skysweep run` draws no figures unless asked (`--figures`): matplotlib's import and the four
PNGs cost about a second a run, a third of the whole run (issue 22), and a sweep's thousands of
runs want none. This command draws them later from what the folder holds, the same files
`run --figures` would have written:

- the flight: `flight.mcap`, read back exactly (`sim.log.mcap.reading`), and the scenario it
  carries (`sim.attached_scenario`, as `skysweep evaluate` finds it; `--scenario` to give it);
- the plan: `plan.json`, read strictly (`sim.log.plan_io.read_plan_json`). The figures need
  the whole `CoveragePlan` (its mission, segments, solver), which plan.json does not hold, so
  the scenario is planned again (the same inputs give the same plan) and that plan is used only
  if its trajectory is plan.json's and plan.json is the plan the flight carries; else the
  folder is refused in one line (run again with --figures);
- the coverage, planned and flown, evaluated again (`sim.pipeline.evaluate_run`).

It writes plan.png, top_view.png, altitude.png, errors.png, flight.geojson and flight.kml,
and rewrites report.md with the figures linked (the metrics from the folder's metrics.json,
as `run` wrote them). A `run --mode mission` folder draws its own figures and is refused.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sim.errors import UserError


def _metrics(folder: Path) -> dict:
    path = folder / "metrics.json"
    if not path.is_file():
        return {}
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise UserError(f"{path}: not a readable metrics.json ({e})") from None
    if not isinstance(doc, dict):
        raise UserError(f"{path}: not a readable metrics.json (not a JSON object)")
    for key in ("planned", "flown"):  # the report's table; `flown.status` its flight status
        if key in doc and not isinstance(doc[key], dict):
            raise UserError(f"{path}: not a readable metrics.json ({key} is not an object)")
    doc.pop("timings_s", None)  # as run's report.md: written before its timings are known
    return doc


def _same_plan(folder: Path, scn, doc: dict, attached: dict | None):
    """The scenario's plan, planned again, when it is the plan of plan.json `doc` and of the
    flight (`attached`); else UserError."""
    from sim.log.plan_io import plan_to_dict
    from sim.pipeline import make_plan, plan_json_extras, scenario_digest

    if doc.get("mode") == "mission":
        raise UserError(f"{folder}: a run --mode mission folder: its report draws its figures")
    if attached is not None and attached != doc:
        raise UserError(f"{folder / 'plan.json'}: not the plan flight.mcap was flown with")
    p = make_plan(scn)
    again = plan_to_dict(p, scenario_sha256=scenario_digest(scn), **plan_json_extras(scn))
    if again["trajectory"] != doc.get("trajectory"):
        raise UserError(
            f"{folder / 'plan.json'}: not the plan of the flight's scenario (planned again, it "
            "differs); run the scenario again with --figures"
        )
    return p


def cmd_figures(args: argparse.Namespace) -> int:
    from sim.attached_scenario import evaluation_scenario
    from sim.gis_export import (
        flight_map_geojson,
        gap_features,
        map_plan_doc,
        scenario_gis_scene,
        write_map_files,
    )
    from sim.log.load import load_flight_log
    from sim.log.plan_io import read_plan_json
    from sim.pipeline import Flight, clean_metrics, evaluate_run
    from sim.report.figures import load_pyplot, plot_plan
    from sim.report.run_report import write_report

    folder = Path(args.folder)
    log_path, plan_path = folder / "flight.mcap", folder / "plan.json"
    for need in (log_path, plan_path):
        if not need.is_file():
            raise UserError(f"{folder}: no {need.name} here (a folder of skysweep run or fly)")
    load_pyplot()  # no import left to the interruptible part (sim.interrupts)
    scn, att = evaluation_scenario(log_path, args.scenario, args.force)
    doc = read_plan_json(plan_path)
    try:
        log = load_flight_log(log_path)
    except ValueError as e:
        raise UserError(str(e)) from None  # its message names the file
    metrics = _metrics(folder)
    args.output_folder.take(folder, fresh=False, inputs=scn.files_read())
    p = _same_plan(folder, scn, doc, att.plan_doc)
    status = str(metrics.get("flown", {}).get("status") or log.meta.get("status") or "unknown")
    run = evaluate_run(scn, p, Flight(log, status, "", 0.0))
    plot_plan(p, folder / "plan.png")
    write_report(
        folder,
        title=scn.name,
        plan=p,
        log=log,
        planned_cov=run.planned,
        flown_cov=run.flown,
        metrics=clean_metrics(metrics or run.metrics()),
        flight_status=status,
    )
    origin = scn.origin_lat_lon_alt
    gaps = [] if run.flown is None else gap_features(run.flown.gaps, origin)
    feats = flight_map_geojson(scenario_gis_scene(scn), map_plan_doc(doc), origin)  # as the log
    write_map_files(log_path, f"{scn.name}: {log_path.stem}", log, feats, gaps, origin)
    print(
        f"wrote {folder}/plan.png, top_view.png, altitude.png, errors.png, report.md, "
        "flight.geojson, flight.kml"
    )
    return 0


def add_figures_command(sub) -> None:
    p = sub.add_parser(
        "figures",
        help="draw a run's figures and map files from its folder",
        description="Draw the figures of a run folder (plan.png, top_view.png, altitude.png, "
        "errors.png, linked from a rewritten report.md) and its map files (flight.geojson, "
        "flight.kml) from its plan.json and flight.mcap, as `run --figures` would have: the "
        "scenario the flight carries is planned and evaluated again.",
    )
    p.add_argument("folder", help="the output folder of skysweep run (or fly)")
    p.add_argument(
        "--scenario",
        help="the scenario the flight was flown with (default: the one flight.mcap carries)",
    )
    p.add_argument(
        "--force", action="store_true", help="use --scenario even if the flight records another"
    )
    p.set_defaults(func=cmd_figures)
