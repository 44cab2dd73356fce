"""The camera trigger: when a frame is taken, by timer, by odometer or at stations on the passes.

The thesis (000_1dbc527427ca7ccc, ch. 3, eq. 3.1 and sec. 5.3) counts a part of the field as
covered when the UAV passed over it within the cover radius; a real camera sees it only at the
instants it fires. The camera fires on a timer or odometer over the whole flight (`Trigger`
interval_s / distance_m), or, as a survey mission fires it, at stations on the covering passes
(`pass_stations`: a photo at both ends of every pass, one a roll margin inside each end, evenly
between; `station_times` fires them where a flown track crosses them), with the timer on in the
turns between passes. The ground speed of a pass in a steady wind is that of the wind triangle
(`planner.curves.trochoid.ground_speed`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from planner.curves.trajectory import Trajectory
from planner.curves.trochoid import ground_speed
from planner.geometry.terrain import Terrain


@dataclass(frozen=True)
class Trigger:
    """When the camera fires: every `interval_s` seconds or every `distance_m` metres of
    horizontal (ground-projected) track, starting with a frame at the track's start, or
    `phase` (0 <= phase < 1) of an interval after it; or, with `stations`, where the aircraft
    passes the planned stations of the covering passes (`PassStations`, `pass_stations`).
    Or, with `times_s`, at the instants a camera really fired (a mission's own commands,
    `sim.flight.mission`; seconds of flight time). Exactly one of the four is given."""

    interval_s: float | None = None
    distance_m: float | None = None
    phase: float = 0.0
    stations: PassStations | None = None
    times_s: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        given = [
            v
            for v in (self.interval_s, self.distance_m, self.stations, self.times_s)
            if v is not None
        ]
        if len(given) != 1:
            raise ValueError(
                "Trigger needs exactly one of interval_s, distance_m, stations or times_s"
            )
        if self.stations is not None:
            return
        if self.times_s is not None:
            t = np.asarray(self.times_s, dtype=float)
            if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0.0):
                raise ValueError("Trigger times_s must be finite and non-decreasing")
            return
        v = float(given[0])
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"Trigger interval must be positive and finite, got {v}")
        if not (math.isfinite(self.phase) and 0.0 <= self.phase < 1.0):
            raise ValueError(f"Trigger phase must be in [0, 1), got {self.phase}")

    def phases(self, n: int) -> tuple[Trigger, ...]:
        """The same trigger at n evenly spread phases (0, 1/n, ...): where the frames fall
        against the plan is not known before the flight, so a planned coverage is one draw
        of n that differ by up to a frame spacing at every pass end. A trigger by stations
        has no phase: (self,)."""
        if n < 1:
            raise ValueError(f"n must be at least 1, got {n}")
        if self.stations is not None or self.times_s is not None:
            return (self,)
        return tuple(dataclasses.replace(self, phase=k / n) for k in range(n))


@dataclass(frozen=True, eq=False)
class PassStations:
    """Where a camera fired by position fires: stations on the covering passes (`between`:
    the timer that fires in the turns, if any).

    For each covering pass in flying order, the stretch of it planned within the camera's
    altitude band and tilt limit gets a station at each end and stations evenly spaced between,
    no more than the trigger spacing apart (`pass_stations`). Arrays of shape (K,): s_m the
    horizontal distance along the planned trajectory, x_m / y_m the ground position, yaw_rad the
    pass's ground-track direction, pass_id the stretch (0, 1, ... in flying order; the stations
    of one stretch are consecutive and in flying order). gate_m: how far from a pass's line a
    flown track still fires its stations (`station_times`). between: the time or distance
    trigger that fires between the passes (in the turns), None for no photos there."""

    s_m: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    yaw_rad: np.ndarray
    pass_id: np.ndarray
    gate_m: float = 15.0
    between: Trigger | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.gate_m) and self.gate_m > 0.0):
            raise ValueError(f"gate_m must be positive, got {self.gate_m}")

    def __len__(self) -> int:
        return int(self.s_m.shape[0])

    @property
    def n_passes(self) -> int:
        return int(np.unique(self.pass_id).size)


def track_distance_m(x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Horizontal (ground-projected) distance flown to each sample of a track, from 0: the
    distance a distance trigger counts."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x_m), np.diff(y_m)))])


def trigger_times(t_s: np.ndarray, s_m: np.ndarray, trigger: Trigger) -> np.ndarray:
    """Trigger instants over a track with times t_s (increasing) and horizontal distance s_m;
    given instants (`times_s`) are kept where they fall within the track's time span."""
    if trigger.times_s is not None:
        t = np.asarray(trigger.times_s, dtype=float)
        return t[(t >= t_s[0]) & (t <= t_s[-1])]
    ph = float(trigger.phase)
    if trigger.interval_s is not None:
        span = t_s[-1] - t_s[0]
        n = max(math.floor(span / trigger.interval_s - ph + 1e-9) + 1, 1)
        return np.minimum(t_s[0] + trigger.interval_s * (ph + np.arange(n)), t_s[-1])
    d = float(trigger.distance_m)
    n = max(math.floor((s_m[-1] - s_m[0]) / d - ph + 1e-9) + 1, 1)
    s_trig = np.minimum(s_m[0] + d * (ph + np.arange(n)), s_m[-1])
    keep = np.concatenate([[True], np.diff(s_m) > 0.0])  # np.interp needs increasing xp
    return np.interp(s_trig, s_m[keep], t_s[keep])


