"""CI regression of flown coverage: `skysweep check` against reports/baseline.json."""

import json
import shutil
from pathlib import Path

import pytest

from sim.cli import main
from sim.regression import compare

pytestmark = pytest.mark.jsbsim
ROOT = Path(__file__).resolve().parents[2]


def test_regression_scenarios_hold_the_baseline(tmp_path, capsys):
    rc = main(
        [
            "check",
            str(ROOT / "scenarios/regression"),
            "--baseline",
            str(ROOT / "reports/baseline.json"),
            "-o",
            str(tmp_path),
            "-q",
        ]
    )
    out = capsys.readouterr().out
    assert rc == 0, out
    assert out.count("ok   ") == len(list((ROOT / "scenarios/regression").glob("*.yaml")))
    # figures only where asked: a check's runs keep their data and draw nothing
    runs = [d for d in tmp_path.iterdir() if d.is_dir()]
    assert runs
    for d in runs:
        names = {f.name for f in d.iterdir()}
        assert {"plan.json", "flight.mcap", "metrics.json"} <= names, names
        assert not any(n.endswith(".png") or n == "report.md" for n in names), names


def test_check_fails_when_coverage_falls_below_the_baseline(tmp_path, capsys):
    folder = tmp_path / "reg"
    folder.mkdir()
    shutil.copy(ROOT / "scenarios/regression/calm.yaml", folder / "calm.yaml")
    base = json.loads((ROOT / "reports/baseline.json").read_text())
    base["scenarios"] = {"calm": dict(base["scenarios"]["calm"])}
    base["scenarios"]["calm"]["flown_coverage"] += 0.006  # 0.6 pp better than we fly
    bpath = tmp_path / "baseline.json"
    bpath.write_text(json.dumps(base))
    before = bpath.read_bytes()
    rc = main(["check", str(folder), "--baseline", str(bpath), "-o", str(tmp_path / "o"), "-q"])
    assert rc == 1
    assert "fell more than 0.5 pp" in capsys.readouterr().out
    assert bpath.read_bytes() == before  # only --update-baseline writes it


def test_compare_thresholds():
    m = {"flown": {"status": "completed", "reason": "", "coverage": 0.95, "xtrack_rms_m": 1.0}}
    assert compare("x", m, {"flown_coverage": 0.954, "xtrack_rms_m": 0.84}) == []
    assert len(compare("x", m, {"flown_coverage": 0.956, "xtrack_rms_m": 0.8})) == 2
    crashed = {"flown": {**m["flown"], "status": "crashed", "reason": "ground"}}
    assert compare("x", crashed, None) == ["flight crashed: ground"]
