"""MAVLink telemetry logs (.tlog) written and read back with pymavlink (sim.log.mavlink_io)."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from pymavlink import mavutil

from sim.geo.geodesy import enu_to_geodetic
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
from sim.log.mavlink_io import DEFAULT_START_UNIX_S, read_tlog, write_tlog

ORIGIN = (50.0771, 14.4178, 250.0)


def make_log(n: int = 500, dt_s: float = 0.02) -> FlightLog:
    t = np.arange(n) * dt_s
    yaw = 0.4 * t  # turning left, wraps past pi
    cols = {c: np.zeros(n) for c in FLOAT_COLUMNS}
    cols["x_m"] = 300.0 * np.cos(yaw) - 150.0
    cols["y_m"] = 300.0 * np.sin(yaw) + 40.0
    cols["z_m"] = 30.0 + 5.0 * np.sin(t)
    cols["alt_agl_m"] = cols["z_m"]
    lat, lon, _ = enu_to_geodetic(cols["x_m"], cols["y_m"], cols["z_m"], ORIGIN)
    cols["lat_deg"], cols["lon_deg"] = lat, lon
    cols["roll_rad"] = -0.3 + 0.1 * np.sin(3 * t)
    cols["pitch_rad"] = 0.05 * np.cos(t)
    cols["yaw_rad"] = np.angle(np.exp(1j * (yaw + np.pi / 2)))
    cols["vx_mps"] = -12.0 * np.sin(yaw)
    cols["vy_mps"] = 12.0 * np.cos(yaw)
    cols["vz_mps"] = 5.0 * np.cos(t)
    cols["airspeed_mps"] = 17.0 + np.sin(t)
    cols["groundspeed_mps"] = np.hypot(cols["vx_mps"], cols["vy_mps"])
    cols["throttle_norm"] = 0.5 + 0.3 * np.sin(0.5 * t)
    cols["t_ns"] = np.round(t * 1e9).astype(np.int64)
    cols["primitive"] = np.zeros(n, dtype=np.int64)
    return FlightLog.from_columns(cols)


def test_tlog_framing_is_the_qgc_mavproxy_format(tmp_path):
    log = make_log(60)
    p = tmp_path / "f.tlog"
    n = write_tlog(p, log, ORIGIN)
    data = p.read_bytes()
    (t_us,) = struct.unpack(">Q", data[:8])
    assert t_us == int(DEFAULT_START_UNIX_S * 1e6)
    assert data[8] in (0xFE, 0xFD)
    # walk the records: 8-byte stamp + one MAVLink frame each, to the end exactly
    pos, k, stamps = 0, 0, []
    while pos < len(data):
        stamps.append(struct.unpack(">Q", data[pos : pos + 8])[0])
        plen = data[pos + 9]
        pos += 8 + (8 + plen if data[pos + 8] == 0xFE else 12 + plen)
        k += 1
    # per row 4 messages; HEARTBEAT, SYS_STATUS and MISSION_CURRENT at 0 s and 1 s
    assert pos == len(data) and k == n == 60 * 4 + 2 * 3
    assert stamps == sorted(stamps)
    # mavutil sees the types and the stamps
    conn = mavutil.mavlink_connection(str(p))
    types = []
    while (m := conn.recv_msg()) is not None:
        types.append(m.get_type())
        last_ts = m._timestamp
    assert types[:7] == [
        "HEARTBEAT",
        "SYS_STATUS",
        "MISSION_CURRENT",
        "GLOBAL_POSITION_INT",
        "GPS_RAW_INT",
        "ATTITUDE",
        "VFR_HUD",
    ]
    assert types.count("HEARTBEAT") == types.count("SYS_STATUS") == 2
    assert last_ts == pytest.approx(DEFAULT_START_UNIX_S + 59 * 0.02, abs=1e-6)


def test_tlog_round_trip_within_mavlink_precision(tmp_path):
    log = make_log(500)
    p = tmp_path / "f.tlog"
    write_tlog(p, log, ORIGIN)
    c = read_tlog(p, ORIGIN)
    assert len(c["t_ns"]) == len(log)
    np.testing.assert_array_equal(c["t_ns"], (log.t_ns // 1_000_000) * 1_000_000)
    np.testing.assert_allclose(c["lat_deg"], log.lat_deg, atol=0.51e-7)
    np.testing.assert_allclose(c["lon_deg"], log.lon_deg, atol=0.51e-7)
    np.testing.assert_allclose(c["z_m"], log.z_m, atol=0.5e-3)
    np.testing.assert_allclose(c["alt_m"], ORIGIN[2] + log.z_m, atol=0.5e-3)
    # 1e-7 deg is 1.1 cm of latitude
    assert np.max(np.hypot(c["x_m"] - log.x_m, c["y_m"] - log.y_m)) < 0.01
    for k in ("vx_mps", "vy_mps", "vz_mps"):
        np.testing.assert_allclose(c[k], getattr(log, k), atol=0.0051)
    np.testing.assert_allclose(c["roll_rad"], log.roll_rad, atol=1e-6)
    np.testing.assert_allclose(c["pitch_rad"], log.pitch_rad, atol=1e-6)
    dyaw = np.angle(np.exp(1j * (c["yaw_rad"] - log.yaw_rad)))
    assert np.max(np.abs(dyaw)) < 1e-6
    np.testing.assert_allclose(c["airspeed_mps"], log.airspeed_mps, rtol=1e-6)
    np.testing.assert_allclose(c["groundspeed_mps"], log.groundspeed_mps, rtol=1e-6)
    np.testing.assert_allclose(c["throttle_norm"], log.throttle_norm, atol=0.0051)


def test_tlog_rate_and_heading_conventions(tmp_path):
    log = make_log(500)  # 10 s at 50 Hz
    p = tmp_path / "f.tlog"
    write_tlog(p, log, ORIGIN, rate_hz=10.0)
    c = read_tlog(p, ORIGIN)
    assert len(c["t_ns"]) == 100
    np.testing.assert_array_equal(c["t_ns"], log.t_ns[::5] // 1_000_000 * 1_000_000)
    # raw GLOBAL_POSITION_INT: NED velocity and clockwise-from-north heading
    conn = mavutil.mavlink_connection(str(p))
    first = {}
    while (msg := conn.recv_msg()) is not None:
        first.setdefault(msg.get_type(), msg)
    m = first["GLOBAL_POSITION_INT"]
    assert m.vx == round(log.vy_mps[0] * 100)  # north
    assert m.vy == round(log.vx_mps[0] * 100)  # east
    psi = math.degrees(math.pi / 2 - log.yaw_rad[0]) % 360
    assert m.hdg == round(psi * 100) % 36000
    hud = first["VFR_HUD"]
    assert hud.heading == round(psi) % 360


def test_truncated_tlog(tmp_path):
    log = make_log(100)
    p = tmp_path / "f.tlog"
    n = write_tlog(p, log, ORIGIN)
    cut = tmp_path / "cut.tlog"
    cut.write_bytes(p.read_bytes()[:-7])
    with pytest.raises(ValueError, match=rf"truncated tlog: {n - 1} complete frames read"):
        read_tlog(cut, ORIGIN)
    part = read_tlog(cut, ORIGIN, allow_truncated=True)
    assert len(part["t_ns"]) == 100  # only the last VFR_HUD was cut
    cut.write_bytes(p.read_bytes()[:5])
    with pytest.raises(ValueError, match="truncated tlog: 0 complete frames"):
        read_tlog(cut, ORIGIN)


def test_tlog_without_positions(tmp_path):
    ml = mavutil.mavlink
    mav = ml.MAVLink(None, srcSystem=1, srcComponent=1)
    out = bytearray()
    for i in range(3):
        hb = ml.MAVLink_heartbeat_message(1, 0, 0, 0, 4, 3)
        out += struct.pack(">Q", 1_700_000_000_000_000 + i * 1_000_000) + hb.pack(mav)
    p = tmp_path / "hb.tlog"
    p.write_bytes(bytes(out))
    with pytest.raises(ValueError, match=r"no GLOBAL_POSITION_INT .*read HEARTBEAT x3"):
        read_tlog(p, ORIGIN)


def test_bad_tlog_input(tmp_path):
    p = tmp_path / "junk.tlog"
    p.write_bytes(b"\x00" * 8 + b"hello world, not mavlink")
    with pytest.raises(ValueError, match="not a tlog"):
        read_tlog(p, ORIGIN)
    (tmp_path / "empty.tlog").write_bytes(b"")
    with pytest.raises(ValueError, match="empty tlog"):
        read_tlog(tmp_path / "empty.tlog", ORIGIN)
    with pytest.raises(ValueError, match="cannot read"):
        read_tlog(tmp_path / "missing.tlog", ORIGIN)
    log = make_log(10)
    with pytest.raises(ValueError, match="rate_hz"):
        write_tlog(tmp_path / "x.tlog", log, ORIGIN, rate_hz=0.0)
    empty = FlightLog.from_columns({k: v[:0] for k, v in log.columns().items()})
    with pytest.raises(ValueError, match="empty"):
        write_tlog(tmp_path / "x.tlog", empty, ORIGIN)


def _all(path):
    conn = mavutil.mavlink_connection(str(path))
    out = {}
    while (m := conn.recv_msg()) is not None:
        out.setdefault(m.get_type(), []).append(m)
    return out


def test_tlog_body_rates_gps_status_and_mission_item(tmp_path):
    """Read by pymavlink: ATTITUDE's body rates of a steady banked turn are the turn rate's
    components in the body frame; GPS_RAW_INT repeats the fix; SYS_STATUS reports healthy
    sensors; MISSION_CURRENT follows the active primitive."""
    n, dt = 200, 0.02
    t = np.arange(n) * dt
    omega, bank, pitch = 0.25, math.radians(30.0), math.radians(4.0)
    cols = make_log(n, dt).columns()
    cols["roll_rad"] = np.full(n, bank)  # right wing down
    cols["pitch_rad"] = np.full(n, pitch)
    cols["yaw_rad"] = np.angle(np.exp(1j * (1.0 - omega * t)))  # ENU yaw falls: a right turn
    cols["primitive"] = np.where(t < 1.5, -1, np.where(t < 2.5, 0, 1)).astype(np.int64)
    log = FlightLog.from_columns(cols)
    p = tmp_path / "turn.tlog"
    write_tlog(p, log, ORIGIN, start_unix_s=1_782_036_000.0)
    got = _all(p)
    att = got["ATTITUDE"][50]
    # NED heading rate +omega: p = -omega sin(theta), q = omega sin(phi) cos(theta), r = omega
    # cos(phi) cos(theta) (float32 in the message)
    assert att.rollspeed == pytest.approx(-omega * math.sin(pitch), abs=1e-6)
    assert att.pitchspeed == pytest.approx(omega * math.sin(bank) * math.cos(pitch), abs=1e-6)
    assert att.yawspeed == pytest.approx(omega * math.cos(bank) * math.cos(pitch), abs=1e-6)
    gps = got["GPS_RAW_INT"]
    gpi = got["GLOBAL_POSITION_INT"]
    assert len(gps) == len(gpi) == n
    g, q = gps[10], gpi[10]
    assert (g.lat, g.lon, g.alt, g.fix_type, g.satellites_visible) == (q.lat, q.lon, q.alt, 3, 12)
    assert g.time_usec == 1_782_036_000_000_000 + 200_000
    assert g.vel == round(log.groundspeed_mps[10] * 100)
    course = math.degrees(math.atan2(log.vx_mps[10], log.vy_mps[10])) % 360
    assert g.cog == pytest.approx(course * 100, abs=1)
    st = got["SYS_STATUS"][0]
    assert st.onboard_control_sensors_health == st.onboard_control_sensors_present == 0x3F
    assert st.battery_remaining == -1
    cur = [(round(m._timestamp - 1_782_036_000.0, 2), m.seq) for m in got["MISSION_CURRENT"]]
    # once a second (0, 1, 2, 3 s) and when the item changes (2.5 s); before the first
    # primitive (-1) the item is 0
    assert cur == [(0.0, 0), (1.0, 0), (2.0, 0), (2.5, 1), (3.0, 1)]


def test_tlog_camera_feedback_at_each_photo(tmp_path):
    log = make_log(500)  # 10 s at 50 Hz
    p = tmp_path / "f.tlog"
    photos = [0.0, 2.5, 2.51, 7.25]  # two within one 20 ms row: both go out with that row
    write_tlog(p, log, ORIGIN, photo_times_s=photos)
    mlog = mavutil.mavlink_connection(str(p))
    fb = []
    while (m := mlog.recv_match(type="CAMERA_FEEDBACK")) is not None:
        fb.append(m)
    assert [m.img_idx for m in fb] == [0, 1, 2, 3]
    assert all(m.flags == mavutil.mavlink.CAMERA_FEEDBACK_PHOTO for m in fb)
    # each at the first row at or after the photo: 0, 2.50, 2.52 and 7.26 s of flight
    rows = [0, 125, 126, 363]
    for m, i in zip(fb, rows, strict=True):
        assert m.time_usec == pytest.approx(DEFAULT_START_UNIX_S * 1e6 + i * 20_000, abs=1)
        assert m.lat / 1e7 == pytest.approx(log.lat_deg[i], abs=1e-7)
        assert m.lng / 1e7 == pytest.approx(log.lon_deg[i], abs=1e-7)
        assert m.alt_rel == pytest.approx(log.z_m[i], abs=1e-3)
        assert m.alt_msl == pytest.approx(ORIGIN[2] + log.z_m[i], abs=1e-3)
        assert m.roll == pytest.approx(math.degrees(log.roll_rad[i]), abs=1e-4)
    assert write_tlog(tmp_path / "g.tlog", log, ORIGIN) == write_tlog(
        tmp_path / "h.tlog", log, ORIGIN, photo_times_s=photos
    ) - len(photos)
