"""Where the waypoints of an exported mission go (`plan_waypoints`), for `sim.export`.

The planned tour (thesis 000_1dbc527427ca7ccc, ch. 4) is a chain of lines and circular arcs
with a piecewise-linear altitude profile; an autopilot flies straight legs between waypoints.
An arc of radius R becomes chords: a chord subtending dtheta deviates from the arc by its
sagitta s = R (1 - cos(dtheta / 2)), so dtheta = 2 acos(1 - s_max / R) (at most 90 degrees) keeps
it within `max_deviation_m`; a run of arcs turning the same way at similar curvature (a
trochoidal turn, `curve_runs`) is one curve, chorded by equal turn angles. Waypoints also sit at
the other primitive boundaries and at the altitude knots the straight legs need
(`profile_knots_s`, within `ALT_TOLERANCE_M`), never a knot within `MIN_KNOT_GAP_M` of another
waypoint: ArduPlane completes at most one waypoint per 0.1 s navigation update, so a cluster of
them is flown blind (docs/mission.md). Waypoints inside a long turn are pre-compensated
(`inset_long_turns`). MAVLink carries at most 65,535 items (`check_item_count`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.log.mission_files import MAX_MISSION_ITEMS
from sim.log.plan_io import trajectory_from_dict

MAX_ARC_STEP_RAD = math.pi / 2.0


def arc_step_rad(radius_m: float, max_deviation_m: float) -> float:
    """Largest angle whose chord stays within `max_deviation_m` of an arc of `radius_m`."""
    if max_deviation_m >= radius_m:
        return MAX_ARC_STEP_RAD
    return min(MAX_ARC_STEP_RAD, 2.0 * math.acos(1.0 - max_deviation_m / radius_m))


def check_item_count(n_items: int, what: str = "items with home") -> None:
    """ValueError when a mission would hold more than MAX_MISSION_ITEMS (65,535) items."""
    if n_items > MAX_MISSION_ITEMS:
        raise ValueError(
            f"the mission would have {n_items} {what}, more than MAVLink's limit of "
            f"{MAX_MISSION_ITEMS:,} mission items (raise --max-deviation-m)"
        )


@dataclass(frozen=True)
class Waypoints:
    """Waypoints along a trajectory; arrays of shape (N,). `trigger_on` / `trigger_off` are
    indices of waypoints that start / end a covering segment, with the segment index."""

    s_m: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    trigger_on: tuple[tuple[int, int], ...]
    trigger_off: tuple[tuple[int, int], ...]


ALT_TOLERANCE_M = 0.5  # the waypoints' straight altitude legs stay this close to the profile
MIN_KNOT_GAP_M = 5.0  # no altitude waypoint closer than this to another waypoint


def profile_knots_s(alt_s_m: np.ndarray, alt_z_m: np.ndarray, tol_m: float) -> np.ndarray:
    """The knots of a piecewise-linear altitude profile that keep it within `tol_m` when joined
    by straight lines (Ramer-Douglas-Peucker on (s, z), vertical distance): a profile rounded to
    a pull-up radius has a knot every few decimetres, and a waypoint at each would give legs
    shorter than one navigation update of the autopilot (ArduPlane completes at most one
    waypoint per 0.1 s, so a cluster of them is flown blind)."""
    s = np.asarray(alt_s_m, dtype=float)
    z = np.asarray(alt_z_m, dtype=float)
    if s.size <= 2:
        return s.copy()
    keep = np.zeros(s.size, dtype=bool)
    keep[[0, -1]] = True
    stack = [(0, s.size - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        ss, zz = s[i + 1 : j], z[i + 1 : j]
        span = s[j] - s[i]
        line = z[i] + (z[j] - z[i]) * ((ss - s[i]) / span if span > 0 else 0.0)
        dev = np.abs(zz - line)
        k = int(np.argmax(dev))
        if dev[k] > tol_m:
            m = i + 1 + k
            keep[m] = True
            stack += [(i, m), (m, j)]
    return s[keep]


CURVE_RUN_KAPPA_RATIO = 1.25  # consecutive arcs within this ratio of curvature are one curve


def peak_curvature(p) -> float:
    """A primitive's signed curvature of largest magnitude: an arc's own, a clothoid's (a ramp
    of a continuous-curvature turn) at whichever end it is larger."""
    k0 = p.curvature_1pm
    k1 = k0 + p.sharpness_1pm2 * p.length_m
    return k1 if abs(k1) > abs(k0) else k0


def turn_rad(p) -> float:
    """How far a primitive turns, |int k ds| (a clothoid's curvature is linear along it)."""
    return abs(p.length_m * (p.curvature_1pm + 0.5 * p.sharpness_1pm2 * p.length_m))


def curve_runs(primitives) -> list[tuple[int, int]]:
    """(first, last) indices of the runs of consecutive arcs that turn the same way with
    curvatures within `CURVE_RUN_KAPPA_RATIO` of each other: one arc, or a trochoidal turn that
    the wind planner (planner.curves.trochoid) splits into arcs of 2 m, or a continuous-curvature
    turn (its ramps count with their `peak_curvature`). A run is chorded as one
    curve, so a waypoint is not put at each piece's start (legs of 2 m, shorter than one
    navigation update of the autopilot)."""
    runs: list[tuple[int, int]] = []
    n = len(primitives)
    i = 0
    while i < n:
        k = peak_curvature(primitives[i])
        if abs(k) <= 1e-12 or primitives[i].length_m <= 0.0:
            i += 1
            continue
        j = i
        while j + 1 < n:
            k1, k2 = peak_curvature(primitives[j]), peak_curvature(primitives[j + 1])
            if k1 * k2 <= 0.0 or max(abs(k1), abs(k2)) > CURVE_RUN_KAPPA_RATIO * min(
                abs(k1), abs(k2)
            ):
                break
            j += 1
        runs.append((i, j))
        i = j + 1
    return runs


RAMP_GRID_M = 0.1  # where a continuous-curvature turn's chords are measured


def ramp_run_s(traj, i: int, j: int, max_deviation_m: float) -> np.ndarray:
    """Chord ends along a run of primitives with clothoids (a continuous-curvature turn): at
    equal steps of psi(s) = int sqrt(|k|) ds, so that a chord of length h where the curvature
    is k deviates about h^2 k / 8, the arc's rule wherever k is (on an arc: equal angles, as
    `arc_step_rad`). That rule is approximate (15 % short where a ramp starts, where the chord
    of y = sigma s^3 / 6 lies; more for long chords): the chords are measured on a
    `RAMP_GRID_M` grid and their number raised by a quarter until none deviates more."""
    ps = traj.primitives[i : j + 1]
    s0 = float(traj.s_start_m[i])
    s1 = float(traj.s_start_m[j] + ps[-1].length_m)
    grid = np.linspace(s0, s1, max(2, math.ceil((s1 - s0) / RAMP_GRID_M) + 1))
    smp = traj.sample_at(grid)
    root = np.sqrt(np.abs(smp.curvature_1pm))
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (root[1:] + root[:-1]) * np.diff(grid))])
    k_max = max(abs(peak_curvature(p)) for p in ps)
    step = arc_step_rad(1.0 / k_max, max_deviation_m) / math.sqrt(k_max)
    n = max(math.ceil(psi[-1] / step - 1e-9), 1)
    while True:
        ends = np.interp(np.linspace(0.0, psi[-1], n + 1), psi, grid)
        ex, ey = np.interp(ends, grid, smp.x_m), np.interp(ends, grid, smp.y_m)
        c = np.clip(np.searchsorted(ends, grid, side="right") - 1, 0, n - 1)  # chord of each
        dx, dy = ex[c + 1] - ex[c], ey[c + 1] - ey[c]
        ln = np.maximum(np.hypot(dx, dy), 1e-12)
        dev = np.abs((smp.x_m - ex[c]) * dy - (smp.y_m - ey[c]) * dx) / ln
        if float(dev.max()) <= max_deviation_m or n > 100_000:
            return ends
        n = math.ceil(1.25 * n)


