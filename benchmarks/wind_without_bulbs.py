"""Experiment: the wind report's aware plans with and without the trochoidal CCC "bulb" turns.

`reports/wind.md` has one miss of its 3 pp target (aware plan, 3 m/s from 225 deg: -4.0 pp).
After the turns over the tree lines the X8 is still banked and descending into the field: the
turns there are CCC words (RLR, LRL) whose last arc is short and of the opposite sense, a bank
reversal just before the pass. This flies the same 24 aware configurations (3, 5, 8 m/s from
eight directions; `sim.wind_report.fly_one`) twice: as planned, and with the CCC words taken
out of the trochoid solver (`planner.trochoid._solve_words` answers inf for them, so every
maneuver is a CSC word: loops instead of bulbs). It prints, per wind speed, how many flights
are within 3 pp of planned (flown no more than 3 pp under it, as the report counts; single
trigger phase and over ten phases) and the mean flown
coverage and mission time, side by side.

This patches a private function for the experiment only; no plan the project makes is
changed by it. About 1 min on 2 cores:

    PYTHONPATH=. python benchmarks/wind_without_bulbs.py [--workers 2]
"""

from __future__ import annotations

import argparse
import tempfile
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from sim.wind_report import DIRECTIONS_DEG, fly_one

SPEEDS_MPS = (3.0, 5.0, 8.0)  # the report's default speeds

_CCC = ("RLR", "LRL")


def _without_bulbs() -> None:
    """Pool initializer: the trochoid solver's CCC words become infeasible in this process."""
    import planner.trochoid as tr
    from planner.dubins import WORDS

    rows = [i for i, w in enumerate(WORDS) if w in _CCC]
    solve = tr._solve_words

    def csc_only(*args, **kwargs):
        tau = solve(*args, **kwargs)
        tau[rows] = np.inf
        return tau

    tr._solve_words = csc_only


def _fly_all(workers: int, bulbs: bool) -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(s, d, "aware", tmp) for s in SPEEDS_MPS for d in DIRECTIONS_DEG]
        init = None if bulbs else _without_bulbs
        with ProcessPoolExecutor(max_workers=workers, initializer=init) as ex:
            return list(ex.map(fly_one, jobs))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    a = ap.parse_args(argv)
    if a.workers < 1:
        ap.error(f"--workers must be at least 1, got {a.workers}")
    runs = {"with bulbs (as planned)": _fly_all(a.workers, True)}
    runs["CSC words only"] = _fly_all(a.workers, False)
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
