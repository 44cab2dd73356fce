"""MAVLink files through pymavlink: QGC WPL 110 missions and .tlog telemetry logs.

The planned coverage tour (thesis 000_1dbc527427ca7ccc, ch. 4: covering segments joined by
Dubins maneuvers) is flown by a real autopilot as a MAVLink mission (MAV_CMD_NAV_WAYPOINT
items, mavlink.io "Mission Protocol" and "File Formats"), and a flight is replayed in ground
stations from a telemetry log. This module holds the MAVLink side; `sim.export` builds the
mission items from a plan.

- `write_wpl` / `read_wpl`: the plain-text "QGC WPL 110" mission file. Line 0 is the home
  position (frame 0, MAV_FRAME_GLOBAL, altitude above mean sea level), the other lines are the
  mission items; fields are tab-separated: INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 X/LAT Y/LON
  Z/ALT AUTOCONTINUE. Latitude and longitude are written with 8 decimals (1.1 mm), other values
  with 6. `read_wpl` reads any WPL 110 file back with pymavlink's `mavwp.MAVWPLoader`.
- `write_tlog` / `read_tlog`: the telemetry log as QGroundControl and MAVProxy write it: every
  MAVLink frame is prefixed by its receive time, an 8-byte big-endian unsigned integer of
  microseconds since the Unix epoch (the flight's start time, `start_unix_s`, plus the log
  time). Written: HEARTBEAT, SYS_STATUS and MISSION_CURRENT (1 Hz, MISSION_CURRENT also when
  the item changes), GLOBAL_POSITION_INT, GPS_RAW_INT, ATTITUDE with body rates, VFR_HUD (every
  log row, or at `rate_hz`). `read_tlog` reads it with
  `mavutil.mavlink_connection` after checking the framing itself, so a file cut mid-frame is
  reported instead of silently shortened.

Conversions (MAVLink is NED, headings clockwise from north; the project is ENU, yaw
counter-clockwise from east): heading psi = pi/2 - yaw; velocity (north, east, down) =
(vy, vx, -vz); GLOBAL_POSITION_INT lat/lon in 1e-7 deg, alt (origin alt_m + z_m) and
relative_alt (z_m, above home on flat ground) in mm, velocities in cm/s, hdg in cdeg;
ATTITUDE roll/pitch/yaw in float32 radians (roll + right wing down, pitch + nose up, as in the
log) and rollspeed/pitchspeed/yawspeed, the body rates p, q, r (FRD, rad/s) from the Euler
angle rates (`body_rates`: p = phi' - psi' sin theta, q = theta' cos phi + psi' sin phi cos
theta, r = psi' cos phi cos theta - theta' sin phi; Stevens & Lewis, Aircraft Control and
Simulation, eq. 1.4-4); VFR_HUD airspeed/groundspeed float32 m/s, heading integer degrees,
throttle integer percent. GPS_RAW_INT: a 3-D fix with the position of GLOBAL_POSITION_INT, vel
the groundspeed in cm/s, cog the course over ground atan2(v_east, v_north) in cdeg (65535, unknown,
below 0.5 m/s), eph/epv 100 (HDOP/VDOP 1.0) and 12 satellites (a simulated receiver: no
error model). SYS_STATUS: gyro, accelerometer, magnetometer, barometer, airspeed and GPS
present, enabled and healthy; battery unknown (-1). MISSION_CURRENT seq: the active
trajectory primitive (`primitive`, 0 before the first), as the mission item of a flight that
follows a mission. Those are the precisions a round trip keeps.
"""

from __future__ import annotations

import math
import os
import struct
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pymavlink import mavutil, mavwp

from sim.atomic import write_bytes, write_text
from sim.errors import describe_exception
from sim.geo.geodesy import DEFAULT_ORIGIN, Origin, check_origin, geodetic_to_enu
from sim.log.flightlog import FlightLog

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_SET_CAM_TRIGG_DIST = 206
MAV_FRAME_GLOBAL = 0
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
DEFAULT_START_UNIX_S = 1_700_000_000.0  # 2023-11-14T22:13:20Z, a fixed, reproducible epoch


