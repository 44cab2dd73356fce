"""Figures of a run: the plan, the top view of what was covered, the altitude profile, errors.

The figures put the planned and the flown run side by side the way the thesis evaluates its
tours (000_1dbc527427ca7ccc, ch. 5): trajectory length (sec. 5.1-5.2), covered share of the area
(sec. 5.3, Fig. 5.7, here measured from the camera footprints by `sim.evaluate.coverage` rather
than from the eq. 3.1 cover radius) and the climbs over the surrounding obstacles (sec. 4.3-4.4),
plus the path-following errors of the flight.

This is the only module of the project that imports matplotlib; it does so lazily (inside the
plotting functions, Agg backend) so nothing else pays for it. `new_figure` and `save_png` are
the figure and PNG writer of every report figure (`sim.report.sweeps`,
`sim.report.reference`): PNGs are written atomically (`sim.atomic`) and carry no date or
software metadata, so the same inputs give the same bytes.

Units: metres, seconds, radians inside; the figures show degrees where a person reads angles.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from shapely.geometry import Polygon

from sim.atomic import write_bytes
from sim.log.flightlog import FlightLog
from sim.report.markdown import MISSING
from sim.report.tracks import (
    drawn_obstacles,
    keep_out_holes,
    maneuver_mask,
    obstacle_top_under_m,
    true_runs,
)
from sim.testhooks import pause_at

if TYPE_CHECKING:  # annotations only: the figures need only its shape
    from planner.mission import Mission, Obstacle
    from planner.result import CoveragePlan
    from sim.evaluate.coverage import CoverageResult

_DPI = 110
# RGBA of the uncovered field cells in the top view.
GAP_RGBA = (228, 26, 28, 255)
_GAP_EDGE = "#7a0000"
_OBSTACLE = "#8a6d4b"
_PLANNED = "#d01c8b"
_FLOWN = "#111111"
_FIELD_EDGE = "#2f6b1f"
_KEEP_OUT = "#3c78b4"
# Sampling step of the planned trajectory in the figures.
_PLAN_STEP_M = 1.0

pause_at("import-figures")  # while this module is being imported (tests of sim.interrupts)


def load_pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use. The commands that draw
    call it before their interruptible part (`sim.cli`): an import is where a signal must wait
    (`sim.interrupts`), so none is left to the middle of a run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def new_figure(figsize: tuple[float, float]):
    """A pyplot-free Figure (no global state, no backend switch needed to save a PNG)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def save_png(fig, path: str | os.PathLike) -> None:
    """Write `fig` as a PNG (atomically) with no date or software metadata, so that the same
    figure gives the same bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI, metadata={"Software": None})
    write_bytes(path, buf.getvalue())


def _draw_field(ax, plan: CoveragePlan) -> None:
    xy = plan.mission.field_array()
    ring = np.vstack([xy, xy[:1]])
    ax.fill(ring[:, 0], ring[:, 1], color="#d8ecd0", zorder=0, label="field")
    ax.plot(ring[:, 0], ring[:, 1], color="#4a7f3a", lw=1.2, zorder=1)
    _draw_keep_out(ax, plan.mission, [])
    for i, ob in enumerate(drawn_obstacles(plan.mission)):
        o = np.asarray((*ob.polygon_xy, ob.polygon_xy[0]))
        ax.fill(
            o[:, 0],
            o[:, 1],
            color="#8a6d4b",
            alpha=0.7,
            zorder=1,
            label="obstacle" if i == 0 else None,
        )
        c = o[:-1].mean(axis=0)
        ax.annotate(f"{ob.name or 'obstacle'} {ob.height_m:g} m", c, fontsize=7, ha="center")


def _draw_keep_out(ax, mission: Mission, handles: list) -> None:
    """The keep-out holes (a pond): blue, hatched, each labelled with its name."""
    from matplotlib.patches import Patch

    holes = keep_out_holes(mission)
    for i, h in enumerate(holes):
        o = np.asarray((*h.polygon_xy, h.polygon_xy[0]), dtype=float)
        label = "keep-out zone" if i == 0 else None  # for the plan's ax.legend
        ax.fill(o[:, 0], o[:, 1], fc="#cfe3f5", ec=_KEEP_OUT, hatch="\\\\", zorder=2, label=label)
        c = o[:-1].mean(axis=0)
        ax.annotate(h.name or "keep-out", c, fontsize=7, ha="center", color="#1d4f80", zorder=7)
    if holes:
        handles.append(Patch(fc="#cfe3f5", ec=_KEEP_OUT, hatch="\\\\", label="keep-out zone"))


def plot_plan(plan: CoveragePlan, path: str | os.PathLike) -> None:
    """Top view: field, obstacles, covering segments, maneuvers, start, direction arrow."""
    pause_at("plot-plan")
    plt = load_pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    _draw_field(ax, plan)
    s = plan.trajectory.sample(1.0)
    man = np.array([plan.trajectory.primitives[i].kind == "maneuver" for i in s.primitive])
    mx = np.where(man, s.x_m, np.nan)
    my = np.where(man, s.y_m, np.nan)
    ax.plot(mx, my, color="#1f5fbf", lw=0.9, label="maneuvers")
    lifted = man & (s.z_m > plan.mission.coverage_alt_m + 0.5)
    if lifted.any():
        ax.plot(
            np.where(lifted, s.x_m, np.nan),
            np.where(lifted, s.y_m, np.nan),
            color="#e07b00",
            lw=1.6,
            label="lifted (above coverage altitude)",
        )
    for k, seg in enumerate(plan.segments):
        a, b = seg.start_xyz, seg.end_xyz
        ax.plot(
            [a[0], b[0]],
            [a[1], b[1]],
            color="#c0392b",
            lw=1.4,
            label="covering segments" if k == 0 else None,
        )
    x0, y0 = s.x_m[0], s.y_m[0]
    ax.plot([x0], [y0], "k^", ms=9, label="start")
    xy = plan.mission.field_array()
    c = xy.mean(axis=0)
    span = float(np.ptp(xy, axis=0).max())
    d = 0.15 * span * np.array([math.cos(plan.yaw_rad), math.sin(plan.yaw_rad)])
    ax.annotate("", c + d, c - d, arrowprops={"arrowstyle": "->", "lw": 2.0, "color": "k"})
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title(
        f"{len(plan.segments)} segments at {math.degrees(plan.yaw_rad):.1f}°, "
        f"length {plan.length_m:.1f} m ({plan.solver.name}, {plan.solver.chosen})"
    )
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)


# --------------------------------------------------------------------------- top view


def _coverage_image(cov: CoverageResult, cmap, norm) -> np.ndarray:
    """RGBA uint8 (ny, nx): covered cells by count, gap cells red, outside the field clear."""
    count = np.asarray(cov.count)
    in_field = np.asarray(cov.in_field, dtype=bool)
    img = np.zeros((*count.shape, 4), dtype=np.uint8)
    covered = in_field & (count > 0)
    img[covered] = cmap(norm(count[covered]), bytes=True)
    img[in_field & (count <= 0)] = GAP_RGBA
    return img


def _count_cmap_norm(max_count: int):
    import matplotlib as mpl
    from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize

    base = mpl.colormaps["Blues"]
    cmax = max(1, int(max_count))
    if cmax <= 12:
        cmap = ListedColormap(base(np.linspace(0.3, 0.95, cmax)))
        norm = BoundaryNorm(np.arange(0.5, cmax + 1.0), cmap.N)
    else:
        cmap = ListedColormap(base(np.linspace(0.3, 0.95, 256)))
        norm = Normalize(vmin=1.0, vmax=float(cmax))
    return cmap, norm


def _ring_xy(polys: Sequence[Polygon]) -> np.ndarray:
    """All rings of the polygons as one (N, 2) polyline with NaN rows between rings."""
    pieces = []
    nan = np.full((1, 2), np.nan)
    for p in polys:
        for ring in (p.exterior, *p.interiors):
            pieces.append(np.asarray(ring.coords))
            pieces.append(nan)
    return np.vstack(pieces) if pieces else np.empty((0, 2))


def _pct(v: float | None) -> str:
    return MISSING if v is None or not math.isfinite(v) else f"{100.0 * v:.1f} %"


def _top_view_size(plan: CoveragePlan, log: FlightLog) -> tuple[float, float]:
    xy = [plan.mission.field_array()]
    xy += [np.asarray(ob.polygon_xy, dtype=float) for ob in plan.mission.obstacles]
    if len(log):
        xy.append(np.column_stack([log.x_m, log.y_m]))
    pts = np.vstack(xy)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    w, h = np.ptp(pts, axis=0) if len(pts) else (1.0, 1.0)
    aspect = float(h / w) if w > 0 else 1.0
    width = 9.5
    height = float(np.clip((width - 2.5) * aspect + 1.6, 4.0, 12.0))
    return width, height


def _draw_coverage(fig, ax, shown: CoverageResult, which: str, handles: list) -> None:
    """The coverage raster (cells shaded by count, gaps red), its colour bar, the gap outlines
    and the labels of the six largest gaps; `which` ("flown" or "planned") names it."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    count = np.asarray(shown.count)
    in_field = np.asarray(shown.in_field, dtype=bool)
    cmax = int(count[in_field].max()) if np.any(in_field) else 1
    cmap, norm = _count_cmap_norm(cmax)
    ny, nx = count.shape
    x0, y0 = shown.origin_xy
    r = shown.resolution_m
    ax.imshow(
        _coverage_image(shown, cmap, norm),
        origin="lower",
        extent=(x0, x0 + nx * r, y0, y0 + ny * r),
        interpolation="nearest",
        zorder=1,
    )
    from matplotlib.cm import ScalarMappable

    cb = fig.colorbar(
        ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.8, pad=0.02, fraction=0.04
    )
    cb.set_label("usable camera frames that saw the cell")
    if cmax <= 12:
        cb.set_ticks(np.arange(1, cmax + 1))
    handles.append(Patch(color=cmap(0.6), label=f"covered ({which})"))
    handles.append(Patch(color=np.array(GAP_RGBA[:3]) / 255.0, label="not covered"))
    gaps = tuple(shown.gaps)
    if gaps:
        g = _ring_xy(gaps)
        ax.plot(g[:, 0], g[:, 1], color=_GAP_EDGE, lw=1.3, zorder=4)
        handles.append(Line2D([], [], color=_GAP_EDGE, lw=1.3, label="gap outline"))
        for gp in gaps[:6]:  # largest first
            # Label beside the gap (not over it), with a leader line to it.
            c = gp.representative_point()
            ax.annotate(
                f"gap {gp.area:.0f} m²",
                (c.x, c.y),
                xytext=(14, 10),
                textcoords="offset points",
                fontsize=7,
                color=_GAP_EDGE,
                ha="left",
                va="bottom",
                zorder=7,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": _GAP_EDGE, "lw": 0.6},
                arrowprops={"arrowstyle": "-", "color": _GAP_EDGE, "lw": 0.8},
            )


