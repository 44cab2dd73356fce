"""A measured throttle map: the steady climb rate at each throttle and airspeed, and its inverse.

TECS's throttle feed-forward turns the demanded specific total energy rate STE_rate_dem into a
throttle (Lambregts 1983; PX4's `TECS::_calcThrottleControlSteady` and ArduPilot's AP_TECS use a
straight line between the idle sink and the full-throttle climb at cruise speed, TECS_SINK_MIN
and TECS_CLMB_MAX). At a steady airspeed V the energy rate is g h_dot, so a table of the steady
climb rate h_dot(throttle, V), flown at a held airspeed, gives the throttle for an energy rate
directly: `ThrottleMap.throttle_for(ste_rate / g, V)`.

A table is needed where the line is wrong. A fixed-pitch propeller on a motor that brakes it
(a brushless motor on a low-resistance winding, M. Drela 2007, "First-Order DC Electric Motor
Model") has the most drag not at zero throttle but where the motor turns the propeller slower
than it would windmill: the propeller's thrust is then the most negative (advance ratio past
zero thrust). Below that throttle, less throttle means less drag; the energy rate is not
monotone in the throttle and a feedback on it changes sign. `floor_norm(V)` is that throttle
(the one of the steepest steady descent at V); the map is inverted on the monotone branch above
it, and TECS never commands below it (`TECSParams.throttle_map`).

Between the measured airspeeds the throttle (and the floor) is interpolated linearly; outside
them the end rows hold. Units SI.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field
from itertools import pairwise


@dataclass(frozen=True)
class ThrottleMap:
    """throttles_norm: increasing throttle grid [0..1]; airspeeds_mps: increasing airspeeds
    [m/s]; climb_mps: one row per airspeed, the steady climb rate [m/s] (+ up) at each throttle
    of the grid with that airspeed held (e.g. on the elevator)."""

    throttles_norm: tuple[float, ...]
    airspeeds_mps: tuple[float, ...]
    climb_mps: tuple[tuple[float, ...], ...]
    # per airspeed row: (throttles, climb rates) from the steepest descent up
    _branches: tuple = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self) -> None:
        t, v = self.throttles_norm, self.airspeeds_mps
        if len(t) < 2 or any(b <= a for a, b in pairwise(t)):
            raise ValueError("ThrottleMap throttles_norm must be increasing, at least two")
        if not v or any(b <= a for a, b in pairwise(v)):
            raise ValueError("ThrottleMap airspeeds_mps must be increasing, at least one")
        if len(self.climb_mps) != len(v) or any(len(r) != len(t) for r in self.climb_mps):
            raise ValueError(
                "ThrottleMap climb_mps must have one row per airspeed, one per throttle"
            )
        branches = []
        for row in self.climb_mps:
            lo = min(range(len(row)), key=row.__getitem__)  # the steepest descent
            if any(b <= a for a, b in pairwise(row[lo:])):
                raise ValueError("ThrottleMap climb_mps must increase above each row's minimum")
            branches.append((t[lo:], row[lo:]))
        object.__setattr__(self, "_branches", tuple(branches))

    def _row_weights(self, airspeed_mps: float) -> tuple[int, int, float]:
        v = self.airspeeds_mps
        if airspeed_mps <= v[0]:
            return 0, 0, 0.0
        if airspeed_mps >= v[-1]:
            return len(v) - 1, len(v) - 1, 0.0
        i = bisect_right(v, airspeed_mps) - 1
        return i, i + 1, (airspeed_mps - v[i]) / (v[i + 1] - v[i])

    def floor_norm(self, airspeed_mps: float) -> float:
        """The throttle of the steepest steady descent at this airspeed (the branch's start)."""
        i, j, w = self._row_weights(airspeed_mps)
        b = self._branches
        return (1.0 - w) * b[i][0][0] + w * b[j][0][0]

    def sink_max_mps(self, airspeed_mps: float) -> float:
        """The steepest steady descent rate at this airspeed [m/s] (positive)."""
        i, j, w = self._row_weights(airspeed_mps)
        b = self._branches
        return -((1.0 - w) * b[i][1][0] + w * b[j][1][0])

    def throttle_for(self, climb_mps: float, airspeed_mps: float) -> float:
        """The throttle of a steady climb (+) or descent (-) at this airspeed, on the monotone
        branch: clamped to the floor below the steepest descent, to the grid's top above the
        fastest climb."""
        i, j, w = self._row_weights(airspeed_mps)
        b = self._branches
        thr_i = _inverse(b[i], climb_mps)
        return thr_i if w == 0.0 else (1.0 - w) * thr_i + w * _inverse(b[j], climb_mps)

    def throttle_and_floor(self, climb_mps: float, airspeed_mps: float) -> tuple[float, float]:
        """(`throttle_for`, `floor_norm`) at this airspeed, the row weights found once (TECS's
        per-step call)."""
        i, j, w = self._row_weights(airspeed_mps)
        b = self._branches
        thr_i = _inverse(b[i], climb_mps)
        thr = thr_i if w == 0.0 else (1.0 - w) * thr_i + w * _inverse(b[j], climb_mps)
        return thr, (1.0 - w) * b[i][0][0] + w * b[j][0][0]


def _inverse(branch: tuple[tuple[float, ...], tuple[float, ...]], climb_mps: float) -> float:
    ts, hs = branch
    if climb_mps <= hs[0]:
        return ts[0]
    if climb_mps >= hs[-1]:
        return ts[-1]
    k = bisect_right(hs, climb_mps) - 1
    return ts[k] + (climb_mps - hs[k]) * (ts[k + 1] - ts[k]) / (hs[k + 1] - hs[k])
