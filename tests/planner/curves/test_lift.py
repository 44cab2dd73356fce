"""Tests for planner.curves.lift: lowest profile, thesis envelope (4.3), prolongation and eq. 4.7
(4.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from planner.curves.lift import (
    fill_connection_valleys,
    fill_valleys,
    lift_connection,
    lowest_profile,
    penalty,
    thesis_envelope,
)

DEG30 = math.radians(30.0)
T30 = math.tan(DEG30)
TOL = 1e-9


def _random_profile(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    s = np.cumsum(np.concatenate([[rng.uniform(-50, 50)], rng.uniform(0.05, 5.0, n - 1)]))
    # Mostly low with a few tall spikes and plateaus, like obstacles next to a track.
    r = rng.uniform(0.0, 3.0, n)
    for _ in range(rng.integers(0, 4)):
        i = rng.integers(0, n)
        r[i : i + rng.integers(1, 6)] += rng.uniform(2.0, 40.0)
    return s, r


def _assert_feasible(s, z, r, tc, td, tol=TOL) -> None:
    assert np.all(z >= r - tol)
    dz, ds = np.diff(z), np.diff(s)
    assert np.all(dz <= tc * ds + tol)
    assert np.all(-dz <= td * ds + tol)


def _lp_lowest(s, r, tc, td) -> np.ndarray:
    n = len(s)
    ds = np.diff(s)
    a = np.zeros((2 * (n - 1), n))
    i = np.arange(n - 1)
    a[i, i + 1], a[i, i] = 1.0, -1.0  # climb: z_{i+1} - z_i <= tc ds
    a[n - 1 + i, i], a[n - 1 + i, i + 1] = 1.0, -1.0  # dive: z_i - z_{i+1} <= td ds
    b = np.concatenate([tc * ds, td * ds])
    res = linprog(np.ones(n), A_ub=a, b_ub=b, bounds=[(ri, None) for ri in r], method="highs")
    assert res.status == 0
    return res.x


profiles = st.tuples(
    st.integers(min_value=0, max_value=2**32 - 1),
    st.integers(min_value=1, max_value=60),
    st.floats(min_value=0.0, max_value=math.radians(60)),
    st.floats(min_value=0.0, max_value=math.radians(60)),
)


@settings(max_examples=200, deadline=None)
@given(profiles)
def test_lowest_profile_feasible_and_below_thesis_envelope(args) -> None:
    seed, n, climb, dive = args
    s, r = _random_profile(np.random.default_rng(seed), n)
    tc, td = math.tan(climb), math.tan(dive)
    z = lowest_profile(s, r, climb, dive)
    env = thesis_envelope(s, r, climb, dive)
    _assert_feasible(s, z, r, tc, td)
    _assert_feasible(s, env, r, tc, td)  # our reading of the thesis is flyable too
    assert np.all(z <= env + TOL)
    # Exactly the upper envelope of one tent per requirement sample (brute force, O(n^2)).
    d = s[:, None] - s[None, :]  # s_i - s_j
    tents = r[None, :] - np.where(d >= 0, td * d, -tc * d)
    np.testing.assert_allclose(z, tents.max(axis=1), atol=1e-9, rtol=0)


@pytest.mark.parametrize("seed", range(12))
def test_lowest_profile_matches_linear_program(seed: int) -> None:
    rng = np.random.default_rng(seed)
    s, r = _random_profile(rng, 30)
    climb, dive = rng.uniform(math.radians(3), math.radians(50), 2)
    z = lowest_profile(s, r, climb, dive)
    ref = _lp_lowest(s, r, math.tan(climb), math.tan(dive))
    np.testing.assert_allclose(z, ref, atol=1e-6, rtol=0)


def test_lowest_profile_spike_numbers() -> None:
    s = np.arange(0.0, 21.0)
    r = np.zeros(21)
    r[10] = 10.0
    z = lowest_profile(s, r, math.radians(45), math.atan(0.5))
    expected = np.maximum(0.0, np.where(s <= 10, 10.0 - (10 - s), 10.0 - 0.5 * (s - 10)))
    np.testing.assert_allclose(z, expected, atol=1e-12)


def test_thesis_envelope_does_not_dip_between_obstacles() -> None:
    s = np.arange(0.0, 101.0)
    r = np.zeros(101)
    r[20] = r[80] = 10.0
    low = lowest_profile(s, r, math.radians(45), math.radians(45))
    env = thesis_envelope(s, r, math.radians(45), math.radians(45))
    assert low[50] == 0.0  # dives between the obstacles and climbs again
    np.testing.assert_allclose(env[20:81], 10.0)  # unimodal: stays up
    # Convex envelope: from the start (0 m) to the peak it follows the chord (slope 0.5 < 1),
    # where the lowest profile stays down until 10 m before the obstacle.
    np.testing.assert_allclose(env[:21], 0.5 * s[:21])
    np.testing.assert_allclose(env[80:], 10.0 - 0.5 * (s[80:] - 80.0))
    np.testing.assert_allclose(low[:21], np.maximum(0.0, s[:21] - 10.0))
    # Increasing requirements: the thesis's significant points are the tall ones and the
    # envelope follows chords between them.
    r2 = np.array([0.0, 1.0, 0.0, 3.0, 0.0, 0.0, 4.0])
    env2 = thesis_envelope(np.arange(7.0), r2, math.radians(60), math.radians(60))
    np.testing.assert_allclose(env2, [0.0, 1.0, 2.0, 3.0, 3 + 1 / 3, 3 + 2 / 3, 4.0])


def test_lowest_profile_batch_equals_rows() -> None:
    rng = np.random.default_rng(3)
    s, _ = _random_profile(rng, 40)
    rows = np.stack([_random_profile(rng, 40)[1] for _ in range(5)])
    z = lowest_profile(s, rows, DEG30, math.radians(20))
    assert z.shape == rows.shape
    for k in range(5):
        np.testing.assert_array_equal(z[k], lowest_profile(s, rows[k], DEG30, math.radians(20)))


@pytest.mark.parametrize(
    ("s", "r", "climb", "match"),
    [
        ([0.0, 1.0, 1.0], [0.0, 0.0, 0.0], DEG30, "strictly increasing"),
        ([0.0, 1.0], [0.0, 0.0, 0.0], DEG30, "length of s_m"),
        ([0.0, 1.0], [0.0, math.nan], DEG30, "finite"),
        ([0.0, 1.0], [0.0, 0.0], math.pi / 2, "max_climb_rad"),
        ([0.0, 1.0], [0.0, 0.0], -0.1, "max_climb_rad"),
        ([], [], DEG30, "non-empty"),
    ],
)
def test_lowest_profile_bad_input(s, r, climb, match) -> None:
    with pytest.raises(ValueError, match=match):
        lowest_profile(np.array(s), np.array(r), climb, DEG30)


# --- prolongation (thesis 4.4) -------------------------------------------------------------


def _maneuver(req_at: dict[float, float], extra_s: tuple[float, ...] = ()):
    s = np.union1d(np.arange(0.0, 301.0), np.array(extra_s, dtype=float))
    r = np.zeros_like(s)
    for si, zi in req_at.items():
        r[np.isclose(s, si)] = zi
    return s, r


def test_obstacle_mid_maneuver_is_climbed_inside_the_maneuver() -> None:
    d = 5.0 / T30  # 8.660 m of climb from 20 m to 25 m at 30 deg
    s, r = _maneuver({50.0: 25.0}, extra_s=(50.0 - d, 50.0 + d))
    res = lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30)
    assert res.feasible and res.lifted
    assert res.max_alt_m == pytest.approx(25.0, abs=1e-12)
    assert res.lost_exit_m == 0.0 and res.lost_entry_m == 0.0
    assert res.maneuver_start_s_m == 100.0 and res.maneuver_end_s_m == 400.0
    # 300 m on the ground, of which 2 d are flown on the 30 deg slopes (length d / cos 30 each).
    assert res.maneuver_length_3d_m == pytest.approx(300.0 - 2 * d + 2 * d / math.cos(DEG30))
    assert res.maneuver_length_3d_m == pytest.approx(302.6795, abs=1e-4)
    assert np.interp(150.0, res.s_m, res.z_m) == pytest.approx(25.0)
    assert np.interp(150.0 - d, res.s_m, res.z_m) == pytest.approx(20.0)
    np.testing.assert_allclose(res.z_m[[0, -1]], 20.0)


def test_obstacle_at_maneuver_start_costs_exactly_the_climb_on_segment_a() -> None:
    s, r = _maneuver({0.0: 25.0})
    res = lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30)
    assert res.feasible and res.lifted
    assert res.lost_exit_m == pytest.approx(5.0 / T30, abs=1e-12)  # 8.660 m
    assert res.lost_exit_m == pytest.approx(8.660254, abs=1e-6)
    assert res.lost_entry_m == 0.0
    # Knots on A: its start at coverage altitude, then the climb start, then 25 m at A's end.
    np.testing.assert_allclose(res.s_m[:3], [0.0, 100.0 - 5.0 / T30, 100.0])
    np.testing.assert_allclose(res.z_m[:3], [20.0, 20.0, 25.0])
    assert penalty(res.lost_m, 2.0) == pytest.approx(2.0 * 8.660254, abs=1e-5)
    # Mirror: an obstacle at the maneuver end costs the descent on B (at 20 deg dive).
    s2, r2 = _maneuver({300.0: 25.0})
    res2 = lift_connection(100.0, s2, r2, 100.0, 20.0, DEG30, math.radians(20))
    assert res2.lost_exit_m == 0.0
    assert res2.lost_entry_m == pytest.approx(5.0 / math.tan(math.radians(20)), abs=1e-12)
    assert np.interp(400.0 + res2.lost_entry_m, res2.s_m, res2.z_m) == pytest.approx(20.0)


def test_climb_that_cannot_fit_in_segment_a_is_infeasible() -> None:
    s, r = _maneuver({0.0: 25.0})
    res = lift_connection(5.0, s, r, 100.0, 20.0, DEG30, DEG30)
    assert not res.feasible
    assert res.lost_exit_m == 5.0  # all of A's available length
    assert res.start_excess_m == pytest.approx(5.0 - 5.0 * T30)  # 2.113 m: must arrive high
    assert res.z_m[0] == pytest.approx(20.0 + res.start_excess_m)
    assert res.end_excess_m == 0.0
    # Nothing available at all: the whole lift is the excess.
    res0 = lift_connection(0.0, s, r, 0.0, 20.0, DEG30, DEG30)
    assert not res0.feasible and res0.lost_exit_m == 0.0
    assert res0.start_excess_m == pytest.approx(5.0)
    assert res0.s_m[0] == 0.0 and res0.z_m[0] == pytest.approx(25.0)


def test_unlifted_maneuver() -> None:
    s, r = _maneuver({})
    r[:] = 19.0  # below coverage altitude: raised to it, nothing lifted
    res = lift_connection(50.0, s, r, 50.0, 20.0, DEG30, DEG30)
    assert res.feasible and not res.lifted
    assert res.lost_m == 0.0 and res.max_alt_m == 20.0
    assert res.maneuver_length_3d_m == pytest.approx(300.0)
    np.testing.assert_array_equal(res.z_m, 20.0)


def test_step_m_adds_knots_without_changing_the_profile() -> None:
    s, r = _maneuver({0.0: 25.0, 300.0: 30.0})
    coarse = lift_connection(40.0, s, r, 60.0, 20.0, DEG30, DEG30)
    fine = lift_connection(40.0, s, r, 60.0, 20.0, DEG30, DEG30, step_m=2.0)
    assert np.all(np.diff(fine.s_m) <= 2.0 + 1e-12)
    np.testing.assert_allclose(np.interp(fine.s_m, coarse.s_m, coarse.z_m), fine.z_m, atol=1e-12)
    assert fine.lost_m == coarse.lost_m


@settings(max_examples=150, deadline=None)
@given(
    st.integers(min_value=0, max_value=2**32 - 1),
    st.floats(min_value=0.0, max_value=80.0),
    st.floats(min_value=0.0, max_value=80.0),
    st.floats(min_value=math.radians(5), max_value=math.radians(45)),
    st.floats(min_value=math.radians(5), max_value=math.radians(45)),
)
def test_connection_properties(seed, exit_len, entry_len, climb, dive) -> None:
    rng = np.random.default_rng(seed)
    s, r = _random_profile(rng, int(rng.integers(2, 80)))
    cov = 20.0
    r = r + rng.uniform(0.0, 15.0)  # often above coverage altitude
    tc, td = math.tan(climb), math.tan(dive)
    res = lift_connection(exit_len, s, r, entry_len, cov, climb, dive)
    s0 = res.maneuver_start_s_m
    s_total = s0 + (s[-1] - s[0]) + entry_len
    assert res.s_m[0] == 0.0 and res.s_m[-1] == pytest.approx(s_total)
    assert np.all(np.diff(res.s_m) > 0)
    # No maneuver sample below its requirement (or below coverage altitude), none on A or B
    # below coverage altitude, and the slopes are within the limits everywhere.
    z_at = np.interp(s - s[0] + s0, res.s_m, res.z_m)
    assert np.all(z_at >= np.maximum(r, cov) - TOL)
    assert np.all(res.z_m >= cov - TOL)
    _assert_feasible(res.s_m, res.z_m, np.full_like(res.z_m, cov), tc, td)
    # The maneuver part is the lowest profile of its requirement, held level between its peaks.
    req = fill_valleys(np.maximum(r, cov))
    np.testing.assert_allclose(z_at, lowest_profile(s, req, climb, dive), atol=TOL)
    # Lost lengths agree with where the profile is above coverage altitude on A and B.
    lift_a = z_at[0] - cov
    if res.lost_exit_m > 0 and res.feasible:
        assert res.lost_exit_m == pytest.approx(lift_a / tc)
        assert np.interp(s0 - res.lost_exit_m, res.s_m, res.z_m) == pytest.approx(cov)
    if lift_a <= 1e-6:
        assert res.lost_exit_m == 0.0
    if res.feasible:
        assert res.z_m[0] == pytest.approx(cov) and res.z_m[-1] == pytest.approx(cov)
        assert res.lost_exit_m <= exit_len + TOL and res.lost_entry_m <= entry_len + TOL
    else:
        assert res.start_excess_m > 0 or res.end_excess_m > 0
    assert res.max_alt_m == pytest.approx(max(cov, float(np.max(z_at))))
    assert res.maneuver_length_3d_m >= (s[-1] - s[0]) - TOL


def test_lift_connection_bad_input() -> None:
    s, r = _maneuver({})
    with pytest.raises(ValueError, match="exit_len_m"):
        lift_connection(-1.0, s, r, 10.0, 20.0, DEG30, DEG30)
    with pytest.raises(ValueError, match="coverage_alt_m"):
        lift_connection(1.0, s, r, 10.0, 0.0, DEG30, DEG30)
    with pytest.raises(ValueError, match="step_m"):
        lift_connection(1.0, s, r, 10.0, 20.0, DEG30, DEG30, step_m=0.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        lift_connection(1.0, s[::-1], r, 10.0, 20.0, DEG30, DEG30)


def test_penalty_eq_4_7() -> None:
    # p = k (x_o - x_n): a 120 m segment shortened to 111.34 m with k = 1.5.
    assert penalty(120.0 - 111.34, 1.5) == pytest.approx(1.5 * 8.66)
    np.testing.assert_allclose(penalty(np.array([0.0, 2.0, 4.0]), 0.5), [0.0, 1.0, 2.0])
    assert penalty(3.0, 0.0) == 0.0
    with pytest.raises(ValueError, match="k must be"):
        penalty(1.0, -1.0)
    with pytest.raises(ValueError, match="lost_m"):
        penalty(-1.0, 1.0)


def test_fill_valleys_holds_the_level_between_two_peaks() -> None:
    z = np.array([20.0, 27.0, 24.0, 20.0, 26.0, 27.5, 21.0, 20.0])
    np.testing.assert_array_equal(fill_valleys(z), [20.0, 27.0, 27.0, 27.0, 27.0, 27.5, 21.0, 20.0])
    np.testing.assert_array_equal(fill_valleys(np.array([])), [])


@settings(max_examples=100, deadline=None)
@given(st.integers(min_value=0, max_value=2**32 - 1))
def test_fill_valleys_properties(seed) -> None:
    z = np.random.default_rng(seed).uniform(0.0, 50.0, size=40)
    f = fill_valleys(z)
    assert np.all(f >= z)  # only raises
    peak = int(np.argmax(f))  # unimodal: rises to the highest point, then falls
    assert np.all(np.diff(f[: peak + 1]) >= 0.0) and np.all(np.diff(f[peak:]) <= 0.0)
    assert f[0] == z[0] and f[-1] == z[-1] and f.max() == z.max()
    np.testing.assert_array_equal(fill_valleys(f), f)  # idempotent
    # the least unimodal profile above z: no sample higher than the lower side's highest point
    for i in range(len(z)):
        assert f[i] == min(z[: i + 1].max(), z[i:].max())


def test_fill_connection_valleys_leaves_the_segments_alone() -> None:
    # cover, maneuver (two crossings with a gap between), cover, maneuver wrapping the start
    z = np.array([21.0, 27.0, 20.0, 27.0, 20.0, 20.0, 27.0, 20.0, 26.0, 21.0])
    cover = np.array([1, 0, 0, 0, 1, 1, 0, 0, 0, 1], dtype=bool)
    out = fill_connection_valleys(z, cover, closed=False)
    np.testing.assert_array_equal(out, [21.0, 27.0, 27.0, 27.0, 20.0, 20.0, 27.0, 26.0, 26.0, 21.0])
    # closed: samples 0 and -1 are the same point; the run over the start is filled as one
    zc = np.array([24.0, 20.0, 20.0, 27.0, 20.0, 26.0, 24.0])
    cc = np.array([0, 1, 1, 0, 0, 0, 0], dtype=bool)
    outc = fill_connection_valleys(zc, cc, closed=True)
    # run (3, 4, 5, 0): 27, 20, 26, 24 -> 27, 26, 26, 24
    np.testing.assert_array_equal(outc, [24.0, 20.0, 20.0, 27.0, 26.0, 26.0, 24.0])
    with pytest.raises(ValueError, match="same length"):
        fill_connection_valleys(z, cover[:-1], closed=False)
