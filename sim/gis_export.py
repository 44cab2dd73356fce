"""A plan on the map: GeoJSON (RFC 7946) and KML 2.2 of the field, its holes, the obstacles,
the planned path, the covering segments and home (issue 23; `sim.export.export_plan` writes
them, docs/export.md).

Every item is a Feature (a KML Placemark) with properties (KML: ExtendedData) naming what it
is (`kind`: "field", "hole", "keep-out zone", "barn", "obstacle", "planned path", "covering
segments", "home") and, for obstacles and barns, their `height_m` above the ground, the AMSL
altitude of their top `top_amsl_m` and the planner's clearances `clearance_h_m` /
`clearance_v_m`.

- Coordinates: [lon, lat] or [lon, lat, alt] (RFC 7946 section 3.1.1; KML the same order),
  through `sim.geo.geodesy.enu_to_geodetic_formulas` around the plan's origin (the exact
  ECEF formulas, to well under a millimetre of PROJ's `enu_to_geodetic`, without importing
  pyproj: every flight log writes this map).
- Rings: closed (first position = last); exteriors counter-clockwise, holes clockwise (RFC 7946
  section 3.1.6, the right-hand rule; KML's reference asks the same of outer boundaries). The
  field is one Polygon with its holes as interior rings, and each hole is a Feature of its own.
- Altitudes: the plan's z is above the ENU datum, the origin's AMSL altitude, so the path,
  segments and home are at origin alt + z (AMSL; KML `altitudeMode` absolute: relativeToGround
  would add a terrain a second time). Field and holes lie on the ground (GeoJSON: two
  positions; KML: clampToGround). An obstacle's top is origin alt + ground + height, the ground
  the highest under its footprint on a terrain (as the planner lifts over it), 0 on flat
  ground; in KML it is a Polygon extruded from the ground to that top (`extrude` 1, absolute).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from planner.geometry.terrain import Terrain
from sim.atomic import write_text
from sim.geo.geodesy import Origin, check_origin, enu_to_geodetic_formulas
from sim.log.fixed_json import fixed_point_positions, round_half_even
from sim.log.plan_io import trajectory_from_dict
from sim.scenario.model import Scenario

XY = Sequence[Sequence[float]]
TRACK_STEP = 10  # the map files' flown track keeps one log row in this many (2 Hz at 20 Hz)


# The map's records are plain classes with slots: a frozen dataclass costs ~0.8 ms to define, a
# NamedTuple ~0.2 ms, a class a tenth of that, paid at every process's first flight log
# (issue 22).
class Zone:
    """A hole or obstacle footprint (ENU metres) with its name, kind ("hole", "keep-out zone",
    "barn", "obstacle") and height above the ground (0: none)."""

    __slots__ = ("height_m", "kind", "name", "polygon_xy")

    def __init__(self, polygon_xy: XY, name: str, kind: str, height_m: float = 0.0) -> None:
        self.polygon_xy, self.name, self.kind, self.height_m = polygon_xy, name, kind, height_m


class GisScene:
    """What the map shows besides the plan: the field, its holes (barns and keep-out zones
    included), the obstacles around it, the planner's clearances and the terrain."""

    __slots__ = ("clearance_h_m", "clearance_v_m", "field_xy", "holes", "obstacles", "terrain")

    def __init__(
        self,
        field_xy: XY | None = None,
        holes: tuple[Zone, ...] = (),
        obstacles: tuple[Zone, ...] = (),
        clearance_h_m: float = 0.0,
        clearance_v_m: float = 0.0,
        terrain: Terrain | None = None,
    ) -> None:
        self.field_xy, self.holes, self.obstacles = field_xy, tuple(holes), tuple(obstacles)
        self.clearance_h_m, self.clearance_v_m = clearance_h_m, clearance_v_m
        self.terrain = terrain


class GisTrack:
    """The planned path's waypoints (lat, lon, z above the datum), home (lat, lon, AMSL alt)
    and the datum's AMSL altitude (the origin's)."""

    __slots__ = ("datum_alt_m", "home", "lat_deg", "lon_deg", "z_m")

    def __init__(
        self,
        lat_deg: np.ndarray,
        lon_deg: np.ndarray,
        z_m: np.ndarray,
        home: tuple[float, float, float],
        datum_alt_m: float,
    ) -> None:
        self.lat_deg, self.lon_deg, self.z_m = lat_deg, lon_deg, z_m
        self.home, self.datum_alt_m = home, datum_alt_m


