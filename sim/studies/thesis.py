"""The thesis's chapter 5 experiments as sweeps (000_1dbc527427ca7ccc.txt, sections 5.1 to 5.4).

Table 5.1 airplane: 20 m coverage altitude, 40 m turn radius, 30 deg climb and dive, passes
30 m apart. The four experiments (sweep files in ``scenarios/thesis/``, results and the
comparison with the thesis in ``reports/thesis/``):

- 5.1 (figures 5.3, 5.4): a rectangle of fixed area 0.25 km^2, side a shortened 1 m at a time
  from 500 m (400 variants), b = 250000 / a; two obstacles 5 m from the field, as long as the
  sides they face, either beside the passes or across their ends; even and odd segment counts
  shown apart. Tour length against a / b.
- 5.2 (figure 5.6): the 500 m x 500 m square, turn radius 20 m to 100 m by 1 m, obstacles
  beside or across. Tour length against radius.
- 5.3 (table 5.2, figure 5.7): the 475 m x 500 m field, two obstacles across the ends of the
  passes 5 m from the field, height 0 to 400 m. Covered fraction against height.
- 5.4 (table 5.3, figure 5.8): two fields (475 m x 950 m, 500 m x 1000 m) with 20 m obstacles
  across the dominant direction, ``direction: edges``, the penalty constant k of eq. 4.7
  swept. Cost (length + k lost) of each direction and the chosen one against k.

Also here: the closed form of the coverage lost to the climbs of section 4.4 (`lost_per_end_m`,
`covered_fraction_model`), with which the sweeps are compared. The sweep files with long value
lists (5.1, 5.3, 5.4) are generated:
``.venv/bin/python -m sim.studies.thesis generate`` rewrites them.

This module gives the sweep mode ``thesis`` (`thesis_work`, named in `SWEEP_MODES`); the figure
hooks ``thesis_5_1`` to ``thesis_5_4`` are `sim.studies.thesis_figures`, and the table of
handlers the sweep files are run with is built by `sim.studies.catalog`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sim.atomic import write_text
from sim.paths import REPO_ROOT
from sim.studies.sweep.model import RunSpec, Work

__all__ = [
    "AREA_M2",
    "REPORT_DIR",
    "SWEEP_DIR",
    "SWEEP_MODES",
    "covered_fraction_model",
    "height_sweep_text",
    "lost_per_end_m",
    "main",
    "obstacles_across",
    "obstacles_beside",
    "penalty_sweep_text",
    "rectangle",
    "shape_sides_m",
    "shape_sweep_text",
    "thesis_work",
    "write_sweep_files",
]

PROJECT_ROOT = REPO_ROOT
SWEEP_DIR = PROJECT_ROOT / "scenarios" / "thesis"
REPORT_DIR = PROJECT_ROOT / "reports" / "thesis"

AREA_M2 = 250_000.0  # section 5.1: 0.25 km^2
SHAPE_VARIANTS = 400  # section 5.1: side a shortened 1 m at a time, 400 times
GAP_M = 5.0  # section 5.3: obstacles 5 m from the sides of the field
DEPTH_M = 40.0  # obstacle depth across the side it faces (not given in the thesis)
OBSTACLE_HEIGHT_M = 20.0  # table 5.3 (and section 5.5); 5.1 and 5.2 do not give one
HEIGHTS_M = tuple(range(0, 401, 5))  # table 5.2: <0, 400> m
CLEARANCES_H_M = (0.0, 5.0)  # horizontal clearance: the thesis's 0 and our default 5 m
PENALTY_K = tuple(float(k) for k in range(0, 41))  # eq. 4.7 penalty constant
PENALTY_AREAS = (("area1-even", 475.0, 950.0), ("area2-odd", 500.0, 1000.0))  # table 5.3


# --------------------------------------------------------------------------------------------
# Geometry of the setups (figure 5.2): field [0, a] x [0, b], passes along y (yaw 90 deg)


def rectangle(a_m: float, b_m: float) -> list[list[float]]:
    """The field [0, a] x [0, b] as a polygon (counter-clockwise)."""
    if not (a_m > 0 and b_m > 0):
        raise ValueError(f"rectangle sides must be positive, got a={a_m}, b={b_m}")
    return [[0.0, 0.0], [a_m, 0.0], [a_m, b_m], [0.0, b_m]]


def _box(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def obstacles_across(a_m: float, b_m: float, height_m: float) -> list[dict]:
    """Figure 5.2b: two obstacles across the ends of the passes (south and north), as long as
    side a, `GAP_M` from the field. Height 0 gives no obstacles."""
    if height_m < 0:
        raise ValueError(f"obstacle height must be >= 0, got {height_m}")
    if height_m == 0:
        return []
    g, d = GAP_M, DEPTH_M
    return [
        {"name": "across-south", "polygon": _box(0.0, -g - d, a_m, -g), "height_m": height_m},
        {
            "name": "across-north",
            "polygon": _box(0.0, b_m + g, a_m, b_m + g + d),
            "height_m": height_m,
        },
    ]


def obstacles_beside(a_m: float, b_m: float, height_m: float) -> list[dict]:
    """Figure 5.2a: two obstacles beside the passes (west and east), as long as side b,
    `GAP_M` from the field."""
    if not height_m > 0:
        raise ValueError(f"obstacle height must be > 0, got {height_m}")
    g, d = GAP_M, DEPTH_M
    return [
        {"name": "beside-west", "polygon": _box(-g - d, 0.0, -g, b_m), "height_m": height_m},
        {
            "name": "beside-east",
            "polygon": _box(a_m + g, 0.0, a_m + g + d, b_m),
            "height_m": height_m,
        },
    ]


def shape_sides_m() -> list[tuple[float, float]]:
    """Section 5.1: (a, b) with a = 500, 499, ..., 101 m and b = 250000 / a."""
    return [(float(a), AREA_M2 / a) for a in range(500, 500 - SHAPE_VARIANTS, -1)]


# --------------------------------------------------------------------------------------------
# The closed form of the lost coverage (thesis 4.4, eq. 4.7's x_n - x_o)


def lost_per_end_m(
    height_m,
    *,
    coverage_alt_m: float = 20.0,
    clearance_v_m: float = 5.0,
    clearance_h_m: float = 0.0,
    gap_m: float = GAP_M,
    climb_rad: float = math.radians(30.0),
):
    """Covering-segment length flown above coverage altitude at one end of a pass blocked by an
    obstacle `gap_m` beyond the field's edge (vectorised over `height_m`).

    The aircraft must be at the obstacle's top plus `clearance_v_m` where it comes within
    `clearance_h_m` of it, i.e. `gap_m - clearance_h_m` past the field's edge, and climbs at
    most at `climb_rad`: it leaves the coverage altitude (h + c_v - z0) / tan(climb) before
    that point. Not capped at the segment length."""
    dz = np.asarray(height_m, dtype=float) + clearance_v_m - coverage_alt_m
    run = np.maximum(dz, 0.0) / math.tan(climb_rad)
    return np.maximum(run - max(gap_m - clearance_h_m, 0.0), 0.0)


def covered_fraction_model(height_m, segment_m: float, *, ends: int = 2, **kw):
    """Covered share of passes of length `segment_m` blocked at both ends (`ends=2`: the climb
    before the exit and the descent after the entry) or, as one reading of the thesis's
    figure 5.7, at one (`ends=1`). Keywords as `lost_per_end_m`."""
    if ends not in (1, 2):
        raise ValueError(f"ends must be 1 or 2, got {ends}")
    if not segment_m > 0:
        raise ValueError(f"segment length must be positive, got {segment_m}")
    lost = ends * lost_per_end_m(height_m, **kw)
    return np.clip(1.0 - lost / segment_m, 0.0, 1.0)


# --------------------------------------------------------------------------------------------
# Sweep files


def _flow(v: Any) -> str:
    return json.dumps(v, separators=(", ", ": "))


def _sweep_text(header: str, base: str, figures: str, params: dict[str, list]) -> str:
    n = {len(v) for v in params.values()}
    if len(n) != 1:
        raise ValueError(f"zipped parameter lists differ in length: {sorted(n)}")
    lines = [f"# {ln}" if ln else "#" for ln in header.strip().splitlines()]
    lines.append(
        "# Generated by `.venv/bin/python -m sim.studies.thesis generate`; do not edit by hand."
    )
    lines += [f"base: {base}", "mode: thesis", "product: false", f"figures: {figures}"]
    lines.append("parameters:")
    for key, values in params.items():
        lines.append(f"  {key}:")
        lines += [f"    - {_flow(v)}" for v in values]
    return "\n".join(lines) + "\n"


def shape_sweep_text() -> str:
    """``scenarios/thesis/5.1-shape.yaml``: 400 fields beside, then the same 400 across."""
    polys, obst = [], []
    for make in (obstacles_beside, obstacles_across):
        for a, b in shape_sides_m():
            polys.append(rectangle(a, b))
            obst.append(make(a, b, OBSTACLE_HEIGHT_M))
    header = """
