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
can pickle it), chosen by the sweep's ``mode`` from a registry (`register_mode`). Runs execute
on a local process pool or any `concurrent.futures.Executor` (a Dask cluster's
``distributed.Client(address).get_executor()``).
"""

from __future__ import annotations

import ast
import concurrent.futures as cf
import contextlib
import copy
import csv
import difflib
import hashlib
import io
import itertools
import json
import math
import os
import re
import signal
import socket
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from sim.atomic import atomic_open
from sim.errors import ScenarioError, UserError
from sim.paths import REPO_ROOT
from sim.progress import terminal_bar
from sim.scenario import Scenario, load_scenario, parse_scenario
from sim.scenario.strict_yaml import Ctx, describe, node_line

__all__ = [
    "MAX_RUNS",
    "Parameter",
    "RunSpec",
    "SweepResult",
    "SweepSpec",
    "check_work",
    "figures_hook",
    "load_sweep",
    "main_sweep",
    "mode_work",
    "parse_sweep",
    "plan_work",
    "read_results",
    "register_figures",
    "register_mode",
    "run_sweep",
]

MAX_RUNS = 100_000
MAX_SWEEP_BYTES = 1_000_000
PROJECT_ROOT = REPO_ROOT
RESULTS_JSONL = "results.jsonl"
RESULTS_CSV = "results.csv"
RUNS_DIR = "runs"
_LOG_EVERY_S = 5.0
_ERROR_CHARS = 500
_TOP_KEYS = ("base", "mode", "parameters", "product", "output", "figures", "derived")
_RANGE_KEYS = ("start", "stop", "step")
_RESERVED = ("run_id", "status", "error")
_TAG = "tag:yaml.org,2002:"
_PLAIN_NUMBER = re.compile(r"[-+]?(\d[\d_]*(\.\d*)?|\.\d+)([eE][-+]?\d+)?")
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_RUN_LINE = re.compile(r",? (?:at |first given at )?lines? \d+")
_Loader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_Dumper: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)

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
    """A validated sweep: the base scenario, the parameters, and every run already expanded."""

    source: str
    base_path: Path
    mode: str
    product: bool
    parameters: tuple[Parameter, ...]
    output_dir: Path
    figures: str | None
    runs: tuple[RunSpec, ...]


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
# Registries


_MODES: dict[str, Work] = {}
_FIGURES: dict[str, Figures] = {}


def register_mode(name: str, work: Work) -> None:
    """Make `work` the work function of sweeps with ``mode: name`` (replaces an earlier one).

    `work` must be a top-level function of an importable module (process pools and Dask pickle
    it by reference); it returns a dict of JSON-friendly values (numbers, strings, lists)."""
    if not isinstance(name, str) or not _KEY.fullmatch(name):
        raise ValueError(f"mode name must be a plain identifier, got {name!r}")
    if not callable(work):
        raise ValueError(f"work for mode {name!r} must be callable, got {type(work).__name__}")
    _MODES[name] = work


def mode_work(name: str) -> Work:
    """The work function registered for mode `name` (ValueError naming the known modes)."""
    try:
        return _MODES[name]
    except KeyError:
        raise ValueError(f"unknown mode {name!r}; known: {', '.join(sorted(_MODES))}") from None


def register_figures(name: str, figures: Figures) -> None:
    """Make `figures(rows, outdir)` the figure hook of sweeps with ``figures: name``.

    It is called once at the end of a complete sweep with the flat result rows (expansion
    order) and the output folder; it may return the paths it wrote."""
    if not isinstance(name, str) or not _KEY.fullmatch(name):
        raise ValueError(f"figures name must be a plain identifier, got {name!r}")
    if not callable(figures):
        raise ValueError(f"figures {name!r} must be callable, got {type(figures).__name__}")
    _FIGURES[name] = figures


def figures_hook(name: str) -> Figures:
    """The figure hook registered as `name` (ValueError naming the known hooks)."""
    try:
        return _FIGURES[name]
    except KeyError:
        known = ", ".join(sorted(_FIGURES)) or "none registered"
        raise ValueError(f"unknown figures {name!r}; known: {known}") from None


def check_work(run: RunSpec) -> dict:
    """Mode ``check``: no planning; the numbers the validated scenario gives (a dry run)."""
    m = run.scenario.mission
    from shapely.geometry import Polygon

    return {
        "field_area_m2": float(Polygon(m.field_xy).area),
        "swath_m": float(m.swath_m),
        "turn_radius_m": float(m.airframe.turn_radius_m),
        "coverage_alt_m": float(m.coverage_alt_m),
        "n_obstacles": len(m.obstacles),
        "max_obstacle_height_m": max((o.height_m for o in m.obstacles), default=0.0),
    }


def plan_work(run: RunSpec) -> dict:
    """Mode ``plan``: plan the mission; write ``plan.json`` into the run's folder.

    Returns length_m, n_segments, direction_deg (yaw of the passes, CCW from east) and
    covered_fraction of the chosen plan."""
    from planner.plan import plan
    from sim.log.plan_io import write_plan_json

    p = plan(run.scenario.mission)
    write_plan_json(p, run.folder / "plan.json")
    return {
        "length_m": float(p.length_m),
        "n_segments": len(p.segments),
        "direction_deg": math.degrees(p.yaw_rad),
        "covered_fraction": float(p.covered_fraction),
    }


def _flatten(prefix: str, d: dict, out: dict) -> dict:
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            _flatten(f"{key}.", v, out)
        else:
            out[key] = v
    return out


def run_work(run: RunSpec) -> dict:
    """Mode ``run``: plan, fly in JSBSim and evaluate (`sim.pipeline.run_scenario`, no report).

    Returns the metrics flattened with dotted keys (``planned.coverage``, ``flown.coverage``,
    ``flown.segments.xtrack_rms_m``, ...), timings left out so the rows are deterministic."""
    from sim.pipeline import run_scenario

    metrics = run_scenario(run.scenario, run.folder, report=False, progress=False)
    metrics.pop("timings_s", None)
    metrics.pop("scenario", None)
    metrics.pop("seed", None)
    return _flatten("", metrics, {})


register_mode("check", check_work)
register_mode("plan", plan_work)
register_mode("run", run_work)


# --------------------------------------------------------------------------------------------
# Strict YAML reading


# The scenario loader's strict-reading context and node helpers, shared (sim.scenario).
_Ctx = Ctx
_line = node_line
_describe = describe


def _compose(ctx: _Ctx, text: str) -> yaml.Node | None:
    loader = None
    try:
        loader = _Loader(text)
        return loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise ctx.error(line, None, f"YAML syntax error: {exc.problem or 'invalid YAML'}") from None
    except yaml.YAMLError as exc:
        raise ctx.error(None, None, f"YAML error: {exc}") from None
    finally:
        if loader is not None:
            loader.dispose()


def _data(ctx: _Ctx, node: yaml.Node, path: str) -> Any:
    """Plain data from a node: dict / list / str / int / float / bool / None, strictly.

    Duplicate or non-string keys, and types JSON does not have (dates, binary, sets), are
    errors. An unquoted 1e3 (a string in YAML 1.1) is the number it looks like."""
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        lines: dict[str, int] = {}
        for knode, vnode in node.value:
            if not (isinstance(knode, yaml.ScalarNode) and knode.tag == _TAG + "str"):
                raise ctx.error(_line(knode), path or None, "keys must be plain names")
            key = knode.value
            sub = f"{path}.{key}" if path else key
            if key in out:
                raise ctx.error(_line(knode), sub, f"duplicate key (first at line {lines[key]})")
            lines[key] = _line(knode)
            out[key] = _data(ctx, vnode, sub)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_data(ctx, item, f"{path}[{i}]") for i, item in enumerate(node.value)]
    tag = node.tag.removeprefix(_TAG)
    if tag == "str":
        if not node.style and _PLAIN_NUMBER.fullmatch(node.value):
            return float(node.value.replace("_", ""))
        return node.value
    if tag in ("null", "bool", "int", "float"):
        return ctx.constructor.construct_object(node)
    raise ctx.error(
        _line(node), path or None, f"{node.value!r} is a YAML {tag}; quote it to make it a string"
    )


def _read_bytes(path: Path, source: str, what: str) -> str:
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise ScenarioError(f"is a folder, not {what}", source=source) from None
    except OSError as exc:
        raise ScenarioError(f"cannot read: {exc.strerror or exc}", source=source) from None
    if len(data) > MAX_SWEEP_BYTES:
        raise ScenarioError(f"larger than {MAX_SWEEP_BYTES} bytes", source=source)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ScenarioError("not UTF-8 text", source=source) from None
    if "\x00" in text:
        raise ScenarioError("not a text file (NUL characters)", source=source)
    return text


# --------------------------------------------------------------------------------------------
# Dotted keys


def _parse_key(key: str) -> tuple[str | int, ...]:
    """``obstacles[0].height_m`` -> ('obstacles', 0, 'height_m'); ValueError if malformed.
    A variable ``$a`` (not a scenario key, see `derived`) -> ('$a',)."""
    if key.startswith(_VAR_PREFIX):
        if not _KEY.fullmatch(key[1:]):
            raise ValueError(f"{key!r}: a variable is $ and a plain name, e.g. $a")
        return (key,)
    out: list[str | int] = []
    for part in key.split("."):
        m = _KEY.match(part)
        if m is None:
            raise ValueError(f"{key!r}: each dotted part must start with a name, got {part!r}")
        out.append(m.group(0))
        rest = part[m.end() :]
        while rest:
            mi = re.match(r"\[(\d+)\]", rest)
            if mi is None:
                raise ValueError(f"{key!r}: expected [index] after {m.group(0)!r}, got {rest!r}")
            out.append(int(mi.group(1)))
            rest = rest[mi.end() :]
    return tuple(out)


def _key_text(path: Sequence[str | int]) -> str:
    s = ""
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else (f".{p}" if s else p)
    return s


def _apply(data: dict, path: tuple[str | int, ...], value: Any) -> None:
    """Set `path` in `data` to `value`; missing mappings are created, list indices must exist.
    ValueError names the part of the key that does not fit the base."""
    cur: Any = data
    for i, part in enumerate(path):
        here = _key_text(path[:i]) or "the top level"
        if isinstance(part, int):
            if cur is None:
                raise ValueError(f"{here} is not in the base scenario, cannot index [{part}]")
            if not isinstance(cur, list):
                raise ValueError(
                    f"{here} is not a list in the base scenario, cannot index [{part}]"
                )
            if part >= len(cur):
                raise ValueError(f"{here} has {len(cur)} items in the base scenario, no [{part}]")
        elif not isinstance(cur, dict):
            raise ValueError(f"{here} is not a mapping in the base scenario, no key {part!r}")
        if i == len(path) - 1:
            cur[part] = copy.deepcopy(value)
            return
        nxt = cur[part] if isinstance(part, int) else cur.get(part)
        if nxt is None and isinstance(path[i + 1], str):  # absent or empty: a new mapping
            nxt = cur[part] = {}
        cur = nxt


def _overlaps(a: tuple, b: tuple) -> bool:
    n = min(len(a), len(b))
    return a[:n] == b[:n]


# --------------------------------------------------------------------------------------------
# Parameters and expansion


def _canonical(value: Any) -> Any:
    """Values as the run id sees them: integral floats as ints, so 40 and 40.0 are one run."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
        return int(value)
    if isinstance(value, dict):
        return {k: _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    return value


def _digest(obj: Any) -> str:
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode()).hexdigest()


