"""MCAP binary format constants and small record helpers (spec: mcap.dev/spec, version 0).

Every record is ``opcode: uint8, length: uint64, content[length]``, little-endian. Strings are
``uint32 length + UTF-8``; byte arrays ``uint32`` (or ``uint64`` for chunk/attachment data)
length + bytes; maps ``uint32 byte length + key/value pairs``.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping

MAGIC = b"\x89MCAP0\r\n"

OP_HEADER = 0x01
OP_FOOTER = 0x02
OP_SCHEMA = 0x03
OP_CHANNEL = 0x04
OP_MESSAGE = 0x05
OP_CHUNK = 0x06
OP_MESSAGE_INDEX = 0x07
OP_CHUNK_INDEX = 0x08
OP_ATTACHMENT = 0x09
OP_ATTACHMENT_INDEX = 0x0A
OP_STATISTICS = 0x0B
OP_METADATA = 0x0C
OP_METADATA_INDEX = 0x0D
OP_SUMMARY_OFFSET = 0x0E
OP_DATA_END = 0x0F

RECORD_HEAD = struct.Struct("<BQ")  # opcode, content length
# Message record head, opcode and length included: channel_id, sequence, log_time, publish_time
MESSAGE_HEAD = struct.Struct("<BQHIQQ")
MESSAGE_FIELDS = struct.Struct("<HIQQ")
CHUNK_FIXED = struct.Struct("<QQQI")  # message_start_time, message_end_time, uncompressed, crc
FOOTER_LENGTH = 8 + 8 + 4
FOOTER_TOTAL = 1 + 8 + FOOTER_LENGTH + len(MAGIC)  # footer record + closing magic = 37 bytes

_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")


def u16(value: int) -> bytes:
    return _U16.pack(value)


def u32(value: int) -> bytes:
    return _U32.pack(value)


def u64(value: int) -> bytes:
    return _U64.pack(value)


def string(text: str) -> bytes:
    raw = text.encode("utf-8")
    return _U32.pack(len(raw)) + raw


def byte_array(data: bytes) -> bytes:
    return _U32.pack(len(data)) + data


def string_map(mapping: Mapping[str, str]) -> bytes:
    body = b"".join(string(k) + string(v) for k, v in sorted(mapping.items()))
    return _U32.pack(len(body)) + body


def record(opcode: int, content: bytes) -> bytes:
    return RECORD_HEAD.pack(opcode, len(content)) + content


class Cursor:
    """Sequential little-endian reads from a bytes object (raises ValueError when short)."""

    __slots__ = ("data", "end", "pos")

    def __init__(self, data: bytes, pos: int = 0, end: int | None = None) -> None:
        self.data = data
        self.pos = pos
        self.end = len(data) if end is None else end

    def take(self, n: int) -> bytes:
        if n < 0 or self.pos + n > self.end:
            raise ValueError("record content is too short")
        out = self.data[self.pos : self.pos + n]
        self.pos += n
        return out

    def u8(self) -> int:
        return self.take(1)[0]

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
        size = self.u32()
        sub = Cursor(self.take(size))
        out: dict[str, str] = {}
        while sub.pos < sub.end:
            key = sub.string()
            out[key] = sub.string()
        return out

    def u16_u64_map(self) -> dict[int, int]:
        size = self.u32()
        raw = self.take(size)
        if size % 10:
            raise ValueError("malformed uint16->uint64 map")
        return dict(struct.iter_unpack("<HQ", raw))
