"""Pull-up and push-over arcs: a slope-limited profile rounded to a vertical radius.

Beyond the thesis (whose profile, 4.3, is piecewise linear, so its flight-path angle jumps from
0 to the climb limit at a point, an infinite pull-up): a fixed-wing pulls up along an arc of
radius R_v = V^2 / (g dn) (dn the load factor it may add). Following the decoupled
vertical-plane model of Vana, Alves Neto, Faigl and Macharet, "Minimal 3D Dubins path with
bounded curvature and pitch angle" (ICRA 2020), `round_profile` makes a profile z(s) a curve of
curvature at most 1/R_v in the (s, z) plane with the same slope limits, above the slope-limited
profile f, by morphological operations (Serra 1982) on a uniform grid:

    g1 = max_j a_j,  a_j(x) = f_j - R cos(phi_j) + sqrt(R^2 - (x - x_j - R sin(phi_j))^2)
    g  = g1 extended along the slope limits (the tents of `slope_limited`)
    z  = (g (+) k) (-) k,  k(d) = sqrt(R_v^2 - d^2), |d| <= R_v  (closing by a disc from above:
                                                                  every valley becomes an arc)

a_j is the arc of radius R through the grid point (x_j, f_j) with slope tan(phi_j) there,
bending down, kept between the climb and dive limits: a disc of radius R under the profile,
tangent to it at x_j. phi_j is the slope in the cone between the slopes of f before and after
x_j that is closest to level. On a straight piece (any slope within the limits) the cone is one
slope and every arc is tangent to the piece from below: the piece is not raised, so over a hill
the profile is the terrain-following one. At a convex corner (a top, an obstacle's edge) the arc
goes over the corner; where it reaches a slope limit, the limit line continues it (so at the
edge of an obstacle the climb at the limit is moved earlier by R (1/cos(limit) - 1), which the
push-over arc onto the top needs). g is then the upper envelope of discs of radius R touching it
from below, so its push-over curvature is at most 1/R, and the closing gives every pull-up the
radius R. Each step only raises the profile and keeps the slope limits. The result is one
feasible profile, the lowest one of this construction; with curvature bounded a pointwise-lowest
profile need not exist (the set of feasible profiles is not closed under the maximum).

(Until issue 25 the first step was a dilation by the level cap a(d) = -(R - sqrt(R^2 - d^2))
at every point: it raised every straight piece of slope gamma by R (1/cos(gamma) - 1), 2.7 m at
17 deg for R = 60 m, so the planned profile over a hillside sat above the terrain-following one.)

Units: metres.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "ROUND_STEP_M",
    "WINDOW_BUDGET",
    "check_angles",
    "check_profile",
    "nonneg",
    "round_profile",
    "round_uniform",
    "shifted_max",
    "slope_limited",
]

# Grid step of `round_profile` (m): arcs of 30 m radius or more are sampled to < 1 mm sagitta.
ROUND_STEP_M = 0.5

WINDOW_BUDGET = 1 << 20  # elements of the (rows x window) block of `shifted_max`


def check_angles(max_climb_rad: float, max_dive_rad: float) -> tuple[float, float]:
    """The climb and dive limits' tangents; ValueError unless both are in [0, pi/2)."""
    for name, a in (("max_climb_rad", max_climb_rad), ("max_dive_rad", max_dive_rad)):
        if not math.isfinite(a) or not 0.0 <= a < math.pi / 2:
            raise ValueError(f"{name} must be in [0, pi/2), got {a!r}")
    return math.tan(max_climb_rad), math.tan(max_dive_rad)


def check_profile(s_m: np.ndarray, z_req_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """s and z as float arrays; ValueError unless s is 1-D, finite, strictly increasing and z
    (or a batch of profiles) ends in its length and is finite."""
    s = np.asarray(s_m, dtype=float)
    r = np.asarray(z_req_m, dtype=float)
    if s.ndim != 1 or s.size == 0:
        raise ValueError(f"s_m must be a non-empty 1-D array, got shape {s.shape}")
    if r.shape[-1:] != s.shape:
        raise ValueError(f"z_req_m must end in the length of s_m ({s.size}), got {r.shape}")
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(r))):
        raise ValueError("s_m and z_req_m must be finite")
    if s.size > 1 and not np.all(np.diff(s) > 0.0):
        raise ValueError("s_m must be strictly increasing")
    return s, r


