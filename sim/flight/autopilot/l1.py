"""L1 lateral guidance for lines and circular arcs, with curvature feed-forward.

Park, Deyst and How 2004, "A new nonlinear guidance logic for trajectory tracking" (AIAA GNC
2004-4900), eq. (1): a_cmd = 2 V^2 / L1 sin(eta), eta the angle from the ground velocity to the
line from the aircraft to a reference point on the path at distance L1. Written as in PX4's
ECL_L1_Pos_Controller: L1 = damping * period * V_g / pi and gain K = 4 damping^2 (K = 2 at
damping 1/sqrt(2), Park's value); linearised about a straight path this is a second-order loop
with natural period `period_s` and damping ratio `damping`.

Arcs: the reference point lies on the path itself, L1 ahead (along-track offset
sqrt(L1^2 - xtrack^2), so it is the aircraft's distance-L1 point on a line and close to it on an
arc). Park's eq. (1) on its own supplies the centripetal acceleration of a circle through the
chord angle eta0 between the path tangent and the chord to the reference point. Here the turn is
supplied instead by an explicit feed-forward a_ff = V_g^2 kappa evaluated `ff_lead_s` ahead (so
the roll starts before the arc, not L1/2 before it and not after it), and the feedback uses
sin(eta - eta0): zero on the path, and Park's law on a line (eta0 = 0). A cross-track integral
removes the steady outward offset that a bank of atan(a / g) leaves when the airframe turns less
than the coordinated-turn relation says (sideslip side force; see shared/JSBSIM-NOTES.md).

Signs: lateral acceleration + LEFT (the side of + curvature and + cross-track); bank + right
wing down, so bank_cmd = -atan(a_cmd / g). Units SI, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from planner.constants import G_MPS2


@dataclass(frozen=True)
class L1Params:
    """period_s [s], damping [-]: L1 loop dynamics (L1 = damping period V_g / pi);
    l1_min_m [m]: floor on L1; ff_gain [-]: 1 = full V_g^2 kappa feed-forward, 0 = none;
    ff_lead_s [s]: the curvature is read this far ahead (at the ground speed);
    ff_lead_ramp_s [s] (None: ff_lead_s): the lead instead on a trajectory whose curvature is
    continuous (continuous-curvature turns, their clothoid ramps: `Autopilot` picks it,
    `for_ramps`): the roll loop's lag only, as the bank need not lead a step;
    accel_i_gain_1ps [1/s], accel_model_tau_s [s]: the integral closes the lateral acceleration
    measured on the one the last command asked for, lagged by accel_model_tau_s (first order);
    accel_model_tau_ramp_s [s] (None: accel_model_tau_s): that lag on continuous curvature;
    xtrack_i_gain_1ps3 [(m/s^2)/(m s)]: cross-track integral gain; xtrack_i_band_m [m]: integrate
    only inside this band; accel_i_max_mps2 [m/s^2]: integrator clamp;
    bank_max_rad [rad], bank_rate_max_radps [rad/s]: limits on the bank command;
    groundspeed_min_mps [m/s]: floor on V_g in the law."""

    period_s: float = 5.5
    damping: float = 0.85
    l1_min_m: float = 8.0
    ff_gain: float = 1.0
    ff_lead_s: float = 0.6
    ff_lead_ramp_s: float | None = None
    accel_i_gain_1ps: float = 1.0
    accel_model_tau_s: float = 0.4
    accel_model_tau_ramp_s: float | None = None
    xtrack_i_gain_1ps3: float = 0.0
    xtrack_i_band_m: float = 8.0
    accel_i_max_mps2: float = 2.5
    bank_max_rad: float = math.radians(45.0)
    bank_rate_max_radps: float = math.radians(90.0)
    groundspeed_min_mps: float = 3.0

    def for_ramps(self) -> L1Params:
        """These parameters for a trajectory of continuous curvature (the `_ramp` values)."""
        lead, tau = self.ff_lead_ramp_s, self.accel_model_tau_ramp_s
        return replace(
            self,
            ff_lead_s=self.ff_lead_s if lead is None else lead,
            accel_model_tau_s=self.accel_model_tau_s if tau is None else tau,
        )

    def __post_init__(self) -> None:
        if self.period_s <= 0.0 or self.damping <= 0.0:
            raise ValueError("L1Params period_s and damping must be positive")
        if not 0.0 < self.bank_max_rad < math.pi / 2:
            raise ValueError("L1Params bank_max_rad must be in (0, pi/2)")


@dataclass(frozen=True)
class L1Input:
    """x_m, y_m [m]: aircraft position; vx_mps, vy_mps [m/s]: ground velocity (ENU);
    xtrack_m [m]: signed cross-track error (+ left); yaw_path_rad [rad]: path tangent at the
    projection; x_path_m, y_path_m [m]: the projection point; x_ref_m, y_ref_m [m]: reference
    point on the path ahead (from `reference_offset_m`); curvature_ff_1pm [1/m]: curvature at the
    feed-forward lead point (from `ff_lead_m`)."""

    x_m: float
    y_m: float
    vx_mps: float
    vy_mps: float
    xtrack_m: float
    yaw_path_rad: float
    x_path_m: float
    y_path_m: float
    x_ref_m: float
    y_ref_m: float
    curvature_ff_1pm: float


@dataclass(frozen=True)
class L1Output:
    """bank_cmd_rad [rad] (limited, rate-limited; + right wing down); accel_cmd_mps2 [m/s^2]
    total lateral acceleration (+ left); accel_l1_mps2, accel_ff_mps2, accel_i_mps2 [m/s^2]: its
    feedback, feed-forward and integral parts; l1_m [m]; eta_rad [rad] (eta - eta0)."""

    bank_cmd_rad: float
    accel_cmd_mps2: float
    accel_l1_mps2: float
    accel_ff_mps2: float
    accel_i_mps2: float
    l1_m: float
    eta_rad: float


_TAU = 2.0 * math.pi
_HALF_PI = math.pi / 2


def _wrap(a: float) -> float:
    return (a + math.pi) % _TAU - math.pi


class L1Controller:
    """L1 guidance with feed-forward and cross-track integral (state: integral, last bank)."""

    def __init__(self, params: L1Params) -> None:
        self.params = params
        self.reset()

    @property
    def params(self) -> L1Params:
        """The parameters."""
        return self._params

    @params.setter
    def params(self, params: L1Params) -> None:
        self._params = params
        # what `command` needs of them alone, computed once (the same numbers it computed
        # per step): damping x period (the first factor of L1), the gain K = 4 damping^2, the
        # acceleration of the bank limit
        self._consts = (
            params.damping * params.period_s,
            4.0 * params.damping * params.damping,
            G_MPS2 * math.tan(params.bank_max_rad),
        )

    def reset(self, bank_rad: float = 0.0) -> None:
        self.accel_i_mps2 = 0.0
        self.bank_cmd_rad = bank_rad
        self._course_prev_rad: float | None = None
        self._accel_cmd_prev_mps2 = 0.0
        self.accel_meas_mps2 = 0.0
        self.accel_model_mps2 = 0.0
        self.accel_cmd_mps2 = self.accel_l1_mps2 = self.accel_ff_mps2 = 0.0
        self.l1_m = self.eta_rad = 0.0

    def l1_distance_m(self, groundspeed_mps: float) -> float:
        p = self._params
        vg_min = p.groundspeed_min_mps
        vg = vg_min if vg_min > groundspeed_mps else groundspeed_mps  # max(vg, vg_min)
        l1 = self._consts[0] * vg / math.pi  # damping period vg / pi
        return p.l1_min_m if p.l1_min_m > l1 else l1

    def reference_offset_m(self, groundspeed_mps: float, xtrack_m: float) -> float:
        """Along-track offset of the reference point: sqrt(L1^2 - xtrack^2), 0 when farther
        than L1 from the path (then the aircraft heads straight at the path)."""
        l1 = self.l1_distance_m(groundspeed_mps)
        d2 = l1 * l1 - xtrack_m * xtrack_m
        return math.sqrt(0.0 if 0.0 > d2 else d2)

    def ff_lead_m(self, groundspeed_mps: float) -> float:
        return self._params.ff_lead_s * (0.0 if 0.0 > groundspeed_mps else groundspeed_mps)

    def update(self, dt_s: float, inp: L1Input) -> L1Output:
        """One guidance step from a record; `command` with the record's fields."""
        self.command(
            dt_s,
            inp.x_m,
            inp.y_m,
            inp.vx_mps,
            inp.vy_mps,
            inp.xtrack_m,
            inp.yaw_path_rad,
            inp.x_path_m,
            inp.y_path_m,
            inp.x_ref_m,
            inp.y_ref_m,
            inp.curvature_ff_1pm,
        )
        return self.output()

    def output(self) -> L1Output:
        """The last step's command and its parts."""
        return L1Output(
            bank_cmd_rad=self.bank_cmd_rad,
            accel_cmd_mps2=self.accel_cmd_mps2,
            accel_l1_mps2=self.accel_l1_mps2,
            accel_ff_mps2=self.accel_ff_mps2,
            accel_i_mps2=self.accel_i_mps2,
            l1_m=self.l1_m,
            eta_rad=self.eta_rad,
        )

    def command(
        self,
        dt_s: float,
        x_m: float,
        y_m: float,
        vx_mps: float,
        vy_mps: float,
        xtrack_m: float,
        yaw_path_rad: float,
        x_path_m: float,
        y_path_m: float,
        x_ref_m: float,
        y_ref_m: float,
        curvature_ff_1pm: float,
    ) -> float:
        """One guidance step (arguments as the fields of `L1Input`): the bank command [rad].

        The parts of the command are kept as attributes (`output()` packs them)."""
        if dt_s <= 0.0:
            raise ValueError("dt_s must be positive")
        # Written out with conditional expressions for min/max/_wrap (the same numbers: min(a, b)
        # is `b if b < a else a`, max(a, b) `b if b > a else a`): this runs every guidance step.
        p = self._params
        damping_period, k_l1, a_lim = self._consts
        pi, tau = math.pi, _TAU
        vg = math.hypot(vx_mps, vy_mps)
        vg_min = p.groundspeed_min_mps
        vg = vg_min if vg_min > vg else vg
        l1 = damping_period * vg / pi  # l1_distance_m(vg), vg already floored
        l1 = p.l1_min_m if p.l1_min_m > l1 else l1
        course = math.atan2(vy_mps, vx_mps)
        eta = (math.atan2(y_ref_m - y_m, x_ref_m - x_m) - course + pi) % tau - pi
        dxr, dyr = x_ref_m - x_path_m, y_ref_m - y_path_m
        eta0 = (
            0.0
            if math.hypot(dxr, dyr) < 1e-6
            else (math.atan2(dyr, dxr) - yaw_path_rad + pi) % tau - pi
        )
        e = (eta - eta0 + pi) % tau - pi
        # beyond 90 deg: full-rate turn toward path
        e = e if e < _HALF_PI else _HALF_PI
        e = e if e > -_HALF_PI else -_HALF_PI
        a_l1 = k_l1 * vg * vg / l1 * math.sin(e)
        a_ff = p.ff_gain * vg * vg * curvature_ff_1pm
        # Measured ground-track lateral acceleration (+ left): V_g times the course rate.
        if self._course_prev_rad is not None:
            self.accel_meas_mps2 = vg * ((course - self._course_prev_rad + pi) % tau - pi) / dt_s
            f = dt_s / (p.accel_model_tau_s + dt_s)
            self.accel_model_mps2 += f * (self._accel_cmd_prev_mps2 - self.accel_model_mps2)
        self._course_prev_rad = course
        a_total_pre = a_l1 + a_ff + self.accel_i_mps2
        bank_max = p.bank_max_rad
        saturated = abs(a_total_pre) >= a_lim or abs(self.bank_cmd_rad) >= bank_max
        if abs(xtrack_m) < p.xtrack_i_band_m:
            # Close on the acceleration the last command asked for (its guidance part) and on
            # the cross-track error.
            da = (
                p.accel_i_gain_1ps * (self.accel_model_mps2 - self.accel_meas_mps2)
                - p.xtrack_i_gain_1ps3 * xtrack_m
            ) * dt_s
            # Anti-windup: do not integrate further into a saturated bank.
            if not (saturated and da * a_total_pre > 0.0):
                i_max = p.accel_i_max_mps2
                acc_i = self.accel_i_mps2 + da
                acc_i = acc_i if acc_i < i_max else i_max
                self.accel_i_mps2 = acc_i if acc_i > -i_max else -i_max
        a_cmd = a_l1 + a_ff + self.accel_i_mps2
        self._accel_cmd_prev_mps2 = a_l1 + a_ff
        bank = -math.atan(a_cmd / G_MPS2)
        bank = bank if bank < bank_max else bank_max
        bank = bank if bank > -bank_max else -bank_max
        step = p.bank_rate_max_radps * dt_s
        prev = self.bank_cmd_rad
        hi = prev + step
        bank = bank if bank < hi else hi
        lo = prev - step
        bank = bank if bank > lo else lo
        self.bank_cmd_rad = bank
        self.accel_cmd_mps2, self.accel_l1_mps2, self.accel_ff_mps2 = a_cmd, a_l1, a_ff
        self.l1_m, self.eta_rad = l1, e
        return bank
