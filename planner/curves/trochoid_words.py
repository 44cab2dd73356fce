"""The six Dubins words in a steady wind: their air-frame pieces and minimum times (roots).

McGee and Hedrick (2005), "Optimal path planning with a kinematic airplane model", J. Guidance,
Control and Dynamics 30(2), and Techy and Woolsey (2009), "Minimum-time path planning for
unmanned aerial vehicles in steady uniform winds", JGCD 32(6): in the air frame a path of
duration T from the ground start p0 to the ground goal p1 is a Dubins path of length V T from
p0 to the virtual goal p1 - W T (McGee and Hedrick sec. III; Techy and Woolsey eq. 7), so each
word's duration solves F_w(T) = L_w(p0, psi0; p1 - W T, psi1) / V - T = 0.

`word_pieces` gives one word's pieces (t, p, q) in closed form (Shkel and Lumelsky 2001, as in
`planner.curves.dubins`, unit radius) with how far it is from feasible and a bound on how fast
its arcs turn; `solve_word_times` finds the first root of every word's F, vectorised over all
pairs (the method is described there). `planner.curves.trochoid` builds the paths from them.

Units: lengths and times in units of the turn radius R (time as V t / R); radians.
"""

from __future__ import annotations

import math

import numpy as np

from planner.curves.dubins import WORDS

_TWO_PI = 2.0 * math.pi
_SNAP_RAD = 1e-10
_COINCIDENT = 1e-12
_MAX_ITER = 80


def _mod2pi(a: np.ndarray) -> np.ndarray:
    return np.maximum(a - _TWO_PI * np.floor((a + _SNAP_RAD) * (1.0 / _TWO_PI)), 0.0)


