"""The files a flight or a plan is written to and read from.

- `sim.log.flightlog`: `FlightLog`, the column arrays of a flight at a fixed rate;
- `sim.log.mcap`: the flight as MCAP for Foxglove (the only importers of mcap and protobuf);
- `sim.log.mavlink_io`: MAVLink missions and telemetry, ArduPilot DataFlash (pymavlink's only
  importer);
- `sim.log.plan_io`: plan.json, written and read back;
- `sim.log.load`: a flight log from any of these files, by its extension.
"""