def _draw_obstacle_tops(ax, obstacles: Sequence[Obstacle], handles: list) -> None:
    """The obstacle footprints, hatched, each labelled with its name and top height."""
    from matplotlib.patches import Patch

    for ob in obstacles:
        o = np.asarray((*ob.polygon_xy, ob.polygon_xy[0]), dtype=float)
        ax.fill(o[:, 0], o[:, 1], color=_OBSTACLE, alpha=0.85, zorder=2, hatch="///", ec="k")
        ax.annotate(
            f"{ob.name or 'obstacle'} {ob.height_m:g} m",
            (float(o[:-1, 0].mean()), float(o[:, 1].max())),
            xytext=(0, 3),
            textcoords="offset points",
            fontsize=7,
            ha="center",
            va="bottom",
            zorder=7,
            bbox={"boxstyle": "round,pad=0.2", "fc": "#fff4dc", "ec": _OBSTACLE, "alpha": 0.9},
        )
    if obstacles:
        handles.append(Patch(fc=_OBSTACLE, ec="k", hatch="///", label="obstacle (top height)"))


def _draw_tracks(
    ax, plan: CoveragePlan, log: FlightLog, field_xy: np.ndarray, handles: list
) -> None:
    """The flown track, the planned track over it (thin, dashed), the start and an arrow in
    the direction of flight at the start."""
    from matplotlib.lines import Line2D

    smp = plan.trajectory.sample(_PLAN_STEP_M)
    if len(log):
        ax.plot(log.x_m, log.y_m, color=_FLOWN, lw=1.2, zorder=5)
        handles.append(Line2D([], [], color=_FLOWN, lw=1.2, label="flown track"))
    # planned on top, thin and dashed, so it shows where the flight kept to it
    ax.plot(smp.x_m, smp.y_m, color=_PLANNED, lw=0.9, ls=(0, (4, 2)), zorder=6)
    handles.append(Line2D([], [], color=_PLANNED, lw=0.9, ls=(0, (4, 2)), label="planned track"))
    ax.plot([smp.x_m[0]], [smp.y_m[0]], marker="^", ms=10, color="#ffcc00", mec="k", zorder=8)
    handles.append(
        Line2D([], [], marker="^", ms=9, color="#ffcc00", mec="k", ls="none", label="start")
    )
    if len(log) > 1:
        # Direction of flight at the start: an arrow over the first ~5 % of the field's span.
        d = np.hypot(log.x_m - log.x_m[0], log.y_m - log.y_m[0])
        far = np.flatnonzero(d >= 0.05 * float(np.ptp(field_xy, axis=0).max()))
        k = int(far[0]) if far.size else len(log) - 1
        ax.annotate(
            "",
            (log.x_m[k], log.y_m[k]),
            (log.x_m[0], log.y_m[0]),
            arrowprops={"arrowstyle": "->", "lw": 1.5, "color": _FLOWN},
            zorder=8,
        )


