"""CI version of the thesis 5.5 comparison (sim.studies.reference_comparison), flown in JSBSim.

Two small fields of 0.03 km^2 (200 m x 150 m and 240 m x 125 m) with 20 m obstacles 5 m from
every side, the table 5.1 airplane on the x8 model, a 30 m swath; each planned by the proposed
method (thesis), the reference with sharp corners and the reference with loops, then flown and
evaluated. The numbers pinned are far from what each method gives (measured: thesis flown
coverage 0.78-0.88, the references' 0.27-0.49; the sharp reference's cross-track maximum 35-62 m,
the loops' under 5 m), so a broken method or autopilot shows.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.geometry.obstacles import ObstacleField
from sim.evaluate import CoverageSettings, evaluate_plan
from sim.pipeline import (
    evaluate_flown,
    flight_metrics,
    fly_trajectory,
    make_plan,
    trigger_of,
)
from sim.scenario import parse_scenario

pytestmark = pytest.mark.jsbsim
ROOT = Path(__file__).resolve().parents[2]
FIELDS = ((200, 150), (240, 125))
METHODS = ("thesis", "reference", "reference_loops")


def _scenario(a: float, b: float, method: str):
    text = f"""
name: ci-5.5-{a}-{method}
aircraft: {{model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}}
area: {{polygon: [[0, 0], [{a}, 0], [{a}, {b}], [0, {b}]]}}
coverage_altitude_m: 20
camera: {{swath_m: 30}}
planner: {{method: {method}, min_coverage: 0}}
evaluation: {{resolution_m: 1.0}}
obstacles:
  - {{polygon: [[0, -45], [{a}, -45], [{a}, -5], [0, -5]], height_m: 20}}
  - {{polygon: [[0, {b + 5}], [{a}, {b + 5}], [{a}, {b + 45}], [0, {b + 45}]], height_m: 20}}
  - {{polygon: [[-45, 0], [-5, 0], [-5, {b}], [-45, {b}]], height_m: 20}}
  - {{polygon: [[{a + 5}, 0], [{a + 45}, 0], [{a + 45}, {b}], [{a + 5}, {b}]], height_m: 20}}
"""
    return parse_scenario(text, base_dir=ROOT / "scenarios")


def _run(a: float, b: float, method: str) -> dict:
    scn = _scenario(a, b, method)
    m = scn.mission
    p = make_plan(scn)
    flight = fly_trajectory(scn, p.trajectory, progress=False)
    e = scn.evaluation
    planned = evaluate_plan(
        p.trajectory,
        m.airframe.cruise_airspeed_mps,
        m.field_xy,
        scn.camera,
        trigger_of(scn),
        CoverageSettings(
            m.coverage_alt_m,
            obstacles=m.obstacles,
            alt_band_m=e.altitude_band_m,
            max_tilt_rad=e.max_tilt_rad,
            resolution_m=e.resolution_m,
        ),
    )
    obst = ObstacleField(m.obstacles, m.options.clearance_h_m, m.options.clearance_v_m)
    out = flight_metrics(p.trajectory, flight, obst)
    out["coverage"] = evaluate_flown(scn, flight.log).coverage
    out["planned_coverage"] = planned.coverage
    out["planned_length_m"] = p.length_m
    out["plan"] = p
    return out


@pytest.fixture(scope="module")
def results() -> dict[tuple[int, str], dict]:
    return {(a, m): _run(a, b, m) for a, b in FIELDS for m in METHODS}


@pytest.mark.parametrize("a", [f[0] for f in FIELDS])
def test_every_flight_completes(results, a):
    for m in METHODS:
        assert results[a, m]["status"] == "completed", (m, results[a, m]["reason"])


@pytest.mark.parametrize("a", [f[0] for f in FIELDS])
def test_proposed_method_covers_more_once_flown(results, a):
    th = results[a, "thesis"]
    assert th["coverage"] >= 0.70  # measured 0.87 and 0.78 (planned 0.97, 0.92)
    for m in ("reference", "reference_loops"):
        assert th["coverage"] >= results[a, m]["coverage"] + 0.25, m
        # the reference covers the field reduced by 40 m on every side (120 x 70 of 200 x 150)
        assert results[a, m]["planned_coverage"] <= 0.40


@pytest.mark.parametrize("a", [f[0] for f in FIELDS])
def test_sharp_corners_cannot_be_followed(results, a):
    th, sharp, loops = (results[a, m] for m in METHODS)
    assert sharp["xtrack_max_m"] >= 25.0  # measured 62 m and 35 m: loops around the corners
    assert sharp["maneuvers"]["xtrack_rms_m"] >= 10.0  # measured 24 m and 21 m
    assert sharp["length_m"] >= 1.25 * sharp["planned_length_m"]  # flown 919 m of 526 m
    # flyable plans are followed: loops and the proposed method's Dubins maneuvers
    assert loops["xtrack_max_m"] <= 10.0 and th["xtrack_max_m"] <= 20.0  # measured <= 4.5, 12
    assert abs(loops["length_m"] - loops["planned_length_m"]) <= 0.05 * loops["planned_length_m"]


@pytest.mark.parametrize("a", [f[0] for f in FIELDS])
def test_reference_stays_clear_of_the_obstacles(results, a):
    # the sharp reference's overshoot at its corners stays within the reduced margin (+0.7 m),
    # the loops and the lifted maneuvers pass within a metre of an obstacle's edge or top
    assert results[a, "reference"]["min_clearance_m"] >= 0.0
    for m in METHODS:
        assert results[a, m]["min_clearance_m"] >= -3.0, m
