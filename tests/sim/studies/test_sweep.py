"""Tests of the sweep engine (sim.studies.sweep): expansion, strict errors with lines, executors
giving
the same rows, failed runs recorded, interrupt and resume giving the same results.csv."""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from sim.errors import ScenarioError, UserError
from sim.studies.sweep import (
    RunSpec,
    builtin_handlers,
    check_work,
    load_sweep,
    main_sweep,
    parse_sweep,
    read_results,
    run_id_of,
    run_sweep,
)

REPO = Path(__file__).resolve().parents[3]

BASE = """\
name: square
aircraft:
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [300, 0], [300, 300], [0, 300]]
coverage_altitude_m: 20
camera:
  swath_m: 30
obstacles:
  - polygon: [[0, -50], [300, -50], [300, -10], [0, -10]]
    height_m: 10
  - polygon: [[0, 310], [300, 310], [300, 350], [0, 350]]
    height_m: 15
"""

SWEEP = """\
base: base.yaml
mode: check
parameters:
  aircraft.turn_radius_m: {start: 40, stop: 60, step: 10}
  camera.swath_m: [20, 30]
"""


def _write(folder: Path, sweep: str, base: str = BASE, name: str = "s.yaml") -> Path:
    (folder / "base.yaml").write_text(base)
    (folder / name).write_text(sweep)
    return folder / name


def _spec(folder: Path, out: str):
    """SWEEP with its base in `folder`, output to folder / out."""
    (folder / "base.yaml").write_text(BASE)
    return parse_sweep(SWEEP, "s.yaml", folder, output=folder / out)


def _err(tmp_path: Path, sweep: str, base: str = BASE) -> ScenarioError:
    with pytest.raises(ScenarioError) as ei:
        load_sweep(_write(tmp_path, sweep, base))
    msg = str(ei.value)
    assert "\n" not in msg
    return ei.value


# Work functions at the top level: process pools pickle them by reference.


def work_fail_at_50(run: RunSpec) -> dict:
    if run.scenario.mission.airframe.turn_radius_m == 50:
        raise ValueError("no 50 m\nturns today")
    return check_work(run)


def work_interrupt_at_2(run: RunSpec) -> dict:
    if run.index == 2:
        raise KeyboardInterrupt
    return check_work(run)


def work_returns_a_list(run: RunSpec) -> list:
    return [run.index]


def work_writes_file(run: RunSpec) -> dict:
    (run.folder / "out.txt").write_text(run.run_id)
    return {"files": sorted(p.name for p in run.folder.iterdir())}


# --------------------------------------------------------------------------------------------
# Expansion


def test_product_of_a_range_and_a_list(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, SWEEP))
    got = [tuple(v for _, v in r.overrides) for r in spec.runs]
    assert got == [(40, 20), (40, 30), (50, 20), (50, 30), (60, 20), (60, 30)]
    assert [r.index for r in spec.runs] == list(range(6))
    for r, (radius, swath) in zip(spec.runs, got, strict=True):
        assert r.scenario.mission.airframe.turn_radius_m == radius
        assert r.scenario.mission.swath_m == swath
        assert r.scenario.name == "square"
        assert r.folder == tmp_path / "runs" / "s" / "runs" / r.run_id
        assert r.scenario.path == r.folder / "scenario.yaml"
    assert spec.output_dir == tmp_path / "runs" / "s"
    assert len({r.run_id for r in spec.runs}) == 6


def test_zip_float_range_and_list_indices(tmp_path: Path) -> None:
    sweep = """\
base: base.yaml
mode: check
product: false
parameters:
  camera.side_overlap: {start: 0.1, stop: 0.3, step: 0.1}
  obstacles[1].height_m: [20, 1e2, 300]
  planner.home: [[-50, -50], [-60, -60], [-70, -70]]
"""
    spec = load_sweep(_write(tmp_path, sweep))
    assert [r.override("camera.side_overlap") for r in spec.runs] == [0.1, 0.2, 0.3]
    hs = [r.scenario.mission.obstacles[1].height_m for r in spec.runs]
    assert hs == [20.0, 100.0, 300.0]
    assert all(r.scenario.mission.obstacles[0].height_m == 10.0 for r in spec.runs)
    assert spec.runs[2].scenario.mission.options.home_xy == (-70.0, -70.0)  # planner: created
    assert spec.runs[0].scenario.camera.side_overlap == pytest.approx(0.1)


