"""The ``skysweep sweep`` command: a sweep file run on local processes or a Dask cluster, with
a one-line message for bad input and a resumable Ctrl-C (``docs/sweeps.md``). No equation is
implemented here.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
import sys
from collections.abc import Sequence
from typing import Any

from sim.errors import UserError
from sim.studies.sweep.model import SweepHandlers
from sim.studies.sweep.parse import load_sweep
from sim.studies.sweep.run import run_sweep

__all__ = ["WORKERS_PER_CORE", "main_sweep"]

WORKERS_PER_CORE = 4  # --workers at most this many per core (100000 forked a process each)


def _build_parser():
    import argparse

    ap = argparse.ArgumentParser(
        prog="skysweep sweep",
        description="Run a parameter sweep: every combination of the sweep file's parameters "
        "applied to its base scenario. Writes OUTDIR/results.jsonl as runs finish (a rerun "
        "resumes), OUTDIR/results.csv at the end. See docs/sweeps.md.",
    )
    ap.add_argument("sweep", help="sweep YAML file (see docs/sweeps.md)")
    where = ap.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="local worker processes (default: one per core, no more than the runs; 0: run "
        f"in this process; at most {WORKERS_PER_CORE} per core)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask distributed cluster (e.g. tcp://10.0.0.5:8786); needs skysweep[dask]",
    )
    ap.add_argument("-o", "--output", metavar="OUTDIR", help="output folder (default: sweep's)")
    ap.add_argument("--retry-failed", action="store_true", help="rerun runs that failed before")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    return ap


def _dask_executor(address: str) -> tuple[Any, cf.Executor, int]:
    try:
        from distributed import Client
    except ImportError:
        raise UserError(
            "--scheduler needs Dask: pip install 'skysweep[dask]' (dask[distributed])"
        ) from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise UserError(f"cannot connect to the Dask scheduler at {address}: {exc}") from None
    threads = sum(client.nthreads().values())
    return client, client.get_executor(pure=False), max(4, 2 * threads)


def main_sweep(argv: Sequence[str] | None = None, handlers: SweepHandlers | None = None) -> int:
    """``skysweep sweep SWEEP.yaml [--workers N] [--scheduler ADDRESS] [-o OUTDIR]``.

    The sweep file's mode and figures are looked up in `handlers` (default: the built-in
    modes; the ``skysweep`` command gives `sim.studies.catalog.sweep_handlers`). Exit status:
    0 all runs ok, 1 some run failed, 2 bad input (one-line message), 130 interrupted
    (finished runs are saved; the same command resumes)."""
    args = _build_parser().parse_args(argv)
    client = None
    try:
        if args.workers is not None and args.workers < 0:
            raise UserError(f"--workers must be >= 0, got {args.workers}")
        cores = os.cpu_count() or 1
        if args.workers is not None and args.workers > WORKERS_PER_CORE * cores:
            raise UserError(
                f"--workers {args.workers} is more than {WORKERS_PER_CORE} per core "
                f"({WORKERS_PER_CORE * cores} on this machine of {cores}): the runs are "
                "CPU-bound, and each worker holds a simulator"
            )
        spec = load_sweep(args.sweep, output=args.output, handlers=handlers)
        executor, limit = None, None
        if args.scheduler:
            client, executor, limit = _dask_executor(args.scheduler)
        header = (
            f"sweep {args.sweep}: {len(spec.runs)} runs, mode {spec.mode}, output {spec.output_dir}"
        )
        res = run_sweep(
            spec,
            executor=executor,
            progress=not args.quiet,
            workers=args.workers,
            max_in_flight=limit,
            retry_failed=args.retry_failed,
            on_start=lambda: print(header, file=sys.stderr),
        )
    except UserError as e:
        print(f"skysweep: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "skysweep: interrupted; finished runs are saved, run the same command to resume",
            file=sys.stderr,
        )
        return 130
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close()
    print(
        f"{res.n_runs} runs: {res.n_ran} ran, {res.n_skipped} already done, "
        f"{res.n_failed} failed; wrote {res.csv_path}"
    )
    for p in res.figures:
        print(f"wrote {p}")
    return 1 if res.n_failed else 0
