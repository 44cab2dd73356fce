"""reports/wind.md: the wind-aware plan against the still-air plan, both flown in JSBSim in wind.

The wind-aware plan (planner.tour.wind: turns planned air-relative, after McGee and Hedrick 2005
and Techy and Woolsey 2009) and the still-air plan (thesis chapter 4, `planner.wind: none`) of
one small field with 20 m tree lines 5 m beyond two of its sides are flown by the autopilot in
JSBSim (`sim.pipeline.run_scenario`, the scenario's steady wind) for winds of 3, 5 and 8 m/s
from eight directions. Per flight: flown coverage (camera raster) against the planned coverage,
the minimum distance to the obstacle prisms, the time with the roll at the autopilot's bank
limit (within 1 degree of it) and the flown mission time.

    .venv/bin/python -m sim.studies.wind [--workers 2] [--out reports/wind.md] [--speeds 3 5 8]

Same inputs and seeds give the same report (the flights are deterministic without turbulence).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

BASE_YAML = """\
# wind report field: 200 m x 120 m, 20 m tree lines 5 m beyond the west and east sides
name: wind-{tag}
seed: 1
aircraft: {{model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}}
area:
  polygon: [[0, 0], [200, 0], [200, 120], [0, 120]]
coverage_altitude_m: 20
camera: {{swath_m: 30}}
planner: {{direction: 0, min_coverage: 0, wind: {plan_wind}{plan_extra}}}
obstacles:
  - name: trees west
    polygon: [[-35, -60], [-5, -60], [-5, 180], [-35, 180]]
    height_m: 20
  - name: trees east
    polygon: [[205, -60], [235, -60], [235, 180], [205, 180]]
    height_m: 20
