"""`skysweep fly` and `skysweep run` judge the same flight against the same obstacles.

Both take the clearance volumes from one builder (`sim.pipeline.obstacle_field`: the obstacles
around the field, the barns inside it, their tops on the terrain). `fly` used to build its own
from the obstacles around the field only, so over a field whose only obstacle is a barn it
reported no clearance at all while `run` reported the barn's.
"""

from __future__ import annotations

import json

from sim.cli import main

SCENARIO = """\
name: barn-clearance
seed: 1
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area:
  polygon: [[0, 0], [300, 0], [300, 200], [0, 200]]
  holes:
    - name: barn
      polygon: [[130, 80], [170, 80], [170, 120], [130, 120]]
      height_m: 18
coverage_altitude_m: 20
camera: {swath_m: 30}
clearance: {horizontal_m: 5, vertical_m: 5}
planner: {min_coverage: 0}  # the trade of penalty_k alone: the tour climbs over the barn
wind: {speed_mps: 0, turbulence: none}
"""


def test_fly_and_run_report_the_same_clearance_over_a_barn(tmp_path):
    scn = tmp_path / "barn.yaml"
    scn.write_text(SCENARIO)
    fly_dir, run_dir = tmp_path / "fly", tmp_path / "run"
    assert main(["fly", str(scn), "-o", str(fly_dir), "-q"]) == 0
    assert main(["run", str(scn), "-o", str(run_dir), "-q"]) == 0
    fly = json.loads((fly_dir / "metrics.json").read_text())["flown"]
    run = json.loads((run_dir / "metrics.json").read_text())["flown"]
    assert fly["min_clearance_m"] is not None
    # the barn's top is 18 m, the coverage altitude 20 m: the flight passes within a few metres
    assert 0.0 < fly["min_clearance_m"] < 10.0
    assert fly["min_clearance_m"] == run["min_clearance_m"]
