"""Figures and the run report: what was planned, what was flown, and what the camera covered.

The report puts the planned and the flown run side by side the way the thesis evaluates its
tours (000_1dbc527427ca7ccc, ch. 5): trajectory length (sec. 5.1-5.2), covered share of the area
(sec. 5.3, Fig. 5.7, here measured from the camera footprints by `sim.evaluate.coverage` rather
than from the eq. 3.1 cover radius) and the climbs over the surrounding obstacles (sec. 4.3-4.4),
plus the path-following errors of the flight.

This is the only module of the project that imports matplotlib; it does so lazily (inside the
plotting functions, Agg backend) so nothing else pays for it. Every file is written atomically
(`sim.atomic`), PNGs carry no date or software metadata, and the same inputs give the same
`report.md` bytes.

Units: metres, seconds, radians inside; the figures show degrees where a person reads angles.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from sim.atomic import write_bytes, write_text
from sim.log.flightlog import FlightLog

if TYPE_CHECKING:  # planner.plan pulls in the whole planner; the report needs only its shape
    from planner.mission import Obstacle
    from planner.plan import CoveragePlan
    from sim.evaluate.coverage import CoverageResult

# Figure file names written by `write_report`, next to report.md.
TOP_VIEW_PNG = "top_view.png"
ALTITUDE_PNG = "altitude.png"
ERRORS_PNG = "errors.png"
REPORT_MD = "report.md"

_DPI = 110
_GAP_RGBA = (228, 26, 28, 255)  # uncovered field cells
_GAP_EDGE = "#7a0000"
_OBSTACLE = "#8a6d4b"
_PLANNED = "#d01c8b"
_FLOWN = "#111111"
_FIELD_EDGE = "#2f6b1f"
_MISSING = "–"
# Sampling step of the planned trajectory in the figures.
_PLAN_STEP_M = 1.0


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _figure(figsize: tuple[float, float]):
    """A pyplot-free Figure (no global state, no backend switch needed to save a PNG)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _save(fig, path: str | os.PathLike) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI, metadata={"Software": None})
    write_bytes(path, buf.getvalue())


def _draw_field(ax, plan: CoveragePlan) -> None:
    xy = plan.mission.field_array()
    ring = np.vstack([xy, xy[:1]])
    ax.fill(ring[:, 0], ring[:, 1], color="#d8ecd0", zorder=0, label="field")
    ax.plot(ring[:, 0], ring[:, 1], color="#4a7f3a", lw=1.2, zorder=1)
    for i, ob in enumerate(plan.mission.obstacles):
        o = np.asarray(ob.polygon_xy + ob.polygon_xy[:1])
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


def plot_plan(plan: CoveragePlan, path: str | os.PathLike) -> None:
    """Top view: field, obstacles, covering segments, maneuvers, start, direction arrow."""
    plt = _pyplot()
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
    _save(fig, path)
    plt.close(fig)


# --------------------------------------------------------------------------- geometry helpers


def obstacle_top_under_m(
    x_m: np.ndarray, y_m: np.ndarray, obstacles: Sequence[Obstacle], near_m: float
) -> np.ndarray:
    """The highest obstacle top within `near_m` horizontally of each point (x_m, y_m), NaN where
    no obstacle is that close. Points inside a footprint have distance 0. Vectorised over the
    points (shapely `contains_xy` and `distance`); the loop is over the obstacles only."""
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    if x.shape != y.shape:
        raise ValueError(f"x_m and y_m must have the same shape, got {x.shape} and {y.shape}")
    if not (math.isfinite(near_m) and near_m >= 0.0):
        raise ValueError(f"near_m must be non-negative and finite, got {near_m}")
    top = np.full(x.shape, np.nan)
    pts = None
    for ob in obstacles:
        if len(ob.polygon_xy) < 3:
            raise ValueError(f"obstacle {ob.name!r} needs three or more vertices")
        poly = Polygon(ob.polygon_xy)
        shapely.prepare(poly)
        near = shapely.contains_xy(poly, x, y)
        # Distances only for the points in the footprint's bounding box grown by near_m.
        bx0, by0, bx1, by1 = poly.bounds
        cand = (
            ~near
            & (x >= bx0 - near_m)
            & (x <= bx1 + near_m)
            & (y >= by0 - near_m)
            & (y <= by1 + near_m)
        )
        if np.any(cand):
            if pts is None:
                pts = shapely.points(x, y)
            near[cand] = shapely.distance(poly, pts[cand]) <= near_m
        top = np.where(near, np.fmax(top, float(ob.height_m)), top)
    return top


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of the runs of True in a 1-D mask."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def _maneuver_mask(plan: CoveragePlan, primitive: np.ndarray) -> np.ndarray:
    kinds = np.array([p.kind == "maneuver" for p in plan.trajectory.primitives], dtype=bool)
    if kinds.size == 0:
        return np.zeros(primitive.shape, dtype=bool)
    return kinds[np.clip(np.asarray(primitive, dtype=np.int64), 0, kinds.size - 1)]


