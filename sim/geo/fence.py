"""A mission's geofence polygons, in the plan's ENU metres and in WGS84 latitude/longitude.

What ArduPilot's polygon fences (AC_PolyFence_loader: POLYGON_INCLUSION, POLYGON_EXCLUSION) and
QGroundControl's .plan geoFence ("Plan File Format": polygons of [lat, lon] in clockwise order,
each with its inclusion flag) hold: the inclusion fence is the field and the planned ground
track, turns included, grown by a margin; each exclusion fence is an obstacle's footprint grown
by its horizontal clearance. ArduPilot's polygon fences have no height, so an obstacle the plan
is lifted over (its grown footprint meets the ground track) gets no exclusion fence: the
aircraft would breach it on the plan itself.

The polygons are simplified (Douglas-Peucker, shapely) with a tolerance t after growing by the
margin plus t, so the simplified boundary, within t of the grown one, still keeps the margin:
the inclusion fence contains the track grown by `margin_m`, each exclusion fence the footprint
grown by its clearance. Conversion to latitude/longitude: `sim.geo.geodesy.enu_to_geodetic`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPoint, Polygon
from shapely.geometry.polygon import orient

from sim.geo.geodesy import Origin, enu_to_geodetic

XY = tuple[tuple[float, float], ...]


def simplified_grown(geom, grow_m: float, tolerance_m: float) -> Polygon:
    """`geom` grown by `grow_m` + `tolerance_m`, simplified with `tolerance_m`, without holes,
    its ring clockwise (QGC's winding)."""
    grown = geom.buffer(grow_m + tolerance_m, quad_segs=16)
    if grown.geom_type != "Polygon":
        grown = grown.convex_hull  # pieces apart: their hull still contains them
    outer = Polygon(grown.exterior).simplify(tolerance_m, preserve_topology=True)
    return orient(outer, sign=-1.0)


def ring_xy(poly: Polygon) -> np.ndarray:
    """The polygon's ring as (N, 2) x/y, the closing vertex left out."""
    return np.asarray(poly.exterior.coords, dtype=float)[:-1, :2]


def inclusion_xy(
    track_xy: np.ndarray,
    field_xy: XY | None,
    margin_m: float,
    tolerance_m: float | None = None,
) -> np.ndarray:
    """The inclusion fence: the field (if given) and the ground track grown by `margin_m`."""
    if not margin_m > 0.0:
        raise ValueError(f"the fence margin must be positive, got {margin_m}")
    tol = 0.1 * margin_m if tolerance_m is None else tolerance_m
    track = np.asarray(track_xy, dtype=float)[:, :2]
    parts = [LineString(track) if len(track) > 1 else MultiPoint(track)]
    if field_xy is not None:
        parts.append(Polygon(field_xy))
    return ring_xy(simplified_grown(shapely.union_all(parts), margin_m, tol))


def exclusions_xy(
    footprints_xy: Sequence[XY],
    clearance_h_m: float,
    track_xy: np.ndarray,
    tolerance_m: float = 0.5,
) -> tuple[list[np.ndarray], list[int]]:
    """(exclusion fences of the footprints the ground track keeps clear of, indices of those
    it crosses: lifted over, no fence)."""
    track = LineString(np.asarray(track_xy, dtype=float)[:, :2])
    fences, crossed = [], []
    for i, fp in enumerate(footprints_xy):
        poly = simplified_grown(Polygon(fp), clearance_h_m, tolerance_m)
        if poly.intersects(track):
            crossed.append(i)
        else:
            fences.append(ring_xy(poly))
    return fences, crossed


def lat_lon_ring(xy: np.ndarray, origin: Origin) -> tuple[tuple[float, float], ...]:
    """((lat_deg, lon_deg), ...) of ENU x/y points at the origin's height."""
    xy = np.asarray(xy, dtype=float)
    lat, lon, _ = enu_to_geodetic(xy[:, 0], xy[:, 1], np.zeros(len(xy)), origin)
    return tuple((float(a), float(o)) for a, o in zip(lat, lon, strict=True))
