"""The independent check's own clothoid geometry and its curvature-continuity check.

Independent of `planner.curves.clothoid` and `planner.curves.ccturns`: positions along a
clothoid (curvature k0 + sigma u, heading psi0 + k0 u + sigma u^2 / 2) by composite Simpson
integration of (cos psi, sin psi) on a grid of at most `SIMPSON_STEP_M` (error of order
L h^4 max|d^4 cos psi / du^4|, below a nanometre for the ramps of a turn): a point alone
(`clothoid_ends`) integrated from the clothoid's start, the samples along it
(`clothoid_points`) step after step, each step's integral added to the last point's.

The continuity check (for plans of continuous-curvature turns, `planner.turns: continuous`;
plans of Dubins turns step their curvature by design and are not asked): at every joint the
curvature where one primitive ends equals where the next begins, every primitive's declared
curvature rate |sigma| is within the roll-rate bound g phidot_max / V^3 (k = g tan(phi) / V^2,
so dk/ds = g sec^2(phi) phidot / V^3 and a roll at phidot_max gives at least that), and the
sampled path's own curvature (the signed Menger curvature of three samples about a metre
apart) changes no faster than the bound plus `RATE_REL_TOL` over every 2 m.

In a planning wind (`check_continuity_in_wind`) the roll rate bounds the AIR-relative turn: the
bank is atan(V psi' / g) with psi' the air heading's rate, so the bound is on the air-frame
curvature k_a = psi' / V, dk_a / ds_a = (d psi' / dt) / V^2 <= g phidot_max / V^3 (the ground
curvature of a headwind turn changes up to (V / (V - W))^3 times faster, and may). The joints
are checked as in still air (the ground curvature is continuous where psi' is); the declared
numbers through the wind triangle: along a ground track of course chi and curvature kappa the air
turn rate is psi' = f(chi) kappa, f = Vg dpsi/dchi (Vg, psi from `load_check.wind_triangle`, the
derivative by central differences), so d psi'/dt = Vg (f'(chi) kappa^2 + f(chi) sigma), taken
at both ends of every primitive, within the bound plus `WIND_DECLARED_REL_TOL` (a fitted
clothoid's sharpness is the secant of the exact curvature, about 1 % off it over 2 m); and the
samples: psi' from the wind triangle of their chords over `_BASE_M`, its rate over 2 m within
the bound plus `RATE_REL_TOL`.
"""

from __future__ import annotations

import math

import numpy as np

from planner.constants import G_MPS2
from sim.evaluate.load_check import wind_triangle

SIMPSON_STEP_M = 0.05
JOINT_TOL_1PM = 1e-9
RATE_REL_TOL = 0.10
WIND_DECLARED_REL_TOL = 0.03
_DCHI_RAD = 1e-5  # central-difference step of f(chi)
_BLOCK = 4096
_GRID_POINTS = 1 << 18  # Simpson points of `clothoid_points` at once (~2 MB an array)
_BASE_M = 1.0  # spacing of the samples the Menger curvature is taken over