clearance: {{horizontal_m: 5, vertical_m: 5}}
wind: {{speed_mps: {speed}, from_deg: {from_deg}, turbulence: none}}
"""

DIRECTIONS_DEG = (0, 45, 90, 135, 180, 225, 270, 315)
# Trigger phases over which the planned and flown coverage are also averaged.
N_PHASES = 10
PLANS = ("aware", "still", "aware-runin")
# "aware-runin": the wind-aware plan with a 15 m straight before and after every pass (the
# aircraft rolls out of the turn before the field) and coverage weighed 6 times (penalty_k).
_RUNIN_EXTRA = ", run_in_m: 15, penalty_k: 6"


# The report's turns (`--turns`): "continuous" gives `headlands: never`, so that `planner.turns:
# auto` plans continuous-curvature turns (the turns fly over the tree lines, as headlands auto
# plans them on this field: the same Dubins plans either way); "dubins" pins Dubins turns.
TURNS = {"continuous": ", headlands: never", "dubins": ", turns: dubins", None: ""}


def scenario_text(speed_mps: float, from_deg: float, which: str, turns: str | None = None) -> str:
    """The scenario YAML of one flight: `which` is "aware" (planner.wind: scenario), "still"
    (planner.wind: none) or "aware-runin" (aware, run_in_m 15, penalty_k 6); `turns` (`TURNS`:
    "continuous", "dubins" or None, the planner's defaults)."""
    if which not in PLANS:
        raise ValueError(f"which must be one of {PLANS}, got {which!r}")
    if turns not in TURNS:
        raise ValueError(f"turns must be one of continuous, dubins, got {turns!r}")
    return BASE_YAML.format(
        tag=f"{which}-{speed_mps:g}-{from_deg:g}",
        plan_wind="none" if which == "still" else "scenario",
        plan_extra=(_RUNIN_EXTRA if which == "aware-runin" else "") + TURNS[turns],
        speed=speed_mps,
        from_deg=from_deg,
    )


def fly_one(args: tuple) -> dict:
    """Plan, fly and evaluate one configuration (speed, from_deg, which, workdir[, turns]);
    returns the figures of the report."""
    from sim.flight.autopilot.x8 import params_for
    from sim.log.mcap.reading import read_flight_mcap
    from sim.pipeline import run_scenario
    from sim.scenario import parse_scenario

    speed, from_deg, which, workdir, *rest = args
    text = scenario_text(speed, from_deg, which, rest[0] if rest else None)
    scn = parse_scenario(text, source=f"<wind {which}>")
    out = Path(workdir) / f"{which}_{speed:g}_{from_deg:g}"
    t0 = time.perf_counter()
    m = run_scenario(scn, out, report=False, progress=False)
    wall = time.perf_counter() - t0
    log = read_flight_mcap(out / "flight.mcap")
    limit = params_for(scn.mission.airframe).l1.bank_max_rad
    dt = float(np.median(np.diff(log.t_s))) if len(log) > 1 else 0.0
    from sim.pipeline import obstacle_field

    obst = obstacle_field(scn)
    in_volume_s = 0.0
    if obst is not None and len(log):
        xyz = np.column_stack([log.x_m, log.y_m, log.z_m])
        in_volume_s = float(np.count_nonzero(obst.clearance_violations(xyz))) * dt
    sat_s = float(np.sum(np.abs(log.roll_rad) >= limit - math.radians(1.0)) * dt)
    fl, pl = m["flown"], m["planned"]
    ideal_cov, phased = None, {}
    if fl.get("coverage") is not None:
        from sim.pipeline import trigger_of

        traj, wind = _plan_of_flight(out)
        trig = trigger_of(scn, traj, wind)
        ideal_cov = _flown_with_ideal_attitude(scn, log, trig)
        phased = _over_trigger_phases(scn, traj, wind, log, trig)
    return {
        "speed": speed,
        "from_deg": from_deg,
        "which": which,
        "status": fl["status"],
        "planned_cov": pl.get("coverage"),
        "flown_cov": fl.get("coverage"),
        "ideal_att_cov": ideal_cov,
        "min_clear_m": fl.get("min_clearance_m"),
        "in_volume_s": in_volume_s,
        "sat_s": sat_s,
        "time_s": fl["duration_s"],
        "xt_max_m": fl["xtrack_max_m"],
        "wall_s": wall,
        **phased,
    }


def _plan_of_flight(out: Path):
    """The trajectory and planning wind of the plan the flight in `out` flew (its plan.json)."""
    from sim.log.plan_io import read_plan_json, trajectory_and_wind

    return trajectory_and_wind(read_plan_json(out / "plan.json"))


def _over_trigger_phases(scn, traj, wind, log, trigger) -> dict:
    """Planned and flown coverage at `N_PHASES` trigger phases (`Trigger.phases`): where the
    frames fall against the plan is chance, and on this small field (8 pass ends) the planned
    figure alone spans several points over the phases. Keys planned_pm, flown_pm (means),
    planned_lo, planned_hi (the planned range)."""
    from sim.pipeline import evaluate_flown, evaluate_trajectory

    planned, flown = [], []
    for trig in trigger.phases(N_PHASES):
        planned.append(evaluate_trajectory(scn, traj, wind, trig).coverage)
        flown.append(evaluate_flown(scn, log, trig).coverage)
    return {
        "planned_pm": float(np.mean(planned)),
        "planned_lo": float(min(planned)),
        "planned_hi": float(max(planned)),
        "flown_pm": float(np.mean(flown)),
    }


def _flown_with_ideal_attitude(scn, log, trigger) -> float:
    """Flown coverage with the flown positions but the planned frames' attitude model: wings
    level (no turn is flown over the field) and pitch = the flown flight-path angle + the
    cruise pitch. What it adds to the flown coverage is the part of the plan-flight gap that
    the attitude (bank transients after the turns, angle of attack in the pull-ups) costs;
    the rest is the path (altitude band, cross-track)."""
    import dataclasses

    from sim.evaluate.coverage import evaluate_frames
    from sim.evaluate.frames import frames_from_log
    from sim.pipeline import coverage_settings

    fr = frames_from_log(log, trigger)
    gamma = np.interp(
        fr.t_s,
        log.t_s,
        np.arctan2(np.asarray(log.vz_mps), np.hypot(np.asarray(log.vx_mps), log.vy_mps)),
    )
    fr = dataclasses.replace(
        fr,
        roll_rad=np.zeros_like(fr.roll_rad),
        pitch_rad=gamma + scn.mission.airframe.cruise_pitch_rad,
    )
    res = evaluate_frames(fr, scn.mission.field_xy, scn.camera, coverage_settings(scn))
    return float(res.coverage)


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100.0 * x:.1f}"


def _phase_cells(r: dict) -> tuple[str, str]:
    """The planned phase mean with its range, and flown minus planned over the phases."""
    if r.get("planned_pm") is None or r.get("flown_pm") is None:
        return "-", "-"
    return (
        f"{_pct(r['planned_pm'])} ({_pct(r['planned_lo'])}-{_pct(r['planned_hi'])})",
        f"{100.0 * (r['flown_pm'] - r['planned_pm']):+.1f}",
    )


