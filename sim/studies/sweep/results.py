"""The sweep's results files: ``results.jsonl`` (one JSON row a line, appended and fsynced as
each run finishes, so an interrupted sweep resumes) and ``results.csv`` (written at the end, in
the order of the expansion, one column per parameter and result key). No equation is
implemented here.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Sequence
from pathlib import Path
from reprlib import repr as short  # a long value cut short in a message
from typing import Any

from sim.atomic import atomic_open
from sim.errors import UserError
from sim.inputs import read_bounded
from sim.studies.sweep.model import RunSpec

__all__ = ["MAX_RESULTS_BYTES", "Journal", "flat_row", "read_results", "row_problem", "write_csv"]

MAX_RESULTS_BYTES = 1 << 30  # a GiB: a million rows of a kilobyte


class Journal:
    """``results.jsonl``: one JSON object a line, each appended with one write and fsynced."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def append(self, row: dict) -> None:
        """Append `row` as one JSON line, in one write, and fsync it."""
        data = (json.dumps(row, separators=(",", ":"), ensure_ascii=False) + "\n").encode()
        view = memoryview(data)
        while view:
            n = os.write(self.fd, view)
            view = view[n:]
        os.fsync(self.fd)

    def close(self) -> None:
        """Close the file."""
        os.close(self.fd)


def read_results(path: str | os.PathLike, *, repair: bool = False) -> list[dict]:
    """The rows of a ``results.jsonl`` (a later line of a run id replaces an earlier one).

    A torn last line (no newline: the sweep was killed while writing it) is ignored; with
    `repair` the file is also truncated to its last complete line, so appending goes on from
    there. A complete line that is not a result row (`row_problem`) is a `UserError` naming the
    file, the line and what is wrong; so is a file that is not a regular one, or over
    `MAX_RESULTS_BYTES` (`sim.inputs.read_bounded`: a FIFO there does not block)."""
    p = Path(path)
    if not p.exists():
        return []
    data = read_bounded(p, MAX_RESULTS_BYTES, "results.jsonl")
    end = data.rfind(b"\n") + 1
    rows: dict[str, dict] = {}
    for n, raw in enumerate(data[:end].split(b"\n")[:-1], start=1):
        if not raw.strip():
            continue
        try:
            row = json.loads(raw)
        except ValueError:
            row = None
        problem = row_problem(row)
        if problem:
            raise UserError(f"{p}:{n}: not a result row ({problem}); fix or delete the line")
        rows[row["run_id"]] = row
    if repair and end < len(data):
        with open(p, "r+b") as f:
            f.truncate(end)
            f.flush()
            os.fsync(f.fileno())
    return list(rows.values())


def row_problem(row: Any) -> str | None:
    """What keeps `row` (a line of ``results.jsonl``, read as JSON) from being a result row as
    `Journal` writes them, None for one: an object with a string `run_id`, a `status` "ok" or
    "failed", and, where present, a string `fingerprint` and `error` and an object `result`
    (what the run's work returned, its keys the CSV's columns)."""
    if not isinstance(row, dict):
        return "not a JSON object"
    if not isinstance(row.get("run_id"), str):
        return "run_id is not a string"
    if row.get("status") not in ("ok", "failed"):
        return f"status {short(row.get('status'))} is not ok or failed"
    for key in ("fingerprint", "error"):
        if row.get(key) is not None and not isinstance(row[key], str):
            return f"{key} {short(row[key])} is not a string"
    result = row.get("result")
    if result is not None and not isinstance(result, dict):
        return f"result {short(result)} is not an object"
    return None


def flat_row(run: RunSpec, row: dict) -> dict:
    """The CSV row of `run`: run_id, status, error, each parameter's value, then the work's
    result keys."""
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


def write_csv(path: Path, rows: Sequence[dict]) -> None:
    """Write `rows` as CSV (the union of their keys, in order of appearance) atomically to
    `path`."""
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