def run_id_of(overrides: Iterable[tuple[str, Any]]) -> str:
    """The stable id of a run: 12 hex digits of the SHA-256 of its sorted, canonical overrides."""
    return _digest(sorted([k, _canonical(v)] for k, v in overrides))[:12]


def _range_values(ctx: _Ctx, node: yaml.MappingNode, key: str) -> list[Any]:
    items: dict[str, yaml.Node] = {}
    for knode, vnode in node.value:
        k = knode.value if isinstance(knode, yaml.ScalarNode) else "?"
        if k not in _RANGE_KEYS:
            raise ctx.error(
                _line(knode),
                f"parameters.{key}.{k}",
                "unknown key: a range has start, stop and step "
                "(to sweep over mappings, give a list of them)",
            )
        if k in items:
            raise ctx.error(_line(knode), f"parameters.{key}.{k}", "duplicate key")
        items[k] = vnode
    nums: dict[str, float] = {}
    ints = True
    for k in _RANGE_KEYS:
        if k not in items:
            raise ctx.error(_line(node), f"parameters.{key}.{k}", "missing (a range needs it)")
        v = items[k]
        val = _data(ctx, v, f"parameters.{key}.{k}")
        if isinstance(val, bool) or not isinstance(val, int | float) or not math.isfinite(val):
            raise ctx.error(
                _line(v), f"parameters.{key}.{k}", f"expected a number, got {_describe(v)}"
            )
        ints = ints and isinstance(val, int)
        nums[k] = float(val)
    start, stop, step = nums["start"], nums["stop"], nums["step"]
    sline = _line(items["step"])
    if step == 0:
        raise ctx.error(sline, f"parameters.{key}.step", "must not be 0")
    if (stop - start) * step < 0:
        raise ctx.error(
            sline,
            f"parameters.{key}.step",
            f"goes the wrong way: from {start:g} to {stop:g} by {step:g} gives no values",
        )
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count > MAX_RUNS:
        raise ctx.error(_line(node), f"parameters.{key}", f"gives {count} values (max {MAX_RUNS})")
    if ints:
        a, d = int(start), int(step)
        return [a + i * d for i in range(count)]
    # start + i step, not a running sum (no accumulated rounding); 12 digits: 0.3, not 0.30..04
    return [float(f"{start + i * step:.12g}") for i in range(count)]


