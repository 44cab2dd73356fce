"""Continuous-curvature (CC) Dubins paths: the six words with CC turns, scalar and vectorised.

Fraichard and Scheuer (2004), "From Reeds and Shepp's to continuous-curvature paths", IEEE T-RO
20(6), sec. IV; for fixed-wing aircraft Yang and Sukkarieh (2010), IEEE T-RO 26(3). A CC turn
is a clothoid from curvature 0 to kmax at sharpness sigma (length L = kmax / sigma, heading
change delta = kmax^2 / (2 sigma)), an arc of radius 1 / kmax, and the mirror clothoid back to
0. From a start pose at the origin heading +x, the arc's centre is

    Omega = (x_c - sin(delta) / kmax, y_c + cos(delta) / kmax)   ((x_c, y_c): clothoid end),

and, the turn being symmetric, every CC turn starts and ends on the circle C_Omega of radius
R_Omega = |Omega| about it, its heading making the angle mu = atan(x_Omega / y_Omega) with the
circle's tangent (turned in at the start, out at the end): a turn of deflection theta sweeps
theta + 2 mu about Omega. Equivalently the start and end lines are tangent to the circle of
radius y_Omega about Omega, each x_Omega from the turn's end.

Deflections below 2 delta (no room for the arc): F&S use a pair of clothoids of lower
sharpness; here the turn is two clothoids of sharpness sigma up to sqrt(sigma theta) and back,
with straights `turn_pad_m` before and after it so that the turn still starts and ends x_Omega
from the tangent points (the same lines, the same circle: every word below holds for every
deflection). Those are no shorter than F&S's but ask no more than the sharpness of the ramps.

The words, from the circles: CSC (LSL, RSR, LSR, RSL) is Dubins's CSC between the circles of
radius y_Omega about the CC turns' centres (`planner.curves.dubins.word_pieces` on the poses
moved x_Omega forward at the start and back at the goal), its straight shortened by 2 x_Omega;
CCC (RLR, LRL) has a middle turn whose centre is 2 R_Omega from both outer centres (the turns
meet on the line joining centres, where both headings are mu off the tangents); of the two
such middle circles the shorter path is kept. A CC path is no shorter than the Dubins path of
radius 1 / kmax (it is one of the paths Dubins minimises over).

The sharpness from the roll rate (`sharpness_1pm2`): a coordinated turn has k = g tan(phi) /
V^2, so dk/ds = g sec^2(phi) phidot / V^3 >= g phidot / V^3. Linearised at phi = 0, sigma =
g phidot_max / V^3 (a clothoid has one sharpness; sec^2 >= 1 means the roll rate the ramp asks,
sigma V^3 cos^2(phi) / g, is phidot_max at its start and less after: a bound, not a mean).

Units: metres and radians, ENU, yaw counter-clockwise from +x; L is + curvature (left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.constants import G_MPS2
from planner.curves import dubins
from planner.curves.clothoid import clothoid_xy, clothoid_xy_scalar
from planner.curves.trajectory import Primitive, PrimitiveKind

WORDS = dubins.WORDS
_TWO_PI = 2.0 * math.pi
_NO_TURN_RAD = 1e-9  # a deflection below this is no turn: a straight of 2 x_Omega


def sharpness_1pm2(airspeed_mps: float, roll_rate_max_rad_s: float) -> float:
    """sigma = g phidot_max / V^3: the curvature rate a roll at phidot_max gives at the least
    (module doc)."""
    if not (airspeed_mps > 0.0 and roll_rate_max_rad_s > 0.0):
        raise ValueError("airspeed_mps and roll_rate_max_rad_s must be positive")
    return G_MPS2 * roll_rate_max_rad_s / airspeed_mps**3


@dataclass(frozen=True)
class CCTurn:
    """The constants of the CC turns of one (radius, sharpness): kmax_1pm, sigma_1pm2, ramp_m
    (L), delta_rad, and the centre (x_omega_m, y_omega_m), r_omega_m, mu_rad (module doc)."""

    kmax_1pm: float
    sigma_1pm2: float
    ramp_m: float
    delta_rad: float
    x_omega_m: float
    y_omega_m: float
    r_omega_m: float
    mu_rad: float

    @classmethod
    def of(cls, radius_m: float, sigma_1pm2: float) -> CCTurn:
        r = dubins.check_radius(radius_m)
        if not (math.isfinite(sigma_1pm2) and sigma_1pm2 > 0.0):
            raise ValueError(f"sigma_1pm2 must be positive and finite, got {sigma_1pm2!r}")
        k = 1.0 / r
        ramp = k / sigma_1pm2
        delta = 0.5 * k * ramp
        if delta >= 0.5 * math.pi:
            raise ValueError(
                f"the ramps of a {r:g} m turn at sharpness {sigma_1pm2:g} /m^2 turn "
                f"{math.degrees(delta):.0f} deg each: more than 90"
            )
        xc, yc = clothoid_xy_scalar(0.0, 0.0, sigma_1pm2, ramp)
        xo, yo = xc - math.sin(delta) / k, yc + math.cos(delta) / k
        return cls(k, sigma_1pm2, ramp, delta, xo, yo, math.hypot(xo, yo), math.atan2(xo, yo))

    def small_ramp_m(self, theta: np.ndarray) -> np.ndarray:
        """Length of each clothoid of a turn of deflection theta < 2 delta (sqrt(theta/sigma)),
        L above."""
        th = np.minimum(np.asarray(theta, dtype=float), 2.0 * self.delta_rad)
        return np.sqrt(np.maximum(th, 0.0) / self.sigma_1pm2)

    def pad_m(self, theta: np.ndarray) -> np.ndarray:
        """The straight before and after a turn of deflection theta (0 from 2 delta up): x_Omega
        + y_Omega tan(theta/2) - (X + Y tan(theta/2)), (X, Y) the end of its first clothoid."""
        th = np.asarray(theta, dtype=float)
        out = np.where(th == 0.0, self.x_omega_m, 0.0)  # no turn: X = Y = 0
        small = np.flatnonzero((th > 0.0) & (th < 2.0 * self.delta_rad))
        if small.size:  # only those need the Fresnel integrals
            ts = th.ravel()[small]
            x, y = clothoid_xy(0.0, 0.0, self.sigma_1pm2, self.small_ramp_m(ts))
            pad = self.x_omega_m - x + (self.y_omega_m - y) * np.tan(0.5 * ts)
            out.ravel()[small] = np.maximum(pad, 0.0)
        return out

    def turn_length_m(self, theta: np.ndarray, pad_m: np.ndarray | None = None) -> np.ndarray:
        """Length of a CC turn of deflection theta in [0, 2 pi) (its pads included; `pad_m`:
        `pad_m(theta)` when the caller has it)."""
        th = np.asarray(theta, dtype=float)
        big = th >= 2.0 * self.delta_rad
        long = 2.0 * self.ramp_m + (th - 2.0 * self.delta_rad) / self.kmax_1pm
        pad = self.pad_m(th) if pad_m is None else pad_m
        short = 2.0 * pad + 2.0 * self.small_ramp_m(th)
        return np.where(big, long, short)


def _mod2pi(a: np.ndarray) -> np.ndarray:
    return np.mod(a, _TWO_PI)


def word_turns(
    cc: CCTurn,
    x0: np.ndarray,
    y0: np.ndarray,
    th0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    th1: np.ndarray,
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per word of WORDS, (first deflection, middle, last deflection): the middle is the
    straight's length in metres for CSC (tangent point to tangent point, as Dubins) and the
    middle turn's deflection for CCC; inf where the word is infeasible. Flat outputs (size of
    the broadcast shape), as `dubins.word_pieces`."""
    xo, yo = cc.x_omega_m, cc.y_omega_m
    c0, s0, c1, s1 = np.cos(th0), np.sin(th0), np.cos(th1), np.sin(th1)
    # the tangent points of the start and goal lines (x_Omega beyond the turn's ends)
    ax, ay = x0 + xo * c0, y0 + xo * s0
    bx, by = x1 - xo * c1, y1 - xo * s1
    csc = dubins.word_pieces(ax / yo, ay / yo, th0, bx / yo, by / yo, th1)
    out = [(t, p * yo, q) for t, p, q in csc[:4]]
    shape = np.broadcast_shapes(*(np.shape(v) for v in (x0, y0, th0, x1, y1, th1)))

    def flat(v: np.ndarray) -> np.ndarray:
        return np.broadcast_to(np.asarray(v, dtype=float), shape).ravel()

    h0, h1 = flat(th0), flat(th1)
    for sign in (-1.0, 1.0):  # RLR (outer turns right), LRL
        out.append(ccc_word(cc, sign, flat(ax), flat(ay), h0, flat(bx), flat(by), h1))
    return out


