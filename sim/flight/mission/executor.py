"""A MAVLink mission run as ArduPlane's AUTO mode runs it: AP_Mission's sequencing, ArduPlane's
waypoint completion, altitude slope, loiters and DO commands. Re-implemented from ArduPilot's
documentation (ardupilot.org: "Mission Commands", "Plane: Waypoint navigation"; the MAVLink
common message set's command definitions) and the published behaviour of AP_Mission::update,
Plane::set_next_WP, Plane::verify_nav_wp, Plane::setup_glide_slope and the loiter verifiers of
ArduPlane 4.5. No code was copied.

Sequencing (AP_Mission::update, run at `nav_rate_hz`, 10 Hz in ArduPlane's scheduler):
- one NAV command is active at a time; when it completes, the next NAV command starts in the
  same update, and the DO commands between the two run after it: the first in that update, the
  next one update later, then one every second update (each immediate DO command is started in
  one update and verified complete in the next);
- DO commands before the first NAV command run the same way from the mission's start.
Legs (Plane::set_next_WP): the first leg starts at the aircraft's position; each later leg
starts at the previous target ("the previous target as the leg's start"); a leg after a loiter
starts where the aircraft leaves the circle.
Waypoint completion (Plane::verify_nav_wp): reached within the acceptance distance, param2 of
the item if > 0, else AP_L1_Control's turn_distance(WP_RADIUS, next turn angle), the next turn
angle being the change of bearing from this leg to the next (90 degrees when the next NAV item
has no position); or passed: beyond the finish line through the target at right angles to the
leg. With WP_MAX_RADIUS > 0 a waypoint farther than that does not complete (the leg restarts at
the aircraft when it passes the finish line). Param3 > 0 (pass-by): the target moves that far
beyond the waypoint along the leg and only the finish line completes it.
Altitude (Plane::setup_glide_slope in AUTO): above 20 m, or when descending, the target slides
linearly from the leg's start altitude to the target's with the along-leg proportion (clamped
to [0, 1]); otherwise the target's altitude at once.
Terrain-relative targets (MAV_FRAME_GLOBAL_TERRAIN_ALT, `LocalItem.terrain_alt`; Plane's
set_target_altitude_location, set_offset_altitude_location, lookahead_adjustment and
AP_Terrain, `sim.flight.mission.terrain`): the glide slope runs between the heights above the
terrain (the leg's start: the previous terrain target's height, else the start's height above
the terrain the vehicle knows), "descending" compares heights above the terrain, and the target
is the terrain under the aircraft plus that height plus the lookahead. A loiter's terrain
target is the terrain under the aircraft plus its height.
Loiters (Plane::do_loiter_* and verify_loiter_*, ModeLoiter::isHeadingLinedUp): the angle
flown about the centre is counted from the moment the circle is reached. NAV_LOITER_UNLIM (17)
never completes; NAV_LOITER_TURNS (18) once more than param1 turns (0 allowed: at once) are
flown; NAV_LOITER_TIME (19) param1 seconds after the circle is reached; NAV_LOITER_TO_ALT (31)
once within 5 m of its altitude. Radius: param3 (param2 for 31; NAV_LOITER_TIME always
WP_LOITER_RAD), 0 meaning WP_LOITER_RAD; the sign gives the direction (negative:
counter-clockwise), also WP_LOITER_RAD's. After that condition every loiter (17 excepted) goes on
until the ground course is within 10 degrees of the bearing to the next NAV item's position,
plus 10 degrees per full turn flown since the condition was met; it leaves at once when there is
no next NAV item or its position lies within 1.05 |WP_LOITER_RAD| of the centre. The leg after a
loiter starts where the aircraft left the circle when param4 (xtrack) > 0, else at the centre.
DO commands modelled: DO_CHANGE_SPEED (178; speed type 0 airspeed, -2 back to cruise),
DO_SET_CAM_TRIGG_DIST (206), DO_DIGICAM_CONTROL (203, param5 = 1: one photo). NAV_RETURN_TO_LAUNCH
ends the flight (as completion), NAV_TAKEOFF is taken as complete (the flight starts airborne).
`check_mission` refuses what would change the flight if ignored and lists what is ignored.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from sim.flight.mission.ap_l1 import ApL1
from sim.flight.mission.camera import DistanceCamera
from sim.flight.mission.params import ArduPlaneParams
from sim.flight.mission.terrain import TerrainGrid, lookahead_adjustment_m

NAV_WAYPOINT = 16
NAV_LOITER_UNLIM = 17
NAV_LOITER_TURNS = 18
NAV_LOITER_TIME = 19
NAV_RETURN_TO_LAUNCH = 20
NAV_LAND = 21
NAV_TAKEOFF = 22
NAV_LOITER_TO_ALT = 31
DO_JUMP = 177
DO_CHANGE_SPEED = 178
DO_DIGICAM_CONTROL = 203
DO_SET_CAM_TRIGG_DIST = 206

NAV_MODELLED = frozenset(
    {
        NAV_WAYPOINT,
        NAV_LOITER_UNLIM,
        NAV_LOITER_TURNS,
        NAV_LOITER_TIME,
        NAV_RETURN_TO_LAUNCH,
        NAV_TAKEOFF,
        NAV_LOITER_TO_ALT,
    }
)
DO_MODELLED = frozenset({DO_CHANGE_SPEED, DO_DIGICAM_CONTROL, DO_SET_CAM_TRIGG_DIST})
# Commands that change where the aircraft flies: flying the mission without them would verify
# a different flight, so they are refused rather than ignored.
FLIGHT_CHANGING = frozenset({DO_JUMP, NAV_LAND, 84, 85, 92, 93, 94, 112, 113, 114, 115, 189})
# MAV_CMD ids below 100 are NAV commands (MAVLink's numbering).
NAV_ID_MAX = 99
GLIDE_SLOPE_MIN_ALT_M = 20.0
NAV_STEP_S = 0.1  # ArduPlane's navigation update (10 Hz)
LOITER_ALT_TOLERANCE_M = 5.0
LOITER_HEADING_TOL_RAD = math.radians(10.0)
LOITER_NEXT_INSIDE_FACTOR = 1.05  # next position within this many WP_LOITER_RAD: leave at once
LOITERS_WITH_EXIT = frozenset({NAV_LOITER_TURNS, NAV_LOITER_TIME, NAV_LOITER_TO_ALT})


@dataclass(frozen=True)
class LocalItem:
    """A mission item in the local ENU frame: `seq` its number in the file (home is 0),
    `command` the MAV_CMD id, `params` param1..param4, x_m / y_m / z_m the position (z above the
    ENU datum, or above the terrain when `terrain_alt`) for NAV items with a position, else 0."""

    seq: int
    command: int
    params: tuple[float, float, float, float]
    x_m: float = 0.0
    y_m: float = 0.0
    z_m: float = 0.0
    param5: float = 0.0
    terrain_alt: bool = False  # z_m is the height above the terrain (MAV_FRAME_GLOBAL_TERRAIN_ALT)

    @property
    def is_nav(self) -> bool:
        return self.command <= NAV_ID_MAX


def check_mission(items: Sequence[LocalItem]) -> tuple[str, ...]:
    """Names of the ignored commands (for one warning line); raises ValueError naming the first
    item whose command would change the flight (DO_JUMP, landing, ...) or is an unknown NAV
    command, or when the mission has no NAV item."""
    ignored = []
    for it in items:
        if it.command in FLIGHT_CHANGING or (it.is_nav and it.command not in NAV_MODELLED):
            raise ValueError(
                f"mission item {it.seq}: command {it.command} changes the flight and is not "
                "modelled (DO_JUMP, landings and other NAV commands are refused)"
            )
        if not it.is_nav and it.command not in DO_MODELLED:
            ignored.append(f"item {it.seq} (command {it.command})")
    if not any(it.is_nav for it in items):
        raise ValueError("the mission has no NAV command to fly")
    return tuple(ignored)


def _bearing(ax: float, ay: float, bx: float, by: float) -> float:
    """ENU yaw of the direction from a to b [rad]."""
    return math.atan2(by - ay, bx - ax)


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


LOITER_SUM_MIN_RAD = math.radians(0.01)  # ArduPlane counts the loiter angle in centidegrees
TURNS_RADIUS_BYTE_MAX = 255  # NAV_LOITER_TURNS stores its radius in one byte, x10 above 255 m


def loiter_turns(it: LocalItem) -> float:
    """NAV_LOITER_TURNS's turns: param1, 0 to 255 (AP_Mission stores it in one byte)."""
    return float(min(TURNS_RADIUS_BYTE_MAX, max(0, int(it.params[0]))))