@dataclass(frozen=True)
class MissionItem:
    """One MAVLink mission item. `params` are param1..param7 (x = lat, y = lon, z = alt for
    global frames)."""

    command: int
    frame: int
    params: tuple[float, float, float, float, float, float, float]
    autocontinue: bool = True

    @property
    def is_nav(self) -> bool:
        return self.command == MAV_CMD_NAV_WAYPOINT


# --------------------------------------------------------------------------- WPL


def _fmt(v: float, nd: int) -> str:
    s = f"{float(v):.{nd}f}"
    return "0" if float(s) == 0.0 else s


def wpl_text(home_lat_lon_alt: tuple[float, float, float], items: Sequence[MissionItem]) -> str:
    """The QGC WPL 110 text of a mission: home at index 0, then `items`."""
    lat, lon, alt = home_lat_lon_alt
    lines = ["QGC WPL 110"]
    rows = [(1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, (0, 0, 0, 0, lat, lon, alt), True)]
    rows += [(0, it.frame, it.command, it.params, it.autocontinue) for it in items]
    for i, (cur, frame, cmd, p, auto) in enumerate(rows):
        if len(p) != 7 or not all(math.isfinite(float(v)) for v in p):
            raise ValueError(f"mission item {i} needs 7 finite params, got {p!r}")
        fields = [str(i), str(cur), str(frame), str(cmd)]
        fields += [_fmt(v, 6) for v in p[:4]]
        fields += [_fmt(p[4], 8), _fmt(p[5], 8), _fmt(p[6], 6), "1" if auto else "0"]
        lines.append("\t".join(fields))
    return "\n".join(lines) + "\n"


def write_wpl(
    path: str | os.PathLike,
    home_lat_lon_alt: tuple[float, float, float],
    items: Sequence[MissionItem],
) -> None:
    """Write a QGC WPL 110 mission file atomically."""
    write_text(path, wpl_text(home_lat_lon_alt, items))


@dataclass(frozen=True)
class WplMission:
    """A mission read back: the home item and the rest, as pymavlink read them."""

    home: MissionItem
    items: tuple[MissionItem, ...]


def read_wpl(path: str | os.PathLike) -> WplMission:
    """Read a WPL 110 file with pymavlink's MAVWPLoader."""
    loader = mavwp.MAVWPLoader()
    try:
        n = loader.load(str(path))
    except (OSError, mavwp.MAVWPError, ValueError) as e:
        raise ValueError(f"{path}: not a readable QGC WPL file ({e})") from None
    if n == 0:
        raise ValueError(f"{path}: WPL file has no items (not even home)")
    out = []
    for i in range(n):
        w = loader.wp(i)
        params = (w.param1, w.param2, w.param3, w.param4, w.x, w.y, w.z)
        out.append(
            MissionItem(
                int(w.command), int(w.frame), tuple(float(v) for v in params), bool(w.autocontinue)
            )
        )
    return WplMission(home=out[0], items=tuple(out[1:]))


# --------------------------------------------------------------------------- tlog


def _wrap_pi(a: np.ndarray) -> np.ndarray:
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def _clip_int(v: np.ndarray, lo: int, hi: int) -> np.ndarray:
    return np.clip(np.round(np.nan_to_num(np.asarray(v, dtype=float))), lo, hi).astype(np.int64)


def _rows_at_rate(t_ns: np.ndarray, rate_hz: float) -> np.ndarray:
    """Indices of the rows sent at `rate_hz`: the first row and each row at least 1 / rate_hz
    after the previous one sent."""
    step = round(1e9 / rate_hz)
    rows, last = [], None
    for i, t in enumerate(t_ns.tolist()):
        if last is None or t - last >= step:
            rows.append(i)
            last = t
    return np.asarray(rows)


