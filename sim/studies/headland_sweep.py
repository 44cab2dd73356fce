"""Thesis 5.3 obstacle-height sweep (figure 5.7) with and without headland turns.

The thesis's 475 m x 500 m field (table 5.2) with obstacles 5 m beyond its edges, 0 to 400 m
tall, blocking either the two ends of the passes (the thesis's setup) or all four sides. For
each height: the thesis's method (`planner.headlands: never`) and ours (`auto`), planned
coverage by the camera evaluation, and, for a subset of heights, flown in JSBSim
(`sim.pipeline.run_scenario`) with the flown coverage and the clearance check on the flown log
(`ObstacleField.clearance_violations`), in calm air and in a 5 m/s wind.

    .venv/bin/python -m sim.studies.headland_sweep [--plan-only] [--workers N] [--out DIR]

Writes `headland.json` (every row) and `headland.png` (sim.report.sweeps.plot_headland_sweep) into
the output folder; `reports/thesis/headland.md` is written by hand from them. Planning takes
about 1 s (auto) to 20 s (never, tall obstacles) per case; a flight 5-10 s. Every height is
flown in calm air, every blocking height (20 m up) in the wind; `--workers` processes share the
cases (the rows and their order do not depend on it).
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from planner.geometry.obstacles import ObstacleField
from sim.atomic import write_text
from sim.errors import UserError
from sim.paths import REPO_ROOT
from sim.pipeline import evaluate_planned, make_plan
from sim.scenario import parse_scenario, strict_yaml

BASE = REPO_ROOT / "scenarios" / "thesis" / "headland-enclosed.yaml"
PLAN_HEIGHTS = (0, 5, 10, 20, 30, 50, 100, 150, 200, 300, 400)
FLY_HEIGHTS = PLAN_HEIGHTS
WIND_HEIGHTS = (20, 30, 50, 100, 150, 200, 300, 400)
# In a 5 m/s wind the x8 cannot hold a 40 m ground radius downwind (22 m/s ground speed needs
# more than its 50 deg bank limit). The planner plans for the scenario's wind: turns outside
# are air-relative (trochoids), headland turns inside are ground circles of the wind-safe
# radius R ((V + W) / V)^2 = 67 m (planner.methods.headland.wind_safe_radius_m).
WIND_MPS = 5.0
WIND_RADIUS_M = None


def scenario(
    height_m: float,
    sides: int,
    mode: str,
    wind_mps: float = 0.0,
    margin_m: float | None = None,
    radius_m: float | None = None,
):
    """The base scenario with `sides` (2: south and north, 4: all) obstacles of one height."""
    doc = strict_yaml.safe_load(BASE.read_text(encoding="utf-8"))
    obs = doc["obstacles"][:sides]
    for o in obs:
        o["height_m"] = float(height_m)
    if height_m <= 0:
        obs = []
    doc["obstacles"] = obs
    doc["planner"]["headlands"] = mode
    if margin_m is not None:
        doc["planner"]["headland_margin_m"] = float(margin_m)
    if radius_m is not None:
        doc["aircraft"]["turn_radius_m"] = float(radius_m)
    doc["wind"]["speed_mps"] = float(wind_mps)
    doc["name"] = f"headland-{sides}side-{height_m:g}m-{mode}-wind{wind_mps:g}"
    if not obs:
        del doc["obstacles"]
    return parse_scenario(strict_yaml.safe_dump(doc, sort_keys=False), source=str(BASE))


def plan_row(height_m: float, sides: int, mode: str) -> dict:
    scn = scenario(height_m, sides, mode)
    p = make_plan(scn)
    try:
        coverage = evaluate_planned(scn, p).coverage
    except UserError:  # no usable frame at all: every pass flown above the coverage altitude
        coverage = 0.0
    hl = p.headlands
    return {
        "height_m": height_m,
        "sides": sides,
        "mode": mode,
        "length_m": p.length_m,
        "cost_m": p.cost_m,
        "direction_deg": math.degrees(p.yaw_rad),
        "planned_coverage": coverage,
        "covered_fraction": p.covered_fraction,
        "choices": {str(s.edge): s.choice for s in hl.sides} if hl is not None else {},
        "uncovered_area_m2": hl.uncovered_area_m2 if hl is not None else 0.0,
    }


def fly_row(
    height_m: float,
    sides: int,
    mode: str,
    wind_mps: float,
    margin_m: float | None = None,
    radius_m: float | None = None,
) -> dict:
    from sim.log.mcap.reading import read_flight_mcap
    from sim.pipeline import run_scenario

    scn = scenario(height_m, sides, mode, wind_mps, margin_m, radius_m)
    with tempfile.TemporaryDirectory() as tmp:
        m = run_scenario(scn, Path(tmp), report=False, progress=False)
        log = read_flight_mcap(Path(tmp) / "flight.mcap")
        xyz = np.column_stack([log.x_m, log.y_m, log.z_m])
    viol = 0
    if scn.mission.obstacles:
        o = scn.mission.options
        of = ObstacleField(scn.mission.obstacles, o.clearance_h_m, o.clearance_v_m)
        viol = int(of.clearance_violations(xyz).sum())
    return {
        "height_m": height_m,
        "sides": sides,
        "mode": mode,
        "wind_mps": wind_mps,
        "margin_m": scn.mission.options.headland_margin_m,
        "turn_radius_m": scn.mission.airframe.turn_radius_m,
        "status": m["flown"]["status"],
        "planned_coverage": m["planned"]["coverage"],
        "flown_coverage": m["flown"].get("coverage"),
        "flown_length_m": m["flown"]["length_m"],
        "xtrack_max_m": m["flown"]["xtrack_max_m"],
        "clearance_violations": viol,
        "min_clearance_m": m["flown"]["min_clearance_m"],
    }


def _fly_auto(run: tuple[int, float, float, float | None]) -> dict:
    sides, h, wind, radius = run
    return fly_row(h, sides, "auto", wind, radius_m=radius)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plan-only", action="store_true")
    ap.add_argument("--out", default=str(REPO_ROOT / "reports" / "thesis"))
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.workers < 1:
        ap.error(f"--workers must be at least 1, got {args.workers}")
    rows: dict[str, list] = {"plan": [], "fly": []}
    cases = [
        (h, sides, mode) for sides in (2, 4) for h in PLAN_HEIGHTS for mode in ("never", "auto")
    ]
    runs = [] if args.plan_only else [(s, h, 0.0, None) for s in (2, 4) for h in FLY_HEIGHTS]
    if not args.plan_only:
        runs += [(s, h, WIND_MPS, WIND_RADIUS_M) for s in (2, 4) for h in WIND_HEIGHTS]
    with ProcessPoolExecutor(max_workers=args.workers) as ex:
        plans = ex.map(plan_row, *zip(*cases, strict=True))
        flights = ex.map(_fly_auto, runs)
        for r in plans:
            rows["plan"].append(r)
            print(
                f"plan {r['sides']}-side {r['height_m']:5.0f} m {r['mode']:6s} "
                f"L={r['length_m']:8.1f} cov={r['planned_coverage']:.4f} {r['choices']}",
                flush=True,
            )
        for r in flights:
            rows["fly"].append(r)
            print(
                f"fly {r['sides']}-side {r['height_m']:5.0f} m wind {r['wind_mps']:g} "
                f"{r['status']} planned={r['planned_coverage']:.4f} "
                f"flown={r['flown_coverage']:.4f} viol={r['clearance_violations']} "
                f"xmax={r['xtrack_max_m']:.1f}",
                flush=True,
            )
    write_text(out / "headland.json", json.dumps(rows, indent=1) + "\n")
    from sim.report.sweeps import plot_headland_sweep

    plot_headland_sweep(rows, out / "headland.png")


if __name__ == "__main__":
    main()
