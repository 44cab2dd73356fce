"""`sim.outdir.OutputFolder`: an interrupt anywhere inside `take` leaves no folder of the run's
behind (the flake of `test_a_signal_inside_an_import_waits_for_it_then_exits_130`: the deferred
signal landed between the folder's creation and the lock's return, and the folder stayed)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import sim.outdir as outdir
from sim.outdir import LOCK_NAME, OutputFolder


def _interrupted_take(folder: Path, monkeypatch, after_lock_file: bool) -> None:
    real = outdir.lock_folder

    def interrupted(f: Path):
        if after_lock_file:
            real(f).close()  # the lock file is made and holds this pid, then the signal
        raise KeyboardInterrupt("signal 2")

    monkeypatch.setattr(outdir, "lock_folder", interrupted)
    with pytest.raises(KeyboardInterrupt), OutputFolder() as of:
        of.take(folder)


@pytest.mark.parametrize("after_lock_file", [False, True])
def test_an_interrupt_inside_take_leaves_no_new_folder(tmp_path, monkeypatch, after_lock_file):
    folder = tmp_path / "a" / "out"
    _interrupted_take(folder, monkeypatch, after_lock_file)
    assert not folder.exists()


def test_an_interrupt_inside_take_keeps_a_folder_the_user_made(tmp_path, monkeypatch):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine\n")
    _interrupted_take(folder, monkeypatch, after_lock_file=True)
    assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]


def test_a_finished_take_removes_only_its_lock(tmp_path):
    folder = tmp_path / "out"
    with OutputFolder() as of:
        of.take(folder)
        assert (folder / LOCK_NAME).read_text() == f"{os.getpid()}\n"
        (folder / "plan.json").write_text("{}")
    assert sorted(p.name for p in folder.iterdir()) == ["plan.json"]
