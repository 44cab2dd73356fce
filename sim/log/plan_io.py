"""plan.json: the planned tour as a versioned JSON document, and its exact reading back.

Format (schema "skysweep.plan/1"), documented in docs/plan-json.md:
- `schema`, `scenario_sha256` (of the scenario text it was planned from), `inputs` (the hash of
  the text and of every file the scenario reads, `sim.scenario.provenance`), `origin` (the
  geodetic point of the ENU origin: `lat_deg`, `lon_deg`, `alt_m`; null when unknown), `camera`
  (`trigger_distance_m`: the distance between photos, null when unknown), `direction_deg`
  (yaw of the passes, CCW from east), `spacing_m`, `length_m` (3D),
  `length_2d_m`, `cost_m`, `closed` (no home: the tour returns to its start), `covered_fraction`,
  `time_s` (flight time at cruise airspeed in the planning wind), `wind_enu_mps` (the planning
  wind, the air's velocity east/north; with wind `cost_m` is a time as air distance V t);
- `segments` in flying order: `index` (position across the field), `start` and `end` as
  [x, y, z] in the flying direction, `length_m`, `covered_length_m`, `above_band` (over
  terrain: [from_m, to_m, excess_m] of every stretch flown above the camera's band);
- `maneuvers` in flying order: `from_segment`, `to_segment` (-1 is home), `word`, `length_m`
  (2D), `length_3d_m`, `lifted`, `max_alt_m`, `cost_m`, `time_s`;
- `directions`: every direction tried, with its segment count, length, cost, covered fraction;
- `headlands` (null without obstacles): `mode`, `margin_m`, `uncovered_area_m2` (the corners
  no pass reaches), `sides` (each blocked field edge: `edge`, `edge_xy`, `choice` "inside" or
  "outside", `depth_m`, `n_passes`, `obstacle_top_m`) and `options` (every assignment planned:
  `inside_edges`, `length_m`, `cost_m`, `uncovered_area_m2`), see planner.methods.headland;
- `solver`: name, runs, seed, cost and the back-and-forth cost, which one was kept;
- `turns` (only in plans of continuous-curvature turns: "continuous"; absent is "dubins");
- `primitives` (exact geometry: x0, y0, yaw0, length, curvature, kind, index, and with
  continuous turns the curvature's change per metre, sharpness) and
  `altitude_profile` (knots s_m, z_m), from which `read_trajectory` rebuilds the Trajectory;
- `trajectory`: [x, y, z] samples at most 1 m apart along the whole tour (closing on itself when
  the tour is closed).
Numbers are rounded to micrometres (geometry) and millimetres (samples) so the file is stable.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from planner.curves.trajectory import Primitive, Trajectory
from planner.result import CoveragePlan
from sim.atomic import write_text
from sim.errors import UserError
from sim.inputs import InputFileError, read_bounded
from sim.log.fixed_json import round_half_even
from sim.log.plan_strict import MAX_PLAN_BYTES, PlanDocumentError, check_plan_document, loads_plan

SCHEMA = "skysweep.plan/1"


def _r(x: float, nd: int = 6) -> float:
    v = round(float(x), nd)
    return 0.0 if v == 0 else v


def _rounded(values: Any, nd: int) -> list[Any]:
    """`_r` of every number of an array, as nested lists, rounded in bulk
    (`sim.log.fixed_json.round_half_even`: the same doubles; + 0.0 makes -0.0 0.0)."""
    return (round_half_even(np.asarray(values, dtype=float), nd) + 0.0).tolist()


def _r_known(x: float, nd: int = 6) -> float | None:
    """`_r`, or None (null) for a figure the method did not compute (NaN: the cells method's
    flight times): plan.json holds finite numbers only (`sim.log.plan_strict`)."""
    return None if math.isnan(float(x)) else _r(x, nd)


def plan_to_dict(
    plan: CoveragePlan,
    sample_step_m: float = 1.0,
    scenario_sha256: str | None = None,
    *,
    origin: tuple[float, float, float] | None = None,
    camera_trigger_distance_m: float | None = None,
    inputs: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The plan.json document of `plan`; `origin` (lat_deg, lon_deg, alt_m) is the geodetic
    point of its ENU origin and `camera_trigger_distance_m` the camera's distance between
    photos (null when unknown); `inputs` the hash of every file it was planned from
    (`sim.scenario.provenance.inputs_record`; left out when not given)."""
    traj = plan.trajectory
    samples = traj.sample(sample_step_m).xyz()
    head: dict[str, Any] = {"schema": SCHEMA, "scenario_sha256": scenario_sha256}
    if inputs is not None:
        head["inputs"] = dict(inputs)
    continuous = plan.mission.options.turns == "continuous"
    turns: dict[str, Any] = {"turns": "continuous"} if continuous else {}
    return {
        **head,
        "origin": _origin(origin),
        "camera": {
            "trigger_distance_m": _finite(camera_trigger_distance_m, "camera_trigger_distance_m")
        },
        "direction_deg": _r(math.degrees(plan.yaw_rad)),
        "spacing_m": _r(plan.spacing_m),
        "length_m": _r(plan.length_m, 3),
        "length_2d_m": _r(plan.length_2d_m, 3),
        "cost_m": _r(plan.cost_m, 3),
        "closed": bool(traj.closed),
        "covered_fraction": _r(plan.covered_fraction),
        "time_s": _r_known(plan.time_s, 3),
        "wind_enu_mps": [_r(v) for v in plan.wind_enu_mps],
        "turn_radius_m": _r(plan.mission.airframe.turn_radius_m),
        "coverage_alt_m": _r(plan.mission.coverage_alt_m),
        "swath_m": _r(plan.mission.swath_m),
        "pull_up_radius_m": _r(plan.mission.airframe.pull_up_radius_m),
        "load_factor_max": _r(plan.mission.airframe.load_factor_max),
        "coverage_band_m": _r(plan.mission.options.coverage_band_m),
        "terrain_vertical_datum": (
            None if plan.mission.terrain is None else plan.mission.terrain.vertical_datum
        ),
        **turns,
        "segments": [
            {
                "index": s.index,
                "start": [_r(v) for v in s.start_xyz],
                "end": [_r(v) for v in s.end_xyz],
                "length_m": _r(s.length_m),
                "covered_length_m": _r(s.covered_length_m),
                "above_band": [[_r(v) for v in st] for st in s.above_band],
            }
            for s in plan.segments
        ],
        "maneuvers": [
            {
                "from_segment": m.from_segment,
                "to_segment": m.to_segment,
                "word": m.word,
                "length_m": _r(m.length_m),
                "length_3d_m": _r(m.length_3d_m),
                "lifted": m.lifted,
                "max_alt_m": _r(m.max_alt_m),
                "cost_m": _r(m.cost_m),
                "time_s": _r_known(m.time_s, 3),
            }
            for m in plan.maneuvers
        ],
        "directions": [
            {
                "direction_deg": _r(math.degrees(d.yaw_rad)),
                "n_segments": d.n_segments,
                "length_m": _r(d.length_m, 3),
                "cost_m": _r(d.cost_m, 3),
                "covered_fraction": _r(d.covered_fraction),
            }
            for d in plan.directions
        ],
        "headlands": _headlands(plan),
        "solver": {
            "name": plan.solver.name,
            "runs": plan.solver.runs,
            "seed": plan.solver.seed,
            "cost_m": _r(plan.solver.cost_m, 3),
            "back_and_forth_cost_m": _r(plan.solver.back_and_forth_cost_m, 3),
            "chosen": plan.solver.chosen,
        },
        "primitives": _primitives(traj, continuous),
        "altitude_profile": {
            "s_m": _rounded(traj.alt_s_m, 6),
            "z_m": _rounded(traj.alt_z_m, 6),
        },
        "trajectory": _rounded(samples, 3),
    }


