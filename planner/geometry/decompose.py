"""Boustrophedon cellular decomposition of a field with holes (Choset 2000; Xu et al. 2014).

Choset, "Coverage of known spaces: the boustrophedon cellular decomposition", Autonomous Robots
9 (2000): a slice (a line in the sweep direction) is swept across the region; the cells are the
maximal pieces in which the slice's intersection with the region stays one interval, and their
boundaries are the slices through the critical points, where that connectivity changes (IN: an
interval splits or appears; OUT: two merge or one vanishes). Xu, Viriyasuthee and Rekleitis,
"Efficient complete coverage of a known arbitrary environment with applications to aerial
operations", Autonomous Robots 36 (2014), sec. 3: the same decomposition for polygonal
environments, computed from the trapezoidal decomposition by merging.

Construction here (exact for polygons). With the slices parallel to `yaw_rad` (the direction
the covering segments will fly), rotate the region so that they are horizontal (y = c). The
distinct vertex ordinates cut the plane into strips; each strip meets the region in convex
pieces (trapezoids; no vertex lies strictly inside a strip). Two pieces of neighbouring strips
are merged when they touch along a segment of positive length and each is the other's only
neighbour across that strip boundary: then the slice meets the union in one interval at every
ordinate (both pieces do inside their strips, and on the shared line the two intervals
overlap). A piece with two neighbours above or below marks a critical point and starts new
cells. The cells are therefore *monotone* in the slice direction: every line parallel to
`yaw_rad` meets a cell in one interval (or not at all), so parallel covering segments
(`planner.geometry.segments.make_segments_monotone`) cover each cell. Their union is the region and
they do not overlap (the strips partition the plane), up to rounding.

Ordinates closer than `_SNAP_M` are cut once (the thin strip between them would only hold
slivers); the cut stays exact since the strips still partition the plane.

Units: metres, radians, ENU; yaw counter-clockwise from +x, taken modulo pi.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import MultiPolygon, Polygon, box

_SNAP_M = 1e-6
_TOUCH_M = 1e-9

__all__ = ["Cell", "decompose", "is_monotone", "region_polygon"]


@dataclass(frozen=True)
class Cell:
    """A boustrophedon cell: a polygon (no holes) monotone in the slice direction `yaw_rad`.

    `polygon_xy`: its vertices, counter-clockwise, first not repeated (ENU metres). `index`:
    its position in the sweep (cells are numbered by their lowest ordinate across the sweep,
    then along it). `neighbours`: indices of the cells it shares a slice boundary with.
    """

    index: int
    yaw_rad: float
    polygon_xy: tuple[tuple[float, float], ...]
    neighbours: tuple[int, ...]

    @property
    def polygon(self) -> Polygon:
        return Polygon(self.polygon_xy)

    @property
    def area_m2(self) -> float:
        return float(self.polygon.area)


def region_polygon(
    outer_xy: object, holes_xy: tuple[object, ...] | list[object] = ()
) -> Polygon | MultiPolygon:
    """The field minus its holes as a valid shapely geometry; ValueError if it is not usable."""
    outer = Polygon(np.asarray(outer_xy, dtype=float))
    if not outer.is_valid or outer.area <= 0:
        raise ValueError("field: the outer ring is not a valid simple polygon with area")
    region: Polygon | MultiPolygon = outer
    for i, h in enumerate(holes_xy):
        hp = Polygon(np.asarray(h, dtype=float))
        if not hp.is_valid or hp.area <= 0:
            raise ValueError(f"hole {i}: not a valid simple polygon with area")
        region = region.difference(hp)
    if region.is_empty or region.area <= 0:
        raise ValueError("field: nothing is left once the holes are taken out")
    return region


def _pieces(geom: shapely.Geometry) -> list[Polygon]:
    if geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom] if geom.area > 0 else []
    out: list[Polygon] = []
    for g in getattr(geom, "geoms", []):
        out.extend(_pieces(g))
    return out


def _interval_at(piece: Polygon, y: float, tol: float) -> tuple[float, float] | None:
    """The piece's x-extent on the line y (its bottom or top edge); None if it is a point."""
    xy = np.asarray(piece.exterior.coords, dtype=float)
    on = np.abs(xy[:, 1] - y) <= tol
    if np.count_nonzero(on) < 2:
        return None
    lo, hi = float(xy[on, 0].min()), float(xy[on, 0].max())
    return (lo, hi) if hi - lo > _TOUCH_M else None


