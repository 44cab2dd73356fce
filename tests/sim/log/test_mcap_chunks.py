"""How the flight MCAP writer lays its records out and reuses its buffers (issue 22): the
template's strided runs, chunks that never split a block and stay within `chunk_size`, and
the per-thread compressor and chunk buffer, which must not make two logs written at once (two
writers in one thread, or two threads) differ from the same logs written alone."""

from __future__ import annotations

import threading

from mcap.reader import make_reader

from sim.log.mcap.container import compressor, scratch
from sim.log.mcap.flight import FlightMcapWriter
from sim.log.mcap.messages import FIX_TEMPLATE, TELEMETRY_TEMPLATE, TF_TEMPLATE
from sim.log.mcap.reading import read_flight_mcap
from sim.log.mcap.wire import slot_runs
from tests.sim.log.test_mcap_log import assert_same_log, make_log


def test_slot_runs_by_hand():
    # skysweep.Telemetry: 29 doubles, fields 2..30; a key byte before each up to field 15,
    # two from 16 on: doubles at 1, 10, ..., 118 (stride 9), then 128, 138, ..., 268 (10)
    assert TELEMETRY_TEMPLATE.slot_runs == ((1, 9, 0, 14), (128, 10, 14, 15))
    assert TELEMETRY_TEMPLATE.slots[13] == 118 and TELEMETRY_TEMPLATE.slots[-1] == 268
    # foxglove.LocationFix: frame id "aircraft" (key, length, 8 bytes), then three doubles
    assert FIX_TEMPLATE.slot_runs == ((11, 9, 0, 3),)
    # FrameTransform: translation's 3 and rotation's 4 doubles, a sub-message key between
    assert [r[3] for r in TF_TEMPLATE.slot_runs] == [3, 4]
    assert slot_runs([5]) == ((5, 8, 0, 1),)
    assert slot_runs([0, 9, 18, 20, 22]) == ((0, 9, 0, 3), (20, 2, 3, 2))
    assert slot_runs([]) == ()


def test_chunks_stay_within_the_chunk_size(tmp_path):
    log = make_log(1500, seed=3)
    size = 64 * 1024
    p = tmp_path / "f.mcap"
    with FlightMcapWriter(p, chunk_size=size) as w:
        cols = log.columns()
        for a in range(0, 1500, 333):  # chunks of rows that do not fall on block boundaries
            w.add_rows({k: v[a : a + 333] for k, v in cols.items()})
    with open(p, "rb") as f:
        s = make_reader(f).get_summary()
    sizes = [ci.uncompressed_size for ci in s.chunk_indexes]
    assert max(sizes) <= size and len(sizes) >= 1500 * 400 // size
    assert sum(s.statistics.channel_message_counts.values()) == 3 * 1500 + 2
    assert_same_log(log, read_flight_mcap(p))
    # a block bigger than a chunk (one row of ~530 bytes against 100) makes a chunk of its own
    q = tmp_path / "tiny.mcap"
    with FlightMcapWriter(q, chunk_size=100) as w:
        w.add_log(make_log(5))
    with open(q, "rb") as f:
        s = make_reader(f).get_summary()
    assert s.statistics.chunk_count >= 5
    assert_same_log(make_log(5), read_flight_mcap(q))


def test_compressor_and_buffer_are_per_thread():
    mine = compressor(-1), scratch(10).obj
    assert compressor(-1) is mine[0] and scratch(1000).obj is mine[1]
    assert compressor(3) is not mine[0]
    got = []
    t = threading.Thread(target=lambda: got.append((compressor(-1), scratch(10).obj)))
    t.start()
    t.join()
    assert got[0][0] is not mine[0] and got[0][1] is not mine[1]
    assert len(scratch(3 << 20)) == 3 << 20  # grows when a chunk needs more


def _write_in_steps(path, log, steps=150):
    w = FlightMcapWriter(path, chunk_size=32 * 1024, log_meta=log.meta)
    cols = log.columns()
    return w, [{k: v[a : a + steps] for k, v in cols.items()} for a in range(0, len(log), steps)]


def test_logs_written_at_once_are_the_logs_written_alone(tmp_path):
    logs = [make_log(900, seed=s) for s in (1, 2)]
    alone = []
    for i, log in enumerate(logs):
        w, steps = _write_in_steps(tmp_path / f"alone{i}.mcap", log)
        for rows in steps:
            w.add_rows(rows)
        w.close()
        alone.append((tmp_path / f"alone{i}.mcap").read_bytes())
    # two writers open in one thread, adding rows (and flushing chunks) in turn
    both = [_write_in_steps(tmp_path / f"both{i}.mcap", log) for i, log in enumerate(logs)]
    for k in range(len(both[0][1])):
        for w, steps in both:
            w.add_rows(steps[k])
    for w, _ in both:
        w.close()
    for i in (0, 1):
        assert (tmp_path / f"both{i}.mcap").read_bytes() == alone[i]
    assert_same_log(logs[0], read_flight_mcap(tmp_path / "both0.mcap"))
    # two threads, each writing its log over and over: every file is the one written alone
    barrier = threading.Barrier(2)
    errors: list[BaseException] = []

    def work(i: int) -> None:
        try:
            barrier.wait()
            for k in range(4):
                w, steps = _write_in_steps(tmp_path / f"thread{i}_{k}.mcap", logs[i])
                for rows in steps:
                    w.add_rows(rows)
                w.close()
                assert (tmp_path / f"thread{i}_{k}.mcap").read_bytes() == alone[i]
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def test_a_block_of_no_rows_adds_nothing():
    """`encode_rows` of no rows is an empty block, and the container writes no chunk for it:
    the file holds the three rows of the other block, in one chunk."""
    import io

    import numpy as np

    from sim.log.mcap.container import McapFile
    from sim.log.mcap.wire import encode_rows

    f = io.BytesIO()
    m = McapFile(f, library="test", chunk_size=1 << 20)
    ch = m.add_channel("/gps", "protobuf", m.add_schema("s", "protobuf", b""))
    t = np.array([0, 50_000_000, 100_000_000], dtype=np.int64)
    empty = encode_rows(t[:0], t[:0], [(ch, FIX_TEMPLATE, np.zeros((0, 3)))])
    m.add_block(empty)
    m.add_block(encode_rows(t, np.arange(3), [(ch, FIX_TEMPLATE, np.ones((3, 3)))]))
    m.add_block(empty)
    m.finish()
    f.seek(0)
    reader = make_reader(f)
    assert reader.get_summary().statistics.chunk_count == 1
    assert [msg.log_time for _, _, msg in reader.iter_messages()] == t.tolist()
