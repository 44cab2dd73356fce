"""Bad input through the real CLI: every malformed scenario gives exit 2, one line naming the
problem and where (`file:line: key: problem`), no traceback, and nothing in the output folder.

The fixtures are files: tests/sim/bad_inputs/ (this table's own) and tests/sim/bad_scenarios/
(the loader's, reused). A 10,000-vertex field is generated here. Clockwise and
counter-clockwise rings both load and plan the same tour.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sim.cli import main
from sim.studies.reliability import read_bad_input_table

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent

# tests/sim/bad_input_messages.tsv: fixture -> the message the program must give ({repo} is the
# repository folder); sim.studies.reliability prints the same table with the real messages.
CLI_TABLE = read_bad_input_table(HERE / "bad_input_messages.tsv")


def _plan(path: Path, out: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    rc = main(["plan", str(path), "-o", str(out)])
    return rc, capsys.readouterr().err


def test_the_table_has_every_fixture_and_at_least_30() -> None:
    files = {f"{d}/{p.name}" for d in ("bad_inputs", "bad_scenarios") for p in (HERE / d).iterdir()}
    assert files == set(CLI_TABLE)
    assert len(CLI_TABLE) >= 30


@pytest.mark.parametrize("fixture", sorted(CLI_TABLE))
def test_bad_input_exits_2_one_line_nothing_written(
    fixture: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = HERE / fixture
    out = tmp_path / "out"
    rc, err = _plan(path, out, capsys)
    assert rc == 2
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    expected = CLI_TABLE[fixture].format(repo=REPO)
    assert err == f"skysweep: error: {path}:{expected}\n"
    assert not out.exists()


def test_an_existing_output_folder_is_left_as_it_was(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    rc, _ = _plan(HERE / "bad_scenarios" / "nan_value.yaml", out, capsys)
    assert rc == 2
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def _square(vertices: str) -> str:
    return (
        "aircraft: {model: x8}\n"
        f"area:\n  polygon: {vertices}\n"
        "coverage_altitude_m: 20\ncamera: {swath_m: 30}\nplanner: {direction: 0, runs: 1}\n"
    )


def test_a_10000_vertex_field_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    n = 10_000
    pts = [
        [
            round(200 * math.cos(2 * math.pi * i / n), 6),
            round(200 * math.sin(2 * math.pi * i / n), 6),
        ]
        for i in range(n)
    ]
    f = tmp_path / "many.yaml"
    f.write_text(_square(json.dumps(pts)))
    rc, err = _plan(f, tmp_path / "out", capsys)
    assert rc == 2
    assert err == (
        f"skysweep: error: {f}:3: area.polygon: 10000 vertices is more than the limit of 5000\n"
    )
    assert not (tmp_path / "out").exists()


def test_clockwise_and_counter_clockwise_rings_both_load_and_plan_alike(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    docs = {}
    for name, ring in (
        ("ccw", "[[0, 0], [300, 0], [300, 140], [0, 140]]"),
        ("cw", "[[0, 140], [300, 140], [300, 0], [0, 0]]"),
    ):
        f = tmp_path / f"{name}.yaml"
        f.write_text(_square(ring))
        assert main(["plan", str(f), "-o", str(tmp_path / name)]) == 0
        docs[name] = json.loads((tmp_path / name / "plan.json").read_text())
    capsys.readouterr()
    a, b = docs["ccw"], docs["cw"]
    assert len(a["segments"]) == len(b["segments"]) == 5
    assert a["length_m"] == pytest.approx(b["length_m"], abs=1e-3)


def test_aircraft_is_found_from_any_working_folder(tmp_path: Path) -> None:
    # aircraft.model resolves against the repository's aircraft/ folder, not the cwd
    f = tmp_path / "s.yaml"
    f.write_text(_square("[[0, 0], [300, 0], [300, 140], [0, 140]]"))
    cwd = os.getcwd()
    try:
        os.chdir(tmp_path)
        from sim.scenario import load_scenario

        scn = load_scenario("s.yaml")
    finally:
        os.chdir(cwd)
    assert scn.aircraft_dir == (REPO / "aircraft" / "x8").resolve()


@pytest.mark.parametrize(
    "fixture",
    ["bad_scenarios/binary.yaml", "bad_inputs/unit_in_value.yaml", "bad_scenarios/empty.yaml"],
)
def test_bad_input_in_a_real_process(fixture: str, tmp_path: Path) -> None:
    path = HERE / fixture
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "sim.cli", "plan", str(path), "-o", str(out)],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr == f"skysweep: error: {path}:{CLI_TABLE[fixture].format(repo=REPO)}\n"
    assert not out.exists()
