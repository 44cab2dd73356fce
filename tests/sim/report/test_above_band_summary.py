"""sim.report.markdown.above_band_summary: `skysweep plan`'s line on where a plan over terrain
loses its passes, above the camera's altitude band or pitched beyond its tilt limit."""

from __future__ import annotations

import math

import numpy as np

from planner.geometry.terrain import Terrain
from planner.mission import Airframe, Mission, PlannerOptions
from planner.plan import plan
from sim.report.markdown import above_band_summary

AF = Airframe(
    turn_radius_m=40.0,
    max_climb_rad=math.radians(30.0),
    max_dive_rad=math.radians(30.0),
    pull_up_radius_m=60.0,
    cruise_pitch_rad=math.radians(2.25),
)
FIELD = ((0.0, 0.0), (400.0, 0.0), (400.0, 60.0), (0.0, 60.0))


def _summary(z_of_x, tilt_deg: float | None) -> str | None:
    x = np.arange(-300.0, 710.0, 10.0)
    z = z_of_x(x)[None, :].repeat(71, axis=0)
    tilt = None if tilt_deg is None else math.radians(tilt_deg)
    opts = PlannerOptions(
        direction=0.0, coverage_band_m=2.0, min_coverage=0.0, coverage_max_tilt_rad=tilt
    )
    m = Mission(FIELD, AF, 30.0, 20.0, options=opts, terrain=Terrain(-300, -300, 10, 10, z))
    return above_band_summary(plan(m))


def test_a_cliff_is_above_the_band_and_a_steep_slope_beyond_the_tilt_limit() -> None:
    cliff = _summary(lambda x: np.where(x >= 210.0, 10.0, 0.0), None)
    assert "m above the camera's altitude band, at most" in cliff
    assert "tilt limit" not in cliff
    slope = _summary(lambda x: math.tan(math.radians(14.0)) * x, 15.0)
    assert "pitched beyond the camera's tilt limit (within the band)" in slope
    assert "above the camera's altitude band" not in slope
    assert _summary(lambda x: 0.01 * x, 15.0) is None
