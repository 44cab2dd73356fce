"""The turns' offsets a mission learns from its own flights (sim.mission_mode.next_offsets,
fly_learned): the learning rule against hand-computed cases, and the loop on a small field."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from planner.curves.trajectory import Primitive, Trajectory
from sim import mission_mode as mm
from sim.export_waypoints import TurnOffsets
from sim.log.plan_io import plan_to_dict
from sim.mission_export import nav_params_for
from sim.pipeline import make_plan, plan_json_extras
from sim.scenario import load_scenario

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def u_turn() -> Trajectory:
    """A 100 m pass east, a 40 m left U-turn (maneuver), a 100 m pass west, at 30 m."""
    a = Primitive(0.0, 0.0, 0.0, 100.0, 0.0, "cover", 0)
    b = Primitive(100.0, 0.0, 0.0, math.pi * 40.0, 1.0 / 40.0, "maneuver", 0)
    c = Primitive(100.0, 80.0, math.pi, 100.0, 0.0, "cover", 1)
    total = a.length_m + b.length_m + c.length_m
    return Trajectory((a, b, c), np.array([0.0, total]), np.array([30.0, 30.0]))


def test_the_offsets_take_half_the_error_ahead_off_in_the_maneuvers_only():
    traj = u_turn()
    s = np.arange(0.0, traj.length_m, 0.5)
    # the flight strays 2 m to the left of the whole tour (outside the left turn: -2 m wanted)
    log = SimpleNamespace(along_track_m=s, xtrack_m=np.full(s.shape, 2.0))
    off = mm.next_offsets(traj, log, None)
    inside = (off.s_m > 100.0 + 1e-6) & (off.s_m < 100.0 + math.pi * 40.0 - 1e-6)
    assert np.allclose(off.left_m[inside], -mm.LEARN_GAIN * 2.0)
    assert np.allclose(off.left_m[~inside], 0.0)  # the passes and their ends stay
    # the error is read LEARN_AHEAD_M further on: a stray only on the second pass reaches
    # the last LEARN_AHEAD_M of the turn
    log2 = SimpleNamespace(along_track_m=s, xtrack_m=np.where(s > 100.0 + math.pi * 40.0, 4.0, 0.0))
    off2 = mm.next_offsets(traj, log2, None)
    end = 100.0 + math.pi * 40.0
    late = inside & (off2.s_m > end - mm.LEARN_AHEAD_M + 0.5)
    early = inside & (off2.s_m < end - mm.LEARN_AHEAD_M - 0.5)
    assert np.allclose(off2.left_m[late], -2.0) and np.allclose(off2.left_m[early], 0.0)
    # repeated, the offsets add up and stop at LEARN_MAX_OFFSET_M
    for _ in range(10):
        off = mm.next_offsets(traj, log, off)
    assert np.allclose(off.left_m[inside], -mm.LEARN_MAX_OFFSET_M)


def test_learning_keeps_the_best_flight_and_leaves_its_mission_on_disk(tmp_path: Path):
    scn = load_scenario("scenarios/regression/calm.yaml")
    nav = nav_params_for(scn)
    scn_m = mm.mission_scenario(scn, nav)
    p = make_plan(scn_m)
    doc = plan_to_dict(p, **plan_json_extras(scn_m))
    got = mm.fly_learned(scn_m, p, doc, tmp_path, nav, flights=2, progress=False)
    assert [h["flight"] for h in got.history] == [0, 1, 2]
    assert all(h["status"] == "completed" for h in got.history)
    first, kept = got.history[0], got.history[got.chosen]
    assert kept["xtrack_max_m"] == min(h["xtrack_max_m"] for h in got.history)
    assert kept["xtrack_max_m"] < first["xtrack_max_m"]  # learning helped here
    assert first["max_offset_m"] == 0.0 and got.history[1]["max_offset_m"] > 0.5
    # the file left behind is the kept flight's mission: export it again with its offsets
    on_disk = json.loads((tmp_path / "mission.plan").read_text())
    again = tmp_path / "again"
    again.mkdir()
    mm.export_mission_files(scn_m, p, doc, again, nav, got.offsets, quiet=True)
    assert json.loads((again / "mission.plan").read_text()) == on_disk
    assert got.chosen > 0 and isinstance(got.offsets, TurnOffsets)
    assert got.offsets.max_abs_m == pytest.approx(kept["max_offset_m"], abs=1e-3)


def test_the_report_lists_the_learning_flights_and_the_one_kept():
    from sim.report.mission_report import comparison_markdown

    flights = [
        {"flight": 0, "xtrack_max_m": 5.9},
        {"flight": 1, "xtrack_max_m": 3.3},
        {"flight": 2, "xtrack_max_m": 3.6},
    ]
    md = comparison_markdown({"mission": {"learning": {"flights": flights, "chosen": 1}}})
    assert "5.9 m, 3.3 m (kept), 3.6 m" in md
    assert "Learned turns" not in comparison_markdown({"mission": {}})


def test_learn_flights_on_the_command_line(tmp_path: Path, capsys) -> None:
    from sim.cli import main

    out = tmp_path / "o"
    assert (
        main(["run", "scenarios/regression/calm.yaml", "--learn-flights", "1", "-o", str(out)]) == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--learn-flights" in err and "--mode mission" in err
    args = ["run", "scenarios/regression/calm.yaml", "--mode", "mission", "-q"]
    assert main([*args, "--learn-flights", "0", "-o", str(out)]) == 0
    learning = json.loads((out / "metrics.json").read_text())["mission"]["learning"]
    assert [f["flight"] for f in learning["flights"]] == [0] and learning["chosen"] == 0
    with pytest.raises(SystemExit) as e:
        main([*args, "--learn-flights", "11", "-o", str(tmp_path / "p")])
    assert e.value.code == 2
    assert "from 0 to 10" in capsys.readouterr().err


def test_the_mission_plans_dubins_turns_in_a_planning_wind_and_keeps_continuous_in_calm():
    """mission_scenario: `turns: auto` with a planning wind is planned as Dubins trochoids for
    ArduPlane (module docstring: measured better there); calm air keeps auto (continuous), and a
    scenario that names its turns keeps them."""
    calm = load_scenario("scenarios/demo.yaml")
    windy = load_scenario("scenarios/demo-crosswind.yaml")
    assert calm.mission.options.turns == windy.mission.options.turns == "auto"
    got = {
        name: mm.mission_scenario(s, nav_params_for(s)).mission.options.turns
        for name, s in (("calm", calm), ("windy", windy))
    }
    assert got == {"calm": "auto", "windy": "dubins"}
    assert make_plan(mm.mission_scenario(calm, nav_params_for(calm))).mission.options.turns == (
        "continuous"
    )
    pinned = dataclasses.replace(
        windy,
        mission=dataclasses.replace(
            windy.mission,
            options=dataclasses.replace(windy.mission.options, turns="continuous"),
        ),
    )
    assert mm.mission_scenario(pinned, nav_params_for(pinned)).mission.options.turns == (
        "continuous"
    )