def plot_top_view(
    plan: CoveragePlan,
    log: FlightLog,
    flown_cov: CoverageResult | None,
    path: str | os.PathLike,
    *,
    planned_cov: CoverageResult | None = None,
    title: str = "",
) -> None:
    """Top view of the run: the flown coverage raster over the field (covered cells shaded by how
    many usable frames saw them, uncovered cells red, the gaps outlined and the largest labelled
    with their area), the obstacles with their heights, the planned track (thin, dashed) and the
    flown track, the start. Without `flown_cov` the planned coverage is shown instead (if given).
    The title gives planned against flown coverage."""
    from matplotlib.lines import Line2D

    fig = new_figure(_top_view_size(plan, log))
    ax = fig.add_subplot()
    mission = plan.mission
    field_xy = mission.field_array()
    ring = np.vstack([field_xy, field_xy[:1]])
    handles: list = []

    shown = flown_cov if flown_cov is not None else planned_cov
    if shown is not None:
        _draw_coverage(fig, ax, shown, "flown" if shown is flown_cov else "planned", handles)
    else:
        ax.fill(ring[:, 0], ring[:, 1], color="#e4f1de", zorder=0)
    ax.plot(ring[:, 0], ring[:, 1], color=_FIELD_EDGE, lw=1.4, zorder=3)
    handles.append(Line2D([], [], color=_FIELD_EDGE, lw=1.4, label="field"))
    _draw_keep_out(ax, mission, handles)
    _draw_obstacle_tops(ax, drawn_obstacles(mission), handles)
    _draw_tracks(ax, plan, log, field_xy, handles)

    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.grid(alpha=0.25, zorder=0)
    pc = planned_cov.coverage if planned_cov is not None else None
    fc = flown_cov.coverage if flown_cov is not None else None
    line = f"coverage planned {_pct(pc)}, flown {_pct(fc)}"
    if shown is not None:
        line += f"; gaps {shown.gap_area_m2:.0f} m² of {shown.field_area_m2:.0f} m²"
    ax.set_title(f"{title}\n{line}" if title else line, fontsize=10)
    fig.legend(handles=handles, loc="outside lower center", ncol=5, fontsize=7)
    save_png(fig, path)


