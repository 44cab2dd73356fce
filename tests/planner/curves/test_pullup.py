"""planner.curves.pullup.round_profile over terrain-like profiles, against hand-computed arcs.

Slopes below the climb limit are not raised (issue 25: the level-cap dilation raised a 17 deg
slope by R (1/cos 17 - 1) = 2.74 m, so the plan over a hillside sat above the terrain-following
one); a bend up of angle d is an arc of radius R whose middle is R (1/cos(d/2) - 1) above the
corner, starting R tan(d/2) before it; a top is an arc of radius R through the top, level there.
R = 60 m, 30 deg limits (the X8).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.curves.lift import lowest_profile
from planner.curves.pullup import round_profile

R = 60.0
DEG30 = math.radians(30.0)
G = math.radians(17.0)
T = math.tan(G)


def _curvature(s: np.ndarray, z: np.ndarray) -> np.ndarray:
    g = np.arctan2(np.diff(z), np.diff(s))
    flown = np.hypot(np.diff(s), np.diff(z))
    return np.abs(np.diff(g)) / (0.5 * (flown[:-1] + flown[1:]))


def _round(s: np.ndarray, f: np.ndarray) -> np.ndarray:
    z = round_profile(s, f, R, DEG30, DEG30)
    assert np.all(z >= f - 1e-9)  # never below the requirement
    slope = np.diff(z) / np.diff(s)
    assert slope.max() <= math.tan(DEG30) + 1e-9 and slope.min() >= -math.tan(DEG30) - 1e-9
    assert _curvature(s, z).max() <= 1.001 / R
    return z


def test_a_step_at_17_deg_follows_the_slope_between_its_arcs() -> None:
    s = np.arange(0.0, 600.0, 0.5)
    rise, x1 = 30.0, 300.0  # the top on the 0.5 m grid (the grid moves a corner between)
    x0 = x1 - rise / T
    f = np.interp(s, [0.0, x0, x1, 600.0], [20.0, 20.0, 20.0 + rise, 20.0 + rise])
    assert np.array_equal(lowest_profile(s, f, DEG30, DEG30), f)  # within the limits
    z = _round(s, f)
    # the slope itself, away from the arcs at its foot and top
    mid = (s > x0 + R * math.tan(G / 2) + 1.0) & (s < x1 - 50.0)
    np.testing.assert_allclose(z[mid], f[mid], atol=1e-9)
    # foot: the pull-up arc, R (1/cos(8.5 deg) - 1) = 0.665 m above the corner, starting
    # R tan(8.5 deg) = 8.97 m before it
    foot = np.interp(x0, s, z) - 20.0
    assert foot == pytest.approx(R * (1.0 / math.cos(G / 2) - 1.0), abs=0.03)  # the 0.5 m grid
    start = s[np.argmax(z > 20.0 + 1e-6)]
    assert x0 - start == pytest.approx(R * math.tan(G / 2), abs=0.6)
    # top: level at the corner, a push-over arc of radius R before it (R sin 17 back it is
    # R (1 - cos 17) below the top), the flat top not raised
    assert np.interp(x1, s, z) == pytest.approx(20.0 + rise, abs=1e-9)
    back = np.interp(x1 - R * math.sin(G), s, z)
    assert back == pytest.approx(20.0 + rise - R * (1.0 - math.cos(G)), abs=0.01)
    np.testing.assert_allclose(z[s > x1 + 0.5], 20.0 + rise, atol=1e-9)


def test_a_v_is_one_pull_up_arc_at_its_bottom() -> None:
    s = np.arange(0.0, 400.0, 0.5)
    f = 20.0 + T * np.abs(s - 200.0)
    z = _round(s, f)
    assert np.interp(200.0, s, z) - 20.0 == pytest.approx(R * (1.0 / math.cos(G) - 1.0), abs=0.01)
    far = np.abs(s - 200.0) > R * math.tan(G) + 1.0
    np.testing.assert_allclose(z[far], f[far], atol=1e-9)
    inside = np.abs(s - 200.0) < R * math.tan(G) - 1.0
    assert np.all(z[inside] > f[inside])


def test_a_ridge_is_flown_over_one_push_over_arc_through_its_crest() -> None:
    s = np.arange(0.0, 400.0, 0.5)
    f = 60.0 - T * np.abs(s - 200.0)
    z = _round(s, f)
    assert np.interp(200.0, s, z) == pytest.approx(60.0, abs=1e-9)
    for d in (-R * math.sin(G), R * math.sin(G)):
        assert np.interp(200.0 + d, s, z) == pytest.approx(60.0 - R * (1 - math.cos(G)), abs=0.01)
    far = np.abs(s - 200.0) > 60.0
    np.testing.assert_allclose(z[far], f[far], atol=1e-9)


def test_a_climb_at_the_limit_is_still_moved_back_for_its_push_over() -> None:
    """At the climb limit the push-over onto a plateau must start below its edge: the whole
    climb is R (1/cos 30 - 1) = 9.28 m higher (as before issue 25)."""
    s = np.arange(0.0, 300.0, 0.5)
    r = np.where((s >= 150.0) & (s <= 200.0), 60.0, 20.0)
    f = lowest_profile(s, r, DEG30, DEG30)
    z = _round(s, f)
    on_climb = (s > 100.0) & (s < 120.0)
    np.testing.assert_allclose(z[on_climb] - f[on_climb], R * (1 / math.cos(DEG30) - 1), atol=0.01)
