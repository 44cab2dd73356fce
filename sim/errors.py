"""Errors that mean "the user's input is wrong", not "the program is wrong".

No paper or equation: this is plumbing. The CLI catches `UserError`, prints its one-line str and
exits with status 2, without a traceback; an `OSError` on input or output is bad input too
(`describe_oserror` gives its line: the path and the cause). Everything else is a bug: the CLI
prints one line and writes the traceback to a log file (`write_crash_log`), exit 4.

The message names what is wrong and where, in the compiler style `file:line: key: problem`,
e.g. ``demo.yaml:12: area.polygn: unknown key (did you mean 'polygon'?)``.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import tempfile
import traceback
from pathlib import Path

__all__ = [
    "CRASH_LOG",
    "ScenarioError",
    "UserError",
    "describe_exception",
    "describe_oserror",
    "non_regular_kind",
    "write_crash_log",
]

CRASH_LOG = "skysweep-internal-error.log"

_CAUSES = {
    errno.ENOSPC: "disk full",
    errno.EDQUOT: "disk quota exceeded",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.EROFS: "read-only file system",
    errno.ENOTDIR: "lies under a file, not a folder",
    errno.EISDIR: "is a folder, not a file",
    errno.ELOOP: "a symlink loop",
    errno.EEXIST: "exists and is a file, not a folder",
    errno.ENAMETOOLONG: "name too long",
}

_WS = re.compile(r"\s+")


def _one_line(text: str) -> str:
    """Collapse every run of whitespace (newlines included) into one space."""
    return _WS.sub(" ", text).strip()


class UserError(Exception):
    """Bad input from the user. ``str(err)`` is a one-line message; the CLI prints it, exits 2."""

    def __init__(self, message: str) -> None:
        super().__init__(_one_line(message))

    @property
    def message(self) -> str:
        """The one-line message (same as ``str(self)``)."""
        return str(self.args[0])


class ScenarioError(UserError):
    """A scenario (or aircraft limits) file that cannot be used, with where and why.

    ``str(err)`` is ``source:line: key: problem``; parts that are unknown are left out (a file
    that cannot be read has no line, an empty file has no key). The parts are kept as
    attributes for tests and tools.
    """

    def __init__(
        self,
        problem: str,
        *,
        source: str | None = None,
        line: int | None = None,
        key: str | None = None,
    ) -> None:
        self.problem = _one_line(problem)
        self.source = source
        self.line = line
        self.key = key
        where = ""
        if source is not None:
            where = source if line is None else f"{source}:{line}"
        parts = [p for p in (where, key) if p]
        parts.append(self.problem)
        super().__init__(": ".join(parts))


def describe_oserror(e: OSError) -> str:
    """One line for an OSError: ``path: cause`` (``path: cause (strerror)`` when the cause is
    ours), e.g. ``out/plan.json: disk full``; a missing file behind a symlink is a dangling
    symlink."""
    path = e.filename
    cause = _CAUSES.get(e.errno or -1)
    if e.errno == errno.ENOENT and path is not None and os.path.islink(path):
        cause = f"a dangling symlink (to {os.readlink(path)})"
    if cause is None:
        cause = e.strerror or type(e).__name__
    if path is None:
        return _one_line(f"{cause} ({e})" if str(e) != cause else cause)
    where = os.fsdecode(path)
    if e.filename2 is not None:
        where = f"{where} -> {os.fsdecode(e.filename2)}"
    return _one_line(f"{where}: {cause}")


_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def non_regular_kind(mode: int) -> str | None:
    """What a file of this `st_mode` is when it is not a regular file ("a character device"),
    None for a regular file: for the messages that refuse to read or write anything else."""
    if stat.S_ISREG(mode):
        return None
    for test, what in _KINDS:
        if test(mode):
            return what
    return "not a regular file"


def describe_exception(e: BaseException) -> str:
    """One line for an exception a foreign parser raised on a file it could not read: its type,
    and its text when it has one (``error: unpack requires a buffer of 8 bytes``)."""
    text = _one_line(str(e))
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def write_crash_log(exc: BaseException, folder: Path | None) -> Path | None:
    """Write `exc`'s traceback to ``folder/CRASH_LOG`` when `folder` is an existing, writable
    folder, else to a new temporary file; return its path (None if nothing could be written)."""
    text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    if folder is not None and folder.is_dir():
        path = folder / CRASH_LOG
        try:
            path.write_text(text, encoding="utf-8")
            return path
        except OSError:
            pass
    try:
        fd, name = tempfile.mkstemp(prefix="skysweep-internal-error-", suffix=".log")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        return Path(name)
    except OSError:
        return None
