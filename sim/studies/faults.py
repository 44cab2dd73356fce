"""reports/faults.md: every fault scenario flown in JSBSim, with its outcome and figures.

``.venv/bin/python -m sim.studies.faults [scenarios/faults] [-o reports/faults.md]`` plans and
flies each
scenario of the folder (`sim.pipeline.make_plan`, `fly_trajectory`; faults injected by
`sim.flight.faults.FaultyPlant`) and tabulates: the pre-flight wind check
(`sim.flight.faults.wind_turn_check`,
bank needed 1.2 atan((V + W)^2 / (g R)) against bank_max), the outcome (completed, or how and
why the flight ended), the flown coverage (camera footprints, `sim.evaluate`), the worst true
cross-track error (the logged TRUE position against the primitive the autopilot was on: for a
line the signed perpendicular, for an arc of curvature k around centre c, 1/k - sign(k)|p - c|,
for a clothoid the foot of the perpendicular, `project_onto_primitive`;
a sensor fault does not hide its own error), the least distance to an obstacle prism and
whether any logged point entered a clearance volume (`planner.geometry.obstacles.ObstacleField`).

Judgement, per fault: "clear" when the aircraft never touched an obstacle prism (minimum
distance > 0), with the time it spent inside the planning margin (the clearance volume) when it
did; "HIT" otherwise, "cannot stay clear" when it physically could not (no thrust: a motor
failure), a plain "HIT" (the autopilot's failure, reported, not hidden) otherwise.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.curves.trajectory import Trajectory
from sim.atomic import write_text
from sim.flight.autopilot.path_manager import project_onto_primitive
from sim.log.flightlog import FlightLog
from sim.paths import REPO_ROOT
from sim.scenario import Scenario, load_scenario

REPO = REPO_ROOT


@dataclass(frozen=True)
class FaultRow:
    """The figures of one fault flight (SI; None where not measured)."""

    name: str
    fault: str
    wind_check: str
    status: str
    reason: str
    events: str
    duration_s: float
    planned_coverage: float | None
    flown_coverage: float | None
    xtrack_max_m: float
    xtrack_rms_m: float
    min_clearance_m: float | None
    in_clearance_volume_s: float
    verdict: str
    wall_s: float


def true_xtrack_m(traj: Trajectory, log: FlightLog) -> np.ndarray:
    """Cross-track error of the logged (true) positions from the primitive of each row."""
    if len(log) == 0:
        return np.zeros(0)
    a = np.array([[p.x0_m, p.y0_m, p.yaw0_rad, p.curvature_1pm] for p in traj.primitives])
    i = np.clip(log.primitive, 0, len(a) - 1)
    x0, y0, h0, k = a[i].T
    dx, dy = log.x_m - x0, log.y_m - y0
    line = np.abs(k) < 1e-12
    ks = np.where(line, 1.0, k)
    cx = x0 - np.sin(h0) / ks
    cy = y0 + np.cos(h0) / ks
    d = np.hypot(log.x_m - cx, log.y_m - cy)
    arc = 1.0 / ks - np.copysign(d, ks)
    straight = np.cos(h0) * dy - np.sin(h0) * dx
    out = np.where(line, straight, arc)
    # a clothoid (continuous-curvature turns): the foot of the perpendicular, found from the
    # logged along-track position as the path manager finds it
    sharp = np.array([p.sharpness_1pm2 != 0.0 for p in traj.primitives])[i]
    for r in np.flatnonzero(sharp):
        prim = traj.primitives[i[r]]
        guess = float(log.along_track_m[r] - traj.s_start_m[i[r]])
        out[r] = project_onto_primitive(prim, float(log.x_m[r]), float(log.y_m[r]), guess)[1]
    return out


def _fault_label(scn: Scenario) -> str:
    parts = []
    w = scn.wind
    if w.speed_mps > 0:
        parts.append(f"wind {w.speed_mps:g} m/s from {math.degrees(w.from_rad):g} deg")
    if w.turbulence != "none":
        parts.append(f"{w.turbulence} turbulence")
    if scn.faults.active:
        parts.append(scn.faults.describe())
    return "; ".join(parts) or "none"


def fly_fault(scn: Scenario) -> tuple[FaultRow, FlightLog]:
    """Plan, check, fly and measure one scenario."""
    from sim.flight.faults import wind_turn_check
    from sim.pipeline import (
        evaluate_flown,
        evaluate_planned,
        fly_trajectory,
        make_plan,
        obstacle_field,
        wind_warning,
    )

    t0 = time.perf_counter()
    p = make_plan(scn)
    af = scn.mission.airframe
    wind = scn.wind.speed_mps + (scn.faults.gust.speed_mps if scn.faults.gust else 0.0)
    chk = wind_turn_check(af.cruise_airspeed_mps, wind, af.turn_radius_m, af.bank_max_rad)
    wind_txt = (
        f"{'ok' if chk.ok else 'WARNING'}: needs {math.degrees(chk.bank_needed_rad):.0f} deg "
        f"of {math.degrees(chk.bank_max_rad):.0f}"
    )
    if wind > 0.0 and wind_warning(scn) is None:
        # planned for this very wind: the turns are air-relative (planner.tour.wind), the
        # independent plan check has verified their air-relative turn rate and climb
        wind_txt = "ok: planned for this wind (air-relative turns)"
    flight = fly_trajectory(scn, p.trajectory, progress=False)
    log = flight.log
    events = list(log.meta.get("events", []))
    glide_t = next((e["t_s"] for e in events if e["kind"] == "motor_failure"), None)
    # the mission's cross-track error: up to the glide (then the aircraft leaves the plan)
    mission_rows = log.t_s < glide_t if glide_t is not None else slice(None)
    xt = true_xtrack_m(p.trajectory, log)[mission_rows]
    min_clear = None
    inside_s = 0.0
    obst = obstacle_field(scn)
    if obst is not None and len(log):
        xyz = np.column_stack([log.x_m, log.y_m, log.z_m])
        min_clear = float(np.min(obst.min_clearance_m(xyz)))
        dt = 1.0 / float(log.meta.get("log_rate_hz", 20.0))
        inside_s = float(np.count_nonzero(obst.clearance_violations(xyz))) * dt
    planned = evaluate_planned(scn, p).coverage
    flown = evaluate_flown(scn, log, plan=p).coverage if len(log) > 1 else None
    if min_clear is None or (inside_s == 0.0 and min_clear > 0.0):
        verdict = "clear"
    elif min_clear > 0.0:
        verdict = f"clear (inside the margin {inside_s:.1f} s)"
    elif scn.faults.motor is not None:
        verdict = "HIT: cannot stay clear (no thrust)"
    else:
        verdict = "HIT"
    reason = flight.reason
    declared = "; ".join(f"at {e['t_s']:.1f} s {e['detail']}" for e in events)
    m = scn.faults.motor
    if m is not None and len(log):
        j = int(np.searchsorted(log.t_s, m.fails_at_s))
        if j < len(log):
            k = int(log.primitive[j])
            prim = p.trajectory.primitives[k]
            where = "covering segment" if prim.kind == "cover" else "maneuver"
            reason = (
                f"motor failed at {m.fails_at_s:g} s on a {where} (s = "
                f"{log.along_track_m[j]:.0f} m, z = {log.z_m[j]:.1f} m); {reason}"
            )
    row = FaultRow(
        name=scn.name,
        fault=_fault_label(scn),
        wind_check=wind_txt,
        status=flight.status,
        reason=reason,
        events=declared,
        duration_s=float(log.t_s[-1]) if len(log) else 0.0,
        planned_coverage=planned,
        flown_coverage=flown,
        xtrack_max_m=float(np.max(np.abs(xt))) if xt.size else 0.0,
        xtrack_rms_m=float(np.sqrt(np.mean(xt * xt))) if xt.size else 0.0,
        min_clearance_m=min_clear,
        in_clearance_volume_s=inside_s,
        verdict=verdict,
        wall_s=time.perf_counter() - t0,
    )
    return row, log


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f} %"


def faults_markdown(rows: list[FaultRow], folder: str) -> str:
    lines = [
        "# Faults in flight",
        "",
        f"Written by `.venv/bin/python -m sim.studies.faults {folder}`: every scenario of the "
        "folder planned "
        "(checked by `sim.evaluate.plan_check`), flown in JSBSim (X8, L1 + TECS) with its faults "
        "injected "
        "between the plant and the autopilot (`sim.flight.faults.FaultyPlant`), seeded.",
        "",
        "The field (300 m x 140 m, 5 passes at 20 m) has 20 m tree lines 5 m beyond both ends of "
        "the passes, so every turn climbs over trees (clearance 5 m beside, 5 m above). "
        "`wind check` is the pre-flight check: bank a downwind turn needs, "
        "1.2 atan((V + W)^2 / (g R)), against bank_max (W includes a gust's peak); a warning "
        "is printed and the flight flown. `xtrack max` is the TRUE cross-track error "
        "(logged true position against the planned primitive). `min clearance` is the least "
        "distance from the aircraft to an obstacle prism; `in volume` the time spent inside a "
        "clearance volume (5 m beside / 5 m above the trees). The plans are made for the "
        "scenario's wind (air-relative turns, `planner.tour.wind`) unless the scenario says "
        "`planner.wind: none`. The autopilot cross-checks its airspeed sensor against GPS "
        "ground velocity (a joint wind and bias estimate, `sim.flight.autopilot.monitors`) and "
        "flies "
        "on the corrected airspeed once a bias is declared; it declares a motor failure from "
        "the energy balance (full throttle, energy falling) and glides to a landing on a path "
        "clear of the obstacles (`sim.flight.autopilot.glide`). What it declared, and when, is in "
        "the "
        "outcome; `xtrack` is measured up to a glide.",
        "",
        "| scenario | fault | wind check | outcome | flown (s) | coverage planned / flown "
        "| xtrack max / RMS (m) | min clearance (m) | in volume (s) | obstacles |",
        "|---|---|---|---|---:|---|---|---:|---:|---|",
    ]
    for r in rows:
        outcome = r.status if r.status == "completed" else f"**{r.status}**: {r.reason}"
        if r.events:
            outcome += f"; autopilot: {r.events}"
        mc = "-" if r.min_clearance_m is None else f"{r.min_clearance_m:.1f}"
        lines.append(
            f"| {r.name} | {r.fault} | {r.wind_check} | {outcome} | {r.duration_s:.0f} | "
            f"{_pct(r.planned_coverage)} / {_pct(r.flown_coverage)} | "
            f"{r.xtrack_max_m:.1f} / {r.xtrack_rms_m:.2f} | {mc} | "
            f"{r.in_clearance_volume_s:.2f} | {r.verdict} |"
        )
    cannot = [r for r in rows if r.verdict.startswith("HIT")]
    lines += ["", "## Where the aircraft cannot stay clear", ""]
    if not cannot:
        lines.append("None: no flight touched an obstacle.")
    for r in cannot:
        lines.append(
            f"- `{r.name}` ({r.fault}): {r.verdict}; {r.status}: {r.reason}; min clearance "
            f"{'-' if r.min_clearance_m is None else f'{r.min_clearance_m:.1f} m'}, "
            f"{r.in_clearance_volume_s:.2f} s inside a clearance volume."
        )
    warn = [r for r in rows if r.wind_check.startswith("WARNING")]
    if warn:
        lines += [
            "",
            "## Winds too strong for the plan's turns (detected before the flight)",
            "",
            "The pre-flight check warned for: "
            + ", ".join(f"`{r.name}` ({r.wind_check.split(': ', 1)[1]} deg)" for r in warn)
            + ". These plans' turns are ground circles (made in still air, or a gust on top "
            "of the planned wind): downwind they are flown wide; the table shows the cross-track "
            "error this costs and whether the clearance held. A plan made for the wind does not "
            "need the check (its turns are air-relative).",
        ]
    lines += ["", f"Wall time: {sum(r.wall_s for r in rows):.0f} s for {len(rows)} flights."]
    return "\n".join(lines) + "\n"


def faults_report(folder: Path, output: Path, *, quiet: bool = False) -> list[FaultRow]:
    """Fly every scenario in `folder`, write the markdown table to `output`, return the rows."""
    files = sorted(Path(folder).glob("*.yaml"))
    if not files:
        raise ValueError(f"no scenario files in {folder}")
    rows = []
    for f in files:
        scn = load_scenario(f)
        row, _ = fly_fault(scn)
        if not quiet:
            print(
                f"{row.name}: {row.status}, xtrack max {row.xtrack_max_m:.1f} m, min clearance "
                f"{row.min_clearance_m}, {row.verdict} ({row.wall_s:.1f} s)",
                flush=True,
            )
        rows.append(row)
    try:
        shown = str(Path(folder).resolve().relative_to(REPO))
    except ValueError:
        shown = str(folder)
    write_text(output, faults_markdown(rows, shown))
    return rows


def main(argv: list[str] | None = None) -> int:
    """`.venv/bin/python -m sim.studies.faults [FOLDER] [-o OUT]`; exit 2 on bad input (one
    line)."""
    from sim.errors import UserError

    ap = argparse.ArgumentParser(prog=".venv/bin/python -m sim.studies.faults", description=__doc__)
    ap.add_argument("folder", nargs="?", default=str(REPO / "scenarios" / "faults"))
    ap.add_argument("-o", "--output", default=str(REPO / "reports" / "faults.md"))
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)
    try:
        faults_report(Path(args.folder), Path(args.output), quiet=args.quiet)
    except (UserError, ValueError) as e:
        print(f"faults_report: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("faults_report: interrupted", file=sys.stderr)
        return 130
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
