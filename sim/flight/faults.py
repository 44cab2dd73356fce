"""Faults in flight, injected at the boundary between the plant and the autopilot.

`FaultyPlant` wraps any `sim.flight.plant.Plant` (a Plant-protocol decorator) and injects the
faults of a
scenario's `faults:` section (`FaultSpec`, read by `sim.scenario`, documented in
scenarios/README.md):

- GPS: horizontal and vertical position noise, ground-velocity noise, each a first-order
  Gauss-Markov process n_{k+1} = a n_k + sqrt(1 - a^2) sigma e_k, a = exp(-dt / tau)
  (white noise when tau = 0), with e_k standard normal from a seeded numpy Generator;
- airspeed: a constant bias plus white noise on the airspeed sensor;
- gust: the discrete "1 - cosine" gust of MIL-F-8785C (section 3.7.4),
  v(t) = V / 2 (1 - cos(2 pi (t - t0) / d)) for t0 <= t <= t0 + d, added to the steady wind
  through the wrapped plant's `set_wind` (JSBSim's `atmosphere/wind-*-fps`);
- motor: the throttle forced to 0 from a time on (the motor stops; the aircraft glides).

Sensor faults change only what the autopilot sees: `FaultyPlant.sense(state)` returns the
measured state, and `sim.flight.loop.fly` gives that to the autopilot while it logs, and judges the
end of the flight by, the true state the plant returns. Randomness comes only from
`numpy.random.default_rng(seed)`: the same scenario and seed give the same flight.

`wind_turn_check` is the check done before a flight: downwind, at ground speed V + W, a ground
circle of radius R needs the bank phi = atan((V + W)^2 / (g R)) (a coordinated turn; e.g.
Beard and McLain 2012, eq. 9.14 with the ground speed). The X8 flying wing turns with sideslip
and needs 5 to 7 % more bank than that in still air (aircraft/x8/limits.yaml: 39 deg turning
right and 38.3 left, not 36.4, on a 40 m circle); the check multiplies by
`SIDESLIP_BANK_FACTOR` = 1.2 to be conservative and
compares with the airframe's bank limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from planner.constants import G_MPS2
from sim.flight.plant import AircraftState, Controls, Plant

__all__ = [
    "SIDESLIP_BANK_FACTOR",
    "AirspeedFault",
    "FaultSpec",
    "FaultyPlant",
    "GpsFault",
    "GustFault",
    "MotorFault",
    "WindTurnCheck",
    "wind_turn_check",
]

SIDESLIP_BANK_FACTOR = 1.2


@dataclass(frozen=True)
class GpsFault:
    """Position and velocity noise (standard deviations) and their correlation time."""

    noise_m: float = 0.0
    vertical_noise_m: float = 0.0
    velocity_noise_mps: float = 0.0
    correlation_s: float = 0.0


@dataclass(frozen=True)
class AirspeedFault:
    bias_mps: float = 0.0
    noise_mps: float = 0.0


@dataclass(frozen=True)
class GustFault:
    """A 1 - cosine gust of peak `speed_mps` from `from_rad` (meteorological), plus `up_mps`."""

    at_s: float
    duration_s: float
    speed_mps: float
    from_rad: float = math.radians(270.0)
    up_mps: float = 0.0

    def wind_at(self, t_s: float) -> tuple[float, float, float]:
        """Gust velocity of the air (east, north, up) at flight time t_s."""
        u = (t_s - self.at_s) / self.duration_s
        if not 0.0 <= u <= 1.0:
            return 0.0, 0.0, 0.0
        f = 0.5 * (1.0 - math.cos(2.0 * math.pi * u))
        v = f * self.speed_mps
        return -v * math.sin(self.from_rad), -v * math.cos(self.from_rad), f * self.up_mps


@dataclass(frozen=True)
class MotorFault:
    fails_at_s: float


@dataclass(frozen=True)
class FaultSpec:
    """The faults of one scenario; every part None means no fault of that kind."""

    gps: GpsFault | None = None
    airspeed: AirspeedFault | None = None
    gust: GustFault | None = None
    motor: MotorFault | None = None

    @property
    def active(self) -> bool:
        return any(f is not None for f in (self.gps, self.airspeed, self.gust, self.motor))

    def describe(self) -> str:
        """One line naming each fault."""
        parts = []
        if self.gps is not None:
            g = self.gps
            parts.append(
                f"GPS noise {g.noise_m:g} m (vertical {g.vertical_noise_m:g} m, velocity "
                f"{g.velocity_noise_mps:g} m/s, tau {g.correlation_s:g} s)"
            )
        if self.airspeed is not None:
            a = self.airspeed
            parts.append(f"airspeed bias {a.bias_mps:+g} m/s (noise {a.noise_mps:g} m/s)")
        if self.gust is not None:
            u = self.gust
            parts.append(
                f"1-cos gust {u.speed_mps:g} m/s from {math.degrees(u.from_rad):g} deg at "
                f"{u.at_s:g} s for {u.duration_s:g} s"
            )
        if self.motor is not None:
            parts.append(f"motor fails at {self.motor.fails_at_s:g} s")
        return "; ".join(parts) if parts else "none"


@dataclass
class _Noise:
    """A vector Gauss-Markov process (white when tau = 0)."""

    sigma: np.ndarray
    tau_s: float
    value: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.value = np.zeros_like(self.sigma)

    def start(self, rng: np.random.Generator) -> None:
        self.value = self.sigma * rng.standard_normal(self.sigma.shape)

    def step(self, rng: np.random.Generator, dt_s: float) -> np.ndarray:
        e = self.sigma * rng.standard_normal(self.sigma.shape)
        if self.tau_s <= 0.0:
            self.value = e
        else:
            a = math.exp(-dt_s / self.tau_s)
            self.value = a * self.value + math.sqrt(1.0 - a * a) * e
        return self.value


class FaultyPlant:
    """A `Plant` that injects `faults` into `plant` (see the module docstring).

    `base_wind_enu_mps` is the steady wind the gust is added to (the scenario's wind; the
    wrapped plant must offer `set_wind(east, north, up)` for a gust). `sense(state)` is what
    the autopilot's sensors read. Other attributes (`crashed`, `set_turbulence`, ...) are the
    wrapped plant's.
    """

    def __init__(
        self,
        plant: Plant,
        faults: FaultSpec,
        *,
        seed: int,
        base_wind_enu_mps: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None:
        if faults.gust is not None and not hasattr(plant, "set_wind"):
            raise ValueError("a gust needs a plant with set_wind(east, north, up)")
        self._plant = plant
        self.faults = faults
        self.seed = int(seed)
        self._base = tuple(float(v) for v in base_wind_enu_mps)
        self._rng = np.random.default_rng([self.seed, 0xFA17])
        g = faults.gps or GpsFault()
        self._pos = _Noise(np.array([g.noise_m, g.noise_m, g.vertical_noise_m]), g.correlation_s)
        self._vel = _Noise(np.full(3, g.velocity_noise_mps), g.correlation_s)
        self._t_last: float | None = None
        self._t0_s = 0.0
        self._t_s = 0.0
        self._gusting = False
        self.motor_failed = False

    @property
    def dt_s(self) -> float:
        return self._plant.dt_s

    def __getattr__(self, name: str):
        # only reached for attributes FaultyPlant lacks: crashed, set_turbulence, state, ...
        return getattr(self._plant, name)

    def set_wind(self, east_mps: float, north_mps: float, up_mps: float = 0.0) -> None:
        self._base = (float(east_mps), float(north_mps), float(up_mps))
        self._plant.set_wind(east_mps, north_mps, up_mps)  # type: ignore[attr-defined]

    def reset(
        self, x_m: float, y_m: float, z_m: float, yaw_rad: float, airspeed_mps: float
    ) -> AircraftState:
        self._rng = np.random.default_rng([self.seed, 0xFA17])
        if self.faults.gust is not None:
            self._plant.set_wind(*self._base)  # type: ignore[attr-defined]
        state = self._plant.reset(x_m, y_m, z_m, yaw_rad, airspeed_mps)
        self._t0_s = state.t_s
        self._t_s = 0.0
        self._pos.start(self._rng)
        self._vel.start(self._rng)
        self._t_last = None
        self._gusting = False
        self.motor_failed = False
        return state

    def step(self, controls: Controls, n_steps: int = 1) -> AircraftState:
        if self._inject():
            controls = replace(controls, throttle_norm=0.0)
        return self._stepped(self._plant.step(controls, n_steps))

    def step_attitude(
        self,
        bank_cmd_rad: float,
        pitch_cmd_rad: float,
        throttle_norm: float,
        airspeed_mps: float,
        n_steps: int = 1,
    ) -> AircraftState:
        """`step` for a plant that flies the attitude loops itself (the same faults)."""
        if self._inject():
            throttle_norm = 0.0
        state = self._plant.step_attitude(  # type: ignore[attr-defined]
            bank_cmd_rad, pitch_cmd_rad, throttle_norm, airspeed_mps, n_steps
        )
        return self._stepped(state)

    def _inject(self) -> bool:
        """The motor and gust faults of this step; True when the motor gives no thrust."""
        t = self._t_s  # flight time of the state the controls were computed from
        m = self.faults.motor
        if m is not None and t >= m.fails_at_s:
            self.motor_failed = True
        u = self.faults.gust
        if u is not None:
            ge, gn, gu = u.wind_at(t)
            gusting = (ge, gn, gu) != (0.0, 0.0, 0.0)
            if gusting or self._gusting:
                b = self._base
                self._plant.set_wind(b[0] + ge, b[1] + gn, b[2] + gu)  # type: ignore[attr-defined]
            self._gusting = gusting
        return self.motor_failed

    def _stepped(self, state: AircraftState) -> AircraftState:
        self._t_s = state.t_s - self._t0_s
        return state

    def sense(self, state: AircraftState) -> AircraftState:
        """The state as the sensors read it (GPS and airspeed faults); `state` is the truth."""
        f = self.faults
        if f.gps is None and f.airspeed is None:
            return state
        dt = self.dt_s if self._t_last is None else max(state.t_s - self._t_last, 0.0)
        self._t_last = state.t_s
        out = state
        if f.gps is not None:
            p = self._pos.step(self._rng, dt)
            v = self._vel.step(self._rng, dt)
            out = replace(
                out,
                x_m=out.x_m + float(p[0]),
                y_m=out.y_m + float(p[1]),
                z_m=out.z_m + float(p[2]),
                vx_mps=out.vx_mps + float(v[0]),
                vy_mps=out.vy_mps + float(v[1]),
                vz_mps=out.vz_mps + float(v[2]),
            )
        if f.airspeed is not None:
            a = f.airspeed
            noise = a.noise_mps * float(self._rng.standard_normal()) if a.noise_mps > 0 else 0.0
            out = replace(out, airspeed_mps=max(out.airspeed_mps + a.bias_mps + noise, 0.0))
        return out


@dataclass(frozen=True)
class WindTurnCheck:
    """Bank a downwind turn of the plan needs, against the airframe's limit."""

    wind_mps: float
    groundspeed_mps: float
    bank_coordinated_rad: float
    bank_needed_rad: float
    bank_max_rad: float

    @property
    def ok(self) -> bool:
        return self.bank_needed_rad <= self.bank_max_rad

    def message(self) -> str:
        return (
            f"a {self.wind_mps:g} m/s wind is too strong for the plan's turns: downwind, at "
            f"{self.groundspeed_mps:.1f} m/s ground speed, they need about "
            f"{math.degrees(self.bank_needed_rad):.0f} deg of bank "
            f"({math.degrees(self.bank_coordinated_rad):.0f} deg coordinated, x "
            f"{SIDESLIP_BANK_FACTOR:g} for sideslip), more than bank_max "
            f"{math.degrees(self.bank_max_rad):.0f} deg: the turns will be flown wide"
        )


def wind_turn_check(
    airspeed_mps: float,
    wind_mps: float,
    turn_radius_m: float,
    bank_max_rad: float,
    *,
    factor: float = SIDESLIP_BANK_FACTOR,
) -> WindTurnCheck:
    """phi = factor * atan((V + W)^2 / (g R)) against `bank_max_rad` (module docstring)."""
    for name, v in (
        ("airspeed_mps", airspeed_mps),
        ("turn_radius_m", turn_radius_m),
        ("bank_max_rad", bank_max_rad),
        ("factor", factor),
    ):
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"{name} must be finite and > 0, got {v!r}")
    if not (math.isfinite(wind_mps) and wind_mps >= 0.0):
        raise ValueError(f"wind_mps must be finite and >= 0, got {wind_mps!r}")
    vg = airspeed_mps + wind_mps
    phi = math.atan(vg * vg / (G_MPS2 * turn_radius_m))
    return WindTurnCheck(
        wind_mps=float(wind_mps),
        groundspeed_mps=vg,
        bank_coordinated_rad=phi,
        bank_needed_rad=min(factor * phi, math.pi / 2.0),
        bank_max_rad=float(bank_max_rad),
    )