def word_pieces(
    k: int,
    x0: np.ndarray,
    y0: np.ndarray,
    th0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    th1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, p, q, gap, rate) of word WORDS[k] in units of the radius; 1-D inputs of one length,
    positions already divided by the radius.

    Where the word is infeasible p = inf and gap > 0 is how far the centre distance is from
    feasible (LSR/RSL need >= 2, CCC words <= 4); gap = 0 where feasible. rate bounds how fast
    the arcs t and q turn (rad) per unit displacement of the goal (from the derivative of the
    centre-line bearing, and of the tangent or middle-circle angle).
    """
    s0, c0, s1, c1 = np.sin(th0), np.cos(th0), np.sin(th1), np.cos(th1)
    word = WORDS[k]
    if word in ("LSL", "LRL"):
        dx, dy = (x1 - s1) - (x0 - s0), (y1 + c1) - (y0 + c0)
    elif word in ("RSR", "RLR"):
        dx, dy = (x1 + s1) - (x0 + s0), (y1 - c1) - (y0 - c0)
    elif word == "LSR":
        dx, dy = (x1 + s1) - (x0 - s0), (y1 - c1) - (y0 + c0)
    else:  # RSL
        dx, dy = (x1 - s1) - (x0 + s0), (y1 + c1) - (y0 - c0)
    dist = np.sqrt(dx * dx + dy * dy)
    inv = 1.0 / np.maximum(dist, 1e-9)
    if word in ("LSL", "RSR", "LRL", "RLR"):
        bearing = np.where(dist < _COINCIDENT, th0, np.arctan2(dy, dx))
    zero = np.zeros_like(dist)
    if word == "LSL":
        return _mod2pi(bearing - th0), dist, _mod2pi(th1 - bearing), zero, inv
    if word == "RSR":
        return _mod2pi(th0 - bearing), dist, _mod2pi(bearing - th1), zero, inv
    if word in ("LSR", "RSL"):
        p2 = dist * dist - 4.0
        pp = np.sqrt(np.maximum(p2, 0.0))
        if word == "LSR":
            head = np.arctan2(dy * pp + 2.0 * dx, dx * pp - 2.0 * dy)
            t, q = _mod2pi(head - th0), _mod2pi(head - th1)
        else:
            head = np.arctan2(dy * pp - 2.0 * dx, dx * pp + 2.0 * dy)
            t, q = _mod2pi(th0 - head), _mod2pi(th1 - head)
        ok = p2 >= -1e-12
        rate = inv * (1.0 + 2.0 / np.maximum(pp, 1e-9))
        return t, np.where(ok, pp, np.inf), q, np.where(ok, 0.0, 2.0 - dist), rate
    sign = -1.0 if word == "RLR" else 1.0
    ok = dist <= 4.0 + 1e-12
    pm = _TWO_PI - np.arccos(np.clip(1.0 - dist * dist / 8.0, -1.0, 1.0))
    tm = _mod2pi(sign * (bearing - th0) + pm / 2.0)
    qm = _mod2pi(sign * (th1 - th0) - tm + pm)
    rate = inv + 1.0 / np.sqrt(np.maximum(1.0 - dist * dist / 16.0, 1e-18))
    return (
        np.where(ok, tm, 0.0),
        np.where(ok, pm, np.inf),
        np.where(ok, qm, 0.0),
        np.where(ok, 0.0, dist - 4.0),
        rate,
    )


def _centre_diff(k, x0, y0, th0, x1, y1, th1) -> tuple[np.ndarray, np.ndarray]:
    """Goal turning-circle centre minus start turning-circle centre of word WORDS[k]."""
    s0, c0, s1, c1 = np.sin(th0), np.cos(th0), np.sin(th1), np.cos(th1)
    word = WORDS[k]
    if word in ("LSL", "LRL"):
        return (x1 - s1) - (x0 - s0), (y1 + c1) - (y0 + c0)
    if word in ("RSR", "RLR"):
        return (x1 + s1) - (x0 + s0), (y1 - c1) - (y0 - c0)
    if word == "LSR":
        return (x1 + s1) - (x0 - s0), (y1 - c1) - (y0 + c0)
    return (x1 - s1) - (x0 + s0), (y1 + c1) - (y0 - c0)


def solve_word_times(
    x0: np.ndarray,
    y0: np.ndarray,
    th0: np.ndarray,
    x1: np.ndarray,
    y1: np.ndarray,
    th1: np.ndarray,
    wn: tuple[float, float],
    resid: float,
) -> np.ndarray:
    """Normalised air lengths tau (time V / R) of every word, shape (6, N); inf where no root.

    Inputs are 1-D of length N in units of R; wn = W / V (|wn| < 1). The virtual goal is
    p1 - wn tau and F(tau) = L_w(p1 - wn tau) - tau. The first root of every word's F is
    searched, marching forward in tau without passing it:

    - Start at the straight-line intercept tau_e (|p1 - p0 - wn tau_e| = tau_e): a path is no
      shorter than the chord, so F > 0 before it.
    - March: while the arcs do not wrap modulo 2 pi, F falls at a rate of at most 1 + |wn| (a
      word's length changes by at most the goal's displacement), so the step F / (1 + |wn|)
      cannot pass a root; a secant step, capped at 4 such steps, accelerates it. Every step is
      also capped so that the arcs turn by at most pi / 4 (the `rate` bound of `word_pieces`);
      an accelerated step over which an arc wrapped down (2 pi -> 0, F jumps down by 2 pi) is
      retried as the plain safe step, so a root just before such a jump is not passed.
      Infeasible words step to where their centre distance becomes feasible (the centre
      difference is linear in tau: a quadratic gives the time).
    - Bracket: a step that lands at F < 0 brackets the root: regula falsi, Illinois-modified
      (the F of an end kept twice in a row counts half). A bracket that shrinks to nothing
      with |F| large is a downward jump of F (no root on that branch): the word is dropped.

    This finds the first root of every word; the minimum over the six words is the fastest
    path of the Dubins-word family (Techy and Woolsey's candidate set). Near tangency a word
    can become feasible with F already < 0 (its path would be shorter than the time allows);
    a faster path of another shape then exists, which this family does not contain.
    """
    n = x0.shape[0]
    out = np.full((len(WORDS), n), np.inf)
    wx, wy, wmag = still_below_rounding(wn)
    tau_e = intercept_times(x0, y0, x1, y1, (wx, wy))
    for k in range(len(WORDS)):
        _first_roots(k, (x0, y0, th0, x1, y1, th1), (wx, wy, wmag), tau_e, resid, out[k])
    return out


def still_below_rounding(wn: tuple[float, float]) -> tuple[float, float, float]:
    """(wn_x, wn_y, |wn|), zeroed below 1e-12 (a wind below 1e-12 V drifts less than rounding:
    still air)."""
    wx, wy = wn
    wmag = math.hypot(wx, wy)
    if wmag < 1e-12:
        return 0.0, 0.0, 0.0
    return wx, wy, wmag


def intercept_times(x0, y0, x1, y1, wn: tuple[float, float]) -> np.ndarray:
    """The straight-line intercept tau_e, |p1 - p0 - wn tau_e| = tau_e: no path of the drift is
    shorter, so every word's F > 0 before it."""
    wx, wy = wn
    dx, dy = x1 - x0, y1 - y0
    dw = dx * wx + dy * wy
    d2 = dx * dx + dy * dy
    wmag = math.hypot(wx, wy)
    a = 1.0 - wmag * wmag
    return (-dw + np.sqrt(np.maximum(dw * dw + a * d2, 0.0))) / a


def feasibility_window(cdx, cdy, rr: float, w) -> tuple[np.ndarray, np.ndarray]:
    """The times (t_minus, t_plus) between which the centre difference D0 - wn tau (D0 =
    (cdx, cdy) at tau = 0) is shorter than rr: a quadratic (inf, -inf where never)."""
    wx, wy, wmag = w
    bw = cdx * wx + cdy * wy
    disc = bw * bw - wmag * wmag * (cdx * cdx + cdy * cdy - rr * rr)
    sq = np.sqrt(np.maximum(disc, 0.0))
    t_minus = np.where(disc >= 0.0, (bw - sq) / (wmag * wmag), np.inf)
    t_plus = np.where(disc >= 0.0, (bw + sq) / (wmag * wmag), -np.inf)
    return t_minus, t_plus


def _feasibility_times(k: int, poses, w) -> tuple[np.ndarray, np.ndarray]:
    """Feasibility of LSR/RSL (centre distance >= 2) and CCC (<= 4) along the drift: the centre
    difference is D0 - wn tau, so the boundary times (t_minus, t_plus) solve a quadratic."""
    word = WORDS[k]
    n = poses[0].shape[0]
    if word not in ("LSL", "RSR") and w[2] > 0.0:
        cdx, cdy = _centre_diff(k, *poses)
        return feasibility_window(cdx, cdy, 4.0 if word in ("RLR", "LRL") else 2.0, w)
    return np.full(n, np.inf), np.full(n, -np.inf)


def _first_roots(k: int, poses, w, tau_e: np.ndarray, resid: float, out_k: np.ndarray) -> None:
    """The first root of word WORDS[k]'s F for every pair, written into out_k (see
    `solve_word_times`); poses (x0, y0, th0, x1, y1, th1), w (wn_x, wn_y, |wn|)."""
    x0, y0, th0, x1, y1, th1 = poses
    wx, wy, _ = w

    def feval(idx, tau):
        t, p, q, gap, rate = word_pieces(
            k, x0[idx], y0[idx], th0[idx], x1[idx] - wx * tau, y1[idx] - wy * tau, th1[idx]
        )
        return t + p + q - tau, gap, rate, t, q

    window = _feasibility_times(k, poses, w)
    first_roots(feval, window, WORDS[k] in ("RLR", "LRL"), w[2], tau_e, resid, out_k)


def first_roots(
    feval,
    window,
    ccc: bool,
    wmag: float,
    tau_e: np.ndarray,
    resid: float,
    out_k: np.ndarray,
    bisect_stalled: bool = False,
    probe_step: float | None = None,
) -> None:
    """The first root of one word's F for every pair, written into out_k (the march and bracket
    of `solve_word_times`). feval(idx, tau) -> (F, gap, rate, t, q) of the pairs idx at times
    tau (F = inf where infeasible; rate bounds how fast the arcs t and q turn per unit of goal
    displacement); window = (t_minus, t_plus), the feasibility window of the word's centre
    distance (`feasibility_window`): a CCC word is feasible inside it, LSR / RSL outside.
    `bisect_stalled`: a bracket whose same end moved twice in a row takes the midpoint instead
    of the Illinois step (regula falsi crawls when F jumps at the other end: the continuous-
    curvature words); False (the Dubins words) keeps the plans as they were. `probe_step`
    (None: drop them): pairs infeasible with no entry time known (F = inf outside the window:
    the CC words whose turns overlap) step on by this much of tau, as long as the window
    allows them at all (a CCC word before its window closes)."""
    n = tau_e.shape[0]
    idx = np.arange(n)
    lo = tau_e.copy()
    flo, gap, rate, tlo, qlo = feval(idx, lo)
    t_minus, t_plus = window
    st = {
        "idx": idx,
        "lo": lo,
        "flo": flo,
        "gap": gap,
        "rate": rate,
        "tlo": tlo,
        "qlo": qlo,
        "t_minus": t_minus,
        "t_plus": t_plus,
        "lo_p": np.full(n, np.nan),
        "flo_p": np.full(n, np.nan),
        "hi": np.full(n, np.inf),
        "fhi": np.full(n, np.nan),
        "only_safe": np.zeros(n, dtype=bool),  # the last accelerated step jumped: retry safely
        # Illinois bookkeeping: +1 when hi moved twice in a row (lo stagnant), -1 the reverse
        "last_side": np.zeros(n, dtype=np.int8),
        "moved": np.zeros(n, dtype=np.int8),
    }
    for _ in range(_MAX_ITER):
        if not _settle(st, ccc, resid, out_k, probe_step):
            break
        _step(st, feval, wmag, resid, bisect_stalled)


def _settle(
    st: dict, ccc: bool, resid: float, out_k: np.ndarray, probe_step: float | None = None
) -> bool:
    """Record the roots found, drop the pairs that are done, jumped or stuck (all state arrays
    are cut to the rest), and set their `entry` and `brk`; False when none is left."""
    lo, flo, hi, idx = st["lo"], st["flo"], st["hi"], st["idx"]
    done = np.abs(flo) <= resid
    if np.any(done):
        out_k[idx[done]] = lo[done]
    brk = np.isfinite(hi)
    jump = brk & (hi - lo <= 1e-12 * (1.0 + lo))
    if ccc:
        entry = np.where(lo < st["t_minus"], st["t_minus"] + 1e-12, np.inf)
    else:
        entry = np.where(lo < st["t_plus"], st["t_plus"] + 1e-12, np.inf)
    if probe_step is not None:
        lost = ~np.isfinite(flo) & ~np.isfinite(entry) & (~ccc | (lo < st["t_plus"]))
        entry = np.where(lost, lo + probe_step, entry)
    stuck = ~np.isfinite(flo) & ~np.isfinite(entry)
    keep = ~(done | jump | stuck)
    if not np.any(keep):
        return False
    st["entry"], st["brk"] = entry, brk
    for name in st:
        st[name] = st[name][keep]
    return True


def _step(st: dict, feval, wmag: float, resid: float, bisect_stalled: bool = False) -> None:
    """One marching or bracketing step of every pair left (see `solve_word_times`)."""
    lo, flo, lo_p, flo_p, hi, fhi = (
        st["lo"],
        st["flo"],
        st["lo_p"],
        st["flo_p"],
        st["hi"],
        st["fhi"],
    )
    brk, last_side, rate = st["brk"], st["last_side"], st["rate"]
    feas = np.isfinite(flo)
    safe = np.where(feas, flo, 0.0) / (1.0 + wmag)
    with np.errstate(divide="ignore", invalid="ignore"):
        sec = lo - flo * (lo - lo_p) / (flo - flo_p)
        turn_cap = (math.pi / 4.0) / (wmag * rate) if wmag > 0 else np.full_like(lo, np.inf)
        # Illinois: the F of an end kept twice in a row counts half
        flo_w = np.where(last_side == 1, 0.5 * flo, flo)
        fhi_w = np.where(last_side == -1, 0.5 * fhi, fhi)
        rf = lo + flo_w * (hi - lo) / (flo_w - fhi_w)
    sec_ok = np.isfinite(sec) & (flo_p > flo)
    step = np.where(sec_ok & ~st["only_safe"], np.clip(sec - lo, safe, 4.0 * safe), safe)
    step = np.where(feas, np.minimum(step, turn_cap), np.maximum(st["entry"] - lo, 1e-12))
    march = lo + step
    mid = 0.5 * (lo + hi)
    with np.errstate(invalid="ignore"):
        rf_ok = np.isfinite(rf) & (rf > lo) & (rf < hi)
    brack = np.where(rf_ok, rf, mid)
    if bisect_stalled:
        brack = np.where(last_side != 0, mid, brack)
    c = np.where(brk, brack, march)
    fc, gc, rc, tc, qc = feval(st["idx"], c)
    # An arc that wrapped down (2 pi -> 0) over a step longer than the safe one may hide
    # a root before the jump: retry with the safe step. (Up-jumps raise F: harmless.)
    wrapped = (
        ~brk
        & feas
        & (fc > resid)
        & np.isfinite(fc)
        & ((st["tlo"] - tc > math.pi) | (st["qlo"] - qc > math.pi))
        & (step > safe * (1.0 + 1e-12))
    )
    st["only_safe"] = wrapped
    hit = np.abs(fc) <= resid
    to_lo = ~wrapped & (hit | (fc > 0.0))  # fc = inf (infeasible) counts as positive
    to_hi = ~wrapped & ~to_lo
    mv = np.where(to_hi, 1, np.where(to_lo, -1, 0)).astype(np.int8)
    st["last_side"] = np.where(brk & (mv == st["moved"]) & (mv != 0), mv, 0).astype(np.int8)
    st["moved"] = mv
    st["lo_p"] = np.where(to_lo & ~brk, lo, lo_p)
    st["flo_p"] = np.where(to_lo & ~brk, flo, flo_p)
    st["hi"] = np.where(to_hi, c, hi)
    st["fhi"] = np.where(to_hi, fc, fhi)
    st["lo"] = np.where(to_lo, c, lo)
    st["flo"] = np.where(to_lo, fc, flo)
    st["gap"] = np.where(to_lo, gc, st["gap"])
    st["rate"] = np.where(to_lo, rc, rate)
    st["tlo"] = np.where(to_lo, tc, st["tlo"])
    st["qlo"] = np.where(to_lo, qc, st["qlo"])
