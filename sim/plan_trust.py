"""A plan read from a file, trusted only once checked: strictly read, planned from the
scenario's current inputs, and passing the independent check.

The three steps, in order, for every command that takes a plan.json (`fly` reusing the one in
its output folder, `export`, `evaluate` with the plan attached to an MCAP):

1. the strict reading of `sim.log.plan_io.read_plan_json` / `parse_plan_json` (finite numbers,
   known kinds, a continuous track, a monotone profile, sizes within bounds:
   `sim.log.plan_strict`);
2. provenance (`sim.scenario.provenance`): the plan's ``inputs.sha256`` must be the scenario's,
   the hash of its text and of every file it reads. `fly` plans again, with one note saying
   why, when the plan in its output folder is stale (`reusable_plan`); a plan the user names
   (`export --scenario`) is refused with exit 2 unless `--force` (`require_current`);
3. the independent check of `sim.evaluate.plan_check` against the scenario's limits and
   obstacles (`checked_trajectory`; not for the reference methods, whose sharp corners fail
   it by design, as in `sim.pipeline.make_plan`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from planner.curves.trajectory import Trajectory
from sim.errors import UserError
from sim.evaluate.plan_check import require_valid_trajectory
from sim.log.plan_io import read_plan_json, trajectory_from_dict
from sim.scenario import Scenario
from sim.scenario.provenance import stale_reason

__all__ = ["checked_trajectory", "require_current", "reusable_plan"]


def checked_trajectory(doc: dict[str, Any], scn: Scenario | None, where: str) -> Trajectory:
    """The trajectory of strictly read plan document `doc`, checked against `scn`'s limits and
    obstacles (step 3 of the module doc; only the strict reading without a scenario)."""
    try:
        traj = trajectory_from_dict(doc)
    except ValueError as e:
        raise UserError(f"{where}: {e}") from None
    if scn is not None and scn.mission.options.method == "thesis":
        turns = doc.get("turns", "dubins")
        require_valid_trajectory(scn.mission, traj, where, turns=str(turns))
    return traj


def require_current(doc: dict[str, Any], scn: Scenario, where: str, force: bool) -> None:
    """Refuse (`UserError`, exit 2) plan document `doc` when it was not planned from `scn`'s
    current inputs, unless `force`."""
    why = stale_reason(doc, scn.inputs_record)
    if why is not None and not force:
        raise UserError(
            f"{where}: not planned from {scn.path or scn.name} as it is now: {why} (plan it "
            "again, or pass --force to use it anyway)"
        )


def reusable_plan(path: Path, scn: Scenario) -> tuple[dict[str, Any], Trajectory] | None:
    """The plan at `path` (in `fly`'s output folder) and its checked trajectory when it was
    planned from `scn`'s current inputs; None, after one note on stdout saying why, when it is
    to be planned again (absent, unreadable as JSON, planned for mission mode, or stale). A
    current plan that fails the strict reading or the check is refused (`UserError`)."""
    if not path.exists():
        return None
    try:
        doc = read_plan_json(path)
    except UserError as e:
        if _current(path, scn):
            raise
        print(f"note: planning again: {e}")
        return None
    why = "it was planned for mission mode" if doc.get("mode") == "mission" else None
    why = why or stale_reason(doc, scn.inputs_record)
    if why is not None:
        print(f"note: planning again: {path} is stale ({why})")
        return None
    return doc, checked_trajectory(doc, scn, str(path))


def _current(path: Path, scn: Scenario) -> bool:
    """Whether the (malformed) plan at `path` records the scenario's current inputs hash: then
    it is refused rather than planned over (it was edited, or damaged, since it was planned)."""
    try:
        if not path.is_file():
            return False
        with path.open("rb") as f:
            text = f.read(4096).decode("utf-8", "replace")
    except OSError:
        return False
    return scn.inputs_record["sha256"] in text
