"""JSBSim as a `sim.flight.plant.Plant`: the only module of skysweep that imports jsbsim.

The aircraft is a JSBSim model under `aircraft/<model>/` (the Skywalker X8 of Gryte et al.,
"Aerodynamic modeling of the Skywalker X8 Fixed-Wing Unmanned Aerial Vehicle", ICUAS 2018;
see aircraft/x8/README.md). This module converts between skysweep's frame (ENU metres, yaw
counter-clockwise from east, SI) and JSBSim's (geodetic position, NED velocities, heading psi
clockwise from north, feet and knots), and nothing else.

ENU <-> geodetic is the project's one geodesy, `sim.geo.geodesy.LocalFrame`: the exact WGS84
map of (lat, lon) to the horizontal ENU of the point at the origin's height (the same numbers
as PROJ's topocentric conversion that the logs and exports use); z is JSBSim's height above its
(curved) terrain plus that terrain's elevation, which differs from a flat plane by d^2 / (2 R),
0.3 m at 2 km. Terrain (`set_terrain`): JSBSim is told the ground
elevation under the aircraft (`position/terrain-elevation-asl-ft`) before each guidance step,
so `alt_agl_m` (h-agl) and ground contact are over the scenario's terrain, and z = h-agl +
terrain elevation stays the ENU height.

Trim (reset): JSBSim's longitudinal trim (`simulation/do_simple_trim` = 0: alpha, throttle,
pitch trim) with the aileron found by a secant search that zeroes the roll acceleration left by
the propeller torque (a flying wing without rudder has no full JSBSim trim). The pitch trim is
then folded into the elevator command, so `trim_controls()` holds the whole trimmed command.
The propeller-motor pair is made stiff enough for JSBSim's 0.5 s steady-state march (see
aircraft/x8/engine/x8_prop14.xml); the trim is still checked for failure and NaN.

Attitude loops (issue 22): `use_attitude_loops(gains)` makes JSBSim fly the autopilot's inner
loops itself, at its own rate, in the X8's AttitudeLoops channel (aircraft/x8/x8.xml: the laws
of `sim.flight.autopilot.inner_loops`, with the gains of
`sim.flight.autopilot.inner_loops.attitude_loop_properties`); `step_attitude(bank, pitch,
throttle, airspeed, n)` then holds those demands over n steps, and `surfaces()` reads what the
loops commanded. JSBSim integrates the motion first and runs its flight control on the new
state, so a step's surfaces are the loops' on the state that step ends in; they act in the
next step. The channel is off during the trim and switched on after it, its integrators zeroed.

Wind: `set_wind(east, north, up)` is the velocity of the air (it moves TOWARD east/north),
which is what JSBSim's `atmosphere/wind-*-fps` hold. Turbulence: JSBSim's Milspec (Dryden,
MIL-F-8785C) model seeded by `simulation/randomseed`; below 1000 ft its intensity is set by the
wind speed at 20 ft alone (sigma_w = 0.1 W20), the severity matters above 2000 ft.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Literal

import jsbsim

from sim.flight.plant import AircraftState, Controls, controls_of, new_state
from sim.geo.geodesy import DEFAULT_ORIGIN, LocalFrame
from sim.paths import AIRCRAFT_ROOT

FT_M = 0.3048
KT_MPS = 1852.0 / 3600.0
_HALF_PI = math.pi / 2.0
_TWO_PI = 2.0 * math.pi
_AGL_SURELY_CLEAR_FT = 30.0


TurbulenceKind = Literal["none", "light", "moderate", "severe"]
# MIL-F-8785C probability-of-exceedance curve index, as JSBSim's FGWinds documents it.
_SEVERITY = {"none": 0, "light": 3, "moderate": 4, "severe": 6}

# Every JSBSim property this module touches (a test checks each against the catalog).
P_IC = (
    "ic/lat-geod-deg",
    "ic/long-gc-deg",
    "ic/terrain-elevation-ft",
    "ic/h-agl-ft",
    "ic/vt-kts",
    "ic/psi-true-deg",
    "ic/gamma-deg",
    "ic/phi-deg",
    "ic/beta-deg",
    "ic/vw-mag-fps",
    "ic/vw-dir-deg",
    "ic/theta-deg",
    "ic/vn-fps",
    "ic/ve-fps",
    "ic/vd-fps",
)
P_CMD = (
    "fcs/aileron-cmd-norm",
    "fcs/elevator-cmd-norm",
    "fcs/rudder-cmd-norm",
    "fcs/throttle-cmd-norm",
)
P_STATE = (
    "simulation/sim-time-sec",
    "position/lat-geod-deg",
    "position/long-gc-deg",
    "position/h-agl-ft",
    "velocities/v-east-fps",
    "velocities/v-north-fps",
    "velocities/v-down-fps",
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
    "velocities/vt-fps",
    "aero/alpha-rad",
    "aero/beta-rad",
)
P_WIND = ("atmosphere/wind-east-fps", "atmosphere/wind-north-fps", "atmosphere/wind-down-fps")
P_TURB = (
    "atmosphere/turb-type",
    "atmosphere/turbulence/milspec/severity",
    "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
)
P_MISC = (
    "simulation/randomseed",
    "simulation/do_simple_trim",
    "fcs/pitch-trim-cmd-norm",
    "accelerations/pdot-rad_sec2",
    "propulsion/engine/propeller-rpm",
    "attitude/theta-deg",
    "attitude/psi-deg",
    "position/terrain-elevation-asl-ft",
    "position/geod-alt-ft",
)
PROPERTY_NAMES: tuple[str, ...] = P_IC + P_CMD + P_STATE + P_WIND + P_TURB + P_MISC


class TrimError(RuntimeError):
    """JSBSim could not trim level flight at the requested condition."""


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


class JSBSimPlant:
    """A JSBSim aircraft behind the `sim.flight.plant.Plant` protocol (ENU, SI, normalised
    controls)."""

    def __init__(
        self,
        model: str = "x8",
        aircraft_root: Path | None = None,
        rate_hz: float = 120.0,
        origin_lat_deg: float = DEFAULT_ORIGIN[0],
        origin_lon_deg: float = DEFAULT_ORIGIN[1],
        origin_alt_m: float = DEFAULT_ORIGIN[2],
        seed: int = 0,
    ) -> None:
        root = Path(aircraft_root) if aircraft_root is not None else AIRCRAFT_ROOT
        if not (root / model / f"{model}.xml").is_file():
            raise ValueError(
                f"no JSBSim model {model!r}: {root / model / (model + '.xml')} missing"
            )
        if not (math.isfinite(rate_hz) and rate_hz > 0.0):
            raise ValueError(f"rate_hz must be positive, got {rate_hz}")
        if not (math.isfinite(origin_lat_deg) and abs(origin_lat_deg) < 85.0):
            raise ValueError(f"origin_lat_deg must be within (-85, 85), got {origin_lat_deg}")
        if not (math.isfinite(origin_lon_deg) and abs(origin_lon_deg) <= 180.0):
            raise ValueError(f"origin_lon_deg must be within [-180, 180], got {origin_lon_deg}")
        if not (math.isfinite(origin_alt_m) and abs(origin_alt_m) < 10_000.0):
            raise ValueError(f"origin_alt_m must be within (-10000, 10000) m, got {origin_alt_m}")
        self.model = model
        self.dt_s = 1.0 / rate_hz
        self.seed = int(seed)
        self.origin_lat_deg = float(origin_lat_deg)
        self.origin_lon_deg = float(origin_lon_deg)
        self._frame = LocalFrame((self.origin_lat_deg, self.origin_lon_deg, float(origin_alt_m)))
        self._enu_xy = self._frame.enu_xy

        os.environ.setdefault("JSBSIM_DEBUG", "0")  # no start-up banner on stdout
        fdm = jsbsim.FGFDMExec(str(root), None)
        fdm.set_debug_level(0)
        fdm.set_aircraft_path(".")
        fdm.set_engine_path(f"{model}/engine")
        fdm.set_systems_path(model)
        if not fdm.load_model(model):
            raise ValueError(f"JSBSim could not load model {model!r} from {root}")
        fdm.set_dt(self.dt_s)
        self._fdm = fdm
        pm = fdm.get_property_manager()
        self._state_nodes = [pm.get_node(name) for name in P_STATE]  # order of P_STATE
        self._state_getters = tuple(n.get_double_value for n in self._state_nodes)
        self._cmd_setters = tuple(pm.get_node(name).set_double_value for name in P_CMD)
        self._hagl = pm.get_node("position/h-agl-ft").get_double_value
        self._terrain_node = pm.get_node("position/terrain-elevation-asl-ft")
        self._terrain = self._terrain_node.get_double_value
        self._geod_alt = pm.get_node("position/geod-alt-ft").get_double_value
        self._terrain_set_ft = 0.0  # the terrain elevation last given to JSBSim [ft]
        self._terrain_fn: Callable[[float, float], float] | None = None
        self._wind_enu_mps = (0.0, 0.0, 0.0)
        self._turb: tuple[str, float] = ("none", 0.0)
        self._trim = Controls()
        self._crashed = False
        self._t0_s = 0.0
        self._state: AircraftState | None = None
        self._attitude_gains: dict[str, float] | None = None
        self._attitude_on = pm.get_node("ap/attitude-loops-on")
        self._attitude_setters = tuple(
            pm.get_node(n).set_double_value
            for n in ("ap/roll-cmd-rad", "ap/pitch-cmd-rad", "ap/airspeed-mps")
        )
        self._surface_getters = tuple(pm.get_node(n).get_double_value for n in P_CMD)

    # ------------------------------------------------------------------ frames
    def enu_to_geodetic(self, x_m: float, y_m: float) -> tuple[float, float]:
        """(x east, y north) metres -> (lat, lon) degrees (`sim.geo.geodesy.LocalFrame`)."""
        return self._frame.latlon(x_m, y_m)

    def geodetic_to_enu(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """Inverse of `enu_to_geodetic`."""
        return self._enu_xy(lat_deg, lon_deg)

    # ------------------------------------------------------------------ protocol
    def reset(
        self, x_m: float, y_m: float, z_m: float, yaw_rad: float, airspeed_mps: float
    ) -> AircraftState:
        """Start trimmed in straight level flight at this ENU pose and true airspeed."""
        for name, v in (("x_m", x_m), ("y_m", y_m), ("z_m", z_m), ("yaw_rad", yaw_rad)):
            if not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v}")
        g_m = self._ground_m(x_m, y_m)
        if z_m <= g_m + 1.0:
            raise ValueError(f"z_m must be above 1 m over the ground ({g_m:.2f} m), got {z_m}")
        if not (math.isfinite(airspeed_mps) and airspeed_mps > 0.0):
            raise ValueError(f"airspeed_mps must be positive, got {airspeed_mps}")
        fdm = self._fdm
        self._attitude_on.set_double_value(0.0)  # the trim sets the surfaces itself
        lat, lon = self.enu_to_geodetic(x_m, y_m)
        fdm["simulation/randomseed"] = self.seed
        fdm["atmosphere/turb-type"] = 0  # trim in calm air; turbulence is switched on after
        fdm["ic/lat-geod-deg"] = lat
        fdm["ic/long-gc-deg"] = lon
        fdm["ic/terrain-elevation-ft"] = g_m / FT_M
        self._terrain_set_ft = g_m / FT_M
        fdm["ic/h-agl-ft"] = (z_m - g_m) / FT_M
        # Order matters: JSBSim's IC recomputes the attitude when beta is set.
        fdm["ic/phi-deg"] = 0.0
        fdm["ic/beta-deg"] = 0.0
        fdm["ic/vt-kts"] = airspeed_mps / KT_MPS
        fdm["ic/gamma-deg"] = 0.0
        fdm["ic/vw-mag-fps"] = 0.0  # trim in calm air, see _enter_wind
        fdm["ic/psi-true-deg"] = math.degrees(math.pi / 2.0 - yaw_rad) % 360.0
        fdm["ic/vt-kts"] = airspeed_mps / KT_MPS
        for w in P_WIND:
            fdm[w] = 0.0
        for p in P_CMD:
            fdm[p] = 0.0
        fdm["fcs/pitch-trim-cmd-norm"] = 0.0
        fdm["fcs/throttle-cmd-norm"] = 0.5
        fdm.run_ic()

        # Secant search on the aileron for zero roll acceleration, each point trimmed
        # longitudinally by JSBSim.
        a0, p0 = 0.0, self._trim_longitudinal(0.0)
        a1, p1 = 0.01, self._trim_longitudinal(0.01)
        for _ in range(8):
            if abs(p1) < 1e-5 or p1 == p0:
                break
            a0, p0, a1 = a1, p1, _clip(a1 - p1 * (a1 - a0) / (p1 - p0), -0.5, 0.5)
            p1 = self._trim_longitudinal(a1)
        if not abs(p1) < 1e-3:
            raise TrimError(f"lateral trim failed: roll acceleration {p1:.3g} rad/s^2 left")
        pitch_trim = fdm["fcs/pitch-trim-cmd-norm"]
        fdm["fcs/pitch-trim-cmd-norm"] = 0.0
        fdm["fcs/elevator-cmd-norm"] = pitch_trim
        self._trim = Controls(
            aileron_norm=a1,
            elevator_norm=pitch_trim,
            rudder_norm=0.0,
            throttle_norm=fdm["fcs/throttle-cmd-norm"],
        )
        if fdm["propulsion/engine/propeller-rpm"] < 100.0:
            raise TrimError("trim left the propeller stopped")
        self._enter_wind()
        self._apply_turbulence()
        self._start_attitude_loops()
        self._crashed = False
        self._t0_s = fdm["simulation/sim-time-sec"]
        state = self._read_state()
        if not all(math.isfinite(v) for v in vars(state).values()):
            raise TrimError("trim produced a non-finite state")
        return state

    def _enter_wind(self) -> None:
        """Put the trimmed aircraft into the moving air mass, keeping its air-relative state.

        JSBSim 1.3.3's initial condition applies `ic/vw-*` with the opposite sign to the one
        FGWinds flies with, and its trim re-initialises the wind from the IC, so the trim is done
        in calm air and the aircraft is re-initialised here with ground velocity = air velocity
        + wind (attitude and propeller RPM are kept by run_ic), then the wind is set on
        `atmosphere/wind-*-fps`, where it persists. A small roll transient (a few tenths of a
        degree) follows the first steps.
        """
        we, wn, wu = self._wind_enu_mps
        if we == 0.0 and wn == 0.0 and wu == 0.0:
            return
        fdm = self._fdm
        # run_ic copies ic/vw-* into atmosphere/wind-* unchanged: direction TOWARD which the air
        # moves, clockwise from north. Set before the velocities, which the IC then keeps.
        fdm["ic/vw-mag-fps"] = math.hypot(we, wn) / FT_M
        fdm["ic/vw-dir-deg"] = math.degrees(math.atan2(we, wn)) % 360.0
        fdm["ic/theta-deg"] = fdm["attitude/theta-deg"]
        fdm["ic/psi-true-deg"] = fdm["attitude/psi-deg"]
        fdm["ic/vn-fps"] = fdm["velocities/v-north-fps"] + wn / FT_M
        fdm["ic/ve-fps"] = fdm["velocities/v-east-fps"] + we / FT_M
        fdm["ic/vd-fps"] = fdm["velocities/v-down-fps"] - wu / FT_M
        fdm.run_ic()
        self._apply_wind()

    def _trim_longitudinal(self, aileron_norm: float) -> float:
        fdm = self._fdm
        fdm["fcs/aileron-cmd-norm"] = aileron_norm
        try:
            fdm["simulation/do_simple_trim"] = 0
        except Exception as exc:  # JSBSim raises its own TrimFailureError (a RuntimeError)
            raise TrimError(f"JSBSim trim failed: {exc}") from exc
        pdot = fdm["accelerations/pdot-rad_sec2"]
        if not math.isfinite(pdot) or not math.isfinite(fdm["fcs/throttle-cmd-norm"]):
            raise TrimError("JSBSim trim produced NaN")
        return pdot

    def step(self, controls: Controls, n_steps: int = 1) -> AircraftState:
        """Hold `controls` (clipped to their ranges) for n_steps of dt_s; return the state.

        Stops early at ground contact (`crashed`); stepping a crashed plant is meaningless.
        With the attitude loops on (`use_attitude_loops`) the surfaces are theirs: use
        `step_attitude`.
        """
        if int(n_steps) != n_steps or n_steps < 1:
            raise ValueError(f"n_steps must be a positive integer, got {n_steps}")
        if self._attitude_gains is not None:
            raise RuntimeError("the attitude loops fly this plant: step_attitude, not step")
        set_ail, set_ele, set_rud, set_thr = self._cmd_setters
        a = controls.aileron_norm
        set_ail(-1.0 if a < -1.0 else 1.0 if a > 1.0 else a)
        a = controls.elevator_norm
        set_ele(-1.0 if a < -1.0 else 1.0 if a > 1.0 else a)
        a = controls.rudder_norm
        set_rud(-1.0 if a < -1.0 else 1.0 if a > 1.0 else a)
        a = controls.throttle_norm
        set_thr(0.0 if a < 0.0 else 1.0 if a > 1.0 else a)
        return self._advance(int(n_steps))

    # ------------------------------------------------------------------ attitude loops
    def use_attitude_loops(self, gains: dict[str, float] | None) -> None:
        """Fly the inner attitude loops inside JSBSim, at its own rate (the X8's AttitudeLoops
        channel, aircraft/x8/x8.xml; `gains` from
        `sim.flight.autopilot.inner_loops.attitude_loop_properties`), from the next `reset`
        on; None: the surfaces come from `step` (the harness's loops, or none). Kept across
        resets."""
        if gains is not None:
            bad = [k for k, v in gains.items() if not math.isfinite(float(v))]
            if bad:
                raise ValueError(f"attitude loop gains must be finite: {bad}")
            pm = self._fdm.get_property_manager()
            missing = [k for k in gains if not pm.hasNode(k)]
            if missing:
                raise ValueError(
                    f"the model {self.model!r} has no attitude loop property {missing}"
                )
        self._attitude_gains = None if gains is None else {k: float(v) for k, v in gains.items()}
        if gains is None:
            self._attitude_on.set_double_value(0.0)

    @property
    def flies_attitude(self) -> bool:
        """True when the attitude loops run inside JSBSim (`use_attitude_loops`)."""
        return self._attitude_gains is not None

    def _start_attitude_loops(self) -> None:
        """After the trim: the loops' gains, their states zeroed, the trimmed throttle, on."""
        gains = self._attitude_gains
        if gains is None:
            self._attitude_on.set_double_value(0.0)
            return
        fdm = self._fdm
        for k, v in gains.items():
            fdm[k] = v
        for k in ("ap/roll-i-norm", "ap/pitch-i-norm", "ap/r-lp-radps"):
            fdm[k] = 0.0
        self._attitude_on.set_double_value(1.0)

    def step_attitude(
        self,
        bank_cmd_rad: float,
        pitch_cmd_rad: float,
        throttle_norm: float,
        airspeed_mps: float,
        n_steps: int = 1,
    ) -> AircraftState:
        """Hold these attitude demands and the throttle (clipped to [0, 1]) for n_steps of
        dt_s, the attitude loops flying the surfaces at every step (`use_attitude_loops`);
        `airspeed_mps` is the one their turn compensation uses. Returns the state."""
        if self._attitude_gains is None:
            raise RuntimeError("the attitude loops are off: use_attitude_loops first")
        if int(n_steps) != n_steps or n_steps < 1:
            raise ValueError(f"n_steps must be a positive integer, got {n_steps}")
        set_bank, set_pitch, set_v = self._attitude_setters
        set_bank(bank_cmd_rad)
        set_pitch(pitch_cmd_rad)
        set_v(airspeed_mps)
        a = throttle_norm
        self._cmd_setters[3](0.0 if a < 0.0 else 1.0 if a > 1.0 else a)
        return self._advance(int(n_steps))

    def surfaces(self, throttle_norm: float | None = None) -> Controls:
        """The surface commands of the last step (the attitude loops' own when they fly) and
        its throttle, or `throttle_norm` as given."""
        ail, ele, rud, thr = self._surface_getters
        return controls_of(ail(), ele(), rud(), thr() if throttle_norm is None else throttle_norm)

    def _advance(self, n_steps: int) -> AircraftState:
        """Run n_steps with the commands set; the state (stopping early at ground contact)."""
        if self._terrain_fn is not None and self._state is not None:
            # the ground under the aircraft, once per guidance step
            g_m = self._ground_m(self._state.x_m, self._state.y_m)
            self._terrain_node.set_double_value(g_m / FT_M)
            self._terrain_set_ft = g_m / FT_M
        run = self._fdm.run
        hagl = self._hagl
        geod_alt = self._geod_alt
        # h-agl (0.9 us a read) is the geodetic height above the terrain JSBSim was given,
        # along the same normal: where the cheap geodetic height (0.2 us) is over 30 ft above
        # that terrain, h-agl cannot be <= 0 and is read only after the last step, for the state.
        safe_ft = self._terrain_set_ft + _AGL_SURELY_CLEAR_FT
        h_ft = None  # h-agl after the last step, when read
        for _ in range(n_steps - 1):
            run()
            if geod_alt() <= safe_ft and hagl() <= 0.0:
                self._crashed = True  # the ground contact of a foam wing is not modelled
                break
        else:
            run()
            h_ft = hagl()
            if h_ft <= 0.0:
                self._crashed = True
        state = self._read_state(h_ft)
        if not math.isfinite(state.z_m):
            self._crashed = True
        return state

    def _read_state(self, h_agl_ft: float | None = None) -> AircraftState:
        """The state now; `h_agl_ft`: position/h-agl-ft if already read since the last run."""
        # One bound getter per property, cached at construction: no name lookups per step, and
        # the state built without the frozen dataclass's per-field __setattr__ (`new_state`:
        # its fields filled in the order of `STATE_FIELDS`, all of them).
        (gt, glat, glon, gh, gve, gvn, gvd, gphi, gtheta, gpsi, gp, gq, gr, gvt, galpha, gbeta) = (
            self._state_getters
        )
        lat, lon = glat(), glon()
        x, y = self._enu_xy(lat, lon)
        agl = (gh() if h_agl_ft is None else h_agl_ft) * FT_M
        z = agl + self._terrain() * FT_M
        st = new_state()
        st.__dict__.update(
            t_s=gt() - self._t0_s,
            x_m=x,
            y_m=y,
            z_m=z,
            vx_mps=gve() * FT_M,
            vy_mps=gvn() * FT_M,
            vz_mps=-gvd() * FT_M,
            roll_rad=gphi(),
            pitch_rad=gtheta(),
            yaw_rad=math.remainder(_HALF_PI - gpsi(), _TWO_PI),
            p_radps=gp(),
            q_radps=gq(),
            r_radps=gr(),
            airspeed_mps=gvt() * FT_M,
            alpha_rad=galpha(),
            beta_rad=gbeta(),
            lat_deg=lat,
            lon_deg=lon,
            alt_agl_m=agl,
        )
        self._state = st
        return st

    # ------------------------------------------------------------------ environment
    def set_terrain(self, height_m: Callable[[float, float], float] | None) -> None:
        """Ground height (ENU metres) under a point, given to JSBSim as
        `position/terrain-elevation-asl-ft` before every guidance step (`step`), so h-agl and
        ground contact are over this terrain. None: the flat ground z = 0. Kept across resets."""
        self._terrain_fn = height_m

    def _ground_m(self, x_m: float, y_m: float) -> float:
        if self._terrain_fn is None:
            return 0.0
        g = float(self._terrain_fn(x_m, y_m))
        if not math.isfinite(g):
            raise ValueError(f"terrain height at ({x_m:.1f}, {y_m:.1f}) is not finite")
        return g

    @property
    def wind_enu_mps(self) -> tuple[float, float, float]:
        """The steady wind set by `set_wind` (the air's velocity, east, north, up; m/s)."""
        return self._wind_enu_mps

    def set_wind(self, east_mps: float, north_mps: float, up_mps: float = 0.0) -> None:
        """Steady wind: the air moves TOWARD (east, north, up), in m/s. Kept across resets."""
        for name, v in (("east_mps", east_mps), ("north_mps", north_mps), ("up_mps", up_mps)):
            if not math.isfinite(v):
                raise ValueError(f"{name} must be finite, got {v}")
        self._wind_enu_mps = (float(east_mps), float(north_mps), float(up_mps))
        self._apply_wind()

    def _apply_wind(self) -> None:
        we, wn, wu = self._wind_enu_mps
        self._fdm["atmosphere/wind-east-fps"] = we / FT_M
        self._fdm["atmosphere/wind-north-fps"] = wn / FT_M
        self._fdm["atmosphere/wind-down-fps"] = -wu / FT_M

    def set_turbulence(self, kind: TurbulenceKind, wind_at_20ft_mps: float) -> None:
        """Milspec (Dryden) turbulence of a severity and a 20 ft wind speed. Kept across resets."""
        if kind not in _SEVERITY:
            raise ValueError(f"turbulence kind must be one of {sorted(_SEVERITY)}, got {kind!r}")
        if not (math.isfinite(wind_at_20ft_mps) and wind_at_20ft_mps >= 0.0):
            raise ValueError(f"wind_at_20ft_mps must be >= 0, got {wind_at_20ft_mps}")
        self._turb = (kind, float(wind_at_20ft_mps))
        self._apply_turbulence()

    def _apply_turbulence(self) -> None:
        kind, w20 = self._turb
        fdm = self._fdm
        if kind == "none":
            fdm["atmosphere/turb-type"] = 0
            fdm["atmosphere/turbulence/milspec/severity"] = 0
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = 0.0
        else:
            fdm["atmosphere/turb-type"] = 3  # ttMilspec
            fdm["atmosphere/turbulence/milspec/severity"] = _SEVERITY[kind]
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = w20 / FT_M

    # ------------------------------------------------------------------ queries
    @property
    def crashed(self) -> bool:
        """True once the aircraft has touched the ground (h-agl <= 0) or the state went NaN."""
        return self._crashed

    def trim_controls(self) -> Controls:
        """The controls found by the last `reset` (hold them for straight level flight)."""
        return self._trim

    def get_property(self, name: str) -> float:
        """Read one JSBSim property (diagnostics and tests; not for the per-step loop)."""
        return self._fdm[name]

    @property
    def state(self) -> AircraftState | None:
        """The last state returned by reset/step."""
        return self._state