Thesis section 5.1 (figures 5.3 and 5.4): the tour length against the shape of a rectangle of
fixed area 0.25 km^2: side a (across the passes) from 500 m down to 101 m by 1 m, b = 250000 / a
(400 variants), with two 20 m obstacles 5 m from the field as long as the sides they face:
first beside the passes (not in the way, figure 5.2a), then across their ends (figure 5.2b).
  .venv/bin/skysweep sweep scenarios/thesis/5.1-shape.yaml --workers 2
"""
    return _sweep_text(
        header, "5.1-shape-base.yaml", "thesis_5_1", {"area.polygon": polys, "obstacles": obst}
    )


def height_sweep_text() -> str:
    """``scenarios/thesis/5.3-height.yaml``: heights 0 to 400 m, horizontal clearance 0 and 5."""
    a, b = 475.0, 500.0
    ch, obst = [], []
    for c in CLEARANCES_H_M:
        for h in HEIGHTS_M:
            ch.append(c)
            obst.append(obstacles_across(a, b, float(h)))
    header = """
Thesis section 5.3 (table 5.2, figure 5.7): the covered fraction against the height of the
two obstacles across the ends of the passes of the 475 m x 500 m field, 5 m from it, from 0
(no obstacles) to 400 m by 5 m; with horizontal clearance 0 (the thesis) and 5 m (our default).
  .venv/bin/skysweep sweep scenarios/thesis/5.3-height.yaml --workers 2
