"""MCAP records (spec: mcap.dev/spec, version 0): one pack/parse pair per record type.

Every record on disk is ``opcode: uint8, length: uint64, content[length]``, little-endian.
Inside a record, strings are ``uint32 length + UTF-8``; byte arrays ``uint32`` (``uint64`` for
chunk records) length + bytes; maps ``uint32 byte length + key/value pairs``. Times are uint64
nanoseconds, offsets and lengths uint64 bytes.

Each record class has ``pack()`` -> the whole record (opcode, length, content) and
``parse(content)`` -> the record, from its content (what follows the 9-byte head). The writer
and the reader both use these, so each record layout is written down exactly once. Maps are
written with their keys sorted. ``parse`` raises ValueError (or struct.error /
UnicodeDecodeError) on malformed content; the reader turns those into one-line BagErrors.

Hot paths use the precompiled structs directly: :data:`MESSAGE_HEAD` (the writer, per
message) and :data:`RECORD_HEAD` / :data:`MESSAGE_FIELDS` (the reader, per record).
"""

from __future__ import annotations

import struct
import sys
import zlib
from array import array
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import IntEnum
from typing import ClassVar

__all__ = [
    "FOOTER_LENGTH",
    "FOOTER_TOTAL",
    "MAGIC",
    "MESSAGE_FIELDS",
    "MESSAGE_HEAD",
    "RECORD_HEAD",
    "Channel",
    "Chunk",
    "ChunkIndex",
    "DataEnd",
    "Footer",
    "Header",
    "Message",
    "MessageIndex",
    "Metadata",
    "MetadataIndex",
    "Opcode",
    "Schema",
    "Statistics",
    "SummaryOffset",
    "record",
]

MAGIC = b"\x89MCAP0\r\n"


class Opcode(IntEnum):
    """The record types of MCAP version 0."""

    HEADER = 0x01
    FOOTER = 0x02
    SCHEMA = 0x03
    CHANNEL = 0x04
    MESSAGE = 0x05
    CHUNK = 0x06
    MESSAGE_INDEX = 0x07
    CHUNK_INDEX = 0x08
    ATTACHMENT = 0x09
    ATTACHMENT_INDEX = 0x0A
    STATISTICS = 0x0B
    METADATA = 0x0C
    METADATA_INDEX = 0x0D
    SUMMARY_OFFSET = 0x0E
    DATA_END = 0x0F


RECORD_HEAD = struct.Struct("<BQ")  # opcode, content length: 9 bytes
# A whole Message record head, opcode and length included (the writer's per-message pack):
# opcode, length, channel_id, sequence, log_time, publish_time; the data follows
MESSAGE_HEAD = struct.Struct("<BQHIQQ")
MESSAGE_FIELDS = struct.Struct("<HIQQ")  # the same fields after the record head: 22 bytes
_CHUNK_FIXED = struct.Struct("<QQQI")  # message start/end time, uncompressed size and CRC
_FOOTER = struct.Struct("<QQI")  # summary_start, summary_offset_start, summary_crc
FOOTER_LENGTH = _FOOTER.size  # content bytes of a Footer record
FOOTER_TOTAL = RECORD_HEAD.size + FOOTER_LENGTH + len(MAGIC)  # footer + closing magic: 37 B

_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_U16_U64 = struct.Struct("<HQ")
_LITTLE_ENDIAN = sys.byteorder == "little"


def record(opcode: int, content: bytes) -> bytes:
    """Opcode, content length and content: one record as it goes on disk."""
    return RECORD_HEAD.pack(opcode, len(content)) + content


# ------------------------------------------------------------------ field encoding


def _string(text: str) -> bytes:
    raw = text.encode("utf-8")
    return _U32.pack(len(raw)) + raw


def _bytes(data: bytes) -> bytes:
    return _U32.pack(len(data)) + data


def _string_map(mapping: Mapping[str, str]) -> bytes:
    body = b"".join(_string(k) + _string(v) for k, v in sorted(mapping.items()))
    return _U32.pack(len(body)) + body


def _u16_u64_map(mapping: Mapping[int, int]) -> bytes:
    body = b"".join(_U16_U64.pack(k, v) for k, v in sorted(mapping.items()))
    return _U32.pack(len(body)) + body


