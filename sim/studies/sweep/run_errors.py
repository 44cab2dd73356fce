"""A run's scenario error, moved to the sweep file: each run's scenario is the base scenario
with the run's values, validated by `sim.scenario.parse_scenario`; its error names a line of
the run's generated YAML, meaningless to the user. These move it to the sweep file's line of
the value (or derived value) that caused it, and name the run. No equation is implemented here.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from sim.errors import ScenarioError
from sim.scenario.strict_yaml import Ctx
from sim.studies.sweep.derived import Derived
from sim.studies.sweep.keys import overlaps, parse_key
from sim.studies.sweep.model import Parameter

__all__ = ["RUN_LINE", "derived_error", "run_error"]

# "at line 7", "first given at line 3", ", lines 4": lines of the run's YAML, to drop.
RUN_LINE = re.compile(r",? (?:at |first given at )?lines? \d+")


def run_error(
    ctx: Ctx,
    exc: ScenarioError,
    params: Sequence[Parameter],
    combo: Sequence[int],
    pline: int,
    run: str,
) -> ScenarioError:
    """A run's scenario error, moved to the sweep file's line of the value that caused it
    (the parameter whose key is, or is inside, the key the error names, else the one the
    message names); else to the line of ``parameters:``. Lines the message quotes are lines
    of the run's generated YAML, meaningless in the sweep file: they are dropped."""
    ekey = exc.key or ""
    problem = RUN_LINE.sub("", exc.problem)
    try:
        epath = parse_key(ekey) if ekey else ()
    except ValueError:
        epath = ()
    best: tuple[Parameter, int] | None = None
    for p, i in zip(params, combo, strict=True):
        if epath and overlaps(p.path, epath) and (best is None or len(p.path) > len(best[0].path)):
            best = (p, i)
    if best is None:
        named = [(p, i) for p, i in zip(params, combo, strict=True) if p.key in problem]
        best = max(named, key=lambda pi: len(pi[0].key)) if named else None
    if best is None:
        what = f"{ekey}: {problem}" if ekey else problem
        return ctx.error(pline, "parameters", f"{what} {run}")
    p, i = best
    line = p.line if problem.startswith("unknown key") else p.value_lines[i]
    what = problem if ekey == p.key else f"{ekey}: {problem}"
    return ctx.error(line, p.key, f"{what} {run}")


def derived_error(
    ctx: Ctx, exc: ScenarioError, derived: Sequence[Derived], run: str
) -> ScenarioError | None:
    """A run's scenario error on a derived key (or inside one), moved to its line."""
    ekey = exc.key or ""
    try:
        epath = parse_key(ekey) if ekey else ()
    except ValueError:
        epath = ()
    hits = [d for d in derived if epath and overlaps(d.path, epath)]
    if not hits:
        hits = [d for d in derived if d.key in exc.problem]
    if not hits:
        return None
    d = max(hits, key=lambda x: len(x.path))
    problem = RUN_LINE.sub("", exc.problem)
    return ctx.error(d.line, f"derived.{d.key}", f"{ekey}: {problem} {run}")
