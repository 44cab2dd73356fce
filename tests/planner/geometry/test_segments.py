"""Covering segments and the dominant direction (thesis 3.2, 4.1)."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.geometry.segments import (
    dominant_directions_rad,
    edge_directions_rad,
    make_segments,
    segment_count,
    width_m,
)

SQUARE = np.array([[0.0, 0.0], [500.0, 0.0], [500.0, 500.0], [0.0, 500.0]])


def test_square_500_at_30m_gives_17_segments_edge_to_edge():
    seg = make_segments(SQUARE, 0.0, 30.0)
    assert seg.n == 17
    # first and last w/2 inside the field's edges, spacing (500 - 30) / 16
    assert seg.offset_m[0] == pytest.approx(15.0)
    assert seg.offset_m[-1] == pytest.approx(485.0)
    assert seg.spacing_m == pytest.approx(470.0 / 16)
    assert np.allclose(seg.lengths_m, 500.0)
    assert np.allclose(seg.p1_xy[:, 0], 0.0) and np.allclose(seg.p2_xy[:, 0], 500.0)


def test_edge_directions_of_a_rectangle_are_two():
    d = edge_directions_rad(SQUARE)
    assert sorted(np.round(d, 9)) == [0.0, round(math.pi / 2, 9)]


def test_dominant_direction_is_along_the_long_side():
    rect = np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 200.0], [0.0, 200.0]])
    assert dominant_directions_rad(rect, 30.0) == [0.0]
    assert segment_count(rect, 0.0, 30.0) == 7
    assert segment_count(rect, math.pi / 2, 30.0) == 34


def convex_polygons():
    pts = st.lists(
        st.tuples(st.floats(0, 400), st.floats(0, 400)), min_size=3, max_size=12, unique=True
    )

    def hull(p):
        h = shapely.MultiPoint(p).convex_hull
        return h

    return pts.map(hull).filter(lambda h: h.geom_type == "Polygon" and h.area > 500)


@settings(max_examples=60, deadline=None)
@given(poly=convex_polygons(), yaw=st.floats(0, math.pi), w=st.floats(5, 80))
def test_swaths_cover_the_field(poly, yaw, w):
    xy = np.asarray(poly.exterior.coords)[:-1]
    seg = make_segments(xy, yaw, w)
    assert seg.n == segment_count(xy, yaw, w)
    assert seg.spacing_m <= w + 1e-9
    # every segment lies on the field boundary at both ends and inside it
    lines = shapely.linestrings(np.stack([seg.p1_xy, seg.p2_xy], axis=1))
    assert np.all(shapely.distance(lines, poly) < 1e-6)
    # the union of the swaths (each segment buffered by w/2 across, infinitely along) covers
    # the field: every point of the field is within w/2 of some segment's line
    rng = np.random.default_rng(0)
    pts = shapely.points(rng.uniform(*poly.bounds[::2], 300), rng.uniform(*poly.bounds[1::2], 300))
    inside = shapely.contains(poly, pts)
    nrm = np.array([-math.sin(seg.yaw_rad), math.cos(seg.yaw_rad)])
    off = shapely.get_coordinates(pts[inside]) @ nrm
    gap = np.min(np.abs(off[:, None] - seg.offset_m[None, :]), axis=1)
    assert np.all(gap <= w / 2 + 1e-6)
    assert width_m(xy, yaw) <= seg.n * w + 1e-6


def test_steps_split_the_pass_pattern_of_a_monotone_polygon():
    """Issue 21: the L (500 m square less a quadrant) is monotone both ways; its step along the
    passes is a split, so the last pass below it lies w/2 inside it, and without steps the
    placement is make_segments's."""
    from planner.geometry.segments import make_segments_monotone, pass_offsets_m, step_offsets_m

    ell = np.array([(0, 0), (500, 0), (500, 250), (250, 250), (250, 500), (0, 500)], dtype=float)
    assert step_offsets_m(ell, 0.0, 30.0).tolist() == [250.0]
    assert step_offsets_m(ell, math.pi / 2, 30.0).tolist() == pytest.approx([-250.0])
    seg = make_segments_monotone(ell, 0.0, 30.0)
    assert 235.0 in seg.offset_m.tolist() and 265.0 in seg.offset_m.tolist()
    assert seg.spacing_m <= 30.0
    square = np.array([(0, 0), (500, 0), (500, 500), (0, 500)], dtype=float)
    assert step_offsets_m(square, 0.0, 30.0).size == 0
    ref = make_segments(square, 0.0, 30.0)
    offs, spacing = pass_offsets_m(0.0, 500.0, 30.0)
    assert offs.tolist() == ref.offset_m.tolist() and spacing == ref.spacing_m
