"""Write the report of a run: report.md, next to its three figures when they are asked for.

The report puts the planned and the flown run side by side the way the thesis evaluates its
tours (000_1dbc527427ca7ccc, ch. 5; see `sim.report.markdown` and `sim.report.figures`):
`write_report` draws the top view, the altitude profile and the path-following errors (with
`figures`: `skysweep run --figures`, `skysweep figures`; a second of matplotlib, so not by
default), fills in the metrics the caller did not give from the plan, the log and the coverage
results, and writes report.md. Every file is written atomically (`sim.atomic`) and the same
inputs give the same bytes.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.atomic import write_text
from sim.log.flightlog import FlightLog
from sim.report.figures import plot_altitude_profile, plot_errors, plot_top_view
from sim.report.markdown import render_markdown

if TYPE_CHECKING:  # annotations only: the report needs only its shape
    from planner.result import CoveragePlan
    from sim.evaluate.coverage import CoverageResult

# Figure file names written by `write_report`, next to report.md.
TOP_VIEW_PNG = "top_view.png"
ALTITUDE_PNG = "altitude.png"
ERRORS_PNG = "errors.png"
REPORT_MD = "report.md"
FIGURES = (
    ("Top view: flown coverage, gaps and tracks", TOP_VIEW_PNG),
    ("Altitude profile and obstacle tops", ALTITUDE_PNG),
    ("Path-following errors", ERRORS_PNG),
)
# report.md's Figures section when they were not drawn: how to get them
NO_FIGURES = (
    "Not drawn (a second of matplotlib a run): `skysweep figures` on this run's folder draws "
    "them from its plan.json and flight.mcap, `skysweep run --figures` with the run."
)


def _defaults(
    plan: CoveragePlan,
    log: FlightLog,
    planned_cov: CoverageResult | None,
    flown_cov: CoverageResult | None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Values the report can take from its inputs when `metrics` does not give them."""
    planned: dict[str, Any] = {"length_m": plan.length_m}
    flown: dict[str, Any] = {}
    for d, cov in ((planned, planned_cov), (flown, flown_cov)):
        if cov is not None:
            d.update(
                coverage=cov.coverage,
                gap_area_m2=cov.gap_area_m2,
                n_gaps=len(cov.gaps),
                n_usable_frames=cov.n_usable_frames,
            )
    if len(log) > 1:
        flown["duration_s"] = float(log.t_s[-1] - log.t_s[0])
        steps = np.hypot(np.hypot(np.diff(log.x_m), np.diff(log.y_m)), np.diff(log.z_m))
        flown["length_m"] = float(np.nansum(steps))
    return planned, flown


def write_report(
    outdir: str | os.PathLike,
    *,
    title: str,
    plan: CoveragePlan,
    log: FlightLog,
    planned_cov: CoverageResult | None,
    flown_cov: CoverageResult | None,
    metrics: Mapping[str, Any],
    flight_status: str,
    figures: bool = True,
) -> Path:
    """Write the run report into `outdir` (created if missing): report.md, and with `figures`
    top_view.png, altitude.png and errors.png, which it then links (without, it says how to
    draw them: `NO_FIGURES`); return the path of report.md.

    `metrics` is a nested dict {"planned": {...}, "flown": {...}, "timings_s": {...}, ...}:
    known keys (length_m, coverage as a 0..1 share, gap_area_m2, xtrack_rms_m, xtrack_max_m,
    alt_err_rms_m, min_clearance_m, duration_s, ... and the same under "segments" and
    "maneuvers") become labelled rows of the planned-against-flown table, unknown keys rows
    named by their key; any other top-level entry goes to an "Other" table. Values missing
    from `metrics` are taken from the plan, the log and the coverage results where they hold
    them (length, duration, coverage, gap area, frames); what is still missing shows "–".
    Deterministic: the same inputs give the same bytes of report.md (and of the PNGs).
    """
    if not isinstance(metrics, Mapping):
        raise ValueError(f"metrics must be a dict, got {type(metrics).__name__}")
    out = Path(outdir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"outdir {str(out)!r} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    if figures:
        plot_top_view(
            plan, log, flown_cov, out / TOP_VIEW_PNG, planned_cov=planned_cov, title=title
        )
        plot_altitude_profile(plan, log, out / ALTITUDE_PNG)
        plot_errors(log, out / ERRORS_PNG, plan=plan)

    d_planned, d_flown = _defaults(plan, log, planned_cov, flown_cov)
    merged = dict(metrics)
    for key, d in (("planned", d_planned), ("flown", d_flown)):
        given = metrics.get(key, {})
        if not isinstance(given, Mapping):
            raise ValueError(f"metrics[{key!r}] must be a dict, got {type(given).__name__}")
        merged[key] = {**d, **given}
    text = render_markdown(
        title=title,
        flight_status=flight_status,
        metrics=merged,
        figures=FIGURES if figures else (),
        no_figures=None if figures else NO_FIGURES,
    )
    path = out / REPORT_MD
    write_text(path, text)
    return path
