"""Coverage really achieved: camera frames rasterised over the field, with occlusion by prisms.

The thesis (000_1dbc527427ca7ccc, ch. 3, eq. 3.1 and sec. 5.3) counts a part of the field as
covered when the UAV passed over it within the cover radius and at the coverage altitude. Here
that judgement is made from what a camera really saw: every frame (triggered by time or by
distance, from a flown `FlightLog` or from a planned trajectory with its ideal attitude) projects
its footprint on the flat ground (`sim.evaluate.camera`, the pinhole form w = 2 h tan(fov / 2)
rather than eq. 3.1's chord), a frame counts only if it is usable (altitude within a band around
the coverage altitude, |roll| and |pitch| under a tilt limit, no corner ray at or above the
horizon), and a ground cell counts as seen by a frame when its centre is inside the footprint
and the line of sight from the camera to it does not pass through an obstacle prism below the
prism's top.

Raster: cells of `resolution_m` over the field's bounding box; cell (j, i) has its centre at
(x0 + (i + 1/2) r, y0 + (j + 1/2) r), `count[j, i]` is the number of usable frames that saw it.
Only cells whose centre is inside the field count toward the field's area, so areas are
multiples of r^2 and exact to a raster cell.

The camera fires on a timer or odometer over the whole flight (`Trigger` interval_s /
distance_m), or, as a survey mission fires it, at stations on the covering passes
(`pass_stations`: a photo at both ends of every pass, one a roll margin inside each end, evenly
between; `station_times` fires them where a flown track crosses them), with the timer on in the
turns between passes.

Planned frames take the ideal attitude of a coordinated turn with no wind: bank
phi = -atan(V^2 kappa / g) (kappa + is a left turn, roll + is right wing down, so a left turn
has negative roll), pitch = the flight-path angle gamma plus the aircraft's level-cruise pitch
(its trim angle of attack, `pitch_trim_rad`; a body-fixed camera looks that much forward even
in level flight, and reaches the tilt limit that much earlier in a climb), yaw = the path's yaw,
with V the cruise airspeed along the 3D path (time advances by the 3D length over V).

In a steady wind W (the plan's, `wind_enu_mps`), the planned frames are those of the same ground
track flown at airspeed V through the moving air (issue 12: covering segments are flown along
the ground line crabbed into the wind): with t the track's direction and V_h = V cos(gamma) the
horizontal airspeed, the ground speed is V_g = W.t + sqrt(V_h^2 - (W x t)^2) (the wind triangle),
time advances by the horizontal length over V_g, the yaw is the air velocity's direction
(V_g t - W; the crab angle), and the bank is that of the turn rate the air-relative path needs,
phi = -atan(V_g^2 kappa / (g cos(crab))) (the ground track's lateral acceleration is the part
of the air-relative one at right angles to the ground velocity).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon

from planner.constants import G_MPS2
from planner.curves.trajectory import Trajectory, TrajectorySamples
from planner.curves.trochoid import crab_heading, ground_speed
from planner.geometry.terrain import Terrain
from planner.mission import CameraSpec, Obstacle
from sim.evaluate.camera import body_to_enu, camera_to_body, ground_footprints
from sim.log.flightlog import FlightLog

# Upper bound on cells tested at once (frames x padded window); bounds memory to ~100 MB.
_CELL_BUDGET = 1 << 21
# Horizontal sampling step when a whole Trajectory is given to evaluate_plan.
_PLAN_STEP_M = 1.0


@dataclass(frozen=True)
class Trigger:
    """When the camera fires: every `interval_s` seconds or every `distance_m` metres of
    horizontal (ground-projected) track, starting with a frame at the track's start, or
    `phase` (0 <= phase < 1) of an interval after it; or, with `stations`, where the aircraft
    passes the planned stations of the covering passes (`PassStations`, `pass_stations`).
    Exactly one of the three is given."""

    interval_s: float | None = None
    distance_m: float | None = None
    phase: float = 0.0
    stations: PassStations | None = None

    def __post_init__(self) -> None:
        given = [v for v in (self.interval_s, self.distance_m, self.stations) if v is not None]
        if len(given) != 1:
            raise ValueError("Trigger needs exactly one of interval_s, distance_m or stations")
        if self.stations is not None:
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
        if self.stations is not None:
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


@dataclass(frozen=True, eq=False)
class Frames:
    """Camera poses at the trigger instants; every array has shape (N,). ENU metres, radians;
    roll + right wing down, pitch + nose up, yaw counter-clockwise from east (unwrapped)."""

    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    yaw_rad: np.ndarray

    def __len__(self) -> int:
        return int(self.t_s.shape[0])


@dataclass(frozen=True, eq=False)
class CoverageResult:
    """How much of the field the usable frames saw.

    coverage: covered share of the field's (raster) area, 0..1. Areas in m^2 count whole cells
    whose centre is inside the field: field_area_m2 = covered_area_m2 + gap_area_m2.
    gaps: the uncovered parts of the field as unions of raster cells (cell-aligned, so they may
    extend past the field's edge by up to half a cell), largest first; pieces smaller than
    `min_gap_area_m2` are left out of `gaps` but still counted in gap_area_m2.
    count: (ny, nx) int32, number of usable frames that saw each cell; in_field: (ny, nx) bool.
    origin_xy: the raster's lower-left corner (ENU m); cell (j, i) spans
    [x0 + i r, x0 + (i + 1) r] x [y0 + j r, y0 + (j + 1) r].
    frames: every triggered pose; usable: (n_frames,) bool; footprints_xy: (K, 4, 2) the
    footprints of the usable frames (counter-clockwise), K = n_usable_frames.
    """

    coverage: float
    covered_area_m2: float
    field_area_m2: float
    gap_area_m2: float
    gaps: tuple[Polygon, ...]
    count: np.ndarray
    in_field: np.ndarray
    origin_xy: tuple[float, float]
    resolution_m: float
    n_frames: int
    n_usable_frames: int
    footprints_xy: np.ndarray
    frames: Frames
    usable: np.ndarray


# --------------------------------------------------------------------------- frames


def _trigger_times(t_s: np.ndarray, s_m: np.ndarray, trigger: Trigger) -> np.ndarray:
    """Trigger instants over a track with times t_s (increasing) and horizontal distance s_m."""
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
    """The instants a flown track fires `stations` (sorted; see `_station_fires`)."""
    return _station_fires(t_s, x_m, y_m, stations)[0]


def _station_fires(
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


def _frames_from_track(
    t_s: np.ndarray,
    x_m: np.ndarray,
    y_m: np.ndarray,
    z_m: np.ndarray,
    roll_rad: np.ndarray,
    pitch_rad: np.ndarray,
    yaw_rad: np.ndarray,
    trigger: Trigger,
    s_track_m: np.ndarray | None = None,
) -> Frames:
    """Frames at the trigger instants. With stations: a planned track (`s_track_m`, its
    samples' distance along the trajectory) fires at the stations' s, a flown one where it
    crosses them (`station_times`)."""
    if t_s.shape[0] < 2:
        raise ValueError("a track needs at least two samples to trigger frames")
    if np.any(np.diff(t_s) <= 0.0):
        raise ValueError("track times must be strictly increasing")
    st = trigger.stations
    s_m = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x_m), np.diff(y_m)))])
    if st is None:
        tt = _trigger_times(t_s, s_m, trigger)
    else:
        if s_track_m is not None:
            tt = np.interp(st.s_m, s_track_m, t_s)
            ends = np.array(
                [
                    (tt[st.pass_id == i].min(), tt[st.pass_id == i].max())
                    for i in np.unique(st.pass_id)
                ]
            ).reshape(-1, 2)
        else:
            tt, ends = _station_fires(t_s, x_m, y_m, st)
        if st.between is not None:  # the timer (or odometer) keeps firing in the turns
            tb = _trigger_times(t_s, s_m, st.between)
            on_pass = np.any(
                (tb[:, None] >= ends[None, :, 0]) & (tb[:, None] <= ends[None, :, 1]), 1
            )
            tt = np.sort(np.concatenate([tt, tb[~on_pass]]))

    def at(v: np.ndarray) -> np.ndarray:
        return np.interp(tt, t_s, v)

    return Frames(
        t_s=tt,
        x_m=at(x_m),
        y_m=at(y_m),
        z_m=at(z_m),
        roll_rad=at(np.unwrap(roll_rad)),
        pitch_rad=at(pitch_rad),
        yaw_rad=at(np.unwrap(yaw_rad)),
    )


def frames_from_log(log: FlightLog, trigger: Trigger) -> Frames:
    """Camera poses at the trigger instants of a flown log (linear interpolation; roll and yaw
    unwrapped first). Uses the ENU position (z above the flat ground) and the attitude. A
    trigger by stations fires where the flown track crosses them (`station_times`)."""
    return _frames_from_track(
        log.t_s,
        np.asarray(log.x_m, dtype=float),
        np.asarray(log.y_m, dtype=float),
        np.asarray(log.z_m, dtype=float),
        np.asarray(log.roll_rad, dtype=float),
        np.asarray(log.pitch_rad, dtype=float),
        np.asarray(log.yaw_rad, dtype=float),
        trigger,
    )


def frames_from_plan(
    samples_or_trajectory: TrajectorySamples | Trajectory,
    airspeed_mps: float,
    trigger: Trigger,
    pitch_trim_rad: float = 0.0,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
) -> Frames:
    """Camera poses at the trigger instants of a planned path flown ideally at `airspeed_mps`:
    bank from the curvature, pitch = flight-path angle + `pitch_trim_rad` (the level-cruise
    pitch), yaw = path yaw; in a steady wind (east, north m/s; the air's velocity) the ground
    speed, crab and bank of the wind triangle (module docstring)."""
    if not (math.isfinite(airspeed_mps) and airspeed_mps > 0.0):
        raise ValueError(f"airspeed_mps must be positive, got {airspeed_mps}")
    st = trigger.stations
    if isinstance(samples_or_trajectory, Trajectory):
        smp = samples_or_trajectory.sample(_PLAN_STEP_M)
        if st is not None:  # the stations are samples: their frames are not interpolated
            smp = samples_or_trajectory.sample_at(np.union1d(smp.s_m, st.s_m))
    elif st is not None:
        raise ValueError("a trigger by stations needs the planned Trajectory, not samples")
    elif isinstance(samples_or_trajectory, TrajectorySamples):
        smp = samples_or_trajectory
    else:
        raise ValueError("evaluate_plan needs a Trajectory or TrajectorySamples")
    x = np.asarray(smp.x_m, dtype=float)
    y = np.asarray(smp.y_m, dtype=float)
    z = np.asarray(smp.z_m, dtype=float)
    # Drop repeated samples (zero-length steps), then time = 3D length / airspeed.
    step = np.hypot(np.hypot(np.diff(x), np.diff(y)), np.diff(z))
    keep = np.concatenate([[True], step > 1e-9])
    x, y, z = x[keep], y[keep], z[keep]
    kappa = np.asarray(smp.curvature_1pm, dtype=float)[keep]
    if not (math.isfinite(pitch_trim_rad) and abs(pitch_trim_rad) < math.pi / 6):
        raise ValueError(f"pitch_trim_rad must be within +-30 deg, got {pitch_trim_rad}")
    gamma = np.asarray(smp.gamma_rad, dtype=float)[keep]
    pitch = gamma + pitch_trim_rad
    yaw = np.asarray(smp.yaw_rad, dtype=float)[keep]
    wx, wy = (float(w) for w in wind_enu_mps[:2])
    if not (math.isfinite(wx) and math.isfinite(wy)):
        raise ValueError(f"wind_enu_mps must be finite, got {wind_enu_mps}")
    if wx == 0.0 and wy == 0.0:
        t = np.concatenate([[0.0], np.cumsum(step[keep[1:]])]) / airspeed_mps
        roll = -np.arctan(airspeed_mps**2 * kappa / G_MPS2)
        return _frames_from_track(t, x, y, z, roll, pitch, yaw, trigger, smp.s_m[keep])
    v_h = airspeed_mps * np.cos(gamma)
    w_left = wy * np.cos(yaw) - wx * np.sin(yaw)
    if np.any(np.abs(w_left) >= v_h):
        raise ValueError(
            f"a wind of {math.hypot(wx, wy):.1f} m/s blows across the path at or above the "
            f"horizontal airspeed ({float(v_h.min()):.1f} m/s): the path cannot be flown"
        )
    vg = ground_speed(yaw, v_h, (wx, wy))
    if np.any(vg <= 0.0):
        raise ValueError(f"a wind of {math.hypot(wx, wy):.1f} m/s stops the aircraft on the path")
    dh = np.hypot(np.diff(x), np.diff(y))
    t = np.concatenate([[0.0], np.cumsum(dh / (0.5 * (vg[1:] + vg[:-1])))])
    head = crab_heading(yaw, v_h, (wx, wy))
    roll = -np.arctan(vg**2 * kappa / (G_MPS2 * np.cos(head - yaw)))
    return _frames_from_track(
        t, x, y, z, roll, pitch, np.unwrap(head), trigger, np.asarray(smp.s_m, dtype=float)[keep]
    )


# --------------------------------------------------------------------------- raster


@dataclass(frozen=True)
class _Grid:
    x0: float
    y0: float
    r: float
    nx: int
    ny: int


def _field_polygon(field_xy, holes_xy: Sequence = ()) -> Polygon:
    pts = np.asarray(field_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3 or not np.all(np.isfinite(pts)):
        raise ValueError("field_xy must be three or more finite (x, y) vertices")
    poly = Polygon(pts, [np.asarray(h, dtype=float) for h in holes_xy])
    if not poly.is_valid or poly.area <= 0.0:
        raise ValueError("field_xy is not a valid simple polygon with positive area")
    return poly


def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def _occluded(
    cam: np.ndarray,
    px: np.ndarray,
    py: np.ndarray,
    ring: np.ndarray,
    height_m: float,
    pz: np.ndarray | float = 0.0,
) -> np.ndarray:
    """For lines of sight from cameras cam (M, 3) to ground points (px, py) (M,), whether they
    pass through the prism (ring (E+1, 2) closed, height_m) below its top.

    Height falls linearly from cam z to 0 along the sight line, so the part below the top is
    the 2D segment from Q = C + t_H (P - C), t_H = clip((z - H) / (z - z_P), 0, 1) (z_P = 0 on
    flat ground, the terrain's height at P otherwise), to P. It meets the
    prism iff that segment crosses an edge of the polygon or P lies inside it (exact in 2D).
    """
    cz = cam[:, 2]
    # with terrain, the ground point is at height pz and the line falls from cz to pz
    th = np.clip((cz - height_m) / np.maximum(cz - pz, 1e-12), 0.0, 1.0)
    qx = cam[:, 0] + th * (px - cam[:, 0])
    qy = cam[:, 1] + th * (py - cam[:, 1])
    hit = np.zeros(px.shape, dtype=bool)
    inside = np.zeros(px.shape, dtype=bool)
    for (ax, ay), (bx, by) in itertools.pairwise(ring):
        # Signs, not products: products of tiny orientations underflow to 0.
        s1 = np.sign(_orient(ax, ay, bx, by, qx, qy))
        s2 = np.sign(_orient(ax, ay, bx, by, px, py))
        s3 = np.sign(_orient(qx, qy, px, py, ax, ay))
        s4 = np.sign(_orient(qx, qy, px, py, bx, by))
        hit |= (s1 * s2 <= 0.0) & (s3 * s4 <= 0.0) & ~((s1 == 0.0) & (s2 == 0.0))
        # Crossing number for P (half-open rule on y).
        if ay != by:
            up = (ay <= py) != (by <= py)
            xint = ax + (py - ay) * (bx - ax) / (by - ay)
            inside ^= up & (px < xint)
    return hit | inside


@dataclass(frozen=True, eq=False)
class _Rays:
    """Terrain mode: cell-centre ground heights (ny, nx), camera-to-ENU rotations (K, 3, 3) and
    the tangents of the half fields of view (along track, across track)."""

    ground: np.ndarray
    rot: np.ndarray
    tan_along: float
    tan_across: float


def _rasterise(
    fp: np.ndarray,
    cam: np.ndarray,
    obstacles: Sequence[Obstacle],
    grid: _Grid,
    rays: _Rays | None = None,
) -> np.ndarray:
    """Count raster (ny, nx) of how many footprints fp (K, 4, 2, counter-clockwise) saw each
    cell, each footprint tested over its bounding-box window with four half-planes.

    With `rays` (terrain), fp only bounds the windows (K, M, 2), and a cell is seen when the
    ray from the camera to its ground point (x, y, g(x, y)) lies inside the view pyramid:
    in camera coordinates d = C^T (P - C_pos), |d_x / d_z| <= tan(fov_y / 2) and
    |d_y / d_z| <= tan(fov_x / 2), d_z > 0 (exact ray casting of the pinhole; the terrain does
    not hide itself: no hill occludes a valley behind it)."""
    nx, ny, r = grid.nx, grid.ny, grid.r
    counts = np.zeros(nx * ny, dtype=np.int64)
    if fp.shape[0] == 0:
        return counts.reshape(ny, nx).astype(np.int32)
    # Cell windows: centres inside each footprint's bounding box, clipped to the raster.
    lo, hi = fp.min(axis=1), fp.max(axis=1)
    i0 = np.clip(np.ceil((lo[:, 0] - grid.x0) / r - 0.5), 0, nx).astype(np.int64)
    i1 = np.clip(np.floor((hi[:, 0] - grid.x0) / r - 0.5), -1, nx - 1).astype(np.int64)
    j0 = np.clip(np.ceil((lo[:, 1] - grid.y0) / r - 0.5), 0, ny).astype(np.int64)
    j1 = np.clip(np.floor((hi[:, 1] - grid.y0) / r - 0.5), -1, ny - 1).astype(np.int64)
    w, h = i1 - i0 + 1, j1 - j0 + 1
    live = (w > 0) & (h > 0)
    if not np.any(live):
        return counts.reshape(ny, nx).astype(np.int32)
    fp, cam, i0, j0, w, h = fp[live], cam[live], i0[live], j0[live], w[live], h[live]
    rot = rays.rot[live] if rays is not None else None

    # Which frames could have a line of sight through each obstacle: the region spanned by
    # the camera's ground point and its footprint meets the obstacle's bounding box.
    span_lo = np.minimum(lo[live], cam[:, :2])
    span_hi = np.maximum(hi[live], cam[:, :2])
    obs = []
    for ob in obstacles:
        if ob.height_m <= 0.0:
            continue
        ring = np.asarray(ob.polygon_xy, dtype=float)
        ring = np.vstack([ring, ring[:1]])
        blo, bhi = ring.min(axis=0), ring.max(axis=0)
        near = np.all((span_lo <= bhi) & (span_hi >= blo), axis=1)
        if np.any(near):
            obs.append((ring, float(ob.height_m), blo, bhi, near))

    # Chunks of frames, sorted by window side, padded to the chunk's largest window.
    side = np.maximum(w, h)
    order = np.argsort(side, kind="stable")
    a, k_all = 0, order.shape[0]
    while a < k_all:
        # Largest b with (b - a) * side[order[b - 1]]^2 <= budget (monotone in b).
        cost = np.arange(1, k_all - a + 1) * side[order[a:]] ** 2
        b = a + max(1, int(np.searchsorted(cost, _CELL_BUDGET, side="right")))
        idx = order[a:b]
        a = b
        hw, ww = int(h[idx].max()), int(w[idx].max())
        jj = j0[idx, None] + np.arange(hw)  # (k, H)
        ii = i0[idx, None] + np.arange(ww)  # (k, W)
        yc = (grid.y0 + (jj + 0.5) * r)[:, :, None]
        xc = (grid.x0 + (ii + 0.5) * r)[:, None, :]
        inside = (
            ((np.arange(hw) < h[idx, None])[:, :, None])
            & ((np.arange(ww) < w[idx, None])[:, None, :])
        )
        if rays is None:
            q = fp[idx]
            for e in range(4):
                px, py = q[:, e, 0, None, None], q[:, e, 1, None, None]
                ex = q[:, (e + 1) % 4, 0, None, None] - px
                ey = q[:, (e + 1) % 4, 1, None, None] - py
                inside &= ex * (yc - py) - ey * (xc - px) >= 0.0
        else:
            jc = np.clip(jj, 0, ny - 1)[:, :, None]
            ic = np.clip(ii, 0, nx - 1)[:, None, :]
            gz = rays.ground[jc, ic]
            c3 = cam[idx]
            dx = xc - c3[:, 0, None, None]
            dy = yc - c3[:, 1, None, None]
            dz = gz - c3[:, 2, None, None]
            rr = rot[idx]
            cxv = rr[:, 0, 0, None, None] * dx + rr[:, 1, 0, None, None] * dy
            cxv = cxv + rr[:, 2, 0, None, None] * dz
            cyv = rr[:, 0, 1, None, None] * dx + rr[:, 1, 1, None, None] * dy
            cyv = cyv + rr[:, 2, 1, None, None] * dz
            czv = rr[:, 0, 2, None, None] * dx + rr[:, 1, 2, None, None] * dy
            czv = czv + rr[:, 2, 2, None, None] * dz
            inside &= czv > 0.0
            inside &= np.abs(cxv) <= rays.tan_along * czv
            inside &= np.abs(cyv) <= rays.tan_across * czv
        for ring, height, blo, bhi, near in obs:
            nk = near[idx]
            if not np.any(nk):
                continue
            f, jw, iw = np.nonzero(inside & nk[:, None, None])
            cx = grid.x0 + (ii[f, iw] + 0.5) * r
            cy = grid.y0 + (jj[f, jw] + 0.5) * r
            c3 = cam[idx][f]
            # Only sight lines whose bounding box meets the obstacle's can hit it.
            cand = (
                (np.minimum(cx, c3[:, 0]) <= bhi[0])
                & (np.maximum(cx, c3[:, 0]) >= blo[0])
                & (np.minimum(cy, c3[:, 1]) <= bhi[1])
                & (np.maximum(cy, c3[:, 1]) >= blo[1])
            )
            if not np.any(cand):
                continue
            sel = np.flatnonzero(cand)
            pz = 0.0
            if rays is not None:
                pz = rays.ground[jj[f[sel], jw[sel]], ii[f[sel], iw[sel]]]
            occ = _occluded(c3[sel], cx[sel], cy[sel], ring, height, pz)
            sel = sel[occ]
            inside[f[sel], jw[sel], iw[sel]] = False
        flat = jj[:, :, None] * nx + ii[:, None, :]
        counts += np.bincount(flat[inside], minlength=nx * ny)
    return counts.reshape(ny, nx).astype(np.int32)


def _gap_polygons(gap: np.ndarray, grid: _Grid, min_area_m2: float) -> tuple[Polygon, ...]:
    """Union of the gap cells as polygons (row runs of cells, then a union)."""
    if not np.any(gap):
        return ()
    padded = np.zeros((gap.shape[0], gap.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = gap
    d = np.diff(padded, axis=1)
    rs, cs = np.nonzero(d == 1)
    _, ce = np.nonzero(d == -1)  # same row-major order, so runs pair up
    r = grid.r
    boxes = shapely.box(
        grid.x0 + cs * r, grid.y0 + rs * r, grid.x0 + ce * r, grid.y0 + (rs + 1) * r
    )
    union = shapely.union_all(boxes)
    parts = [p for p in shapely.get_parts(union) if isinstance(p, Polygon)]
    parts = [p for p in parts if p.area >= min_area_m2]
    parts.sort(key=lambda p: (-p.area, p.bounds))
    return tuple(parts)


def _no_usable_message(
    frames: Frames,
    valid: np.ndarray,
    alt_ok: np.ndarray,
    tilt_ok: np.ndarray,
    coverage_alt_m: float,
    alt_band_m: float,
    max_tilt_rad: float,
) -> str:
    z = frames.z_m
    return (
        f"no usable camera frames among {len(frames)}: "
        f"{int(np.sum(~alt_ok))} outside the altitude band "
        f"[{coverage_alt_m - alt_band_m:.2f}, {coverage_alt_m + alt_band_m:.2f}] m "
        f"(frames flew at {np.nanmin(z):.2f}..{np.nanmax(z):.2f} m), "
        f"{int(np.sum(~tilt_ok))} over the tilt limit {math.degrees(max_tilt_rad):.1f} deg, "
        f"{int(np.sum(~valid))} with a corner ray at or above the horizon or below ground"
    )


def _rasterise_on_terrain(
    frames: Frames,
    usable: np.ndarray,
    cam: np.ndarray,
    camera: CameraSpec,
    obstacles: Sequence[Obstacle],
    grid: _Grid,
    terrain: Terrain,
) -> np.ndarray:
    """`_rasterise` with rays cast onto the terrain; windows bound the footprints on the
    lowest and highest ground of the raster (the view pyramid between them)."""
    xc = grid.x0 + (np.arange(grid.nx) + 0.5) * grid.r
    yc = grid.y0 + (np.arange(grid.ny) + 0.5) * grid.r
    ground = terrain.height_m(xc[None, :], yc[:, None])
    g_lo, g_hi = float(ground.min()) - 1.0, float(ground.max()) + 1.0
    u = usable
    args = (frames.roll_rad[u], frames.pitch_rad[u], frames.yaw_rad[u])
    lo_fp, _ = ground_footprints(camera, cam[:, 0], cam[:, 1], cam[:, 2] - g_lo, *args)
    hi_z = np.maximum(cam[:, 2] - g_hi, 1e-3)
    hi_fp, _ = ground_footprints(camera, cam[:, 0], cam[:, 1], hi_z, *args)
    win = np.concatenate([lo_fp, hi_fp], axis=1)
    rot = body_to_enu(*args) @ camera_to_body(camera)  # ENU <- camera
    lifted = [
        dataclasses.replace(ob, height_m=ob.height_m + terrain.max_under_m(ob.polygon_xy))
        for ob in obstacles
    ]
    rays = _Rays(ground, rot, math.tan(camera.fov_y_rad / 2.0), math.tan(camera.fov_x_rad / 2.0))
    return _rasterise(win, cam, lifted, grid, rays)


def evaluate_frames(
    frames: Frames,
    field_xy,
    camera: CameraSpec,
    coverage_alt_m: float,
    *,
    obstacles: Sequence[Obstacle] = (),
    alt_band_m: float = 2.0,
    max_tilt_rad: float = math.radians(15.0),
    resolution_m: float = 0.5,
    min_gap_area_m2: float = 1.0,
    holes_xy: Sequence = (),
    terrain: Terrain | None = None,
) -> CoverageResult:
    """The shared code path of `evaluate_log` and `evaluate_plan`, over given camera poses.

    `holes_xy`: rings cut out of the field (not to be covered: they do not count toward its
    area). `terrain`: the ground (`planner.geometry.terrain.Terrain`); the altitude band is then
    about
    the height above the ground under the aircraft, the rays are cast onto the terrain, and
    obstacle heights are above the highest ground under their footprint."""
    if not (math.isfinite(coverage_alt_m) and coverage_alt_m > 0.0):
        raise ValueError(f"coverage_alt_m must be positive, got {coverage_alt_m}")
    if not (math.isfinite(alt_band_m) and alt_band_m >= 0.0):
        raise ValueError(f"alt_band_m must be non-negative, got {alt_band_m}")
    if not (0.0 < max_tilt_rad < math.pi / 2):
        raise ValueError(f"max_tilt_rad must be in (0, pi/2), got {max_tilt_rad}")
    if not (math.isfinite(resolution_m) and resolution_m > 0.0):
        raise ValueError(f"resolution_m must be positive, got {resolution_m}")
    if len(frames) == 0:
        raise ValueError("no camera frames were triggered")
    field = _field_polygon(field_xy, holes_xy)
    for ob in obstacles:
        if len(ob.polygon_xy) < 3:
            raise ValueError(f"obstacle {ob.name!r} needs three or more vertices")

    g_nadir = 0.0 if terrain is None else terrain.height_m(frames.x_m, frames.y_m)
    fp, valid = ground_footprints(
        camera, frames.x_m, frames.y_m, frames.z_m - g_nadir, frames.roll_rad, frames.pitch_rad,
        frames.yaw_rad,
    )  # fmt: skip

    # Does the flight see the field at all? (track or any footprint meets it)
    pts = np.column_stack([frames.x_m, frames.y_m])
    track = LineString(pts) if len(frames) > 1 else Point(pts[0])
    fp_polys = shapely.polygons(fp[valid])
    if not (track.intersects(field) or bool(np.any(shapely.intersects(fp_polys, field)))):
        raise ValueError(
            "the flight's track and camera footprints do not overlap the field at all "
            "(wrong frame or origin?)"
        )

    alt_ok = np.abs(frames.z_m - g_nadir - coverage_alt_m) <= alt_band_m
    tilt_ok = (np.abs(frames.roll_rad) <= max_tilt_rad) & (np.abs(frames.pitch_rad) <= max_tilt_rad)
    usable = valid & alt_ok & tilt_ok
    if not np.any(usable):
        raise ValueError(
            _no_usable_message(
                frames, valid, alt_ok, tilt_ok, coverage_alt_m, alt_band_m, max_tilt_rad
            )
        )

    xmin, ymin, xmax, ymax = field.bounds
    r = float(resolution_m)
    grid = _Grid(
        x0=xmin,
        y0=ymin,
        r=r,
        nx=max(1, math.ceil((xmax - xmin) / r - 1e-9)),
        ny=max(1, math.ceil((ymax - ymin) / r - 1e-9)),
    )
    xc = grid.x0 + (np.arange(grid.nx) + 0.5) * r
    yc = grid.y0 + (np.arange(grid.ny) + 0.5) * r
    shapely.prepare(field)
    in_field = shapely.contains_xy(field, xc[None, :], yc[:, None])
    n_field = int(np.sum(in_field))
    if n_field == 0:
        raise ValueError("field_xy is smaller than one raster cell; use a finer resolution_m")

    cam = np.column_stack([frames.x_m, frames.y_m, frames.z_m])[usable]
    if terrain is None:
        count = _rasterise(fp[usable], cam, obstacles, grid)
    else:
        count = _rasterise_on_terrain(frames, usable, cam, camera, obstacles, grid, terrain)
    covered = in_field & (count > 0)
    n_cov = int(np.sum(covered))
    cell = r * r
    gap = in_field & ~covered
    return CoverageResult(
        coverage=n_cov / n_field,
        covered_area_m2=n_cov * cell,
        field_area_m2=n_field * cell,
        gap_area_m2=(n_field - n_cov) * cell,
        gaps=_gap_polygons(gap, grid, min_gap_area_m2),
        count=count,
        in_field=in_field,
        origin_xy=(grid.x0, grid.y0),
        resolution_m=r,
        n_frames=len(frames),
        n_usable_frames=int(np.sum(usable)),
        footprints_xy=fp[usable],
        frames=frames,
        usable=usable,
    )


def evaluate_log(
    log: FlightLog,
    field_xy,
    camera: CameraSpec,
    trigger: Trigger,
    coverage_alt_m: float,
    *,
    obstacles: Sequence[Obstacle] = (),
    alt_band_m: float = 2.0,
    max_tilt_rad: float = math.radians(15.0),
    resolution_m: float = 0.5,
    min_gap_area_m2: float = 1.0,
    holes_xy: Sequence = (),
    terrain: Terrain | None = None,
) -> CoverageResult:
    """Coverage a flown log achieved over the field (see the module docstring)."""
    if len(log) < 2:
        raise ValueError("flight log needs at least two samples")
    return evaluate_frames(
        frames_from_log(log, trigger),
        field_xy,
        camera,
        coverage_alt_m,
        obstacles=obstacles,
        alt_band_m=alt_band_m,
        max_tilt_rad=max_tilt_rad,
        resolution_m=resolution_m,
        min_gap_area_m2=min_gap_area_m2,
        holes_xy=holes_xy,
        terrain=terrain,
    )


def evaluate_plan(
    samples_or_trajectory: TrajectorySamples | Trajectory,
    airspeed_mps: float,
    field_xy,
    camera: CameraSpec,
    trigger: Trigger,
    coverage_alt_m: float,
    *,
    obstacles: Sequence[Obstacle] = (),
    alt_band_m: float = 2.0,
    max_tilt_rad: float = math.radians(15.0),
    resolution_m: float = 0.5,
    min_gap_area_m2: float = 1.0,
    holes_xy: Sequence = (),
    terrain: Terrain | None = None,
    pitch_trim_rad: float = 0.0,
    wind_enu_mps: tuple[float, ...] = (0.0, 0.0),
) -> CoverageResult:
    """Coverage a planned path would achieve flown ideally at `airspeed_mps` in the steady
    `wind_enu_mps` (default none), with the body pitched `pitch_trim_rad` above the flight path
    (the level-cruise pitch)."""
    return evaluate_frames(
        frames_from_plan(
            samples_or_trajectory, airspeed_mps, trigger, pitch_trim_rad, wind_enu_mps
        ),
        field_xy,
        camera,
        coverage_alt_m,
        obstacles=obstacles,
        alt_band_m=alt_band_m,
        max_tilt_rad=max_tilt_rad,
        resolution_m=resolution_m,
        min_gap_area_m2=min_gap_area_m2,
        holes_xy=holes_xy,
        terrain=terrain,
    )
