"""Atomic file output: write to a temporary file in the target's folder, then rename.

An interrupted or failed write (a full disk) leaves the previous file (or none), never a torn
one, and no temporary file (mkstemp's name is unique: two runs never share one). Only a regular
file (or nothing) is written over: the rename would replace a device node, a FIFO or a socket
(`-o /dev/full` made /dev/full a regular file, as root), and a folder fails only after the
whole file is written, so both are refused before anything is written.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

from sim.errors import UserError, non_regular_kind


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w") -> Iterator[IO]:
    """Open a temporary sibling of `path` for writing; rename it over `path` on success."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open writes only ('w' or 'wb'), got {mode!r}")
    path = Path(path)
    check_target(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        f = os.fdopen(fd, mode, **({"encoding": "utf-8"} if mode == "w" else {}))
    except BaseException:
        os.close(fd)
        Path(tmp).unlink(missing_ok=True)
        raise
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual permissions
        with f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        # name the file the user asked for (a full disk's write error names no file at all)
        raise OSError(e.errno, e.strerror, str(path)) from e
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def check_target(path: Path) -> None:
    """OSError (naming `path`) when `path` exists and is not a regular file; a symlink counts as
    what it points to (a dangling one as nothing: the rename replaces the link). `atomic_open`
    checks its target; a command that writes several files checks them all before the first."""
    try:
        mode = os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        return
    kind = non_regular_kind(mode)
    if kind == "a folder":
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
    if kind is not None:
        raise OSError(errno.EINVAL, f"is {kind}, not a regular file: not written over", str(path))


def write_text(path: str | os.PathLike, text: str) -> None:
    with atomic_open(path, "w") as f:
        f.write(text)


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    with atomic_open(path, "wb") as f:
        f.write(data)


def check_not_inputs(
    outputs: Sequence[Path], inputs: Sequence[tuple[Path, str]], instead: str
) -> None:
    """UserError when one of `outputs` is (resolves to) one of `inputs` ((path, what it is)),
    before anything is written: no command writes over, or removes, one of its own inputs.
    `instead` ends the message ("write the export elsewhere")."""
    given = {Path(path).resolve(): what for path, what in inputs}
    for out in outputs:
        what = given.get(Path(out).resolve())
        if what is not None:
            raise UserError(f"{out}: this is {what}, an input; {instead}")
