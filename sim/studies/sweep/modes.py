"""The sweep's built-in modes: what a run does for ``mode: check``, ``plan`` and ``run``.

``check`` validates only (a dry run), ``plan`` plans the mission (`planner.plan.plan`), ``run``
plans, flies in JSBSim and evaluates (`sim.pipeline.run_scenario`). `builtin_handlers` is the
table of these three. No equation is implemented here.
"""

from __future__ import annotations

import math

from sim.studies.sweep.model import RunSpec, SweepHandlers

__all__ = ["builtin_handlers", "check_work", "plan_work", "run_work"]


def check_work(run: RunSpec) -> dict:
    """Mode ``check``: no planning; the numbers the validated scenario gives (a dry run)."""
    m = run.scenario.mission
    from shapely.geometry import Polygon

    return {
        "field_area_m2": float(Polygon(m.field_xy).area),
        "swath_m": float(m.swath_m),
        "turn_radius_m": float(m.airframe.turn_radius_m),
        "coverage_alt_m": float(m.coverage_alt_m),
        "n_obstacles": len(m.obstacles),
        "max_obstacle_height_m": max((o.height_m for o in m.obstacles), default=0.0),
    }


def plan_work(run: RunSpec) -> dict:
    """Mode ``plan``: plan the mission; write ``plan.json`` into the run's folder.

    Returns length_m, n_segments, direction_deg (yaw of the passes, CCW from east) and
    covered_fraction of the chosen plan."""
    from planner.plan import plan
    from sim.log.plan_io import write_plan_json
    from sim.pipeline import plan_json_extras

    p = plan(run.scenario.mission)
    write_plan_json(p, run.folder / "plan.json", **plan_json_extras(run.scenario))
    return {
        "length_m": float(p.length_m),
        "n_segments": len(p.segments),
        "direction_deg": math.degrees(p.yaw_rad),
        "covered_fraction": float(p.covered_fraction),
    }


def _flatten(prefix: str, d: dict, out: dict) -> dict:
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            _flatten(f"{key}.", v, out)
        else:
            out[key] = v
    return out


def run_work(run: RunSpec) -> dict:
    """Mode ``run``: plan, fly in JSBSim and evaluate (`sim.pipeline.run_scenario`, no report).

    Returns the metrics flattened with dotted keys (``planned.coverage``, ``flown.coverage``,
    ``flown.segments.xtrack_rms_m``, ...), timings left out so the rows are deterministic."""
    from sim.pipeline import run_scenario

    metrics = run_scenario(run.scenario, run.folder, report=False, progress=False)
    metrics.pop("timings_s", None)
    metrics.pop("scenario", None)
    metrics.pop("seed", None)
    return _flatten("", metrics, {})


def builtin_handlers() -> SweepHandlers:
    """A new table with the built-in modes (check, plan, run) and no figure hooks."""
    return SweepHandlers(modes={"check": check_work, "plan": plan_work, "run": run_work})