def body_rates(log: FlightLog) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, q, r) body rates in rad/s (FRD: roll, pitch, yaw rates) from the log's attitude
    (module docstring), the Euler rates by central differences over the log time."""
    phi, theta = log.roll_rad.astype(float), log.pitch_rad.astype(float)
    psi = np.unwrap(np.pi / 2.0 - log.yaw_rad.astype(float))  # NED heading
    if len(log) < 2:
        z = np.zeros(len(log))
        return z, z.copy(), z.copy()
    t = log.t_ns.astype(float) * 1e-9
    dphi, dtheta, dpsi = (np.gradient(np.unwrap(a), t) for a in (phi, theta, psi))
    p = dphi - dpsi * np.sin(theta)
    q = dtheta * np.cos(phi) + dpsi * np.sin(phi) * np.cos(theta)
    r = dpsi * np.cos(phi) * np.cos(theta) - dtheta * np.sin(phi)
    return p, q, r


# SYS_STATUS sensor bits: 3-D gyro, accelerometer, magnetometer, absolute and differential
# pressure, GPS (MAV_SYS_STATUS_SENSOR)
_SENSORS = 0x01 | 0x02 | 0x04 | 0x08 | 0x10 | 0x20


def _sys_status(ml):
    return ml.MAVLink_sys_status_message(
        _SENSORS, _SENSORS, _SENSORS, 0, 65535, -1, -1, 0, 0, 0, 0, 0, 0
    )


def _tlog_columns(log: FlightLog, alt0: float) -> dict[str, np.ndarray]:
    """The log's columns in the units and integer ranges of the tlog's messages."""
    psi = _wrap_pi(np.pi / 2.0 - log.yaw_rad)
    speed = np.hypot(log.vx_mps, log.vy_mps)
    course = _clip_int(np.degrees(np.arctan2(log.vx_mps, log.vy_mps)) * 100.0, -36000, 36000)
    p, q, r = body_rates(log)
    return {
        "psi": psi,
        "hdg_cdeg": _clip_int(np.degrees(psi) * 100.0, -(10**9), 10**9) % 36000,
        "hud_hdg": _clip_int(np.degrees(psi), -(10**6), 10**6) % 360,
        "lat_e7": _clip_int(log.lat_deg * 1e7, -(2**31), 2**31 - 1),
        "lon_e7": _clip_int(log.lon_deg * 1e7, -(2**31), 2**31 - 1),
        "alt_mm": _clip_int((alt0 + log.z_m) * 1000.0, -(2**31), 2**31 - 1),
        "rel_mm": _clip_int(log.z_m * 1000.0, -(2**31), 2**31 - 1),
        "vn": _clip_int(log.vy_mps * 100.0, -(2**15), 2**15 - 1),
        "ve": _clip_int(log.vx_mps * 100.0, -(2**15), 2**15 - 1),
        "vd": _clip_int(-log.vz_mps * 100.0, -(2**15), 2**15 - 1),
        "thr": _clip_int(log.throttle_norm * 100.0, 0, 65535),
        "vel": _clip_int(log.groundspeed_mps * 100.0, 0, 65534),
        "cog": np.where(speed < 0.5, 65535, course % 36000),
        "seq": np.maximum(log.primitive, 0).astype(np.int64) & 0xFFFF,
        "p": p,
        "q": q,
        "r": r,
    }


def _row_messages(ml, log: FlightLog, c: dict[str, np.ndarray], i: int, tb: int, tus: int, alt0):
    """GLOBAL_POSITION_INT, GPS_RAW_INT, ATTITUDE and VFR_HUD of log row i."""
    tbu = tb & 0xFFFFFFFF
    lat, lon, alt = int(c["lat_e7"][i]), int(c["lon_e7"][i]), int(c["alt_mm"][i])
    return [
        ml.MAVLink_global_position_int_message(
            tbu,
            lat,
            lon,
            alt,
            int(c["rel_mm"][i]),
            int(c["vn"][i]),
            int(c["ve"][i]),
            int(c["vd"][i]),
            int(c["hdg_cdeg"][i]),
        ),
        ml.MAVLink_gps_raw_int_message(
            tus, 3, lat, lon, alt, 100, 100, int(c["vel"][i]), int(c["cog"][i]), 12
        ),
        ml.MAVLink_attitude_message(
            tbu,
            float(log.roll_rad[i]),
            float(log.pitch_rad[i]),
            float(c["psi"][i]),
            float(c["p"][i]),
            float(c["q"][i]),
            float(c["r"][i]),
        ),
        ml.MAVLink_vfr_hud_message(
            float(log.airspeed_mps[i]),
            float(log.groundspeed_mps[i]),
            int(c["hud_hdg"][i]),
            int(c["thr"][i]),
            float(alt0 + log.z_m[i]),
            float(log.vz_mps[i]),
        ),
    ]


def write_tlog(
    path: str | os.PathLike,
    log: FlightLog,
    origin: Origin = DEFAULT_ORIGIN,
    *,
    start_unix_s: float = DEFAULT_START_UNIX_S,
    rate_hz: float | None = None,
    system_id: int = 1,
    photo_times_s: Sequence[float] = (),
) -> int:
    """Write a FlightLog as a MAVLink .tlog (atomically); returns the number of frames.

    Every row is sent unless `rate_hz` is given (then the first row and each row at least
    1 / rate_hz after the previous one sent). HEARTBEAT and SYS_STATUS go out at the first row
    and once a second of log time, MISSION_CURRENT then and whenever the primitive changes.
    `photo_times_s` (seconds of flight time): a CAMERA_FEEDBACK (ArduPilot's, as AP_Camera
    sends it: image index, position AMSL and above home, attitude) with the first row sent at
    or after each photo.
    """
    _lat0, _lon0, alt0 = check_origin(origin)
    n = len(log)
    if n == 0:
        raise ValueError("flight log is empty: nothing to write to the tlog")
    if rate_hz is not None and not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate_hz must be positive, got {rate_hz}")
    t_ns = log.t_ns.astype(np.int64)
    if np.any(np.diff(t_ns) < 0) or t_ns[0] < 0:
        raise ValueError("flight log t_ns must be non-negative and non-decreasing")
    rows = np.arange(n) if rate_hz is None else _rows_at_rate(t_ns, rate_hz)
    ml = mavutil.mavlink
    mav = ml.MAVLink(None, srcSystem=system_id, srcComponent=1)
    start_us = round(start_unix_s * 1e6)
    boot_ms = (t_ns // 1_000_000).astype(np.int64)
    c = _tlog_columns(log, alt0)
    out = bytearray()
    n_frames = 0
    next_hb_ms = None
    last_seq = None
    photos_ns = np.sort(np.round(np.asarray(photo_times_s, dtype=float) * 1e9).astype(np.int64))
    k_photo = 0

    def put(t_us: int, msg) -> None:
        nonlocal n_frames
        out.extend(struct.pack(">Q", t_us))
        out.extend(msg.pack(mav))
        n_frames += 1

    for i in rows.tolist():
        tb = int(boot_ms[i])
        tus = start_us + int(t_ns[i]) // 1000
        if next_hb_ms is None or tb >= next_hb_ms:
            hb = ml.MAVLink_heartbeat_message(
                ml.MAV_TYPE_FIXED_WING,
                ml.MAV_AUTOPILOT_GENERIC,
                ml.MAV_MODE_FLAG_SAFETY_ARMED | ml.MAV_MODE_FLAG_AUTO_ENABLED,
                0,
                ml.MAV_STATE_ACTIVE,
                3,
            )
            put(tus, hb)
            put(tus, _sys_status(ml))
            next_hb_ms = tb + 1000
            last_seq = None  # MISSION_CURRENT once a second too
        if last_seq != int(c["seq"][i]):
            last_seq = int(c["seq"][i])
            put(tus, ml.MAVLink_mission_current_message(last_seq))
        for msg in _row_messages(ml, log, c, i, tb, tus, alt0):
            put(tus, msg)
        while k_photo < len(photos_ns) and photos_ns[k_photo] <= t_ns[i]:
            put(tus, _camera_feedback(ml, log, c, i, tus, k_photo, system_id))
            k_photo += 1
    write_bytes(path, bytes(out))
    return n_frames


def _camera_feedback(
    ml, log: FlightLog, c: dict[str, np.ndarray], i: int, tus: int, k: int, sys_id
):
    """CAMERA_FEEDBACK of photo k (0-based) taken at log row i."""
    return ml.MAVLink_camera_feedback_message(
        tus,
        sys_id,
        0,
        k,
        int(c["lat_e7"][i]),
        int(c["lon_e7"][i]),
        float(c["alt_mm"][i]) / 1000.0,
        float(c["rel_mm"][i]) / 1000.0,
        math.degrees(float(log.roll_rad[i])),
        math.degrees(float(log.pitch_rad[i])),
        math.degrees(float(c["psi"][i])) % 360.0,
        0.0,
        ml.CAMERA_FEEDBACK_PHOTO,
    )


def _check_framing(path: Path, data: bytes) -> tuple[int, int | None]:
    """(complete frames, byte offset where a frame is cut short or None)."""
    pos, n, size = 0, 0, len(data)
    while pos < size:
        if pos + 8 + 2 > size:
            return n, pos
        magic = data[pos + 8]
        plen = data[pos + 9]
        if magic == 0xFE:
            flen = 6 + plen + 2
        elif magic == 0xFD:
            if pos + 8 + 3 > size:
                return n, pos
            flen = 10 + plen + 2 + (13 if data[pos + 10] & 0x01 else 0)
        else:
            raise ValueError(
                f"{path}: not a tlog: byte 0x{magic:02x} at offset {pos + 8} after {n} frames "
                "is not a MAVLink frame start"
            )
        if pos + 8 + flen > size:
            return n, pos
        pos += 8 + flen
        n += 1
    return n, None


def read_tlog(
    path: str | os.PathLike, origin: Origin = DEFAULT_ORIGIN, *, allow_truncated: bool = False
) -> dict[str, np.ndarray]:
    """Read a .tlog back into FlightLog-like columns on the GLOBAL_POSITION_INT time base.

    Columns: t_ns (time_boot_ms, in ns), t_unix_s (the tlog stamp), lat_deg, lon_deg, alt_m
    (AMSL), z_m (relative_alt), x_m, y_m (ENU through `origin`), vx_mps, vy_mps, vz_mps (ENU),
    yaw_rad (ENU); and, when ATTITUDE / VFR_HUD are present, roll_rad, pitch_rad, yaw_rad (from
    ATTITUDE, overriding GLOBAL_POSITION_INT's hdg), airspeed_mps, groundspeed_mps,
    throttle_norm, interpolated (linearly, yaw unwrapped) at the position times.
    """
    path = Path(path)
    check_origin(origin)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ValueError(f"{path}: cannot read ({e})") from None
    if not data:
        raise ValueError(f"{path}: empty tlog, no messages")
    n_frames, cut_at = _check_framing(path, data)
    if cut_at is not None and not allow_truncated:
        raise ValueError(
            f"{path}: truncated tlog: {n_frames} complete frames read, the frame at byte "
            f"{cut_at} is cut short (file ends at byte {len(data)})"
        )
    conn = mavutil.mavlink_connection(str(path), notimestamps=False)
    got: dict[str, list] = {"GLOBAL_POSITION_INT": [], "ATTITUDE": [], "VFR_HUD": []}
    counts: Counter[str] = Counter()
    try:
        while True:
            m = conn.recv_msg()
            if m is None:
                break
            typ = m.get_type()
            counts[typ] += 1
            if typ in got:
                got[typ].append(m)
    finally:
        conn.close()
    seen = ", ".join(f"{k} x{v}" for k, v in sorted(counts.items())) or "nothing"
    if counts.get("BAD_DATA") and not allow_truncated:
        raise ValueError(f"{path}: corrupt tlog: read {seen}")
    gpi = got["GLOBAL_POSITION_INT"]
    if not gpi:
        raise ValueError(f"{path}: no GLOBAL_POSITION_INT (position) messages; read {seen}")
    tb = np.array([m.time_boot_ms for m in gpi], dtype=np.int64)
    lat = np.array([m.lat for m in gpi], dtype=float) * 1e-7
    lon = np.array([m.lon for m in gpi], dtype=float) * 1e-7
    alt = np.array([m.alt for m in gpi], dtype=float) * 1e-3
    rel = np.array([m.relative_alt for m in gpi], dtype=float) * 1e-3
    x, y, _ = geodetic_to_enu(lat, lon, origin[2] + rel, origin)
    hdg = np.array([m.hdg for m in gpi], dtype=float)
    cols: dict[str, np.ndarray] = {
        "t_ns": tb * 1_000_000,
        "t_unix_s": np.array([m._timestamp for m in gpi], dtype=float),
        "lat_deg": lat,
        "lon_deg": lon,
        "alt_m": alt,
        "z_m": rel,
        "x_m": np.asarray(x, dtype=float),
        "y_m": np.asarray(y, dtype=float),
        "vx_mps": np.array([m.vy for m in gpi], dtype=float) * 0.01,
        "vy_mps": np.array([m.vx for m in gpi], dtype=float) * 0.01,
        "vz_mps": -np.array([m.vz for m in gpi], dtype=float) * 0.01,
        "yaw_rad": np.where(hdg == 65535, np.nan, _wrap_pi(np.pi / 2 - np.radians(hdg / 100.0))),
    }
    ts = tb.astype(float)
    att = got["ATTITUDE"]
    if att:
        ta = np.array([m.time_boot_ms for m in att], dtype=float)
        yaw_enu = np.unwrap(np.pi / 2.0 - np.array([m.yaw for m in att], dtype=float))
        cols["roll_rad"] = np.interp(ts, ta, [m.roll for m in att])
        cols["pitch_rad"] = np.interp(ts, ta, [m.pitch for m in att])
        cols["yaw_rad"] = _wrap_pi(np.interp(ts, ta, yaw_enu))
    hud = got["VFR_HUD"]
    if hud:
        # VFR_HUD has no time field: it takes the time of the GLOBAL_POSITION_INT nearest
        # before it in the file (they are written together, one of each per row)
        th = np.array([m._timestamp for m in hud], dtype=float)
        tg = cols["t_unix_s"]
        cols["airspeed_mps"] = np.interp(tg, th, [m.airspeed for m in hud])
        cols["groundspeed_mps"] = np.interp(tg, th, [m.groundspeed for m in hud])
        cols["throttle_norm"] = np.interp(tg, th, [m.throttle / 100.0 for m in hud])
    return cols


# --------------------------------------------------------------------------- DataFlash

_DF_HEAD = b"\xa3\x95"
_DF_FMT = 0x80
_DF_FMT_LEN = 89  # FMT: header(3) Type(B) Length(B) Name(4s) Format(16s) Columns(64s)


def _check_dataflash(path: Path, data: bytes) -> tuple[Counter[str], int | None]:
    """Walk the DataFlash records: (messages per name, offset of a record cut short or None)."""
    lengths = {_DF_FMT: _DF_FMT_LEN}
    names = {_DF_FMT: "FMT"}
    counts: Counter[str] = Counter()
    pos, size = 0, len(data)
    while pos < size:
        if size - pos < 3:
            return counts, pos
        if data[pos : pos + 2] != _DF_HEAD:
            raise ValueError(
                f"{path}: not an ArduPilot DataFlash log: no message header at byte {pos} "
                f"after {sum(counts.values())} messages"
            )
        typ = data[pos + 2]
        if typ not in lengths:
            raise ValueError(
                f"{path}: corrupt DataFlash log: message type {typ} at byte {pos} has no FMT"
            )
        length = lengths[typ]
        if pos + length > size:
            return counts, pos
        if typ == _DF_FMT:
            t, ln, name = struct.unpack_from("<BB4s", data, pos + 3)
            lengths[t] = ln
            names[t] = name.rstrip(b"\0").decode("ascii", "replace")
        counts[names[typ]] += 1
        pos += length
    return counts, None


def _check_gps(path: Path, g: np.ndarray) -> None:
    """The GPS rows (TimeUS, Lat, Lng, Alt, Spd, GCrs, VZ) as a real log can hold them: a time
    whose nanoseconds fit in 64 bits (ArduPilot's microseconds since boot), latitude and
    longitude on the globe, finite numbers; ValueError naming the first row that is not."""
    bad = (
        ~np.all(np.isfinite(g), axis=1)
        | ~(g[:, 0] < 2.0**63 / 1000.0)
        | ~(np.abs(g[:, 1]) <= 90.0)
        | ~(np.abs(g[:, 2]) <= 180.0)
    )
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        row = ", ".join(
            f"{k} {v!r}"
            for k, v in zip(
                ("TimeUS", "Lat", "Lng", "Alt", "Spd", "GCrs", "VZ"), g[i].tolist(), strict=True
            )
        )
        raise ValueError(
            f"{path}: corrupt DataFlash log: GPS message {i} of the 3-D fixes holds {row} "
            "(a time beyond 2^63 ns, a position off the globe or a non-finite number)"
        )


def read_dataflash(
    path: str | os.PathLike, origin: Origin = DEFAULT_ORIGIN, *, allow_truncated: bool = False
) -> dict[str, np.ndarray]:
    """Read an ArduPilot DataFlash .bin log into FlightLog-like columns at the GPS times.

    GPS messages of instance 0 with a 3-D fix (Status >= 3 when the field is there) give t_ns,
    lat_deg, lon_deg, z_m (Alt - origin alt_m), x_m, y_m (ENU through `origin`), groundspeed_mps
    and vx/vy/vz_mps (from Spd, GCrs and VZ); ATT Roll/Pitch/Yaw give roll_rad, pitch_rad and
    yaw_rad (ENU), interpolated at the GPS times (yaw unwrapped). The records are walked first,
    so a record cut short raises ValueError unless `allow_truncated`.
    """
    path = Path(path)
    data = path.read_bytes()
    if not data:
        raise ValueError(f"{path}: empty DataFlash log, no messages")
    counts, cut_at = _check_dataflash(path, data)
    seen = ", ".join(f"{k} x{v}" for k, v in sorted(counts.items())) or "nothing"
    if cut_at is not None and not allow_truncated:
        raise ValueError(
            f"{path}: truncated DataFlash log: read {seen}; the message at byte {cut_at} is cut "
            f"short (file ends at byte {len(data)})"
        )
    if not counts.get("GPS"):
        raise ValueError(f"{path}: no position data (no GPS messages); read {seen}")
    gps, att = [], []
    # pymavlink's DFReader raises bare Exceptions on a corrupt FMT (an unknown format char),
    # AttributeError on a field its FMT does not name: every one is a corrupt log here
    try:
        conn = mavutil.mavlink_connection(str(path))
        try:
            while (m := conn.recv_match(type=["GPS", "ATT"])) is not None:
                if m.get_type() == "GPS":
                    if getattr(m, "I", 0) == 0 and getattr(m, "Status", 3) >= 3:
                        gps.append((m.TimeUS, m.Lat, m.Lng, m.Alt, m.Spd, m.GCrs, m.VZ))
                else:
                    att.append((m.TimeUS, m.Roll, m.Pitch, m.Yaw))
        finally:
            conn.close()
    except Exception as e:
        raise ValueError(
            f"{path}: corrupt DataFlash log ({describe_exception(e)}); read {seen}"
        ) from None
    if not gps:
        raise ValueError(f"{path}: no position data (no GPS message with a 3-D fix); read {seen}")
    g = np.asarray(gps, dtype=float)
    _check_gps(path, g)
    t_us = np.asarray([r[0] for r in gps], dtype=np.int64)
    lat, lon, alt = g[:, 1], g[:, 2], g[:, 3]
    z = alt - origin[2]
    x, y, _ = geodetic_to_enu(lat, lon, alt, origin)
    crs = np.radians(g[:, 5])
    cols: dict[str, np.ndarray] = {
        "t_ns": t_us * 1000,
        "lat_deg": lat,
        "lon_deg": lon,
        "z_m": z,
        "x_m": np.asarray(x, dtype=float),
        "y_m": np.asarray(y, dtype=float),
        "groundspeed_mps": g[:, 4],
        "vx_mps": g[:, 4] * np.sin(crs),
        "vy_mps": g[:, 4] * np.cos(crs),
        "vz_mps": -g[:, 6],
    }
    if att:
        a = np.asarray(att, dtype=float)
        yaw = np.unwrap(np.pi / 2.0 - np.radians(a[:, 3]))
        ts = t_us.astype(float)
        cols["roll_rad"] = np.interp(ts, a[:, 0], np.radians(a[:, 1]))
        cols["pitch_rad"] = np.interp(ts, a[:, 0], np.radians(a[:, 2]))
        cols["yaw_rad"] = (np.interp(ts, a[:, 0], yaw) + np.pi) % (2.0 * np.pi) - np.pi
    return cols
