"""Issue 22's two ratio targets in instructions, not seconds: the closed loop against bare
JSBSim, and the MCAP log against its flight, counted by valgrind (cachegrind's instruction
count, Ir) for the working tree and, with --ref, another commit, in the same invocation.

Why: on this 2-core machine the CPU time of the same 120 s flight varies by 30 % from one
process to the next (`benchmarks/sim_bench.py` prints the spread), so a 10 % change cannot be
timed reliably; the number of instructions a process executes repeats to ~0.2 %. It is not a
time (a cache miss costs more than an add, JSBSim's C++ runs more instructions a cycle than
the interpreter), so this complements sim_bench's times, it does not replace them.

Each figure is a difference of two processes run under valgrind, so that the interpreter's
start, the imports and the planning cancel out (the demo's plan is made once, natively, and
loaded by every process of a tree from a pickle):

- bare: the trimmed controls held for --sim-s s at 120 Hz, one `JSBSimPlant.step` call:
  I(2 steppings) - I(1), after the same reset;
- flight: `sim.flight.loop.fly` on the demo's plan for --sim-s s at the scenario's guidance
  rate (the trim included, as in sim_bench): I(2 flights) - I(1), the second warm;
- first log: `sim.pipeline.write_flight_log` of that flight as `run` writes it (plan.json
  first, its text attached, no map files): I(fly + log) - I(fly), the log stack's imports
  included, as a process's first log pays them;
- later log: I(fly + 2 logs) - I(fly + 1 log): what each later flight of a sweep worker pays.

    .venv/bin/python benchmarks/sim_instructions.py [--ref 096fc1b] [--sim-s 120]

Needs valgrind (Debian: `apt install valgrind`); prints figures, asserts nothing. Two valgrind
processes run at once (their counts do not depend on it); about 3 minutes a tree.
"""

from __future__ import annotations

import argparse
import os
import pickle
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sim_bench import DEMO, RATE_HZ, ROOT, as_run_options, export_tree, warm_bytecode

PLAN_VAR = "SIM_INSTRUCTIONS_PLAN"
# one thread per numeric library, a fixed hash seed: the same instructions in every run
QUIET_ENV = {
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "PYTHONHASHSEED": "0",
}


# ---------------------------------------------------------------------------- worker side


def prepare(out: Path) -> None:
    """Plan the demo (natively) and pickle what the counted processes fly and log."""
    from planner.plan import plan
    from sim.log.plan_io import plan_to_dict
    from sim.scenario import load_scenario

    scn = load_scenario(DEMO)
    p = plan(scn.mission)
    out.write_bytes(pickle.dumps((p.trajectory, plan_to_dict(p))))


def work(mode: str, k: int, sim_s: float) -> None:
    """What one counted process does: `k` times the `mode` (bare, fly, log)."""
    from sim.flight.autopilot.x8 import params_for
    from sim.flight.jsbsim_plant import JSBSimPlant
    from sim.flight.loop import fly
    from sim.scenario import load_scenario

    scn = load_scenario(DEMO)
    traj, doc = pickle.loads(Path(os.environ[PLAN_VAR]).read_bytes())
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    if mode == "bare":
        plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
        trim = plant.trim_controls()
        for _ in range(k):
            plant.step(trim, n_steps=round(sim_s * RATE_HZ))
        return
    params = params_for(scn.mission.airframe)
    rate = float(scn.sim.guidance_rate_hz)
    for _ in range(k if mode == "fly" else 1):
        res = fly(traj, plant, params, guidance_rate_hz=rate, log_rate_hz=20.0, timeout_s=sim_s)
    if mode != "log":
        return
    from sim.log.plan_io import write_plan_doc
    from sim.pipeline import write_flight_log

    with tempfile.TemporaryDirectory() as d:
        as_run = as_run_options(write_flight_log, write_plan_doc(doc, Path(d) / "plan.json"))
        for i in range(k):
            write_flight_log(Path(d) / f"flight{i}.mcap", scn, res.log, doc, **as_run)


# ---------------------------------------------------------------------------- driver side


