"""An independent check that a planned trajectory is flyable and clear of obstacles.

Independent of the planner's own code: it does not import `planner.curves.lift`,
`planner.geometry.obstacles`
or the planner's helpers, and evaluates the geometry with its own formulas and shapely. It
reads only the trajectory's data (`planner.curves.trajectory.Trajectory`: primitives and altitude
knots) and the mission's limits, and checks the four properties the planner promises:

1. Continuity: each primitive starts where the previous one ends, in position and heading
   (and a closed tour ends where it starts). End of a constant-curvature primitive of
   curvature k and length L from (x0, y0, psi0): psi1 = psi0 + k L,
   x1 = x0 + (sin psi1 - sin psi0) / k, y1 = y0 - (cos psi1 - cos psi0) / k (a line for k = 0).
2. Curvature: |k| <= 1 / R for every primitive (the Dubins car of the thesis, section 2.2,
   Dubins 1957), and the Menger curvature 4 A / (a b c) of every three consecutive samples
   (the circle through them) does not exceed 1 / R either: this sees heading kinks and
   mis-stated curvatures the declared numbers would hide. Clothoids (the ramps of
   continuous-curvature turns) are integrated by the check's own rule
   (`sim.evaluate.curvature_check`); for plans of continuous turns (`turns`), the curvature is
   continuous and changes within the roll-rate bound (there too; in a wind, the air-relative
   curvature's rate, which the bank follows: `curvature_check.check_continuity_in_wind`).
3. Climb and dive: every slope of the altitude profile, atan(dz / ds), lies within
   [-max_dive, +max_climb] (the Dubins airplane's flight-path limits, Owen et al. 2014; thesis
   4.3, eqs. 4.1-4.6), the profile covers [0, length] and stays above the ground. With a
   pull-up radius R_v > 0, the profile's curvature in the vertical plane (over air distance
   in a wind), measured on a 2 m grid as the change of flight-path angle per metre flown, stays
   within (1 + 10 %) / R_v. The grid and the tolerance absorb reading the planner's 0.5 m
   arcs at its uneven samples (up to 16 % on a 1 m grid in a wind); a sharp corner of 5 deg
   still reads as a radius of 23 m.
   With a load-factor limit, the turn and the pull-up together stay within it
   (`sim.evaluate.load_check`).
4. Obstacles: no sample, at a step finer than the planner's (default 0.1 m, against the
   planner's 0.5 m), enters an obstacle's clearance volume
   { (x, y, z) : d_h((x, y), footprint) < c_h and z < height + c_v } (thesis 4.3), d_h
   computed by shapely. A horizontal tolerance (default 1 cm) absorbs the sagitta of a
   0.5 m chord across a round 5 m corner of the grown footprint (0.25 / 40 = 6 mm), which the
   planner's sampled requirement cannot see.

`check_plan` returns a `PlanCheck` (the figures and the list of problems); `require_valid`
raises `PlanCheckError` (a `UserError`: the CLI prints one line and exits 2) when there is any.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.curves.trajectory import Trajectory
from planner.mission import Mission, Obstacle
from sim.errors import UserError
from sim.evaluate.curvature_check import (
    check_continuity,
    clothoid_ends,
    clothoid_points,
    rate_limit_1pm2,
)
from sim.evaluate.load_check import (
    check_load_factor,
    max_vertical_curvature_1pm,
    wind_triangle,
)

__all__ = [
    "PlanCheck",
    "PlanCheckError",
    "check_mission_trajectory",
    "check_plan",
    "check_step_m",
    "check_trajectory",
    "require_valid",
    "require_valid_trajectory",
]

DEFAULT_STEP_M = 0.1
SAMPLE_BLOCK = 1 << 18  # points sampled (and their Menger curvature) at a time: ~2 MB an array
POSITION_TOL_M = 1e-6
HEADING_TOL_RAD = 1e-6
# With a planning wind the trochoids are fitted with chained arcs whose course kinks by < 0.02
# deg (planner.curves.trochoid); the air turn rate is measured by finite differences of the samples.
WIND_HEADING_TOL_RAD = math.radians(0.05)
WIND_RATE_REL_TOL = 0.02
WIND_RATE_BASELINE_M = 2.0
CURVATURE_REL_TOL = 1e-6
SLOPE_TOL_RAD = 1e-6
HORIZONTAL_TOL_M = 0.01
VERTICAL_TOL_M = 1e-6
VERTICAL_CURVATURE_REL_TOL = 0.10


class PlanCheckError(UserError):
    """A plan that failed the independent check: it must not be written or flown."""


@dataclass(frozen=True)
class PlanCheck:
    """What the check measured. `problems` empty means the plan passed.

    `min_margin_m` is the smallest, over the samples near an obstacle, of
    max(d_h - c_h, z - (height + c_v)): how far outside the nearest clearance volume the path
    stays (negative: inside). None without obstacles (or no sample near one).
    """

    problems: tuple[str, ...]
    n_samples: int
    step_m: float
    max_position_gap_m: float
    max_heading_jump_rad: float
    max_curvature_1pm: float
    max_sample_curvature_1pm: float
    max_climb_rad: float
    max_dive_rad: float
    max_vertical_curvature_1pm: float
    min_alt_m: float
    min_margin_m: float | None
    n_violating_samples: int
    max_load_factor: float = 1.0
    # continuous turns only (else 0): the largest curvature step at a joint, sampled rate
    max_curvature_step_1pm: float = 0.0
    max_curvature_rate_1pm2: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.problems


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def _ends(x0, y0, p0, k, L, sig=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """End poses of primitives (vectorised); the arc formula for |k| > 0, the line otherwise,
    clothoids (sharpness `sig` != 0) by `curvature_check.clothoid_ends`."""
    p1 = p0 + k * L
    line = np.abs(k) < 1e-12
    ks = np.where(line, 1.0, k)
    x1 = np.where(line, x0 + L * np.cos(p0), x0 + (np.sin(p1) - np.sin(p0)) / ks)
    y1 = np.where(line, y0 + L * np.sin(p0), y0 - (np.cos(p1) - np.cos(p0)) / ks)
    spiral = np.flatnonzero(sig != 0.0) if sig is not None else np.zeros(0, dtype=np.int64)
    if spiral.size:
        i = spiral
        x1[i], y1[i], p1[i] = clothoid_ends(x0[i], y0[i], p0[i], k[i], sig[i], L[i])
    return x1, y1, p1


def _samples(x0, y0, p0, k, L, step_m: float, sig):
    """Points every <= step_m along every primitive (both ends included), own formulas: lines
    and arcs in closed form, `SAMPLE_BLOCK` points at a time (the temporaries stay small on any
    tour), then clothoids stepwise (`curvature_check.clothoid_points`: all, its sums span them)."""
    n = np.maximum(1, np.ceil(L / step_m).astype(np.int64))
    first = np.concatenate([[0], np.cumsum(n)])  # each primitive's first point; then the end
    s0 = np.concatenate([[0.0], np.cumsum(L)])
    blocks, a = [], 0
    while a < len(L):
        j = int(np.searchsorted(first, first[a] + SAMPLE_BLOCK, "right")) - 1
        b = min(max(a + 1, j), len(L))  # whole primitives, one at least
        owner = np.repeat(np.arange(a, b), n[a:b])
        u = (np.arange(owner.size) - (first[owner] - first[a])) * (L[owner] / n[owner])
        if b == len(L):  # the last point of the last primitive
            owner, u = np.concatenate([owner, [b - 1]]), np.concatenate([u, [L[-1]]])
        bx, by, _ = _ends(x0[owner], y0[owner], p0[owner], k[owner], u)  # clothoids: below
        blocks.append((s0[owner] + u, bx, by))
        a = b
    s, x, y = (c[0] if len(c) == 1 else np.concatenate(c) for c in zip(*blocks, strict=True))
    del blocks  # the pieces, once joined
    i = np.flatnonzero(sig != 0.0)  # the clothoids
    if i.size:
        cx, cy = clothoid_points(x0[i], y0[i], p0[i], k[i], sig[i], L[i], n[i])
        # each clothoid's n + 1 points but its end (the next primitive's start), in the order
        # of the samples; the end too where the clothoid is the last primitive
        keep = np.ones(cx.size, dtype=bool)
        keep[np.cumsum(n[i] + 1) - 1] = False
        on_spiral = np.repeat(sig != 0.0, n)
        x[:-1][on_spiral], y[:-1][on_spiral] = cx[keep], cy[keep]
        if sig[-1] != 0.0:
            x[-1], y[-1] = cx[-1], cy[-1]
    return s, x, y


def _menger(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Curvature of the circle through each three consecutive points, 4 A / (a b c), computed
    `SAMPLE_BLOCK` points at a time."""
    out = []
    for a in range(0, max(x.size - 2, 0), SAMPLE_BLOCK):
        xs, ys = x[a : a + SAMPLE_BLOCK + 2], y[a : a + SAMPLE_BLOCK + 2]
        ax, ay = xs[1:-1] - xs[:-2], ys[1:-1] - ys[:-2]
        bx, by = xs[2:] - xs[1:-1], ys[2:] - ys[1:-1]
        cross = ax * by - ay * bx  # twice the signed area
        den = np.hypot(ax, ay) * np.hypot(bx, by) * np.hypot(xs[2:] - xs[:-2], ys[2:] - ys[:-2])
        with np.errstate(divide="ignore", invalid="ignore"):
            out.append(np.where(den > 1e-12, 2.0 * np.abs(cross) / den, 0.0))
    return np.zeros(0) if not out else out[0] if len(out) == 1 else np.concatenate(out)


