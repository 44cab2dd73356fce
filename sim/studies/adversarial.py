"""The second adversarial round (issue 24), case tables and their run through the real CLI.

The case tables are shared with the tests (tests/sim/test_absurd_numbers_cli.py and
tests/sim/test_untrusted_plans.py assert the same messages): absurd but well-formed numbers
(`ABSURD_CASES`, each against `ABSURD_BASE`), tampered plans (`TAMPERED`, made by
`tampered_plan_text`). `run_second_round` runs every class as real ``python -m sim.cli``
processes in a temporary folder and gives one `ClassRow` per class: how many cases were tried,
how many were handled (the exit code expected, one line on stderr, no traceback, within
`CASE_LIMIT_S`), and how (the module that handles them); `sim.studies.reliability` writes the
table into reports/reliability.md. Signals are sent at pause points (`sim.testhooks`), not after
delays.

No paper or equation: this is the harness's own quality report.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from sim.paths import REPO_ROOT
from sim.testhooks import pause_env, release, wait_until_paused

__all__ = [
    "ABSURD_BASE",
    "ABSURD_CASES",
    "FIELD_FEATURE",
    "FROM_FILE_SCENARIO",
    "TAMPERED",
    "ClassRow",
    "run_second_round",
    "tampered_plan_text",
]

CASE_LIMIT_S = 10.0
ABSURD_BASE = """\
name: small
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
area:
  polygon: [[0, 0], [300, 0], [300, 300], [0, 300]]