def _read_parameters(ctx: _Ctx, node: yaml.Node | None, line: int) -> tuple[Parameter, ...]:
    if node is None or (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "null"):
        raise ctx.error(line, "parameters", "missing (a mapping from scenario keys to values)")
    if not isinstance(node, yaml.MappingNode) or not node.value:
        raise ctx.error(
            _line(node),
            "parameters",
            f"must be a mapping from scenario keys to lists of values, got {_describe(node)}",
        )
    params: list[Parameter] = []
    for knode, vnode in node.value:
        kline = _line(knode)
        if not (isinstance(knode, yaml.ScalarNode) and knode.tag == _TAG + "str"):
            raise ctx.error(kline, "parameters", "keys must be dotted scenario keys")
        try:
            path = _parse_key(knode.value)
        except ValueError as exc:
            raise ctx.error(kline, f"parameters.{knode.value}", str(exc)) from None
        key = _key_text(path)
        for p in params:
            if _overlaps(p.path, path):
                what = "the same key as" if p.path == path else "overlaps"
                raise ctx.error(kline, key, f"{what} {p.key} (line {p.line})")
        if isinstance(vnode, yaml.SequenceNode):
            if not vnode.value:
                raise ctx.error(_line(vnode), key, "an empty list of values")
            if len(vnode.value) > MAX_RUNS:
                raise ctx.error(_line(vnode), key, f"more than {MAX_RUNS} values")
            values = [_data(ctx, v, f"{key}[{i}]") for i, v in enumerate(vnode.value)]
            lines = [_line(v) for v in vnode.value]
        elif isinstance(vnode, yaml.MappingNode):
            values = _range_values(ctx, vnode, key)
            lines = [_line(vnode)] * len(values)
        else:
            raise ctx.error(
                _line(vnode),
                key,
                f"expected a list of values or a range {{start, stop, step}}, got "
                f"{_describe(vnode)} (for one value write [{vnode.value}])",
            )
        params.append(Parameter(key, path, tuple(values), kline, tuple(lines)))
    return tuple(params)


def _inside(p: Path, folder: Path) -> bool:
    try:
        p.relative_to(folder)
        return True
    except ValueError:
        return False


def _local_path(ctx: _Ctx, node: yaml.Node, key: str, folder: Path, *, project: bool) -> Path:
    value = _data(ctx, node, key)
    if not isinstance(value, str) or not value:
        raise ctx.error(_line(node), key, f"expected a relative path, got {_describe(node)}")
    p = Path(value)
    resolved = (folder / p).resolve()
    ok = _inside(resolved, folder.resolve()) or (project and _inside(resolved, PROJECT_ROOT))
    if p.is_absolute() or not ok:
        where = "the sweep file's folder" + (" or the project" if project else "")
        raise ctx.error(_line(node), key, f"{value!r} is outside {where}")
    return resolved


