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
rebuilds the FlightLog bit for bit. The schema is built here as a FileDescriptorProto (no .proto
file, no protoc); `telemetry_class` is the message class protobuf builds from it.
"""

from __future__ import annotations

import functools
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.timestamp_pb2 import Timestamp

from sim.log.flightlog import FLOAT_COLUMNS

TELEMETRY_SCHEMA = "skysweep.Telemetry"
FORMAT = "skysweep.flightlog/2"  # the flight log format of this writer (sim.log.mcap.reading)
# The double fields of skysweep.Telemetry, field numbers 2, 3, ... in this order.
TELEMETRY_FIELDS: tuple[str, ...] = ("flight_time_s", "flight_time_ns", "primitive", *FLOAT_COLUMNS)
TIMESTAMP_FIELD = 1
_FILE = "skysweep/Telemetry.proto"


def field_numbers() -> dict[str, int]:
    """Field number of each double field of skysweep.Telemetry."""
    return {name: i for i, name in enumerate(TELEMETRY_FIELDS, start=TIMESTAMP_FIELD + 1)}


def _file_proto() -> descriptor_pb2.FileDescriptorProto:
    fd = descriptor_pb2.FileDescriptorProto(
        name=_FILE,
        package="skysweep",
        syntax="proto3",
        dependency=[Timestamp.DESCRIPTOR.file.name],
    )
    msg = fd.message_type.add(name="Telemetry")
    F = descriptor_pb2.FieldDescriptorProto
    msg.field.add(
        name="timestamp",
        number=TIMESTAMP_FIELD,
        label=F.LABEL_OPTIONAL,
        type=F.TYPE_MESSAGE,
        type_name=".google.protobuf.Timestamp",
    )
    for name, no in field_numbers().items():
        msg.field.add(name=name, number=no, label=F.LABEL_OPTIONAL, type=F.TYPE_DOUBLE)
    return fd


@functools.lru_cache(maxsize=1)
def telemetry_descriptor_set() -> bytes:
    """The serialized FileDescriptorSet of skysweep.Telemetry (its Schema record's data)."""
    ts = descriptor_pb2.FileDescriptorProto()
    Timestamp.DESCRIPTOR.file.CopyToProto(ts)
    return descriptor_pb2.FileDescriptorSet(file=[ts, _file_proto()]).SerializeToString()


@functools.lru_cache(maxsize=1)
def telemetry_class() -> Any:
    """The protobuf message class of skysweep.Telemetry."""
    pool = descriptor_pool.DescriptorPool()
    for fd in descriptor_pb2.FileDescriptorSet.FromString(telemetry_descriptor_set()).file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(TELEMETRY_SCHEMA))


def descriptor_set(message_class: Any) -> bytes:
    """The serialized FileDescriptorSet of a protobuf message class (a Schema record's data):
    its file after its dependencies, depth first, each once -- the order and bytes of
    `mcap_protobuf.schema.build_file_descriptor_set`, without importing that module (and the
    mcap writer it brings)."""
    out = descriptor_pb2.FileDescriptorSet()
    seen: set[str] = set()

    def add(fd: Any) -> None:
        for dep in fd.dependencies:
            if dep.name not in seen:
                seen.add(dep.name)
                add(dep)
        fd.CopyToProto(out.file.add())

    add(message_class.DESCRIPTOR.file)
    return out.SerializeToString()