def _obstacle_margins(
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    obstacles: Sequence[Obstacle],
    clearance_h_m: float,
    clearance_v_m: float,
    horizontal_tol_m: float,
    vertical_tol_m: float,
) -> tuple[float | None, np.ndarray, list[str]]:
    """Min margin, mask of violating samples, and one line per violated obstacle."""
    bad = np.zeros(x.shape, dtype=bool)
    lines: list[str] = []
    best: float | None = None
    reach = clearance_h_m + 1.0
    for i, ob in enumerate(obstacles):
        poly = Polygon(ob.polygon_xy)
        x0, y0, x1, y1 = poly.bounds
        near = np.flatnonzero(
            (x >= x0 - reach) & (x <= x1 + reach) & (y >= y0 - reach) & (y <= y1 + reach)
        )
        if near.size == 0:
            continue
        shapely.prepare(poly)
        d = shapely.distance(poly, shapely.points(x[near], y[near]))
        top = ob.height_m + clearance_v_m
        margin = np.maximum(d - clearance_h_m, z[near] - top)
        m = float(margin.min())
        best = m if best is None else min(best, m)
        hit = (d < clearance_h_m - horizontal_tol_m) & (z[near] < top - vertical_tol_m)
        if hit.any():
            bad[near[hit]] = True
            j = near[hit][np.argmin(margin[hit])]
            name = ob.name or f"obstacles[{i}]"
            lines.append(
                f"{int(hit.sum())} samples inside the clearance volume of {name!r}, deepest at "
                f"({x[j]:.2f}, {y[j]:.2f}, {z[j]:.2f}) m (needs z >= {top:.2f} m within "
                f"{clearance_h_m:g} m)"
            )
    return best, bad, lines


