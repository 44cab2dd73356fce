"""Gain of the cellular planner (planner.methods.cells, issue 9) over the two simple answers.

For each fields scenario: the tour of `plan_cells` (one GTSP over all boustrophedon cells,
per-cell directions), the thesis's convex planner over the field's convex hull (it covers what
is not field: the notch of the L, the pond and the barn), and the same cells covered one after
the other in sweep order, each by its own back-and-forth (`fixed_order_plan`). Prints lengths
(3D, m), costs (length + k x coverage lost, thesis eq. 4.7), the covering length wasted over
what is not field, and the ratios; planning wall time is printed too (not a test).

    .venv/bin/python -m sim.studies.fields_gain
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import shapely
from shapely.geometry import Polygon

from planner.methods.cells import (
    fixed_order_plan,
    hull_mission,
    plan_cells_detailed,
    wasted_length_m,
)
from planner.plan import plan, resolve_turns
from sim.scenario import load_scenario

SCENARIOS = ("scenarios/fields-l-shape.yaml", "scenarios/fields-pond-barn.yaml")


def keep_out_m(p, m) -> str:
    """Closest approach of the tour to a keep-out zone (m), or '-' without one."""
    zones = [Polygon(h.polygon_xy) for h in m.holes if h.keep_out]
    if not zones:
        return "-"
    smp = p.trajectory.sample(1.0)
    pts = shapely.points(smp.x_m, smp.y_m)
    d = min(float(np.min(z.distance(pts))) for z in zones)
    return f"{d:.1f} m" + (" (ENTERS IT)" if d <= 0 else "")


def _u_field():
    """A U-shaped field (600 m x 500 m, a 200 m x 350 m notch from the north): three cells."""
    m = load_scenario(SCENARIOS[0]).mission
    u = ((0, 0), (600, 0), (600, 500), (400, 500), (400, 150), (200, 150), (200, 500), (0, 500))
    return "U-shaped field (in code)", dataclasses.replace(m, field_xy=u)


def main() -> None:
    cases = [(path, load_scenario(path).mission) for path in SCENARIOS] + [_u_field()]
    for path, m in cases:
        t0 = time.perf_counter()
        m = resolve_turns(m)  # as plan() resolves planner.turns: auto
        res = plan_cells_detailed(m)
        t_cells = time.perf_counter() - t0
        cells = res.plan
        hull = plan(hull_mission(m))
        fixed = fixed_order_plan(res)
        print(f"{path}")
        dirs = ", ".join(f"{round(math.degrees(y)) % 180}" for y in res.cell_yaw_rad)
        print(
            f"  cells   : {len(res.cells)} cells (directions {dirs} deg), "
            f"{len(cells.segments)} passes, length {cells.length_m:9.1f} m, cost "
            f"{cells.cost_m:9.1f} m, wasted {wasted_length_m(cells, m):7.1f} m, "
            f"{res.solves} GTSP solves, {t_cells:.1f} s, keep-out {keep_out_m(cells, m)}"
        )
        print(
            f"  hull    : {len(hull.segments)} passes, length {hull.length_m:9.1f} m, cost "
            f"{hull.cost_m:9.1f} m, wasted {wasted_length_m(hull, m):7.1f} m "
            f"(x{hull.length_m / cells.length_m:.3f} the cells' length), keep-out "
            f"{keep_out_m(hull, m)}"
        )
        print(
            f"  fixed   : {len(fixed.segments)} passes, length {fixed.length_m:9.1f} m, cost "
            f"{fixed.cost_m:9.1f} m (x{fixed.cost_m / cells.cost_m:.3f} the cells' cost; "
            f"x{fixed.length_m / cells.length_m:.3f} the length), keep-out {keep_out_m(fixed, m)}"
        )


if __name__ == "__main__":
    main()
