"""Nothing lost, nothing torn: real `skysweep` processes interrupted by SIGINT or SIGTERM while
they plan, fly or sweep leave every file in their output folder whole (each one parses) or
absent, no temporary files, and exit 130 with a one-line message and no traceback; an
interrupted flight's partial log is saved (flight.mcap) before the exit.

No test waits a fixed delay and accepts whatever came of it: each process is paused at a named
point (`sim.testhooks`: SKYSWEEP_TEST_PAUSE_AT) and signalled there, so each test has one
outcome to assert."""

from __future__ import annotations

import signal
import subprocess
from pathlib import Path

import pytest

from sim.outdir import LOCK_NAME
from sim.studies.reliability import cli_command, cli_env, parse_output_folder
from sim.studies.sweep import read_results
from sim.testhooks import interrupt_when_paused, pause_env, release, wait_until_paused

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scenarios" / "demo.yaml"


def _interrupt(args: list[str], point: str, sig: int, tmp_path: Path) -> tuple[int, str]:
    """Run ``skysweep ARGS``, paused at `point` (`sim.testhooks`), and send it `sig` there."""
    rc, err, _ = interrupt_when_paused(
        cli_command(args), point=point, folder=tmp_path / "pause", sig=sig, env=cli_env(),
        cwd=REPO,
    )  # fmt: skip
    return rc, err


def _check_interrupted(rc: int, err: str, out: Path) -> None:
    """Exit 130, the one-line message last on stderr, no traceback, every file whole."""
    assert rc == 130, (rc, err)
    assert "Traceback" not in err, err
    assert err.splitlines()[-1] == "skysweep: interrupted", err
    assert parse_output_folder(out) == []


def _plan_paused(out: Path, env: dict, pause: Path) -> subprocess.Popen:
    """`skysweep plan DEMO -o out` started with `env` and waited for at its pause point."""
    proc = subprocess.Popen(
        cli_command(["plan", str(DEMO), "-o", str(out)]), cwd=REPO, env=env, text=True,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )  # fmt: skip
    assert wait_until_paused(proc, pause) == proc.pid
    return proc


def _files(out: Path) -> set[str]:
    return {p.name for p in out.iterdir()} if out.exists() else set()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize(
    ("point", "left"),
    [("planning", set()), ("plot-plan", {"plan.json"})],
)
def test_interrupted_plan_leaves_whole_files_or_none(
    tmp_path: Path, point: str, left: set[str], sig
) -> None:
    """While the planner is about to run nothing is written; while the figure is about to be
    drawn plan.json is whole and plan.png absent."""
    out = tmp_path / "out"
    rc, err = _interrupt(["plan", str(DEMO), "-o", str(out)], point, sig, tmp_path)
    _check_interrupted(rc, err, out)
    assert err == "skysweep: interrupted\n"
    assert _files(out) == left


def test_a_released_pause_lets_the_command_finish(tmp_path: Path) -> None:
    """The pause itself changes nothing: let go, the paused command writes what it always does."""
    out, pause = tmp_path / "out", tmp_path / "pause"
    env = {**cli_env(), **pause_env("planning", pause)}
    proc = _plan_paused(out, env, pause)
    assert _files(out) == {LOCK_NAME}  # the run holds the folder (sim.outdir); nothing written
    assert (out / LOCK_NAME).read_text() == f"{proc.pid}\n"
    release(pause)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert _files(out) == {"plan.json", "plan.png"}
    assert parse_output_folder(out) == []


@pytest.mark.jsbsim
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_interrupted_flight_saves_what_was_flown(tmp_path: Path, sig) -> None:
    """Signalled once the 50th row of the flight log is recorded: the flight stops there, and
    the 50 rows are saved, marked interrupted."""
    out = tmp_path / "out"
    # plan first: `fly` reuses OUTDIR/plan.json made from this scenario, so the flight (not
    # the planning) is under way when the signal comes
    from sim.cli import main

    assert main(["plan", str(DEMO), "-o", str(out)]) == 0
    rc, err = _interrupt(["fly", str(DEMO), "-o", str(out), "-q"], "flight-row#50", sig, tmp_path)
    _check_interrupted(rc, err, out)
    assert "interrupted: wrote what was flown to" in err, err
    # no map files: `fly` writes them with --figures only
    assert _files(out) == {"plan.json", "plan.png", "flight.mcap", "foxglove-layout.json"}
    from sim.log.mcap.reading import read_flight_mcap

    lg = read_flight_mcap(out / "flight.mcap")
    assert lg.meta["status"] == "interrupted"
    assert len(lg) == 50


