"""Tests for planner.geometry.obstacles: clearance queries (thesis 4.3) and obstacle validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from planner.geometry.obstacles import ObstacleField, coverable_region, validate_obstacles
from planner.mission import Obstacle

SQUARE = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
# An L-shaped (concave) footprint.
ELL = ((30.0, 0.0), (50.0, 0.0), (50.0, 8.0), (38.0, 8.0), (38.0, 25.0), (30.0, 25.0))
TRI = ((0.0, 30.0), (12.0, 32.0), (4.0, 45.0))


def _field(*obs: Obstacle, ch: float = 5.0, cv: float = 5.0) -> ObstacleField:
    return ObstacleField(tuple(obs), ch, cv)


def _reference(obs: list[Obstacle], ch: float, cv: float, p: np.ndarray):
    """Brute-force shapely reference: required altitude and signed prism distance."""
    pts = shapely.points(p[:, :2])
    req = np.zeros(len(p))
    best = np.full(len(p), np.inf)
    for o in obs:
        poly = Polygon(o.polygon_xy)
        near = shapely.dwithin(poly, pts, ch)
        req[near] = np.maximum(req[near], o.height_m + cv)
        dh = shapely.distance(poly, pts)
        db = shapely.distance(poly.exterior, pts)
        ins = shapely.contains(poly, pts)
        dz = p[:, 2] - o.height_m
        c = np.where(dz >= 0, np.hypot(dh, np.maximum(dz, 0)), dh)
        c = np.where(ins & (dz < 0), -np.minimum(db, -dz), c)
        best = np.minimum(best, c)
    return req, best


def test_required_alt_square_numbers() -> None:
    f = _field(Obstacle(SQUARE, 20.0, "box"))
    x = np.array([5.0, 12.0, 14.999, 15.001, 13.0, 14.0, -4.0, 5.0])
    y = np.array([5.0, 5.0, 5.0, 5.0, 13.0, 14.0, -3.0, 16.0])
    # (13, 13) is 4.24 m from the corner: inside the rounded clearance; (14, 14) is 5.66 m away.
    # (-4, -3) is exactly 5 m from the corner (inclusive).
    expected = [25.0, 25.0, 25.0, 0.0, 25.0, 0.0, 25.0, 0.0]
    np.testing.assert_array_equal(f.required_alt_m(x, y), expected)


def test_required_alt_takes_max_over_overlapping_clearances() -> None:
    lo = Obstacle(SQUARE, 20.0, "lo")
    hi = Obstacle(((16.0, 0.0), (20.0, 0.0), (20.0, 10.0), (16.0, 10.0)), 40.0, "hi")
    f = _field(lo, hi, ch=5.0, cv=3.0)
    # x = 13 is 3 m from lo and 3 m from hi; x = 8 is over lo and 8 m from hi.
    np.testing.assert_array_equal(
        f.required_alt_m([13.0, 8.0, 23.0], [5.0, 5.0, 5.0]), [43, 23, 43]
    )


def test_required_alt_broadcasts_and_keeps_shape() -> None:
    f = _field(Obstacle(SQUARE, 20.0))
    out = f.required_alt_m(np.array([[5.0, 100.0], [12.0, 40.0]]), 5.0)
    assert out.shape == (2, 2)
    np.testing.assert_array_equal(out, [[25.0, 0.0], [25.0, 0.0]])


def test_no_obstacles() -> None:
    f = _field()
    p = np.array([[0.0, 0.0, 1.0], [5.0, 5.0, 0.0]])
    np.testing.assert_array_equal(f.required_alt_m(p[:, 0], p[:, 1]), [0.0, 0.0])
    assert not f.clearance_violations(p).any()
    assert np.all(np.isinf(f.min_clearance_m(p)))


def test_matches_shapely_reference_on_random_points() -> None:
    rng = np.random.default_rng(7)
    obs = [Obstacle(SQUARE, 20.0), Obstacle(ELL, 35.0), Obstacle(TRI, 12.0)]
    ch, cv = 4.0, 6.0
    f = ObstacleField(tuple(obs), ch, cv)
    p = np.column_stack(
        [rng.uniform(-15, 65, 20000), rng.uniform(-15, 60, 20000), rng.uniform(0, 50, 20000)]
    )
    req, dist = _reference(obs, ch, cv, p)
    assert (req > 0).sum() > 3000  # the sample does exercise the obstacles
    np.testing.assert_array_equal(f.required_alt_m(p[:, 0], p[:, 1]), req)
    np.testing.assert_array_equal(f.clearance_violations(p), p[:, 2] < req - 1e-9)
    np.testing.assert_allclose(f.min_clearance_m(p), dist, atol=1e-9, rtol=0)
    assert (dist < 0).sum() > 100  # and points inside prisms


def test_clearance_violations_boundaries() -> None:
    f = _field(Obstacle(SQUARE, 20.0))
    p = np.array(
        [
            [12.0, 5.0, 24.9],  # beside, under top + c_v
            [12.0, 5.0, 25.0],  # exactly at top + c_v: safe
            [5.0, 5.0, 100.0],  # high above
            [16.0, 5.0, 1.0],  # 6 m away, low
            [5.0, 5.0, 10.0],  # inside the prism
        ]
    )
    np.testing.assert_array_equal(f.clearance_violations(p), [True, False, False, False, True])


def test_min_clearance_numbers() -> None:
    f = _field(Obstacle(SQUARE, 20.0))
    p = np.array(
        [
            [15.0, 5.0, 10.0],  # beside, below top: horizontal 5
            [5.0, 5.0, 30.0],  # over the top: vertical 10
            [15.0, 5.0, 30.0],  # above and beside: hypot(5, 10)
            [5.0, 5.0, 10.0],  # inside: -min(5 to edge, 10 to top)
            [1.0, 5.0, 19.0],  # inside: -min(1, 1)
            [5.0, 2.0, 19.5],  # inside: -min(2, 0.5)
        ]
    )
    expected = [5.0, 10.0, math.hypot(5.0, 10.0), -5.0, -1.0, -0.5]
    np.testing.assert_allclose(f.min_clearance_m(p), expected, atol=1e-12)


def test_min_clearance_overlapping_prisms_takes_deepest() -> None:
    a = Obstacle(SQUARE, 20.0)
    b = Obstacle(((2.0, 2.0), (8.0, 2.0), (8.0, 8.0), (2.0, 8.0)), 30.0)
    for f in (_field(a, b), _field(b, a)):
        # (5, 5, 10): 5 from a's edges, 3 from b's edges, 10 / 20 below the tops.
        np.testing.assert_allclose(f.min_clearance_m(np.array([[5.0, 5.0, 10.0]])), [-5.0])


def test_query_input_shape_error() -> None:
    f = _field(Obstacle(SQUARE, 20.0))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        f.clearance_violations(np.zeros((4, 2)))


@pytest.mark.parametrize(
    ("obstacle", "match"),
    [
        (Obstacle(SQUARE, 0.0, "flat"), "'flat'.*height_m"),
        (Obstacle(SQUARE, -3.0), "index 0.*height_m"),
        (Obstacle(SQUARE, math.nan), "height_m"),
        (Obstacle(SQUARE, math.inf), "height_m"),
        (Obstacle(((0, 0), (10, 10), (10, 0), (0, 10)), 5.0, "bowtie"), "'bowtie'.*invalid"),
        (Obstacle(((0, 0), (10, 0)), 5.0), "at least 3"),
        (Obstacle(((0, 0), (5, 0), (10, 0)), 5.0), "zero area|invalid"),
        (Obstacle(((0, 0), (5, math.nan), (10, 0)), 5.0), "non-finite"),
    ],
)
def test_bad_obstacle_rejected(obstacle: Obstacle, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        ObstacleField((obstacle,), 5.0, 5.0)
    field = ((100.0, 100.0), (200.0, 100.0), (200.0, 200.0), (100.0, 200.0))
    with pytest.raises(ValueError, match=match):
        validate_obstacles(field, (obstacle,), 5.0, 5.0)


def test_closed_ring_accepted() -> None:
    f = _field(Obstacle((*SQUARE, SQUARE[0]), 20.0))
    assert f.required_alt_m(5.0, 5.0) == 25.0


FIELD = ((0.0, 0.0), (100.0, 0.0), (100.0, 60.0), (0.0, 60.0))


def test_validate_overlap_and_touching() -> None:
    inside = Obstacle(((90.0, 50.0), (110.0, 50.0), (110.0, 70.0), (90.0, 70.0)), 10.0, "silo")
    with pytest.raises(ValueError, match="'silo' \\(index 1\\) overlaps the field interior"):
        validate_obstacles(FIELD, (Obstacle(((0, 70), (12, 72), (4, 85)), 5.0), inside), 5.0, 5.0)
    sharing_edge = Obstacle(((100.0, 10.0), (120.0, 10.0), (120.0, 30.0), (100.0, 30.0)), 10.0)
    touching_corner = Obstacle(((100.0, 60.0), (110.0, 60.0), (110.0, 70.0)), 10.0)
    validate_obstacles(FIELD, (sharing_edge, touching_corner), 5.0, 5.0)  # no error


def test_validate_clearances() -> None:
    with pytest.raises(ValueError, match="clearance_h_m"):
        validate_obstacles(FIELD, (), -1.0, 5.0)
    with pytest.raises(ValueError, match="clearance_v_m"):
        validate_obstacles(FIELD, (), 5.0, math.nan)
    with pytest.raises(ValueError, match="clearance_v_m"):
        ObstacleField((), 5.0, -0.1)


def test_validate_impossible_when_clearance_covers_field() -> None:
    small = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
    beside = Obstacle(((10.0, 0.0), (14.0, 0.0), (14.0, 10.0), (10.0, 10.0)), 30.0, "wall")
    # Within 12 m of the wall means the whole 10 m wide field (corners are 10 m away).
    with pytest.raises(ValueError, match="nothing of the field coverable"):
        validate_obstacles(small, (beside,), 12.0, 5.0)
    # 8 m leaves a 2 m strip: partial loss is not an error.
    validate_obstacles(small, (beside,), 8.0, 5.0)
    assert coverable_region(small, (beside,), 8.0, 5.0).area == pytest.approx(20.0, rel=1e-6)
    # A wall whose clearance volume stays below the coverage altitude blocks nothing.
    validate_obstacles(small, (beside,), 12.0, 5.0, coverage_alt_m=40.0)
    with pytest.raises(ValueError, match="nothing of the field coverable"):
        validate_obstacles(small, (beside,), 12.0, 5.0, coverage_alt_m=34.0)


def test_validate_bad_field() -> None:
    with pytest.raises(ValueError, match="field: invalid polygon"):
        validate_obstacles(((0, 0), (10, 10), (10, 0), (0, 10)), (), 5.0, 5.0)
    with pytest.raises(ValueError, match="coverage_alt_m"):
        validate_obstacles(FIELD, (), 5.0, 5.0, coverage_alt_m=-1.0)