def _require_positive(**values: float) -> None:
    for name, v in values.items():
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {v!r}")


def check_trajectory(
    traj: Trajectory,
    *,
    turn_radius_m: float,
    max_climb_rad: float,
    max_dive_rad: float,
    obstacles: Sequence[Obstacle] = (),
    clearance_h_m: float = 0.0,
    clearance_v_m: float = 0.0,
    step_m: float = DEFAULT_STEP_M,
    horizontal_tol_m: float = HORIZONTAL_TOL_M,
    vertical_tol_m: float = VERTICAL_TOL_M,
    airspeed_mps: float = 17.0,
    wind_enu_mps: tuple[float, float] = (0.0, 0.0),
    pull_up_radius_m: float = 0.0,
    load_factor_max: float = 0.0,
    curvature_rate_max_1pm2: float | None = None,
) -> PlanCheck:
    """Check continuity, curvature, climb/dive and obstacle clearance of `traj` (module doc).

    With a planning wind (`wind_enu_mps`, the air's velocity), the limits hold relative to the
    air, as the aircraft flies them: from the ground course at every sample the wind triangle
    gives the ground speed Vg and the air heading; the air heading's turn rate must stay within
    V / R and the ground slope within tan(limit) V / Vg; heading joints of the fitted trochoid
    arcs may kink by `WIND_HEADING_TOL_RAD`. `load_factor_max` > 0: the turn and the pull-up
    together stay within it (`load_check.check_load_factor`). `curvature_rate_max_1pm2` (continuous
    turns; None for Dubins, whose steps are by design): the curvature is continuous and changes
    no faster (`curvature_check.check_continuity`; in a wind the air-relative curvature)."""
    turn = {"turn_radius_m": turn_radius_m, "max_climb_rad": max_climb_rad}
    _require_positive(**turn, max_dive_rad=max_dive_rad, step_m=step_m)
    problems: list[str] = []
    if not traj.primitives:
        raise ValueError("the trajectory has no primitives")
    a = _primitive_table(traj, problems)
    wx, wy = float(wind_enu_mps[0]), float(wind_enu_mps[1])
    windy = math.hypot(wx, wy) > 1e-9
    # 1. continuity
    max_gap, max_jump, scale = _check_continuity(a, traj.closed, windy, problems)
    # 2. curvature
    s, x, y, max_k, max_mk, vg_int = _check_curvature(
        a, turn_radius_m, step_m, scale, airspeed_mps, (wx, wy) if windy else None, problems
    )
    k_step = k_rate = 0.0
    if curvature_rate_max_1pm2 is not None:
        air = (airspeed_mps, wx, wy) if windy else None
        k_step, k_rate = check_continuity(
            a, traj.closed, s, x, y, curvature_rate_max_1pm2, problems, air
        )
    # 3. climb and dive
    z, max_climb, max_dive, max_kv, min_alt = _check_profile(
        traj,
        s,
        float(a[:, 3].sum()),
        vg_int if windy else None,
        max_climb_rad,
        max_dive_rad,
        airspeed_mps,
        pull_up_radius_m,
        problems,
    )
    wind = (wx, wy) if windy else None
    n_max_seen = check_load_factor(
        s, x, y, z, airspeed_mps, wind, pull_up_radius_m, load_factor_max, problems
    )
    # 4. obstacles
    margin: float | None = None
    n_bad = 0
    if obstacles and np.all(np.isfinite(z)):
        margin, bad, lines = _obstacle_margins(
            x,
            y,
            z,
            obstacles,
            clearance_h_m,
            clearance_v_m,
            horizontal_tol_m,
            vertical_tol_m,
        )
        n_bad = int(bad.sum())
        problems.extend(lines)
    return PlanCheck(
        problems=tuple(problems),
        n_samples=int(s.size),
        step_m=float(step_m),
        max_position_gap_m=max_gap,
        max_heading_jump_rad=max_jump,
        max_curvature_1pm=max_k,
        max_sample_curvature_1pm=max_mk,
        max_climb_rad=max_climb,
        max_dive_rad=max_dive,
        max_vertical_curvature_1pm=max_kv,
        min_alt_m=min_alt,
        min_margin_m=margin,
        n_violating_samples=n_bad,
        max_load_factor=n_max_seen,
        max_curvature_step_1pm=k_step,
        max_curvature_rate_1pm2=k_rate,
    )


