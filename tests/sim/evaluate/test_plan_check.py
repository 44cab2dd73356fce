"""The independent plan checker (sim.evaluate.plan_check): real plans pass; each deliberately
broken plan
(a tampered trajectory) is caught, with a one-line reason; the CLI refuses to write one."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import sim.pipeline
from planner.curves import dubins
from planner.curves.trajectory import Primitive, Trajectory
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.result import CoveragePlan
from sim.cli import main
from sim.evaluate.plan_check import (
    PlanCheckError,
    check_plan,
    check_trajectory,
    require_valid,
)

REPO = Path(__file__).resolve().parents[3]

TREES = (
    Obstacle(((-35.0, -60.0), (-5.0, -60.0), (-5.0, 200.0), (-35.0, 200.0)), 20.0, "west"),
    Obstacle(((305.0, -60.0), (335.0, -60.0), (335.0, 200.0), (305.0, 200.0)), 20.0, "east"),
)


def _mission(obstacles: tuple[Obstacle, ...] = TREES) -> Mission:
    return Mission(
        field_xy=((0.0, 0.0), (300.0, 0.0), (300.0, 140.0), (0.0, 140.0)),
        airframe=Airframe(40.0, math.radians(30.0), math.radians(30.0)),
        swath_m=30.0,
        coverage_alt_m=20.0,
        obstacles=obstacles,
        options=PlannerOptions(direction=0.0, runs=1),
    )


@pytest.fixture(scope="module")
def good() -> CoveragePlan:
    return plan(_mission())


def _with(p: CoveragePlan, traj: Trajectory) -> CoveragePlan:
    return dataclasses.replace(p, trajectory=traj)


def test_a_real_plan_over_obstacles_passes_with_its_figures(good: CoveragePlan) -> None:
    res = check_plan(good)
    assert res.ok, res.problems
    assert res.step_m == pytest.approx(0.1)
    assert res.n_samples > good.trajectory.length_m / 0.1
    assert res.max_curvature_1pm == pytest.approx(1 / 40)
    assert res.max_sample_curvature_1pm == pytest.approx(1 / 40, rel=1e-6)
    assert res.max_climb_rad == pytest.approx(math.radians(30.0), abs=1e-9)
    assert res.max_position_gap_m < 1e-9
    assert res.min_margin_m == pytest.approx(0.0, abs=1e-6)  # lifted exactly to the top
    assert res.min_alt_m == pytest.approx(20.0)


def test_every_regression_and_demo_plan_passes() -> None:
    from sim.scenario import load_scenario

    for f in [
        REPO / "scenarios" / "demo.yaml",
        *sorted((REPO / "scenarios/regression").glob("*.yaml")),
    ]:
        p = plan(load_scenario(f).mission)
        assert check_plan(p).ok, f


def test_a_moved_primitive_breaks_continuity(good: CoveragePlan) -> None:
    prims = list(good.trajectory.primitives)
    prims[3] = dataclasses.replace(prims[3], x0_m=prims[3].x0_m + 0.5)
    res = check_plan(_with(good, dataclasses.replace(good.trajectory, primitives=tuple(prims))))
    assert not res.ok
    assert any(q.startswith("position jumps 0.5 m between primitive") for q in res.problems)
    assert any("sampled path bends" in q for q in res.problems)  # the samples see it too


def test_a_turned_primitive_breaks_heading_continuity(good: CoveragePlan) -> None:
    prims = list(good.trajectory.primitives)
    prims[0] = dataclasses.replace(prims[0], yaw0_rad=prims[0].yaw0_rad + math.radians(3))
    res = check_plan(_with(good, dataclasses.replace(good.trajectory, primitives=tuple(prims))))
    assert any("heading jumps 3 deg" in p for p in res.problems)


def test_a_closed_tour_that_does_not_close_is_caught(good: CoveragePlan) -> None:
    assert good.trajectory.closed
    prims = list(good.trajectory.primitives)
    prims[-1] = dataclasses.replace(prims[-1], length_m=prims[-1].length_m - 1.0)
    res = check_plan(_with(good, dataclasses.replace(good.trajectory, primitives=tuple(prims))))
    assert any("position jumps" in p and f"primitive {len(prims) - 1}" in p for p in res.problems)


def test_a_too_tight_turn_is_caught_by_declared_and_sampled_curvature() -> None:
    # a consistent (continuous) path on a 25 m radius, checked against a 40 m airframe
    p = dubins.shortest_path(0, 0, 0, 0, 60, math.pi, 25.0)
    traj = p.trajectory(z_m=20.0)
    res = check_trajectory(traj, turn_radius_m=40.0, max_climb_rad=0.5, max_dive_rad=0.5)
    assert res.max_position_gap_m < 1e-9
    assert any("radius of 25 m, tighter than the turn radius 40 m" in q for q in res.problems)
    assert res.max_sample_curvature_1pm == pytest.approx(1 / 25, rel=1e-6)
    ok = check_trajectory(traj, turn_radius_m=25.0, max_climb_rad=0.5, max_dive_rad=0.5)
    assert ok.ok, ok.problems


def test_a_kink_between_lines_is_seen_in_the_samples() -> None:
    # two lines meeting at a corner whose heading jump is hidden by lying about yaw0: the
    # declared numbers are continuous, the sampled geometry is not
    a = Primitive(0.0, 0.0, 0.0, 50.0, 0.0, "cover", 0)
    b = Primitive(50.0, 0.0, 0.0, 50.0, 0.0, "cover", 1)
    kinked = Trajectory(
        (a, dataclasses.replace(b, yaw0_rad=0.3)), np.array([0, 100.0]), np.full(2, 20.0)
    )
    res = check_trajectory(kinked, turn_radius_m=40.0, max_climb_rad=0.5, max_dive_rad=0.5)
    assert any("heading jumps 17.19 deg" in q for q in res.problems)
    assert any("sampled path bends" in q for q in res.problems)


def test_too_steep_climb_and_dive_are_caught(good: CoveragePlan) -> None:
    t = good.trajectory
    z0 = np.asarray(t.alt_z_m, dtype=float)
    dz = np.diff(z0)
    slope = dz / np.diff(np.asarray(t.alt_s_m, dtype=float))
    up = int(np.argmax(slope))  # a climb over the trees, at 30 deg
    z = z0.copy()
    z[up + 1] += 0.5 * dz[up]  # 1.5 x tan(30 deg): 40.9 deg
    res = check_plan(_with(good, dataclasses.replace(t, alt_z_m=z)))
    assert any(
        q.startswith("climbs at 40.89 deg, steeper than the limit 30 deg") for q in res.problems
    )
    down = int(np.argmin(slope))
    z = z0.copy()
    z[down + 1] += 1.5 * dz[down]  # deepen the end of the descent: 2.5 x tan(30 deg) down
    res = check_plan(_with(good, dataclasses.replace(t, alt_z_m=z)))
    assert any(
        q.startswith("dives at 55.28 deg, steeper than the limit 30 deg") for q in res.problems
    )


def test_a_lowered_lift_enters_the_clearance_volume(good: CoveragePlan) -> None:
    t = good.trajectory
    z = np.minimum(np.asarray(t.alt_z_m, dtype=float), 22.0)  # 3 m short of 20 + 5
    res = check_plan(_with(good, dataclasses.replace(t, alt_z_m=z)))
    assert res.n_violating_samples > 0
    assert res.min_margin_m == pytest.approx(-3.0, abs=1e-6)
    assert any("inside the clearance volume of 'west'" in q for q in res.problems) or any(
        "inside the clearance volume of 'east'" in q for q in res.problems
    )


def test_a_path_through_an_obstacle_beside_it_is_caught() -> None:
    # a level straight line 3 m beside a tall wall: inside the 5 m horizontal clearance
    wall = Obstacle(((0.0, 3.0), (100.0, 3.0), (100.0, 10.0), (0.0, 10.0)), 50.0, "wall")
    line = Trajectory(
        (Primitive(-20, 0, 0, 140, 0, "cover", 0),), np.array([0, 140.0]), np.full(2, 20.0)
    )
    res = check_trajectory(
        line,
        turn_radius_m=40,
        max_climb_rad=0.5,
        max_dive_rad=0.5,
        obstacles=(wall,),
        clearance_h_m=5.0,
        clearance_v_m=5.0,
    )
    assert any("inside the clearance volume of 'wall'" in q for q in res.problems)
    assert res.min_margin_m == pytest.approx(-2.0, abs=1e-9)
    far = check_trajectory(
        line,
        turn_radius_m=40,
        max_climb_rad=0.5,
        max_dive_rad=0.5,
        obstacles=(wall,),
        clearance_h_m=2.5,
        clearance_v_m=5.0,
    )
    assert far.ok and far.min_margin_m == pytest.approx(0.5, abs=1e-9)


def test_a_profile_that_stops_short_or_goes_underground(good: CoveragePlan) -> None:
    t = good.trajectory
    s = np.asarray(t.alt_s_m, dtype=float).copy()
    s[-1] -= 50.0
    res = check_plan(_with(good, dataclasses.replace(t, alt_s_m=s)))
    assert any("not the whole trajectory" in q for q in res.problems)
    z = np.asarray(t.alt_z_m, dtype=float) - 30.0
    res = check_plan(_with(good, dataclasses.replace(t, alt_z_m=z)))
    assert any("at or below the ground" in q for q in res.problems)


def test_require_valid_is_a_one_line_user_error(good: CoveragePlan) -> None:
    prims = list(good.trajectory.primitives)
    prims[2] = dataclasses.replace(prims[2], curvature_1pm=1 / 20)
    bad = _with(good, dataclasses.replace(good.trajectory, primitives=tuple(prims)))
    with pytest.raises(PlanCheckError) as info:
        require_valid(bad, "x.yaml")
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith("x.yaml: the plan failed the independent check: ")
    assert "(and " in msg  # several problems, the first two shown
    assert require_valid(good).ok


def test_the_cli_refuses_to_write_a_plan_that_fails_the_check(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    real = sim.pipeline.plan

    def tampered(mission: Mission) -> CoveragePlan:
        # the thesis's trade (no coverage target): the tour climbs over the trees
        opts = dataclasses.replace(mission.options, min_coverage=0.0)
        p = real(dataclasses.replace(mission, options=opts))
        t = p.trajectory
        return _with(p, dataclasses.replace(t, alt_z_m=np.minimum(t.alt_z_m, 21.0)))

    monkeypatch.setattr(sim.pipeline, "plan", tampered)
    scn = REPO / "scenarios" / "regression" / "obstacles.yaml"
    out = tmp_path / "out"
    assert main(["plan", str(scn), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"skysweep: error: {scn}: the plan failed the independent check: ")
    assert "inside the clearance volume of 'trees" in err
    assert not out.exists()


def test_bad_arguments_are_value_errors(good: CoveragePlan) -> None:
    with pytest.raises(ValueError, match="turn_radius_m must be finite and > 0"):
        check_trajectory(good.trajectory, turn_radius_m=0, max_climb_rad=0.5, max_dive_rad=0.5)
    with pytest.raises(ValueError, match="step_m"):
        check_trajectory(
            good.trajectory, turn_radius_m=40, max_climb_rad=0.5, max_dive_rad=0.5, step_m=-1
        )


def test_a_wind_plan_is_checked_air_relative():
    """Upwind, a trochoid's ground track bends tighter than R: fine in the air frame (the
    wind-aware check passes), a violation if it were flown in still air (the plain check)."""
    import dataclasses
    import math

    from planner.mission import Airframe, Mission, PlannerOptions
    from planner.plan import plan
    from sim.evaluate.plan_check import check_plan, check_trajectory

    m = Mission(
        ((0.0, 0.0), (300.0, 0.0), (300.0, 140.0), (0.0, 140.0)),
        Airframe(40.0, math.radians(30), math.radians(30)),
        30.0,
        20.0,
        options=PlannerOptions(direction=0.0, wind_enu_mps=(0.0, -5.0)),
    )
    p = plan(m)
    assert check_plan(p).ok, check_plan(p).problems
    still = check_trajectory(
        p.trajectory,
        turn_radius_m=40.0,
        max_climb_rad=math.radians(30),
        max_dive_rad=math.radians(30),
        step_m=0.1,
    )
    assert not still.ok
    # and a wind plan whose turns were made tighter still fails in the air frame
    tight = dataclasses.replace(m, airframe=dataclasses.replace(m.airframe, turn_radius_m=60.0))
    assert not check_plan(dataclasses.replace(p, mission=tight)).ok


@pytest.mark.parametrize("block", [7, 498, 499, 500, 997])
def test_checking_in_blocks_changes_no_figure_and_no_word(good: CoveragePlan, monkeypatch, block):
    """The check samples and measures the path SAMPLE_BLOCK points at a time, so that its
    memory does not grow with every temporary a long tour needs: blocks of any size give the
    same PlanCheck, figure for figure and problem for problem (Dubins over obstacles; turns of
    continuous curvature in a wind; a broken plan's problems, positions and all; a kink seen by
    one triple of samples only, 499 to 501, on each side of a block's edge)."""
    import sim.evaluate.plan_check as pc

    a = Primitive(0.0, 0.0, 0.0, 50.0, 0.0, "cover", 0)
    b = Primitive(50.0, 0.0, 0.3, 50.0, 0.0, "cover", 1)  # a kink at sample 500
    kinked = Trajectory((a, b), np.array([0, 100.0]), np.full(2, 20.0))
    limits = {"turn_radius_m": 40.0, "max_climb_rad": 0.5, "max_dive_rad": 0.5}
    kink = check_trajectory(kinked, **limits)
    assert any("sampled path bends" in q for q in kink.problems)

    windy = plan(
        dataclasses.replace(
            _mission(),
            options=PlannerOptions(
                direction=0.0,
                runs=1,
                turns="continuous",
                headlands="never",
                wind_enu_mps=(3.0, -4.0),
            ),
        )
    )
    prims = list(good.trajectory.primitives)
    prims[5] = dataclasses.replace(prims[5], curvature_1pm=prims[5].curvature_1pm * 1.5)
    broken = _with(good, dataclasses.replace(good.trajectory, primitives=tuple(prims)))
    plans = (good, windy, broken)
    whole = [check_plan(p) for p in plans]
    assert sum(q.sharpness_1pm2 != 0.0 for q in windy.trajectory.primitives) > 10
    assert whole[2].problems and whole[0].ok and whole[1].ok, whole[1].problems
    assert max(r.n_samples for r in whole) > 10 * block
    monkeypatch.setattr(pc, "SAMPLE_BLOCK", block)
    assert [check_plan(p) for p in plans] == whole
    assert check_trajectory(kinked, **limits) == kink