def _primitives(traj: Trajectory, continuous: bool) -> list[list[Any]]:
    """The primitives' rows; with continuous turns each ends with its sharpness."""
    return [
        [
            _r(p.x0_m, 9),
            _r(p.y0_m, 9),
            _r(p.yaw0_rad, 12),
            _r(p.length_m, 9),
            _r(p.curvature_1pm, 12),
            p.kind,
            p.index,
            *([_r(p.sharpness_1pm2, 15)] if continuous else []),
        ]
        for p in traj.primitives
    ]


def _finite(v: float | None, what: str) -> float | None:
    if v is None:
        return None
    if not (math.isfinite(float(v)) and float(v) > 0.0):
        raise ValueError(f"{what} must be positive and finite, got {v}")
    return _r(v)


def _origin(origin: tuple[float, float, float] | None) -> dict[str, float] | None:
    """{"lat_deg", "lon_deg", "alt_m"} to 1e-9 deg (0.1 mm) and 1 mm; null when unknown."""
    if origin is None:
        return None
    lat, lon, alt = (float(v) for v in origin)
    if not (math.isfinite(lat + lon + alt) and -90 < lat < 90 and -180 <= lon <= 180):
        raise ValueError(f"origin must be (lat_deg, lon_deg, alt_m), got {origin!r}")
    return {"lat_deg": _r(lat, 9), "lon_deg": _r(lon, 9), "alt_m": _r(alt, 3)}


