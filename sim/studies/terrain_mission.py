"""reports/terrain_mission.md: the terrain set flown as exported missions, in the three altitude
modes of `skysweep export --alt` (issue 25: a terrain-aware export).

For each scenario of `scenarios/terrain/` (`sim.studies.terrain`) the mission-mode plan
(`sim.mission_mode.mission_scenario`) is exported as `skysweep run --mode mission` exports it
(mission.plan + mission.param; the parameters of a survey over terrain,
`sim.mission_export.nav_params_for`), read back from the file and flown in JSBSim by
`sim.flight.mission` (ArduPlane 4.5's AUTO mode; terrain-frame waypoints over the terrain the
vehicle knows, the scenario's sampled at TERRAIN_SPACING, `sim.flight.mission.terrain`), once
per altitude mode:
- home: relative to home (frame 3), the export before the modes;
- terrain: above the terrain (frame 10) with the TERRAIN_ parameters;
- amsl: above mean sea level (frame 0), the altitude knots chosen by the camera's band;
- and, for comparison, "home, TECS_SPDWEIGHT 1": the export before issue 25's (home altitudes,
  ArduPlane's balanced TECS_SPDWEIGHT 1).
The first export of each (no learning flights: `--learn-flights` sets them), as `skysweep
export` writes it. Per flight: planned and flown coverage (the photos the mission's commands
took), the altitude error on the passes (flown against the planned profile, RMS), the share of
the time on the passes with the height above the ground more than the evaluator's band from the
coverage altitude, the lowest height above the ground flown against the plan's vertical
clearance, the lowest airspeed (height first: TECS_SPDWEIGHT 0 trades airspeed for height), and
the mission's waypoints.

    .venv/bin/python -m sim.studies.terrain_mission [--out reports/terrain_mission.md]
        [--learn-flights N] [--scenarios ...]

Same inputs give the same report (no turbulence; the flights are deterministic).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sim.studies.terrain import SET_DIR

MODES = ("home", "terrain", "amsl")
BEFORE = "home, TECS_SPDWEIGHT 1"  # the export before issue 25's: balanced TECS, home altitudes
KINDS = (BEFORE, *MODES)
TARGET_PP = 2.0  # issue 25: flown within 2 pp of planned
TARGET_RMS_M = 0.5  # ... altitude error on the passes <= 0.5 m RMS


def flight_row(scn, p, learned, settings) -> dict:
    """The figures of one mission flight (module docstring)."""
    from sim.mission_mode import coverage_report, photo_trigger

    flight = learned.flight
    run = coverage_report(scn, p, flight, photo_trigger(flight.log), settings)
    f = run.metrics()["flown"]
    log = flight.log
    traj = p.trajectory
    on = np.array([traj.primitives[int(i)].kind == "cover" for i in log.primitive], dtype=bool)
    agl = np.asarray(log.alt_agl_m, dtype=float)
    band = scn.evaluation.altitude_band_m
    out = np.abs(agl[on] - scn.mission.coverage_alt_m) > band
    return {
        "status": f["status"],
        "planned": run.planned.coverage,
        "flown": f.get("coverage"),
        "alt_err_rms_m": f["segments"]["alt_err_rms_m"],
        "out_of_band": float(np.mean(out)) if out.size else 0.0,
        "min_agl_m": float(np.min(agl)) if agl.size else None,
        "airspeed_min_mps": f.get("airspeed_min_mps"),
        "waypoints": sum(1 for it in learned.items if it.is_nav),
        "band_m": band,
    }


def study_scenario(path: Path, learn_flights: int = 0) -> dict:
    """The three flights of one scenario, and its plan's figures."""
    from sim.errors import UserError
    from sim.log.plan_io import plan_to_dict
    from sim.mission_export import nav_params_for
    from sim.mission_mode import fly_learned, mission_scenario
    from sim.pipeline import coverage_settings, make_plan, plan_json_extras
    from sim.scenario import load_scenario

    scn = load_scenario(path)
    nav = nav_params_for(scn)
    scn_m = mission_scenario(scn, nav)
    try:
        p = make_plan(scn_m)
    except UserError as e:
        return {"status": "not planned", "reason": str(e).split(": ", 1)[-1]}
    doc = {**plan_to_dict(p, **plan_json_extras(scn_m)), "mode": "mission"}
    settings = coverage_settings(scn_m)
    rows: dict = {"clearance_v_m": scn.mission.options.clearance_v_m}
    for kind in KINDS:
        mode, nav_k = kind, nav
        if kind == BEFORE:
            mode, nav_k = "home", dataclasses.replace(nav, tecs_spdweight=1.0)
        with tempfile.TemporaryDirectory() as d:
            learned = fly_learned(
                scn_m, p, doc, Path(d), nav_k, flights=learn_flights, progress=False, alt_mode=mode
            )
            rows[kind] = flight_row(scn_m, p, learned, settings)
    return rows


def _pct(v) -> str:
    return "–" if v is None else f"{100 * v:.2f} %"


