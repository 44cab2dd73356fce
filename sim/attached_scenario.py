"""The scenario `skysweep evaluate` evaluates a flight log against (issue 23).

An MCAP written by `skysweep fly` / `run` carries the scenario's text (attachment
`scenario.yaml`), the plan (`plan.json`) and, in its `skysweep` metadata record, the scenario's
sha256 (`scenario_sha256`) and the path it was loaded from (`scenario_path`, absolute).

- No `--scenario`: the attached scenario, parsed as if read from its recorded path (relative
  field, obstacle and terrain files are resolved next to it). A scenario that refers to files
  and has no recorded path is refused, naming the file it needs; a log without an attached
  scenario (an MCAP of another writer, a .tlog, .bin or .npz) is refused.
- `--scenario S`: S, unless the log records another scenario sha256: refused, naming both
  digests, unless `force`.

The attached plan is read as strictly as a plan.json file (`sim.log.plan_io.parse_plan_json`).
Every refusal is a one-line `UserError` (exit 2).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sim.errors import ScenarioError, UserError
from sim.log.load import log_file_problem
from sim.log.plan_io import parse_plan_json
from sim.pipeline import scenario_digest
from sim.scenario import Scenario, load_scenario, parse_scenario


@dataclass(frozen=True)
class Attached:
    """What a flight log carries of its scenario: the text, its sha256, the recorded path, the
    plan document (each None when absent)."""

    text: str | None = None
    sha256: str | None = None
    path: str | None = None
    plan_doc: dict[str, Any] | None = None


def read_attached(log_path: Path, strict: bool = False) -> Attached:
    """The scenario and plan attached to an MCAP flight log; an empty `Attached` for any other
    log, or for a missing or unreadable file (`load_flight_log` says why later), which
    `strict` refuses at once instead."""
    problem = log_file_problem(log_path) if strict else None
    if problem is not None:
        raise UserError(f"{log_path}: {problem}")
    if log_path.suffix.lower() != ".mcap" or not log_path.is_file():
        return Attached()
    from sim.log.mcap.reading import read_flight_mcap_info

    try:
        info = read_flight_mcap_info(log_path)
    except ValueError as e:
        if strict:
            raise UserError(str(e)) from None
        return Attached()
    raw_scn = info.attachments.get("scenario.yaml")
    raw_plan = info.attachments.get("plan.json")
    meta = info.metadata.get("skysweep", {})
    try:
        text = None if raw_scn is None else raw_scn.decode("utf-8")
        raw_text = None if raw_plan is None else raw_plan.decode("utf-8")
    except UnicodeDecodeError as e:
        raise UserError(f"{log_path}: an attachment cannot be read: {e}") from None
    # the plan is read as strictly as a plan.json file (sim.log.plan_strict)
    doc = None if raw_text is None else parse_plan_json(raw_text, f"{log_path}[plan.json]")
    sha = meta.get("scenario_sha256")
    if sha is None and text is not None:
        sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return Attached(text, sha, meta.get("scenario_path"), doc if isinstance(doc, dict) else None)


def attached_scenario(log_path: Path, att: Attached) -> Scenario:
    """The scenario attached to the log, loaded as if from its recorded path."""
    if att.text is None:
        raise UserError(
            f"{log_path}: the log carries no scenario (only MCAPs of skysweep fly/run do); "
            "give --scenario SCENARIO.yaml"
        )
    source = f"{log_path}[scenario.yaml]"
    base_dir = None
    if att.path:
        source, base_dir = att.path, Path(att.path).parent
    try:
        return parse_scenario(att.text, source=source, base_dir=base_dir)
    except ScenarioError as e:
        if base_dir is None and e.key is not None and e.key.endswith("file"):
            raise UserError(
                f"{e}; the log records no path of its scenario: give --scenario SCENARIO.yaml"
            ) from None
        raise


def evaluation_scenario(
    log_path: Path, scenario_path: str | None, force: bool = False
) -> tuple[Scenario, Attached]:
    """The scenario to evaluate `log_path` against (see the module docstring), and what the
    log carries."""
    att = read_attached(log_path, strict=scenario_path is None)
    if scenario_path is None:
        return attached_scenario(log_path, att), att
    scn = load_scenario(scenario_path)
    given = scenario_digest(scn)
    if att.sha256 is not None and att.sha256 != given and not force:
        raise UserError(
            f"{log_path}: flown with the scenario of sha256 {att.sha256}, but {scenario_path} "
            f"has sha256 {given}; give the scenario it was flown with, or --force"
        )
    return scn, att
