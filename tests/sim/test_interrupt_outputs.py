"""Nothing lost, nothing torn: real `skysweep` processes interrupted by SIGINT or SIGTERM while
they plan, fly or sweep leave every file in their output folder whole (each one parses) or
absent, no temporary files, and exit 130 with a one-line message and no traceback; an
interrupted flight's partial log is saved (flight.mcap) before the exit."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from sim.studies.reliability import interrupt, parse_output_folder

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scenarios" / "demo.yaml"


def _check(rc: int, err: str, out: Path, allowed: set[int]) -> None:
    assert rc in allowed, (rc, err)
    if rc in (1, -signal.SIGINT) and "Traceback" in err:
        # a SIGINT during Python's own start-up (site, runpy), before any of ours ran; sim.cli
        # stops quietly from its first line on (SIG_DFL until main() takes over)
        assert str(REPO) not in err and "sim/" not in err, err
    else:
        assert "Traceback" not in err, err
    if rc == 130:
        assert err.strip().splitlines()[-1] == "skysweep: interrupted", err
    assert parse_output_folder(out) == []


@pytest.mark.parametrize(
    ("delay_s", "sig"),
    [(1.2, signal.SIGINT), (2.0, signal.SIGTERM), (2.8, signal.SIGINT)],
)
def test_interrupted_plan_leaves_whole_files_or_none(tmp_path: Path, delay_s: float, sig) -> None:
    out = tmp_path / "out"
    rc, err, _ = interrupt(["plan", str(DEMO), "-o", str(out)], delay_s, sig)
    # 0: it finished first; -sig: the signal came before Python or the CLI installed its
    # handler (nothing ran); 1: SIGINT during Python's own start-up
    _check(rc, err, out, {0, 130, -int(sig), 1 if sig == signal.SIGINT else 130})
    if rc == 0:
        assert {p.name for p in out.iterdir()} == {"plan.json", "plan.png"}


@pytest.mark.jsbsim
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_interrupted_flight_saves_what_was_flown(tmp_path: Path, sig) -> None:
    out = tmp_path / "out"
    # a 2 km square: a 140 km tour, over two hours of flight and tens of seconds of wall time
    # even on an idle machine, far longer than the delay
    big = tmp_path / "big.yaml"
    big.write_text(
        DEMO.read_text().replace(
            "[[0, 0], [500, 0], [500, 500], [0, 500]]",
            "[[0, 0], [2000, 0], [2000, 2000], [0, 2000]]",
        )
    )
    # plan first: `fly` reuses OUTDIR/plan.json made from this scenario, so the flight (not
    # the planning) is under way when the signal comes
    from sim.cli import main

    assert main(["plan", str(big), "-o", str(out)]) == 0
    rc, err, _ = interrupt(["fly", str(big), "-o", str(out), "-q"], 6.0, sig)
    _check(rc, err, out, {130})
    # the flight loop caught the interrupt: what was flown is saved, marked interrupted
    from sim.log.mcap.flight import read_flight_mcap

    lg = read_flight_mcap(out / "flight.mcap")
    assert lg.meta["status"] == "interrupted"
    assert len(lg) > 10
    assert "interrupted: wrote what was flown to" in err, err


def test_interrupted_sweep_leaves_whole_files(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    sweep = REPO / "scenarios" / "sweeps" / "turn_radius.yaml"
    rc, err, _ = interrupt(
        ["sweep", str(sweep), "-o", str(out), "--workers", "1", "-q"], 5.0, signal.SIGTERM
    )
    assert rc in (0, 130), (rc, err)
    assert "Traceback" not in err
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


@pytest.mark.parametrize("call", [1, 2])
def test_interrupt_while_the_sigterm_handler_is_set_or_restored_exits_130(
    monkeypatch, capsys, tmp_path: Path, call: int
) -> None:
    """The CI once saw a SIGINT land inside `signal.signal` as main() installed its SIGTERM
    handler: a traceback and an abort (-6) at shutdown. Call 1 is the set-up, call 2 the
    restore after the command ran."""
    import sim.cli as cli

    real = signal.signal
    calls = []

    def flaky(signum, handler):
        calls.append(signum)
        out = real(signum, handler)
        if len(calls) == call:
            raise KeyboardInterrupt
        return out

    monkeypatch.setattr(cli.signal, "signal", flaky)
    rc = cli.main(["plan", str(DEMO), "-o", str(tmp_path / "o")])
    assert rc == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "skysweep: interrupted"
    assert calls[0] == signal.SIGTERM
    # the handler the command ran under is not left behind
    assert signal.getsignal(signal.SIGTERM) is not cli.raise_interrupt


def test_sigint_during_the_cli_imports_stops_quietly() -> None:
    """Run as a program, sim.cli gives SIGINT its default action from its first line (a Ctrl-C
    during the imports ends the process quietly: nothing is written yet, no traceback) and
    main() puts Python's KeyboardInterrupt back before any work; imported as a library it
    leaves SIGINT alone."""
    import subprocess
    import sys

    probe = (
        "import runpy, signal, sys\n"
        "calls = []\n"
        "real = signal.signal\n"
        "def rec(s, h):\n"
        "    calls.append((s, h))\n"
        "    return real(s, h)\n"
        "signal.signal = rec\n"
        "sys.argv = ['sim.cli', '--help']\n"
        "try:\n"
        "    runpy.run_module('sim.cli', run_name=sys.argv.pop())\n"
        "except SystemExit:\n"
        "    pass\n"
        "print([(h is signal.SIG_DFL, h is signal.default_int_handler)\n"
        "       for s, h in calls if s == signal.SIGINT])\n"
    )
    env = {"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"}
    for run_name, expect in (
        ("__main__", "[(True, False), (False, True)]"),
        ("sim.cli", "[]"),
    ):
        r = subprocess.run(
            [sys.executable, "-c", probe.replace("sys.argv.pop()", repr(run_name))],
            cwd=REPO, env=env, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        # (the help text comes first when run as the program)
        assert r.stdout.strip().splitlines()[-1] == expect, (run_name, r.stdout, r.stderr)
