"""Clothoid arcs: the position along a path whose curvature varies linearly with arc length.

A clothoid (Euler spiral) from pose (x0, y0, yaw0) with start curvature k0 and sharpness sigma
(dk/ds, 1/m^2) has heading yaw(s) = yaw0 + k0 s + sigma s^2 / 2 and position

    x(s) = x0 + int_0^s cos(yaw(u)) du,   y(s) = y0 + int_0^s sin(yaw(u)) du,

the Fresnel integrals C and S after completing the square (Abramowitz and Stegun 7.3). They are
evaluated here by composite Gauss-Legendre quadrature of the heading integral itself (scipy is
no runtime dependency): the integrand is cos / sin of a quadratic, and with panels of at most
`PANEL_RAD` of heading change a 12-point rule is exact to rounding (its error term is of order
(PANEL_RAD)^24 / 24!). Vectorised over arrays (`clothoid_xy`) and for one point in plain Python
floats (`clothoid_xy_scalar`, for the flight loop).

Units: metres, radians, ENU, yaw counter-clockwise from +x; + curvature is a left turn.
"""

from __future__ import annotations

import math

import numpy as np

PANEL_RAD = 1.0
"""Heading change (plus the sweep of the start curvature) per quadrature panel at most."""

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(12)
_U = (0.5 * (_NODES + 1.0)).tolist()  # nodes on [0, 1]
_W = (0.5 * _WEIGHTS).tolist()


def _panels(k0: np.ndarray, sigma: np.ndarray, s: np.ndarray) -> int:
    """Panels for the worst of the given clothoids (bounded heading change per panel)."""
    sweep = np.abs(k0) * np.abs(s) + 0.5 * np.abs(sigma) * s * s
    worst = float(np.max(sweep)) if np.size(sweep) else 0.0
    return max(1, math.ceil(worst / PANEL_RAD))


def clothoid_xy(
    yaw0_rad: np.ndarray | float,
    k0_1pm: np.ndarray | float,
    sigma_1pm2: np.ndarray | float,
    s_m: np.ndarray | float,
) -> tuple[np.ndarray, np.ndarray]:
    """(dx, dy) from the start to arc length s along the clothoid (inputs broadcast together).

    s may be negative (the clothoid extended backwards) or beyond the piece's own length."""
    yaw0, k0, sig, s = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (yaw0_rad, k0_1pm, sigma_1pm2, s_m))
    )
    n = _panels(k0, sig, s)
    h = s / n
    dx = np.zeros(s.shape)
    dy = np.zeros(s.shape)
    for j in range(n):
        for u, w in zip(_U, _W, strict=True):
            t = h * (j + u)
            yaw = yaw0 + t * (k0 + 0.5 * sig * t)
            dx += w * np.cos(yaw)
            dy += w * np.sin(yaw)
    return dx * h, dy * h


def clothoid_xy_scalar(
    yaw0_rad: float, k0_1pm: float, sigma_1pm2: float, s_m: float
) -> tuple[float, float]:
    """`clothoid_xy` for one point, in Python floats."""
    sweep = abs(k0_1pm * s_m) + 0.5 * abs(sigma_1pm2) * s_m * s_m
    n = max(1, math.ceil(sweep / PANEL_RAD))
    h = s_m / n
    dx = dy = 0.0
    cos, sin = math.cos, math.sin
    half = 0.5 * sigma_1pm2
    for j in range(n):
        for u, w in zip(_U, _W, strict=True):
            t = h * (j + u)
            yaw = yaw0_rad + t * (k0_1pm + half * t)
            dx += w * cos(yaw)
            dy += w * sin(yaw)
    return dx * h, dy * h


def fresnel_cs(t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """The Fresnel integrals C(t) = int_0^t cos(pi u^2 / 2) du and S(t) (A&S 7.3.1, 7.3.2): the
    clothoid of sharpness pi from a straight, `clothoid_xy(0, 0, pi, t)`."""
    return clothoid_xy(0.0, 0.0, math.pi, t)
