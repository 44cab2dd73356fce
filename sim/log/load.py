"""Load a flight log from any file the project reads: .npz, .mcap, .tlog, ArduPilot .bin.

The coverage evaluation of a flight (thesis 000_1dbc527427ca7ccc, ch. 5: the camera footprints
along the flown track, from position and attitude) needs only the position and attitude columns
of a `FlightLog`; `load_flight_log` gives one for every supported format, so
`skysweep evaluate` works on a simulated flight's `.npz` or `.mcap` and on a real autopilot's
telemetry or DataFlash log alike.

- `.npz`: `FlightLog.load_npz`, exact.
- `.mcap`: `sim.log.mcap.read_flight_mcap`, exact (the `/telemetry` channel).
- `.tlog` (MAVLink telemetry, QGC / MAVProxy framing): `sim.log.mavlink_io.read_tlog`, at
  GLOBAL_POSITION_INT times and precisions (1e-7 deg, mm, cm/s; ATTITUDE and VFR_HUD
  interpolated).
- `.bin` (ArduPilot DataFlash, read by pymavlink's DFReader): GPS messages of instance 0 with a
  3-D fix (Status >= 3 when the field is there) give t, lat/lon (deg), Alt (m AMSL), Spd, GCrs
  (deg clockwise from north) and VZ (m/s, down); ATT Roll/Pitch/Yaw (deg, Yaw clockwise from
  north) is interpolated at the GPS times (yaw unwrapped).

Positions from .tlog / .bin are geodetic: x_m, y_m come from lat/lon through `origin`
(sim.geo.geodesy, ENU); z_m is the height above the origin (the ground is the flat plane through
the origin, as in the simulator): relative_alt for .tlog, Alt - origin alt_m for .bin;
alt_agl_m = z_m. Time is made to start at 0 at the first position (`meta["t0_source_ns"]`
keeps the log's own first time). Columns the external formats cannot know are filled: the
control surfaces, setpoints and tracking errors (aileron/elevator/rudder_norm, xtrack_m,
alt_err_m, alt_cmd_m, roll/pitch/yaw_cmd_rad, airspeed_cmd_mps, along_track_m) with NaN, and
`primitive` with -1; columns of messages the log does not hold (attitude without ATTITUDE/ATT,
airspeed and throttle without VFR_HUD / in .bin) with NaN, groundspeed then from the velocity.
`meta["source"]` names the format and `meta["filled_columns"]` lists the filled columns.

Every failure raises ValueError with a one-line message: unknown extension, a truncated file
(what was read, what is missing), no position data.
"""

from __future__ import annotations

import os
import struct
import zipfile
from collections import Counter
from pathlib import Path

import numpy as np

from sim.geo.geodesy import DEFAULT_ORIGIN, Origin, check_origin, geodetic_to_enu
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog

SUFFIXES: tuple[str, ...] = (".npz", ".mcap", ".tlog", ".bin")
UNKNOWN_COLUMNS: tuple[str, ...] = (
    "aileron_norm",
    "elevator_norm",
    "rudder_norm",
    "xtrack_m",
    "alt_err_m",
    "alt_cmd_m",
    "roll_cmd_rad",
    "pitch_cmd_rad",
    "yaw_cmd_rad",
    "airspeed_cmd_mps",
    "along_track_m",
)


def load_flight_log(
    path: str | os.PathLike,
    *,
    origin: Origin = DEFAULT_ORIGIN,
    allow_truncated: bool = False,
) -> FlightLog:
    """The FlightLog in `path`, by its extension (see the module docstring).

    `origin` (lat_deg, lon_deg, alt_m) places geodetic positions (.tlog, .bin) in the ENU frame;
    .npz and .mcap carry ENU positions already and ignore it. `allow_truncated` keeps the
    complete part of a cut .mcap / .tlog / .bin instead of raising.
    """
    path = Path(path)
    origin = check_origin(origin)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(
            f"{path}: unknown flight log format {path.suffix or '(no extension)'!r}, expected "
            f"one of {', '.join(SUFFIXES)}"
        )
    if not path.is_file():
        raise ValueError(f"{path}: no such flight log file")
    if suffix == ".npz":
        return _load_npz(path)
    if suffix == ".mcap":
        from sim.log.mcap import read_flight_mcap

        return read_flight_mcap(path, allow_truncated=allow_truncated)
    if suffix == ".tlog":
        from sim.log.mavlink_io import read_tlog

        return _from_geodetic(read_tlog(path, origin, allow_truncated=allow_truncated), "tlog")
    return _from_geodetic(_read_dataflash(path, origin, allow_truncated), "dataflash")


def _load_npz(path: Path) -> FlightLog:
    size = path.stat().st_size
    try:
        return FlightLog.load_npz(path)
    except (zipfile.BadZipFile, EOFError, OSError) as e:
        raise ValueError(
            f"{path}: truncated or corrupt .npz: read {size} bytes, the zip directory or a "
            f"column's data is missing ({type(e).__name__}: {e})"
        ) from None
    except (KeyError, ValueError) as e:
        raise ValueError(f"{path}: not a FlightLog .npz ({e})") from None


def _from_geodetic(c: dict[str, np.ndarray], source: str) -> FlightLog:
    """A FlightLog from the columns of read_tlog / _read_dataflash, unknown columns filled."""
    t = np.asarray(c["t_ns"], dtype=np.int64)
    n = t.shape[0]
    if n == 0:
        raise ValueError(f"{source} log has no position data")
    nan = np.full(n, np.nan)
    cols: dict[str, np.ndarray] = {"t_ns": t - t[0], "primitive": np.full(n, -1, np.int64)}
    filled = list(UNKNOWN_COLUMNS)
    for name in FLOAT_COLUMNS:
        if name in c:
            cols[name] = np.asarray(c[name], dtype=float)
        elif name == "alt_agl_m":
            cols[name] = np.asarray(c["z_m"], dtype=float)
        elif name == "groundspeed_mps":
            cols[name] = np.hypot(c["vx_mps"], c["vy_mps"])
        else:
            cols[name] = nan.copy()
            if name not in UNKNOWN_COLUMNS:
                filled.append(name)
    meta = {
        "source": source,
        "t0_source_ns": int(t[0]),
        "filled_columns": [*filled, "primitive"],
    }
    return FlightLog.from_columns(cols, meta)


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


def _read_dataflash(path: Path, origin: Origin, allow_truncated: bool) -> dict[str, np.ndarray]:
    from pymavlink import mavutil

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
    conn = mavutil.mavlink_connection(str(path))
    gps, att = [], []
    try:
        while (m := conn.recv_match(type=["GPS", "ATT"])) is not None:
            if m.get_type() == "GPS":
                if getattr(m, "I", 0) == 0 and getattr(m, "Status", 3) >= 3:
                    gps.append((m.TimeUS, m.Lat, m.Lng, m.Alt, m.Spd, m.GCrs, m.VZ))
            else:
                att.append((m.TimeUS, m.Roll, m.Pitch, m.Yaw))
    finally:
        conn.close()
    if not gps:
        raise ValueError(f"{path}: no position data (no GPS message with a 3-D fix); read {seen}")
    g = np.asarray(gps, dtype=float)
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
