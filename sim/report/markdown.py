"""The text of a run's report.md: planned against flown, timings, other metrics, figures.

The table puts the planned and the flown run side by side the way the thesis evaluates its
tours (000_1dbc527427ca7ccc, ch. 5): trajectory length (sec. 5.1-5.2), covered share of the area
(sec. 5.3, Fig. 5.7, here measured from the camera footprints by `sim.evaluate.coverage`), and
the path-following errors of the flight. Known metric keys become labelled rows in a fixed
order (`format_value` writes their values); the same metrics give the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

# Shown for a value that is missing (None or NaN).
MISSING = "–"

# Metric rows: key -> (label, format). format: "pct" (a 0..1 share shown in %), "int", "str",
# or the number of decimals. Rows come in this order; nested groups ("segments", "maneuvers")
# follow their key's overall row.
_ROWS: tuple[tuple[str, str, str | int], ...] = (
    ("status", "status", "str"),
    ("length_m", "length [m]", 1),
    ("length_2d_m", "length, ground-projected [m]", 1),
    ("duration_s", "duration [s]", 1),
    ("coverage", "coverage", "pct"),
    ("covered_area_m2", "covered area [m²]", 0),
    ("gap_area_m2", "gap area [m²]", 1),
    ("n_gaps", "gaps", "int"),
    ("n_frames", "camera frames", "int"),
    ("n_usable_frames", "usable camera frames", "int"),
    ("xtrack_rms_m", "cross-track error RMS [m]", 2),
    ("xtrack_max_m", "cross-track error max [m]", 2),
    ("alt_err_rms_m", "altitude error RMS [m]", 2),
    ("alt_err_max_m", "altitude error max [m]", 2),
    ("airspeed_err_rms_mps", "airspeed error RMS [m/s]", 2),
    ("min_clearance_m", "min clearance to obstacles [m]", 1),
)
_GROUPS = ("segments", "maneuvers")
# Top-level rows that are not the whole flight's: metrics.json's flown alt_err_rms_m is the
# covering segments' (`sim.evaluate.metrics`), the altitude the camera needs.
_TOP_LABELS = {"alt_err_rms_m": "altitude error RMS [m], covering segments only"}


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def format_value(value: Any, fmt: str | int | None = None) -> str:
    """A metric value as table text: None or NaN as "–", booleans as yes/no, a share in %, a
    number to `fmt` decimals (or, without `fmt`, to a precision that suits its size)."""
    if value is None:
        return MISSING
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, str):
        return _cell(value) if value else MISSING
    if isinstance(value, Sequence | np.ndarray):
        return ", ".join(format_value(v, fmt) for v in value) or MISSING
    try:
        v = float(value)
    except (TypeError, ValueError):
        return _cell(str(value))
    if math.isnan(v):
        return MISSING
    if math.isinf(v):
        return "∞" if v > 0 else "-∞"
    if fmt == "pct":
        return f"{100.0 * v:.2f} %"
    if fmt == "int" or (fmt is None and isinstance(value, int | np.integer)):
        return str(round(v))
    if isinstance(fmt, int):
        return f"{v:.{fmt}f}"
    a = abs(v)
    if a >= 100 or a == 0:
        return f"{v:.1f}"
    if a >= 1:
        return f"{v:.2f}"
    return f"{v:.3g}"


def _label(key: str) -> tuple[str, str | int | None]:
    group, _, leaf = key.rpartition(".")
    if not group and leaf in _TOP_LABELS:
        return _TOP_LABELS[leaf], 2
    for k, label, fmt in _ROWS:
        if k == leaf:
            return (f"{label}, {group}" if group else label), fmt
    return key, None


def _row_keys(cols: Sequence[dict[str, Any]]) -> list[str]:
    present = set().union(*(c.keys() for c in cols))
    keys: list[str] = []
    for k, _, _ in _ROWS:
        for full in (k, *(f"{g}.{k}" for g in _GROUPS)):
            if full in present:
                keys.append(full)
    other_groups = sorted(
        {f.rpartition(".")[0] for f in present if "." in f} - set(_GROUPS)
    )  # unknown groups of known leaves, after the known ones
    for g in other_groups:
        for k, _, _ in _ROWS:
            if f"{g}.{k}" in present:
                keys.append(f"{g}.{k}")
    keys += sorted(present - set(keys))
    return keys


def render_markdown(
    *,
    title: str,
    flight_status: str,
    metrics: Mapping[str, Any],
    figures: Sequence[tuple[str, str]] = (),
    no_figures: str | None = None,
) -> str:
    """The text of report.md: header, planned-against-flown table, timings and other metrics,
    then the figures (alt text, relative link), or without any, the line `no_figures` says
    under the Figures heading. `metrics` as described in `write_report`."""
    if not isinstance(metrics, Mapping):
        raise ValueError(f"metrics must be a dict, got {type(metrics).__name__}")
    for k in ("planned", "flown", "timings_s"):
        if k in metrics and not isinstance(metrics[k], Mapping):
            raise ValueError(f"metrics[{k!r}] must be a dict, got {type(metrics[k]).__name__}")
    planned = _flatten(metrics.get("planned", {}))
    flown = _flatten(metrics.get("flown", {}))
    head = " ".join(title.split())
    out = [f"# Run report: {head}", "", f"**Flight status:** {_cell(flight_status)}", ""]
    out += ["## Planned and flown", "", "| metric | planned | flown |", "|---|---:|---:|"]
    for key in _row_keys([planned, flown]):
        label, fmt = _label(key)
        out.append(
            f"| {_cell(label)} | {format_value(planned.get(key), fmt)} "
            f"| {format_value(flown.get(key), fmt)} |"
        )
    timings = _flatten(metrics.get("timings_s", {}))
    if timings:
        out += ["", "## Timings", "", "| stage | time [s] |", "|---|---:|"]
        out += [f"| {_cell(k)} | {format_value(timings[k], 2)} |" for k in timings]
    other = _flatten(
        {k: v for k, v in metrics.items() if k not in ("planned", "flown", "timings_s")}
    )
    if other:
        out += ["", "## Other", "", "| key | value |", "|---|---:|"]
        out += [f"| {_cell(k)} | {format_value(other[k])} |" for k in sorted(other)]
    if figures:
        out += ["", "## Figures"]
        for alt, name in figures:
            out += ["", f"### {alt}", "", f"![{alt}]({name})"]
    elif no_figures:
        out += ["", "## Figures", "", no_figures]
    return "\n".join(out) + "\n"


def above_band_summary(plan) -> str | None:
    """One line on where a plan over terrain loses its passes (`PlannedSegment.above_band`):
    above the camera's altitude band (the stretches more than `coverage_band_m` above the
    coverage altitude, the highest one named), or within it but pitched beyond the camera's
    tilt limit (the others); None where it never does."""
    hit = [(sg, st) for sg in plan.segments for st in sg.above_band]
    if not hit:
        return None
    total = sum(sg.length_m for sg in plan.segments)
    length = sum(b - a for _, (a, b, _e) in hit)
    band = plan.mission.options.coverage_band_m
    high = [(sg, st) for sg, st in hit if st[2] > band]
    parts = []
    if high:
        sg, (a, b, e) = max(high, key=lambda h: h[1][2])
        parts.append(
            f"{sum(q - p for _, (p, q, _e) in high):.0f} m above the camera's altitude band, "
            f"at most {e:.1f} m above the coverage altitude, on pass {sg.index} from {a:.0f} "
            f"to {b:.0f} m"
        )
    if len(high) < len(hit):
        tilted = length - sum(q - p for _, (p, q, _e) in high)
        parts.append(f"{tilted:.0f} m pitched beyond the camera's tilt limit (within the band)")
    n = len({id(s) for s, _ in hit})
    return (
        f"out of the camera's band or tilt on {n} of {len(plan.segments)} passes, "
        f"{length:.0f} m in all ({100 * length / total:.1f} % of the passes): "
        + "; ".join(parts)
        + " (plan.json: segments' above_band)"
    )
