"""Planning with the terrain in the costs (planner.tour.terrain_costs) against without, on
issue 25's terrain set (scenarios/terrain/, the calm ones), in one run: CPU time of
`planner.methods.cells.plan_cells_detailed` (best of 3), the ratio, and what each chooses (the
cells' pass directions), plans (coverage) and flies (3D length). Then the wind5 ones planned in
their 5 m/s wind (trochoidal turns, `planner.methods.cells_maneuvers`) against the same
missions in still air: the CPU ratio, and the planned coverage of each.

Run: .venv/bin/python benchmarks/terrain_costs_bench.py
Prints figures; not a test.
"""

from __future__ import annotations

import dataclasses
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
    print("scenario: still air -> its wind (coverage, CPU)")
    total = [0.0, 0.0]
    for path in sorted((root / "scenarios" / "terrain").glob("*-wind5.yaml")):
        windy = resolve_turns(load_scenario(path).mission)
        still = dataclasses.replace(
            windy, options=dataclasses.replace(windy.options, wind_enu_mps=(0.0, 0.0))
        )
        rows = []
        for i, m in enumerate((still, windy)):
            t, r = _timed(m, True)
            total[i] += t
            rows.append(f"{100 * r.plan.covered_fraction:.2f} % {t:.2f} s")
        print(f"{path.stem}: {rows[0]} -> {rows[1]}")
    print(f"planning time in the wind / in still air: {total[1] / total[0]:.2f}")


if __name__ == "__main__":
    main()
