"""Real-time factor of the JSBSim X8 model (aircraft/x8, Gryte et al. ICUAS 2018) at 120 Hz.

Prints figures, asserts nothing. Each measurement is a function returning (name, sim seconds,
wall seconds); every figure is also given as a fraction of bare stepping measured in the same
run. The closed loop is `sim.flight.loop.fly` on the demo scenario's plan (scenarios/demo.yaml) with
`params_for(airframe)`, JSBSim at 120 Hz, guidance at 60 Hz, log at 20 Hz, flown for --sim-s
simulated seconds (the whole 680 s tour with --sim-s 700).

    .venv/bin/python benchmarks/sim_bench.py [--sim-s 120]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

from planner.plan import plan
from sim.flight.autopilot.x8 import params_for
from sim.flight.jsbsim_plant import JSBSimPlant
from sim.flight.loop import fly
from sim.scenario import load_scenario

RATE_HZ = 120.0
GUIDANCE_HZ = 60.0
DEMO = Path(__file__).resolve().parent.parent / "scenarios" / "demo.yaml"


def bare_stepping(sim_s: float) -> tuple[str, float, float]:
    """JSBSim alone: trimmed controls held, n_steps per call (one property write set per call)."""
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    n = round(sim_s * RATE_HZ)
    t0 = time.perf_counter()
    plant.step(plant.trim_controls(), n_steps=n)
    return "bare JSBSim, one step() call", n / RATE_HZ, time.perf_counter() - t0


def plant_per_step(sim_s: float) -> tuple[str, float, float]:
    """One plant.step per 1/120 s: 4 property writes, 17 reads and the state dataclass."""
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    plant.reset(0.0, 0.0, 300.0, 0.0, 17.0)
    trim = plant.trim_controls()
    n = round(sim_s * RATE_HZ)
    t0 = time.perf_counter()
    for _ in range(n):
        plant.step(trim)
    return "JSBSimPlant.step per 1/120 s", n / RATE_HZ, time.perf_counter() - t0


def closed_loop(sim_s: float) -> tuple[str, float, float]:
    """The autopilot flying the demo plan: path manager, L1, TECS, inner loops, log at 20 Hz."""
    scn = load_scenario(DEMO)
    traj = plan(scn.mission).trajectory
    params = params_for(scn.mission.airframe)
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    t0 = time.perf_counter()
    res = fly(traj, plant, params, guidance_rate_hz=GUIDANCE_HZ, log_rate_hz=20.0, timeout_s=sim_s)
    wall_s = time.perf_counter() - t0
    return f"closed loop, demo tour ({res.status})", float(res.log.t_s[-1]), wall_s


def logging_overhead(sim_s: float) -> None:
    """The closed loop again, then its log written to MCAP (sim.pipeline.write_flight_log, as
    every flight is): write time against the flight's own wall time, and the file size."""
    import tempfile

    from sim.log.plan_io import plan_to_dict
    from sim.pipeline import write_flight_log

    scn = load_scenario(DEMO)
    p = plan(scn.mission)
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    t0 = time.perf_counter()
    res = fly(
        p.trajectory,
        plant,
        params_for(scn.mission.airframe),
        guidance_rate_hz=GUIDANCE_HZ,
        log_rate_hz=20.0,
        timeout_s=sim_s,
    )
    fly_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "flight.mcap"
        t0 = time.perf_counter()
        write_flight_log(path, scn, res.log, plan_to_dict(p))
        log_s = time.perf_counter() - t0
        size = path.stat().st_size
    print(
        f"{'MCAP log of that flight':40s} {len(res.log):8d} rows  {log_s:7.3f} s wall  "
        f"{size / 1e6:6.2f} MB  ({100 * log_s / fly_s:.1f} % of the flight's {fly_s:.2f} s)"
    )


def reset_cost(sim_s: float) -> tuple[str, float, float]:
    """Wall time of reset (trim) itself, reported as 'sim seconds' = number of resets."""
    plant = JSBSimPlant(rate_hz=RATE_HZ)
    k = 20
    t0 = time.perf_counter()
    for i in range(k):
        plant.reset(0.0, 0.0, 100.0, 0.1 * i, 16.0 + 0.1 * i)
    return f"reset (trim), {k} resets", float(k), time.perf_counter() - t0


MEASUREMENTS: list[Callable[[float], tuple[str, float, float]]] = [
    bare_stepping,
    plant_per_step,
    closed_loop,
]


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=120.0, help="simulated seconds per figure")
    args = ap.parse_args(argv)
    results = [m(args.sim_s) for m in MEASUREMENTS]
    base = results[0][1] / results[0][2]
    for name, sim_s, wall_s in results:
        rtf = sim_s / wall_s
        print(
            f"{name:40s} {sim_s:8.1f} s sim  {wall_s:7.3f} s wall  "
            f"{rtf:8.0f}x real time  ({rtf / base:.2f} of bare)"
        )
    logging_overhead(args.sim_s)
    name, k, wall_s = reset_cost(args.sim_s)
    print(f"{name:40s} {1000.0 * wall_s / k:8.1f} ms per reset")


if __name__ == "__main__":
    main()
