"""A sweep file -> a validated `SweepSpec` with every run expanded (``docs/sweeps.md``).

Strict like the scenarios (`sim.scenario.strict_yaml`): unknown keys, wrong types and values a
run's scenario refuses are a `ScenarioError` naming the sweep file's line. The parameters are
combined as a cartesian product (``product: true``) or zipped; each run's scenario is the base
YAML data with its overrides and derived values applied, dumped back to text and validated by
`sim.scenario.parse_scenario`. A run's id is a hash of its overrides (`run_id_of`); its
fingerprint a hash of the mode and the run's whole scenario data, so a changed base reruns the
runs it changes. No equation is implemented here.
"""

from __future__ import annotations

import copy
import difflib
import itertools
import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from sim.errors import ScenarioError
from sim.scenario import load_scenario, parse_scenario
from sim.scenario.strict_yaml import (
    Ctx,
    MappingNode,
    Node,
    ScalarNode,
    compose_optional,
    describe,
    dump_data,
    node_line,
    plain_data,
)
from sim.studies.sweep.derived import Derived, instantiate, read_derived
from sim.studies.sweep.keys import VAR_PREFIX, apply_override
from sim.studies.sweep.model import (
    MAX_RUNS,
    MAX_SWEEP_BYTES,
    RUNS_DIR,
    Parameter,
    RunSpec,
    SweepHandlers,
    SweepSpec,
)
from sim.studies.sweep.modes import builtin_handlers
from sim.studies.sweep.parameters import (
    canonical,
    digest,
    local_path,
    read_parameters,
    run_id_of,
)
from sim.studies.sweep.run_errors import derived_error, run_error

__all__ = ["load_sweep", "parse_sweep", "read_sweep_text"]

_TOP_KEYS = ("base", "mode", "parameters", "product", "output", "figures", "derived")

Top = dict[str, tuple[Node, Node]]


def read_sweep_text(path: Path, source: str, what: str) -> str:
    """The UTF-8 text of the file at `path` (`what` it is, for the message when it is a
    folder); at most `MAX_SWEEP_BYTES`, no NUL characters."""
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


def _read_top(ctx: Ctx, text: str) -> tuple[Node, Top]:
    """The top-level node and its (key node, value node) by key; unknown and duplicate keys
    refused."""
    node = compose_optional(ctx, text)
    if node is None:
        raise ctx.error(1, None, "empty file: a sweep needs base and parameters")
    if not isinstance(node, MappingNode):
        raise ctx.error(
            node_line(node), None, f"must be a mapping (base:, ...), got {describe(node)}"
        )
    top: Top = {}
    for knode, vnode in node.value:
        k = knode.value if isinstance(knode, ScalarNode) else ""
        if k in top:
            first = node_line(top[k][0])
            raise ctx.error(node_line(knode), k, f"duplicate key (first given at line {first})")
        if k not in _TOP_KEYS:
            close = difflib.get_close_matches(k, _TOP_KEYS, n=1, cutoff=0.6)
            hint = (
                f"did you mean {close[0]!r}?"
                if close
                else "expected one of: " + ", ".join(_TOP_KEYS)
            )
            raise ctx.error(node_line(knode), k or None, f"unknown key ({hint})")
        top[k] = (knode, vnode)
    return node, top


def _scalar(ctx: Ctx, top: Top, key: str, kinds: tuple[type, ...], default: Any, what: str) -> Any:
    if key not in top:
        return default
    v = plain_data(ctx, top[key][1], key)
    if v is None:
        return default
    if not isinstance(v, kinds) or (bool not in kinds and isinstance(v, bool)):
        raise ctx.error(
            node_line(top[key][1]), key, f"expected {what}, got {describe(top[key][1])}"
        )
    return v


def _read_settings(ctx: Ctx, top: Top, handlers: SweepHandlers) -> tuple[str, bool, str | None]:
    """``mode``, ``product`` and ``figures``, the names looked up in `handlers`."""
    mode = _scalar(ctx, top, "mode", (str,), "plan", "a mode name")
    if mode not in handlers.modes:
        raise ctx.error(
            node_line(top["mode"][1]),
            "mode",
            f"unknown mode {mode!r} (known: {', '.join(sorted(handlers.modes))})",
        )
    product = _scalar(ctx, top, "product", (bool,), True, "true or false")
    figures = _scalar(ctx, top, "figures", (str,), None, "the name of a registered figure hook")
    if figures is not None and figures not in handlers.figures:
        known = ", ".join(sorted(handlers.figures)) or "none registered"
        raise ctx.error(
            node_line(top["figures"][1]),
            "figures",
            f"unknown figures {figures!r} (known: {known})",
        )
    return mode, product, figures


def _output_dir(
    ctx: Ctx, top: Top, folder: Path, source: str, output: str | os.PathLike | None
) -> Path:
    if output is not None:
        return Path(output).resolve()
    if "output" in top and plain_data(ctx, top["output"][1], "output") is not None:
        return local_path(ctx, top["output"][1], "output", folder, project=False)
    stem = "sweep" if source.startswith("<") else Path(source).stem
    return (folder / RUNS_DIR / stem).resolve()