class _Cursor:
    """Sequential little-endian reads from one record's content (ValueError when short)."""

    __slots__ = ("data", "end", "pos")

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = 0
        self.end = len(data)

    def take(self, n: int) -> bytes:
        if n < 0 or self.pos + n > self.end:
            raise ValueError("record content is too short")
        out = self.data[self.pos : self.pos + n]
        self.pos += n
        return out

    def unpack(self, fmt: struct.Struct) -> tuple:
        return fmt.unpack(self.take(fmt.size))

    def u16(self) -> int:
        return _U16.unpack(self.take(2))[0]

    def u32(self) -> int:
        return _U32.unpack(self.take(4))[0]

    def u64(self) -> int:
        return _U64.unpack(self.take(8))[0]

    def string(self) -> str:
        return self.take(self.u32()).decode("utf-8")

    def byte_array(self) -> bytes:
        return self.take(self.u32())

    def string_map(self) -> dict[str, str]:
        sub = _Cursor(self.take(self.u32()))
        out: dict[str, str] = {}
        while sub.pos < sub.end:
            key = sub.string()
            out[key] = sub.string()
        return out

    def u16_u64_map(self) -> dict[int, int]:
        raw = self.take(self.u32())
        if len(raw) % _U16_U64.size:
            raise ValueError("malformed uint16->uint64 map")
        return dict(_U16_U64.iter_unpack(raw))


class _Record:
    """Base of the record classes: ``pack()`` is the record head plus ``content()``."""

    __slots__ = ()
    OPCODE: ClassVar[Opcode]

    def content(self) -> bytes:
        raise NotImplementedError

    def pack(self) -> bytes:
        return record(self.OPCODE, self.content())


# ------------------------------------------------------------------ records


@dataclass(frozen=True, slots=True)
class Header(_Record):
    """First record of a file: the profile (``ros2``) and the writing library."""

    OPCODE: ClassVar[Opcode] = Opcode.HEADER
    profile: str
    library: str

    def content(self) -> bytes:
        return _string(self.profile) + _string(self.library)

    @classmethod
    def parse(cls, content: bytes) -> Header:
        cur = _Cursor(content)
        return cls(cur.string(), cur.string())


@dataclass(frozen=True, slots=True)
class Footer(_Record):
    """Last record: where the summary (and its offsets) start, and the summary CRC-32
    (0 = none; else over the summary section through ``summary_offset_start``)."""

    OPCODE: ClassVar[Opcode] = Opcode.FOOTER
    summary_start: int
    summary_offset_start: int
    summary_crc: int

    def content(self) -> bytes:
        return _FOOTER.pack(self.summary_start, self.summary_offset_start, self.summary_crc)

    @classmethod
    def parse(cls, content: bytes) -> Footer:
        if len(content) != FOOTER_LENGTH:
            raise ValueError("footer record has the wrong length")
        return cls(*_FOOTER.unpack(content))

    @classmethod
    def sealing(cls, summary: bytes, summary_start: int, summary_offset_start: int) -> Footer:
        """The footer that follows ``summary`` (the summary section bytes), CRC included."""
        unsealed = cls(summary_start, summary_offset_start, 0).pack()[: -_U32.size]
        return cls(summary_start, summary_offset_start, zlib.crc32(unsealed, zlib.crc32(summary)))


@dataclass(frozen=True, slots=True)
class Schema(_Record):
    """A message type: ``name`` (e.g. ``std_msgs/msg/Float64``), ``encoding`` (``ros2msg``)
    and ``data`` (the definition text)."""

    OPCODE: ClassVar[Opcode] = Opcode.SCHEMA
    id: int
    name: str
    encoding: str
    data: bytes

    def content(self) -> bytes:
        return _U16.pack(self.id) + _string(self.name) + _string(self.encoding) + _bytes(self.data)

    @classmethod
    def parse(cls, content: bytes) -> Schema:
        cur = _Cursor(content)
        return cls(cur.u16(), cur.string(), cur.string(), cur.byte_array())


@dataclass(frozen=True, slots=True)
class Channel(_Record):
    """A topic: its schema id, ``message_encoding`` (``cdr``) and a string map of metadata
    (rosbag2 puts ``offered_qos_profiles`` and ``topic_type_hash`` there)."""

    OPCODE: ClassVar[Opcode] = Opcode.CHANNEL
    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: dict[str, str] = field(default_factory=dict)

    def content(self) -> bytes:
        return (
            _U16.pack(self.id)
            + _U16.pack(self.schema_id)
            + _string(self.topic)
            + _string(self.message_encoding)
            + _string_map(self.metadata)
        )

    @classmethod
    def parse(cls, content: bytes) -> Channel:
        cur = _Cursor(content)
        return cls(cur.u16(), cur.u16(), cur.string(), cur.string(), cur.string_map())


