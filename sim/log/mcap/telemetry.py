"""`skysweep.Telemetry`: the protobuf schema of a flight MCAP's `/telemetry` channel.

One message per log row of a simulated coverage flight (the thesis's evaluation flights,
000_1dbc527427ca7ccc ch. 5), one named field per value, each with its unit in its name, so a
Foxglove Plot panel addresses `/telemetry.airspeed_mps` directly (Foxglove decodes a protobuf
channel from the FileDescriptorSet in its Schema record, https://docs.foxglove.dev/docs/
visualization/message-schemas/introduction):

    message Telemetry {
      google.protobuf.Timestamp timestamp = 1;   // UTC: start_time + flight_time
      double flight_time_s = 2;                  // since the flight's start
      double flight_time_ns = 3;                 // the same, integer-valued (exact < 2^53 ns)
      double primitive = 4;                      // index of the trajectory primitive, integer
      double x_m = 5; ... double along_track_m = 30;   // the FlightLog's float columns, in order
    }

Every value is a double: Plot reads them as numbers, the fixed layout is what the bulk encoder
(`sim.log.mcap.wire.Template`) writes, and doubles carry every column exactly, the integer ones
too (`flight_time_ns` below 2^53 ns, 104 days), so `sim.log.mcap.flight.read_flight_mcap`
rebuilds the FlightLog bit for bit. The schema's FileDescriptorProto is built from these names
by `sim.log.mcap.schemas` (which also gives `telemetry_class`, the message class protobuf builds
from it), and stored for the writer in `sim.log.mcap.schema_store`: this module imports no
protobuf.
"""

from __future__ import annotations

from sim.log.flightlog import FLOAT_COLUMNS

TELEMETRY_SCHEMA = "skysweep.Telemetry"
FORMAT = "skysweep.flightlog/2"  # the flight log format of this writer (sim.log.mcap.reading)
# The double fields of skysweep.Telemetry, field numbers 2, 3, ... in this order.
TELEMETRY_FIELDS: tuple[str, ...] = ("flight_time_s", "flight_time_ns", "primitive", *FLOAT_COLUMNS)
TIMESTAMP_FIELD = 1


def field_numbers() -> dict[str, int]:
    """Field number of each double field of skysweep.Telemetry."""
    return {name: i for i, name in enumerate(TELEMETRY_FIELDS, start=TIMESTAMP_FIELD + 1)}
