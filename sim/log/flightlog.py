"""FlightLog: what a flight recorded, as column arrays at a fixed rate.

Every column has shape (N,) and carries its unit in its name. Frames: ENU metres for position
(x east, y north, z up, z above the flat ground at 0), yaw counter-clockwise from +x (ENU), roll
positive right wing down, pitch positive nose up. Time is integer nanoseconds since the flight's
start. A flight MCAP logs it in UTC: `start_time_ns` (the scenario's `start_time`, default
`DEFAULT_START_TIME`, a fixed instant so the same inputs give the same file) plus `t_ns`.

Saved as a documented `.npz` (`save_npz` / `load_npz`): one array per column, plus `meta_json`,
a JSON string of the `meta` dict.
"""

from __future__ import annotations

import datetime as dt
import json
import os
from dataclasses import dataclass, field, fields

import numpy as np

from sim.atomic import atomic_open

FLOAT_COLUMNS: tuple[str, ...] = (
    "x_m",
    "y_m",
    "z_m",
    "lat_deg",
    "lon_deg",
    "alt_agl_m",
    "roll_rad",
    "pitch_rad",
    "yaw_rad",
    "airspeed_mps",
    "groundspeed_mps",
    "vx_mps",
    "vy_mps",
    "vz_mps",
    "throttle_norm",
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
INT_COLUMNS: tuple[str, ...] = ("t_ns", "primitive")

# When a flight starts unless its scenario says (`start_time`): the summer solstice of 2026,
# 10:00 UTC, a documented fixed instant (logs stay byte-identical run after run).
DEFAULT_START_TIME = "2026-06-21T10:00:00Z"


def start_time_ns(iso: str) -> int:
    """Nanoseconds since 1970-01-01T00:00:00Z of an ISO-8601 date-time with a time zone
    ("2026-06-21T10:00:00Z", "2026-06-21T12:00:00+02:00"); ValueError if it is not one."""
    try:
        t = dt.datetime.fromisoformat(iso.strip())
    except ValueError:
        raise ValueError(
            f"not an ISO-8601 date-time: {iso!r} (e.g. {DEFAULT_START_TIME!r})"
        ) from None
    if t.tzinfo is None:
        raise ValueError(f"{iso!r} has no time zone (end it with Z for UTC, or +HH:MM)")
    epoch = dt.datetime(1970, 1, 1, tzinfo=dt.UTC)
    ns = (t - epoch) // dt.timedelta(microseconds=1) * 1000
    if not 0 <= ns < 2**62:
        raise ValueError(f"{iso!r} is before 1970 or too far in the future")
    return ns


DEFAULT_START_TIME_NS = start_time_ns(DEFAULT_START_TIME)


@dataclass(frozen=True)
class FlightLog:
    """Columns of a flight. `primitive` is the index of the active trajectory primitive."""

    t_ns: np.ndarray
    primitive: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    alt_agl_m: np.ndarray
    roll_rad: np.ndarray
    pitch_rad: np.ndarray
    yaw_rad: np.ndarray
    airspeed_mps: np.ndarray
    groundspeed_mps: np.ndarray
    vx_mps: np.ndarray
    vy_mps: np.ndarray
    vz_mps: np.ndarray
    throttle_norm: np.ndarray
    aileron_norm: np.ndarray
    elevator_norm: np.ndarray
    rudder_norm: np.ndarray
    xtrack_m: np.ndarray
    alt_err_m: np.ndarray
    alt_cmd_m: np.ndarray
    roll_cmd_rad: np.ndarray
    pitch_cmd_rad: np.ndarray
    yaw_cmd_rad: np.ndarray
    airspeed_cmd_mps: np.ndarray
    along_track_m: np.ndarray
    meta: dict = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return int(self.t_ns.shape[0])

    @property
    def t_s(self) -> np.ndarray:
        return self.t_ns.astype(float) * 1e-9

    def columns(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "meta"}

    @classmethod
    def from_columns(cls, cols: dict[str, np.ndarray], meta: dict | None = None) -> FlightLog:
        missing = [n for n in (*INT_COLUMNS, *FLOAT_COLUMNS) if n not in cols]
        if missing:
            raise ValueError(f"flight log is missing columns: {', '.join(missing)}")
        kw = {n: np.asarray(cols[n], dtype=np.int64) for n in INT_COLUMNS}
        kw.update({n: np.asarray(cols[n], dtype=float) for n in FLOAT_COLUMNS})
        n0 = kw["t_ns"].shape[0]
        bad = [n for n, a in kw.items() if a.shape != (n0,)]
        if bad:
            raise ValueError(f"flight log columns of unequal length: {', '.join(bad)}")
        return cls(**kw, meta=dict(meta or {}))

    def save_npz(self, path: str | os.PathLike) -> None:
        """Write atomically (`sim.atomic.atomic_open`: a temporary sibling, flushed to disk,
        renamed over `path`; the usual permissions; a failed write leaves no file and names
        `path`)."""
        with atomic_open(path, "wb") as f:
            np.savez_compressed(f, meta_json=np.array(json.dumps(self.meta)), **self.columns())

    @classmethod
    def load_npz(cls, path: str | os.PathLike) -> FlightLog:
        with np.load(path, allow_pickle=False) as z:
            cols = {k: z[k] for k in z.files if k != "meta_json"}
            meta = json.loads(str(z["meta_json"])) if "meta_json" in z.files else {}
        if not isinstance(meta, dict):
            raise ValueError("meta_json is not a JSON object")
        return cls.from_columns(cols, meta)
