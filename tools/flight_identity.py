#!/usr/bin/env python3
"""The flight logs of the working tree against another commit's, bit for bit.

    .venv/bin/python tools/flight_identity.py [--ref main]

For a change that must not move a single flown number (issue 22's exact optimisations of the
closed loop): the same flights are flown by the working tree and by `--ref` (exported with
`git archive` to a temporary folder), each in a fresh process with its tree on PYTHONPATH,
and every `sim.log.flightlog.FlightLog` column is compared as raw bytes (dtype, length and
every bit: -0.0 is not 0.0, NaNs by payload), with the flight's status, reason and metadata
(events, photos). The flights, the scenarios' defaults as `skysweep run` flies them
(`sim.pipeline.fly_trajectory`):

- the demo tour, the crosswind demo, the landing demo;
- terrain with wind (scenarios/terrain/hill45-wind5.yaml);
- moderate turbulence, a motor failure (the glide), GPS noise and an airspeed bias (the
  sensed state) from scenarios/faults;
- the harness's own attitude loops (`fly(..., attitude_in_plant=False)`) on the demo, 200 s;
- mission mode on the demo (`sim.mission_mode.run_mission_mode`, one learning flight): its
  mission flights and its harness flight.

Prints one line per flight and the verdict; exits 1 when any flight differs. About a minute
per tree on one core.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = (
    ("demo", "scenarios/demo.yaml"),
    ("crosswind", "scenarios/demo-crosswind.yaml"),
    ("landing", "scenarios/demo-landing.yaml"),
    ("terrain", "scenarios/terrain/hill45-wind5.yaml"),
    ("turbulence", "scenarios/faults/turbulence_moderate.yaml"),
    ("motor_failure", "scenarios/faults/motor_failure.yaml"),
    ("gps_noise", "scenarios/faults/gps_noise.yaml"),
    ("airspeed_bias", "scenarios/faults/airspeed_bias_high.yaml"),
)


def save(out: Path, name: str, res) -> None:
    """One flight's log, status, reason and metadata into OUT/name.npz."""
    meta = json.dumps(res.log.meta, sort_keys=True, default=str)
    np.savez(
        out / f"{name}.npz",
        status=np.array(res.status),
        reason=np.array(res.reason),
        meta=np.array(meta),
        **res.log.columns(),
    )


def dump(tree: Path, out: Path) -> None:
    """Fly every flight with the tree on sys.path (this process's) and save its logs."""
    import sim.flight.loop as loop
    from sim.flight.autopilot.x8 import params_for
    from sim.mission_mode import run_mission_mode
    from sim.pipeline import fly_trajectory, make_plan, make_plant
    from sim.scenario import load_scenario

    flown = []
    real_fly = loop.fly

    def recording_fly(*args, **kwargs):
        res = real_fly(*args, **kwargs)
        flown.append(res)
        return res

    loop.fly = recording_fly  # the pipeline imports it from the module when it flies
    for name, path in SCENARIOS:
        scn = load_scenario(tree / path)
        fly_trajectory(scn, make_plan(scn).trajectory, progress=False)
        save(out, name, flown[-1])
    scn = load_scenario(tree / "scenarios/demo.yaml")
    p = make_plan(scn)
    plant, params = make_plant(scn), params_for(scn.mission.airframe)
    res = real_fly(p.trajectory, plant, params, timeout_s=200.0, attitude_in_plant=False)
    save(out, "harness_loops", res)
    flown.clear()
    with tempfile.TemporaryDirectory() as d:
        run_mission_mode(scn, Path(d), report=False, progress=False, learn_flights=1)
    for i, res in enumerate(flown):
        save(out, f"mission_{i}", res)


def run_dump(tree: Path, out: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    cmd = [sys.executable, str(Path(__file__).resolve()), "--dump", str(out), "--tree", str(tree)]
    subprocess.run(cmd, env=env, check=True, cwd=tree)


def compare(a: Path, b: Path) -> int:
    """Print one line per flight; the number of flights that differ."""
    names = sorted(p.name for p in a.glob("*.npz"))
    if names != sorted(p.name for p in b.glob("*.npz")):
        print("the trees flew different sets of flights")
        return 1
    bad = 0
    for n in names:
        with np.load(a / n) as za, np.load(b / n) as zb:
            keys = sorted(set(za.files) | set(zb.files))
            diff = [
                k
                for k in keys
                if k not in za.files
                or k not in zb.files
                or za[k].dtype != zb[k].dtype
                or za[k].tobytes() != zb[k].tobytes()
            ]
            rows = len(za["t_ns"])
        print(f"  {n[:-4]:16s} {rows:6d} rows  " + ("identical" if not diff else f"DIFFER: {diff}"))
        bad += bool(diff)
    return bad


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default="main", help="the commit to compare with (default main)")
    ap.add_argument("--dump", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--tree", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.dump is not None:
        sys.path.insert(0, str(args.tree))
        dump(args.tree, args.dump)
        return 0
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        ref_tree, ref_out, new_out = tmp / "ref", tmp / "ref-logs", tmp / "new-logs"
        for folder in (ref_tree, ref_out, new_out):
            folder.mkdir()
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", "--format=tar", args.ref],
            capture_output=True,
            check=True,
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(ref_tree)], input=archive, check=True)
        run_dump(ref_tree, ref_out)
        run_dump(ROOT, new_out)
        print(f"working tree against {args.ref}:")
        bad = compare(ref_out, new_out)
    print("verdict:", "identical on all flights" if bad == 0 else f"{bad} flights differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
