"""Geodetic input: WGS84 lon/lat polygons, GeoJSON and KML files, to the local ENU frame.

Frame. The project's ground is the plane z = 0 of the local ENU frame at the origin
(`sim.geo.geodesy`: PROJ's exact WGS84 cart + topocentric pipeline, through pyproj). A geodetic
point (lon, lat) maps to where its ellipsoidal normal meets that plane: the height h with z(lat,
lon, h) = 0 is found by Newton's method (z is affine in h with slope cos of the angle between
the two normals, so two steps reach 1e-9 m within 50 km), and (x, y) are read there. The inverse
is `sim.geo.geodesy.enu_to_geodetic(x, y, 0)`, so lon/lat -> ENU -> lon/lat is exact to rounding
(the round trip over a 10 km field is below 1e-6 m, see tests). Dropping the curvature drop
instead (z of the point at h = 0, 7.8 m at 10 km) would shift points by about 1 cm there.

The same conversion serves the exporters, the MCAP LocationFix and the JSBSim boundary (one
frame everywhere). GeoJSON is read as RFC 7946 says it is, WGS84 lon/lat, unless a `crs`
member (the 2008 GeoJSON specification's) names another CRS: then GDAL reads it and PROJ
reprojects it (`sim.geo.vector_files`); KML is WGS84 by its specification (OGC 07-147r2, sec.
6.2); rasters in another CRS are reprojected by rasterio itself (`sim.geo.geotiff`).

Files: GeoJSON (`.geojson`, `.json`): a Polygon or MultiPolygon geometry, a Feature or a
FeatureCollection of them; KML (`.kml`): its `<Polygon>` elements with `<outerBoundaryIs>` and
`<innerBoundaryIs>` rings; KMZ (`.kmz`, a zip archive holding the KML, its root `doc.kml` or
else its first `.kml`, https://developers.google.com/kml/documentation/kmzarchives); ESRI
Shapefile (`.shp`) and GeoPackage (`.gpkg`) in any CRS, through GDAL
(`sim.geo.vector_files`). Rings are returned without the repeated closing vertex.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.geo.geodesy import Origin, crs_to_lonlat, enu_to_geodetic, geodetic_to_enu
from sim.geo.vector_files import SUFFIXES as VECTOR_SUFFIXES
from sim.geo.vector_files import read_vector_polygons
from sim.inputs import InputFileError, read_bounded

__all__ = [
    "GeoPolygon",
    "enu_to_lonlat",
    "lonlat_to_enu",
    "read_polygons",
    "resolve_inside",
]

_WGS84_CRS_NAMES = {
    "urn:ogc:def:crs:ogc:1.3:crs84",
    "urn:ogc:def:crs:ogc::crs84",
    "epsg:4326",
    "urn:ogc:def:crs:epsg::4326",
    "crs84",
}
MAX_GEO_FILE_BYTES = 20_000_000


@dataclass(frozen=True)
class GeoPolygon:
    """A polygon read from a file: exterior and hole rings as (N, 2) lon/lat degrees."""

    exterior: np.ndarray
    holes: tuple[np.ndarray, ...]
    name: str
    properties: dict


def lonlat_to_enu(
    lon_deg: np.ndarray, lat_deg: np.ndarray, origin: Origin
) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) in metres where the vertical of each (lon, lat) meets the plane z = 0 at origin."""
    lon = np.asarray(lon_deg, dtype=float)
    lat = np.asarray(lat_deg, dtype=float)
    h = np.full(np.broadcast(lon, lat).shape, float(origin[2]))
    for _ in range(4):
        x, y, z = geodetic_to_enu(lat, lon, h, origin)
        # dz/dh is the cosine between the local and the origin's up, >= cos(50 km / R) > 0.9999
        h = h - z / _dz_dh(lat, lon, origin)
    x, y, _ = geodetic_to_enu(lat, lon, h, origin)
    return np.asarray(x), np.asarray(y)


def _dz_dh(lat: np.ndarray, lon: np.ndarray, origin: Origin) -> np.ndarray:
    phi, lam = np.radians(lat), np.radians(lon)
    p0, l0 = math.radians(origin[0]), math.radians(origin[1])
    up = np.stack([np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)])
    up0 = np.array([math.cos(p0) * math.cos(l0), math.cos(p0) * math.sin(l0), math.sin(p0)])
    return np.tensordot(up0, up, axes=1)