def _primitive_table(traj: Trajectory, problems: list[str]) -> np.ndarray:
    """The primitives as rows (x0_m, y0_m, yaw0_rad, length_m, curvature_1pm, sharpness_1pm2);
    a non-finite number (then zeroed) or a negative length (then 0) is a problem."""
    prims = traj.primitives
    a = np.array(
        [[p.x0_m, p.y0_m, p.yaw0_rad, p.length_m, p.curvature_1pm, p.sharpness_1pm2] for p in prims]
    )
    if not np.all(np.isfinite(a)):
        i = int(np.flatnonzero(~np.all(np.isfinite(a), axis=1))[0])
        problems.append(f"primitive {i} has a non-finite number")
        a = np.nan_to_num(a)
    L = a[:, 3]
    if np.any(L < 0.0):
        problems.append(f"primitive {int(np.flatnonzero(L < 0)[0])} has a negative length")
        a[:, 3] = np.maximum(L, 0.0)
    return a


def _check_continuity(
    a: np.ndarray, closed: bool, windy: bool, problems: list[str]
) -> tuple[float, float, float]:
    """Check 1 (module doc): the largest position gap and heading jump between consecutive
    primitives, and the trajectory's scale (m) the position tolerance is relative to."""
    x0, y0, p0, L, k, sig = a.T
    x1, y1, p1 = _ends(x0, y0, p0, k, L, sig)
    if closed:
        nx, ny, npsi = np.roll(x0, -1), np.roll(y0, -1), np.roll(p0, -1)
        idx = np.arange(len(a))
    else:
        nx, ny, npsi = x0[1:], y0[1:], p0[1:]
        x1, y1, p1 = x1[:-1], y1[:-1], p1[:-1]
        idx = np.arange(len(a) - 1)
    gap = np.hypot(nx - x1, ny - y1)
    jump = np.abs(_wrap(npsi - p1))
    max_gap = float(gap.max()) if gap.size else 0.0
    max_jump = float(jump.max()) if jump.size else 0.0
    scale = max(1.0, float(np.abs(a[:, :2]).max()), float(L.sum()))
    pos_tol = POSITION_TOL_M * scale
    if max_gap > pos_tol:
        i = int(idx[np.argmax(gap)])
        problems.append(
            f"position jumps {max_gap:.4g} m between primitive {i} and the next (continuity)"
        )
    if max_jump > (WIND_HEADING_TOL_RAD if windy else HEADING_TOL_RAD):
        i = int(idx[np.argmax(jump)])
        problems.append(
            f"heading jumps {math.degrees(max_jump):.4g} deg between primitive {i} and the next"
        )
    return max_gap, max_jump, scale


