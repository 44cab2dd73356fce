"""The mission-mode report: the exported mission flown as ArduPlane flies it, set beside the
harness's flight of the same plan (`sim.mission_mode`).

report.md is the run report of the mission flight (`sim.report.run_report.write_report`: its top
view, altitude and error figures) followed by a section "Mission against harness": a table of
both flights (coverage, largest distance from the planned path, the errors on the passes and in
the turns, clearance, bank, duration, photos), the top view of both tracks over the plan with
the mission's photos (mission_vs_harness.png), and the distance from the planned path along the
tour for both (mission_errors.png). Deterministic: same inputs, same bytes.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from planner.result import CoveragePlan
from sim.atomic import write_text
from sim.log.flightlog import FlightLog
from sim.report.figures import new_figure, save_png
from sim.report.run_report import write_report

COMPARE_PNG = "mission_vs_harness.png"
ERRORS_PNG = "mission_errors.png"
_HARNESS = "#1f77b4"
_MISSION = "#d62728"


def plot_mission_vs_harness(
    plan: CoveragePlan, harness: FlightLog, mission: FlightLog, path: str | os.PathLike
) -> None:
    """Top view: field, obstacles, planned track (dashed), both flown tracks, the photos."""
    fig = new_figure((7.5, 7.0))
    ax = fig.add_subplot()
    xy = plan.mission.field_array()
    ring = np.vstack([xy, xy[:1]])
    ax.fill(ring[:, 0], ring[:, 1], color="#e4f1de", zorder=0)
    ax.plot(ring[:, 0], ring[:, 1], color="#4a7f3a", lw=1.2, label="field")
    for i, ob in enumerate(plan.mission.obstacles):
        o = np.asarray((*ob.polygon_xy, ob.polygon_xy[0]), dtype=float)
        ax.fill(o[:, 0], o[:, 1], color="#8a6d4b", alpha=0.8, label="obstacle" if i == 0 else None)
    smp = plan.trajectory.sample(1.0)
    ax.plot(harness.x_m, harness.y_m, color=_HARNESS, lw=1.0, label="harness (path follower)")
    ax.plot(mission.x_m, mission.y_m, color=_MISSION, lw=1.0, label="mission (ArduPlane AUTO)")
    ax.plot(smp.x_m, smp.y_m, color="k", lw=0.7, ls=(0, (4, 2)), label="planned")
    photos = np.asarray(mission.meta.get("photos") or [], dtype=float).reshape(-1, 3)
    if len(photos):
        ax.plot(photos[:, 1], photos[:, 2], ".", ms=2.0, color="#ff9900", label="mission photos")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(alpha=0.25)
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title("The exported mission flown as ArduPlane flies it, and the harness's flight")
    save_png(fig, path)


def plot_mission_errors(harness: FlightLog, mission: FlightLog, path: str | os.PathLike) -> None:
    """|distance from the planned path| along the tour, both flights."""
    fig = new_figure((8.0, 3.2))
    ax = fig.add_subplot()
    for log, color, label in ((harness, _HARNESS, "harness"), (mission, _MISSION, "mission")):
        ax.plot(log.along_track_m, np.abs(log.xtrack_m), color=color, lw=0.8, label=label)
    ax.set_xlabel("distance along the plan [m]")
    ax.set_ylabel("|cross-track| [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_png(fig, path)


def _fmt(v: Any, unit: str = "", pct: bool = False) -> str:
    if v is None:
        return "–"
    if pct:
        return f"{100.0 * float(v):.2f} %"
    return f"{float(v):.2f}{unit}"


ROWS: tuple[tuple[str, tuple[str, ...], str, bool], ...] = (
    ("flown coverage", ("coverage",), "", True),
    ("largest distance from the planned path", ("xtrack_max_m",), " m", False),
    ("cross-track RMS", ("xtrack_rms_m",), " m", False),
    ("cross-track RMS on the passes", ("segments", "xtrack_rms_m"), " m", False),
    ("largest on the passes", ("segments", "xtrack_max_m"), " m", False),
    ("cross-track RMS in the turns", ("maneuvers", "xtrack_rms_m"), " m", False),
    ("altitude error RMS on the passes", ("segments", "alt_err_rms_m"), " m", False),
    ("smallest clearance to an obstacle", ("min_clearance_m",), " m", False),
    ("largest bank", ("bank_max_deg",), " deg", False),
    ("duration", ("duration_s",), " s", False),
)


def _get(d: Mapping[str, Any], keys: tuple[str, ...]) -> Any:
    for k in keys:
        if not isinstance(d, Mapping):
            return None
        d = d.get(k)
    return d


def comparison_markdown(metrics: Mapping[str, Any]) -> str:
    """The "Mission against harness" section of report.md."""
    h, m = metrics.get("harness", {}), metrics.get("flown", {})
    mi = metrics.get("mission", {})
    lines = [
        "## Mission against harness",
        "",
        "The same plan flown twice: by the harness's path follower (curvature feed-forward on "
        "the planned arcs) and as the exported mission, with ArduPlane's waypoint navigation "
        f"and the exported `.param` ({mi.get('items', '–')} mission items, "
        f"{mi.get('photos', '–')} photos taken by its camera commands).",
        "",
        "| | harness | mission |",
        "|---|---|---|",
    ]
    for label, keys, unit, pct in ROWS:
        lines.append(
            f"| {label} | {_fmt(_get(h, keys), unit, pct)} | {_fmt(_get(m, keys), unit, pct)} |"
        )
    lines.append(f"| status | {h.get('status', '–')} | {m.get('status', '–')} |")
    params = mi.get("params") or {}
    if params:
        shown = ", ".join(f"{k} {v:g}" for k, v in params.items() if k.startswith(("NAVL1", "WP_")))
        lines += [
            "",
            f"Navigation flown: {shown}; planned with a {mi.get('turn_radius_m', 0):g} m "
            f"turn radius and a {mi.get('run_in_m', 0):g} m run-in.",
        ]
    learning = mi.get("learning") or {}
    if learning.get("flights"):
        chosen = learning.get("chosen")
        flights = ", ".join(
            f"{f['xtrack_max_m']:.1f} m" + (" (kept)" if f["flight"] == chosen else "")
            for f in learning["flights"]
        )
        lines += [
            "",
            "Learned turns (docs/mission.md): the maneuvers' waypoints offset from the error of "
            f"the flight before; largest distance from the plan per flight: {flights}. "
            "mission.plan is the kept flight's.",
        ]
    lines += [
        "",
        f"![Both tracks over the plan]({COMPARE_PNG})",
        "",
        f"![Distance from the planned path]({ERRORS_PNG})",
        "",
    ]
    return "\n".join(lines)


def write_mission_report(
    outdir: str | os.PathLike,
    title: str,
    plan: CoveragePlan,
    harness_log: FlightLog,
    mission_log: FlightLog,
    run_harness,
    run_mission,
    metrics: Mapping[str, Any],
) -> Path:
    """report.md and its figures for a mission-mode run (module docstring)."""
    out = Path(outdir)
    path = write_report(
        out,
        title=f"{title} (mission mode)",
        plan=plan,
        log=mission_log,
        planned_cov=run_mission.planned,
        flown_cov=run_mission.flown,
        metrics={k: metrics[k] for k in ("planned", "flown") if k in metrics},
        flight_status=str(metrics.get("flown", {}).get("status", "")),
    )
    plot_mission_vs_harness(plan, harness_log, mission_log, out / COMPARE_PNG)
    plot_mission_errors(harness_log, mission_log, out / ERRORS_PNG)
    text = path.read_text(encoding="utf-8").rstrip("\n") + "\n\n" + comparison_markdown(metrics)
    write_text(path, text)
    return path