def parse_sweep(
    text: str,
    source: str = "<string>",
    base_dir: Path | None = None,
    *,
    output: str | os.PathLike | None = None,
    aircraft_root: Path | None = None,
) -> SweepSpec:
    """Validate sweep YAML `text` and expand it into runs; `ScenarioError` on any problem.

    `base_dir` is the folder the ``base:`` and ``output:`` paths are relative to (default: the
    current folder); neither may leave it (``base`` may also be anywhere in the project).
    `output` overrides the output folder (the command line's ``-o``; any path). The base
    scenario is loaded with `sim.scenario.load_scenario` (its errors name its own lines);
    each run's scenario is validated too, and an error there names the sweep file's line of
    the value that caused it and the run."""
    ctx = _Ctx(source)
    folder = Path.cwd() if base_dir is None else Path(base_dir)
    node = _compose(ctx, text)
    if node is None:
        raise ctx.error(1, None, "empty file: a sweep needs base and parameters")
    if not isinstance(node, yaml.MappingNode):
        raise ctx.error(_line(node), None, f"must be a mapping (base:, ...), got {_describe(node)}")
    top: dict[str, tuple[yaml.Node, yaml.Node]] = {}
    for knode, vnode in node.value:
        k = knode.value if isinstance(knode, yaml.ScalarNode) else ""
        if k in top:
            first = _line(top[k][0])
            raise ctx.error(_line(knode), k, f"duplicate key (first given at line {first})")
        if k not in _TOP_KEYS:
            close = difflib.get_close_matches(k, _TOP_KEYS, n=1, cutoff=0.6)
            hint = (
                f"did you mean {close[0]!r}?"
                if close
                else "expected one of: " + ", ".join(_TOP_KEYS)
            )
            raise ctx.error(_line(knode), k or None, f"unknown key ({hint})")
        top[k] = (knode, vnode)

    def scalar(key: str, kinds: tuple[type, ...], default: Any, what: str) -> Any:
        if key not in top:
            return default
        v = _data(ctx, top[key][1], key)
        if v is None:
            return default
        if not isinstance(v, kinds) or (bool not in kinds and isinstance(v, bool)):
            raise ctx.error(
                _line(top[key][1]), key, f"expected {what}, got {_describe(top[key][1])}"
            )
        return v

    if "base" not in top:
        raise ctx.error(_line(node), "base", "missing (the scenario file every run starts from)")
    base_path = _local_path(ctx, top["base"][1], "base", folder, project=True)
    mode = scalar("mode", (str,), "plan", "a mode name")
    if mode not in _MODES:
        raise ctx.error(
            _line(top["mode"][1]),
            "mode",
            f"unknown mode {mode!r} (known: {', '.join(sorted(_MODES))})",
        )
    product = scalar("product", (bool,), True, "true or false")
    figures = scalar("figures", (str,), None, "the name of a registered figure hook")
    if figures is not None and figures not in _FIGURES:
        known = ", ".join(sorted(_FIGURES)) or "none registered"
        raise ctx.error(
            _line(top["figures"][1]), "figures", f"unknown figures {figures!r} (known: {known})"
        )
    if output is not None:
        outdir = Path(output).resolve()
    elif "output" in top and _data(ctx, top["output"][1], "output") is not None:
        outdir = _local_path(ctx, top["output"][1], "output", folder, project=False)
    else:
        stem = "sweep" if source.startswith("<") else Path(source).stem
        outdir = (folder / RUNS_DIR / stem).resolve()
    pnode = top.get("parameters", (None, None))[1]
    pline = _line(top["parameters"][0]) if "parameters" in top else _line(node)
    params = _read_parameters(ctx, pnode, pline)
    derived = _read_derived(ctx, top.get("derived", (None, None))[1], params)

    if not product:
        n0 = len(params[0].values)
        for p in params[1:]:
            if len(p.values) != n0:
                raise ctx.error(
                    p.line,
                    p.key,
                    f"has {len(p.values)} values but {params[0].key} has {n0} "
                    f"(product: false zips the lists, they must be equally long)",
                )
        combos: Iterable[tuple[int, ...]] = ((i,) * len(params) for i in range(n0))
        n_runs = n0
    else:
        n_runs = math.prod(len(p.values) for p in params)
        combos = itertools.product(*(range(len(p.values)) for p in params))
    if n_runs > MAX_RUNS:
        raise ctx.error(
            _line(pnode), "parameters", f"give {n_runs} runs, more than the limit of {MAX_RUNS}"
        )

    base_scn = load_scenario(base_path, aircraft_root=aircraft_root)
    base_data = _data(_Ctx(str(base_path)), _compose(_Ctx(str(base_path)), base_scn.text), "")
    if "name" not in base_data:
        base_data["name"] = base_scn.name
    runs: list[RunSpec] = []
    seen: dict[str, int] = {}
    for index, combo in enumerate(combos):
        overrides = tuple((p.key, p.values[i]) for p, i in zip(params, combo, strict=True))
        rid = run_id_of(overrides)
        shown = ", ".join(f"{k}={json.dumps(v)}" for k, v in overrides)
        if rid in seen:
            p = params[-1]
            raise ctx.error(
                p.value_lines[combo[-1]],
                "parameters",
                f"run {index + 1} ({shown}) repeats run {seen[rid] + 1}",
            )
        seen[rid] = index
        data = copy.deepcopy(base_data)
        for p, i in zip(params, combo, strict=True):
            if p.key.startswith(_VAR_PREFIX):
                continue
            try:
                _apply(data, p.path, p.values[i])
            except ValueError as exc:
                raise ctx.error(p.line, p.key, str(exc)) from None
        env = {k[1:]: v for k, v in overrides if k.startswith(_VAR_PREFIX)}
        for d in derived:
            try:
                _apply(data, d.path, _instantiate(d.template, env))
            except ValueError as exc:
                raise ctx.error(d.line, f"derived.{d.key}", f"{exc} (run {rid}: {shown})") from None
        run_text = yaml.dump(
            data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, default_flow_style=None
        )
        run_folder = outdir / RUNS_DIR / rid
        try:
            scn = parse_scenario(
                run_text,
                source=str(run_folder / "scenario.yaml"),
                base_dir=base_path.parent,
                aircraft_root=aircraft_root,
            )
        except ScenarioError as exc:
            run = f"(run {rid}: {shown})"
            hit = _derived_error(ctx, exc, derived, run)
            raise (hit or _run_error(ctx, exc, params, combo, pline, run)) from None
        fingerprint = _digest([mode, _canonical(data)])[:16]
        runs.append(RunSpec(rid, index, overrides, scn, run_folder, mode, fingerprint))
    return SweepSpec(
        source=source,
        base_path=base_path,
        mode=mode,
        product=product,
        parameters=params,
        output_dir=outdir,
        figures=figures,
        runs=tuple(runs),
    )


