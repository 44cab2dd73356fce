"""sim.studies.wind: the scenarios it flies, the table it writes, and one flight of its worker."""

import pytest

from sim.scenario import parse_scenario
from sim.studies.wind import render, scenario_text


def test_scenarios_plan_for_the_wind_or_not():
    aware = parse_scenario(scenario_text(5.0, 90.0, "aware"))
    still = parse_scenario(scenario_text(5.0, 90.0, "still"))
    # from 90 deg (east): the air moves west
    assert aware.mission.options.wind_enu_mps == pytest.approx((-5.0, 0.0), abs=1e-12)
    assert still.mission.options.wind_enu_mps == (0.0, 0.0)
    assert aware.wind == still.wind and aware.wind.speed_mps == 5.0
    assert len(aware.mission.obstacles) == 2
    with pytest.raises(ValueError, match="which"):
        scenario_text(5.0, 90.0, "other")


def test_the_reports_turns():
    # the default report plans continuous turns: auto with headlands never (turns over the trees)
    cc = parse_scenario(scenario_text(5.0, 90.0, "aware", "continuous")).mission.options
    assert (cc.turns, cc.headlands) == ("auto", "never")
    dub = parse_scenario(scenario_text(5.0, 90.0, "aware", "dubins")).mission.options
    assert (dub.turns, dub.headlands) == ("dubins", "auto")
    plain = parse_scenario(scenario_text(5.0, 90.0, "aware")).mission.options
    assert (plain.turns, plain.headlands) == ("auto", "auto")
    with pytest.raises(ValueError, match="turns must be one of"):
        scenario_text(5.0, 90.0, "aware", "smooth")


def test_render_summarises_worst_cases():
    rows = []
    for d, cov in ((0.0, 0.95), (90.0, 0.99)):
        for which, clear in (("aware", 3.0), ("still", -0.5)):
            rows.append(
                dict(
                    speed=5.0,
                    from_deg=d,
                    which=which,
                    status="completed",
                    planned_cov=1.0,
                    flown_cov=cov,
                    ideal_att_cov=cov + 0.02,
                    min_clear_m=clear,
                    in_volume_s=0.0 if clear > 0 else 2.5,
                    sat_s=1.5,
                    time_s=100.0,
                    xt_max_m=2.0,
                    wall_s=1.0,
                    planned_pm=0.97,
                    planned_lo=0.93,
                    planned_hi=1.0,
                    flown_pm=cov - 0.01,
                )
            )
    calm = dict(planned_cov=1.0, flown_cov=0.97, min_clear_m=4.0, sat_s=0.5, time_s=90.0)
    text = render(rows, "python -m sim.studies.wind", 10.0, calm)
    row = (
        "| 5 | 0 | aware | completed | 100.0 | 95.0 | -5.0 | +2.0 | -2.0 | 97.0 (93.0-100.0) "
        "| -3.0 | 3.0 | 1.5 | 100.0 |"
    )
    assert row in text
    assert (
        "| 5 | aware | 97.0 | -5.0 | +2.0 | -2.0 | 3.0 | 1.5 | 100.0 | 1/2 | 1/2 | 2/2 | 2/2 "
        "| 2/2 (0.0 s) |" in text
    )
    assert (
        "| 5 | still | 97.0 | -5.0 | +2.0 | -2.0 | -0.5 | 1.5 | 100.0 | 1/2 | 1/2 | 2/2 | 0/2 "
        "| 0/2 (2.5 s) |" in text
    )
    assert "flown 97.0 %" in text
    assert text.startswith("# Wind-aware planning")


@pytest.mark.jsbsim
def test_fly_one_flies_plans_and_measures(tmp_path) -> None:
    # the report's worker end to end (it once read a flight.npz the pipeline no longer writes)
    from sim.studies.wind import fly_one

    row = fly_one((5.0, 90.0, "aware", str(tmp_path)))
    assert row["status"] == "completed"
    assert 0.8 < row["planned_cov"] <= 1.0 and 0.7 < row["flown_cov"] <= 1.0
    assert row["min_clear_m"] > 0.0 and row["time_s"] > 60.0
    # the 60 m pull-up arcs keep it out of the clearance volume (6.2 m from the trees measured;
    # with sharp profile corners it spent 5.1 s inside)
    assert row["in_volume_s"] == 0.0 and row["min_clear_m"] > 5.0
    assert 0.0 <= row["sat_s"] < row["time_s"]
    # the flown frames re-evaluated with the planned attitude model (wings level, pitch = gamma +
    # cruise pitch): a different raster, within a few points of the flown one (measured 84.0 %
    # against 86.9 % flown: here the flown roll and pitch shift footprints onto the field's edge)
    assert 0.7 < row["ideal_att_cov"] <= 1.0
    assert row["ideal_att_cov"] != row["flown_cov"]
    # over the trigger phases: the planned range holds the mean, and spans more than nothing
    assert row["planned_lo"] <= row["planned_pm"] <= row["planned_hi"]
    assert row["planned_hi"] - row["planned_lo"] > 0.005
    assert 0.7 < row["flown_pm"] <= 1.0
    assert abs(row["ideal_att_cov"] - row["flown_cov"]) < 0.06
