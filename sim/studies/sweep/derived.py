"""Sweep variables and derived values (``docs/sweeps.md``).

A parameter whose key is ``$name`` is a variable: swept like any parameter (it is in the run
id and the CSV) but not a scenario key. ``derived:`` maps scenario keys to values computed per
run from the variables: inside a derived value, a string "=EXPR" is replaced by the number
EXPR gives (arithmetic on numbers and variables, see `evaluate`; parsed with `ast`, never
`eval`); "==text" is the literal string "=text". So the thesis's (000_1dbc527427ca7ccc.txt,
section 5.1) fields of constant area, side b = 250000 / a, are::

    parameters: {$a: {start: 500, stop: 101, step: -1}}
    derived: {area.polygon: [[0, 0], ["=a", 0], ["=a", "=250000 / a"], [0, "=250000 / a"]]}
"""

from __future__ import annotations

import ast
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from sim.scenario.strict_yaml import (
    TAG,
    Ctx,
    MappingNode,
    Node,
    ScalarNode,
    describe,
    node_line,
    plain_data,
)
from sim.studies.sweep.keys import VAR_PREFIX, key_text, overlaps, parse_key
from sim.studies.sweep.model import Parameter

__all__ = ["Derived", "compile_expression", "evaluate", "instantiate", "read_derived"]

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
# Bounded cost: an expression is at most MAX_EXPR_CHARS long and MAX_EXPR_NODES nodes (so it
# parses and evaluates in microseconds), a power is no tower (neither side holds a power) and
# its exponent at most MAX_EXPONENT, and every integer, given or computed, stays within
# MAX_INT in magnitude (a power of integers is refused before it is computed when its result
# would not: |a| ** b needs b log2 |a| bits).
MAX_EXPR_CHARS = 500
MAX_EXPR_NODES = 200
MAX_EXPONENT = 1024
MAX_INT = 2**63


def _power(a: Any, b: Any) -> Any:
    if abs(b) > MAX_EXPONENT:
        raise ValueError(f"the exponent {b:g} is larger than {MAX_EXPONENT}")
    if isinstance(a, int) and isinstance(b, int) and b > 0 and abs(a) > 1:
        if b * math.log2(abs(a)) > 63:
            raise ValueError(f"{a} ** {b} is an integer beyond 2**63")
    return a**b


_BINOPS: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.FloorDiv: lambda a, b: a // b,
    ast.Mod: lambda a, b: a % b,
    ast.Pow: _power,
}


def _bounded(value: Any) -> Any:
    """`value`, unless it is an integer beyond `MAX_INT` (ValueError)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_INT:
        raise ValueError("an integer beyond 2**63")
    return value


@dataclass(frozen=True)
class Derived:
    """One ``derived:`` entry: the scenario `key` (parsed `path`), its `template` (YAML data
    with "=EXPR" strings) and the sweep file's `line` of the value."""

    key: str
    path: tuple[str | int, ...]
    template: Any
    line: int


def compile_expression(expr: str, names: Iterable[str]) -> ast.Expression:
    """Parse EXPR; ValueError unless it is arithmetic (+ - * / // % **, unary -, parentheses)
    on numbers, the given variable names and the functions of `_FUNCS`, of bounded cost (the
    bounds above `_power`)."""
    if len(expr) > MAX_EXPR_CHARS:
        raise ValueError(f"an expression of {len(expr)} characters, more than {MAX_EXPR_CHARS}")
    try:
        tree = ast.parse(expr.strip(), mode="eval")
    except (SyntaxError, RecursionError, MemoryError):
        raise ValueError(f"{expr!r} is not an arithmetic expression") from None
    known = set(names)
    nodes = list(ast.walk(tree))
    if len(nodes) > MAX_EXPR_NODES:
        raise ValueError(f"{expr!r}: more than {MAX_EXPR_NODES} terms")
    for node in nodes:
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            inner = [*ast.walk(node.left), *ast.walk(node.right)]
            if any(isinstance(n, ast.BinOp) and isinstance(n.op, ast.Pow) for n in inner):
                raise ValueError(f"{expr!r}: a tower of powers (a ** b ** c) is not allowed")
        if isinstance(node, ast.Constant) and isinstance(node.value, int):
            if abs(node.value) > MAX_INT:
                raise ValueError(f"{expr!r}: the integer {node.value:.3g} is beyond 2**63")
    for node in nodes:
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


def evaluate(expr: str, env: dict[str, Any]) -> Any:
    """The value of the arithmetic expression EXPR with the variables of `env` (no eval)."""
    tree = compile_expression(expr, env)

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
            return _bounded(_BINOPS[type(node.op)](ev(node.left), ev(node.right)))
        assert isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
        return _bounded(_FUNCS[node.func.id](*(ev(a) for a in node.args)))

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


def instantiate(template: Any, env: dict[str, Any]) -> Any:
    """The template with every "=EXPR" string replaced by its value ("==x" -> "=x")."""
    if isinstance(template, dict):
        return {k: instantiate(v, env) for k, v in template.items()}
    if isinstance(template, list):
        return [instantiate(v, env) for v in template]
    if isinstance(template, str) and template.startswith(_EXPR_PREFIX):
        if template.startswith(2 * _EXPR_PREFIX):
            return template[1:]
        return evaluate(template[1:], env)
    return template


def read_derived(ctx: Ctx, node: Node | None, params: Sequence[Parameter]) -> tuple[Derived, ...]:
    """`derived:`: each scenario key with its template, every expression checked against the
    variables of `params`."""
    if node is None or (isinstance(node, ScalarNode) and node.tag == TAG + "null"):
        return ()
    if not isinstance(node, MappingNode):
        raise ctx.error(
            node_line(node),
            "derived",
            f"must be a mapping from scenario keys, got {describe(node)}",
        )
    names = [p.key[1:] for p in params if p.key.startswith(VAR_PREFIX)]
    out: list[Derived] = []
    for knode, vnode in node.value:
        kline = node_line(knode)
        if not (isinstance(knode, ScalarNode) and knode.tag == TAG + "str"):
            raise ctx.error(kline, "derived", "keys must be dotted scenario keys")
        try:
            path = parse_key(knode.value)
        except ValueError as exc:
            raise ctx.error(kline, f"derived.{knode.value}", str(exc)) from None
        key = key_text(path)
        if key.startswith(VAR_PREFIX):
            raise ctx.error(kline, f"derived.{key}", "a variable cannot be derived")
        for other in [*params, *out]:
            if overlaps(other.path, path):
                what = "the same key as" if other.path == path else "overlaps"
                raise ctx.error(kline, f"derived.{key}", f"{what} {other.key} (line {other.line})")
        template = plain_data(ctx, vnode, f"derived.{key}")
        for expr in _expressions(template):
            try:
                compile_expression(expr, names)
            except ValueError as exc:
                raise ctx.error(node_line(vnode), f"derived.{key}", str(exc)) from None
        out.append(Derived(key, path, template, node_line(vnode)))
    return tuple(out)
