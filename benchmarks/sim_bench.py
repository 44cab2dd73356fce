"""Harness speed (issue 22): the JSBSim X8 (aircraft/x8, Gryte et al. ICUAS 2018) at 120 Hz,
the closed loop, the flight log, `skysweep run` and the thesis's 5.5 comparison, each target of
the issue printed as a ratio or a figure. Prints figures, asserts nothing.

Every figure comes from a fresh worker process (this file with ``--worker``), so that a
reference tree can be measured the same way in the same invocation: ``--ref REV`` exports that
commit of the repository (``git archive``) to a temporary folder and runs the same workers on
it, alternating with the working tree's, `--repeat` times each; each time is the best of
those runs, the least disturbed by the machine's other work (it is shared: only figures of one
invocation are comparable), and speeds are given as fractions of the best bare stepping. The
two ratio targets (closed loop / bare, log / flight) are the medians of the ratios within
single worker runs, printed with their range: both times of a ratio come from one process, so
the drift of the machine's speed between workers cancels out of it (bare stepping alone
varies by up to 30 % from one worker to the next on this 2-core machine).

- bare JSBSim: trimmed controls held, all steps in one `JSBSimPlant.step` call;
- `JSBSimPlant.step` per 1/120 s: the controls written and the state read every step;
- the closed loop: `sim.flight.loop.fly` on the demo scenario's plan (scenarios/demo.yaml) with
  `params_for(airframe)`, JSBSim at 120 Hz, guidance at the scenario's `sim.guidance_rate_hz`
  (each tree flies its own default: 20 Hz with the attitude loops inside JSBSim since issue 22,
  60 Hz with them in Python before), log at 20 Hz, flown for --sim-s
  simulated seconds (the whole tour with --sim-s 720). Target: >= 0.45 of bare;
- the MCAP log of that flight (`sim.pipeline.write_flight_log`, as `run` and a sweep's runs
  write it: plan.json written first, not timed, its text attached, no GeoJSON/KML map files;
  a reference tree without those options writes it as its own `run` did, map files and
  all): write time against the flight's own wall time. Target: <= 10 %, checked twice: for
  the process's first log (what a lone `run` pays, the MCAP stack's imports and the first
  touch of its memory included, ~7 ms once a process) and for the same log written again in
  the process (what each later flight of a sweep worker pays). Also printed: the part of the
  first that is its imports (the modules the first log imported, imported again in a fresh
  worker after the flight's own imports), again with the map files (`run --figures`), and
  the rows alone (the plan's geometry, the map and the GIS files left out);
- the MCAP log against the flight in `skysweep run scenarios/demo.yaml` (the whole 711 s
  flight, a lone run's first log, the flown coverage in it: `run`'s own wall timings `log` and
  `fly` in metrics.json, median over the run workers; 9 % before issue 22). Target: <= 10 %;
- `skysweep run scenarios/demo.yaml` end to end in a worker pinned to one core, timed from the
  worker's start (the interpreter started; imports included, from bytecode compiled beforehand
  as an installed package's is: with PYTHONDONTWRITEBYTECODE=1, which this machine sets, every
  start compiles the project's ~100 modules again, a few tenths of a second; --cold keeps
  that). Target: < 3 s. Also printed, not a target: `run --figures` (the report's PNGs and
  the map files; a tree without the option draws them in every `run`);
- the 5.5 comparison (sim.studies.reference_comparison, 2400 flights) on two workers, from a
  sample: every --sweep-every-th variant of both sweeps (2 variants x 3 methods x 2 sweeps = 12
  runs at 200), fresh folders, scaled to 2400 runs. Target: < 45 min. --sweep-every 0 skips it;
- --rates 20,40: the whole demo tour at each guidance rate, speed and tracking (not a target:
  the data for choosing a slower guidance, which changes the flown numbers).

Last, every target of every tree in one table: the figure, the target, and figure / target.

    .venv/bin/python benchmarks/sim_bench.py [--sim-s 120] [--ref HEAD] [--repeat 3]
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import io
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path
from statistics import median

RATE_HZ = 120.0
ROOT = Path(__file__).resolve().parent.parent
DEMO = ROOT / "scenarios" / "demo.yaml"
N_COMPARISON_RUNS = 2400  # reports/thesis/5.5.md: 400 variants x 2 settings x 3 methods
CLOCK_VAR = "SIM_BENCH_CLOCK"
MODULES_VAR = "SIM_BENCH_MODULES"  # the log_imports worker's modules, comma-separated


def clock() -> float:
    """The worker's clock: its own CPU time (`--clock cpu`, the default: what the machine's
    other work disturbs least) or the wall clock (`--clock wall`)."""
    if os.environ.get(CLOCK_VAR, "cpu") == "wall":
        return time.perf_counter()
    return time.process_time()


# ---------------------------------------------------------------------------- worker side
# (imports inside the functions: the tree measured is the one on the worker's PYTHONPATH)


def bare_stepping(sim_s: float) -> dict:
    from sim.flight.jsbsim_plant import JSBSimPlant

    plant = JSBSimPlant(rate_hz=RATE_HZ)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    n = round(sim_s * RATE_HZ)
    t0 = clock()
    plant.step(plant.trim_controls(), n_steps=n)
    return {"sim_s": n / RATE_HZ, "time_s": clock() - t0}


def plant_per_step(sim_s: float) -> dict:
    from sim.flight.jsbsim_plant import JSBSimPlant

    plant = JSBSimPlant(rate_hz=RATE_HZ)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    trim = plant.trim_controls()
    n = round(sim_s * RATE_HZ)
    t0 = clock()
    for _ in range(n):
        plant.step(trim)
    return {"sim_s": n / RATE_HZ, "time_s": clock() - t0}


def as_run_options(write_flight_log, plan_json: str) -> dict:
    """The options of `write_flight_log` that write the log as `run` does (and a sweep's run,
    `run_scenario`): plan.json written first, its text attached, no map files; a tree without
    those options writes the log its `run` did."""
    params = inspect.signature(write_flight_log).parameters
    as_run: dict = {"map_files": False} if "map_files" in params else {}
    if "plan_json" in params:
        as_run["plan_json"] = plan_json
    return as_run


# what a process has imported when its first flight is flown and it writes the log: the modules
# `closed_loop_and_log` (and `run`) import, not those the log's writer imports
FLIGHT_MODULES = (
    "planner.plan",
    "sim.flight.autopilot.x8",
    "sim.flight.jsbsim_plant",
    "sim.flight.loop",
    "sim.log.plan_io",
    "sim.pipeline",
    "sim.scenario",
)


def flight_imports() -> None:
    for name in FLIGHT_MODULES:
        importlib.import_module(name)


def closed_loop_and_log(sim_s: float) -> dict:
    """The closed loop on the demo plan, then its log written to MCAP."""
    flight_imports()
    from planner.plan import plan
    from sim.flight.autopilot.x8 import params_for
    from sim.flight.jsbsim_plant import JSBSimPlant
    from sim.flight.loop import fly
    from sim.log.plan_io import plan_to_dict, write_plan_doc
    from sim.pipeline import write_flight_log
    from sim.scenario import load_scenario

    scn = load_scenario(DEMO)
    p = plan(scn.mission)
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    t0 = clock()
    res = fly(
        p.trajectory,
        plant,
        params_for(scn.mission.airframe),
        guidance_rate_hz=float(scn.sim.guidance_rate_hz),
        log_rate_hz=20.0,
        timeout_s=sim_s,
    )
    fly_s = clock() - t0
    doc = plan_to_dict(p)
    params = inspect.signature(write_flight_log).parameters
    with tempfile.TemporaryDirectory() as d:
        text = write_plan_doc(doc, Path(d) / "plan.json")
        as_run = as_run_options(write_flight_log, text)
        path = Path(d) / "flight.mcap"
        imported = set(sys.modules)
        t0 = clock()
        write_flight_log(path, scn, res.log, doc, **as_run)
        log_s = clock() - t0
        log_modules = [m for m in sys.modules if m not in imported]  # in the order imported
        size = path.stat().st_size
        # the same again: what each later flight of a process (a sweep worker's) pays, the
        # imports and the git revision done
        t0 = clock()
        write_flight_log(Path(d) / "again.mcap", scn, res.log, doc, **as_run)
        again_s = clock() - t0
        # with the GeoJSON / KML map files (`run --figures`; every run before issue 22)
        t0 = clock()
        maps = {**as_run, "map_files": True} if "map_files" in params else {}
        write_flight_log(Path(d) / "maps.mcap", scn, res.log, doc, **maps)
        maps_s = clock() - t0
        # the rows alone: the MCAP of the log without plan, scene geometry, map or GIS files
        from sim.log.mcap.flight import write_flight_mcap

        t0 = clock()
        write_flight_mcap(Path(d) / "rows.mcap", res.log)
        rows_s = clock() - t0
    return {
        "sim_s": float(res.log.t_s[-1]),
        "time_s": fly_s,
        "status": res.status,
        "rows": len(res.log),
        "log_s": log_s,
        "log_again_s": again_s,
        "log_maps_s": maps_s,
        "log_rows_s": rows_s,
        "log_mb": size / 1e6,
        "log_modules": log_modules,
    }


def log_imports_worker(_arg: float) -> dict:
    """The modules a process's first log imported (`closed_loop_and_log`'s `log_modules`, in
    MODULES_VAR), imported in a fresh worker that has done the flight's imports: that part of
    the first log's time, once a process."""
    flight_imports()
    names = [m for m in os.environ.get(MODULES_VAR, "").split(",") if m]
    t0 = clock()
    for name in names:
        importlib.import_module(name)
    return {"time_s": clock() - t0, "modules": len(names)}


