"""What a flight log costs besides its rows (issue 22): the git revision read from the
repository's files, the version a constant, plan.json's text attached as it is, and no
pyproj or importlib.metadata imported to write a log."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import sim
from sim.log.flightlog import FLOAT_COLUMNS, FlightLog
from sim.log.mcap.flight import write_flight_mcap
from sim.log.provenance import git_revision, git_revision_of

ROOT = Path(__file__).resolve().parents[3]


def _git(cwd: Path, *args: str) -> str:
    out = subprocess.run(
        ["git", "-c", "user.name=t", "-c", "user.email=t@t", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.strip()


def _commit(repo: Path, name: str) -> str:
    (repo / name).write_text(name)
    _git(repo, "add", name)
    _git(repo, "commit", "-q", "-m", name)
    return _git(repo, "rev-parse", "HEAD")


def test_git_revision_read_from_the_files_as_git_says(tmp_path):
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q", "-b", "main")
    first = _commit(repo, "a")
    sub = repo / "deep" / "er"
    sub.mkdir(parents=True)
    assert git_revision_of(sub) == first  # the loose ref, found from a subfolder
    second = _commit(repo, "b")
    _git(repo, "pack-refs", "--all")  # the ref now only in packed-refs
    assert not (repo / ".git" / "refs" / "heads" / "main").exists()
    assert git_revision_of(sub) == second
    _git(repo, "checkout", "-q", "--detach", first)  # HEAD a commit, not a ref
    assert git_revision_of(repo) == first
    _git(repo, "checkout", "-q", "main")
    wt = tmp_path / "wt"
    _git(repo, "worktree", "add", "-q", "-b", "side", str(wt))  # .git a file: gitdir, commondir
    third = _commit(wt, "c")
    assert git_revision_of(wt) == third != second
    assert git_revision_of(repo) == second
    plain = tmp_path / "plain"
    plain.mkdir()
    assert git_revision_of(plain) is None  # no repository: no revision


def test_the_projects_revision_is_heads():
    try:
        head = _git(ROOT, "rev-parse", "HEAD")
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    assert git_revision() == head


def test_the_version_is_pyprojects():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert sim.__version__ == meta["project"]["version"]


def _log(n: int) -> FlightLog:
    rng = np.random.default_rng(3)
    cols = {c: rng.normal(size=n) for c in FLOAT_COLUMNS}
    cols["t_ns"] = np.arange(n, dtype=np.int64) * 50_000_000
    cols["primitive"] = np.zeros(n, dtype=np.int64)
    return FlightLog.from_columns(cols, {})


def test_plan_json_text_is_attached_as_the_plan_would_be(tmp_path):
    doc = {"schema": "skysweep.plan/1", "trajectory": [[0.0, 1.5, 30.0], [0.1, 2.0, 30.0]]}
    log = _log(30)
    write_flight_mcap(tmp_path / "a.mcap", log, plan_doc=doc)
    text = json.dumps(doc, separators=(",", ":"))
    write_flight_mcap(tmp_path / "b.mcap", log, plan_doc=doc, plan_json=text)
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


CHILD = """
import sys
from pathlib import Path
from sim.log.flightlog import FlightLog
from sim.pipeline import write_flight_log
from sim.scenario import load_scenario
scn = load_scenario(Path(sys.argv[1]))
import numpy as np
from sim.log.flightlog import FLOAT_COLUMNS
cols = {c: np.zeros(5) for c in FLOAT_COLUMNS}
cols["t_ns"] = np.arange(5, dtype=np.int64) * 50_000_000
cols["primitive"] = np.zeros(5, dtype=np.int64)
before = set(sys.modules)
doc = {"trajectory": [[0.0, 0.0, 30.0], [100.0, 0.0, 30.0]], "segments": []}
write_flight_log(Path(sys.argv[2]), scn, FlightLog.from_columns(cols, {}), doc)
print(" ".join(sorted(set(sys.modules) - before)))
"""


def test_a_flight_log_imports_neither_pyproj_nor_importlib_metadata(tmp_path):
    scn = ROOT / "scenarios" / "regression" / "calm.yaml"
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(scn), str(tmp_path / "f.mcap")],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    imported = set(out.stdout.split())
    assert "mcap" in imported  # the writer's stack is imported here: the check sees imports
    assert not imported & {"pyproj", "importlib.metadata"}, sorted(imported)
    assert (tmp_path / "f.geojson").exists()  # write_flight_log's default: the map files too