def test_whole_values_and_integer_range_down(tmp_path: Path) -> None:
    sweep = """\
base: base.yaml
mode: check
parameters:
  area.polygon:
    - [[0, 0], [300, 0], [300, 300], [0, 300]]
    - [[0, 0], [400, 0], [400, 200]]
  obstacles[0]: [{polygon: [[0, -90], [300, -90], [300, -60]], height_m: 7}]
  seed: {start: 3, stop: 1, step: -2}
"""
    spec = load_sweep(_write(tmp_path, sweep))
    assert len(spec.runs) == 4
    assert [r.scenario.seed for r in spec.runs] == [3, 1, 3, 1]
    assert len(spec.runs[2].scenario.mission.field_xy) == 3
    assert spec.runs[0].scenario.mission.obstacles[0].height_m == 7.0
    assert isinstance(spec.runs[0].override("seed"), int)


def test_run_id_is_a_hash_of_the_overrides_only() -> None:
    a = run_id_of([("aircraft.turn_radius_m", 40), ("camera.swath_m", 20.5)])
    assert a == run_id_of([("camera.swath_m", 20.5), ("aircraft.turn_radius_m", 40.0)])
    assert a != run_id_of([("aircraft.turn_radius_m", 41), ("camera.swath_m", 20.5)])
    assert len(a) == 12 and int(a, 16) >= 0


@pytest.mark.parametrize(
    ("sweep", "line", "needle"),
    [
        # a misspelt scenario key: the sweep file's line of the key
        (
            "base: base.yaml\nparameters:\n  camera.swath_m: [20]\n  aircraft.turn_radiu_m: [40]\n",
            4,
            "aircraft.turn_radiu_m: unknown key (did you mean 'turn_radius_m'?) (run ",
        ),
        # a bad value: the line of that value, and the run
        (
            "base: base.yaml\nparameters:\n  aircraft.turn_radius_m:\n    - 40\n    - -5\n",
            5,
            "aircraft.turn_radius_m: must be greater than 0 m, got -5 (run ",
        ),
        # an error in a key the parameter contains
        (
            "base: base.yaml\nparameters:\n  obstacles[0]: [{polygon: [[0, 0], [1, 1]]}]\n",
            3,
            "obstacles[0]: obstacles[0].",
        ),
        # an error in another key whose message names the parameter (swath wider than the
        # field): the parameter's line; the generated YAML's line numbers are dropped
        (
            "base: base.yaml\nparameters:\n  area.polygon: [[[0, 0], [20, 0], [20, 20]]]\n",
            3,
            "area.polygon: camera.swath_m: the swath 30 m is wider than the field's minimum "
            "width 14.1421 m (area.polygon) (run ",
        ),
        ("base: base.yaml\nparameters:\n  obstacles[5].height_m: [3]\n", 3, "has 2 items"),
        ("base: base.yaml\nparameters:\n  name.x: [3]\n", 3, "name is not a mapping"),
        ("base: base.yaml\nparamters:\n  seed: [1]\n", 2, "did you mean 'parameters'?"),
        ("base: base.yaml\nparameters:\n  seed: 1\n", 3, "for one value write [1]"),
        ("base: base.yaml\nparameters:\n  seed: []\n", 3, "empty list"),
        ("base: base.yaml\nparameters:\n  seed: {start: 1, stop: 5, step: 0}\n", 3, "not be 0"),
        ("base: base.yaml\nparameters:\n  seed: {start: 1, stop: 5, step: -1}\n", 3, "wrong way"),
        ("base: base.yaml\nparameters:\n  seed: {start: 1, stop: 5}\n", 3, "seed.step: missing"),
        ("base: base.yaml\nparameters:\n  coverage_altitude_m: [20, 20.0]\n", 3, "repeats run 1"),
        ("base: base.yaml\nparameters:\n  seed: [1]\n  seed: [2]\n", 4, "the same key as seed"),
        ("base: base.yaml\nparameters:\n  area: [{}]\n  area.polygon: [1]\n", 4, "overlaps area"),
        ("base: base.yaml\nparameters:\n  a..b: [1]\n", 3, "must start with a name"),
        ("base: base.yaml\nparameters:\n  seed: [2024-01-01]\n", 3, "quote it"),
        ("base: base.yaml\nmode: fly\nparameters:\n  seed: [1]\n", 2, "unknown mode 'fly'"),
        ("base: ../../x.yaml\nparameters:\n  seed: [1]\n", 1, "outside the sweep file's folder"),
        ("base: base.yaml\noutput: ../out\nparameters:\n  seed: [1]\n", 2, "outside"),
        ("base: base.yaml\nproduct: yes please\nparameters:\n  seed: [1]\n", 2, "true or false"),
        (
            "base: base.yaml\nproduct: false\nparameters:\n  seed: [1, 2]\n  camera.swath_m: [9]\n",
            5,
            "has 1 values but seed has 2",
        ),
    ],
)
def test_bad_sweeps_name_their_line(tmp_path: Path, sweep: str, line: int, needle: str) -> None:
    err = _err(tmp_path, sweep)
    assert err.line == line, str(err)
    assert needle in str(err), str(err)
    assert str(err).startswith(f"{tmp_path / 's.yaml'}:{line}: ")


