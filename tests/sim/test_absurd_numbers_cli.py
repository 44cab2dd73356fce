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
from sim.studies.adversarial import ABSURD_BASE, ABSURD_CASES

# the table is shared with the report (reports/reliability.md, sim.studies.adversarial)
BASE = ABSURD_BASE
CASES = ABSURD_CASES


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
