"""One continuous-curvature path in a steady wind (`planner.curves.cc_trochoid`): its ground
states, and its ground track as a chain of clothoids.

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
interpolant's curvature error is h^2 max|kappa_g''| / 8 on a piece of length h. The step is
also halved until each clothoid's sharpness (the secant of the exact curvature) differs from the
exact dkappa_g/ds at its ends by at most `tol_rate` = 1.5 % of sigma in the air-frame rate it
implies (c = Vg^3 / (V^2 sqrt(V^2 - W_left^2)) times the ground difference): the check bounds
that rate (`sim.evaluate.curvature_check`), and the secant's error is first order in h.

Units: metres, seconds, radians; ENU, yaw counter-clockwise from +x; + curvature is a left turn;
the wind is the air's velocity (where it blows TOWARD).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from planner.curves import ccturns
from planner.curves.clothoid import clothoid_xy
from planner.curves.trajectory import Primitive, PrimitiveKind
from planner.curves.trochoid import GroundSamples, ground_samples

_TWO_PI = 2.0 * math.pi
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_U, _GL_W = 0.5 * (_GL_NODES + 1.0), 0.5 * _GL_WEIGHTS  # on [0, 1]


@dataclass(frozen=True)
class CCTrochoidPath:
    """A CC path flown in the air frame at `airspeed_mps`, drifting with `wind_enu_mps`: a straight
    of `lead_m` (air) at the start's air heading (0 unless the pair was slow without,
    `cc_trochoid.STRAIGHT_TAUS`), then `air`, a `ccturns.CCPath` (in the air frame, anchored
    at the ground start at t = 0), then a straight of `trail_m` at the goal's air heading,
    to the virtual goal; time_s = (lead_m + air length + trail_m) / V
    (`cc_trochoid.shortest_paths`)."""

    air: ccturns.CCPath
    time_s: float
    airspeed_mps: float
    wind_enu_mps: tuple[float, float]
    lead_m: float = 0.0
    trail_m: float = 0.0

    @property
    def word(self) -> str:
        return self.air.word

    @property
    def air_length_m(self) -> float:
        return self.lead_m + self.air.length_m + self.trail_m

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
        if self.trail_m > 0.0:
            x1, y1, h1 = prims[-1].end_pose()
            prims = (*prims, Primitive(x1, y1, h1, self.trail_m, 0.0, "maneuver", 0))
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
        ax, ay, yaw, k = self._air_at(t)
        return ground_samples(t, ax, ay, yaw, v * k, v, self.wind_enu_mps)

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
