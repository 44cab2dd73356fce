"""The output folder of `skysweep plan`, `fly` and `run`: one run at a time, no stale results.

No paper or equation: this is plumbing. `OutputFolder.take(path)` is called by a command once
its input has loaded (bad input leaves no folder behind) and before it writes anything:

- `path` must be a folder or absent (an existing file there is refused, exit 2), and none of
  the files a command writes there or removes (`OUTPUT_NAMES`) may be one of its inputs (the
  scenario, the files it reads): those are refused before anything is touched;
- the folder is locked: ``fcntl.flock`` on ``path/.skysweep.lock``, non-blocking, the file
  holding the pid of the run that holds it; a second run into the same folder is refused
  (`UserError`, exit 2) with that pid. The lock file is removed when the run ends (an
  interrupted run too, even inside `take`), and so is the folder if this run created it and
  wrote nothing (a plan that failed its check leaves no folder behind); a run killed outright
  leaves the lock file, and the next run takes it over (the kernel released the lock with the
  process);
- the results of an earlier run that this run will rewrite (`STALE`) are removed, so an
  interrupted run never leaves the earlier run's metrics beside its own plan.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Sequence
from pathlib import Path
from typing import IO

from sim.atomic import check_not_inputs
from sim.errors import UserError

__all__ = ["LOCK_NAME", "OUTPUT_NAMES", "STALE", "OutputFolder"]

LOCK_NAME = ".skysweep.lock"
# what a plan, fly or run rewrites, and what describes a flight of an earlier plan (the report's
# figures: sim.report.run_report). Not plan.json or plan.png (`fly` reuses a plan), nor
# mission.plan / mission.param (`fly --mission` may read them from this folder).
STALE = (
    "metrics.json",
    "report.md",
    "top_view.png",
    "altitude.png",
    "errors.png",
    "flight.mcap",
    "flight.tlog",
    "harness.mcap",
    "foxglove-layout.json",
    "flight.geojson",
    "harness.geojson",
    "flight.kml",
    "harness.kml",
)
# every file a plan, fly or run writes into its folder, or removes from it (STALE)
OUTPUT_NAMES = (*STALE, "plan.json", "plan.png", "mission.plan", "mission.param")


def lock_holder(lock_path: Path) -> str:
    """The pid written in a lock file, or "unknown" (unreadable, not UTF-8, or no pid)."""
    try:
        text = lock_path.read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError):
        return "unknown"
    return text if text.isdigit() else "unknown"


def lock_folder(folder: Path) -> IO[str]:
    """Lock `folder` (see the module docstring); returns the open lock file."""
    lock_path = folder / LOCK_NAME
    while True:
        # O_NOFOLLOW: a symlink planted as the lock file is refused (ELOOP), not truncated
        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        f = os.fdopen(fd, "r+", encoding="utf-8")
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.close()
            raise UserError(
                f"{folder}: another skysweep run (pid {lock_holder(lock_path)}) is writing "
                "into this folder; wait for it or choose another -o"
            ) from None
        except BaseException:
            f.close()
            raise
        try:
            same = os.fstat(f.fileno()).st_ino == os.stat(lock_path).st_ino
        except FileNotFoundError:
            same = False  # the holder removed it as we opened it: take the new one
        if same:
            f.seek(0)
            f.truncate()
            f.write(f"{os.getpid()}\n")
            f.flush()
            return f
        f.close()


def unlock_folder(f: IO[str], folder: Path) -> None:
    """Remove the lock file and release the lock (in that order: a run that opened the old
    file as it was removed sees it is gone, `lock_folder`)."""
    with contextlib.suppress(OSError):
        os.unlink(folder / LOCK_NAME)
    f.close()


def remove_stale(folder: Path) -> None:
    for name in STALE:
        (folder / name).unlink(missing_ok=True)


class OutputFolder:
    """The output folder a command claims (`take`), released when the `with` block ends."""

    def __init__(self) -> None:
        self.lock: IO[str] | None = None
        self.folder: Path | None = None
        self.created = False

    def __enter__(self) -> OutputFolder:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.folder is None:
            return
        if self.lock is not None:
            unlock_folder(self.lock, self.folder)
            self.lock = None
        else:
            # interrupted inside `take`, before the lock was returned: a lock file holding this
            # run's pid, or an empty one in a folder this run made, is this run's to remove
            lock_path = self.folder / LOCK_NAME
            holder = lock_holder(lock_path)
            if holder == str(os.getpid()) or (self.created and holder == "unknown"):
                with contextlib.suppress(OSError):
                    lock_path.unlink()
        if self.created:  # a folder this run made and left empty (bad input) goes too
            with contextlib.suppress(OSError):
                self.folder.rmdir()

    def take(
        self, folder: Path, *, fresh: bool = True, inputs: Sequence[tuple[Path, str]] = ()
    ) -> None:
        """Create and lock `folder`, and remove the earlier run's results (module docstring),
        unless not `fresh` (`skysweep figures`, which draws from them). `inputs` ((path, what
        it is): the scenario and the files it reads, `Scenario.files_read`) must not be among
        the files a command writes there or removes (`OUTPUT_NAMES`): a field drawn as
        flight.geojson in the output folder was deleted as an earlier run's map."""
        if self.lock is not None:
            raise RuntimeError("an output folder is already taken")
        check_not_inputs(
            [folder / name for name in OUTPUT_NAMES], inputs, "choose another output folder"
        )
        if folder.is_symlink() and not folder.exists():
            raise UserError(
                f"{folder}: the output folder is a dangling symlink (to {os.readlink(folder)}: "
                "missing, or a loop)"
            )
        if folder.exists() and not folder.is_dir():
            raise UserError(f"{folder}: the output folder is a file, not a folder")
        # the folder is known before it is made, so that a signal anywhere from here on
        # (sim.interrupts) leaves no folder of this run's behind (`__exit__`)
        self.created = not folder.exists()
        self.folder = folder
        folder.mkdir(parents=True, exist_ok=True)
        self.lock = lock_folder(folder)
        if fresh:
            remove_stale(folder)
