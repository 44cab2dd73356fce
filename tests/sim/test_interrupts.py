"""sim.interrupts, called as the signal machinery calls it: the first SIGINT/SIGTERM raises
KeyboardInterrupt, unless an import is under way (then a SIGALRM timer raises it once the
import is done); later ones are ignored; outside a command it is the one-line exit 130."""

from __future__ import annotations

import importlib
import signal
import sys
from pathlib import Path

import pytest

from sim import interrupts


@pytest.fixture
def command():
    """`interrupts` as inside a command (the caller's handlers put back afterwards)."""
    old = interrupts.handlers()
    interrupts.begin()
    yield
    signal.setitimer(signal.ITIMER_REAL, 0.0)
    interrupts.end(old)


def _import_calling(tmp_path: Path, monkeypatch, body: str):
    """Import a new module whose body is `body` (its frames lie inside importlib's)."""
    name = f"skysweep_probe_{abs(hash(body))}"
    (tmp_path / f"{name}.py").write_text(body)
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        return importlib.import_module(name)
    finally:
        sys.modules.pop(name, None)


def test_the_first_signal_raises_and_the_rest_are_ignored(command) -> None:
    with pytest.raises(KeyboardInterrupt):
        interrupts.on_signal(signal.SIGTERM, sys._getframe())
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGTERM):
        assert interrupts.on_signal(sig, sys._getframe()) is None
    interrupts.begin()  # the next command
    with pytest.raises(KeyboardInterrupt):
        interrupts.on_signal(signal.SIGINT, sys._getframe())


def test_a_signal_inside_an_import_is_deferred_to_after_it(command, tmp_path, monkeypatch):
    body = (
        "import signal, sys\n"
        "from sim import interrupts\n"
        "interrupts.on_signal(signal.SIGTERM, sys._getframe())  # returns: deferred\n"
        "TIMER_S = signal.getitimer(signal.ITIMER_REAL)[0]\n"
        "signal.setitimer(signal.ITIMER_REAL, 0.0)  # the test fires it by hand, below\n"
        "interrupts.on_signal(signal.SIGALRM, sys._getframe())  # still importing: deferred\n"
        "signal.setitimer(signal.ITIMER_REAL, 0.0)\n"
        "DONE = True\n"
    )
    mod = _import_calling(tmp_path, monkeypatch, body)
    assert mod.DONE and 0.0 < mod.TIMER_S <= interrupts.DEFER_S
    assert interrupts.on_signal(signal.SIGINT, sys._getframe()) is None  # one is pending
    with pytest.raises(KeyboardInterrupt, match=f"signal {int(signal.SIGTERM)}"):
        interrupts.on_signal(signal.SIGALRM, sys._getframe())  # the import is done


def test_outside_a_command_a_signal_is_the_one_line_exit_130(capsys) -> None:
    old = interrupts.handlers()
    interrupts.begin()
    interrupts.end(old)
    with pytest.raises(SystemExit) as info:
        interrupts.on_signal(signal.SIGTERM, sys._getframe())
    assert info.value.code == 130
    assert capsys.readouterr().err == "skysweep: interrupted\n"
    assert signal.getsignal(signal.SIGTERM) is old[signal.SIGTERM]
