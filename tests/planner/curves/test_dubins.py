"""Planar Dubins paths (planner.curves.dubins): exact end poses, bounds, degenerate cases, OMPL
oracle.

OMPL's `ompl.base.DubinsStateSpace(rho).distance(a, b)` is the path length in metres (it scales
the normalised Shkel-Lumelsky length by rho; checked below with two radii).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.curves import dubins
from planner.curves.trajectory import Trajectory

coord = st.floats(-500.0, 500.0, allow_nan=False)
yaw = st.floats(-10.0, 10.0, allow_nan=False)
radius = st.floats(5.0, 200.0, allow_nan=False)


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def assert_reaches(path: dubins.DubinsPath, x1: float, y1: float, yaw1: float) -> None:
    prims = path.primitives("maneuver", 3)
    x, y, h = (path.x0_m, path.y0_m, path.yaw0_rad)
    for p in prims:
        # each piece starts where the previous ended
        assert math.hypot(p.x0_m - x, p.y0_m - y) < 1e-9 and abs(p.yaw0_rad - h) < 1e-12
        x, y, h = p.end_pose()
        assert p.kind == "maneuver" and p.index == 3 and p.length_m > 0.0
        assert abs(p.curvature_1pm) <= 1.0 / path.radius_m * (1.0 + 1e-12)
    assert math.hypot(x - x1, y - y1) < 1e-6
    assert abs(wrap(h - yaw1)) < 1e-9
    assert math.isclose(sum(p.length_m for p in prims), path.length_m, abs_tol=1e-9)


@settings(max_examples=300, deadline=None)
@given(coord, coord, yaw, coord, coord, yaw, radius)
def test_shortest_path_reaches_goal_within_bounds(x0, y0, h0, x1, y1, h1, r):
    path = dubins.shortest_path(x0, y0, h0, x1, y1, h1, r)
    assert path.word in dubins.WORDS
    assert all(s >= 0.0 for s in path.segment_lengths_m)
    assert path.length_m >= math.hypot(x1 - x0, y1 - y0) - 1e-9
    assert_reaches(path, x1, y1, h1)
    # the shortest is the minimum over all feasible words, and every feasible word reaches too
    best = math.inf
    for word in dubins.WORDS:
        pw = dubins.path_of_word(x0, y0, h0, x1, y1, h1, r, word)
        if pw is not None:
            assert pw.word == word
            assert_reaches(pw, x1, y1, h1)
            best = min(best, pw.length_m)
    assert math.isclose(path.length_m, best, rel_tol=0, abs_tol=1e-9)


@settings(max_examples=60, deadline=None)
@given(coord, coord, yaw, coord, coord, yaw, radius)
def test_sampled_polyline_length_matches_analytic(x0, y0, h0, x1, y1, h1, r):
    path = dubins.shortest_path(x0, y0, h0, x1, y1, h1, r)
    step = 0.05 * r
    smp = path.sample(step)
    seg = np.hypot(np.diff(smp.x_m), np.diff(smp.y_m))
    assert np.all(np.diff(smp.s_m) <= step + 1e-9)
    # a chord of an arc of length l is l (1 - l^2 / (24 r^2) + ...): the polyline is that close
    poly = float(seg.sum())
    assert poly <= path.length_m + 1e-9
    assert poly >= path.length_m * (1.0 - step**2 / (24.0 * r**2)) - 1e-9
    assert np.all(np.abs(smp.curvature_1pm) <= 1.0 / r * (1.0 + 1e-12))
    assert math.hypot(smp.x_m[-1] - x1, smp.y_m[-1] - y1) < 1e-6
    assert abs(wrap(smp.yaw_rad[-1] - h1)) < 1e-9


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(coord, coord, yaw), min_size=1, max_size=12),
    st.lists(st.tuples(coord, coord, yaw), min_size=1, max_size=12),
    radius,
)
def test_lengths_matrix_equals_scalar(starts, ends, r):
    s = np.array(starts)
    e = np.array(ends + starts[:1])  # include the same pose as the first start: length 0
    lengths, words = dubins.lengths_matrix(s[:, :2], s[:, 2], e[:, :2], e[:, 2], r)
    assert lengths.shape == (len(s), len(e)) and words.dtype == np.int8
    assert lengths[0, -1] == 0.0
    for i in range(len(s)):
        for j in range(len(e)):
            p = dubins.shortest_path(*s[i], *e[j], r)
            assert math.isclose(lengths[i, j], p.length_m, rel_tol=1e-12, abs_tol=1e-9)
            assert dubins.WORDS[words[i, j]] == p.word


def test_lengths_matrix_matches_ompl_on_random_pairs():
    ob = pytest.importorskip("ompl.base")
    rng = np.random.default_rng(7)
    for r in (40.0, 7.5):
        space = ob.DubinsStateSpace(r)
        a, b = space.allocState(), space.allocState()
        n = 1500
        sxy = rng.uniform(-8 * r, 8 * r, (n, 2))
        exy = rng.uniform(-8 * r, 8 * r, (n, 2))
        syaw = rng.uniform(-4.0, 4.0, n)
        eyaw = rng.uniform(-4.0, 4.0, n)
        ompl_len = np.empty(n)
        for k in range(n):
            a.setXY(*sxy[k])
            a.setYaw(syaw[k])
            b.setXY(*exy[k])
            b.setYaw(eyaw[k])
            ompl_len[k] = space.distance(a, b)
        # diagonal of the matrix = the pairs (k, k)
        lengths, _ = dubins.lengths_matrix(sxy, syaw, exy, eyaw, r)
        np.testing.assert_allclose(np.diag(lengths), ompl_len, rtol=0, atol=1e-6)
        # OMPL returns metres, not lengths normalised by rho
        assert ompl_len.mean() > 4.0 * r


def test_degenerate_cases():
    r = 40.0
    same = dubins.shortest_path(10.0, -5.0, 1.0, 10.0, -5.0, 1.0 + 2.0 * math.pi, r)
    assert same.length_m == 0.0 and same.primitives() == ()
    smp = same.sample(1.0)
    assert smp.x_m.tolist() == [10.0] and smp.y_m.tolist() == [-5.0]
    # straight ahead: one line, no arcs that wrap to 2 pi
    ahead = dubins.shortest_path(0.0, 0.0, 0.3, 100 * math.cos(0.3), 100 * math.sin(0.3), 0.3, r)
    assert math.isclose(ahead.length_m, 100.0, abs_tol=1e-9)
    assert [p.curvature_1pm for p in ahead.primitives()] == [0.0]
    # goal on the start's left circle, a quarter turn on: one left arc
    quarter = dubins.shortest_path(0.0, 0.0, 0.0, r, r, math.pi / 2, r)
    assert math.isclose(quarter.length_m, r * math.pi / 2, abs_tol=1e-9)
    assert quarter.word == "LSL" and len(quarter.primitives()) == 1
    # goal on the start's left circle, three quarters on: the LSL arc is 3 pi / 2, never 2 pi more
    lsl = dubins.path_of_word(0.0, 0.0, 0.0, -r, r, -math.pi / 2, r, "LSL")
    assert lsl is not None and math.isclose(lsl.length_m, 1.5 * math.pi * r, abs_tol=1e-9)
    # U-turn to the parallel track 2r to the left: a half circle
    u = dubins.shortest_path(0.0, 0.0, 0.0, 0.0, 2 * r, math.pi, r)
    assert math.isclose(u.length_m, math.pi * r, abs_tol=1e-9)
    # LSR with exactly tangent circles (centre distance 2 rho): zero straight, two half turns
    lsr = dubins.path_of_word(0.0, 0.0, 0.0, 0.0, 4 * r, 0.0, r, "LSR")
    assert lsr is not None and math.isclose(lsr.length_m, 2 * math.pi * r, abs_tol=1e-6)
    assert_reaches(lsr, 0.0, 4 * r, 0.0)
    # CCC infeasible far away
    assert dubins.path_of_word(0.0, 0.0, 0.0, 10 * r, 0.0, 0.0, r, "RLR") is None
    # almost straight ahead (a 1e-10 rad heading change): never shorter than the chord
    near = dubins.shortest_path(0.0, 0.0, 0.0, 1.0, 0.0, 1e-10, 19.0)
    assert near.length_m >= 1.0 - 1e-12
    assert_reaches(near, 1.0, 0.0, 1e-10)
    # yaw wrapping does not change anything
    a = dubins.shortest_path(0.0, 0.0, 0.5, 30.0, -20.0, -2.0, r)
    b = dubins.shortest_path(0.0, 0.0, 0.5 + 4 * math.pi, 30.0, -20.0, -2.0 - 2 * math.pi, r)
    assert math.isclose(a.length_m, b.length_m, abs_tol=1e-9) and a.word == b.word


def test_trajectory_from_primitives():
    p = dubins.shortest_path(0.0, 0.0, 0.0, 200.0, 120.0, 2.5, 40.0)
    traj = Trajectory(p.primitives("maneuver", 0), np.array([0.0, p.length_m]), np.zeros(2))
    assert math.isclose(traj.length_m, p.length_m, abs_tol=1e-9)
    end = traj.sample_at(np.array([traj.length_m]))
    assert math.hypot(end.x_m[0] - 200.0, end.y_m[0] - 120.0) < 1e-6


def test_bad_input_raises():
    with pytest.raises(ValueError, match="radius_m"):
        dubins.shortest_path(0, 0, 0, 1, 1, 0, 0.0)
    with pytest.raises(ValueError, match="x1_m"):
        dubins.shortest_path(0, 0, 0, math.nan, 1, 0, 10.0)
    with pytest.raises(ValueError, match="word"):
        dubins.path_of_word(0, 0, 0, 1, 1, 0, 10.0, "SLS")
    with pytest.raises(ValueError, match="start_xy"):
        dubins.lengths_matrix(np.zeros((3, 3)), np.zeros(3), np.zeros((2, 2)), np.zeros(2), 1.0)
    with pytest.raises(ValueError, match="end_yaw"):
        dubins.lengths_matrix(np.zeros((3, 2)), np.zeros(3), np.zeros((2, 2)), np.zeros(3), 1.0)
    with pytest.raises(ValueError, match="step_m"):
        dubins.shortest_path(0, 0, 0, 100, 0, 0, 10.0).sample(0.0)


def test_nearly_coincident_poses_take_the_straight_line_not_an_empty_loop():
    # Found by hypothesis: 6e-8 m apart along the heading. The CCC middle arc (between pi and
    # 2 pi) used to be snapped to 0, giving a zero-length RLR shorter than the chord.
    path = dubins.shortest_path(-5.960464477539063e-08, 0.0, 0.0, 0.0, 0.0, 0.0, 5.0)
    assert path.length_m == pytest.approx(5.960464477539063e-08, abs=1e-12)
    assert path.length_m >= 5.960464477539063e-08 - 1e-15


def test_shortest_paths_of_many_pairs_are_each_pairs_shortest_path():
    """One vectorised call gives, pair by pair, the path `shortest_path` gives: the same word
    and the same lengths, bit for bit (poses near each other too, where CCC words win)."""
    rng = np.random.default_rng(7)
    n = 300
    x0, y0 = rng.uniform(-200, 200, n), rng.uniform(-200, 200, n)
    x1 = np.where(np.arange(n) % 3 == 0, x0 + rng.uniform(-60, 60, n), rng.uniform(-200, 200, n))
    y1 = np.where(np.arange(n) % 3 == 0, y0 + rng.uniform(-60, 60, n), rng.uniform(-200, 200, n))
    th0, th1 = rng.uniform(-math.pi, math.pi, n), rng.uniform(-math.pi, math.pi, n)
    many = dubins.shortest_paths(x0, y0, th0, x1, y1, th1, 40.0)
    words = set()
    for k, path in enumerate(many):
        one = dubins.shortest_path(x0[k], y0[k], th0[k], x1[k], y1[k], th1[k], 40.0)
        assert path == one
        words.add(path.word)
    assert {"RLR", "LRL"} & words and {"LSL", "RSR", "LSR", "RSL"} & words
    assert dubins.shortest_paths([], [], [], [], [], [], 40.0) == []
    with pytest.raises(ValueError, match="y1_m must be finite"):
        dubins.shortest_paths([0.0], [0.0], [0.0], [1.0], [math.nan], [0.0], 40.0)