def _run_error(
    ctx: _Ctx,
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
    problem = _RUN_LINE.sub("", exc.problem)
    try:
        epath = _parse_key(ekey) if ekey else ()
    except ValueError:
        epath = ()
    best: tuple[Parameter, int] | None = None
    for p, i in zip(params, combo, strict=True):
        if epath and _overlaps(p.path, epath) and (best is None or len(p.path) > len(best[0].path)):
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


def load_sweep(
    path: str | os.PathLike,
    *,
    output: str | os.PathLike | None = None,
    aircraft_root: Path | None = None,
) -> SweepSpec:
    """Read and validate the sweep file at `path` (see `parse_sweep`); the default output
    folder is ``runs/<sweep file stem>/`` next to it."""
    p = Path(path)
    text = _read_bytes(p, str(path), "a sweep file")
    return parse_sweep(
        text, source=str(path), base_dir=p.parent, output=output, aircraft_root=aircraft_root
    )


# --------------------------------------------------------------------------------------------
# Variables and derived values
#
# A parameter whose key is ``$name`` is a variable: swept like any parameter (it is in the run
# id and the CSV) but not a scenario key. ``derived:`` maps scenario keys to values computed per
# run from the variables: inside a derived value, a string "=EXPR" is replaced by the number
# EXPR gives (arithmetic on numbers and variables, see `_evaluate`); "==text" is the literal
# string "=text". So the thesis's fields of constant area, side b = 250000 / a, are
#   parameters: {$a: {start: 500, stop: 101, step: -1}}
#   derived: {area.polygon: [[0, 0], ["=a", 0], ["=a", "=250000 / a"], [0, "=250000 / a"]]}

_VAR_PREFIX = "$"
_EXPR_PREFIX = "="
_FUNCS: dict[str, Callable[..., Any]] = {
    "abs": abs,
    "ceil": math.ceil,
    "floor": math.floor,
    "max": max,
    "min": min,
    "round": round,
    "sqrt": math.sqrt,
}
_BINOPS: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.FloorDiv: lambda a, b: a // b,
    ast.Mod: lambda a, b: a % b,
    ast.Pow: lambda a, b: a**b,
}


@dataclass(frozen=True)
class Derived:
    """One ``derived:`` entry: the scenario `key` (parsed `path`), its `template` (YAML data
    with "=EXPR" strings) and the sweep file's `line` of the value."""

    key: str
    path: tuple[str | int, ...]
    template: Any
    line: int


def _compile(expr: str, names: Iterable[str]) -> ast.Expression:
    """Parse EXPR; ValueError unless it is arithmetic (+ - * / // % **, unary -, parentheses)
    on numbers, the given variable names and the functions of `_FUNCS`."""
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except SyntaxError:
        raise ValueError(f"{expr!r} is not an arithmetic expression") from None
    known = set(names)
    for node in ast.walk(tree):
        if isinstance(node, ast.Expression | ast.Load):
            continue
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            continue
        if isinstance(node, ast.operator) and type(node) in _BINOPS:
            continue
        if isinstance(node, ast.UnaryOp | ast.UAdd | ast.USub) and (
            not isinstance(node, ast.UnaryOp) or isinstance(node.op, ast.UAdd | ast.USub)
        ):
            continue
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            continue
        if isinstance(node, ast.Call):
            if isinstance(node.func, ast.Name) and node.func.id in _FUNCS and not node.keywords:
                continue
            raise ValueError(f"{expr!r}: only the functions {', '.join(_FUNCS)} can be called")
        if isinstance(node, ast.Name):
            if node.id in known or node.id in _FUNCS:
                continue
            have = ", ".join("$" + n for n in sorted(known)) or "none"
            raise ValueError(f"{expr!r}: unknown variable {node.id!r} (variables: {have})")
        raise ValueError(f"{expr!r}: {type(node).__name__} is not allowed in an expression")
    return tree


def _evaluate(expr: str, env: dict[str, Any]) -> Any:
    """The value of the arithmetic expression EXPR with the variables of `env` (no eval)."""
    tree = _compile(expr, env)

    def ev(node: ast.AST) -> Any:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):
            return env[node.id]
        if isinstance(node, ast.UnaryOp):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else +v
        if isinstance(node, ast.BinOp):
            return _BINOPS[type(node.op)](ev(node.left), ev(node.right))
        assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        return _FUNCS[node.func.id](*(ev(a) for a in node.args))

    try:
        value = ev(tree)
    except (ArithmeticError, TypeError, ValueError) as exc:
        raise ValueError(f"{expr!r}: {exc}") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{expr!r} is not finite")
    return value


def _expressions(template: Any) -> Iterator[str]:
    if isinstance(template, dict):
        for v in template.values():
            yield from _expressions(v)
    elif isinstance(template, list):
        for v in template:
            yield from _expressions(v)
    elif isinstance(template, str) and template.startswith(_EXPR_PREFIX):
        if not template.startswith(2 * _EXPR_PREFIX):
            yield template[1:]


def _instantiate(template: Any, env: dict[str, Any]) -> Any:
    """The template with every "=EXPR" string replaced by its value ("==x" -> "=x")."""
    if isinstance(template, dict):
        return {k: _instantiate(v, env) for k, v in template.items()}
    if isinstance(template, list):
        return [_instantiate(v, env) for v in template]
    if isinstance(template, str) and template.startswith(_EXPR_PREFIX):
        if template.startswith(2 * _EXPR_PREFIX):
            return template[1:]
        return _evaluate(template[1:], env)
    return template


