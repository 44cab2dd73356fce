"""reports/terrain_mission.md's verdicts and summary (sim.studies.terrain_mission) from rows."""

from __future__ import annotations

from sim.studies.terrain_mission import KINDS, render, verdict


def row(flown=0.99, err=0.3, agl=19.0, wps=100) -> dict:
    return {"status": "completed", "planned": 1.0, "flown": flown, "alt_err_rms_m": err,
            "out_of_band": 0.0, "min_agl_m": agl, "airspeed_min_mps": 15.0, "waypoints": wps,
            "band_m": 2.0}  # fmt: skip


def test_the_targets_are_issue_25s():
    assert verdict(row(), 5.0) == "coverage, altitude, clearance"
    assert verdict(row(flown=0.979), 5.0) == "altitude, clearance"  # 2.1 pp short
    assert verdict(row(err=0.51), 5.0) == "coverage, clearance"
    assert verdict(row(agl=4.9), 5.0) == "coverage, altitude"
    assert verdict(row(flown=None, err=0.6, agl=1.0), 5.0) == "none"


def test_the_summary_counts_the_scenarios_and_compares_amsl_with_home():
    rows = {k: row() for k in KINDS}
    rows["terrain"] = row(wps=60)
    results = {"a": {**rows, "clearance_v_m": 5.0}, "b": {**rows, "clearance_v_m": 5.0}}
    text = render(results, 0)
    assert "- terrain: every target met on 2 of 2 scenarios" in text
    assert "120 waypoints in all" in text
    assert "the same waypoints and the same flights on every scenario" in text
    results["b"]["amsl"] = row(wps=90)
    assert "they differ on some scenarios" in render(results, 0)
