"""The test suite run several times while busy-loop processes load every core (issue 24).

A test that depends on timing passes on an idle machine and fails on a loaded one (a CI runner
shared with other jobs); this runs the suite the way `dev.py test` does
(``python -m pytest -n 2 -q``) `--runs` times (default 3) while `--load` processes (default: one
per core) spin, and prints per run the passed, failed, errored and skipped counts, the node ids
of the failures and the wall time. Exit status 1 when any run failed (or pytest did not finish),
else 0. The busy loops are stopped at the end, whatever happens.

Run: ``.venv/bin/python benchmarks/suite_under_load.py [--runs 3] [--load N] [--workers 2]
[-k EXPR] [--log-dir DIR] [-- PYTEST ARGS]`` (the whole suite takes ~3-5 min a run on 2 cores;
``-k EXPR`` runs a subset). Not named ``*_bench.py``: ``python3 dev.py bench`` does not run it,
and pytest does not collect it (testpaths: tests/).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUSY_LOOP = "while True:\n    pass\n"
COUNT = re.compile(r"(\d+) (passed|failed|errors?|skipped|xfailed|xpassed)\b")
FAILURE = re.compile(r"^(FAILED|ERROR) (\S+)")


@dataclass
class RunResult:
    index: int
    exit_code: int
    wall_s: float
    counts: dict[str, int] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)
    log: Path | None = None

    @property
    def ok(self) -> bool:
        return self.exit_code == 0 and not self.failures


def parse_pytest_output(text: str) -> tuple[dict[str, int], list[str]]:
    """The counts of pytest's last summary line and the node ids of its FAILED/ERROR lines."""
    counts: dict[str, int] = {}
    summary = [ln for ln in text.splitlines() if re.search(r" in [\d.]+s", ln)]
    if summary:
        for n, what in COUNT.findall(summary[-1]):
            counts["errors" if what.startswith("error") else what] = int(n)
    failures = []
    for line in text.splitlines():
        m = FAILURE.match(line)
        if m and m.group(2) not in failures:
            failures.append(f"{m.group(1)} {m.group(2)}")
    return counts, failures


def start_load(n: int) -> list[subprocess.Popen]:
    """`n` busy-loop Python processes."""
    return [
        subprocess.Popen([sys.executable, "-c", BUSY_LOOP], stdin=subprocess.DEVNULL)
        for _ in range(n)
    ]


def stop_load(procs: list[subprocess.Popen]) -> None:
    """Stop the busy loops this script started (by their own handles, nothing else)."""
    for p in procs:
        if p.poll() is None:
            p.kill()
    for p in procs:
        p.wait()


def run_suite(index: int, pytest_args: list[str], log_dir: Path) -> RunResult:
    """One run of ``python -m pytest PYTEST_ARGS`` in the repository, its output to a log."""
    log = log_dir / f"run{index}.log"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    t0 = time.monotonic()
    with log.open("w", encoding="utf-8") as f:
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", *pytest_args],
            cwd=ROOT,
            env=env,
            stdout=f,
            stderr=subprocess.STDOUT,
            check=False,
        )
    wall = time.monotonic() - t0
    counts, failures = parse_pytest_output(log.read_text(encoding="utf-8", errors="replace"))
    return RunResult(index, proc.returncode, wall, counts, failures, log)


def describe(r: RunResult, runs: int) -> str:
    c = r.counts
    head = (
        f"run {r.index}/{runs}: {c.get('passed', 0)} passed, {c.get('failed', 0)} failed, "
        f"{c.get('errors', 0)} errors, {c.get('skipped', 0)} skipped in {r.wall_s:.1f} s "
        f"(pytest exit {r.exit_code})"
    )
    lines = [head, *(f"  {f}" for f in r.failures)]
    if not r.ok:
        lines.append(f"  log: {r.log}")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        description="Run the test suite several times under CPU load; report each run.",
    )
    ap.add_argument("--runs", type=int, default=3, help="suite runs (default 3)")
    ap.add_argument(
        "--load",
        type=int,
        default=os.cpu_count() or 1,
        metavar="N",
        help="busy-loop processes (default: one per core, %(default)s here)",
    )
    ap.add_argument("--workers", type=int, default=2, help="pytest -n (default 2)")
    ap.add_argument("-k", metavar="EXPR", help="run only the tests pytest -k EXPR selects")
    ap.add_argument("--log-dir", type=Path, help="where the runs' logs go (default: a temp dir)")
    ap.add_argument("pytest_args", nargs="*", help="more pytest arguments (after --)")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.runs < 1 or args.load < 0 or args.workers < 0:
        print("suite_under_load: --runs >= 1, --load >= 0, --workers >= 0", file=sys.stderr)
        return 2
    pytest_args = ["-n", str(args.workers), "-q", *(["-k", args.k] if args.k else [])]
    pytest_args += args.pytest_args
    log_dir = args.log_dir or Path(tempfile.mkdtemp(prefix="suite_under_load."))
    log_dir.mkdir(parents=True, exist_ok=True)
    print(
        f"suite under load: {args.runs} runs of pytest {' '.join(pytest_args)}, "
        f"{args.load} busy-loop processes on {os.cpu_count()} cores; logs in {log_dir}",
        flush=True,
    )
    results = []
    load = start_load(args.load)
    try:
        for i in range(1, args.runs + 1):
            r = run_suite(i, pytest_args, log_dir)
            results.append(r)
            print(describe(r, args.runs), flush=True)
    finally:
        stop_load(load)
    bad = [r.index for r in results if not r.ok]
    walls = ", ".join(f"{r.wall_s:.0f}" for r in results)
    print(
        f"{len(results) - len(bad)} of {len(results)} runs passed under load "
        f"(wall {walls} s)" + (f"; failed: runs {bad}" if bad else "")
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
