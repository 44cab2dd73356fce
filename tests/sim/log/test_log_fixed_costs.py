"""What a flight log costs besides its rows (issue 22): the git revision read from the
repository's files, the version a constant, plan.json's text attached as it is, the MCAP
records written by sim.log.mcap.records as mcap writes them, and no mcap package, protobuf,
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


def test_a_flight_log_imports_no_protobuf_pyproj_or_importlib_metadata(tmp_path):
    scn = ROOT / "scenarios" / "regression" / "calm.yaml"
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(scn), str(tmp_path / "f.mcap")],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    imported = set(out.stdout.split())
    # the writer's stack is imported here (the check sees imports), but not the mcap package
    # (sim.log.mcap.records writes its records), protobuf or Foxglove's schema modules
    # (sim.log.mcap.schema_store, sim.log.mcap.wire), pyproj, importlib.metadata, html or secrets
    assert {"sim.log.mcap.flight", "sim.log.mcap.schema_store", "zstandard"} <= imported
    unwanted = {"mcap", "pyproj", "importlib.metadata", "html", "secrets", "numpy.ma"}
    tops = {m.split(".")[0] for m in imported}
    assert not imported & unwanted, sorted(imported & unwanted)
    assert not tops & {"google", "foxglove_schemas_protobuf"}, sorted(imported)
    assert (tmp_path / "f.geojson").exists()  # write_flight_log's default: the map files too


def test_records_are_the_bytes_mcap_writes():
    """Each record of sim.log.mcap.records against `mcap.records`' own serialisation, with
    non-ASCII strings, empty and several-entry maps."""
    from mcap import records as m
    from mcap.data_stream import RecordBuilder

    from sim.log.mcap import records as r

    def ours_vs(theirs) -> bytes:
        rb = RecordBuilder()
        theirs.write(rb)
        return rb.end()

    meta = {"scenario": "pond ü", "é": "", "seed": "1"}
    chunk = dict(
        message_start_time=1,
        message_end_time=2**62,
        chunk_start_offset=300,
        chunk_length=4000,
        message_index_offsets={1: 4300, 2: 4400, 6: 4500},
        message_index_length=600,
        compression="zstd",
        compressed_size=3000,
        uncompressed_size=9000,
    )
    stats = dict(
        message_count=9603,
        schema_count=6,
        channel_count=6,
        attachment_count=2,
        metadata_count=2,
        chunk_count=3,
        message_start_time=5,
        message_end_time=6,
        channel_message_counts={1: 2400, 2: 2400, 5: 2},
    )
    cases = [
        (r.header("", "skysweep 0.1.0"), m.Header(profile="", library="skysweep 0.1.0")),
        (r.footer(10, 20, 0xDEADBEEF), m.Footer(10, 20, 0xDEADBEEF)),
        (
            r.schema(2, "foxglove.Pose", "protobuf", b"\x00\x01"),
            m.Schema(id=2, name="foxglove.Pose", encoding="protobuf", data=b"\x00\x01"),
        ),
        (
            r.channel(3, 2, "/tf", "protobuf", {}),
            m.Channel(id=3, topic="/tf", message_encoding="protobuf", schema_id=2, metadata={}),
        ),
        (
            r.channel(4, 1, "/ü", "protobuf", meta),
            m.Channel(id=4, topic="/ü", message_encoding="protobuf", schema_id=1, metadata=meta),
        ),
        (
            b"".join(r.attachment_parts(0, 0, "scenario.yaml", "application/yaml", "ő".encode())),
            m.Attachment(
                create_time=0,
                log_time=0,
                name="scenario.yaml",
                media_type="application/yaml",
                data="ő".encode(),
            ),
        ),
        (
            r.attachment_index(8, 90, 1, 2, 5, "plan.json", "application/json"),
            m.AttachmentIndex(
                offset=8,
                length=90,
                log_time=1,
                create_time=2,
                data_size=5,
                name="plan.json",
                media_type="application/json",
            ),
        ),
        (r.metadata("skysweep", meta), m.Metadata(name="skysweep", metadata=meta)),
        (r.metadata_index(7, 70, "sk"), m.MetadataIndex(offset=7, length=70, name="sk")),
        (r.chunk_index(**chunk), m.ChunkIndex(**chunk)),
        (r.statistics(**stats), m.Statistics(**stats)),
        (r.summary_offset(r.SCHEMA, 100, 50), m.SummaryOffset(r.SCHEMA, 100, 50)),
        (r.data_end(0), m.DataEnd(data_section_crc=0)),
    ]
    for ours, theirs in cases:
        assert ours == ours_vs(theirs), type(theirs).__name__