def scenario_gis_scene(scn: Scenario) -> GisScene:
    """The field, holes (barns and keep-out zones included) and obstacles of a scenario."""
    m = scn.mission

    def hole_kind(keep_out: bool, height_m: float) -> str:
        return "keep-out zone" if keep_out else ("barn" if height_m > 0 else "hole")

    holes = tuple(
        Zone(
            h.polygon_xy,
            h.name or f"hole {i}",
            hole_kind(h.keep_out, h.height_m),
            0.0 if h.keep_out else h.height_m,
        )
        for i, h in enumerate(m.holes)
    )
    obstacles = tuple(
        Zone(ob.polygon_xy, ob.name or f"obstacle {i}", "obstacle", ob.height_m)
        for i, ob in enumerate(m.obstacles)
    )
    return GisScene(
        field_xy=m.field_xy,
        holes=holes,
        obstacles=obstacles,
        clearance_h_m=m.options.clearance_h_m,
        clearance_v_m=m.options.clearance_v_m,
        terrain=m.terrain,
    )


def escape(text: str) -> str:
    """XML character data: &, < and > escaped, & first (what xml.sax.saxutils.escape and
    html.escape(quote=False) do; their imports, urllib and http or html.entities, cost a
    few ms at every process's first flight log)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def ring_lonlat(xy: XY, origin: Origin, clockwise: bool = False) -> list[list[float]]:
    """A closed ring [[lon, lat], ...] of an ENU polygon, counter-clockwise (or clockwise)."""
    ring = orient(Polygon(np.asarray(xy, dtype=float)), sign=-1.0 if clockwise else 1.0)
    pts = np.asarray(ring.exterior.coords, dtype=float)
    lat, lon, _ = enu_to_geodetic_formulas(pts[:, 0], pts[:, 1], np.zeros(len(pts)), origin)
    out = np.column_stack([round_half_even(lon, 9), round_half_even(lat, 9)]).tolist()
    out[-1] = list(out[0])
    return out


def zone_properties(z: Zone, scene: GisScene, origin: Origin) -> dict[str, Any]:
    """A hole's or obstacle's properties; with a height, its top's AMSL altitude and the
    clearances."""
    props: dict[str, Any] = {"kind": z.kind, "name": z.name}
    if z.height_m > 0.0:
        ground = 0.0 if scene.terrain is None else scene.terrain.max_under_m(z.polygon_xy)
        props.update(
            height_m=float(z.height_m),
            top_amsl_m=round(origin[2] + ground + float(z.height_m), 3),
            clearance_h_m=float(scene.clearance_h_m),
            clearance_v_m=float(scene.clearance_v_m),
        )
    return props


def feature(geometry: dict[str, Any], **props: Any) -> dict[str, Any]:
    return {"type": "Feature", "properties": props, "geometry": geometry}


def scene_features(scene: GisScene, origin: Origin) -> list[dict[str, Any]]:
    """The field (holes as interior rings), each hole and each obstacle as GeoJSON Features."""
    feats = []
    if scene.field_xy is not None:
        rings = [ring_lonlat(scene.field_xy, origin)]
        rings += [ring_lonlat(h.polygon_xy, origin, clockwise=True) for h in scene.holes]
        feats.append(feature({"type": "Polygon", "coordinates": rings}, kind="field", name="field"))
    for z in (*scene.holes, *scene.obstacles):
        geom = {"type": "Polygon", "coordinates": [ring_lonlat(z.polygon_xy, origin)]}
        feats.append(feature(geom, **zone_properties(z, scene, origin)))
    return feats


def segment_lines(plan_doc: Mapping[str, Any], origin: Origin) -> list[list[list[float]]]:
    """The covering segments as [[lon, lat, AMSL alt], [..]] pairs."""
    segs = plan_doc.get("segments") or []
    if not segs:
        return []
    ends = np.array([[s["start"], s["end"]] for s in segs], dtype=float).reshape(-1, 3)
    la, lo, _ = enu_to_geodetic_formulas(ends[:, 0], ends[:, 1], ends[:, 2], origin)
    pts = [
        [round(float(x), 9), round(float(y), 9), round(origin[2] + float(z), 3)]
        for x, y, z in zip(lo, la, ends[:, 2], strict=True)
    ]
    return [pts[i : i + 2] for i in range(0, len(pts), 2)]


def geojson_dict(
    track: GisTrack, plan_doc: Mapping[str, Any], origin: Origin, scene: GisScene | None = None
) -> dict[str, Any]:
    """The FeatureCollection of the plan (see the module docstring): the planned path first,
    then the covering segments, home, and with `scene` the field, holes and obstacles."""
    origin = check_origin(origin)
    alt0 = track.datum_alt_m
    path = [
        [round(float(lo), 9), round(float(la), 9), round(alt0 + float(z), 3)]
        for la, lo, z in zip(track.lat_deg, track.lon_deg, track.z_m, strict=True)
    ]
    feats = [
        feature(
            {"type": "LineString", "coordinates": path},
            kind="planned path",
            name="planned track",
            altitude="origin alt + z (m AMSL)",
        )
    ]
    segs = segment_lines(plan_doc, origin)
    if segs:
        feats.append(
            feature(
                {"type": "MultiLineString", "coordinates": segs},
                kind="covering segments",
                name="covering segments",
                count=len(segs),
            )
        )
    hl, ho, ha = track.home
    feats.append(feature({"type": "Point", "coordinates": [ho, hl, ha]}, kind="home", name="home"))
    if scene is not None:
        feats += scene_features(scene, origin)
    return {"type": "FeatureCollection", "features": feats}


_PATH_ALTITUDE = "origin alt + z (m AMSL)"


def path_positions(xyz: np.ndarray, origin: Origin) -> np.ndarray:
    """(n, 3) [lon, lat, alt] of the finite ENU points (z above the datum), at origin alt + z
    AMSL, rounded to 9 decimals of a degree (0.1 mm) and to the millimetre."""
    p = np.asarray(xyz, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    lat, lon, _ = enu_to_geodetic_formulas(p[:, 0], p[:, 1], p[:, 2], origin)
    return np.column_stack(
        [round_half_even(lon, 9), round_half_even(lat, 9), round_half_even(origin[2] + p[:, 2], 3)]
    )


def path_feature(xyz: np.ndarray, origin: Origin, kind: str, name: str) -> dict[str, Any]:
    """A LineString Feature of ENU points (z above the datum) at origin alt + z, AMSL."""
    geom = {"type": "LineString", "coordinates": path_positions(xyz, origin).tolist()}
    return feature(geom, kind=kind, name=name, altitude=_PATH_ALTITUDE)


def compact_json(value: Any) -> str:
    """Compact JSON (no spaces), NaN and infinities refused."""
    return json.dumps(value, separators=(",", ":"), allow_nan=False)


def path_feature_json(xyz: np.ndarray, origin: Origin, kind: str, name: str) -> str:
    """`path_feature` as compact JSON, its positions written by numpy
    (`sim.log.fixed_json.fixed_point_positions`: the same numbers, in fixed-point text, a
    few times faster for the thousands of positions of a planned path)."""
    props = compact_json({"kind": kind, "name": name, "altitude": _PATH_ALTITUDE})
    coords = fixed_point_positions(path_positions(xyz, origin), (9, 9, 3))
    return (
        f'{{"type":"Feature","properties":{props},'
        f'"geometry":{{"type":"LineString","coordinates":{coords}}}}}'
    )


def gap_features(gaps: Sequence[Polygon], origin: Origin) -> list[dict[str, Any]]:
    """The coverage gaps (ENU polygons, holes allowed) as Polygon Features on the ground, with
    their `area_m2`."""
    out = []
    for i, g in enumerate(gaps):
        rings = [ring_lonlat(np.asarray(g.exterior.coords)[:-1], origin)]
        rings += [
            ring_lonlat(np.asarray(r.coords)[:-1], origin, clockwise=True) for r in g.interiors
        ]
        geom = {"type": "Polygon", "coordinates": rings}
        out.append(
            feature(geom, kind="coverage gap", name=f"gap {i}", area_m2=round(float(g.area), 2))
        )
    return out


def _segments_features(plan_doc: Mapping[str, Any], origin: Origin) -> list[dict[str, Any]]:
    segs = segment_lines(plan_doc, origin)
    if not segs:
        return []
    geom = {"type": "MultiLineString", "coordinates": segs}
    return [feature(geom, kind="covering segments", name="covering segments", count=len(segs))]


# A flight log's planned path (/scene, /geojson, the map files: `sim.pipeline.write_flight_log`):
# the plan's own primitives evaluated where a polyline through them stays within a few
# centimetres of the path (`Trajectory.chord_s`), rather than plan.json's trajectory (a point a
# metre), so that every log does not encode, convert and write 12 000 positions for the
# demo's 12 km (issue 22).
MAP_PATH_TOLERANCE_M = 0.02


def map_path_xyz(
    plan_doc: Mapping[str, Any], tolerance_m: float = MAP_PATH_TOLERANCE_M
) -> np.ndarray:
    """(n, 3) points of the plan document's path, on it, the polyline through them within
    `tolerance_m` of it (`Trajectory.chord_s` of its primitives and altitude profile); a
    document without primitives (a hand-made one: plan.json always has them) is drawn as its
    trajectory's points."""
    if "primitives" not in plan_doc or "altitude_profile" not in plan_doc:
        return planned_xyz(plan_doc)
    traj = trajectory_from_dict(plan_doc)
    return traj.sample_at(traj.chord_s(tolerance_m)).xyz()


