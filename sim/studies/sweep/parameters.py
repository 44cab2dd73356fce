"""A sweep file's parameters: each swept key with its values (a list, or a range
``{start, stop, step}`` with the stop included), the stable id of a run (a hash of its
overrides), and the sweep file's relative paths. No equation is implemented here.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from sim.paths import REPO_ROOT
from sim.scenario.strict_yaml import (
    TAG,
    Ctx,
    MappingNode,
    Node,
    ScalarNode,
    SequenceNode,
    describe,
    node_line,
    plain_data,
)
from sim.studies.sweep.keys import key_text, overlaps, parse_key
from sim.studies.sweep.model import MAX_RUNS, Parameter

__all__ = ["PROJECT_ROOT", "canonical", "digest", "local_path", "read_parameters", "run_id_of"]

PROJECT_ROOT = REPO_ROOT
_RANGE_KEYS = ("start", "stop", "step")


def canonical(value: Any) -> Any:
    """Values as the run id sees them: integral floats as ints, so 40 and 40.0 are one run."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, float) and value.is_integer() and abs(value) < 2**53:
        return int(value)
    if isinstance(value, dict):
        return {k: canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [canonical(v) for v in value]
    return value


def digest(obj: Any) -> str:
    """The SHA-256 (hex) of `obj` as canonical JSON (sorted keys, no spaces, ASCII)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode()).hexdigest()


def run_id_of(overrides: Iterable[tuple[str, Any]]) -> str:
    """The stable id of a run: 12 hex digits of the SHA-256 of its sorted, canonical overrides."""
    return digest(sorted([k, canonical(v)] for k, v in overrides))[:12]


def _range_values(ctx: Ctx, node: MappingNode, key: str) -> list[Any]:
    items: dict[str, Node] = {}
    for knode, vnode in node.value:
        k = knode.value if isinstance(knode, ScalarNode) else "?"
        if k not in _RANGE_KEYS:
            raise ctx.error(
                node_line(knode),
                f"parameters.{key}.{k}",
                "unknown key: a range has start, stop and step "
                "(to sweep over mappings, give a list of them)",
            )
        if k in items:
            raise ctx.error(node_line(knode), f"parameters.{key}.{k}", "duplicate key")
        items[k] = vnode
    nums: dict[str, float] = {}
    ints = True
    for k in _RANGE_KEYS:
        if k not in items:
            raise ctx.error(node_line(node), f"parameters.{key}.{k}", "missing (a range needs it)")
        v = items[k]
        val = plain_data(ctx, v, f"parameters.{key}.{k}")
        if isinstance(val, bool) or not isinstance(val, int | float) or not math.isfinite(val):
            raise ctx.error(
                node_line(v), f"parameters.{key}.{k}", f"expected a number, got {describe(v)}"
            )
        ints = ints and isinstance(val, int)
        nums[k] = float(val)
    start, stop, step = nums["start"], nums["stop"], nums["step"]
    sline = node_line(items["step"])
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
        raise ctx.error(
            node_line(node), f"parameters.{key}", f"gives {count} values (max {MAX_RUNS})"
        )
    if ints:
        a, d = int(start), int(step)
        return [a + i * d for i in range(count)]
    # start + i step, not a running sum (no accumulated rounding); 12 digits: 0.3, not 0.30..04
    return [float(f"{start + i * step:.12g}") for i in range(count)]


def read_parameters(ctx: Ctx, node: Node | None, line: int) -> tuple[Parameter, ...]:
    """`parameters:`, each key with its values and their lines; `line` is where to point when it is
    missing."""
    if node is None or (isinstance(node, ScalarNode) and node.tag == TAG + "null"):
        raise ctx.error(line, "parameters", "missing (a mapping from scenario keys to values)")
    if not isinstance(node, MappingNode) or not node.value:
        raise ctx.error(
            node_line(node),
            "parameters",
            f"must be a mapping from scenario keys to lists of values, got {describe(node)}",
        )
    params: list[Parameter] = []
    for knode, vnode in node.value:
        kline = node_line(knode)
        if not (isinstance(knode, ScalarNode) and knode.tag == TAG + "str"):
            raise ctx.error(kline, "parameters", "keys must be dotted scenario keys")
        try:
            path = parse_key(knode.value)
        except ValueError as exc:
            raise ctx.error(kline, f"parameters.{knode.value}", str(exc)) from None
        key = key_text(path)
        for p in params:
            if overlaps(p.path, path):
                what = "the same key as" if p.path == path else "overlaps"
                raise ctx.error(kline, key, f"{what} {p.key} (line {p.line})")
        if isinstance(vnode, SequenceNode):
            if not vnode.value:
                raise ctx.error(node_line(vnode), key, "an empty list of values")
            if len(vnode.value) > MAX_RUNS:
                raise ctx.error(node_line(vnode), key, f"more than {MAX_RUNS} values")
            values = [plain_data(ctx, v, f"{key}[{i}]") for i, v in enumerate(vnode.value)]
            lines = [node_line(v) for v in vnode.value]
        elif isinstance(vnode, MappingNode):
            values = _range_values(ctx, vnode, key)
            lines = [node_line(vnode)] * len(values)
        else:
            raise ctx.error(
                node_line(vnode),
                key,
                f"expected a list of values or a range {{start, stop, step}}, got "
                f"{describe(vnode)} (for one value write [{vnode.value}])",
            )
        params.append(Parameter(key, path, tuple(values), kline, tuple(lines)))
    return tuple(params)


def _inside(p: Path, folder: Path) -> bool:
    try:
        p.relative_to(folder)
        return True
    except ValueError:
        return False


def local_path(ctx: Ctx, node: Node, key: str, folder: Path, *, project: bool) -> Path:
    """The path `node` gives, resolved in `folder`; it must stay inside (or, with `project`, inside
    the project)."""
    value = plain_data(ctx, node, key)
    if not isinstance(value, str) or not value:
        raise ctx.error(node_line(node), key, f"expected a relative path, got {describe(node)}")
    p = Path(value)
    resolved = (folder / p).resolve()
    ok = _inside(resolved, folder.resolve()) or (project and _inside(resolved, PROJECT_ROOT))
    if p.is_absolute() or not ok:
        where = "the sweep file's folder" + (" or the project" if project else "")
        raise ctx.error(node_line(node), key, f"{value!r} is outside {where}")
    return resolved