@pytest.mark.jsbsim
def test_a_flight_interrupted_at_its_first_row_leaves_no_unreadable_log(tmp_path: Path) -> None:
    """Signalled when the first row is recorded: one row is less than `evaluate` reads back, so
    no flight.mcap (nor its maps) is written rather than one that is refused later."""
    out = tmp_path / "out"
    from sim.cli import main

    assert main(["plan", str(DEMO), "-o", str(out)]) == 0
    rc, err = _interrupt(
        ["fly", str(DEMO), "-o", str(out), "-q"], "flight-row#1", signal.SIGINT, tmp_path
    )
    _check_interrupted(rc, err, out)
    assert "interrupted before the flight logged two rows: no flight.mcap" in err, err
    assert _files(out) == {"plan.json", "plan.png"}


def test_interrupted_sweep_leaves_whole_files(tmp_path: Path) -> None:
    """SIGTERM while the sweep's process is paused after its first row was saved: exit 130,
    that row kept, every file of the runs whole (the worker's run goes on until the pool is
    stopped)."""
    out = tmp_path / "sweep"
    sweep = REPO / "scenarios" / "sweeps" / "turn_radius.yaml"
    args = ["sweep", str(sweep), "-o", str(out), "--workers", "1", "-q"]
    rc, err = _interrupt(args, "sweep-row-saved", signal.SIGTERM, tmp_path)
    assert rc == 130, (rc, err)
    assert "Traceback" not in err, err
    assert err.splitlines()[-1].startswith("skysweep: interrupted; finished runs are saved")
    assert len(read_results(out / "results.jsonl")) == 1
    assert parse_output_folder(out) == []


