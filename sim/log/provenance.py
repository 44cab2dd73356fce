"""Where a flight log comes from: the software's version and the git revision of its code.

Every flight MCAP records them (`sim.log.mcap.flight`: metadata `software_version`,
`git_revision`). Both are looked up cheaply, since a sweep writes thousands of logs and a
short flight's log is dominated by fixed costs (issue 22): the version is the constant
`__version__` of `sim` (pyproject.toml's; a test pins that they agree), not `importlib.metadata`,
whose import alone costs ~25 ms; the revision is read from the repository's own files, as git
keeps them (git-repository-layout(5): `HEAD`, a loose ref under `refs/`, or a line of
`packed-refs`; a worktree's `.git` file naming its git directory, whose `commondir` holds the
shared refs), once a process, with `git rev-parse HEAD` only when the files do not say.
"""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

from sim import __version__


def software_version() -> str:
    """skysweep's version (`__version__` of `sim`, pyproject.toml's; a test pins that they agree):
    a constant, not `importlib.metadata`, whose import alone costs a flight log ~25 ms."""
    return __version__


_HEX = frozenset("0123456789abcdef")


def _rev(text: str) -> str | None:
    rev = text.strip()
    return rev if len(rev) == 40 and set(rev) <= _HEX else None


def _git_dir(start: Path) -> Path | None:
    """The git directory of the repository holding `start`: the first `.git` up the tree, a
    folder, or a file `gitdir: PATH` (a worktree's, a submodule's)."""
    for folder in (start, *start.parents):
        dot = folder / ".git"
        if dot.is_dir():
            return dot
        if dot.is_file():
            text = dot.read_text(encoding="utf-8").strip()
            if text.startswith("gitdir:"):
                return (folder / text[len("gitdir:") :].strip()).resolve()
            return None
    return None


def _read_ref(git_dir: Path, ref: str) -> str | None:
    """A ref's commit from the files git keeps it in: loose (`<dir>/<ref>`, in the worktree's
    own git directory, then the common one) or `packed-refs` (lines "<sha> <ref>")."""
    common = git_dir
    if (git_dir / "commondir").is_file():
        common = (git_dir / (git_dir / "commondir").read_text(encoding="utf-8").strip()).resolve()
    for base in (git_dir, common):
        if (base / ref).is_file():
            return _rev((base / ref).read_text(encoding="utf-8"))
    packed = common / "packed-refs"
    if packed.is_file():
        for line in packed.read_text(encoding="utf-8").splitlines():
            sha, _, name = line.partition(" ")
            if name.strip() == ref:
                return _rev(sha)
    return None


def git_revision_of(folder: Path) -> str | None:
    """HEAD of the repository holding `folder`, read from its files (HEAD, then the ref it
    names: no `git` process, a few hundred microseconds); `git rev-parse HEAD` when the files
    do not say (a ref format this does not read); None when unknown."""
    try:
        git_dir = _git_dir(folder.resolve())
        if git_dir is None:
            return None
        head = (git_dir / "HEAD").read_text(encoding="utf-8").strip()
        rev = _read_ref(git_dir, head[4:].strip()) if head.startswith("ref:") else _rev(head)
    except (OSError, UnicodeDecodeError):
        rev = None
    if rev is not None:
        return rev
    try:
        out = subprocess.run(
            ["git", "-C", str(folder), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return _rev(out.stdout) if out.returncode == 0 else None


@functools.lru_cache(maxsize=1)
def git_revision() -> str | None:
    """HEAD of the repository this module lives in, None when unknown (looked up once a
    process)."""
    return git_revision_of(Path(__file__).resolve().parent)
