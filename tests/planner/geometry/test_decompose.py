"""Boustrophedon decomposition: exact cover, no overlap, monotone cells (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from planner.geometry.decompose import decompose, is_monotone, region_polygon


def _star(rng: np.random.Generator, n: int, cx: float, cy: float, r0: float, r1: float):
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    ang = ang[np.concatenate([[True], np.diff(ang) > 1e-3])]
    rad = rng.uniform(r0, r1, len(ang))
    return np.column_stack([cx + rad * np.cos(ang), cy + rad * np.sin(ang)])


def _random_region(seed: int, n_outer: int, n_holes: int):
    rng = np.random.default_rng(seed)
    outer = _star(rng, n_outer, 0.0, 0.0, 300.0, 1000.0)
    field = Polygon(outer)
    holes: list[Polygon] = []
    for _ in range(n_holes * 5):
        if len(holes) == n_holes:
            break
        c = rng.uniform(-600, 600, 2)
        ring = _star(rng, int(rng.integers(3, 8)), c[0], c[1], 20.0, 120.0)
        if len(ring) < 3:
            continue  # two of its angles fell within 1e-3 rad of each other
        h = Polygon(ring)
        if (
            h.is_valid
            and field.buffer(-1.0).contains(h)
            and all(h.distance(o) > 1.0 for o in holes)
        ):
            holes.append(h)
    return outer, [np.asarray(h.exterior.coords)[:-1] for h in holes]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    n_outer=st.integers(3, 14),
    n_holes=st.integers(0, 4),
    yaw=st.floats(0.0, math.pi, allow_nan=False),
)
# found by the random search: a triangle whose one cell came back from the rotation with its
# corners 1e-13 m off; GEOS then gave their symmetric difference twice the area (the cells now
# snap to the region's own vertices)
@example(seed=0, n_outer=3, n_holes=0, yaw=1.3780889214053778)
# found by the random search: nine correct cells whose cascaded union (shapely.union_all, GEOS
# 3.14) dropped one 109,334 m2 cell whole, while their pairwise union is the region; so the
# cover is checked without GEOS's union: inside the region, no overlaps, the region's area
@example(seed=562, n_outer=13, n_holes=2, yaw=2.375)
def test_cells_cover_the_region_exactly(seed, n_outer, n_holes, yaw):
    outer, holes = _random_region(seed, n_outer, n_holes)
    # the star generator can make a sliver or a ring through its own centre: the property is
    # about valid fields (an invalid one is refused with a ValueError, tested elsewhere)
    assume(Polygon(outer).is_valid and Polygon(outer).area > 1.0)
    region = region_polygon(outer, holes)
    cells = decompose(region, yaw)
    polys = [c.polygon for c in cells]
    assert all(p.is_valid and not p.interiors for p in polys)
    assert all(p.difference(region).area < 1e-6 for p in polys)  # inside the region
    overlap = sum(
        polys[i].intersection(polys[j]).area
        for i in range(len(polys))
        for j in range(i + 1, len(polys))
    )
    assert overlap < 1e-6
    # inside, disjoint and as large as the region: together they are the region
    assert abs(sum(p.area for p in polys) - region.area) < 1e-6
    for c in cells:
        assert is_monotone(c.polygon_xy, yaw), c.polygon_xy
        # every line along yaw meets the cell in one interval
        nrm = np.array([-math.sin(yaw), math.cos(yaw)])
        t = np.array([math.cos(yaw), math.sin(yaw)])
        v = np.asarray(c.polygon_xy) @ nrm
        for o in np.linspace(v.min(), v.max(), 9)[1:-1]:
            line = shapely.LineString([o * nrm - 1e5 * t, o * nrm + 1e5 * t])
            inter = c.polygon.intersection(line)
            assert inter.geom_type in ("LineString", "Point"), inter.geom_type


def test_square_with_square_hole_gives_four_cells():
    region = region_polygon(
        [[0, 0], [500, 0], [500, 500], [0, 500]], [[[200, 200], [300, 200], [300, 300], [200, 300]]]
    )
    cells = decompose(region, 0.0)
    assert sorted(round(c.area_m2) for c in cells) == [20000, 20000, 100000, 100000]
    # the two side cells meet the cells above and below the hole
    big = [c for c in cells if round(c.area_m2) == 100000]
    assert all(len(c.neighbours) == 2 for c in big)


def test_l_shape_is_one_cell_along_its_arms_and_two_across():
    outer = [[0, 0], [400, 0], [400, 150], [150, 150], [150, 400], [0, 400]]
    region = region_polygon(outer)
    assert len(decompose(region, 0.0)) == 1  # every horizontal line meets the L once
    # a U shape is not monotone across its opening
    u = region_polygon(
        [[0, 0], [300, 0], [300, 300], [200, 300], [200, 100], [100, 100], [100, 300], [0, 300]]
    )
    cells = decompose(u, 0.0)
    assert len(cells) == 3
    assert abs(sum(c.area_m2 for c in cells) - u.area) < 1e-6


def test_is_monotone():
    u = [[0, 0], [300, 0], [300, 300], [200, 300], [200, 100], [100, 100], [100, 300], [0, 300]]
    assert not is_monotone(u, 0.0)
    assert is_monotone(u, math.pi / 2)


def test_bad_region():
    with pytest.raises(ValueError, match="outer ring"):
        region_polygon([[0, 0], [1, 1], [0, 1], [1, 0]])
    with pytest.raises(ValueError, match="nothing is left"):
        region_polygon([[0, 0], [1, 0], [1, 1]], [[[-1, -1], [3, -1], [3, 3], [-1, 3]]])