def _check_curvature(
    a: np.ndarray,
    turn_radius_m: float,
    step_m: float,
    scale: float,
    airspeed_mps: float,
    wind: tuple[float, float] | None,
    problems: list[str],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float, np.ndarray | None]:
    """Check 2 (module doc) on the declared curvatures and on samples every <= step_m; in a
    `wind`, the air-relative turn rate instead of the samples' curvature. Returns the samples
    (s, x, y), the largest declared and sampled curvature, and the ground speed of each sample
    interval in a wind (else None)."""
    x0, y0, p0, L, k, sig = a.T
    kmax_allowed = (1.0 / turn_radius_m) * (1.0 + CURVATURE_REL_TOL)
    kabs = np.maximum(np.abs(k), np.abs(k + sig * L))  # a clothoid's largest is at an end
    max_k = float(kabs.max())
    if max_k > kmax_allowed and wind is None:
        i = int(np.argmax(kabs))
        problems.append(
            f"primitive {i} turns on a radius of {1.0 / max_k:.4g} m, tighter than the "
            f"turn radius {turn_radius_m:g} m"
        )
    s, x, y = _samples(x0, y0, p0, k, L, step_m, sig)
    keep = np.concatenate([[True], np.diff(s) > 1e-9])
    if not keep.all():  # zero-length primitives: their points once (no copies otherwise)
        s, x, y = s[keep], x[keep], y[keep]
    mk = _menger(x, y)
    max_mk = float(mk.max()) if mk.size else 0.0
    # Menger curvature of points on a chain of arcs never exceeds the largest arc curvature;
    # allow a small numerical slack (its relative rounding error grows as step^-2).
    slack = 1e-12 * scale / step_m**2 + 1e-5 / turn_radius_m
    vg_int = None
    if wind is not None:
        vg_int, rate = _air_turn_rates(x, y, s, airspeed_mps, wind[0], wind[1])
        limit = airspeed_mps / turn_radius_m * (1.0 + WIND_RATE_REL_TOL)
        if rate.size and float(rate.max()) > limit:
            j = int(np.argmax(rate))
            problems.append(
                f"the air-relative turn rate reaches {math.degrees(float(rate[j])):.4g} deg/s at "
                f"({x[j]:.2f}, {y[j]:.2f}), more than V / R = "
                f"{math.degrees(airspeed_mps / turn_radius_m):.4g} deg/s"
            )
    elif max_mk > 1.0 / turn_radius_m + slack and max_mk > max_k + slack:
        j = int(np.argmax(mk)) + 1
        problems.append(
            f"the sampled path bends on a radius of {1.0 / max_mk:.4g} m at "
            f"({x[j]:.2f}, {y[j]:.2f}), tighter than the turn radius {turn_radius_m:g} m"
        )
    return s, x, y, max_k, max_mk, vg_int