def _intro_lines(n_flights: int, command: str, wall_s: float) -> list[str]:
    """The report's title, the command that wrote it and what the field and the columns are."""
    return [
        "# Wind-aware planning: flown in JSBSim",
        "",
        f"Produced by `{command}` ({n_flights} flights, {wall_s:.0f} s wall clock).",
        "",
        "Field: 200 m x 120 m at 20 m altitude, passes east-west (direction 0), 30 m spacing,",
        "40 m (air-relative) turn radius, 30 deg climb/dive; 20 m tree lines 5 m beyond the west",
        "and east sides (every turn climbs over them), 5 m clearance. X8 in JSBSim at 17 m/s,",
        "steady wind, no turbulence. **aware**: turns planned air-relative (trochoids, planner",
        "`wind: scenario`); **still**: the still-air plan (`wind: none`) flown in the same wind;",
        "**aware-runin**: the aware plan with `run_in_m: 15` (a straight before and after every",
        "pass, so the aircraft rolls out of its turn before the field) and `penalty_k: 6`",
        "(coverage weighed 6 times; with the default 1 a run-in makes giving up passes cheaper).",
        "",
        "Columns: planned / flown coverage (%, camera raster; planned with ideal attitude), dcov",
        "= flown - planned (pp), att pp = what the flown coverage gains when the flown frames",
        "take the planned attitude model (wings level, pitch = flight-path angle + cruise",
        "pitch): the part of dcov that the bank transients and the pull-ups' angle of attack",
        "cost, the rest being the path; over phases = the camera's trigger at 10 evenly spread",
        "phases (`Trigger.phases`: where the frames fall against the pass ends is chance, and",
        "on this field of 8 pass ends it moves the planned figure by several points): the planned",
        "mean (range) and flown - planned of the means; min clearance to the obstacle prisms",
        "(m; < 0 is inside one),",
        "bank saturation = time with |roll| within 1 deg of the autopilot's bank limit (s),",
        "mission time = flown duration (s). In the summary, clear of the obstacles = never inside",
        "a prism; outside the clearance volume = no logged sample within 5 m beside / 5 m above",
        "an obstacle (the plans keep a further 2 m, `clearance.tracking_margin_m`).",
        "",
    ]


def _turns_lines(turns: str | None) -> list[str]:
    """What turns the plans fly (`TURNS`)."""
    if turns == "continuous":
        return [
            "Turns: continuous curvature (`planner.turns: auto`, with `headlands: never`: the",
            "turns fly over the tree lines, as `headlands: auto` plans them here): every change",
            "of curvature is a clothoid at the X8's 45 deg/s roll rate, in the air frame in a",
            "planning wind (`planner.curves.cc_trochoid`), in still air for the still plans",
            "(`planner.curves.ccturns`); `--turns dubins` gives the Dubins plans.",
            "",
        ]
    if turns == "dubins":
        return ["Turns: Dubins (`planner.turns: dubins`), curvature steps at every turn.", ""]
    return []


def _calm_lines(calm: dict) -> list[str]:
    """The calm-air reference paragraph: the same field flown without wind."""
    return [
        f"Calm-air reference (both plans are then the same plan): planned "
        f"{_pct(calm['planned_cov'])} %, flown {_pct(calm['flown_cov'])} %, min clearance "
        f"{calm['min_clear_m']:.1f} m, bank saturation {calm['sat_s']:.1f} s, mission time "
        f"{calm['time_s']:.1f} s"
        + (
            f"; over the trigger phases planned {_pct(calm['planned_pm'])} % "
            f"({_pct(calm['planned_lo'])}-{_pct(calm['planned_hi'])}), flown "
            f"{_pct(calm['flown_pm'])} %"
            if calm.get("planned_pm") is not None
            else ""
        )
        + ". The planned figure is the camera raster along the plan",
        "with the ideal attitude of coordinated flight in the plan's wind (bank from the",
        "air-relative turn, crabbed along the passes, frames at the ground speed; pitch = the",
        "flight-path angle + the X8's 2.25 deg cruise pitch). The plans round every change of",
        "flight-path angle to the X8's 60 m pull-up radius (`aircraft.pull_up_radius_m`), so",
        "each pass gives up the part of its climb over the trees flown above the 2 m band",
        "(`planner.coverage_band_m`, the camera's altitude band); the climbs still",
        "pitch the camera past the 15 deg tilt limit, and the turns start at the field's edge,",
        "so the bank transients after them are over the field. dcalm = flown - calm flown (pp)",
        "isolates the",
        "wind's effect.",
        "",
    ]


