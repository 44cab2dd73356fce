"""The independent plan check's cost (`sim.evaluate.plan_check.check_plan`, run by every `run`,
`plan`, `fly` and sweep on every plan of the thesis's method before it is written or flown),
on the project's own scenarios: CPU time of the check against that of planning, in the same
process, so the ratio holds on a loaded machine too.

For every scenario under scenarios/ and scenarios/regression/ whose plan the check runs on
(`planner.method: thesis`): the plan's turns (Dubins or continuous), the check's samples and
how many primitives are clothoids, the CPU time of planning (once) and of the check (best of
--repeat), and the check as a share of the plan. A continuous-turn plan's clothoids dominated
the check before it integrated their samples step by step (`curvature_check.clothoid_points`):
~0.24 s for the demo, a quarter of its plan. With `--ref REV` the same table for commit REV,
in a process of its own, after this tree's (the two orders are not interleaved: the plans are
the same, so each table's ratios are what compares).

    .venv/bin/python benchmarks/plan_check_bench.py [--repeat 3] [--ref REV]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from sim_bench import ROOT, export_tree, warm_bytecode

SCENARIO_GLOBS = ("scenarios/*.yaml", "scenarios/regression/*.yaml")


def measure(root: Path, repeat: int) -> list[dict]:
    """The table's rows, for the tree this process imports from, on `root`'s scenarios."""
    from planner.plan import plan
    from sim.evaluate.plan_check import check_plan
    from sim.scenario import load_scenario

    rows = []
    for pattern in SCENARIO_GLOBS:
        for path in sorted(root.glob(pattern)):
            scn = load_scenario(path)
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
                    "scenario": str(path.relative_to(root)),
                    "turns": p.mission.options.turns,
                    "samples": res.n_samples,
                    "clothoids": sum(q.sharpness_1pm2 != 0.0 for q in p.trajectory.primitives),
                    "plan_s": plan_s,
                    "check_s": best,
                    "ok": res.ok,
                }
            )
    return rows


def print_table(label: str, rows: list[dict]) -> None:
    print(f"[{label}]")
    print(
        f"  {'scenario':38s} {'turns':10s} {'samples':>8s} {'clothoids':>9s} "
        f"{'plan [s]':>8s} {'check [ms]':>10s} {'check/plan':>10s}"
    )
    for r in rows:
        print(
            f"  {r['scenario']:38s} {r['turns']:10s} {r['samples']:8d} {r['clothoids']:9d} "
            f"{r['plan_s']:8.2f} {1e3 * r['check_s']:10.1f} "
            f"{100 * r['check_s'] / r['plan_s']:9.1f} %" + ("" if r["ok"] else "  (FAILED)")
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