ARC_INSET_M = 2.0  # waypoints inside a long turn move this far towards its centre
ARC_INSET_MIN_TURN_RAD = math.radians(150.0)  # ... in a turn of at least this much


def inset_long_turns(
    traj, runs, s_m, x_m, y_m, yaw_rad, inset_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """The waypoints (x, y) with those strictly inside a turn of at least
    `ARC_INSET_MIN_TURN_RAD` moved `inset_m` towards its centre (missions: `ARC_INSET_M`).
    ArduPlane's L1 law has no curvature feed-forward and its roll lags: on a long turn it
    settles outside the chords (measured on the X8, docs/mission.md: 5.5 m outside a 55 m turn
    beside a wall), and waypoints 2 m inside bring it back onto the planned arc (the enclosed
    headland field: from 4.9 m to 5.2 m of a 5 m clearance; obstacle demo: largest distance
    14.4 to 10.8 m). Short turns (the Dubins words' small arcs, bulb ends) are left alone:
    there it cost coverage."""
    x, y = x_m.copy(), y_m.copy()
    if inset_m == 0.0:
        return x, y
    starts = traj.s_start_m
    for i, j in runs:
        ps = traj.primitives[i : j + 1]
        if sum(turn_rad(p) for p in ps) < ARC_INSET_MIN_TURN_RAD:
            continue
        m = (s_m > starts[i] + 1e-6) & (s_m < starts[j] + ps[-1].length_m - 1e-6)
        left = math.copysign(inset_m, peak_curvature(ps[0]))  # the centre is on this side
        x[m] -= left * np.sin(yaw_rad[m])
        y[m] += left * np.cos(yaw_rad[m])
    return x, y


@dataclass(frozen=True)
class TurnOffsets:
    """Lateral offsets of a mission's waypoints inside the maneuvers (+ left of the plan), as a
    function of the distance along the plan: samples (s_m, left_m), linear between. Learned by
    flying the mission (`sim.mission_mode.fly_learned`); the passes are never moved."""

    s_m: np.ndarray
    left_m: np.ndarray

    @property
    def max_abs_m(self) -> float:
        return float(np.max(np.abs(self.left_m))) if self.left_m.size else 0.0


def maneuver_interior(traj, s_m: np.ndarray) -> np.ndarray:
    """Which of the distances `s_m` lie inside a maneuver: in a maneuver primitive's (start,
    end] and at no end of a covering pass (the passes' waypoints stay on the plan)."""
    s = np.asarray(s_m, dtype=float)
    starts = traj.s_start_m
    idx = np.clip(np.searchsorted(starts, s, side="left") - 1, 0, len(traj.primitives) - 1)
    kinds = np.array([traj.primitives[i].kind == "maneuver" for i in idx], dtype=bool)
    runs = traj.cover_runs()
    ends = np.asarray([starts[i] for i, _j, _k in runs] + [starts[j + 1] for _i, j, _k in runs])
    if ends.size:
        e = np.sort(ends)
        k = np.searchsorted(e, s)
        lo, hi = e[np.clip(k - 1, 0, e.size - 1)], e[np.clip(k, 0, e.size - 1)]
        kinds &= np.minimum(np.abs(s - lo), np.abs(s - hi)) > 1e-6
    return kinds & (s > 1e-6) & (s < traj.length_m - 1e-6)


def plan_waypoints(
    plan_doc: Mapping[str, Any],
    max_deviation_m: float = 2.0,
    extra_s_m: Sequence[float] = (),
    arc_inset_m: float = 0.0,
    offsets: TurnOffsets | None = None,
    alt_profile: tuple[np.ndarray, np.ndarray] | None = None,
    alt_tol_m: float = ALT_TOLERANCE_M,
) -> Waypoints:
    """Waypoints of the plan, dense enough on arcs (see the module docstring), plus one at
    each distance along it in `extra_s_m` (the camera's stations); `arc_inset_m` > 0 (a mission
    to fly, `ARC_INSET_M`) moves those inside long turns towards the centre (`inset_long_turns`;
    the map exports keep the planned track); `offsets` moves the waypoints inside the
    maneuvers sideways (`TurnOffsets`). The altitude knots keep the straight legs within
    `alt_tol_m` of the plan's altitude profile, or of `alt_profile` ((s_m, value) samples: the
    height above the terrain, for terrain-relative waypoints)."""
    if not (math.isfinite(max_deviation_m) and max_deviation_m > 0.0):
        raise ValueError(f"max_deviation_m must be positive, got {max_deviation_m}")
    traj = trajectory_from_dict(plan_doc)
    starts = traj.s_start_m
    runs = curve_runs(traj.primitives)
    chords = {}
    ramps = {}
    for i, j in runs:
        ps = traj.primitives[i : j + 1]
        if any(p.sharpness_1pm2 != 0.0 for p in ps):
            ramps[(i, j)] = ramp_run_s(traj, i, j, max_deviation_m)
            chords[(i, j)] = ramps[(i, j)].size - 1
            continue
        k_max = max(abs(peak_curvature(p)) for p in ps)
        turn = sum(turn_rad(p) for p in ps)
        chords[(i, j)] = max(math.ceil(turn / arc_step_rad(1.0 / k_max, max_deviation_m) - 1e-9), 1)
    check_item_count(sum(chords.values()), "chords on the arcs alone")
    interior = {m for i, j in runs for m in range(i + 1, j + 1)}
    pieces = [np.asarray([starts[m] for m in range(len(starts)) if m not in interior])]
    for (i, j), n in chords.items():
        if (i, j) in ramps:
            pieces.append(ramps[(i, j)])
            continue
        # equal turn angles along the run (one arc: equal chords)
        ps = traj.primitives[i : j + 1]
        s_k = np.concatenate([[0.0], np.cumsum([p.length_m for p in ps])]) + starts[i]
        phi = np.concatenate([[0.0], np.cumsum([turn_rad(p) for p in ps])])
        pieces.append(np.interp(np.linspace(0.0, phi[-1], n + 1), phi, s_k))
    if not (math.isfinite(alt_tol_m) and alt_tol_m > 0.0):
        raise ValueError(f"the altitude tolerance must be positive, got {alt_tol_m}")
    prof_s, prof_v = (traj.alt_s_m, traj.alt_z_m) if alt_profile is None else alt_profile
    knots = profile_knots_s(prof_s, prof_v, alt_tol_m)
    knots = knots[(knots > 0.0) & (knots < traj.length_m)]
    base = np.unique(np.concatenate(pieces))
    if base.size and knots.size:  # a knot next to a waypoint adds a leg too short to fly
        near = np.abs(base[np.clip(np.searchsorted(base, knots), 0, base.size - 1)] - knots)
        near = np.minimum(
            near, np.abs(base[np.clip(np.searchsorted(base, knots) - 1, 0, base.size - 1)] - knots)
        )
        knots = knots[near >= MIN_KNOT_GAP_M]
    pieces.append(knots)
    pieces.append(np.clip(np.asarray(extra_s_m, dtype=float), 0.0, traj.length_m))
    s = np.unique(np.concatenate(pieces))
    keep = np.concatenate([[True], np.diff(s) > 1e-6])
    s = s[keep]
    smp = traj.sample_at(s)
    x, y = inset_long_turns(traj, runs, s, smp.x_m, smp.y_m, smp.yaw_rad, arc_inset_m)
    if offsets is not None and offsets.s_m.size:
        left = np.interp(s, offsets.s_m, offsets.left_m) * maneuver_interior(traj, s)
        x = x - left * np.sin(smp.yaw_rad)
        y = y + left * np.cos(smp.yaw_rad)
    on, off = [], []
    for i, j, index in traj.cover_runs():
        on.append((int(np.argmin(np.abs(s - starts[i]))), index))
        off.append((int(np.argmin(np.abs(s - starts[j + 1]))), index))
    return Waypoints(s, x, y, smp.z_m, tuple(on), tuple(off))
