"""What `skysweep export` takes from the plan and the scenario: origin, camera, geofence and
the ArduPlane parameters written beside the mission (docs/export.md; issue 19: an export that
keeps the plan's promises when flown as ArduPlane's AUTO mode flies it).

- Origin: plan.json's `origin`; a plan without one takes the scenario's, and without a
  scenario it is refused (no silent default). Both given and more than 1e-7 deg or 1 cm apart:
  refused, naming both.
- Camera: --trigger-distance-m, else the scenario's stations when its camera fires on the
  passes (`camera.trigger_mode: passes`), else the scenario's continuous camera
  (`Scenario.camera_trigger_distance_m`, on from the first waypoint to the last, turns
  included, as the harness flies it), else plan.json's `camera.trigger_distance_m` on the
  passes only; with none, a warning and no commands.
- Geofence (`sim.export.Fence`): the field, the obstacles around it, the barns and keep-out
  zones in it, grown by the horizontal clearance; without a scenario only the track's fence.
- GIS (GeoJSON, KML; `sim.gis_export.GisScene`): the field, its holes (keep-out zones, barns
  with their heights, the rest plain holes), the obstacles with their heights, the clearances
  and the terrain; without a scenario only the plan.
- Altitudes (`export_alt_mode`, --alt): above the terrain when the scenario has a terrain,
  else relative to home; terrain without a terrain is refused. TERRAIN_SPACING from
  --terrain-spacing-m (`with_terrain_spacing`).
- Parameters: `sim.flight.mission.params.exported_params` for the scenario's aircraft (the
  harness's own cruise, stall and trim-throttle numbers, `sim.flight.autopilot.x8.params_for`),
  ArduPlaneParams' defaults without a scenario (said in the file's header).

Every refusal is a one-line `UserError` (exit 2).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from sim.atomic import check_not_inputs, check_target
from sim.errors import UserError
from sim.export import Fence, param_path, plan_origin, plan_trigger_distance_m
from sim.flight.mission.params import ArduPlaneParams, exported_params
from sim.geo.geodesy import Origin
from sim.gis_export import GisScene, scenario_gis_scene
from sim.pipeline import all_obstacles, trigger_of
from sim.scenario.model import Scenario

FENCE_MARGIN_M = 20.0  # the inclusion fence: the field and the track grown by this much
MAX_FENCE_MARGIN_M = 10_000.0  # --fence-margin-m: 1e12 drew an inclusion fence round the globe
ORIGIN_TOLERANCE_DEG = 1e-7  # about 1 cm
ORIGIN_TOLERANCE_ALT_M = 0.01


def export_outputs(output: str | Path, fmt: str) -> list[Path]:
    """The files an export writes: `output`, and for a mission (wpl, plan) the .param beside
    it (`sim.export.param_path`)."""
    outs = [Path(output)]
    if fmt in ("wpl", "plan"):
        outs.append(param_path(output))
    return outs


EXPORT_ELSEWHERE = "write the export elsewhere"


def check_export_inputs(output: str | Path, fmt: str, scn: Scenario) -> None:
    """The files an export writes are none of those the loaded scenario was read from (its own
    file too): checked before anything is written."""
    check_not_inputs(export_outputs(output, fmt), scn.files_read(), EXPORT_ELSEWHERE)


def check_export_paths(plan: str | Path, output: str | Path, fmt: str) -> None:
    """No command writes over its own inputs: neither `output` nor the .param beside it is the
    plan (the scenario and the files it reads: `check_export_inputs`, once it is loaded), and
    a mission is not itself named .param; and neither is a folder, a device, a FIFO or a
    socket (`sim.atomic.check_target`), checked before either is written."""
    outs = export_outputs(output, fmt)
    if len(outs) == 2 and outs[1].resolve() == outs[0].resolve():
        raise UserError(f"{output}: a mission file cannot end in .param (its parameters do)")
    plan_r = Path(plan).resolve()
    for out in outs:
        if out.resolve() == plan_r:
            raise UserError(f"{out}: this is the input plan; write the export elsewhere")
    for out in outs:  # the .param is written first: a mission target refused leaves none
        check_target(out)


def export_origin(
    plan: str | Path, doc: dict[str, Any], scn: Scenario | None, scenario_path: str | None
) -> Origin:
    """The plan's geodetic origin, or the scenario's (see the module docstring)."""
    try:
        planned = plan_origin(doc)
    except ValueError as e:
        raise UserError(f"{plan}: {e}") from None
    if scn is None:
        if planned is None:
            raise UserError(
                f"{plan}: the plan records no geodetic origin (planned before plan.json kept "
                "one); give --scenario SCENARIO.yaml, the scenario it was planned from"
            )
        return planned
    given = scn.origin_lat_lon_alt
    if planned is None:
        return given
    far = max(abs(planned[0] - given[0]), abs(planned[1] - given[1])) > ORIGIN_TOLERANCE_DEG
    if far or abs(planned[2] - given[2]) > ORIGIN_TOLERANCE_ALT_M:
        raise UserError(
            f"{plan}: the plan's origin ({planned[0]:.9f}, {planned[1]:.9f}, {planned[2]:.3f} m) "
            f"is not the origin of {scenario_path} ({given[0]:.9f}, {given[1]:.9f}, "
            f"{given[2]:.3f} m); export with the scenario it was planned from"
        )
    return planned


def export_camera(
    plan: str | Path,
    doc: dict[str, Any],
    scn: Scenario | None,
    trigger_distance_m: float | None,
) -> tuple[dict[str, Any], str | None]:
    """`export_plan`'s camera keyword arguments and a warning (None: commands are written)."""
    if trigger_distance_m is not None:
        return {"trigger_distance_m": trigger_distance_m}, None
    if scn is not None and scn.trigger_mode == "passes":
        # the camera fires at the plan's stations on the passes, and on in the turns
        from sim.log.plan_io import trajectory_and_wind

        try:
            stations = trigger_of(scn, *trajectory_and_wind(doc)).stations
        except ValueError as e:
            raise UserError(f"{plan}: {e}") from None
        turns = scn.camera_trigger_distance_m
        return {"stations": stations, "turn_trigger_distance_m": turns}, None
    if scn is not None:
        # the scenario's camera fires over the whole flight (its timer or odometer): on in the
        # turns too, as the harness verified it (QGC Survey's "trigger in turnarounds")
        return {"trigger_distance_m": scn.camera_trigger_distance_m, "camera_in_turns": True}, None
    planned = plan_trigger_distance_m(doc)
    if planned is not None:
        return {"trigger_distance_m": planned}, None
    return {}, (
        f"the mission has no camera commands: {plan} records no camera trigger distance; "
        "give --trigger-distance-m or --scenario"
    )


