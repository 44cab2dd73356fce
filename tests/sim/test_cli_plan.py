"""`skysweep plan`: outputs, determinism and bad input (exit 2, one line, nothing written)."""

import itertools
import json
import math

import pytest

from sim.cli import main
from sim.log.plan_io import read_plan_json, trajectory_from_dict

DEMO = "scenarios/demo.yaml"


def test_plan_writes_documented_json_and_png(tmp_path, capsys):
    assert main(["plan", DEMO, "-o", str(tmp_path)]) == 0
    doc = read_plan_json(tmp_path / "plan.json")
    assert doc["schema"] == "skysweep.plan/1"
    assert len(doc["segments"]) == 17
    assert len(doc["maneuvers"]) == 17
    assert doc["direction_deg"] in (0.0, 90.0)
    pts = doc["trajectory"]
    gaps = [math.dist(a, b) for a, b in itertools.pairwise(pts)]
    assert max(gaps) <= 1.0 + 1e-3
    assert math.dist(pts[0], pts[-1]) < 1e-3  # closed tour
    traj = trajectory_from_dict(doc)
    assert traj.length_m == pytest.approx(doc["length_2d_m"], abs=1e-3)
    assert (tmp_path / "plan.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "17 segments" in capsys.readouterr().out


def test_same_scenario_gives_byte_identical_plan(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["plan", DEMO, "-o", str(a)]) == 0
    assert main(["plan", DEMO, "-o", str(b)]) == 0
    assert (a / "plan.json").read_bytes() == (b / "plan.json").read_bytes()


@pytest.mark.parametrize(
    ("polygon", "needle"),
    [
        ("[[0, 0], [500, 0]]", "at least 3"),
        ("[[0, 0], [500, 500], [500, 0], [0, 500]]", "crosses or touches itself"),
        ("[[0, 0], [10, 0], [10, 10], [0, 10]]", "wider than the field"),
    ],
)
def test_bad_field_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, polygon, needle):
    text = open(DEMO).read()
    start = text.index("polygon:")
    end = text.index("\n", start)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text[:start] + f"polygon: {polygon}" + text[end:])
    out = tmp_path / "out"
    assert main(["plan", str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert needle in err.lower()
    assert "bad.yaml:" in err
    assert not out.exists()


def test_plan_json_is_valid_json_with_rounded_numbers(tmp_path):
    assert main(["plan", DEMO, "-o", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "plan.json").read_text())
    assert all(len(p) == 3 for p in doc["trajectory"])
    # the demo flies the X8: its 60 m pull-up radius and the camera's 2 m band are recorded
    assert doc["pull_up_radius_m"] == 60.0 and doc["coverage_band_m"] == 2.0


def test_tour_longer_than_a_plan_may_hold_is_refused_before_writing(tmp_path, capsys, monkeypatch):
    """`fly` and `export` refuse a plan.json whose track exceeds plan_strict.MAX_TRACK_M; `plan`
    refuses to write one (the demo's 12.3 km tour against a limit lowered to 10 km)."""
    from sim.log import plan_strict

    monkeypatch.setattr(plan_strict, "MAX_TRACK_M", 10_000.0)
    out = tmp_path / "out"
    assert main(["plan", DEMO, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith("skysweep: error: scenarios/demo.yaml: the planned tour is a track of")
    assert "track of 12.3" in err
    assert "more than the limit of 10 km" in err
    assert not (out / "plan.json").exists()
    monkeypatch.setattr(plan_strict, "MAX_TRACK_M", 12_400.0)  # the demo's tour fits
    assert main(["plan", DEMO, "-o", str(out)]) == 0
    assert (out / "plan.json").exists()
