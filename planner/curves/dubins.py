"""Shortest planar Dubins paths, exact and in closed form, scalar and vectorised.

Dubins (1957), "On curves of minimal length with a constraint on average curvature, and with
prescribed initial and terminal positions and tangents", Amer. J. Math. 79(3): a shortest path
of curvature at most 1/rho between two poses is one of the six words LSL, RSR, LSR, RSL, RLR,
LRL (C = arc of radius rho, S = straight line). The closed forms for the three segment lengths
(t, p, q) of each word are those of Shkel & Lumelsky (2001), "Classification of the Dubins set",
Robotics and Autonomous Systems 34, Sec. 2 (eqs. for L_LSL ... L_LRL), written, as there, in the
frame normalised by rho in which the start is at the origin and the goal on the +x axis at
distance d, with alpha = yaw0 - phi and beta = yaw1 - phi (phi = bearing of the goal):

    LSL: p^2 = 2 + d^2 - 2 cos(alpha - beta) + 2 d (sin alpha - sin beta)
    RSR: p^2 = 2 + d^2 - 2 cos(alpha - beta) + 2 d (sin beta - sin alpha)
    LSR: p^2 = -2 + d^2 + 2 cos(alpha - beta) + 2 d (sin alpha + sin beta)
    RSL: p^2 = -2 + d^2 + 2 cos(alpha - beta) - 2 d (sin alpha + sin beta)
    RLR: p = 2 pi - acos((6 - d^2 + 2 cos(alpha - beta) + 2 d (sin alpha - sin beta)) / 8)
    LRL: p = 2 pi - acos((6 - d^2 + 2 cos(alpha - beta) + 2 d (sin beta - sin alpha)) / 8)

with t and q from the bearing of the line joining the two circle centres. The implementation
computes that bearing from the centre difference vector explicitly so that the coincident-circle
case (goal on the start turning circle, or goal = start) is exact: the first arc is then zero.

What the math does not have: the Dubins distance is asymmetric (d(a, b) != d(b, a)) and
discontinuous in the goal pose, so it is not a metric. Arc lengths are reduced modulo 2 pi;
values within 1e-10 rad of 2 pi are snapped to 0 (a full circle is the identity on poses).

Units: metres and radians, ENU, yaw counter-clockwise from +x. L is a left (counter-clockwise)
turn with curvature +1/rho, R a right turn with curvature -1/rho.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.curves.trajectory import Primitive, PrimitiveKind, Trajectory, TrajectorySamples

WORDS: tuple[str, ...] = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")
"""Word order; `lengths_matrix` returns indices into this tuple (ties go to the first)."""

_TWO_PI = 2.0 * math.pi
_SNAP_RAD = 1e-10  # arcs this close to 2 pi are a full circle: snapped to 0
_COINCIDENT = 1e-12  # normalised centre distance below which two circles coincide
_CURV_SIGN = {"L": 1.0, "R": -1.0, "S": 0.0}


def _mod2pi(a: np.ndarray) -> np.ndarray:
    """a modulo 2 pi in [0, 2 pi); within _SNAP_RAD below 2 pi snaps to 0."""
    return np.maximum(a - _TWO_PI * np.floor((a + _SNAP_RAD) * (1.0 / _TWO_PI)), 0.0)


def word_pieces(
    x0: np.ndarray,
    y0: np.ndarray,
    th0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    th1: np.ndarray,
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(t, p, q) of each word of WORDS, in units of rho; p is inf where the word is infeasible.

    Positions are already divided by rho. Inputs broadcast together; outputs are flat (size of the
    broadcast shape). This is Shkel & Lumelsky (2001) Sec. 2 written in the world frame: each
    bearing `atan2(...)` of the paper's normalised frame is the bearing of the vector joining the
    two turning-circle centres, and alpha, beta are yaw0 - phi, yaw1 - phi.
    """
    shape = np.broadcast_shapes(*(np.shape(v) for v in (x0, y0, th0, x1, y1, th1)))
    s0, c0, s1, c1 = np.sin(th0), np.cos(th0), np.sin(th1), np.cos(th1)

    def flat(v: np.ndarray) -> np.ndarray:
        v = np.asarray(v)
        return v.ravel() if v.shape == shape else np.broadcast_to(v, shape).ravel()

    # Turning-circle centres before broadcasting: left (x - sin, y + cos), right (x + sin, y - cos)
    l0x, l0y, r0x, r0y = x0 - s0, y0 + c0, x0 + s0, y0 - c0
    l1x, l1y, r1x, r1y = x1 - s1, y1 + c1, x1 + s1, y1 - c1
    th0, th1 = flat(th0), flat(th1)
    out: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    # LSL / LRL join the two left centres, RSR / RLR the two right centres.
    lx, ly = flat(l1x - l0x), flat(l1y - l0y)
    l_len = np.sqrt(lx * lx + ly * ly)
    l_dir = np.where(l_len < _COINCIDENT, th0, np.arctan2(ly, lx))
    rx, ry = flat(r1x - r0x), flat(r1y - r0y)
    r_len = np.sqrt(rx * rx + ry * ry)
    r_dir = np.where(r_len < _COINCIDENT, th0, np.arctan2(ry, rx))
    # LSL: t = dir - yaw0 (left), q = yaw1 - dir (left).
    out.append((_mod2pi(l_dir - th0), l_len, _mod2pi(th1 - l_dir)))
    # RSR: t = yaw0 - dir (right), q = dir - yaw1 (right).
    out.append((_mod2pi(th0 - r_dir), r_len, _mod2pi(r_dir - th1)))
    # LSR: left start centre to right goal centre; line heading = bearing + atan2(2, p).
    ux, uy = flat(r1x - l0x), flat(r1y - l0y)
    p2 = ux * ux + uy * uy - 4.0
    pp = np.sqrt(np.maximum(p2, 0.0))
    head = np.arctan2(uy * pp + 2.0 * ux, ux * pp - 2.0 * uy)
    pp = np.where(p2 >= -1e-12, pp, np.inf)
    out.append((_mod2pi(head - th0), pp, _mod2pi(head - th1)))
    # RSL: right start centre to left goal centre; line heading = bearing - atan2(2, p).
    vx, vy = flat(l1x - r0x), flat(l1y - r0y)
    p2 = vx * vx + vy * vy - 4.0
    pp = np.sqrt(np.maximum(p2, 0.0))
    head = np.arctan2(vy * pp - 2.0 * vx, vx * pp + 2.0 * vy)
    pp = np.where(p2 >= -1e-12, pp, np.inf)
    out.append((_mod2pi(th0 - head), pp, _mod2pi(th1 - head)))
    # RLR / LRL: a middle circle tangent to both end circles, centre distance <= 4 rho. Only the
    # feasible pairs are computed (most pairs of a large field are farther apart).
    for dist, bearing, sign in ((r_len, r_dir, -1.0), (l_len, l_dir, 1.0)):
        t = np.zeros_like(dist)
        p = np.full_like(dist, np.inf)
        q = np.zeros_like(dist)
        idx = np.nonzero(dist <= 4.0 + 1e-12)[0]
        if idx.size:
            dd, bb, a0, a1 = dist[idx], bearing[idx], th0[idx], th1[idx]
            # The middle arc of a CCC word sweeps between pi and 2 pi: never snap it to 0 (as
            # _mod2pi would near 2 pi, when the end circles nearly coincide).
            pm = _TWO_PI - np.arccos(np.clip(1.0 - dd * dd / 8.0, -1.0, 1.0))
            tm = _mod2pi(sign * (bb - a0) + pm / 2.0)
            t[idx] = tm
            p[idx] = pm
            q[idx] = _mod2pi(sign * (a1 - a0) - tm + pm)
        out.append((t, p, q))
    return out


