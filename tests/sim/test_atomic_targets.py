"""The project's file writers write over a regular file or nothing (sim.atomic.check_target):
their rename would replace a FIFO, a device node or a socket, and a folder failed only after
the whole file was written. Each case is refused before anything is written, naming the file,
and what was there stays."""

from __future__ import annotations

import os
import stat

import pytest

from sim.atomic import check_target, write_text
from sim.errors import describe_oserror
from sim.log.mcap.flight import FlightMcapWriter
from tests.sim.log.test_logs import make_log


def test_a_fifo_target_is_refused_without_blocking_and_kept(tmp_path):
    fifo = tmp_path / "report.md"
    os.mkfifo(fifo)
    with pytest.raises(OSError) as e:
        write_text(fifo, "x")  # opening a FIFO to write would block: it is never opened
    assert describe_oserror(e.value) == (
        f"{fifo}: is a FIFO (named pipe), not a regular file: not written over"
    )
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]  # no temporary file


def test_a_folder_target_is_refused_before_the_write(tmp_path):
    (tmp_path / "plan.json").mkdir()
    with pytest.raises(IsADirectoryError) as e:
        write_text(tmp_path / "plan.json", "{}")
    assert describe_oserror(e.value) == f"{tmp_path / 'plan.json'}: is a folder, not a file"
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]


def test_regular_files_missing_ones_and_links_are_written(tmp_path):
    check_target(tmp_path / "none.txt")  # nothing there
    check_target(tmp_path / "no" / "such" / "folder.txt")
    (tmp_path / "old.txt").write_text("old")
    write_text(tmp_path / "old.txt", "new")
    assert (tmp_path / "old.txt").read_text() == "new"
    (tmp_path / "link.txt").symlink_to(tmp_path / "old.txt")
    write_text(tmp_path / "link.txt", "via link")  # the link is replaced, its target kept
    assert (tmp_path / "link.txt").read_text() == "via link"
    assert not (tmp_path / "link.txt").is_symlink() and (tmp_path / "old.txt").read_text() == "new"
    (tmp_path / "dangling.txt").symlink_to(tmp_path / "gone")
    write_text(tmp_path / "dangling.txt", "d")
    assert (tmp_path / "dangling.txt").read_text() == "d"
    (tmp_path / "to-fifo").symlink_to(tmp_path / "f")
    os.mkfifo(tmp_path / "f")
    with pytest.raises(OSError, match="FIFO"):
        check_target(tmp_path / "to-fifo")  # a link counts as what it points to


def test_flight_logs_are_not_renamed_over_a_fifo(tmp_path):
    fifo = tmp_path / "flight.mcap"
    os.mkfifo(fifo)
    with pytest.raises(OSError, match="FIFO"):
        FlightMcapWriter(fifo)
    os.mkfifo(tmp_path / "flight.npz")
    with pytest.raises(OSError, match="FIFO"):
        make_log(10).save_npz(tmp_path / "flight.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flight.mcap", "flight.npz"]