def nonneg(name: str, v: float) -> float:
    """v as a float; ValueError unless it is finite and >= 0."""
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
    return float(v)


def slope_limited(s: np.ndarray, r: np.ndarray, tc: float, td: float) -> np.ndarray:
    """The lowest z >= r with slope within +tc / -td (tangents) on checked input
    (`planner.curves.lift.lowest_profile`, whose module docstring derives it)."""
    u = s - s[0]  # smaller magnitudes, less rounding
    # Forward (dive after each sample): z_i = max_{j<=i} (r_j + td u_j) - td u_i.
    z = np.maximum.accumulate(r + td * u, axis=-1) - td * u
    # Backward (climb before each sample): z_i = max_{k>=i} (z_k - tc u_k) + tc u_i.
    w = z - tc * u
    z = np.flip(np.maximum.accumulate(np.flip(w, axis=-1), axis=-1), axis=-1) + tc * u
    # Exact up to rounding from adding and removing the slope terms; snap that rounding back
    # onto the requirement (so a flat requirement gives a flat profile, bit for bit).
    eps = 64.0 * np.finfo(float).eps * (np.max(np.abs(r)) + (tc + td) * u[-1])
    return np.where(np.abs(z - r) <= eps, r, np.maximum(z, r))


def shifted_max(
    f: np.ndarray, offsets: np.ndarray, add: np.ndarray, window_budget: int = WINDOW_BUDGET
) -> np.ndarray:
    """out_i = max_k (f[i + offsets_k] + add_k) over the offsets that stay inside f.

    The offsets are consecutive integers (in either order). Short profiles (rows x window
    within `window_budget`, e.g. one connection's lift) take one sliding window over f padded
    with -inf; long ones (a tour) one pass per offset, each over the whole array (both give
    the same result)."""
    order = np.argsort(offsets)
    off, a = np.asarray(offsets)[order], np.asarray(add, dtype=float)[order]
    if off.size == 0 or np.any(np.diff(off) != 1):
        raise ValueError("offsets must be consecutive integers")
    n, k0, k1 = len(f), int(off[0]), int(off[-1])
    if n * off.size <= window_budget:
        pad_l, pad_r = max(0, -k0), max(0, k1)
        fp = np.concatenate([np.full(pad_l, -np.inf), f, np.full(pad_r, -np.inf)])
        rows = np.lib.stride_tricks.sliding_window_view(fp, off.size)[k0 + pad_l :][:n]
        return np.max(rows + a, axis=1)
    out = np.full(n, -np.inf)
    for k, ak in zip(off.tolist(), a.tolist(), strict=True):
        if abs(k) >= n:
            continue
        if k >= 0:
            np.maximum(out[: n - k], f[k:] + ak, out=out[: n - k])
        else:
            np.maximum(out[-k:], f[: n + k] + ak, out=out[-k:])
    return out


