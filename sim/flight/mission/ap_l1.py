"""ArduPlane's L1 navigation law (AP_L1_Control), re-implemented from its documentation.

Followed: ArduPilot's AP_L1_Control library as published (its parameter documentation and the
behaviour of `update_waypoint`, `update_loiter` and `turn_distance` in ArduPlane 4.5), which
builds on Park, Deyst and How, "A new nonlinear guidance logic for trajectory tracking", AIAA
GNC 2004-4900, eq. (1): a = K V^2 / L1 sin(Nu). Written here in the project's ENU frame (x east,
y north), with every angle and acceleration positive to the RIGHT as ArduPilot's are (a right
turn is a positive lateral acceleration and a positive bank).

Waypoint leg A -> B (`update_waypoint`):
- L1 = damping * period * V_g / pi, K = 4 damping^2, V_g the ground speed (floored at 0.1 m/s).
- Behind A: when the aircraft is farther than L1 from A and behind a +-135 degree arc centred
  on A (along-track / distance to A < -0.7071), it flies to A: Nu is the angle from the ground
  velocity to the line from the aircraft to A.
- Past B: when the along-track distance exceeds |AB| + 3 s of ground speed, it flies to B.
- Otherwise along the line: Nu = Nu1 + Nu2 with Nu2 the angle from the ground velocity to the
  track and sin(Nu1) = xtrack_left / L1 (left of the track: turn right), limited to +-0.7071:
  the 45 degree capture angle. A cross-track integrator adds NAVL1_XTRACK_I * Nu1 * dt to Nu1
  while |Nu1| < 5 degrees (clamped to +-0.1 rad, reset when the gain is zero).
- Indecision guard: when |Nu| and the previous |Nu| exceed 0.9 pi with opposite signs while
  the bearing to B is more than 120 degrees off the heading, the previous Nu is kept.
- Nu is limited to +-pi/2; a = K V_g^2 / L1 sin(Nu).

Loiter about a centre with a radius and a direction (+1 clockwise, -1 counter-clockwise,
`update_loiter`): the capture law a_cap = K V_g^2 / L1 sin(Nu) towards the centre, and the
circle law a_circ = dir * (Kx e + Kv e_dot + V_t^2 / max(R/2, R + e)) with omega = 2 pi / period,
Kx = omega^2, Kv = 2 damping omega, e the radial distance outside the circle, V_t the tangential
speed in the loiter direction (a PD term that would turn the wrong way while flying away and
backwards is clamped at zero); capture is flown while outside the circle and its demand is
below the circle's in the loiter direction.

`turn_distance(wp_radius, turn_angle)`: min(wp_radius, L1) for turns of 90 degrees or more,
scaled linearly with the turn angle below (straight-ahead waypoints are not reached early).
Bank: atan(a / g) (ArduPilot also scales by cos(pitch); the roll limit clips it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.constants import G_MPS2

CAPTURE_SIN = math.sqrt(0.5)  # sin(45 deg): the track capture angle limit
BEHIND_COS = -math.sqrt(0.5)  # cos(135 deg): "behind A"
PAST_B_S = 3.0  # seconds of ground speed beyond B before flying back to B
XTRACK_I_BAND_RAD = math.radians(5.0)
XTRACK_I_MAX_RAD = 0.1
INDECISION_RAD = 0.9 * math.pi
INDECISION_BEARING_RAD = math.radians(120.0)


def _cross(ax: float, ay: float, bx: float, by: float) -> float:
    """z of a x b: positive when b is counter-clockwise (left) of a."""
    return ax * by - ay * bx


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class L1Gains:
    """period_s [s], damping [-], xtrack_i_gain [1/s]: NAVL1_PERIOD, NAVL1_DAMPING,
    NAVL1_XTRACK_I."""

    period_s: float = 20.0
    damping: float = 0.75
    xtrack_i_gain: float = 0.02

    def __post_init__(self) -> None:
        if not (self.period_s > 0.0 and self.damping > 0.0 and self.xtrack_i_gain >= 0.0):
            raise ValueError("L1Gains period_s and damping must be positive, xtrack_i >= 0")


class ApL1:
    """The law's state (the integrator, the previous Nu) and its outputs of the last update:
    `lat_accel_right_mps2`, `l1_dist_m`, `xtrack_left_m` (+ left of the track, or outside the
    loiter circle), `nu_rad`, `on_circle` (loiter: on the circle rather than capturing)."""

    def __init__(self, gains: L1Gains) -> None:
        self.gains = gains
        self.xtrack_i_rad = 0.0
        self.last_nu_rad = 0.0
        self.lat_accel_right_mps2 = 0.0
        self.l1_dist_m = 0.0
        self.xtrack_left_m = 0.0
        self.nu_rad = 0.0
        self.on_circle = False

    @property
    def k_l1(self) -> float:
        return 4.0 * self.gains.damping**2

    def l1_distance_m(self, groundspeed_mps: float) -> float:
        """L1 = damping * period * V_g / pi."""
        return self.gains.damping * self.gains.period_s * groundspeed_mps / math.pi

    def turn_distance_m(self, wp_radius_m: float, turn_angle_deg: float | None = None) -> float:
        """Distance from a waypoint at which it counts as reached: min(WP_RADIUS, L1), scaled
        by |turn angle| / 90 below 90 degrees."""
        d90 = min(wp_radius_m, self.l1_dist_m)
        if turn_angle_deg is None:
            return d90
        a = abs(turn_angle_deg)
        return d90 if a >= 90.0 else d90 * a / 90.0

    def _velocity(self, vx_mps: float, vy_mps: float, yaw_rad: float) -> tuple[float, float, float]:
        v = math.hypot(vx_mps, vy_mps)
        if v < 0.1:  # no usable ground velocity: a small one along the heading
            return 0.1 * math.cos(yaw_rad), 0.1 * math.sin(yaw_rad), 0.1
        return vx_mps, vy_mps, v

    def _guard(self, nu: float, bearing_to_target_rad: float, yaw_rad: float) -> float:
        """Keep the previous decision when pointing away and Nu flips sign near +-pi."""
        if (
            abs(nu) > INDECISION_RAD
            and abs(self.last_nu_rad) > INDECISION_RAD
            and abs(_wrap_pi(bearing_to_target_rad - yaw_rad)) > INDECISION_BEARING_RAD
            and nu * self.last_nu_rad < 0.0
        ):
            nu = self.last_nu_rad
        self.last_nu_rad = nu
        return nu

    def update_waypoint(
        self,
        dt_s: float,
        a_xy: tuple[float, float],
        b_xy: tuple[float, float],
        x_m: float,
        y_m: float,
        vx_mps: float,
        vy_mps: float,
        yaw_rad: float,
    ) -> float:
        """Track the leg from `a_xy` to `b_xy`; returns the lateral acceleration (+ right)."""
        vx, vy, v = self._velocity(vx_mps, vy_mps, yaw_rad)
        l1 = self.l1_distance_m(v)
        self.l1_dist_m = l1
        abx, aby = b_xy[0] - a_xy[0], b_xy[1] - a_xy[1]
        ab_len = math.hypot(abx, aby)
        if ab_len < 1e-6:
            abx, aby = b_xy[0] - x_m, b_xy[1] - y_m
            if math.hypot(abx, aby) < 1e-6:
                abx, aby = math.cos(yaw_rad), math.sin(yaw_rad)
        n = math.hypot(abx, aby)
        ex, ey = abx / n, aby / n
        rx, ry = x_m - a_xy[0], y_m - a_xy[1]  # A to the aircraft
        self.xtrack_left_m = _cross(ex, ey, rx, ry)
        dist_a = math.hypot(rx, ry)
        along = rx * ex + ry * ey
        if dist_a > l1 and along / max(dist_a, 1.0) < BEHIND_COS:
            nu = self._nu_to_point(vx, vy, -rx, -ry)  # fly to A
        elif along > ab_len + v * PAST_B_S:
            nu = self._nu_to_point(vx, vy, b_xy[0] - x_m, b_xy[1] - y_m)  # back to B
        else:
            nu2 = math.atan2(_cross(vx, vy, ex, ey), vx * ex + vy * ey)
            nu2 = -nu2  # + right: the track clockwise of the velocity
            s1 = max(-CAPTURE_SIN, min(CAPTURE_SIN, self.xtrack_left_m / max(l1, 0.1)))
            nu1 = math.asin(s1)
            if self.gains.xtrack_i_gain <= 0.0:
                self.xtrack_i_rad = 0.0
            elif abs(nu1) < XTRACK_I_BAND_RAD:
                self.xtrack_i_rad += nu1 * self.gains.xtrack_i_gain * dt_s
                self.xtrack_i_rad = max(-XTRACK_I_MAX_RAD, min(XTRACK_I_MAX_RAD, self.xtrack_i_rad))
            nu = nu1 + self.xtrack_i_rad + nu2
        bearing_b = math.atan2(b_xy[1] - y_m, b_xy[0] - x_m)
        nu = self._guard(nu, bearing_b, yaw_rad)
        nu = max(-math.pi / 2.0, min(math.pi / 2.0, nu))
        self.nu_rad = nu
        self.on_circle = False
        self.lat_accel_right_mps2 = self.k_l1 * v * v / l1 * math.sin(nu)
        return self.lat_accel_right_mps2

    @staticmethod
    def _nu_to_point(vx: float, vy: float, dx: float, dy: float) -> float:
        """The angle (+ right) from the ground velocity to the direction (dx, dy)."""
        return -math.atan2(_cross(vx, vy, dx, dy), vx * dx + vy * dy)

    def update_loiter(
        self,
        center_xy: tuple[float, float],
        radius_m: float,
        direction: int,
        x_m: float,
        y_m: float,
        vx_mps: float,
        vy_mps: float,
        yaw_rad: float,
    ) -> float:
        """Loiter about `center_xy` at `radius_m` (> 0), `direction` +1 clockwise, -1
        counter-clockwise; returns the lateral acceleration (+ right)."""
        if direction not in (1, -1):
            raise ValueError(f"loiter direction must be +1 or -1, got {direction}")
        g = self.gains
        omega = 2.0 * math.pi / g.period_s
        kx, kv = omega * omega, 2.0 * g.damping * omega
        vx, vy = vx_mps, vy_mps
        v = max(math.hypot(vx, vy), 1.0)
        l1 = self.l1_distance_m(v)
        self.l1_dist_m = l1
        rx, ry = x_m - center_xy[0], y_m - center_xy[1]
        r = math.hypot(rx, ry)
        if r > 0.1:
            ux, uy = rx / r, ry / r
        elif math.hypot(vx, vy) >= 0.1:
            ux, uy = vx / math.hypot(vx, vy), vy / math.hypot(vx, vy)
        else:
            ux, uy = math.cos(yaw_rad), math.sin(yaw_rad)
        # clockwise-positive tangential speed (ArduPilot's A_air_unit % V in NED): in ENU the
        # clockwise tangent at u is (u_y, -u_x)
        v_tan_cw = vx * uy - vy * ux
        v_in = -(vx * ux + vy * uy)  # radial speed towards the centre
        nu = math.atan2(v_tan_cw, v_in)
        nu = self._guard(nu, math.atan2(-ry, -rx), yaw_rad)
        nu = max(-math.pi / 2.0, min(math.pi / 2.0, nu))
        a_cap = self.k_l1 * v * v / l1 * math.sin(nu)
        err = r - radius_m
        self.xtrack_left_m = err
        a_pd = err * kx + (-v_in) * kv
        v_t = v_tan_cw * direction
        if v_in < 0.0 and v_t < 0.0:
            a_pd = max(a_pd, 0.0)
        a_ctr = v_t * v_t / max(0.5 * radius_m, radius_m + err)
        a_circ = direction * (a_pd + a_ctr)
        if err > 0.0 and direction * a_cap < direction * a_circ:
            self.lat_accel_right_mps2 = a_cap
            self.on_circle = False
            self.nu_rad = nu
        else:
            self.lat_accel_right_mps2 = a_circ
            self.on_circle = True
            self.nu_rad = 0.0
        return self.lat_accel_right_mps2


def bank_for_accel_rad(lat_accel_right_mps2: float, roll_limit_rad: float) -> float:
    """ArduPlane's navigation roll: atan(a / g) (+ right wing down), within the roll limit."""
    phi = math.atan(lat_accel_right_mps2 / G_MPS2)
    return max(-roll_limit_rad, min(roll_limit_rad, phi))
