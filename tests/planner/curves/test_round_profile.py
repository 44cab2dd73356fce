"""planner.curves.lift.round_profile and the pull-up radius in lift_connection and the planner.

Closed form used below: over a rise of h < 2 R (1 - cos(limit)) the rounded profile is an S of
two arcs of radius R (no straight at the climb limit), whose horizontal length L satisfies
L^2 + (2 R - h)^2 = (2 R)^2, so L = sqrt(4 R h - h^2), and whose steepest slope, at the
inflection, is atan(L / (2 R - h)).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.curves.lift import lift_connection, lowest_profile, round_profile
from sim.evaluate.plan_check import check_mission_trajectory

DEG30 = math.radians(30.0)
T30 = math.tan(DEG30)


def _curvature(s: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Change of flight-path angle per metre flown between consecutive pieces."""
    ds, dz = np.diff(s), np.diff(z)
    g = np.arctan2(dz, ds)
    flown = np.hypot(ds, dz)
    return np.abs(np.diff(g)) / (0.5 * (flown[:-1] + flown[1:]))


def _plateau(h: float) -> tuple[np.ndarray, np.ndarray]:
    s = np.arange(0.0, 300.0, 0.5)
    r = np.full(s.shape, 20.0)
    r[(s >= 150.0) & (s <= 170.0)] = 20.0 + h
    return s, r


@pytest.mark.parametrize("radius", [30.0, 60.0, 100.0])
def test_a_low_step_becomes_an_s_of_two_arcs(radius: float) -> None:
    h = 6.0
    s, r = _plateau(h)
    z = round_profile(s, lowest_profile(s, r, DEG30, DEG30), radius, DEG30, DEG30)
    length = math.sqrt(4.0 * radius * h - h * h)
    start = s[np.argmax(z > 20.0 + 1e-6)]
    assert start == pytest.approx(150.0 - length, abs=0.6)  # the 0.5 m grid
    steepest = math.degrees(math.atan(length / (2.0 * radius - h)))
    assert math.degrees(math.atan(np.max(np.diff(z) / 0.5))) == pytest.approx(steepest, abs=1.0)
    assert np.all(z >= r - 1e-9)
    assert np.max(_curvature(s, z)) <= 1.0 / radius * 1.02
    assert np.max(z) == pytest.approx(26.0, abs=1e-9)  # the plateau is not raised
    # symmetric descent after the plateau, at the same dive limit
    end = s[len(z) - 1 - np.argmax(z[::-1] > 20.0 + 1e-6)]
    assert end == pytest.approx(170.0 + length, abs=0.6)


def test_a_tall_step_keeps_the_climb_limit_between_the_arcs() -> None:
    s, r = _plateau(40.0)
    f = lowest_profile(s, r, DEG30, DEG30)
    z = round_profile(s, f, 60.0, DEG30, DEG30)
    slope = np.diff(z) / 0.5
    assert np.max(slope) == pytest.approx(T30, rel=1e-6)
    assert np.max(slope) <= T30 + 1e-9 and np.min(slope) >= -T30 - 1e-9
    # 40 m rise: the straight at 30 deg is moved back by R tan(15 deg) so that the push-over
    # arc ends on the plateau's edge, and the pull-up arc starts R tan(15 deg) before that line
    sharp = s[np.argmax(f > 20.0 + 1e-6)]
    rounded = s[np.argmax(z > 20.0 + 1e-6)]
    assert sharp - rounded == pytest.approx(2.0 * 60.0 * math.tan(DEG30 / 2.0), abs=0.6)