def reset_cost(_sim_s: float) -> dict:
    from sim.flight.jsbsim_plant import JSBSimPlant

    plant = JSBSimPlant(rate_hz=RATE_HZ)
    k = 20
    t0 = clock()
    for i in range(k):
        plant.reset(0.0, 0.0, 100.0, 0.1 * i, 16.0 + 0.1 * i)
    return {"ms_per_reset": 1000.0 * (clock() - t0) / k}


def speed_worker(sim_s: float) -> dict:
    """Bare stepping is timed first and again last, the faster kept: the first measurement of
    a fresh process runs on a cold cache and clock, which made bare JSBSim look up to 30 %
    slower than the same stepping later in the process (and the closed loop's fraction of it
    that much larger)."""
    first = bare_stepping(sim_s)
    out = {
        "plant": plant_per_step(sim_s),
        "loop": closed_loop_and_log(sim_s),
        "reset": reset_cost(sim_s),
    }
    last = bare_stepping(sim_s)
    out["bare"] = min(first, last, key=lambda b: b["time_s"])
    return out


def run_worker(figures: float) -> dict:
    """`skysweep run scenarios/demo.yaml` in this process, pinned to one core, from here; with
    `figures` 1, `run --figures` (rc 2, no figures, in a tree without that option)."""
    t0 = clock()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    from sim.cli import main

    extra = ["--figures"] if figures else []
    with tempfile.TemporaryDirectory() as d, contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(["run", str(DEMO), "-o", str(Path(d) / "demo"), "-q", *extra])
        except SystemExit as e:  # argparse: an option this tree does not have
            return {"rc": int(e.code or 0), "time_s": math.nan, "timings_s": {}}
        timings = json.loads((Path(d) / "demo" / "metrics.json").read_text())["timings_s"]
    return {"rc": rc, "time_s": clock() - t0, "timings_s": timings}


