"""Export a plan (plan.json) as a flyable mission or a map track.

The planned tour (thesis 000_1dbc527427ca7ccc, ch. 4: parallel covering segments joined by
Dubins maneuvers, lifted over obstacles) is a chain of lines and circular arcs with a
piecewise-linear altitude profile. An autopilot flies straight legs between waypoints; where
they go (chords of the arcs within `max_deviation_m`, the altitude knots the legs need, never a
cluster closer than the autopilot navigates) is `sim.export_waypoints.plan_waypoints`.

Formats (`export_plan(plan_doc, fmt, path, origin, ...)`):

- "wpl": QGC WPL 110 text (see `sim.log.mavlink_io`): home at index 0 (MAV_FRAME_GLOBAL, AMSL),
  then MAV_CMD_NAV_WAYPOINT items in MAV_FRAME_GLOBAL_RELATIVE_ALT (3): altitudes are relative
  to home, z - h(home), with h the ground height under home (0 on flat ground, the terrain's
  height with a terrain: the plan's z is above the ENU datum at the origin's alt_m).
- "plan": QGroundControl .plan JSON (fileType "Plan", version 1, groundStation, mission
  {version 2, items of type SimpleItem with command/frame/params/autoContinue/doJumpId,
  plannedHomePosition [lat, lon, AMSL alt], cruiseSpeed, hoverSpeed, firmwareType,
  vehicleType 1 = fixed wing, globalPlanAltitudeMode 1 = relative to home}, geoFence,
  rallyPoints), the format documented in QGC's developer guide ("Plan File Format").
- "geojson" / "kml": the plan on the map (`sim.gis_export`): the track, the covering segments,
  home and, with `gis`, the field, holes and obstacles, each a Feature / Placemark with
  properties; [lon, lat, alt] with alt = origin alt_m + z (AMSL; KML altitudeMode absolute, so
  the track stands where it is flown over any ground), rings by RFC 7946's right-hand rule.

Camera triggering: the trigger distance is `trigger_distance_m`, else the plan's
`camera.trigger_distance_m` (or a legacy top-level `trigger_distance_m`). As QGroundControl's
Survey writes a transect without images in the turnarounds (QGC
src/MissionManager/TransectStyleComplexItem.cc, `_buildAndAppendMissionItems` at
CoordTypeSurveyEntry / CoordTypeSurveyExit and `_appendCameraTriggerDistance`: "trigger one
image immediately, both at entry and exit to get full coverage"),
MAV_CMD_DO_SET_CAM_TRIGG_DIST(distance, 0, 1) follows the waypoint that starts each covering
segment and MAV_CMD_DO_SET_CAM_TRIGG_DIST(0, 0, 1) the waypoint that ends it
(MAV_FRAME_MISSION); ArduPlane's do_set_cam_trigg_dist sets the distance and, with param 3 = 1,
takes one picture at once. Without a distance, the mission has no camera commands. A scenario
whose camera fires on the passes (`camera.trigger_mode: passes`) exports its stations instead
(`station_commands`): waypoints at each pass's end stations and at the first and last of its
evenly spaced ones, each followed by the DO_SET_CAM_TRIGG_DIST that fires there, and the turns'
trigger distance (the interval times the cruise airspeed, or the distance) after the pass end.

Geofence and rally point (.plan only; `Fence`, `sim.geo.fence`): the inclusion polygon is the
field and the planned ground track (`plan_doc["trajectory"]`) grown by `Fence.margin_m`; the
exclusion polygons are the obstacles' footprints grown by their clearance, except those the plan
is lifted over (polygon fences have no height). One rally point at home, at the plan's first
altitude above home (QGC rallyPoints version 2: [lat, lon, alt above home]).

Parameters: with `nav_params` (`sim.flight.mission.params.ArduPlaneParams`), a "wpl" or "plan"
mission gets an ArduPilot parameter file beside it (same stem, suffix .param, "NAME,VALUE" lines
after `param_comment_lines`), the parameters the mission is to be flown with.

Size: MAVLink's MISSION_COUNT is a uint16, so a mission of more than 65,535 items with home is
refused (ValueError) before its items are built.

Origin: `origin`, else the plan's own (`plan_doc["origin"]`, `plan_origin`); a plan without one
and no `origin` is refused (ValueError), never placed at a default.

Home: the start of the trajectory, on the ground (origin alt_m + h(home)). Coordinates go through
`sim.geo.geodesy.enu_to_geodetic` around `origin` (lat_deg, lon_deg, alt_m).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from planner.geometry.terrain import Terrain
from sim.atomic import write_text
from sim.evaluate.trigger import PassStations
from sim.export_waypoints import (
    ALT_TOLERANCE_M,
    ARC_INSET_M,
    TurnOffsets,
    Waypoints,
    check_item_count,
    plan_waypoints,
)
from sim.flight.mission.params import ArduPlaneParams
from sim.geo.fence import XY, exclusions_xy, inclusion_xy, lat_lon_ring
from sim.geo.geodesy import Origin, check_origin, enu_to_geodetic
from sim.gis_export import GisScene, GisTrack, geojson_dict, kml_text
from sim.log.mavlink_io import (
    MAV_CMD_DO_SET_CAM_TRIGG_DIST,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_MISSION,
    MissionItem,
    wpl_text,
)
from sim.log.mission_files import write_param_file
from sim.log.plan_io import trajectory_from_dict
from sim.scenario.bounds import RANGES

Format = Literal["wpl", "plan", "geojson", "kml"]
FORMATS: tuple[str, ...] = ("wpl", "plan", "geojson", "kml")
AltMode = Literal["home", "terrain", "amsl"]
ALT_MODES: tuple[str, ...] = ("home", "terrain", "amsl")
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_TERRAIN_ALT = 10
ALT_FRAMES = {
    "home": MAV_FRAME_GLOBAL_RELATIVE_ALT,
    "amsl": MAV_FRAME_GLOBAL,
    "terrain": MAV_FRAME_GLOBAL_TERRAIN_ALT,
}
# QGC's QGroundControlQmlGlobal::AltMode: 1 relative, 2 absolute, 4 terrain frame
QGC_ALT_MODES = {"home": 1, "amsl": 2, "terrain": 4}
QGC_ITEM_ALT_MODES = {
    MAV_FRAME_GLOBAL_RELATIVE_ALT: 1,
    MAV_FRAME_GLOBAL: 2,
    MAV_FRAME_GLOBAL_TERRAIN_ALT: 4,
}
WHAT_ALT = {
    "terrain": "above the terrain (MAV_FRAME_GLOBAL_TERRAIN_ALT, frame 10)",
    "amsl": "above mean sea level (MAV_FRAME_GLOBAL, frame 0)",
}
BAND_FRACTION = 0.25  # amsl / terrain: the legs stay within this share of the camera's band
PROFILE_STEP_M = 1.0  # where the height above the terrain is sampled for its knots
MAV_TYPE_FIXED_WING = 1
MAV_AUTOPILOT_ARDUPILOTMEGA = 3  # the missions are verified as ArduPlane flies them


def plan_origin(plan_doc: Mapping[str, Any]) -> Origin | None:
    """The plan's geodetic origin (`"origin": {lat_deg, lon_deg, alt_m}`), None if it has
    none; ValueError for one that is not a valid geodetic point."""
    o = plan_doc.get("origin")
    if o is None:
        return None
    try:
        return check_origin((o["lat_deg"], o["lon_deg"], o["alt_m"]))
    except (KeyError, TypeError) as e:
        raise ValueError(f"the plan's origin is not {{lat_deg, lon_deg, alt_m}}: {o!r}") from e


def plan_trigger_distance_m(plan_doc: Mapping[str, Any]) -> float | None:
    """The camera's trigger distance the plan records (`camera.trigger_distance_m`, or a
    top-level `trigger_distance_m`), None when it has none."""
    cam = plan_doc.get("camera")
    d = cam.get("trigger_distance_m") if isinstance(cam, Mapping) else None
    return plan_doc.get("trigger_distance_m") if d is None else d


@dataclass(frozen=True)
class Fence:
    """What the .plan geofence is made of, in the plan's ENU metres: the field (None: the
    ground track alone), the footprints that get exclusion fences grown by `clearance_h_m`,
    with their names, and the margin the inclusion fence keeps around the field and track."""

    field_xy: XY | None = None
    footprints_xy: tuple[XY, ...] = ()
    names: tuple[str, ...] = ()
    clearance_h_m: float = 0.0
    margin_m: float = 20.0


def station_commands(
    stations: PassStations, turn_trigger_distance_m: float | None = None
) -> list[tuple[float, tuple[float, ...]]]:
    """MAV_CMD_DO_SET_CAM_TRIGG_DIST commands (the distance along the plan of the waypoint
    each follows, its seven params) that fire a camera at `stations`, or next to them.

    An autopilot's camera odometer (ArduPilot's CAM_TRIGG_DIST) fires when the distance flown
    since the last photo reaches the trigger distance, and param 3 = 1 fires once at once. So
    per pass, with stations sa, then evenly from ia to ib d apart, then sb: at sa (0, 0, 1), one
    photo and the odometer off; at ia (d, 0, 1), a photo and every d metres; at ib (0, 0, 1),
    off and a photo (the odometer's own may come a moment before it: at most one duplicate, no
    miss); at sb (d_turn, 0, 1), a photo and every `turn_trigger_distance_m` in the turn after
    it (0: none). A pass evenly spaced from end to end: (d, 0, 1) at sa, (d_turn, 0, 1) at sb;
    one station: (d_turn, 0, 1) there."""
    d_turn = 0.0 if turn_trigger_distance_m is None else float(turn_trigger_distance_m)
    if not (math.isfinite(d_turn) and d_turn >= 0.0):
        raise ValueError(f"turn_trigger_distance_m must be >= 0, got {turn_trigger_distance_m}")
    out: list[tuple[float, tuple[float, ...]]] = []

    def cmd(s_m: float, dist_m: float) -> None:
        out.append((float(s_m), (float(dist_m), 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)))

    for pid in np.unique(stations.pass_id):
        st = np.sort(stations.s_m[stations.pass_id == pid])
        if st.size == 1:
            cmd(st[0], d_turn)
            continue
        gaps = np.diff(st)
        if (
            st.size >= 4
            and abs(gaps[0] - gaps[-1]) < 1e-6
            and np.ptp(gaps[1:-1]) < 1e-6
            and (abs(gaps[0] - gaps[1]) > 1e-6)
        ):
            cmd(st[0], 0.0)
            cmd(st[1], float(gaps[1]))
            cmd(st[-2], 0.0)
        else:
            cmd(st[0], float(np.mean(gaps)))
        cmd(st[-1], d_turn)
    return out


@dataclass(frozen=True)
class MavMission:
    """A MAVLink mission: home (lat, lon, AMSL alt) and items (NAV waypoints relative to home,
    camera commands), plus the waypoints in ENU and geodetic."""

    home: tuple[float, float, float]
    items: tuple[MissionItem, ...]
    waypoints: Waypoints
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    datum_alt_m: float = 0.0  # AMSL altitude of the plan's z = 0 (the origin's alt_m)
    notes: tuple[str, ...] = ()  # what the export left out, for the user (e.g. fences)
    alt_mode: str = "home"  # the waypoints' altitude frame (`ALT_FRAMES`)
    alt_tol_m: float = 0.0  # the altitude knots keep the straight legs this close


def build_mission(
    plan_doc: Mapping[str, Any],
    origin: Origin | None = None,
    *,
    max_deviation_m: float = 2.0,
    trigger_distance_m: float | None = None,
    terrain: Terrain | None = None,
    stations: PassStations | None = None,
    turn_trigger_distance_m: float | None = None,
    camera_in_turns: bool = False,
    arc_inset_m: float = 0.0,
    offsets: TurnOffsets | None = None,
    alt_mode: AltMode = "home",
    coverage_band_m: float | None = None,
) -> MavMission:
    """The mission of a plan, around `origin` (default: the plan's own, `plan_origin`);
    `terrain` (the scenario's) gives the ground height under home. With `stations` (a camera
    fired on the passes, `sim.evaluate.pass_stations`) the camera commands are those of
    `station_commands` instead of one trigger distance. `alt_mode` (`altitude_knots`): "home"
    (relative to home, frame 3), "terrain" (above the terrain, frame 10; needs `terrain`) or
    "amsl" (frame 0); for the last two the knots follow `coverage_band_m`."""
    if origin is None:
        origin = plan_origin(plan_doc)
        if origin is None:
            raise ValueError("the plan has no geodetic origin and none was given")
    origin = check_origin(origin)
    profile, tol = altitude_knots(plan_doc, alt_mode, terrain, coverage_band_m)
    knots = {"alt_profile": profile, "alt_tol_m": tol}
    if stations is not None:
        if trigger_distance_m is not None:
            raise ValueError("give either trigger_distance_m or stations, not both")
        cams = station_commands(stations, turn_trigger_distance_m)
        wp = plan_waypoints(
            plan_doc, max_deviation_m, [c[0] for c in cams], arc_inset_m, offsets=offsets, **knots
        )
    else:
        wp = plan_waypoints(plan_doc, max_deviation_m, (), arc_inset_m, offsets=offsets, **knots)
    if trigger_distance_m is None:
        trigger_distance_m = plan_trigger_distance_m(plan_doc)
    if trigger_distance_m is not None:
        trigger_distance_m = float(trigger_distance_m)
        lo, hi, _why = RANGES["trigger_distance_m"]  # the scenario's camera is held to the same
        if not (math.isfinite(trigger_distance_m) and lo <= trigger_distance_m <= hi):
            raise ValueError(
                f"trigger_distance_m must be in [{lo:g}, {hi:g}] m, got {trigger_distance_m:g}"
            )
    after = camera_items(
        wp, cams if stations is not None else None, trigger_distance_m, camera_in_turns
    )
    check_item_count(1 + len(wp.s_m) + sum(len(v) for v in after.values()))
    lat, lon, _ = enu_to_geodetic(wp.x_m, wp.y_m, wp.z_m, origin)
    h_home = 0.0 if terrain is None else float(terrain.height_m(wp.x_m[0], wp.y_m[0]))
    hlat, hlon, _ = enu_to_geodetic(wp.x_m[0], wp.y_m[0], h_home, origin)
    home = (float(hlat), float(hlon), origin[2] + h_home)
    if alt_mode == "terrain":
        assert terrain is not None
        alt = wp.z_m - terrain.height_m(wp.x_m, wp.y_m)
    else:
        alt = wp.z_m + (origin[2] if alt_mode == "amsl" else -h_home)
    items: list[MissionItem] = []
    for k in range(len(wp.s_m)):
        items.append(
            MissionItem(
                MAV_CMD_NAV_WAYPOINT,
                ALT_FRAMES[alt_mode],  # type: ignore[arg-type]
                (0.0, 0.0, 0.0, 0.0, float(lat[k]), float(lon[k]), float(alt[k])),
            )
        )
        items.extend(after.get(k, ()))
    return MavMission(
        home,
        tuple(items),
        wp,
        np.asarray(lat),
        np.asarray(lon),
        origin[2],
        alt_mode=alt_mode,
        alt_tol_m=tol,
    )


def altitude_knots(
    plan_doc: Mapping[str, Any],
    alt_mode: str,
    terrain: Terrain | None,
    coverage_band_m: float | None,
) -> tuple[tuple[np.ndarray, np.ndarray] | None, float]:
    """The profile the waypoints' altitude knots follow and their tolerance, by `alt_mode`:
    "home" the plan's altitude within `ALT_TOLERANCE_M` (as before the modes); "amsl" the same
    profile within `BAND_FRACTION` of the camera's band, so that ArduPlane's straight glide
    slope between two waypoints (Plane::setup_glide_slope) keeps the planned height in the band
    (Ramer-Douglas-Peucker on (s, z), `profile_knots_s`: the points are chosen by the band, not
    by a spacing); "terrain" the height above the terrain, sampled every `PROFILE_STEP_M` along
    the plan, within that same tolerance (ArduPlane slides the height above the terrain
    linearly between two terrain-frame waypoints)."""
    if alt_mode not in ALT_MODES:
        raise ValueError(
            f"the altitude mode must be one of {', '.join(ALT_MODES)}, got {alt_mode!r}"
        )
    if alt_mode == "home":
        return None, ALT_TOLERANCE_M
    band = 2.0 if coverage_band_m is None or coverage_band_m <= 0.0 else float(coverage_band_m)
    tol = BAND_FRACTION * band
    if alt_mode == "amsl":
        return None, tol
    if terrain is None:
        raise ValueError("terrain-relative waypoints need the scenario's terrain")
    traj = trajectory_from_dict(plan_doc)
    grid = np.arange(0.0, traj.length_m, PROFILE_STEP_M)
    s = np.union1d(np.concatenate([grid, [traj.length_m]]), traj.alt_s_m)
    smp = traj.sample_at(s)
    return (s, smp.z_m - terrain.height_m(smp.x_m, smp.y_m)), tol


def camera_items(
    wp: Waypoints,
    cams: list[tuple[float, tuple[float, ...]]] | None,
    trigger_distance_m: float | None,
    camera_in_turns: bool = False,
) -> dict[int, list[MissionItem]]:
    """The camera commands after each waypoint index: the station commands `cams`, or with a
    trigger distance (distance, 0, 1) after a segment's first waypoint and (0, 0, 1) after its
    last (QGC's Survey, see the module docstring); with `camera_in_turns` (QGC Survey's
    "trigger in turnarounds", for a camera that fires over the whole flight) on after the first
    waypoint, (distance, 0, 1) again at both ends of every pass, off after the last."""

    def cam(params: tuple[float, ...]) -> MissionItem:
        return MissionItem(MAV_CMD_DO_SET_CAM_TRIGG_DIST, MAV_FRAME_MISSION, params)  # type: ignore[arg-type]

    after: dict[int, list[MissionItem]] = {}
    if cams is not None:
        for s_cam, params in cams:
            k = int(np.argmin(np.abs(wp.s_m - s_cam)))
            after.setdefault(k, []).append(cam(params))
    elif trigger_distance_m is not None and camera_in_turns:
        # on at the start; at each pass's ends (d, 0, 1): a photo there and the odometer
        # restarted, so every pass is photographed from its first metre whatever the turn
        # before it flew; off after the last waypoint
        on = (trigger_distance_m, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
        after[0] = [cam(on)]
        for k, _seg in (*wp.trigger_on, *wp.trigger_off):
            if k != 0 and not after.get(k):
                after[k] = [cam(on)]
        after.setdefault(len(wp.s_m) - 1, []).append(cam((0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)))
    elif trigger_distance_m is not None:
        for k, _seg in wp.trigger_on:
            after.setdefault(k, []).append(cam((trigger_distance_m, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)))
        for k, _seg in wp.trigger_off:
            after.setdefault(k, []).insert(0, cam((0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)))
    return after


def qgc_plan_dict(
    mission: MavMission,
    *,
    cruise_speed_mps: float = 17.0,
    fence_polygons: Sequence[Mapping[str, Any]] = (),
    rally_points: Sequence[Sequence[float]] = (),
) -> dict[str, Any]:
    """The QGroundControl .plan document of a mission, with its geoFence polygons
    ({inclusion, polygon, version 1}) and rally points ([lat, lon, alt above home])."""
    items = []
    for k, it in enumerate(mission.items):
        item: dict[str, Any] = {
            "autoContinue": bool(it.autocontinue),
            "command": int(it.command),
            "doJumpId": k + 1,
            "frame": int(it.frame),
            "params": [float(v) for v in it.params],
            "type": "SimpleItem",
        }
        if it.is_nav:
            item["AMSLAltAboveTerrain"] = None
            item["Altitude"] = float(it.params[6])
            item["AltitudeMode"] = QGC_ITEM_ALT_MODES.get(int(it.frame), 1)
        items.append(item)
    return {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [dict(p) for p in fence_polygons], "version": 2},
        "groundStation": "skysweep",
        "mission": {
            "cruiseSpeed": float(cruise_speed_mps),
            "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA,
            "globalPlanAltitudeMode": QGC_ALT_MODES.get(mission.alt_mode, 1),
            "hoverSpeed": 5,
            "items": items,
            "plannedHomePosition": [float(v) for v in mission.home],
            "vehicleType": MAV_TYPE_FIXED_WING,
            "version": 2,
        },
        "rallyPoints": {"points": [[float(v) for v in p] for p in rally_points], "version": 2},
        "version": 1,
    }


def track_xy(plan_doc: Mapping[str, Any]) -> np.ndarray:
    """The plan's ground track: its `trajectory` samples, or the trajectory sampled 1 m apart
    when the document has none."""
    samples = np.asarray(plan_doc.get("trajectory") or [], dtype=float)
    if samples.ndim == 2 and len(samples) >= 2:
        return samples[:, :2]
    smp = trajectory_from_dict(plan_doc).sample(1.0)
    return np.column_stack([smp.x_m, smp.y_m])


def fence_polygons(
    plan_doc: Mapping[str, Any], fence: Fence, origin: Origin
) -> tuple[list[dict[str, Any]], list[str]]:
    """The .plan geoFence polygons of `fence` (see the module docstring) and the notes on the
    footprints left without one."""
    track = track_xy(plan_doc)
    polys = [
        {"inclusion": True, "polygon": inclusion_xy(track, fence.field_xy, fence.margin_m)},
    ]
    fences, crossed = exclusions_xy(fence.footprints_xy, fence.clearance_h_m, track)
    polys += [{"inclusion": False, "polygon": xy} for xy in fences]
    names = [fence.names[i] if i < len(fence.names) else f"#{i}" for i in crossed]
    notes = [
        f"no exclusion fence for {n!r}: the plan is lifted over it (polygon fences have no height)"
        for n in names
    ]
    out = [
        {
            "inclusion": p["inclusion"],
            "polygon": [[round(a, 8), round(o, 8)] for a, o in lat_lon_ring(p["polygon"], origin)],
            "version": 1,
        }
        for p in polys
    ]
    return out, notes


def altitude_notes(
    mission: MavMission, terrain: Terrain | None, origin: Origin, nav: ArduPlaneParams | None
) -> tuple[str, ...]:
    """The export summary's lines on the altitudes: the count of waypoints and the tolerance of
    their knots; for terrain-relative waypoints what the vehicle needs (terrain data at
    TERRAIN_SPACING) and how far its grid is from the scenario's terrain under them; for AMSL
    ones the vertical datum they are in."""
    n = len(mission.waypoints.s_m)
    notes = list(mission.notes)
    if mission.alt_mode == "home":
        return tuple(notes)
    what = WHAT_ALT[mission.alt_mode]
    notes.append(
        f"{n} waypoints {what}, placed so that ArduPlane's straight altitude legs between them "
        f"stay within {mission.alt_tol_m:g} m of the planned profile"
    )
    if mission.alt_mode == "amsl":
        datum = terrain.vertical_datum if terrain is not None and terrain.vertical_datum else ""
        notes.append(
            f"AMSL altitudes are the origin's alt_m ({origin[2]:g} m) + the plan's z"
            + (f", in the terrain's vertical datum: {datum}" if datum else "")
        )
        return tuple(notes)
    from sim.flight.mission.terrain import vehicle_terrain

    spacing = (nav or ArduPlaneParams()).terrain_spacing_m
    assert terrain is not None
    wp = mission.waypoints
    grid = vehicle_terrain(terrain, spacing, origin)
    xs = np.interp(np.arange(0.0, wp.s_m[-1], PROFILE_STEP_M), wp.s_m, wp.x_m)
    ys = np.interp(np.arange(0.0, wp.s_m[-1], PROFILE_STEP_M), wp.s_m, wp.y_m)
    off = float(np.max(np.abs(grid.height_m(xs, ys) - terrain.height_m(xs, ys)), initial=0.0))
    notes.append(
        f"the vehicle needs terrain data at TERRAIN_SPACING {spacing:g} m for the whole "
        "mission, on its SD card (APM/TERRAIN) or sent by the ground station on request "
        "(Mission Planner and MAVProxy do, QGroundControl does not), and TERRAIN_ENABLE 1 "
        f"(in the .param); that grid differs from the scenario's terrain by up to {off:.2f} m "
        "under the legs"
    )
    return tuple(notes)


def param_path(path: str | os.PathLike) -> Path:
    """The .param file beside a mission file (same stem)."""
    return Path(path).with_suffix(".param")


def export_plan(
    plan_doc: Mapping[str, Any],
    fmt: Format,
    path: str | os.PathLike,
    origin: Origin | None = None,
    *,
    max_deviation_m: float = 2.0,
    trigger_distance_m: float | None = None,
    cruise_speed_mps: float = 17.0,
    terrain: Terrain | None = None,
    stations: PassStations | None = None,
    turn_trigger_distance_m: float | None = None,
    camera_in_turns: bool = False,
    fence: Fence | None = None,
    nav_params: ArduPlaneParams | None = None,
    param_comment_lines: Sequence[str] = (),
    gis: GisScene | None = None,
    offsets: TurnOffsets | None = None,
    alt_mode: AltMode = "home",
    coverage_band_m: float | None = None,
) -> MavMission:
    """Write the plan as `fmt` ("wpl", "plan", "geojson", "kml") to `path` (atomically), and
    for "wpl" and "plan" with `nav_params` the .param file beside it (`param_path`). A .plan
    gets the geofence of `fence` (default: the ground track grown by 20 m) and a rally point
    at home; "geojson" and "kml" get the field, holes and obstacles of `gis`
    (`sim.gis_export`). `offsets` (a mission only) moves the waypoints inside the maneuvers
    sideways (`sim.export_waypoints.TurnOffsets`, learned by `sim.mission_mode.fly_learned`).
    `alt_mode` and `coverage_band_m`: the waypoints' altitudes (`build_mission`); "terrain"
    writes the TERRAIN_ parameters into the .param and says what the vehicle needs
    (`terrain_notes`).

    Returns the MavMission that was written (home, items, waypoints, notes).
    """
    if fmt not in FORMATS:
        raise ValueError(f"export format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if fmt in ("wpl", "plan") and nav_params is not None and param_path(path) == Path(path):
        raise ValueError(f"{path}: the mission cannot be its own .param file; name it otherwise")
    if origin is None:
        origin = plan_origin(plan_doc)
        if origin is None:
            raise ValueError("the plan has no geodetic origin and none was given")
    origin = check_origin(origin)
    mission = build_mission(
        plan_doc,
        origin,
        max_deviation_m=max_deviation_m,
        trigger_distance_m=trigger_distance_m,
        terrain=terrain,
        stations=stations,
        turn_trigger_distance_m=turn_trigger_distance_m,
        camera_in_turns=camera_in_turns,
        # a mission to fly is pre-compensated for ArduPlane's navigation; a map keeps the plan
        arc_inset_m=ARC_INSET_M if fmt in ("wpl", "plan") else 0.0,
        offsets=offsets if fmt in ("wpl", "plan") else None,
        alt_mode=alt_mode if fmt in ("wpl", "plan") else "home",
        coverage_band_m=coverage_band_m,
    )
    if fmt in ("wpl", "plan"):
        mission = replace(mission, notes=altitude_notes(mission, terrain, origin, nav_params))
    if fmt == "wpl":
        text = wpl_text(mission.home, mission.items)
    elif fmt == "plan":
        polys, notes = fence_polygons(plan_doc, fence or Fence(), origin)
        first_alt = (  # the rally point: above home whatever the waypoints' frame
            next(it.params[6] for it in mission.items if it.is_nav)
            if mission.alt_mode == "home"
            else float(mission.waypoints.z_m[0]) - (mission.home[2] - mission.datum_alt_m)
        )
        doc = qgc_plan_dict(
            mission,
            cruise_speed_mps=cruise_speed_mps,
            fence_polygons=polys,
            rally_points=[(*mission.home[:2], first_alt)],
        )
        mission = replace(mission, notes=(*mission.notes, *notes))
        text = json.dumps(doc, indent=2) + "\n"
    else:
        wp = mission.waypoints
        track = GisTrack(mission.lat_deg, mission.lon_deg, wp.z_m, mission.home, origin[2])
        if fmt == "geojson":
            doc = geojson_dict(track, plan_doc, origin, gis)
            text = json.dumps(doc, separators=(",", ":")) + "\n"
        else:
            text = kml_text(track, plan_doc, origin, gis)
        if origin[2] == 0.0:
            note = (
                "the origin's altitude is 0 m AMSL: the map's altitudes are the plan's z above "
                "sea level, under the ground of any higher field; give the scenario an "
                "origin.alt_m (its ground's AMSL height)"
            )
            mission = replace(mission, notes=(*mission.notes, note))
    if fmt in ("wpl", "plan") and nav_params is not None:
        # the .param first: a mission is never left without the parameters it was meant for
        values = nav_params.as_mapping(terrain=mission.alt_mode == "terrain")
        write_param_file(param_path(path), values, param_comment_lines)
    write_text(path, text)
    return mission