def test_the_folder_checker_sees_a_torn_file(tmp_path: Path) -> None:
    import shutil

    from sim.cli import main

    out = tmp_path / "out"
    assert main(["plan", str(REPO / "scenarios/regression/calm.yaml"), "-o", str(out)]) == 0
    assert parse_output_folder(out) == []
    torn = tmp_path / "torn"
    shutil.copytree(out, torn)
    data = (torn / "plan.json").read_bytes()
    (torn / "plan.json").write_bytes(data[: len(data) // 2])
    png = (torn / "plan.png").read_bytes()
    (torn / "plan.png").write_bytes(png[: len(png) // 2])
    (torn / ".plan.json.x.tmp").write_text("")
    problems = parse_output_folder(torn)
    assert len(problems) == 3, problems


@pytest.mark.parametrize("call", [1, 6])
def test_interrupt_while_the_handlers_are_set_or_restored_exits_130(
    monkeypatch, capsys, tmp_path: Path, call: int
) -> None:
    """The CI once saw a SIGINT land inside `signal.signal` as main() installed its SIGTERM
    handler: a traceback and an abort (-6) at shutdown. Call 1 is the first of the set-up
    (sim.interrupts.begin; the restore follows), call 6 the last of the restore after the
    command ran (sim.interrupts.end puts back the caller's three handlers)."""
    import sim.cli as cli
    from sim import interrupts

    real = signal.signal
    calls = []

    def flaky(signum, handler):
        calls.append(signum)
        out = real(signum, handler)
        if len(calls) == call:
            raise KeyboardInterrupt
        return out

    monkeypatch.setattr(interrupts.signal, "signal", flaky)
    rc = cli.main(["plan", str(DEMO), "-o", str(tmp_path / "o")])
    monkeypatch.undo()
    assert rc == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "skysweep: interrupted"
    assert calls[-3:] == [signal.SIGINT, signal.SIGTERM, signal.SIGALRM]
    assert len(calls) == (4 if call == 1 else 6)
    # the caller's handlers are back: a library caller keeps its own
    assert signal.getsignal(signal.SIGTERM) is not interrupts.on_signal


def test_the_program_handles_signals_from_its_first_line() -> None:
    """Run as a program, sim.cli installs sim.interrupts' handler before any other import (a
    signal during the imports is exit 130 with one line, never a traceback); imported as a
    library it leaves SIGINT alone."""
    import subprocess
    import sys

    probe = (
        "import runpy, signal, sys\n"
        "calls = []\n"
        "real = signal.signal\n"
        "def rec(s, h):\n"
        "    if not calls:\n"
        "        calls.append(sorted(m for m in sys.modules if m.startswith(('sim', 'numpy'))))\n"
        "    calls.append((s, getattr(h, '__name__', h)))\n"
        "    return real(s, h)\n"
        "signal.signal = rec\n"
        "sys.argv = ['sim.cli', '--help']\n"
        "try:\n"
        "    runpy.run_module('sim.cli', run_name=sys.argv.pop())\n"
        "except SystemExit:\n"
        "    pass\n"
        "print(calls[:2])\n"
    )
    env = {"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"}
    for run_name, expect in (
        ("__main__", "[['sim', 'sim.interrupts'], (<Signals.SIGINT: 2>, 'on_signal')]"),
        ("sim.cli", "[]"),
    ):
        r = subprocess.run(
            [sys.executable, "-c", probe.replace("sys.argv.pop()", repr(run_name))],
            cwd=REPO, env=env, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        # (the help text comes first when run as the program)
        assert r.stdout.strip().splitlines()[-1] == expect, (run_name, r.stdout, r.stderr)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_inside_an_import_waits_for_it_then_exits_130(tmp_path: Path, sig) -> None:
    """The issue's abort: a SIGTERM during the lazy matplotlib import ended in "Fatal Python
    error" (SIGABRT). Paused inside the import of sim.report.figures (sim.testhooks
    `import-figures`) and signalled there (twice), the real process exits 130 with the one
    line and writes nothing (that the signal waits for the end of the import is pinned by
    tests/sim/test_interrupts.py, where it can be seen)."""
    out, pause = tmp_path / "out", tmp_path / "pause"
    env = {**cli_env(), **pause_env("import-figures", pause)}
    proc = _plan_paused(out, env, pause)
    proc.send_signal(sig)
    proc.send_signal(sig)  # a second one, while the first waits: ignored
    release(pause)
    _, err = proc.communicate(timeout=300)
    assert (proc.returncode, err) == (130, "skysweep: interrupted\n")
    assert not out.exists()


def test_a_storm_of_sigterms_exits_130(tmp_path: Path) -> None:
    """Many SIGTERMs at one pause point (planning): the first raises, the rest are ignored, so
    the clean-up is never cut short by the default action (exit 143)."""
    out, pause = tmp_path / "out", tmp_path / "pause"
    env = {**cli_env(), **pause_env("planning", pause)}
    proc = _plan_paused(out, env, pause)
    for _ in range(50):
        proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert (proc.returncode, err) == (130, "skysweep: interrupted\n")
    assert parse_output_folder(out) == []


def test_the_reports_interruptions_pause_at_points_the_code_has() -> None:
    """reports/reliability.md part 4 signals processes at pause points: each must be one that
    a `pause_at` call names (a misspelt point would never pause: the process would finish, and
    the report's row fail), and not `import-figures`, where the process waits in the import
    for a release the report does not send."""
    import re

    from sim.studies.reliability import INTERRUPTIONS

    calls = set()
    for f in (REPO / "sim").rglob("*.py"):
        calls |= set(re.findall(r'pause_at\("([a-z-]+)"\)', f.read_text(encoding="utf-8")))
    assert {"planning", "plot-plan", "flight-row", "sweep-row-saved"} <= calls
    points = {point.partition("#")[0] for _, _, point, _, _ in INTERRUPTIONS}
    assert points <= calls - {"import-figures"}, points - calls
