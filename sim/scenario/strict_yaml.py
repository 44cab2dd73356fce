"""The strict YAML layer of the loaders: YAML text -> node tree with lines -> checked values.

The one importer of PyYAML in ``sim/``. The scenario loader (`sim.scenario.load`), the aircraft
limits (`sim.scenario.limits`) and the sweep files (`sim.studies.sweep`) read through it. The
text is composed into a node tree with PyYAML's SafeLoader (no object construction), so every
value keeps its line; only scalars are converted, by the safe constructor. Every problem is a
`ScenarioError` whose one-line message names the file, the line, the key path and the problem
(``demo.yaml:12: area.polygn: unknown key (did you mean 'polygon'?)``): unknown keys (with the
closest known one, `difflib`), duplicate and non-string keys, wrong types, NaN/inf, numbers out
of range. YAML 1.1 reads an unquoted ``1e3`` as a string; here it is the number it looks like.

No equation is implemented here (the loaders' modules cite theirs).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from yaml import MappingNode, Node, ScalarNode, SequenceNode

from sim.errors import ScenarioError
from sim.inputs import InputFileError, read_bounded

__all__ = [
    "LOADER",
    "MAX_FILE_BYTES",
    "PLAIN_NUMBER",
    "REQUIRED",
    "TAG",
    "Ctx",
    "MappingNode",
    "Node",
    "ScalarNode",
    "SequenceNode",
    "StrictMap",
    "check_range",
    "compose",
    "compose_optional",
    "describe",
    "dump_data",
    "fmt_number",
    "is_null",
    "node_line",
    "plain_data",
    "read_number",
    "read_string",
    "read_text",
    "read_xy",
    "safe_dump",
    "safe_load",
]

MAX_FILE_BYTES = 5_000_000
_Dumper: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


# --------------------------------------------------------------------------------------------
# Node walking


# The default of a `StrictMap` reader that makes the key required.
REQUIRED: Any = object()
PLAIN_NUMBER = re.compile(r"[-+]?(\d[\d_]*(\.\d*)?|\.\d+)([eE][-+]?\d+)?")
_NON_FINITE_WORDS = {"nan", "inf", "infinity", "+inf", "-inf", "+infinity", "-infinity"}
TAG = "tag:yaml.org,2002:"
# libyaml's parser is about 20 times faster than the pure-Python one, gives the same node tree
# with the same marks, and is in the PyYAML wheels; fall back when PyYAML was built without it.
LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def fmt_number(x: float) -> str:
    """A number as the messages show it: 6 significant digits."""
    return f"{x:.6g}"


def node_line(node: Node) -> int:
    """The 1-based line a node starts on."""
    return node.start_mark.line + 1


class Ctx:
    """Where we are reading from, and the safe constructor for scalars."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.constructor = yaml.constructor.SafeConstructor()

    def error(self, line: int | None, key: str | None, problem: str) -> ScenarioError:
        """The `ScenarioError` for `problem` at `line` and `key` of this source."""
        return ScenarioError(problem, source=self.source, line=line, key=key)


def describe(node: Node) -> str:
    """What a node is, for messages: "a mapping", "the number 3", "the quoted string 'x'"."""
    if isinstance(node, MappingNode):
        return "a mapping"
    if isinstance(node, SequenceNode):
        return "a list"
    tag = node.tag.removeprefix(TAG)
    text = node.value if len(node.value) <= 40 else node.value[:37] + "..."
    if tag == "null":
        return "nothing (null)"
    if tag == "bool":
        return f"the boolean {text}"
    if tag in ("int", "float"):
        return f"the number {text}"
    if tag == "str":
        return f"the string {text!r}" if not node.style else f"the quoted string {text!r}"
    return f"{text!r} (YAML type {node.tag})"


def is_null(node: Node | None) -> bool:
    """True for an absent node and for YAML null."""
    return node is None or (isinstance(node, ScalarNode) and node.tag == TAG + "null")


