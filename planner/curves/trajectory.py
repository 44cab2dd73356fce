"""Trajectory: a chain of ground primitives (lines, arcs, clothoids) with an altitude profile.

A primitive is a straight line (curvature 0), a circular arc (signed curvature, + is a left,
counter-clockwise turn) or a clothoid, whose curvature changes linearly from its start value at
`sharpness_1pm2` per metre (the ramps of continuous-curvature turns, `planner.curves.ccturns`;
positions by the Fresnel integrals of `planner.curves.clothoid`), parameterised by horizontal
arc length s. A helix is an arc whose sweep
may exceed 2 pi, with the altitude profile climbing along it. The altitude is one piecewise-linear
function z(s) over the whole trajectory, so climbs can start inside a covering segment (thesis
4.4) and cross primitive boundaries freely.

Units: metres, radians, ENU (x east, y north, z up), yaw counter-clockwise from +x.
The parameter s is horizontal (ground-projected) length; `length_3d_m` integrates along slopes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from planner.curves.clothoid import clothoid_xy

PrimitiveKind = Literal["cover", "maneuver"]


@dataclass(frozen=True)
class Primitive:
    """One piece of ground track: curvature `curvature_1pm` at its start, changing at
    `sharpness_1pm2` per metre along it (0: a line or an arc, the default).

    kind "cover" is (part of) covering segment `index`; "maneuver" belongs to maneuver `index`
    (the maneuver that follows covering segment `index` in flying order).
    """

    x0_m: float
    y0_m: float
    yaw0_rad: float
    length_m: float
    curvature_1pm: float
    kind: PrimitiveKind
    index: int
    sharpness_1pm2: float = 0.0

    def curvature_at(self, s_m: np.ndarray | float) -> np.ndarray:
        """Signed curvature at distance s from the start (vectorised)."""
        return self.curvature_1pm + self.sharpness_1pm2 * np.asarray(s_m, dtype=float)

    @property
    def end_curvature_1pm(self) -> float:
        return float(self.curvature_1pm + self.sharpness_1pm2 * self.length_m)

    def pose_at(self, s_m: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, yaw) at horizontal distance s from the primitive's start (vectorised)."""
        s = np.asarray(s_m, dtype=float)
        k = self.curvature_1pm
        sig = self.sharpness_1pm2
        if sig != 0.0:
            dx, dy = clothoid_xy(self.yaw0_rad, k, sig, s)
            return self.x0_m + dx, self.y0_m + dy, self.yaw0_rad + s * (k + 0.5 * sig * s)
        yaw = self.yaw0_rad + k * s
        if abs(k) < 1e-12:
            x = self.x0_m + s * np.cos(self.yaw0_rad)
            y = self.y0_m + s * np.sin(self.yaw0_rad)
        else:
            x = self.x0_m + (np.sin(yaw) - np.sin(self.yaw0_rad)) / k
            y = self.y0_m - (np.cos(yaw) - np.cos(self.yaw0_rad)) / k
        return x, y, yaw

    def end_pose(self) -> tuple[float, float, float]:
        x, y, yaw = self.pose_at(self.length_m)
        return float(x), float(y), float(yaw)

    def center_xy(self) -> tuple[float, float] | None:
        """Turn centre of an arc, None for a line or a clothoid."""
        k = self.curvature_1pm
        if abs(k) < 1e-12 or self.sharpness_1pm2 != 0.0:
            return None
        return (
            self.x0_m - np.sin(self.yaw0_rad) / k,
            self.y0_m + np.cos(self.yaw0_rad) / k,
        )


@dataclass(frozen=True)
class TrajectorySamples:
    """Samples along a trajectory; every array has shape (N,)."""

    s_m: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    yaw_rad: np.ndarray
    curvature_1pm: np.ndarray
    gamma_rad: np.ndarray  # flight-path angle from the altitude profile (+ climbing)
    primitive: np.ndarray  # int index into Trajectory.primitives

    def xyz(self) -> np.ndarray:
        return np.column_stack([self.x_m, self.y_m, self.z_m])