def verdict(r: dict, clearance_m: float) -> str:
    """Which of the issue's targets a flight meets."""
    ok = []
    if r["flown"] is not None and r["planned"] - r["flown"] <= TARGET_PP / 100.0:
        ok.append("coverage")
    if r["alt_err_rms_m"] is not None and r["alt_err_rms_m"] <= TARGET_RMS_M:
        ok.append("altitude")
    if r["min_agl_m"] is not None and r["min_agl_m"] >= clearance_m:
        ok.append("clearance")
    return ", ".join(ok) if ok else "none"


def render(results: dict[str, dict], learn_flights: int) -> str:
    lines = [
        "# The terrain set flown as exported missions: home, terrain and AMSL altitudes",
        "",
        "Generated by `.venv/bin/python -m sim.studies.terrain_mission` (module docstring). "
        "Each scenario's mission-mode plan exported as `skysweep export --alt home|terrain|"
        f"amsl` writes it ({learn_flights} learning flights), read back and flown in JSBSim as "
        "ArduPlane 4.5's AUTO mode flies it (terrain-frame waypoints over the scenario's "
        "terrain sampled at TERRAIN_SPACING 30 m, AP_Terrain's bilinear grid and Plane's "
        "lookahead). *Altitude error*: flown against the planned profile on the passes (RMS). "
        "*Out of band*: the time on the passes with the height above the ground more than the "
        "evaluator's band from the coverage altitude. *Lowest AGL*: the lowest height above "
        "the ground of the whole flight (the plan's vertical clearance is 5 m). *Targets met* "
        f"(issue 25): coverage flown within {TARGET_PP:g} pp of planned, altitude error <= "
        f"{TARGET_RMS_M:g} m RMS, never below the clearance.",
        "",
        "| scenario | altitude | status | planned | flown | altitude error | out of band "
        "| lowest AGL | lowest airspeed | waypoints | targets met |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    refused = []
    for name, rows in results.items():
        if rows.get("status") == "not planned":
            lines.append(f"| {name} | – | not planned | – | – | – | – | – | – | – | – |")
            refused.append(f"- {name}: {rows['reason']}")
            continue
        for mode in KINDS:
            r = rows[mode]
            lines.append(
                f"| {name} | {mode} | {r['status']} | {_pct(r['planned'])} | "
                f"{_pct(r['flown'])} | {r['alt_err_rms_m']:.2f} m | "
                f"{100 * r['out_of_band']:.1f} % (band {r['band_m']:g} m) | "
                f"{r['min_agl_m']:.1f} m | {r['airspeed_min_mps']:.1f} m/s | {r['waypoints']} | "
                f"{verdict(r, rows['clearance_v_m'])} |"
            )
    lines.append("")
    if refused:
        lines += ["Not planned:", "", *refused, ""]
    lines += summary(results)
    return "\n".join(lines)


def summary(results: dict[str, dict]) -> list[str]:
    """The findings, computed from the rows: per altitude mode the scenarios that meet every
    target, the worst altitude error, the waypoints; whether AMSL flew as home did."""
    flown = {k: v for k, v in results.items() if v.get("status") != "not planned"}
    if not flown:
        return []
    lines = ["## Summary", ""]
    for kind in KINDS:
        rs = [(n, v[kind], v["clearance_v_m"]) for n, v in flown.items()]
        full = [n for n, r, c in rs if verdict(r, c) == "coverage, altitude, clearance"]
        worst = max(r["alt_err_rms_m"] for _, r, _ in rs)
        low_v = min(r["airspeed_min_mps"] for _, r, _ in rs)
        lines.append(
            f"- {kind}: every target met on {len(full)} of {len(rs)} scenarios; altitude error "
            f"at most {worst:.2f} m RMS; {sum(r['waypoints'] for _, r, _ in rs)} waypoints in "
            f"all; lowest airspeed {low_v:.1f} m/s."
        )
    same = all(
        v["amsl"]["waypoints"] == v["home"]["waypoints"]
        and v["amsl"]["flown"] == v["home"]["flown"]
        for v in flown.values()
    )
    lines += [
        "",
        "AMSL against home: "
        + (
            "the same waypoints and the same flights on every scenario (a quarter of the 2 m "
            "band is the home export's own 0.5 m tolerance; the two differ in the frame only)."
            if same
            else "they differ on some scenarios (see the table)."
        ),
        "",
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="reports/terrain_mission.md")
    ap.add_argument("--learn-flights", type=int, default=0)
    ap.add_argument("--scenarios", nargs="*", default=None)
    args = ap.parse_args(argv)
    paths = [Path(s) for s in args.scenarios] if args.scenarios else sorted(SET_DIR.glob("*.yaml"))
    if not paths:
        print(f"no scenarios in {SET_DIR}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    results = {}
    for path in paths:
        print(f"{path} ...", file=sys.stderr, flush=True)
        results[path.stem] = study_scenario(path, args.learn_flights)
    from sim.atomic import write_text

    write_text(args.out, render(results, args.learn_flights))
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
