"""The GTSP nodes of a coverage tour: each covering segment's two orientations, and a home.

Thesis 4.5: a segment is one GTSP cluster of two nodes, 2i (flown p1 -> p2) and 2i + 1 (flown
back); with a home position, node 2n is the home, a cluster of its own. A node has an entry
pose (where covering starts) and an exit pose (where it ends); the maneuver between segments
runs from an exit to an entry, its Dubins (or trochoid) part between the run-out and run-in
straights (`PlannerOptions.run_in_m`). The home is left and reached at the best of
`HOME_HEADINGS` evenly spread headings (the maneuver is free in heading there).

Units: metres and radians, ENU, yaw counter-clockwise from +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.geometry.segments import Segments
from planner.mission import Mission

# Headings tried at a home position (the maneuver to and from it is free in heading there).
HOME_HEADINGS = 16


@dataclass(frozen=True)
class Nodes:
    """Entry and exit poses of the GTSP nodes (2 per segment, then 1 per home)."""

    entry_xy: np.ndarray
    entry_yaw: np.ndarray
    exit_xy: np.ndarray
    exit_yaw: np.ndarray
    run_m: float
    man_entry_xy: np.ndarray  # where the Dubins part ends: entry moved back by the run-in
    man_exit_xy: np.ndarray  # where the Dubins part starts: exit moved on by the run-out


def segment_nodes(seg: Segments, run_m: float = 0.0) -> Nodes:
    """The nodes of the segments (2i: p1 -> p2, 2i + 1: back), with run-in/out of `run_m`."""
    n = seg.n
    yaw = seg.yaw_rad
    entry = np.empty((2 * n, 2))
    exit_ = np.empty((2 * n, 2))
    entry[0::2], exit_[0::2] = seg.p1_xy, seg.p2_xy
    entry[1::2], exit_[1::2] = seg.p2_xy, seg.p1_xy
    fwd = np.full(n, yaw)
    # headland (planner.methods.headland.MixedSegments): passes in several directions carry their
    # yaws
    fwd = np.asarray(getattr(seg, "pass_yaw_rad", fwd), dtype=float)
    yaws = np.empty(2 * n)
    yaws[0::2], yaws[1::2] = fwd, fwd + math.pi
    d = np.column_stack([np.cos(yaws), np.sin(yaws)]) * run_m
    return Nodes(entry, yaws, exit_, yaws.copy(), float(run_m), entry - d, exit_ + d)


def nodes_of_segment_sets(segs: list[Segments], run_m: float) -> tuple[Nodes, np.ndarray]:
    """Nodes of several segment sets in one numbering (each set in its own direction, e.g. the
    cells of planner.methods.cells; 2i: p1 -> p2, 2i + 1: back) and each node's length."""
    p1 = np.concatenate([s.p1_xy for s in segs])
    p2 = np.concatenate([s.p2_xy for s in segs])
    yaw = np.concatenate([np.full(s.n, s.yaw_rad) for s in segs])
    n = len(yaw)
    entry = np.empty((2 * n, 2))
    exit_ = np.empty((2 * n, 2))
    entry[0::2], exit_[0::2] = p1, p2
    entry[1::2], exit_[1::2] = p2, p1
    yaws = np.empty(2 * n)
    yaws[0::2], yaws[1::2] = yaw, yaw + math.pi
    d = np.column_stack([np.cos(yaws), np.sin(yaws)]) * run_m
    nodes = Nodes(entry, yaws, exit_, yaws.copy(), float(run_m), entry - d, exit_ + d)
    return nodes, np.repeat(np.linalg.norm(p2 - p1, axis=1), 2)


def home_headings() -> np.ndarray:
    """The `HOME_HEADINGS` headings tried at a home (rad), evenly spread from 0."""
    return np.arange(HOME_HEADINGS) * (2 * math.pi / HOME_HEADINGS)


def home_pose(mission: Mission, heading_idx: int) -> tuple[float, float, float]:
    """The home pose (x, y, yaw) at heading number `heading_idx` of `home_headings`."""
    hx, hy = mission.options.home_xy  # type: ignore[misc]
    return float(hx), float(hy), heading_idx * 2 * math.pi / HOME_HEADINGS


def end_pose(mission: Mission, heading_idx: int) -> tuple[float, float, float]:
    """Where an open tour ends (x, y, yaw): `end_xy`, else the home, at heading `heading_idx`."""
    o = mission.options
    ex, ey = o.end_xy if o.end_xy is not None else o.home_xy  # type: ignore[misc]
    return float(ex), float(ey), heading_idx * 2 * math.pi / HOME_HEADINGS


def depot_ends(mission: Mission) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
    """The points an open tour leaves from and arrives at (None: free, no maneuver there): the
    home, and `end_xy` or the home or, with `free_end`, None."""
    o = mission.options
    arrive = None if o.free_end else (o.end_xy if o.end_xy is not None else o.home_xy)
    return o.home_xy, arrive


def node_pose(xy: np.ndarray, yaw: np.ndarray, v: int) -> tuple[float, float, float]:
    """Pose v of a node pose array pair, as plain floats (e.g. `Nodes.exit_xy, Nodes.exit_yaw`)."""
    return float(xy[v, 0]), float(xy[v, 1]), float(yaw[v])
