"""Terrain from a GeoTIFF elevation model, resampled on a regular local ENU grid.

The raster is read with rasterio (GDAL). Nodes of an ENU grid over the area needed (the field's
bounding box plus a margin for the turns) are mapped to lon/lat on the ground plane
(`sim.geo.geoinput.enu_to_lonlat`), then to the raster's CRS (rasterio.warp.transform, PROJ inside
GDAL, when the raster is not in lon/lat), then to fractional pixel coordinates by the inverse
of the raster's affine geotransform, and the elevation is sampled there bilinearly (pixel
values at pixel centres; Press et al., Numerical Recipes, eq. 3.6.5). The heights become ENU z
by subtracting the origin's altitude: z = elevation - origin.alt_m (the elevation model and
`origin.alt_m` are both heights of the ground above the same datum; the 7.8 m curvature drop
at 10 km is not applied, the ground model is the terrain over the flat frame).

The field itself must lie inside the raster (and on valid data): otherwise a one-line
ValueError. Nodes of the margin outside the raster take the nearest valid edge value.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from planner.geometry.terrain import Terrain
from sim.atomic import check_target
from sim.geo.geodesy import Origin
from sim.geo.geoinput import enu_to_lonlat
from sim.inputs import file_kind_problem

__all__ = [
    "MAX_GRID_NODES",
    "finest_step_m",
    "grid_extent",
    "grid_shape",
    "load_geotiff",
    "step_problem",
    "write_geotiff",
]

MAX_GRID_NODES = 4_000_000
# The raster file a scenario may give: its size on disk and its pixels (read whole, as float64).
MAX_GEOTIFF_BYTES = 512_000_000
MAX_RASTER_PIXELS = 50_000_000


def _check_raster_file(path: Path, name: str) -> None:
    """A regular file of at most `MAX_GEOTIFF_BYTES` (looked at before rasterio opens it)."""
    problem = file_kind_problem(path, "GeoTIFF")
    if problem is not None:
        raise ValueError(f"{name}: {problem}")
    size = path.stat().st_size
    if size > MAX_GEOTIFF_BYTES:
        raise ValueError(f"{name}: {size} bytes, larger than the limit of {MAX_GEOTIFF_BYTES}")


def _sample(band: np.ndarray, col: np.ndarray, row: np.ndarray) -> np.ndarray:
    """Bilinear over pixel centres; points outside are clamped to the edge."""
    ny, nx = band.shape
    fx = np.clip(col - 0.5, 0.0, nx - 1.0)
    fy = np.clip(row - 0.5, 0.0, ny - 1.0)
    i = np.minimum(np.floor(fx).astype(np.int64), max(nx - 2, 0))
    j = np.minimum(np.floor(fy).astype(np.int64), max(ny - 2, 0))
    a, b = fx - i, fy - j
    i1 = np.minimum(i + 1, nx - 1)
    j1 = np.minimum(j + 1, ny - 1)
    return (
        (1 - a) * (1 - b) * band[j, i]
        + a * (1 - b) * band[j, i1]
        + (1 - a) * b * band[j1, i]
        + a * b * band[j1, i1]
    )


def grid_extent(field_xy: np.ndarray, margin_m: float) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) m: the field's bounding box grown by `margin_m`, the terrain grid's."""
    field = np.asarray(field_xy, dtype=float)
    (x0, y0), (x1, y1) = field.min(axis=0) - margin_m, field.max(axis=0) + margin_m
    return float(x0), float(y0), float(x1), float(y1)


def grid_shape(width_m: float, height_m: float, step_m: float) -> tuple[int, int]:
    """(nx, ny): the nodes of a grid `step_m` apart covering width_m x height_m, both edges."""
    return math.ceil(width_m / step_m) + 1, math.ceil(height_m / step_m) + 1


def finest_step_m(width_m: float, height_m: float) -> float:
    """A grid step over width_m x height_m whose grid has at most `MAX_GRID_NODES` nodes (1 %
    above the step of exactly that many cells, for the edge nodes)."""
    return math.sqrt(width_m * height_m / MAX_GRID_NODES) * 1.01


