"""Where a plan over terrain leaves the camera's altitude band (planner.methods.terrain_profile:
`PlannedSegment.above_band`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from planner.geometry.terrain import Terrain
from planner.methods.cells import plan_cells_detailed
from planner.mission import Airframe, Mission, PlannerOptions
from planner.plan import plan

AF = Airframe(
    turn_radius_m=40.0,
    max_climb_rad=math.radians(30.0),
    max_dive_rad=math.radians(30.0),
    pull_up_radius_m=60.0,
)
FIELD = ((0.0, 0.0), (300.0, 0.0), (300.0, 100.0), (0.0, 100.0))


def _plan(step_m: float):
    """East-west passes over a 10 m grid, flat but for a step_m rise of the ground at x = 150 m
    (a 45 deg bank: steeper than the 30 deg climb and dive limits when step_m is not small)."""
    x = np.arange(-300.0, 610.0, 10.0)
    y = np.arange(-300.0, 410.0, 10.0)
    z = np.where(x >= 150.0, step_m, 0.0)[None, :].repeat(len(y), axis=0)
    terrain = Terrain(-300.0, -300.0, 10.0, 10.0, z)
    opts = PlannerOptions(direction=0.0, coverage_band_m=2.0, min_coverage=0.0)
    return plan(Mission(FIELD, AF, 30.0, 20.0, options=opts, terrain=terrain))


def test_above_band_stretches_are_the_lost_length_at_the_step():
    p = _plan(10.0)
    assert any(sg.above_band for sg in p.segments)
    for sg in p.segments:
        lost = sg.length_m - sg.covered_length_m
        assert sum(b - a for a, b, _ in sg.above_band) == pytest.approx(lost, abs=0.6)
        for a, b, excess in sg.above_band:
            assert 0.0 <= a < b <= sg.length_m + 1e-6
            assert excess > 2.0  # above the band, by up to the step's height
            assert excess <= 10.0 + 0.5
            # the climb (or the descent, flown the other way) ends where the ground rises:
            # within one 10 m cell and the 0.5 m profile samples of x = 150 m
            x_end = sg.start_xyz[0] + (b if sg.end_xyz[0] > sg.start_xyz[0] else -b)
            x_start = sg.start_xyz[0] + (a if sg.end_xyz[0] > sg.start_xyz[0] else -a)
            assert min(abs(x_end - 150.0), abs(x_start - 150.0)) <= 10.5


def test_gentle_ground_stays_in_the_band_and_says_so():
    p = _plan(0.5)  # a 0.5 m step: within the 2 m band
    assert all(sg.above_band == () for sg in p.segments)
    assert p.covered_fraction == pytest.approx(1.0)


def test_every_place_a_pass_leaves_the_band_is_in_its_stretches():
    """A 40 m hill with 39 deg flanks (beyond the 30 deg limits) under east-west passes: read
    densely along every pass, each point of the plan's profile more than the 2 m band above
    the ground lies in one of the segment's `above_band` stretches, whose largest excess is
    the largest there; and the points of the stretches are above the band (to within 0.6 m
    of their ends: the stretches join runs less than 1 m apart, the profile's samples are
    0.5 m)."""
    x = np.arange(-300.0, 610.0, 10.0)
    y = np.arange(-300.0, 410.0, 10.0)
    gx, gy = np.meshgrid(x, y)
    z = 40.0 * np.exp(-((gx - 150.0) ** 2 + (gy - 50.0) ** 2) / (2 * 30.0**2))
    terrain = Terrain(-300.0, -300.0, 10.0, 10.0, z)
    opts = PlannerOptions(direction=0.0, coverage_band_m=2.0, min_coverage=0.0)
    p = plan(Mission(FIELD, AF, 30.0, 20.0, options=opts, terrain=terrain))
    traj = p.trajectory
    cover = [i for i, q in enumerate(traj.primitives) if q.kind == "cover"]
    n_out = 0
    for sg, pi in zip(p.segments, cover, strict=True):
        u = np.linspace(0.0, sg.length_m, int(sg.length_m / 0.1) + 1)
        f = u / sg.length_m
        px = sg.start_xyz[0] + f * (sg.end_xyz[0] - sg.start_xyz[0])
        py = sg.start_xyz[1] + f * (sg.end_xyz[1] - sg.start_xyz[1])
        pz = np.interp(traj.s_start_m[pi] + u, traj.alt_s_m, traj.alt_z_m)
        excess = pz - (terrain.height_m(px, py) + 20.0)
        out = excess > 2.0 + 0.02
        n_out += int(out.sum())
        inside = np.zeros(u.shape, dtype=bool)
        for a, b, top in sg.above_band:
            sel = (u >= a - 0.3) & (u <= b + 0.3)
            inside |= sel
            assert float(excess[sel].max()) == pytest.approx(top, abs=0.1)
            core = (u >= a + 0.6) & (u <= b - 0.6)
            assert np.all(excess[core] > 2.0 - 0.05)
        assert not np.any(out & ~inside), f"segment {sg.index}: above the band unreported"
    assert n_out > 100  # the hill's flanks do leave the band


def test_climbing_a_slope_steeper_than_the_tilt_limit_is_lost_as_the_evaluator_counts_it():
    """Ground rising east at 14 deg (within the 30 deg climb limit) under two east-west passes:
    both follow it in the band, but eastward the camera is pitched 14 + 2.25 deg from straight
    down, beyond its 15 deg tilt limit (`sim.evaluate.coverage` refuses those frames), westward
    11.75 deg: the eastward pass is lost. Until issue 25 the planner measured the slope from
    the ground's (0 deg on a terrain-following pass) and counted it covered."""
    x = np.arange(-300.0, 710.0, 10.0)
    y = np.arange(-300.0, 410.0, 10.0)
    z = (math.tan(math.radians(14.0)) * x)[None, :].repeat(len(y), axis=0)
    terrain = Terrain(-300.0, -300.0, 10.0, 10.0, z)
    opts = PlannerOptions(
        direction=0.0,
        coverage_band_m=2.0,
        min_coverage=0.0,
        coverage_max_tilt_rad=math.radians(15.0),
    )
    af = dataclasses.replace(AF, cruise_pitch_rad=math.radians(2.25))
    field = ((0.0, 0.0), (400.0, 0.0), (400.0, 60.0), (0.0, 60.0))
    p = plan_cells_detailed(Mission(field, af, 30.0, 20.0, options=opts, terrain=terrain)).plan
    east = [sg.end_xyz[0] > sg.start_xyz[0] for sg in p.segments]
    assert len(east) == 2 and any(east) and not all(east)
    for sg, e in zip(p.segments, east, strict=True):
        # the climb's first metres, out of the turn, are shallower (the pull-up arc)
        assert sg.covered_length_m == pytest.approx(0.0 if e else sg.length_m, abs=10.0)
