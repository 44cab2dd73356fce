"""GeoJSON and KML of a plan on the map (sim.gis_export, issue 23): the field, holes, obstacles,
planned path, covering segments and home, valid by RFC 7946 (right-hand rings, closed, [lon,
lat] order) and read back from the KML with xml.etree."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import LinearRing, Polygon
from shapely.geometry.polygon import orient

from planner.geometry.terrain import Terrain
from sim.cli import main
from sim.export import export_plan
from sim.geo.geodesy import enu_to_geodetic_formulas, geodetic_to_enu
from sim.gis_export import GisScene, Zone, ring_lonlat
from sim.log.plan_io import read_plan_json
from sim.mission_export import export_gis
from sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCN = ROOT / "scenarios" / "fields-pond-barn.yaml"
KML = {"k": "http://www.opengis.net/kml/2.2"}


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("pond-barn")
    assert main(["plan", str(SCN), "-o", str(out)]) == 0
    return out / "plan.json", load_scenario(SCN)


def enu_ring(ring, origin) -> np.ndarray:
    c = np.asarray(ring, dtype=float)
    x, y, _ = geodetic_to_enu(c[:, 1], c[:, 0], np.full(len(c), origin[2]), origin)  # [lon, lat]
    return np.column_stack([x, y])


def check_ring(ring, exterior: bool) -> None:
    assert len(ring) >= 4 and list(ring[0]) == list(ring[-1]), "ring not closed"
    assert LinearRing([p[:2] for p in ring]).is_ccw == exterior, "right-hand rule"


def positions(coords) -> list[list[float]]:
    """Every position of a GeoJSON geometry's coordinates, however deeply nested."""
    if isinstance(coords[0], (int, float)):
        return [coords]
    return [p for c in coords for p in positions(c)]


def same_polygon(a, b, tol_m2: float = 1.0) -> bool:
    return Polygon(a).symmetric_difference(Polygon(b)).area < tol_m2


def test_geojson_by_rfc7946_with_field_holes_and_heights(planned, tmp_path, capsys):
    plan, scn = planned
    out = tmp_path / "plan.geojson"
    args = ["export", str(plan), "--format", "geojson", "-o", str(out), "--scenario", str(SCN)]
    assert main(args) == 0
    origin = scn.origin_lat_lon_alt
    fc = json.loads(out.read_text())
    assert fc["type"] == "FeatureCollection"
    by_kind: dict[str, list[dict]] = {}
    for f in fc["features"]:
        assert f["type"] == "Feature" and isinstance(f["properties"], dict)
        by_kind.setdefault(f["properties"]["kind"], []).append(f)
        g = f["geometry"]
        if g["type"] == "Polygon":
            check_ring(g["coordinates"][0], exterior=True)
            for hole in g["coordinates"][1:]:
                check_ring(hole, exterior=False)
        # every position is [lon, lat(, alt)]: near the origin's lon, lat in that order
        pos = np.array([p[:2] for p in positions(g["coordinates"])])
        assert np.allclose(pos, [origin[1], origin[0]], atol=0.01), f["properties"]
    assert {"field", "keep-out zone", "barn", "planned path", "covering segments", "home"} <= set(
        by_kind
    )
    (field,) = by_kind["field"]
    rings = field["geometry"]["coordinates"]
    assert same_polygon(enu_ring(rings[0], origin), scn.mission.field_xy)
    assert len(rings) == 1 + len(scn.mission.holes)
    (barn,) = by_kind["barn"]
    p = barn["properties"]
    assert p["name"] == "barn" and p["height_m"] == 18.0
    assert p["top_amsl_m"] == pytest.approx(origin[2] + 18.0)
    assert p["clearance_h_m"] == 5.0 and p["clearance_v_m"] == 5.0
    hole_xy = next(h.polygon_xy for h in scn.mission.holes if h.name == "barn")
    assert same_polygon(enu_ring(barn["geometry"]["coordinates"][0], origin), hole_xy)
    (path,) = by_kind["planned path"]
    c = np.array(path["geometry"]["coordinates"])
    assert np.allclose(c[:, 0], origin[1], atol=0.01) and np.allclose(c[:, 1], origin[0], atol=0.01)
    doc = read_plan_json(plan)
    assert len(by_kind["covering segments"][0]["geometry"]["coordinates"]) == len(doc["segments"])
    assert c[:, 2].min() > origin[2]
    # the scenario gives no origin altitude: the export says what that means on a map
    assert "origin's altitude is 0 m AMSL" in capsys.readouterr().out


def kml_positions(el) -> list[tuple[float, ...]]:
    return [tuple(map(float, t.split(","))) for t in el.text.split()]