def _read_derived(
    ctx: _Ctx, node: yaml.Node | None, params: Sequence[Parameter]
) -> tuple[Derived, ...]:
    if node is None or (isinstance(node, yaml.ScalarNode) and node.tag == _TAG + "null"):
        return ()
    if not isinstance(node, yaml.MappingNode):
        raise ctx.error(
            _line(node), "derived", f"must be a mapping from scenario keys, got {_describe(node)}"
        )
    names = [p.key[1:] for p in params if p.key.startswith(_VAR_PREFIX)]
    out: list[Derived] = []
    for knode, vnode in node.value:
        kline = _line(knode)
        if not (isinstance(knode, yaml.ScalarNode) and knode.tag == _TAG + "str"):
            raise ctx.error(kline, "derived", "keys must be dotted scenario keys")
        try:
            path = _parse_key(knode.value)
        except ValueError as exc:
            raise ctx.error(kline, f"derived.{knode.value}", str(exc)) from None
        key = _key_text(path)
        if key.startswith(_VAR_PREFIX):
            raise ctx.error(kline, f"derived.{key}", "a variable cannot be derived")
        for other in [*params, *out]:
            if _overlaps(other.path, path):
                what = "the same key as" if other.path == path else "overlaps"
                raise ctx.error(kline, f"derived.{key}", f"{what} {other.key} (line {other.line})")
        template = _data(ctx, vnode, f"derived.{key}")
        for expr in _expressions(template):
            try:
                _compile(expr, names)
            except ValueError as exc:
                raise ctx.error(_line(vnode), f"derived.{key}", str(exc)) from None
        out.append(Derived(key, path, template, _line(vnode)))
    return tuple(out)


def _derived_error(
    ctx: _Ctx, exc: ScenarioError, derived: Sequence[Derived], run: str
) -> ScenarioError | None:
    """A run's scenario error on a derived key (or inside one), moved to its line."""
    ekey = exc.key or ""
    try:
        epath = _parse_key(ekey) if ekey else ()
    except ValueError:
        epath = ()
    hits = [d for d in derived if epath and _overlaps(d.path, epath)]
    if not hits:
        hits = [d for d in derived if d.key in exc.problem]
    if not hits:
        return None
    d = max(hits, key=lambda x: len(x.path))
    problem = _RUN_LINE.sub("", exc.problem)
    return ctx.error(d.line, f"derived.{d.key}", f"{ekey}: {problem} {run}")


# --------------------------------------------------------------------------------------------
# Executing runs


def _jsonable(x: Any) -> Any:
    """JSON-friendly copy of a work function's result (numpy scalars/arrays, paths, tuples)."""
    if x is None or isinstance(x, bool | int | float | str):
        return x
    if isinstance(x, dict):
        out = {}
        for k, v in x.items():
            if not isinstance(k, str):
                raise TypeError(f"result keys must be strings, got {k!r}")
            out[k] = _jsonable(v)
        return out
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    if hasattr(x, "tolist"):  # numpy scalar or array
        return _jsonable(x.tolist())
    raise TypeError(f"result value {x!r} ({type(x).__name__}) is not JSON-friendly")


def _one_line(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= _ERROR_CHARS else text[: _ERROR_CHARS - 3] + "..."


def _execute(work: Work, run: RunSpec) -> dict:
    """Run `work(run)` and make its row; an Exception becomes a failed row. Runs in a worker.
    BaseExceptions (KeyboardInterrupt, SystemExit) pass through: they stop the sweep."""
    t0 = time.perf_counter()
    row: dict[str, Any] = {"run_id": run.run_id, "fingerprint": run.fingerprint}
    try:
        run.folder.mkdir(parents=True, exist_ok=True)
        result = work(run)
        if not isinstance(result, dict):
            raise TypeError(f"work function returned {type(result).__name__}, not a dict")
        result = _jsonable(result)
        clash = [k for k in result if k in _RESERVED or any(k == o for o, _ in run.overrides)]
        if clash:
            raise ValueError(f"result keys clash with the row's own columns: {clash}")
        json.dumps(result)
        row.update(status="ok", error="", result=result)
    except Exception as exc:
        msg = _one_line(f"{type(exc).__name__}: {exc}")
        row.update(status="failed", error=msg, result={}, traceback=traceback.format_exc())
    row["elapsed_s"] = round(time.perf_counter() - t0, 6)
    row["host"] = socket.gethostname()
    row["pid"] = os.getpid()
    return row


class _InlineExecutor(cf.Executor):
    """Runs each submitted call at once in this process (``workers=0``: debugging, tests)."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except Exception as exc:
            fut.set_exception(exc)
        return fut


def _ignore_sigint() -> None:
    # Ctrl-C goes to the whole process group; only the parent handles it (cancels, saves).
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _make_pool(workers: int) -> cf.Executor:
    if workers == 0:
        return _InlineExecutor()
    return cf.ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)


def _kill_pool(pool: cf.Executor) -> None:
    """Stop a process pool now, running calls included (shutdown alone waits for them)."""
    pool.shutdown(wait=False, cancel_futures=True)
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
        return
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            proc.terminate()


# --------------------------------------------------------------------------------------------
# Results files


class _Journal:
    """``results.jsonl``: one JSON object a line, each appended with one write and fsynced."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def append(self, row: dict) -> None:
        data = (json.dumps(row, separators=(",", ":"), ensure_ascii=False) + "\n").encode()
        view = memoryview(data)
        while view:
            n = os.write(self.fd, view)
            view = view[n:]
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)