def read_number(ctx: Ctx, node: Node, path: str, *, what: str = "a number") -> float:
    """A finite number from a scalar node (int or float; bools and quoted strings refused)."""
    line = node_line(node)
    if not isinstance(node, ScalarNode):
        raise ctx.error(line, path, f"expected {what}, got {describe(node)}")
    tag = node.tag.removeprefix(TAG)
    if tag in ("int", "float"):
        try:
            value = float(ctx.constructor.construct_object(node))
        except (yaml.YAMLError, ValueError, OverflowError) as exc:
            raise ctx.error(line, path, f"cannot read {node.value!r} as a number ({exc})") from None
    elif tag == "str" and not node.style and PLAIN_NUMBER.fullmatch(node.value):
        # YAML 1.1 reads 1e3 (no dot, no exponent sign) as a string; people mean a number.
        value = float(node.value.replace("_", ""))
    elif tag == "str" and not node.style and node.value.lower() in _NON_FINITE_WORDS:
        raise ctx.error(line, path, f"must be a finite number, got {node.value}")
    elif tag == "str" and node.style and PLAIN_NUMBER.fullmatch(node.value):
        raise ctx.error(
            line, path, f"expected {what}, got the quoted string {node.value!r} (remove the quotes)"
        )
    else:
        raise ctx.error(line, path, f"expected {what}, got {describe(node)}")
    if not math.isfinite(value):
        raise ctx.error(line, path, f"must be a finite number, got {node.value}")
    return value


def check_range(
    ctx: Ctx,
    line: int,
    path: str,
    value: float,
    *,
    unit: str = "",
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    limits: tuple[float | None, float | None, str] | None = None,
) -> None:
    """Raise the error of `value` at `line`/`path` unless it is > gt, >= ge, < lt and <= le
    (those given), and within `limits` (lowest, highest, the reason: `sim.scenario.bounds`),
    whose message ends with the reason."""
    u = f" {unit}" if unit else ""
    lo, hi, why = limits if limits is not None else (None, None, "")
    checks = (
        (gt, lambda b: value > b, "greater than", ""),
        (ge, lambda b: value >= b, "at least", ""),
        (lt, lambda b: value < b, "less than", ""),
        (le, lambda b: value <= b, "at most", ""),
        (lo, lambda b: value >= b, "at least", f" ({why})"),
        (hi, lambda b: value <= b, "at most", f" ({why})"),
    )
    for bound, ok, word, reason in checks:
        if bound is not None and not ok(bound):
            raise ctx.error(
                line,
                path,
                f"must be {word} {fmt_number(bound)}{u}, got {fmt_number(value)}{reason}",
            )


def read_xy(ctx: Ctx, node: Node, path: str) -> tuple[float, float]:
    """A point [x, y] in metres: a list of two finite numbers."""
    if not isinstance(node, SequenceNode) or len(node.value) != 2:
        got = describe(node)
        if isinstance(node, SequenceNode):
            got = f"a list of {len(node.value)}"
        raise ctx.error(node_line(node), path, f"expected a point [x, y] in metres, got {got}")
    x = read_number(ctx, node.value[0], f"{path}[0]")
    y = read_number(ctx, node.value[1], f"{path}[1]")
    return x, y


