"""Running a sweep: every run of a `SweepSpec` not already in ``results.jsonl``, on a local
process pool or any `concurrent.futures.Executor` (a Dask cluster's executor), the results
files written as runs finish and at the end, the figure hook called when every run has a row.
No equation is implemented here.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from sim.atomic import atomic_open
from sim.progress import terminal_bar
from sim.studies.sweep.execute import execute, failed_row, kill_pool, make_pool, one_line
from sim.studies.sweep.model import (
    RESULTS_CSV,
    RESULTS_JSONL,
    Figures,
    RunSpec,
    SweepResult,
    SweepSpec,
    Work,
)
from sim.studies.sweep.results import Journal, flat_row, read_results, write_csv
from sim.testhooks import pause_at

__all__ = ["Progress", "run_sweep"]

_LOG_EVERY_S = 5.0


class Progress:
    """tqdm on a terminal; otherwise a line per finished run, at most every few seconds."""

    def __init__(self, total: int, done: int, enabled: bool) -> None:
        self.total, self.done, self.failed = total, done, 0
        self.enabled = enabled
        self.t0 = self.last = time.monotonic()
        self.bar = terminal_bar(total, initial=done, unit="run") if enabled else None

    def update(self, row: dict) -> None:
        """Count one finished run's `row` and show it."""
        self.done += 1
        self.failed += row["status"] != "ok"
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(1)
            if self.failed:
                self.bar.set_postfix(failed=self.failed)
            return
        now = time.monotonic()
        if now - self.last >= _LOG_EVERY_S or self.done == self.total:
            self.last = now
            print(
                f"sweep: {self.done}/{self.total} runs done ({self.failed} failed), "
                f"last {row['run_id']} {row['status']}, {now - self.t0:.0f} s",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        """Close the bar, if any."""
        if self.bar is not None:
            self.bar.close()


# --------------------------------------------------------------------------------------------
# The sweep


class _Runner:
    """The runs in flight on an executor (at most `limit`), and the saving of their rows."""

    def __init__(
        self,
        work: Work,
        executor: cf.Executor,
        owned: bool,
        workers: int,
        limit: int,
        todo: list[RunSpec],
        bar: Progress,
        journal: Journal,
        done: dict[str, dict],
        on_row: Callable[[dict], None] | None,
    ) -> None:
        self.work, self.executor, self.owned, self.workers = work, executor, owned, workers
        self.limit = limit
        self.pending: Iterator[RunSpec] = iter(todo)
        self.in_flight: dict[cf.Future, RunSpec] = {}
        self.bar, self.journal, self.done, self.on_row = bar, journal, done, on_row
        self.n_ran = 0

    def fill(self) -> None:
        while len(self.in_flight) < self.limit:
            run = next(self.pending, None)
            if run is None:
                return
            run.folder.mkdir(parents=True, exist_ok=True)
            with atomic_open(run.folder / "scenario.yaml") as f:
                f.write(run.scenario.text)
            self.in_flight[self.executor.submit(execute, self.work, run)] = run

    def save(self, run: RunSpec, row: dict) -> None:
        row = json.loads(json.dumps(row))  # as a resumed sweep will read it back
        self.journal.append(row)
        self.done[run.run_id] = row
        self.n_ran += 1
        self.bar.update(row)
        pause_at("sweep-row-saved")
        if self.on_row is not None:
            self.on_row(flat_row(run, row))

    def replace_pool(self, run: RunSpec, exc: BaseException) -> None:
        """A worker died (crash, out of memory) and took the pool with it: the runs still in
        the pool are failed rows (retry_failed reruns them); go on with a new pool."""
        lost = [run]
        for f2, r2 in sorted(self.in_flight.items(), key=lambda fr: fr[1].index):
            if f2.done() and not f2.cancelled() and f2.exception() is None:
                self.save(r2, f2.result())
            else:
                lost.append(r2)
        self.in_flight.clear()
        kill_pool(self.executor)
        self.executor = make_pool(self.workers)
        why = f"a worker process died while this or a concurrent run ran ({exc})"
        for r in sorted(lost, key=lambda r: r.index):
            self.save(r, failed_row(r, one_line(why)))

    def take(self, fut: cf.Future) -> bool:
        """Save the row of finished `fut`; False when the pool broke (and was replaced)."""
        run = self.in_flight.pop(fut)
        try:
            row = fut.result()
        except cf.CancelledError:
            return True
        except KeyboardInterrupt:
            raise
        except cf.BrokenExecutor as exc:
            if not self.owned:
                raise
            self.replace_pool(run, exc)
            return False
        except Exception as exc:  # pickling, a Dask worker lost, ...
            row = failed_row(run, one_line(f"{type(exc).__name__}: {exc}"))
        self.save(run, row)
        return True

    def run(self) -> None:
        try:
            self.fill()
            while self.in_flight:
                finished, _ = cf.wait(self.in_flight, return_when=cf.FIRST_COMPLETED)
                for fut in sorted(finished, key=lambda f: self.in_flight[f].index):
                    if not self.take(fut):
                        break
                self.fill()
        except KeyboardInterrupt:
            for fut in self.in_flight:
                fut.cancel()
            if self.owned:
                kill_pool(self.executor)
            raise
        finally:
            self.journal.close()
            self.bar.close()
            if self.owned:
                self.executor.shutdown(wait=True, cancel_futures=True)


def _done_rows(spec: SweepSpec, jsonl: Path, retry_failed: bool) -> dict[str, dict]:
    """The rows of ``results.jsonl`` still valid for `spec` (same fingerprint), by run id;
    failed ones left out with `retry_failed`."""
    old = {r["run_id"]: r for r in read_results(jsonl, repair=True)}
    done: dict[str, dict] = {}
    for run in spec.runs:
        r = old.get(run.run_id)
        if r is not None and r.get("fingerprint") == run.fingerprint:
            if r["status"] == "ok" or not retry_failed:
                done[run.run_id] = r
    return done


def run_sweep(
    spec: SweepSpec,
    work: Work | None = None,
    executor: cf.Executor | None = None,
    progress: bool = True,
    *,
    workers: int | None = None,
    max_in_flight: int | None = None,
    retry_failed: bool = False,
    figures: Figures | None = None,
    on_row: Callable[[dict], None] | None = None,
    on_start: Callable[[], None] | None = None,
) -> SweepResult:
    """Run every run of `spec` not already in ``results.jsonl``; write the results files.

    `work` defaults to the work function of ``spec.mode`` (in ``spec.handlers``). `executor`:
    any `concurrent.futures.Executor` (a Dask ``client.get_executor()``), left open; without
    one a process pool of `workers` processes is made (default: one per core; 0 runs in this
    process) and shut down at the end. At most `max_in_flight` runs are submitted at a time
    (default: twice the workers; unbounded for a given executor). `retry_failed` reruns the
    runs whose row says failed. `figures(rows, outdir)` (default: the sweep's ``figures:``
    hook in ``spec.handlers``, else none) is called when every run has a row. `on_row(flat_row)`
    is called in this process after each row is saved; `on_start()` once ``results.jsonl`` is
    read and found sound (`skysweep sweep` announces itself there, so that a bad line's error
    is the only line), before any run.

    A KeyboardInterrupt (Ctrl-C, or raised by `work` or `on_row`) cancels the pending runs,
    leaves ``results.jsonl`` valid with every finished run, and is re-raised; a rerun resumes.
    """
    if workers is not None and (isinstance(workers, bool) or workers < 0):
        raise ValueError(f"workers must be >= 0, got {workers}")
    if max_in_flight is not None and max_in_flight < 1:
        raise ValueError(f"max_in_flight must be >= 1, got {max_in_flight}")
    work = spec.handlers.mode_work(spec.mode) if work is None else work
    if figures is None and spec.figures is not None:
        figures = spec.handlers.figures_hook(spec.figures)
    outdir = spec.output_dir
    outdir.mkdir(parents=True, exist_ok=True)
    jsonl = outdir / RESULTS_JSONL
    done = _done_rows(spec, jsonl, retry_failed)
    if on_start is not None:
        on_start()
    todo = [run for run in spec.runs if run.run_id not in done]
    n_skipped = len(done)

    owned = executor is None
    n = 0
    if owned:
        n = (os.cpu_count() or 1) if workers is None else workers
        if n > 0:
            n = min(n, max(1, len(todo)))  # no more processes than runs to do
        executor = make_pool(n)
        limit = max_in_flight or max(1, 2 * n)
    else:
        limit = max_in_flight or max(1, len(todo))
    assert executor is not None
    bar = Progress(len(spec.runs), n_skipped, progress)
    journal = Journal(jsonl)
    runner = _Runner(work, executor, owned, n, limit, todo, bar, journal, done, on_row)
    runner.run()

    rows = tuple(flat_row(run, done[run.run_id]) for run in spec.runs)
    csv_path = outdir / RESULTS_CSV
    write_csv(csv_path, rows)
    paths: tuple[Path, ...] = ()
    if figures is not None:
        got = figures(rows, outdir)
        paths = tuple(Path(p) for p in got) if got else ()
    return SweepResult(
        output_dir=outdir,
        rows=rows,
        n_runs=len(spec.runs),
        n_ran=runner.n_ran,
        n_skipped=n_skipped,
        n_failed=sum(r["status"] != "ok" for r in rows),
        csv_path=csv_path,
        jsonl_path=jsonl,
        figures=paths,
    )