def sweep_worker(every: float) -> dict:
    """Every `every`-th variant of both 5.5 sweeps, two workers, fresh folders."""
    import dataclasses
    import resource

    from sim.studies.reference_comparison import SWEEPS
    from sim.studies.sweep import load_sweep, run_sweep

    def children_cpu_s() -> float:
        ru = resource.getrusage(resource.RUSAGE_CHILDREN)
        return ru.ru_utime + ru.ru_stime

    n, wall, cpu0 = 0, 0.0, children_cpu_s()
    for path in SWEEPS.values():
        with tempfile.TemporaryDirectory() as d:
            spec = load_sweep(path, output=d)
            runs = [r for r in spec.runs if (500 - int(r.override("$a"))) % int(every) == 0]
            spec = dataclasses.replace(spec, runs=tuple(runs))
            t0 = time.perf_counter()
            res = run_sweep(spec, workers=2, progress=False)
            wall += time.perf_counter() - t0
            n += res.n_runs
            if res.n_failed:
                raise RuntimeError(f"{res.n_failed} runs of {path.name} failed")
    return {"runs": n, "wall_s": wall, "cpu_s": children_cpu_s() - cpu0}


def rates_worker(guidance_hz: float) -> dict:
    """The whole demo tour at this guidance rate: speed against bare JSBSim, and tracking."""
    import numpy as np

    from planner.plan import plan
    from sim.flight.autopilot.x8 import params_for
    from sim.flight.jsbsim_plant import JSBSimPlant
    from sim.flight.loop import fly
    from sim.scenario import load_scenario

    scn = load_scenario(DEMO)
    traj = plan(scn.mission).trajectory
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    t0 = clock()
    res = fly(traj, plant, params_for(scn.mission.airframe), guidance_rate_hz=guidance_hz)
    wall_s = clock() - t0
    xt, dz = np.asarray(res.log.xtrack_m), np.asarray(res.log.alt_err_m)
    bare = bare_stepping(float(res.log.t_s[-1]))
    return {
        "status": res.status,
        "of_bare": float(res.log.t_s[-1]) / wall_s / rtf(bare),
        "xtrack_rms_m": float(np.sqrt(np.mean(xt**2))),
        "xtrack_max_m": float(np.abs(xt).max()),
        "alt_err_rms_m": float(np.sqrt(np.mean(dz**2))),
        "alt_err_max_m": float(np.abs(dz).max()),
    }


