"""The independent check's own clothoid geometry and its curvature-continuity check.

Independent of `planner.curves.clothoid` and `planner.curves.ccturns`: positions along a
clothoid (curvature k0 + sigma u, heading psi0 + k0 u + sigma u^2 / 2) by composite Simpson
integration of (cos psi, sin psi) on a grid of at most `SIMPSON_STEP_M` (error of order
L h^4 max|d^4 cos psi / du^4|, below a nanometre for the ramps of a turn).

The continuity check (for plans of continuous-curvature turns, `planner.turns: continuous`;
plans of Dubins turns step their curvature by design and are not asked): at every joint the
curvature where one primitive ends equals where the next begins, every primitive's declared
curvature rate |sigma| is within the roll-rate bound g phidot_max / V^3 (k = g tan(phi) / V^2,
so dk/ds = g sec^2(phi) phidot / V^3 and a roll at phidot_max gives at least that), and the
sampled path's own curvature (the signed Menger curvature of three samples about a metre
apart) changes no faster than the bound plus `RATE_REL_TOL` over every 2 m.
"""

from __future__ import annotations

import math

import numpy as np

from planner.constants import G_MPS2

SIMPSON_STEP_M = 0.05
JOINT_TOL_1PM = 1e-9
RATE_REL_TOL = 0.10
_BLOCK = 4096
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


def rate_limit_1pm2(airspeed_mps: float, roll_rate_max_rad_s: float) -> float:
    """g phidot_max / V^3: the curvature rate a roll at phidot_max gives at the least."""
    return G_MPS2 * roll_rate_max_rad_s / airspeed_mps**3


def _signed_menger(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    ax, ay = x[1:-1] - x[:-2], y[1:-1] - y[:-2]
    bx, by = x[2:] - x[1:-1], y[2:] - y[1:-1]
    den = np.hypot(ax, ay) * np.hypot(bx, by) * np.hypot(x[2:] - x[:-2], y[2:] - y[:-2])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 1e-12, 2.0 * (ax * by - ay * bx) / den, 0.0)


def check_continuity(
    a: np.ndarray,
    closed: bool,
    s: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    limit_1pm2: float,
    problems: list[str],
) -> tuple[float, float]:
    """The curvature checks of the module doc on primitive rows `a` (x0, y0, yaw0, length,
    curvature, sharpness) and the samples (s, x, y); returns (the largest curvature step at a
    joint, the largest sampled curvature rate)."""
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
    over = np.abs(sig) > limit_1pm2 * (1.0 + 1e-6)
    if np.any(over):
        i = int(np.flatnonzero(over)[0])
        problems.append(
            f"primitive {i} changes its curvature at {abs(sig[i]):.4g} 1/m^2, faster than the "
            f"roll-rate bound {limit_1pm2:.4g} 1/m^2"
        )
    # on the samples themselves (exact points, about a metre apart): the Menger curvature, and
    # its rate between every other one
    if s.size < 7:
        return max_step, 0.0
    k = max(1, round(_BASE_M / max(float(np.median(np.diff(s))), 1e-9)))
    xs, ys, ss = x[::k], y[::k], s[::k]
    if ss.size < 5:
        return max_step, 0.0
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