@dataclass(frozen=True, slots=True)
class Message(_Record):
    """One serialized message; times in ns. (The writer packs the head with
    :data:`MESSAGE_HEAD` directly; this class is the same layout for everyone else.)"""

    OPCODE: ClassVar[Opcode] = Opcode.MESSAGE
    channel_id: int
    sequence: int
    log_time: int
    publish_time: int
    data: bytes

    def content(self) -> bytes:
        return self.pack()[RECORD_HEAD.size :]

    def pack(self) -> bytes:
        head = MESSAGE_HEAD.pack(
            Opcode.MESSAGE,
            MESSAGE_FIELDS.size + len(self.data),
            self.channel_id,
            self.sequence,
            self.log_time,
            self.publish_time,
        )
        return head + self.data

    @classmethod
    def parse(cls, content: bytes) -> Message:
        if len(content) < MESSAGE_FIELDS.size:
            raise ValueError("message record is too short")
        return cls(*MESSAGE_FIELDS.unpack_from(content), content[MESSAGE_FIELDS.size :])


@dataclass(frozen=True, slots=True)
class Chunk(_Record):
    """A block of records (messages, schemas, channels), compressed as ``compression`` says
    (``""`` none, ``zstd``, ``lz4``); the CRC-32 and size are of the uncompressed records."""

    OPCODE: ClassVar[Opcode] = Opcode.CHUNK
    message_start_time: int
    message_end_time: int
    uncompressed_size: int
    uncompressed_crc: int
    compression: str
    records: bytes  # as stored (compressed)

    def _head(self) -> bytes:
        return (
            _CHUNK_FIXED.pack(
                self.message_start_time,
                self.message_end_time,
                self.uncompressed_size,
                self.uncompressed_crc,
            )
            + _string(self.compression)
            + _U64.pack(len(self.records))
        )

    def content(self) -> bytes:
        return self._head() + self.records

    def pack(self) -> bytes:
        head = self._head()
        return b"".join(
            (RECORD_HEAD.pack(Opcode.CHUNK, len(head) + len(self.records)), head, self.records)
        )

    @classmethod
    def parse(cls, content: bytes) -> Chunk:
        chunk, start, size = cls.parse_head(content)
        if start + size > len(content):
            raise ValueError("chunk records overrun the chunk record")
        return chunk.with_records(content[start : start + size])

    @staticmethod
    def records_offset(compression: str) -> int:
        """Bytes of a chunk's content before its records, for this compression name."""
        return _CHUNK_FIXED.size + _U32.size + len(compression.encode("utf-8")) + _U64.size

    @classmethod
    def parse_head(cls, content: bytes) -> tuple[Chunk, int, int]:
        """Everything but the records, from a prefix of the content that holds at least the
        fields before them: (chunk with empty ``records``, their offset in the content, their
        size in bytes)."""
        cur = _Cursor(content)
        start, end, size, crc = cur.unpack(_CHUNK_FIXED)
        compression = cur.string()
        stored = cur.u64()
        return cls(start, end, size, crc, compression, b""), cur.pos, stored

    def with_records(self, records: bytes) -> Chunk:
        return Chunk(
            self.message_start_time,
            self.message_end_time,
            self.uncompressed_size,
            self.uncompressed_crc,
            self.compression,
            records,
        )


@dataclass(frozen=True, slots=True)
class MessageIndex(_Record):
    """Where one channel's messages are in the preceding chunk: ``records`` is a flat uint64
    array of (log_time ns, offset into the uncompressed records) pairs."""

    OPCODE: ClassVar[Opcode] = Opcode.MESSAGE_INDEX
    channel_id: int
    records: array  # array("Q"): log_time, offset, log_time, offset, ...

    def content(self) -> bytes:
        if _LITTLE_ENDIAN:
            raw = self.records.tobytes()
        else:
            swapped = array("Q", self.records)
            swapped.byteswap()
            raw = swapped.tobytes()
        return _U16.pack(self.channel_id) + _U32.pack(len(raw)) + raw

    @classmethod
    def parse(cls, content: bytes) -> MessageIndex:
        cur = _Cursor(content)
        channel_id = cur.u16()
        raw = cur.byte_array()
        if len(raw) % 16:
            raise ValueError("malformed message index")
        records = array("Q", raw)
        if not _LITTLE_ENDIAN:
            records.byteswap()
        return cls(channel_id, records)


