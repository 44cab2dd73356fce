"""Lifting maneuvers over obstacles within the pitch limits, and segment prolongation.

Thesis sections 4.3 (obstacle avoidance: raise colliding samples, then a "convex envelope" that
respects the climb/dive angles, eqs. 4.1-4.6) and 4.4 (segment prolongation: climb earlier, inside
the covering segment, and penalise the lost coverage, eq. 4.7).

Profiles are altitudes z over horizontal arc length s (metres); between knots z is linear.
A profile is *feasible* for requirements z_req and limits (climb, dive) when

    z_i >= z_req_i,   z_{i+1} - z_i <= tan(climb) ds_i,   z_i - z_{i+1} <= tan(dive) ds_i.

`lowest_profile` returns the pointwise-lowest feasible profile, exactly (with respect to the
sampled requirement; between samples the requirement is not seen) and in linear time:

    z_i = max_j ( z_req_j - cost(j -> i) ),  cost = tan(dive)(s_i - s_j) for j <= i,
                                                    tan(climb)(s_j - s_i) for j >= i,

computed by one forward pass z_i = max(z_req_i, z_{i-1} - tan(dive) ds) and one backward pass
z_i = max(z_i, z_{i+1} - tan(climb) ds), both written as running maxima (np.maximum.accumulate).
Each term is a feasible "tent" through one requirement sample, so their maximum is feasible, and
any feasible profile lies above every tent, so nothing feasible is lower anywhere.

`thesis_envelope` is the thesis's construction, kept for comparison: split at the highest point,
significant points by cross products with the ascend/descend vector w = (delta, delta tan psi),
discard points under the chords (the cross-product hull test), raise the rest onto the chords.
It is unimodal (it never dips between two obstacles) and, being a convex envelope, starts its
climb as early as the chord allows rather than as late as the climb limit allows, so it is
never lower and usually higher than `lowest_profile`.

Prolongation (4.4): `lift_connection` solves the profile over [end of covering segment A] +
[maneuver] + [start of covering segment B]; the lengths of A and B flown above coverage altitude
are the lost coverage, and `penalty` is eq. 4.7 with the sign that makes it a cost,
p = k (x_o - x_n) = k * lost.

Vertical transitions (`round_profile`, beyond the thesis, in `planner.curves.pullup`): the
slope-limited profile is rounded to the pull-up radius, so every change of flight-path angle is
an arc the aircraft can fly; `lift_connection` rounds a connection's profile the same way.

Connections hold their height (`fill_valleys`, `fill_connection_valleys`): a maneuver that
crosses a tree line, turns beyond it and crosses back needs no dip between the two crossings, and
none is useful (nothing is covered there). The lowest profile would dive into that gap and pull
up again, in the middle of a banked turn, at up to twice the load factor. As in the thesis's
envelope, which is unimodal, the requirement of every maneuver is raised to its
"water level" min(max over s' <= s, max over s' >= s) before the profile is solved; the
covering segments and what they lose are unchanged, since only the part between the first and
the last of a maneuver's highest requirements is raised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.curves.pullup import (
    ROUND_STEP_M,
    check_angles,
    check_profile,
    nonneg,
    round_profile,
    round_uniform,
    shifted_max,
    slope_limited,
)

__all__ = [
    "LiftResult",
    "drop_straight_knots",
    "fill_connection_valleys",
    "fill_valleys",
    "lift_connection",
    "lowest_profile",
    "penalty",
    "round_profile",
    "share_above",
    "shifted_max",
    "thesis_envelope",
]


def lowest_profile(
    s_m: np.ndarray,
    z_req_m: np.ndarray,
    max_climb_rad: float,
    max_dive_rad: float,
    *,
    check: bool = True,
) -> np.ndarray:
    """The lowest z >= z_req whose slope is within +tan(climb) / -tan(dive) in s (exact, O(n)).

    s_m (n,) strictly increasing, not necessarily uniform. z_req_m (n,) or a batch (..., n) of
    requirement profiles over the same s; the result has the shape of z_req_m. Climbing happens
    ahead of a tall sample, diving after it (s is the direction of travel). `check` False
    skips the input checks (a caller that built s and z_req so: the tour's million samples).
    """
    if check:
        s, r = check_profile(s_m, z_req_m)
    else:
        s, r = np.asarray(s_m, dtype=float), np.asarray(z_req_m, dtype=float)
    tc, td = check_angles(max_climb_rad, max_dive_rad)
    return slope_limited(s, r, tc, td)


def fill_valleys(z_m: np.ndarray) -> np.ndarray:
    """Every dip filled to the lower of the highest points on either side of it (1-D)."""
    z = np.asarray(z_m, dtype=float)
    if z.size == 0:
        return z.copy()
    return np.minimum(np.maximum.accumulate(z), np.maximum.accumulate(z[::-1])[::-1])


def fill_connection_valleys(z_req_m: np.ndarray, is_cover: np.ndarray, closed: bool) -> np.ndarray:
    """`fill_valleys` over every run of samples outside the covering segments (`is_cover` False):
    each maneuver between two segments holds its height between its obstacle crossings. On a
    closed tour (samples 0 and -1 the same point) a run may wrap around the start."""
    z = np.array(z_req_m, dtype=float)
    off = ~np.asarray(is_cover, dtype=bool)
    if z.shape != off.shape or z.ndim != 1:
        raise ValueError("z_req_m and is_cover must be 1-D arrays of the same length")
    n = z.size
    if n == 0 or not off.any():
        return z
    if off.all():
        return fill_valleys(z) if not closed else z
    ring = n - 1 if closed else n  # a closed tour's last sample repeats its first
    shift = 0
    if closed and off[0]:
        shift = int(np.flatnonzero(~off[:ring])[0])  # start the ring at a covering sample
    idx = (np.arange(ring) + shift) % ring
    zz, oo = z[idx], off[idx]
    edges = np.flatnonzero(np.diff(np.concatenate([[0], oo.astype(np.int8), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        zz[a:b] = fill_valleys(zz[a:b])
    z[idx] = zz
    if closed:
        z[-1] = z[0]
    return z


def _monotone_envelope(s: np.ndarray, r: np.ndarray, t: float) -> np.ndarray:
    """Thesis envelope of one part that rises (in the order given) to its last point, the peak.

    Walking back from the peak, a point is significant when it sticks out above the climb line
    drawn back from the last significant point: with w = (delta, delta t) and q the vector from
    the point to that significant point, cross(w, q) = delta (q_z - t q_s) < 0 (q is flatter than
    w). Significant points that are at or below the chord from the new one to the one before them
    are discarded (cross product of the two chord vectors; this removes in particular every point
    at or below the new one's height), as long as that chord is no steeper than w. Insignificant
    points are raised onto the chords between significant points; before the first one, onto its
    climb line.
    """
    n = len(s)
    stack = [n - 1]  # indices of significant points, peak first (s decreasing)
    for i in range(n - 2, -1, -1):
        c = stack[-1]
        qs, qz = s[c] - s[i], r[c] - r[i]
        if qz - t * qs >= 0.0:  # cross(w, q) >= 0: on or below the climb line, insignificant
            continue
        while len(stack) >= 2:
            a, b = stack[-1], stack[-2]
            # a is between i and b; discard a if it is on or below the chord i -> b and that
            # chord respects the climb limit.
            below = (s[a] - s[i]) * (r[b] - r[i]) - (r[a] - r[i]) * (s[b] - s[i]) >= 0.0
            if below and (r[b] - r[i]) <= t * (s[b] - s[i]):
                stack.pop()
            else:
                break
        stack.append(i)
    knots = np.array(stack[::-1])
    z = np.interp(s, s[knots], r[knots])
    first = knots[0]
    z[:first] = r[first] - t * (s[first] - s[:first])
    return np.maximum(z, r)


def thesis_envelope(
    s_m: np.ndarray, z_req_m: np.ndarray, max_climb_rad: float, max_dive_rad: float
) -> np.ndarray:
    """The thesis's convex envelope (4.3), feasible for the limits; never below lowest_profile.

    Split at the highest requirement (first one if several): the part up to it climbs, the part
    after it descends; each part is built by `_monotone_envelope` (the descending part mirrored,
    with tan(dive)). This is a reference implementation with a Python loop over samples (a stack,
    linear time); the planner uses `lowest_profile`.
    """
    s, r = check_profile(s_m, z_req_m)
    if r.ndim != 1:
        raise ValueError("thesis_envelope takes one profile (z_req_m 1-D)")
    tc, td = check_angles(max_climb_rad, max_dive_rad)
    h = int(np.argmax(r))
    up = _monotone_envelope(s[: h + 1], r[: h + 1], tc)
    down = _monotone_envelope(-s[h:][::-1], r[h:][::-1], td)[::-1]
    return np.concatenate([up, down[1:]])


@dataclass(frozen=True, eq=False)
class LiftResult:
    """The altitude profile of one connection: end of segment A, maneuver, start of segment B.

    s_m, z_m: profile knots over the whole domain, s = 0 at the start of A's exit part (the last
    `exit_len_m` of A); the maneuver spans [maneuver_start_s_m, maneuver_end_s_m]; z is linear in
    between knots. lost_exit_m / lost_entry_m: lengths of A (back from its end) and of B (from its
    start) flown above coverage altitude. feasible False means the climb (descent) would have to
    start before A's (end after B's) available length: then the lost length is the whole
    available length and start_excess_m (end_excess_m) says how far above coverage altitude the
    aircraft must already be at s = 0 (still be at the end). lifted: the profile leaves coverage
    altitude anywhere.
    """

    s_m: np.ndarray
    z_m: np.ndarray
    maneuver_start_s_m: float
    maneuver_end_s_m: float
    lost_exit_m: float
    lost_entry_m: float
    maneuver_length_3d_m: float
    max_alt_m: float
    lifted: bool
    feasible: bool
    start_excess_m: float
    end_excess_m: float

    @property
    def lost_m(self) -> float:
        """Total covering length flown above coverage altitude (x_o - x_n of eq. 4.7)."""
        return self.lost_exit_m + self.lost_entry_m

    def maneuver_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """Knots (s from the maneuver start, z) of the maneuver part only."""
        m = (self.s_m >= self.maneuver_start_s_m) & (self.s_m <= self.maneuver_end_s_m)
        return self.s_m[m] - self.maneuver_start_s_m, self.z_m[m]


def lift_connection(
    exit_len_m: float,
    maneuver_s_m: np.ndarray,
    maneuver_z_req_m: np.ndarray,
    entry_len_m: float,
    coverage_alt_m: float,
    max_climb_rad: float,
    max_dive_rad: float,
    step_m: float | None = None,
    alt_tol_m: float = 1e-6,
    pull_up_radius_m: float = 0.0,
    coverage_band_m: float = 0.0,
    coverage_slopes: tuple[float, float] | None = None,
) -> LiftResult:
    """Lowest profile from the end of covering segment A over a maneuver into segment B (4.4).

    exit_len_m: available length at the end of A (at most its length); entry_len_m: same at the
    start of B. maneuver_s_m (n,) strictly increasing sample positions along the maneuver (it is
    shifted to start at 0, so it spans maneuver_s_m[-1] - maneuver_s_m[0]); maneuver_z_req_m (n,)
    the altitudes the obstacles require there (e.g. ObstacleField.required_alt_m of the samples),
    raised to at least coverage_alt_m. On A and B the requirement is coverage_alt_m; the aircraft
    is at coverage altitude at both far ends when that is feasible.

    The A and B parts are represented exactly by their few kinks (where the climb starts, where
    the descent ends), so step_m is optional: when given, extra knots at most step_m apart are
    added on A and B (for consumers that want uniform knots; the profile is unchanged). A lift
    smaller than alt_tol_m is not counted as lifted or lost.

    pull_up_radius_m > 0: the whole profile (A, maneuver, B) goes through `round_profile`, so
    the climb starts earlier and the lost lengths grow by what the pull-up and push-over arcs
    take; start_excess_m / end_excess_m are then the rounded profile's height above coverage
    altitude at s = 0 / at the end.

    coverage_band_m > 0: the lost lengths are those flown more than this above coverage
    altitude (the camera's altitude band), not merely above it. coverage_slopes (climb, dive
    tangents, `Mission.coverage_slopes`): length climbing or diving more steeply is lost too.
    """
    exit_len = nonneg("exit_len_m", exit_len_m)
    entry_len = nonneg("entry_len_m", entry_len_m)
    if not math.isfinite(coverage_alt_m) or coverage_alt_m <= 0.0:
        raise ValueError(f"coverage_alt_m must be finite and > 0, got {coverage_alt_m!r}")
    if step_m is not None and not (math.isfinite(step_m) and step_m > 0.0):
        raise ValueError(f"step_m must be finite and > 0, got {step_m!r}")
    s_man, r_man = check_profile(maneuver_s_m, maneuver_z_req_m)
    if r_man.ndim != 1:
        raise ValueError("maneuver_z_req_m must be 1-D")
    tc, td = check_angles(max_climb_rad, max_dive_rad)
    c = float(coverage_alt_m)
    man_len = float(s_man[-1] - s_man[0])
    s0, s1 = exit_len, exit_len + man_len
    total = s1 + entry_len

    s_mid = s_man - s_man[0] + exit_len
    r_mid = fill_valleys(np.maximum(r_man, c))
    z_mid = slope_limited(s_mid, r_mid, tc, td)
    # The segments' own requirement (c at every point of A and B) adds tents that are flat at c,
    # so the maneuver part is unchanged by them; A and B carry a single climb (descent) line.
    s_a, z_a, lost_exit, start_excess, ok_a = _climb_on_exit(
        float(z_mid[0]), c, tc, exit_len, s0, alt_tol_m
    )
    s_b, z_b, lost_entry, end_excess, ok_b = _descent_on_entry(
        float(z_mid[-1]), c, td, entry_len, s1, total, alt_tol_m
    )
    feasible = ok_a and ok_b
    s_all, z_all = _joined(s_a, z_a, s_mid, z_mid, s_b, z_b)
    length_3d = float(np.sum(np.hypot(np.diff(s_mid), np.diff(z_mid))))
    radius = nonneg("pull_up_radius_m", pull_up_radius_m)
    if radius > 0.0 and float(np.max(z_all)) > c + alt_tol_m and total > 0.0:
        s_all, z_all, length_3d, lost_exit, lost_entry, start_excess, end_excess = _rounded(
            s_all, z_all, radius, tc, td, c + alt_tol_m, c, s0, s1, total
        )
        feasible = start_excess == 0.0 and end_excess == 0.0
    if step_m is not None:
        s_all, z_all = _with_segment_grid(s_all, z_all, step_m, exit_len, entry_len, s0, s1, total)

    band = nonneg("coverage_band_m", coverage_band_m)
    if band > alt_tol_m or coverage_slopes is not None:
        thr = c + max(band, alt_tol_m)
        lost_exit = _length_above(s_all, z_all, thr, 0.0, s0, coverage_slopes)
        lost_entry = _length_above(s_all, z_all, thr, s1, total, coverage_slopes)
    max_alt = float(np.max(z_all))
    return LiftResult(
        s_m=s_all,
        z_m=z_all,
        maneuver_start_s_m=s0,
        maneuver_end_s_m=s1,
        lost_exit_m=float(lost_exit),
        lost_entry_m=float(lost_entry),
        maneuver_length_3d_m=length_3d,
        max_alt_m=max_alt,
        lifted=bool(max_alt > c + alt_tol_m),
        feasible=feasible,
        start_excess_m=float(start_excess),
        end_excess_m=float(end_excess),
    )


def _joined(s_a, z_a, s_mid, z_mid, s_b, z_b):
    """The knots of A, the maneuver and B end to end, without the duplicates that zero-length
    parts and kinks at a segment end give."""
    s_all = np.concatenate([s_a, s_mid, s_b])
    z_all = np.concatenate([z_a, z_mid, z_b])
    if s_all.size > 1:
        keep = np.concatenate([[True], np.diff(s_all) > 0.0])
        s_all, z_all = s_all[keep], z_all[keep]
    return s_all, z_all


def _climb_on_exit(z_start: float, c: float, tc: float, exit_len: float, s0: float, tol: float):
    """Knots on A (the climb line to the maneuver's start altitude `z_start`), the length of A
    lost, how far above c the aircraft must already be at s = 0, and whether the climb fits
    on A (then that excess is 0)."""
    lift_a = z_start - c
    if lift_a > tol:
        d = lift_a / tc if tc > 0.0 else math.inf
        if d <= exit_len:  # climb starts d before the end of A, at coverage altitude
            return [0.0, s0 - d], [c, c], d, 0.0, True
        # would have to start climbing before A: arrive high
        start_excess = lift_a - tc * exit_len
        return [0.0], [c + start_excess], exit_len, start_excess, False
    return [0.0], [z_start], 0.0, 0.0, True


def _descent_on_entry(
    z_end: float, c: float, td: float, entry_len: float, s1: float, total: float, tol: float
):
    """Knots on B (the descent line from the maneuver's end altitude `z_end`), the length of B
    lost, how far above c the aircraft still is at the end, and whether the descent fits on B
    (then that excess is 0)."""
    lift_b = z_end - c
    if lift_b > tol:
        d = lift_b / td if td > 0.0 else math.inf
        if d <= entry_len:  # descent ends d after the start of B
            return [s1 + d, total], [c, c], d, 0.0, True
        end_excess = lift_b - td * entry_len
        return [total], [c + end_excess], entry_len, end_excess, False
    return [total], [z_end], 0.0, 0.0, True


def _rounded(s_all, z_all, radius, tc, td, thr, c, s0, s1, total):
    """The connection's profile through `round_profile` (pull-up radius `radius`): its knots,
    the maneuver's 3D length, the lengths of A and B above `thr`, and the excesses at the
    ends."""
    u = np.linspace(0.0, total, max(2, math.ceil(total / ROUND_STEP_M) + 1))
    zu = round_uniform(np.interp(u, s_all, z_all), float(u[1]), radius, tc, td)
    lost_exit = _length_above(u, zu, thr, 0.0, s0)
    lost_entry = _length_above(u, zu, thr, s1, total)
    start_excess = max(float(zu[0]) - c, 0.0) if zu[0] > thr else 0.0
    end_excess = max(float(zu[-1]) - c, 0.0) if zu[-1] > thr else 0.0
    s_new, z_new = drop_straight_knots(u, zu)
    s_m3 = np.union1d(u[(u > s0) & (u < s1)], [s0, s1])
    z_m3 = np.interp(s_m3, u, zu)
    length_3d = float(np.sum(np.hypot(np.diff(s_m3), np.diff(z_m3))))
    return s_new, z_new, length_3d, lost_exit, lost_entry, start_excess, end_excess


def _with_segment_grid(s_all, z_all, step_m, exit_len, entry_len, s0, s1, total):
    """The knots with extra ones at most `step_m` apart on A and B (the profile unchanged)."""
    grids = []
    if exit_len > 0.0:
        grids.append(np.linspace(0.0, s0, math.ceil(exit_len / step_m) + 1))
    if entry_len > 0.0:
        grids.append(np.linspace(s1, total, math.ceil(entry_len / step_m) + 1))
    if grids:
        s_new = np.union1d(s_all, np.concatenate(grids))
        z_all = np.interp(s_new, s_all, z_all)
        s_all = s_new
    return s_all, z_all


def _length_above(
    u: np.ndarray,
    z: np.ndarray,
    thr: float,
    lo: float,
    hi: float,
    slopes: tuple[float, float] | None = None,
) -> float:
    """Horizontal length within [lo, hi] where the piecewise-linear z(u) is above thr (or,
    with `slopes`, climbs or dives more steeply than them)."""
    if hi <= lo:
        return 0.0
    x = np.union1d(u[(u > lo) & (u < hi)], [lo, hi])
    zx = np.interp(x, u, z)
    ds = np.diff(x)
    return float(np.sum(ds * share_above(zx[:-1], zx[1:], thr, ds, slopes)))


def share_above(
    za: np.ndarray,
    zb: np.ndarray,
    thr: float,
    ds: np.ndarray | None = None,
    slopes: tuple[float, float] | None = None,
) -> np.ndarray:
    """Share of each linear piece from za to zb (horizontal length) that is above thr; with
    `slopes` = (climb, dive) tangents and the pieces' lengths ds, a piece climbing or diving
    more steeply than that counts whole (the camera's tilt limit)."""
    low, high = np.minimum(za, zb), np.maximum(za, zb)
    span = np.where(high - low > 1e-12, high - low, 1.0)
    share = np.where(low > thr, 1.0, np.where(high <= thr, 0.0, (high - thr) / span))
    if slopes is not None and ds is not None:
        slope = (zb - za) / np.maximum(ds, 1e-12)
        share = np.where((slope > slopes[0] + 1e-9) | (slope < -slopes[1] - 1e-9), 1.0, share)
    return share


def drop_straight_knots(s: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The knots of a piecewise-linear profile where its slope changes (and both ends)."""
    if s.size < 3:
        return s, z
    slope = np.diff(z) / np.diff(s)
    bend = np.concatenate([[True], np.abs(np.diff(slope)) > 1e-9, [True]])
    return s[bend], z[bend]


def penalty(lost_m: float | np.ndarray, k: float) -> float | np.ndarray:
    """Thesis eq. 4.7 as a cost: p = k (x_o - x_n) = k * lost, lost = covering length given up.

    The thesis writes k (x_n - x_o) with x_n the new (shorter) length, which is negative; the cost
    added to the maneuver length in the distance matrix is its magnitude. Vectorised over lost_m.
    """
    if not math.isfinite(k) or k < 0.0:
        raise ValueError(f"penalty constant k must be finite and >= 0, got {k!r}")
    lost = np.asarray(lost_m, dtype=float)
    if not np.all(np.isfinite(lost)) or np.any(lost < 0.0):
        raise ValueError("lost_m must be finite and >= 0")
    p = k * lost
    return float(p) if p.ndim == 0 else p
