"""Executing sweep runs: a run's work function called in a worker, its result made a row (an
`Exception` is a failed row, not the end of the sweep), and the process pools the runs go to.
No equation is implemented here.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import os
import signal
import socket
import threading
import time
import traceback
from typing import Any

from sim.studies.sweep.model import RunSpec, Work

__all__ = [
    "InlineExecutor",
    "execute",
    "failed_row",
    "jsonable",
    "kill_pool",
    "make_pool",
    "one_line",
]

_ERROR_CHARS = 500
_RESERVED = ("run_id", "status", "error")


def jsonable(x: Any) -> Any:
    """JSON-friendly copy of a work function's result (numpy scalars/arrays, paths, tuples)."""
    if x is None or isinstance(x, bool | int | float | str):
        return x
    if isinstance(x, dict):
        out = {}
        for k, v in x.items():
            if not isinstance(k, str):
                raise TypeError(f"result keys must be strings, got {k!r}")
            out[k] = jsonable(v)
        return out
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    if hasattr(x, "tolist"):  # numpy scalar or array
        return jsonable(x.tolist())
    raise TypeError(f"result value {x!r} ({type(x).__name__}) is not JSON-friendly")


def one_line(text: str) -> str:
    """`text` on one line (whitespace runs made one space), at most 500 characters."""
    text = " ".join(text.split())
    return text if len(text) <= _ERROR_CHARS else text[: _ERROR_CHARS - 3] + "..."


def execute(work: Work, run: RunSpec) -> dict:
    """Run `work(run)` and make its row; an Exception becomes a failed row. Runs in a worker.
    BaseExceptions (KeyboardInterrupt, SystemExit) pass through: they stop the sweep."""
    t0 = time.perf_counter()
    row: dict[str, Any] = {"run_id": run.run_id, "fingerprint": run.fingerprint}
    try:
        run.folder.mkdir(parents=True, exist_ok=True)
        result = work(run)
        if not isinstance(result, dict):
            raise TypeError(f"work function returned {type(result).__name__}, not a dict")
        result = jsonable(result)
        clash = [k for k in result if k in _RESERVED or any(k == o for o, _ in run.overrides)]
        if clash:
            raise ValueError(f"result keys clash with the row's own columns: {clash}")
        json.dumps(result)
        row.update(status="ok", error="", result=result)
    except Exception as exc:
        msg = one_line(f"{type(exc).__name__}: {exc}")
        row.update(status="failed", error=msg, result={}, traceback=traceback.format_exc())
    row["elapsed_s"] = round(time.perf_counter() - t0, 6)
    row["host"] = socket.gethostname()
    row["pid"] = os.getpid()
    return row


class InlineExecutor(cf.Executor):
    """Runs each submitted call at once in this process (``workers=0``: debugging, tests)."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except Exception as exc:
            fut.set_exception(exc)
        return fut


def _ignore_sigint() -> None:
    # Ctrl-C goes to the whole process group; only the parent handles it (cancels, saves).
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def make_pool(workers: int) -> cf.Executor:
    """A process pool of `workers` processes that ignore Ctrl-C (the parent handles it); 0:
    `InlineExecutor`."""
    if workers == 0:
        return InlineExecutor()
    return cf.ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)


KILL_WAIT_S = 5.0


def kill_pool(pool: cf.Executor) -> None:
    """Stop a process pool now, running calls included (shutdown alone waits for them)."""
    pool.shutdown(wait=False, cancel_futures=True)
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
    else:
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            with contextlib.suppress(Exception):
                proc.terminate()
    # then wait (briefly) for the pool's manager thread to see its workers gone and stop: left
    # running, it raced concurrent.futures' exit hook, which then printed "Exception ignored
    # ... Bad file descriptor" after the one-line interrupt message
    waiter = threading.Thread(target=pool.shutdown, kwargs={"wait": True}, daemon=True)
    waiter.start()
    waiter.join(timeout=KILL_WAIT_S)


def failed_row(run: RunSpec, error: str) -> dict:
    """The failed row of `run` with the one-line `error` (no work result)."""
    return {
        "run_id": run.run_id,
        "fingerprint": run.fingerprint,
        "status": "failed",
        "error": error,
        "result": {},
    }
