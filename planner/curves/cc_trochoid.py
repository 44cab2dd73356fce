"""Continuous-curvature turns in a steady wind: CC-Dubins paths in the air frame, and their ground
tracks as chains of clothoids.

The construction of `planner.curves.trochoid` (McGee and Hedrick 2005; Techy and Woolsey 2009)
with the continuous-curvature (CC) Dubins paths of `planner.curves.ccturns` (Fraichard and
Scheuer 2004) in place of Dubins's: the air-frame path is a CC path flown at the constant
airspeed V, so its air arc length is V t and the ground position is the air position plus W t.
A path of duration T from the ground start p0 to the ground goal p1 is the CC path of length V T
to the virtual goal p1 - W T, and each of the six words' durations solves

    F_w(T) = L_w^CC(p0, psi0; p1 - W T, psi1) / V - T = 0,

found by the same vectorised march and bracket (`planner.curves.trochoid_words.first_roots`):
only verified roots count (|F| V below 1e-6 m). The CSC words are Dubins CSC words on the CC
turns' circles of radius y_Omega between the tangent points (`ccturns` module doc), so their
arcs' rate bound and feasibility window are Dubins's at that radius; the CCC words are feasible
while their outer centres are within 4 R_Omega. A CSC word whose straight would be negative (the
CC turns overlap) is infeasible without a known time of entry: the march leaves it out for that
pair and another word gives the path (the same words are inf in still air). With zero wind the
roots are the still-air CC lengths over V (to rounding).

The air-frame curvature k(s) is continuous (ramps of sharpness sigma = g phidot_max / V^3 in air
arc length, `ccturns.sharpness_1pm2`), so the air turn rate psi' = V k changes at most at V^2
sigma = g phidot_max / V per second: the bank rate the roll-rate bound allows, whatever the wind.
The ground curvature is

    kappa_g = V psi' (V + W . e(psi)) / |V e(psi) + W|^3,   e(psi) = (cos psi, sin psi),

continuous as well (psi, psi' continuous) but not linear in ground arc length. Ground track
representation (`CCTrochoidPath.ground_primitives`): every straight air piece is one ground line
(constant air heading, constant ground velocity); every turning air piece (ramp or arc) is cut at
times t_j (at most `max_step_m` of ground apart, halved until within tolerance) and each interval
is one clothoid that starts at the exact ground pose and curvature at t_j, is as long as the
exact ground arc length of the interval (Gauss-Legendre quadrature of |V e(psi) + W| dt) and
ends at the exact ground curvature at t_{j+1}: the ground curvature is the piecewise-linear
interpolant of the exact one in ground arc length, continuous at every joint (to rounding),
and the pieces restart at the exact poses, so the errors do not accumulate. Error bound: the
step is halved until, at every joint and at every interval's midpoint, the fitted track is
within `tol_m` (default 1 mm) of the exact one and the heading within `tol_rad` (1e-5 rad); the
interpolant's curvature error is h^2 max|kappa_g''| / 8 on a piece of length h.

Units: metres, seconds, radians; ENU, yaw counter-clockwise from +x; + curvature is a left turn;
the wind is the air's velocity (where it blows TOWARD).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from planner.curves import ccturns, trochoid, trochoid_words
from planner.curves.clothoid import clothoid_xy
from planner.curves.dubins import WORDS
from planner.curves.trajectory import Primitive, PrimitiveKind
from planner.curves.trochoid import GroundSamples

_RESID_M = 1e-6  # a root counts when |L - V T| is below this (metres)
_TWO_PI = 2.0 * math.pi
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_U, _GL_W = 0.5 * (_GL_NODES + 1.0), 0.5 * _GL_WEIGHTS  # on [0, 1]
LEAD_TAUS = (0.25, 0.5, 1.0, 2.0)
"""Lead straights (units of R) tried, in order, before the word where none has a root."""
_PROBE_TAU = 0.1  # step (units of R) through a word's infeasible stretch (its turns overlap)
_CCC_SIGN = {"RLR": -1.0, "LRL": 1.0}
_CSC_SIGNS = {"LSL": (1.0, 1.0), "RSR": (-1.0, -1.0), "LSR": (1.0, -1.0), "RSL": (-1.0, 1.0)}


# --------------------------------------------------------------------------------------------
# The words' lengths and times (units of the radius R, time as V t / R)


def unit_turn(radius_m: float, sigma_1pm2: float) -> ccturns.CCTurn:
    """The CC turn of radius 1 with the sharpness sigma R^2 (lengths in units of R)."""
    return ccturns.CCTurn.of(1.0, sigma_1pm2 * radius_m * radius_m)


def _tangent_points(cc: ccturns.CCTurn, x0, y0, th0, x1, y1, th1):
    xo = cc.x_omega_m
    return (
        x0 + xo * np.cos(th0),
        y0 + xo * np.sin(th0),
        x1 - xo * np.cos(th1),
        y1 - xo * np.sin(th1),
    )


def word_eval(cc: ccturns.CCTurn, k: int, x0, y0, th0, x1, y1, th1):
    """(length, first, middle, last, rate) of CC word WORDS[k] between the poses (1-D arrays of
    one length; lengths in the units of `cc`): the pieces as `ccturns.word_turns`, inf where
    infeasible; rate bounds how fast the first and last deflections turn per unit of goal
    displacement (the Dubins bound of `trochoid_words.word_pieces` on the circles of the CC
    turns)."""
    yo = cc.y_omega_m
    ax, ay, bx, by = _tangent_points(cc, x0, y0, th0, x1, y1, th1)
    word = WORDS[k]
    if word in _CSC_SIGNS:
        t, p, q, _, rate = trochoid_words.word_pieces(
            k, ax / yo, ay / yo, th0, bx / yo, by / yo, th1
        )
        mid = p * yo
        return ccturns.csc_length(cc, t, mid, q), t, mid, q, rate / yo
    sign = _CCC_SIGN[word]
    t, p, q = ccturns.ccc_word(cc, sign, ax, ay, th0, bx, by, th1)
    dx = (bx - sign * yo * np.sin(th1)) - (ax - sign * yo * np.sin(th0))
    dy = (by + sign * yo * np.cos(th1)) - (ay + sign * yo * np.cos(th0))
    d = np.hypot(dx, dy)
    rr = 4.0 * cc.r_omega_m
    rate = 1.0 / np.maximum(d, 1e-9) + 2.0 / (rr * np.sqrt(np.maximum(1.0 - (d / rr) ** 2, 1e-18)))
    return ccturns.ccc_length(cc, t, p, q), t, p, q, rate


def _window(cc: ccturns.CCTurn, k: int, poses, w) -> tuple[np.ndarray, np.ndarray]:
    """The feasibility window of word k's centre distance along the drift (LSR / RSL: >= 2
    y_Omega, CCC: <= 4 R_Omega; LSL / RSR: always)."""
    n = poses[0].shape[0]
    word = WORDS[k]
    if word in ("LSL", "RSR") or w[2] == 0.0:
        return np.full(n, np.inf), np.full(n, -np.inf)
    x0, y0, th0, x1, y1, th1 = poses
    ax, ay, bx, by = _tangent_points(cc, x0, y0, th0, x1, y1, th1)
    yo = cc.y_omega_m
    if word in _CCC_SIGN:
        s0 = s1 = _CCC_SIGN[word]
        rr = 4.0 * cc.r_omega_m
    else:
        s0, s1 = _CSC_SIGNS[word]
        rr = 2.0 * yo
    cdx = (bx - s1 * yo * np.sin(th1)) - (ax - s0 * yo * np.sin(th0))
    cdy = (by + s1 * yo * np.cos(th1)) - (ay + s0 * yo * np.cos(th0))
    return trochoid_words.feasibility_window(cdx, cdy, rr, w)


def solve_times(cc: ccturns.CCTurn, x0, y0, th0, x1, y1, th1, wn, resid: float) -> np.ndarray:
    """Normalised air lengths tau (V T / R) of every CC word, shape (6, N); inf where no root.
    Inputs 1-D of length N in units of R (`cc` from `unit_turn`); wn = W / V."""
    wx, wy, wmag = trochoid_words.still_below_rounding(wn)
    w = (wx, wy, wmag)
    poses = (x0, y0, th0, x1, y1, th1)
    tau_e = trochoid_words.intercept_times(x0, y0, x1, y1, (wx, wy))
    out = np.full((len(WORDS), x0.shape[0]), np.inf)
    for k in range(len(WORDS)):

        def feval(idx, tau, k=k):
            length, t, _, q, rate = word_eval(
                cc, k, x0[idx], y0[idx], th0[idx], x1[idx] - wx * tau, y1[idx] - wy * tau, th1[idx]
            )
            return length - tau, np.zeros_like(length), rate, t, q

        window = _window(cc, k, poses, w)
        trochoid_words.first_roots(
            feval, window, k >= 4, wmag, tau_e, resid, out[k], True, _PROBE_TAU
        )
    return out


def scs_times(cc: ccturns.CCTurn, x0, y0, th0, x1, y1, th1, wn):
    """The single-turn words S L S and S R S: a straight d1 at the start's air heading, one CC
    turn of the deflection the headings ask (pads included), a straight d2 at the goal's (module
    doc). In the air frame p0 + d1 e0 + D(theta) + d2 e1 = p1 - wn tau with tau = d1 + L(theta)
    + d2: linear, d1 (e0 + wn) + d2 (e1 + wn) = p1 - p0 - D - wn L. Returns (tau, d1, d2,
    theta), each (2, N) (row 0: left, 1: right; tau inf where d1 or d2 < 0 or singular)."""
    xo, yo = cc.x_omega_m, cc.y_omega_m
    wx, wy = wn
    c0, s0, c1, s1 = np.cos(th0), np.sin(th0), np.cos(th1), np.sin(th1)
    ax_, ay_ = c0 + wx, s0 + wy
    bx_, by_ = c1 + wx, s1 + wy
    det = ax_ * by_ - ay_ * bx_
    out = [np.full((2, x0.shape[0]), np.inf) for _ in range(4)]
    for j, sign in enumerate((1.0, -1.0)):
        th = np.mod(sign * (th1 - th0), _TWO_PI)
        # the turn's displacement in the start's frame (tangent points x_Omega from its ends)
        fx = xo + yo * np.sin(th) + xo * np.cos(th)
        fy = sign * (yo * (1.0 - np.cos(th)) + xo * np.sin(th))
        length = cc.turn_length_m(th)
        ux = x1 - x0 - (c0 * fx - s0 * fy) - wx * length
        uy = y1 - y0 - (s0 * fx + c0 * fy) - wy * length
        with np.errstate(divide="ignore", invalid="ignore"):
            d1 = (ux * by_ - uy * bx_) / det
            d2 = (ax_ * uy - ay_ * ux) / det
            ok = (np.abs(det) > 1e-9) & (th > 1e-9) & (d1 >= 0.0) & (d2 >= 0.0)
            out[0][j] = np.where(ok, d1 + d2 + length, np.inf)
        out[1][j], out[2][j], out[3][j] = d1, d2, th
    return tuple(out)


def _solve_pairs(v, r, sigma, w, sxy, syaw, exy, eyaw):
    """(unit turn, tau (8, N), lead (N,), scs): the normalised times of the six words, each
    including the lead straight (units of R) flown first where no word has a root from the pose
    itself (`LEAD_TAUS`, the first that gives a root; 0 elsewhere), then of S L S and S R S
    (`scs_times`, returned as scs)."""
    cc = unit_turn(r, sigma)
    wn = (w[0] / v, w[1] / v)
    x0, y0, x1, y1 = sxy[:, 0] / r, sxy[:, 1] / r, exy[:, 0] / r, exy[:, 1] / r
    tau = solve_times(cc, x0, y0, syaw, x1, y1, eyaw, wn, _RESID_M / r)
    lead = np.zeros(x0.shape[0])
    for d in LEAD_TAUS:
        lost = np.flatnonzero(~np.isfinite(tau.min(axis=0)))
        if lost.size == 0:
            break
        # a straight of air length d at the start's air heading, drifting: the ground start
        # moves by (e(psi0) + wn) d
        h = syaw[lost]
        sub = solve_times(
            cc,
            x0[lost] + d * (np.cos(h) + wn[0]),
            y0[lost] + d * (np.sin(h) + wn[1]),
            h,
            x1[lost],
            y1[lost],
            eyaw[lost],
            wn,
            _RESID_M / r,
        )
        tau[:, lost] = sub + d
        lead[lost] = d
    scs = scs_times(cc, x0, y0, syaw, x1, y1, eyaw, wn)
    return cc, np.concatenate([tau, scs[0]]), lead, scs


def times_matrix(
    start_xy,
    start_air_yaw,
    end_xy,
    end_air_yaw,
    airspeed_mps: float,
    radius_m: float,
    sigma_1pm2: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Minimum CC times (s) from every start pose to every end pose, (N, M), and the words
    (int8 into WORDS), as `trochoid.times_matrix` with CC turns of sharpness sigma_1pm2."""
    v, r, w, sxy, syaw, exy, eyaw = trochoid.prep_inputs(
        start_xy,
        start_air_yaw,
        end_xy,
        end_air_yaw,
        airspeed_mps,
        radius_m,
        wind_enu_mps,
        bank_max_rad,
    )
    n, m = sxy.shape[0], exy.shape[0]
    ii, jj = np.divmod(np.arange(n * m), m)
    _, tau, _, _ = _solve_pairs(v, r, sigma_1pm2, w, sxy[ii], syaw[ii], exy[jj], eyaw[jj])
    k = np.argmin(tau, axis=0)
    best = tau[k, np.arange(n * m)]
    words = np.where(k >= 6, k - 6, k).astype(np.int8)  # S L S as LSL, S R S as RSR
    return (best * (r / v)).reshape(n, m), words.reshape(n, m)


