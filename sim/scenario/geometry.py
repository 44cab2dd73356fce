"""The scenario's geometry: the field, its holes and the obstacles, in local ENU metres.

Polygons are given as [x, y] metres around the origin, as [lon, lat] degrees (converted at the
scenario's `origin` by `sim.geo.geoinput`), or as a GeoJSON/KML/shapefile next to the scenario.
Every ring is checked: vertex count, distance from the origin, no repeated vertices, non-zero
area, no self-intersection (`shapely`'s validity, with the edges near the crossing named), and
made counter-clockwise. Holes must lie inside the field and apart from each other.

The field's minimum width, which a single pass must not exceed, is the minimum over the edge
directions of the polygon's extent across that edge (rotating calipers, Shamos 1978; exact for
convex polygons, `calipers`). The thesis's method (000_1dbc527427ca7ccc.txt) covers convex
fields only (assumption 1 in chapter 3).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from planner.mission import Hole, Obstacle
from sim.inputs import InputFileError
from sim.scenario.keys import AREA_KEYS, HOLE_KEYS, OBSTACLE_KEYS
from sim.scenario.model import GeoOrigin
from sim.scenario.provenance import file_sha256
from sim.scenario.strict_yaml import (
    TAG,
    Ctx,
    Node,
    ScalarNode,
    SequenceNode,
    StrictMap,
    check_range,
    describe,
    fmt_number,
    is_null,
    node_line,
    read_number,
    read_string,
    read_xy,
)

__all__ = [
    "MAX_DISTANCE_FROM_ORIGIN_M",
    "MAX_FIELD_ACROSS_M",
    "MAX_VERTICES",
    "GeoInput",
    "calipers",
    "geo_origin_default",
    "read_field",
    "read_lonlat",
    "read_obstacles",
]

MAX_VERTICES = 5000
MAX_FIELD_ACROSS_M = 50_000.0
MAX_DISTANCE_FROM_ORIGIN_M = 50_000.0
_MIN_AREA_M2 = 1e-6
_MIN_VERTEX_GAP_M = 1e-6


def read_lonlat(ctx: Ctx, node: Node, path: str) -> tuple[float, float]:
    """A point [lon, lat] (or [lon, lat, alt]) in degrees, both in range."""
    if not isinstance(node, SequenceNode) or len(node.value) not in (2, 3):
        got = describe(node)
        if isinstance(node, SequenceNode):
            got = f"a list of {len(node.value)}"
        raise ctx.error(node_line(node), path, f"expected a point [lon, lat] in degrees, got {got}")
    lon = read_number(ctx, node.value[0], f"{path}[0]")
    lat = read_number(ctx, node.value[1], f"{path}[1]")
    check_range(ctx, node_line(node), f"{path}[0]", lon, unit="deg", ge=-180.0, le=180.0)
    check_range(ctx, node_line(node), f"{path}[1]", lat, unit="deg", gt=-90.0, lt=90.0)
    return lon, lat


def _polygon_points(
    ctx: Ctx, node: Node, path: str, geo: Any = None
) -> tuple[np.ndarray, list[int]]:
    """Vertices (N, 2) and the line of each, with type, count and distance checks.

    With `geo` (a `GeoInput`), the vertices are [lon, lat] degrees, converted to ENU metres."""
    what = "[lon, lat]" if geo is not None else "[x, y]"
    if not isinstance(node, SequenceNode):
        raise ctx.error(
            node_line(node), path, f"expected a list of {what} vertices, got {describe(node)}"
        )
    n = len(node.value)
    if n < 3:
        raise ctx.error(node_line(node), path, f"a polygon needs at least 3 vertices, got {n}")
    if n > MAX_VERTICES:
        raise ctx.error(
            node_line(node), path, f"{n} vertices is more than the limit of {MAX_VERTICES}"
        )
    lines = [node_line(item) for item in node.value]
    if geo is None:
        pts = np.array([read_xy(ctx, item, f"{path}[{i}]") for i, item in enumerate(node.value)])
    else:
        ll = np.array([read_lonlat(ctx, item, f"{path}[{i}]") for i, item in enumerate(node.value)])
        pts = geo.to_enu(ll)
    return _check_distance(ctx, pts, lines, path), lines


def _check_distance(ctx: Ctx, pts: np.ndarray, lines: list[int], path: str) -> np.ndarray:
    dist = np.hypot(pts[:, 0], pts[:, 1])
    far = int(np.argmax(dist))
    if dist[far] > MAX_DISTANCE_FROM_ORIGIN_M:
        raise ctx.error(
            lines[far],
            f"{path}[{far}]",
            f"vertex is {fmt_number(dist[far] / 1000.0)} km from the origin; coordinates are local "
            f"ENU metres around origin.lat_deg/lon_deg, at most "
            f"{fmt_number(MAX_DISTANCE_FROM_ORIGIN_M / 1000.0)} km away",
        )
    return pts


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _check_simple_polygon(ctx: Ctx, pts: np.ndarray, lines: list[int], path: str) -> None:
    """No repeated consecutive vertices, non-zero area, no self-intersection."""
    gaps = np.hypot(*(np.roll(pts, -1, axis=0) - pts).T)
    bad = np.flatnonzero(gaps < _MIN_VERTEX_GAP_M)
    if bad.size:
        i = int(bad[0])
        j = (i + 1) % len(pts)
        if j == 0:
            raise ctx.error(
                lines[i],
                f"{path}[{i}]",
                "the last vertex repeats the first; leave it out (the polygon closes itself)",
            )
        raise ctx.error(lines[j], f"{path}[{j}]", f"repeats the previous vertex {path}[{i}]")
    if Polygon(pts).convex_hull.area < _MIN_AREA_M2:
        raise ctx.error(lines[0], path, "the polygon has zero area (its vertices are collinear)")
    poly = Polygon(pts)
    if not poly.is_valid:
        why = explain_validity(poly)
        m = re.search(r"\[([-+0-9.eE]+) ([-+0-9.eE]+)\]", why)
        edges = [0]
        where = ""
        if m:
            p = np.array([float(m.group(1)), float(m.group(2))])
            edges = _edges_near(pts, p)
            where = f" near ({fmt_number(p[0])}, {fmt_number(p[1])})"
        which = " and ".join(f"{i}-{(i + 1) % len(pts)}" for i in edges[:2])
        raise ctx.error(
            lines[edges[0]],
            path,
            f"the polygon crosses or touches itself{where} (edges between vertices {which})",
        )


def _edges_near(pts: np.ndarray, p: np.ndarray) -> list[int]:
    """Indices of the edges (i, i+1) nearest to point p (all within a tolerance of the nearest)."""
    a = pts
    d = np.roll(pts, -1, axis=0) - a
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    dist = np.hypot(*(a + t[:, None] * d - p).T)
    tol = 1e-6 * max(1.0, float(np.abs(pts).max()))
    return [int(i) for i in np.flatnonzero(dist <= dist.min() + tol)]


def calipers(pts: np.ndarray) -> tuple[float, float]:
    """(minimum width, diameter) of a convex counter-clockwise polygon, in O(n log n).

    Rotating calipers (Shamos 1978; Toussaint 1983): the minimum width is attained across an
    edge, and the diameter at an antipodal pair, which is an endpoint of some edge i together
    with the vertex farthest from that edge. That vertex is the one extreme in edge i's inward
    normal, found by bisection on the (monotone) edge angles: the vertex j between edges j-1
    and j is extreme for the edge angle phi_i + pi when phi_{j-1} <= phi_i + pi <= phi_j.
    """
    n = len(pts)
    e = np.roll(pts, -1, axis=0) - pts
    phi = np.arctan2(e[:, 1], e[:, 0])
    phi = phi[0] + np.concatenate([[0.0], np.cumsum(np.mod(np.diff(phi), 2.0 * np.pi))])
    phi_ext = np.concatenate([phi, phi + 2.0 * np.pi, phi + 4.0 * np.pi])
    j0 = np.searchsorted(phi_ext, phi + np.pi)
    # The bisection can be off by one at ties and rounding: take the best of the neighbours.
    cand = np.mod(j0[:, None] + np.arange(-1, 2)[None, :], n)  # (n, 3)
    inward = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    far = pts[cand]  # (n, 3, 2)
    width = np.einsum("ik,ijk->ij", inward, far - pts[:, None, :]).max(axis=1)
    nxt = np.roll(pts, -1, axis=0)
    d0 = np.hypot(*(far - pts[:, None, :]).transpose(2, 0, 1))
    d1 = np.hypot(*(far - nxt[:, None, :]).transpose(2, 0, 1))
    return float(width.min()), float(max(d0.max(), d1.max()))


class GeoInput:
    """Where relative files are, and the origin that lon/lat input is converted at."""

    def __init__(self, base_dir: Path | None, origin: GeoOrigin) -> None:
        self.base_dir = base_dir
        self.origin = origin
        # every file read, as the scenario names it, with its SHA-256 (sim.scenario.provenance)
        self.files: list[tuple[str, str]] = []

    def to_enu(self, lonlat: np.ndarray) -> np.ndarray:
        from sim.geo.geoinput import lonlat_to_enu

        o = (self.origin.lat_deg, self.origin.lon_deg, self.origin.alt_m)
        x, y = lonlat_to_enu(lonlat[:, 0], lonlat[:, 1], o)
        return np.column_stack([x, y])

    def file(self, ctx: Ctx, m: StrictMap, key: str) -> Path:
        node = m.node(key)
        assert node is not None
        name = read_string(ctx, node, m.sub(key))
        if self.base_dir is None:
            raise ctx.error(
                node_line(node),
                m.sub(key),
                f"{name!r} is read next to the scenario file, and this scenario has none",
            )
        from sim.geo.geoinput import resolve_inside

        try:
            path = resolve_inside(self.base_dir, name)
            self.files.append((name, file_sha256(path)))
        except ValueError as e:
            raise ctx.error(node_line(node), m.sub(key), str(e)) from None
        except InputFileError as e:
            raise ctx.error(node_line(node), m.sub(key), f"{name}: {e.problem}") from None
        return path

    def polygons(self, ctx: Ctx, m: StrictMap, key: str):
        from sim.geo.geoinput import read_polygons

        path = self.file(ctx, m, key)
        try:
            return read_polygons(path)
        except (ValueError, OSError, UnicodeDecodeError) as e:
            raise ctx.error(m.line_of(key), m.sub(key), str(e)) from None


_SOURCES = ("polygon", "polygon_lonlat", "file")


def _one_source(ctx: Ctx, m: StrictMap, allowed: Sequence[str]) -> str:
    given = [k for k in allowed if m.has(k)]
    if len(given) > 1:
        raise ctx.error(
            m.line_of(given[1]), m.sub(given[1]), f"give one of {', '.join(allowed)}, not both"
        )
    if not given:
        raise m.missing(allowed[0], f"required: give one of {', '.join(allowed)}")
    return given[0]


def _ring_checked(
    ctx: Ctx, pts: np.ndarray, lines: list[int], path: str
) -> tuple[tuple[float, float], ...]:
    _check_simple_polygon(ctx, pts, lines, path)
    if _signed_area(pts) < 0.0:
        pts = pts[::-1].copy()
    return tuple((float(x), float(y)) for x, y in pts)


def _file_ring(ctx, geo: GeoInput, ring_ll: np.ndarray, line: int, path: str):
    if len(ring_ll) > MAX_VERTICES:
        raise ctx.error(line, path, f"{len(ring_ll)} vertices is more than the limit")
    pts = _check_distance(ctx, geo.to_enu(ring_ll), [line] * len(ring_ll), path)
    return _ring_checked(ctx, pts, [line] * len(pts), path)


def geo_origin_default(
    ctx: Ctx, top: StrictMap, base_dir: Path | None
) -> tuple[float, float] | None:
    """(lon, lat) of the field's centroid when the field is given in lon/lat and no origin is."""
    if top.has("origin"):
        return None
    area = top.mapping("area", AREA_KEYS)
    if area.has("polygon_lonlat"):
        node = area.node("polygon_lonlat")
        if not isinstance(node, SequenceNode) or len(node.value) < 3:
            return None
        ll = np.array(
            [read_lonlat(ctx, it, f"area.polygon_lonlat[{i}]") for i, it in enumerate(node.value)]
        )
    elif area.has("file"):
        polys = GeoInput(base_dir, GeoOrigin()).polygons(ctx, area, "file")
        ll = polys[0].exterior
    else:
        return None
    poly = Polygon(ll)
    if not poly.is_valid or poly.area <= 0:  # the field's own checks will say what is wrong
        lo, hi = ll.min(axis=0), ll.max(axis=0)
        return float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2)
    c = poly.centroid
    return float(c.x), float(c.y)


