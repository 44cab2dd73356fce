"""Thesis section 5.5: the proposed method against the reference (Xu et al. 2014), flown.

The two sweeps `scenarios/thesis/5.5-open.yaml` and `5.5-obstacles.yaml` (400 fields a x b of
0.25 km^2, side a from 500 m to 101 m, without and with obstacles 5 m from every side; methods
thesis, reference, reference_loops; plan, fly in JSBSim, evaluate) are run, then the figures
like the thesis's 5.9-5.11 are drawn into reports/thesis/ and a summary table is printed.

    # the whole comparison (2400 flights; resumable: rerun the same command after a stop)
    .venv/bin/python -m sim.studies.reference_comparison --workers 2
    # every 20th variant (20 variants x 2 settings x 3 methods = 120 flights)
    .venv/bin/python -m sim.studies.reference_comparison --every 20 --workers 2
    # the speed-up of 2 workers over 1 on the first K runs of the obstacle sweep (fresh folders)
    .venv/bin/python -m sim.studies.reference_comparison --speedup 6

Results go to the sweeps' own output folders (scenarios/thesis/runs/5.5-*/), so a reduced run
is reused by the full one (run ids do not depend on the subset) and by `skysweep sweep`.
Each run keeps flight.mcap, plan.json and metrics.json in its run folder (a sweep's runs draw
no figures, `sim.pipeline.run_scenario`): about 4.5 MB, some 11 GB for the whole comparison.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from sim.paths import REPO_ROOT

SWEEPS = {
    "open": REPO_ROOT / "scenarios/thesis/5.5-open.yaml",
    "obstacles": REPO_ROOT / "scenarios/thesis/5.5-obstacles.yaml",
}
REPORTS = REPO_ROOT / "reports/thesis"
METHODS = ("thesis", "reference", "reference_loops")


def _subset(spec, every: int, limit: int | None = None):
    runs = [r for r in spec.runs if (500 - int(r.override("$a"))) % every == 0]
    if limit is not None:
        runs = runs[:limit]
    return dataclasses.replace(spec, runs=tuple(runs))


def run(every: int, workers: int, quiet: bool) -> dict[str, list[dict]]:
    from sim.studies.sweep import load_sweep, run_sweep

    out: dict[str, list[dict]] = {}
    for name, path in SWEEPS.items():
        spec = _subset(load_sweep(path), every)
        t0 = time.perf_counter()
        res = run_sweep(spec, workers=workers, progress=not quiet)
        wall = time.perf_counter() - t0
        print(
            f"{name}: {res.n_runs} runs ({res.n_ran} ran, {res.n_skipped} reused, "
            f"{res.n_failed} failed) in {wall:.1f} s with {workers} workers -> {res.csv_path}"
        )
        out[name] = list(res.rows)
    return out


def speedup(k: int) -> None:
    from sim.studies.sweep import load_sweep, run_sweep

    walls = {}
    for w in (1, 2):
        tmp = Path(tempfile.mkdtemp(prefix=f"ref55-w{w}-"))
        try:
            spec = _subset(load_sweep(SWEEPS["obstacles"], output=tmp), 20, k)
            load0 = os.getloadavg()[0]
            t0 = time.perf_counter()
            res = run_sweep(spec, workers=w, progress=False)
            walls[w] = time.perf_counter() - t0
            print(
                f"workers={w}: {res.n_runs} runs in {walls[w]:.1f} s "
                f"({res.n_failed} failed), load average before {load0:.2f}, "
                f"after {os.getloadavg()[0]:.2f}"
            )
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"speed-up 2 workers / 1 worker: {walls[1] / walls[2]:.2f}")


def figures(rows: dict[str, list[dict]]) -> None:
    from sim.report.reference import (
        plot_reference_coverage,
        plot_reference_paths,
        reference_summary_markdown,
    )

    REPORTS.mkdir(parents=True, exist_ok=True)
    for name, setting in (("open", "5.9"), ("obstacles", "5.10")):
        folder = load_runs_folder(name)
        p = REPORTS / f"fig-{setting}-paths-{name}.png"
        plot_reference_paths(rows[name], folder, p, a_values=(500, 300))
        print(f"wrote {p}")
    p = REPORTS / "fig-5.11-coverage.png"
    plot_reference_coverage(rows, p)
    print(f"wrote {p}")
    print(reference_summary_markdown(rows))


def load_runs_folder(name: str) -> Path:
    from sim.studies.sweep import load_sweep

    return load_sweep(SWEEPS[name]).output_dir / "runs"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=1, help="every N-th variant of side a (1: all)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--speedup", type=int, metavar="K", help="time K runs with 1 and 2 workers")
    ap.add_argument("--no-figures", action="store_true")
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)
    if args.every < 1:
        print("--every must be >= 1", file=sys.stderr)
        return 2
    if args.speedup:
        speedup(args.speedup)
        return 0
    rows = run(args.every, args.workers, args.quiet)
    if not args.no_figures:
        figures(rows)
    failed = sum(r["status"] != "ok" for rs in rows.values() for r in rs)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
