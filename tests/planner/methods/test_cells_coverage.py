"""Cells cover edge to edge (issue 21): the planned passes' swaths against a sliver bound.

Evaluator: the planner's own coverage model, exact polygons (shapely), no raster. A pass flown
at the coverage altitude covers the rectangle of width `Mission.swath_m` centred on it (the
flat pinhole footprint of `planner.mission.CameraSpec.swath_m`); a planned plan's covered
parts are the samples of its "cover" primitives at the coverage altitude
(`planner.curves.trajectory.Trajectory`), so length lost to climbs (thesis eq. 4.7) is not
counted as covered.

The bound: what a pass pattern cannot avoid. Passes end where their centre line meets the cell
boundary, so along a boundary edge that is not across the passes the swath's corners leave
triangles uncovered. For an edge spanning du along the passes and dv across them (w the swath,
s <= w the spacing), with passes spaced regularly across it, a point at offset v is missed only
when no pass lies within w/2 of it on the side where the cell reaches further; per spacing the
missed part is at most the triangle (du / dv) (s - w/2)^2 / 2, so over the edge at most
du (s - w/2)^2 / (2 s) <= du w / 8, plus one partial triangle at the edge's ends,
du w^2 / (8 dv). Never more than the triangle between the edge and the pass end, du dv / 2.
An edge shorter than w/2 along the passes leaves at most its length by half a swath, du w / 2.
Per edge:

    b_e = du w / 2                                     if du < w / 2
    b_e = du dv / 2 + w^2 / 4                          if dv <= w / 2 (a step, see below)
    b_e = du min(dv / 2, w / 8 (1 + w / dv))           otherwise

and the bound of a cell is the sum over its edges (a cell's boundary with its neighbour is an
edge of both; the neighbour's passes may cover the sliver, the bound does not count on it).
A step (an edge nearly along the passes inside the cell's width, where its extent jumps) is
placed as a cell end (`planner.geometry.segments.step_offsets_m`), so it costs du dv / 2, about
nothing, unless the strip it would save is under w^2 / 4 (a step that close to the cell's end
is not worth a pass); the strip along a step that issue 21 found (up to du w / 2) exceeds it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Polygon

from planner.geometry.decompose import Cell, decompose
from planner.geometry.random_fields import random_field
from planner.geometry.segments import make_segments_monotone
from planner.methods.cells import cell_directions, plan_cells_detailed, region_of
from planner.mission import Airframe, Mission, PlannerOptions

AF = Airframe(40.0, math.radians(30), math.radians(30))
W = 30.0


def mission_of(field, holes, **opts) -> Mission:
    o = PlannerOptions(runs=1, time_limit_s=0.5, **opts)
    return Mission(
        field_xy=field, airframe=AF, swath_m=W, coverage_alt_m=20.0, holes=holes, options=o
    )


def sliver_bound_m2(polygon_xy, yaw_rad: float, w: float) -> float:
    """The bound of the module docstring for one cell and one pass direction."""
    xy = np.asarray(polygon_xy, dtype=float)
    t = np.array([math.cos(yaw_rad), math.sin(yaw_rad)])
    d = np.roll(xy, -1, axis=0) - xy
    du = np.abs(d @ t)
    dv = np.abs(d @ np.array([-t[1], t[0]]))
    with np.errstate(divide="ignore"):
        per = du * np.minimum(dv / 2.0, w / 8.0 * (1.0 + w / dv))
    per = np.where(dv <= w / 2.0, du * dv / 2.0 + w * w / 4.0, per)
    return float(np.sum(np.where(du < w / 2.0, du * w / 2.0, per)))


def swath_union(lines_xy, w: float):
    """The union of the rectangles w wide centred on the given segments. On a 1 um grid: GEOS
    3.14's plain union_all dropped three of twelve swaths that touch along an edge."""
    rects = [
        LineString(ln).buffer(w / 2.0, cap_style="flat")
        for ln in lines_xy
        if math.dist(ln[0], ln[1]) > 1e-9
    ]
    return shapely.union_all(rects, grid_size=1e-6) if rects else Polygon()