def _flight_table(by: dict, speeds: list, dirs: list, ref: float | None) -> list[str]:
    """One row per flight: wind speed, direction, plan, and the figures of the flight."""
    lines = [
        "| wind m/s | from deg | plan | status | planned % | flown % | dcov pp | att pp "
        "| dcalm pp | planned % over phases | dcov pp over phases "
        "| min clear m | bank sat s | time s |",
        "|---:|---:|---|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|",
    ]
    for sp in speeds:
        for d in dirs:
            for which in PLANS:
                r = by.get((sp, d, which))
                if r is None:
                    continue
                dc = (
                    "-"
                    if r["flown_cov"] is None or r["planned_cov"] is None
                    else f"{100.0 * (r['flown_cov'] - r['planned_cov']):+.1f}"
                )
                mc = "-" if r["min_clear_m"] is None else f"{r['min_clear_m']:.1f}"
                dk = (
                    "-"
                    if r["flown_cov"] is None or ref is None
                    else f"{100.0 * (r['flown_cov'] - ref):+.1f}"
                )
                att = (
                    "-"
                    if r["flown_cov"] is None or r.get("ideal_att_cov") is None
                    else f"{100.0 * (r['ideal_att_cov'] - r['flown_cov']):+.1f}"
                )
                pm, dpm = _phase_cells(r)
                lines.append(
                    f"| {sp:g} | {d:g} | {which} | {r['status']} | {_pct(r['planned_cov'])} "
                    f"| {_pct(r['flown_cov'])} | {dc} | {att} | {dk} | {pm} | {dpm} | {mc} "
                    f"| {r['sat_s']:.1f} | {r['time_s']:.1f} |"
                )
    return lines


