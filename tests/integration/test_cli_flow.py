"""The user's flow end to end: run -> report, MCAP -> evaluate, plan -> export."""

import json
import shutil
from pathlib import Path

import pytest
from mcap.reader import make_reader

from sim.cli import main
from sim.log.mavlink_io import read_wpl

pytestmark = pytest.mark.jsbsim
ROOT = Path(__file__).resolve().parents[2]
SCN = str(ROOT / "scenarios/regression/calm.yaml")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert main(["run", SCN, "-o", str(out), "-q"]) == 0
    return out


FIGURES = ("plan.png", "top_view.png", "altitude.png", "errors.png")
MAPS = ("flight.geojson", "flight.kml")


def test_run_writes_every_output(run_dir):
    for name in ("plan.json", "flight.mcap", "metrics.json", "report.md"):
        assert (run_dir / name).stat().st_size > 0, name
    m = json.loads((run_dir / "metrics.json").read_text())
    for key in ("length_m", "coverage"):
        assert key in m["planned"]
    for key in ("coverage", "length_m", "xtrack_rms_m", "xtrack_max_m", "alt_err_rms_m"):
        assert m["flown"][key] is not None, key
    assert m["flown"]["status"] == "completed"
    assert abs(m["flown"]["coverage"] - m["planned"]["coverage"]) < 0.03
    # no figures unless asked: none drawn, none linked, report.md says how to draw them
    assert not [n for n in (*FIGURES, *MAPS) if (run_dir / n).exists()]
    report = (run_dir / "report.md").read_text()
    assert ".png" not in report and "`skysweep figures`" in report


def test_figures_afterwards_are_those_of_run_with_figures(run_dir, tmp_path, capsys):
    """`skysweep figures RUN_DIR` draws, from the folder, the very files `run --figures`
    writes (the same bytes: figures, map files, report.md linking the figures), and leaves
    the flight and its metrics as they were."""
    later = tmp_path / "later"
    shutil.copytree(run_dir, later)
    kept = {n: (later / n).read_bytes() for n in ("flight.mcap", "metrics.json", "plan.json")}
    assert main(["figures", str(later)]) == 0
    with_run = tmp_path / "with-run"
    assert main(["run", SCN, "-o", str(with_run), "-q", "--figures"]) == 0
    for name in (*FIGURES, *MAPS, "report.md"):
        assert (later / name).read_bytes() == (with_run / name).read_bytes(), name
    assert {n: (later / n).read_bytes() for n in kept} == kept
    report = (later / "report.md").read_text()
    assert all(f"({n})" in report for n in FIGURES[1:])
    # a later run without figures removes them (they would describe another flight)
    assert main(["run", SCN, "-o", str(with_run), "-q"]) == 0
    assert not [n for n in (*FIGURES, *MAPS) if (with_run / n).exists()]


