"""Experiment: the wind report's aware plans with and without the trochoidal CCC "bulb" turns.

`reports/wind.md` has one miss of its 3 pp target (aware plan, 3 m/s from 225 deg: -4.0 pp).
After the turns over the tree lines the X8 is still banked and descending into the field: the
turns there are CCC words (RLR, LRL) whose last arc is short and of the opposite sense, a bank
reversal just before the pass. This flies the same 24 aware configurations (3, 5, 8 m/s from
eight directions; `sim.studies.wind.fly_one`) three times: as planned; without the CCC words that
have an outer arc shorter than a bank reversal takes (1.2 s, and not empty); and with no CCC
word at all (every maneuver a CSC word: loops instead of bulbs). The words are taken out where
the trochoid solver finds them (a filter set by `planner.curves.trochoid.set_word_filter` answers
inf for them). It prints, per wind speed, how many flights are within 3 pp of planned (flown
no more than 3 pp under it, as the report counts; single trigger phase and over ten phases) and
the mean flown coverage and mission time, side by side.

The filter is set in the worker processes for the experiment only; no plan the project makes
is changed by it. About 2 min on 2 cores:

    .venv/bin/python -m sim.studies.wind_without_bulbs [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import tempfile
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from sim.studies.wind import DIRECTIONS_DEG, fly_one

SPEEDS_MPS = (3.0, 5.0, 8.0)  # the report's default speeds
AIRSPEED_MPS, RADIUS_M = 17.0, 40.0  # the report's field: the X8 at 17 m/s, R = 40 m
# a bank reversal from one full turn to the other: 2 x 36 deg at the X8's 60 deg/s bank rate
REVERSAL_S = 1.2

_CCC = ("RLR", "LRL")


def _without_bulbs(min_outer_arc_s: float) -> None:
    """Pool initializer: in this process the trochoid solver drops every CCC word one of whose
    outer arcs lasts less than `min_outer_arc_s` (air-relative) and is not empty: a bank
    reversal that short next to a pass. inf drops every CCC word."""
    import planner.curves.trochoid as tr
    from planner.curves.dubins import WORDS
    from planner.curves.trochoid_words import word_pieces

    rows = [i for i, w in enumerate(WORDS) if w in _CCC]
    # arc times in units of R / V (the solver's tau)
    tau_min = min_outer_arc_s * AIRSPEED_MPS / RADIUS_M

    def fewer_bulbs(x0, y0, th0, x1, y1, th1, wn, tau):
        for k in rows:
            i = np.flatnonzero(np.isfinite(tau[k]))
            if math.isinf(tau_min) or i.size == 0:
                tau[k, i] = np.inf
                continue
            tk = tau[k, i]
            # the word's arcs at its root: the goal drifted by the wind over the time
            t, _, q, _, _ = word_pieces(
                k, x0[i], y0[i], th0[i], x1[i] - wn[0] * tk, y1[i] - wn[1] * tk, th1[i]
            )
            short = ((t > 1e-9) & (t < tau_min)) | ((q > 1e-9) & (q < tau_min))
            tau[k, i[short]] = np.inf
        return tau

    tr.set_word_filter(fewer_bulbs)


def _fly_all(workers: int, min_outer_arc_s: float | None) -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(s, d, "aware", tmp) for s in SPEEDS_MPS for d in DIRECTIONS_DEG]
        init = None if min_outer_arc_s is None else _without_bulbs
        args = () if min_outer_arc_s is None else (min_outer_arc_s,)
        with ProcessPoolExecutor(max_workers=workers, initializer=init, initargs=args) as ex:
            return list(ex.map(fly_one, jobs))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    a = ap.parse_args(argv)
    if a.workers < 1:
        ap.error(f"--workers must be at least 1, got {a.workers}")
    runs = {
        "with bulbs (as planned)": _fly_all(a.workers, None),
        f"no bulb with an outer arc under {REVERSAL_S:g} s": _fly_all(a.workers, REVERSAL_S),
        "CSC words only": _fly_all(a.workers, math.inf),
    }
    print(
        "turns | wind m/s | within 3 pp | within 3 pp over phases | worst dcov pp | "
        "mean flown % | mean time s"
    )
    for name, rows in runs.items():
        for s in SPEEDS_MPS:
            rs = [r for r in rows if r["speed"] == s and r["flown_cov"] is not None]
            d = np.array([r["flown_cov"] - r["planned_cov"] for r in rs]) * 100.0
            dp = np.array([r["flown_pm"] - r["planned_pm"] for r in rs]) * 100.0
            print(
                f"{name} | {s:g} | {int(np.sum(d >= -3.0))}/{len(rs)} | "
                f"{int(np.sum(dp >= -3.0))}/{len(rs)} | {d.min():+.1f} | "
                f"{100.0 * np.mean([r['flown_cov'] for r in rs]):.1f} | "
                f"{np.mean([r['time_s'] for r in rs]):.1f}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
