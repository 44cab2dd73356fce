"""Corrupt flight logs of every format are refused with a ValueError that names the file (the CLI
prints it on one line and exits 2), never an exception of the parser beneath: each case below
escaped as struct.error, ZstdError, zlib.error, a bare Exception, AttributeError or
OverflowError before, or was read without a word (an MCAP attachment with a wrong CRC). And
`skysweep evaluate --allow-truncated` evaluates the complete part of a cut log."""

from __future__ import annotations

import io
import random
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from sim.cli import main
from sim.errors import describe_exception
from sim.log.load import load_flight_log
from sim.log.mavlink_io import write_tlog
from sim.log.mcap.flight import write_flight_mcap
from sim.log.mcap.reading import read_flight_mcap, read_flight_mcap_info
from tests.sim.log.test_logs import GPS_FMT, ORIGIN, df_fmt, df_msg, make_bin, make_log

SCENARIO_TEXT = "name: corrupt-logs\n# " + "x" * 400 + "\n"


def _chunks(data: bytes) -> list[tuple[int, int]]:
    """(start, end) of each Chunk record, from the file's own Chunk Indexes."""
    summary = make_reader(io.BytesIO(data)).get_summary()
    return [
        (c.chunk_start_offset, c.chunk_start_offset + c.chunk_length) for c in summary.chunk_indexes
    ]


@pytest.fixture
def mcap_bytes(tmp_path) -> bytes:
    path = tmp_path / "good.mcap"
    write_flight_mcap(path, make_log(3000), scenario_text=SCENARIO_TEXT, origin=ORIGIN)
    return path.read_bytes()


def _write(tmp_path, name: str, data: bytes):
    path = tmp_path / name
    path.write_bytes(data)
    return path


def test_an_mcap_cut_to_a_few_bytes_is_not_readable(tmp_path, mcap_bytes):
    """The mcap library raised struct.error here (its magic is unpacked from 5 bytes)."""
    path = _write(tmp_path, "stub.mcap", mcap_bytes[:5])
    with pytest.raises(ValueError, match=r"stub\.mcap: not a readable MCAP file \(error: unpack"):
        read_flight_mcap_info(path)
    with pytest.raises(ValueError, match=r"stub\.mcap: truncated or corrupt MCAP: read 0 "):
        read_flight_mcap(path)