def _headlands(plan: CoveragePlan) -> dict[str, Any] | None:
    """headland (planner.methods.headland): per blocked side, turned outside or inside; null:
    none."""
    h = plan.headlands
    if h is None:
        return None
    return {
        "mode": h.mode,
        "margin_m": _r(h.margin_m),
        "uncovered_area_m2": _r(h.uncovered_area_m2, 3),
        "sides": [
            {
                "edge": sd.edge,
                "edge_xy": [[_r(v) for v in p] for p in sd.edge_xy],
                "choice": sd.choice,
                "depth_m": _r(sd.depth_m),
                "n_passes": sd.n_passes,
                "obstacle_top_m": _r(sd.obstacle_top_m),
            }
            for sd in h.sides
        ],
        "options": [
            {
                "inside_edges": list(o.inside_edges),
                "length_m": _r(o.length_m, 3),
                "cost_m": _r(o.cost_m, 3),
                "uncovered_area_m2": _r(o.uncovered_area_m2, 3),
            }
            for o in h.options
        ],
    }


def write_plan_json(
    plan: CoveragePlan,
    path: str | os.PathLike,
    scenario_sha256: str | None = None,
    *,
    origin: tuple[float, float, float] | None = None,
    camera_trigger_distance_m: float | None = None,
    inputs: Mapping[str, Any] | None = None,
) -> None:
    """Write `plan_to_dict` of the plan to `path` atomically."""
    doc = plan_to_dict(
        plan,
        scenario_sha256=scenario_sha256,
        origin=origin,
        camera_trigger_distance_m=camera_trigger_distance_m,
        inputs=inputs,
    )
    write_plan_doc(doc, path)


def write_plan_doc(doc: Mapping[str, Any], path: str | os.PathLike) -> str:
    """Write a plan document (`plan_to_dict`'s) to `path` atomically, as `write_plan_json`
    does: for a caller that keeps the document (the flight log attaches it); returns its
    compact JSON, the file's text less the newline (what the log attaches: not encoded
    twice)."""
    text = plan_doc_json(doc)
    write_text(path, text + "\n")
    return text


def plan_doc_json(doc: Mapping[str, Any]) -> str:
    """A plan document's compact JSON: plan.json's text less its newline."""
    return json.dumps(doc, separators=(",", ":"))


def read_plan_json(path: str | os.PathLike) -> dict[str, Any]:
    """The plan document at `path`, read strictly: a regular file of at most `MAX_PLAN_BYTES`
    that `parse_plan_json` accepts; `UserError` (one line naming the file and the item)."""
    try:
        data = read_bounded(path, MAX_PLAN_BYTES, "plan.json")
    except InputFileError as e:
        raise UserError(f"{path}: not a readable plan.json ({e.problem})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: not a readable plan.json ({e})") from None
    return parse_plan_json(text, str(path))


def parse_plan_json(text: str, where: str) -> dict[str, Any]:
    """The plan document of JSON `text` (named `where` in messages): schema `SCHEMA` and every
    check of `sim.log.plan_strict.check_plan_document` (finite numbers, known kinds, a
    continuous track, a monotone profile, sizes within bounds); `UserError` otherwise."""
    try:
        doc = loads_plan(text)
    except (ValueError, RecursionError) as e:
        raise UserError(f"{where}: not a readable plan.json ({e})") from None
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
        raise UserError(f"{where}: schema is not {SCHEMA!r}")
    try:
        check_plan_document(doc)
    except PlanDocumentError as e:
        raise UserError(f"{where}: {e}") from None
    return doc


def trajectory_from_dict(doc: Mapping[str, Any]) -> Trajectory:
    """The exact Trajectory of a plan.json document (its `primitives` and `altitude_profile`);
    ValueError, naming what is missing, for a document that lacks them."""
    try:
        prims = tuple(
            Primitive(
                float(x),
                float(y),
                float(yaw),
                float(ln),
                float(k),
                str(kind),
                int(i),
                float(rest[0]) if rest else 0.0,
            )
            for x, y, yaw, ln, k, kind, i, *rest in doc["primitives"]
        )
        prof = doc["altitude_profile"]
        s_m = np.asarray(prof["s_m"], dtype=float)
        z_m = np.asarray(prof["z_m"], dtype=float)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"plan document lacks primitives / altitude_profile ({e!r})") from None
    if not prims:
        raise ValueError("plan document has no primitives")
    if s_m.shape != z_m.shape or s_m.size < 1:
        raise ValueError("plan altitude_profile needs equal-length s_m and z_m")
    return Trajectory(primitives=prims, alt_s_m=s_m, alt_z_m=z_m, closed=bool(doc.get("closed")))


def trajectory_and_wind(doc: Mapping[str, Any]) -> tuple[Trajectory, tuple[float, float]]:
    """The plan document's Trajectory (`trajectory_from_dict`) and the wind it was planned in
    (`wind_enu_mps`, east and north m/s; still air when absent)."""
    w = doc.get("wind_enu_mps") or (0.0, 0.0)
    return trajectory_from_dict(doc), (float(w[0]), float(w[1]))