@dataclass(frozen=True, slots=True)
class ChunkIndex(_Record):
    """Summary entry for one chunk: its time range (ns), where the chunk record starts and how
    long it is, where each channel's Message Index record is, and the chunk's sizes."""

    OPCODE: ClassVar[Opcode] = Opcode.CHUNK_INDEX
    message_start_time: int
    message_end_time: int
    chunk_start_offset: int
    chunk_length: int
    message_index_offsets: dict[int, int]  # channel id -> file offset of its Message Index
    message_index_length: int  # bytes of all Message Index records after the chunk
    compression: str
    compressed_size: int
    uncompressed_size: int

    def content(self) -> bytes:
        return (
            _U64.pack(self.message_start_time)
            + _U64.pack(self.message_end_time)
            + _U64.pack(self.chunk_start_offset)
            + _U64.pack(self.chunk_length)
            + _u16_u64_map(self.message_index_offsets)
            + _U64.pack(self.message_index_length)
            + _string(self.compression)
            + _U64.pack(self.compressed_size)
            + _U64.pack(self.uncompressed_size)
        )

    @classmethod
    def parse(cls, content: bytes) -> ChunkIndex:
        cur = _Cursor(content)
        start, end, offset, length = cur.u64(), cur.u64(), cur.u64(), cur.u64()
        offsets = cur.u16_u64_map()
        index_length = cur.u64()
        compression = cur.string()
        compressed, uncompressed = cur.u64(), cur.u64()
        return cls(
            start, end, offset, length, offsets, index_length, compression, compressed, uncompressed
        )


@dataclass(frozen=True, slots=True)
class Statistics(_Record):
    """Counts for the whole file, its message time range (ns; 0, 0 when it has no messages)
    and the message count per channel id."""

    OPCODE: ClassVar[Opcode] = Opcode.STATISTICS
    message_count: int
    schema_count: int
    channel_count: int
    attachment_count: int
    metadata_count: int
    chunk_count: int
    message_start_time: int
    message_end_time: int
    channel_message_counts: dict[int, int]

    def content(self) -> bytes:
        return (
            _U64.pack(self.message_count)
            + _U16.pack(self.schema_count)
            + _U32.pack(self.channel_count)
            + _U32.pack(self.attachment_count)
            + _U32.pack(self.metadata_count)
            + _U32.pack(self.chunk_count)
            + _U64.pack(self.message_start_time)
            + _U64.pack(self.message_end_time)
            + _u16_u64_map(self.channel_message_counts)
        )

    @classmethod
    def parse(cls, content: bytes) -> Statistics:
        cur = _Cursor(content)
        return cls(
            cur.u64(),
            cur.u16(),
            cur.u32(),
            cur.u32(),
            cur.u32(),
            cur.u32(),
            cur.u64(),
            cur.u64(),
            cur.u16_u64_map(),
        )


@dataclass(frozen=True, slots=True)
class Metadata(_Record):
    """A named string map; rosbag2 stores its metadata.yaml text as ``rosbag2`` /
    ``serialized_metadata``."""

    OPCODE: ClassVar[Opcode] = Opcode.METADATA
    name: str
    metadata: dict[str, str]

    def content(self) -> bytes:
        return _string(self.name) + _string_map(self.metadata)

    @classmethod
    def parse(cls, content: bytes) -> Metadata:
        cur = _Cursor(content)
        return cls(cur.string(), cur.string_map())


@dataclass(frozen=True, slots=True)
class MetadataIndex(_Record):
    """Summary entry for one Metadata record: its file offset and length (whole record)."""

    OPCODE: ClassVar[Opcode] = Opcode.METADATA_INDEX
    offset: int
    length: int
    name: str

    def content(self) -> bytes:
        return _U64.pack(self.offset) + _U64.pack(self.length) + _string(self.name)

    @classmethod
    def parse(cls, content: bytes) -> MetadataIndex:
        cur = _Cursor(content)
        return cls(cur.u64(), cur.u64(), cur.string())


_SUMMARY_OFFSET = struct.Struct("<BQQ")


@dataclass(frozen=True, slots=True)
class SummaryOffset(_Record):
    """Where the summary's group of ``group_opcode`` records starts, and its length in bytes."""

    OPCODE: ClassVar[Opcode] = Opcode.SUMMARY_OFFSET
    group_opcode: int
    group_start: int
    group_length: int

    def content(self) -> bytes:
        return _SUMMARY_OFFSET.pack(self.group_opcode, self.group_start, self.group_length)

    @classmethod
    def parse(cls, content: bytes) -> SummaryOffset:
        return cls(*_SUMMARY_OFFSET.unpack(content))


@dataclass(frozen=True, slots=True)
class DataEnd(_Record):
    """End of the data section; its CRC-32 (0 = not computed)."""

    OPCODE: ClassVar[Opcode] = Opcode.DATA_END
    data_section_crc: int = 0

    def content(self) -> bytes:
        return _U32.pack(self.data_section_crc)

    @classmethod
    def parse(cls, content: bytes) -> DataEnd:
        return cls(_U32.unpack(content)[0])