def test_a_corrupt_chunk_is_refused(tmp_path, mcap_bytes):
    """A byte flipped in the compressed rows: zstd or the chunk's CRC (checked now) refuses
    it, and the rows before the chunk are kept only when asked."""
    chunks = _chunks(mcap_bytes)
    # 3000 rows: the scene's chunk, a chunk's worth of rows, the rest; the last one corrupt
    assert len(chunks) == 3
    a, b = chunks[-1]
    data = bytearray(mcap_bytes)
    data[(a + b) // 2] ^= 0x10
    path = _write(tmp_path, "flip.mcap", bytes(data))
    with pytest.raises(ValueError, match=r"flip\.mcap: truncated or corrupt MCAP: read \d+ tel"):
        read_flight_mcap(path)
    part = read_flight_mcap(path, allow_truncated=True)
    whole = read_flight_mcap(_write(tmp_path, "good.mcap", mcap_bytes))
    assert 0 < len(part) < len(whole)
    np.testing.assert_array_equal(part.x_m, whole.x_m[: len(part)])


def test_a_chunk_whose_crc_does_not_match_is_refused(tmp_path, mcap_bytes):
    """The rows decompress, but not to what the writer recorded: only the CRC tells (of the
    first chunk of rows; the one before holds the scene)."""
    a, _b = _chunks(mcap_bytes)[1]
    data = bytearray(mcap_bytes)
    crc_at = a + 9 + 8 + 8 + 8  # opcode, length; start, end, uncompressed size; then the CRC
    (crc,) = struct.unpack_from("<I", data, crc_at)
    struct.pack_into("<I", data, crc_at, crc ^ 1)
    path = _write(tmp_path, "crc.mcap", bytes(data))
    with pytest.raises(ValueError, match=r"crc\.mcap: .*CRC"):
        read_flight_mcap(path)


@pytest.mark.parametrize("where", ["crc", "data"])
def test_a_corrupt_chunk_without_rows_is_refused_too(tmp_path, mcap_bytes, where):
    """The scene's chunk holds no /telemetry row, so reading the rows never opens it: its CRC
    (or a byte of its compressed data) is checked all the same, and the file refused."""
    a, b = _chunks(mcap_bytes)[0]
    data = bytearray(mcap_bytes)
    if where == "crc":
        crc_at = a + 9 + 8 + 8 + 8
        (crc,) = struct.unpack_from("<I", data, crc_at)
        struct.pack_into("<I", data, crc_at, crc ^ 1)
    else:
        data[b - 20] ^= 0x10
    path = _write(tmp_path, f"{where}.mcap", bytes(data))
    with pytest.raises(ValueError, match=rf"{where}\.mcap: corrupt MCAP: the chunk at byte {a} "):
        read_flight_mcap(path)


def test_an_attachment_whose_crc_does_not_match_is_refused(tmp_path, mcap_bytes):
    """The mcap library reads attachments without their CRC: a flipped letter of the scenario
    was read as the scenario."""
    at = mcap_bytes.index(b"# xxx")
    data = bytearray(mcap_bytes)
    data[at + 10] = ord("y")
    path = _write(tmp_path, "att.mcap", bytes(data))
    msg = r"att\.mcap: corrupt MCAP: the CRC of attachment 'scenario\.yaml' does not match"
    with pytest.raises(ValueError, match=msg):
        read_flight_mcap_info(path)
    with pytest.raises(ValueError, match=msg):
        read_flight_mcap(path)
    # the untouched file passes both
    good = _write(tmp_path, "good.mcap", mcap_bytes)
    assert read_flight_mcap_info(good).attachments["scenario.yaml"] == SCENARIO_TEXT.encode()
    assert len(read_flight_mcap(good)) == 3000


def test_a_corrupt_npz_member_is_refused(tmp_path):
    """A flipped byte in a column's deflated data: zlib.error escaped before."""
    make_log(2000).save_npz(tmp_path / "f.npz")
    data = bytearray((tmp_path / "f.npz").read_bytes())
    data[len(data) // 3] ^= 0xFF
    path = _write(tmp_path, "flip.npz", bytes(data))
    with pytest.raises(
        ValueError, match=r"flip\.npz: truncated or corrupt \.npz: .*\((error|BadZipFile)"
    ):
        load_flight_log(path)


def test_a_dataflash_fmt_with_an_unknown_format_char_is_refused(tmp_path):
    """pymavlink's DFReader raises a bare Exception on it."""
    data = make_bin(make_log(20)).replace(GPS_FMT.encode(), b"QBLLff\\f", 1)
    path = _write(tmp_path, "fmt.bin", data)
    with pytest.raises(ValueError, match=r"fmt\.bin: corrupt DataFlash log \(Exception: Unsup"):
        load_flight_log(path, origin=ORIGIN)


def test_dataflash_gps_rows_beyond_any_real_log_are_refused(tmp_path):
    """A TimeUS of 2^64 - 1 overflowed int64 (OverflowError); a latitude of 200 deg is off the
    globe."""
    head = b"\xa3\x95\x80" + struct.pack(
        "<BB4s16s64s", 0x80, 89, b"FMT", b"BBnNZ", b"Type,Length,Name,Format,Columns"
    )
    head += df_fmt(130, "GPS", GPS_FMT, "TimeUS,Status,Lat,Lng,Alt,Spd,GCrs,VZ")
    ok = df_msg(130, GPS_FMT, 1_000_000, 3, 500_000_000, 144_000_000, 300.0, 17.0, 90.0, 0.0)
    late = df_msg(130, GPS_FMT, 2**64 - 1, 3, 500_000_000, 144_000_000, 300.0, 17.0, 90.0, 0.0)
    north = df_msg(130, GPS_FMT, 2_000_000, 3, 2_000_000_000, 144_000_000, 300.0, 17.0, 0.0, 0.0)
    assert len(load_flight_log(_write(tmp_path, "ok.bin", head + ok), origin=ORIGIN)) == 1
    with pytest.raises(ValueError, match=r"late\.bin: corrupt DataFlash log: GPS message 1 .*Tim"):
        load_flight_log(_write(tmp_path, "late.bin", head + ok + late), origin=ORIGIN)
    with pytest.raises(ValueError, match=r"north\.bin: .*GPS message 1 .*Lat 200\.0"):
        load_flight_log(_write(tmp_path, "north.bin", head + ok + north), origin=ORIGIN)


def test_describe_exception_is_one_line():
    assert describe_exception(struct.error("unpack requires\n a buffer")) == (
        "error: unpack requires a buffer"
    )
    assert describe_exception(EOFError()) == "EOFError"
    assert describe_exception(zlib.error("Error -3")) == "error: Error -3"


# ------------------------------------------------------------------------------ the CLI


SCENARIO = str(Path(__file__).resolve().parents[3] / "scenarios" / "regression" / "calm.yaml")


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """A short flight of the calm regression scenario, flown once for this module."""
    out = tmp_path_factory.mktemp("fly") / "run"
    assert main(["fly", SCENARIO, "-o", str(out), "-q"]) == 0
    return out / "flight.mcap"


def _evaluate(capsys, *args: str) -> tuple[int, str, str]:
    capsys.readouterr()
    rc = main(["evaluate", *args])
    got = capsys.readouterr()
    return rc, got.out, got.err


def test_evaluate_refuses_a_corrupt_log_in_one_line_naming_it_once(tmp_path, capsys, flown):
    data = flown.read_bytes()
    for name, bad in (("stub.mcap", data[:5]), ("half.mcap", data[: len(data) // 2])):
        path = _write(tmp_path, name, bad)
        rc, _out, err = _evaluate(capsys, str(path), "--scenario", SCENARIO)
        assert rc == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"skysweep: error: {path}: ")
        assert lines[0].count(str(path)) == 1  # was printed twice: "x.mcap: x.mcap: ..."
        assert "Traceback" not in err


def test_evaluate_allow_truncated_evaluates_the_complete_part(tmp_path, capsys, flown):
    whole = flown.read_bytes()
    cut = _write(tmp_path, "cut.mcap", whole[: int(len(whole) * 0.6)])
    rc, _, err = _evaluate(capsys, str(cut), "--scenario", SCENARIO)
    assert rc == 2 and "--allow-truncated" in err
    rc, _, err = _evaluate(capsys, str(cut), "--allow-truncated")
    assert rc == 2 and "--allow-truncated needs --scenario" in err
    rc, out, err = _evaluate(capsys, str(cut), "--scenario", SCENARIO, "--allow-truncated")
    assert rc == 0, err
    part = float(out.split("coverage ")[1].split(" %")[0])
    rc, out, err = _evaluate(capsys, str(flown), "--scenario", SCENARIO)
    assert rc == 0, err
    full = float(out.split("coverage ")[1].split(" %")[0])
    # the cut flight covers part of the field, less than the whole flight
    assert 5.0 < part < full - 5.0


@pytest.mark.parametrize("suffix", [".mcap", ".npz", ".tlog", ".bin"])
def test_seeded_corruptions_of_every_format_read_or_are_refused_naming_the_file(tmp_path, suffix):
    """40 corruptions of a log of each format (cuts, and 1 to 10 random bytes overwritten, half
    of them in the first 2 kB where the headers are; seeded): each one reads as a FlightLog or
    raises ValueError naming the file, nothing else (the fuzz that found the cases above)."""
    log = make_log(400)
    src = tmp_path / f"src{suffix}"
    if suffix == ".mcap":
        write_flight_mcap(src, log, scenario_text=SCENARIO_TEXT, origin=ORIGIN)
    elif suffix == ".npz":
        log.save_npz(src)
    elif suffix == ".tlog":
        write_tlog(src, log, ORIGIN)
    else:
        src.write_bytes(make_bin(log))
    good = src.read_bytes()
    rng = random.Random(f"corrupt{suffix}")
    n = len(good)
    variants = [good[:cut] for cut in (0, 1, 7, 100, n // 2, n - 1)]
    for _ in range(34):
        b = bytearray(good)
        for _ in range(rng.choice([1, 3, 10])):
            at = rng.randrange(n) if rng.random() < 0.5 else rng.randrange(min(2000, n))
            b[at] = rng.randrange(256)
        variants.append(bytes(b))
    path = tmp_path / f"x{suffix}"
    refused = 0
    for data in variants:
        path.write_bytes(data)
        try:
            back = load_flight_log(path, origin=ORIGIN)
        except ValueError as e:
            assert str(e).startswith(f"{path}: "), str(e)
            assert "\n" not in str(e)
            refused += 1
        else:
            assert len(back) > 0
    assert refused >= 6  # the cuts at least (the last byte of a .tlog frame or a .bin row too)