def tangent_arcs(f: np.ndarray, h: float, radius_m: float, tc: float, td: float) -> np.ndarray:
    """g1 of the module docstring: max(f, the arcs a_j), step h. Only the grid points where f
    bends down (by more than 1e-9 in slope) or meets a slope limit are sources: the arc of a
    point on a straight piece within the limits, or where f bends up, lies under f near it, and
    where it would rise above f further on, a bend down in between is a source whose arc is
    higher there. The level arcs (phi = 0: at the limits, at tops) are one `shifted_max`; the
    others one pass per offset over their sources."""
    r = radius_m
    n = len(f)
    sl = np.diff(f) / h
    before = np.concatenate([sl[:1], sl])  # slope of the piece ending at each point
    after = np.concatenate([sl, sl[-1:]])  # of the piece starting there
    low, high = np.minimum(before, after), np.maximum(before, after)
    at_limit = (high >= tc * (1.0 - 1e-9)) | (low <= -td * (1.0 - 1e-9))
    source = at_limit | (before - after > 1e-9)
    level = source & (at_limit | ((low <= 0.0) & (high >= 0.0)))
    lo, hi = -r * math.sin(math.atan(tc)), r * math.sin(math.atan(td))
    # one grid step beyond the limit slopes, so that the discrete envelope reaches the tangent
    # point (the tents of `round_uniform` restore the limits)
    lo, hi = lo - h, hi + h
    out = f.copy()
    if level.any():
        k = np.arange(math.ceil(lo / h), math.floor(hi / h) + 1)
        cap = -r + np.sqrt(np.maximum(r * r - (k * h) ** 2, 0.0))
        np.maximum(out, shifted_max(np.where(level, f, -np.inf), -k, cap), out=out)
    src = np.flatnonzero(source & ~level)
    if src.size == 0:
        return out
    phi = np.arctan(np.clip(0.0, low[src], high[src]))
    cx, cz = r * np.sin(phi), -r * np.cos(phi)  # the disc's centre from the grid point
    fs = f[src]
    k_min = math.floor((lo - r * math.sin(math.atan(td))) / h)
    k_max = math.ceil((hi + r * math.sin(math.atan(tc))) / h)
    for k in range(k_min, k_max + 1):
        e = k * h - cx  # from the centre, horizontally
        tgt = src + k
        sel = (tgt >= 0) & (tgt < n) & (e >= lo) & (e <= hi)
        if not sel.any():
            continue
        t, es = tgt[sel], e[sel]
        out[t] = np.maximum(out[t], fs[sel] + cz[sel] + np.sqrt(np.maximum(r * r - es * es, 0.0)))
    return out


def round_uniform(f: np.ndarray, h: float, radius_m: float, tc: float, td: float) -> np.ndarray:
    """`round_profile` on a uniform grid of step h (see the module docstring)."""
    r = radius_m
    # Beyond both ends the profile goes on along its end slopes, so the ends are not rounded as
    # if the world stopped there.
    pad = math.ceil(2.0 * r / h) + 2
    n = len(f)
    if n >= 2:
        ramp = np.arange(1, pad + 1) * h
        f = np.concatenate(
            [f[0] - (f[1] - f[0]) / h * ramp[::-1], f, f[-1] + (f[-1] - f[-2]) / h * ramp]
        )
    else:
        pad = 0
    g1 = tangent_arcs(f, h, r, tc, td)
    g = slope_limited(np.arange(len(f)) * h, g1, tc, td)
    m = np.arange(-math.floor(r / h), math.floor(r / h) + 1)
    disc = np.sqrt(np.maximum(r * r - (m * h) ** 2, 0.0))
    centre = shifted_max(g, m, disc)  # lowest disc centre above g at every grid point
    z = -shifted_max(-centre, m, disc)  # lower envelope of those discs
    return np.maximum(z, g)[pad : pad + n]


def round_profile(
    s_m: np.ndarray,
    z_m: np.ndarray,
    pull_up_radius_m: float,
    max_climb_rad: float,
    max_dive_rad: float,
) -> np.ndarray:
    """A profile >= z_m (at the same s) whose curvature in the (s, z) plane is at most
    1 / pull_up_radius_m, with the same climb and dive limits (see the module docstring).

    z_m must already respect the slope limits (e.g. `lowest_profile`'s result); it is linear
    between its samples. Computed on a uniform grid of 0.5 m and read back at s_m (the chord of
    an arc of radius R over 0.5 m is below it by 0.5^2 / (8 R), under 1 mm for R >= 30 m).
    pull_up_radius_m = 0 returns z_m unchanged (the thesis's model, kinks allowed)."""
    s, z = check_profile(s_m, z_m)
    if z.ndim != 1:
        raise ValueError("round_profile takes one profile (z_m 1-D)")
    r = nonneg("pull_up_radius_m", pull_up_radius_m)
    tc, td = check_angles(max_climb_rad, max_dive_rad)
    if r == 0.0 or s.size < 3 or float(np.ptp(z)) == 0.0:
        return z.copy()
    n = max(2, math.ceil((s[-1] - s[0]) / ROUND_STEP_M) + 1)
    u = np.linspace(s[0], s[-1], n)
    zu = round_uniform(np.interp(u, s, z), float(u[1] - u[0]), r, tc, td)
    out = np.maximum(np.interp(s, u, zu), z)
    eps = 64.0 * np.finfo(float).eps * float(np.max(np.abs(z)))
    return np.where(np.abs(out - z) <= eps, z, out)
