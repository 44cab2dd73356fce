"""Flying a trajectory: the aircraft models, the faults injected into them, the closed loop.

- `sim.flight.plant`: the `Plant` protocol (ENU, SI, normalised controls) and the state it gives;
- `sim.flight.jsbsim_plant`: JSBSim behind it (the only importer of jsbsim);
- `sim.flight.pointmass`: a coordinated-turn point mass behind it, for fast closed-loop tests;
- `sim.flight.faults`: wind, gusts, sensor and motor faults wrapped around a plant;
- `sim.flight.loop`: `fly`, the closed loop of plant and autopilot, and its log;
- `sim.flight.autopilot`: the path manager, L1 guidance, TECS and the inner loops.
"""
