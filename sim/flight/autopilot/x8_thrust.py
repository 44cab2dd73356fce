"""The JSBSim X8's measured throttle map (`sim.flight.autopilot.throttle_map.ThrottleMap`).

Steady climb rate [m/s] at each throttle (0 to 1 by 0.05) and airspeed (14 to 24 m/s), measured
on aircraft/x8 (its brushless motor, `engine/x8_motor.xml`, braking the 14 in propeller,
`engine/x8_prop14.xml`): straight flight from trim at 400 m, the airspeed held on the elevator,
the climb rate averaged over 12 to 20 s (the figures of tests/sim/flight/test_x8_model.py
`test_throttle_map_matches_the_model` re-measures a few). The steepest descent is not at zero
throttle (1.64 m/s at 17 m/s, the propeller braked nearly to a stop) but at 0.35 (2.81 m/s, the
propeller driven slower than it would windmill); it moves up with the airspeed (0.45 at 24 m/s).
"""

from __future__ import annotations

from sim.flight.autopilot.throttle_map import ThrottleMap

AIRSPEEDS_MPS = (14.0, 15.0, 16.0, 17.0, 18.0, 19.0, 20.0, 22.0, 24.0)
THROTTLES_NORM = tuple(round(0.05 * k, 2) for k in range(21))
# fmt: off
CLIMB_MPS = (  # one row per airspeed, one column per throttle
    (-1.18, -1.21, -1.28, -1.40, -1.57, -1.80, -1.78, -1.45, -1.04, -0.52, 0.10,
     0.80, 1.58, 2.43, 3.35, 4.35, 5.41, 6.54, 7.73, 8.98, 10.30),
    (-1.30, -1.33, -1.40, -1.53, -1.72, -1.96, -2.16, -1.84, -1.41, -0.89, -0.26,
     0.46, 1.28, 2.17, 3.15, 4.18, 5.30, 6.49, 7.74, 9.06, 10.44),
    (-1.46, -1.48, -1.56, -1.70, -1.90, -2.16, -2.49, -2.29, -1.86, -1.33, -0.70,
     0.05, 0.89, 1.83, 2.84, 3.94, 5.09, 6.34, 7.66, 9.04, 10.49),
    (-1.64, -1.67, -1.75, -1.90, -2.11, -2.39, -2.74, -2.81, -2.38, -1.84, -1.20,
     -0.44, 0.43, 1.39, 2.45, 3.59, 4.81, 6.09, 7.47, 8.92, 10.44),
    (-1.85, -1.88, -1.97, -2.13, -2.35, -2.65, -3.02, -3.40, -2.98, -2.43, -1.77,
     -1.01, -0.12, 0.88, 1.97, 3.15, 4.42, 5.78, 7.19, 8.69, 10.28),
    (-2.09, -2.12, -2.22, -2.39, -2.63, -2.94, -3.33, -3.79, -3.64, -3.09, -2.42,
     -1.64, -0.75, 0.27, 1.39, 2.62, 3.94, 5.34, 6.82, 8.37, 10.01),
    (-2.37, -2.40, -2.51, -2.68, -2.93, -3.26, -3.67, -4.17, -4.38, -3.84, -3.16,
     -2.37, -1.46, -0.43, 0.73, 1.98, 3.35, 4.80, 6.34, 7.96, 9.65),
    (-3.04, -3.07, -3.18, -3.38, -3.66, -4.02, -4.47, -5.02, -5.65, -5.58, -4.90,
     -4.07, -3.14, -2.08, -0.89, 0.43, 1.87, 3.40, 5.06, 6.79, 8.61),
    (-3.85, -3.89, -4.02, -4.23, -4.53, -4.93, -5.43, -6.02, -6.73, -7.50, -7.00,
     -6.17, -5.20, -4.10, -2.87, -1.53, -0.04, 1.59, 3.31, 5.15, 7.10),
)
# fmt: on

X8_THROTTLE_MAP = ThrottleMap(THROTTLES_NORM, AIRSPEEDS_MPS, CLIMB_MPS)
