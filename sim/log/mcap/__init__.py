"""Flight logs as MCAP files for replay in Foxglove, and their exact reading back.

A simulated coverage flight (the thesis's evaluation flights, 000_1dbc527427ca7ccc ch. 5) is
written as an MCAP file that Foxglove shows with no extension, and read back bit for bit:

- `sim.log.mcap.flight`: `write_flight_mcap`, `FlightMcapWriter` (incremental, atomic); the
  channels (/tf, /pose, /gps, /telemetry, /scene, /geojson), metadata and attachments;
- `sim.log.mcap.reading`: `read_flight_mcap` (the exact FlightLog, older logs too),
  `read_flight_mcap_info`;
- `sim.log.mcap.telemetry`: the `skysweep.Telemetry` schema of /telemetry (named fields);
- `sim.log.mcap.messages`: the per-row messages (/tf, /pose, /gps, /telemetry), the world and
  aircraft frames, the attitude quaternion;
- `sim.log.mcap.scene`: the /scene SceneUpdate (field, obstacles, plan, track, footprints);
- `sim.log.mcap.wire`: the protobuf wire format and MCAP Message records, built in bulk;
- `sim.log.mcap.container`: the chunked, indexed MCAP file, its small records serialised by
  `sim.log.mcap.records`.

These modules are the only importers of mcap, foxglove_schemas_protobuf, google.protobuf and
zstandard in the project (mcap_protobuf, whose schema builder brings the mcap writer in, is
the tests' oracle only: `sim.log.mcap.telemetry.descriptor_set` writes the same schemas).
"""