# --------------------------------------------------------------------------- top view


def _coverage_image(cov: CoverageResult, cmap, norm) -> np.ndarray:
    """RGBA uint8 (ny, nx): covered cells by count, gap cells red, outside the field clear."""
    count = np.asarray(cov.count)
    in_field = np.asarray(cov.in_field, dtype=bool)
    img = np.zeros((*count.shape, 4), dtype=np.uint8)
    covered = in_field & (count > 0)
    img[covered] = cmap(norm(count[covered]), bytes=True)
    img[in_field & (count <= 0)] = _GAP_RGBA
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
    return _MISSING if v is None or not math.isfinite(v) else f"{100.0 * v:.1f} %"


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
    from matplotlib.patches import Patch

    fig = _figure(_top_view_size(plan, log))
    ax = fig.add_subplot()
    mission = plan.mission
    field_xy = mission.field_array()
    ring = np.vstack([field_xy, field_xy[:1]])
    handles: list = []

    shown = flown_cov if flown_cov is not None else planned_cov
    if shown is not None:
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
        which = "flown" if shown is flown_cov else "planned"
        handles.append(Patch(color=cmap(0.6), label=f"covered ({which})"))
        handles.append(Patch(color=np.array(_GAP_RGBA[:3]) / 255.0, label="not covered"))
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
    else:
        ax.fill(ring[:, 0], ring[:, 1], color="#e4f1de", zorder=0)
    ax.plot(ring[:, 0], ring[:, 1], color=_FIELD_EDGE, lw=1.4, zorder=3)
    handles.append(Line2D([], [], color=_FIELD_EDGE, lw=1.4, label="field"))

    for ob in mission.obstacles:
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
    if mission.obstacles:
        handles.append(Patch(fc=_OBSTACLE, ec="k", hatch="///", label="obstacle (top height)"))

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
    _save(fig, path)


# --------------------------------------------------------------------------- altitude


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
    top = obstacle_top_under_m(smp.x_m, smp.y_m, mission.obstacles, near)

    fig = _figure((10.0, 4.8))
    ax = fig.add_subplot()
    cover = ~_maneuver_mask(plan, smp.primitive)
    first = True
    for a, b in zip(*_runs(cover), strict=True):
        ax.axvspan(
            smp.s_m[a],
            smp.s_m[b - 1],
            color="#d8ecd0",
            zorder=0,
            lw=0,
            label="covering segments" if first else None,
        )
        first = False
    if np.any(np.isfinite(top)):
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
            label=f"obstacle top within {near:g} m of the planned track",
        )
        ax.plot(
            smp.s_m,
            top + opts.clearance_v_m,
            color="#7a0000",
            lw=1.4,
            ls=":",
            zorder=2,
            label=f"top + vertical clearance {opts.clearance_v_m:g} m",
        )
    ax.axhline(
        mission.coverage_alt_m,
        color="#2f6b1f",
        lw=1.0,
        ls="--",
        zorder=2,
        label=f"coverage altitude {mission.coverage_alt_m:g} m",
    )
    ax.plot(smp.s_m, smp.z_m, color=_PLANNED, lw=1.6, zorder=3, label="planned z(s)")
    below = smp.z_m < top  # NaN tops compare False
    if np.any(below):
        ax.plot(
            smp.s_m,
            np.where(below, smp.z_m, np.nan),
            color="#e41a1c",
            lw=4.0,
            alpha=0.8,
            zorder=3,
            label="planned below an obstacle top",
        )
    if len(log):
        ax.plot(log.along_track_m, log.z_m, color=_FLOWN, lw=1.0, zorder=4, label="flown z")
    ax.set_xlim(0.0, max(plan.trajectory.length_m, 1e-9))
    zmax = np.nanmax(
        np.concatenate([smp.z_m, top + opts.clearance_v_m, log.z_m if len(log) else []])
    )
    ax.set_ylim(0.0, 1.12 * float(zmax) + 1.0)
    sub = ""
    if np.any(np.isfinite(top)):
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
            top_f = obstacle_top_under_m(log.x_m, log.y_m, mission.obstacles, near)
            if np.any(np.isfinite(top_f)):
                sub += f", flown {float(np.nanmin(log.z_m - top_f)):.1f} m"
            else:
                sub += f", flown: no obstacle within {near:g} m"
    ax.set_xlabel("along-track position s [m] (horizontal)")
    ax.set_ylabel("altitude above ground [m]")
    head = "altitude profile: climbs over the obstacles"
    ax.set_title(f"{head}\n{sub}" if sub else head, fontsize=10)
    ax.grid(alpha=0.3)
    fig.legend(loc="outside lower center", ncol=3, fontsize=7)
    _save(fig, path)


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
    fig = _figure((10.0, 8.0))
    axes = fig.subplots(4, 1, sharex=True)
    t = log.t_s
    man = _maneuver_mask(plan, log.primitive) if plan is not None and len(log) else None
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
    _save(fig, path)