def clothoid_ends(x0, y0, p0, k0, sigma, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, psi) at distance u along clothoids (arrays of one shape), by Simpson's rule
    (in blocks of `_BLOCK` points, so that the grids stay small)."""
    x0, y0, p0, k0, sigma, u = (
        np.ravel(v).astype(float)
        for v in np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (x0, y0, p0, k0, sigma, u))
        )
    )
    x, y = np.empty(u.size), np.empty(u.size)
    for b in range(0, u.size, _BLOCK):
        j = slice(b, b + _BLOCK)
        uj = u[j]
        n = 2 * max(1, math.ceil(float(np.max(np.abs(uj))) / (2.0 * SIMPSON_STEP_M)))
        w = np.ones(n + 1)
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        t = np.linspace(0.0, 1.0, n + 1)[:, None] * uj[None, :]  # (n + 1, block)
        psi = p0[j] + t * (k0[j] + 0.5 * sigma[j] * t)
        h = uj / n / 3.0
        x[j] = x0[j] + h * (w @ np.cos(psi))
        y[j] = y0[j] + h * (w @ np.sin(psi))
    return x, y, p0 + u * (k0 + 0.5 * sigma * u)


def clothoid_points(
    x0: np.ndarray,
    y0: np.ndarray,
    p0: np.ndarray,
    k0: np.ndarray,
    sigma: np.ndarray,
    length_m: np.ndarray,
    n_steps: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) at u = j length_m / n_steps, j = 0 .. n_steps, along each clothoid (1-D arrays,
    one entry a clothoid; n_steps >= 1): the points of every clothoid in turn, n_steps + 1 of
    them, both ends included. Every step is integrated by Simpson's rule on 2 q panels of at
    most `SIMPSON_STEP_M` (q the same for all steps: the one the longest step needs) and the
    points are the running sums of the steps: the work is the clothoids' length over
    `SIMPSON_STEP_M`, not that times the number of points (`clothoid_ends` of every point)."""
    n = np.asarray(n_steps, dtype=np.int64)
    if n.size == 0:
        return np.zeros(0), np.zeros(0)
    if np.any(n < 1):
        raise ValueError("every clothoid needs at least one step")
    owner = np.repeat(np.arange(n.size), n)  # the clothoid of each step
    first = np.cumsum(n) - n  # its first step's index
    j = np.arange(owner.size) - first[owner]
    d = (length_m / n)[owner]  # the step's length
    q = max(1, math.ceil(float(np.max(np.abs(d))) / (2.0 * SIMPSON_STEP_M)))
    w = np.ones(2 * q + 1)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    grid = np.linspace(0.0, 1.0, 2 * q + 1)
    steps = np.empty((2, owner.size))
    block = max(1, _GRID_POINTS // (2 * q + 1))  # steps at once: the grids stay small
    for b in range(0, owner.size, block):
        i, o = slice(b, b + block), owner[b : b + block]
        u = (j[i, None] + grid[None, :]) * d[i, None]  # (steps, 2q+1)
        psi = p0[o, None] + u * (k0[o, None] + 0.5 * sigma[o, None] * u)
        h = d[i] / (2 * q) / 3.0
        steps[0, i], steps[1, i] = h * (np.cos(psi) @ w), h * (np.sin(psi) @ w)
    # running sums within each clothoid: a zero before each clothoid's first step (its first
    # point), the cumulative sum, less that sum at the clothoid's first point
    total = np.cumsum(np.insert(steps, first, 0.0, axis=1), axis=1)
    pts_owner = np.repeat(np.arange(n.size), n + 1)
    run = total - total[:, first + np.arange(n.size)][:, pts_owner]
    return x0[pts_owner] + run[0], y0[pts_owner] + run[1]


def rate_limit_1pm2(airspeed_mps: float, roll_rate_max_rad_s: float) -> float:
    """g phidot_max / V^3: the curvature rate a roll at phidot_max gives at the least."""
    return G_MPS2 * roll_rate_max_rad_s / airspeed_mps**3


def _signed_menger(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    ax, ay = x[1:-1] - x[:-2], y[1:-1] - y[:-2]
    bx, by = x[2:] - x[1:-1], y[2:] - y[1:-1]
    den = np.hypot(ax, ay) * np.hypot(bx, by) * np.hypot(x[2:] - x[:-2], y[2:] - y[:-2])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 1e-12, 2.0 * (ax * by - ay * bx) / den, 0.0)


def _every_base(s: np.ndarray, x: np.ndarray, y: np.ndarray, least: int):
    """(x, y, s) of the samples about `_BASE_M` apart, or None when there are fewer than 7
    samples or fewer than `least` of them."""
    if s.size < 7:
        return None
    k = max(1, round(_BASE_M / max(float(np.median(np.diff(s))), 1e-9)))
    xs, ys, ss = x[::k], y[::k], s[::k]
    return None if ss.size < least else (xs, ys, ss)


def _joint_steps(a: np.ndarray, closed: bool, problems: list[str]) -> float:
    """The largest curvature step between consecutive primitives (a problem above
    `JOINT_TOL_1PM`)."""
    k0, sig, length = a[:, 4], a[:, 5], a[:, 3]
    k1 = k0 + sig * length
    nxt = np.roll(k0, -1) if closed else k0[1:]
    end = k1 if closed else k1[:-1]
    step = np.abs(nxt - end)
    max_step = float(step.max()) if step.size else 0.0
    if max_step > JOINT_TOL_1PM:
        i = int(np.argmax(step))
        problems.append(
            f"the curvature steps by {max_step:.4g} 1/m between primitive {i} and the next "
            "(turns: continuous)"
        )
    return max_step


def check_continuity(
    a: np.ndarray,
    closed: bool,
    s: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    limit_1pm2: float,
    problems: list[str],
    wind: tuple[float, float, float] | None = None,
) -> tuple[float, float]:
    """The curvature checks of the module doc on primitive rows `a` (x0, y0, yaw0, length,
    curvature, sharpness) and the samples (s, x, y); returns (the largest curvature step at a
    joint, the largest sampled curvature rate). `wind` (airspeed, W_x, W_y): a planning wind,
    the air-relative checks (`check_continuity_in_wind`)."""
    if wind is not None:
        v, wx, wy = wind
        return check_continuity_in_wind(a, closed, s, x, y, v, (wx, wy), limit_1pm2, problems)
    sig = a[:, 5]
    max_step = _joint_steps(a, closed, problems)
    over = np.abs(sig) > limit_1pm2 * (1.0 + 1e-6)
    if np.any(over):
        i = int(np.flatnonzero(over)[0])
        problems.append(
            f"primitive {i} changes its curvature at {abs(sig[i]):.4g} 1/m^2, faster than the "
            f"roll-rate bound {limit_1pm2:.4g} 1/m^2"
        )
    # on the samples themselves (exact points, about a metre apart): the Menger curvature, and
    # its rate between every other one
    sub = _every_base(s, x, y, 5)
    if sub is None:
        return max_step, 0.0
    xs, ys, ss = sub
    kap = _signed_menger(xs, ys)
    rate = np.abs(kap[2:] - kap[:-2]) / np.maximum(ss[3:-1] - ss[1:-3], 1e-9)
    max_rate = float(rate.max()) if rate.size else 0.0
    if max_rate > limit_1pm2 * (1.0 + RATE_REL_TOL):
        j = int(np.argmax(rate)) + 2
        problems.append(
            f"the sampled path's curvature changes at {max_rate:.4g} 1/m^2 near "
            f"({xs[j]:.2f}, {ys[j]:.2f}), faster than the roll-rate bound {limit_1pm2:.4g} 1/m^2"
        )
    return max_step, max_rate


def _air_rate_factor(chi: np.ndarray, v: float, wx: float, wy: float) -> tuple:
    """(Vg, f, f') at ground courses chi: psi' = f kappa (module doc)."""

    def f_of(c):
        vg, _ = wind_triangle(c, v, wx, wy)
        _, pp = wind_triangle(c + _DCHI_RAD, v, wx, wy)
        _, pm = wind_triangle(c - _DCHI_RAD, v, wx, wy)
        dpsi = ((pp - pm + np.pi) % (2.0 * np.pi) - np.pi) / (2.0 * _DCHI_RAD)
        return vg, vg * dpsi

    vg, f = f_of(chi)
    _, fp = f_of(chi + _DCHI_RAD)
    _, fm = f_of(chi - _DCHI_RAD)
    return vg, f, (fp - fm) / (2.0 * _DCHI_RAD)


def check_continuity_in_wind(
    a: np.ndarray,
    closed: bool,
    s: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    airspeed_mps: float,
    wind_enu_mps: tuple[float, float],
    limit_1pm2: float,
    problems: list[str],
) -> tuple[float, float]:
    """`check_continuity` in a wind (module doc): the bound on the air-frame curvature's rate.
    Returns (the largest curvature step at a joint, the largest sampled air-frame rate)."""
    v = airspeed_mps
    wx, wy = wind_enu_mps
    max_step = _joint_steps(a, closed, problems)
    p0, length, k0, sig = a[:, 2], a[:, 3], a[:, 4], a[:, 5]
    k1 = k0 + sig * length
    p1 = p0 + length * (k0 + 0.5 * sig * length)
    worst = 0.0
    for chi, kap in ((p0, k0), (p1, k1)):
        vg, f, fd = _air_rate_factor(chi, v, wx, wy)
        rate = np.abs(vg * (fd * kap * kap + f * sig)) / (v * v)  # d k_a / d s_a
        over = rate > limit_1pm2 * (1.0 + WIND_DECLARED_REL_TOL)
        worst = max(worst, float(rate.max()) if rate.size else 0.0)
        if np.any(over):
            i = int(np.flatnonzero(over)[0])
            problems.append(
                f"primitive {i} changes the air-relative curvature at {rate[i]:.4g} 1/m^2, "
                f"faster than the roll-rate bound {limit_1pm2:.4g} 1/m^2 (in the wind)"
            )
            break
    sub = _every_base(s, x, y, 6)
    if sub is None:
        return max_step, 0.0
    xs, ys, ss = sub
    vg, psi = wind_triangle(np.arctan2(np.diff(ys), np.diff(xs)), v, wx, wy)
    psi = np.unwrap(psi)
    tm = np.concatenate([[0.0], np.cumsum(np.diff(ss) / np.maximum(vg, 1e-9))])
    tc = 0.5 * (tm[1:] + tm[:-1])  # time at each chord's middle
    rate = np.diff(psi) / np.maximum(np.diff(tc), 1e-12)  # psi' between chords
    tr = 0.5 * (tc[1:] + tc[:-1])
    drate = np.abs(rate[2:] - rate[:-2]) / np.maximum(tr[2:] - tr[:-2], 1e-12) / (v * v)
    max_rate = float(drate.max()) if drate.size else 0.0
    if max_rate > limit_1pm2 * (1.0 + RATE_REL_TOL):
        j = int(np.argmax(drate)) + 2
        problems.append(
            f"the sampled path's air-relative curvature changes at {max_rate:.4g} 1/m^2 near "
            f"({xs[j]:.2f}, {ys[j]:.2f}), faster than the roll-rate bound {limit_1pm2:.4g} "
            "1/m^2 (in the wind)"
        )
    return max_step, max_rate