def test_zero_radius_is_the_thesis_profile_and_bad_radius_is_refused() -> None:
    s, r = _plateau(6.0)
    f = lowest_profile(s, r, DEG30, DEG30)
    np.testing.assert_array_equal(round_profile(s, f, 0.0, DEG30, DEG30), f)
    flat = np.full(s.shape, 20.0)
    np.testing.assert_array_equal(round_profile(s, flat, 60.0, DEG30, DEG30), flat)
    with pytest.raises(ValueError, match="pull_up_radius_m"):
        round_profile(s, f, -1.0, DEG30, DEG30)
    with pytest.raises(ValueError, match="pull_up_radius_m"):
        lift_connection(10.0, s, r, 10.0, 20.0, DEG30, DEG30, pull_up_radius_m=math.nan)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    radius=st.floats(40.0, 150.0),
    climb_deg=st.floats(10.0, 40.0),
    dive_deg=st.floats(10.0, 40.0),
)
def test_rounded_profile_is_feasible_for_random_requirements(
    seed: int, radius: float, climb_deg: float, dive_deg: float
) -> None:
    rng = np.random.default_rng(seed)
    n = 400
    s = np.cumsum(rng.uniform(0.2, 1.5, n))
    r = np.full(n, 20.0)
    for _ in range(rng.integers(1, 5)):
        i = rng.integers(0, n - 5)
        r[i : i + rng.integers(2, 60)] += rng.uniform(1.0, 40.0)
    tc, td = math.radians(climb_deg), math.radians(dive_deg)
    f = lowest_profile(s, r, tc, td)
    z = round_profile(s, f, radius, tc, td)
    assert np.all(z >= f - 1e-9)
    sl = np.diff(z) / np.diff(s)
    assert np.max(sl) <= math.tan(tc) + 1e-6 and np.min(sl) >= -math.tan(td) - 1e-6
    # The samples are uneven (0.2 to 1.5 m), so the rounded curve is read back as chords of up
    # to 1.5 m; on a 4 m grid their sagitta costs under 5 %, while a sharp 10 deg corner would
    # read as 0.044 1/m, above 1.05 / 40.
    u = np.arange(s[0], s[-1], 4.0)
    assert np.max(_curvature(u, np.interp(u, s, z))) <= 1.05 / radius
    # on the 0.5 m grid round_profile works on, the chords are exact
    g = np.arange(0.0, 400.0, 0.5)
    zg = round_profile(g, lowest_profile(g, np.interp(g, s - s[0], r), tc, td), radius, tc, td)
    assert np.max(_curvature(g, zg)) <= 1.001 / radius


def test_lift_connection_loses_the_pull_up_arcs() -> None:
    s = np.linspace(0.0, 300.0, 601)
    r = np.where(s <= 100.0, 25.0, 20.0)  # 5 m above coverage altitude at the maneuver start
    sharp = lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30)
    assert sharp.lost_exit_m == pytest.approx(5.0 / T30, abs=1e-9)
    round_ = lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30, pull_up_radius_m=60.0)
    assert round_.feasible
    # climb: an S of two 60 m arcs, sqrt(4 R h - h^2) = 34.28 m, all of it on segment A
    assert round_.lost_exit_m == pytest.approx(math.sqrt(4 * 60 * 5 - 25), abs=0.6)
    # the descent after the 25 m part is on the maneuver (200 m of it at 20 m): B loses nothing
    assert round_.lost_entry_m == 0.0
    assert round_.maneuver_length_3d_m > 300.0
    assert np.max(_curvature(round_.s_m, round_.z_m)) <= 1.0 / 60.0 * 1.02
    # A too short for the S: the aircraft must arrive high, and the excess is reported
    short = lift_connection(10.0, s, r, 100.0, 20.0, DEG30, DEG30, pull_up_radius_m=60.0)
    assert not short.feasible and short.lost_exit_m == pytest.approx(10.0)
    assert short.start_excess_m > 0.0
    assert short.z_m[0] == pytest.approx(20.0 + short.start_excess_m)


def test_planner_rounds_the_tour_and_the_check_measures_it() -> None:
    from planner.plan import plan
    from sim.scenario import parse_scenario
    from sim.studies.wind import scenario_text

    m = parse_scenario(scenario_text(0.0, 0.0, "still"), source="<test>").mission
    # the climbs over the trees are what is rounded: no coverage target, so they are flown
    m = dataclasses.replace(m, options=dataclasses.replace(m.options, min_coverage=0.0))
    assert m.airframe.pull_up_radius_m == 60.0  # from aircraft/x8/limits.yaml
    rounded = plan(m)
    sharp_m = dataclasses.replace(m, airframe=dataclasses.replace(m.airframe, pull_up_radius_m=0))
    sharp = plan(sharp_m)
    chk = check_mission_trajectory(m, rounded.trajectory, 0.1)
    assert chk.ok, chk.problems
    assert chk.max_vertical_curvature_1pm <= 1.1 / 60.0
    # the sharp plan fails the rounded mission's check: its corners are far tighter
    bad = check_mission_trajectory(m, sharp.trajectory, 0.1)
    assert any("pull-up radius" in p for p in bad.problems)
    assert bad.max_vertical_curvature_1pm > 0.2
    # the climbs start earlier, so more of every pass is lost (above the 2 m band or pitched
    # beyond the 15 deg tilt: the whole 7 m, 30 deg ramp, 12.1 m, plus the 0.5 m the
    # requirement is dilated by, when sharp)
    assert m.options.coverage_band_m == 2.0
    lost = [sum(g.length_m - g.covered_length_m for g in p.segments) for p in (sharp, rounded)]
    assert lost[0] == pytest.approx(8 * (7.0 / T30 + 0.5), abs=1.0)  # all of the 30 deg ramp
    assert lost[1] > lost[0] + 8 * 10.0  # 14 m more per end measured


