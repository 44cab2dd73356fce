"""The load factor of a planned path: a turn's bank and a pull-up limited together.

A point mass flying at airspeed V with its thrust along the velocity needs a lift L whose
load factor n = L / (m g) is the acceleration normal to the velocity, less gravity's normal
component, over g (Stevens, Lewis and Johnson, "Aircraft Control and Simulation", 3rd ed.,
section 2.5; Beard and McLain, "Small Unmanned Aircraft", section 9.2 for the coordinated
turn). Along a path of flight-path angle gamma, horizontal curvature k_h (per metre of ground
track) and curvature k_v in the vertical plane (d gamma per metre flown):

    n_lat  = V^2 cos^2(gamma) k_h / g            (the turn, horizontal, normal to the velocity)
    n_vert = cos(gamma) + V^2 k_v / g            (the pull-up, in the vertical plane)
    n      = sqrt(n_lat^2 + n_vert^2)            (eq. 1)

A level coordinated turn of radius R gives n = sqrt(1 + (V^2 / (g R))^2) = 1 / cos(phi); a
pull-up of radius R_v from level flight n = 1 + V^2 / (g R_v). The JSBSim X8 (aircraft/x8)
reads eq. 1's figure for its own lift within 1 % in steady turns (1.229 against 1.236 g on a
40.6 m circle): its extra bank (39 deg, not 36) comes from sideslip, not from more lift.

The planner rounds every change of flight-path angle to one pull-up radius
(`planner.curves.lift.round_profile`) and turns at least on the turn radius R, so a pull-up
taken in the tightest turn is the worst case of eq. 1 at gamma = 0 (cos gamma <= 1 only lowers
both terms). `pull_up_radius_within_load_m` is the smallest pull-up radius for which that worst
case stays within a load-factor limit:

    (1 + V^2 / (g R_v))^2 + (V^2 / (g R))^2 <= n_max^2
    R_v >= V^2 / (g (sqrt(n_max^2 - (V^2 / (g R))^2) - 1))          (eq. 2)

The stall speed grows with the square root of the load factor, V_s(n) = V_s sqrt(n);
`stall_margin` is V / V_s(n_max), the airspeed's margin over the stall at that load.

Units: metres, seconds, m/s, radians; load factors in g.
"""

from __future__ import annotations

import math

from planner.constants import G_MPS2

__all__ = ["pull_up_radius_within_load_m", "stall_margin", "turn_load_g"]


def turn_load_g(airspeed_mps: float, radius_m: float) -> float:
    """The horizontal part of the load factor of a level turn of `radius_m`: V^2 / (g R)."""
    return airspeed_mps * airspeed_mps / (G_MPS2 * radius_m)


def pull_up_radius_within_load_m(
    airspeed_mps: float, turn_radius_m: float, load_factor_max: float
) -> float:
    """The smallest pull-up radius whose pull-up, taken in a level turn of `turn_radius_m`,
    keeps the load factor within `load_factor_max` (eq. 2). ValueError when the turn alone
    reaches the limit (no pull-up fits)."""
    lat = turn_load_g(airspeed_mps, turn_radius_m)
    head = load_factor_max * load_factor_max - lat * lat
    if head <= 1.0:
        raise ValueError(
            f"a level turn of {turn_radius_m:g} m at {airspeed_mps:g} m/s already needs "
            f"{math.hypot(1.0, lat):.3g} g, at or above the load-factor limit {load_factor_max:g}"
        )
    return airspeed_mps * airspeed_mps / (G_MPS2 * (math.sqrt(head) - 1.0))


def stall_margin(airspeed_mps: float, stall_speed_mps: float, load_factor: float) -> float:
    """V / (V_s sqrt(n)): how far the airspeed is above the stall speed at that load."""
    return airspeed_mps / (stall_speed_mps * math.sqrt(load_factor))
