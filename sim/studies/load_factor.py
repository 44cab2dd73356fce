"""reports/load_factor.md: the planned load factor of every scenario under `scenarios/`.

Every scenario file that loads on its own (sweep definitions, which need their parameters, are
skipped and listed) is planned as `skysweep plan` plans it, and the independent plan check
(`sim.evaluate.plan_check`, its load factor from `sim.evaluate.load_check`: the turn and the
pull-up together, eq. 1 of `planner.curves.load_factor`, air-relative in a planning wind)
measures the largest load factor of the plan. The table gives it beside the aircraft's limit,
turn radius and pull-up radius, and the plan check's verdict.

    .venv/bin/python -m sim.studies.load_factor [--out reports/load_factor.md] [SCENARIO ...]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from sim.atomic import write_text
from sim.errors import ScenarioError
from sim.evaluate.plan_check import check_plan
from sim.pipeline import make_plan
from sim.progress import terminal_bar
from sim.scenario import load_scenario

__all__ = ["main", "scenario_files"]


def scenario_files(root: Path = Path("scenarios")) -> list[Path]:
    """Every .yaml under `root`, sorted."""
    return sorted(p for p in root.rglob("*.yaml") if p.is_file())


def _row(path: Path) -> tuple[str, ...] | str:
    try:
        scn = load_scenario(path)
    except ScenarioError as e:
        return str(e).split(": ", 2)[-1]
    af = scn.mission.airframe
    t0 = time.process_time()
    plan = make_plan(scn)
    chk = check_plan(plan)
    limit = f"{af.load_factor_max:g}" if af.load_factor_max > 0.0 else "none"
    return (
        f"`{path}`",
        f"{af.turn_radius_m:g}",
        f"{af.pull_up_radius_m:g}",
        f"{chk.max_load_factor:.3f}",
        limit,
        "pass" if chk.ok else "; ".join(chk.problems[:1]),
        f"{time.process_time() - t0:.1f}",
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m sim.studies.load_factor",
        description="Plan every scenario and report its largest planned load factor.",
    )
    ap.add_argument("scenarios", nargs="*", type=Path, help="default: every scenarios/**/*.yaml")
    ap.add_argument("--out", type=Path, default=Path("reports/load_factor.md"))
    args = ap.parse_args(argv)
    files = args.scenarios or scenario_files()
    rows, skipped = [], []
    bar = terminal_bar(len(files), unit="plan", desc="planning")
    for p in files:
        r = _row(p)
        if isinstance(r, str):
            skipped.append(f"- `{p}`: {r}")
        else:
            rows.append(r)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    worst = max((float(r[3]) for r in rows), default=1.0)
    failed = [r for r in rows if r[5] != "pass"]
    head = (
        "| scenario | turn radius m | pull-up radius m | largest load factor g | limit g |"
        " plan check | planning CPU s |\n|---|---|---|---|---|---|---|\n"
    )
    text = (
        "# Planned load factors\n\n"
        "Written by `.venv/bin/python -m sim.studies.load_factor`. The largest load factor of"
        " every plan (the turn and the pull-up together, measured by the independent plan check"
        " from the plan's samples, air-relative in a planning wind), against the aircraft's"
        " `load_factor_max`.\n\n"
        f"{len(rows)} scenarios planned; the largest load factor is {worst:.3f} g;"
        f" {len(failed)} plans fail the check.\n\n"
        + head
        + "".join("| " + " | ".join(r) + " |\n" for r in rows)
        + (f"\nNot planned on their own ({len(skipped)}):\n\n" + "\n".join(skipped) + "\n")
        * bool(skipped)
    )
    write_text(args.out, text)
    print(f"{len(rows)} plans, largest {worst:.3f} g, {len(failed)} failing: {args.out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
