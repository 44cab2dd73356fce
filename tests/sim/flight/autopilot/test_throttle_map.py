"""The measured throttle map and its inverse (sim.flight.autopilot.throttle_map), and the X8's."""

from __future__ import annotations

import pytest

from sim.flight.autopilot.throttle_map import ThrottleMap
from sim.flight.autopilot.x8_thrust import X8_THROTTLE_MAP

# A propeller braked by its motor: the most drag at 0.5, not at 0.
ONE_ROW = ThrottleMap((0.0, 0.5, 1.0), (17.0,), ((-1.0, -2.0, 5.0),))


def test_inverse_is_on_the_monotone_branch_above_the_most_drag_throttle():
    assert ONE_ROW.floor_norm(17.0) == 0.5
    assert ONE_ROW.sink_max_mps(17.0) == 2.0
    # -1.5 m/s is reached at 0.0 < t < 0.5 too, where more throttle means more drag: not used
    assert ONE_ROW.throttle_for(-1.5, 17.0) == pytest.approx(0.5 + 0.5 * 0.5 / 7.0)
    assert ONE_ROW.throttle_for(-3.0, 17.0) == 0.5  # steeper than any: the floor
    assert ONE_ROW.throttle_for(9.0, 17.0) == 1.0
    assert ONE_ROW.throttle_for(0.0, 10.0) == ONE_ROW.throttle_for(0.0, 30.0)  # one row holds


def test_airspeeds_between_rows_blend_the_two_inverses():
    m = ThrottleMap((0.0, 1.0), (15.0, 19.0), ((-2.0, 6.0), (-4.0, 4.0)))
    assert m.throttle_for(0.0, 15.0) == pytest.approx(0.25)
    assert m.throttle_for(0.0, 19.0) == pytest.approx(0.5)
    assert m.throttle_for(0.0, 17.0) == pytest.approx(0.375)
    assert m.sink_max_mps(18.0) == pytest.approx(3.5)


@pytest.mark.parametrize(
    "args",
    [
        ((0.0, 0.0), (17.0,), ((-1.0, 1.0),)),  # throttles not increasing
        ((0.0, 1.0), (17.0, 16.0), ((-1.0, 1.0), (-1.0, 1.0))),  # airspeeds not increasing
        ((0.0, 1.0), (17.0,), ((-1.0, 1.0, 2.0),)),  # a row of the wrong length
        ((0.0, 0.5, 1.0), (17.0,), ((-1.0, 2.0, 1.0),)),  # falls again above its minimum
    ],
)
def test_bad_tables_are_refused(args):
    with pytest.raises(ValueError, match="ThrottleMap"):
        ThrottleMap(*args)


def test_x8_map_floor_and_trim():
    m = X8_THROTTLE_MAP
    assert m.floor_norm(17.0) == 0.35 and m.sink_max_mps(17.0) == pytest.approx(2.81)
    assert m.floor_norm(24.0) == 0.45  # the most-drag throttle rises with the airspeed
    # level flight at cruise: the trimmed throttle of aircraft/x8/limits.yaml (0.576)
    assert m.throttle_for(0.0, 17.0) == pytest.approx(0.576, abs=0.005)
    assert m.throttle_for(10.44, 17.0) == pytest.approx(1.0)


@pytest.mark.parametrize("airspeed_mps", [10.0, 15.0, 17.0, 19.3, 24.0, 30.0])
@pytest.mark.parametrize("climb_mps", [-5.0, -2.0, 0.0, 3.3, 10.44, 20.0])
def test_throttle_and_floor_is_both_reads(climb_mps, airspeed_mps):
    m = X8_THROTTLE_MAP
    assert m.throttle_and_floor(climb_mps, airspeed_mps) == (
        m.throttle_for(climb_mps, airspeed_mps),
        m.floor_norm(airspeed_mps),
    )
