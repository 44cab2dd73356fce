"""Same scenario and seed, same results: `skysweep run` twice gives a byte-identical plan.json,
identical metrics.json but for the timings, and the same flight log; a seeded sensor-noise
fault flies the same twice."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sim.cli import main
from sim.log.mcap.reading import read_flight_mcap

REPO = Path(__file__).resolve().parents[2]


def _metrics(path: Path) -> dict:
    doc = json.loads(path.read_text())
    assert set(doc["timings_s"]) >= {"plan", "fly", "evaluate"}
    del doc["timings_s"]
    return doc


def _same_log(a: Path, b: Path) -> None:
    la, lb = read_flight_mcap(a), read_flight_mcap(b)
    assert la.meta == lb.meta
    for name, col in la.columns().items():
        np.testing.assert_array_equal(col, lb.columns()[name], err_msg=name)


@pytest.mark.jsbsim
def test_run_twice_gives_identical_outputs(tmp_path: Path, capsys) -> None:
    scn = REPO / "scenarios" / "regression" / "obstacles.yaml"
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["run", str(scn), "-o", str(a), "-q"]) == 0
    assert main(["run", str(scn), "-o", str(b), "-q"]) == 0
    capsys.readouterr()
    assert (a / "plan.json").read_bytes() == (b / "plan.json").read_bytes()
    ma, mb = _metrics(a / "metrics.json"), _metrics(b / "metrics.json")
    assert ma == mb
    assert ma["flown"]["status"] == "completed"
    _same_log(a / "flight.mcap", b / "flight.mcap")


@pytest.mark.jsbsim
def test_a_seeded_sensor_fault_flies_the_same_twice(tmp_path: Path, capsys) -> None:
    scn = REPO / "scenarios" / "faults" / "gps_noise.yaml"
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["fly", str(scn), "-o", str(a), "-q"]) == 0
    assert main(["fly", str(scn), "-o", str(b), "-q"]) == 0
    capsys.readouterr()
    assert (a / "plan.json").read_bytes() == (b / "plan.json").read_bytes()
    assert json.loads((a / "metrics.json").read_text()) == json.loads(
        (b / "metrics.json").read_text()
    )
    _same_log(a / "flight.mcap", b / "flight.mcap")