def test_an_error_naming_no_parameter_goes_to_the_parameters_line(tmp_path: Path) -> None:
    from sim.scenario.strict_yaml import Ctx
    from sim.studies.sweep.run_errors import run_error

    spec = load_sweep(_write(tmp_path, SWEEP))
    exc = ScenarioError("something at line 7 is off", source="x", line=7, key="wind.speed_mps")
    err = run_error(Ctx("s.yaml"), exc, spec.parameters, (1, 0), 3, "(run r)")
    assert str(err) == "s.yaml:3: parameters: wind.speed_mps: something is off (run r)"


def test_a_bad_base_names_its_own_file_and_line(tmp_path: Path) -> None:
    err = _err(tmp_path, SWEEP, BASE.replace("swath_m: 30", "swath_m: -3"))
    assert err.source == str(tmp_path / "base.yaml") and err.line == 10


# --------------------------------------------------------------------------------------------
# Executors, results, resume


def _csv(res) -> bytes:
    return res.csv_path.read_bytes()


def test_one_and_two_workers_and_in_process_give_the_same_results(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, SWEEP))
    results = []
    for workers in (0, 1, 2):
        res = run_sweep(_spec(tmp_path, f"w{workers}"), workers=workers)
        assert (res.n_runs, res.n_ran, res.n_skipped, res.n_failed) == (6, 6, 0, 0)
        results.append(res)
    assert _csv(results[0]) == _csv(results[1]) == _csv(results[2])
    rows = results[2].rows
    assert [r["run_id"] for r in rows] == [r.run_id for r in spec.runs]
    assert rows[3]["aircraft.turn_radius_m"] == 50 and rows[3]["camera.swath_m"] == 30
    assert rows[3]["turn_radius_m"] == 50.0 and rows[3]["field_area_m2"] == 90000.0
    head = _csv(results[0]).decode().splitlines()[0]
    assert head == (
        "run_id,status,error,aircraft.turn_radius_m,camera.swath_m,field_area_m2,swath_m,"
        "turn_radius_m,coverage_alt_m,n_obstacles,max_obstacle_height_m"
    )
    # each run's scenario is saved in its folder
    run = spec.runs[0]
    saved = (tmp_path / "w2" / "runs" / run.run_id / "scenario.yaml").read_text()
    assert saved == run.scenario.text and "turn_radius_m: 40" in saved


