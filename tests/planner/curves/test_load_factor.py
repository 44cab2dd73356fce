"""planner.curves.load_factor: the pull-up radius a turn leaves, against hand-computed values."""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner.curves.load_factor import pull_up_radius_within_load_m, stall_margin, turn_load_g

G = 9.80665


def test_turn_load_of_the_x8_circle() -> None:
    # 17^2 / (9.80665 * 40) = 289 / 392.266
    assert turn_load_g(17.0, 40.0) == pytest.approx(0.736745, abs=1e-6)
    # a level 45 deg turn: V^2 / (g R) = tan 45 = 1
    assert turn_load_g(17.0, 17.0**2 / G) == pytest.approx(1.0, abs=1e-12)


def test_pull_up_radius_for_the_x8_at_1_7_g() -> None:
    # sqrt(1.7^2 - 0.736745^2) = sqrt(2.89 - 0.542793) = 1.532060; 289 / (g 0.532060) = 55.388 m
    assert pull_up_radius_within_load_m(17.0, 40.0, 1.7) == pytest.approx(55.388, abs=1e-3)
    # at 1.6 g: sqrt(2.56 - 0.542793) = 1.420284 -> 289 / (g 0.420284) = 70.119 m
    assert pull_up_radius_within_load_m(17.0, 40.0, 1.6) == pytest.approx(70.119, abs=1e-3)


def test_a_turn_at_the_limit_leaves_no_pull_up() -> None:
    # R = 20 m: V^2 / (g R) = 1.4735, the level turn alone needs 1.781 g
    msg = "1.78 g, at or above the load-factor limit 1.7"
    with pytest.raises(ValueError, match=re.escape(msg)):
        pull_up_radius_within_load_m(17.0, 20.0, 1.7)


@given(
    v=st.floats(10.0, 40.0),
    r=st.floats(20.0, 500.0),
    dn=st.floats(0.05, 3.0),
)
def test_the_radius_puts_the_worst_case_exactly_at_the_limit(v: float, r: float, dn: float) -> None:
    lat = turn_load_g(v, r)
    n_max = math.hypot(1.0, lat) + dn
    rv = pull_up_radius_within_load_m(v, r, n_max)
    # a pull-up of that radius in that turn (level, eq. 1) is exactly at the limit
    assert math.hypot(1.0 + v * v / (G * rv), lat) == pytest.approx(n_max, rel=1e-9)
    # a tighter pull-up exceeds it, a wider one stays within it
    assert math.hypot(1.0 + v * v / (G * 0.99 * rv), lat) > n_max
    assert math.hypot(1.0 + v * v / (G * 1.01 * rv), lat) < n_max


def test_stall_margin() -> None:
    # 17 / (10.8 sqrt(1.7)) = 17 / 14.0814
    assert stall_margin(17.0, 10.8, 1.7) == pytest.approx(1.20726, abs=1e-5)
    assert stall_margin(17.0, 10.8, 1.0) == pytest.approx(17.0 / 10.8, abs=1e-12)
