"""Shortest Dubins airplane paths: planar Dubins paths lifted to 3D within climb and dive limits.

Owen, Beard & McLain (2014), "Implementing Dubins Airplane Paths on Fixed-Wing UAVs", Handbook
of Unmanned Aerial Vehicles, Sec. 3-4. The model (their eq. 1) flies a horizontal turn radius of
at least rho and a flight-path angle gamma in [-max_dive, max_climb]. With L the planar Dubins
length (planner.curves.dubins) and dz = z1 - z0, tan_g = tan(max_climb) if dz > 0 else
tan(max_dive):

- low altitude,    |dz| <= L tan_g: the planar path at the constant angle atan(dz / L);
- high altitude,   |dz| >  (L + 2 pi rho) tan_g: k = floor((|dz| / tan_g - L) / (2 pi rho)) full
  helix turns at the start, and the radius R >= rho is raised until (L(R) + 2 pi k R) tan_g = |dz|
  (their eq. for R in the high-altitude case; L(R) is the Dubins length at radius R), so the
  aircraft climbs at exactly the limit;
- medium altitude, otherwise: the path is lengthened to exactly |dz| / tan_g by an extra arc of
  radius rho inserted at the start (the paper's intermediate arc), with its angle found by
  bisection; the rest is a Dubins path from the end of that arc.

In all three cases the altitude is linear in horizontal arc length s (one constant flight-path
angle), which is the shortest 3D length for a given horizontal length. In the medium and high
cases the horizontal length is the least any feasible path can have, |dz| / tan_g, so the path is
shortest and length_3d = |dz| / sin(gamma_limit).

What the paper does not handle, and what this module does then: the paper assumes start and goal
more than 4 rho apart (CSC words only); here every Dubins word is allowed. Curvature-bounded
planar paths cannot take every length: e.g. from a pose back to itself nothing shorter than one
full circle (2 pi rho) exists, so a small climb in place has no path at the angle limit. When no
exact lengthening exists (the bisection lands on a discontinuity of the Dubins length), the
medium case falls back to raising the radius, then to one full helix turn at rho; the high case
falls back to k turns at rho plus the medium lengthening, then to k + 1 turns. Those fallbacks are
feasible but fly below the angle limit (`at_limit` is False) and are not proven shortest.

Units: metres, radians, ENU, yaw counter-clockwise from +x; s is horizontal arc length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from planner.curves import dubins
from planner.curves.trajectory import Primitive, PrimitiveKind, Trajectory

AltitudeCase = Literal["low", "medium", "high"]

_TWO_PI = 2.0 * math.pi
_GRID = 129  # extra-arc angles sampled on [0, 2 pi] per turn direction before bisection
_BISECT = 80


@dataclass(frozen=True)
class DubinsAirplanePath:
    """A Dubins airplane path: planar pieces plus a constant-slope altitude profile z(s).

    `pieces` are labelled kind "maneuver", index 0; use `primitives(kind, index)` to relabel.
    Arcs of a helix have a sweep (length / radius) that may exceed 2 pi.
    """

    case: AltitudeCase
    word: str  # planar Dubins word of the final three-piece part
    pieces: tuple[Primitive, ...]
    length_2d_m: float
    length_3d_m: float
    alt_s_m: tuple[float, ...]
    alt_z_m: tuple[float, ...]
    gamma_rad: float  # constant flight-path angle, + climbing
    radius_m: float  # turn radius flown (> rho only in the high-altitude case)
    helix_turns: int  # full turns flown at the start
    extra_turn_rad: float  # medium case: signed angle of the inserted arc (+ left)
    at_limit: bool  # |gamma| is the climb / dive limit (True in medium and high unless fallback)

    def primitives(self, kind: PrimitiveKind = "maneuver", index: int = 0) -> tuple[Primitive, ...]:
        return tuple(replace(p, kind=kind, index=index) for p in self.pieces)

    def trajectory(self, kind: PrimitiveKind = "maneuver", index: int = 0) -> Trajectory:
        """planner.curves.trajectory.Trajectory of this path (needs a positive horizontal
        length)."""
        if self.length_2d_m <= 0.0:
            raise ValueError("a zero-length Dubins airplane path has no trajectory")
        return Trajectory(
            self.primitives(kind, index), np.array(self.alt_s_m), np.array(self.alt_z_m)
        )


def _check_angle(name: str, value: float) -> float:
    v = float(value)
    if not (0.0 < v < math.pi / 2.0):
        raise ValueError(f"{name} must be in (0, pi/2) rad, got {value!r}")
    return v


def _arc(x: float, y: float, yaw: float, length_m: float, curvature: float) -> Primitive:
    return Primitive(x, y, yaw, length_m, curvature, "maneuver", 0)


def _radius_for(
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    rho: float,
    turns: int,
    target_m: float,
) -> dubins.DubinsPath | None:
    """Dubins path at radius R >= rho with L(R) + 2 pi turns R = target_m, or None.

    f(R) = L(R) + 2 pi turns R is increasing (a path of radius R is feasible for any smaller
    radius, so L(R) does not decrease) but may jump; bisection then stops at the jump.
    """

    def f(r: float) -> tuple[float, dubins.DubinsPath]:
        p = dubins.shortest_path(*start, *goal, r)
        return p.length_m + _TWO_PI * turns * r - target_m, p

    lo, hi = rho, rho * (turns + 1) / turns if turns else 2.0 * rho
    f_lo, _ = f(lo)
    if f_lo > 0.0:
        return None
    f_hi, p_hi = f(hi)
    while f_hi < 0.0 and hi < 64.0 * rho:
        lo, hi = hi, 2.0 * hi
        f_hi, p_hi = f(hi)
    if f_hi < 0.0:
        return None
    tol = 1e-11 * max(1.0, target_m)
    for _ in range(_BISECT):
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi or f_hi <= tol:
            break
        f_mid, p_mid = f(mid)
        if f_mid < 0.0:
            lo = mid
        else:
            hi, f_hi, p_hi = mid, f_mid, p_mid
    return p_hi if f_hi <= tol else None


def _turned(
    x: np.ndarray | float, y: np.ndarray | float, yaw: float, rho: float, phi: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose after a turn of signed angle phi (+ left) on radius rho."""
    phi = np.asarray(phi, dtype=float)
    sign = np.where(phi >= 0.0, 1.0, -1.0)
    yaw1 = yaw + phi
    return (
        x + sign * rho * (np.sin(yaw1) - math.sin(yaw)),
        y - sign * rho * (np.cos(yaw1) - math.cos(yaw)),
        yaw1,
    )