# --------------------------------------------------------------------------- the report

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
        return _MISSING
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, str):
        return _cell(value) if value else _MISSING
    if isinstance(value, Sequence | np.ndarray):
        return ", ".join(format_value(v, fmt) for v in value) or _MISSING
    try:
        v = float(value)
    except (TypeError, ValueError):
        return _cell(str(value))
    if math.isnan(v):
        return _MISSING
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


def render_markdown(
    *,
    title: str,
    flight_status: str,
    metrics: Mapping[str, Any],
    figures: Sequence[tuple[str, str]] = (),
) -> str:
    """The text of report.md: header, planned-against-flown table, timings and other metrics,
    then the figures (alt text, relative link). `metrics` as described in `write_report`."""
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
    return "\n".join(out) + "\n"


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
) -> Path:
    """Write the run report into `outdir` (created if missing): top_view.png, altitude.png,
    errors.png and report.md, and return the path of report.md.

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
    plot_top_view(plan, log, flown_cov, out / TOP_VIEW_PNG, planned_cov=planned_cov, title=title)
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
        figures=(
            ("Top view: flown coverage, gaps and tracks", TOP_VIEW_PNG),
            ("Altitude profile and obstacle tops", ALTITUDE_PNG),
            ("Path-following errors", ERRORS_PNG),
        ),
    )
    path = out / REPORT_MD
    write_text(path, text)
    return path


# --------------------------------------------------------------------------------------------
# Sweep figures (the thesis's chapter 5 experiments, `sim.studies.thesis`)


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
    fig = _figure((4.6 * ncols, 3.4 * nrows))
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
    _save(fig, path)


# ============================================================================================
# headland (planner.methods.headland): the thesis 5.3 obstacle-height sweep, with and without
# headland
# turns (benchmarks/headland_sweep.py). Thesis figure 5.7: full coverage up to ~5 m obstacles,
# falling linearly to zero near 334 m.

# The thesis's figure 5.7, as its text describes it: (obstacle height m, coverage).
THESIS_FIG_5_7 = ((0.0, 1.0), (5.0, 1.0), (334.0, 0.0), (400.0, 0.0))


def plot_headland_sweep(rows: Mapping[str, Sequence[Mapping[str, Any]]], path) -> None:
    """Coverage against obstacle height: the thesis's curve, our `never` and `auto` plans
    (camera-evaluated planned coverage) and the flown coverage, for 2 and 4 blocked sides.

    rows: {"plan": [{height_m, sides, mode, planned_coverage, ...}], "fly": [{height_m, sides,
    wind_mps, flown_coverage, ...}]} as written by benchmarks/headland_sweep.py.
    """
    if "plan" not in rows:
        raise ValueError("rows needs a 'plan' list")
    fig = _figure((11.0, 4.4))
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
    _save(fig, path)


# Thesis 5.5: the proposed method against the reference (Xu et al. 2014), planned and flown.
# Figures like the thesis's 5.9-5.11 from the rows of the sweeps scenarios/thesis/5.5-*.yaml
# (benchmarks/reference_comparison.py). Rows are the sweep CSV's rows as dicts: "$a",
# "planner.method", "planned.coverage", "flown.coverage", "flown.xtrack_rms_m", ...
# ============================================================================================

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
    fig = _figure((4.2 * len(cols), 4.6 * len(a_values)))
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
    _save(fig, path)
    return Path(path)


def plot_reference_coverage(
    rows_by_setting: Mapping[str, Sequence[Mapping[str, Any]]], path: str | os.PathLike
) -> Path:
    """Figure 5.11 and more: per setting (a column each: "open", "obstacles"), the coverage
    against the side ratio a / b for every method, planned (dashed) and flown (solid); below,
    the flown cross-track RMS; and, with obstacles, the flown minimum clearance to them."""
    settings = list(rows_by_setting)
    fig = _figure((6.0 * len(settings), 10.5))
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
    _save(fig, path)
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
