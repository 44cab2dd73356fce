"""Path manager: where the aircraft is along a planned trajectory, and what the path asks there.

Walks the primitives of a `planner.curves.trajectory.Trajectory` by along-track position: the
aircraft is projected onto the current primitive (orthogonal projection onto the line, radial
projection onto the arc, as in Park, Deyst and How 2004, "A new nonlinear guidance logic for
trajectory tracking", AIAA GNC, sec. III, where the path is described relative to the closest
point; onto a clothoid, the ramp of a continuous-curvature turn, by Newton's method on the
along-track error from the last estimate, its positions by `planner.curves.clothoid`), and the
manager advances to the next primitive once the projection passes the current primitive's end.
Only the current and the next primitive are ever candidates, so a closed
tour that passes near itself is never short-cut.

Arc projection is continuous: the angle about the centre is unwrapped against the previous
along-track estimate, so a helix sweeping more than 2 pi keeps counting turns.

Signs: cross-track error is + when the aircraft is LEFT of the path (the side a + curvature turns
to). Units: metres, radians, ENU, yaw counter-clockwise from +x.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

from planner.curves.clothoid import clothoid_xy_scalar
from planner.curves.trajectory import Primitive, Trajectory

_K_EPS = 1e-12
_TAU = 2.0 * math.pi
_new = object.__new__


def wrap_pi(a_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class PathPoint:
    """The path at the aircraft's along-track position.

    index: active primitive; s_m: along-track position on the trajectory, in [0, length_m];
    s_local_m: unclipped position on the active primitive (negative before its start);
    xtrack_m: signed cross-track error (+ left of path); x_path_m, y_path_m: the projection;
    yaw_path_rad: path tangent yaw there; curvature_1pm: signed curvature (+ left turn);
    alt_cmd_m: z(s) of the profile; gamma_cmd_rad: planned flight-path angle at s;
    finished: the last primitive's end has been passed.
    """

    index: int
    s_m: float
    s_local_m: float
    xtrack_m: float
    x_path_m: float
    y_path_m: float
    yaw_path_rad: float
    curvature_1pm: float
    alt_cmd_m: float
    gamma_cmd_rad: float
    finished: bool


def project_onto_primitive(
    prim: Primitive, x_m: float, y_m: float, s_guess_m: float = 0.0
) -> tuple[float, float]:
    """(s_local_m, xtrack_m) of point (x, y) on the primitive's (extended) line or circle.

    For an arc, the answer is the along-track position closest to `s_guess_m` whose radial
    projection is the point (the angle is unwrapped about the guess). For a clothoid, the foot
    of the perpendicular nearest the guess (`_Geom`'s Newton iteration).
    """
    if prim.sharpness_1pm2 != 0.0:
        return _Geom(prim).project(x_m, y_m, s_guess_m)
    k = prim.curvature_1pm
    if abs(k) < _K_EPS:
        c, s = math.cos(prim.yaw0_rad), math.sin(prim.yaw0_rad)
        dx, dy = x_m - prim.x0_m, y_m - prim.y0_m
        return dx * c + dy * s, c * dy - s * dx
    cx, cy = prim.center_xy()  # type: ignore[misc]
    dx, dy = x_m - cx, y_m - cy
    d = math.hypot(dx, dy)
    xg, yg, _ = prim.pose_at(s_guess_m)
    th_guess = math.atan2(float(yg) - cy, float(xg) - cx)
    th = math.atan2(dy, dx)
    s_local = s_guess_m + wrap_pi(th - th_guess) / k
    xtrack = 1.0 / k - math.copysign(d, k)
    return s_local, xtrack


class _Geom:
    """One primitive as plain floats (the per-step maths stays in Python scalars, no numpy).

    The poses of an arc or a clothoid are remembered for the last two distances asked
    (`pose`): a guidance step projects from the along-track position whose pose the step
    before computed (`PathManager.update`), with at most the L1 reference point's pose asked
    in between. A pose is a function of s alone, so a remembered one is the same numbers."""

    __slots__ = (
        "c0",
        "cx",
        "cy",
        "k",
        "length",
        "line",
        "memo",
        "s0",
        "sig",
        "x0",
        "y0",
        "yaw0",
    )

    def __init__(self, prim: Primitive) -> None:
        self.x0, self.y0, self.yaw0 = float(prim.x0_m), float(prim.y0_m), float(prim.yaw0_rad)
        self.c0, self.s0 = math.cos(self.yaw0), math.sin(self.yaw0)
        self.length, self.k = float(prim.length_m), float(prim.curvature_1pm)
        self.sig = float(prim.sharpness_1pm2)
        self.line = abs(self.k) < _K_EPS and self.sig == 0.0
        if abs(self.k) < _K_EPS or self.sig != 0.0:
            self.cx = self.cy = 0.0
        else:
            self.cx, self.cy = self.x0 - self.s0 / self.k, self.y0 + self.c0 / self.k
        # (s, pose) of the last two distances, newest first (s = 0 is not remembered: its two
        # signed zeros compare equal)
        nothing = (math.nan, (0.0, 0.0, 0.0))
        self.memo = (nothing, nothing)

    def pose(self, s_m: float) -> tuple[float, float, float]:
        """(x, y, yaw) at distance s from the start: `Primitive.pose_at` in scalars."""
        k = self.k
        if self.line:
            return self.x0 + s_m * self.c0, self.y0 + s_m * self.s0, self.yaw0 + k * s_m
        new, old = self.memo
        if s_m == new[0]:
            return new[1]
        if s_m == old[0]:
            self.memo = old, new
            return old[1]
        if self.sig != 0.0:
            dx, dy = clothoid_xy_scalar(self.yaw0, k, self.sig, s_m)
            pose = self.x0 + dx, self.y0 + dy, self.yaw0 + s_m * (k + 0.5 * self.sig * s_m)
        else:
            yaw = self.yaw0 + k * s_m
            pose = (
                self.x0 + (math.sin(yaw) - self.s0) / k,
                self.y0 - (math.cos(yaw) - self.c0) / k,
                yaw,
            )
        if s_m != 0.0:
            self.memo = (s_m, pose), new
        return pose

    def project(self, x_m: float, y_m: float, s_guess_m: float) -> tuple[float, float]:
        """`project_onto_primitive` in scalars."""
        if self.line:
            dx, dy = x_m - self.x0, y_m - self.y0
            return dx * self.c0 + dy * self.s0, self.c0 * dy - self.s0 * dx
        if self.sig != 0.0:
            return self._project_clothoid(x_m, y_m, s_guess_m)
        k = self.k
        dx, dy = x_m - self.cx, y_m - self.cy
        xg, yg, _ = self.pose(s_guess_m)
        th_guess = math.atan2(yg - self.cy, xg - self.cx)
        s_local = s_guess_m + wrap_pi(math.atan2(dy, dx) - th_guess) / k
        return s_local, 1.0 / k - math.copysign(math.hypot(dx, dy), k)

    def curvature(self, s_m: float) -> float:
        return self.k + self.sig * s_m

    def _project_clothoid(self, x_m: float, y_m: float, s_guess_m: float) -> tuple[float, float]:
        """Newton's method on the along-track error e(s) = (p - c(s)) . t(s), whose derivative
        is -(1 - k(s) d), d the signed lateral offset; from the guess, clamped to one length
        beyond either end."""
        s = min(max(s_guess_m, -self.length), 2.0 * self.length)
        lat = 0.0
        for _ in range(12):
            px, py, yaw = self.pose(s)
            c, sn = math.cos(yaw), math.sin(yaw)
            dx, dy = x_m - px, y_m - py
            along = dx * c + dy * sn
            lat = c * dy - sn * dx
            d = 1.0 - (self.k + self.sig * s) * lat
            step = along / (d if d > 0.2 else 0.2)
            s += step
            if abs(step) < 1e-7:
                break
        return s, lat


class PathManager:
    """Stateful walker over a trajectory's primitives (the state is the active primitive and the
    last along-track estimate; call `update` once per guidance step).

    The trajectory is copied once into plain Python floats (primitive geometry, primitive start
    positions, the altitude knots and slopes), so a guidance step does scalar arithmetic and a
    `bisect` instead of numpy calls on 0-d arrays; the results equal `Trajectory.altitude_at`,
    `gamma_at`, `primitive_index_at` and `Primitive.pose_at`."""

    def __init__(self, trajectory: Trajectory) -> None:
        if len(trajectory.primitives) == 0:
            raise ValueError("trajectory has no primitives")
        if trajectory.length_m <= 0.0:
            raise ValueError("trajectory length_m must be positive")
        self.trajectory = trajectory
        self._geom = [_Geom(p) for p in trajectory.primitives]
        self._last = len(self._geom) - 1
        self._s_start = [float(v) for v in trajectory.s_start_m]
        self._length = float(trajectory.length_m)
        self._closed = bool(trajectory.closed)
        self._alt_s = [float(v) for v in trajectory.alt_s_m]
        self._alt_z = [float(v) for v in trajectory.alt_z_m]
        self._slope = [
            (z1 - z0) / max(s1 - s0, 1e-12)
            for s0, s1, z0, z1 in zip(
                self._alt_s, self._alt_s[1:], self._alt_z, self._alt_z[1:], strict=False
            )
        ]
        self._gamma = [math.atan(m) for m in self._slope]
        self.index = 0
        self.s_local_m = 0.0
        self.finished = False
        self._skip_empty()

    def _skip_empty(self) -> None:
        geom = self._geom
        while self.index < len(geom) - 1 and geom[self.index].length <= 0.0:
            self.index += 1

    def _altitude(self, s_m: float) -> float:
        """np.interp of the altitude knots (held at the end values outside them)."""
        xs, zs = self._alt_s, self._alt_z
        if s_m <= xs[0]:
            return zs[0]
        if s_m >= xs[-1]:
            return zs[-1]
        i = bisect_right(xs, s_m) - 1
        return zs[i] + (s_m - xs[i]) * (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i])

    def _gamma_at(self, s_m: float) -> float:
        """Flight-path angle of the profile segment containing s (right-continuous)."""
        gamma = self._gamma
        i = bisect_right(self._alt_s, s_m) - 1
        return gamma[0 if i < 0 else i if i < len(gamma) else -1]

    def _index_at(self, s_m: float) -> int:
        i = bisect_right(self._s_start, s_m) - 1
        last = self._last
        return 0 if i < 0 else i if i < last else last

    def update(self, x_m: float, y_m: float) -> PathPoint:
        """Project the aircraft, advance past finished primitives, return the path there."""
        geom = self._geom
        last = self._last
        s_loc, xt = geom[self.index].project(x_m, y_m, self.s_local_m)
        # Advance through primitives whose end the projection has passed (current -> next only,
        # repeated for primitives shorter than one guidance step).
        while not self.finished and s_loc >= geom[self.index].length:
            if self.index == last:
                self.finished = True
                break
            self.index += 1
            s_loc, xt = geom[self.index].project(x_m, y_m, 0.0)
        self.s_local_m = s_loc
        g = geom[self.index]
        s_clip = 0.0 if 0.0 > s_loc else s_loc  # min(max(s_loc, 0.0), g.length)
        s_clip = g.length if g.length < s_clip else s_clip
        s = self._s_start[self.index] + s_clip
        xp, yp, yawp = g.pose(s_clip)
        length = self._length
        # the profile at s: one bisection short of the end (profile_at(s) is _altitude(s) and
        # _gamma_at(s) there), both read as they are at the end
        z, gm = self.profile_at(s) if s < length else (self._altitude(s), self._gamma_at(length))
        # built as `PathPoint(...)` would, without the frozen dataclass's per-field __setattr__
        pt = _new(PathPoint)
        pt.__dict__.update(
            index=self.index,
            s_m=s,
            s_local_m=s_loc,
            xtrack_m=xt,
            x_path_m=xp,
            y_path_m=yp,
            yaw_path_rad=(yawp + math.pi) % _TAU - math.pi,  # wrap_pi
            curvature_1pm=g.k + g.sig * s_clip,
            alt_cmd_m=z,
            gamma_cmd_rad=gm,
            finished=self.finished,
        )
        return pt

    def pose_at(self, s_m: float) -> tuple[float, float, float]:
        """(x, y, yaw) at along-track s, wrapping past the end of a closed tour and extending the
        final tangent line past the end of an open one."""
        length = self._length
        if self._closed:
            s_m = s_m % length
        elif s_m > length:
            xe, ye, yawe = self._geom[-1].pose(self._geom[-1].length)
            ds = s_m - length
            return xe + ds * math.cos(yawe), ye + ds * math.sin(yawe), yawe
        s_m = 0.0 if 0.0 > s_m else s_m  # max(s_m, 0.0)
        i = self._index_at(s_m)
        return self._geom[i].pose(s_m - self._s_start[i])

    @property
    def length_m(self) -> float:
        """The trajectory's length [m]."""
        return self._length

    def _wrapped(self, s_m: float) -> float:
        """s wrapped onto a closed tour, clamped to [0, length] on an open one."""
        length = self._length
        if self._closed:
            return s_m % length
        s_m = 0.0 if 0.0 > s_m else s_m  # min(max(s_m, 0.0), length)
        return length if length < s_m else s_m

    def profile_at(self, s_m: float) -> tuple[float, float]:
        """(alt_m, gamma_rad) of the altitude profile at along-track s (wrapping a closed tour;
        held at the end value past an open end): `_altitude` and `_gamma_at` of the wrapped s,
        from one bisection."""
        s_m = self._wrapped(s_m)
        xs, zs, gamma = self._alt_s, self._alt_z, self._gamma
        i = bisect_right(xs, s_m) - 1
        g = gamma[0 if i < 0 else i if i < len(gamma) else -1]
        if s_m <= xs[0]:
            return zs[0], g
        if s_m >= xs[-1]:
            return zs[-1], g
        return zs[i] + (s_m - xs[i]) * (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]), g

    def vertical_curvature_at(self, s_m: float, half_window_m: float) -> float:
        """The profile's vertical curvature d gamma / ds [1/m] (+ pulling up) at along-track s:
        the change of the planned flight-path angle over [s - h, s + h] divided by 2 h (the
        profile is piecewise linear, so its curvature sits in its knots: this is its mean over
        the window); wrapping and ends as `profile_at` (its gamma alone)."""
        h = half_window_m
        gamma = self._gamma
        if len(gamma) == 1:  # one segment: both reads are its gamma (no bisection needed)
            return (gamma[0] - gamma[0]) / (2.0 * h)
        return (self._gamma_at(self._wrapped(s_m + h)) - self._gamma_at(self._wrapped(s_m - h))) / (
            2.0 * h
        )

    def curvature_at(self, s_m: float) -> float:
        """Signed curvature at along-track s (wrapping a closed tour; 0 past an open end)."""
        length = self._length
        if self._closed:
            s_m = s_m % length
        elif s_m >= length:
            return 0.0
        s_m = 0.0 if 0.0 > s_m else s_m  # max(s_m, 0.0)
        i = self._index_at(s_m)
        g = self._geom[i]
        return g.k + g.sig * (s_m - self._s_start[i])