def test_dask_local_cluster_gives_the_same_results(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    ref = run_sweep(_spec(tmp_path, "ref"), workers=0)
    spec = _spec(tmp_path, "dask")
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        res = run_sweep(spec, executor=client.get_executor(pure=False), progress=False)
        pids = {json.loads(line)["pid"] for line in res.jsonl_path.read_text().splitlines()}
    assert _csv(res) == _csv(ref)
    assert res.n_ran == 6 and os.getpid() not in pids


def test_a_failing_run_is_a_row_not_the_end(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, SWEEP))
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as ex:
        res = run_sweep(spec, work_fail_at_50, ex, progress=False)
    assert res.n_failed == 2 and res.n_ran == 6
    failed = [r for r in res.rows if r["status"] == "failed"]
    assert [r["aircraft.turn_radius_m"] for r in failed] == [50, 50]
    assert failed[0]["error"] == "ValueError: no 50 m turns today"
    assert "field_area_m2" not in failed[0]
    lines = [json.loads(x) for x in res.jsonl_path.read_text().splitlines()]
    assert any("Traceback" in r.get("traceback", "") for r in lines)
    # a rerun keeps the failed rows; retry_failed reruns just those
    again = run_sweep(spec, work_fail_at_50, workers=0, progress=False)
    assert (again.n_ran, again.n_skipped) == (0, 6)
    retry = run_sweep(spec, check_work, workers=0, progress=False, retry_failed=True)
    assert (retry.n_ran, retry.n_failed) == (2, 0)


def test_work_folder_and_non_dict_results(tmp_path: Path) -> None:
    spec = load_sweep(_write(tmp_path, SWEEP))
    res = run_sweep(spec, work_writes_file, workers=0, progress=False)
    assert res.rows[0]["files"] == ["out.txt", "scenario.yaml"]
    assert (spec.runs[0].folder / "out.txt").read_text() == spec.runs[0].run_id
    bad = run_sweep(
        _spec(tmp_path, "b"),
        work_returns_a_list,  # type: ignore[arg-type]
        workers=0,
        progress=False,
    )
    assert bad.n_failed == 6
    assert bad.rows[0]["error"] == "TypeError: work function returned list, not a dict"


def _uninterrupted(tmp_path: Path) -> bytes:
    res = run_sweep(_spec(tmp_path, "ref"), workers=0)
    return _csv(res)


def test_interrupt_by_callback_then_resume_gives_the_same_csv(tmp_path: Path) -> None:
    ref = _uninterrupted(tmp_path)
    spec = _spec(tmp_path, "out")
    seen: list[dict] = []

    def stop_after_3(row: dict) -> None:
        seen.append(row)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, workers=2, progress=False, on_row=stop_after_3)
    saved = read_results(spec.output_dir / "results.jsonl")
    assert len(saved) == 3 and {r["run_id"] for r in saved} == {r["run_id"] for r in seen}
    assert not (spec.output_dir / "results.csv").exists()
    res = run_sweep(spec, workers=2, progress=False)
    assert (res.n_skipped, res.n_ran) == (3, 3)
    assert _csv(res) == ref


@pytest.mark.parametrize("where", ["in_process", "pool"])
def test_interrupt_in_work_then_resume_gives_the_same_csv(tmp_path: Path, where: str) -> None:
    ref = _uninterrupted(tmp_path)
    spec = _spec(tmp_path, "out")
    with pytest.raises(KeyboardInterrupt):
        if where == "pool":
            ctx = multiprocessing.get_context("fork")
            with cf.ProcessPoolExecutor(1, mp_context=ctx) as ex:
                run_sweep(spec, work_interrupt_at_2, ex, progress=False, max_in_flight=1)
        else:
            run_sweep(spec, work_interrupt_at_2, workers=0, progress=False)
    saved = read_results(spec.output_dir / "results.jsonl")
    assert [r["run_id"] for r in saved] == [r.run_id for r in spec.runs[:2]]
    res = run_sweep(spec, workers=0, progress=False)
    assert (res.n_skipped, res.n_ran) == (2, 4)
    assert _csv(res) == ref