def times_pairwise(
    start_xy,
    start_air_yaw,
    end_xy,
    end_air_yaw,
    airspeed_mps: float,
    radius_m: float,
    sigma_1pm2: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> np.ndarray:
    """Minimum CC times (s) of the pairs start[i] -> end[i], (N,)."""
    v, r, w, sxy, syaw, exy, eyaw = trochoid.prep_pairs(
        "times_pairwise",
        start_xy,
        start_air_yaw,
        end_xy,
        end_air_yaw,
        airspeed_mps,
        radius_m,
        wind_enu_mps,
        bank_max_rad,
    )
    _, tau, _, _ = _solve_pairs(v, r, sigma_1pm2, w, sxy, syaw, exy, eyaw)
    return tau.min(axis=0) * (r / v)


def shortest_paths(
    start_xy,
    start_air_yaw,
    end_xy,
    end_air_yaw,
    airspeed_mps: float,
    radius_m: float,
    sigma_1pm2: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> list[CCTrochoidPath | None]:
    """The minimum-time CC paths of the pairs start[i] -> end[i] (solved together); None where
    no word has a root."""
    v, r, w, sxy, syaw, exy, eyaw = trochoid.prep_pairs(
        "shortest_paths",
        start_xy,
        start_air_yaw,
        end_xy,
        end_air_yaw,
        airspeed_mps,
        radius_m,
        wind_enu_mps,
        bank_max_rad,
    )
    cc, tau, lead, scs = _solve_pairs(v, r, sigma_1pm2, w, sxy, syaw, exy, eyaw)
    turn_m = ccturns.CCTurn.of(r, sigma_1pm2)
    wn = (w[0] / v, w[1] / v)
    out: list[CCTrochoidPath | None] = []
    for i, k in enumerate(np.argmin(tau, axis=0)):
        tt = float(tau[k, i])
        if not math.isfinite(tt):
            out.append(None)
            continue
        h = float(syaw[i])
        if k >= 6:  # S L S / S R S: the lead straight, then LSL / RSR with no last turn
            j = int(k) - 6
            d = float(scs[1][j, i])
            word = WORDS[j]
            pieces = (float(scs[3][j, i]), float(scs[2][j, i]) * r, 0.0)
            length_m = (tt - d) * r
        else:
            d = float(lead[i])
            # the word in the air frame of the whole path (air = ground - W t): from the start
            # plus the lead, to the virtual goal p1 - W T
            ax0, ay0 = sxy[i, 0] / r + d * math.cos(h), sxy[i, 1] / r + d * math.sin(h)
            gx, gy = exy[i, 0] / r - wn[0] * tt, exy[i, 1] / r - wn[1] * tt
            length, t, mid, q, _ = word_eval(
                cc, int(k), *(np.array([c]) for c in (ax0, ay0, h, gx, gy, eyaw[i]))
            )
            word = WORDS[int(k)]
            mid_v = float(mid[0]) * (r if word in _CSC_SIGNS else 1.0)
            pieces = (float(t[0]), mid_v, float(q[0]))
            length_m = float(length[0]) * r
        x0 = float(sxy[i, 0]) + d * r * math.cos(h)
        y0 = float(sxy[i, 1]) + d * r * math.sin(h)
        air = ccturns.CCPath(word, pieces, length_m, x0, y0, h, turn_m)
        out.append(CCTrochoidPath(air, (length_m + d * r) / v, v, w, d * r))
    return out


def shortest_path(
    x0_m,
    y0_m,
    air_yaw0_rad,
    x1_m,
    y1_m,
    air_yaw1_rad,
    airspeed_mps,
    radius_m,
    sigma_1pm2,
    wind_enu_mps,
    bank_max_rad=None,
) -> CCTrochoidPath:
    """The minimum-time CC path between two ground positions with given AIR headings; ValueError
    for bad input or when no word has a root."""
    (path,) = shortest_paths(
        [[x0_m, y0_m]],
        [air_yaw0_rad],
        [[x1_m, y1_m]],
        [air_yaw1_rad],
        airspeed_mps,
        radius_m,
        sigma_1pm2,
        wind_enu_mps,
        bank_max_rad,
    )
    if path is None:
        raise ValueError("no continuous-curvature path found between the poses in the wind")
    return path


# --------------------------------------------------------------------------------------------
# One path: the air-frame CC path drifting with the wind


@dataclass(frozen=True)
class CCTrochoidPath:
    """A CC path flown in the air frame at `airspeed_mps`, drifting with `wind_enu_mps`: a
    straight of `lead_m` (air) at the start's air heading (0 unless no word had a root from the
    start itself), then `air`, a `ccturns.CCPath` to the virtual goal (in the air frame, anchored
    at the ground start at t = 0); time_s = (lead_m + air length) / V."""

    air: ccturns.CCPath
    time_s: float
    airspeed_mps: float
    wind_enu_mps: tuple[float, float]
    lead_m: float = 0.0

    @property
    def word(self) -> str:
        return self.air.word

    @property
    def air_length_m(self) -> float:
        return self.lead_m + self.air.length_m

    @cached_property
    def _table(self) -> np.ndarray:
        """Air primitives as rows (x0, y0, yaw0, length, k0, sigma, s_start)."""
        prims = self.air.primitives()
        if self.lead_m > 0.0:
            a = self.air
            x0 = a.x0_m - self.lead_m * math.cos(a.yaw0_rad)
            y0 = a.y0_m - self.lead_m * math.sin(a.yaw0_rad)
            lead = Primitive(x0, y0, a.yaw0_rad, self.lead_m, 0.0, "maneuver", 0)
            prims = (lead, *prims)
        rows = np.array(
            [
                [p.x0_m, p.y0_m, p.yaw0_rad, p.length_m, p.curvature_1pm, p.sharpness_1pm2]
                for p in prims
            ]
        ).reshape(-1, 6)
        starts = np.concatenate([[0.0], np.cumsum(rows[:, 3])[:-1]])
        return np.column_stack([rows, starts])

    def _air_at(self, t: np.ndarray, positions: bool = True):
        """(air x, air y, air yaw, air curvature) at times t (positions None if not asked)."""
        a = self._table
        s = np.clip(t * self.airspeed_mps, 0.0, float(a[:, 3].sum()))
        i = np.clip(np.searchsorted(a[:, 6], s, side="right") - 1, 0, len(a) - 1)
        x0, y0, p0, _, k0, sg, s0 = a[i].T
        u = s - s0
        yaw = p0 + u * (k0 + 0.5 * sg * u)
        k = k0 + sg * u
        if not positions:
            return None, None, yaw, k
        x, y = np.empty_like(u), np.empty_like(u)
        spiral = sg != 0.0
        if np.any(spiral):
            dx, dy = clothoid_xy(p0[spiral], k0[spiral], sg[spiral], u[spiral])
            x[spiral], y[spiral] = x0[spiral] + dx, y0[spiral] + dy
        arc = ~spiral & (np.abs(k0) >= 1e-12)
        ks = np.where(arc, k0, 1.0)
        xa = x0 + (np.sin(yaw) - np.sin(p0)) / ks
        ya = y0 - (np.cos(yaw) - np.cos(p0)) / ks
        line = ~spiral & ~arc
        x = np.where(arc, xa, np.where(line, x0 + u * np.cos(p0), x))
        y = np.where(arc, ya, np.where(line, y0 + u * np.sin(p0), y))
        return x, y, yaw, k

    def samples_at(self, t_s) -> GroundSamples:
        """The ground state at times t_s (clipped to [0, time_s]), vectorised."""
        t = np.clip(np.asarray(t_s, dtype=float).reshape(-1), 0.0, self.time_s)
        v = self.airspeed_mps
        wx, wy = self.wind_enu_mps
        ax, ay, yaw, k = self._air_at(t)
        gx, gy = v * np.cos(yaw) + wx, v * np.sin(yaw) + wy
        gs = np.hypot(gx, gy)
        rate = v * k
        kappa = v * rate * (v + wx * np.cos(yaw) + wy * np.sin(yaw)) / gs**3
        return GroundSamples(
            t_s=t,
            x_m=ax + wx * t,
            y_m=ay + wy * t,
            course_rad=np.arctan2(gy, gx),
            groundspeed_mps=gs,
            curvature_1pm=kappa,
            air_yaw_rad=yaw,
            air_turn_rate_radps=rate,
        )

    def _piece_times(self) -> list[tuple[float, float, bool]]:
        """(t_start, duration, turning) of every air primitive."""
        a, v = self._table, self.airspeed_mps
        return [(float(r[6]) / v, float(r[3]) / v, bool(r[4] != 0.0 or r[5] != 0.0)) for r in a]

    def sample(self, dt_s: float) -> GroundSamples:
        """Samples at most dt_s apart, including both ends and every air piece's start."""
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"dt_s must be positive, got {dt_s!r}")
        ts = [np.zeros(1)]
        for t0, dur, _ in self._piece_times():
            n = max(1, math.ceil(dur / dt_s))
            ts.append(t0 + np.linspace(0.0, dur, n + 1)[1:])
        return self.samples_at(np.concatenate(ts))

    def end_pose(self) -> tuple[float, float, float]:
        """Ground (x, y) and AIR heading at the end."""
        s = self.samples_at(np.array([self.time_s]))
        return float(s.x_m[0]), float(s.y_m[0]), float(s.air_yaw_rad[0])

    def ground_arc_m(self, ta: np.ndarray, tb: np.ndarray) -> np.ndarray:
        """Ground arc length from ta to tb (arrays, within one air piece), 8-point
        Gauss-Legendre in time (the integrand |V e(psi) + W| is smooth there)."""
        v = self.airspeed_mps
        wx, wy = self.wind_enu_mps
        tn = ta[:, None] + (tb - ta)[:, None] * _GL_U[None, :]
        _, _, yaw, _ = self._air_at(tn.ravel(), positions=False)
        gs = np.hypot(v * np.cos(yaw) + wx, v * np.sin(yaw) + wy).reshape(tn.shape)
        return (tb - ta) * (gs @ _GL_W)

    def ground_primitives(
        self,
        kind: PrimitiveKind = "maneuver",
        index: int = 0,
        tol_m: float = 1e-3,
        max_step_m: float = 2.0,
        tol_rad: float = 1e-5,
        tol_rate: float = 0.015,
    ) -> tuple[Primitive, ...]:
        """The ground track as lines and clothoids of continuous curvature (module doc), within
        tol_m and tol_rad of the exact track at every joint and piece midpoint, each piece's
        sharpness within tol_rate of the exact dkappa_g/ds at its ends, in the air-frame rate
        it implies, relative to the air-frame sharpness sigma (`fit_clothoids`)."""
        checks = (("tol_m", tol_m), ("max_step_m", max_step_m), ("tol_rad", tol_rad))
        for name, val in (*checks, ("tol_rate", tol_rate)):
            if not (math.isfinite(val) and val > 0.0):
                raise ValueError(f"{name} must be positive, got {val!r}")
        v, w = self.airspeed_mps, math.hypot(*self.wind_enu_mps)
        out: list[Primitive] = []
        for t0, dur, turning in self._piece_times():
            if not turning:
                s = self.samples_at(np.array([t0]))
                g = float(s.groundspeed_mps[0]) * dur
                out.append(
                    Primitive(
                        float(s.x_m[0]),
                        float(s.y_m[0]),
                        float(s.course_rad[0]),
                        g,
                        0.0,
                        kind,
                        index,
                    )
                )
                continue
            dt = max_step_m / (v + w)
            for _ in range(30):
                prims, err_m, err_rad, err_rate = self.fit_clothoids(t0, dur, dt, kind, index)
                if err_m <= tol_m and err_rad <= tol_rad and err_rate <= tol_rate:
                    break
                dt /= 2.0
            else:  # pragma: no cover - a 2 m step halved 30 times is far below any error
                raise ValueError("the clothoid fit of the ground track did not reach the tolerance")
            out.extend(prims)
        return tuple(out)

    def fit_clothoids(
        self, t0: float, dur: float, dt: float, kind: PrimitiveKind = "maneuver", index: int = 0
    ) -> tuple[list[Primitive], float, float, float]:
        """The clothoids of one turning air piece [t0, t0 + dur] at time step <= dt (module doc),
        with their largest position error (m, at the joints and midpoints), heading error (rad,
        at the joints) and sharpness error (the air-frame curvature rate it implies, relative to
        sigma, at both ends of every clothoid, from one-sided differences of the exact ground
        curvature) against the exact ground track."""
        n = max(1, math.ceil(dur / dt))
        ts = t0 + np.linspace(0.0, dur, n + 1)
        ts[-1] = t0 + dur
        s = self.samples_at(ts)
        x, y, th, kap = s.x_m, s.y_m, s.course_rad, s.curvature_1pm
        length = self.ground_arc_m(ts[:-1], ts[1:])
        sig = (kap[1:] - kap[:-1]) / length
        dx, dy = clothoid_xy(th[:-1], kap[:-1], sig, length)
        err_end = np.hypot(x[:-1] + dx - x[1:], y[:-1] + dy - y[1:])
        head = th[:-1] + length * (kap[:-1] + 0.5 * sig * length) - th[1:]
        err_rad = np.abs((head + math.pi) % _TWO_PI - math.pi)
        tm = 0.5 * (ts[:-1] + ts[1:])
        sm = self.samples_at(tm)
        lm = self.ground_arc_m(ts[:-1], tm)
        mx, my = clothoid_xy(th[:-1], kap[:-1], sig, lm)
        err_mid = np.hypot(x[:-1] + mx - sm.x_m, y[:-1] + my - sm.y_m)
        eps = 1e-4 * (ts[1] - ts[0])
        ka = self.samples_at(ts[:-1] + eps).curvature_1pm
        kb = self.samples_at(ts[1:] - eps).curvature_1pm
        da = (ka - kap[:-1]) / (s.groundspeed_mps[:-1] * eps)
        db = (kap[1:] - kb) / (s.groundspeed_mps[1:] * eps)
        # in the air-frame rate the roll rate bounds: d k_a / d s_a changes by c dsigma, c =
        # Vg^3 / (V^2 sqrt(V^2 - W_left^2)) (psi' = Vg dpsi/dchi kappa, dpsi/dchi = Vg /
        # sqrt(V^2 - W_left^2))
        v = self.airspeed_mps
        wx, wy = self.wind_enu_mps
        w_left = -wx * np.sin(th) + wy * np.cos(th)
        c = s.groundspeed_mps**3 / (v * v * np.sqrt(v * v - w_left * w_left))
        err = np.maximum(c[:-1] * np.abs(sig - da), c[1:] * np.abs(sig - db))
        err_rate = float(np.max(err)) / self.air.turn.sigma_1pm2
        prims = [
            Primitive(
                float(x[j]),
                float(y[j]),
                float(th[j]),
                float(length[j]),
                float(kap[j]),
                kind,
                index,
                sharpness_1pm2=float(sig[j]),
            )
            for j in range(n)
        ]
        return prims, float(max(err_end.max(), err_mid.max())), float(err_rad.max()), err_rate
