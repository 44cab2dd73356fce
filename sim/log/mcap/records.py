"""The small MCAP records of a flight log, serialised here (https://mcap.dev/spec, "Records").

Every record is an opcode byte, the length of its content as a little-endian uint64, and the
content: its fields in the spec's order, integers little-endian, a string a uint32 byte length
and its UTF-8 bytes, a map a uint32 byte length and its entries. These are the bytes
`mcap.records` writes (tests compare them record by record); written here so that writing a
log does not import the `mcap` package (its dataclasses cost ~10 ms at every process's first
log, issue 22: sweeps write many short logs). The files are read back with the `mcap` reader.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Mapping

# Opcodes (https://mcap.dev/spec#opcodes)
HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX = 1, 2, 3, 4, 5, 6, 7
CHUNK_INDEX, ATTACHMENT, ATTACHMENT_INDEX, STATISTICS, METADATA = 8, 9, 10, 11, 12
METADATA_INDEX, SUMMARY_OFFSET, DATA_END = 13, 14, 15


def record(opcode: int, content: bytes) -> bytes:
    """A record: opcode, content length (uint64), content."""
    return struct.pack("<BQ", opcode, len(content)) + content


def string(s: str) -> bytes:
    b = s.encode("utf-8")
    return struct.pack("<I", len(b)) + b


def string_map(d: Mapping[str, str]) -> bytes:
    body = b"".join(string(k) + string(v) for k, v in d.items())
    return struct.pack("<I", len(body)) + body


def id_map(d: Mapping[int, int]) -> bytes:
    """A map<uint16, uint64> (channel id to an offset or a count)."""
    body = b"".join(struct.pack("<HQ", k, v) for k, v in d.items())
    return struct.pack("<I", len(body)) + body


def header(profile: str, library: str) -> bytes:
    return record(HEADER, string(profile) + string(library))


def footer(summary_start: int, summary_offset_start: int, summary_crc: int) -> bytes:
    return record(FOOTER, struct.pack("<QQI", summary_start, summary_offset_start, summary_crc))


def schema(sid: int, name: str, encoding: str, data: bytes) -> bytes:
    body = struct.pack("<H", sid) + string(name) + string(encoding)
    return record(SCHEMA, body + struct.pack("<I", len(data)) + data)


def channel(
    cid: int, schema_id: int, topic: str, message_encoding: str, metadata: Mapping[str, str]
) -> bytes:
    body = struct.pack("<HH", cid, schema_id) + string(topic) + string(message_encoding)
    return record(CHANNEL, body + string_map(metadata))


def attachment_parts(
    log_time: int, create_time: int, name: str, media_type: str, data: bytes
) -> tuple[bytes, bytes, bytes]:
    """An Attachment as three parts, written one after the other: the record's head (opcode,
    length, the fields before the data), `data` itself (not copied: plan.json's text is most of
    a log's attachments), and the CRC, the CRC-32 of the content before it."""
    head = struct.pack("<QQ", log_time, create_time) + string(name) + string(media_type)
    head += struct.pack("<Q", len(data))
    crc = zlib.crc32(data, zlib.crc32(head))
    return (
        struct.pack("<BQ", ATTACHMENT, len(head) + len(data) + 4) + head,
        data,
        struct.pack("<I", crc),
    )


def attachment_index(
    offset: int,
    length: int,
    log_time: int,
    create_time: int,
    data_size: int,
    name: str,
    media_type: str,
) -> bytes:
    body = struct.pack("<QQQQQ", offset, length, log_time, create_time, data_size)
    return record(ATTACHMENT_INDEX, body + string(name) + string(media_type))


def metadata(name: str, data: Mapping[str, str]) -> bytes:
    return record(METADATA, string(name) + string_map(data))


def metadata_index(offset: int, length: int, name: str) -> bytes:
    return record(METADATA_INDEX, struct.pack("<QQ", offset, length) + string(name))


def chunk_index(
    *,
    message_start_time: int,
    message_end_time: int,
    chunk_start_offset: int,
    chunk_length: int,
    message_index_offsets: Mapping[int, int],
    message_index_length: int,
    compression: str,
    compressed_size: int,
    uncompressed_size: int,
) -> bytes:
    body = struct.pack(
        "<QQQQ", message_start_time, message_end_time, chunk_start_offset, chunk_length
    )
    body += id_map(message_index_offsets) + struct.pack("<Q", message_index_length)
    body += string(compression) + struct.pack("<QQ", compressed_size, uncompressed_size)
    return record(CHUNK_INDEX, body)


def statistics(
    *,
    message_count: int,
    schema_count: int,
    channel_count: int,
    attachment_count: int,
    metadata_count: int,
    chunk_count: int,
    message_start_time: int,
    message_end_time: int,
    channel_message_counts: Mapping[int, int],
) -> bytes:
    body = struct.pack(
        "<QHIIIIQQ",
        message_count,
        schema_count,
        channel_count,
        attachment_count,
        metadata_count,
        chunk_count,
        message_start_time,
        message_end_time,
    )
    return record(STATISTICS, body + id_map(channel_message_counts))


def summary_offset(group_opcode: int, group_start: int, group_length: int) -> bytes:
    return record(SUMMARY_OFFSET, struct.pack("<BQQ", group_opcode, group_start, group_length))


def data_end(data_section_crc: int) -> bytes:
    return record(DATA_END, struct.pack("<I", data_section_crc))
