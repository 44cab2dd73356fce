"""Planning with the terrain in the costs (planner.tour.terrain_costs) against without, on
issue 25's terrain set (scenarios/terrain/, the calm ones: the wind5 ones plan the same, in
still air), in one run: CPU time of `planner.methods.cells.plan_cells_detailed` (best of 3),
the ratio, and what each chooses (the cells' pass directions), plans (coverage) and flies (3D
length).

Run: .venv/bin/python benchmarks/terrain_costs_bench.py
Prints figures; not a test.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from planner.methods.cells import plan_cells_detailed
from planner.plan import resolve_turns
from sim.scenario import load_scenario


def _timed(mission, terrain_costs: bool):
    best, res = math.inf, None
    for _ in range(3):
        t = time.process_time()
        res = plan_cells_detailed(mission, terrain_costs=terrain_costs)
        best = min(best, time.process_time() - t)
    return best, res


def main() -> None:
    root = Path(__file__).resolve().parents[1]
    print("scenario: without -> with terrain costs (pass yaws deg, coverage, 3D length, CPU)")
    total = [0.0, 0.0]
    for path in sorted((root / "scenarios" / "terrain").glob("*-calm.yaml")):
        m = resolve_turns(load_scenario(path).mission)  # as plan() resolves turns: auto
        rows = []
        for i, tc in enumerate((False, True)):
            t, r = _timed(m, tc)
            total[i] += t
            yaws = sorted({round(math.degrees(y) % 180.0) for y in r.cell_yaw_rad})
            p = r.plan
            rows.append(f"{yaws} {100 * p.covered_fraction:.2f} % {p.length_m:.1f} m {t:.2f} s")
        print(f"{path.stem}: {rows[0]} -> {rows[1]}")
    print(f"planning time with/without terrain costs: {total[1] / total[0]:.2f}")


if __name__ == "__main__":
    main()