def test_coverage_band_counts_only_what_is_flown_above_it() -> None:
    # 5 m lift at the maneuver start, 30 deg climb: with a 2 m band only the ramp above 22 m
    # is lost, (5 - 2) / tan 30 = 5.196 m instead of 8.660 m.
    s = np.linspace(0.0, 300.0, 601)
    r = np.where(s <= 100.0, 25.0, 20.0)
    res = lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30, coverage_band_m=2.0)
    assert res.lost_exit_m == pytest.approx(3.0 / T30, abs=1e-9)
    assert res.lost_entry_m == 0.0
    # with the pull-up arcs the S is mostly above 22 m: lost = its length where z > 22 m
    rnd = lift_connection(
        100.0, s, r, 100.0, 20.0, DEG30, DEG30, pull_up_radius_m=60.0, coverage_band_m=2.0
    )
    u = np.linspace(0.0, 100.0, 2001)
    z = np.interp(u, rnd.s_m, rnd.z_m)
    assert rnd.lost_exit_m == pytest.approx(np.count_nonzero(z[:-1] > 22.0) * 0.05, abs=0.1)
    assert 3.0 / T30 < rnd.lost_exit_m < math.sqrt(4 * 60 * 5 - 25)
    with pytest.raises(ValueError, match="coverage_band_m"):
        lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30, coverage_band_m=-1.0)


def test_scenario_coverage_band_defaults_to_the_evaluation_band() -> None:
    from sim.scenario import parse_scenario
    from sim.studies.wind import scenario_text

    text = scenario_text(0.0, 0.0, "still")
    assert parse_scenario(text, source="<t>").mission.options.coverage_band_m == 2.0
    text2 = text + "evaluation: {altitude_band_m: 3}\n"
    assert parse_scenario(text2, source="<t>").mission.options.coverage_band_m == 3.0
    text3 = text.replace("planner: {", "planner: {coverage_band_m: 0, ")
    assert parse_scenario(text3, source="<t>").mission.options.coverage_band_m == 0.0


def test_coverage_slopes_count_a_steep_climb_as_lost_below_the_band() -> None:
    # 5 m lift at 30 deg with a 10 m band: the whole ramp stays inside the band, but it pitches
    # the camera 30 deg (> 15 deg): lost all the same, 5 / tan 30 = 8.660 m.
    s = np.linspace(0.0, 300.0, 601)
    r = np.where(s <= 100.0, 25.0, 20.0)
    steep = (math.tan(math.radians(15.0)), math.tan(math.radians(15.0)))
    res = lift_connection(
        100.0, s, r, 100.0, 20.0, DEG30, DEG30, coverage_band_m=10.0, coverage_slopes=steep
    )
    assert res.lost_exit_m == pytest.approx(5.0 / T30, abs=1e-9)
    res2 = lift_connection(100.0, s, r, 100.0, 20.0, DEG30, DEG30, coverage_band_m=10.0)
    assert res2.lost_exit_m == 0.0


def test_mission_coverage_slopes_take_the_cruise_pitch() -> None:
    from sim.scenario import parse_scenario
    from sim.studies.wind import scenario_text

    m = parse_scenario(scenario_text(0.0, 0.0, "still"), source="<t>").mission
    up, down = m.coverage_slopes()
    assert math.degrees(math.atan(up)) == pytest.approx(15.0 - 2.25)
    assert math.degrees(math.atan(down)) == pytest.approx(15.0 + 2.25)
    text = scenario_text(0.0, 0.0, "still").replace(
        "planner: {", "planner: {coverage_max_tilt_deg: 0, "
    )
    assert parse_scenario(text, source="<t>").mission.coverage_slopes() is None


def test_shifted_max_window_and_loop_agree() -> None:
    import planner.curves.lift as lift

    rng = np.random.default_rng(3)
    f = rng.uniform(0.0, 10.0, 500)
    for offs in (np.arange(-7, 12), np.arange(12, -7, -1), np.arange(3, 9), np.arange(-9, -2)):
        add = rng.uniform(-1.0, 0.0, offs.size)
        window = lift.shifted_max(f, offs, add)
        loop = lift.shifted_max(f, offs, add, window_budget=0)
        np.testing.assert_array_equal(window, loop)
        i = 250  # against the definition
        ks = [k for k in offs if 0 <= i + k < f.size]
        assert window[i] == max(f[i + k] + add[list(offs).index(k)] for k in ks)
    with pytest.raises(ValueError, match="consecutive"):
        lift.shifted_max(f, np.array([0, 2]), np.zeros(2))
