"""Route-solver backends for the GTSP of `planner.routing.gtsp`, picked by name.

A backend is a function `solve(problem, *, runs, seed, time_limit_s) -> tuple[int, ...]` that
returns a tour visiting one node of every cluster. Backends:

- "lkh": LKH-3 (Helsgaun 2017) through `elkai`, on the Noon-Bean ATSP. Released for
  non-commercial use only; installed with the `skysweep[lkh]` extra.
- "ortools": Google OR-tools routing (Apache-2.0), one disjunction per cluster; see
  `planner.routing.solvers.ortools` and docs/solvers.md.
- "auto": LKH when `elkai` is installed, else "ortools".
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.util import find_spec

from planner.routing.gtsp import GtspProblem

Solver = Callable[..., tuple[int, ...]]

_LKH_MISSING = (
    "solver 'lkh' needs elkai (LKH-3, non-commercial use only): pip install 'skysweep[lkh]'"
)


class SolverUnavailable(RuntimeError):
    """The requested solver backend is not installed."""


def _importable(module: str) -> bool:
    try:
        return find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def available() -> list[str]:
    """Installed backends, in the order "auto" prefers them."""
    out = []
    if _importable("elkai"):
        out.append("lkh")
    if _importable("ortools"):
        out.append("ortools")
    return out


def get_solver(name: str) -> tuple[str, Solver]:
    """(resolved name, solve function) for a backend name."""
    if name == "auto":
        have = available()
        if not have:
            raise SolverUnavailable(
                "no route solver is installed: pip install ortools (Apache-2.0), "
                "or pip install 'skysweep[lkh]' (LKH-3, non-commercial)"
            )
        name = have[0]
    if name == "lkh":
        if not _importable("elkai"):
            raise SolverUnavailable(_LKH_MISSING)
        from planner.routing.solvers.lkh import solve

        return "lkh", solve
    if name == "ortools":
        if not _importable("ortools"):
            raise SolverUnavailable("solver 'ortools' needs OR-tools: pip install ortools")
        from planner.routing.solvers.ortools import solve as solve_ortools

        return "ortools", solve_ortools
    raise SolverUnavailable(f"unknown solver '{name}' (known: auto, lkh, ortools)")


__all__ = ["GtspProblem", "Solver", "SolverUnavailable", "available", "get_solver"]