def read_field(
    ctx: Ctx, top: StrictMap, geo: GeoInput
) -> tuple[tuple[tuple[float, float], ...], tuple[Hole, ...], float, int]:
    """The field, counter-clockwise; its holes; the minimum width of its hull; its line."""
    area = top.mapping("area", AREA_KEYS)
    src = _one_source(ctx, area, _SOURCES)
    node = area.node(src)
    assert node is not None
    path = area.sub(src)
    holes: list[Hole] = []
    where: list[tuple[int, str]] = []
    if src == "file":
        polys = geo.polygons(ctx, area, "file")
        if len(polys) != 1:
            raise ctx.error(
                node_line(node), path, f"the file has {len(polys)} polygons; the field must be one"
            )
        field_xy = _file_ring(ctx, geo, polys[0].exterior, node_line(node), path)
        for k, h in enumerate(polys[0].holes):
            hxy = _file_ring(ctx, geo, h, node_line(node), f"{path} hole {k}")
            holes.append(Hole(hxy, 0.0, True, f"{Path(str(node.value)).name} hole {k}"))
            where.append((node_line(node), path))
    else:
        pts, lines = _polygon_points(ctx, node, path, geo if src == "polygon_lonlat" else None)
        field_xy = _ring_checked(ctx, pts, lines, path)
    for h, line, hpath in _read_holes(ctx, area, geo):
        holes.append(h)
        where.append((line, hpath))
    fpoly = Polygon(field_xy)
    for i, h in enumerate(holes):
        hp = Polygon(h.polygon_xy)
        if not fpoly.contains(hp) or hp.intersects(fpoly.exterior):
            raise ctx.error(
                where[i][0],
                where[i][1],
                f"hole {h.name!r} is not inside the field (holes must lie within its outer "
                "ring, not touching it; put a notch in area.polygon instead)",
            )
        for j in range(i):
            if Polygon(holes[j].polygon_xy).intersects(hp):
                raise ctx.error(
                    where[i][0],
                    where[i][1],
                    f"holes {holes[j].name!r} and {h.name!r} overlap or touch; merge them",
                )
    hull = np.asarray(fpoly.convex_hull.exterior.coords, dtype=float)[:-1]
    if _signed_area(hull) < 0:
        hull = hull[::-1]
    width, across = calipers(hull)
    if across > MAX_FIELD_ACROSS_M:
        raise ctx.error(
            node_line(node),
            path,
            f"the field is {fmt_number(across / 1000.0)} km across, more than the limit of "
            f"{fmt_number(MAX_FIELD_ACROSS_M / 1000.0)} km",
        )
    return field_xy, tuple(holes), width, node_line(node)