def test_kml_reads_back_with_extruded_obstacles_at_amsl(planned, tmp_path):
    plan, scn = planned
    doc = read_plan_json(plan)
    origin = (*scn.origin_lat_lon_alt[:2], 300.0)  # a field at 300 m AMSL
    doc["origin"] = {"lat_deg": origin[0], "lon_deg": origin[1], "alt_m": origin[2]}
    gis = export_gis(scn, "kml")
    tower = Zone(((-400.0, -10.0), (-380.0, -10.0), (-380.0, 10.0), (-400.0, 10.0)), "mast",
                 "obstacle", 30.0)  # fmt: skip
    gis = GisScene(gis.field_xy, gis.holes, (tower,), gis.clearance_h_m, gis.clearance_v_m)
    out = tmp_path / "plan.kml"
    mission = export_plan(doc, "kml", out, gis=gis)  # origin: the plan's own
    assert not mission.notes
    root = ET.parse(out).getroot()
    marks = {pm.find("k:name", KML).text: pm for pm in root.iter(f"{{{KML['k']}}}Placemark")}
    assert {"home", "planned track", "covering segments", "field", "barn", "mast"} <= set(marks)

    def data(pm) -> dict[str, str]:
        return {d.get("name"): d.find("k:value", KML).text for d in pm.iter(f"{{{KML['k']}}}Data")}

    track = marks["planned track"].find(".//k:LineString", KML)
    assert track.find("k:altitudeMode", KML).text == "absolute"
    alts = np.array([p[2] for p in kml_positions(track.find("k:coordinates", KML))])
    np.testing.assert_allclose(alts, origin[2] + mission.waypoints.z_m, atol=1e-3)
    segs = marks["covering segments"].findall(".//k:LineString", KML)
    assert len(segs) == len(doc["segments"]) == int(data(marks["covering segments"])["count"])

    field = marks["field"].find("k:Polygon", KML)
    assert field.find("k:altitudeMode", KML).text == "clampToGround"
    outer = kml_positions(field.find("k:outerBoundaryIs//k:coordinates", KML))
    check_ring(outer, exterior=True)
    assert same_polygon(enu_ring(outer, origin), scn.mission.field_xy)
    inner = field.findall("k:innerBoundaryIs//k:coordinates", KML)
    assert len(inner) == len(scn.mission.holes)
    for el in inner:
        check_ring(kml_positions(el), exterior=False)

    for name, height in (("barn", 18.0), ("mast", 30.0)):
        poly = marks[name].find("k:Polygon", KML)
        assert poly.find("k:extrude", KML).text == "1"
        assert poly.find("k:altitudeMode", KML).text == "absolute"
        ring = kml_positions(poly.find("k:outerBoundaryIs//k:coordinates", KML))
        check_ring(ring, exterior=True)
        assert {p[2] for p in ring} == {origin[2] + height}
        d = data(marks[name])
        assert float(d["height_m"]) == height and float(d["top_amsl_m"]) == origin[2] + height
        assert float(d["clearance_h_m"]) == 5.0


def test_obstacle_top_stands_on_the_highest_ground_under_it(planned, tmp_path):
    plan, scn = planned
    doc = read_plan_json(plan)
    xs = np.linspace(-1000, 1000, 21)
    gx, _ = np.meshgrid(xs, xs)
    slope = Terrain(x0_m=-1000.0, y0_m=-1000.0, dx_m=100.0, dy_m=100.0, z_m=0.05 * (gx + 1000.0))
    tower = Zone(((-400.0, -10.0), (-380.0, -10.0), (-380.0, 10.0), (-400.0, 10.0)), "mast",
                 "obstacle", 30.0)  # fmt: skip
    out = tmp_path / "t.geojson"
    export_plan(doc, "geojson", out, gis=GisScene(obstacles=(tower,), terrain=slope))
    (mast,) = [
        f for f in json.loads(out.read_text())["features"] if f["properties"]["name"] == "mast"
    ]
    ground = 0.05 * (-380.0 + 1000.0)
    assert mast["properties"]["top_amsl_m"] == pytest.approx(scn.origin.alt_m + ground + 30.0)


def test_ring_lonlat_is_each_coordinate_rounded_by_python() -> None:
    """A ring's [lon, lat] are round(v, 9) of each geodetic coordinate (rounded in bulk), the
    ring counter-clockwise (or clockwise) and closed on its first point exactly."""
    origin = (-33.8688, 151.2093, 20.0)
    xy = [(0.0, 0.0), (0.0, 137.3), (251.9, 137.3), (251.9, -12.5)]  # clockwise as given
    for clockwise in (False, True):
        ring = ring_lonlat(xy, origin, clockwise=clockwise)
        pts = np.asarray(orient(Polygon(xy), sign=-1.0 if clockwise else 1.0).exterior.coords)
        lat, lon, _ = enu_to_geodetic_formulas(pts[:, 0], pts[:, 1], np.zeros(len(pts)), origin)
        want = [[round(float(a), 9), round(float(b), 9)] for a, b in zip(lon, lat, strict=True)]
        assert json.dumps(ring[:-1]) == json.dumps(want[:-1]) and ring[-1] == ring[0]
        assert LinearRing(ring).is_ccw is not clockwise
