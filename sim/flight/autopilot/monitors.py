"""Monitors of the autopilot: the airspeed sensor cross-checked against GPS ground velocity, and
loss of thrust from the energy balance.

Airspeed. The wind triangle, horizontal, with the sensor reading V_m = V_air + b (a constant
bias b) and the air-relative velocity along the heading psi at the flight-path angle gamma,
    v_g = (V_m - b) cos(gamma) u(psi) + w,        u(psi) = (cos psi, sin psi),
is linear in theta = (b, w_east, w_north):
    v_g - V_m cos(gamma) u(psi) = -b cos(gamma) u(psi) + w.
Estimating the wind and the airspeed sensor's error together from GPS and a pitot tube is the
method of Cho, Kim, Lee and Kee 2011 ("Wind estimation and airspeed calibration using a UAV with
a single-antenna GPS receiver and pitot tube", IEEE Trans. Aerosp. Electron. Syst. 47(1)), who
estimate a scale factor with a Kalman filter; here it is a bias, by recursive least squares with
exponential forgetting (time constant `forget_s`) in information form, A theta = r, with the
residual variance estimated from the forgotten residuals (so gusty air makes the estimate less
certain, not wrong), and a zero-mean prior on the bias. The bias is
observable once the heading has changed (a turn): on a straight line it cannot be told from a
wind along the track. Its standard deviation is sigma sqrt((A^-1)_bb n_c), with n_c =
`correlation_s` / `update_period_s`: gusty air's residuals are correlated over about twice the
turbulence's time scale L / V (MIL-F-8785C at 20 m: L ~ 116 m, L / V ~ 7 s), so n_c updates
carry the information of one. The monitor declares the sensor biased when |b| exceeds both
`bias_threshold_mps` and `z_score` standard deviations, for `hold_s`; from then on the autopilot
flies on V_m - b (the estimate keeps being updated). Sideslip
(the X8 turns with 7 to 10 degrees) puts the air velocity off the heading; that error is across
u(psi), so it goes into the wind estimate, not into b, to first order.

Thrust. TECS's energy balance (Lambregts 1983): with the throttle at its maximum the total
specific energy rate g h_dot + V V_dot must be positive (the X8 climbs at 10.6 m/s at full
throttle); when it stays below `ste_rate_min_m2ps3` (filtered over `ste_tau_s`) with the throttle
at the maximum for `hold_s`, the propulsion gives no thrust: a motor failure.

Units SI, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.constants import G_MPS2


@dataclass(frozen=True)
class AirspeedMonitorParams:
    """forget_s [s]: forgetting time constant; sigma_mps [m/s]: the least standard deviation of
    the residual used for the estimate's uncertainty (the RMS of the forgotten residuals is used
    when larger: turbulence, sideslip, GPS velocity noise);
    prior_bias_mps [m/s]: standard deviation of the prior on the bias (zero mean);
    bias_threshold_mps [m/s]: |bias| that declares the sensor faulty (above the +0.5 to +1 m/s
    that severe turbulence itself puts into the estimate: the pitot reads the magnitude of the
    gusty air velocity, V + (v^2 + w^2) / 2V with the lateral and vertical gusts v, w);
    z_score [-]: |bias| must also exceed this many standard deviations; correlation_s [s]: the
    residuals' correlation time (module docstring); hold_s [s]: both for this long;
    update_period_s [s]: estimator update period; enabled: False flies on the raw sensor."""

    forget_s: float = 60.0
    sigma_mps: float = 0.5
    prior_bias_mps: float = 3.0
    bias_threshold_mps: float = 2.0
    z_score: float = 3.0
    correlation_s: float = 12.0
    hold_s: float = 5.0
    update_period_s: float = 0.1
    enabled: bool = True

    def __post_init__(self) -> None:
        for name in (
            "forget_s",
            "sigma_mps",
            "prior_bias_mps",
            "bias_threshold_mps",
            "z_score",
            "correlation_s",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"AirspeedMonitorParams {name} must be positive, got {v}")
        if not self.hold_s >= 0.0 or not self.update_period_s > 0.0:
            raise ValueError("AirspeedMonitorParams hold_s must be >= 0, update_period_s > 0")


class AirspeedMonitor:
    """Wind and airspeed-bias estimate from GPS ground velocity (module docstring).

    `update(t_s, airspeed_mps, vx_mps, vy_mps, vz_mps, yaw_rad)` takes the measured values and
    returns the airspeed the autopilot should use: the sensor's until a bias is declared, then
    the sensor's minus the estimated bias. `bias_mps`, `wind_en_mps`, `bias_std_mps` are the
    current estimate; `declared_at_s` the time the bias was declared (None before)."""

    def __init__(self, params: AirspeedMonitorParams | None = None) -> None:
        self.params = params or AirspeedMonitorParams()
        # Information matrix (symmetric 3x3, upper triangle) and vector; a weak prior at 0.
        eps = 1e-6
        self._a = [eps, 0.0, 0.0, eps, 0.0, eps]  # a00 a01 a02 a11 a12 a22
        self._r = [0.0, 0.0, 0.0]
        self.bias_mps = 0.0
        self.wind_en_mps = (0.0, 0.0)
        self.bias_std_mps = math.inf
        self.declared_at_s: float | None = None
        self._t_next_s: float | None = None
        self._t_prev_s: float | None = None
        self._over_s = 0.0
        self._ssr = 0.0  # forgotten sum of squared residuals, and its count
        self._n = 0.0
        self.sigma_mps = self.params.sigma_mps

    def update(
        self,
        t_s: float,
        airspeed_mps: float,
        vx_mps: float,
        vy_mps: float,
        vz_mps: float,
        yaw_rad: float,
    ) -> float:
        p = self.params
        if not p.enabled:
            return airspeed_mps
        if self._t_next_s is None or t_s >= self._t_next_s - 1e-9:
            dt = p.update_period_s if self._t_prev_s is None else t_s - self._t_prev_s
            self._t_prev_s = t_s
            self._t_next_s = t_s + p.update_period_s
            self._step(max(dt, 0.0), airspeed_mps, vx_mps, vy_mps, vz_mps, yaw_rad)
            if self.declared_at_s is None:
                b = abs(self.bias_mps)
                if b > p.bias_threshold_mps and b > p.z_score * self.bias_std_mps:
                    self._over_s += dt
                    if self._over_s >= p.hold_s:
                        self.declared_at_s = t_s
                else:
                    self._over_s = 0.0
        if self.declared_at_s is None:
            return airspeed_mps
        return max(airspeed_mps - self.bias_mps, 0.0)

    def _step(self, dt_s: float, vm: float, vx: float, vy: float, vz: float, yaw: float) -> None:
        if vm < 3.0:  # no usable air data (on the ground, or the sensor failed to zero)
            return
        p = self.params
        lam = math.exp(-dt_s / p.forget_s)
        sin_g = max(-1.0, min(1.0, vz / vm))
        cg = math.sqrt(1.0 - sin_g * sin_g)
        ux, uy = math.cos(yaw), math.sin(yaw)
        # Two rows: H = [[-cg ux, 1, 0], [-cg uy, 0, 1]], y = v_g - V_m cg u.
        hx, hy = -cg * ux, -cg * uy
        yx, yy = vx + vm * hx, vy + vm * hy
        # residual of the present estimate (innovation), for the residual variance
        b0, (we0, wn0) = self.bias_mps, self.wind_en_mps
        ex, ey = yx - (hx * b0 + we0), yy - (hy * b0 + wn0)
        self._ssr = lam * self._ssr + ex * ex + ey * ey
        self._n = lam * self._n + 2.0
        a, r = self._a, self._r
        a[0] = lam * a[0] + hx * hx + hy * hy
        a[1] = lam * a[1] + hx
        a[2] = lam * a[2] + hy
        a[3] = lam * a[3] + 1.0
        a[4] = lam * a[4]
        a[5] = lam * a[5] + 1.0
        r[0] = lam * r[0] + hx * yx + hy * yy
        r[1] = lam * r[1] + yx
        r[2] = lam * r[2] + yy
        # Solve the 3x3 symmetric system by its adjugate, with the bias prior N(0, prior^2)
        # (not forgotten: it keeps the unobservable bias of a straight line at zero).
        a00, a01, a02, a11, a12, a22 = a
        sigma = max(p.sigma_mps, math.sqrt(self._ssr / max(self._n - 3.0, 1.0)))
        self.sigma_mps = sigma
        a00 += (sigma / p.prior_bias_mps) ** 2
        c00 = a11 * a22 - a12 * a12
        c01 = a02 * a12 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        det = a00 * c00 + a01 * c01 + a02 * c02
        if not det > 0.0:
            return
        c11 = a00 * a22 - a02 * a02
        c12 = a01 * a02 - a00 * a12
        c22 = a00 * a11 - a01 * a01
        b = (c00 * r[0] + c01 * r[1] + c02 * r[2]) / det
        we = (c01 * r[0] + c11 * r[1] + c12 * r[2]) / det
        wn = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det
        self.bias_mps, self.wind_en_mps = b, (we, wn)
        # Effective number of samples ~ forget_s / period: the information already counts them.
        # the residuals are correlated over correlation_s, not independent per update
        n_corr = max(p.correlation_s / p.update_period_s, 1.0)
        self.bias_std_mps = sigma * math.sqrt(max(c00 / det, 0.0) * n_corr)


@dataclass(frozen=True)
class ThrustMonitorParams:
    """throttle_full_norm [0..1]: the throttle counted as full; ste_rate_min_m2ps3 [m^2/s^3]:
    the total specific energy rate below which full throttle gives no thrust; ste_tau_s [s]: its
    filter; hold_s [s]: both for this long; enabled: False never declares a failure."""

    throttle_full_norm: float = 0.95
    ste_rate_min_m2ps3: float = -2.0
    ste_tau_s: float = 1.0
    hold_s: float = 2.0
    enabled: bool = True

    def __post_init__(self) -> None:
        if not 0.0 < self.throttle_full_norm <= 1.0:
            raise ValueError("ThrustMonitorParams throttle_full_norm must be in (0, 1]")
        if not (self.ste_tau_s > 0.0 and self.hold_s > 0.0):
            raise ValueError("ThrustMonitorParams ste_tau_s and hold_s must be positive")


class ThrustMonitor:
    """Declares a motor failure from the energy balance (module docstring).

    `update(t_s, dt_s, throttle_norm, alt_rate_mps, airspeed_mps, airspeed_rate_mps2)` with the
    throttle commanded for the step just flown; returns True once the failure is declared
    (`declared_at_s`)."""

    def __init__(self, params: ThrustMonitorParams | None = None) -> None:
        self.params = params or ThrustMonitorParams()
        self.ste_rate_m2ps3 = 0.0
        self.declared_at_s: float | None = None
        self._full_s = 0.0

    def update(
        self,
        t_s: float,
        dt_s: float,
        throttle_norm: float,
        alt_rate_mps: float,
        airspeed_mps: float,
        airspeed_rate_mps2: float,
    ) -> bool:
        p = self.params
        if not p.enabled or self.declared_at_s is not None:
            return self.declared_at_s is not None
        ste = G_MPS2 * alt_rate_mps + airspeed_mps * airspeed_rate_mps2
        a = dt_s / (p.ste_tau_s + dt_s)
        self.ste_rate_m2ps3 += a * (ste - self.ste_rate_m2ps3)
        if throttle_norm >= p.throttle_full_norm and self.ste_rate_m2ps3 < p.ste_rate_min_m2ps3:
            self._full_s += dt_s
            if self._full_s >= p.hold_s:
                self.declared_at_s = t_s
                return True
        else:
            self._full_s = 0.0
        return False
