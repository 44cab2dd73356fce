"""A field file in every input format (GeoJSON, KML, KMZ, Shapefile, GeoPackage) gives the
same rings (a hole too) and the same plan; the projected ones are written in UTM and Web
Mercator by GDAL (pyogrio) from coordinates projected by PROJ (pyproj), the oracles here."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pyogrio
import pytest
import shapely
from pyproj import Transformer
from shapely.geometry import Polygon

from sim.gis_export import kml_polygon
from sim.pipeline import make_plan
from sim.scenario import load_scenario

# a 260 m x 180 m field near Prague, lon/lat, and a hole for the ring round trip (the plans are
# of the field alone: a keep-out zone this small in so small a field leaves no tour)
EXT = [(14.4100, 50.0800), (14.41364, 50.0800), (14.41364, 50.08162), (14.4100, 50.08162)]
BARN = [(14.4116, 50.0807), (14.4121, 50.0807), (14.4121, 50.0810), (14.4116, 50.0810)]
SCENARIO = """\
name: field-{fmt}
seed: 1
aircraft: {{model: x8, turn_radius_m: 40}}
area:
  file: {file}
coverage_altitude_m: 20
camera: {{swath_m: 30}}
planner: {{min_coverage: 0}}
"""


def _write_geojson(p, hole):
    rings = [[*EXT, EXT[0]]] + ([[*BARN[::-1], BARN[-1]]] if hole else [])
    g = {"type": "Polygon", "coordinates": rings}
    doc = {"type": "Feature", "properties": {"name": "north field"}, "geometry": g}
    p.write_text(json.dumps(doc))


def _kml(hole):
    rings = [[list(q) for q in (*EXT, EXT[0])]] + ([[list(q) for q in (*BARN, BARN[0])]] * hole)
    body = f"<Placemark><name>north field</name>{kml_polygon(rings)}</Placemark>"
    return f'<kml xmlns="http://www.opengis.net/kml/2.2"><Document>{body}</Document></kml>'


def _write_ogr(p, crs, driver, hole=True):
    t = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    ext = np.column_stack(t.transform(*np.array(EXT).T))
    barn = np.column_stack(t.transform(*np.array(BARN).T))
    wkb = shapely.to_wkb(np.array([Polygon(ext, [barn] if hole else [])], dtype=object))
    pyogrio.raw.write(
        p,
        wkb,
        [np.array(["north field"], dtype=object)],
        fields=["name"],
        geometry_type="Polygon",
        crs=crs,
        driver=driver,
    )


def _field_file(tmp_path, fmt, hole):
    if fmt == "geojson":
        p = tmp_path / "field.geojson"
        _write_geojson(p, hole)
    elif fmt == "kml":
        p = tmp_path / "field.kml"
        p.write_text(_kml(hole))
    elif fmt == "kmz":
        p = tmp_path / "field.kmz"
        with zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("doc.kml", _kml(hole))
            z.writestr("files/readme.txt", "a picture would go here")
    elif fmt == "shp":
        p = tmp_path / "field.shp"
        _write_ogr(p, "EPSG:32633", "ESRI Shapefile", hole)  # UTM zone 33 N
    else:
        p = tmp_path / "field.gpkg"
        _write_ogr(p, "EPSG:3857", "GPKG", hole)  # Web Mercator
    return p


def _write(tmp_path, fmt):
    p = _field_file(tmp_path, fmt, hole=False)
    scn = tmp_path / f"{fmt}.yaml"
    scn.write_text(SCENARIO.format(fmt=fmt, file=p.name))
    return scn


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    scn = load_scenario(_write(tmp_path_factory.mktemp("ref"), "geojson"))
    return scn, make_plan(scn)


@pytest.mark.parametrize("fmt", ["kml", "kmz", "shp", "gpkg"])
def test_every_format_gives_the_same_field_and_plan(tmp_path, reference, fmt):
    ref, ref_plan = reference
    scn = load_scenario(_write(tmp_path, fmt))
    # the origin is the field's centroid: the same to ~1e-9 deg
    assert scn.origin.lat_deg == pytest.approx(ref.origin.lat_deg, abs=1e-9)
    assert scn.origin.lon_deg == pytest.approx(ref.origin.lon_deg, abs=1e-9)
    # the same field (a Shapefile's exterior runs clockwise from another vertex)
    f, g = Polygon(scn.mission.field_xy), Polygon(ref.mission.field_xy)
    assert f.symmetric_difference(g).area < 1e-3 and f.area == pytest.approx(g.area, rel=1e-9)
    p = make_plan(scn)
    assert len(p.segments) == len(ref_plan.segments)
    assert p.length_m == pytest.approx(ref_plan.length_m, abs=1e-3)


@pytest.mark.parametrize("fmt", ["geojson", "kml", "kmz", "shp", "gpkg"])
def test_every_format_gives_the_same_rings(tmp_path, fmt):
    from sim.geo.geoinput import read_polygons

    (poly,) = read_polygons(_field_file(tmp_path, fmt, hole=True))
    assert poly.name == "north field"
    # the same ring, whichever way round the file has it (orientation is not kept)
    ext = Polygon(poly.exterior)
    assert ext.symmetric_difference(Polygon(EXT)).area < 1e-16  # deg^2: about 1e-6 m^2
    (h,) = poly.holes
    assert Polygon(h).symmetric_difference(Polygon(BARN)).area < 1e-16


def test_bad_files_give_one_line(tmp_path):
    from sim.geo.geoinput import read_polygons

    bad = tmp_path / "field.kmz"
    bad.write_bytes(b"PK\x03\x04 not really a zip \x88\x89")
    with pytest.raises(ValueError, match=r"^field\.kmz: not a readable KMZ \(zip\) archive"):
        read_polygons(bad)
    empty = tmp_path / "empty.kmz"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("a.txt", "no kml")
    with pytest.raises(ValueError, match=r"^empty\.kmz: a KMZ archive without a \.kml"):
        read_polygons(empty)
    kmz_as_kml = tmp_path / "field.kml"
    kmz_as_kml.write_bytes(b"PK\x03\x04\x88\x89\x90")
    with pytest.raises(ValueError, match=r"^field\.kml: not UTF-8 text"):
        read_polygons(kmz_as_kml)
    shp = tmp_path / "broken.shp"
    shp.write_bytes(b"\x00" * 50)
    with pytest.raises(ValueError, match=r"^broken\.shp: not a readable Shapefile") as e:
        read_polygons(shp)
    assert "\n" not in str(e.value)
    # a projected Shapefile without its .prj: coordinates are not degrees
    _write_ogr(tmp_path / "utm.shp", "EPSG:32633", "ESRI Shapefile")
    (tmp_path / "utm.prj").unlink()
    with pytest.raises(ValueError, match=r"^utm\.shp: no CRS .* not lon/lat degrees"):
        read_polygons(tmp_path / "utm.shp")