def loiter_radius_param(it: LocalItem) -> float:
    """The signed radius a loiter item flies (0: WP_LOITER_RAD): param2 of NAV_LOITER_TO_ALT,
    param3 of NAV_LOITER_TURNS / UNLIM (whole metres, in steps of 10 m above 255 m, as AP_Mission
    stores it), none for NAV_LOITER_TIME (ArduPlane flies it at WP_LOITER_RAD)."""
    if it.command == NAV_LOITER_TIME:
        return 0.0
    if it.command == NAV_LOITER_TO_ALT:
        return float(it.params[1])
    r = abs(it.params[2])
    stored = (
        float(int(r))
        if r <= TURNS_RADIUS_BYTE_MAX
        else 10.0 * min(TURNS_RADIUS_BYTE_MAX, int(r * 0.1))
    )
    return math.copysign(stored, it.params[2]) if stored else 0.0


@dataclass(frozen=True)
class NavTarget:
    """What the executor asks of the laws this update: `kind` "leg" (fly from `a_xy` to `b_xy`)
    or "loiter" (about `b_xy` at `radius_m`, `direction` +1 clockwise), `alt_m` the altitude
    target, `gamma_rad` its slope along the leg, `airspeed_mps` the airspeed target."""

    kind: str
    a_xy: tuple[float, float]
    b_xy: tuple[float, float]
    alt_m: float
    gamma_rad: float
    airspeed_mps: float
    radius_m: float = 0.0
    direction: int = 1


