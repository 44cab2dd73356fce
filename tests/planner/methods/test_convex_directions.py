"""planner.methods.convex.candidate_directions on fields whose edge directions all tie (a round
field, issue 24: 5,000 vertices did not plan in three minutes, every edge a full GTSP solve)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import planner.methods.convex as convex
from planner.geometry.segments import dominant_directions_rad, edge_directions_rad
from planner.mission import Airframe, Mission, PlannerOptions
from planner.plan import plan

AF = Airframe(40.0, math.radians(30), math.radians(30))


def round_field(n: int, r: float = 250.0) -> Mission:
    th = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    field = tuple((float(r + r * math.cos(t)), float(r + r * math.sin(t))) for t in th)
    return Mission(field, AF, 30.0, 20.0, options=PlannerOptions(direction="auto", runs=1))


def test_a_round_field_plans_a_few_directions_not_every_edge():
    m = round_field(5000)
    assert len(edge_directions_rad(m.field_array())) == 2500  # opposite edges are parallel
    assert len(dominant_directions_rad(m.field_array(), m.swath_m)) > 1000  # all tie
    dirs = convex.candidate_directions(m)
    assert len(dirs) <= convex.DOMINANT_KEEP + convex.SCAN_KEEP
    assert len(set(dirs)) == len(dirs)


def test_keeping_the_cheapest_tied_directions_loses_nothing_on_a_round_field(monkeypatch):
    m = round_field(60)
    capped = plan(m)
    monkeypatch.setattr(convex, "DOMINANT_KEEP", 10**9)  # every tied edge direction in full
    full = plan(m)
    assert len(full.directions) > len(capped.directions)
    assert capped.cost_m == full.cost_m


def test_a_square_keeps_its_dominant_directions_as_before():
    square = ((0.0, 0.0), (500.0, 0.0), (500.0, 500.0), (0.0, 500.0))
    m = Mission(square, AF, 30.0, 20.0, options=PlannerOptions(direction="auto"))
    dirs = convex.candidate_directions(m)
    assert dirs[:2] == [0.0, math.pi / 2.0]  # both edge directions tie and both are planned
    m2 = dataclasses.replace(m, options=dataclasses.replace(m.options, direction="edges"))
    assert convex.candidate_directions(m2) == [0.0, math.pi / 2.0]


def test_a_many_sided_field_keeps_the_directions_of_its_longest_edges():
    from planner.geometry.segments import MAX_DIRECTIONS, principal_directions_rad

    m = round_field(400)
    # a round field with one long straight side along 30 degrees (the chord of 60 vertices)
    xy = m.field_array()
    ring = np.vstack([xy[:340], xy[399:400]])  # drop 59 vertices: one chord of 60 edges
    dirs = principal_directions_rad([ring])
    assert len(dirs) == MAX_DIRECTIONS
    chord = ring[-1] - ring[-2]
    yaw = math.atan2(chord[1], chord[0]) % math.pi
    assert min(min(abs(a - yaw), math.pi - abs(a - yaw)) for a in dirs) < 1e-9
    # a few directions: all of them, as edge_directions_rad gives them
    square = [(0.0, 0.0), (500.0, 0.0), (500.0, 500.0), (0.0, 500.0)]
    assert principal_directions_rad([square]) == [0.0, math.pi / 2.0]