def test_figures_of_a_folder_that_does_not_hold_the_run_are_refused(run_dir, tmp_path, capsys):
    assert main(["figures", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no flight.mcap here" in err
    moved = tmp_path / "moved"
    shutil.copytree(run_dir, moved)
    doc = json.loads((moved / "plan.json").read_text())
    doc["trajectory"][5][0] += 1.0  # not the plan the flight carries
    (moved / "plan.json").write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["figures", str(moved)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not the plan flight.mcap was flown with" in err
    assert not (moved / "top_view.png").exists()


@pytest.mark.parametrize("section", ["planned", "flown"])
def test_figures_refuse_a_metrics_json_whose_tables_are_not_objects(
    run_dir, tmp_path, capsys, section
):
    """The report's planned and flown tables come from metrics.json: a number there was an
    internal error (exit 4), and nothing is drawn."""
    moved = tmp_path / "moved"
    shutil.copytree(run_dir, moved)
    metrics = json.loads((moved / "metrics.json").read_text())
    metrics[section] = 7
    (moved / "metrics.json").write_text(json.dumps(metrics))
    capsys.readouterr()
    assert main(["figures", str(moved)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"skysweep: error: {moved / 'metrics.json'}: not a readable metrics.json "
        f"({section} is not an object)\n"
    )
    assert not (moved / "top_view.png").exists()


def test_mcap_uses_foxglove_schemas_and_evaluates_alone(run_dir, capsys):
    with open(run_dir / "flight.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    schema = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert schema.pop("/telemetry") == "skysweep.Telemetry"  # named fields, units in the names
    assert all(n.startswith("foxglove.") for n in schema.values()), schema
    assert set(schema) == {"/tf", "/gps", "/scene", "/geojson"}
    capsys.readouterr()
    assert main(["evaluate", str(run_dir / "flight.mcap"), "--scenario", SCN]) == 0
    line = capsys.readouterr().out
    flown = json.loads((run_dir / "metrics.json").read_text())["flown"]["coverage"]
    assert f"coverage {100 * flown:.2f} %" in line
    # the scenario attached to the MCAP, without --scenario: the same figures
    assert main(["evaluate", str(run_dir / "flight.mcap")]) == 0
    assert capsys.readouterr().out == line
    # another scenario: refused in one line naming both digests, unless --force
    other = str(ROOT / "scenarios/demo.yaml")
    assert main(["evaluate", str(run_dir / "flight.mcap"), "--scenario", other]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.count("sha256") == 2


def test_export_wpl_reads_back_with_pymavlink(run_dir, tmp_path):
    out = tmp_path / "m.waypoints"
    assert (
        main(
            [
                "export",
                str(run_dir / "plan.json"),
                "--format",
                "wpl",
                "-o",
                str(out),
                "--scenario",
                SCN,
            ]
        )
        == 0
    )
    mission = read_wpl(out)
    assert len(mission.items) > 10
    alts = [it.params[6] for it in mission.items if it.command == 16]
    assert max(alts) == pytest.approx(20.0, abs=1e-3)


def test_evaluate_rejects_a_log_of_another_place(run_dir, tmp_path, capsys):
    text = (
        Path(SCN)
        .read_text()
        .replace(
            "[[0, 0], [300, 0], [300, 140], [0, 140]]",
            "[[5000, 5000], [5300, 5000], [5300, 5140], [5000, 5140]]",
        )
    )
    other = tmp_path / "other.yaml"
    other.write_text(text)
    args = ["evaluate", str(run_dir / "flight.mcap"), "--scenario", str(other)]
    assert main(args) == 2
    assert "sha256" in capsys.readouterr().err
    # forced past the digest check, the field the flight never saw is still refused
    assert main([*args, "--force"]) == 2
    err = capsys.readouterr().err
    assert "overlap" in err and "\n" not in err.strip()


def test_fly_writes_a_tlog_whose_coverage_matches_the_mcap(tmp_path, capsys):
    assert main(["fly", SCN, "-o", str(tmp_path), "--tlog", "-q"]) == 0
    capsys.readouterr()
    covs = []
    for name in ("flight.mcap", "flight.tlog"):
        assert main(["evaluate", str(tmp_path / name), "--scenario", SCN]) == 0
        out = capsys.readouterr().out
        covs.append(float(out.split("coverage ")[1].split(" %")[0]))
    # MAVLink's integer lat/lon (1e-7 deg) and float32 attitude change little
    assert abs(covs[0] - covs[1]) < 0.2


def test_a_camera_on_the_passes_evaluates_at_the_stations_of_the_plan_flown(tmp_path, capsys):
    text = Path(SCN).read_text()
    assert "\ncamera: {swath_m: 30}\n" in text
    scn = tmp_path / "calm-passes.yaml"
    scn.write_text(
        text.replace("\ncamera: {swath_m: 30}\n", "\ncamera: {swath_m: 30, trigger_mode: passes}\n")
    )
    out = tmp_path / "run"
    assert main(["run", str(scn), "-o", str(out), "--tlog", "-q"]) == 0
    flown = json.loads((out / "metrics.json").read_text())["flown"]["coverage"]
    capsys.readouterr()
    # the MCAP carries the plan flown (its stations); the tlog does not: the scenario is
    # planned again, deterministically, to the same stations
    for name in ("flight.mcap", "flight.tlog"):
        assert main(["evaluate", str(out / name), "--scenario", str(scn)]) == 0
        got = float(capsys.readouterr().out.split("coverage ")[1].split(" %")[0])
        assert got == pytest.approx(100 * flown, abs=0.2 if name.endswith("tlog") else 0.005)
    # without --scenario: the attached scenario and plan, the same stations
    assert main(["evaluate", str(out / "flight.mcap")]) == 0
    line = capsys.readouterr().out
    got = float(line.split("coverage ")[1].split(" %")[0])
    assert got == pytest.approx(100 * flown, abs=0.005)
    stations = int(line.split(" frames")[0].split(" of ")[-1])
    # the same flight with the camera on its timer (another scenario: --force) takes other
    # photos (with continuous turns both cover 99.87 %: the count tells them apart)
    assert main(["evaluate", str(out / "flight.mcap"), "--scenario", SCN, "--force"]) == 0
    timer = int(capsys.readouterr().out.split(" frames")[0].split(" of ")[-1])
    assert timer != stations  # 354 photos on the timer against 357 at the stations