def planned_xyz(plan_doc: Mapping[str, Any]) -> np.ndarray:
    """The plan document's trajectory as an (n, 3) array (its lists, or an array already: a
    drawn document's, `map_plan_doc`; a log no longer reads plan.json's 12 000 points)."""
    traj = plan_doc.get("trajectory")
    return np.asarray([] if traj is None else traj, dtype=float).reshape(-1, 3)


def map_plan_doc(plan_doc: Mapping[str, Any]) -> dict[str, Any]:
    """The plan document as a flight log draws it (/scene, /geojson, the map files): its
    trajectory the array of `map_path_xyz` (an eighth of the positions, the path within
    `MAP_PATH_TOLERANCE_M`); the log attaches plan.json itself, every point in it."""
    return {**plan_doc, "trajectory": map_path_xyz(plan_doc)}


def flight_map_geojson(
    scene: GisScene, plan_doc: Mapping[str, Any] | None, origin: Origin
) -> dict[str, Any]:
    """The FeatureCollection a flight MCAP's /geojson shows on Foxglove's Map: the field, holes
    and obstacles, and with `plan_doc` the planned path and the covering segments."""
    origin = check_origin(origin)
    feats = scene_features(scene, origin)
    if plan_doc is not None:
        traj = planned_xyz(plan_doc)
        if len(traj) >= 2:
            feats.append(path_feature(traj, origin, "planned path", "planned track"))
        feats += _segments_features(plan_doc, origin)
    return {"type": "FeatureCollection", "features": feats}


