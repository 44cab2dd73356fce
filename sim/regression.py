"""CI regression of flown coverage: fly the regression scenarios and compare with a baseline.

A scenario regresses when its flown coverage falls by more than `COVERAGE_DROP_PP` percentage
points below the baseline, its cross-track RMS grows by more than `XTRACK_GROWTH` (relative),
its flight does not complete, or one of its `expect:` thresholds is missed. The baseline
(`reports/baseline.json`) changes only with `--update-baseline`, and then only that file is
written; review its diff.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

from sim.atomic import write_text
from sim.errors import UserError
from sim.inputs import read_bounded
from sim.pipeline import expect_failures, run_scenario
from sim.scenario import load_scenario

COVERAGE_DROP_PP = 0.5
XTRACK_GROWTH = 0.20
BASELINE_SCHEMA = "skysweep.baseline/1"


BASELINE_KEYS = ("flown_coverage", "xtrack_rms_m", "planned_coverage")
MAX_BASELINE_BYTES = 10_000_000


def read_baseline(path: Path) -> dict[str, dict[str, float]]:
    """The baseline's scenarios: name -> {`BASELINE_KEYS`: a finite number or null}; a file
    that is not such a document is a `UserError` naming the file and the entry."""
    if not path.exists():
        return {}
    try:
        doc = json.loads(
            read_bounded(path, MAX_BASELINE_BYTES, "baseline").decode("utf-8"),
            parse_constant=_refuse_constant,
        )
    except (UnicodeDecodeError, ValueError) as e:
        raise UserError(f"{path}: not a readable baseline ({e})") from None
    if not isinstance(doc, dict) or doc.get("schema") != BASELINE_SCHEMA:
        raise UserError(f"{path}: not a {BASELINE_SCHEMA} baseline")
    scenarios = doc.get("scenarios")
    if not isinstance(scenarios, dict):
        raise UserError(f"{path}: scenarios: not a mapping of scenario names")
    for name, entry in scenarios.items():
        if not isinstance(entry, dict):
            raise UserError(
                f"{path}: scenarios.{name}: not a mapping of {', '.join(BASELINE_KEYS)}"
            )
        for key, value in entry.items():
            if key not in BASELINE_KEYS:
                raise UserError(f"{path}: scenarios.{name}.{key}: unknown key")
            ok = value is None or (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
            )
            if not ok:
                raise UserError(
                    f"{path}: scenarios.{name}.{key}: {value!r} is not a finite number or null"
                )
    return scenarios


def _refuse_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


def compare(name: str, metrics: dict[str, Any], base: dict[str, float] | None) -> list[str]:
    """One line per way the run is worse than its baseline (empty: no regression)."""
    fl = metrics["flown"]
    out = []
    if fl["status"] != "completed":
        out.append(f"flight {fl['status']}: {fl['reason']}")
    if base is None:
        return out
    cov, cov0 = fl.get("coverage"), base.get("flown_coverage")
    if cov0 is not None and (cov is None or 100 * (cov0 - cov) > COVERAGE_DROP_PP):
        out.append(
            f"flown coverage {('-' if cov is None else f'{100 * cov:.2f} %')} fell more than "
            f"{COVERAGE_DROP_PP} pp below the baseline {100 * cov0:.2f} %"
        )
    x, x0 = fl.get("xtrack_rms_m"), base.get("xtrack_rms_m")
    if x0 is not None and x is not None and x > x0 * (1 + XTRACK_GROWTH):
        out.append(
            f"cross-track RMS {x:.3f} m grew more than {100 * XTRACK_GROWTH:.0f} % over the "
            f"baseline {x0:.3f} m"
        )
    return out


def check(
    folder: Path,
    *,
    baseline_path: Path,
    outdir: Path,
    update_baseline: bool = False,
    progress: bool = True,
) -> bool:
    """Run every `*.yaml` in `folder`; True when none regressed (or the baseline was updated)."""
    files = sorted(folder.glob("*.yaml"))
    if not files:
        raise UserError(f"{folder}: no scenario files (*.yaml)")
    scenarios = [load_scenario(f) for f in files]  # all validated before any flight
    baseline = read_baseline(baseline_path)
    new_base: dict[str, dict[str, float]] = {}
    ok = True
    for f, scn in zip(files, scenarios, strict=True):
        metrics = run_scenario(scn, outdir / f.stem, report=False, progress=progress)
        fl = metrics["flown"]
        new_base[f.stem] = {
            "flown_coverage": fl.get("coverage"),
            "xtrack_rms_m": fl.get("xtrack_rms_m"),
            "planned_coverage": metrics["planned"].get("coverage"),
        }
        problems = compare(f.stem, metrics, None if update_baseline else baseline.get(f.stem))
        problems += expect_failures(scn.expect, metrics)
        if not update_baseline and f.stem not in baseline:
            problems.append("no baseline entry (run with --update-baseline and review it)")
        cov = fl.get("coverage")
        line = (
            f"{f.stem}: {fl['status']}, flown coverage "
            f"{'-' if cov is None else f'{100 * cov:.2f} %'}, cross-track RMS "
            f"{fl['xtrack_rms_m']:.3f} m"
        )
        if problems:
            ok = False
            print(f"FAIL {line}", file=sys.stdout)
            for p in problems:
                print(f"     {p}", file=sys.stdout)
        else:
            print(f"ok   {line}", file=sys.stdout)
    if update_baseline:
        doc = {"schema": BASELINE_SCHEMA, "scenarios": new_base}
        write_text(baseline_path, json.dumps(doc, indent=2, sort_keys=True) + "\n")
        print(f"wrote {baseline_path}")
    return ok