WORKERS = {
    "speed": speed_worker,
    "log_imports": log_imports_worker,
    "run": run_worker,
    "sweep": sweep_worker,
    "rates": rates_worker,
}


# ---------------------------------------------------------------------------- driver side


def worker_env(tree: Path, clock_name: str, cold: bool) -> dict:
    """The environment of a worker on `tree`: bytecode read from (and written to) the tree's
    __pycache__ as in an installed copy, unless `cold` (then the caller's environment decides:
    PYTHONDONTWRITEBYTECODE=1 compiles every module of the project at every start)."""
    env = dict(os.environ, PYTHONPATH=str(tree), **{CLOCK_VAR: clock_name})
    if not cold:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def warm_bytecode(tree: Path) -> None:
    """Compile the tree's modules once (its __pycache__), as installing the package does."""
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", "-j", "0", "planner", "sim"],
        env=worker_env(tree, "cpu", cold=False),
        cwd=tree,
        check=True,
        capture_output=True,
    )


def measure(
    tree: Path, worker: str, arg: float, clock_name: str, cold: bool = False, **extra_env: str
) -> dict:
    """One worker process on `tree`'s code, timing with `clock_name` (and `extra_env` in its
    environment); its JSON answer."""
    env = {**worker_env(tree, clock_name, cold), **extra_env}
    out = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--worker", worker, str(arg)],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def export_tree(rev: str, into: Path) -> Path:
    """The files of commit `rev` (git archive), plus the aircraft and scenarios they need."""
    data = subprocess.run(
        ["git", "-C", str(ROOT), "archive", "--format=tar", rev],
        capture_output=True,
        check=True,
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return into


def rtf(d: dict) -> float:
    return d["sim_s"] / d["time_s"]


def loop_of_bare(sample: dict) -> float:
    return rtf(sample["loop"]) / rtf(sample["bare"])


def log_share(sample: dict) -> float:
    return sample["loop"]["log_s"] / sample["loop"]["time_s"]


def later_log_share(sample: dict) -> float:
    """The same for the process's next log of that flight: what each further flight of a
    sweep worker pays, the log's imports and first memory paid."""
    return sample["loop"].get("log_again_s", math.nan) / sample["loop"]["time_s"]


def print_speed(label: str, samples: list[dict], unit: str) -> dict[str, float]:
    """Each time the best of the worker runs (the least disturbed by the machine's other
    work); the two target figures (closed loop / bare, log time / flight time) the medians of
    the ratios within single worker runs, with their range: each ratio's two times measured
    in one process minutes apart, so the machine's drift between workers (bare stepping
    alone varies by 30 % from one worker to the next here) cancels out of it."""
    ratios = sorted(loop_of_bare(s) for s in samples)
    shares = sorted(log_share(s) for s in samples)
    later = sorted(later_log_share(s) for s in samples)

    def fastest(key: str) -> dict:
        return min((s[key] for s in samples), key=lambda d: d["time_s"])

    bare, plant, loop = fastest("bare"), fastest("plant"), fastest("loop")
    base = rtf(bare)
    log = min(s["loop"]["log_s"] for s in samples) / loop["time_s"]
    print(
        f"[{label}] best of {len(samples)} worker runs (closed loop / bare within one run: "
        f"{ratios[0]:.2f} to {ratios[-1]:.2f}, median {median(ratios):.2f}; log / flight "
        f"{100 * shares[0]:.1f} to {100 * shares[-1]:.1f} %, median {100 * median(shares):.1f} %)"
    )
    for name, d in (
        ("bare JSBSim, one step() call", bare),
        ("JSBSimPlant.step per 1/120 s", plant),
        (f"closed loop, demo tour ({loop['status']})", loop),
    ):
        print(
            f"  {name:40s} {d['sim_s']:7.1f} s sim {d['time_s']:7.3f} s {unit} "
            f"{rtf(d):7.0f}x real time  ({rtf(d) / base:.2f} of bare)"
        )
    print(
        f"  {'MCAP log of that flight':40s} {loop['rows']:7d} rows "
        f"{min(s['loop']['log_s'] for s in samples):7.3f} s {unit} "
        f"{loop['log_mb']:6.2f} MB  ({100 * log:.1f} % of the flight's {unit} time)"
    )
    imports = min(samples, key=lambda s: s["log_imports"]["time_s"])["log_imports"]
    print(
        f"    {'of the first: its imports (' + str(imports['modules']) + ' modules, alone)':46s} "
        f"{imports['time_s']:7.3f} s {unit}  ({100 * imports['time_s'] / loop['time_s']:.1f} %)"
    )
    for key, what in (
        ("log_again_s", "the same log again (a process's later flights)"),
        ("log_maps_s", "again, with the GeoJSON/KML map files"),
        ("log_rows_s", "its rows alone (no plan, map, GIS files)"),
    ):
        t = min(s["loop"].get(key, math.nan) for s in samples)
        print(f"    {what:46s} {t:7.3f} s {unit}  ({100 * t / loop['time_s']:.1f} %)")
    reset = min(s["reset"]["ms_per_reset"] for s in samples)
    print(f"  {'reset (trim)':40s} {reset:7.1f} ms per reset")
    print(
        f"  TARGET closed loop >= 0.45 of bare (median within runs): {median(ratios):.2f}; "
        f"TARGET MCAP log <= 10 % of the flight (median within runs): "
        f"{100 * median(shares):.1f} % a process's first, {100 * median(later):.1f} % each later"
    )
    return {
        "loop_of_bare": median(ratios),
        "log_share": median(shares),
        "later_log_share": median(later),
    }


# (key, what, target, "min" (the figure must reach it) or "max" (stay below it), format)
TARGETS = (
    ("loop_of_bare", "closed loop / bare JSBSim", 0.45, "min", "{:.2f}"),
    ("log_share", "MCAP log / flight, process's first", 0.10, "max", "{:.1%}"),
    ("later_log_share", "MCAP log / flight, each later", 0.10, "max", "{:.1%}"),
    ("run_log_share", "MCAP log / flight in run demo.yaml", 0.10, "max", "{:.1%}"),
    ("run_s", "skysweep run demo.yaml [s]", 3.0, "max", "{:.2f}"),
    ("comparison_min", "5.5 comparison, 2 workers [min]", 45.0, "max", "{:.0f}"),
)


def print_targets(figures: dict[str, dict[str, float]]) -> None:
    """Every target of issue 22 for every tree measured, as figure, target and their ratio
    (figure / target: >= 1 meets a "min" target, <= 1 a "max" one)."""
    print("targets (issue 22), figure / target:")
    for key, what, target, kind, fmt in TARGETS:
        cells = []
        for label, figs in figures.items():
            if key not in figs:
                continue
            v = figs[key]
            met = v >= target if kind == "min" else v <= target
            cells.append(
                f"{label}: {fmt.format(v)} ({v / target:.2f} of the target, "
                f"{'met' if met else 'NOT met'})"
            )
        sign = ">=" if kind == "min" else "<"
        if cells:
            print(f"  {what:34s} {sign} {fmt.format(target):5s} " + "; ".join(cells))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=120.0, help="simulated seconds per figure")
    ap.add_argument("--ref", help="also measure this commit (e.g. HEAD, a branch) the same way")
    ap.add_argument("--repeat", type=int, default=3, help="worker runs per tree (best kept)")
    ap.add_argument("--sweep-every", type=int, default=200, help="5.5 sample (0: skip)")
    ap.add_argument(
        "--clock",
        choices=["cpu", "wall"],
        default="cpu",
        help="cpu (default): each worker's own CPU time, what a loaded machine disturbs least "
        "(the 5.5 sample: its pool's CPU time / 2); wall: elapsed time",
    )
    ap.add_argument(
        "--rates",
        default="",
        help="also fly the whole demo tour at these guidance rates (Hz, comma-separated; each "
        "must divide 120): speed and tracking, the trade of a slower guidance",
    )
    ap.add_argument(
        "--cold",
        action="store_true",
        help="no bytecode cache (PYTHONDONTWRITEBYTECODE kept as set): `run` then also compiles "
        "the project's modules; by default each tree is compiled first, as an install is",
    )
    ap.add_argument("--worker", nargs=2, metavar=("NAME", "ARG"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        name, arg = args.worker
        with contextlib.redirect_stdout(sys.stderr):
            result = WORKERS[name](float(arg))
        print(json.dumps(result))
        return
    with tempfile.TemporaryDirectory(prefix="sim-bench-ref-") as d:
        trees = {"working tree": ROOT}
        if args.ref:
            trees[f"ref {args.ref}"] = export_tree(args.ref, Path(d))
        print(f"load average before: {os.getloadavg()[0]:.2f}")
        for tree in trees.values() if not args.cold else ():
            warm_bytecode(tree)
        speed: dict[str, list[dict]] = {k: [] for k in trees}
        runs: dict[str, list[dict]] = {k: [] for k in trees}
        with_figures: dict[str, list[dict]] = {k: [] for k in trees}
        for _ in range(max(1, args.repeat)):
            for label, tree in trees.items():  # alternating: the same machine state for both
                sample = measure(tree, "speed", args.sim_s, args.clock, args.cold)
                modules = ",".join(sample["loop"]["log_modules"])
                sample["log_imports"] = measure(
                    tree, "log_imports", 0.0, args.clock, args.cold, **{MODULES_VAR: modules}
                )
                speed[label].append(sample)
                runs[label].append(measure(tree, "run", 0.0, args.clock, args.cold))
                with_figures[label].append(measure(tree, "run", 1.0, args.clock, args.cold))
        figures: dict[str, dict[str, float]] = {}
        for label in trees:
            figures[label] = print_speed(label, speed[label], args.clock)
            r = min(runs[label], key=lambda d: d["time_s"])
            figures[label]["run_s"] = r["time_s"]
            parts = ", ".join(f"{k} {v:.2f}" for k, v in r["timings_s"].items())
            print(
                f"  TARGET skysweep run demo.yaml < 3 s on one core: {r['time_s']:.2f} s "
                f"{args.clock} (exit {r['rc']}; its own wall timings: {parts}; the rest is "
                "imports and files)"
            )
            shares = [
                d["timings_s"]["log"] / d["timings_s"]["fly"]
                for d in runs[label]
                if d["timings_s"].get("fly") and "log" in d["timings_s"]
            ]
            if shares:
                figures[label]["run_log_share"] = median(shares)
                print(
                    f"  TARGET MCAP log <= 10 % of the flight in that run (its whole flight, the "
                    f"process's first log, the coverage in it; its own wall timings, median of "
                    f"{len(shares)}): {100 * median(shares):.1f} % ({100 * min(shares):.1f} to "
                    f"{100 * max(shares):.1f} %)"
                )
            f = min(with_figures[label], key=lambda d: d["time_s"])
            if f["rc"] != 2:
                print(f"  skysweep run demo.yaml --figures: {f['time_s']:.2f} s {args.clock}")
        for label, tree in trees.items() if args.sweep_every > 0 else ():
            s = measure(tree, "sweep", float(args.sweep_every), args.clock, args.cold)
            per_run = (s["wall_s"] if args.clock == "wall" else s["cpu_s"] / 2.0) / s["runs"]
            figures[label]["comparison_min"] = N_COMPARISON_RUNS * per_run / 60.0
            print(
                f"[{label}] 5.5 sample: {s['runs']} runs, {s['wall_s']:.1f} s wall on 2 "
                f"workers, {s['cpu_s']:.1f} s CPU ({per_run:.2f} s a run by the {args.clock} "
                f"clock)\n  TARGET 5.5 comparison on two workers "
                f"< 45 min: {N_COMPARISON_RUNS * per_run / 60:.0f} min for "
                f"{N_COMPARISON_RUNS} runs at that rate"
            )
        for hz in [float(v) for v in args.rates.split(",") if v.strip()]:
            r = measure(ROOT, "rates", hz, args.clock, args.cold)
            print(
                f"[working tree] whole demo tour, guidance at {hz:.0f} Hz ({r['status']}): "
                f"{r['of_bare']:.2f} of bare; cross-track RMS {r['xtrack_rms_m']:.3f} m, max "
                f"{r['xtrack_max_m']:.2f} m; altitude error RMS {r['alt_err_rms_m']:.3f} m, "
                f"max {r['alt_err_max_m']:.2f} m"
            )
        print_targets(figures)
        print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