def count(tree: Path, plan_pickle: Path, mode: str, k: int, sim_s: float) -> int:
    """The instructions valgrind counts for one worker process on `tree`."""
    env = dict(os.environ, PYTHONPATH=str(tree), **QUIET_ENV, **{PLAN_VAR: str(plan_pickle)})
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # bytecode as an install has it (warm_bytecode)
    cmd = ["valgrind", "--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null"]
    cmd += [sys.executable, str(Path(__file__).resolve()), "--worker", mode, str(k), str(sim_s)]
    out = subprocess.run(cmd, env=env, cwd=tree, capture_output=True, text=True, check=True)
    m = re.search(r"I\s+refs:\s+([\d,]+)", out.stderr)
    if m is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{out.stderr[-2000:]}")
    return int(m.group(1).replace(",", ""))


def measure_tree(label: str, tree: Path, sim_s: float) -> dict[str, int]:
    with tempfile.TemporaryDirectory() as d:
        pk = Path(d) / "plan.pkl"
        env = dict(os.environ, PYTHONPATH=str(tree), **{PLAN_VAR: str(pk)})
        subprocess.run(
            [sys.executable, str(Path(__file__).resolve()), "--prepare", str(pk)],
            env=env,
            cwd=tree,
            check=True,
        )
        # (mode, k): the figures are differences of these
        jobs = [("bare", 1), ("bare", 2), ("fly", 1), ("fly", 2)] + [("log", k) for k in range(3)]
        with ThreadPoolExecutor(max_workers=2) as pool:
            futs = {(m, k): pool.submit(count, tree, pk, m, k, sim_s) for m, k in jobs}
            n = {key: f.result() for key, f in futs.items()}
    figs = {
        "bare": n[("bare", 2)] - n[("bare", 1)],
        "flight": n[("fly", 2)] - n[("fly", 1)],
        "first_log": n[("log", 1)] - n[("log", 0)],
        "later_log": n[("log", 2)] - n[("log", 1)],
    }
    g = 1e6
    print(
        f"[{label}] instructions (M): bare {figs['bare'] / g:.0f}, flight {figs['flight'] / g:.0f}"
        f", first log {figs['first_log'] / g:.1f}, later log {figs['later_log'] / g:.1f}\n"
        f"  bare / flight {figs['bare'] / figs['flight']:.3f} (target 0.45, as a time); "
        f"first log / flight {100 * figs['first_log'] / figs['flight']:.1f} %, later log / "
        f"flight {100 * figs['later_log'] / figs['flight']:.1f} % (target 10 %, as a time)"
    )
    return figs


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", help="also count this commit (e.g. a revision of main)")
    ap.add_argument("--sim-s", type=float, default=120.0, help="simulated seconds a flight")
    ap.add_argument("--worker", nargs=3, metavar=("MODE", "K", "SIM_S"), help=argparse.SUPPRESS)
    ap.add_argument("--prepare", metavar="PICKLE", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.prepare:
        prepare(Path(args.prepare))
        return
    if args.worker:
        mode, k, sim_s = args.worker
        work(mode, int(k), float(sim_s))
        return
    if shutil.which("valgrind") is None:
        sys.exit("sim_instructions: valgrind is not installed (Debian: apt install valgrind)")
    with tempfile.TemporaryDirectory(prefix="sim-instr-ref-") as d:
        trees = {"working tree": ROOT}
        if args.ref:
            trees[f"ref {args.ref}"] = export_tree(args.ref, Path(d))
        for tree in trees.values():
            warm_bytecode(tree)
        figs = {label: measure_tree(label, tree, args.sim_s) for label, tree in trees.items()}
    if len(figs) == 2:
        (a, fa), (b, fb) = figs.items()
        print(
            f"{a} against {b}: flight {fa['flight'] / fb['flight']:.3f}x the instructions, "
            f"first log {fa['first_log'] / fb['first_log']:.3f}x, later log "
            f"{fa['later_log'] / fb['later_log']:.3f}x"
        )


if __name__ == "__main__":
    main()
