"""Terrain: ground height over the local ENU frame, bilinear on a regular grid.

The planner flies the coverage altitude above the ground under the aircraft, z = g(x, y) + h,
and an obstacle's height is above its own ground (the highest ground under its footprint). g is
the bilinear interpolation of a digital elevation model resampled on a regular ENU grid
(`sim.geo.geotiff.load_geotiff` reads a GeoTIFF into one): with nodes (x0 + i dx, y0 + j dy) and
heights Z[j, i],

    g(x, y) = (1 - a)(1 - b) Z[j, i] + a (1 - b) Z[j, i+1] + (1 - a) b Z[j+1, i] + a b Z[j+1, i+1]

with i + a = (x - x0) / dx, j + b = (y - y0) / dy (the standard bilinear form, e.g. Press et al.,
Numerical Recipes, 3rd ed., eq. 3.6.5). Outside the grid the nearest edge value is used (the
loader checks that the grid covers the field; turns beyond it see the edge's height).

Heights are metres in the ENU frame: z = 0 is the height of the origin (`origin.alt_m` is
subtracted from the elevations above sea level).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Terrain"]


@dataclass(frozen=True, eq=False)
class Terrain:
    """Ground heights z_m[j, i] (metres, ENU) at the nodes (x0_m + i dx_m, y0_m + j dy_m)."""

    x0_m: float
    y0_m: float
    dx_m: float
    dy_m: float
    z_m: np.ndarray  # (ny, nx)
    # What the heights are measured from, as the source states it (descriptive: plan.json and
    # the report carry it); z is relative to the origin's altitude in that datum.
    vertical_datum: str = ""

    def __post_init__(self) -> None:
        z = np.asarray(self.z_m, dtype=float)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise ValueError(f"terrain heights must be a (ny >= 2, nx >= 2) grid, got {z.shape}")
        if not np.all(np.isfinite(z)):
            raise ValueError("terrain heights must be finite (no-data cells inside the grid?)")
        for name in ("x0_m", "y0_m", "dx_m", "dy_m"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"terrain {name} must be finite")
        if not (self.dx_m > 0 and self.dy_m > 0):
            raise ValueError("terrain dx_m and dy_m must be positive")
        z.setflags(write=False)
        object.__setattr__(self, "z_m", z)

    @property
    def bounds_m(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the grid nodes."""
        ny, nx = self.z_m.shape
        return (
            self.x0_m,
            self.y0_m,
            self.x0_m + (nx - 1) * self.dx_m,
            self.y0_m + (ny - 1) * self.dy_m,
        )

    def covers(self, x_m: np.ndarray, y_m: np.ndarray, tol_m: float = 1e-6) -> bool:
        x0, y0, x1, y1 = self.bounds_m
        x, y = np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float)
        return bool(
            np.all((x >= x0 - tol_m) & (x <= x1 + tol_m) & (y >= y0 - tol_m) & (y <= y1 + tol_m))
        )

    def height_m(self, x_m: np.ndarray | float, y_m: np.ndarray | float) -> np.ndarray:
        """Ground height at each point (bilinear; edge value outside the grid), vectorised."""
        x, y = np.broadcast_arrays(np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float))
        ny, nx = self.z_m.shape
        fx = np.clip((x - self.x0_m) / self.dx_m, 0.0, nx - 1.0)
        fy = np.clip((y - self.y0_m) / self.dy_m, 0.0, ny - 1.0)
        i = np.minimum(np.floor(fx).astype(np.int64), nx - 2)
        j = np.minimum(np.floor(fy).astype(np.int64), ny - 2)
        a, b = fx - i, fy - j
        z = self.z_m
        return (
            (1 - a) * (1 - b) * z[j, i]
            + a * (1 - b) * z[j, i + 1]
            + (1 - a) * b * z[j + 1, i]
            + a * b * z[j + 1, i + 1]
        )

    def max_under_m(self, polygon_xy: object, step_m: float | None = None) -> float:
        """Highest ground under a polygon (its vertices and a grid of points inside its bbox)."""
        from shapely import contains_xy
        from shapely.geometry import Polygon

        xy = np.asarray(polygon_xy, dtype=float)
        poly = Polygon(xy)
        step = step_m or 0.5 * min(self.dx_m, self.dy_m)
        x0, y0, x1, y1 = poly.bounds
        gx, gy = np.meshgrid(np.arange(x0, x1 + step, step), np.arange(y0, y1 + step, step))
        inside = contains_xy(poly, gx, gy)
        pts_x = np.concatenate([xy[:, 0], gx[inside]])
        pts_y = np.concatenate([xy[:, 1], gy[inside]])
        return float(np.max(self.height_m(pts_x, pts_y)))

    def max_slope_rad(self) -> float:
        """Steepest slope of the grid's facets along x or y."""
        z = self.z_m
        sx = np.abs(np.diff(z, axis=1)) / self.dx_m
        sy = np.abs(np.diff(z, axis=0)) / self.dy_m
        return float(math.atan(max(float(sx.max()), float(sy.max()))))
