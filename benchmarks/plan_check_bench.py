"""The independent plan check's cost (`sim.evaluate.plan_check.check_plan`, run by every `run`,
`plan`, `fly` and sweep on every plan of the thesis's method before it is written or flown),
on the project's own scenarios: CPU time of the check against that of planning, in the same
process, so the ratio holds on a loaded machine too.

For every scenario under scenarios/ and scenarios/regression/ whose plan the check runs on
(`planner.method: thesis`): the plan's turns (Dubins or continuous), the check's samples and
how many primitives are clothoids, the CPU time of planning (once) and of the check (best of
--repeat), and the check as a share of the plan. A continuous-turn plan's clothoids dominated
the check before it integrated their samples step by step (`curvature_check.clothoid_points`):
~0.24 s for the demo, a quarter of its plan. Also the check's peak memory (tracemalloc, numpy's
arrays included, in a run of its own after the timed ones), and the same for a long tour: the
demo's field widened to a 2 km square (a 148 km tour, 1.5 M samples; 207 MB before the check
sampled and measured curvature in blocks). With `--ref REV` the same table for commit REV,
in a process of its own, after this tree's (the two orders are not interleaved: the plans are
the same, so each table's ratios are what compares).

    .venv/bin/python benchmarks/plan_check_bench.py [--repeat 3] [--ref REV]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sim_bench import ROOT, export_tree, warm_bytecode

SCENARIO_GLOBS = ("scenarios/*.yaml", "scenarios/regression/*.yaml")


def peak_mb(fn) -> float:
    """The peak of the memory traced (numpy's arrays included) while `fn()` runs, in MB."""
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def long_tour(root: Path, into: Path) -> Path:
    """The demo scenario with its 500 m square field widened to 2 km (a 148 km tour)."""
    text = (root / "scenarios" / "demo.yaml").read_text(encoding="utf-8")
    square = "[[0, 0], [500, 0], [500, 500], [0, 500]]"
    if square not in text:
        raise SystemExit("scenarios/demo.yaml no longer has the 500 m square this widens")
    path = into / "demo-2km.yaml"
    path.write_text(text.replace(square, "[[0, 0], [2000, 0], [2000, 2000], [0, 2000]]"))
    return path


def measure(root: Path, repeat: int) -> list[dict]:
    """The table's rows, for the tree this process imports from, on `root`'s scenarios."""
    from planner.plan import plan
    from sim.evaluate.plan_check import check_plan
    from sim.scenario import load_scenario

    with tempfile.TemporaryDirectory() as d:
        paths = [p for pattern in SCENARIO_GLOBS for p in sorted(root.glob(pattern))]
        scenarios = [(str(p.relative_to(root)), load_scenario(p)) for p in paths]
        scenarios.append(("demo, field a 2 km square", load_scenario(long_tour(root, Path(d)))))
    rows = []
    for name, scn in scenarios:
        if scn.mission.options.method != "thesis":
            continue
        t0 = time.process_time()
        p = plan(scn.mission)
        plan_s = time.process_time() - t0
        best = float("inf")
        for _ in range(repeat):
            t0 = time.process_time()
            res = check_plan(p)
            best = min(best, time.process_time() - t0)
        rows.append(
            {
                "scenario": name,
                "turns": p.mission.options.turns,
                "samples": res.n_samples,
                "clothoids": sum(q.sharpness_1pm2 != 0.0 for q in p.trajectory.primitives),
                "plan_s": plan_s,
                "check_s": best,
                "peak_mb": peak_mb(lambda p=p: check_plan(p)),
                "ok": res.ok,
            }
        )
    return rows


def print_table(label: str, rows: list[dict]) -> None:
    print(f"[{label}]")
    print(
        f"  {'scenario':38s} {'turns':10s} {'samples':>8s} {'clothoids':>9s} "
        f"{'plan [s]':>8s} {'check [ms]':>10s} {'check/plan':>10s} {'peak [MB]':>9s}"
    )
    for r in rows:
        print(
            f"  {r['scenario']:38s} {r['turns']:10s} {r['samples']:8d} {r['clothoids']:9d} "
            f"{r['plan_s']:8.2f} {1e3 * r['check_s']:10.1f} "
            f"{100 * r['check_s'] / r['plan_s']:9.1f} % {r.get('peak_mb', math.nan):9.1f}"
            + ("" if r["ok"] else "  (FAILED)")
        )
    check, plan = sum(r["check_s"] for r in rows), sum(r["plan_s"] for r in rows)
    print(f"  all {len(rows)}: check {check:.2f} s, plan {plan:.2f} s: {100 * check / plan:.1f} %")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="check runs per plan (best kept)")
    ap.add_argument("--ref", help="also measure this commit (e.g. HEAD~3), in its own process")
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # a --ref worker's
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    rows = measure(Path.cwd() if args.json else ROOT, args.repeat)  # a worker runs in its tree
    if args.json:
        print(json.dumps(rows))
        return
    print_table("working tree", rows)
    if args.ref:
        with tempfile.TemporaryDirectory() as d:
            tree = export_tree(args.ref, Path(d))
            warm_bytecode(tree)
            env = dict(os.environ, PYTHONPATH=str(tree))
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            out = subprocess.run(
                [
                    sys.executable,
                    str(Path(__file__).resolve()),
                    "--json",
                    "--repeat",
                    str(args.repeat),
                ],
                cwd=tree,
                env=env,
                capture_output=True,
                text=True,
                check=True,
            ).stdout
        print_table(f"ref {args.ref}", json.loads(out))


if __name__ == "__main__":
    main()