class StrictMap:
    """A mapping node with its key path; refuses unknown, duplicate and non-string keys."""

    def __init__(
        self,
        ctx: Ctx,
        node: Node | None,
        path: str,
        line: int,
        allowed: Sequence[str],
    ) -> None:
        self.ctx = ctx
        self.path = path
        self.line = line
        self.items: dict[str, tuple[Node, Node]] = {}
        if is_null(node):
            return
        assert node is not None
        if not isinstance(node, MappingNode):
            raise ctx.error(
                node_line(node), path or None, f"must be a mapping, got {describe(node)}"
            )
        for knode, vnode in node.value:
            kline = node_line(knode)
            if not isinstance(knode, ScalarNode) or knode.tag != TAG + "str":
                shown = knode.value if isinstance(knode, ScalarNode) else describe(knode)
                raise ctx.error(kline, self.sub(str(shown)), "keys must be plain names")
            key = knode.value
            if key in self.items:
                first = node_line(self.items[key][0])
                raise ctx.error(
                    kline, self.sub(key), f"duplicate key (first given at line {first})"
                )
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                hint = (
                    f"did you mean {close[0]!r}?"
                    if close
                    else "expected one of: " + ", ".join(allowed)
                )
                raise ctx.error(kline, self.sub(key), f"unknown key ({hint})")
            self.items[key] = (knode, vnode)

    def sub(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def node(self, key: str) -> Node | None:
        """The value node, or None when the key is absent or null (null means: the default)."""
        item = self.items.get(key)
        if item is None or is_null(item[1]):
            return None
        return item[1]

    def has(self, key: str) -> bool:
        return self.node(key) is not None

    def line_of(self, key: str) -> int:
        item = self.items.get(key)
        return (
            node_line(item[1]) if item is not None and not is_null(item[1]) else self.key_line(key)
        )

    def key_line(self, key: str) -> int:
        item = self.items.get(key)
        return node_line(item[0]) if item is not None else self.line

    def missing(self, key: str, why: str = "required") -> ScenarioError:
        return self.ctx.error(self.key_line(key), self.sub(key), f"missing ({why})")

    def number(
        self, key: str, default: Any = REQUIRED, *, unit: str = "", limits=None, **bounds: float
    ) -> float:
        node = self.node(key)
        if node is None:
            if default is REQUIRED:
                raise self.missing(key)
            return default
        value = read_number(self.ctx, node, self.sub(key))
        check_range(
            self.ctx, node_line(node), self.sub(key), value, unit=unit, limits=limits, **bounds
        )
        return value

    def integer(self, key: str, default: Any = REQUIRED, *, limits=None, **bounds: float) -> int:
        node = self.node(key)
        if node is None:
            if default is REQUIRED:
                raise self.missing(key)
            return default
        if not (isinstance(node, ScalarNode) and node.tag == TAG + "int"):
            raise self.ctx.error(
                node_line(node), self.sub(key), f"expected an integer, got {describe(node)}"
            )
        value = int(self.ctx.constructor.construct_object(node))
        check_range(self.ctx, node_line(node), self.sub(key), value, limits=limits, **bounds)
        return value

    def string(
        self, key: str, default: Any = REQUIRED, choices: Sequence[str] | None = None
    ) -> str:
        node = self.node(key)
        if node is None:
            if default is REQUIRED:
                raise self.missing(key)
            return default
        return read_string(self.ctx, node, self.sub(key), choices)

    def mapping(self, key: str, allowed: Sequence[str]) -> StrictMap:
        return StrictMap(self.ctx, self.node(key), self.sub(key), self.key_line(key), allowed)


def read_string(ctx: Ctx, node: Node, path: str, choices: Sequence[str] | None = None) -> str:
    """A string scalar (quote it, if YAML reads it as another type), one of `choices` if given."""
    if not (isinstance(node, ScalarNode) and node.tag == TAG + "str"):
        hint = " (quote it)" if isinstance(node, ScalarNode) else ""
        raise ctx.error(node_line(node), path, f"expected a string{hint}, got {describe(node)}")
    value = node.value
    if choices is not None and value not in choices:
        close = difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ctx.error(
            node_line(node), path, f"must be one of {', '.join(choices)}, got {value!r}{hint}"
        )
    return value


# --------------------------------------------------------------------------------------------
# Reading text


def read_text(path: Path, source: str) -> str:
    """The UTF-8 text of the regular file at `path` (at most `MAX_FILE_BYTES`, the bound applied
    while reading: `sim.inputs.read_bounded`; no NUL bytes; a BOM is dropped); errors name
    `source`."""
    try:
        data = read_bounded(path, MAX_FILE_BYTES, "scenario file")
    except InputFileError as exc:
        raise ScenarioError(exc.problem, source=source) from None
    nul = data.find(b"\x00")
    if nul >= 0:
        raise ScenarioError(
            "not a text file (it contains NUL bytes; binary?)",
            source=source,
            line=data.count(b"\n", 0, nul) + 1,
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(
            f"not UTF-8 text (byte 0x{data[exc.start]:02x}; binary?)",
            source=source,
            line=data.count(b"\n", 0, exc.start) + 1,
        ) from None


def compose(ctx: Ctx, text: str) -> Node:
    """The YAML node tree of a single document; errors become ScenarioError with the line."""
    loader = None
    try:
        loader = LOADER(text)
        node = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or "invalid YAML"
        if exc.context:
            cline = f" at line {exc.context_mark.line + 1}" if exc.context_mark else ""
            problem = f"{problem} ({exc.context}{cline})"
        raise ctx.error(line, None, f"YAML syntax error: {problem}") from None
    except yaml.reader.ReaderError as exc:
        if LOADER is yaml.SafeLoader:
            line = text.count("\n", 0, exc.position) + 1
        else:  # libyaml counts bytes of the UTF-8 text
            line = text.encode("utf-8", "surrogatepass").count(b"\n", 0, exc.position) + 1
        raise ctx.error(
            line, None, f"not a text file (unacceptable character #x{exc.character:04x})"
        ) from None
    except yaml.YAMLError as exc:
        raise ctx.error(None, None, f"YAML error: {exc}") from None
    finally:
        if loader is not None:
            loader.dispose()
    if node is None:
        raise ctx.error(1, None, "empty file: a scenario needs at least aircraft, area, camera")
    return node


# --------------------------------------------------------------------------------------------
# Plain data (the sweep files: `sim.studies.sweep`)


def compose_optional(ctx: Ctx, text: str) -> Node | None:
    """The node tree of a single document, None when it is empty. A syntax error is a
    `ScenarioError` with the line and the problem only (the sweep files' messages; `compose`
    adds the context and the scenario files' checks)."""
    loader = None
    try:
        loader = LOADER(text)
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


# The most values a plain-data tree may expand to, and the deepest it may nest: YAML aliases
# let a small file name a huge tree (a "billion laughs": 9 aliases of 9 aliases of ...), which
# expands only here, so the bounds apply while it expands.
MAX_PLAIN_VALUES = 200_000
MAX_PLAIN_DEPTH = 50


def plain_data(ctx: Ctx, node: Node, path: str) -> Any:
    """Plain data from a node: dict / list / str / int / float / bool / None, strictly.

    Duplicate or non-string keys, and types JSON does not have (dates, binary, sets), are
    errors. An unquoted 1e3 (a string in YAML 1.1) is the number it looks like. At most
    `MAX_PLAIN_VALUES` values, nested at most `MAX_PLAIN_DEPTH` deep (aliases included)."""
    return _plain(ctx, node, path, [MAX_PLAIN_VALUES], 0)


def _plain(ctx: Ctx, node: Node, path: str, budget: list[int], depth: int) -> Any:
    budget[0] -= 1
    if budget[0] < 0:
        raise ctx.error(
            node_line(node),
            path or None,
            f"expands to more than {MAX_PLAIN_VALUES} values (YAML aliases of aliases?)",
        )
    if depth > MAX_PLAIN_DEPTH:
        raise ctx.error(node_line(node), path or None, f"nested more than {MAX_PLAIN_DEPTH} deep")
    if isinstance(node, MappingNode):
        out: dict[str, Any] = {}
        lines: dict[str, int] = {}
        for knode, vnode in node.value:
            if not (isinstance(knode, ScalarNode) and knode.tag == TAG + "str"):
                raise ctx.error(node_line(knode), path or None, "keys must be plain names")
            key = knode.value
            sub = f"{path}.{key}" if path else key
            if key in out:
                raise ctx.error(
                    node_line(knode), sub, f"duplicate key (first at line {lines[key]})"
                )
            lines[key] = node_line(knode)
            out[key] = _plain(ctx, vnode, sub, budget, depth + 1)
        return out
    if isinstance(node, SequenceNode):
        items = enumerate(node.value)
        return [_plain(ctx, item, f"{path}[{i}]", budget, depth + 1) for i, item in items]
    tag = node.tag.removeprefix(TAG)
    if tag == "str":
        if not node.style and PLAIN_NUMBER.fullmatch(node.value):
            return float(node.value.replace("_", ""))
        return node.value
    if tag in ("null", "bool", "int", "float"):
        return ctx.constructor.construct_object(node)
    raise ctx.error(
        node_line(node),
        path or None,
        f"{node.value!r} is a YAML {tag}; quote it to make it a string",
    )


def dump_data(data: Any) -> str:
    """Plain data as YAML text: keys in their order, unicode as is, flow style for the leaves
    (what a sweep run's ``scenario.yaml`` holds)."""
    return yaml.dump(
        data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, default_flow_style=None
    )


def safe_load(text: str) -> Any:
    """`yaml.safe_load`: plain data from YAML text, without lines or the strict checks."""
    return yaml.safe_load(text)


def safe_dump(data: Any, **kwargs: Any) -> str:
    """`yaml.safe_dump` of plain data (keyword arguments as PyYAML's)."""
    return yaml.safe_dump(data, **kwargs)
