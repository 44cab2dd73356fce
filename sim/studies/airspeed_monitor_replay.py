"""The airspeed monitor (sim.flight.autopilot.monitors) replayed on real JSBSim fault flights.

Each fault scenario without an airspeed fault is flown once (true state logged); its logged
true airspeed, ground velocity and heading are then replayed through a fresh `AirspeedMonitor`
with a bias of 0, +3 and -3 m/s added to the airspeed. Printed per flight: how close the
unbiased replay came to declaring (max over time of min(|b| / threshold, |b| / (z sigma_b));
1 would declare) and when the biased replays declared. Figures quoted in docs/autopilot.md.

    .venv/bin/python -m sim.studies.airspeed_monitor_replay      # ~1 min
"""

from __future__ import annotations

import sys

from sim.flight.autopilot.monitors import AirspeedMonitor
from sim.paths import REPO_ROOT
from sim.pipeline import fly_trajectory, make_plan
from sim.scenario import load_scenario


def replay(log, bias: float) -> tuple[float | None, float]:
    mon = AirspeedMonitor()
    p = mon.params
    closest = 0.0
    for i in range(0, len(log), 2):  # 20 Hz log, the monitor updates at 10 Hz
        mon.update(
            float(log.t_s[i]),
            float(log.airspeed_mps[i]) + bias,
            float(log.vx_mps[i]),
            float(log.vy_mps[i]),
            float(log.vz_mps[i]),
            float(log.yaw_rad[i]),
        )
        b = abs(mon.bias_mps)
        closest = max(closest, min(b / p.bias_threshold_mps, b / (p.z_score * mon.bias_std_mps)))
    return mon.declared_at_s, closest


def main() -> int:
    folder = REPO_ROOT / "scenarios" / "faults"
    rows = []
    for path in sorted(folder.glob("*.yaml")):
        scn = load_scenario(path)
        if scn.faults.airspeed is not None or scn.faults.motor is not None:
            continue
        log = fly_trajectory(scn, make_plan(scn).trajectory, progress=False).log
        _, closest = replay(log, 0.0)
        up, _ = replay(log, 3.0)
        down, _ = replay(log, -3.0)
        rows.append((scn.name, closest, up, down))
        at = [("never" if t is None else f"{t:.1f} s") for t in (up, down)]
        print(
            f"{scn.name:30s} no bias: closest {closest:.2f}; +3 m/s at {at[0]}; -3 m/s at {at[1]}"
        )
    worst = max(r[1] for r in rows)
    found = [t for r in rows for t in r[2:] if t is not None]
    print(
        f"{len(rows)} flights: false alarms {sum(r[1] >= 1.0 for r in rows)}, closest {worst:.2f};"
        f" +-3 m/s declared in {len(found)} of {2 * len(rows)}"
        + (f", {min(found):.0f} to {max(found):.0f} s into the flight" if found else "")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
