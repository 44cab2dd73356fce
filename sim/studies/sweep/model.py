"""The sweep's types: a swept `Parameter`, one run (`RunSpec`), a validated sweep (`SweepSpec`),
what running it did (`SweepResult`), and `SweepHandlers`, the explicit table of the modes and
figure hooks a sweep file may name.

No equation is implemented here (the sweeps reproduce the experiments of the thesis
000_1dbc527427ca7ccc.txt, chapter 5; see `sim.studies.sweep`).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sim.scenario import Scenario

__all__ = [
    "MAX_RUNS",
    "MAX_SWEEP_BYTES",
    "NAME",
    "RESULTS_CSV",
    "RESULTS_JSONL",
    "RUNS_DIR",
    "Figures",
    "Parameter",
    "RunSpec",
    "SweepHandlers",
    "SweepResult",
    "SweepSpec",
    "Work",
]

MAX_RUNS = 100_000
MAX_SWEEP_BYTES = 1_000_000
RESULTS_JSONL = "results.jsonl"
RESULTS_CSV = "results.csv"
RUNS_DIR = "runs"
# A plain name: of a mode, a figure hook, a variable, a part of a dotted key.
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

Work = Callable[["RunSpec"], dict]
Figures = Callable[[Sequence[dict], Path], Any]


# --------------------------------------------------------------------------------------------
# Types


@dataclass(frozen=True)
class Parameter:
    """One swept key: its dotted `key`, the parsed `path`, the `values` it takes, and the sweep
    file's lines (`line` of the key, `value_lines[i]` of value i; a range's values share its
    line)."""

    key: str
    path: tuple[str | int, ...]
    values: tuple[Any, ...]
    line: int
    value_lines: tuple[int, ...]


@dataclass(frozen=True)
class RunSpec:
    """One run: what a work function gets.

    `run_id` is the 12-hex-digit hash of the overrides; `index` its place in the expansion;
    `overrides` the (key, value) pairs in the order of the sweep file's parameters;
    `scenario` the validated scenario (its `text` is the run's YAML, its `path` the file
    ``OUTDIR/runs/<run_id>/scenario.yaml``, written before the run starts); `folder` the run's
    own folder for any files the work function writes; `mode` the sweep's mode.
    """

    run_id: str
    index: int
    overrides: tuple[tuple[str, Any], ...]
    scenario: Scenario
    folder: Path
    mode: str
    fingerprint: str = ""

    def override(self, key: str) -> Any:
        """The value this run gives `key` (KeyError when the key is not swept)."""
        for k, v in self.overrides:
            if k == key:
                return v
        raise KeyError(key)


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the base scenario, the parameters, and every run already expanded;
    `handlers`, the table its mode and figures were found in (`run_sweep` takes them there)."""

    source: str
    base_path: Path
    mode: str
    product: bool
    parameters: tuple[Parameter, ...]
    output_dir: Path
    figures: str | None
    runs: tuple[RunSpec, ...]
    handlers: SweepHandlers = field(repr=False, compare=False)


@dataclass(frozen=True)
class SweepResult:
    """What `run_sweep` did. `rows` are the flat rows of every run of the expansion, in its
    order (keys: run_id, status, error, each parameter key, then the work's result keys)."""

    output_dir: Path
    rows: tuple[dict, ...]
    n_runs: int
    n_ran: int
    n_skipped: int
    n_failed: int
    csv_path: Path
    jsonl_path: Path
    figures: tuple[Path, ...] = field(default=())


# --------------------------------------------------------------------------------------------
# The table of modes and figure hooks


class SweepHandlers:
    """The modes and figure hooks a sweep file may name (``mode:``, ``figures:``), by name.

    An explicit table, given to `sim.studies.sweep.parse.parse_sweep` (and kept in the
    `SweepSpec` it makes, for `run_sweep`): `sim.studies.sweep.modes.builtin_handlers` gives
    the sweep's own modes, `sim.studies.catalog.sweep_handlers` those and the studies'."""

    def __init__(
        self,
        modes: Mapping[str, Work] | None = None,
        figures: Mapping[str, Figures] | None = None,
    ) -> None:
        self.modes: dict[str, Work] = {}
        self.figures: dict[str, Figures] = {}
        for name, work in (modes or {}).items():
            self.register_mode(name, work)
        for name, hook in (figures or {}).items():
            self.register_figures(name, hook)

    def register_mode(self, name: str, work: Work) -> None:
        """Make `work` the work function of sweeps with ``mode: name`` (replaces an earlier one).

        `work` must be a top-level function of an importable module (process pools and Dask
        pickle it by reference); it returns a dict of JSON-friendly values (numbers, strings,
        lists)."""
        if not isinstance(name, str) or not NAME.fullmatch(name):
            raise ValueError(f"mode name must be a plain identifier, got {name!r}")
        if not callable(work):
            raise ValueError(f"work for mode {name!r} must be callable, got {type(work).__name__}")
        self.modes[name] = work

    def mode_work(self, name: str) -> Work:
        """The work function of mode `name` (ValueError naming the known modes)."""
        try:
            return self.modes[name]
        except KeyError:
            known = ", ".join(sorted(self.modes))
            raise ValueError(f"unknown mode {name!r}; known: {known}") from None

    def register_figures(self, name: str, figures: Figures) -> None:
        """Make `figures(rows, outdir)` the figure hook of sweeps with ``figures: name``.

        It is called once at the end of a complete sweep with the flat result rows (expansion
        order) and the output folder; it may return the paths it wrote."""
        if not isinstance(name, str) or not NAME.fullmatch(name):
            raise ValueError(f"figures name must be a plain identifier, got {name!r}")
        if not callable(figures):
            raise ValueError(f"figures {name!r} must be callable, got {type(figures).__name__}")
        self.figures[name] = figures

    def figures_hook(self, name: str) -> Figures:
        """The figure hook `name` (ValueError naming the known hooks)."""
        try:
            return self.figures[name]
        except KeyError:
            known = ", ".join(sorted(self.figures)) or "none registered"
            raise ValueError(f"unknown figures {name!r}; known: {known}") from None
