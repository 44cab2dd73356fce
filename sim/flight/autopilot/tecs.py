"""TECS: total energy control of height and airspeed (throttle and pitch).

Lambregts 1983, "Vertical flight path and speed control autopilot design using total energy
principles" (AIAA 83-2239): with specific energy rates per unit weight g,
    STE_rate = g h_dot + V V_dot       (total: what thrust changes)    -> throttle
    SEB_rate = g h_dot - V V_dot       (balance: what pitch exchanges) -> pitch
(the weighted form of PX4's `TECS::_update_energy_estimates`, spd_weight in [0, 2], 1 = equal).
Structure follows PX4's TECS (src/lib/tecs): frozen parameter / input / output records with
units, `update(dt_s, inp)`; demanded height rate h_dot_dem = V_g tan(gamma_plan) (feed-forward
of the planned flight-path angle along horizontal arc length) + (h_dem - h) / time_const_s,
limited to the climb and dive angles; demanded airspeed rate from (V_dem - V) / speed_time_const_s;
throttle = trim/feed-forward of STE_rate_dem (PX4's piecewise map between idle sink and
full-throttle climb) + damping on the STE rate error + integrator; pitch = pitch_trim +
(SEB_rate_dem + damping * SEB_rate_err + integrator) / (g V), limited to [pitch_min, pitch_max].
Integrators are clamped and frozen while the output they drive is saturated in their direction.
Underspeed protection as PX4's: below `underspeed_mps` speed takes priority over height.

Flying a planned profile (issue 25; the feed-forward structure of Lambregts's TECS, where the
flight-path demand and its rate enter both loops ahead of the feedback): the plan gives the
flight-path angle gamma_plan(s) and its vertical curvature kappa_v = d gamma / ds, so the
flight-path angle rate it asks is gamma_dot = kappa_v V_g and the normal acceleration
a_n = V gamma_dot (the pull-up, V^2 kappa_v). The pitch demand leads by `pitch_lead_s` of that
rate (the pitch loop's and the flight path's lags) and adds the angle of attack of the extra
load factor, `alpha_per_g_rad` a_n / g; the throttle's energy-rate demand, which holds
g V_g tan(gamma_plan) through h_dot_dem (V g sin(gamma) per unit weight), adds
`throttle_lead_s` of its rate (the motor's lag). With a measured `throttle_map`
(`sim.flight.autopilot.throttle_map`) the feed-forward is the throttle of the demanded steady
climb at the current airspeed, never below the map's most-drag throttle; where the throttle is
held at that floor the energy cannot be shed by the motor, and `speed_weight_at_floor` (0 =
height only) lets the pitch hold the height while the airspeed rises, up to `overspeed_mps`
(ArduPilot's TECS_SPDWEIGHT, and its rule of flying height-first when the throttle is pinned).
Units SI, radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.constants import G_MPS2
from sim.flight.autopilot.throttle_map import ThrottleMap


@dataclass(frozen=True)
class TECSParams:
    """time_const_s [s]: height error -> height rate; speed_time_const_s [s]: speed error ->
    speed rate; climb_max_rad, dive_max_rad [rad]: flight-path limits on the demanded height
    rate (positive numbers); pitch_max_rad, pitch_min_rad [rad]: output pitch limits;
    pitch_trim_rad [rad]: pitch of level cruise; throttle_cruise_norm [0..1]: level cruise
    throttle; climb_rate_full_throttle_mps [m/s], sink_rate_idle_mps [m/s]: steady climb at full
    and sink at idle throttle at cruise speed (the throttle feed-forward map);
    throttle_damping [-]: throttle per STE rate error normalised by the STE rate range;
    throttle_i_gain_1ps [1/s]: same, integrated; pitch_damping [-]: SEB rate error gain;
    pitch_i_gain_1ps [1/s]: SEB rate error integral gain (in SEB-rate units);
    speed_weight [-]: 0 height only .. 2 speed only; underspeed_mps [m/s],
    underspeed_band_mps [m/s]: underspeed protection (PX4's `_detect_underspeed`): below
    underspeed_mps the weight ramps to speed-only and the climb demand to zero, fully at
    underspeed_mps - underspeed_band_mps; speed_rate_max_mps2 [m/s^2]: limit on the
    demanded airspeed rate; airspeed_rate_tau_s [s]: filter on the measured airspeed rate;
    throttle_min_norm, throttle_max_norm [0..1]; throttle_i_max_norm [-]; pitch_i_max_rad [rad]
    (integrator clamps expressed in output units); pitch_rate_max_radps [rad/s]: rate limit on
    the pitch command (a pull-up into a climb ramp otherwise overshoots the angle of attack);
    throttle_map: measured steady climb rates (None: PX4's line from the idle sink to the
    full-throttle climb); pitch_lead_s [s], alpha_per_g_rad [rad per g], throttle_lead_s [s]:
    the pull-up feed-forwards (module docstring); speed_weight_at_floor [-] (None: speed_weight):
    the weight while the throttle is at its floor, blended in over floor_band_norm [-] of
    unclipped throttle below it; overspeed_mps [m/s]: over its last 1 m/s the floor weight
    gives way to speed_weight again."""

    time_const_s: float = 3.0
    speed_time_const_s: float = 2.0
    climb_max_rad: float = math.radians(30.0)
    dive_max_rad: float = math.radians(30.0)
    pitch_max_rad: float = math.radians(30.0)
    pitch_min_rad: float = math.radians(-30.0)
    pitch_trim_rad: float = math.radians(2.5)
    throttle_cruise_norm: float = 0.15
    climb_rate_full_throttle_mps: float = 9.0
    sink_rate_idle_mps: float = 1.8
    throttle_damping: float = 0.5
    throttle_i_gain_1ps: float = 0.3
    pitch_damping: float = 0.4
    pitch_i_gain_1ps: float = 0.3
    speed_weight: float = 1.0
    underspeed_mps: float = 14.5
    underspeed_band_mps: float = 2.0
    speed_rate_max_mps2: float = 2.0
    airspeed_rate_tau_s: float = 0.2
    throttle_min_norm: float = 0.0
    throttle_max_norm: float = 1.0
    throttle_i_max_norm: float = 0.4
    pitch_i_max_rad: float = math.radians(10.0)
    pitch_rate_max_radps: float = math.inf
    throttle_map: ThrottleMap | None = None
    pitch_lead_s: float = 0.0
    alpha_per_g_rad: float = 0.0
    throttle_lead_s: float = 0.0
    speed_weight_at_floor: float | None = None
    floor_band_norm: float = 0.05
    overspeed_mps: float = math.inf

    def __post_init__(self) -> None:
        if self.time_const_s <= 0.0 or self.speed_time_const_s <= 0.0:
            raise ValueError("TECSParams time constants must be positive")
        if not self.pitch_min_rad < self.pitch_max_rad:
            raise ValueError("TECSParams pitch_min_rad must be below pitch_max_rad")
        for w in (self.speed_weight, self.speed_weight_at_floor):
            if w is not None and not 0.0 <= w <= 2.0:
                raise ValueError(
                    "TECSParams speed_weight and speed_weight_at_floor must be in [0, 2]"
                )
        if not self.floor_band_norm > 0.0:
            raise ValueError("TECSParams floor_band_norm must be positive")


@dataclass(frozen=True)
class TECSInput:
    """alt_m [m], alt_rate_mps [m/s] (+ up), airspeed_mps [m/s] (true), groundspeed_mps [m/s]
    (horizontal), alt_cmd_m [m], gamma_cmd_rad [rad] (planned flight-path angle, + climbing),
    airspeed_cmd_mps [m/s]; kappa_v_cmd_1pm [1/m]: the profile's vertical curvature
    d gamma / ds (+ pulling up)."""

    alt_m: float
    alt_rate_mps: float
    airspeed_mps: float
    groundspeed_mps: float
    alt_cmd_m: float
    gamma_cmd_rad: float
    airspeed_cmd_mps: float
    kappa_v_cmd_1pm: float = 0.0


@dataclass(frozen=True)
class TECSOutput:
    """pitch_cmd_rad [rad], throttle_norm [0..1]; alt_rate_cmd_mps [m/s],
    airspeed_rate_cmd_mps2 [m/s^2]: the demands; ste_rate_error_m2ps3, seb_rate_error_m2ps3
    [m^2/s^3]: specific energy rate errors; airspeed_rate_mps2 [m/s^2]: filtered estimate."""

    pitch_cmd_rad: float
    throttle_norm: float
    alt_rate_cmd_mps: float
    airspeed_rate_cmd_mps2: float
    ste_rate_error_m2ps3: float
    seb_rate_error_m2ps3: float
    airspeed_rate_mps2: float


class TECS:
    """Total energy control (state: two integrators, the airspeed-rate filter)."""

    def __init__(self, params: TECSParams) -> None:
        self.params = params
        self.reset()

    @property
    def params(self) -> TECSParams:
        """The parameters (replaceable: the glide sets its own)."""
        return self._params

    @params.setter
    def params(self, params: TECSParams) -> None:
        self._params = params
        # what `command` needs of them alone, computed once (the same numbers it computed
        # per step): sin of the climb and dive limits, the STE rate range, g times the
        # throttle lead (the product's first factor)
        self._consts = (
            math.sin(params.climb_max_rad),
            math.sin(params.dive_max_rad),
            G_MPS2 * (params.climb_rate_full_throttle_mps + params.sink_rate_idle_mps),
            G_MPS2 * params.throttle_lead_s,
        )

    def reset(self) -> None:
        self.throttle_i_norm = 0.0
        self.pitch_i_rad = 0.0
        self._v_prev_mps: float | None = None
        self.airspeed_rate_mps2 = 0.0
        self.pitch_cmd_rad = self.throttle_norm = 0.0
        self._pitch_started = False
        self.alt_rate_cmd_mps = self.airspeed_rate_cmd_mps2 = 0.0
        self.ste_rate_error_m2ps3 = self.seb_rate_error_m2ps3 = 0.0
        self.throttle_unc_norm = 0.0
        self._thr_min_norm = 0.0

    def _throttle_ff_min(self, ste_rate_dem: float, airspeed_mps: float) -> tuple[float, float]:
        """The throttle feed-forward of this energy-rate demand, and the throttle's floor:
        throttle_min_norm, or the map's most-drag throttle where that is higher."""
        p = self._params
        if p.throttle_map is not None:
            ff, floor = p.throttle_map.throttle_and_floor(ste_rate_dem / G_MPS2, airspeed_mps)
            return ff, floor if floor > p.throttle_min_norm else p.throttle_min_norm
        if ste_rate_dem >= 0.0:
            ste_max = G_MPS2 * p.climb_rate_full_throttle_mps
            ff = p.throttle_cruise_norm + ste_rate_dem / ste_max * (
                p.throttle_max_norm - p.throttle_cruise_norm
            )
        else:
            ste_min = G_MPS2 * p.sink_rate_idle_mps
            ff = p.throttle_cruise_norm + ste_rate_dem / ste_min * (
                p.throttle_cruise_norm - p.throttle_min_norm
            )
        return ff, p.throttle_min_norm

    def _filter_airspeed_rate(self, dt_s: float, airspeed_mps: float) -> None:
        """Measured airspeed rate: filtered difference."""
        if self._v_prev_mps is not None:
            raw = (airspeed_mps - self._v_prev_mps) / dt_s
            a = dt_s / (self._params.airspeed_rate_tau_s + dt_s)
            self.airspeed_rate_mps2 += a * (raw - self.airspeed_rate_mps2)
        self._v_prev_mps = airspeed_mps

    def _speed_weight(self, airspeed_mps: float) -> float:
        """speed_weight, blended to speed_weight_at_floor as far as the last step's unclipped
        throttle was below its floor, and back over the last 1 m/s below overspeed_mps."""
        p = self._params
        w_floor = p.speed_weight_at_floor
        if w_floor is None:
            return p.speed_weight
        f = (self._thr_min_norm - self.throttle_unc_norm) / p.floor_band_norm
        f = 0.0 if 0.0 > f else 1.0 if 1.0 < f else f
        over = airspeed_mps - p.overspeed_mps + 1.0
        f *= 1.0 if 0.0 > over else 0.0 if 1.0 < over else 1.0 - over
        return p.speed_weight + f * (w_floor - p.speed_weight)

    def update(self, dt_s: float, inp: TECSInput) -> TECSOutput:
        """One step from a record; `command` with the record's fields."""
        self.command(
            dt_s,
            inp.alt_m,
            inp.alt_rate_mps,
            inp.airspeed_mps,
            inp.groundspeed_mps,
            inp.alt_cmd_m,
            inp.gamma_cmd_rad,
            inp.airspeed_cmd_mps,
            inp.kappa_v_cmd_1pm,
        )
        return self.output()

    def output(self) -> TECSOutput:
        """The last step's commands, demands and errors."""
        return TECSOutput(
            pitch_cmd_rad=self.pitch_cmd_rad,
            throttle_norm=self.throttle_norm,
            alt_rate_cmd_mps=self.alt_rate_cmd_mps,
            airspeed_rate_cmd_mps2=self.airspeed_rate_cmd_mps2,
            ste_rate_error_m2ps3=self.ste_rate_error_m2ps3,
            seb_rate_error_m2ps3=self.seb_rate_error_m2ps3,
            airspeed_rate_mps2=self.airspeed_rate_mps2,
        )

    def command(
        self,
        dt_s: float,
        alt_m: float,
        alt_rate_mps: float,
        airspeed_mps: float,
        groundspeed_mps: float,
        alt_cmd_m: float,
        gamma_cmd_rad: float,
        airspeed_cmd_mps: float,
        kappa_v_cmd_1pm: float = 0.0,
    ) -> tuple[float, float]:
        """One step (arguments as the fields of `TECSInput`): (pitch_cmd_rad, throttle_norm).

        Demands and errors are kept as attributes (`output()` packs them)."""
        if dt_s <= 0.0:
            raise ValueError("dt_s must be positive")
        # min/max written as conditional expressions, with the same results (min(a, b) is
        # `b if b < a else a`, max(a, b) `b if b > a else a`): this runs every guidance step.
        p = self._params
        sin_climb, sin_dive, ste_range, g_lead = self._consts
        v = 1.0 if 1.0 > airspeed_mps else airspeed_mps
        self._filter_airspeed_rate(dt_s, airspeed_mps)
        # Demands.
        gs = 0.0 if 0.0 > groundspeed_mps else groundspeed_mps
        hdot_ff = gs * math.tan(gamma_cmd_rad)
        # the plan's vertical curvature: flight-path angle rate and normal acceleration
        gamma_rate = kappa_v_cmd_1pm * gs
        cg = math.cos(gamma_cmd_rad)
        hdot_rate_ff = gamma_rate * gs / (cg * cg)  # d/dt (V_g tan gamma), V_g constant
        hdot_dem = hdot_ff + (alt_cmd_m - alt_m) / p.time_const_s
        under = (p.underspeed_mps - airspeed_mps) / p.underspeed_band_mps
        under = 0.0 if 0.0 > under else under
        under = 1.0 if 1.0 < under else under
        hdot_max = (1.0 - under) * v * sin_climb
        hdot_dem = hdot_dem if hdot_dem < hdot_max else hdot_max
        hdot_min = -v * sin_dive
        hdot_dem = hdot_dem if hdot_dem > hdot_min else hdot_min
        vdot_dem = (airspeed_cmd_mps - airspeed_mps) / p.speed_time_const_s
        vdot_max = p.speed_rate_max_mps2
        vdot_dem = vdot_dem if vdot_dem < vdot_max else vdot_max
        vdot_dem = vdot_dem if vdot_dem > -vdot_max else -vdot_max
        # Specific energy rates.
        spe_rate_dem, spe_rate = G_MPS2 * hdot_dem, G_MPS2 * alt_rate_mps
        ske_rate_dem, ske_rate = v * vdot_dem, v * self.airspeed_rate_mps2
        ste_rate_dem = spe_rate_dem + ske_rate_dem
        thr_dem = ste_rate_dem + g_lead * hdot_rate_ff
        ste_err = ste_rate_dem - (spe_rate + ske_rate)
        weight = self._speed_weight(airspeed_mps)
        weight += under * (2.0 - weight)
        w_spe = 2.0 - weight
        w_spe = 0.0 if 0.0 > w_spe else w_spe
        w_spe = 1.0 if 1.0 < w_spe else w_spe
        w_ske = 0.0 if 0.0 > weight else weight
        w_ske = 1.0 if 1.0 < w_ske else w_ske
        seb_rate_dem = w_spe * spe_rate_dem - w_ske * ske_rate_dem
        seb_err = seb_rate_dem - (w_spe * spe_rate - w_ske * ske_rate)
        # Throttle.
        thr_ff, thr_min = self._throttle_ff_min(thr_dem, v)
        thr_unc = thr_ff + p.throttle_damping * ste_err / ste_range + self.throttle_i_norm
        thr_max = p.throttle_max_norm
        self.throttle_unc_norm, self._thr_min_norm = thr_unc, thr_min
        thr = thr_min if thr_min > thr_unc else thr_unc
        thr = thr_max if thr_max < thr else thr
        di = p.throttle_i_gain_1ps * ste_err / ste_range * dt_s
        if not ((thr_unc >= thr_max and di > 0) or (thr_unc <= thr_min and di < 0)):
            i_max = p.throttle_i_max_norm
            ti = self.throttle_i_norm + di
            ti = -i_max if -i_max > ti else ti
            self.throttle_i_norm = i_max if i_max < ti else ti
        # Pitch.
        gv = G_MPS2 * v
        pitch_ff = p.pitch_trim_rad + gamma_rate * (p.pitch_lead_s + p.alpha_per_g_rad * v / G_MPS2)
        pitch_unc = pitch_ff + (seb_rate_dem + p.pitch_damping * seb_err) / gv + self.pitch_i_rad
        p_min, p_max = p.pitch_min_rad, p.pitch_max_rad
        pitch = p_min if p_min > pitch_unc else pitch_unc
        pitch = p_max if p_max < pitch else pitch
        dpi = p.pitch_i_gain_1ps * seb_err / gv * dt_s
        if not ((pitch_unc >= p_max and dpi > 0) or (pitch_unc <= p_min and dpi < 0)):
            i_max = p.pitch_i_max_rad
            pi_ = self.pitch_i_rad + dpi
            pi_ = -i_max if -i_max > pi_ else pi_
            self.pitch_i_rad = i_max if i_max < pi_ else pi_
        if p.pitch_rate_max_radps < math.inf and self._pitch_started:
            step = p.pitch_rate_max_radps * dt_s
            hi = self.pitch_cmd_rad + step
            pitch = pitch if pitch < hi else hi
            lo = self.pitch_cmd_rad - step
            pitch = pitch if pitch > lo else lo
        self._pitch_started = True
        self.pitch_cmd_rad, self.throttle_norm = pitch, thr
        self.alt_rate_cmd_mps, self.airspeed_rate_cmd_mps2 = hdot_dem, vdot_dem
        self.ste_rate_error_m2ps3, self.seb_rate_error_m2ps3 = ste_err, seb_err
        return pitch, thr
