"""The CLI's error contract (issue #24): exit 2 for bad input and for every OSError on input or
output (one line naming the path and the cause, nothing half-written), exit 4 for an internal
error (one line, the traceback in a log file, never on the terminal), one run at a time in an
output folder (`sim.outdir`: the lock, exit 2 naming the holder's pid) and no stale results of
an earlier run beside a new plan.

In-process tests call `sim.cli.main` with a library function monkeypatched to fail; the lock
test holds the lock from this process with fcntl and runs the CLI in a subprocess. No sleeps.
"""

from __future__ import annotations

import errno
import fcntl
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

import sim.pipeline
import sim.scenario
from sim.atomic import write_text
from sim.cli import EXIT_INTERNAL, build_parser, main
from sim.errors import CRASH_LOG, describe_oserror
from sim.log.mcap.flight import FlightMcapWriter
from sim.outdir import LOCK_NAME
from sim.studies.reliability import cli_command, cli_env

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scenarios" / "demo.yaml"
STALE = ("metrics.json", "report.md", "top_view.png", "flight.mcap", "harness.mcap")


def _err_line(capsys: pytest.CaptureFixture[str]) -> str:
    """stderr, which must be exactly one line with no traceback; returns it."""
    err = capsys.readouterr().err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err[:-1]


def _boom(*args: object, **kwargs: object) -> None:
    raise RuntimeError("the planner broke\non two lines")


# --- 1. internal error: exit 4, one line, the traceback in a log file ------------------------


def test_internal_error_exits_4_with_the_traceback_in_the_output_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(sim.pipeline, "make_plan", _boom)
    out = tmp_path / "out"
    assert main(["plan", str(DEMO), "-o", str(out)]) == EXIT_INTERNAL == 4
    log = out / CRASH_LOG
    assert _err_line(capsys) == (
        "skysweep: internal error: RuntimeError: the planner broke on two lines "
        f"(traceback in {log})"
    )
    text = log.read_text(encoding="utf-8")
    assert text.startswith("Traceback") and "RuntimeError: the planner broke" in text
    assert "_boom" in text
    assert {p.name for p in out.iterdir()} == {CRASH_LOG}  # the lock is gone, nothing else


def test_internal_error_without_an_output_folder_goes_to_a_temporary_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import sim.attached_scenario

    # evaluate loads the scenario through sim.attached_scenario, which holds its own name for
    # the loader once imported (whichever test imported it first)
    monkeypatch.setattr(sim.scenario, "load_scenario", _boom)
    monkeypatch.setattr(sim.attached_scenario, "load_scenario", _boom)
    assert main(["evaluate", str(tmp_path / "f.mcap"), "--scenario", str(DEMO)]) == 4
    line = _err_line(capsys)
    m = re.fullmatch(
        r"skysweep: internal error: RuntimeError: the planner broke on two lines "
        r"\(traceback in (.+)\)",
        line,
    )
    assert m, line
    log = Path(m.group(1))
    try:
        assert log.parent == Path(tempfile.gettempdir())
        assert "RuntimeError" in log.read_text(encoding="utf-8")
    finally:
        log.unlink()


def test_the_exit_codes_are_in_the_help_and_the_readme() -> None:
    helptext = build_parser().format_help()
    assert "4 internal error" in " ".join(helptext.split())
    readme = " ".join((REPO / "README.md").read_text(encoding="utf-8").split())
    assert "4 internal error" in readme


# --- 2. OSError on input or output: exit 2, one line, nothing half-written --------------------


@pytest.mark.parametrize(
    ("code", "cause"),
    [
        (errno.ENOSPC, "disk full"),
        (errno.EACCES, "permission denied"),
        (errno.ENOTDIR, "lies under a file, not a folder"),
        (errno.EISDIR, "is a folder, not a file"),
        (errno.ELOOP, "a symlink loop"),
    ],
)
def test_describe_oserror_names_the_path_and_the_cause(code: int, cause: str) -> None:
    assert describe_oserror(OSError(code, os.strerror(code), "out/plan.json")) == (
        f"out/plan.json: {cause}"
    )


def test_describe_oserror_sees_a_dangling_symlink(tmp_path: Path) -> None:
    link = tmp_path / "s.yaml"
    link.symlink_to(tmp_path / "gone.yaml")
    with pytest.raises(OSError) as e:
        link.read_text()
    assert describe_oserror(e.value) == f"{link}: a dangling symlink (to {tmp_path / 'gone.yaml'})"


