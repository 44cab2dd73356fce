"""reports/mission.md: the exported mission flown as ArduPlane flies it, against the harness.

For each scenario (demo, demo-crosswind, demo-obstacles and the headland scenario) the study
flies, in JSBSim, with the scenario's wind:
- "harness": the mission-mode plan (`sim.mission_mode.mission_scenario`: the mission radius and
  run-in) under the harness's path follower, the scenario's camera;
- "mission": that plan exported as `skysweep run --mode mission` exports it (mission.plan and
  mission.param, the turns' waypoints offset as learned from its own flights,
  `sim.mission_mode.fly_learned`), read back from the file and flown by `sim.flight.mission`
  (ArduPlane's L1 waypoint navigation, AP_Mission, AP_Camera) with the exported .param;
  coverage from the photos its commands took;
- "mission, before learning": the first export, without offsets (`skysweep export`'s file);
- "mission, ArduPlane nav defaults": the learned file with NAVL1_PERIOD 20 s, NAVL1_DAMPING 0.75
  and WP_RADIUS 90 m (what a pilot who ignores the .param gets), the rest of the .param kept;
- "mission of the scenario's own plan": the plan at the aircraft's own radius and run-in,
  exported and flown with the exported .param (why mission mode plans with a larger radius).
Per flight: status, flown coverage, the largest distance from the planned path (the log walked
along the plan as the harness's path manager walks it), the RMS on the passes, the smallest
clearance to the obstacles (distance to the prisms; their clearance is part of the planning),
the largest bank, and the photos.

    .venv/bin/python -m sim.studies.mission_comparison [--out reports/mission.md]

Same inputs give the same report (no turbulence; the flights are deterministic).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

SCENARIOS = (
    "scenarios/demo.yaml",
    "scenarios/demo-crosswind.yaml",
    "scenarios/demo-obstacles.yaml",
    "scenarios/thesis/headland-enclosed.yaml",
)
KINDS = (
    "harness",
    "mission",
    "mission, before learning",
    "mission, ArduPlane nav defaults",
    "mission of the scenario's own plan",
)


def _row(run, n_photos: int | None) -> dict:
    f = run.metrics()["flown"]
    return {
        "status": f["status"],
        "coverage": f.get("coverage"),
        "planned": run.planned.coverage,
        "xtrack_max_m": f["xtrack_max_m"],
        "seg_rms_m": f["segments"]["xtrack_rms_m"],
        "min_clearance_m": f.get("min_clearance_m"),
        "bank_max_deg": f["bank_max_deg"],
        "photos": n_photos,
    }


def _mission_flight(scn, p, items, nav, settings):
    from sim.mission_mode import coverage_report, fly_mission, photo_trigger, relative_to_plan
    from sim.pipeline import Flight

    flight, ap = fly_mission(scn, items, nav, p.trajectory, progress=False)
    flight = Flight(relative_to_plan(flight.log, p.trajectory), *dataclasses.astuple(flight)[1:])
    run = coverage_report(scn, p, flight, photo_trigger(flight.log), settings)
    return _row(run, len(ap.photos))


def _row_of(scn, p, flight, ap, settings):
    from sim.mission_mode import coverage_report, photo_trigger

    run = coverage_report(scn, p, flight, photo_trigger(flight.log), settings)
    return _row(run, len(ap.photos))


def _exported(scn, p, tmp: Path, name: str):
    from sim.log.plan_io import plan_to_dict
    from sim.mission_export import nav_params_for
    from sim.mission_mode import export_mission_files, read_mission_items
    from sim.pipeline import plan_json_extras

    out = tmp / name
    out.mkdir()
    doc = plan_to_dict(p, **plan_json_extras(scn))
    path = export_mission_files(scn, p, doc, out, nav_params_for(scn))
    items, nav, _ = read_mission_items(path, scn)
    from sim.log.mission_files import param_file_text

    text = param_file_text(nav.as_mapping(), ["mission.param as skysweep export writes it"])
    return items, nav, text


def study_scenario(path: str) -> tuple[dict, str]:
    """The four flights of one scenario (module docstring) and the .param text."""
    from sim.log.plan_io import plan_to_dict
    from sim.mission_export import nav_params_for
    from sim.mission_mode import coverage_report, fly_learned, mission_scenario
    from sim.pipeline import coverage_settings, fly_trajectory, make_plan, plan_json_extras
    from sim.scenario import load_scenario

    scn = load_scenario(path)
    scn_m = mission_scenario(scn, nav_params_for(scn))
    p = make_plan(scn_m)
    settings = coverage_settings(scn_m)
    rows = {}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        h = fly_trajectory(scn_m, p.trajectory, progress=False)
        rows["harness"] = _row(coverage_report(scn_m, p, h, None, settings), None)
        items, nav, param_text = _exported(scn_m, p, tmp, "mission")
        rows["mission, before learning"] = _mission_flight(scn_m, p, items, nav, settings)
        (tmp / "learned").mkdir()
        doc = plan_to_dict(p, **plan_json_extras(scn_m))
        learned = fly_learned(scn_m, p, doc, tmp / "learned", nav_params_for(scn), progress=False)
        rows["mission"] = _row_of(scn_m, p, learned.flight, learned.autopilot, settings)
        rows["learning"] = list(learned.history)
        rows["chosen"] = learned.chosen
        nav_d = dataclasses.replace(
            learned.nav, navl1_period_s=20.0, navl1_damping=0.75, wp_radius_m=90.0
        )
        rows["mission, ArduPlane nav defaults"] = _mission_flight(
            scn_m, p, learned.items, nav_d, settings
        )
        p0 = make_plan(scn)
        items0, nav0, _ = _exported(scn, p0, tmp, "own")
        rows["mission of the scenario's own plan"] = _mission_flight(
            scn, p0, items0, nav0, coverage_settings(scn)
        )
    rows["clearance_h_m"] = scn.mission.options.clearance_h_m
    rows["has_obstacles"] = bool(scn.mission.obstacles)
    rows["radius_m"] = scn_m.mission.airframe.turn_radius_m
    rows["run_in_m"] = scn_m.mission.options.run_in_m
    rows["own_radius_m"] = scn.mission.airframe.turn_radius_m
    return rows, param_text


def _pct(v) -> str:
    return "–" if v is None else f"{100 * v:.2f} %"


def _m(v) -> str:
    return "–" if v is None else f"{v:.1f} m"


def render(results: dict[str, dict], param_text: str) -> str:
    lines = [
        "# The exported mission flown as ArduPlane flies it",
        "",
        "Generated by `.venv/bin/python -m sim.studies.mission_comparison`. "
        "Every flight in JSBSim (the X8), in the scenario's "
        "wind. *harness*: the harness's path follower on the mission-mode plan; *mission*: "
        "that plan exported as `mission.plan` + `mission.param`, read back and flown by "
        "`sim.flight.mission` (ArduPlane 4.5's L1 waypoint navigation, AP_Mission, AP_Camera; "
        "coverage from the photos its commands took), its turns' waypoints offset as learned "
        "from its own flights (`skysweep run --mode mission`); *before learning*: the first "
        "export, without offsets (what `skysweep export` writes); *ArduPlane nav defaults*: "
        "the learned mission with NAVL1_PERIOD 20 s, NAVL1_DAMPING 0.75 and WP_RADIUS 90 m; "
        "*own plan*: the "
        "scenario's plan "
        "at the aircraft's own radius, exported and flown with the exported .param.",
        "",
    ]
    for name, r in results.items():
        lines += [
            f"## {name}",
            "",
            f"Mission-mode plan: turn radius {r['radius_m']:g} m (the aircraft's "
            f"{r['own_radius_m']:g} m), run-in {r['run_in_m']:g} m.",
            "",
            "| flight | status | planned | flown | largest distance from plan | RMS on passes "
            "| min clearance | max bank | photos |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for k in KINDS:
            x = r[k]
            ph = "–" if x["photos"] is None else str(x["photos"])
            lines.append(
                f"| {k} | {x['status']} | {_pct(x['planned'])} | {_pct(x['coverage'])} | "
                f"{_m(x['xtrack_max_m'])} | {_m(x['seg_rms_m'])} | {_m(x['min_clearance_m'])} "
                f"| {x['bank_max_deg']:.0f} deg | {ph} |"
            )
        h, m = r["harness"], r["mission"]
        dc = (
            None
            if h["coverage"] is None or m["coverage"] is None
            else m["coverage"] - h["coverage"]
        )
        ratio = m["xtrack_max_m"] / h["xtrack_max_m"] if h["xtrack_max_m"] else None
        verdict = ""
        if r["has_obstacles"]:
            c = r["clearance_h_m"]
            inside = [k for k in KINDS if (r[k]["min_clearance_m"] or 0.0) < c]
            verdict = f" Clearance asked: {c:g} m horizontally; " + (
                f"inside it: {'; '.join(inside)}." if inside else "no flight inside it."
            )
        hist = ", ".join(
            f"{f['xtrack_max_m']:.1f} m" + (" (kept)" if f["flight"] == r["chosen"] else "")
            for f in r["learning"]
        )
        lines += [
            "",
            f"Learning flights (largest distance from the plan, offsets learned from the "
            f"flight before): {hist}.",
        ]
        lines += [
            "",
            f"Mission against harness: coverage {'–' if dc is None else f'{100 * dc:+.2f} pp'}, "
            f"largest distance {'–' if ratio is None else f'{ratio:.1f}x'} the harness's."
            + verdict,
            "",
        ]
    lines += [
        "## The exported .param",
        "",
        "The same for every scenario here (one aircraft):",
        "",
        "```",
        param_text.rstrip("\n"),
        "```",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="reports/mission.md")
    ap.add_argument("--scenarios", nargs="*", default=list(SCENARIOS))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    results, param_text = {}, ""
    for path in args.scenarios:
        print(f"{path} ...", file=sys.stderr, flush=True)
        rows, param_text = study_scenario(path)
        results[Path(path).stem] = rows
    from sim.atomic import write_text

    write_text(args.out, render(results, param_text))
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
