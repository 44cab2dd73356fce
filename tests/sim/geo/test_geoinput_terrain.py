"""Geodetic input (lon/lat, GeoJSON, KML) and GeoTIFF terrain: round trips and one-line errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from planner.geometry.terrain import Terrain
from sim.errors import ScenarioError
from sim.geo.geoinput import enu_to_lonlat, lonlat_to_enu, read_polygons
from sim.geo.geotiff import load_geotiff, write_geotiff
from sim.scenario import parse_scenario

ORIGIN = (50.0771, 14.4178, 300.0)

HEAD = """aircraft:
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
coverage_altitude_m: 20
camera:
  swath_m: 30
"""


def _ll(pts, origin=ORIGIN):
    p = np.asarray(pts, dtype=float)
    lon, lat = enu_to_lonlat(p[:, 0], p[:, 1], origin)
    return [[float(a), float(b)] for a, b in zip(lon, lat, strict=True)]


def test_round_trip_over_10_km_is_exact_to_a_centimetre():
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-5000, 5000, 2000), rng.uniform(-5000, 5000, 2000)
    lon, lat = enu_to_lonlat(x, y, ORIGIN)
    x2, y2 = lonlat_to_enu(lon, lat, ORIGIN)
    assert np.max(np.hypot(x2 - x, y2 - y)) < 1e-2
    assert np.max(np.hypot(x2 - x, y2 - y)) < 1e-6  # in fact to rounding
    # and the other way: lon/lat -> ENU -> lon/lat
    lon2, lat2 = enu_to_lonlat(x2, y2, ORIGIN)
    assert np.max(np.abs(lon2 - lon)) < 1e-10 and np.max(np.abs(lat2 - lat)) < 1e-10
    # a degree of latitude is about 111.2 km here
    _, yy = lonlat_to_enu(np.array([ORIGIN[1]]), np.array([ORIGIN[0] + 0.01]), ORIGIN)
    assert yy[0] == pytest.approx(1112.0, abs=2.0)


def _field_text(extra: str = "") -> str:
    return HEAD + extra


def test_polygon_lonlat_and_holes_and_home(tmp_path: Path):
    field = _ll([[0, 0], [600, 0], [600, 400], [0, 400]])
    pond = _ll([[200, 100], [300, 100], [300, 200], [200, 200]])
    text = _field_text(
        f"area:\n  polygon_lonlat: {field}\n  holes:\n"
        f"    - {{name: pond, polygon_lonlat: {pond}, keep_out: true}}\n"
        "    - {name: barn, polygon: [[400, 250], [450, 250], [450, 300]], height_m: 8}\n"
        f"planner:\n  home_lonlat: {_ll([[-100, -50]])[0]}\n"
        f"origin: {{lat_deg: {ORIGIN[0]}, lon_deg: {ORIGIN[1]}, alt_m: 300}}\n"
    )
    m = parse_scenario(text, base_dir=tmp_path).mission
    assert np.allclose(m.field_xy, [[0, 0], [600, 0], [600, 400], [0, 400]], atol=1e-6)
    assert [h.name for h in m.holes] == ["pond", "barn"]
    assert m.holes[0].keep_out and not m.holes[1].keep_out and m.holes[1].height_m == 8
    assert np.allclose(m.options.home_xy, (-100, -50), atol=1e-6)


def test_default_origin_is_the_field_centroid(tmp_path: Path):
    field = _ll([[1000, 1000], [1600, 1000], [1600, 1400], [1000, 1400]])
    scn = parse_scenario(_field_text(f"area:\n  polygon_lonlat: {field}\n"), base_dir=tmp_path)
    c = np.mean(np.asarray(scn.mission.field_xy), axis=0)
    assert np.hypot(*c) < 1.0  # the field is centred on the origin


def _geojson(tmp_path: Path, rings, crs=None, name="f.geojson") -> Path:
    obj = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {"name": "f"},
             "geometry": {"type": "Polygon", "coordinates": rings}}
        ],
    }  # fmt: skip
    if crs is not None:
        obj["crs"] = {"type": "name", "properties": {"name": crs}}
    p = tmp_path / name
    p.write_text(json.dumps(obj))
    return p


def test_geojson_field_with_a_hole_and_kml(tmp_path: Path):
    outer = _ll([[0, 0], [600, 0], [600, 400], [0, 400], [0, 0]])
    hole = _ll([[200, 100], [200, 200], [300, 200], [300, 100], [200, 100]])
    _geojson(tmp_path, [outer, hole])
    text = _field_text(
        "area:\n  file: f.geojson\n"
        f"origin: {{lat_deg: {ORIGIN[0]}, lon_deg: {ORIGIN[1]}, alt_m: 300}}\n"
    )
    m = parse_scenario(text, source=str(tmp_path / "s.yaml"), base_dir=tmp_path).mission
    got = sorted((round(x, 6) + 0.0, round(y, 6) + 0.0) for x, y in m.field_xy)
    assert got == [(0, 0), (0, 400), (600, 0), (600, 400)]
    assert len(m.holes) == 1 and m.holes[0].keep_out
    kml = tmp_path / "f.kml"
    coords = " ".join(f"{a},{b},0" for a, b in outer)
    kml.write_text(
        '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Placemark>'
        f"<name>field</name><Polygon><outerBoundaryIs><LinearRing><coordinates>{coords}"
        "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></kml>"
    )
    polys = read_polygons(kml)
    assert len(polys) == 1 and polys[0].name == "field" and polys[0].exterior.shape == (4, 2)


@pytest.mark.parametrize(
    ("case", "needle"),
    [
        ("crs", "f.geojson: GeoJSON crs: unknown CRS 'EPSG:999999'"),
        ("projected", "coordinates are not lon/lat degrees"),
        ("escape", "is outside the scenario's folder"),
        ("absolute", "give a path relative to the scenario's folder"),
        ("self", "the polygon crosses or touches itself"),
        ("hole_out", "hole 'pond' is not inside the field"),
    ],
)
def test_one_line_errors(tmp_path: Path, case: str, needle: str):
    sub = tmp_path / "scn"
    sub.mkdir()
    outer = _ll([[0, 0], [600, 0], [600, 400], [0, 400], [0, 0]])
    area = "area:\n  file: f.geojson\n"
    if case == "crs":
        _geojson(sub, [outer], crs="EPSG:999999")  # no such CRS
    elif case == "projected":
        _geojson(sub, [[[450000.0, 5550000.0], [450600.0, 5550000.0], [450600.0, 5550400.0]]])
    elif case == "escape":
        _geojson(tmp_path, [outer])
        area = "area:\n  file: ../f.geojson\n"
    elif case == "absolute":
        area = f"area:\n  file: {_geojson(sub, [outer])}\n"
    elif case == "self":
        area = f"area:\n  polygon_lonlat: {_ll([[0, 0], [600, 400], [600, 0], [0, 400]])}\n"
    elif case == "hole_out":
        area = (
            "area:\n  polygon: [[0, 0], [600, 0], [600, 400], [0, 400]]\n  holes:\n"
            "    - {name: pond, polygon: [[500, 300], [700, 300], [700, 500]], keep_out: true}\n"
        )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(_field_text(area), source=str(sub / "s.yaml"), base_dir=sub)
    msg = str(info.value)
    assert "\n" not in msg and needle in msg, msg


# ------------------------------------------------------------------------------ terrain


def _write_slope_and_hill(path: Path, origin=ORIGIN, span=(-600.0, 1200.0), n=120):
    lon0, lat1 = enu_to_lonlat(np.array([span[0]]), np.array([span[1]]), origin)
    lon1, lat0 = enu_to_lonlat(np.array([span[1]]), np.array([span[0]]), origin)
    dlon, dlat = (lon1[0] - lon0[0]) / n, (lat1[0] - lat0[0]) / n
    lons = lon0[0] + (np.arange(n) + 0.5) * dlon
    lats = lat1[0] - (np.arange(n) + 0.5) * dlat
    x, y = lonlat_to_enu(*np.meshgrid(lons, lats), origin)
    z = 300.0 + 0.05 * x + 0.02 * y  # a plane: bilinear resampling is exact on it
    write_geotiff(path, z, lon0[0], lat1[0], dlon, dlat)
    return lambda xx, yy: 0.05 * xx + 0.02 * yy  # ENU heights (origin alt 300 m)


def test_geotiff_slope_is_read_back_to_a_centimetre(tmp_path: Path):
    tif = tmp_path / "slope.tif"
    truth = _write_slope_and_hill(tif)
    field = np.array([[0, 0], [500, 0], [500, 500], [0, 500]], dtype=float)
    t = load_geotiff(tif, ORIGIN, field, margin_m=200.0)
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-200, 700, 500), rng.uniform(-200, 700, 500)
    # float32 storage of ~330 m heights: a few mm
    assert np.max(np.abs(t.height_m(x, y) - truth(x, y))) < 1e-2
    assert math.degrees(t.max_slope_rad()) == pytest.approx(math.degrees(math.atan(0.05)), 0.01)


def test_raster_that_misses_the_field_is_a_one_line_error(tmp_path: Path):
    tif = tmp_path / "dem.tif"
    _write_slope_and_hill(tif, span=(2000.0, 3000.0), n=20)
    text = HEAD + (
        "area:\n  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]\n"
        "terrain:\n  file: dem.tif\n"
        f"origin: {{lat_deg: {ORIGIN[0]}, lon_deg: {ORIGIN[1]}, alt_m: 300}}\n"
    )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source=str(tmp_path / "s.yaml"), base_dir=tmp_path)
    msg = str(info.value)
    assert "\n" not in msg and "the raster does not cover the field" in msg


def test_plan_on_a_slope_flies_the_coverage_altitude_above_the_ground(tmp_path: Path):
    from planner.plan import plan

    tif = tmp_path / "dem.tif"
    truth = _write_slope_and_hill(tif)
    text = HEAD + (
        "area:\n  polygon: [[0, 0], [400, 0], [400, 300], [0, 300]]\n"
        "planner: {runs: 1, time_limit_s: 1, run_in_m: 10}\n"
        "terrain:\n  file: dem.tif\n"
        f"origin: {{lat_deg: {ORIGIN[0]}, lon_deg: {ORIGIN[1]}, alt_m: 300}}\n"
    )
    m = parse_scenario(text, source=str(tmp_path / "s.yaml"), base_dir=tmp_path).mission
    p = plan(m)
    assert p.covered_fraction > 0.999
    smp = p.trajectory.sample(1.0)
    kinds = np.array([p.trajectory.primitives[i].kind for i in smp.primitive])
    cover = kinds == "cover"
    hag = smp.z_m[cover] - truth(smp.x_m[cover], smp.y_m[cover])
    assert np.max(np.abs(hag - 20.0)) < 0.2
    # the whole tour stays at least the coverage altitude above the ground
    assert np.min(smp.z_m - truth(smp.x_m, smp.y_m)) > 20.0 - 0.05


def test_evaluator_on_flat_terrain_matches_the_flat_ground():
    from planner.curves.trajectory import Primitive, Trajectory
    from planner.mission import CameraSpec
    from sim.evaluate import CoverageSettings, Trigger, evaluate_plan

    cam = CameraSpec(math.radians(70), math.radians(55))
    prims = (
        Primitive(-50.0, 50.0, 0.0, 300.0, 0.0, "cover", 0),
        Primitive(250.0, 50.0, 0.0, 40 * math.pi, 1 / 40, "maneuver", 0),
        Primitive(250.0, 130.0, math.pi, 300.0, 0.0, "cover", 1),
    )
    length = sum(p.length_m for p in prims)
    field = ((0.0, 0.0), (200.0, 0.0), (200.0, 160.0), (0.0, 160.0))
    flat0 = Terrain(-300.0, -300.0, 10.0, 10.0, np.zeros((100, 100)))
    up = Terrain(-300.0, -300.0, 10.0, 10.0, np.full((100, 100), 50.0))
    kw = dict(resolution_m=1.0, holes_xy=(((80.0, 60.0), (120.0, 60.0), (120.0, 100.0)),))
    a = evaluate_plan(
        Trajectory(prims, np.array([0.0, length]), np.full(2, 20.0)), 17.0, field, cam,
        Trigger(interval_s=0.5), CoverageSettings(20.0, **kw),
    )  # fmt: skip
    b = evaluate_plan(
        Trajectory(prims, np.array([0.0, length]), np.full(2, 20.0)), 17.0, field, cam,
        Trigger(interval_s=0.5), CoverageSettings(20.0, terrain=flat0, **kw),
    )  # fmt: skip
    c = evaluate_plan(
        Trajectory(prims, np.array([0.0, length]), np.full(2, 70.0)), 17.0, field, cam,
        Trigger(interval_s=0.5), CoverageSettings(20.0, terrain=up, **kw),
    )  # fmt: skip
    assert 0.3 < a.coverage < 1.0
    assert b.covered_area_m2 == pytest.approx(a.covered_area_m2, rel=2e-3)
    assert c.covered_area_m2 == pytest.approx(a.covered_area_m2, rel=2e-3)
    # the hole is not field: its 800 m^2 are not counted
    assert a.field_area_m2 == pytest.approx(200 * 160 - 800, abs=40)


def test_geojson_in_a_projected_crs_is_reprojected(tmp_path: Path):
    """A GeoJSON whose (2008 specification) `crs` names UTM 33 N gives the field of the same
    corners in lon/lat; the UTM coordinates come from PROJ (pyproj), the oracle."""
    from pyproj import Transformer

    outer = _ll([[0, 0], [600, 0], [600, 400], [0, 400], [0, 0]])
    utm = Transformer.from_crs("EPSG:4326", "EPSG:32633", always_xy=True)
    ring = [list(utm.transform(lon, lat)) for lon, lat in outer]
    _geojson(tmp_path, [ring], crs="urn:ogc:def:crs:EPSG::32633")
    text = _field_text(
        "area:\n  file: f.geojson\n"
        f"origin: {{lat_deg: {ORIGIN[0]}, lon_deg: {ORIGIN[1]}, alt_m: 300}}\n"
    )
    m = parse_scenario(text, source=str(tmp_path / "s.yaml"), base_dir=tmp_path).mission
    got = sorted((round(x, 3) + 0.0, round(y, 3) + 0.0) for x, y in m.field_xy)
    assert got == [(0, 0), (0, 400), (600, 0), (600, 400)]


def _walled_flight(tilt_roll_deg: float, wall_m: float):
    """A camera 20 m over flat ground flying east along y = 0, with a 2 m wide wall of
    `wall_m` along y = +-20..22 m; the camera looks sideways by `tilt_roll_deg` with a
    20 x 20 deg field of view. Returns the covered area (m^2) and the covered cells' |y|."""
    from planner.curves.trajectory import Primitive, Trajectory
    from planner.mission import CameraSpec
    from sim.evaluate import CoverageSettings, Trigger, evaluate_plan

    cam = CameraSpec(math.radians(20), math.radians(20), tilt_roll_rad=math.radians(tilt_roll_deg))
    xs = np.arange(-100.0, 301.0)
    ys = np.arange(-100.0, 101.0)
    z = np.where((np.abs(ys) >= 20.0) & (np.abs(ys) <= 22.0), wall_m, 0.0)[:, None]
    ground = Terrain(-100.0, -100.0, 1.0, 1.0, np.repeat(z, xs.size, axis=1))
    traj = Trajectory(
        (Primitive(-50.0, 0.0, 0.0, 300.0, 0.0, "cover", 0),), np.array([0.0, 300.0]),
        np.full(2, 20.0),
    )  # fmt: skip
    field = ((0.0, -90.0), (200.0, -90.0), (200.0, 90.0), (0.0, 90.0))
    res = evaluate_plan(
        traj, 17.0, field, cam, Trigger(interval_s=0.5),
        CoverageSettings(20.0, resolution_m=0.5, terrain=ground),
    )  # fmt: skip
    return res.covered_area_m2