def step_problem(field_xy: np.ndarray, margin_m: float, step_m: float) -> str | None:
    """Why a grid `step_m` apart over the field and its margin cannot be made (more than
    `MAX_GRID_NODES` nodes: ~160 bytes each while resampled), naming the finest step, to the
    centimetre, that can; None when it can."""
    x0, y0, x1, y1 = grid_extent(field_xy, margin_m)
    w, h = x1 - x0, y1 - y0
    cells = (w / step_m, h / step_m)  # inf for a step of 1e-320
    if max(cells) < 1e9:
        nx, ny = grid_shape(w, h, step_m)
        if nx * ny <= MAX_GRID_NODES:
            return None
        nodes = float(nx * ny)
    else:
        nodes = (cells[0] + 1.0) * (cells[1] + 1.0)
    finest = math.ceil(finest_step_m(w, h) * 100.0) / 100.0
    while math.prod(grid_shape(w, h, finest)) > MAX_GRID_NODES:
        finest += 0.01
    count = f"{nodes:.3g}" if math.isfinite(nodes) else "more than 1e308"
    return (
        f"a terrain grid {step_m:.4g} m apart over the {w:.0f} m x {h:.0f} m of the field and "
        f"its turns is {count} nodes, more than the limit of {MAX_GRID_NODES}: the finest "
        f"step here is {finest:.2f} m"
    )