def uncovered_of_cell_m2(cell: Cell, yaw_rad: float, w: float) -> float:
    seg = make_segments_monotone(np.asarray(cell.polygon_xy), yaw_rad, w)
    lines = list(zip(map(tuple, seg.p1_xy), map(tuple, seg.p2_xy), strict=True))
    return float(cell.polygon.difference(swath_union(lines, w)).area)


def planned_cover_lines(plan, step_m: float = 1.0):
    """The parts of the plan's passes flown at the coverage altitude (within its band), as
    straight pieces: each "cover" primitive sampled from end to end, the pieces between
    consecutive samples that are both at altitude."""
    traj = plan.trajectory
    m = plan.mission
    top = m.coverage_alt_m + m.options.coverage_band_m + 1e-6
    lines = []
    for p, s0 in zip(traj.primitives, traj.s_start_m, strict=False):
        if p.kind != "cover" or p.length_m <= 0:
            continue
        s = np.linspace(0.0, p.length_m, max(2, math.ceil(p.length_m / step_m) + 1))
        x, y, _ = p.pose_at(s)
        ok = traj.altitude_at(s0 + s) <= top
        lines.extend(
            ((x[i], y[i]), (x[i + 1], y[i + 1])) for i in range(len(s) - 1) if ok[i] and ok[i + 1]
        )
    return lines


L_500 = ((0.0, 0.0), (500.0, 0.0), (500.0, 250.0), (250.0, 250.0), (250.0, 500.0), (0.0, 500.0))


def test_l_shaped_field_has_no_strip_along_its_step():
    """The issue's L (a 500 m square less its north-east quadrant): 3594 m^2 (1.92 %) were
    uncovered along the step before the fix; now the swaths cover it edge to edge."""
    m = mission_of(L_500, (), run_in_m=15.0)
    res = plan_cells_detailed(m)
    field = Polygon(L_500)
    uncovered = field.difference(swath_union(planned_cover_lines(res.plan), W)).area
    assert uncovered < 1e-3 * field.area  # the 1 m samples' chords only
    for y in (0.0, math.pi / 2):
        (cell,) = decompose(field, 0.0)
        assert uncovered_of_cell_m2(cell, y, W) < 1e-6


@pytest.mark.parametrize("block", range(4))
def test_every_cell_direction_is_within_the_sliver_bound(block):
    """200 seeded random fields with holes, two decompositions each, every direction each cell
    may take: the cell's uncovered area is within its sliver bound."""
    worst = 0.0
    for seed in range(50 * block, 50 * block + 50):
        field, holes = random_field(seed, W)
        m = mission_of(field, holes)
        (x0, y0), (x1, y1) = field[0], field[1]
        yaws = [0.0, float(np.mod(math.atan2(y1 - y0, x1 - x0), math.pi))]
        for y in yaws:
            for cell in decompose(region_of(m, y), y):
                for d in cell_directions(cell):
                    unc = uncovered_of_cell_m2(cell, d, W)
                    bound = sliver_bound_m2(cell.polygon_xy, d, W)
                    assert unc <= bound + 1e-6 * cell.area_m2 + 1e-6, (seed, y, d, unc, bound)
                    worst = max(worst, unc / max(bound, 1e-9))
    assert worst > 0.0  # the slivers exist, the bound is not vacuous


def test_planned_plans_are_within_the_sliver_bound():
    """Full plans of 12 of the random fields: the planned coverage (passes at altitude) misses
    no more of the field than the sliver bounds of its cells and directions, plus what
    the climbs lose (eq. 4.7) and 0.1 % for the samples."""
    for seed in range(12):
        field, holes = random_field(seed, W)
        m = mission_of(field, holes)
        res = plan_cells_detailed(m, refine_budget=0)
        region = region_of(m, res.decomposition_yaw_rad)
        covered = swath_union(planned_cover_lines(res.plan), W)
        uncovered = region.difference(covered).area
        bound = sum(
            sliver_bound_m2(c.polygon_xy, y, W)
            for c, y in zip(res.cells, res.cell_yaw_rad, strict=True)
        )
        lost = sum(s.length_m - s.covered_length_m for s in res.plan.segments)
        assert uncovered <= bound + W * lost + 1e-3 * region.area, (seed, uncovered, bound)
