"""What a plan was planned from: the scenario's text and every file it reads, by SHA-256.

No paper or equation: this is bookkeeping. A scenario reads more than its YAML: the field and
obstacle files (GeoJSON, KML), the terrain GeoTIFF and the aircraft model's limits.yaml. The
loader records each (`Scenario.inputs`: its name, as the scenario names it, and the SHA-256 of
its bytes, hashed when it is loaded); `inputs_record` is the plan.json block ``inputs``:
``{"sha256": H, "files": [{"path", "sha256"}, ...]}``, where H is the SHA-256 of the scenario
text's digest and every file's name and digest, one line each. A plan whose ``inputs.sha256``
is not the scenario's, or that has none (planned before plan.json kept it), is stale:
`stale_reason` says why, naming the files that changed.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim.inputs import read_bounded

__all__ = ["MAX_INPUT_BYTES", "file_sha256", "inputs_record", "stale_reason"]

MAX_INPUT_BYTES = 1_000_000_000  # the GeoTIFF's own limit is lower (sim.geo.geotiff)


def file_sha256(path: Path) -> str:
    """The SHA-256 of the regular file at `path` (read with `sim.inputs.read_bounded`)."""
    return hashlib.sha256(read_bounded(path, MAX_INPUT_BYTES, "input file")).hexdigest()


def inputs_record(text: str, inputs: tuple[tuple[str, str], ...]) -> dict[str, Any]:
    """The plan.json block ``inputs`` of a scenario of YAML `text` that reads `inputs`
    ((name, sha256) pairs, in the order read)."""
    lines = [f"scenario {hashlib.sha256(text.encode('utf-8')).hexdigest()}"]
    lines += [f"{name} {digest}" for name, digest in inputs]
    return {
        "sha256": hashlib.sha256("\n".join(lines).encode("utf-8")).hexdigest(),
        "files": [{"path": name, "sha256": digest} for name, digest in inputs],
    }


def stale_reason(doc: Mapping[str, Any], current: Mapping[str, Any]) -> str | None:
    """Why plan document `doc` was not planned from the inputs `current` (an `inputs_record`);
    None when it was."""
    rec = doc.get("inputs")
    if not isinstance(rec, Mapping) or "sha256" not in rec:
        return "it records no hash of the scenario's files (planned by an older skysweep)"
    if rec["sha256"] == current["sha256"]:
        return None
    old = {}
    if isinstance(rec.get("files"), list):
        old = {f.get("path"): f.get("sha256") for f in rec["files"] if isinstance(f, Mapping)}
    changed = [f["path"] for f in current["files"] if old.get(f["path"]) != f["sha256"]]
    if changed:
        return f"{', '.join(changed)} changed since it was planned"
    return "the scenario changed since it was planned"
