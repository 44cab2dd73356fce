"""Pause points: a test stops a real `skysweep` process at a named point, then acts.

A test that signals a process after a fixed delay is luck: on a loaded machine the process may
not have started the part under test yet, or may have finished it. With a pause point the test
knows where the process is when it acts.

The process under test reads two environment variables, once, when this module is imported:

- ``SKYSWEEP_TEST_PAUSE_AT=POINT`` or ``POINT#N``: the point to pause at (the first time it is
  reached, or the N-th time);
- ``SKYSWEEP_TEST_PAUSE_DIR=FOLDER``: a folder the test owns.

At that point the process writes ``FOLDER/ready`` (the point and its pid, written whole) and
waits until ``FOLDER/go`` exists; a signal that arrives while it waits is handled as anywhere
else in that part of the code (SIGINT raises KeyboardInterrupt, so does SIGTERM under
`sim.cli`). It waits at most `PAUSE_TIMEOUT_S`, then raises `RuntimeError` (a test that forgot
to let it go fails rather than hangs). Every process that inherits the variables pauses at the
point (the workers of a sweep too, at points they reach).

Without ``SKYSWEEP_TEST_PAUSE_AT`` every `pause_at` returns at once (one string comparison)
and nothing else changes. The points (grep ``pause_at(`` for the calls):

- ``planning``: `sim.pipeline.make_plan`, before the planner runs;
- ``import-figures``: the import of `sim.report.figures`, at its module level (a signal there
  lands inside an import: `sim.interrupts` defers it until the import is done);
- ``plot-plan``: `sim.report.figures.plot_plan`, before the figure is drawn (plan.json is
  already written by ``skysweep plan``);
- ``flight-row``: `sim.flight.loop.fly`, after each row of the flight log is recorded (``#N``:
  N rows recorded);
- ``sweep-row-saved``: `sim.studies.sweep.run`, in the sweep's own process, after a finished
  run's row is appended to results.jsonl (``#N``: N rows saved by this process).

The test's side: `pause_env` (the variables), `wait_until_paused`, `release`, and
`interrupt_when_paused`, which runs a command, waits for the pause, sends a signal and returns
the outcome.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

PAUSE_AT_VAR = "SKYSWEEP_TEST_PAUSE_AT"
PAUSE_DIR_VAR = "SKYSWEEP_TEST_PAUSE_DIR"
PAUSE_TIMEOUT_S = 120.0
READY = "ready"
GO = "go"
POLL_S = 0.01

_point, _, _nth = os.environ.get(PAUSE_AT_VAR, "").partition("#")
_nth_hit = int(_nth) if _nth else 1
_hits = 0


def pause_at(point: str) -> None:
    """Pause here when ``SKYSWEEP_TEST_PAUSE_AT`` names `point` (see the module docstring)."""
    global _hits
    if point != _point:
        return
    _hits += 1
    if _hits != _nth_hit:
        return
    folder = Path(os.environ[PAUSE_DIR_VAR])
    tmp = folder / f".{READY}.{os.getpid()}"
    tmp.write_text(f"{point} {os.getpid()}\n")
    os.replace(tmp, folder / READY)
    deadline = time.monotonic() + PAUSE_TIMEOUT_S
    while not (folder / GO).exists():
        if time.monotonic() > deadline:
            raise RuntimeError(
                f"{PAUSE_AT_VAR}={point}: no {folder / GO} after {PAUSE_TIMEOUT_S:.0f} s"
            )
        time.sleep(POLL_S)


# --------------------------------------------------------------------------------------------
# The test's side


def pause_env(point: str, folder: Path) -> dict[str, str]:
    """The variables that make a process pause at `point` (``POINT`` or ``POINT#N``), with
    `folder` (made if missing) as the place of the ready and go files."""
    folder.mkdir(parents=True, exist_ok=True)
    return {PAUSE_AT_VAR: point, PAUSE_DIR_VAR: str(folder)}


def wait_until_paused(
    proc: subprocess.Popen, folder: Path, timeout_s: float = PAUSE_TIMEOUT_S
) -> int:
    """Wait until a process has written ``folder/ready``; return the pid written there.

    Raises AssertionError, with what the process wrote on stderr when it could be read, if
    `proc` ends first or nothing is ready after `timeout_s` (`proc` is killed then)."""
    ready = folder / READY
    deadline = time.monotonic() + timeout_s
    while not ready.exists():
        if proc.poll() is not None:
            _, err = proc.communicate()
            raise AssertionError(
                f"the process ended (exit {proc.returncode}) before its pause point; "
                f"stderr: {err!r}"
            )
        if time.monotonic() > deadline:
            proc.kill()
            proc.communicate()
            raise AssertionError(f"the process did not reach its pause point in {timeout_s} s")
        time.sleep(POLL_S)
    return int(ready.read_text().split()[1])


def release(folder: Path) -> None:
    """Let the paused process go on (it writes nothing more to `folder`)."""
    (folder / GO).touch()


def default_sigint() -> None:
    """The child's SIGINT disposition made the default one (a background job's shell ignores
    SIGINT, and the child would inherit that), so that Python installs KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt_when_paused(
    cmd: list[str],
    *,
    point: str,
    folder: Path,
    sig: int,
    env: dict[str, str] | None = None,
    cwd: Path | None = None,
    group: bool = False,
    timeout_s: float = PAUSE_TIMEOUT_S,
) -> tuple[int, str, str]:
    """Run `cmd` with a pause at `point`, send `sig` once it is paused there (to its whole
    process group with `group`, as a terminal's Ctrl-C), and return (exit code, stderr, stdout).

    The pause must be the command's own process's (a worker's pause raises AssertionError)."""
    proc = subprocess.Popen(
        cmd,
        cwd=cwd,
        env={**(os.environ if env is None else env), **pause_env(point, folder)},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=group,
        preexec_fn=default_sigint,
    )
    try:
        pid = wait_until_paused(proc, folder, timeout_s)
        assert pid == proc.pid, f"paused at {point} in process {pid}, not in {proc.pid}"
        if group:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        out, err = proc.communicate(timeout=timeout_s)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, err, out