"""
    return _sweep_text(
        header,
        "5.3-height-base.yaml",
        "thesis_5_3",
        {"clearance.horizontal_m": ch, "obstacles": obst},
    )


def penalty_sweep_text() -> str:
    """``scenarios/thesis/5.4-penalty.yaml``: both table 5.3 areas x clearance 0, 5 x k."""
    polys, obst, ch, ks = [], [], [], []
    for _, a, b in PENALTY_AREAS:
        for c in CLEARANCES_H_M:
            for k in PENALTY_K:
                polys.append(rectangle(a, b))
                obst.append(obstacles_across(a, b, OBSTACLE_HEIGHT_M))
                ch.append(c)
                ks.append(k)
    header = """
Thesis section 5.4 (table 5.3, figure 5.8): the penalty constant k of eq. 4.7 against the tour
cost of each edge direction (direction: edges) on the two areas of table 5.3 (475 m x 950 m,
500 m x 1000 m), 20 m obstacles 5 m across the ends of the dominant passes; k = 0 to 40 by 1,
horizontal clearance 0 (the thesis) and 5 m (our default).
  .venv/bin/skysweep sweep scenarios/thesis/5.4-penalty.yaml --workers 2
"""
    return _sweep_text(
        header,
        "5.4-penalty-base.yaml",
        "thesis_5_4",
        {
            "area.polygon": polys,
            "obstacles": obst,
            "clearance.horizontal_m": ch,
            "planner.penalty_k": ks,
        },
    )


GENERATED: dict[str, Callable[[], str]] = {
    "5.1-shape.yaml": shape_sweep_text,
    "5.3-height.yaml": height_sweep_text,
    "5.4-penalty.yaml": penalty_sweep_text,
}


def write_sweep_files(folder: str | Path = SWEEP_DIR) -> list[Path]:
    """(Re)write the generated sweep files into `folder`; returns their paths."""
    out = []
    for name, make in GENERATED.items():
        p = Path(folder) / name
        write_text(p, make())
        out.append(p)
    return out


# --------------------------------------------------------------------------------------------
# The sweep mode


def _variant(names: Sequence[str]) -> str:
    kinds = sorted({n.split("-")[0] for n in names})
    return "+".join(kinds) if kinds else "none"


def thesis_work(run: RunSpec) -> dict:
    """Mode ``thesis``: plan the run's mission; the numbers the chapter 5 figures need.

    Returns the field's sides a_m (x extent, across the passes at yaw 90 deg) and b_m, the
    obstacle variant (``beside``, ``across``, ``none``, from the obstacle names), the airframe
    and option values swept, the chosen plan's length_m (3D), n_segments, segments_length_m,
    maneuvers_length_m (length_m - segments_length_m), covered_fraction, cost_m, direction_deg,
    and per planned direction i: dir{i}_deg, dir{i}_n_segments, dir{i}_length_m,
    dir{i}_cost_m, dir{i}_covered_fraction. Writes no files (the run's scenario.yaml, written
    by the engine, reproduces the plan)."""
    from planner.plan import plan

    m = run.scenario.mission
    p = plan(m)
    xy = np.asarray(m.field_xy, dtype=float)
    seg_len = float(sum(s.length_m for s in p.segments))
    out: dict[str, Any] = {
        "variant": _variant([o.name for o in m.obstacles]),
        "a_m": float(np.ptp(xy[:, 0])),
        "b_m": float(np.ptp(xy[:, 1])),
        "area_m2": float(_shoelace(xy)),
        "turn_radius_m": float(m.airframe.turn_radius_m),
        "obstacle_height_m": max((o.height_m for o in m.obstacles), default=0.0),
        "clearance_h_m": float(m.options.clearance_h_m),
        "clearance_v_m": float(m.options.clearance_v_m),
        "penalty_k": float(m.options.penalty_k),
        "length_m": float(p.length_m),
        "n_segments": len(p.segments),
        "segments_length_m": seg_len,
        "maneuvers_length_m": float(p.length_m) - seg_len,
        "covered_fraction": float(p.covered_fraction),
        "cost_m": float(p.cost_m),
        "direction_deg": math.degrees(p.yaw_rad),
    }
    for i, d in enumerate(p.directions):
        out[f"dir{i}_deg"] = math.degrees(d.yaw_rad)
        out[f"dir{i}_n_segments"] = int(d.n_segments)
        out[f"dir{i}_length_m"] = float(d.length_m)
        out[f"dir{i}_cost_m"] = float(d.cost_m)
        out[f"dir{i}_covered_fraction"] = float(d.covered_fraction)
    return out


def _shoelace(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))) / 2.0


# The sweep modes of this module by the name a sweep file gives them (``mode:``).
SWEEP_MODES: dict[str, Work] = {"thesis": thesis_work}


def main(argv: Sequence[str] | None = None) -> int:
    """``.venv/bin/python -m sim.studies.thesis generate [--folder DIR]``: rewrite the generated
    sweep files."""
    ap = argparse.ArgumentParser(prog=".venv/bin/python -m sim.studies.thesis")
    ap.add_argument("command", choices=["generate"])
    ap.add_argument("--folder", default=str(SWEEP_DIR))
    args = ap.parse_args(argv)
    for p in write_sweep_files(args.folder):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
