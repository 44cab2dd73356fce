"""Benchmark of the flight MCAP writer (sim.log.mcap) and the tlog writer (sim.log.mavlink_io).

A synthetic 700 s flight at 20 Hz (14 000 rows, the demo flight's size): a lawnmower at 17 m/s
over a 500 m field with coordinated-turn bank, seeded noise on attitude and airspeed, lat/lon
through sim.geo.geodesy. Prints the write time per 1000 rows (write_flight_mcap in one go, the
incremental writer fed 1 s chunks, and fed row by row with add_sample), best of 3, against the
reference: the same four messages per row built as protobuf objects and written one by one
through `mcap.writer.Writer` (the previous implementation), timed on the first 2000 rows in the
same run; then read-back time, file size, and the same for the .tlog. Issue 6's budget: writing
the whole flight under ~1 s (under 20 % of the ~5 s closed-loop flight).
Run: .venv/bin/python benchmarks/mcap_bench.py
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import numpy as np

from sim.geo.geodesy import DEFAULT_ORIGIN, enu_to_geodetic
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
from sim.log.mavlink_io import read_tlog, write_tlog
from sim.log.mcap.flight import FlightMcapWriter, write_flight_mcap
from sim.log.mcap.reading import read_flight_mcap

DURATION_S = 700.0
RATE_HZ = 20.0
V_MPS = 17.0
R_M = 15.0
LEG_M = 500.0


def synthetic_flight(seed: int = 1) -> FlightLog:
    rng = np.random.default_rng(seed)
    n = int(DURATION_S * RATE_HZ)
    t = np.arange(n) / RATE_HZ
    s = V_MPS * t
    period = LEG_M + math.pi * R_M
    k = np.floor(s / period)
    u = s - k * period
    on_leg = u < LEG_M
    east = (k % 2) == 0
    ang = np.where(on_leg, 0.0, (u - LEG_M) / R_M)
    x = np.where(on_leg, np.where(east, u, LEG_M - u), np.where(east, LEG_M, 0.0))
    x = x + np.where(on_leg, 0.0, np.where(east, R_M * np.sin(ang), -R_M * np.sin(ang)))
    y = 2 * R_M * k + np.where(on_leg, 0.0, R_M * (1 - np.cos(ang)))
    yaw = np.where(east, 0.0, math.pi) + np.where(on_leg, 0.0, np.where(east, ang, -ang))
    bank = np.where(on_leg, 0.0, np.where(east, -1.0, 1.0) * math.atan(V_MPS**2 / (9.81 * R_M)))
    cols = {c: rng.normal(0.0, 0.01, n) for c in FLOAT_COLUMNS}
    cols.update(x_m=x, y_m=y, z_m=30.0 + rng.normal(0, 0.3, n), yaw_rad=np.angle(np.exp(1j * yaw)))
    cols["roll_rad"] = bank + rng.normal(0, 0.02, n)
    cols["airspeed_mps"] = V_MPS + rng.normal(0, 0.3, n)
    cols["vx_mps"] = V_MPS * np.cos(yaw)
    cols["vy_mps"] = V_MPS * np.sin(yaw)
    lat, lon, _ = enu_to_geodetic(x, y, cols["z_m"], DEFAULT_ORIGIN)
    cols.update(lat_deg=lat, lon_deg=lon, alt_agl_m=cols["z_m"])
    cols["t_ns"] = np.arange(n, dtype=np.int64) * int(1e9 / RATE_HZ)
    cols["primitive"] = (2 * k + ~on_leg).astype(np.int64)
    return FlightLog.from_columns(cols, {"seed": seed})


def reference_write(path: Path, log: FlightLog) -> None:
    """The previous writer: a protobuf object per row and channel (/tf, /gps, /telemetry),
    mcap.writer.Writer.add_message each."""
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.JointState_pb2 import JointState
    from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
    from foxglove_schemas_protobuf.LocationFix_pb2 import LocationFix
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
    from google.protobuf.timestamp_pb2 import Timestamp
    from mcap.writer import Writer
    from mcap_protobuf.schema import register_schema

    from sim.log.mcap.messages import TELEMETRY_COLUMNS, attitude_quaternion

    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        ch = [
            w.register_channel(t, "protobuf", register_schema(w, c))
            for t, c in (
                ("/tf", FrameTransform),
                ("/gps", LocationFix),
                ("/telemetry", JointStates),
            )
        ]
        q = attitude_quaternion(log.roll_rad, log.pitch_rad, log.yaw_rad)
        table = np.column_stack([getattr(log, c).astype(float) for c in TELEMETRY_COLUMNS])
        for i in range(len(log)):
            ti = int(log.t_ns[i])
            st = Timestamp(seconds=ti // 10**9, nanos=ti % 10**9)
            tr = Vector3(x=float(log.x_m[i]), y=float(log.y_m[i]), z=float(log.z_m[i]))
            rot = Quaternion(x=float(q[i, 0]), y=float(q[i, 1]), z=float(q[i, 2]), w=float(q[i, 3]))
            msgs = (
                FrameTransform(
                    timestamp=st,
                    parent_frame_id="world",
                    child_frame_id="aircraft",
                    translation=tr,
                    rotation=rot,
                ),
                LocationFix(
                    timestamp=st,
                    frame_id="aircraft",
                    latitude=float(log.lat_deg[i]),
                    longitude=float(log.lon_deg[i]),
                    altitude=float(log.z_m[i]),
                ),
                JointStates(
                    timestamp=st,
                    joints=[
                        JointState(name=nm, position=v)
                        for nm, v in zip(TELEMETRY_COLUMNS, table[i].tolist(), strict=True)
                    ],
                ),
            )
            for c, m in zip(ch, msgs, strict=True):
                w.add_message(c, ti, m.SerializeToString(), ti, i)
        w.finish()


def best_of(k: int, fn) -> float:
    best = math.inf
    for _ in range(k):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    log = synthetic_flight()
    n = len(log)
    field = [(0.0, 0.0), (LEG_M, 0.0), (LEG_M, 400.0), (0.0, 400.0)]
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "flight.mcap"
        t_whole = best_of(
            3, lambda: write_flight_mcap(p, log, field_xy=field, metadata={"scenario": "bench"})
        )
        size = p.stat().st_size

        p2 = Path(d) / "flight2.mcap"
        cols = log.columns()
        step = int(RATE_HZ)

        def chunks() -> None:
            with FlightMcapWriter(p2, field_xy=field) as w:
                for i in range(0, n, step):
                    w.add_rows({c: v[i : i + step] for c, v in cols.items()})

        t_chunks = best_of(3, chunks)
        rows = [dict(zip(cols, r, strict=True)) for r in zip(*cols.values(), strict=True)]

        def samples() -> None:
            with FlightMcapWriter(p2, field_xy=field) as w:
                for r in rows:
                    w.add_sample(r)

        t_samples = best_of(3, samples)
        n_ref = 2000
        ref_log = FlightLog.from_columns({c: v[:n_ref] for c, v in cols.items()})
        t_ref = best_of(1, lambda: reference_write(Path(d) / "ref.mcap", ref_log))
        ref_size = (Path(d) / "ref.mcap").stat().st_size

        t0 = time.perf_counter()
        back = read_flight_mcap(p)
        t_read = time.perf_counter() - t0
        pairs = zip(log.columns().values(), back.columns().values(), strict=True)
        assert all(np.array_equal(a, b) for a, b in pairs)

        pt = Path(d) / "flight.tlog"
        t0 = time.perf_counter()
        write_tlog(pt, log, DEFAULT_ORIGIN)
        t_tlog = time.perf_counter() - t0
        t0 = time.perf_counter()
        read_tlog(pt, DEFAULT_ORIGIN)
        t_tlog_read = time.perf_counter() - t0
        tsize = pt.stat().st_size

    print(f"flight: {n} rows ({DURATION_S:.0f} s at {RATE_HZ:.0f} Hz)")
    per_k = 1000.0 / n
    ref_k = t_ref * 1000.0 / n_ref
    print(f"reference (protobuf objects + mcap.Writer): {ref_k * 1e3:6.1f} ms/1000 rows")
    for label, tt in (
        ("write_flight_mcap ", t_whole),
        ("writer, 1 s chunks", t_chunks),
        ("writer, add_sample", t_samples),
    ):
        print(
            f"mcap {label}: {tt:6.2f} s = {tt * per_k * 1e3:6.1f} ms/1000 rows, "
            f"{ref_k / (tt * per_k):5.1f}x faster than the reference"
        )
    print(f"mcap read_flight_mcap  : {t_read:6.2f} s = {t_read * per_k * 1e3:6.1f} ms/1000 rows")
    print(f"mcap file size         : {size / 1e6:6.2f} MB = {size / n:6.1f} B/row")
    print(f"reference file size    : {ref_size / n_ref:6.1f} B/row")
    print(f"tlog write             : {t_tlog:6.2f} s = {t_tlog * per_k * 1e3:6.1f} ms/1000 rows")
    print(f"tlog read              : {t_tlog_read:6.2f} s")
    print(f"tlog file size         : {tsize / 1e6:6.2f} MB = {tsize / n:6.1f} B/row")
    print(f"whole-flight write: {t_whole:.2f} s ({t_whole / 5.0:.1%} of a 5 s flight, budget 20 %)")


if __name__ == "__main__":
    main()
