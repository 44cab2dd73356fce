"""Dotted scenario keys of a sweep file: ``obstacles[0].height_m`` parsed into a path, and a
value set at that path of a scenario's data. A key ``$name`` is a variable (`VAR_PREFIX`), not a
scenario key (see `sim.studies.sweep.derived`). No equation is implemented here.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Sequence
from typing import Any

from sim.studies.sweep.model import NAME

__all__ = ["VAR_PREFIX", "apply_override", "key_text", "overlaps", "parse_key"]

VAR_PREFIX = "$"


def parse_key(key: str) -> tuple[str | int, ...]:
    """``obstacles[0].height_m`` -> ('obstacles', 0, 'height_m'); ValueError if malformed.
    A variable ``$a`` (not a scenario key, see `derived`) -> ('$a',)."""
    if key.startswith(VAR_PREFIX):
        if not NAME.fullmatch(key[1:]):
            raise ValueError(f"{key!r}: a variable is $ and a plain name, e.g. $a")
        return (key,)
    out: list[str | int] = []
    for part in key.split("."):
        m = NAME.match(part)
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


def key_text(path: Sequence[str | int]) -> str:
    """The dotted text of a key path: ('obstacles', 0, 'height_m') -> obstacles[0].height_m."""
    s = ""
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else (f".{p}" if s else p)
    return s


def apply_override(data: dict, path: tuple[str | int, ...], value: Any) -> None:
    """Set `path` in `data` to `value`; missing mappings are created, list indices must exist.
    ValueError names the part of the key that does not fit the base."""
    cur: Any = data
    for i, part in enumerate(path):
        here = key_text(path[:i]) or "the top level"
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


def overlaps(a: tuple, b: tuple) -> bool:
    """True when one key path is the other or inside it."""
    n = min(len(a), len(b))
    return a[:n] == b[:n]