def test_a_hill_hides_the_ground_behind_it():
    """Looking sideways 60 deg from the vertical, the rays fall 20 to 40 deg below the horizon
    and meet the flat ground 23.8 to 55 m out: behind a 15 m wall at 20..22 m, whose top the
    line from the camera (20 m up) clears only 84 m out. Without the wall that strip
    (31 m x 200 m, about 6200 m^2) is seen; with it only the wall's near slope (the bilinear
    ramp from 19 to 20 m, a metre wide) is. Looking straight down, the wall hides nothing."""
    open_ground = _walled_flight(60.0, 0.0)
    walled = _walled_flight(60.0, 15.0)
    assert open_ground == pytest.approx(31.2 * 200.0, rel=0.05)
    assert walled < 0.05 * open_ground
    # straight down (rays at least 80 deg below the horizon, the wall at most 15 m per metre)
    # the screen lets every ray through unmarched or marched clear: same area as open ground
    assert _walled_flight(0.0, 15.0) == pytest.approx(_walled_flight(0.0, 0.0), rel=1e-9)


def test_the_vertical_datum_is_the_rasters_own(tmp_path: Path):
    from sim.geo.geotiff import vertical_datum

    wkt1 = (
        'COMPD_CS["WGS 84 + EGM96 height",GEOGCS["WGS 84",DATUM["WGS_1984"]],'
        'VERT_CS["EGM96 height",VERT_DATUM["EGM96 geoid",2005]]]'
    )
    wkt2 = 'COMPOUNDCRS["NAD83 + NAVD88",GEOGCRS["NAD83"],VERTCRS["NAVD88 height",VDATUM["x"]]]'
    assert vertical_datum(Path("dem.tif"), wkt1) == "EGM96 height"
    assert vertical_datum(Path("dem.tif"), wkt2) == "NAVD88 height"
    assert vertical_datum(Path("N50E014.HGT"), 'GEOGCS["WGS 84"]') == "EGM96 geoid (SRTM)"
    tif = tmp_path / "slope.tif"
    _write_slope_and_hill(tif)
    field = np.array([[0, 0], [500, 0], [500, 500], [0, 500]], dtype=float)
    t = load_geotiff(tif, ORIGIN, field, margin_m=200.0)
    assert t.vertical_datum.startswith("not stated by the raster")