def _check_profile(
    traj: Trajectory,
    s: np.ndarray,
    length: float,
    vg_int: np.ndarray | None,
    max_climb_rad: float,
    max_dive_rad: float,
    airspeed_mps: float,
    pull_up_radius_m: float,
    problems: list[str],
) -> tuple[np.ndarray, float, float, float, float]:
    """Check 3 (module doc) on the altitude profile over the samples s of a trajectory of
    `length` m (`vg_int`: the ground speed of each sample interval in a wind, else None).
    Returns the samples' altitude z (NaN for an unusable profile), the largest climb and dive
    (rad, air-relative in a wind), vertical curvature (1/m) and the lowest altitude (m)."""
    ks_, kz = np.asarray(traj.alt_s_m, dtype=float), np.asarray(traj.alt_z_m, dtype=float)
    max_climb = max_dive = 0.0
    max_kv = 0.0
    min_alt = math.nan
    if ks_.size < 2 or ks_.shape != kz.shape or not np.all(np.isfinite(ks_)):
        problems.append("the altitude profile needs at least two finite knots")
        return np.full(s.shape, np.nan), max_climb, max_dive, max_kv, min_alt
    if not np.all(np.isfinite(kz)):
        problems.append("the altitude profile has a non-finite altitude")
        return np.full(s.shape, np.nan), max_climb, max_dive, max_kv, min_alt
    ds, dz = np.diff(ks_), np.diff(kz)
    if np.any(ds < 0.0):
        problems.append("the altitude profile's s_m knots are not increasing")
    if ks_[0] > 1e-6 or ks_[-1] < length - 1e-6 * max(1.0, length):
        problems.append(
            f"the altitude profile covers [{ks_[0]:.3f}, {ks_[-1]:.3f}] m, not the whole "
            f"trajectory [0, {length:.3f}] m"
        )
    pos = ds > 1e-9
    gamma = np.arctan2(dz[pos], ds[pos])
    if np.any((ds <= 1e-9) & (np.abs(dz) > 1e-9)):
        problems.append("the altitude profile steps vertically (a zero-length slope)")
    max_climb = max(0.0, float(gamma.max(initial=0.0)))
    max_dive = max(0.0, -float(gamma.min(initial=0.0)))
    if vg_int is not None and s.size > 1:
        # ground slope -> air-relative flight-path angle: tan(gamma_air) = slope Vg / V
        zs = np.interp(s, ks_, kz)
        sl = np.diff(zs) / np.maximum(np.diff(s), 1e-12)
        g_air = np.arctan(sl * vg_int / airspeed_mps)
        max_climb = max(0.0, float(g_air.max(initial=0.0)))
        max_dive = max(0.0, -float(g_air.min(initial=0.0)))
    if max_climb > max_climb_rad + SLOPE_TOL_RAD:
        problems.append(
            f"climbs at {math.degrees(max_climb):.4g} deg, steeper than the limit "
            f"{math.degrees(max_climb_rad):.4g} deg"
        )
    if max_dive > max_dive_rad + SLOPE_TOL_RAD:
        problems.append(
            f"dives at {math.degrees(max_dive):.4g} deg, steeper than the limit "
            f"{math.degrees(max_dive_rad):.4g} deg"
        )
    z = np.interp(s, ks_, kz)
    max_kv = max_vertical_curvature_1pm(s, z, vg_int, airspeed_mps)
    if pull_up_radius_m > 0.0 and max_kv > (1.0 + VERTICAL_CURVATURE_REL_TOL) / (pull_up_radius_m):
        problems.append(
            f"the altitude profile bends on a vertical radius of {1.0 / max_kv:.4g} m, "
            f"tighter than the pull-up radius {pull_up_radius_m:g} m"
        )
    min_alt = float(min(z.min(), kz.min()))
    if min_alt <= 0.0:
        problems.append(f"the path goes down to {min_alt:.3f} m, at or below the ground")
    return z, max_climb, max_dive, max_kv, min_alt