def check_radius(radius_m: float) -> float:
    """The turning radius as a float; ValueError unless positive and finite."""
    r = float(radius_m)
    if not (math.isfinite(r) and r > 0.0):
        raise ValueError(f"radius_m must be positive and finite, got {radius_m!r}")
    return r


def check_finite(**values: float) -> None:
    """ValueError naming the first of the keyword values that is not finite."""
    for name, v in values.items():
        if not math.isfinite(float(v)):
            raise ValueError(f"{name} must be finite, got {v!r}")


@dataclass(frozen=True)
class DubinsPath:
    """A Dubins path: word, horizontal lengths of its three pieces (metres), start pose, radius."""

    word: str
    segment_lengths_m: tuple[float, float, float]
    length_m: float
    x0_m: float
    y0_m: float
    yaw0_rad: float
    radius_m: float

    def primitives(self, kind: PrimitiveKind = "maneuver", index: int = 0) -> tuple[Primitive, ...]:
        """Constant-curvature pieces in order, zero-length ones dropped, chained from the start."""
        out: list[Primitive] = []
        x, y, yaw = self.x0_m, self.y0_m, self.yaw0_rad
        for letter, seg_m in zip(self.word, self.segment_lengths_m, strict=True):
            if seg_m <= 0.0:
                continue
            prim = Primitive(
                x0_m=x,
                y0_m=y,
                yaw0_rad=yaw,
                length_m=seg_m,
                curvature_1pm=_CURV_SIGN[letter] / self.radius_m,
                kind=kind,
                index=index,
            )
            out.append(prim)
            x, y, yaw = prim.end_pose()
        return tuple(out)

    def end_pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) at the end of the chained primitives (yaw not wrapped)."""
        prims = self.primitives()
        if not prims:
            return self.x0_m, self.y0_m, self.yaw0_rad
        return prims[-1].end_pose()

    def trajectory(
        self, kind: PrimitiveKind = "maneuver", index: int = 0, z_m: float = 0.0
    ) -> Trajectory:
        """A level Trajectory at altitude z_m (needs a path of positive length)."""
        if self.length_m <= 0.0:
            raise ValueError("a zero-length Dubins path has no trajectory")
        return Trajectory(
            self.primitives(kind, index),
            np.array([0.0, self.length_m]),
            np.array([z_m, z_m]),
        )

    def sample(self, step_m: float) -> TrajectorySamples:
        """Samples no more than step_m apart (both ends and every piece start included), z = 0."""
        if not (math.isfinite(step_m) and step_m > 0.0):
            raise ValueError(f"step_m must be positive, got {step_m!r}")
        if self.length_m <= 0.0:
            one = np.zeros(1)
            return TrajectorySamples(
                s_m=one,
                x_m=np.full(1, self.x0_m),
                y_m=np.full(1, self.y0_m),
                z_m=one.copy(),
                yaw_rad=np.full(1, self.yaw0_rad),
                curvature_1pm=one.copy(),
                gamma_rad=one.copy(),
                primitive=np.zeros(1, dtype=np.int64),
            )
        return self.trajectory().sample(step_m)


def path_from_pieces(
    word_index: int,
    t: float,
    p: float,
    q: float,
    x0_m: float,
    y0_m: float,
    yaw0_rad: float,
    radius_m: float,
) -> DubinsPath:
    """The path of word `WORDS[word_index]` with pieces (t, p, q) in units of rho (as from
    `word_pieces`) from the start pose, of turning radius `radius_m`."""
    # pieces shorter than 1e-12 rho (rounding residue of a zero arc or line) are exactly 0
    segs = tuple(0.0 if v < 1e-12 else v * radius_m for v in (t, p, q))
    return DubinsPath(
        word=WORDS[word_index],
        segment_lengths_m=segs,
        length_m=float(sum(segs)),
        x0_m=float(x0_m),
        y0_m=float(y0_m),
        yaw0_rad=float(yaw0_rad),
        radius_m=radius_m,
    )


def word_pieces_scalar(
    x0_m: float,
    y0_m: float,
    yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    yaw1_rad: float,
    radius_m: float,
) -> list[tuple[float, float, float]]:
    """`word_pieces` of one pair of poses in metres: (t, p, q) per word of WORDS, in units of
    rho (p inf where the word is infeasible); ValueError for a non-finite pose."""
    check_finite(x0_m=x0_m, y0_m=y0_m, yaw0_rad=yaw0_rad, x1_m=x1_m, y1_m=y1_m, yaw1_rad=yaw1_rad)
    segs = word_pieces(
        np.asarray(float(x0_m) / radius_m),
        np.asarray(float(y0_m) / radius_m),
        np.asarray(float(yaw0_rad)),
        np.asarray(float(x1_m) / radius_m),
        np.asarray(float(y1_m) / radius_m),
        np.asarray(float(yaw1_rad)),
    )
    return [(float(t[0]), float(p[0]), float(q[0])) for t, p, q in segs]


def shortest_paths(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, radius_m: float) -> list[DubinsPath]:
    """`shortest_path` of each pair of poses (equal-length sequences), the word pieces of all
    pairs from one `word_pieces` call: the same elementwise arithmetic as one call per pair, so
    the same paths (a planner's many candidate maneuvers, without numpy's per-call cost)."""
    r = check_radius(radius_m)
    names = ("x0_m", "y0_m", "yaw0_rad", "x1_m", "y1_m", "yaw1_rad")
    cols = [
        np.asarray(v, dtype=float).reshape(-1) for v in (x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad)
    ]
    for name, c in zip(names, cols, strict=True):
        bad = np.flatnonzero(~np.isfinite(c))
        if bad.size:
            check_finite(**{name: float(c[bad[0]])})
    if cols[0].size == 0:
        return []
    x0, y0, th0, x1, y1, th1 = cols
    segs = [
        (t.tolist(), p.tolist(), q.tolist())
        for t, p, q in word_pieces(x0 / r, y0 / r, th0, x1 / r, y1 / r, th1)
    ]
    out = []
    for k, (xa, ya, ya0) in enumerate(zip(x0.tolist(), y0.tolist(), th0.tolist(), strict=True)):
        pieces = [(t[k], p[k], q[k]) for t, p, q in segs]
        i = int(np.argmin([t + p + q for t, p, q in pieces]))
        out.append(path_from_pieces(i, *pieces[i], xa, ya, ya0, r))
    return out


def path_of_word(
    x0_m: float,
    y0_m: float,
    yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    yaw1_rad: float,
    radius_m: float,
    word: str,
) -> DubinsPath | None:
    """The path of the given word (one of WORDS) between the poses; None if it is infeasible."""
    r = check_radius(radius_m)
    if word not in WORDS:
        raise ValueError(f"word must be one of {WORDS}, got {word!r}")
    i = WORDS.index(word)
    t, p, q = word_pieces_scalar(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, r)[i]
    if not math.isfinite(p):
        return None
    return path_from_pieces(i, t, p, q, x0_m, y0_m, yaw0_rad, r)


def shortest_path(
    x0_m: float,
    y0_m: float,
    yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    yaw1_rad: float,
    radius_m: float,
) -> DubinsPath:
    """The shortest Dubins path from (x0, y0, yaw0) to (x1, y1, yaw1) with turn radius radius_m."""
    r = check_radius(radius_m)
    segs = word_pieces_scalar(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, r)
    totals = [t + p + q for t, p, q in segs]
    i = int(np.argmin(totals))
    return path_from_pieces(i, *segs[i], x0_m, y0_m, yaw0_rad, r)


def shortest_length(
    x0_m: float,
    y0_m: float,
    yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    yaw1_rad: float,
    radius_m: float,
) -> float:
    """Length (metres) of the shortest Dubins path."""
    return shortest_path(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, radius_m).length_m


def lengths_matrix(
    start_xy: np.ndarray,
    start_yaw: np.ndarray,
    end_xy: np.ndarray,
    end_yaw: np.ndarray,
    radius_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Shortest Dubins lengths from every start pose to every end pose, by broadcasting.

    start_xy (N, 2) m, start_yaw (N,) rad, end_xy (M, 2) m, end_yaw (M,) rad. Returns
    (lengths (N, M) float64 metres, words (N, M) int8 index into WORDS). Same numbers as
    `shortest_path` pair by pair.
    """
    r = check_radius(radius_m)
    sxy = np.asarray(start_xy, dtype=float)
    exy = np.asarray(end_xy, dtype=float)
    syaw = np.asarray(start_yaw, dtype=float)
    eyaw = np.asarray(end_yaw, dtype=float)
    if sxy.ndim != 2 or sxy.shape[1] != 2:
        raise ValueError(f"start_xy must have shape (N, 2), got {sxy.shape}")
    if exy.ndim != 2 or exy.shape[1] != 2:
        raise ValueError(f"end_xy must have shape (M, 2), got {exy.shape}")
    if syaw.shape != (sxy.shape[0],):
        raise ValueError(f"start_yaw must have shape ({sxy.shape[0]},), got {syaw.shape}")
    if eyaw.shape != (exy.shape[0],):
        raise ValueError(f"end_yaw must have shape ({exy.shape[0]},), got {eyaw.shape}")
    for name, arr in (("start_xy", sxy), ("start_yaw", syaw), ("end_xy", exy), ("end_yaw", eyaw)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite")
    n, m = sxy.shape[0], exy.shape[0]
    segs = word_pieces(
        sxy[:, None, 0] / r,
        sxy[:, None, 1] / r,
        syaw[:, None],
        exy[None, :, 0] / r,
        exy[None, :, 1] / r,
        eyaw[None, :],
    )
    best = np.full(n * m, np.inf)
    words = np.zeros(n * m, dtype=np.int8)
    total = np.empty(n * m)
    better = np.empty(n * m, dtype=bool)
    for k, (t, p, q) in enumerate(segs):
        np.add(t, p, out=total)
        total += q
        np.less(total, best, out=better)
        np.minimum(best, total, out=best)
        # Branch-free update (random masks make np.where / copyto slow): words = k where better.
        words += better.view(np.int8) * (np.int8(k) - words)
    return (best * r).reshape(n, m), words.reshape(n, m)


def lengths_pairwise(
    start_xy: np.ndarray,
    start_yaw: np.ndarray,
    end_xy: np.ndarray,
    end_yaw: np.ndarray,
    radius_m: float,
) -> np.ndarray:
    """Shortest Dubins lengths of the pairs (start[i] -> end[i]), (N,) metres, vectorised."""
    r = check_radius(radius_m)
    sxy = np.asarray(start_xy, dtype=float).reshape(-1, 2)
    exy = np.asarray(end_xy, dtype=float).reshape(-1, 2)
    syaw = np.asarray(start_yaw, dtype=float).reshape(-1)
    eyaw = np.asarray(end_yaw, dtype=float).reshape(-1)
    if not (sxy.shape[0] == exy.shape[0] == syaw.shape[0] == eyaw.shape[0]):
        raise ValueError("lengths_pairwise needs arrays of one length N")
    segs = word_pieces(sxy[:, 0] / r, sxy[:, 1] / r, syaw, exy[:, 0] / r, exy[:, 1] / r, eyaw)
    best = np.full(sxy.shape[0], np.inf)
    for t, p, q in segs:
        best = np.minimum(best, t + p + q)
    return best * r