@pytest.mark.parametrize("step", ["0.01", "1e-300", "5e-324"])
def test_terrain_step_finer_than_the_grid_limit_is_refused_at_its_line(tmp_path: Path, step):
    """A terrain.step_m whose grid would have more than MAX_GRID_NODES nodes was coarsened
    without a word (0.001 m took 650 MB); it is refused at its own line, naming the finest
    step that works, before the raster is read."""
    from sim.geo.geotiff import MAX_GRID_NODES, grid_shape

    tif = tmp_path / "dem.tif"
    _write_slope_and_hill(tif)
    text = HEAD + (
        "area:\n  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]\n"
        f"terrain:\n  file: dem.tif\n  step_m: {step}\n"
        f"origin: {{lat_deg: {ORIGIN[0]}, lon_deg: {ORIGIN[1]}, alt_m: 300}}\n"
    )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source=str(tmp_path / "s.yaml"), base_dir=tmp_path)
    msg = str(info.value)
    line = text.splitlines().index(f"  step_m: {step}") + 1
    assert "\n" not in msg and f"s.yaml:{line}:" in msg and "terrain.step_m" in msg, msg
    assert f"more than the limit of {MAX_GRID_NODES}" in msg, msg
    finest = float(msg.rsplit("the finest step here is ", 1)[1].split()[0])
    side = float(msg.split(" m apart over the ", 1)[1].split(" m x ")[0])
    assert side > 500.0  # the field and the margin of its turns
    assert finest == pytest.approx(side / math.sqrt(MAX_GRID_NODES), abs=0.02)
    assert math.prod(grid_shape(side, side, finest)) <= MAX_GRID_NODES
    assert math.prod(grid_shape(side, side, finest - 0.01)) > MAX_GRID_NODES
    # that step is accepted, and the grid is the one asked for
    ok = text.replace(f"  step_m: {step}", f"  step_m: {finest}")
    terrain = parse_scenario(ok, source=str(tmp_path / "s.yaml"), base_dir=tmp_path).mission.terrain
    assert terrain.dx_m == finest
