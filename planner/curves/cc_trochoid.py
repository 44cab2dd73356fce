"""Continuous-curvature turns in a steady wind: CC-Dubins paths in the air frame, and their ground
tracks as chains of clothoids.

The construction of `planner.curves.trochoid` (McGee and Hedrick 2005; Techy and Woolsey 2009)
with the continuous-curvature (CC) Dubins paths of `planner.curves.ccturns` (Fraichard and
Scheuer 2004) in place of Dubins's: the air-frame path is a CC path flown at the constant
airspeed V, so its air arc length is V t and the ground position is the air position plus W t.
A path of duration T from the ground start p0 to the ground goal p1 is the CC path of length V T
to the virtual goal p1 - W T, and each of the six words' durations solves

    F_w(T) = L_w^CC(p0, psi0; p1 - W T, psi1) / V - T = 0,

found by the same vectorised march and bracket (`planner.curves.trochoid_words.first_roots`,
with bisection where the bracket stalls and steps through infeasible stretches): only verified
roots count (|F| V below 1e-6 m). The CSC words are Dubins CSC words on the CC turns' circles of
radius y_Omega between the tangent points (`ccturns` module doc), so their arcs' rate bound and
feasibility window are Dubins's at that radius; the CCC words are feasible while their outer
centres are within 4 R_Omega; a CSC word whose straight would be negative (the CC turns overlap)
is infeasible there, and the march steps through (`_PROBE_TAU`). With zero wind the six words'
roots are the still-air CC lengths over V (to rounding).

Two more candidates: S L S and S R S (`scs_times`), a straight at the start's air heading, one
CC turn of the deflection the two headings ask and a straight at the goal's: with the deflection
fixed the position and time conditions are linear in the two straights, so they are solved in
closed form (feasible where both are >= 0). They are CC paths (flown as a lead straight and LSL
/ RSR with no last turn) that the six words miss where the six words' turns would overlap: they
give the time-optimal U-turn between passes in many winds (and would shorten a few still-air CC
paths too: 6 of 400 random pose pairs in the tests). Where a pair is slow (its best CC time more
than `SLOW_RATIO` = 1.15 times the Dubins trochoid's, or no root at all: about 1 pair in 1000
random ones), the six words are also solved after a lead straight at the start's air heading and
before a trailing one at the goal's, of `STRAIGHT_TAUS` R each, and the fastest is kept: the CC
turns, wider than R, cannot make the single arc of a Dubins U-turn between adjacent passes
across the wind, and without them such a U-turn took 4 times as long (5 m/s: 27.2 s against 6.7
s; with an 11 m trailing straight 8.6 s).

The paths and their ground tracks (clothoids fitted to the exact trochoidal curvature):
`planner.curves.cc_trochoid_path`.

Units: metres, seconds, radians; ENU, yaw counter-clockwise from +x; + curvature is a left turn;
the wind is the air's velocity (where it blows TOWARD).
"""

from __future__ import annotations

import math

import numpy as np

from planner.curves import ccturns, trochoid, trochoid_words
from planner.curves.cc_trochoid_path import CCTrochoidPath
from planner.curves.dubins import WORDS