def _summary_table(by: dict, speeds: list, dirs: list, ref: float | None) -> list[str]:
    """One row per wind speed and plan: the worst (or mean) over the directions."""
    lines = [
        "| wind m/s | plan | mean flown % | worst dcov pp | mean att pp | worst dcalm pp "
        "| min clear m "
        "| worst bank sat s | mean time s | within 3 pp of planned "
        "| within 3 pp of planned, over phases | within 3 pp of calm "
        "| clear of the obstacles | outside the clearance volume (worst s inside) |",
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for sp in speeds:
        for which in PLANS:
            rs = [by[(sp, d, which)] for d in dirs if (sp, d, which) in by]
            if not rs:
                continue
            ok = [r for r in rs if r["flown_cov"] is not None and r["planned_cov"] is not None]
            dcs = [100.0 * (r["flown_cov"] - r["planned_cov"]) for r in ok]
            atts = [
                100.0 * (r["ideal_att_cov"] - r["flown_cov"])
                for r in ok
                if r.get("ideal_att_cov") is not None
            ]
            clears = [r["min_clear_m"] for r in rs if r["min_clear_m"] is not None]
            within = sum(1 for x in dcs if x >= -3.0)
            pms = [r for r in ok if r.get("flown_pm") is not None]
            within_pm = sum(1 for r in pms if r["flown_pm"] - r["planned_pm"] >= -0.03)
            noviol = sum(1 for c in clears if c >= 0.0)
            vol = [float(r.get("in_volume_s", math.nan)) for r in rs]
            outside = sum(1 for v in vol if v == 0.0)
            dks = [100.0 * (r["flown_cov"] - ref) for r in ok] if ref is not None else []
            within_calm = sum(1 for x in dks if x >= -3.0)
            mean_cov = 100.0 * float(np.mean([r["flown_cov"] for r in ok])) if ok else math.nan
            lines.append(
                f"| {sp:g} | {which} | {mean_cov:.1f} | {min(dcs) if dcs else math.nan:+.1f} "
                f"| {np.mean(atts) if atts else math.nan:+.1f} "
                f"| {min(dks) if dks else math.nan:+.1f} "
                f"| {min(clears) if clears else math.nan:.1f} "
                f"| {max(r['sat_s'] for r in rs):.1f} "
                f"| {np.mean([r['time_s'] for r in rs]):.1f} | {within}/{len(rs)} "
                f"| {within_pm}/{len(rs)} | {within_calm}/{len(rs)} | {noviol}/{len(rs)} "
                f"| {outside}/{len(rs)} ({max(vol) if vol else math.nan:.1f} s) |"
            )
    return lines


def _aware_against_still(by: dict, speeds: list, dirs: list) -> list[str]:
    """The aware plan's flight minus the still plan's in the same wind, summarised."""
    pairs = [
        (by[(sp, d, "aware")], by[(sp, d, "still")])
        for sp in speeds
        for d in dirs
        if (sp, d, "aware") in by and (sp, d, "still") in by
    ]
    good = [(a, b) for a, b in pairs if a["flown_cov"] is not None and b["flown_cov"] is not None]
    if not good:
        return []
    dcov = [100.0 * (a["flown_cov"] - b["flown_cov"]) for a, b in good]
    dt = [a["time_s"] - b["time_s"] for a, b in good]
    dsat = [a["sat_s"] - b["sat_s"] for a, b in good]
    dcl = [
        a["min_clear_m"] - b["min_clear_m"]
        for a, b in good
        if a["min_clear_m"] is not None and b["min_clear_m"] is not None
    ]
    return [
        "",
        "## Aware against still, flight by flight",
        "",
        f"- flown coverage: aware - still = {np.mean(dcov):+.1f} pp on average "
        f"(range {min(dcov):+.1f} to {max(dcov):+.1f}); aware at least as good in "
        f"{sum(1 for x in dcov if x >= 0)}/{len(good)} flights",
        f"- mission time: {np.mean(dt):+.1f} s on average (range {min(dt):+.1f} to {max(dt):+.1f})",
        f"- bank saturation: {np.mean(dsat):+.1f} s on average",
        f"- min clearance: {np.mean(dcl):+.1f} m on average" if dcl else "- min clearance: -",
    ]


def render(
    rows: list[dict], command: str, wall_s: float, calm: dict | None = None, turns=None
) -> str:
    """The markdown report from the flights' figures; `calm` is the same field flown in calm
    air (the reference the winds are compared with), or None; `turns` as `scenario_text`."""
    by = {(r["speed"], r["from_deg"], r["which"]): r for r in rows}
    speeds = sorted({r["speed"] for r in rows})
    dirs = sorted({r["from_deg"] for r in rows})
    ref = calm["flown_cov"] if calm is not None else None
    lines = _intro_lines(len(rows), command, wall_s)
    lines += _turns_lines(turns)
    if calm is not None:
        lines += _calm_lines(calm)
    lines += _flight_table(by, speeds, dirs, ref)
    lines += ["", "## Summary per wind speed (worst over the eight directions)", ""]
    lines += _summary_table(by, speeds, dirs, ref)
    lines += _aware_against_still(by, speeds, dirs)
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=".venv/bin/python -m sim.studies.wind", description=__doc__)
    ap.add_argument("--out", default="reports/wind.md")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--speeds", type=float, nargs="+", default=[3.0, 5.0, 8.0])
    ap.add_argument("--directions", type=float, nargs="+", default=list(DIRECTIONS_DEG))
    ap.add_argument("--workdir", default=None, help="keep the flights here (default: temporary)")
    ap.add_argument(
        "--turns",
        choices=["continuous", "dubins"],
        default="continuous",
        help="the plans' turns (default continuous: clothoid ramps, `planner.curves.cc_trochoid`)",
    )
    a = ap.parse_args(argv)
    if a.workers < 1:
        ap.error("--workers must be >= 1")
    from sim.atomic import write_text

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="wind_report_") as tmp:
        work = a.workdir or tmp
        os.makedirs(work, exist_ok=True)
        jobs = [(s, d, w, work, a.turns) for s in a.speeds for d in a.directions for w in PLANS]
        jobs.append((0.0, 0.0, "aware", work, a.turns))  # the calm reference
        if a.workers == 1:
            rows = [fly_one(j) for j in jobs]
        else:
            with ProcessPoolExecutor(max_workers=a.workers) as ex:
                rows = list(ex.map(fly_one, jobs))
        calm = rows.pop()
    cmd = ".venv/bin/python -m sim.studies.wind " + " ".join(
        argv if argv is not None else sys.argv[1:]
    )
    text = render(rows, cmd.strip(), time.perf_counter() - t0, calm, a.turns)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    write_text(a.out, text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