def ccc_word(
    cc: CCTurn,
    sign: float,
    ax: np.ndarray,
    ay: np.ndarray,
    h0: np.ndarray,
    bx: np.ndarray,
    by: np.ndarray,
    h1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three deflections of the CCC word whose outer turns have `sign` (-1: RLR, +1: LRL)
    between the tangent points a (x_Omega beyond the start) and b (x_Omega before the goal),
    1-D arrays of one length, the shorter of the two middle circles; inf where infeasible."""
    yo, r2 = cc.y_omega_m, 2.0 * cc.r_omega_m
    half = 0.5 * math.pi - cc.mu_rad  # a turn ends at position alpha with heading alpha +- half
    s0, c0, s1, c1 = np.sin(h0), np.cos(h0), np.sin(h1), np.cos(h1)
    cx0 = ax - sign * yo * s0
    cy0 = ay + sign * yo * c0
    cx1 = bx - sign * yo * s1
    cy1 = by + sign * yo * c1
    dx, dy = cx1 - cx0, cy1 - cy0
    d = np.hypot(dx, dy)
    best = (np.zeros_like(d), np.full_like(d, np.inf), np.zeros_like(d))
    total = np.full_like(d, np.inf)
    idx = np.flatnonzero(d <= 2.0 * r2)
    if idx.size:
        b = np.arctan2(dy[idx], dx[idx])
        a = np.arccos(np.clip(d[idx] / (2.0 * r2), -1.0, 1.0))
        for side in (-1.0, 1.0):
            am = b + side * a  # bearing from the first centre to the middle one
            mx, my = cx0[idx] + r2 * np.cos(am), cy0[idx] + r2 * np.sin(am)
            ha = am + sign * half  # heading where the first turn ends
            bm = np.arctan2(cy1[idx] - my, cx1[idx] - mx)
            hb = bm - sign * half  # heading where the middle turn ends
            t = _mod2pi(sign * (ha - h0[idx]))
            p = _mod2pi(-sign * (hb - ha))
            q = _mod2pi(sign * (h1[idx] - hb))
            tot = cc.turn_length_m(t) + cc.turn_length_m(p) + cc.turn_length_m(q)
            better = tot < total[idx]
            j = idx[better]
            total[j] = tot[better]
            best[0][j], best[1][j], best[2][j] = t[better], p[better], q[better]
    return best


def csc_length(cc: CCTurn, t: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Length of a CSC word of deflections t, q and tangent-to-tangent straight p (m), from
    `word_turns`; inf where the straight between the curved parts would be negative."""
    # the straight between the turns' curved parts; a turn of no deflection has none,
    # so both its pads join that straight
    pt, pq = cc.pad_m(t), cc.pad_m(q)
    pad_t = pt * np.where(t < _NO_TURN_RAD, 2.0, 1.0)
    pad_q = pq * np.where(q < _NO_TURN_RAD, 2.0, 1.0)
    straight = p - 2.0 * cc.x_omega_m + pad_t + pad_q
    tot = cc.turn_length_m(t, pt) + cc.turn_length_m(q, pq) + p - 2.0 * cc.x_omega_m
    return np.where(straight >= -1e-9, tot, np.inf)


def ccc_length(cc: CCTurn, t: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Length of a CCC word of deflections (t, p, q) from `word_turns`."""
    return cc.turn_length_m(t) + cc.turn_length_m(p) + cc.turn_length_m(q)


def word_lengths(cc: CCTurn, turns: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> list:
    """Total length of each word from `word_turns` (inf where infeasible)."""
    return [(csc_length if k < 4 else ccc_length)(cc, *tpq) for k, tpq in enumerate(turns)]


def lengths_matrix(
    start_xy: np.ndarray,
    start_yaw: np.ndarray,
    end_xy: np.ndarray,
    end_yaw: np.ndarray,
    radius_m: float,
    sigma_1pm2: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Shortest CC lengths from every start pose to every end pose: (N, M) metres and the word
    indices into WORDS, as `planner.curves.dubins.lengths_matrix`."""
    cc = CCTurn.of(radius_m, sigma_1pm2)
    sxy = np.asarray(start_xy, dtype=float).reshape(-1, 2)
    exy = np.asarray(end_xy, dtype=float).reshape(-1, 2)
    syaw = np.asarray(start_yaw, dtype=float).reshape(-1)
    eyaw = np.asarray(end_yaw, dtype=float).reshape(-1)
    n, m = sxy.shape[0], exy.shape[0]
    turns = word_turns(
        cc,
        sxy[:, None, 0],
        sxy[:, None, 1],
        syaw[:, None],
        exy[None, :, 0],
        exy[None, :, 1],
        eyaw[None, :],
    )
    totals = np.stack(word_lengths(cc, turns))
    words = np.argmin(totals, axis=0).astype(np.int8)
    return totals.min(axis=0).reshape(n, m), words.reshape(n, m)


def lengths_pairwise(start_xy, start_yaw, end_xy, end_yaw, radius_m, sigma_1pm2) -> np.ndarray:
    """Shortest CC lengths of the pairs (start[i] -> end[i]), (N,) metres."""
    cc = CCTurn.of(radius_m, sigma_1pm2)
    sxy = np.asarray(start_xy, dtype=float).reshape(-1, 2)
    exy = np.asarray(end_xy, dtype=float).reshape(-1, 2)
    turns = word_turns(
        cc,
        sxy[:, 0],
        sxy[:, 1],
        np.asarray(start_yaw, dtype=float).reshape(-1),
        exy[:, 0],
        exy[:, 1],
        np.asarray(end_yaw, dtype=float).reshape(-1),
    )
    return np.min(np.stack(word_lengths(cc, turns)), axis=0)


@dataclass(frozen=True)
class CCPath:
    """A CC path: word, its (first, middle, last) from `word_turns`, length, start pose and the
    turn constants."""

    word: str
    pieces: tuple[float, float, float]
    length_m: float
    x0_m: float
    y0_m: float
    yaw0_rad: float
    turn: CCTurn

    def primitives(self, kind: PrimitiveKind = "maneuver", index: int = 0) -> tuple[Primitive, ...]:
        """Lines, clothoids and arcs in order, chained from the start, zero-length ones
        dropped (each turn: pad, ramp up, arc, ramp down, pad)."""
        cc = self.turn
        t, mid, q = self.pieces
        spec: list[tuple[float, float, float]] = []  # (length, start curvature, sharpness)
        if self.word[1] == "S":
            straight = mid - 2.0 * cc.x_omega_m
            spec += _turn_spec(cc, t, _SIGN[self.word[0]])
            spec.append((straight, 0.0, 0.0))
            spec += _turn_spec(cc, q, _SIGN[self.word[2]])
        else:
            for letter, th in zip(self.word, self.pieces, strict=True):
                spec += _turn_spec(cc, th, _SIGN[letter])
        # merge consecutive straights (a negative middle straight is absorbed by the pads)
        merged: list[list[float]] = []
        for length, k0, sg in spec:
            if merged and sg == 0.0 and k0 == 0.0 and merged[-1][1] == 0.0 and merged[-1][2] == 0.0:
                merged[-1][0] += length
            else:
                merged.append([length, k0, sg])
        out: list[Primitive] = []
        x, y, yaw = self.x0_m, self.y0_m, self.yaw0_rad
        for length, k0, sg in merged:
            if length <= 1e-9:
                continue
            prim = Primitive(x, y, yaw, length, k0, kind, index, sharpness_1pm2=sg)
            out.append(prim)
            x, y, yaw = prim.end_pose()
        return tuple(out)


_SIGN = {"L": 1.0, "R": -1.0}


def _turn_spec(cc: CCTurn, theta: float, sign: float) -> list[tuple[float, float, float]]:
    """(length, start curvature, sharpness) of the pieces of one CC turn of deflection theta."""
    if theta < _NO_TURN_RAD:
        return [(2.0 * cc.x_omega_m, 0.0, 0.0)]
    if theta >= 2.0 * cc.delta_rad:
        k, s = sign * cc.kmax_1pm, sign * cc.sigma_1pm2
        arc = (theta - 2.0 * cc.delta_rad) / cc.kmax_1pm
        return [(cc.ramp_m, 0.0, s), (arc, k, 0.0), (cc.ramp_m, k, -s)]
    pad = float(cc.pad_m(theta))
    ramp = float(cc.small_ramp_m(theta))
    s = sign * cc.sigma_1pm2
    return [(pad, 0.0, 0.0), (ramp, 0.0, s), (ramp, s * ramp, -s), (pad, 0.0, 0.0)]


def _scalar_turns(x0, y0, yaw0, x1, y1, yaw1, cc: CCTurn):
    dubins.check_finite(x0_m=x0, y0_m=y0, yaw0_rad=yaw0, x1_m=x1, y1_m=y1, yaw1_rad=yaw1)
    args = (np.asarray(float(v)) for v in (x0, y0, yaw0, x1, y1, yaw1))
    turns = word_turns(cc, *args)
    totals = [float(v[0]) for v in word_lengths(cc, turns)]
    return [(float(t[0]), float(p[0]), float(q[0])) for t, p, q in turns], totals


def shortest_path(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, radius_m, sigma_1pm2) -> CCPath:
    """The shortest CC path of the six words between the poses."""
    cc = CCTurn.of(radius_m, sigma_1pm2)
    pieces, totals = _scalar_turns(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, cc)
    i = int(np.argmin(totals))
    return CCPath(WORDS[i], pieces[i], totals[i], x0_m, y0_m, yaw0_rad, cc)


def path_of_word(
    x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, radius_m, sigma_1pm2, word: str
) -> CCPath | None:
    """The CC path of the given word; None where it is infeasible."""
    if word not in WORDS:
        raise ValueError(f"word must be one of {WORDS}, got {word!r}")
    cc = CCTurn.of(radius_m, sigma_1pm2)
    pieces, totals = _scalar_turns(x0_m, y0_m, yaw0_rad, x1_m, y1_m, yaw1_rad, cc)
    i = WORDS.index(word)
    if not math.isfinite(totals[i]):
        return None
    return CCPath(word, pieces[i], totals[i], x0_m, y0_m, yaw0_rad, cc)