def enu_to_lonlat(
    x_m: np.ndarray, y_m: np.ndarray, origin: Origin
) -> tuple[np.ndarray, np.ndarray]:
    """(lon, lat) degrees of ENU points on the plane z = 0 (the inverse of `lonlat_to_enu`)."""
    lat, lon, _ = enu_to_geodetic(x_m, y_m, np.zeros(np.shape(x_m)), origin)
    return np.asarray(lon), np.asarray(lat)


def resolve_inside(folder: Path, name: str) -> Path:
    """`name` relative to `folder`, resolved; ValueError if absolute or outside the folder."""
    p = Path(name)
    if p.is_absolute():
        raise ValueError(f"{name!r}: give a path relative to the scenario's folder")
    root = folder.resolve()
    full = (root / p).resolve()
    if not full.is_relative_to(root):
        raise ValueError(f"{name!r} is outside the scenario's folder {root}")
    if not full.is_file():
        raise ValueError(f"{name!r}: no such file next to the scenario")
    return full


def _ring(coords: object, what: str) -> np.ndarray:
    try:
        a = np.asarray(coords, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: coordinates are not numbers") from None
    if a.ndim != 2 or a.shape[1] < 2:
        raise ValueError(f"{what}: a ring must be a list of [lon, lat] positions")
    a = a[:, :2]
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: non-finite coordinates")
    if np.any(np.abs(a[:, 0]) > 180) or np.any(np.abs(a[:, 1]) > 90):
        raise ValueError(
            f"{what}: coordinates are not lon/lat degrees (a projected CRS? GeoJSON is WGS84)"
        )
    if len(a) >= 2 and np.allclose(a[0], a[-1], rtol=0, atol=1e-12):
        a = a[:-1]
    if len(a) < 3:
        raise ValueError(f"{what}: a ring needs at least 3 distinct positions")
    return a


def _geojson_polygons(obj: dict, name: str, props: dict, out: list[GeoPolygon], what: str):
    t = obj.get("type")
    if t == "FeatureCollection":
        for i, f in enumerate(obj.get("features", [])):
            _geojson_polygons(f, name, {}, out, f"{what}: features[{i}]")
    elif t == "Feature":
        p = obj.get("properties") or {}
        g = obj.get("geometry")
        if g is None:
            return
        _geojson_polygons(g, str(p.get("name", "")), p, out, what)
    elif t == "Polygon":
        rings = obj.get("coordinates") or []
        if not rings:
            raise ValueError(f"{what}: a Polygon without coordinates")
        ext = _ring(rings[0], what)
        holes = tuple(_ring(r, f"{what} hole {k}") for k, r in enumerate(rings[1:]))
        out.append(GeoPolygon(ext, holes, name, props))
    elif t == "MultiPolygon":
        for k, poly in enumerate(obj.get("coordinates") or []):
            _geojson_polygons(
                {"type": "Polygon", "coordinates": poly}, name, props, out, f"{what} polygon {k}"
            )
    elif t in ("Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection"):
        return
    else:
        raise ValueError(f"{what}: not a GeoJSON object (type {t!r})")


def _projected_crs(obj: dict, what: str) -> str | None:
    """The CRS a GeoJSON's (pre-RFC 7946, 2008) `crs` member names, None for WGS84 lon/lat or
    none; a `crs` that names nothing is an error."""
    crs = obj.get("crs")
    if crs is None:
        return None
    name = str((crs.get("properties") or {}).get("name", "")) if isinstance(crs, dict) else ""
    if not name:
        raise ValueError(f"{what}: GeoJSON crs member {crs!r} names no CRS")
    if name.lower() in _WGS84_CRS_NAMES:
        return None
    try:
        crs_to_lonlat(np.zeros(0), np.zeros(0), name)  # GDAL would read an unknown one as lon/lat
    except ValueError as e:
        raise ValueError(f"{what}: GeoJSON crs: {e}") from None
    return name


def _kml_polygons(root: ET.Element, what: str) -> list[GeoPolygon]:
    out: list[GeoPolygon] = []

    def local(tag: str) -> str:
        return tag.rsplit("}", 1)[-1]

    def coords(el: ET.Element, w: str) -> np.ndarray:
        for c in el.iter():
            if local(c.tag) == "coordinates":
                pts = [tuple(float(v) for v in tok.split(",")) for tok in (c.text or "").split()]
                return _ring([p[:2] for p in pts], w)
        raise ValueError(f"{w}: a ring without <coordinates>")

    placemarks = [e for e in root.iter() if local(e.tag) == "Placemark"] or [root]
    for pm in placemarks:
        nm = next((e.text or "" for e in pm if local(e.tag) == "name"), "")
        for k, poly in enumerate(e for e in pm.iter() if local(e.tag) == "Polygon"):
            ext = None
            holes = []
            for child in poly:
                if local(child.tag) == "outerBoundaryIs":
                    ext = coords(child, f"{what}: polygon {k}")
                elif local(child.tag) == "innerBoundaryIs":
                    holes.append(coords(child, f"{what}: polygon {k} hole {len(holes)}"))
            if ext is None:
                raise ValueError(f"{what}: polygon {k} has no <outerBoundaryIs>")
            out.append(GeoPolygon(ext, tuple(holes), nm.strip(), {}))
        if pm is root:
            break
    return out


def kmz_text(path: Path) -> str:
    """The KML text inside a KMZ archive: `doc.kml` at its root, else its first `.kml`."""
    what = path.name
    try:
        with zipfile.ZipFile(path) as z:
            kmls = [i for i in z.infolist() if i.filename.lower().endswith(".kml")]
            if not kmls:
                raise ValueError(f"{what}: a KMZ archive without a .kml file in it")
            info = next((i for i in kmls if i.filename.lower() == "doc.kml"), kmls[0])
            if info.file_size > MAX_GEO_FILE_BYTES:
                raise ValueError(
                    f"{what}: {info.filename} is {info.file_size} bytes unpacked, larger than "
                    f"the limit of {MAX_GEO_FILE_BYTES}"
                )
            data = z.read(info)
    except (zipfile.BadZipFile, zipfile.LargeZipFile, NotImplementedError) as e:
        raise ValueError(f"{what}: not a readable KMZ (zip) archive ({e})") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(f"{what}: {info.filename} is not UTF-8 text") from None


def _file_text(path: Path, suffix: str, data: bytes) -> str:
    """The text of a GeoJSON or KML file read as `data` (a KMZ: the KML inside it)."""
    if suffix == ".kmz":
        return kmz_text(path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(
            f"{path.name}: not UTF-8 text (a binary file named {suffix}? a KMZ must end in .kmz)"
        ) from None


def read_polygons_gdal(path: Path) -> list[GeoPolygon]:
    """The polygons of a file GDAL reads in any CRS (`sim.geo.vector_files`), lon/lat."""
    what = path.name
    out = [
        GeoPolygon(
            _ring(e, what), tuple(_ring(h, f"{what} hole {k}") for k, h in enumerate(hs)), n, p
        )
        for e, hs, n, p in read_vector_polygons(path)
    ]
    if not out:
        raise ValueError(f"{what}: no polygon in the file")
    return out


def read_polygons(path: Path) -> list[GeoPolygon]:
    """The polygons of a GeoJSON, KML, KMZ, Shapefile or GeoPackage file (lon/lat degrees);
    ValueError with one line."""
    what = path.name
    try:
        data = read_bounded(path, MAX_GEO_FILE_BYTES, "GeoJSON or KML file")
    except InputFileError as e:
        raise ValueError(f"{what}: {e.problem}") from None
    suffix = path.suffix.lower()
    if suffix in VECTOR_SUFFIXES:
        return read_polygons_gdal(path)
    text = _file_text(path, suffix, data) if suffix in (".geojson", ".json", ".kml", ".kmz") else ""
    if suffix in (".geojson", ".json"):
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{what}: not JSON (line {e.lineno}: {e.msg})") from None
        if not isinstance(obj, dict):
            raise ValueError(f"{what}: not a GeoJSON object")
        if _projected_crs(obj, what) is not None:
            return read_polygons_gdal(path)  # GDAL reads the crs member and PROJ reprojects
        out: list[GeoPolygon] = []
        _geojson_polygons(obj, "", {}, out, what)
    elif suffix in (".kml", ".kmz"):
        if "<!ENTITY" in text:
            raise ValueError(f"{what}: KML with entity declarations is refused")
        try:
            root = ET.fromstring(text)
        except ET.ParseError as e:
            raise ValueError(f"{what}: not XML ({e})") from None
        out = _kml_polygons(root, what)
    else:
        raise ValueError(
            f"{what}: unknown file type {suffix!r} (expected .geojson, .json, .kml, .kmz, .shp, "
            ".gpkg)"
        )
    if not out:
        raise ValueError(f"{what}: no polygon in the file")
    return out
