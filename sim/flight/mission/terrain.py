"""The terrain an ArduPlane knows, and what it does with it: AP_Terrain's grid and lookahead and
Plane's terrain-relative altitude target, re-implemented from ArduPilot's documentation and
source descriptions (no code copied).

Followed:
- AP_Terrain (libraries/AP_Terrain; parameters TERRAIN_ENABLE "enable terrain data ... stored
  on the SD card ... requested from the ground station", TERRAIN_SPACING "distance between
  terrain grid points in meters", default 100): heights on a grid of TERRAIN_SPACING whose
  grids "start on integer degrees" (`calculate_grid_info`), the height at a point the bilinear
  interpolation of the four grid nodes around it (`height_amsl`).
  Here the grid is the scenario's terrain (`planner.geometry.terrain.Terrain`) sampled at the
  nodes of a regular ENU grid of that spacing whose lines fall where ArduPilot's do near the
  origin (`grid_anchor_xy`: the nodes are offsets north and east of the integer-degree corner,
  measured as ArduPilot measures distances; over a field of a few kilometres the ENU frame and
  ArduPilot's flat offsets agree to well under a metre).
- AP_Terrain::lookahead(bearing, distance, climb_ratio): from the aircraft, step TERRAIN_SPACING
  along the bearing until `distance` is used up; at each step the climb allowed grows by
  climb_ratio x spacing, and the extra height needed is the largest (h(step) - h(here) - climb),
  at least 0.
- Plane::lookahead_adjustment (ArduPlane/altitude.cpp): distance = min(distance to the next
  waypoint, TERRAIN_LOOKAHD) ("the lookahead will never extend beyond the next waypoint when in
  AUTO mode"), bearing = the bearing to the target, climb_ratio = 0.5 x the TECS climb-rate limit
  (TECS_CLMB_MAX) / ground speed (no lookahead below 1 m/s); when the glide slope descends
  towards the waypoint (offset < 0) the offset is added; the result is clipped to [0, 1000] m.
- Plane's terrain target (set_target_altitude_location, calc_altitude_error_cm): with a
  terrain-frame waypoint the target is a height above the terrain under the aircraft,
  terrain_alt + lookahead, so the height demand is h(aircraft) + terrain_alt + lookahead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.geometry.terrain import Terrain
from sim.geo.geodesy import Origin

LOOKAHEAD_MAX_M = 1000.0  # Plane::lookahead_adjustment's constraint
LOOKAHEAD_CLIMB_SHARE = 0.5  # "50% of the maximum climb rate ... to give a bit more margin"
LOOKAHEAD_MIN_GROUNDSPEED_MPS = 1.0
LOCATION_SCALING_M_PER_DEG = 111318.84502145034  # ArduPilot's LOCATION_SCALING_FACTOR x 1e7


@dataclass(frozen=True)
class TerrainGrid:
    """Terrain heights (ENU z, metres above the origin's datum) at the nodes
    (x0_m + i spacing_m, y0_m + j spacing_m): z_m[j, i]. Bilinear between nodes; outside the grid
    the nearest edge value (`Terrain.height_m`, the same interpolation)."""

    spacing_m: float
    terrain: Terrain

    def height_m(self, x_m, y_m):
        """The terrain height the vehicle knows at (x, y): bilinear on the grid."""
        return self.terrain.height_m(x_m, y_m)

    def lookahead_m(
        self, x_m: float, y_m: float, bearing_rad: float, distance_m: float, climb_ratio: float
    ) -> float:
        """AP_Terrain::lookahead (module docstring): the extra height needed to stay above the
        terrain `distance_m` ahead along the ENU yaw `bearing_rad`, climbing `climb_ratio`."""
        if distance_m <= 0.0 or climb_ratio <= 0.0:
            return 0.0
        s = self.spacing_m
        n = max(1, math.ceil(distance_m / s - 1e-9))  # AP: one step while distance > 0
        k = np.arange(1, n + 1, dtype=float)
        xs = x_m + k * s * math.cos(bearing_rad)
        ys = y_m + k * s * math.sin(bearing_rad)
        rise = self.height_m(xs, ys) - float(self.height_m(x_m, y_m)) - climb_ratio * s * k
        return max(0.0, float(np.max(rise)))


def grid_anchor_xy(origin: Origin) -> tuple[float, float]:
    """Where AP_Terrain's grid lines fall, as the ENU (x, y) of a node: the integer-degree
    south-west corner of the origin's cell, placed as ArduPilot measures a distance
    (Location::get_distance_NE: LOCATION_SCALING_FACTOR metres per degree north, times the
    cosine of the mean latitude east), so that the nodes near the origin are where the
    vehicle's are."""
    lat, lon = math.floor(origin[0]), math.floor(origin[1])
    north = (origin[0] - lat) * LOCATION_SCALING_M_PER_DEG
    mean_lat = math.radians(0.5 * (origin[0] + lat))
    east = (origin[1] - lon) * LOCATION_SCALING_M_PER_DEG * math.cos(mean_lat)
    return -east, -north


def vehicle_terrain(terrain: Terrain, spacing_m: float, origin: Origin) -> TerrainGrid:
    """The scenario's terrain as the vehicle knows it: sampled at the nodes of AP_Terrain's grid
    of `spacing_m` (anchored at `grid_anchor_xy`) that cover the terrain's extent and one node
    beyond it."""
    if not (math.isfinite(spacing_m) and spacing_m > 0.0):
        raise ValueError(f"TERRAIN_SPACING must be positive, got {spacing_m}")
    ax, ay = grid_anchor_xy(origin)
    x0, y0, x1, y1 = terrain.bounds_m
    i0, i1 = math.floor((x0 - ax) / spacing_m), math.ceil((x1 - ax) / spacing_m)
    j0, j1 = math.floor((y0 - ay) / spacing_m), math.ceil((y1 - ay) / spacing_m)
    xs = ax + spacing_m * np.arange(i0, max(i1, i0 + 1) + 1)
    ys = ay + spacing_m * np.arange(j0, max(j1, j0 + 1) + 1)
    gx, gy = np.meshgrid(xs, ys)
    z = terrain.height_m(gx, gy)
    grid = Terrain(
        float(xs[0]), float(ys[0]), spacing_m, spacing_m, z, vertical_datum=terrain.vertical_datum
    )
    return TerrainGrid(float(spacing_m), grid)


def lookahead_adjustment_m(
    grid: TerrainGrid,
    x_m: float,
    y_m: float,
    bearing_rad: float,
    wp_distance_m: float,
    lookahead_max_m: float,
    climb_max_mps: float,
    groundspeed_mps: float,
    offset_m: float = 0.0,
) -> float:
    """Plane::lookahead_adjustment (module docstring): the lookahead over min(`wp_distance_m`,
    TERRAIN_LOOKAHD = `lookahead_max_m`) at half the climb-rate limit, less a descending glide
    slope's `offset_m` (< 0), within [0, 1000] m."""
    distance = min(max(wp_distance_m, 0.0), lookahead_max_m)
    if distance <= 0.0 or groundspeed_mps < LOOKAHEAD_MIN_GROUNDSPEED_MPS:
        return 0.0
    ratio = LOOKAHEAD_CLIMB_SHARE * climb_max_mps / groundspeed_mps
    ahead = grid.lookahead_m(x_m, y_m, bearing_rad, distance, ratio)
    if offset_m < 0.0:
        ahead += offset_m
    return min(max(ahead, 0.0), LOOKAHEAD_MAX_M)
