"""The protobuf schemas of a flight MCAP, from protobuf itself: the source of `schema_store`.

A flight MCAP (`sim.log.mcap.flight`) carries, in each channel's Schema record, the serialized
FileDescriptorSet of its message (Foxglove decodes a protobuf channel from it,
https://docs.foxglove.dev/docs/visualization/message-schemas/introduction): four of Foxglove's
well-known schemas (`foxglove-schemas-protobuf`) and our `skysweep.Telemetry`
(`sim.log.mcap.telemetry`, built here as a FileDescriptorProto: no .proto file, no protoc).

Writing a log does not import protobuf (its runtime and the schema modules cost 15 to 25 ms at a
process's first log, issue 22: a sweep is many short flights), so what the writer needs of
these schemas is stored, generated from this module, in `sim.log.mcap.schema_store`: each
schema's FileDescriptorSet bytes and the field numbers (and one enum) of the messages it
encodes. `python -m sim.log.mcap.schemas` writes that file again (after an upgrade of
foxglove-schemas-protobuf); the tests compare it with `store_text()`.

Here too, for readers and tests: `telemetry_class`, the message class of skysweep.Telemetry.
"""

from __future__ import annotations

import base64
import functools
import json
import sys
from pathlib import Path
from typing import Any

import foxglove_schemas_protobuf
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.GeoJSON_pb2 import GeoJSON
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.LocationFix_pb2 import LocationFix
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.timestamp_pb2 import Timestamp

from sim.atomic import write_text
from sim.log.mcap.telemetry import TELEMETRY_SCHEMA, TIMESTAMP_FIELD, field_numbers

STORE_PATH = Path(__file__).with_name("schema_store.py")
_FILE = "skysweep/Telemetry.proto"
# The schema of each channel the writer declares, by schema name.
CHANNEL_CLASSES: tuple[Any, ...] = (FrameTransform, LocationFix, SceneUpdate, GeoJSON)
# The messages the writer encodes itself, whose field numbers it needs.
ENCODED_CLASSES: tuple[Any, ...] = (
    *CHANNEL_CLASSES,
    Pose,
    Vector3,
    Quaternion,
    Point3,
    Color,
    SceneEntity,
    LinePrimitive,
    TriangleListPrimitive,
    TextPrimitive,
    Timestamp,
)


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


def channel_schemas() -> dict[str, bytes]:
    """Every schema the writer declares: name -> serialized FileDescriptorSet."""
    out = {c.DESCRIPTOR.full_name: descriptor_set(c) for c in CHANNEL_CLASSES}
    out[TELEMETRY_SCHEMA] = telemetry_descriptor_set()
    return out


def encoded_fields() -> dict[str, dict[str, int]]:
    """Field numbers of the messages the writer encodes: message name -> field -> number."""
    return {
        c.DESCRIPTOR.full_name: {f.name: f.number for f in c.DESCRIPTOR.fields}
        for c in ENCODED_CLASSES
    }


def _bytes_literal(name: str, data: bytes) -> list[str]:
    text = base64.b64encode(data).decode("ascii")
    lines = [f"    {json.dumps(name)}: _b64("]
    lines += [f'        "{text[i : i + 88]}"' for i in range(0, len(text), 88)]
    return [*lines, "    ),"]


def installed_version() -> str:
    """The version of the installed foxglove-schemas-protobuf."""
    version = getattr(foxglove_schemas_protobuf, "__version__", None)
    if version is None:
        from importlib.metadata import version as dist_version

        version = dist_version("foxglove-schemas-protobuf")
    return str(version)


def store_text() -> str:
    """The source of `sim.log.mcap.schema_store`, from the installed schemas."""
    version = installed_version()
    out = [
        '"""Generated by `python -m sim.log.mcap.schemas`, from foxglove-schemas-protobuf '
        f"{version}.",
        "Do not edit.",
        "",
        "What a flight MCAP's writer needs of its protobuf schemas without importing protobuf:",
        "`SCHEMAS`, each channel's serialized FileDescriptorSet by schema name; `FIELDS`, the",
        "field numbers of the messages it encodes; `LINE_TYPES`, foxglove.LinePrimitive.Type.",
        '"""',
        "",
        "from binascii import a2b_base64 as _b64",
        "",
        f"FOXGLOVE_SCHEMAS_VERSION = {json.dumps(version)}",
        "SCHEMAS: dict[str, bytes] = {",
    ]
    for name, data in channel_schemas().items():
        out += _bytes_literal(name, data)
    out += ["}", "FIELDS: dict[str, dict[str, int]] = {"]
    for msg, fields in encoded_fields().items():
        out.append(f"    {json.dumps(msg)}: {{")
        out += [f"        {json.dumps(k)}: {v}," for k, v in fields.items()]
        out.append("    },")
    line_types = LinePrimitive.DESCRIPTOR.enum_types_by_name["Type"].values_by_name
    out += ["}", "LINE_TYPES: dict[str, int] = {"]
    out += [f"    {json.dumps(k)}: {v.number}," for k, v in line_types.items()]
    out += ["}", ""]
    return "\n".join(out)


def main() -> int:
    write_text(STORE_PATH, store_text())
    print(f"wrote {STORE_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