coverage_altitude_m: 20
camera: {swath_m: 30}
planner: {direction: 0, runs: 1}
"""
_WIND = (
    "m/s is more than 65 % of the cruise airspeed 17 m/s (aircraft.cruise_airspeed_mps): the "
    "planner's turns in so strong a wind are not flyable"
)
# name -> (text replaced in ABSURD_BASE, replacement, "line: key: message" after the file name)
ABSURD_CASES: dict[str, tuple[str, str, str]] = {
    "radius_1e308": (
        "turn_radius_m: 40,",
        "turn_radius_m: 1e308,",
        "2: aircraft.turn_radius_m: must be at most 2000 m, got 1e+308 (a fixed-wing survey "
        "aircraft turns within 2 km)",
    ),
    "swath_1mm": (
        "swath_m: 30}",
        "swath_m: 0.001}",
        "6: camera.swath_m: must be at least 0.1 m, got 0.001 (a swath between 10 cm and 10 km)",
    ),
    "sample_step_1e-9": (
        "runs: 1}",
        "runs: 1, sample_step_m: 1.0e-9}",
        "7: planner.sample_step_m: must be at least 0.01 m, got 1e-09 (the planner samples "
        "between 1 cm and 50 m)",
    ),
    "raster_1mm": (
        "swath_m: 30}",
        "swath_m: 30}\nevaluation: {resolution_m: 0.001}",
        "7: evaluation.resolution_m: must be at least 0.01 m, got 0.001 (the coverage "
        "raster's cells are between 1 cm and 100 m)",
    ),
    "trigger_1us": (
        "swath_m: 30}",
        "swath_m: 30, trigger_interval_s: 1.0e-6}",
        "6: camera.trigger_interval_s: must be at least 0.05 s, got 1e-06 (a camera fires at "
        "most 20 times a second)",
    ),
    "runs_1e9": (
        "runs: 1}",
        "runs: 1000000000}",
        "7: planner.runs: must be at most 1000, got 1e+09 (each run is a full solve of the tour)",
    ),
    "penalty_k_1e308": (
        "runs: 1}",
        "runs: 1, penalty_k: 1e308}",
        "7: planner.penalty_k: must be at most 1e+06, got 1e+308 (an exchange rate beyond a "
        "million metres per metre left uncovered is no trade-off, and the costs lose their "
        "precision)",
    ),
    "wind_12": (
        "swath_m: 30}",
        "swath_m: 30}\nwind: {speed_mps: 12}",
        f"7: wind.speed_mps: 12 {_WIND}",
    ),
    "wind_16.99": (
        "swath_m: 30}",
        "swath_m: 30}\nwind: {speed_mps: 16.99}",
        f"7: wind.speed_mps: 16.99 {_WIND}",
    ),
    "planner_wind_12": (
        "runs: 1}",
        "runs: 1, wind: {speed_mps: 12}}",
        f"7: planner.wind.speed_mps: 12 {_WIND}",
    ),
    "run_in_1e308": (
        "runs: 1}",
        "runs: 1, run_in_m: 1e308}",
        "7: planner.run_in_m: must be at most 2000 m, got 1e+308 (a straight beyond 2 km "
        "before each pass is no run-in)",
    ),
    "clearance_1e308": (
        "swath_m: 30}",
        "swath_m: 30}\nclearance: {horizontal_m: 1e308}",
        "7: clearance.horizontal_m: must be at most 1000 m, got 1e+308 (a clearance beyond "
        "1 km leaves no field to cover)",
    ),
    "pull_up_1e308": (
        "max_dive_deg: 30}",
        "max_dive_deg: 30, pull_up_radius_m: 1e308}",
        "2: aircraft.pull_up_radius_m: must be at most 5000 m, got 1e+308 (a pull-up wider "
        "than 5 km never reaches its climb)",
    ),
    "headland_margin_1e308": (
        "runs: 1}",
        "runs: 1, headland_margin_m: 1e308}",
        "7: planner.headland_margin_m: must be at most 1000 m, got 1e+308 (a headland beyond "
        "1 km leaves no field to cover)",
    ),
    "altitude_1e308": (
        "coverage_altitude_m: 20",
        "coverage_altitude_m: 1e308",
        "5: coverage_altitude_m: must be at most 5000 m, got 1e+308 (a survey camera is flown "
        "below 5 km)",
    ),
    "airspeed_1e308": (
        "max_dive_deg: 30}",
        "max_dive_deg: 30, cruise_airspeed_mps: 1e308}",
        "2: aircraft.cruise_airspeed_mps: must be at most 100 m/s, got 1e+308 (a survey "
        "aircraft flies below 100 m/s)",
    ),
    "rate_1ghz": (
        "runs: 1}\n",
        "runs: 1}\nsim: {rate_hz: 1000000000}\n",
        "8: sim.rate_hz: must be at most 1000, got 1e+09 (JSBSim flies the aircraft at 120 Hz: "
        "the demo's flight takes 10 s at 1 kHz, weeks at 1 GHz)",
    ),
    "timeout_1e12": (
        "runs: 1}\n",
        "runs: 1}\nsim: {timeout_s: 1e12}\n",
        "8: sim.timeout_s: must be at most 86400 s, got 1e+12 (no survey flight lasts a day)",
    ),
}

# A scenario that reads its field from field.geojson (FIELD_FEATURE), so that a plan can go
# stale without its YAML changing.
FIELD_FEATURE = {
    "type": "Feature",
    "properties": {},
    "geometry": {
        "type": "Polygon",
        "coordinates": [
            [[14.4178, 50.0771], [14.4220, 50.0771], [14.4220, 50.0798], [14.4178, 50.0798]]
        ],
    },
}
FROM_FILE_SCENARIO = """\
name: from-file
aircraft: {model: x8, turn_radius_m: 40, max_climb_deg: 30, max_dive_deg: 30}
origin: {lat_deg: 50.0771, lon_deg: 14.4178}
area: {file: field.geojson}
coverage_altitude_m: 20
camera: {swath_m: 30}
planner: {direction: 0, runs: 1}
"""

# how -> the message after "<plan path>: " (tampered_plan_text)
TAMPERED: dict[str, str] = {
    "nan": "primitive 3: x0_m is NaN",
    "infinity_scalar": "cost_m is Infinity",
    "overflow_literal": "cost_m is Infinity",
    "unknown_kind": "primitive 2: kind 'teleport' is not one of cover, maneuver",
    "moved_10km": "primitive 4: starts 1e+04 m from the end of primitive 3 (more than 0.01 m: "
    "the track is not continuous)",
    "negative_length": "primitive 1: length_m -5 is outside [0, 1e+07]",
    "altitude_1e308": "altitude_profile.z_m[0]: 1e+308 m is outside +-20000 m",
    "index_float": "primitive 0: index 1.5 is not an integer >= -1",
    # the items besides the track (export's map drew the segments unchecked: exit 4)
    "segment_without_end": "segments[1].end: None is not [x, y, z] in m",
    "segment_a_number": "segments[0]: not an object with start and end",
    "segment_start_text": "segments[2].start: 'here' is not [x, y, z] in m",
    "segment_far_away": "segments[0].end: [2000000.0, 0.0, 20.0] m is more than 1e+06 m from "
    "the origin or outside +-20000 m",
    "segments_an_object": "segments: not a list of {start, end} objects",
    "wind_text": "wind_enu_mps: 'calm' is not [east, north] in m/s",
    "wind_1e6": "wind_enu_mps: 1e+06 m/s is more than 100 m/s",
    "closed_a_number": "closed: 1 is not true or false",
    "radius_text": "turn_radius_m: '40' is not a positive number",
    # a sharpness of 1e6 in a plan made in a wind: integrated a radian at a time, for hours
    "clothoid_1e6_in_wind": "primitive 0: a clothoid whose heading turns 5e+07 rad, more than "
    "the limit of 100 rad",
}


def tampered_plan_text(doc: dict, how: str) -> str:
    """plan.json text of plan document `doc` edited as `how` (a key of `TAMPERED`) says, as a
    careless script or hand would."""
    d = json.loads(json.dumps(doc))
    p = d["primitives"]
    if how == "nan":
        p[3][0] = float("nan")
    elif how == "infinity_scalar":
        d["cost_m"] = float("inf")
    elif how == "unknown_kind":
        p[2][5] = "teleport"
    elif how == "moved_10km":
        p[4][0] += 10_000.0
    elif how == "negative_length":
        p[1][3] = -5.0
    elif how == "altitude_1e308":
        d["altitude_profile"]["z_m"][0] = 1e308
    elif how == "index_float":
        p[0][6] = 1.5
    elif how == "segment_without_end":
        d["segments"][1].pop("end")
    elif how == "segment_a_number":
        d["segments"][0] = 7
    elif how == "segment_start_text":
        d["segments"][2]["start"] = "here"
    elif how == "segment_far_away":
        d["segments"][0]["end"] = [2e6, 0.0, 20.0]
    elif how == "segments_an_object":
        d["segments"] = {"start": [0, 0, 0]}
    elif how == "wind_text":
        d["wind_enu_mps"] = "calm"
    elif how == "wind_1e6":
        d["wind_enu_mps"] = [1e6, 0.0]
    elif how == "closed_a_number":
        d["closed"] = 1
    elif how == "radius_text":
        d["turn_radius_m"] = "40"
    elif how == "clothoid_1e6_in_wind":  # a continuous plan (8 items a primitive)
        d["wind_enu_mps"] = [3.0, 0.0]
        p[0][3], p[0][4], p[0][7] = 10.0, 0.0, 1e6  # a sweep of 1e6 x 10^2 / 2 rad
    text = json.dumps(d)
    if how == "overflow_literal":  # 1e999 reads as inf in Python's json
        text = text.replace('"cost_m": ', '"cost_m": 1e999, "x": ', 1)
    return text


@dataclass(frozen=True)
class ClassRow:
    """One class of cases: how many were tried and handled, how, and the first failure."""

    name: str
    tried: int
    handled: int
    how: str
    failure: str = ""


def _cli(args: list[str], env: dict[str, str] | None = None) -> tuple[int, str, float]:
    """(exit code, stderr, wall seconds) of a ``python -m sim.cli ARGS`` process."""
    t0 = time.monotonic()
    r = subprocess.run(
        [sys.executable, "-m", "sim.cli", *args],
        cwd=REPO_ROOT,
        env={**os.environ, "PYTHONPATH": str(REPO_ROOT), **(env or {})},
        capture_output=True,
        text=True,
        timeout=120,
    )
    return r.returncode, r.stderr, time.monotonic() - t0


def _handled(got: tuple[int, str, float], code: int, expected: str | None) -> str:
    """Why a case was not handled ("" when it was)."""
    rc, err, wall = got
    if rc != code:
        return f"exit {rc}, not {code}: {err.strip()[-160:]}"
    if err.count("\n") != 1 or "Traceback" in err:
        return f"not one line: {err[-160:]!r}"
    if expected is not None and err != expected:
        return f"said {err.strip()!r}"
    if wall > CASE_LIMIT_S:
        return f"took {wall:.1f} s"
    return ""


def _row(name: str, how: str, cases: list[Callable[[], str]]) -> ClassRow:
    problems = [p for p in (case() for case in cases) if p]
    return ClassRow(
        name, len(cases), len(cases) - len(problems), how, problems[0] if problems else ""
    )


def _absurd(d: Path) -> ClassRow:
    def case(name: str) -> Callable[[], str]:
        old, new, expected = ABSURD_CASES[name]
        path = d / f"{name}.yaml"
        path.write_text(ABSURD_BASE.replace(old, new, 1))
        msg = f"skysweep: error: {path}:{expected}\n"
        return lambda: _handled(_cli(["run", str(path), "-o", str(d / name), "-q"]), 2, msg)

    return _row(
        "absurd but well-formed numbers (1e308 radius, 1 mm swath, 1e-9 m step, 1 mm raster, "
        "1 us trigger, runs 1e9, penalty_k 1e308, wind 12 and 16.99 m/s, a 1 GHz simulation, a "
        "1e12 s timeout, ...), `skysweep run`",
        "physical ranges with their reasons at load time (`sim.scenario.bounds`)",
        [case(n) for n in sorted(ABSURD_CASES)],
    )


def _plans(d: Path) -> list[ClassRow]:
    scn = d / "s.yaml"
    field = FIELD_FEATURE
    (d / "field.geojson").write_text(json.dumps(field))
    scn.write_text(FROM_FILE_SCENARIO)
    out = d / "planned"
    if _cli(["plan", str(scn), "-o", str(out)])[0] != 0:
        return [ClassRow("tampered plans", 0, 0, "", "the scenario did not plan")]
    doc = json.loads((out / "plan.json").read_text())

    def tampered(how: str) -> Callable[[], str]:
        p = d / f"tampered-{how}.json"
        p.write_text(tampered_plan_text(doc, how))
        msg = f"skysweep: error: {p}: {TAMPERED[how]}\n"
        args = ["export", str(p), "--format", "geojson", "-o", str(d / f"{how}.geojson")]
        return lambda: _handled(_cli(args), 2, msg)

    def stale() -> str:
        moved = d / "moved"
        moved.mkdir()
        wider = json.loads(json.dumps(field))
        wider["geometry"]["coordinates"][0][1][0] = 14.4230
        (moved / "field.geojson").write_text(json.dumps(wider))
        (moved / "s.yaml").write_text(scn.read_text())
        args = ["export", str(out / "plan.json"), "--format", "geojson", "-o", str(d / "x.json"),
                "--scenario", str(moved / "s.yaml")]  # fmt: skip
        got = _cli(args)
        why = _handled(got, 2, None)
        return why or ("" if "field.geojson changed" in got[1] else f"said {got[1]!r}")

    return [
        _row(
            "tampered plan.json (NaN, Infinity, 1e999, unknown kind, a primitive moved 10 km, "
            "negative length, altitude 1e308, fractional index; segments without ends or far "
            "away, a wind of text or 1e6 m/s, `closed` a number, the radius text, a clothoid "
            "turning 5e7 rad in a wind), `skysweep export`",
            "strict reading of every plan read (`sim.log.plan_strict`, `sim.plan_trust`)",
            [tampered(h) for h in sorted(TAMPERED)],
        ),
        _row(
            "stale plan (its field file widened since), `skysweep export --scenario`",
            "provenance hash over every file read (`sim.scenario.provenance`)",
            [stale],
        ),
    ]


def _files(d: Path) -> ClassRow:
    fifo = d / "fifo.yaml"
    os.mkfifo(fifo)
    fifo_plan = d / "fifo.json"
    os.mkfifo(fifo_plan)
    cases = [
        lambda: _handled(_cli(["plan", str(fifo), "-o", str(d / "o1")]), 2, None),
        lambda: _handled(_cli(["plan", "/dev/zero", "-o", str(d / "o2")]), 2, None),
        lambda: _handled(
            _cli(["export", str(fifo_plan), "--format", "kml", "-o", str(d / "o.kml")]), 2, None
        ),
    ]
    folder = d / "reg"
    folder.mkdir()
    (folder / "a.yaml").write_text(ABSURD_BASE)
    for i, text in enumerate(["[]", '{"schema": "skysweep.baseline/1", "scenarios": {"a": 3}}']):
        base = d / f"baseline{i}.json"
        base.write_text(text)
        args = ["check", str(folder), "--baseline", str(base), "-o", str(d / f"c{i}"), "-q"]
        cases.append(lambda args=args: _handled(_cli(args), 2, None))
    # the results a sweep resumes from, and the metrics a run's figures are drawn with
    sweep = _two_run_sweep(d)
    (d / "text-result").mkdir()
    (d / "text-result" / "results.jsonl").write_text(
        '{"run_id": "a", "status": "ok", "result": "x"}\n'
    )
    (d / "fifo-results").mkdir()
    os.mkfifo(d / "fifo-results" / "results.jsonl")
    for name in ("text-result", "fifo-results"):
        args = ["sweep", str(sweep), "--workers", "0", "-q", "-o", str(d / name)]
        cases.append(lambda args=args: _handled(_cli(args), 2, None))
    run = d / "run"
    if _cli(["run", str(d / "base.yaml"), "-o", str(run), "-q"])[0] == 0:
        metrics = json.loads((run / "metrics.json").read_text())
        metrics["flown"] = 7
        (run / "metrics.json").write_text(json.dumps(metrics))
        cases.append(lambda: _handled(_cli(["figures", str(run)]), 2, None))
    else:
        cases.append(lambda: "the scenario did not run")
    return _row(
        "non-regular or malformed inputs (a FIFO scenario, /dev/zero, a FIFO plan.json, two "
        "malformed regression baselines, a FIFO results.jsonl and one whose row's result is "
        "text, a metrics.json whose flown table is a number)",
        "regular files of bounded size, read with the bound applied (`sim.inputs`); the "
        "baseline checked entry by entry (`sim.regression`), the rows of results.jsonl row by "
        "row (`sim.studies.sweep.results`), metrics.json's tables (`sim.cli_figures`)",
        cases,
    )


def _two_run_sweep(d: Path) -> Path:
    """A sweep file in `d` planning ABSURD_BASE (written beside it) with two seeds."""
    (d / "base.yaml").write_text(ABSURD_BASE)
    sweep = d / "sw.yaml"
    sweep.write_text("base: base.yaml\nmode: plan\nparameters:\n  seed: [1, 2]\n")
    return sweep


def _options(d: Path) -> ClassRow:
    sweep = _two_run_sweep(d)
    plan = d / "planned" / "plan.json"
    cases = [
        lambda: _handled(
            _cli(["sweep", str(sweep), "--workers", "100000", "-q", "-o", str(d / "w")]), 2, None
        )
    ]
    if _cli(["plan", str(d / "base.yaml"), "-o", str(plan.parent)])[0] == 0:
        args = ["export", str(plan), "--format", "plan", "-o", str(d / "m.plan"),
                "--fence-margin-m", "1e12"]  # fmt: skip
        cases.append(lambda: _handled(_cli(args), 2, None))
    else:
        cases.append(lambda: "the scenario did not plan")
    return _row(
        "absurd options: `sweep --workers 100000` (it forked a process for each), "
        "`export --fence-margin-m 1e12` (a geofence round the globe)",
        "each option held to its range before any work (`sim.studies.sweep.command`, "
        "`sim.mission_export`)",
        cases,
    )


def _sweeps(d: Path) -> ClassRow:
    (d / "base.yaml").write_text(ABSURD_BASE)
    tower = d / "tower.yaml"
    tower.write_text("base: base.yaml\nparameters:\n  $a: [9]\nderived:\n  seed: '=a**a**a**a'\n")
    levels = ["  notes.a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for prev, name in zip("abcdefg", "bcdefgh", strict=True):
        levels.append(f"  notes.{name}: &{name} [{', '.join(['*' + prev] * 9)}]")
    bomb = d / "bomb.yaml"
    bomb.write_text("base: base.yaml\nparameters:\n  seed: [1]\nderived:\n" + "\n".join(levels))
    return _row(
        "sweep files: a tower of powers (9 ** 9 ** 9 ** 9), a billion-laughs alias bomb",
        "bounded expressions and alias expansion (`sim.studies.sweep.derived`, "
        "`sim.scenario.strict_yaml.plain_data`)",
        [
            lambda: _handled(_cli(["sweep", str(tower), "-o", str(d / "t"), "-q"]), 2, None),
            lambda: _handled(_cli(["sweep", str(bomb), "-o", str(d / "b"), "-q"]), 2, None),
        ],
    )


def _signalled(d: Path, point: str, n: int, tag: str) -> str:
    """Why `plan` paused at `point` and sent `n` SIGTERMs did not exit 130 with one line."""
    pause = d / f"pause-{tag}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "sim.cli", "plan", str(REPO_ROOT / "scenarios" / "demo.yaml"),
         "-o", str(d / f"sig-{tag}")],
        cwd=REPO_ROOT, text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": str(REPO_ROOT), **pause_env(point, pause)},
    )  # fmt: skip
    wait_until_paused(proc, pause)
    for _ in range(n):
        proc.send_signal(signal.SIGTERM)
    release(pause)
    _, err = proc.communicate(timeout=120)
    return _handled((proc.returncode, err, 0.0), 130, "skysweep: interrupted\n")


def _signals(d: Path) -> ClassRow:
    return _row(
        "signals: a SIGTERM inside the import of the figures module (where matplotlib's "
        "import aborted the interpreter), a storm of 50 SIGTERMs",
        "handlers from the program's first line, deferred during imports, the rest ignored "
        "(`sim.interrupts`)",
        [
            lambda: _signalled(d, "import-figures", 1, "import"),
            lambda: _signalled(d, "planning", 50, "storm"),
        ],
    )


def run_second_round() -> list[ClassRow]:
    """Every class of the second round, run through the real CLI (module doc)."""
    with tempfile.TemporaryDirectory(prefix="skysweep-round2-") as tmp:
        d = Path(tmp)
        parts = [d / p for p in ("absurd", "plans", "files", "sweeps", "signals", "options")]
        for p in parts:
            p.mkdir()
        return [
            _absurd(parts[0]),
            *_plans(parts[1]),
            _files(parts[2]),
            _sweeps(parts[3]),
            _signals(parts[4]),
            _options(parts[5]),
        ]
