"""The load-factor limit: the loader's pull-up radius and the plan check's measurement.

Hand-computed cases (planner.curves.load_factor, eq. 1): a 60 m pull-up at 17 m/s adds
289 / (9.80665 * 60) = 0.4912 g; a 40 m turn is 0.7367 g sideways; together, from level flight,
sqrt(1.4912^2 + 0.7367^2) = 1.6632 g.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.curves.trajectory import Primitive, Trajectory
from sim.errors import ScenarioError
from sim.evaluate.plan_check import check_trajectory
from sim.scenario import parse_scenario

SCENARIO = """\
aircraft:
  model: x8
{extra}area:
  polygon: [[0, 0], [500, 0], [500, 500], [0, 500]]
coverage_altitude_m: 20
camera:
  swath_m: 30
"""


def _airframe(extra: str):
    return parse_scenario(SCENARIO.format(extra=extra), source="<t>").mission.airframe


def test_the_x8_keeps_its_pull_up_radius_within_its_limit() -> None:
    af = _airframe("")
    assert af.load_factor_max == 1.7
    assert af.pull_up_radius_m == 60.0  # 55.4 m would do (1.66 g at most)


def test_a_lower_limit_raises_the_pull_up_radius() -> None:
    # 1.6 g: 289 / (g (sqrt(2.56 - 0.7367^2) - 1)) = 70.119 m, rounded up to 0.1 m
    af = _airframe("  load_factor_max: 1.6\n")
    assert af.pull_up_radius_m == pytest.approx(70.2, abs=1e-9)
    wide = _airframe("  load_factor_max: 1.6\n  pull_up_radius_m: 80\n")
    assert wide.pull_up_radius_m == 80.0


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (
            "  load_factor_max: 1.6\n  pull_up_radius_m: 60\n",
            "4: aircraft.pull_up_radius_m: a pull-up of 60 m in a 40 m turn at 17 m/s exceeds "
            "load_factor_max 1.6 g: it needs at least 70.2 m",
        ),
        ("  load_factor_max: 1.8\n", "1.8 g is above the x8 model's load_factor_max 1.7 g"),
        (
            "  load_factor_max: 1.2\n",
            "a level turn of 40 m at 17 m/s needs 1.24 g, at or above load_factor_max 1.2 g",
        ),
        (
            "  cruise_airspeed_mps: 15\n",
            "3: aircraft.cruise_airspeed_mps: at load_factor_max 1.7 g the stall speed is 14.1 m/s,"
            " less than 1.2 times below the 15 m/s airspeed",
        ),
    ],
)
def test_limits_that_cannot_hold_are_one_line_errors(extra: str, fragment: str) -> None:
    with pytest.raises(ScenarioError) as e:
        _airframe(extra)
    assert fragment in str(e.value)
    assert "\n" not in str(e.value)


def _pull_up_in(curvature_1pm: float, radius_v_m: float) -> Trajectory:
    """400 m of ground track at `curvature_1pm`, level at 50 m until s = 100 m, then a pull-up
    of radius `radius_v_m` into a 30 deg climb (knots every 0.5 m)."""
    prim = Primitive(0.0, 0.0, 0.0, 400.0, curvature_1pm, "maneuver", 0)
    s = np.arange(0.0, 400.0 + 1e-9, 0.5)
    d = s - 100.0
    arc_end = radius_v_m * math.sin(math.radians(30.0))
    z_arc = 50.0 + radius_v_m - np.sqrt(np.maximum(radius_v_m**2 - d**2, 0.0))
    z_top = 50.0 + radius_v_m * (1.0 - math.cos(math.radians(30.0)))
    z = np.where(
        d <= 0.0, 50.0, np.where(d <= arc_end, z_arc, z_top + (d - arc_end) / math.sqrt(3))
    )
    return Trajectory((prim,), s, z)


def _check(traj: Trajectory, n_max: float, pull_up_radius_m: float = 55.0):
    return check_trajectory(
        traj,
        turn_radius_m=40.0,
        max_climb_rad=math.radians(30.0),
        max_dive_rad=math.radians(30.0),
        airspeed_mps=17.0,
        pull_up_radius_m=pull_up_radius_m,
        load_factor_max=n_max,
    )


def test_the_check_measures_the_turn_and_the_pull_up_together() -> None:
    turn = _check(_pull_up_in(1.0 / 40.0, 60.0), 1.7)
    assert turn.max_load_factor == pytest.approx(1.6632, abs=0.03)
    assert turn.ok
    straight = _check(_pull_up_in(0.0, 60.0), 1.7)
    assert straight.max_load_factor == pytest.approx(1.4912, abs=0.03)
    level_turn = _check(
        Trajectory(
            _pull_up_in(1.0 / 40.0, 60.0).primitives, np.array([0.0, 400.0]), np.array([50.0, 50.0])
        ),
        1.7,
    )
    assert level_turn.max_load_factor == pytest.approx(math.hypot(1.0, 0.73675), abs=1e-3)


def test_the_check_refuses_a_pull_up_in_a_turn_above_the_limit() -> None:
    res = _check(_pull_up_in(1.0 / 40.0, 60.0), 1.6)
    assert not res.ok
    assert any("need 1.66 g, above the load-factor limit 1.6 g" in p for p in res.problems)
    # the same pull-up on a straight line is within 1.6 g, and no limit means no check
    assert _check(_pull_up_in(0.0, 60.0), 1.6).ok
    assert _check(_pull_up_in(1.0 / 40.0, 60.0), 0.0).ok


def test_a_sharp_profile_is_checked_for_its_turns_alone() -> None:
    """The thesis's profile (no pull-up radius) climbs from a corner: its pull-up term is
    unbounded there, so the check measures the turn alone (the level 40 m turn's 1.242 g)."""
    prims = _pull_up_in(1.0 / 40.0, 60.0).primitives
    sharp = Trajectory(prims, np.array([0.0, 100.0, 400.0]), np.array([50.0, 50.0, 223.2]))
    res = _check(sharp, 1.7, pull_up_radius_m=0.0)
    assert res.ok
    assert res.max_load_factor == pytest.approx(math.hypot(1.0, 0.73675), abs=1e-3)
