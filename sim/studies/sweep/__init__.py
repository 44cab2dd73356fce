"""Parameter sweeps: one base scenario, a set of parameters, one result row per run.

The experiments of the thesis (000_1dbc527427ca7ccc.txt, chapter 5) are sweeps of this kind:
the trajectory length against the minimum turning radius rho from 20 m to 100 m in 1 m steps
(section 5.2, figure 5.6), the covered fraction against the height of the obstacles in
<0, 400> m (section 5.3, table 5.2, figure 5.7), the tour length against the penalty constant
(section 5.4, figure 5.8). No equation is implemented here: this module is the plumbing that
runs such studies reproducibly.

A sweep file (YAML, strict like the scenarios; documented in ``docs/sweeps.md``)::

    base: ../demo.yaml             # the scenario every run starts from
    mode: plan                     # what each run does: plan | check | (registered) run
    product: true                  # cartesian product of the parameters, or false: zip them
    parameters:
      aircraft.turn_radius_m: {start: 40, stop: 100, step: 5}     # stop is included
      camera.swath_m: [20, 30]
      $a: [400, 500]               # a variable: only used by derived values
    derived:                       # scenario keys computed per run from the variables
      area.polygon: [[0, 0], ["=a", 0], ["=a", "=250000 / a"], [0, "=250000 / a"]]

Each run's scenario is the base YAML data with its overrides applied (dotted keys with list
indices: ``obstacles[0].height_m``), dumped back to text and validated by
`sim.scenario.parse_scenario`; a value the scenario refuses is an error naming the sweep file's
line of that value and the run. A run's id is a hash of its overrides, so results are
resumable: ``OUTDIR/results.jsonl`` gets one line per finished run (flushed and fsynced), a
rerun skips the runs already there, and ``OUTDIR/results.csv`` is written at the end in the
order of the expansion, identical whether or not the sweep was interrupted. A run whose work
function raises is a failed row, not the end of the sweep.

What a run does is a work function ``work(run: RunSpec) -> dict`` (top level, so process pools
can pickle it), chosen by the sweep's ``mode`` from an explicit table (`SweepHandlers`, given to
`parse_sweep` / `load_sweep` / `main_sweep`; default `builtin_handlers`: check, plan, run;
`sim.studies.catalog.sweep_handlers` adds the thesis's). Runs execute on a local process pool
or any `concurrent.futures.Executor` (a Dask cluster's
``distributed.Client(address).get_executor()``).

The modules: `model` (the types and the handlers table), `modes` (the built-in modes), `keys`
(dotted keys), `parameters`, `derived` (variables and derived values), `run_errors`, `parse`
(the sweep file -> `SweepSpec`), `execute`, `results` (the results files), `run` (`run_sweep`),
`command` (`main_sweep`).
"""

from __future__ import annotations

from sim.studies.sweep.command import main_sweep
from sim.studies.sweep.model import (
    MAX_RUNS,
    Parameter,
    RunSpec,
    SweepHandlers,
    SweepResult,
    SweepSpec,
)
from sim.studies.sweep.modes import builtin_handlers, check_work, plan_work, run_work
from sim.studies.sweep.parameters import run_id_of
from sim.studies.sweep.parse import load_sweep, parse_sweep
from sim.studies.sweep.results import read_results
from sim.studies.sweep.run import run_sweep

__all__ = [
    "MAX_RUNS",
    "Parameter",
    "RunSpec",
    "SweepHandlers",
    "SweepResult",
    "SweepSpec",
    "builtin_handlers",
    "check_work",
    "load_sweep",
    "main_sweep",
    "parse_sweep",
    "plan_work",
    "read_results",
    "run_id_of",
    "run_sweep",
    "run_work",
]