@dataclass(frozen=True)
class Trajectory:
    """Primitives in flying order plus z(s) as knots (`alt_s_m` increasing, `alt_z_m`)."""

    primitives: tuple[Primitive, ...]
    alt_s_m: np.ndarray
    alt_z_m: np.ndarray
    closed: bool = False
    s_start_m: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lengths = np.array([p.length_m for p in self.primitives], dtype=float)
        starts = np.concatenate([[0.0], np.cumsum(lengths)])
        object.__setattr__(self, "s_start_m", starts)

    @property
    def length_m(self) -> float:
        """Horizontal (ground-projected) length."""
        return float(self.s_start_m[-1])

    @property
    def length_3d_m(self) -> float:
        """Length along the slopes of the altitude profile."""
        ds = np.diff(self.alt_s_m)
        dz = np.diff(self.alt_z_m)
        return float(np.sum(np.hypot(ds, dz)))

    def altitude_at(self, s_m: np.ndarray | float) -> np.ndarray:
        return np.interp(s_m, self.alt_s_m, self.alt_z_m)

    def gamma_at(self, s_m: np.ndarray | float) -> np.ndarray:
        """Flight-path angle of the profile segment containing s (right-continuous)."""
        s = np.asarray(s_m, dtype=float)
        slopes = np.diff(self.alt_z_m) / np.maximum(np.diff(self.alt_s_m), 1e-12)
        i = np.clip(np.searchsorted(self.alt_s_m, s, side="right") - 1, 0, len(slopes) - 1)
        return np.arctan(slopes[i])

    def primitive_index_at(self, s_m: np.ndarray | float) -> np.ndarray:
        s = np.asarray(s_m, dtype=float)
        i = np.searchsorted(self.s_start_m, s, side="right") - 1
        return np.clip(i, 0, len(self.primitives) - 1)

    def _params(self) -> tuple[np.ndarray, ...]:
        """Per-primitive (x0, y0, yaw0, curvature, sharpness) arrays, cached."""
        cached = self.__dict__.get("_param_cache")
        if cached is None:
            cached = tuple(
                np.array([getattr(p, a) for p in self.primitives], dtype=float)
                for a in ("x0_m", "y0_m", "yaw0_rad", "curvature_1pm", "sharpness_1pm2")
            )
            object.__setattr__(self, "_param_cache", cached)
        return cached

    def ground_at(self, s_m: np.ndarray) -> tuple[np.ndarray, ...]:
        """(s clipped to the track, x, y, yaw, curvature, primitive index) at `s_m`: the
        ground track only (`sample_at` adds the altitude and flight-path angle)."""
        s = np.clip(np.asarray(s_m, dtype=float), 0.0, self.length_m)
        idx = self.primitive_index_at(s)
        px0, py0, pyaw0, pk, psg = self._params()
        x0, y0, kk, ss = px0[idx], py0[idx], pk[idx], psg[idx]
        yaw0 = pyaw0[idx]
        cos0, sin0 = np.cos(pyaw0)[idx], np.sin(pyaw0)[idx]  # per primitive, then per sample
        u = s - self.s_start_m[idx]
        yaw = yaw0 + kk * u
        x = x0 + u * cos0  # straight; the arcs below
        y = y0 + u * sin0
        arc = np.flatnonzero(np.abs(kk) >= 1e-12)
        ya, ka = yaw[arc], kk[arc]
        x[arc] = x0[arc] + (np.sin(ya) - sin0[arc]) / ka
        y[arc] = y0[arc] - (np.cos(ya) - cos0[arc]) / ka
        spiral = np.flatnonzero(ss != 0.0)
        if spiral.size:  # clothoids: Fresnel positions, linear curvature (lines and arcs as above)
            us, sg = u[spiral], ss[spiral]
            dx, dy = clothoid_xy(yaw0[spiral], kk[spiral], sg, us)
            x[spiral] = x0[spiral] + dx
            y[spiral] = y0[spiral] + dy
            yaw[spiral] += 0.5 * sg * us * us
            kk = kk + ss * u
        return s, x, y, yaw, kk, idx

    def sample_at(self, s_m: np.ndarray) -> TrajectorySamples:
        s, x, y, yaw, kk, idx = self.ground_at(s_m)
        return TrajectorySamples(
            s_m=s,
            x_m=x,
            y_m=y,
            z_m=self.altitude_at(s),
            yaw_rad=yaw,
            curvature_1pm=kk,
            gamma_rad=self.gamma_at(s),
            primitive=idx.astype(np.int64),
        )

    def cover_runs(self) -> list[tuple[int, int, int]]:
        """The covering passes: runs of consecutive "cover" primitives with the same index, as
        (first primitive, last primitive, segment index), in flying order."""
        prims = self.primitives
        out = []
        i = 0
        while i < len(prims):
            if prims[i].kind != "cover":
                i += 1
                continue
            j = i
            while (
                j + 1 < len(prims)
                and prims[j + 1].kind == "cover"
                and (prims[j + 1].index == prims[i].index)
            ):
                j += 1
            out.append((i, j, prims[i].index))
            i = j + 1
        return out

    def sample_s(self, step_m: float) -> np.ndarray:
        """Track positions no more than `step_m` apart, both ends and every primitive start."""
        if step_m <= 0:
            raise ValueError("step_m must be positive")
        lengths = self._lengths()
        return self._split_s(lengths, np.maximum(1, np.ceil(lengths / step_m)).astype(int))

    def _lengths(self) -> np.ndarray:
        return np.array([p.length_m for p in self.primitives], dtype=float)

    def _split_s(self, lengths: np.ndarray, n: np.ndarray) -> np.ndarray:
        """The track positions cutting primitive i (of length `lengths[i]`) into `n[i]` equal
        parts, k L / n from its start for k < n, then the track's end."""
        first = np.repeat(np.cumsum(n) - n, n)  # each position's first of its primitive
        prim = np.repeat(np.arange(len(n)), n)
        k = np.arange(first.shape[0]) - first
        s = self.s_start_m[prim] + k * (lengths / n)[prim]
        return np.concatenate([s, [self.length_m]])

    def chord_s(self, tolerance_m: float) -> np.ndarray:
        """Increasing track positions, both ends, every primitive start and altitude knot among
        them, such that the polyline through the trajectory's points at them stays within
        `tolerance_m` of the ground track: on a primitive whose |curvature| is at most k (at
        one of its ends: it is linear along a clothoid), points ds = sqrt(8 tol / k) apart, as
        a chord spanning an arc of length ds and curvature k lies at most k ds^2 / 8 from it
        (the sagitta); a line needs only its ends. Between two of them the altitude is linear
        in s, as the profile is between its knots. What a map draws of the path: the demo's
        12 km in ~1 600 points for 2 cm, against 12 000 sampled a metre apart."""
        if not (np.isfinite(tolerance_m) and tolerance_m > 0):
            raise ValueError(f"tolerance_m must be a positive number, got {tolerance_m!r}")
        _, _, _, k0, sharp = self._params()
        lengths = self._lengths()
        k_max = np.maximum(np.abs(k0), np.abs(k0 + sharp * lengths))
        n = np.maximum(1, np.ceil(lengths * np.sqrt(k_max / (8.0 * tolerance_m)))).astype(int)
        knots = self.alt_s_m[(self.alt_s_m > 0.0) & (self.alt_s_m < self.length_m)]
        s = np.sort(np.concatenate([self._split_s(lengths, n), knots]))
        return s[np.concatenate([[True], np.diff(s) > 0.0])]

    def sample(self, step_m: float) -> TrajectorySamples:
        """Samples no more than `step_m` apart, including both ends and every primitive start."""
        return self.sample_at(self.sample_s(step_m))