# --------------------------------------------------------------------------- altitude


def _shade_covering(ax, plan: CoveragePlan, smp) -> None:
    """Shade the along-track spans of the covering segments."""
    cover = ~maneuver_mask(plan, smp.primitive)
    first = True
    for a, b in zip(*true_runs(cover), strict=True):
        ax.axvspan(
            smp.s_m[a],
            smp.s_m[b - 1],
            color="#d8ecd0",
            zorder=0,
            lw=0,
            label="covering segments" if first else None,
        )
        first = False


def _draw_tops_under(ax, smp, top: np.ndarray, near_m: float, clearance_v_m: float) -> None:
    """The obstacle tops under the planned track and the top plus the vertical clearance."""
    ax.fill_between(
        smp.s_m,
        0.0,
        top,
        where=np.isfinite(top),
        color=_OBSTACLE,
        alpha=0.8,
        hatch="///",
        ec="k",
        lw=0.5,
        zorder=1,
        label=f"obstacle top within {near_m:g} m of the planned track",
    )
    ax.plot(
        smp.s_m,
        top + clearance_v_m,
        color="#7a0000",
        lw=1.4,
        ls=":",
        zorder=2,
        label=f"top + vertical clearance {clearance_v_m:g} m",
    )


def _mark_min_clearance(
    ax, smp, top: np.ndarray, log: FlightLog, obstacles: Sequence[Obstacle], near_m: float
) -> str:
    """Mark the planned track's smallest clearance over an obstacle top; return the subtitle
    with it (and the flown one)."""
    gap = smp.z_m - top
    i = int(np.nanargmin(gap))
    ax.annotate(
        "",
        (smp.s_m[i], smp.z_m[i]),
        (smp.s_m[i], top[i]),
        arrowprops={"arrowstyle": "<->", "lw": 1.2, "color": "#7a0000"},
        zorder=5,
    )
    ax.annotate(
        f"{gap[i]:.1f} m",
        (smp.s_m[i], 0.5 * (smp.z_m[i] + top[i])),
        xytext=(4, 0),
        textcoords="offset points",
        fontsize=8,
        color="#7a0000",
        va="center",
        zorder=5,
    )
    sub = f"min clearance over obstacle tops: planned {gap[i]:.1f} m"
    if gap[i] < 0.0:
        sub = "COLLISION: " + sub
    if len(log):
        top_f = obstacle_top_under_m(log.x_m, log.y_m, obstacles, near_m)
        if np.any(np.isfinite(top_f)):
            sub += f", flown {float(np.nanmin(log.z_m - top_f)):.1f} m"
        else:
            sub += f", flown: no obstacle within {near_m:g} m"
    return sub


