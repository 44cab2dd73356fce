"""load_flight_log for every format (sim.log.load): files made here, read back."""

from __future__ import annotations

import errno
import math
import os
import struct

import numpy as np
import pytest

from sim.geo.geodesy import enu_to_geodetic
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
from sim.log.load import UNKNOWN_COLUMNS, load_flight_log
from sim.log.mavlink_io import write_tlog
from sim.log.mcap.flight import write_flight_mcap

ORIGIN = (50.0771, 14.4178, 250.0)


def make_log(n: int = 300, dt_s: float = 0.05) -> FlightLog:
    t = np.arange(n) * dt_s
    yaw = 0.3 * t
    cols = {c: np.sin(np.arange(n) + k) for k, c in enumerate(FLOAT_COLUMNS)}
    cols["x_m"] = 200.0 * np.cos(yaw) - 50.0
    cols["y_m"] = 200.0 * np.sin(yaw) + 10.0
    cols["z_m"] = 40.0 + 3.0 * np.sin(t)
    cols["alt_agl_m"] = cols["z_m"]
    lat, lon, _ = enu_to_geodetic(cols["x_m"], cols["y_m"], cols["z_m"], ORIGIN)
    cols["lat_deg"], cols["lon_deg"] = lat, lon
    cols["roll_rad"] = -0.2 + 0.05 * np.sin(t)
    cols["pitch_rad"] = 0.03 * np.cos(t)
    cols["yaw_rad"] = np.angle(np.exp(1j * (yaw + np.pi / 2)))
    cols["vx_mps"] = -60.0 * np.sin(yaw)
    cols["vy_mps"] = 60.0 * np.cos(yaw)
    cols["groundspeed_mps"] = np.hypot(cols["vx_mps"], cols["vy_mps"])
    cols["throttle_norm"] = 0.5 + 0.2 * np.sin(t)
    cols["t_ns"] = np.round(t * 1e9).astype(np.int64)
    cols["primitive"] = (np.arange(n) // 50).astype(np.int64)
    return FlightLog.from_columns(cols, {"seed": 7})


def same(a: FlightLog, b: FlightLog) -> None:
    for k, v in a.columns().items():
        assert v.dtype == getattr(b, k).dtype and v.tobytes() == getattr(b, k).tobytes(), k


def test_npz_and_mcap_are_exact(tmp_path):
    log = make_log()
    log.save_npz(tmp_path / "f.npz")
    write_flight_mcap(tmp_path / "f.mcap", log, origin=ORIGIN)
    for name in ("f.npz", "f.mcap"):
        back = load_flight_log(tmp_path / name, origin=ORIGIN)
        same(log, back)
        assert back.meta == {"seed": 7}


def test_npz_is_written_as_every_other_output(tmp_path, monkeypatch):
    """save_npz goes through sim.atomic.atomic_open: the usual permissions (not mkstemp's
    0600), a folder made for it, and a write that fails at the disk (full) names the file,
    keeps the one it was to replace and leaves no temporary beside it."""
    old = os.umask(0o022)
    try:
        make_log(50).save_npz(tmp_path / "new" / "f.npz")
    finally:
        os.umask(old)
    path = tmp_path / "new" / "f.npz"
    assert path.stat().st_mode & 0o777 == 0o644
    before = path.read_bytes()

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError) as e:
        make_log(80).save_npz(path)
    assert e.value.errno == errno.ENOSPC and e.value.filename == str(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == ["f.npz"]
    monkeypatch.undo()
    same(make_log(50), load_flight_log(path))


def test_truncated_npz_and_mcap(tmp_path):
    log = make_log(3000)
    log.save_npz(tmp_path / "f.npz")
    data = (tmp_path / "f.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"cut\.npz: truncated or corrupt \.npz: read \d+ bytes"):
        load_flight_log(tmp_path / "cut.npz")
    write_flight_mcap(tmp_path / "f.mcap", log)
    data = (tmp_path / "f.mcap").read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match=r"truncated or corrupt MCAP: read \d+ telemetry rows"):
        load_flight_log(tmp_path / "cut.mcap")


def test_tlog_fills_what_it_cannot_know(tmp_path):
    log = make_log()
    write_tlog(tmp_path / "f.tlog", log, ORIGIN)
    back = load_flight_log(tmp_path / "f.tlog", origin=ORIGIN)
    assert len(back) == len(log)
    np.testing.assert_array_equal(back.t_ns, log.t_ns // 1_000_000 * 1_000_000)
    assert np.max(np.hypot(back.x_m - log.x_m, back.y_m - log.y_m)) < 0.01
    np.testing.assert_allclose(back.z_m, log.z_m, atol=0.5e-3)
    np.testing.assert_array_equal(back.alt_agl_m, back.z_m)
    np.testing.assert_allclose(back.roll_rad, log.roll_rad, atol=1e-6)
    np.testing.assert_allclose(back.airspeed_mps, log.airspeed_mps, rtol=1e-6)
    np.testing.assert_allclose(back.throttle_norm, log.throttle_norm, atol=0.0051)
    assert np.all(back.primitive == -1)
    for c in UNKNOWN_COLUMNS:
        assert np.all(np.isnan(getattr(back, c))), c
    assert back.meta["source"] == "tlog" and "xtrack_m" in back.meta["filled_columns"]
    cut = tmp_path / "cut.tlog"
    cut.write_bytes((tmp_path / "f.tlog").read_bytes()[:-5])
    with pytest.raises(ValueError, match=r"truncated tlog: \d+ complete frames read"):
        load_flight_log(cut, origin=ORIGIN)
    assert len(load_flight_log(cut, origin=ORIGIN, allow_truncated=True)) == len(log)


# ---------------------------------------------------------------- ArduPilot DataFlash .bin

_STRUCT = {"Q": "Q", "B": "B", "L": "i", "f": "f"}


def df_fmt(typ: int, name: str, fmt: str, columns: str) -> bytes:
    length = 3 + struct.calcsize("<" + "".join(_STRUCT[c] for c in fmt))
    body = struct.pack("<BB4s16s64s", typ, length, name.encode(), fmt.encode(), columns.encode())
    return b"\xa3\x95\x80" + body


def df_msg(typ: int, fmt: str, *values) -> bytes:
    return b"\xa3\x95" + bytes([typ]) + struct.pack("<" + "".join(_STRUCT[c] for c in fmt), *values)


GPS_FMT, ATT_FMT = "QBLLffff", "Qffffff"


def make_bin(log: FlightLog, *, with_gps: bool = True) -> bytes:
    """A DataFlash log as ArduPilot writes it (FMT records, then GPS at the log rows and ATT
    at twice that rate), made by hand from the documented record layout."""
    out = bytearray()
    # FMT describing FMT itself, as ArduPilot writes first
    out += b"\xa3\x95\x80" + struct.pack(
        "<BB4s16s64s", 0x80, 89, b"FMT", b"BBnNZ", b"Type,Length,Name,Format,Columns"
    )
    out += df_fmt(130, "GPS", GPS_FMT, "TimeUS,Status,Lat,Lng,Alt,Spd,GCrs,VZ")
    out += df_fmt(131, "ATT", ATT_FMT, "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw")
    boot_us = 5_000_000
    heading = np.degrees(np.pi / 2 - log.yaw_rad) % 360.0
    # no fix yet: dropped
    out += df_msg(130, GPS_FMT, boot_us - 200_000, 1, 0, 0, 0.0, 0.0, 0.0, 0.0)
    for i in range(len(log)):
        tu = boot_us + int(log.t_ns[i]) // 1000
        if with_gps:
            spd = float(log.groundspeed_mps[i])
            crs = math.degrees(math.atan2(log.vx_mps[i], log.vy_mps[i])) % 360.0
            out += df_msg(
                130,
                GPS_FMT,
                tu,
                3,
                round(log.lat_deg[i] * 1e7),
                round(log.lon_deg[i] * 1e7),
                ORIGIN[2] + log.z_m[i],
                spd,
                crs,
                -log.vz_mps[i],
            )
        for k in (0, 1):  # ATT at twice the GPS rate; the second one mid-way to the next row
            j = min(i + k, len(log) - 1)
            ta = tu + k * 25_000
            r, p = math.degrees(log.roll_rad[i]), math.degrees(log.pitch_rad[i])
            h = (
                heading[i]
                if k == 0
                else heading[i] + 0.5 * ((heading[j] - heading[i] + 180) % 360 - 180)
            )
            if k == 1:
                r = 0.5 * (r + math.degrees(log.roll_rad[j]))
                p = 0.5 * (p + math.degrees(log.pitch_rad[j]))
            out += df_msg(131, ATT_FMT, ta, 0.0, r, 0.0, p, 0.0, h % 360.0)
    return bytes(out)


def test_dataflash_bin_positions_and_attitude(tmp_path):
    log = make_log(200)
    p = tmp_path / "f.BIN"
    p.write_bytes(make_bin(log))
    back = load_flight_log(p, origin=ORIGIN)
    assert len(back) == len(log)  # the no-fix GPS is dropped
    np.testing.assert_array_equal(back.t_ns, log.t_ns // 1000 * 1000)
    assert back.meta["t0_source_ns"] == 5_000_000_000
    assert np.max(np.hypot(back.x_m - log.x_m, back.y_m - log.y_m)) < 0.01  # 1e-7 deg
    np.testing.assert_allclose(back.z_m, log.z_m, atol=1e-4)  # float32 AMSL altitude
    np.testing.assert_allclose(back.vx_mps, log.vx_mps, atol=1e-4)
    np.testing.assert_allclose(back.vy_mps, log.vy_mps, atol=1e-4)
    np.testing.assert_allclose(back.vz_mps, log.vz_mps, atol=1e-5)
    np.testing.assert_allclose(back.roll_rad, log.roll_rad, atol=1e-6)
    np.testing.assert_allclose(back.pitch_rad, log.pitch_rad, atol=1e-6)
    dyaw = np.angle(np.exp(1j * (back.yaw_rad - log.yaw_rad)))
    assert np.max(np.abs(dyaw)) < 1e-5
    assert np.all(np.isnan(back.airspeed_mps)) and np.all(np.isnan(back.xtrack_m))
    assert np.all(back.primitive == -1)
    assert back.meta["source"] == "dataflash" and "airspeed_mps" in back.meta["filled_columns"]


def test_dataflash_errors(tmp_path):
    log = make_log(50)
    data = make_bin(log)
    cut = tmp_path / "cut.bin"
    cut.write_bytes(data[:-4])
    with pytest.raises(ValueError, match=r"truncated DataFlash log: read .*GPS x51.*cut short"):
        load_flight_log(cut, origin=ORIGIN)
    assert len(load_flight_log(cut, origin=ORIGIN, allow_truncated=True)) == 50
    nogps = tmp_path / "att.bin"
    nogps.write_bytes(make_bin(log, with_gps=False))
    with pytest.raises(ValueError, match=r"no position data .*GPS x1"):  # only the no-fix one
        load_flight_log(nogps, origin=ORIGIN)
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"hello, this is not a log")
    with pytest.raises(ValueError, match="not an ArduPilot DataFlash log"):
        load_flight_log(junk)


def test_unknown_or_missing_files(tmp_path):
    (tmp_path / "f.csv").write_text("t,x\n")
    with pytest.raises(ValueError, match=r"unknown flight log format '\.csv'"):
        load_flight_log(tmp_path / "f.csv")
    with pytest.raises(ValueError, match="no such flight log"):
        load_flight_log(tmp_path / "missing.mcap")
    (tmp_path / "hb.tlog").write_bytes(b"")
    with pytest.raises(ValueError, match="empty tlog"):
        load_flight_log(tmp_path / "hb.tlog")
    with pytest.raises(ValueError, match="latitude"):
        load_flight_log(tmp_path / "hb.tlog", origin=(91.0, 0.0, 0.0))