def read_results(path: str | os.PathLike, *, repair: bool = False) -> list[dict]:
    """The rows of a ``results.jsonl`` (a later line of a run id replaces an earlier one).

    A torn last line (no newline: the sweep was killed while writing it) is ignored; with
    `repair` the file is also truncated to its last complete line, so appending goes on from
    there. A complete line that is not a result row is a `UserError`."""
    p = Path(path)
    if not p.exists():
        return []
    data = p.read_bytes()
    end = data.rfind(b"\n") + 1
    rows: dict[str, dict] = {}
    for n, raw in enumerate(data[:end].split(b"\n")[:-1], start=1):
        if not raw.strip():
            continue
        try:
            row = json.loads(raw)
        except ValueError:
            row = None
        if not (
            isinstance(row, dict)
            and isinstance(row.get("run_id"), str)
            and row.get("status") in ("ok", "failed")
        ):
            raise UserError(f"{p}:{n}: not a result row; fix or delete the line")
        rows[row["run_id"]] = row
    if repair and end < len(data):
        with open(p, "r+b") as f:
            f.truncate(end)
            f.flush()
            os.fsync(f.fileno())
    return list(rows.values())


def _flat(run: RunSpec, row: dict) -> dict:
    flat: dict[str, Any] = {
        "run_id": run.run_id,
        "status": row["status"],
        "error": row.get("error") or "",
    }
    for k, v in run.overrides:
        flat[k] = v
    flat.update(row.get("result") or {})
    return flat


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | str):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    return json.dumps(v, separators=(",", ":"), sort_keys=True)


def _write_csv(path: Path, rows: Sequence[dict]) -> None:
    columns: dict[str, None] = {}
    for r in rows:
        for k in r:
            columns.setdefault(k, None)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(columns))
    for r in rows:
        w.writerow([_cell(r.get(k)) for k in columns])
    with atomic_open(path, "w") as f:
        f.write(buf.getvalue())


# --------------------------------------------------------------------------------------------
# Progress


class _Progress:
    """tqdm on a terminal; otherwise a line per finished run, at most every few seconds."""

    def __init__(self, total: int, done: int, enabled: bool) -> None:
        self.total, self.done, self.failed = total, done, 0
        self.enabled = enabled
        self.t0 = self.last = time.monotonic()
        self.bar = terminal_bar(total, initial=done, unit="run") if enabled else None

    def update(self, row: dict) -> None:
        self.done += 1
        self.failed += row["status"] != "ok"
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(1)
            if self.failed:
                self.bar.set_postfix(failed=self.failed)
            return
        now = time.monotonic()
        if now - self.last >= _LOG_EVERY_S or self.done == self.total:
            self.last = now
            print(
                f"sweep: {self.done}/{self.total} runs done ({self.failed} failed), "
                f"last {row['run_id']} {row['status']}, {now - self.t0:.0f} s",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# --------------------------------------------------------------------------------------------
# The sweep


def run_sweep(
    spec: SweepSpec,
    work: Work | None = None,
    executor: cf.Executor | None = None,
    progress: bool = True,
    *,
    workers: int | None = None,
    max_in_flight: int | None = None,
    retry_failed: bool = False,
    figures: Figures | None = None,
    on_row: Callable[[dict], None] | None = None,
) -> SweepResult:
    """Run every run of `spec` not already in ``results.jsonl``; write the results files.

    `work` defaults to the work function of ``spec.mode``. `executor`: any
    `concurrent.futures.Executor` (a Dask ``client.get_executor()``), left open; without one
    a process pool of `workers` processes is made (default: one per core; 0 runs in this
    process) and shut down at the end. At most `max_in_flight` runs are submitted at a time
    (default: twice the workers; unbounded for a given executor). `retry_failed` reruns the
    runs whose row says failed. `figures(rows, outdir)` (default: the sweep's registered
    ``figures:``, else none) is called when every run has a row. `on_row(flat_row)` is called
    in this process after each row is saved.

    A KeyboardInterrupt (Ctrl-C, or raised by `work` or `on_row`) cancels the pending runs,
    leaves ``results.jsonl`` valid with every finished run, and is re-raised; a rerun resumes.
    """
    if workers is not None and (isinstance(workers, bool) or workers < 0):
        raise ValueError(f"workers must be >= 0, got {workers}")
    if max_in_flight is not None and max_in_flight < 1:
        raise ValueError(f"max_in_flight must be >= 1, got {max_in_flight}")
    work = mode_work(spec.mode) if work is None else work
    if figures is None and spec.figures is not None:
        figures = figures_hook(spec.figures)
    outdir = spec.output_dir
    outdir.mkdir(parents=True, exist_ok=True)
    jsonl = outdir / RESULTS_JSONL
    old = {r["run_id"]: r for r in read_results(jsonl, repair=True)}
    done: dict[str, dict] = {}
    for run in spec.runs:
        r = old.get(run.run_id)
        if r is not None and r.get("fingerprint") == run.fingerprint:
            if r["status"] == "ok" or not retry_failed:
                done[run.run_id] = r
    todo = [run for run in spec.runs if run.run_id not in done]
    n_skipped = len(done)

    owned = executor is None
    if owned:
        n = (os.cpu_count() or 1) if workers is None else workers
        executor = _make_pool(n)
        limit = max_in_flight or max(1, 2 * n)
    else:
        limit = max_in_flight or max(1, len(todo))
    assert executor is not None
    bar = _Progress(len(spec.runs), n_skipped, progress)
    journal = _Journal(jsonl)
    pending: Iterator[RunSpec] = iter(todo)
    in_flight: dict[cf.Future, RunSpec] = {}
    n_ran = 0

    def fill() -> None:
        while len(in_flight) < limit:
            run = next(pending, None)
            if run is None:
                return
            run.folder.mkdir(parents=True, exist_ok=True)
            with atomic_open(run.folder / "scenario.yaml") as f:
                f.write(run.scenario.text)
            in_flight[executor.submit(_execute, work, run)] = run

    def save(run: RunSpec, row: dict) -> None:
        nonlocal n_ran
        row = json.loads(json.dumps(row))  # as a resumed sweep will read it back
        journal.append(row)
        done[run.run_id] = row
        n_ran += 1
        bar.update(row)
        if on_row is not None:
            on_row(_flat(run, row))

    try:
        fill()
        while in_flight:
            finished, _ = cf.wait(in_flight, return_when=cf.FIRST_COMPLETED)
            for fut in sorted(finished, key=lambda f: in_flight[f].index):
                run = in_flight.pop(fut)
                try:
                    row = fut.result()
                except cf.CancelledError:
                    continue
                except KeyboardInterrupt:
                    raise
                except cf.BrokenExecutor as exc:
                    if not owned:
                        raise
                    # A worker died (crash, out of memory) and took the pool with it: the runs
                    # still in the pool are failed rows (retry_failed reruns them); go on with
                    # a new pool.
                    lost = [run]
                    for f2, r2 in sorted(in_flight.items(), key=lambda fr: fr[1].index):
                        if f2.done() and not f2.cancelled() and f2.exception() is None:
                            save(r2, f2.result())
                        else:
                            lost.append(r2)
                    in_flight.clear()
                    _kill_pool(executor)
                    executor = _make_pool(n)
                    why = f"a worker process died while this or a concurrent run ran ({exc})"
                    for r in sorted(lost, key=lambda r: r.index):
                        save(r, _failed_row(r, _one_line(why)))
                    break
                except Exception as exc:  # pickling, a Dask worker lost, ...
                    row = _failed_row(run, _one_line(f"{type(exc).__name__}: {exc}"))
                save(run, row)
            fill()
    except KeyboardInterrupt:
        for fut in in_flight:
            fut.cancel()
        if owned:
            _kill_pool(executor)
        raise
    finally:
        journal.close()
        bar.close()
        if owned:
            executor.shutdown(wait=True, cancel_futures=True)

    rows = tuple(_flat(run, done[run.run_id]) for run in spec.runs)
    csv_path = outdir / RESULTS_CSV
    _write_csv(csv_path, rows)
    paths: tuple[Path, ...] = ()
    if figures is not None:
        got = figures(rows, outdir)
        paths = tuple(Path(p) for p in got) if got else ()
    return SweepResult(
        output_dir=outdir,
        rows=rows,
        n_runs=len(spec.runs),
        n_ran=n_ran,
        n_skipped=n_skipped,
        n_failed=sum(r["status"] != "ok" for r in rows),
        csv_path=csv_path,
        jsonl_path=jsonl,
        figures=paths,
    )


def _failed_row(run: RunSpec, error: str) -> dict:
    return {
        "run_id": run.run_id,
        "fingerprint": run.fingerprint,
        "status": "failed",
        "error": error,
        "result": {},
    }


# --------------------------------------------------------------------------------------------
# Command line


def _build_parser():
    import argparse

    ap = argparse.ArgumentParser(
        prog="skysweep sweep",
        description="Run a parameter sweep: every combination of the sweep file's parameters "
        "applied to its base scenario. Writes OUTDIR/results.jsonl as runs finish (a rerun "
        "resumes), OUTDIR/results.csv at the end. See docs/sweeps.md.",
    )
    ap.add_argument("sweep", help="sweep YAML file (see docs/sweeps.md)")
    where = ap.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="local worker processes (default: one per core; 0: run in this process)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask distributed cluster (e.g. tcp://10.0.0.5:8786); needs skysweep[dask]",
    )
    ap.add_argument("-o", "--output", metavar="OUTDIR", help="output folder (default: sweep's)")
    ap.add_argument("--retry-failed", action="store_true", help="rerun runs that failed before")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    return ap