def test_a_torn_last_line_is_ignored_and_rewritten(tmp_path: Path) -> None:
    ref = _uninterrupted(tmp_path)
    spec = _spec(tmp_path, "out")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, work_interrupt_at_2, workers=0, progress=False)
    jsonl = spec.output_dir / "results.jsonl"
    good = jsonl.read_bytes()
    with open(jsonl, "ab") as f:
        f.write(b'{"run_id": "' + spec.runs[2].run_id.encode() + b'", "stat')
    assert len(read_results(jsonl)) == 2
    res = run_sweep(spec, workers=0, progress=False)
    assert _csv(res) == ref
    text = jsonl.read_bytes()
    assert text.startswith(good) and text.endswith(b"\n")
    assert [json.loads(x)["status"] for x in text.splitlines()] == ["ok"] * 6
    # a broken line that is not the last is not silently dropped
    jsonl.write_bytes(b"garbage\n" + text)
    with pytest.raises(Exception, match=r"results.jsonl:1: not a result row"):
        run_sweep(spec, workers=0, progress=False)


# lines of results.jsonl that are JSON but not result rows: a sweep resuming from one used its
# `result` as the CSV row's columns (an internal error for a string or a number)
BAD_ROWS = {
    "a list": ([1, 2], "not a JSON object"),
    "no status": ({"run_id": "a"}, "status None is not ok or failed"),
    "result text": ({"run_id": "a", "status": "ok", "result": "x"}, "result 'x' is not an object"),
    "result number": ({"run_id": "a", "status": "ok", "result": 1e308}, "result 1e+308 is not"),
    "fingerprint number": (
        {"run_id": "a", "status": "ok", "fingerprint": -1},
        "fingerprint -1 is not a string",
    ),
    "error object": ({"run_id": "a", "status": "failed", "error": {}}, "error {} is not a string"),
}


@pytest.mark.parametrize("name", sorted(BAD_ROWS))
def test_a_results_line_that_is_not_a_result_row_is_named(tmp_path: Path, name: str) -> None:
    row, problem = BAD_ROWS[name]
    jsonl = tmp_path / "results.jsonl"
    good = {"run_id": "b", "status": "ok", "fingerprint": "f", "error": "", "result": {"x": 1}}
    jsonl.write_text(json.dumps(good) + "\n" + json.dumps(row) + "\n")
    with pytest.raises(UserError) as e:
        read_results(jsonl)
    assert str(e.value).startswith(f"{jsonl}:2: not a result row ({problem}")
    assert str(e.value).endswith("; fix or delete the line")
    jsonl.write_text(json.dumps(good) + "\n")
    assert read_results(jsonl) == [good]


@pytest.mark.parametrize("seed", range(3))
def test_random_edits_of_results_jsonl_resume_or_are_refused_naming_the_line(
    tmp_path: Path, seed: int
) -> None:
    """A finished sweep's results.jsonl with one or two items of its rows replaced by odd
    values, resumed: the sweep runs again what it must (exit 0's outcome) or refuses the file
    with a UserError naming its line, never another exception (a text `result` was exit 4)."""
    spec = _spec(tmp_path, "out")
    run_sweep(spec, workers=0, progress=False)
    jsonl = spec.output_dir / "results.jsonl"
    rows = [json.loads(line) for line in jsonl.read_text().splitlines()]
    rng = random.Random(seed)
    odd = (None, True, -1, 1e308, "x", "", [], {}, [1], {"a": 1}, "ok", "failed")
    keys = ("run_id", "fingerprint", "status", "error", "result", "elapsed_s", "host", "pid")
    refused = 0
    for _ in range(25):
        edited = [dict(r) for r in rows]
        for _ in range(rng.choice((1, 2))):
            row = rng.choice(edited)
            key = rng.choice(keys)
            if rng.random() < 0.2:
                row.pop(key, None)
            elif key == "result" and rng.random() < 0.5 and isinstance(row.get("result"), dict):
                row["result"] = {**row["result"], "swath_m": rng.choice(odd)}
            else:
                row[key] = rng.choice(odd)
        jsonl.write_text("".join(json.dumps(r) + "\n" for r in edited))
        try:
            res = run_sweep(spec, workers=0, progress=False)
        except UserError as e:
            assert str(e).startswith(f"{jsonl}:") and "not a result row (" in str(e), e
            refused += 1
            continue
        assert res.n_skipped + res.n_ran == 6
        jsonl.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert refused  # the edits do reach the check