def flight_map_features_json(
    scene: GisScene, plan_doc: Mapping[str, Any] | None, origin: Origin
) -> list[str]:
    """The features of `flight_map_geojson`, each as compact JSON, the planned path's by
    `path_feature_json`: what the flight MCAP's /geojson sends (`sim.pipeline`)."""
    origin = check_origin(origin)
    texts = [compact_json(f) for f in scene_features(scene, origin)]
    if plan_doc is not None:
        traj = planned_xyz(plan_doc)
        if len(traj) >= 2:
            texts.append(path_feature_json(traj, origin, "planned path", "planned track"))
        texts += [compact_json(f) for f in _segments_features(plan_doc, origin)]
    return texts


def kml_coords(positions: Sequence[Sequence[float]]) -> str:
    return " ".join(
        f"{p[0]:.9f},{p[1]:.9f}" + (f",{p[2]:.3f}" if len(p) > 2 else "") for p in positions
    )


def extended_data(props: Mapping[str, Any]) -> str:
    data = "".join(
        f'<Data name="{escape(str(k))}"><value>{escape(str(v))}</value></Data>'
        for k, v in props.items()
    )
    return f"<ExtendedData>{data}</ExtendedData>"


def kml_polygon(rings: list[list[list[float]]], top_m: float | None = None) -> str:
    """A KML Polygon of [lon, lat] rings (outer first), on the ground, or extruded up to the
    AMSL altitude `top_m`."""

    def ring(r: list[list[float]]) -> str:
        pts = r if top_m is None else [[*p, top_m] for p in r]
        return f"<LinearRing><coordinates>{kml_coords(pts)}</coordinates></LinearRing>"

    mode = (
        "<altitudeMode>clampToGround</altitudeMode>"
        if top_m is None
        else "<extrude>1</extrude><altitudeMode>absolute</altitudeMode>"
    )
    inner = "".join(f"<innerBoundaryIs>{ring(r)}</innerBoundaryIs>" for r in rings[1:])
    return f"<Polygon>{mode}<outerBoundaryIs>{ring(rings[0])}</outerBoundaryIs>{inner}</Polygon>"