def _ordinates(region: Polygon | MultiPolygon) -> np.ndarray:
    ys: list[np.ndarray] = []
    for p in _pieces(region):
        ys.append(np.asarray(p.exterior.coords)[:, 1])
        ys.extend(np.asarray(r.coords)[:, 1] for r in p.interiors)
    y = np.unique(np.concatenate(ys))
    keep = [0]
    for i in range(1, len(y)):
        if y[i] - y[keep[-1]] > _SNAP_M:
            keep.append(i)
    out = y[keep]
    out[-1] = y[-1]
    return out


def decompose(region: Polygon | MultiPolygon, yaw_rad: float) -> tuple[Cell, ...]:
    """Boustrophedon cells of `region` (a polygon with holes, or several) for slices along yaw.

    Returns the cells, each a polygon without holes whose intersection with every line in the
    direction `yaw_rad` is one interval; their union is the region and they do not overlap.
    """
    if not isinstance(region, Polygon | MultiPolygon) or region.is_empty:
        raise ValueError("region must be a non-empty shapely Polygon or MultiPolygon")
    if not region.is_valid:
        raise ValueError(f"region is not valid: {shapely.is_valid_reason(region)}")
    if not math.isfinite(yaw_rad):
        raise ValueError(f"yaw_rad must be finite, got {yaw_rad!r}")
    yaw = float(np.mod(yaw_rad, math.pi))
    rot = affinity.rotate(region, -yaw, origin=(0.0, 0.0), use_radians=True)
    ys = _ordinates(rot)
    x0, _, x1, _ = rot.bounds
    pad = 1.0 + (x1 - x0)
    prepared = rot
    shapely.prepare(prepared)
    strips: list[list[Polygon]] = []
    for a, b in itertools.pairwise(ys):
        strip = box(x0 - pad, a, x1 + pad, b)
        strips.append(_pieces(prepared.intersection(strip)))
    # cells as chains of pieces: union-find over (strip, piece) with one-to-one adjacencies
    ids: dict[tuple[int, int], int] = {}
    for k, ps in enumerate(strips):
        for j in range(len(ps)):
            ids[(k, j)] = len(ids)
    parent = list(range(len(ids)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    touches: list[tuple[int, int]] = []
    for k in range(len(strips) - 1):
        yb = float(ys[k + 1])
        tol = max(_SNAP_M, 1e-12 * max(1.0, abs(yb)))
        tops = [_interval_at(p, yb, tol) for p in strips[k]]
        bots = [_interval_at(p, yb, tol) for p in strips[k + 1]]
        pairs = []
        for i, t in enumerate(tops):
            if t is None:
                continue
            for j, u in enumerate(bots):
                if u is not None and min(t[1], u[1]) - max(t[0], u[0]) > _TOUCH_M:
                    pairs.append((i, j))
        up = np.bincount([i for i, _ in pairs], minlength=len(tops))
        down = np.bincount([j for _, j in pairs], minlength=len(bots))
        for i, j in pairs:
            a, b = ids[(k, i)], ids[(k + 1, j)]
            touches.append((a, b))
            if up[i] == 1 and down[j] == 1:
                parent[find(a)] = find(b)
    groups: dict[int, list[Polygon]] = {}
    for (k, j), i in ids.items():
        groups.setdefault(find(i), []).append(strips[k][j])
    raw = []
    verts = _vertices(region)
    for root, ps in groups.items():
        cell = shapely.union_all(ps)
        if not isinstance(cell, Polygon):
            cell = max(_pieces(cell), key=lambda p: p.area)  # rounding slivers only
        cell = affinity.rotate(cell, yaw, origin=(0.0, 0.0), use_radians=True)
        raw.append((root, shapely.simplify(_snap_to_vertices(cell, verts), 0.0)))
    # number the cells by their place in the sweep
    order = sorted(
        range(len(raw)),
        key=lambda i: (
            round(float(np.min(_normal_coords(raw[i][1], yaw))), 6),
            round(float(np.min(_along_coords(raw[i][1], yaw))), 6),
        ),
    )
    index_of_root = {raw[i][0]: n for n, i in enumerate(order)}
    nbrs: dict[int, set[int]] = {n: set() for n in range(len(raw))}
    for a, b in touches:
        ca, cb = index_of_root[find(a)], index_of_root[find(b)]
        if ca != cb:
            nbrs[ca].add(cb)
            nbrs[cb].add(ca)
    cells = []
    for n, i in enumerate(order):
        poly = shapely.orient_polygons(raw[i][1]) if hasattr(shapely, "orient_polygons") else None
        poly = poly if poly is not None else shapely.geometry.polygon.orient(raw[i][1], 1.0)
        xy = np.asarray(poly.exterior.coords, dtype=float)[:-1]
        cells.append(
            Cell(
                index=n,
                yaw_rad=yaw,
                polygon_xy=tuple((float(x), float(y)) for x, y in xy),
                neighbours=tuple(sorted(nbrs[n])),
            )
        )
    return tuple(cells)


def _vertices(region: Polygon | MultiPolygon) -> np.ndarray:
    """Every vertex of every ring of the region, (N, 2)."""
    rings = []
    for poly in _pieces(region) if isinstance(region, MultiPolygon) else [region]:
        rings.append(np.asarray(poly.exterior.coords, dtype=float))
        rings.extend(np.asarray(r.coords, dtype=float) for r in poly.interiors)
    return np.concatenate(rings)


def _snap_to_vertices(cell: Polygon, verts: np.ndarray) -> Polygon:
    """The cell with every vertex that the rotation there and back moved by rounding (within
    1e-9 relative of the region's size) put back exactly on the region's own vertex. Cells
    whose corners differ from the field's by 1e-13 m make GEOS's overlay fail on coincident
    edges (a symmetric difference of two such triangles came out twice their area)."""
    xy = np.asarray(cell.exterior.coords, dtype=float)
    tol = 1e-9 * max(1.0, float(np.max(np.abs(verts))))
    grid: dict[tuple[int, int], int] = {}
    for i, (gx, gy) in enumerate(np.floor(verts / tol).astype(np.int64).tolist()):
        grid.setdefault((gx, gy), i)
    moved = False
    for k, (gx, gy) in enumerate(np.floor(xy / tol).astype(np.int64).tolist()):
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                i = grid.get((gx + dx, gy + dy))
                if i is not None and np.hypot(*(xy[k] - verts[i])) <= tol:
                    moved = moved or bool(np.any(xy[k] != verts[i]))
                    xy[k] = verts[i]
    if not moved:
        return cell
    out = Polygon(xy)
    return out if out.is_valid and out.area > 0.0 else cell


def _normal_coords(poly: Polygon, yaw: float) -> np.ndarray:
    xy = np.asarray(poly.exterior.coords, dtype=float)
    return xy @ np.array([-math.sin(yaw), math.cos(yaw)])


def _along_coords(poly: Polygon, yaw: float) -> np.ndarray:
    xy = np.asarray(poly.exterior.coords, dtype=float)
    return xy @ np.array([math.cos(yaw), math.sin(yaw)])


def is_monotone(polygon_xy: object, yaw_rad: float, tol_m: float = 1e-7) -> bool:
    """True when every line in direction yaw meets the polygon (no holes) in at most one interval.

    Equivalently (for a simple polygon): walking the ring, the coordinate across the direction
    has exactly one local minimum and one local maximum chain (Preparata and Supowit 1981).
    """
    xy = np.asarray(polygon_xy, dtype=float)
    yaw = float(yaw_rad)
    v = xy @ np.array([-math.sin(yaw), math.cos(yaw)])
    d = np.roll(v, -1) - v
    s = np.sign(np.where(np.abs(d) <= tol_m, 0.0, d))
    s = s[s != 0]
    if s.size == 0:
        return True
    changes = int(np.count_nonzero(s != np.roll(s, 1)))
    return changes <= 2