def plot_altitude_profile(
    plan: CoveragePlan, log: FlightLog, path: str | os.PathLike, *, near_m: float | None = None
) -> None:
    """Altitude against the horizontal along-track position s: planned z(s), flown z against
    `along_track_m`, the coverage altitude, and the obstacle tops under the planned track (the
    highest top within `near_m` of each planned sample, default the mission's horizontal
    clearance) with the top plus the vertical clearance the plan must keep. Covering segments
    are shaded, so a climb that eats into a segment shows."""
    mission = plan.mission
    opts = mission.options
    near = float(opts.clearance_h_m if near_m is None else near_m)
    smp = plan.trajectory.sample(_PLAN_STEP_M)
    obstacles = drawn_obstacles(mission)
    top = obstacle_top_under_m(smp.x_m, smp.y_m, obstacles, near)

    # over terrain, heights above the ground under the track (z is above the origin's datum)
    ground = None if mission.terrain is None else mission.terrain.height_m(smp.x_m, smp.y_m)
    z_plan = smp.z_m if ground is None else smp.z_m - ground
    z_flown = np.asarray(log.z_m) if ground is None or not len(log) else np.asarray(log.alt_agl_m)

    fig = new_figure((10.0, 4.8))
    ax = fig.add_subplot()
    _shade_covering(ax, plan, smp)
    if np.any(np.isfinite(top)):
        _draw_tops_under(ax, smp, top, near, opts.clearance_v_m)
    ax.axhline(
        mission.coverage_alt_m,
        color="#2f6b1f",
        lw=1.0,
        ls="--",
        zorder=2,
        label=f"coverage altitude {mission.coverage_alt_m:g} m",
    )
    ax.plot(smp.s_m, z_plan, color=_PLANNED, lw=1.6, zorder=3, label="planned z(s)")
    below = z_plan < top  # NaN tops compare False
    if np.any(below):
        ax.plot(
            smp.s_m,
            np.where(below, z_plan, np.nan),
            color="#e41a1c",
            lw=4.0,
            alpha=0.8,
            zorder=3,
            label="planned below an obstacle top",
        )
    if len(log):
        ax.plot(log.along_track_m, z_flown, color=_FLOWN, lw=1.0, zorder=4, label="flown z")
    ax.set_xlim(0.0, max(plan.trajectory.length_m, 1e-9))
    zmax = np.nanmax(np.concatenate([z_plan, top + opts.clearance_v_m, z_flown[: len(log)]]))
    ax.set_ylim(0.0, 1.12 * float(zmax) + 1.0)
    sub = ""
    if np.any(np.isfinite(top)):
        sub = _mark_min_clearance(ax, smp, top, log, obstacles, near)
    ax.set_xlabel("along-track position s [m] (horizontal)")
    ax.set_ylabel("altitude above ground [m]")
    head = "altitude profile" + (": climbs over the obstacles" if obstacles else "")
    if ground is not None:
        ax.set_ylabel("height above the ground under the track [m]")
        head += " (over terrain: heights above the ground)"
        ax_g = ax.twinx()
        ax_g.fill_between(smp.s_m, float(np.min(ground)), ground, color="#8c6d46", alpha=0.15)
        ax_g.plot(smp.s_m, ground, color="#8c6d46", lw=0.8, label="ground under the track")
        ax_g.set_ylabel("ground under the track [m above the origin]", color="#8c6d46")
    ax.set_title(f"{head}\n{sub}" if sub else head, fontsize=10)
    ax.grid(alpha=0.3)
    fig.legend(loc="outside lower center", ncol=3, fontsize=7)
    save_png(fig, path)


