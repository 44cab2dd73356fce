"""planner.end (issue 21): a landing point apart from home, and open tours with a free end."""

from __future__ import annotations

import math

import pytest

from planner.mission import Airframe, Mission, PlannerOptions
from planner.plan import plan
from planner.result import PlanningError

AF = Airframe(40.0, math.radians(30), math.radians(30))
SQUARE = ((0.0, 0.0), (400.0, 0.0), (400.0, 400.0), (0.0, 400.0))
ELL = ((0.0, 0.0), (500.0, 0.0), (500.0, 250.0), (250.0, 250.0), (250.0, 500.0), (0.0, 500.0))
HOME = (-100.0, -100.0)
LAND = (550.0, 550.0)


def tour(field=SQUARE, wind=(0.0, 0.0), **kw):
    o = PlannerOptions(runs=1, time_limit_s=1.0, wind_enu_mps=wind, **kw)
    p = plan(Mission(field, AF, 30.0, 20.0, options=o))
    t = p.trajectory
    first, last = t.primitives[0], t.primitives[-1]
    return p, first.pose_at(0.0)[:2], last.end_pose()[:2], first.kind, last.kind


@pytest.mark.parametrize(
    ("field", "wind"),
    [(SQUARE, (0.0, 0.0)), (SQUARE, (4.0, 0.0)), (ELL, (0.0, 0.0))],
    ids=["convex", "convex-wind", "cells"],
)
def test_a_landing_point_ends_the_tour_there(field, wind):
    p, start, end, _, _ = tour(field, wind, home_xy=HOME, end_xy=LAND)
    assert not p.trajectory.closed
    assert math.dist(start, HOME) < 1e-6 and math.dist(end, LAND) < 1e-6
    assert p.maneuvers[0].from_segment == -1 and p.maneuvers[-1].to_segment == -1


@pytest.mark.parametrize("field", [SQUARE, ELL], ids=["convex", "cells"])
def test_a_free_end_stops_at_the_last_pass_and_is_no_longer(field):
    back, *_ = tour(field, home_xy=HOME)
    free, start, _, _, last_kind = tour(field, home_xy=HOME, free_end=True)
    assert math.dist(start, HOME) < 1e-6 and last_kind == "cover"
    assert len(free.maneuvers) == len(free.segments)  # no way back
    assert free.length_m < back.length_m
    path, _, _, first_kind, last_kind = tour(field, free_end=True)  # no home: free both ends
    assert first_kind == "cover" and last_kind == "cover"
    assert len(path.maneuvers) == len(path.segments) - 1
    assert path.length_m < free.length_m


def test_a_landing_point_needs_a_home():
    with pytest.raises(PlanningError, match=r"planner\.home"):
        tour(end_xy=LAND)
