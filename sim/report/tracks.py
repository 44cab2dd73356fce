"""Track helpers of the run figures: obstacle tops under a track, runs of a mask, maneuvers.

The altitude profile of a run shows the climbs over the surrounding obstacles the thesis's tours
make (000_1dbc527427ca7ccc, sec. 4.3-4.4): `obstacle_top_under_m` gives, along a track, the
highest obstacle top within a horizontal distance; `maneuver_mask` and `true_runs` find the
maneuvers and the covering segments of a plan along its samples or a flight log;
`drawn_obstacles` and `keep_out_holes` are what the figures draw of a mission's holes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.mission import Hole, Mission, Obstacle

if TYPE_CHECKING:  # annotations only: only its shape is needed here
    from planner.result import CoveragePlan


def drawn_obstacles(mission: Mission) -> tuple[Obstacle, ...]:
    """The obstacles around the field and the barns inside it (holes with a height, which the
    tour climbs over or goes around like any obstacle)."""
    barns = tuple(
        Obstacle(h.polygon_xy, h.height_m, h.name or "barn")
        for h in mission.holes
        if not h.keep_out and h.height_m > 0
    )
    return (*mission.obstacles, *barns)


def keep_out_holes(mission: Mission) -> tuple[Hole, ...]:
    """The holes that are not barns: keep-out zones (a pond), never flown over."""
    return tuple(h for h in mission.holes if h.keep_out or h.height_m <= 0)


def obstacle_top_under_m(
    x_m: np.ndarray, y_m: np.ndarray, obstacles: Sequence[Obstacle], near_m: float
) -> np.ndarray:
    """The highest obstacle top within `near_m` horizontally of each point (x_m, y_m), NaN where
    no obstacle is that close. Points inside a footprint have distance 0. Vectorised over the
    points (shapely `contains_xy` and `distance`); the loop is over the obstacles only."""
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    if x.shape != y.shape:
        raise ValueError(f"x_m and y_m must have the same shape, got {x.shape} and {y.shape}")
    if not (math.isfinite(near_m) and near_m >= 0.0):
        raise ValueError(f"near_m must be non-negative and finite, got {near_m}")
    top = np.full(x.shape, np.nan)
    pts = None
    for ob in obstacles:
        if len(ob.polygon_xy) < 3:
            raise ValueError(f"obstacle {ob.name!r} needs three or more vertices")
        poly = Polygon(ob.polygon_xy)
        shapely.prepare(poly)
        near = shapely.contains_xy(poly, x, y)
        # Distances only for the points in the footprint's bounding box grown by near_m.
        bx0, by0, bx1, by1 = poly.bounds
        cand = (
            ~near
            & (x >= bx0 - near_m)
            & (x <= bx1 + near_m)
            & (y >= by0 - near_m)
            & (y <= by1 + near_m)
        )
        if np.any(cand):
            if pts is None:
                pts = shapely.points(x, y)
            near[cand] = shapely.distance(poly, pts[cand]) <= near_m
        top = np.where(near, np.fmax(top, float(ob.height_m)), top)
    return top


def true_runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of the runs of True in a 1-D mask."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def maneuver_mask(plan: CoveragePlan, primitive: np.ndarray) -> np.ndarray:
    """True where `primitive` (indices into the plan's primitives, clipped to them) is a
    maneuver."""
    kinds = np.array([p.kind == "maneuver" for p in plan.trajectory.primitives], dtype=bool)
    if kinds.size == 0:
        return np.zeros(primitive.shape, dtype=bool)
    return kinds[np.clip(np.asarray(primitive, dtype=np.int64), 0, kinds.size - 1)]
