"""Absurd but well-formed numbers (issue 24): each of the crashes the adversarial pass found
(StopIteration, OverflowError, MemoryError, a solve that never ends, Infinity in plan.json) is
now exit 2 with one line naming the key, its line and the reason of the bound, before
anything is planned or allocated (sim.scenario.bounds).

The physical ranges are never lifted; the work estimate (passes, samples, raster cells,
photos) is, with SKYSWEEP_NO_WORK_LIMITS=1.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sim.cli import main
from sim.errors import ScenarioError
from sim.scenario import parse_scenario
from sim.scenario.bounds import WORK_LIMITS_ENV

BASE = """\
name: small
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area:
  polygon: [[0, 0], [300, 0], [300, 300], [0, 300]]
coverage_altitude_m: 20
camera: {swath_m: 30}
planner: {direction: 0, runs: 1}
"""

# name -> (text replaced, replacement, "line: key: message" expected after the file name)
CASES = {
    "radius_1e308": (
        "turn_radius_m: 40,",
        "turn_radius_m: 1e308,",
        "2: aircraft.turn_radius_m: must be at most 2000 m, got 1e+308 (a fixed-wing survey "
        "aircraft turns within 2 km)",
    ),
    "swath_1mm": (
        "swath_m: 30}",
        "swath_m: 0.001}",
        "6: camera.swath_m: must be at least 0.1 m, got 0.001 (a swath between 10 cm and 10 km)",
    ),
    "sample_step_1e-9": (
        "runs: 1}",
        "runs: 1, sample_step_m: 1.0e-9}",
        "7: planner.sample_step_m: must be at least 0.01 m, got 1e-09 (the planner samples "
        "between 1 cm and 50 m)",
    ),
    "raster_1mm": (
        "swath_m: 30}",
        "swath_m: 30}\nevaluation: {resolution_m: 0.001}",
        "7: evaluation.resolution_m: must be at least 0.01 m, got 0.001 (the coverage "
        "raster's cells are between 1 cm and 100 m)",
    ),
    "trigger_1us": (
        "swath_m: 30}",
        "swath_m: 30, trigger_interval_s: 1.0e-6}",
        "6: camera.trigger_interval_s: must be at least 0.05 s, got 1e-06 (a camera fires at "
        "most 20 times a second)",
    ),
    "runs_1e9": (
        "runs: 1}",
        "runs: 1000000000}",
        "7: planner.runs: must be at most 1000, got 1e+09 (each run is a full solve of the tour)",
    ),
    "penalty_k_1e308": (
        "runs: 1}",
        "runs: 1, penalty_k: 1e308}",
        "7: planner.penalty_k: must be at most 1e+06, got 1e+308 (an exchange rate beyond a "
        "million metres per metre left uncovered is no trade-off, and the costs lose their "
        "precision)",
    ),
    "wind_12": (
        "swath_m: 30}",
        "swath_m: 30}\nwind: {speed_mps: 12}",
        "7: wind.speed_mps: 12 m/s is more than 65 % of the cruise airspeed 17 m/s "
        "(aircraft.cruise_airspeed_mps): the planner's turns in so strong a wind are not "
        "flyable",
    ),
    "wind_16.99": (
        "swath_m: 30}",
        "swath_m: 30}\nwind: {speed_mps: 16.99}",
        "7: wind.speed_mps: 16.99 m/s is more than 65 % of the cruise airspeed 17 m/s "
        "(aircraft.cruise_airspeed_mps): the planner's turns in so strong a wind are not "
        "flyable",
    ),
    "planner_wind_12": (
        "runs: 1}",
        "runs: 1, wind: {speed_mps: 12}}",
        "7: planner.wind.speed_mps: 12 m/s is more than 65 % of the cruise airspeed 17 m/s "
        "(aircraft.cruise_airspeed_mps): the planner's turns in so strong a wind are not "
        "flyable",
    ),
    "run_in_1e308": (
        "runs: 1}",
        "runs: 1, run_in_m: 1e308}",
        "7: planner.run_in_m: must be at most 2000 m, got 1e+308 (a straight beyond 2 km "
        "before each pass is no run-in)",
    ),
    "clearance_1e308": (
        "swath_m: 30}",
        "swath_m: 30}\nclearance: {horizontal_m: 1e308}",
        "7: clearance.horizontal_m: must be at most 1000 m, got 1e+308 (a clearance beyond "
        "1 km leaves no field to cover)",
    ),
    "pull_up_1e308": (
        "max_dive_deg: 30}",
        "max_dive_deg: 30, pull_up_radius_m: 1e308}",
        "2: aircraft.pull_up_radius_m: must be at most 5000 m, got 1e+308 (a pull-up wider "
        "than 5 km never reaches its climb)",
    ),
    "headland_margin_1e308": (
        "runs: 1}",
        "runs: 1, headland_margin_m: 1e308}",
        "7: planner.headland_margin_m: must be at most 1000 m, got 1e+308 (a headland beyond "
        "1 km leaves no field to cover)",
    ),
    "altitude_1e308": (
        "coverage_altitude_m: 20",
        "coverage_altitude_m: 1e308",
        "5: coverage_altitude_m: must be at most 5000 m, got 1e+308 (a survey camera is flown "
        "below 5 km)",
    ),
    "airspeed_1e308": (
        "max_dive_deg: 30}",
        "max_dive_deg: 30, cruise_airspeed_mps: 1e308}",
        "2: aircraft.cruise_airspeed_mps: must be at most 100 m/s, got 1e+308 (a survey "
        "aircraft flies below 100 m/s)",
    ),
}


@pytest.mark.parametrize("command", ["plan", "run"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_an_absurd_number_exits_2_with_one_line_and_its_reason(
    case: str, command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old, new, expected = CASES[case]
    assert old in BASE
    path = tmp_path / "s.yaml"
    path.write_text(BASE.replace(old, new, 1))
    out = tmp_path / "out"
    rc = main([command, str(path), "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err == f"skysweep: error: {path}:{expected}\n"
    assert not out.exists()


def test_the_base_scenario_and_a_wind_below_the_bound_load(tmp_path: Path) -> None:
    parse_scenario(BASE)
    scn = parse_scenario(BASE.replace("swath_m: 30}", "swath_m: 30}\nwind: {speed_mps: 11}"))
    assert scn.wind.speed_mps == 11.0


def _field(side_m: float, extra: str = "") -> str:
    s = side_m
    square = f"[[0, 0], [{s}, 0], [{s}, {s}], [0, {s}]]"
    return BASE.replace("[[0, 0], [300, 0], [300, 300], [0, 300]]", square) + extra


WORK = {
    "passes": (
        _field(30_000).replace("swath_m: 30}", "swath_m: 5}"),
        "6: camera.swath_m: a swath of 5 m across a field of 4.243e+04 m is about 8.49e+03 "
        "passes, more than the limit of 5000",
    ),
    "samples": (
        _field(10_000).replace("runs: 1}", "runs: 1, sample_step_m: 0.01}"),
        "7: planner.sample_step_m: a tour of about 3.39e+06 m sampled every 0.01 m is "
        "3.39e+08 samples, more than the limit of 20000000",
    ),
    "raster_cells": (
        _field(20_000, "evaluation: {resolution_m: 0.5}\n"),
        "8: evaluation.resolution_m: a field of 2e+04 m x 2e+04 m at 0.5 m cells is 1.6e+09 "
        "raster cells, more than the limit of 50000000",
    ),
}


@pytest.mark.parametrize("what", sorted(WORK))
def test_work_over_the_limits_is_refused_before_planning_unless_lifted(
    what: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    text, expected = WORK[what]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    assert str(info.value) == (f"<string>:{expected}; set {WORK_LIMITS_ENV}=1 to lift the limit")
    monkeypatch.setenv(WORK_LIMITS_ENV, "1")
    parse_scenario(text)  # loads (planning it would take the memory and time it says)