# Sampling step (m) along the covering passes when their usable stretches are found.
_STATION_STEP_M = 0.25
# Flight time inside each end of a pass at which `pass_stations` adds a station (see there).
ROLL_MARGIN_S = 0.6
_END_INSET_M = 1e-6


def pass_stations(
    trajectory: Trajectory,
    trigger: Trigger,
    airspeed_mps: float,
    coverage_alt_m: float,
    *,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
    alt_band_m: float = 2.0,
    max_tilt_rad: float = math.radians(15.0),
    pitch_trim_rad: float = 0.0,
    terrain: Terrain | None = None,
    gate_m: float = 15.0,
    roll_margin_s: float = ROLL_MARGIN_S,
    fire_between: bool = True,
) -> PassStations:
    """The stations of a camera fired by position on the covering passes of `trajectory`.

    A pass is a run of "cover" primitives; its usable stretches are where the planned frame
    would be usable (height above the ground within `alt_band_m` of `coverage_alt_m`, the body
    pitch gamma + `pitch_trim_rad` within `max_tilt_rad`; the passes are straight, so level),
    found on a 0.25 m grid and kept to grid points inside them. A stretch of length L gets a
    station at each end, and between the two points m inside them n = ceil((L - 2 m) / d) + 1
    stations evenly spaced, d the time trigger's interval times the pass's ground speed in the
    wind (the wind triangle) or the distance trigger's distance, m the ground speed times
    `roll_margin_s`; a stretch no longer than 2 m gets ceil(L / d) + 1 stations over all of it
    (one at its middle when L is 0). So there is a photo at both ends of every stretch and none
    more than max(d, m) apart. A mission does this with four MAV_CMD_DO_SET_CAM_TRIGG_DIST per
    pass (`sim.export.station_commands`). `gate_m`: see `PassStations`. With
    `fire_between`, `trigger` keeps firing between the passes, in the turns (QGroundControl's
    "images in turnarounds"; a gentle turn, as in a wind, is level enough for photos).

    Why the margin: the aircraft is not level at a pass's ends when flown. It is still rolling
    out of the turn before just after the pass begins and rolls into the next one before the
    pass ends (the guidance's curvature feed-forward leads the arc: the X8 under L1 banks past
    15 deg about 0.5 s before it), so the end frames are lost in flight and the stations one
    margin inside are the last level ones (10.2 m for the X8 at 17 m/s in still air). Planned,
    the margin changes little (the end frames cover the ends); flown, on the enclosed headland
    field with 50 m obstacles: 96.2 % with ends only, 97.1 % with a 0.6 s margin, 96.8 % at
    0.7 s, 96.2 % at 0.47 s."""
    if trigger.stations is not None:
        raise ValueError("pass_stations needs a time or distance trigger for the spacing")
    if not (math.isfinite(airspeed_mps) and airspeed_mps > 0.0):
        raise ValueError(f"airspeed_mps must be positive, got {airspeed_mps}")
    wx, wy = (float(w) for w in wind_enu_mps[:2])
    starts = trajectory.s_start_m
    runs = [(float(starts[i]), float(starts[j + 1])) for i, j, _ in trajectory.cover_runs()]
    out: dict[str, list[np.ndarray]] = {n: [] for n in ("s", "x", "y", "yaw", "id")}
    n_pass = 0
    for s0, s1 in runs:
        n_grid = max(math.ceil((s1 - s0) / _STATION_STEP_M - 1e-9), 1) + 1
        # just short of the next primitive's start, which belongs to the turn after the pass
        s = np.linspace(s0, max(s1 - _END_INSET_M, s0), n_grid)
        smp = trajectory.sample_at(s)
        g = 0.0 if terrain is None else terrain.height_m(smp.x_m, smp.y_m)
        ok = (np.abs(smp.z_m - g - coverage_alt_m) <= alt_band_m + 1e-9) & (
            np.abs(smp.gamma_rad + pitch_trim_rad) <= max_tilt_rad
        )
        edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            sa, sb = float(s[a]), float(s[b - 1])
            yaw = float(smp.yaw_rad[a])
            v_h = airspeed_mps * math.cos(float(smp.gamma_rad[a]))
            if math.hypot(wx, wy) >= v_h:
                raise ValueError(
                    f"a wind of {math.hypot(wx, wy):.1f} m/s is at or above the horizontal "
                    f"airspeed ({v_h:.1f} m/s)"
                )
            v_g = float(ground_speed(yaw, v_h, (wx, wy)))
            d = float(trigger.distance_m or trigger.interval_s * v_g)
            m_roll = roll_margin_s * v_g
            length = sb - sa
            if length <= 1e-9:
                st = np.array([0.5 * (sa + sb)])
            elif length > 2.0 * m_roll + 1e-6:
                # the ends, and evenly between them from one roll margin inside each
                ia, ib = sa + m_roll, sb - m_roll
                st = np.concatenate(
                    [[sa], np.linspace(ia, ib, math.ceil((ib - ia) / d - 1e-9) + 1), [sb]]
                )
            else:
                st = np.linspace(sa, sb, math.ceil(length / d - 1e-9) + 1)
            p = trajectory.sample_at(st)
            out["s"].append(st)
            out["x"].append(p.x_m)
            out["y"].append(p.y_m)
            out["yaw"].append(np.full(st.size, yaw))
            out["id"].append(np.full(st.size, n_pass))
            n_pass += 1
    cat = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in out.items()}
    return PassStations(
        s_m=cat["s"],
        x_m=cat["x"],
        y_m=cat["y"],
        yaw_rad=cat["yaw"],
        pass_id=cat["id"].astype(int),
        gate_m=gate_m,
        between=trigger if fire_between else None,
    )


