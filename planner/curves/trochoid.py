"""Minimum-time paths in a steady uniform wind: Dubins paths in the air frame (trochoids).

McGee and Hedrick (2005), "Optimal path planning with a kinematic airplane model", J. Guidance,
Control and Dynamics 30(2), and Techy and Woolsey (2009), "Minimum-time path planning for
unmanned aerial vehicles in steady uniform winds", JGCD 32(6). The kinematic model is

    x' = V cos(psi) + W_x,   y' = V sin(psi) + W_y,   psi' = u,   |u| <= V / R,

with V the airspeed, psi the air heading, R the minimum air-relative turn radius and W the air's
velocity (the wind, where it blows TOWARD). In the air frame (ground position minus W t) this is
a Dubins car at speed V, so a path of duration T from the ground start p0 to the ground goal p1
is a Dubins path of length V T from p0 to the *virtual goal* p1 - W T (McGee and Hedrick sec.
III; Techy and Woolsey eq. 7). For each of the six Dubins words the duration solves

    F_w(T) = L_w(p0, psi0; p1 - W T, psi1) / V - T = 0,

found by fixed-point iteration (a contraction for the CSC words, whose length changes by
at most |W| dT as the virtual goal moves) accelerated by the secant method, vectorised over all
pairs and words with numpy (`planner.curves.trochoid_words`). Only verified roots count (|F| V
below 1e-6 m), so every finite time is the time of a real path; the fastest verified word is
kept. A word whose iteration does not settle (a 2 pi jump of an arc modulo 2 pi, a CCC word
changing branch) is left out for that pair; another word then gives a slightly slower but
flyable path (the straight-line part of the ground track of CSC words is exact).

Ground track: the air-frame arcs drift into trochoids, whose ground curvature is

    kappa_g = V psi' (V + W . e(psi)) / |V e(psi) + W|^3,   e(psi) = (cos psi, sin psi),

not constant. `TrochoidPath.ground_primitives` approximates each trochoidal piece by circular
arcs through consecutive ground samples: arc j starts at sample j with the exact ground course
there and ends exactly at sample j + 1 (positions continuous, course kinks of order h^2 kappa').
The step is halved until the distance from the true track, checked at 4 interior times of
every arc, is at most `tol_m` (default 0.01 m). The straight air-frame piece is a straight
ground line (constant air heading, constant ground velocity) and is one primitive.

Ends: a covering segment is flown along its ground line crabbed into the wind; the air heading
for ground course chi is psi = chi - asin(W_left / V), W_left = W . (-sin chi, cos chi) the
crosswind from the right (toward the left), and the ground speed is W . e(chi) +
sqrt(V^2 - W_left^2) (`crab_heading`, `ground_speed`). Maneuvers start and end at the crabbed
air headings.

Units: metres, seconds, radians; ENU (x east, y north), yaw counter-clockwise from +x; curvature
+ for a left (counter-clockwise) turn.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.constants import G_MPS2
from planner.curves.dubins import WORDS
from planner.curves.trajectory import Primitive, PrimitiveKind
from planner.curves.trochoid_words import solve_word_times, word_pieces

_TWO_PI = 2.0 * math.pi
_RESID_M = 1e-6  # a root counts when |L - V T| is below this (metres)
_CURV_SIGN = {"L": 1.0, "R": -1.0, "S": 0.0}
_K_EPS = 1e-12


# --------------------------------------------------------------------------------------------
# Checks and the crab angle


def check_wind(
    airspeed_mps: float,
    radius_m: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> tuple[float, float, float, float]:
    """Validate (V, R, W, bank limit); returns (V, R, W_x, W_y). One-line ValueError otherwise.

    The air-relative turn of radius R at airspeed V needs the steady bank atan(V^2 / (g R)) in
    any steady wind; with `bank_max_rad` given, a turn that needs more is refused.
    """
    v, r = float(airspeed_mps), float(radius_m)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"airspeed_mps must be positive and finite, got {airspeed_mps!r}")
    if not (math.isfinite(r) and r > 0.0):
        raise ValueError(f"radius_m must be positive and finite, got {radius_m!r}")
    try:
        wx, wy = (float(c) for c in wind_enu_mps)
    except (TypeError, ValueError):
        raise ValueError(f"wind_enu_mps must be two numbers, got {wind_enu_mps!r}") from None
    if not (math.isfinite(wx) and math.isfinite(wy)):
        raise ValueError(f"wind_enu_mps must be finite, got {wind_enu_mps!r}")
    w = math.hypot(wx, wy)
    if w >= v:
        raise ValueError(
            f"wind {w:.6g} m/s is at or above the airspeed {v:.6g} m/s: no headway against it"
        )
    if bank_max_rad is not None:
        need = math.atan(v * v / (G_MPS2 * r))
        if not need <= float(bank_max_rad):
            raise ValueError(
                f"an air-relative turn of radius {r:.6g} m at {v:.6g} m/s needs "
                f"{math.degrees(need):.4g} deg of bank, above the limit "
                f"{math.degrees(float(bank_max_rad)):.4g} deg"
            )
    return v, r, wx, wy


def crab_heading(
    course_rad: np.ndarray | float, airspeed_mps: float, wind_enu_mps: tuple[float, float]
) -> np.ndarray:
    """Air heading that flies ground course `course_rad`: chi - asin(W_left / V) (vectorised)."""
    chi = np.asarray(course_rad, dtype=float)
    wx, wy = wind_enu_mps
    w_left = -wx * np.sin(chi) + wy * np.cos(chi)
    return chi - np.arcsin(w_left / airspeed_mps)


def ground_speed(
    course_rad: np.ndarray | float, airspeed_mps: float, wind_enu_mps: tuple[float, float]
) -> np.ndarray:
    """Ground speed along ground course chi, crabbed: W . e(chi) + sqrt(V^2 - W_left^2)."""
    chi = np.asarray(course_rad, dtype=float)
    wx, wy = wind_enu_mps
    c, s = np.cos(chi), np.sin(chi)
    w_left = -wx * s + wy * c
    return wx * c + wy * s + np.sqrt(airspeed_mps * airspeed_mps - w_left * w_left)


# --------------------------------------------------------------------------------------------
# The words' times (planner.curves.trochoid_words), and a filter over them for experiments

WordFilter = Callable[..., np.ndarray]
_word_filter: WordFilter | None = None


def set_word_filter(word_filter: WordFilter | None) -> None:
    """Filter every word-time solve of this process (None, the default: no filter).

    word_filter(x0, y0, th0, x1, y1, th1, wn, tau) -> tau gets each solve's inputs (1-D, in
    units of R; wn = W / V) and its times tau (6, N) (`trochoid_words.solve_word_times`), and
    returns the times to use: e.g. inf for the words it takes out (their arcs at the root are
    `trochoid_words.word_pieces(k, x0, y0, th0, x1 - wn[0] tau, y1 - wn[1] tau, th1)`). For
    experiments (`.venv/bin/python -m sim.studies.wind_without_bulbs`); the planner never sets
    one."""
    global _word_filter
    _word_filter = word_filter


def _solve(x0, y0, th0, x1, y1, th1, wn, resid) -> np.ndarray:
    tau = solve_word_times(x0, y0, th0, x1, y1, th1, wn, resid)
    if _word_filter is not None:
        tau = _word_filter(x0, y0, th0, x1, y1, th1, wn, tau)
    return tau


def prep_inputs(
    start_xy, start_yaw, end_xy, end_yaw, airspeed_mps, radius_m, wind_enu_mps, bank_max_rad
):
    v, r, wx, wy = check_wind(airspeed_mps, radius_m, wind_enu_mps, bank_max_rad)
    arrs = []
    for name, a, nd in (
        ("start_xy", start_xy, 2),
        ("start_yaw", start_yaw, 1),
        ("end_xy", end_xy, 2),
        ("end_yaw", end_yaw, 1),
    ):
        arr = np.asarray(a, dtype=float)
        if arr.ndim != nd or (nd == 2 and arr.shape[1] != 2):
            want = "(N, 2)" if nd == 2 else "(N,)"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite")
        arrs.append(arr)
    sxy, syaw, exy, eyaw = arrs
    if syaw.shape[0] != sxy.shape[0] or eyaw.shape[0] != exy.shape[0]:
        raise ValueError("start_yaw / end_yaw must have one entry per start / end point")
    return v, r, (wx, wy), sxy, syaw, exy, eyaw


def times_matrix(
    start_xy: np.ndarray,
    start_air_yaw: np.ndarray,
    end_xy: np.ndarray,
    end_air_yaw: np.ndarray,
    airspeed_mps: float,
    radius_m: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Minimum times (s) from every start pose to every end pose in the wind, vectorised.

    start_xy (N, 2) m and end_xy (M, 2) m are ground positions; the yaws are AIR headings (rad)
    at the ends (`crab_heading` of the ground course for a crabbed straight). Returns
    (times (N, M) float64 seconds, words (N, M) int8 into `planner.curves.dubins.WORDS`). With zero
    wind the times are the Dubins lengths over V.
    """
    v, r, w, sxy, syaw, exy, eyaw = prep_inputs(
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
    tau = _solve(
        sxy[ii, 0] / r,
        sxy[ii, 1] / r,
        syaw[ii],
        exy[jj, 0] / r,
        exy[jj, 1] / r,
        eyaw[jj],
        (w[0] / v, w[1] / v),
        _RESID_M / r,
    )
    words = np.argmin(tau, axis=0).astype(np.int8)
    best = tau[words, np.arange(n * m)]
    return (best * (r / v)).reshape(n, m), words.reshape(n, m)


def prep_pairs(
    name, start_xy, start_air_yaw, end_xy, end_air_yaw, airspeed_mps, radius_m, wind, bank
):
    """`prep_inputs` of N start/end pairs given as (N, 2) / (N,) array-likes; ValueError naming the
    caller `name` when the two sides differ in length."""
    out = prep_inputs(
        np.asarray(start_xy, dtype=float).reshape(-1, 2),
        np.asarray(start_air_yaw, dtype=float).reshape(-1),
        np.asarray(end_xy, dtype=float).reshape(-1, 2),
        np.asarray(end_air_yaw, dtype=float).reshape(-1),
        airspeed_mps,
        radius_m,
        wind,
        bank,
    )
    if out[3].shape[0] != out[5].shape[0]:
        raise ValueError(f"{name} needs arrays of one length N")
    return out


def times_pairwise(
    start_xy: np.ndarray,
    start_air_yaw: np.ndarray,
    end_xy: np.ndarray,
    end_air_yaw: np.ndarray,
    airspeed_mps: float,
    radius_m: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> np.ndarray:
    """Minimum times (s) of the pairs start[i] -> end[i], (N,), vectorised (see times_matrix)."""
    v, r, w, sxy, syaw, exy, eyaw = prep_pairs(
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
    tau = _solve(
        sxy[:, 0] / r,
        sxy[:, 1] / r,
        syaw,
        exy[:, 0] / r,
        exy[:, 1] / r,
        eyaw,
        (w[0] / v, w[1] / v),
        _RESID_M / r,
    )
    return tau.min(axis=0) * (r / v)


# --------------------------------------------------------------------------------------------
# One path: its air-frame pieces, its ground track, and dense ground primitives


@dataclass(frozen=True)
class GroundSamples:
    """Samples of a trochoidal path over time; every array has shape (N,).

    x_m, y_m: ground position; course_rad: ground course (direction of the ground velocity);
    groundspeed_mps; curvature_1pm: ground-track curvature (+ left); air_yaw_rad: air heading;
    air_turn_rate_radps: psi' (+ left), at most V / R in magnitude.
    """

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    course_rad: np.ndarray
    groundspeed_mps: np.ndarray
    curvature_1pm: np.ndarray
    air_yaw_rad: np.ndarray
    air_turn_rate_radps: np.ndarray


def ground_samples(t_s, ax_m, ay_m, air_yaw_rad, air_turn_rate_radps, v_mps, wind_enu_mps):
    """The ground state of air-frame states at times t_s (arrays of one shape): the position
    (air position + W t), course and ground speed of V e(psi) + W, and the ground curvature
    kappa_g = V psi' (V + W . e(psi)) / |V e(psi) + W|^3 (module docstring)."""
    wx, wy = wind_enu_mps
    v, yaw = v_mps, air_yaw_rad
    gx = v * np.cos(yaw) + wx
    gy = v * np.sin(yaw) + wy
    gs = np.hypot(gx, gy)
    along = v + wx * np.cos(yaw) + wy * np.sin(yaw)  # V + W . e(psi)
    kappa = v * air_turn_rate_radps * along / gs**3
    return GroundSamples(
        t_s=t_s,
        x_m=ax_m + wx * t_s,
        y_m=ay_m + wy * t_s,
        course_rad=np.arctan2(gy, gx),
        groundspeed_mps=gs,
        curvature_1pm=kappa,
        air_yaw_rad=yaw,
        air_turn_rate_radps=air_turn_rate_radps,
    )


@dataclass(frozen=True)
class TrochoidPath:
    """The minimum-time path: a Dubins word flown in the air frame, drifting with the wind.

    segment_lengths_m: air-frame lengths of the word's three pieces (m); time_s = their sum / V;
    x0_m, y0_m: ground start (= air-frame start at t = 0); air_yaw0_rad: air heading there.
    """

    word: str
    segment_lengths_m: tuple[float, float, float]
    time_s: float
    x0_m: float
    y0_m: float
    air_yaw0_rad: float
    airspeed_mps: float
    radius_m: float
    wind_enu_mps: tuple[float, float]

    @property
    def air_length_m(self) -> float:
        return float(sum(self.segment_lengths_m))

    def _pieces(self) -> list[tuple[float, float, float, float, float]]:
        """(t_start_s, duration_s, air_x, air_y, air_yaw, turn_rate) of each non-empty piece."""
        out = []
        x, y, yaw, t = self.x0_m, self.y0_m, self.air_yaw0_rad, 0.0
        v, r = self.airspeed_mps, self.radius_m
        for letter, seg in zip(self.word, self.segment_lengths_m, strict=True):
            if seg <= 0.0:
                continue
            k = _CURV_SIGN[letter] / r
            prim = Primitive(x, y, yaw, seg, k, "maneuver", 0)
            out.append((t, seg / v, x, y, yaw, k * v))
            x, y, yaw = prim.end_pose()
            t += seg / v
        return out

    def samples_at(self, t_s: np.ndarray) -> GroundSamples:
        """The ground state at times t_s (clipped to [0, time_s]), vectorised."""
        t = np.clip(np.asarray(t_s, dtype=float).reshape(-1), 0.0, self.time_s)
        v = self.airspeed_mps
        wx, wy = self.wind_enu_mps
        ax = np.full_like(t, self.x0_m)
        ay = np.full_like(t, self.y0_m)
        yaw = np.full_like(t, self.air_yaw0_rad)
        rate = np.zeros_like(t)
        pieces = self._pieces()
        for j, (t0, dur, px, py, pyaw, om) in enumerate(pieces):
            last = j == len(pieces) - 1
            m = (t >= t0) & ((t <= t0 + dur) if last else (t < t0 + dur))
            tau = t[m] - t0
            yw = pyaw + om * tau
            if abs(om) < _K_EPS:
                ax[m] = px + v * tau * math.cos(pyaw)
                ay[m] = py + v * tau * math.sin(pyaw)
            else:
                ax[m] = px + v * (np.sin(yw) - math.sin(pyaw)) / om
                ay[m] = py - v * (np.cos(yw) - math.cos(pyaw)) / om
            yaw[m], rate[m] = yw, om
        return ground_samples(t, ax, ay, yaw, rate, v, (wx, wy))

    def sample(self, dt_s: float) -> GroundSamples:
        """Samples at most dt_s apart, including both ends and every piece start."""
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"dt_s must be positive, got {dt_s!r}")
        ts = [np.zeros(1)]
        for t0, dur, *_ in self._pieces():
            n = max(1, math.ceil(dur / dt_s))
            ts.append(t0 + np.linspace(0.0, dur, n + 1)[1:])
        return self.samples_at(np.concatenate(ts))

    def end_pose(self) -> tuple[float, float, float]:
        """Ground (x, y) and AIR heading at the end."""
        s = self.samples_at(np.array([self.time_s]))
        return float(s.x_m[0]), float(s.y_m[0]), float(s.air_yaw_rad[0])

    def ground_primitives(
        self,
        kind: PrimitiveKind = "maneuver",
        index: int = 0,
        tol_m: float = 0.01,
        max_step_m: float = 2.0,
    ) -> tuple[Primitive, ...]:
        """The ground track as constant-curvature primitives, within tol_m of the true track.

        Straight air pieces give one ground line each; turning pieces give circular arcs through
        consecutive samples (each from the exact ground pose at sample j to the exact position
        at sample j + 1), at most max_step_m of ground apart, the step halved until every arc is
        within tol_m of the true track at 4 interior times.
        """
        if not (math.isfinite(tol_m) and tol_m > 0.0):
            raise ValueError(f"tol_m must be positive, got {tol_m!r}")
        if not (math.isfinite(max_step_m) and max_step_m > 0.0):
            raise ValueError(f"max_step_m must be positive, got {max_step_m!r}")
        v = self.airspeed_mps
        w = math.hypot(*self.wind_enu_mps)
        out: list[Primitive] = []
        for t0, dur, _px, _py, _pyaw, om in self._pieces():
            if abs(om) < _K_EPS:
                s = self.samples_at(np.array([t0]))
                out.append(
                    Primitive(
                        float(s.x_m[0]),
                        float(s.y_m[0]),
                        float(s.course_rad[0]),
                        float(s.groundspeed_mps[0]) * dur,
                        0.0,
                        kind,
                        index,
                    )
                )
                continue
            dt = max_step_m / (v + w)
            for _ in range(30):
                prims, err = self._fit_arcs(t0, dur, dt, kind, index)
                if err <= tol_m:
                    break
                dt /= 2.0
            else:  # pragma: no cover - a 2 m step halved 30 times is far below any error
                raise ValueError("trochoid arc fit did not reach the tolerance")
            out.extend(prims)
        return tuple(out)

    def _fit_arcs(
        self, t0: float, dur: float, dt: float, kind: PrimitiveKind, index: int
    ) -> tuple[list[Primitive], float]:
        n = max(1, math.ceil(dur / dt))
        ts = t0 + np.linspace(0.0, dur, n + 1)
        s = self.samples_at(ts)
        x, y, th = s.x_m, s.y_m, s.course_rad
        dx, dy = np.diff(x), np.diff(y)
        c = np.hypot(dx, dy)
        alpha = np.arctan2(dy, dx) - th[:-1]
        alpha = (alpha + math.pi) % _TWO_PI - math.pi
        small = np.abs(alpha) < 1e-9
        sa = np.sin(alpha)
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = np.where(small, 0.0, 2.0 * sa / c)
            length = np.where(small, c, c * alpha / sa)
        # distance of the true track from each arc at 4 interior times
        frac = np.array([0.2, 0.4, 0.6, 0.8])
        tin = (ts[:-1, None] + frac[None, :] * np.diff(ts)[:, None]).ravel()
        si = self.samples_at(tin)
        px, py = si.x_m.reshape(n, 4), si.y_m.reshape(n, 4)
        x0, y0, t0a = x[:-1, None], y[:-1, None], th[:-1, None]
        kk = kappa[:, None]
        # circle centre (x0 - sin/k, y0 + cos/k); for a line: distance to the line
        with np.errstate(divide="ignore", invalid="ignore"):
            cx = x0 - np.sin(t0a) / kk
            cy = y0 + np.cos(t0a) / kk
            d_arc = np.abs(np.hypot(px - cx, py - cy) - 1.0 / np.abs(kk))
        d_line = np.abs(np.cos(t0a) * (py - y0) - np.sin(t0a) * (px - x0))
        dev = np.where(np.abs(kk) < 1e-9, d_line, d_arc)
        err = float(np.max(dev)) if dev.size else 0.0
        prims = [
            Primitive(
                float(x[j]),
                float(y[j]),
                float(th[j]),
                float(length[j]),
                float(kappa[j]),
                kind,
                index,
            )
            for j in range(n)
            if length[j] > 0.0
        ]
        return prims, err


def shortest_trochoids(
    start_xy: np.ndarray,
    start_air_yaw: np.ndarray,
    end_xy: np.ndarray,
    end_air_yaw: np.ndarray,
    airspeed_mps: float,
    radius_m: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> list[TrochoidPath | None]:
    """The minimum-time paths of the pairs start[i] -> end[i] (solved together, vectorised);
    None where no word converged. Shapes as in `times_pairwise`."""
    v, r, w, sxy, syaw, exy, eyaw = prep_pairs(
        "shortest_trochoids",
        start_xy,
        start_air_yaw,
        end_xy,
        end_air_yaw,
        airspeed_mps,
        radius_m,
        wind_enu_mps,
        bank_max_rad,
    )
    wn = (w[0] / v, w[1] / v)
    tau = _solve(
        sxy[:, 0] / r, sxy[:, 1] / r, syaw, exy[:, 0] / r, exy[:, 1] / r, eyaw, wn, _RESID_M / r
    )
    ks = np.argmin(tau, axis=0)
    out: list[TrochoidPath | None] = []
    for i, k in enumerate(ks):
        tt = float(tau[k, i])
        if not math.isfinite(tt):
            out.append(None)
            continue
        sl = slice(i, i + 1)
        t, p, q, _, _ = word_pieces(
            int(k),
            sxy[sl, 0] / r,
            sxy[sl, 1] / r,
            syaw[sl],
            exy[sl, 0] / r - wn[0] * tt,
            exy[sl, 1] / r - wn[1] * tt,
            eyaw[sl],
        )
        segs = tuple(0.0 if float(a[0]) < 1e-12 else float(a[0]) * r for a in (t, p, q))
        out.append(
            TrochoidPath(
                word=WORDS[int(k)],
                segment_lengths_m=segs,  # type: ignore[arg-type]
                time_s=float(sum(segs)) / v,
                x0_m=float(sxy[i, 0]),
                y0_m=float(sxy[i, 1]),
                air_yaw0_rad=float(syaw[i]),
                airspeed_mps=v,
                radius_m=r,
                wind_enu_mps=w,
            )
        )
    return out


def shortest_trochoid(
    x0_m: float,
    y0_m: float,
    air_yaw0_rad: float,
    x1_m: float,
    y1_m: float,
    air_yaw1_rad: float,
    airspeed_mps: float,
    radius_m: float,
    wind_enu_mps: tuple[float, float],
    bank_max_rad: float | None = None,
) -> TrochoidPath:
    """The minimum-time path between two ground positions with given AIR headings, in the wind.

    Raises ValueError for bad input (see `check_wind`) or when no word converges.
    """
    (path,) = shortest_trochoids(
        [[x0_m, y0_m]],
        [air_yaw0_rad],
        [[x1_m, y1_m]],
        [air_yaw1_rad],
        airspeed_mps,
        radius_m,
        wind_enu_mps,
        bank_max_rad,
    )
    if path is None:
        raise ValueError("no trochoidal path found between the poses")
    return path
