"""Figures of the thesis's chapter 5 sweeps: panels of series, and the headland sweep.

`plot_panels` draws line and point series in a grid of panels, one PNG (the thesis's figures
5.3 to 5.8, for `sim.studies.thesis`). `plot_headland_sweep` draws the thesis 5.3 obstacle-height
sweep, with and without headland turns (planner.methods.headland, `sim.studies.headland_sweep`),
against the thesis's figure 5.7: full coverage up to ~5 m obstacles, falling linearly to zero
near 334 m (000_1dbc527427ca7ccc, sec. 5.3). The figures come from `sim.report.figures`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sim.report.figures import new_figure, save_png


def plot_panels(
    path: str | os.PathLike,
    panels: Sequence[Mapping[str, Any]],
    *,
    xlabel: str,
    ylabel: str,
    title: str = "",
    ncols: int = 2,
) -> None:
    """Line and point series in a grid of panels, one PNG (the thesis's figures 5.3 to 5.8).

    Each panel is a mapping: ``title`` (str) and ``series``, a list of mappings with ``x`` and
    ``y`` (equal-length sequences), ``label`` (str, optional), ``kind`` ("line", "points" or
    "step"; default "line"), and optional matplotlib ``color``, ``linestyle``, ``marker``.
    Optional panel keys ``xlabel``, ``ylabel``, ``ylim`` (a pair) override the shared ones.
    """
    if not panels:
        raise ValueError("plot_panels needs at least one panel")
    if ncols < 1:
        raise ValueError(f"ncols must be >= 1, got {ncols}")
    ncols = min(ncols, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    fig = new_figure((4.6 * ncols, 3.4 * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for i, panel in enumerate(panels):
        ax = axes[i // ncols][i % ncols]
        for s in panel.get("series", ()):
            x = np.asarray(s["x"], dtype=float)
            y = np.asarray(s["y"], dtype=float)
            if x.shape != y.shape:
                raise ValueError(f"series {s.get('label', '')!r}: x and y differ in length")
            kind = s.get("kind", "line")
            style = {k: s[k] for k in ("color", "linestyle", "marker") if k in s}
            if kind == "points":
                style.setdefault("marker", "o")
                ax.plot(x, y, linestyle="none", markersize=3, label=s.get("label"), **style)
            elif kind == "step":
                ax.step(x, y, where="mid", label=s.get("label"), **style)
            elif kind == "line":
                ax.plot(x, y, linewidth=1.2, label=s.get("label"), **style)
            else:
                raise ValueError(f"series kind must be line, points or step, got {kind!r}")
        ax.set_title(panel.get("title", ""), fontsize=9)
        ax.set_xlabel(panel.get("xlabel", xlabel))
        ax.set_ylabel(panel.get("ylabel", ylabel))
        if "ylim" in panel:
            ax.set_ylim(*panel["ylim"])
        ax.grid(True, alpha=0.3)
        if any(s.get("label") for s in panel.get("series", ())):
            ax.legend(fontsize=7)
    for j in range(len(panels), nrows * ncols):
        axes[j // ncols][j % ncols].set_visible(False)
    if title:
        fig.suptitle(title, fontsize=10)
    save_png(fig, path)


# The thesis's figure 5.7, as its text describes it: (obstacle height m, coverage).
THESIS_FIG_5_7 = ((0.0, 1.0), (5.0, 1.0), (334.0, 0.0), (400.0, 0.0))


def plot_headland_sweep(rows: Mapping[str, Sequence[Mapping[str, Any]]], path) -> None:
    """Coverage against obstacle height: the thesis's curve, our `never` and `auto` plans
    (camera-evaluated planned coverage) and the flown coverage, for 2 and 4 blocked sides.

    rows: {"plan": [{height_m, sides, mode, planned_coverage, ...}], "fly": [{height_m, sides,
    wind_mps, flown_coverage, ...}]} as written by `sim.studies.headland_sweep`.
    """
    if "plan" not in rows:
        raise ValueError("rows needs a 'plan' list")
    fig = new_figure((11.0, 4.4))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, sides in zip(axes, (2, 4), strict=True):
        tx, ty = zip(*THESIS_FIG_5_7, strict=True)
        ax.plot(tx, np.array(ty) * 100, color="#999999", lw=2.5, label="thesis fig. 5.7")
        for mode, color, label in (
            ("never", "#d95f02", "thesis method (ours), planned"),
            ("auto", "#1b9e77", "headlands auto, planned"),
        ):
            pts = sorted(
                (r["height_m"], r["planned_coverage"])
                for r in rows["plan"]
                if r["sides"] == sides and r["mode"] == mode
            )
            if pts:
                x, y = zip(*pts, strict=True)
                ax.plot(x, np.array(y) * 100, "o-", color=color, ms=4, label=label)
        for wind, marker in ((0.0, "s"), (5.0, "^")):
            pts = sorted(
                (r["height_m"], r["flown_coverage"])
                for r in rows.get("fly", ())
                if r["sides"] == sides and r["wind_mps"] == wind and r["flown_coverage"] is not None
            )
            if pts:
                x, y = zip(*pts, strict=True)
                ax.plot(
                    x,
                    np.array(y) * 100,
                    marker,
                    color="#111111",
                    ms=6,
                    mfc="none",
                    label=f"headlands auto, flown ({wind:g} m/s wind)",
                )
        ax.set_title(
            "obstacles beyond both ends of the passes" if sides == 2 else "enclosed on 4 sides"
        )
        ax.set_xlabel("obstacle height [m]")
        ax.grid(alpha=0.3)
        ax.set_ylim(-3, 103)
    axes[0].set_ylabel("coverage of the field [%]")
    axes[1].legend(loc="lower left", fontsize=8)
    save_png(fig, path)


# Thesis 5.5: the proposed method against the reference (Xu et al. 2014), planned and flown.
# Figures like the thesis's 5.9-5.11 from the rows of the sweeps scenarios/thesis/5.5-*.yaml