def load_geotiff(
    path: Path,
    origin: Origin,
    field_xy: np.ndarray,
    margin_m: float,
    step_m: float | None = None,
) -> Terrain:
    """The terrain over the field's bounding box plus `margin_m`, heights z = elevation - alt.

    `origin` is (lat_deg, lon_deg, alt_m). `step_m`: grid spacing (default: the raster's pixel
    size in metres, at least 1 m, coarsened to `MAX_GRID_NODES`; a `step_m` given whose grid
    has more nodes is a ValueError, `step_problem`). ValueError (one line) if the raster cannot
    be read, has no CRS, or does not cover the field with valid data.
    """
    import rasterio
    from rasterio.errors import RasterioIOError
    from rasterio.warp import transform as warp_transform

    name = Path(path).name
    _check_raster_file(Path(path), name)
    try:
        ds = rasterio.open(path)
    except RasterioIOError as e:
        raise ValueError(f"{name}: cannot read the raster ({str(e).splitlines()[0]})") from None
    with ds:
        if ds.crs is None:
            raise ValueError(f"{name}: the raster has no CRS (georeference it first)")
        if ds.width * ds.height > MAX_RASTER_PIXELS:
            raise ValueError(
                f"{name}: {ds.width} x {ds.height} pixels, more than the limit of "
                f"{MAX_RASTER_PIXELS} (crop the raster to the field first)"
            )
        band = ds.read(1, masked=True).astype(float)
        valid = ~np.ma.getmaskarray(band)
        data = np.ma.filled(band, np.nan)
        inv = ~ds.transform
        crs = ds.crs
        datum = vertical_datum(Path(path), crs.to_wkt())
        geographic = bool(crs.is_geographic)
        res = ds.res
    x0, y0, x1, y1 = grid_extent(field_xy, margin_m)
    field = np.asarray(field_xy, dtype=float)
    if step_m is not None:
        problem = step_problem(field_xy, margin_m, step_m)
        if problem:
            raise ValueError(problem)
    else:  # the raster's pixel size, coarsened to the node limit
        px = min(res)
        if geographic:
            px = px * math.pi / 180.0 * 6_371_000.0 * math.cos(math.radians(origin[0]))
        step_m = max(1.0, float(px))
        nx, ny = grid_shape(x1 - x0, y1 - y0, step_m)
        if nx * ny > MAX_GRID_NODES:
            step_m = finest_step_m(x1 - x0, y1 - y0)
    nx, ny = grid_shape(x1 - x0, y1 - y0, step_m)
    gx, gy = np.meshgrid(x0 + step_m * np.arange(nx), y0 + step_m * np.arange(ny))

    def to_pixels(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lon, lat = enu_to_lonlat(x.ravel(), y.ravel(), origin)
        if geographic and crs.to_epsg() in (4326, None):
            cx, cy = lon, lat
        else:
            cx, cy = warp_transform("EPSG:4326", crs, lon.tolist(), lat.tolist())
            cx, cy = np.asarray(cx), np.asarray(cy)
        col = inv.a * cx + inv.b * cy + inv.c
        row = inv.d * cx + inv.e * cy + inv.f
        return np.asarray(col).reshape(x.shape), np.asarray(row).reshape(x.shape)

    # the field (vertices and a grid inside its bounding box) must be on valid pixels
    fx = np.linspace(field[:, 0].min(), field[:, 0].max(), 41)
    fy = np.linspace(field[:, 1].min(), field[:, 1].max(), 41)
    cx, cy = np.meshgrid(fx, fy)
    from shapely import contains_xy
    from shapely.geometry import Polygon

    inside = contains_xy(Polygon(field), cx, cy)
    px_, py_ = np.concatenate([field[:, 0], cx[inside]]), np.concatenate([field[:, 1], cy[inside]])
    col, row = to_pixels(px_, py_)
    h, w = data.shape
    ci, ri = np.floor(col).astype(np.int64), np.floor(row).astype(np.int64)
    out = (ci < 0) | (ci >= w) | (ri < 0) | (ri >= h)
    if np.any(out):
        k = int(np.argmax(out))
        lon, lat = enu_to_lonlat(np.array([px_[k]]), np.array([py_[k]]), origin)
        raise ValueError(
            f"{name}: the raster does not cover the field (no pixel at lon {lon[0]:.6f}, "
            f"lat {lat[0]:.6f}, ENU ({px_[k]:.0f}, {py_[k]:.0f}) m)"
        )
    if not np.all(valid[ri, ci]):
        k = int(np.argmin(valid[ri, ci]))
        raise ValueError(
            f"{name}: no-data pixels under the field (at ENU ({px_[k]:.0f}, {py_[k]:.0f}) m)"
        )
    filled = _filled(data, valid)
    col, row = to_pixels(gx, gy)
    z = _sample(filled, col, row) - float(origin[2])
    return Terrain(float(x0), float(y0), float(step_m), float(step_m), z, vertical_datum=datum)


def _filled(data: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """No-data pixels (outside the field) filled with the nearest valid value to their left
    along the row, else the mean of the valid ones."""
    if np.all(valid):
        return data.copy()
    idx = np.where(valid, np.arange(data.shape[1])[None, :], 0)
    np.maximum.accumulate(idx, axis=1, out=idx)
    filled = np.take_along_axis(data, idx, axis=1)
    return np.where(np.isnan(filled), np.nanmean(data), filled)


_VERTICAL_CRS = re.compile(r'\b(?:VERTCRS|VERT_CS|VERTICALCRS)\s*\[\s*"([^"]+)"')


def vertical_datum(path: Path, crs_wkt: str) -> str:
    """The vertical datum of an elevation raster as it states it: the vertical part of a
    compound CRS (WKT VERTCRS / VERT_CS), else the EGM96 geoid for an SRTM `.hgt` tile (NASA
    and USGS distribute SRTM heights above EGM96), else that the raster does not state one.
    """
    m = _VERTICAL_CRS.search(crs_wkt)
    if m is not None:
        return m.group(1)
    if Path(path).suffix.lower() == ".hgt":
        return "EGM96 geoid (SRTM)"
    return "not stated by the raster (heights read in the datum of origin.alt_m)"


def write_geotiff(
    path: Path,
    elevation_m: np.ndarray,
    lon0_deg: float,
    lat0_deg: float,
    dlon_deg: float,
    dlat_deg: float,
) -> None:
    """A lon/lat (EPSG:4326) GeoTIFF: row 0 is the north edge at lat0, pixels dlon x dlat.

    For tests and scenario making (the file is written to a temporary name, then replaced).
    """
    import os

    import rasterio
    from affine import Affine

    z = np.asarray(elevation_m, dtype=np.float32)
    check_target(Path(path))  # the rename writes over a regular file only
    tmp = Path(path).with_name(Path(path).name + ".tmp")
    with rasterio.open(
        tmp,
        "w",
        driver="GTiff",
        height=z.shape[0],
        width=z.shape[1],
        count=1,
        dtype="float32",
        crs="EPSG:4326",
        transform=Affine(dlon_deg, 0.0, lon0_deg, 0.0, -dlat_deg, lat0_deg),
        nodata=-9999.0,
    ) as ds:
        ds.write(z, 1)
    os.replace(tmp, path)
