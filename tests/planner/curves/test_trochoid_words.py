"""The words' times in a steady wind (planner.curves.trochoid_words) and the word filter of
planner.curves.trochoid."""

import math

import numpy as np

from planner.curves import dubins
from planner.curves import trochoid as tr
from planner.curves.trochoid_words import solve_word_times, word_pieces

V, R = 17.0, 40.0
RNG = np.random.default_rng(7)
N = 40
SXY = RNG.uniform(-150.0, 150.0, (N, 2))
EXY = RNG.uniform(-150.0, 150.0, (N, 2))
SYAW = RNG.uniform(-math.pi, math.pi, N)
EYAW = RNG.uniform(-math.pi, math.pi, N)


def test_zero_wind_times_are_the_dubins_word_lengths():
    tau = solve_word_times(
        SXY[:, 0] / R, SXY[:, 1] / R, SYAW, EXY[:, 0] / R, EXY[:, 1] / R, EYAW, (0.0, 0.0), 1e-9
    )
    assert tau.shape == (len(dubins.WORDS), N)
    for k in range(len(dubins.WORDS)):
        t, p, q, gap, _ = word_pieces(
            k, SXY[:, 0] / R, SXY[:, 1] / R, SYAW, EXY[:, 0] / R, EXY[:, 1] / R, EYAW
        )
        ok = np.isfinite(p)
        assert np.all(gap[ok] == 0.0)
        np.testing.assert_allclose(tau[k, ok], (t + p + q)[ok], atol=1e-8)
    best = dubins.lengths_pairwise(SXY, SYAW, EXY, EYAW, R)
    np.testing.assert_allclose(tau.min(axis=0) * R, best, atol=1e-6)


def test_word_filter_none_identity_and_dropping_words():
    w = (3.0, -2.0)
    ccc = [k for k, name in enumerate(dubins.WORDS) if name in ("RLR", "LRL")]
    base = tr.times_pairwise(SXY, SYAW, EXY, EYAW, V, R, w)
    seen = []

    def identity(x0, y0, th0, x1, y1, th1, wn, tau):
        seen.append((x0.shape, tau.shape, wn))
        return tau

    def no_ccc(x0, y0, th0, x1, y1, th1, wn, tau):
        tau = tau.copy()
        tau[ccc] = np.inf
        return tau

    try:
        tr.set_word_filter(identity)
        np.testing.assert_array_equal(tr.times_pairwise(SXY, SYAW, EXY, EYAW, V, R, w), base)
        assert seen and seen[0][1] == (len(dubins.WORDS), N)
        assert seen[0][2] == (w[0] / V, w[1] / V)
        tr.set_word_filter(no_ccc)
        t_csc = tr.times_pairwise(SXY, SYAW, EXY, EYAW, V, R, w)
        assert np.all(t_csc >= base - 1e-12)
        _, words = tr.times_matrix(SXY, SYAW, EXY, EYAW, V, R, w)
        assert not np.isin(words, ccc).any()
    finally:
        tr.set_word_filter(None)
    np.testing.assert_array_equal(tr.times_pairwise(SXY, SYAW, EXY, EYAW, V, R, w), base)