def kml_placemark(name: str, style: str, geometry: str, props: Mapping[str, Any]) -> str:
    return (
        f"<Placemark><name>{escape(name)}</name><styleUrl>#{style}</styleUrl>"
        f"{extended_data(props)}{geometry}</Placemark>\n"
    )


KML_STYLES = (
    '<Style id="track"><LineStyle><color>ffff8000</color><width>3</width></LineStyle></Style>\n'
    '<Style id="segments"><LineStyle><color>ff00c000</color><width>4</width></LineStyle></Style>\n'
    '<Style id="home"><IconStyle><scale>1.2</scale></IconStyle></Style>\n'
    '<Style id="field"><LineStyle><color>ff00ffff</color><width>2</width></LineStyle>'
    "<PolyStyle><color>4000ffff</color></PolyStyle></Style>\n"
    '<Style id="hole"><LineStyle><color>ffff0000</color><width>2</width></LineStyle>'
    "<PolyStyle><color>60ff0000</color></PolyStyle></Style>\n"
    '<Style id="obstacle"><LineStyle><color>ff0000ff</color><width>2</width></LineStyle>'
    "<PolyStyle><color>a00000ff</color></PolyStyle></Style>\n"
)


def kml_scene(scene: GisScene, origin: Origin) -> str:
    """The field, holes and obstacles as KML Placemarks (see the module docstring)."""
    out = []
    for f in scene_features(scene, origin):
        props = f["properties"]
        top = props.get("top_amsl_m")
        style = "obstacle" if top is not None else ("field" if props["kind"] == "field" else "hole")
        geom = kml_polygon(f["geometry"]["coordinates"], top)
        out.append(kml_placemark(props["name"] or props["kind"], style, geom, props))
    return "".join(out)


def kml_text(
    track: GisTrack,
    plan_doc: Mapping[str, Any] | None = None,
    origin: Origin | None = None,
    scene: GisScene | None = None,
    name: str = "skysweep plan",
) -> str:
    """The KML 2.2 document of the plan: home, the planned path, the covering segments (with
    `plan_doc` and `origin`) and with `scene` the field, holes and extruded obstacles."""
    alt0 = track.datum_alt_m
    path = [
        (float(lo), float(la), alt0 + float(z))
        for la, lo, z in zip(track.lat_deg, track.lon_deg, track.z_m, strict=True)
    ]
    hl, ho, ha = track.home
    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        '<kml xmlns="http://www.opengis.net/kml/2.2">\n',
        f"<Document><name>{escape(name)}</name>\n",
        KML_STYLES,
        kml_placemark(
            "home",
            "home",
            "<Point><altitudeMode>absolute</altitudeMode>"
            f"<coordinates>{ho:.9f},{hl:.9f},{ha:.3f}</coordinates></Point>",
            {"kind": "home"},
        ),
        kml_placemark(
            "planned track",
            "track",
            "<LineString><altitudeMode>absolute</altitudeMode>"
            f"<coordinates>{kml_coords(path)}</coordinates></LineString>",
            {"kind": "planned path", "altitude": "origin alt + z (m AMSL)"},
        ),
    ]
    if plan_doc is not None and origin is not None:
        segs = segment_lines(plan_doc, check_origin(origin))
        if segs:
            lines = "".join(
                "<LineString><altitudeMode>absolute</altitudeMode>"
                f"<coordinates>{kml_coords(s)}</coordinates></LineString>"
                for s in segs
            )
            parts.append(
                kml_placemark(
                    "covering segments",
                    "segments",
                    f"<MultiGeometry>{lines}</MultiGeometry>",
                    {"kind": "covering segments", "count": len(segs)},
                )
            )
    if scene is not None and origin is not None:
        parts.append(kml_scene(scene, check_origin(origin)))
    parts.append("</Document>\n</kml>\n")
    return "".join(parts)


