"""Polygons from GIS vector files in any CRS: ESRI Shapefile and OGC GeoPackage (and GeoJSON
whose `crs` member names a projected CRS), through GDAL.

The one importer of pyogrio (GDAL/OGR's vector drivers, https://pyogrio.readthedocs.io): a
Shapefile (`.shp`, with its `.shx`, `.dbf` and `.prj` beside it) or a GeoPackage (`.gpkg`, OGC
12-128r18, every layer with polygons) is read as WKB geometries and attribute columns; the
polygons are reprojected from the layer's CRS to WGS84 lon/lat (`sim.geo.geodesy.crs_to_lonlat`,
PROJ) and returned as rings for `sim.geo.geoinput`, which puts them in the local ENU frame like
any GeoJSON or KML polygon. A layer without a CRS (a Shapefile without its `.prj`) is taken as
WGS84 lon/lat only if its coordinates are degrees; otherwise it is refused. Each polygon's
attributes are its properties (`name`, `height_m`, ...), as a GeoJSON Feature's.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pyogrio
import shapely
from pyogrio.errors import (
    CRSError,
    DataLayerError,
    DataSourceError,
    FeatureError,
    FieldError,
    GeometryError,
)
from shapely.geometry import MultiPolygon, Polygon

from sim.geo.geodesy import crs_to_lonlat

SUFFIXES = (".shp", ".gpkg")
# (exterior ring, hole rings, name, properties); rings (N, 2) lon/lat, closing vertex kept
Rings = tuple[np.ndarray, tuple[np.ndarray, ...], str, dict]


def _first_line(e: Exception) -> str:
    return (str(e).strip().splitlines() or [type(e).__name__])[0]


def _lonlat(ring: Any, crs: str | None) -> np.ndarray:
    xy = np.asarray(ring.coords, dtype=float)[:, :2]
    if crs is None:
        return xy
    lon, lat = crs_to_lonlat(xy[:, 0], xy[:, 1], crs)
    return np.column_stack([lon, lat])


def _plain(v: Any) -> Any:
    """A JSON-like attribute value (numpy scalars as Python ones; NaN / None as None)."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and v != v:
        return None
    return v


def _layer_polygons(path: Path, layer: str | None, what: str) -> list[Rings]:
    meta, _, wkb, columns = pyogrio.raw.read(path, layer=layer)
    crs = meta.get("crs")
    names = list(meta.get("fields") or [])
    out: list[Rings] = []
    for i, g in enumerate(shapely.from_wkb(wkb)):
        if g is None or g.is_empty:
            continue
        props = {n: _plain(col[i]) for n, col in zip(names, columns, strict=True)}
        parts = (
            list(g.geoms) if isinstance(g, MultiPolygon) else [g] if isinstance(g, Polygon) else []
        )
        for poly in parts:
            ext = _lonlat(poly.exterior, crs)
            if crs is None and (np.any(np.abs(ext[:, 0]) > 180) or np.any(np.abs(ext[:, 1]) > 90)):
                raise ValueError(
                    f"{what}: no CRS (a Shapefile without its .prj?) and the coordinates are "
                    "not lon/lat degrees"
                )
            holes = tuple(_lonlat(r, crs) for r in poly.interiors)
            out.append((ext, holes, str(props.get("name") or props.get("Name") or ""), props))
    return out


def read_vector_polygons(path: Path) -> list[Rings]:
    """The polygons of a Shapefile or GeoPackage, WGS84 lon/lat; ValueError with one line."""
    what = path.name
    try:
        layers = [
            str(name)
            for name, geom in pyogrio.list_layers(path)
            if geom is None or "Polygon" in str(geom) or path.suffix.lower() == ".shp"
        ]
        out: list[Rings] = []
        for layer in layers:
            out += _layer_polygons(path, layer, what)
    except (
        DataSourceError,
        DataLayerError,
        CRSError,
        FeatureError,
        FieldError,
        GeometryError,
    ) as e:
        kind = {".shp": "Shapefile", ".gpkg": "GeoPackage"}.get(path.suffix.lower(), "GIS file")
        raise ValueError(f"{what}: not a readable {kind} ({_first_line(e)})") from None
    return out