class MissionExecutor:
    """Runs `items` (LocalItem, in order) with `params`; `update` once per navigation step.

    State read by the autopilot and the log: `target` (NavTarget), `nav_index` (index into
    items of the active NAV command), `finished`, `camera` (its photos), `events` (dicts with
    t_s, kind, detail: waypoints reached, DO commands run), `leg_along_m` / `done_m` (the
    distance along the current leg and the planned length of the legs done)."""

    def __init__(
        self,
        items: Sequence[LocalItem],
        params: ArduPlaneParams,
        l1: ApL1,
        terrain: TerrainGrid | None = None,
    ) -> None:
        check_mission(items)
        if terrain is None and any(it.terrain_alt for it in items):
            raise ValueError("the mission has terrain-relative items and no terrain was given")
        self.terrain = terrain
        self.prev_agl_m = 0.0  # the leg's start above the terrain (terrain-relative legs)
        self.lookahead_m = 0.0
        self.items = tuple(items)
        self.params = params
        self.l1 = l1
        self.camera = DistanceCamera(params.cam_max_roll_deg, params.cam_interval_min_s)
        self.airspeed_mps = params.airspeed_cruise_mps
        self.events: list[dict] = []
        self.finished = False
        self.nav_index = -1
        self.do_queue: list[LocalItem] = []
        self.do_cooldown = 0
        self.prev_xyz = (0.0, 0.0, 0.0)
        self.next_xyz = (0.0, 0.0, 0.0)
        self.crosstrack_next = False
        self.turn_angle_deg = 90.0
        self.loiter_sum_rad = 0.0
        self.loiter_last_bearing: float | None = None
        self.loiter_reached_t_s: float | None = None
        self.loiter_condition_met = False
        self.loiter_heading_sum0_rad = 0.0
        self.leg_along_m = 0.0
        self.done_m = 0.0
        self.target: NavTarget | None = None
        self.next_terrain = False  # the active target is terrain-relative

    def _agl_of(self, xyz: tuple[float, float, float], was_target: bool) -> float:
        """Height above the terrain of a leg's start: a terrain-relative target's own z, else
        its z less the terrain under it."""
        if was_target and self.next_terrain:
            return xyz[2]
        assert self.terrain is not None
        return xyz[2] - float(self.terrain.height_m(xyz[0], xyz[1]))

    # ------------------------------------------------------------------ sequencing

    def _event(self, t_s: float, kind: str, detail: str) -> None:
        self.events.append({"t_s": float(t_s), "kind": kind, "detail": detail})

    def start(self, t_s: float, x_m: float, y_m: float, z_m: float) -> None:
        """Begin at the mission's first item with the aircraft at (x, y, z)."""
        self.next_xyz = (x_m, y_m, z_m)
        self._advance(t_s, 0, (x_m, y_m, z_m))

    def _advance(self, t_s: float, start: int, pos: tuple[float, float, float]) -> None:
        """Make the first NAV item at or after `start` active; queue the DO items before it."""
        k = start
        while k < len(self.items) and not self.items[k].is_nav:
            self.do_queue.append(self.items[k])
            k += 1
        if k >= len(self.items):
            self.finished = True
            self._event(t_s, "mission_complete", "no NAV item left")
            return
        self.nav_index = k
        self._start_nav(t_s, self.items[k], pos)

    def _next_nav(self, after: int) -> LocalItem | None:
        for it in self.items[after + 1 :]:
            if it.is_nav:
                return it
        return None

    def _start_nav(self, t_s: float, it: LocalItem, pos: tuple[float, float, float]) -> None:
        if it.command in (NAV_RETURN_TO_LAUNCH,):
            self.finished = True
            self._event(t_s, "mission_complete", f"item {it.seq}: return to launch ends the flight")
            return
        if it.command == NAV_TAKEOFF:
            self._event(t_s, "takeoff_skipped", f"item {it.seq}: airborne already")
            self._complete_nav(t_s, pos)
            return
        old_next = self.next_xyz
        self.prev_xyz = old_next if self.crosstrack_next else pos
        if it.terrain_alt:
            self.prev_agl_m = self._agl_of(self.prev_xyz, self.crosstrack_next)
        self.next_terrain = it.terrain_alt
        self.crosstrack_next = True
        self.next_xyz = (it.x_m, it.y_m, it.z_m)
        self.loiter_sum_rad = 0.0
        self.loiter_last_bearing = None
        self.loiter_reached_t_s = None
        self.loiter_condition_met = False
        self.loiter_heading_sum0_rad = 0.0
        nxt = self._next_nav(self.nav_index)
        self.turn_angle_deg = 90.0
        if nxt is not None and nxt.command == NAV_WAYPOINT and it.command == NAV_WAYPOINT:
            c_now = _bearing(*self.prev_xyz[:2], *self.next_xyz[:2])
            c_next = _bearing(it.x_m, it.y_m, nxt.x_m, nxt.y_m)
            self.turn_angle_deg = math.degrees(_wrap_pi(c_next - c_now))

    def _complete_nav(self, t_s: float, pos: tuple[float, float, float]) -> None:
        it = self.items[self.nav_index]
        a, b = self.prev_xyz, self.next_xyz
        self.done_m += math.hypot(b[0] - a[0], b[1] - a[1])
        d = math.hypot(pos[0] - it.x_m, pos[1] - it.y_m)
        self._event(t_s, "nav_complete", f"item {it.seq} (command {it.command}) at {d:.1f} m")
        if it.command in LOITERS_WITH_EXIT and it.params[3] > 0.0:
            # xtrack: the next leg starts where the aircraft leaves the circle
            self.next_xyz = pos
        self._advance(t_s, self.nav_index + 1, pos)

    # ------------------------------------------------------------------ DO commands

    def _run_do(self, t_s: float, it: LocalItem, x_m: float, y_m: float) -> None:
        p1, p2, p3, _ = it.params
        if it.command == DO_SET_CAM_TRIGG_DIST:
            self.camera.set_trigger_distance(p1, p3 >= 1.0, t_s, x_m, y_m)
            detail = f"camera trigger distance {p1:g} m" + (", photo now" if p3 >= 1.0 else "")
        elif it.command == DO_DIGICAM_CONTROL:
            if it.param5 >= 1.0:
                self.camera.take_picture(t_s, x_m, y_m)
            detail = "digicam control" + (": photo" if it.param5 >= 1.0 else "")
        elif it.command == DO_CHANGE_SPEED:
            p = self.params
            if int(p1) == 0 and p2 == -2.0:
                self.airspeed_mps = p.airspeed_cruise_mps
            elif int(p1) == 0 and p.airspeed_min_mps <= p2 <= p.airspeed_max_mps:
                self.airspeed_mps = float(p2)
            detail = f"speed type {int(p1)}: {p2:g} m/s -> airspeed {self.airspeed_mps:g} m/s"
        else:
            detail = "ignored (not modelled)"
        self._event(t_s, "do_command", f"item {it.seq} (command {it.command}): {detail}")

    def _do_step(self, t_s: float, x_m: float, y_m: float) -> None:
        """AP_Mission's DO slot: start one queued command, then a verify update after it."""
        if self.do_cooldown > 0:
            self.do_cooldown -= 1
            return
        if self.do_queue:
            self._run_do(t_s, self.do_queue.pop(0), x_m, y_m)
            self.do_cooldown = 1

    # ------------------------------------------------------------------ navigation

    def update(
        self,
        dt_s: float,
        t_s: float,
        x_m: float,
        y_m: float,
        z_m: float,
        vx_mps: float,
        vy_mps: float,
        yaw_rad: float,
    ) -> NavTarget | None:
        """One navigation step; returns the target the laws fly (None once finished)."""
        if self.finished:
            return None
        pos = (x_m, y_m, z_m)
        it = self.items[self.nav_index]
        if it.command == NAV_WAYPOINT:
            done = self._waypoint(dt_s, it, pos, vx_mps, vy_mps, yaw_rad)
        else:
            done = self._loiter(t_s, it, pos, vx_mps, vy_mps, yaw_rad)
        if done:
            self._complete_nav(t_s, pos)
            if self.do_queue and self.do_cooldown == 0:
                self._do_step(t_s, x_m, y_m)  # the first DO runs in the completing update
                self.do_cooldown = 0  # ...and is verified in this same update
            if self.finished:
                return None
            # the new NAV command is flown from the next update on (ArduPlane starts it now and
            # verifies it, which updates the L1 law, in the next navigation call)
        else:
            self._do_step(t_s, x_m, y_m)
        return self.target

    def _alt_target(
        self, pos: tuple[float, float, float], vx: float = 0.0, vy: float = 0.0
    ) -> tuple[float, float, float]:
        """(altitude target, its slope angle along the leg, proportion) of the glide slope."""
        if self.next_terrain:
            return self._terrain_alt_target(pos, vx, vy)
        a, b = self.prev_xyz, self.next_xyz
        dx, dy = b[0] - a[0], b[1] - a[1]
        n2 = dx * dx + dy * dy
        prop = 1.0 if n2 < 1e-12 else ((pos[0] - a[0]) * dx + (pos[1] - a[1]) * dy) / n2
        descending = b[2] < pos[2]
        if not (pos[2] > GLIDE_SLOPE_MIN_ALT_M or descending) or n2 < 1e-12:
            return b[2], 0.0, prop
        p = min(1.0, max(0.0, prop))
        gamma = math.atan2(b[2] - a[2], math.sqrt(n2)) if 0.0 < prop < 1.0 else 0.0
        return a[2] + (b[2] - a[2]) * p, gamma, prop

    def _terrain_alt_target(
        self, pos: tuple[float, float, float], vx: float, vy: float
    ) -> tuple[float, float, float]:
        """The terrain-relative target (`sim.flight.mission.terrain`): the glide slope between
        the leg's heights above the terrain, on the terrain under the aircraft, plus the
        lookahead; its slope is the demand's along the ground velocity over one navigation
        update (ArduPlane's TECS takes the rate of its height demand)."""
        grid = self.terrain
        assert grid is not None
        a, b = self.prev_xyz, self.next_xyz
        dx, dy = b[0] - a[0], b[1] - a[1]
        n2 = dx * dx + dy * dy
        prop = 1.0 if n2 < 1e-12 else ((pos[0] - a[0]) * dx + (pos[1] - a[1]) * dy) / n2
        h = float(grid.height_m(pos[0], pos[1]))
        a_agl, b_agl = self.prev_agl_m, b[2]
        glide = (pos[2] > GLIDE_SLOPE_MIN_ALT_M or b_agl < pos[2] - h) and n2 >= 1e-12
        p = min(1.0, max(0.0, prop)) if glide else 1.0
        agl = a_agl + (b_agl - a_agl) * p
        gs = math.hypot(vx, vy)
        self.lookahead_m = lookahead_adjustment_m(
            grid,
            pos[0],
            pos[1],
            _bearing(pos[0], pos[1], b[0], b[1]),
            math.hypot(b[0] - pos[0], b[1] - pos[1]),
            self.params.terrain_lookahd_m,
            self.params.tecs_clmb_max_mps,
            gs,
            (b_agl - a_agl) if glide else 0.0,
        )
        slope = 0.0
        if gs > 1e-6:
            step = gs * NAV_STEP_S
            ahead = float(grid.height_m(pos[0] + vx * NAV_STEP_S, pos[1] + vy * NAV_STEP_S))
            slope = (ahead - h) / step
        if glide and 0.0 < prop < 1.0:
            slope += (b_agl - a_agl) / math.sqrt(n2)
        return h + agl + self.lookahead_m, math.atan(slope), prop

    def _waypoint(self, dt_s, it: LocalItem, pos, vx, vy, yaw) -> bool:
        a, b = self.prev_xyz, self.next_xyz
        accept_m = float(int(it.params[1])) if it.params[1] > 0.0 else 0.0
        passby_m = float(int(it.params[2])) if it.params[2] > 0.0 else 0.0
        bx, by = b[0], b[1]
        if passby_m > 0.0:
            c = _bearing(a[0], a[1], bx, by)
            bx, by = bx + passby_m * math.cos(c), by + passby_m * math.sin(c)
        self.l1.update_waypoint(dt_s, (a[0], a[1]), (bx, by), pos[0], pos[1], vx, vy, yaw)
        alt, gamma, prop = self._alt_target(pos, vx, vy)
        leg = math.hypot(bx - a[0], by - a[1])
        self.leg_along_m = min(max(prop, 0.0), 1.0) * math.hypot(b[0] - a[0], b[1] - a[1])
        self.target = NavTarget("leg", (a[0], a[1]), (bx, by), alt, gamma, self.airspeed_mps)
        dist = math.hypot(pos[0] - bx, pos[1] - by)
        past = leg > 1e-9 and ((pos[0] - a[0]) * (bx - a[0]) + (pos[1] - a[1]) * (by - a[1])) >= (
            leg * leg
        )
        p = self.params
        if p.wp_max_radius_m > 0.0 and dist > p.wp_max_radius_m:
            if past and passby_m == 0.0:
                self.prev_xyz = pos
            return False
        if accept_m == 0.0 and passby_m == 0.0:
            accept_m = self.l1.turn_distance_m(p.wp_radius_m, self.turn_angle_deg)
        return dist <= accept_m or past

    def _loiter(self, t_s: float, it: LocalItem, pos, vx, vy, yaw) -> bool:
        p = self.params
        r_raw = loiter_radius_param(it)
        radius = abs(r_raw) if r_raw != 0.0 else abs(p.wp_loiter_rad_m)
        sign = r_raw if r_raw != 0.0 else p.wp_loiter_rad_m
        direction = -1 if sign < 0.0 else 1
        radius = max(radius, 1.0)
        c = (it.x_m, it.y_m)
        self.l1.update_loiter(c, radius, direction, pos[0], pos[1], vx, vy, yaw)
        z = it.z_m
        if it.terrain_alt and self.terrain is not None:  # above the terrain under the aircraft
            z += float(self.terrain.height_m(pos[0], pos[1]))
        self.target = NavTarget(
            "loiter", c, c, z, 0.0, self.airspeed_mps, radius_m=radius, direction=direction
        )
        if self.l1.on_circle and self.loiter_reached_t_s is None:
            self.loiter_reached_t_s = t_s
        bearing = math.atan2(c[1] - pos[1], c[0] - pos[0])
        if self.loiter_reached_t_s is not None:
            if self.loiter_last_bearing is not None:
                # clockwise (direction +1) decreases the ENU bearing
                delta = _wrap_pi(bearing - self.loiter_last_bearing)
                self.loiter_sum_rad += -delta * direction
            self.loiter_last_bearing = bearing
        if not self.loiter_condition_met:
            self.loiter_condition_met = self._loiter_condition(t_s, it, pos)
            if not self.loiter_condition_met:
                return False
            self.loiter_heading_sum0_rad = self.loiter_sum_rad
        return self._heading_to_next(it, pos, vx, vy)

    def _loiter_condition(self, t_s: float, it: LocalItem, pos) -> bool:
        if it.command == NAV_LOITER_UNLIM or self.loiter_reached_t_s is None:
            return False
        if self.loiter_sum_rad <= LOITER_SUM_MIN_RAD:  # ArduPlane: sum_cd > 1
            return False
        if it.command == NAV_LOITER_TURNS:  # and on the circle now (reached_loiter_target)
            return self.l1.on_circle and self.loiter_sum_rad > 2.0 * math.pi * loiter_turns(it)
        if it.command == NAV_LOITER_TIME:
            return t_s - self.loiter_reached_t_s >= it.params[0]
        z = pos[2]
        if it.terrain_alt and self.terrain is not None:
            z -= float(self.terrain.height_m(pos[0], pos[1]))
        return abs(z - it.z_m) <= LOITER_ALT_TOLERANCE_M  # NAV_LOITER_TO_ALT

    def _heading_to_next(self, it: LocalItem, pos, vx: float, vy: float) -> bool:
        nxt = self._next_nav(self.nav_index)
        if nxt is None or nxt.command in (NAV_RETURN_TO_LAUNCH, NAV_TAKEOFF):
            return True
        inside = LOITER_NEXT_INSIDE_FACTOR * abs(self.params.wp_loiter_rad_m)
        if math.hypot(nxt.x_m - it.x_m, nxt.y_m - it.y_m) < inside:
            return True
        course = math.atan2(vy, vx)
        err = abs(_wrap_pi(_bearing(pos[0], pos[1], nxt.x_m, nxt.y_m) - course))
        turns_since = math.floor(
            abs(self.loiter_sum_rad - self.loiter_heading_sum0_rad) / (2 * math.pi)
        )
        return err <= LOITER_HEADING_TOL_RAD * (1.0 + turns_since)
