"""planner.methods.coverage_target: `min_coverage`, the cheapest plan that meets a coverage
target, or one line naming the best coverage and what blocks the rest (issue 21)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from planner.methods.coverage_target import PENALTY_STEP, meets, retries
from planner.mission import Airframe, Hole, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.result import PlanningError

AF = Airframe(40.0, math.radians(30), math.radians(30))
SIDE_M = 300.0
# tree lines as tall as the coverage altitude, 5 m beyond both ends of the passes (direction 0)
TREES = (
    Obstacle(((-45.0, -20.0), (-5.0, -20.0), (-5.0, 320.0), (-45.0, 320.0)), 20.0, "west"),
    Obstacle(((305.0, -20.0), (345.0, -20.0), (345.0, 320.0), (305.0, 320.0)), 20.0, "east"),
)


def mission(**opts) -> Mission:
    o = PlannerOptions(direction=0.0, runs=1, time_limit_s=1.0, **opts)
    field = ((0.0, 0.0), (SIDE_M, 0.0), (SIDE_M, SIDE_M), (0.0, SIDE_M))
    return Mission(field, AF, 30.0, 20.0, obstacles=TREES, options=o)


def test_no_target_is_the_exchange_rate_and_a_target_buys_the_coverage():
    free = plan(mission())  # penalty_k 1: the climbs over the trees are cheaper than coverage
    pinned = plan(mission(min_coverage=0.0))  # the thesis's pin: the same plan
    assert free.covered_fraction < 0.99
    assert pinned.covered_fraction == free.covered_fraction
    assert pinned.length_m == free.length_m
    full = plan(mission(min_coverage=1.0))
    assert meets(full, 1.0)
    assert full.length_m > free.length_m  # coverage bought with path
    assert full.mission.options.penalty_k in (
        PENALTY_STEP,
        PENALTY_STEP**2,
    )  # the least k that meets it


def test_an_unreachable_target_names_the_best_coverage_and_the_obstacles():
    # turning inside is ruled out: every turn climbs over the trees and loses the pass ends
    with pytest.raises(PlanningError) as err:
        plan(mission(min_coverage=1.0, headlands="never"))
    msg = str(err.value)
    assert "\n" not in msg
    assert "planner.min_coverage 100.00 % cannot be met" in msg
    assert "'west'" in msg and "'east'" in msg
    free = plan(mission(headlands="never"))
    assert f"the best plan covers {100 * free.covered_fraction:.2f} %" in msg


def test_retries_raise_k_and_end_with_every_edge_direction():
    m = dataclasses.replace(
        mission(), options=dataclasses.replace(mission().options, direction="auto")
    )
    ks = [r.options.penalty_k for r in retries(m)]
    assert ks == [8.0, 64.0, 512.0, 4096.0, 4096.0]
    assert retries(m)[-1].options.direction == "edges"
    assert [r.options.direction for r in retries(mission())] == [0.0] * 4


def test_a_barn_inside_the_field_is_named_when_it_blocks_the_target():
    field = ((0.0, 0.0), (400.0, 0.0), (400.0, 300.0), (0.0, 300.0))
    ring = ((180.0, 120.0), (220.0, 120.0), (220.0, 180.0), (180.0, 180.0))
    barn = Hole(ring, 30.0, name="barn")
    o = PlannerOptions(direction=0.0, runs=1, time_limit_s=1.0, min_coverage=1.0)
    m = Mission(field, AF, 30.0, 20.0, holes=(barn,), options=o)
    try:
        p = plan(m)
    except PlanningError as e:
        assert "'barn'" in str(e) and "cannot be met" in str(e)
    else:
        assert meets(p, 1.0)