# --------------------------------------------------------------------------- errors


def _rms(v: np.ndarray) -> float:
    v = np.asarray(v, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v * v))) if v.size else math.nan


def plot_errors(
    log: FlightLog, path: str | os.PathLike, *, plan: CoveragePlan | None = None
) -> None:
    """Path following over time t_s, four panels sharing the time axis: cross-track error,
    altitude error, airspeed against its command, roll against its command (degrees). With a
    `plan`, the time spent on maneuvers is shaded."""
    fig = new_figure((10.0, 8.0))
    axes = fig.subplots(4, 1, sharex=True)
    t = log.t_s
    man = maneuver_mask(plan, log.primitive) if plan is not None and len(log) else None
    panels = (
        ("cross-track error [m]", ((log.xtrack_m, "cross-track", _FLOWN),), True),
        ("altitude error [m]", ((log.alt_err_m, "altitude error", _FLOWN),), True),
        (
            "airspeed [m/s]",
            (
                (log.airspeed_cmd_mps, "command", _PLANNED),
                (log.airspeed_mps, "airspeed", _FLOWN),
            ),
            False,
        ),
        (
            "roll [deg]",
            (
                (np.degrees(log.roll_cmd_rad), "command", _PLANNED),
                (np.degrees(log.roll_rad), "roll", _FLOWN),
            ),
            False,
        ),
    )
    for n, (ax, (ylabel, lines, zero)) in enumerate(zip(axes, panels, strict=True)):
        if man is not None and np.any(man):
            ax.fill_between(
                t,
                0.0,
                1.0,
                where=man,
                transform=ax.get_xaxis_transform(),
                color="#dde6f5",
                lw=0,
                zorder=0,
                label="maneuver" if n == 0 else None,
            )
        if zero:
            ax.axhline(0.0, color="0.5", lw=0.8, zorder=1)
        for v, label, color in lines:
            lab = f"{label} (RMS {_rms(v):.2f})" if zero else label
            ax.plot(t, v, color=color, lw=0.9 if color == _FLOWN else 1.2, label=lab, zorder=2)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=3, framealpha=0.85)
    axes[-1].set_xlabel("time t [s]")
    axes[0].set_title("path following", fontsize=10)
    if len(log) > 1:
        axes[-1].set_xlim(float(t[0]), float(t[-1]))
    save_png(fig, path)
