"""The autopilot that flies a planned trajectory, one module per piece.

- `sim.flight.autopilot.autopilot`: `AutopilotParams` and `Autopilot`, the composition below
  (path manager, L1, TECS, inner loops, monitors, forced landing).
- `sim.flight.autopilot.path_manager`: where the aircraft is along the trajectory (Park, Deyst and
  How 2004, sec. III).
- `sim.flight.autopilot.l1`: L1 lateral guidance, Park, Deyst and How 2004, eq. (1), with
  curvature feed-forward.
- `sim.flight.autopilot.tecs`: total energy control, Lambregts 1983, as structured in PX4's TECS.
- `sim.flight.autopilot.inner_loops`: the attitude loops (PX4 style; Beard and McLain 2012,
  sec. 6.1).
- `sim.flight.autopilot.monitors`: airspeed-sensor and loss-of-thrust monitors (after Cho, Kim,
  Lee and Kee 2011).
- `sim.flight.autopilot.glide`: the forced landing flown after a motor failure.
- `sim.flight.autopilot.x8`: `X8_PARAMS`, the JSBSim Skywalker X8's tuning, and
  `params_for(airframe)`.

See docs/autopilot.md.
"""