# Baseline (s) over which `station_times` takes the flown ground track's direction.
_HEADING_BASELINE_S = 1.0
# A flown step counts as flying a pass when its ground track is within this angle of the pass.
_PASS_HEADING_TOL_RAD = math.radians(45.0)


def station_times(
    t_s: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, stations: PassStations
) -> np.ndarray:
    """The instants a flown track fires `stations` (sorted; see `station_fires`)."""
    return station_fires(t_s, x_m, y_m, stations)[0]


def station_fires(
    t_s: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, stations: PassStations
) -> tuple[np.ndarray, np.ndarray]:
    """When a flown track fires a camera at `stations`: the instants it crosses each station's
    line at right angles to its pass (linear interpolation between samples), while flying that
    pass: within the stations' `gate_m` of the pass's line, its ground track (over 1 s, so that
    position noise does not flip it) within 45 deg of the pass.

    The passes are taken in flying order, each from where the previous one was left: the first
    run of samples on the pass's corridor whose along-track extent spans at least half the
    pass's stations (else the longest run) fires it; a station the run does not cross (the
    aircraft joined the pass late or left it early) does not fire. Returns the sorted times
    and the (first, last) time of each pass that fired, (P, 2)."""
    gate_m = stations.gate_m
    out: list[np.ndarray] = []
    windows: list[tuple[float, float]] = []
    # the ground track's direction over a 1 s baseline: a log's position noise (GPS: metres)
    # would flip the direction of single 20 Hz steps
    half = 0.5 * _HEADING_BASELINE_S
    lo_t = np.clip(t_s - half, t_s[0], t_s[-1])
    hi_t = np.clip(t_s + half, t_s[0], t_s[-1])
    vel_x = np.interp(hi_t, t_s, x_m) - np.interp(lo_t, t_s, x_m)
    vel_y = np.interp(hi_t, t_s, y_m) - np.interp(lo_t, t_s, y_m)
    j0 = 0
    n = t_s.shape[0]
    for pid in np.unique(stations.pass_id):
        sel = stations.pass_id == pid
        ox, oy = float(stations.x_m[sel][0]), float(stations.y_m[sel][0])
        yaw = float(stations.yaw_rad[sel][0])
        ux, uy = math.cos(yaw), math.sin(yaw)
        a = (stations.x_m[sel] - ox) * ux + (stations.y_m[sel] - oy) * uy
        if j0 >= n - 1:
            break
        xs, ys = x_m[j0:] - ox, y_m[j0:] - oy
        along = xs * ux + ys * uy
        cross = -xs * uy + ys * ux
        gx, gy = vel_x[j0:], vel_y[j0:]
        fwd = (gx * ux + gy * uy) > math.cos(_PASS_HEADING_TOL_RAD) * np.hypot(gx, gy)
        step = (
            (np.abs(cross[:-1]) <= gate_m)
            & (np.abs(cross[1:]) <= gate_m)
            & fwd[:-1]
            & fwd[1:]
            & (along[1:] >= a[0] - gate_m)
            & (along[:-1] <= a[-1] + gate_m)
        )
        edges = np.flatnonzero(np.diff(np.concatenate([[0], step.astype(np.int8), [0]])))
        if edges.size == 0:
            continue
        lo, hi = edges[::2], edges[1::2]  # step runs [lo, hi): samples lo .. hi
        cross_n = np.array(
            [np.sum((a >= along[i]) & (a <= along[k])) for i, k in zip(lo, hi, strict=True)]
        )
        good = np.flatnonzero(2 * cross_n >= a.size)
        r = int(good[0]) if good.size else int(np.argmax(cross_n))
        i, k = int(lo[r]), int(hi[r])
        al = np.maximum.accumulate(along[i : k + 1])  # forward along the run
        tt = t_s[j0 + i : j0 + k + 1]
        hit = (a >= al[0]) & (a <= al[-1])
        keep = np.concatenate([[True], np.diff(al) > 0.0])
        fired = np.interp(a[hit], al[keep], tt[keep])
        if fired.size:
            out.append(fired)
            windows.append((float(fired.min()), float(fired.max())))
        j0 += k
    times = np.sort(np.concatenate(out)) if out else np.zeros(0)
    return times, np.array(windows, dtype=float).reshape(-1, 2)
