"""Continuous-curvature turns on the sim side: plan.json (writer, strict reader), the independent
check's curvature-continuity check, the path manager's clothoid projection, the L1 lead and the
waypoint export of clothoids."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.special
import shapely
from shapely.geometry import LineString

from planner.curves import ccturns
from planner.curves.trajectory import Primitive, Trajectory
from planner.mission import Airframe, CameraSpec, Mission, PlannerOptions
from planner.plan import plan
from planner.result import PlanningError
from sim.evaluate.curvature_check import clothoid_ends, clothoid_points
from sim.evaluate.plan_check import check_mission_trajectory
from sim.export_waypoints import plan_waypoints
from sim.flight.autopilot.autopilot import Autopilot
from sim.flight.autopilot.path_manager import PathManager, project_onto_primitive
from sim.flight.autopilot.x8 import X8_PARAMS
from sim.log.plan_io import plan_to_dict, trajectory_from_dict
from sim.log.plan_strict import PlanDocumentError, check_plan_document
from sim.scenario import load_scenario

SIGMA = ccturns.sharpness_1pm2(17.0, math.radians(45.0))


def _mission(turns: str, **opts) -> Mission:
    cam = CameraSpec(math.radians(79.6111), math.radians(60.0), side_overlap=0.1)
    return Mission(
        field_xy=((0.0, 0.0), (240.0, 0.0), (240.0, 150.0), (0.0, 150.0)),
        airframe=Airframe(40.0, math.radians(30.0), math.radians(30.0)),
        swath_m=cam.swath_m(20.0),
        coverage_alt_m=20.0,
        options=PlannerOptions(runs=1, time_limit_s=0.5, turns=turns, **opts),
    )


@pytest.fixture(scope="module")
def cc_plan():
    return plan(_mission("continuous"))


@pytest.fixture(scope="module")
def dubins_plan():
    return plan(_mission("dubins"))


def test_plan_json_carries_the_clothoids_and_reads_back_exactly(cc_plan, dubins_plan) -> None:
    doc = json.loads(json.dumps(plan_to_dict(cc_plan)))
    assert doc["turns"] == "continuous"
    assert all(len(p) == 8 for p in doc["primitives"])
    assert any(p[7] != 0.0 for p in doc["primitives"])
    check_plan_document(doc)
    back = trajectory_from_dict(doc)
    s = np.linspace(0.0, back.length_m, 3001)
    a, b = cc_plan.trajectory.sample_at(s), back.sample_at(s)
    assert np.max(np.hypot(a.x_m - b.x_m, a.y_m - b.y_m)) < 1e-6
    assert np.max(np.abs(a.curvature_1pm - b.curvature_1pm)) < 1e-9
    # a Dubins plan's document is as before: no `turns`, seven items per primitive
    ddoc = plan_to_dict(dubins_plan)
    assert "turns" not in ddoc and all(len(p) == 7 for p in ddoc["primitives"])


def test_plan_json_numbers_are_pythons_round_of_each(cc_plan) -> None:
    """plan.json's sampled trajectory and altitude profile, rounded in bulk: each number is
    round(v, n) of its own value (-0.0 written as 0.0), in its place."""

    def each(values, nd):
        return [0.0 if round(float(v), nd) == 0 else round(float(v), nd) for v in values]

    doc = plan_to_dict(cc_plan)
    xyz = cc_plan.trajectory.sample(1.0).xyz()
    # compared as JSON text: -0.0 == 0.0 in Python, not in the text
    assert json.dumps(doc["trajectory"]) == json.dumps([each(row, 3) for row in xyz])
    assert all(type(v) is float for row in doc["trajectory"] for v in row)
    profile = cc_plan.trajectory
    want = {"s_m": each(profile.alt_s_m, 6), "z_m": each(profile.alt_z_m, 6)}
    assert json.dumps(doc["altitude_profile"]) == json.dumps(want)


def test_strict_reader_refuses_bad_continuous_documents(cc_plan) -> None:
    doc = json.loads(json.dumps(plan_to_dict(cc_plan)))
    bad = copy.deepcopy(doc)
    bad["turns"] = "smooth"
    with pytest.raises(PlanDocumentError, match="turns: 'smooth' is not one of"):
        check_plan_document(bad)
    bad = copy.deepcopy(doc)
    bad["primitives"][3] = bad["primitives"][3][:7]
    with pytest.raises(PlanDocumentError, match=r"primitive 3: not a list of .*sharpness_1pm2"):
        check_plan_document(bad)
    bad = copy.deepcopy(doc)
    i = next(j for j, p in enumerate(bad["primitives"]) if p[7] != 0.0)
    bad["primitives"][i][7] = "steep"
    with pytest.raises(PlanDocumentError, match=f"primitive {i}: sharpness_1pm2 is 'steep'"):
        check_plan_document(bad)
    # a clothoid read as an arc would not end where the next primitive starts
    bad = copy.deepcopy(doc)
    bad["primitives"][i][7] = 0.0
    with pytest.raises(PlanDocumentError, match=f"primitive {i + 1}: starts .* from the end"):
        check_plan_document(bad)


def test_the_check_asks_continuity_of_continuous_plans_only(cc_plan, dubins_plan) -> None:
    m = cc_plan.mission
    ok = check_mission_trajectory(m, cc_plan.trajectory, 0.1)
    assert ok.ok, ok.problems
    assert ok.max_curvature_step_1pm < 1e-9
    assert 0.9 * SIGMA < ok.max_curvature_rate_1pm2 < 1.1 * SIGMA  # the ramps, sampled
    # a Dubins plan is not asked (its steps are by design) ...
    assert check_mission_trajectory(dubins_plan.mission, dubins_plan.trajectory, 0.1).ok
    # ... but fails when it claims continuous turns
    res = check_mission_trajectory(m, dubins_plan.trajectory, 0.1, turns="continuous")
    assert any(p.startswith("the curvature steps by 0.0") for p in res.problems)
    assert any("the sampled path's curvature changes at" in p for p in res.problems)
    # ramps sharper than the roll rate allows
    slow = dataclasses.replace(m.airframe, roll_rate_max_rad_s=math.radians(30.0))
    res = check_mission_trajectory(dataclasses.replace(m, airframe=slow), cc_plan.trajectory, 0.1)
    assert any("faster than the roll-rate bound" in p for p in res.problems)


@pytest.fixture(scope="module")
def windy_plans():
    w = (0.0, -8.0)  # 8 m/s from the north, across the passes
    return plan(_mission("continuous", wind_enu_mps=w)), plan(_mission("dubins", wind_enu_mps=w))


def test_in_a_wind_the_check_bounds_the_air_relative_curvature_rate(windy_plans) -> None:
    cc, dub = windy_plans
    m = cc.mission
    ok = check_mission_trajectory(m, cc.trajectory, 0.1)
    assert ok.ok, ok.problems
    assert ok.max_curvature_step_1pm < 1e-9
    assert 0.9 * SIGMA < ok.max_curvature_rate_1pm2 < 1.05 * SIGMA  # the ramps, in the air
    # on the ground the headwind halves of the turns change their curvature up to
    # (V / (V - W))^3 = 7 times faster than sigma: the still-air check would refuse them
    sharp = max(abs(p.sharpness_1pm2) for p in cc.trajectory.primitives)
    assert sharp > 3.0 * SIGMA
    still = check_mission_trajectory(
        dataclasses.replace(m, options=dataclasses.replace(m.options, wind_enu_mps=(0.0, 0.0))),
        cc.trajectory,
        0.1,
    )
    assert any("faster than the roll-rate bound" in p for p in still.problems)
    # the Dubins trochoids, claimed continuous: their curvature steps
    res = check_mission_trajectory(dub.mission, dub.trajectory, 0.1, turns="continuous")
    assert any(p.startswith("the curvature steps by 0.0") for p in res.problems)
    assert any("air-relative curvature changes at" in p for p in res.problems)
    # ramps sharper than a 30 deg/s roll rate allows, in the wind
    slow = dataclasses.replace(m.airframe, roll_rate_max_rad_s=math.radians(30.0))
    res = check_mission_trajectory(dataclasses.replace(m, airframe=slow), cc.trajectory, 0.1)
    assert any("changes the air-relative curvature at" in p for p in res.problems)


def test_the_checks_clothoid_integration_agrees_with_the_planners() -> None:
    p = Primitive(3.0, 4.0, 1.1, 20.0, -0.01, "maneuver", 0, sharpness_1pm2=2e-3)
    x, y, h = clothoid_ends(3.0, 4.0, 1.1, -0.01, 2e-3, np.array([20.0, 7.0]))
    ex, ey, eh = p.pose_at(np.array([20.0, 7.0]))
    assert np.allclose(x, ex, atol=1e-9) and np.allclose(y, ey, atol=1e-9)
    assert np.allclose(h, eh, atol=1e-15)


def _one(*values: float) -> tuple[np.ndarray, ...]:
    return tuple(np.array([v]) for v in values)


def test_the_checks_stepwise_clothoid_points_are_fresnels() -> None:
    # from a straight line (k0 = 0): x = a C(u / a), y = a S(u / a), a = sqrt(pi / sigma)
    sigma = 2e-3
    a = math.sqrt(math.pi / sigma)
    u = np.linspace(0.0, 30.0, 301)
    s_ref, c_ref = scipy.special.fresnel(u / a)
    x, y = clothoid_points(*_one(0.0, 0.0, 0.0, 0.0, sigma, 30.0), np.array([300]))
    assert x.shape == y.shape == (301,)
    assert np.max(np.abs(x - a * c_ref)) < 1e-9 and np.max(np.abs(y - a * s_ref)) < 1e-9
    # one step of 30 m: Simpson on 300 panels of 0.05 m, the same end
    x1, y1 = clothoid_points(*_one(0.0, 0.0, 0.0, 0.0, sigma, 30.0), np.array([1]))
    assert x1.shape == (2,) and (x1[0], y1[0]) == (0.0, 0.0)
    assert abs(x1[1] - a * c_ref[-1]) < 1e-9 and abs(y1[1] - a * s_ref[-1]) < 1e-9
    # 200 000 steps of 0.05 m, integrated a block of steps at a time: the same Fresnel points
    x, y = clothoid_points(*_one(0.0, 0.0, 0.0, 0.0, 1e-6, 10_000.0), np.array([200_000]))
    a6 = math.sqrt(math.pi / 1e-6)
    at = np.array([0, 1, 87_381, 87_382, 150_000, 200_000])
    s_ref, c_ref = scipy.special.fresnel(at * 0.05 / a6)
    assert np.max(np.abs(x[at] - a6 * c_ref)) < 1e-8 and np.max(np.abs(y[at] - a6 * s_ref)) < 1e-8
    # sigma = 0: the circle of curvature k0
    x, y = clothoid_points(*_one(5.0, -2.0, 0.4, 1 / 40, 0.0, 50.0), np.array([7]))
    uc = np.linspace(0.0, 50.0, 8)
    assert np.allclose(x, 5.0 + 40.0 * (np.sin(0.4 + uc / 40) - math.sin(0.4)), atol=1e-9)
    assert np.allclose(y, -2.0 - 40.0 * (np.cos(0.4 + uc / 40) - math.cos(0.4)), atol=1e-9)


def test_the_checks_stepwise_clothoid_points_are_its_pointwise_integrals() -> None:
    x0, y0 = np.array([3.0, -100.0, 0.5]), np.array([4.0, 20.0, 0.0])
    p0, k0 = np.array([1.1, -2.0, 3.0]), np.array([-0.01, 0.025, 0.0])
    sigma, length = np.array([2e-3, -1.5e-3, 4e-4]), np.array([20.0, 16.7, 0.9])
    n = np.array([200, 167, 3])
    x, y = clothoid_points(x0, y0, p0, k0, sigma, length, n)
    assert x.shape == (int(np.sum(n + 1)),)
    start = np.cumsum(n + 1) - (n + 1)
    assert np.array_equal(x[start], x0) and np.array_equal(y[start], y0)
    for i in range(3):
        u = np.linspace(0.0, length[i], n[i] + 1)
        ex, ey, _ = clothoid_ends(x0[i], y0[i], p0[i], k0[i], sigma[i], u)
        got = slice(start[i], start[i] + n[i] + 1)
        assert np.max(np.abs(x[got] - ex)) < 1e-10 and np.max(np.abs(y[got] - ey)) < 1e-10
    with pytest.raises(ValueError, match="at least one step"):
        clothoid_points(x0, y0, p0, k0, sigma, length, np.array([2, 0, 1]))


def test_path_manager_projects_onto_a_clothoid() -> None:
    p = Primitive(0.0, 0.0, 0.3, 16.0, 0.0, "maneuver", 0, sharpness_1pm2=SIGMA)
    for s_true, lat in ((0.0, 1.5), (6.0, -2.0), (15.0, 3.0), (18.0, 0.5), (-2.0, -1.0)):
        x, y, h = p.pose_at(s_true)
        px, py = float(x) - lat * math.sin(h), float(y) + lat * math.cos(h)
        s_loc, xt = project_onto_primitive(p, px, py, s_guess_m=max(s_true - 3.0, 0.0))
        assert s_loc == pytest.approx(s_true, abs=1e-6)
        assert xt == pytest.approx(lat, abs=1e-6)
    arc = Primitive(*p.end_pose(), 30.0, SIGMA * 16.0, "maneuver", 0)
    pm = PathManager(Trajectory((p, arc), np.array([0.0, 46.0]), np.array([20.0, 20.0])))
    for s in (2.0, 8.0, 14.0, 20.0):
        assert pm.curvature_at(s) == pytest.approx(min(s, 16.0) * SIGMA)
        x, y, _ = pm.pose_at(s)
        pt = pm.update(x, y)
        assert pt.s_m == pytest.approx(s, abs=1e-6) and abs(pt.xtrack_m) < 1e-6
        assert pt.curvature_1pm == pytest.approx(min(s, 16.0) * SIGMA)


def test_on_ramps_the_feed_forward_leads_less_and_the_integral_expects_less_lag(
    cc_plan, dubins_plan
) -> None:
    ramps = Autopilot(X8_PARAMS, cc_plan.trajectory).l1.params
    steps = Autopilot(X8_PARAMS, dubins_plan.trajectory).l1.params
    assert (ramps.ff_lead_s, ramps.accel_model_tau_s) == (0.3, 0.1)
    assert (steps.ff_lead_s, steps.accel_model_tau_s) == (0.9, 0.5)


@pytest.mark.parametrize("dev", [0.1, 0.5, 2.0])
def test_waypoints_chord_the_clothoids_within_the_deviation(cc_plan, dev) -> None:
    doc = json.loads(json.dumps(plan_to_dict(cc_plan)))
    wp = plan_waypoints(doc, max_deviation_m=dev)
    smp = trajectory_from_dict(doc).sample(0.05)
    line = LineString(np.column_stack([wp.x_m, wp.y_m]))
    d = float(shapely.distance(shapely.points(smp.x_m, smp.y_m), line).max())
    assert d <= dev + 1e-6
    # the ramps are chorded with their arcs, not left as one straight leg
    assert d > 0.3 * dev


def test_auto_turns_are_continuous_where_planned_and_dubins_elsewhere(cc_plan) -> None:
    auto = plan(_mission("auto"))
    assert auto.mission.options.turns == "continuous"
    assert auto.length_m == pytest.approx(cc_plan.length_m, abs=1e-6)
    assert any(p.sharpness_1pm2 != 0.0 for p in auto.trajectory.primitives)
    # in a planning wind too (planner.curves.cc_trochoid); the reference method stays Dubins
    windy = plan(_mission("auto", wind_enu_mps=(3.0, 0.0)))
    assert windy.mission.options.turns == "continuous"
    assert any(p.sharpness_1pm2 != 0.0 for p in windy.trajectory.primitives)
    ref = plan(_mission("auto", wind_enu_mps=(3.0, 0.0), method="reference"))
    assert ref.mission.options.turns == "dubins"


def test_continuous_turns_refuse_what_they_do_not_plan_yet() -> None:
    with pytest.raises(PlanningError, match="not planned by the reference method"):
        plan(_mission("continuous", method="reference"))


def test_the_scenario_key_and_the_models_roll_rate(tmp_path) -> None:
    text = (Path(__file__).resolve().parents[2] / "scenarios" / "demo.yaml").read_text()
    path = tmp_path / "cc.yaml"
    path.write_text(text.replace("  run_in_m: 0\n", "  run_in_m: 0\n  turns: continuous\n"))
    scn = load_scenario(path)
    assert scn.mission.options.turns == "continuous"
    assert scn.mission.airframe.roll_rate_max_rad_s == pytest.approx(math.radians(45.0))
    assert (
        load_scenario(
            Path(__file__).resolve().parents[2] / "scenarios" / "demo.yaml"
        ).mission.options.turns
        == "auto"
    )
