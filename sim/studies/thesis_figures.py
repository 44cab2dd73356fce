"""Figure hooks of the thesis's chapter 5 sweeps (000_1dbc527427ca7ccc.txt, sections 5.1 to 5.4):
a compact CSV and a PNG per experiment, drawn by `sim.report.sweeps.plot_panels`, copied to
``reports/thesis/`` when the sweep ran into its default output folder.

- `figures_5_1`: figures 5.3 and 5.4, tour length against a / b (even and odd segment counts).
- `figures_5_2`: figure 5.6, tour length against the minimum turn radius.
- `figures_5_3`: figure 5.7, covered fraction against obstacle height, with the closed form of
  section 4.4 (`sim.studies.thesis.covered_fraction_model`).
- `figures_5_4`: figure 5.8, the cost (length + k lost, eq. 4.7) of each direction against k.

`SWEEP_FIGURES` names them for the sweep files (``figures: thesis_5_1`` ...); the table of
handlers is built by `sim.studies.catalog`.
"""

from __future__ import annotations

import csv
import io
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from sim.atomic import write_text
from sim.studies.sweep.model import Figures
from sim.studies.thesis import (
    CLEARANCES_H_M,
    PENALTY_AREAS,
    REPORT_DIR,
    SWEEP_DIR,
    covered_fraction_model,
)

__all__ = ["SWEEP_FIGURES", "figures_5_1", "figures_5_2", "figures_5_3", "figures_5_4"]


# --------------------------------------------------------------------------------------------
# Figure hooks: a compact CSV and a PNG per experiment, copied to reports/thesis/ when the sweep
# ran into its default output folder (scenarios/thesis/runs/<stem>/)

_CSV_BASE = ("run_id", "status", "variant", "a_m", "b_m", "turn_radius_m")
_CSV_TAIL = (
    "obstacle_height_m",
    "clearance_h_m",
    "clearance_v_m",
    "penalty_k",
    "n_segments",
    "length_m",
    "segments_length_m",
    "maneuvers_length_m",
    "covered_fraction",
    "cost_m",
    "direction_deg",
)


def _ok(rows: Sequence[dict]) -> list[dict]:
    return [r for r in rows if r.get("status") == "ok"]


def _compact_csv(rows: Sequence[dict]) -> str:
    extra = sorted({k for r in rows for k in r if k.startswith("dir") and k[3:4].isdigit()})
    cols = [*_CSV_BASE, *_CSV_TAIL, *extra]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c)
            if isinstance(v, float):
                v = f"{v:.6g}" if c in ("a_m", "b_m") else f"{v:.10g}"
            cells.append("" if v is None else v)
        w.writerow(cells)
    return buf.getvalue()


def _publish(stem: str, rows: Sequence[dict], outdir: Path, draw: Callable[[Path], None]):
    outdir = Path(outdir)
    csv_path, png_path = outdir / f"{stem}.csv", outdir / f"{stem}.png"
    write_text(csv_path, _compact_csv(rows))
    draw(png_path)
    paths = [csv_path, png_path]
    if outdir.resolve() == (SWEEP_DIR / "runs" / stem).resolve():
        REPORT_DIR.mkdir(parents=True, exist_ok=True)
        for p in (csv_path, png_path):
            tmp = REPORT_DIR / f".{p.name}.tmp"
            shutil.copyfile(p, tmp)
            tmp.replace(REPORT_DIR / p.name)
            paths.append(REPORT_DIR / p.name)
    return paths


def _col(rows: Sequence[dict], key: str) -> np.ndarray:
    return np.array([float(r[key]) for r in rows])


def figures_5_1(rows: Sequence[dict], outdir: Path) -> list[Path]:
    """Figures 5.3 (even segment counts) and 5.4 (odd): tour length against a / b, beside and
    across, with the maneuvers' share."""
    from sim.report.sweeps import plot_panels

    ok = _ok(rows)
    panels = []
    for parity, fig in (("even", "5.3"), ("odd", "5.4")):
        for variant, what in (
            ("beside", "obstacles beside"),
            ("across", "obstacles across"),
        ):
            sel = [
                r
                for r in ok
                if r["variant"] == variant and (r["n_segments"] % 2 == 0) == (parity == "even")
            ]
            sel.sort(key=lambda r: r["a_m"] / r["b_m"])
            ratio = [r["a_m"] / r["b_m"] for r in sel]
            panels.append(
                {
                    "title": f"fig. {fig}: {parity} segment count, {what}",
                    "series": [
                        {
                            "x": ratio,
                            "y": [r["length_m"] / 1e3 for r in sel],
                            "label": "total",
                            "kind": "points",
                        },
                        {
                            "x": ratio,
                            "y": [r["maneuvers_length_m"] / 1e3 for r in sel],
                            "label": "maneuvers",
                            "kind": "points",
                            "marker": ".",
                        },
                    ],
                }
            )

    def draw(path: Path) -> None:
        plot_panels(
            path,
            panels,
            xlabel="a / b",
            ylabel="length (km)",
            title="Thesis 5.1: 0.25 km^2 rectangles, a = 500 .. 101 m, b = 250000 / a",
        )

    return _publish("5.1-shape", ok, outdir, draw)