def _dask_executor(address: str) -> tuple[Any, cf.Executor, int]:
    try:
        from distributed import Client
    except ImportError:
        raise UserError(
            "--scheduler needs Dask: pip install 'skysweep[dask]' (dask[distributed])"
        ) from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise UserError(f"cannot connect to the Dask scheduler at {address}: {exc}") from None
    threads = sum(client.nthreads().values())
    return client, client.get_executor(pure=False), max(4, 2 * threads)


def main_sweep(argv: Sequence[str] | None = None) -> int:
    """``skysweep sweep SWEEP.yaml [--workers N] [--scheduler ADDRESS] [-o OUTDIR]``.

    Exit status: 0 all runs ok, 1 some run failed, 2 bad input (one-line message), 130
    interrupted (finished runs are saved; the same command resumes)."""
    args = _build_parser().parse_args(argv)
    client = None
    try:
        if args.workers is not None and args.workers < 0:
            raise UserError(f"--workers must be >= 0, got {args.workers}")
        spec = load_sweep(args.sweep, output=args.output)
        executor, limit = None, None
        if args.scheduler:
            client, executor, limit = _dask_executor(args.scheduler)
        print(
            f"sweep {args.sweep}: {len(spec.runs)} runs, mode {spec.mode}, "
            f"output {spec.output_dir}",
            file=sys.stderr,
        )
        res = run_sweep(
            spec,
            executor=executor,
            progress=not args.quiet,
            workers=args.workers,
            max_in_flight=limit,
            retry_failed=args.retry_failed,
        )
    except UserError as e:
        print(f"skysweep: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "skysweep: interrupted; finished runs are saved, run the same command to resume",
            file=sys.stderr,
        )
        return 130
    finally:
        if client is not None:
            with contextlib.suppress(Exception):
                client.close()
    print(
        f"{res.n_runs} runs: {res.n_ran} ran, {res.n_skipped} already done, "
        f"{res.n_failed} failed; wrote {res.csv_path}"
    )
    for p in res.figures:
        print(f"wrote {p}")
    return 1 if res.n_failed else 0


# The thesis's chapter 5 experiments register their mode and figure hooks here, so sweep files
# naming them load (`sim.studies.thesis` imports this module's registries; the import is last on
# purpose).
import sim.studies.thesis  # noqa: E402, F401