def test_a_full_disk_exits_2_and_leaves_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    out = tmp_path / "out"
    assert main(["plan", str(DEMO), "-o", str(out)]) == 2
    assert _err_line(capsys) == f"skysweep: error: {out / 'plan.json'}: disk full"
    assert not out.exists()  # no plan.json, no temporary, no lock: the folder it made goes


def test_an_mcap_that_cannot_be_finished_leaves_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "flight.mcap"
    w = FlightMcapWriter(path)
    monkeypatch.setattr(os, "fsync", lambda fd: (_ for _ in ()).throw(OSError(errno.ENOSPC, "")))
    with pytest.raises(OSError) as e:
        w.close()
    assert e.value.errno == errno.ENOSPC and e.value.filename == str(path)
    assert list(tmp_path.iterdir()) == []


def test_the_output_folder_is_a_file(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    out.write_text("mine\n")
    assert main(["plan", str(DEMO), "-o", str(out)]) == 2
    assert _err_line(capsys) == f"skysweep: error: {out}: the output folder is a file, not a folder"
    assert out.read_text() == "mine\n"


def test_the_output_folder_lies_under_a_file(tmp_path: Path, capsys) -> None:
    (tmp_path / "f").write_text("mine\n")
    out = tmp_path / "f" / "out"
    assert main(["plan", str(DEMO), "-o", str(out)]) == 2
    assert _err_line(capsys) == f"skysweep: error: {out}: lies under a file, not a folder"


def test_the_output_folder_is_a_dangling_symlink(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    out.symlink_to(tmp_path / "nowhere")
    assert main(["plan", str(DEMO), "-o", str(out)]) == 2
    assert _err_line(capsys) == (
        f"skysweep: error: {out}: the output folder is a dangling symlink (to "
        f"{tmp_path / 'nowhere'}: missing, or a loop)"
    )
    assert not (tmp_path / "nowhere").exists()


def test_plan_json_is_a_folder(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    (out / "plan.json" / "x").mkdir(parents=True)
    assert main(["plan", str(DEMO), "-o", str(out)]) == 2
    assert _err_line(capsys) == f"skysweep: error: {out / 'plan.json'}: is a folder, not a file"
    assert sorted(p.name for p in out.iterdir()) == ["plan.json"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_output_folder(tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    out.mkdir()
    out.chmod(0o555)
    try:
        assert main(["plan", str(DEMO), "-o", str(out)]) == 2
        assert _err_line(capsys) == f"skysweep: error: {out / LOCK_NAME}: permission denied"
    finally:
        out.chmod(0o755)


# --- 3. one run per folder, unique temporary names, no stale results --------------------------


def test_a_second_run_into_a_locked_folder_is_refused_naming_the_holder(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    with open(out / LOCK_NAME, "w", encoding="utf-8") as f:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        f.write("4242\n")
        f.flush()
        r = subprocess.run(
            cli_command(["plan", str(DEMO), "-o", str(out)]),
            cwd=REPO, env=cli_env(), capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert r.returncode == 2, r.stderr
        assert "Traceback" not in r.stderr
        assert r.stderr == (
            f"skysweep: error: {out}: another skysweep run (pid 4242) is writing into this "
            "folder; wait for it or choose another -o\n"
        )
        assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]
        assert (out / LOCK_NAME).read_text() == "4242\n"  # the holder's lock is untouched


def test_a_held_lock_file_that_is_not_utf8_names_no_holder(tmp_path: Path, capsys) -> None:
    """The holder's pid is read from its lock file for the message: bytes that are not UTF-8
    there (not ours: edited or planted) were an internal error (UnicodeDecodeError)."""
    out = tmp_path / "out"
    out.mkdir()
    with open(out / LOCK_NAME, "wb") as f:
        fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        f.write(b"\xff\xfe42\n")
        f.flush()
        assert main(["plan", str(DEMO), "-o", str(out)]) == 2
        assert _err_line(capsys) == (
            f"skysweep: error: {out}: another skysweep run (pid unknown) is writing into this "
            "folder; wait for it or choose another -o"
        )


def _field_named(folder: Path, name: str) -> Path:
    """fields-pond-barn.yaml in `folder`, its field read from `folder / name`."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(REPO / "scenarios" / "fields-pond-barn.geojson", folder / name)
    text = (REPO / "scenarios" / "fields-pond-barn.yaml").read_text()
    (folder / "s.yaml").write_text(text.replace("fields-pond-barn.geojson", name))
    return folder / "s.yaml"


@pytest.mark.parametrize("command", ["plan", "fly", "run"])
def test_a_run_never_removes_or_writes_a_file_its_scenario_reads(
    tmp_path: Path, capsys, command: str
) -> None:
    """A field drawn as flight.geojson beside the scenario, the output folder that folder:
    `run` deleted it as an earlier run's map (and `run --figures` would have written its own
    map there). Refused before the folder is touched."""
    scn = _field_named(tmp_path, "flight.geojson")
    before = (tmp_path / "flight.geojson").read_bytes()
    assert main([command, str(scn), "-o", str(tmp_path)]) == 2
    assert _err_line(capsys) == (
        f"skysweep: error: {tmp_path / 'flight.geojson'}: this is a file the scenario reads "
        "(flight.geojson), an input; choose another output folder"
    )
    assert (tmp_path / "flight.geojson").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flight.geojson", "s.yaml"]
    # the scenario itself named as an output
    (tmp_path / "report.md").write_text(DEMO.read_text())
    assert main([command, str(tmp_path / "report.md"), "-o", str(tmp_path)]) == 2
    assert "report.md: this is the scenario, an input;" in _err_line(capsys)


def test_export_never_writes_over_its_scenario_or_a_file_it_reads(tmp_path: Path, capsys) -> None:
    scn = _field_named(tmp_path, "field.geojson")
    assert main(["plan", str(scn), "-o", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    plan = tmp_path / "out" / "plan.json"
    kept = {p: p.read_bytes() for p in (scn, tmp_path / "field.geojson")}
    for target, what in (
        (scn, "the scenario"),
        (tmp_path / "field.geojson", "a file the scenario reads (field.geojson)"),
    ):
        rc = main(["export", str(plan), "--format", "geojson", "-o", str(target),
                   "--scenario", str(scn)])  # fmt: skip
        assert rc == 2
        assert _err_line(capsys) == (
            f"skysweep: error: {target}: this is {what}, an input; write the export elsewhere"
        )
    assert {p: p.read_bytes() for p in kept} == kept


def test_an_earlier_runs_results_are_removed_when_a_run_starts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """An interrupted second run leaves neither its own half nor the first run's results."""

    def interrupted(*args: object) -> None:
        raise KeyboardInterrupt

    out = tmp_path / "out"
    out.mkdir()
    for name in (*STALE, "notes.txt", "mission.plan"):
        (out / name).write_text("first run\n")
    monkeypatch.setattr(sim.pipeline, "make_plan", interrupted)
    assert main(["run", str(DEMO), "-o", str(out), "-q"]) == 130
    assert capsys.readouterr().err == "skysweep: interrupted\n"
    # not ours, or maybe an input (fly --mission OUTDIR/mission.plan): kept
    assert sorted(p.name for p in out.iterdir()) == ["mission.plan", "notes.txt"]


def test_temporary_names_are_unique_per_writer(tmp_path: Path) -> None:
    path = tmp_path / "flight.mcap"
    a, b = FlightMcapWriter(path), FlightMcapWriter(path)
    try:
        assert a.partial_path != b.partial_path
        assert str(os.getpid()) in a.partial_path.name
        assert a.partial_path.parent == path.parent
    finally:
        a.close()
        b.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flight.mcap"]


def test_atomic_write_cleans_its_temporary_on_error(tmp_path: Path, monkeypatch) -> None:
    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError) as e:
        write_text(tmp_path / "a.json", "{}")
    assert e.value.errno == errno.ENOSPC and e.value.filename == str(tmp_path / "a.json")
    assert list(tmp_path.iterdir()) == []


def test_an_oserror_reading_an_input_exits_2_naming_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    def unreadable(path: object) -> None:
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))

    monkeypatch.setattr(sim.scenario, "load_scenario", unreadable)
    out = tmp_path / "out"
    assert main(["run", str(DEMO), "-o", str(out)]) == 2
    assert _err_line(capsys) == f"skysweep: error: {DEMO}: permission denied"
    assert not out.exists()
