"""The boundary between the autopilot and whatever flies: aircraft state and control surfaces.

Frames: ENU metres (x east, y north, z up above the flat ground at z = 0), yaw counter-clockwise
from +x (east), roll positive right wing down, pitch positive nose up. Body rates p, q, r about
the body x (forward), y (right), z (down) axes, as in aviation. Velocities are ground-relative
ENU; `airspeed_mps` is true airspeed.

Control surfaces are normalised as JSBSim's `fcs/*-cmd-norm` are: aileron in [-1, 1] (positive
rolls right), elevator in [-1, 1] (positive is trailing edge down: nose down), rudder in [-1, 1]
(positive yaws left, JSBSim's convention), throttle in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Protocol


@dataclass(frozen=True)
class AircraftState:
    t_s: float
    x_m: float
    y_m: float
    z_m: float
    vx_mps: float
    vy_mps: float
    vz_mps: float
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    p_radps: float
    q_radps: float
    r_radps: float
    airspeed_mps: float
    alpha_rad: float = 0.0
    beta_rad: float = 0.0
    lat_deg: float = 0.0
    lon_deg: float = 0.0
    alt_agl_m: float = 0.0


@dataclass(frozen=True)
class Controls:
    aileron_norm: float = 0.0
    elevator_norm: float = 0.0
    rudder_norm: float = 0.0
    throttle_norm: float = 0.0


STATE_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(AircraftState))
_new = object.__new__


def new_state() -> AircraftState:
    """An empty `AircraftState` whose fields the caller sets at once, in `STATE_FIELDS` order,
    with ``st.__dict__.update(t_s=..., ..., alt_agl_m=...)`` (every field): equal to the one
    the constructor builds, in a third of the time (a frozen dataclass's `__init__` sets each
    of the 19 fields through `object.__setattr__`, a cost paid at every plant step; the
    values go into the instance's `__dict__`, which is where that constructor puts them)."""
    return _new(AircraftState)


def controls_of(
    aileron_norm: float, elevator_norm: float, rudder_norm: float, throttle_norm: float
) -> Controls:
    """`Controls(aileron_norm, elevator_norm, rudder_norm, throttle_norm)`, built without the
    frozen dataclass's per-field `object.__setattr__` (the autopilots' per-step call)."""
    c = _new(Controls)
    c.__dict__.update(
        aileron_norm=aileron_norm,
        elevator_norm=elevator_norm,
        rudder_norm=rudder_norm,
        throttle_norm=throttle_norm,
    )
    return c


class Plant(Protocol):
    """Something that flies: JSBSim (sim.flight.jsbsim_plant) or a point mass in tests."""

    dt_s: float

    def reset(
        self, x_m: float, y_m: float, z_m: float, yaw_rad: float, airspeed_mps: float
    ) -> AircraftState:
        """Start trimmed in level flight at this pose and airspeed."""
        ...

    def step(self, controls: Controls, n_steps: int = 1) -> AircraftState:
        """Hold `controls` for n_steps of dt_s and return the new state."""
        ...