def _read_holes(ctx: Ctx, area: StrictMap, geo: GeoInput) -> list[tuple[Hole, int, str]]:
    node = area.node("holes")
    if node is None:
        return []
    if not isinstance(node, SequenceNode):
        raise ctx.error(
            node_line(node), area.sub("holes"), f"expected a list of holes, got {describe(node)}"
        )
    out = []
    for i, item in enumerate(node.value):
        path = f"area.holes[{i}]"
        if is_null(item):
            raise ctx.error(
                node_line(item), path, "empty hole (needs polygon and height_m or keep_out)"
            )
        h = StrictMap(ctx, item, path, node_line(item), HOLE_KEYS)
        name = h.string("name", path)
        src = _one_source(ctx, h, ("polygon", "polygon_lonlat"))
        pnode = h.node(src)
        pts, lines = _polygon_points(ctx, pnode, h.sub(src), geo if src != "polygon" else None)
        xy = _ring_checked(ctx, pts, lines, h.sub(src))
        keep_out = False
        if h.has("keep_out"):
            kn = h.node("keep_out")
            if not (isinstance(kn, ScalarNode) and kn.tag == TAG + "bool"):
                raise ctx.error(
                    node_line(kn), h.sub("keep_out"), f"expected true or false, got {describe(kn)}"
                )
            keep_out = bool(ctx.constructor.construct_object(kn))
        if keep_out:
            if h.has("height_m"):
                raise ctx.error(
                    h.line_of("height_m"),
                    h.sub("height_m"),
                    "a keep-out zone has no height (it is avoided at any height); drop height_m",
                )
            height = 0.0
        else:
            if not h.has("height_m"):
                raise h.missing("height_m", "required for a barn; or set keep_out: true")
            height = h.number("height_m", unit="m", gt=0.0)
        out.append((Hole(xy, height, keep_out, name), node_line(item), path))
    return out


