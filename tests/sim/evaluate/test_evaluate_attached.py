"""`skysweep evaluate LOG` with the scenario attached to the MCAP (issue 23): no --scenario
needed, a --scenario of another sha256 refused (exit 2, one line naming both) unless --force,
an attached scenario's relative files found next to its recorded path."""

import os
import shutil
from pathlib import Path

import numpy as np

from sim.cli import main
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
from sim.log.mcap.flight import write_flight_mcap
from sim.pipeline import scenario_digest, write_flight_log
from sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[3]
SCN_TEXT = """\
name: small
seed: 1
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area:
  polygon: [[0, 0], [200, 0], [200, 60], [0, 60]]
coverage_altitude_m: 20
camera: {swath_m: 30, trigger_distance_m: 5}
wind: {speed_mps: 0, turbulence: none}
"""


def straight_log() -> FlightLog:
    t = np.arange(0.0, 15.0, 0.05)
    n = t.size
    cols = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    cols.update(x_m=-50.0 + 20.0 * t, y_m=np.full(n, 30.0), z_m=np.full(n, 20.0))
    cols["alt_agl_m"] = cols["z_m"]
    cols["t_ns"] = np.round(t * 1e9).astype(np.int64)
    cols["primitive"] = np.zeros(n, dtype=np.int64)
    return FlightLog.from_columns(cols)


def write_scenario(folder: Path, text: str = SCN_TEXT) -> Path:
    p = folder / "small.yaml"
    p.write_text(text)
    return p


def evaluate(capsys, *args: str) -> tuple[int, str, str]:
    capsys.readouterr()
    rc = main(["evaluate", *args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_evaluates_with_the_attached_scenario_and_refuses_another(tmp_path, capsys):
    scn_path = write_scenario(tmp_path)
    scn = load_scenario(scn_path)
    log = tmp_path / "flight.mcap"
    write_flight_log(log, scn, straight_log(), None)
    rc, alone, _ = evaluate(capsys, str(log))
    assert rc == 0 and "coverage" in alone
    rc, given, _ = evaluate(capsys, str(log), "--scenario", str(scn_path))
    assert rc == 0 and given == alone
    # the scenario moved away: the attachment alone still evaluates
    scn_path.unlink()
    assert evaluate(capsys, str(log))[1] == alone

    other = tmp_path / "other"
    other.mkdir()
    other_path = write_scenario(other, SCN_TEXT.replace("name: small", "name: other"))
    rc, out, err = evaluate(capsys, str(log), "--scenario", str(other_path))
    assert rc == 2 and out == ""
    assert err.count("\n") == 1, err
    assert scenario_digest(scn) in err and scenario_digest(load_scenario(other_path)) in err
    rc, forced, _ = evaluate(capsys, str(log), "--scenario", str(other_path), "--force")
    assert rc == 0 and forced == alone  # the same field and camera


def test_a_log_without_a_scenario_is_refused_in_one_line(tmp_path, capsys):
    log = tmp_path / "bare.mcap"
    write_flight_mcap(log, straight_log())
    rc, out, err = evaluate(capsys, str(log))
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "carries no scenario" in err and "--scenario" in err


def test_attached_scenario_files_are_read_next_to_its_recorded_path(tmp_path, capsys):
    src = ROOT / "scenarios"
    for name in ("fields-pond-barn.yaml", "fields-pond-barn.geojson"):
        shutil.copy(src / name, tmp_path / name)
    scn = load_scenario(tmp_path / "fields-pond-barn.yaml")
    log = tmp_path / "flight.mcap"
    write_flight_log(log, scn, straight_log(), None)
    rc, out, _ = evaluate(capsys, str(log))
    assert rc == 0 and "coverage" in out

    # no recorded path: refused, naming the file it needs
    bare = tmp_path / "nopath.mcap"
    write_flight_mcap(bare, straight_log(), scenario_text=scn.text)
    rc, out, err = evaluate(capsys, str(bare))
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "fields-pond-barn.geojson" in err and "--scenario" in err


def test_a_log_that_is_a_fifo_or_a_folder_is_named_as_what_it_is(tmp_path, capsys):
    """Not "no such flight log file" (it is there), and a FIFO is not opened (it would block);
    with and without --scenario."""
    scn_path = write_scenario(tmp_path)
    fifo, folder = tmp_path / "pipe.tlog", tmp_path / "dir.mcap"
    os.mkfifo(fifo)
    folder.mkdir()
    for extra in ((), ("--scenario", str(scn_path))):
        rc, out, err = evaluate(capsys, str(fifo), *extra)
        assert (rc, out) == (2, "")
        assert err == f"skysweep: error: {fifo}: is a FIFO (named pipe), not a regular flight log\n"
        rc, _, err = evaluate(capsys, str(folder), *extra)
        assert err == f"skysweep: error: {folder}: is a folder, not a regular flight log\n"
        rc, _, err = evaluate(capsys, str(tmp_path / "gone.mcap"), *extra)
        assert err == f"skysweep: error: {tmp_path / 'gone.mcap'}: no such flight log file\n"


def test_a_missing_or_broken_log_is_named_without_a_scenario(tmp_path, capsys):
    rc, _, err = evaluate(capsys, str(tmp_path / "none.mcap"))
    assert rc == 2 and "no such flight log file" in err and err.count("\n") == 1
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(b"not an mcap")
    rc, _, err = evaluate(capsys, str(broken))
    assert rc == 2 and "not a readable MCAP file" in err and err.count("\n") == 1