_RESID_M = 1e-6  # a root counts when |L - V T| is below this (metres)
_TWO_PI = 2.0 * math.pi
STRAIGHT_TAUS = (0.125, 0.25, 0.5, 1.0, 2.0)
"""Lead and trail straights (units of R) tried where a pair is slow (module doc)."""
SLOW_RATIO = 1.15
"""A pair is slow when its best CC time is above this times the Dubins trochoid's (or none)."""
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
    """(unit turn, tau (8, N), lead (N,), trail (N,), scs): the normalised times of the six
    words, each including its pair's lead or trail straight (units of R; `STRAIGHT_TAUS`, where
    the pair is slow, module doc), then of S L S and S R S (`scs_times`, returned as scs)."""
    cc = unit_turn(r, sigma)
    wn = (w[0] / v, w[1] / v)
    resid = _RESID_M / r
    x0, y0, x1, y1 = sxy[:, 0] / r, sxy[:, 1] / r, exy[:, 0] / r, exy[:, 1] / r
    tau = solve_times(cc, x0, y0, syaw, x1, y1, eyaw, wn, resid)
    scs = scs_times(cc, x0, y0, syaw, x1, y1, eyaw, wn)
    n = x0.shape[0]
    lead, trail = np.zeros(n), np.zeros(n)
    best = np.minimum(tau.min(axis=0), scs[0].min(axis=0))
    ref = trochoid_words.solve_word_times(x0, y0, syaw, x1, y1, eyaw, wn, resid).min(axis=0)
    slow = np.flatnonzero(~(best <= SLOW_RATIO * ref))  # inf (no root) included
    if slow.size:
        # every lead and trail straight of every slow pair in one solve: a lead straight of air
        # length d at the start's air heading moves the ground start by (e(psi0) + wn) d; a
        # trailing one at the goal's moves the goal back by (e(psi1) + wn) d
        ds = np.asarray(STRAIGHT_TAUS)
        nd, ns = 2 * ds.size, slow.size
        d_lead = np.concatenate([ds, np.zeros(ds.size)])[:, None] * np.ones(ns)
        d_trail = np.concatenate([np.zeros(ds.size), ds])[:, None] * np.ones(ns)
        h0, h1 = np.tile(syaw[slow], (nd, 1)), np.tile(eyaw[slow], (nd, 1))
        sub = (
            solve_times(
                cc,
                (x0[slow] + d_lead * (np.cos(h0) + wn[0])).ravel(),
                (y0[slow] + d_lead * (np.sin(h0) + wn[1])).ravel(),
                h0.ravel(),
                (x1[slow] - d_trail * (np.cos(h1) + wn[0])).ravel(),
                (y1[slow] - d_trail * (np.sin(h1) + wn[1])).ravel(),
                h1.ravel(),
                wn,
                resid,
            ).reshape(len(WORDS), nd, ns)
            + (d_lead + d_trail)[None]
        )
        c = np.argmin(sub.min(axis=0), axis=0)  # the best straight of every slow pair
        pick = sub[:, c, np.arange(ns)]
        better = pick.min(axis=0) < best[slow]
        j = slow[better]
        tau[:, j] = pick[:, better]
        lead[j], trail[j] = d_lead[c[better], 0], d_trail[c[better], 0]
    return cc, np.concatenate([tau, scs[0]]), lead, trail, scs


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
    _, tau, *_ = _solve_pairs(v, r, sigma_1pm2, w, sxy[ii], syaw[ii], exy[jj], eyaw[jj])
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
    _, tau, *_ = _solve_pairs(v, r, sigma_1pm2, w, sxy, syaw, exy, eyaw)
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
    cc, tau, lead, trail, scs = _solve_pairs(v, r, sigma_1pm2, w, sxy, syaw, exy, eyaw)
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
            d, e = float(scs[1][j, i]), 0.0
            word = WORDS[j]
            pieces = (float(scs[3][j, i]), float(scs[2][j, i]) * r, 0.0)
            length_m = (tt - d) * r
        else:
            d, e = float(lead[i]), float(trail[i])
            # the word in the air frame of the whole path (air = ground - W t): from the start
            # plus the lead, to the virtual goal p1 - W T less the trail
            ax0, ay0 = sxy[i, 0] / r + d * math.cos(h), sxy[i, 1] / r + d * math.sin(h)
            h1 = float(eyaw[i])
            gx = exy[i, 0] / r - wn[0] * tt - e * math.cos(h1)
            gy = exy[i, 1] / r - wn[1] * tt - e * math.sin(h1)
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
        out.append(CCTrochoidPath(air, (length_m + (d + e) * r) / v, v, w, d * r, e * r))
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