def _kml_line(coords: Sequence[Sequence[float]]) -> str:
    return (
        "<LineString><altitudeMode>absolute</altitudeMode>"
        f"<coordinates>{kml_coords(coords)}</coordinates></LineString>"
    )


_KML_STYLE_OF = {
    "planned path": "track",
    "flown track": "flown",
    "covering segments": "segments",
    "field": "field",
    "coverage gap": "gap",
}


def kml_of_geojson(doc: Mapping[str, Any], name: str) -> str:
    """The KML 2.2 document of a GeoJSON FeatureCollection of `flight_map_geojson`,
    `gap_features` and `path_feature` features: each a Placemark with its properties as
    ExtendedData; lines at their absolute (AMSL) altitudes; polygons on the ground, or, with a
    `top_amsl_m` (obstacles, barns), extruded from the ground to it."""
    styles = KML_STYLES + (
        '<Style id="flown"><LineStyle><color>ff111111</color><width>2</width></LineStyle></Style>\n'
        '<Style id="gap"><LineStyle><color>ff1c1ae4</color><width>1</width></LineStyle>'
        "<PolyStyle><color>a01c1ae4</color></PolyStyle></Style>\n"
    )
    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>\n',
        '<kml xmlns="http://www.opengis.net/kml/2.2">\n',
        f"<Document><name>{escape(name)}</name>\n",
        styles,
    ]
    for f in doc["features"]:
        props, g = f["properties"], f["geometry"]
        kind = str(props.get("kind", ""))
        if g["type"] == "Polygon":
            top = props.get("top_amsl_m")
            style = "obstacle" if top is not None else _KML_STYLE_OF.get(kind, "hole")
            geom = kml_polygon(g["coordinates"], top)
        elif g["type"] == "LineString":
            style, geom = _KML_STYLE_OF.get(kind, "track"), _kml_line(g["coordinates"])
        elif g["type"] == "MultiLineString":
            lines = "".join(_kml_line(c) for c in g["coordinates"])
            style, geom = (
                _KML_STYLE_OF.get(kind, "segments"),
                f"<MultiGeometry>{lines}</MultiGeometry>",
            )
        else:
            continue
        parts.append(kml_placemark(str(props.get("name") or kind), style, geom, props))
    parts.append("</Document>\n</kml>\n")
    return "".join(parts)


def write_map_files(
    path: Path,
    title: str,
    log: Any,
    doc: Mapping[str, Any],
    gaps: Sequence[Mapping[str, Any]],
    origin: Origin,
) -> None:
    """A flight's map for GIS tools beside its MCAP `path` (suffix .geojson, .kml; written
    atomically): the features of `doc` (`flight_map_geojson`), the coverage `gaps` and the
    flown track of the FlightLog `log` (`TRACK_STEP` rows apart, and the last)."""
    n = len(log)
    rows = np.arange(0, n, TRACK_STEP)
    if n and rows[-1] != n - 1:
        rows = np.append(rows, n - 1)  # and the last (np.unique would import numpy.ma, 13 ms)
    xyz = np.column_stack([log.x_m, log.y_m, log.z_m])[rows]
    feats = [*doc["features"], *gaps]
    if len(xyz) >= 2:
        feats.append(path_feature(xyz, origin, "flown track", "flown track"))
    fc = {"type": "FeatureCollection", "features": feats}
    write_text(path.with_suffix(".geojson"), json.dumps(fc, allow_nan=False) + "\n")
    write_text(path.with_suffix(".kml"), kml_of_geojson(fc, title))
