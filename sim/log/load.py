"""Load a flight log from any file the project reads: .npz, .mcap, .tlog, ArduPilot .bin.

The coverage evaluation of a flight (thesis 000_1dbc527427ca7ccc, ch. 5: the camera footprints
along the flown track, from position and attitude) needs only the position and attitude columns
of a `FlightLog`; `load_flight_log` gives one for every supported format, so
`skysweep evaluate` works on a simulated flight's `.npz` or `.mcap` and on a real autopilot's
telemetry or DataFlash log alike.

- `.npz`: `FlightLog.load_npz`, exact.
- `.mcap`: `sim.log.mcap.reading.read_flight_mcap`, exact (the `/telemetry` channel).
- `.tlog` (MAVLink telemetry, QGC / MAVProxy framing): `sim.log.mavlink_io.read_tlog`, at
  GLOBAL_POSITION_INT times and precisions (1e-7 deg, mm, cm/s; ATTITUDE and VFR_HUD
  interpolated).
- `.bin` (ArduPilot DataFlash): `sim.log.mavlink_io.read_dataflash` (pymavlink's DFReader):
  GPS messages of instance 0 with a 3-D fix (Status >= 3 when the field is there) give t,
  lat/lon (deg), Alt (m AMSL), Spd, GCrs (deg clockwise from north) and VZ (m/s, down); ATT
  Roll/Pitch/Yaw (deg, Yaw clockwise from north) is interpolated at the GPS times (yaw
  unwrapped).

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

Every failure raises ValueError with a one-line message that starts with the file's path:
unknown extension, a truncated or corrupt file (what was read, what is missing), no position
data.
"""

from __future__ import annotations

import os
import zipfile
import zlib
from pathlib import Path

import numpy as np

from sim.errors import describe_exception
from sim.geo.geodesy import DEFAULT_ORIGIN, Origin, check_origin
from sim.inputs import file_kind_problem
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


def log_file_problem(path: Path) -> str | None:
    """Why `path` is no flight log to open ("no such flight log file", or a FIFO, a device, a
    folder named as what it is: `sim.inputs.file_kind_problem`, which opens nothing), None for
    a regular file."""
    if path.is_file():
        return None
    if not path.exists():
        return "no such flight log file"
    return file_kind_problem(path, "flight log")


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
    problem = log_file_problem(path)
    if problem is not None:
        raise ValueError(f"{path}: {problem}")
    if suffix == ".npz":
        return _load_npz(path)
    if suffix == ".mcap":
        from sim.log.mcap.reading import read_flight_mcap

        return read_flight_mcap(path, allow_truncated=allow_truncated)
    if suffix == ".tlog":
        from sim.log.mavlink_io import read_tlog

        return _from_geodetic(
            read_tlog(path, origin, allow_truncated=allow_truncated), "tlog", path
        )
    from sim.log.mavlink_io import read_dataflash

    return _from_geodetic(
        read_dataflash(path, origin, allow_truncated=allow_truncated), "dataflash", path
    )


def _load_npz(path: Path) -> FlightLog:
    size = path.stat().st_size
    try:
        return FlightLog.load_npz(path)
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError) as e:
        raise ValueError(
            f"{path}: truncated or corrupt .npz: read {size} bytes, the zip directory or a "
            f"column's data is missing ({describe_exception(e)})"
        ) from None
    except (KeyError, ValueError) as e:
        raise ValueError(f"{path}: not a FlightLog .npz ({e})") from None


def _from_geodetic(c: dict[str, np.ndarray], source: str, path: Path) -> FlightLog:
    """A FlightLog from the columns of read_tlog / read_dataflash, unknown columns filled."""
    t = np.asarray(c["t_ns"], dtype=np.int64)
    n = t.shape[0]
    if n == 0:
        raise ValueError(f"{path}: {source} log has no position data")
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
