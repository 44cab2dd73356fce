"""SIGINT and SIGTERM as one KeyboardInterrupt at a safe point, from the first instruction of the
process to the last (the CLI turns it into the one-line exit 130).

No paper or equation: this is plumbing. `install` (called by `sim.cli` as its first statement,
before any heavy import, and again by `main`) sets `on_signal` for both signals in the main
thread:

- the first signal raises KeyboardInterrupt where the program is, so that every output is left
  whole or absent (the writers are atomic, `sim.atomic`);
- unless an import is under way (a frame of ``importlib._bootstrap`` on the stack): an
  exception raised there, inside the initialisation of a C extension such as matplotlib's,
  can abort the interpreter ("Fatal Python error", SIGABRT). The signal is then deferred: a
  one-shot SIGALRM timer (`DEFER_S`) checks again, until the import is done, and raises there;
- every later signal, until the next `begin`, is ignored: the first one's exit is under way, and a
  storm of SIGTERMs must not end it with the default action (exit 143) half-way through its
  clean-up.

Outside a command (`begin` .. `end`: before `sim.cli.main` has started, or after it returned)
there is no KeyboardInterrupt handler to turn the signal into exit 130, so the handler prints
the same line (``skysweep: interrupted``) and raises SystemExit(130) itself.

`begin` (at the start of `sim.cli.main`) installs the handlers and lets the command be
interrupted again; `end` puts back the handlers `handlers` found before it when they were not
these (a library or test caller's); the console process keeps them to its end, so no window
opens for the default action.
"""

from __future__ import annotations

import signal
import sys
import threading
from types import FrameType

__all__ = ["DEFER_S", "MESSAGE", "begin", "end", "handlers", "install", "on_signal"]

DEFER_S = 0.01
MESSAGE = "skysweep: interrupted"
_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGALRM)
_state = {"raised": False, "pending": 0, "armed": False}


def _in_import(frame: FrameType | None) -> bool:
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib._bootstrap"):
            return True
        frame = frame.f_back
    return False


def on_signal(signum: int, frame: FrameType | None) -> None:
    """The handler of SIGINT, SIGTERM and (for a deferred one) SIGALRM (module doc)."""
    if signum != signal.SIGALRM:
        if _state["raised"] or _state["pending"]:
            return  # a storm: the first signal's exit is under way
        _state["pending"] = signum
    elif not _state["pending"]:
        return
    if _in_import(frame):
        signal.setitimer(signal.ITIMER_REAL, DEFER_S)
        return
    pending = _state["pending"]
    _state["pending"] = 0
    _state["raised"] = True
    if not _state["armed"]:
        print(MESSAGE, file=sys.stderr)
        raise SystemExit(130)
    raise KeyboardInterrupt(f"signal {pending}")


def install() -> None:
    """`on_signal` for SIGINT, SIGTERM and SIGALRM (main thread only; elsewhere nothing)."""
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in _SIGNALS:
        signal.signal(sig, on_signal)


def handlers() -> dict[int, object]:
    """The handlers in place (main thread; none elsewhere), for `end`."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.getsignal(sig) for sig in _SIGNALS}


def begin() -> None:
    """A command starts: the handlers installed (main thread), the next signal raises
    KeyboardInterrupt."""
    _state.update(raised=False, pending=0, armed=True)
    install()


def end(old: dict[int, object]) -> None:
    """The command has ended: a signal now exits 130 by itself; the handlers `old` (from
    `handlers`, before `begin`) are put back when they were another caller's."""
    _state["armed"] = False
    for sig, handler in old.items():
        if handler is not on_signal and handler is not None:
            signal.signal(sig, handler)
