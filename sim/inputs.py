"""Reading an input file as an untrusted thing: a regular file of bounded size, the bound applied
while reading.

No paper or equation: this is plumbing. `read_bounded` looks at the path before it opens it
(`os.stat`: a FIFO, a device such as /dev/zero, a socket or a folder is refused without being
opened, so nothing blocks), opens it with ``O_NONBLOCK`` (a FIFO swapped in between the look and
the open still does not block), checks the opened file with `os.fstat` and reads at most
`limit + 1` bytes: a file that grows past the limit while it is read is refused too, and no
more than the limit is ever held in memory. The problems are an `InputFileError` (a
`UserError`, exit 2) whose `problem` the callers put after their own `file:` prefix.
"""

from __future__ import annotations

import os
from pathlib import Path

from sim.errors import UserError, describe_oserror, non_regular_kind

__all__ = ["InputFileError", "file_kind_problem", "read_bounded"]


class InputFileError(UserError):
    """An input that is not a regular file of at most the allowed size, or cannot be read.

    ``str(err)`` is ``path: problem``; `problem` alone is kept for callers that name the file
    their own way (the scenario loader's ``file:line: key: problem``)."""

    def __init__(self, path: str, problem: str) -> None:
        self.path = path
        self.problem = problem
        super().__init__(f"{path}: {problem}")


def read_bounded(path: str | os.PathLike, limit_bytes: int, what: str = "file") -> bytes:
    """The bytes of the regular file at `path`, at most `limit_bytes` of them (module doc).

    `what` names the input in the messages ("scenario file", "plan.json")."""
    name = os.fspath(path)
    try:
        kind = non_regular_kind(os.stat(name).st_mode)
        if kind is not None:
            raise InputFileError(name, f"is {kind}, not a regular {what}")
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise InputFileError(name, _cause(e)) from None
    try:
        st = os.fstat(fd)
        kind = non_regular_kind(st.st_mode)
        if kind is not None:
            raise InputFileError(name, f"is {kind}, not a regular {what}")
        if st.st_size > limit_bytes:
            raise InputFileError(name, _too_big(st.st_size, limit_bytes))
        chunks: list[bytes] = []
        n = 0
        while n <= limit_bytes:
            chunk = os.read(fd, min(1 << 20, limit_bytes + 1 - n))
            if not chunk:
                break
            chunks.append(chunk)
            n += len(chunk)
        if n > limit_bytes:
            raise InputFileError(name, _too_big(n, limit_bytes, grew=True))
        return b"".join(chunks)
    except OSError as e:
        raise InputFileError(name, _cause(e)) from None
    finally:
        os.close(fd)


def _cause(e: OSError) -> str:
    """``cannot read: `` and the cause part of `describe_oserror` (without the path, which the
    caller gives)."""
    line = describe_oserror(e)
    if e.filename is not None:
        prefix = f"{os.fsdecode(e.filename)}: "
        if line.startswith(prefix):
            line = line[len(prefix) :]
    return f"cannot read: {line}"


def _too_big(size: int, limit: int, grew: bool = False) -> str:
    if grew:
        return f"file is larger than the limit of {limit} bytes (it grew while it was read)"
    return f"file is {size} bytes, larger than the limit of {limit}"


def file_kind_problem(path: Path, what: str = "file") -> str | None:
    """Why `path` cannot be an input `what` (not there, not a regular file), else None: the
    look before a library opens a file by its name (rasterio a GeoTIFF)."""
    try:
        kind = non_regular_kind(os.stat(path).st_mode)
    except OSError as e:
        return _cause(e)
    return None if kind is None else f"is {kind}, not a regular {what}"