def _lengthen(
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    rho: float,
    target_m: float,
) -> tuple[float, dubins.DubinsPath] | None:
    """An arc of signed angle phi at the start then a Dubins path, horizontal length target_m.

    Every word after the arc is allowed (the total only has to equal target_m, which is the least
    length any climb at the limit needs). Grid over phi in both directions, then bisection on
    each bracket of a fixed word, smallest |phi| first. Returns (phi, path) with
    rho |phi| + path.length in [target_m, target_m (1 + 1e-11)], or None.
    """
    x0, y0, yaw0 = start
    grid = np.linspace(0.0, _TWO_PI, _GRID)
    phis = np.concatenate([grid, -grid])
    tx, ty, tyaw = _turned(x0, y0, yaw0, rho, phis)
    segs = dubins.word_pieces(tx / rho, ty / rho, tyaw, goal[0] / rho, goal[1] / rho, goal[2])
    tol = 1e-11 * max(1.0, target_m)
    candidates: list[tuple[float, int, int, int]] = []
    for k, (t, p, q) in enumerate(segs):
        h = rho * (np.abs(phis) + t + p + q)
        for direction in (0, 1):
            hh = h[direction * _GRID : (direction + 1) * _GRID]
            up = (hh[:-1] < target_m) & (hh[1:] >= target_m) & np.isfinite(hh[1:])
            candidates.extend((float(grid[i]), direction, k, int(i)) for i in np.nonzero(up)[0])
    for _, direction, k, i in sorted(candidates):
        sign = 1.0 if direction == 0 else -1.0
        word = dubins.WORDS[k]

        def h_of(phi_abs: float, sign: float = sign, word: str = word):
            x, y, yaw = _turned(x0, y0, yaw0, rho, sign * phi_abs)
            p = dubins.path_of_word(float(x), float(y), float(yaw), *goal, rho, word)
            return (math.inf, None) if p is None else (rho * phi_abs + p.length_m, p)

        lo, hi = float(grid[i]), float(grid[i + 1])
        h_hi, p_hi = h_of(hi)
        for _ in range(_BISECT):
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi or h_hi - target_m <= tol:
                break
            h_mid, p_mid = h_of(mid)
            if h_mid < target_m:
                lo = mid
            else:
                hi, h_hi, p_hi = mid, h_mid, p_mid
        if p_hi is not None and h_hi - target_m <= tol:
            return sign * hi, p_hi
    return None