def _air_turn_rates(
    x: np.ndarray, y: np.ndarray, s: np.ndarray, v: float, wx: float, wy: float
) -> tuple[np.ndarray, np.ndarray]:
    """Ground speed per sample interval, and |air heading rate| (rad/s) between intervals."""
    vg, psi = wind_triangle(np.arctan2(np.diff(y), np.diff(x)), v, wx, wy)
    psi = np.unwrap(psi)
    # over a 2 m baseline, so the fitted arcs' joint kinks (< 0.02 deg) do not read as turns
    sm = 0.5 * (s[1:] + s[:-1])
    k = max(1, round(WIND_RATE_BASELINE_M / max(float(np.median(np.diff(s))), 1e-9)))
    if psi.size <= k:
        return vg, np.zeros(0)
    dpsi = np.abs(psi[k:] - psi[:-k])
    dsk = np.maximum(sm[k:] - sm[:-k], 1e-9)
    vg_mid = 0.5 * (vg[k:] + vg[:-k])
    return vg, dpsi / dsk * vg_mid


def check_mission_trajectory(
    mission: Mission, traj: Trajectory, step_m: float = DEFAULT_STEP_M, turns: str | None = None
) -> PlanCheck:
    """`check_trajectory` with the limits, obstacles and clearances of `mission`; the plan's
    `turns` (default: the mission's) "continuous" checks the curvature's continuity."""
    af, op = mission.airframe, mission.options
    turns = op.turns if turns is None else turns
    rate = None
    if turns == "continuous":
        rate = rate_limit_1pm2(af.cruise_airspeed_mps, af.roll_rate_max_rad_s)
    return check_trajectory(
        traj,
        turn_radius_m=af.turn_radius_m,
        max_climb_rad=af.max_climb_rad,
        max_dive_rad=af.max_dive_rad,
        obstacles=mission.obstacles,
        clearance_h_m=op.clearance_h_m,
        clearance_v_m=op.clearance_v_m,
        step_m=step_m,
        airspeed_mps=af.cruise_airspeed_mps,
        wind_enu_mps=tuple(getattr(op, "wind_enu_mps", (0.0, 0.0))),
        pull_up_radius_m=af.pull_up_radius_m,
        load_factor_max=af.load_factor_max,
        curvature_rate_max_1pm2=rate,
    )


def check_step_m(mission: Mission) -> float:
    """The check's default step: a fifth of the planner's sampling step, at most
    `DEFAULT_STEP_M`."""
    return min(DEFAULT_STEP_M, min(mission.options.sample_step_m, 0.5) / 5.0)


def check_plan(plan, step_m: float | None = None) -> PlanCheck:
    """Check a `planner.result.CoveragePlan` against its own mission (step: `check_step_m`)."""
    m = plan.mission
    return check_mission_trajectory(
        m, plan.trajectory, check_step_m(m) if step_m is None else step_m
    )


def require_valid(plan, where: str = "plan", step_m: float | None = None) -> PlanCheck:
    """`check_plan`, raising `PlanCheckError` (one line: `where` and the first problems)."""
    return require_valid_trajectory(plan.mission, plan.trajectory, where, step_m)


def require_valid_trajectory(
    mission: Mission,
    traj: Trajectory,
    where: str = "plan",
    step_m: float | None = None,
    turns: str | None = None,
) -> PlanCheck:
    """`check_mission_trajectory` (step: `check_step_m`; `turns`: the plan's), raising
    `PlanCheckError` (one line: `where` and the first problems): a plan read from a file is
    checked as a planned one is."""
    res = check_mission_trajectory(
        mission, traj, check_step_m(mission) if step_m is None else step_m, turns
    )
    if not res.ok:
        more = f" (and {len(res.problems) - 2} more)" if len(res.problems) > 2 else ""
        raise PlanCheckError(
            f"{where}: the plan failed the independent check: {'; '.join(res.problems[:2])}{more}"
        )
    return res