def _combos(
    ctx: Ctx, params: Sequence[Parameter], product: bool, pnode: Node | None
) -> Iterable[tuple[int, ...]]:
    """The value indices of each run: the cartesian product, or the zipped lists."""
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
            node_line(pnode),
            "parameters",
            f"give {n_runs} runs, more than the limit of {MAX_RUNS}",
        )
    return combos


def _run_data(
    ctx: Ctx,
    base_data: dict,
    params: Sequence[Parameter],
    combo: Sequence[int],
    overrides: Sequence[tuple[str, Any]],
    derived: Sequence[Derived],
    where: str,
) -> dict:
    """The base scenario's data with the run's overrides and derived values applied."""
    data = copy.deepcopy(base_data)
    for p, i in zip(params, combo, strict=True):
        if p.key.startswith(VAR_PREFIX):
            continue
        try:
            apply_override(data, p.path, p.values[i])
        except ValueError as exc:
            raise ctx.error(p.line, p.key, str(exc)) from None
    env = {k[1:]: v for k, v in overrides if k.startswith(VAR_PREFIX)}
    for d in derived:
        try:
            apply_override(data, d.path, instantiate(d.template, env))
        except ValueError as exc:
            raise ctx.error(d.line, f"derived.{d.key}", f"{exc} {where}") from None
    return data


def _expand_runs(
    ctx: Ctx,
    params: Sequence[Parameter],
    derived: Sequence[Derived],
    combos: Iterable[tuple[int, ...]],
    pline: int,
    base_path: Path,
    outdir: Path,
    mode: str,
    aircraft_root: Path | None,
) -> list[RunSpec]:
    """Every run: its overrides, id, validated scenario, folder and fingerprint."""
    base_scn = load_scenario(base_path, aircraft_root=aircraft_root)
    base_ctx = Ctx(str(base_path))
    base_data = plain_data(base_ctx, compose_optional(base_ctx, base_scn.text), "")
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
        data = _run_data(ctx, base_data, params, combo, overrides, derived, f"(run {rid}: {shown})")
        run_text = dump_data(data)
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
            hit = derived_error(ctx, exc, derived, run)
            raise (hit or run_error(ctx, exc, params, combo, pline, run)) from None
        fingerprint = digest([mode, canonical(data)])[:16]
        runs.append(RunSpec(rid, index, overrides, scn, run_folder, mode, fingerprint))
    return runs


def parse_sweep(
    text: str,
    source: str = "<string>",
    base_dir: Path | None = None,
    *,
    output: str | os.PathLike | None = None,
    aircraft_root: Path | None = None,
    handlers: SweepHandlers | None = None,
) -> SweepSpec:
    """Validate sweep YAML `text` and expand it into runs; `ScenarioError` on any problem.

    `base_dir` is the folder the ``base:`` and ``output:`` paths are relative to (default: the
    current folder); neither may leave it (``base`` may also be anywhere in the project).
    `output` overrides the output folder (the command line's ``-o``; any path). The base
    scenario is loaded with `sim.scenario.load_scenario` (its errors name its own lines);
    each run's scenario is validated too, and an error there names the sweep file's line of
    the value that caused it and the run. ``mode:`` and ``figures:`` are looked up in
    `handlers` (default: `builtin_handlers`, the modes check, plan and run), which the
    returned spec keeps."""
    handlers = builtin_handlers() if handlers is None else handlers
    ctx = Ctx(source)
    folder = Path.cwd() if base_dir is None else Path(base_dir)
    node, top = _read_top(ctx, text)
    if "base" not in top:
        raise ctx.error(
            node_line(node), "base", "missing (the scenario file every run starts from)"
        )
    base_path = local_path(ctx, top["base"][1], "base", folder, project=True)
    mode, product, figures = _read_settings(ctx, top, handlers)
    outdir = _output_dir(ctx, top, folder, source, output)
    pnode = top.get("parameters", (None, None))[1]
    pline = node_line(top["parameters"][0]) if "parameters" in top else node_line(node)
    params = read_parameters(ctx, pnode, pline)
    derived = read_derived(ctx, top.get("derived", (None, None))[1], params)
    combos = _combos(ctx, params, product, pnode)
    runs = _expand_runs(ctx, params, derived, combos, pline, base_path, outdir, mode, aircraft_root)
    return SweepSpec(
        source=source,
        base_path=base_path,
        mode=mode,
        product=product,
        parameters=params,
        output_dir=outdir,
        figures=figures,
        runs=tuple(runs),
        handlers=handlers,
    )


def load_sweep(
    path: str | os.PathLike,
    *,
    output: str | os.PathLike | None = None,
    aircraft_root: Path | None = None,
    handlers: SweepHandlers | None = None,
) -> SweepSpec:
    """Read and validate the sweep file at `path` (see `parse_sweep`, also for `handlers`);
    the default output folder is ``runs/<sweep file stem>/`` next to it."""
    p = Path(path)
    text = read_sweep_text(p, str(path), "a sweep file")
    return parse_sweep(
        text,
        source=str(path),
        base_dir=p.parent,
        output=output,
        aircraft_root=aircraft_root,
        handlers=handlers,
    )
