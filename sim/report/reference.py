"""Thesis 5.5: the proposed method against the reference (Xu et al. 2014), planned and flown.

Figures like the thesis's 5.9-5.11 (000_1dbc527427ca7ccc, sec. 5.5) and a summary table from
the rows of the sweeps scenarios/thesis/5.5-*.yaml (written by
`.venv/bin/python -m sim.studies.reference_comparison`).
Rows are the sweep CSV's rows as dicts: "$a", "planner.method", "planned.coverage",
"flown.coverage", "flown.xtrack_rms_m", ... The figures come from `sim.report.figures`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sim.report.figures import new_figure, save_png

REFERENCE_COMPARISON_METHODS = ("thesis", "reference", "reference_loops")
_REF_STYLE = {
    "thesis": ("proposed (thesis)", "#1f5fbf"),
    "reference": ("reference, sharp corners", "#c0392b"),
    "reference_loops": ("reference with loops", "#e07b00"),
}
_REF_AREA_M2 = 250_000.0


def _ref_rows(rows: Sequence[Mapping[str, Any]], method: str) -> list[Mapping[str, Any]]:
    out = [r for r in rows if r.get("planner.method") == method and r.get("status") == "ok"]
    return sorted(out, key=lambda r: float(r["$a"]) ** 2 / _REF_AREA_M2)


def _num(v: Any) -> float:
    return float("nan") if v is None or v == "" else float(v)


def plot_reference_paths(
    rows: Sequence[Mapping[str, Any]],
    runs_folder: str | os.PathLike,
    path: str | os.PathLike,
    a_values: Sequence[float] = (500, 300),
) -> Path:
    """Figures 5.9 / 5.10: example paths of the methods, one row of panels per side a in
    `a_values`, one column per method: the field, the obstacles, the field the reference
    covers (reduced by the turning radius on its obstacle sides), the planned path and the
    flown track (the run's flight.mcap, or flight.npz). Each run is re-planned from its
    scenario.yaml."""
    from planner.methods.reference import reduced_field_xy
    from planner.plan import plan as make_plan
    from sim.scenario import load_scenario

    folder = Path(runs_folder)
    cols = REFERENCE_COMPARISON_METHODS
    fig = new_figure((4.2 * len(cols), 4.6 * len(a_values)))
    axes = fig.subplots(len(a_values), len(cols), squeeze=False)
    for i, a in enumerate(a_values):
        for j, method in enumerate(cols):
            ax = axes[i][j]
            hit = [r for r in rows if r.get("planner.method") == method and _num(r["$a"]) == a]
            if not hit:
                ax.set_axis_off()
                ax.set_title(f"a = {a:g} m, {method}: not run", fontsize=9)
                continue
            row = hit[0]
            run_dir = folder / str(row["run_id"])
            scn = load_scenario(run_dir / "scenario.yaml")
            p = make_plan(scn.mission)
            m = scn.mission
            xy = m.field_array()
            ring = np.vstack([xy, xy[:1]])
            ax.fill(ring[:, 0], ring[:, 1], color="#d8ecd0", zorder=0)
            ax.plot(ring[:, 0], ring[:, 1], color="#4a7f3a", lw=1.0, zorder=1)
            for ob in m.obstacles:
                o = np.asarray(ob.polygon_xy + ob.polygon_xy[:1])
                ax.fill(o[:, 0], o[:, 1], color="#8a6d4b", alpha=0.7, zorder=1)
            if method != "thesis" and m.obstacles:
                red = reduced_field_xy(m)
                rr = np.vstack([red, red[:1]])
                ax.plot(rr[:, 0], rr[:, 1], "k--", lw=0.8, label="reduced field")
            s = p.trajectory.sample(1.0)
            ax.plot(s.x_m, s.y_m, color="0.35", lw=0.7, label="planned")
            logs = [run_dir / n for n in ("flight.mcap", "flight.npz") if (run_dir / n).exists()]
            if logs:
                from sim.log.load import load_flight_log

                log = load_flight_log(logs[0])
                ax.plot(log.x_m, log.y_m, color=_REF_STYLE[method][1], lw=0.9, label="flown")
            cov_p, cov_f = _num(row.get("planned.coverage")), _num(row.get("flown.coverage"))
            ax.set_title(
                f"{_REF_STYLE[method][0]}, a = {a:g} m\n"
                f"coverage planned {100 * cov_p:.1f} %, flown {100 * cov_f:.1f} %",
                fontsize=9,
            )
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if i == 0 and j == len(cols) - 1:
                ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    save_png(fig, path)
    return Path(path)


def plot_reference_coverage(
    rows_by_setting: Mapping[str, Sequence[Mapping[str, Any]]], path: str | os.PathLike
) -> Path:
    """Figure 5.11 and more: per setting (a column each: "open", "obstacles"), the coverage
    against the side ratio a / b for every method, planned (dashed) and flown (solid); below,
    the flown cross-track RMS; and, with obstacles, the flown minimum clearance to them."""
    settings = list(rows_by_setting)
    fig = new_figure((6.0 * len(settings), 10.5))
    axes = fig.subplots(3, len(settings), squeeze=False, sharex="col")
    for j, name in enumerate(settings):
        rows = rows_by_setting[name]
        for method in REFERENCE_COMPARISON_METHODS:
            rs = _ref_rows(rows, method)
            if not rs:
                continue
            label, color = _REF_STYLE[method]
            ratio = np.array([_num(r["$a"]) ** 2 / _REF_AREA_M2 for r in rs])
            cp = np.array([_num(r.get("planned.coverage")) for r in rs]) * 100
            cf = np.array([_num(r.get("flown.coverage")) for r in rs]) * 100
            ax = axes[0][j]
            ax.plot(ratio, cp, "--", color=color, lw=1.0, label=f"{label}, planned")
            ax.plot(ratio, cf, "-", color=color, lw=1.4, marker=".", ms=4, label=f"{label}, flown")
            xt = np.array([_num(r.get("flown.xtrack_rms_m")) for r in rs])
            axes[1][j].plot(ratio, xt, "-", color=color, marker=".", ms=4, label=label)
            mc = np.array([_num(r.get("flown.min_clearance_m")) for r in rs])
            if np.isfinite(mc).any():
                axes[2][j].plot(ratio, mc, "-", color=color, marker=".", ms=4, label=label)
        axes[0][j].set_title(f"{name}: coverage of the field", fontsize=10)
        axes[0][j].set_ylabel("coverage [%]")
        axes[0][j].legend(fontsize=7, loc="best", framealpha=0.85)
        axes[1][j].set_ylabel("flown cross-track RMS [m]")
        axes[1][j].legend(fontsize=7)
        axes[2][j].set_ylabel("flown min clearance to obstacles [m]")
        axes[2][j].axhline(0.0, color="k", lw=0.8)
        axes[2][j].set_xlabel("side ratio a / b")
        if axes[2][j].get_legend_handles_labels()[0]:
            axes[2][j].legend(fontsize=7)
        else:
            axes[2][j].text(0.5, 0.5, "no obstacles", ha="center", transform=axes[2][j].transAxes)
        for k in range(3):
            axes[k][j].grid(alpha=0.3)
    save_png(fig, path)
    return Path(path)


def reference_summary_markdown(rows_by_setting: Mapping[str, Sequence[Mapping[str, Any]]]) -> str:
    """A markdown table per setting and method (means over the variants flown), and how often
    the proposed method's flown coverage beats each reference's on the same field."""

    def f(v: float, fmt: str = ".1f") -> str:
        return "–" if not math.isfinite(v) else format(v, fmt)

    out = [
        "| setting | method | runs ok | not completed | planned cov. % | flown cov. % "
        "| planned - flown pp (max) | planned length m | flown length m | xtrack RMS m "
        "| xtrack max m | min clearance m |",
        "|" + "---|" * 12,
    ]
    wins: list[str] = []
    for name, rows in rows_by_setting.items():
        by = {m: _ref_rows(rows, m) for m in REFERENCE_COMPARISON_METHODS}
        for method, rs in by.items():
            if not rs:
                continue

            def col(k: str, rs=rs) -> np.ndarray:
                return np.array([_num(r.get(k)) for r in rs])

            cp, cf = col("planned.coverage") * 100, col("flown.coverage") * 100
            d = cp - cf
            bad = sum(r.get("flown.status") != "completed" for r in rs)
            mc = col("flown.min_clearance_m")
            out.append(
                f"| {name} | {method} | {len(rs)} | {bad} | {f(np.mean(cp), '.2f')} "
                f"| {f(np.mean(cf), '.2f')} | {f(np.mean(d), '.2f')} ({f(np.max(d), '.2f')}) "
                f"| {f(np.mean(col('planned.length_m')), '.0f')} "
                f"| {f(np.mean(col('flown.length_m')), '.0f')} "
                f"| {f(np.mean(col('flown.xtrack_rms_m')))} "
                f"| {f(np.max(col('flown.xtrack_max_m')))} "
                f"| {f(np.nanmin(mc) if np.isfinite(mc).any() else math.nan)} |"
            )
        th = {_num(r["$a"]): r for r in by["thesis"]}
        for method in REFERENCE_COMPARISON_METHODS[1:]:
            for key in ("planned.coverage", "flown.coverage"):
                pairs = [
                    (_num(th[_num(r["$a"])].get(key)), _num(r.get(key)))
                    for r in by[method]
                    if _num(r["$a"]) in th
                ]
                if pairs:
                    n_win = sum(a > b for a, b in pairs)
                    wins.append(
                        f"- {name}, {key.split('.')[0]}: the proposed method covers more than "
                        f"{method} in {n_win} of {len(pairs)} variants"
                    )
    return "\n".join([*out, "", *wins]) + "\n"
