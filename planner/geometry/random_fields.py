"""Seeded random fields for property tests and benchmarks: star-shaped, generally non-convex
polygons with barns inside them (the cells' edge-to-edge coverage, issue 21).

Not a method of the thesis; a generator of inputs. The same seed gives the same field.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.mission import Hole

BARN_HEIGHT_M = 30.0


def random_field(
    seed: int, swath_m: float = 30.0
) -> tuple[tuple[tuple[float, float], ...], tuple[Hole, ...]]:
    """A star-shaped, generally non-convex field of 5 to 11 vertices and 160 to 420 m across
    (counter-clockwise), with zero to two barns (triangles or quadrilaterals, `BARN_HEIGHT_M`
    tall, enough to block) inside it, at least 1.5 swaths from its edge and a swath apart."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(5, 12))
    r_m = float(rng.uniform(80.0, 210.0))
    ang = np.sort(rng.uniform(0.0, 2 * math.pi, k))
    rad = r_m * rng.uniform(0.4, 1.0, k)
    field = Polygon(np.column_stack([rad * np.cos(ang), rad * np.sin(ang)]))
    if not field.is_valid:
        field = field.convex_hull
    holes: list[Hole] = []
    inner = field.buffer(-1.5 * swath_m)
    for _ in range(int(rng.integers(0, 3))):
        if inner.is_empty:
            break
        x0, y0, x1, y1 = inner.bounds
        c = rng.uniform((x0, y0), (x1, y1))
        n = int(rng.integers(3, 5))
        a = np.sort(rng.uniform(0.0, 2 * math.pi, n))
        h = Polygon(c + np.column_stack([np.cos(a), np.sin(a)]) * rng.uniform(15.0, 45.0, (n, 1)))
        apart = all(h.distance(Polygon(o.polygon_xy)) > swath_m for o in holes)
        if h.is_valid and inner.contains(h) and apart:
            coords = tuple(map(tuple, np.asarray(h.exterior.coords)[:-1]))
            holes.append(Hole(coords, BARN_HEIGHT_M))
    ext = np.asarray(shapely.geometry.polygon.orient(field, 1.0).exterior.coords)[:-1]
    return tuple(map(tuple, ext)), tuple(holes)