def export_fence(scn: Scenario | None, margin_m: float) -> tuple[Fence, list[str]]:
    """The .plan geofence's inputs, and a note when the scenario is missing; `margin_m`
    (--fence-margin-m) in (0, `MAX_FENCE_MARGIN_M`], else UserError."""
    if not (math.isfinite(margin_m) and margin_m > 0.0):
        raise UserError(f"--fence-margin-m: must be a positive number of metres, got {margin_m:g}")
    if margin_m > MAX_FENCE_MARGIN_M:
        raise UserError(
            f"--fence-margin-m: at most {MAX_FENCE_MARGIN_M:g} m, got {margin_m:g} (a geofence "
            "more than 10 km beyond the field and the track keeps the aircraft near neither)"
        )
    if scn is None:
        note = (
            f"no --scenario: the geofence is the planned track grown by {margin_m:g} m, without "
            "the field and without exclusion fences around obstacles"
        )
        return Fence(margin_m=margin_m), [note]
    zones = [*all_obstacles(scn), *(h for h in scn.mission.holes if h.keep_out)]
    fence = Fence(
        field_xy=scn.mission.field_xy,
        footprints_xy=tuple(z.polygon_xy for z in zones),
        names=tuple(z.name or f"obstacle {i}" for i, z in enumerate(zones)),
        clearance_h_m=scn.mission.options.clearance_h_m,
        margin_m=margin_m,
    )
    return fence, []


def nav_params_for(scn: Scenario) -> ArduPlaneParams:
    """The parameters the scenario's mission is exported and verified with: `exported_params`
    for its aircraft (the harness's cruise, stall and trim-throttle numbers,
    `sim.flight.autopilot.x8.params_for`, and its climb and dive limits; over terrain, height
    first: TECS_SPDWEIGHT 0)."""
    from sim.flight.autopilot.x8 import params_for

    af = scn.mission.airframe
    ap = params_for(af)
    return exported_params(
        af.cruise_airspeed_mps,
        ap.stall_airspeed_mps,
        ap.tecs.throttle_cruise_norm,
        af.max_climb_rad,
        af.max_dive_rad,
        terrain=scn.mission.terrain is not None,
    )


def export_params(
    doc: dict[str, Any],
    scn: Scenario | None,
    plan: str | Path,
    scenario_path: str | None,
    output: str | Path,
) -> tuple[ArduPlaneParams, list[str]]:
    """The ArduPlane parameters written beside the mission, and the .param's header lines."""
    if scn is not None:
        airframe = f"the aircraft of {scenario_path}"
        params = nav_params_for(scn)
    else:
        d = ArduPlaneParams()
        airframe = "no --scenario: ArduPlaneParams' defaults, not this aircraft's numbers"
        params = exported_params(
            d.airspeed_cruise_mps, d.airspeed_min_mps / 1.2, d.trim_throttle_pct / 100.0
        )
    comments = [
        f"ArduPlane parameters for {Path(output).name}, written by skysweep export",
        f"plan: {plan}; scenario sha256: {doc.get('scenario_sha256') or 'unknown'}",
        f"verified with skysweep fly --mission {output} --params {param_path(output)}",
        f"AIRSPEED_CRUISE, AIRSPEED_MIN, TRIM_THROTTLE: {airframe}",
    ]
    return params, comments


def export_alt_mode(alt: str | None, scn: Scenario | None, scenario_path: str | None) -> str:
    """--alt, or its default (terrain when the scenario has a terrain, else home); terrain
    without a terrain to measure the heights from is refused."""
    has_terrain = scn is not None and scn.mission.terrain is not None
    if alt is None:
        return "terrain" if has_terrain else "home"
    if alt == "terrain" and not has_terrain:
        where = (
            f"{scenario_path} has no terrain"
            if scn is not None
            else "no --scenario gives the terrain"
        )
        raise UserError(
            f"--alt terrain: {where}; terrain-relative waypoints are heights above a terrain "
            "(use --alt home or --alt amsl)"
        )
    return alt


def with_terrain_spacing(params: ArduPlaneParams, spacing_m: float) -> ArduPlaneParams:
    """`params` with TERRAIN_SPACING `spacing_m` (--terrain-spacing-m); UserError outside
    ArduPlane's range."""
    try:
        return replace(params, terrain_spacing_m=float(spacing_m))
    except ValueError as e:
        raise UserError(f"--terrain-spacing-m: {e}") from None


def export_gis(scn: Scenario | None, fmt: str) -> GisScene | None:
    """The field, holes and obstacles a GeoJSON or KML export shows (None without a scenario,
    and for a mission format)."""
    if scn is None or fmt not in ("geojson", "kml"):
        return None
    return scenario_gis_scene(scn)
