"""Progress bars on a terminal: the project's one importer of tqdm.

`terminal_bar` gives a tqdm bar when standard error is a terminal and None otherwise, so that
a script, a pipe or CI sees no control characters; tqdm is imported only when a bar is made.
"""

from __future__ import annotations

import sys
from typing import Any


def terminal_bar(
    total: float, *, unit: str, desc: str | None = None, initial: int = 0, leave: bool = True
) -> Any | None:
    """A tqdm bar on standard error if it is a terminal, else None."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit=unit, desc=desc, leave=leave, file=sys.stderr)
