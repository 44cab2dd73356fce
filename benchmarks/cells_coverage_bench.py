"""Cells edge to edge (issue 21): the area the passes' swaths leave uncovered, with and without
the split of a cell's pass pattern at its steps (`planner.geometry.segments.step_offsets_m`).

Fields: the issue's L (a square less its north-east quadrant, 400 to 700 m by 25 m, swath 30 m:
whether a pass happens to lie on the step depends on the size) and 200 seeded
random star-shaped fields with up to two blocking barns (as in
tests/planner/methods/test_cells_coverage.py); each decomposed along x and along its first edge,
every cell in every direction it may take. Coverage is exact (shapely): the union of the
rectangles w wide centred on the passes, inside the cell. Prints the uncovered share and the
number of passes both ways, and the worst cell. No timing.

    .venv/bin/python benchmarks/cells_coverage_bench.py [--fields 200]
"""

from __future__ import annotations

import argparse
import contextlib
import math
from unittest import mock

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from planner.geometry import segments as segmod
from planner.geometry.decompose import decompose
from planner.geometry.random_fields import random_field
from planner.methods.cells import cell_directions, region_of
from planner.mission import Airframe, Mission

W = 30.0
AF = Airframe(40.0, math.radians(30), math.radians(30))


def ell_field(a_m: float) -> tuple[tuple[float, float], ...]:
    """An a x a square less its north-east quadrant."""
    h = a_m / 2.0
    return ((0.0, 0.0), (a_m, 0.0), (a_m, h), (h, h), (h, a_m), (0.0, a_m))


def uncovered(cell, yaw: float) -> tuple[float, int]:
    seg = segmod.make_segments_monotone(np.asarray(cell.polygon_xy), yaw, W)
    rects = [
        LineString([tuple(a), tuple(b)]).buffer(W / 2, cap_style="flat")
        for a, b in zip(seg.p1_xy, seg.p2_xy, strict=True)
        if np.hypot(*(b - a)) > 1e-9
    ]
    cover = shapely.union_all(rects, grid_size=1e-6) if rects else Polygon()
    return float(cell.polygon.difference(cover).area), seg.n


def measure(fields, split: bool):
    total_area = total_unc = 0.0
    passes = 0
    worst = (0.0, None)
    no_steps = mock.patch.object(segmod, "step_offsets_m", lambda *a, **k: np.zeros(0))
    with contextlib.nullcontext() if split else no_steps:
        for name, field, holes in fields:
            m = Mission(field, AF, W, 20.0, holes=holes)
            (x0, y0), (x1, y1) = field[0], field[1]
            for y in (0.0, float(np.mod(math.atan2(y1 - y0, x1 - x0), math.pi))):
                for cell in decompose(region_of(m, y), y):
                    for d in cell_directions(cell):
                        unc, n = uncovered(cell, d)
                        total_area += cell.area_m2
                        total_unc += unc
                        passes += n
                        if cell.area_m2 > 0 and unc / cell.area_m2 > worst[0]:
                            worst = (unc / cell.area_m2, f"{name}, cell {cell.index}, {d:.3f} rad")
    return total_unc, total_area, passes, worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fields", type=int, default=200)
    args = ap.parse_args()
    ell = [(f"L {a:.0f} m", ell_field(a), ()) for a in np.arange(400.0, 701.0, 25.0)]
    rnd = [(f"seed {s}", *random_field(s, W)) for s in range(args.fields)]
    print(
        f"{'fields':22s} {'split':>5s} {'uncovered m2':>13s} {'share':>8s} {'passes':>7s}  "
        "worst cell"
    )
    for label, fields in (("13 L fields", ell), (f"{args.fields} random", rnd)):
        for split in (False, True):
            unc, area, n, worst = measure(fields, split)
            print(
                f"{label:22s} {'yes' if split else 'no':>5s} {unc:13.1f} {100 * unc / area:7.3f}% "
                f"{n:7d}  {100 * worst[0]:.2f} % ({worst[1]})"
            )


if __name__ == "__main__":
    main()