def test_a_bad_results_line_is_the_one_line_of_a_resumed_sweep(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The sweep announced itself on stderr before it read results.jsonl: two lines."""
    path = _write(tmp_path, SWEEP)
    out = tmp_path / "o"
    out.mkdir()
    (out / "results.jsonl").write_text('{"run_id": "a", "status": "ok", "result": 3}\n')
    assert main_sweep([str(path), "--workers", "0", "-q", "-o", str(out)]) == 2
    assert capsys.readouterr().err == (
        f"skysweep: error: {out / 'results.jsonl'}:1: not a result row (result 3 is not an "
        "object); fix or delete the line\n"
    )


def test_a_results_file_that_is_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    """Reading it whole blocked until something wrote to the pipe and closed it."""
    jsonl = tmp_path / "results.jsonl"
    os.mkfifo(jsonl)
    with pytest.raises(UserError, match=r"results.jsonl: is a FIFO \(named pipe\), not a regular"):
        read_results(jsonl)


def test_a_changed_base_reruns_the_runs_it_changes(tmp_path: Path) -> None:
    path = _write(tmp_path, SWEEP)
    first = run_sweep(load_sweep(path), workers=0, progress=False)
    (tmp_path / "base.yaml").write_text("# a comment changes nothing\n" + BASE)
    assert run_sweep(load_sweep(path), workers=0, progress=False).n_ran == 0
    (tmp_path / "base.yaml").write_text(BASE.replace("height_m: 15", "height_m: 25"))
    res = run_sweep(load_sweep(path), workers=0, progress=False)
    assert res.n_ran == 6 and res.rows[0]["max_obstacle_height_m"] == 25.0
    assert first.rows[0]["run_id"] == res.rows[0]["run_id"]


def test_ctrl_c_on_the_command_exits_130_and_resumes(tmp_path: Path) -> None:
    """A Ctrl-C to the command's process group while the sweep is paused right after its first
    row was saved (`sim.testhooks`; the other worker's runs go on meanwhile): exit 130, exactly
    that row kept, and the same command then runs the other five."""
    from sim.testhooks import interrupt_when_paused

    ref = _uninterrupted(tmp_path)
    path = _write(tmp_path, SWEEP)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "sim.cli", "sweep", str(path), "--workers", "2", "-q"]
    cmd += ["-o", str(out)]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    rc, err, _ = interrupt_when_paused(
        cmd, point="sweep-row-saved", folder=tmp_path / "pause", sig=signal.SIGINT, env=env,
        group=True,  # as a terminal's Ctrl-C: the whole process group, the workers too
    )  # fmt: skip
    assert rc == 130, err
    assert "Traceback" not in err, err
    assert err.splitlines()[-1].startswith("skysweep: interrupted; finished runs are saved")
    assert len(read_results(out / "results.jsonl")) == 1
    assert not (out / "results.csv").exists()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "6 runs: 5 ran, 1 already done, 0 failed" in done.stdout
    assert (out / "results.csv").read_bytes() == ref


# --------------------------------------------------------------------------------------------
# Command line, modes, examples


def work_interrupts(run: RunSpec) -> dict:
    raise KeyboardInterrupt


def test_main_sweep_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, SWEEP)
    assert main_sweep([str(path), "--workers", "0", "-q", "-o", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "results.csv").read_text().count("\n") == 7
    assert "6 runs: 6 ran, 0 already done, 0 failed" in capsys.readouterr().out
    bad = _write(tmp_path, "base: base.yaml\nparameters:\n  seed: [x]\n", name="bad.yaml")
    assert main_sweep([str(bad), "--workers", "0"]) == 2
    assert f"{bad}:3: seed: " in capsys.readouterr().err
    handlers = builtin_handlers()
    handlers.register_mode("interrupts_test", work_interrupts)
    stop = _write(tmp_path, SWEEP.replace("mode: check", "mode: interrupts_test"), name="i.yaml")
    assert main_sweep([str(stop), "--workers", "0", "-q"], handlers) == 130
    assert "run the same command to resume" in capsys.readouterr().err


def test_workers_beyond_four_a_core_are_refused_before_any_process_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """--workers 100000 forked a process for each (the machine's load went to 340)."""
    import sim.studies.sweep.run as sweep_run

    started: list[int] = []
    monkeypatch.setattr(sweep_run, "make_pool", lambda n: started.append(n))
    cores = os.cpu_count() or 1
    path = _write(tmp_path, SWEEP)
    assert main_sweep([str(path), "--workers", str(4 * cores + 1), "-o", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err == (
        f"skysweep: error: --workers {4 * cores + 1} is more than 4 per core ({4 * cores} on "
        f"this machine of {cores}): the runs are CPU-bound, and each worker holds a simulator\n"
    )
    assert started == [] and not (tmp_path / "o").exists()


def test_a_pool_has_no_more_workers_than_runs_to_do(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sim.studies.sweep.run as sweep_run

    started: list[int] = []
    in_process = sweep_run.make_pool(0)

    def pool(n: int):
        started.append(n)
        return in_process

    monkeypatch.setattr(sweep_run, "make_pool", pool)
    spec = _spec(tmp_path, "out")  # 6 runs
    assert run_sweep(spec, workers=16, progress=False).n_ran == 6
    assert started == [6]
    jsonl = spec.output_dir / "results.jsonl"
    jsonl.write_text("".join(jsonl.read_text().splitlines(keepends=True)[:2]))
    res = run_sweep(spec, workers=16, progress=False)  # 2 done: 4 to do
    assert started == [6, 4] and (res.n_skipped, res.n_ran) == (2, 4)
    run_sweep(spec, workers=3, progress=False)  # none to do: one
    run_sweep(spec, workers=0, progress=False)
    assert started == [6, 4, 1, 0]


def test_plan_mode_plans(tmp_path: Path) -> None:
    pytest.importorskip("planner.curves.dubins")
    sweep = "base: base.yaml\nparameters:\n  aircraft.turn_radius_m: [40, 80]\n"
    base = BASE.split("obstacles:")[0].replace("direction: auto", "")
    res = run_sweep(load_sweep(_write(tmp_path, sweep, base)), workers=0, progress=False)
    assert res.n_failed == 0, res.rows
    a, b = res.rows
    assert a["n_segments"] == b["n_segments"] == 10
    assert a["covered_fraction"] == pytest.approx(1.0)
    assert b["length_m"] > a["length_m"] > 10 * 300
    assert (tmp_path / "runs" / "s" / "runs" / a["run_id"] / "plan.json").exists()


@pytest.mark.parametrize("name", ["turn_radius.yaml", "obstacle_height.yaml"])
def test_example_sweeps_load(name: str) -> None:
    spec = load_sweep(REPO / "scenarios" / "sweeps" / name, output="/nonexistent/out")
    assert spec.mode == "plan"
    assert len(spec.runs) == {"turn_radius.yaml": 13, "obstacle_height.yaml": 20}[name]
    if name == "obstacle_height.yaml":
        assert all(
            r.scenario.mission.obstacles[0].height_m == r.scenario.mission.obstacles[1].height_m
            for r in spec.runs
        )
        assert spec.runs[-1].override("obstacles[1].height_m") == 390