def read_obstacles(ctx: Ctx, top: StrictMap, geo: GeoInput) -> tuple[Obstacle, ...]:
    """`obstacles:`, each a checked counter-clockwise ring with its height (a file may give
    several, with their own heights)."""
    node = top.node("obstacles")
    if node is None:
        return ()
    if not isinstance(node, SequenceNode):
        raise ctx.error(
            node_line(node), "obstacles", f"expected a list of obstacles, got {describe(node)}"
        )
    out = []
    for i, item in enumerate(node.value):
        path = f"obstacles[{i}]"
        if is_null(item):
            raise ctx.error(node_line(item), path, "empty obstacle (needs polygon and height_m)")
        o = StrictMap(ctx, item, path, node_line(item), OBSTACLE_KEYS)
        name = o.string("name", path)
        src = _one_source(ctx, o, _SOURCES)
        pnode = o.node(src)
        if src == "file":
            polys = geo.polygons(ctx, o, "file")
            for k, gp in enumerate(polys):
                xy = _file_ring(ctx, geo, gp.exterior, node_line(pnode), f"{o.sub('file')}[{k}]")
                hv = gp.properties.get("height_m") if gp.properties else None
                if isinstance(hv, int | float) and not isinstance(hv, bool):
                    if not (math.isfinite(hv) and hv > 0):
                        raise ctx.error(
                            node_line(pnode),
                            o.sub("file"),
                            f"polygon {k}: height_m {hv!r} is not > 0",
                        )
                    height = float(hv)
                else:
                    height = o.number("height_m", unit="m", gt=0.0)
                out.append(Obstacle(xy, height, gp.name or f"{name}[{k}]"))
            continue
        pts, lines = _polygon_points(ctx, pnode, o.sub(src), geo if src != "polygon" else None)
        xy = _ring_checked(ctx, pts, lines, o.sub(src))
        height = o.number("height_m", unit="m", gt=0.0)
        out.append(Obstacle(polygon_xy=xy, height_m=height, name=name))
    return tuple(out)
