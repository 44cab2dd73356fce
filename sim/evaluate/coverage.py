"""Coverage really achieved: camera frames rasterised over the field, with occlusion by prisms.

The thesis (000_1dbc527427ca7ccc, ch. 3, eq. 3.1 and sec. 5.3) counts a part of the field as
covered when the UAV passed over it within the cover radius and at the coverage altitude. Here
that judgement is made from what a camera really saw: every frame (triggered by time or by
distance, `sim.evaluate.trigger`, from a flown `FlightLog` or from a planned trajectory with its
ideal attitude, `sim.evaluate.frames`) projects its footprint on the flat ground
(`sim.evaluate.camera`, the pinhole form w = 2 h tan(fov / 2) rather than eq. 3.1's chord), a
frame counts only if it is usable (altitude within a band around the coverage altitude, |roll|
and |pitch| under a tilt limit, no corner ray at or above the horizon), and a ground cell counts
as seen by a frame when its centre is inside the footprint and the line of sight from the camera
to it does not pass through an obstacle prism below the prism's top (`sim.evaluate.raster`).

Raster: cells of `resolution_m` over the field's bounding box; cell (j, i) has its centre at
(x0 + (i + 1/2) r, y0 + (j + 1/2) r), `count[j, i]` is the number of usable frames that saw it.
Only cells whose centre is inside the field count toward the field's area, so areas are
multiples of r^2 and exact to a raster cell.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon

from planner.curves.trajectory import Trajectory, TrajectorySamples
from planner.geometry.terrain import Terrain
from planner.mission import CameraSpec, Obstacle
from sim.evaluate.camera import ground_footprints
from sim.evaluate.frames import Frames, frames_from_log, frames_from_plan
from sim.evaluate.raster import (
    RasterGrid,
    field_polygon,
    field_raster,
    gap_polygons,
    rasterise,
    rasterise_on_terrain,
)
from sim.evaluate.trigger import Trigger
from sim.log.flightlog import FlightLog


@dataclass(frozen=True, eq=False)
class CoverageSettings:
    """The evaluator's settings, one per scenario (`sim.pipeline.coverage_settings`).

    coverage_alt_m: the coverage altitude (m above the ground under the aircraft);
    alt_band_m: a frame is usable only within this many metres of it; max_tilt_rad: and with
    |roll| and |pitch| at most this (rad, in (0, pi/2)); resolution_m: the raster's cell side
    (m); min_gap_area_m2: gaps smaller than this (m^2) are left out of `CoverageResult.gaps`
    (still counted in its gap_area_m2); obstacles: prisms that hide the ground behind them
    (heights in m above the ground); holes_xy: rings (ENU m vertices) cut out of the field,
    not to be covered, not counted toward its area; terrain: the ground
    (`planner.geometry.terrain.Terrain`, heights in m) or None for the flat plane z = 0: the
    altitude band is then about the height above the ground under the aircraft, the rays are
    cast onto the terrain, and obstacle heights are above the highest ground under their
    footprint. Checked by the evaluation (`evaluate_frames`), not here."""

    coverage_alt_m: float
    alt_band_m: float = 2.0
    max_tilt_rad: float = math.radians(15.0)
    resolution_m: float = 0.5
    min_gap_area_m2: float = 1.0
    obstacles: Sequence[Obstacle] = ()
    holes_xy: Sequence = ()
    terrain: Terrain | None = None


@dataclass(frozen=True, eq=False)
class CoverageResult:
    """How much of the field the usable frames saw.

    coverage: covered share of the field's (raster) area, 0..1. Areas in m^2 count whole cells
    whose centre is inside the field: field_area_m2 = covered_area_m2 + gap_area_m2.
    gaps: the uncovered parts of the field as unions of raster cells (cell-aligned, so they may
    extend past the field's edge by up to half a cell), largest first; pieces smaller than
    `min_gap_area_m2` are left out of `gaps` but still counted in gap_area_m2. Built at the
    first read, from count and in_field (a union of polygons: ~0.03 s for the many gaps of a
    reference plan, which a sweep's planned coverage never reads).
    count: (ny, nx) int32, number of usable frames that saw each cell; in_field: (ny, nx) bool.
    origin_xy: the raster's lower-left corner (ENU m); cell (j, i) spans
    [x0 + i r, x0 + (i + 1) r] x [y0 + j r, y0 + (j + 1) r].
    frames: every triggered pose; usable: (n_frames,) bool; footprints_xy: (K, 4, 2) the
    footprints of the usable frames (counter-clockwise), K = n_usable_frames.
    """

    coverage: float
    covered_area_m2: float
    field_area_m2: float
    gap_area_m2: float
    min_gap_area_m2: float
    count: np.ndarray
    in_field: np.ndarray
    origin_xy: tuple[float, float]
    resolution_m: float
    n_frames: int
    n_usable_frames: int
    footprints_xy: np.ndarray
    frames: Frames
    usable: np.ndarray

    @functools.cached_property
    def gaps(self) -> tuple[Polygon, ...]:
        ny, nx = self.in_field.shape
        grid = RasterGrid(self.origin_xy[0], self.origin_xy[1], self.resolution_m, nx, ny)
        return gap_polygons(self.in_field & (self.count == 0), grid, self.min_gap_area_m2)


def _no_usable_message(
    frames: Frames,
    valid: np.ndarray,
    alt_ok: np.ndarray,
    tilt_ok: np.ndarray,
    coverage_alt_m: float,
    alt_band_m: float,
    max_tilt_rad: float,
) -> str:
    z = frames.z_m
    return (
        f"no usable camera frames among {len(frames)}: "
        f"{int(np.sum(~alt_ok))} outside the altitude band "
        f"[{coverage_alt_m - alt_band_m:.2f}, {coverage_alt_m + alt_band_m:.2f}] m "
        f"(frames flew at {np.nanmin(z):.2f}..{np.nanmax(z):.2f} m), "
        f"{int(np.sum(~tilt_ok))} over the tilt limit {math.degrees(max_tilt_rad):.1f} deg, "
        f"{int(np.sum(~valid))} with a corner ray at or above the horizon or below ground"
    )


def _check_settings(settings: CoverageSettings) -> None:
    """ValueError for a setting out of its range."""
    coverage_alt_m, alt_band_m = settings.coverage_alt_m, settings.alt_band_m
    max_tilt_rad, resolution_m = settings.max_tilt_rad, settings.resolution_m
    if not (math.isfinite(coverage_alt_m) and coverage_alt_m > 0.0):
        raise ValueError(f"coverage_alt_m must be positive, got {coverage_alt_m}")
    if not (math.isfinite(alt_band_m) and alt_band_m >= 0.0):
        raise ValueError(f"alt_band_m must be non-negative, got {alt_band_m}")
    if not (0.0 < max_tilt_rad < math.pi / 2):
        raise ValueError(f"max_tilt_rad must be in (0, pi/2), got {max_tilt_rad}")
    if not (math.isfinite(resolution_m) and resolution_m > 0.0):
        raise ValueError(f"resolution_m must be positive, got {resolution_m}")


def _require_overlap(frames: Frames, fp: np.ndarray, valid: np.ndarray, field: Polygon) -> None:
    """ValueError unless the flight sees the field at all (its track or a footprint meets it)."""
    pts = np.column_stack([frames.x_m, frames.y_m])
    track = LineString(pts) if len(frames) > 1 else Point(pts[0])
    fp_polys = shapely.polygons(fp[valid])
    if not (track.intersects(field) or bool(np.any(shapely.intersects(fp_polys, field)))):
        raise ValueError(
            "the flight's track and camera footprints do not overlap the field at all "
            "(wrong frame or origin?)"
        )


def evaluate_frames(
    frames: Frames, field_xy, camera: CameraSpec, settings: CoverageSettings
) -> CoverageResult:
    """The shared code path of `evaluate_log` and `evaluate_plan`, over given camera poses
    (`CoverageSettings` for the settings)."""
    _check_settings(settings)
    if len(frames) == 0:
        raise ValueError("no camera frames were triggered")
    obstacles, terrain = settings.obstacles, settings.terrain
    coverage_alt_m, alt_band_m = settings.coverage_alt_m, settings.alt_band_m
    max_tilt_rad = settings.max_tilt_rad
    field = field_polygon(field_xy, settings.holes_xy)
    for ob in obstacles:
        if len(ob.polygon_xy) < 3:
            raise ValueError(f"obstacle {ob.name!r} needs three or more vertices")

    g_nadir = 0.0 if terrain is None else terrain.height_m(frames.x_m, frames.y_m)
    fp, valid = ground_footprints(
        camera, frames.x_m, frames.y_m, frames.z_m - g_nadir, frames.roll_rad, frames.pitch_rad,
        frames.yaw_rad,
    )  # fmt: skip
    _require_overlap(frames, fp, valid, field)

    alt_ok = np.abs(frames.z_m - g_nadir - coverage_alt_m) <= alt_band_m
    tilt_ok = (np.abs(frames.roll_rad) <= max_tilt_rad) & (np.abs(frames.pitch_rad) <= max_tilt_rad)
    usable = valid & alt_ok & tilt_ok
    if not np.any(usable):
        raise ValueError(
            _no_usable_message(
                frames, valid, alt_ok, tilt_ok, coverage_alt_m, alt_band_m, max_tilt_rad
            )
        )

    grid, in_field = field_raster(field, settings.resolution_m)
    r = grid.r
    n_field = int(np.sum(in_field))
    if n_field == 0:
        raise ValueError("field_xy is smaller than one raster cell; use a finer resolution_m")

    cam = np.column_stack([frames.x_m, frames.y_m, frames.z_m])[usable]
    if terrain is None:
        count = rasterise(fp[usable], cam, obstacles, grid)
    else:
        count = rasterise_on_terrain(frames, usable, cam, camera, obstacles, grid, terrain)
    covered = in_field & (count > 0)
    n_cov = int(np.sum(covered))
    cell = r * r
    return CoverageResult(
        coverage=n_cov / n_field,
        covered_area_m2=n_cov * cell,
        field_area_m2=n_field * cell,
        gap_area_m2=(n_field - n_cov) * cell,
        min_gap_area_m2=settings.min_gap_area_m2,
        count=count,
        in_field=in_field,
        origin_xy=(grid.x0, grid.y0),
        resolution_m=r,
        n_frames=len(frames),
        n_usable_frames=int(np.sum(usable)),
        footprints_xy=fp[usable],
        frames=frames,
        usable=usable,
    )


def evaluate_log(
    log: FlightLog, field_xy, camera: CameraSpec, trigger: Trigger, settings: CoverageSettings
) -> CoverageResult:
    """Coverage a flown log achieved over the field (see the module docstring)."""
    if len(log) < 2:
        raise ValueError("flight log needs at least two samples")
    return evaluate_frames(frames_from_log(log, trigger), field_xy, camera, settings)


def evaluate_plan(
    samples_or_trajectory: TrajectorySamples | Trajectory,
    airspeed_mps: float,
    field_xy,
    camera: CameraSpec,
    trigger: Trigger,
    settings: CoverageSettings,
    *,
    pitch_trim_rad: float = 0.0,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
) -> CoverageResult:
    """Coverage a planned path would achieve flown ideally at `airspeed_mps` in the steady
    `wind_enu_mps` (default none), with the body pitched `pitch_trim_rad` above the flight path
    (the level-cruise pitch)."""
    return evaluate_frames(
        frames_from_plan(
            samples_or_trajectory, airspeed_mps, trigger, pitch_trim_rad, wind_enu_mps
        ),
        field_xy,
        camera,
        settings,
    )