def figures_5_2(rows: Sequence[dict], outdir: Path) -> list[Path]:
    """Figure 5.6: tour length against the minimum turn radius, beside and across."""
    from sim.report.sweeps import plot_panels

    ok = _ok(rows)
    panels = []
    for variant, what in (
        ("beside", "obstacles beside"),
        ("across", "obstacles across"),
    ):
        sel = sorted((r for r in ok if r["variant"] == variant), key=lambda r: r["turn_radius_m"])
        panels.append(
            {
                "title": f"fig. 5.6: {what}",
                "series": [
                    {
                        "x": _col(sel, "turn_radius_m"),
                        "y": _col(sel, "length_m") / 1e3,
                        "label": "total",
                        "marker": ".",
                    },
                    {
                        "x": _col(sel, "turn_radius_m"),
                        "y": _col(sel, "maneuvers_length_m") / 1e3,
                        "label": "maneuvers",
                        "marker": ".",
                    },
                ],
            }
        )

    def draw(path: Path) -> None:
        plot_panels(
            path,
            panels,
            xlabel="minimum turn radius (m)",
            ylabel="length (km)",
            title="Thesis 5.2: 500 m x 500 m square, radius 20 .. 100 m",
        )

    return _publish("5.2-radius", ok, outdir, draw)


def figures_5_3(rows: Sequence[dict], outdir: Path) -> list[Path]:
    """Figure 5.7: covered fraction against obstacle height, with the closed forms and the
    line the thesis's text describes (full until 5 m, zero near 334 m)."""
    from sim.report.sweeps import plot_panels

    ok = _ok(rows)
    h = np.arange(0.0, 400.0 + 1e-9, 1.0)
    panels = []
    for c in CLEARANCES_H_M:
        sel = sorted(
            (r for r in ok if r["clearance_h_m"] == c), key=lambda r: r["obstacle_height_m"]
        )
        if not sel:
            continue
        cv = float(sel[0]["clearance_v_m"])
        both = covered_fraction_model(h, 500.0, ends=2, clearance_v_m=cv, clearance_h_m=c)
        one = covered_fraction_model(h, 500.0, ends=1, clearance_v_m=cv, clearance_h_m=c)
        thesis = np.clip(1.0 - (h - 5.0) / (334.0 - 5.0), 0.0, 1.0)
        panels.append(
            {
                "title": f"fig. 5.7: horizontal clearance {c:g} m, vertical {cv:g} m",
                "ylim": (-0.02, 1.02),
                "series": [
                    {
                        "x": _col(sel, "obstacle_height_m"),
                        "y": _col(sel, "covered_fraction"),
                        "label": "planned (ours)",
                        "kind": "points",
                    },
                    {"x": h, "y": both, "label": "climb and descent (2 ends)", "color": "C1"},
                    {"x": h, "y": one, "label": "one end only", "color": "C2", "linestyle": "--"},
                    {
                        "x": h,
                        "y": thesis,
                        "label": "thesis text: 5 m .. 334 m",
                        "color": "k",
                        "linestyle": ":",
                    },
                ],
            }
        )

    def draw(path: Path) -> None:
        plot_panels(
            path,
            panels,
            xlabel="obstacle height (m)",
            ylabel="covered fraction",
            title="Thesis 5.3: 475 m x 500 m field, obstacles 5 m across the pass ends",
        )

    return _publish("5.3-height", ok, outdir, draw)


def figures_5_4(rows: Sequence[dict], outdir: Path) -> list[Path]:
    """Figure 5.8: cost (length + k lost) of each edge direction against k, the chosen one
    marked, per area and horizontal clearance."""
    from sim.report.sweeps import plot_panels

    ok = _ok(rows)
    panels = []
    for label, a, b in PENALTY_AREAS:
        for c in CLEARANCES_H_M:
            sel = sorted(
                (r for r in ok if r["a_m"] == a and r["b_m"] == b and r["clearance_h_m"] == c),
                key=lambda r: r["penalty_k"],
            )
            if not sel:
                continue
            k = _col(sel, "penalty_k")
            series = []
            n_dir = (
                max(
                    int(s[3:].split("_")[0])
                    for r in sel
                    for s in r
                    if s.startswith("dir") and s[3:4].isdigit()
                )
                + 1
            )
            for i in range(n_dir):
                deg = float(sel[0][f"dir{i}_deg"])
                n = int(sel[0][f"dir{i}_n_segments"])
                cov = float(sel[0][f"dir{i}_covered_fraction"])
                series.append(
                    {
                        "x": k,
                        "y": _col(sel, f"dir{i}_cost_m") / 1e3,
                        "label": f"{deg:.0f} deg ({n} passes, {100 * cov:.1f} %): length + k lost",
                        "color": f"C{i}",
                    }
                )
                series.append(
                    {
                        "x": k,
                        "y": _col(sel, f"dir{i}_length_m") / 1e3,
                        "label": f"{deg:.0f} deg: length",
                        "color": f"C{i}",
                        "linestyle": ":",
                    }
                )
            series.append(
                {
                    "x": k,
                    "y": _col(sel, "cost_m") / 1e3,
                    "label": "chosen",
                    "kind": "points",
                    "color": "k",
                    "marker": "x",
                }
            )
            panels.append(
                {
                    "title": f"fig. 5.8: {label} {a:g} m x {b:g} m, clearance_h {c:g} m",
                    "series": series,
                }
            )

    def draw(path: Path) -> None:
        plot_panels(
            path,
            panels,
            xlabel="penalty constant k",
            ylabel="km",
            title="Thesis 5.4: direction: edges, 20 m obstacles across the dominant passes",
        )

    return _publish("5.4-penalty", ok, outdir, draw)


# The figure hooks by the name a sweep file gives them (``figures:``).
SWEEP_FIGURES: dict[str, Figures] = {
    "thesis_5_1": figures_5_1,
    "thesis_5_2": figures_5_2,
    "thesis_5_3": figures_5_3,
    "thesis_5_4": figures_5_4,
}