def shortest_path(
    x0_m: float,
    y0_m: float,
    z0_m: float,
    yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    z1_m: float,
    yaw1_rad: float,
    radius_m: float,
    max_climb_rad: float,
    max_dive_rad: float | None = None,
) -> DubinsAirplanePath:
    """Shortest Dubins airplane path between (x, y, z, yaw) configurations.

    radius_m: minimum horizontal turn radius rho. max_climb_rad, max_dive_rad: positive limits of
    the flight-path angle when climbing and diving (max_dive_rad defaults to max_climb_rad).
    """
    rho = dubins.check_radius(radius_m)
    climb = _check_angle("max_climb_rad", max_climb_rad)
    dive = climb if max_dive_rad is None else _check_angle("max_dive_rad", max_dive_rad)
    dubins.check_finite(z0_m=z0_m, z1_m=z1_m)
    start = (float(x0_m), float(y0_m), float(yaw0_rad))
    goal = (float(x1_m), float(y1_m), float(yaw1_rad))
    planar = dubins.shortest_path(*start, *goal, rho)
    length = planar.length_m
    dz = float(z1_m) - float(z0_m)
    tan_g = math.tan(climb if dz > 0.0 else dive)
    need_m = abs(dz) / tan_g  # least horizontal length of any feasible path

    turns, extra, radius, at_limit = 0, 0.0, rho, True
    path = planar
    if need_m <= length:
        case: AltitudeCase = "low"
        at_limit = need_m == length
    elif need_m > length + _TWO_PI * rho:
        case = "high"
        turns = math.floor((need_m - length) / (_TWO_PI * rho))
        found = _radius_for(start, goal, rho, turns, need_m)
        if found is not None:
            path, radius = found, found.radius_m
        else:
            rest = _lengthen(start, goal, rho, need_m - _TWO_PI * turns * rho)
            if rest is not None:
                extra, path = rest
            else:
                turns, at_limit = turns + 1, False
    else:
        case = "medium"
        rest = _lengthen(start, goal, rho, need_m)
        if rest is not None:
            extra, path = rest
        else:
            found = _radius_for(start, goal, rho, 0, need_m)
            if found is not None:
                path, radius = found, found.radius_m
            else:
                turns, at_limit = 1, False

    # pieces chained end to start, so yaw is continuous (unwrapped) through a helix
    pieces: list[Primitive] = []
    x, y, yaw = start
    if turns:
        sign = 1.0 if path.word[0] == "L" else -1.0
        pieces.append(_arc(x, y, yaw, _TWO_PI * turns * radius, sign / radius))
        x, y, yaw = pieces[-1].end_pose()
    if extra != 0.0:
        pieces.append(_arc(x, y, yaw, abs(extra) * rho, math.copysign(1.0, extra) / rho))
        x, y, yaw = pieces[-1].end_pose()
    pieces.extend(replace(path, x0_m=x, y0_m=y, yaw0_rad=yaw).primitives())
    length_2d = float(sum(p.length_m for p in pieces))
    gamma = math.atan2(dz, length_2d) if length_2d > 0.0 else 0.0
    return DubinsAirplanePath(
        case=case,
        word=path.word,
        pieces=tuple(pieces),
        length_2d_m=length_2d,
        length_3d_m=math.hypot(length_2d, dz),
        alt_s_m=(0.0, length_2d),
        alt_z_m=(float(z0_m), float(z1_m)),
        gamma_rad=gamma,
        radius_m=radius,
        helix_turns=turns,
        extra_turn_rad=extra,
        at_limit=at_limit,
    )


def length_3d(
    x0_m: float,
    y0_m: float,
    z0_m: float,
    yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    z1_m: float,
    yaw1_rad: float,
    radius_m: float,
    max_climb_rad: float,
    max_dive_rad: float | None = None,
) -> float:
    """3D length (metres) of `shortest_path` with the same arguments."""
    return shortest_path(
        x0_m,
        y0_m,
        z0_m,
        yaw0_rad,
        x1_m,
        y1_m,
        z1_m,
        yaw1_rad,
        radius_m,
        max_climb_rad,
        max_dive_rad,
    ).length_3d_m
