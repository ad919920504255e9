"""Hand-written CDR (XCDR1, as ROS 2 Jazzy's Fast DDS puts on the wire) for a few types.

Encoders produce little-endian CDR with the encapsulation header ``00 01 00 00`` and no
trailing padding beyond what the last field needs (exactly what a raw subscription receives).
Alignment is relative to the first byte after the 4-byte header: 4 for 32-bit integers and
string/sequence lengths, 8 for float64. Strings are a uint32 length that counts the
terminating NUL, then the bytes and the NUL. A float64 sequence is aligned to 8 only when it
has elements. Padding bytes are zero.

Types: ``std_msgs/msg/Float64``, ``sensor_msgs/msg/JointState``, ``rosgraph_msgs/msg/Clock``.
Decoders accept both endiannesses and tolerate up to 3 trailing padding bytes; with
``strict=False`` they ignore any trailing bytes (``rclpy.serialization.serialize_message`` can
append 4-8 of them).
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import NamedTuple

from .errors import CdrError

__all__ = [
    "ENCAPSULATION_LE",
    "JointStateData",
    "decode_clock",
    "decode_float64",
    "decode_joint_state",
    "encode_clock",
    "encode_float64",
    "encode_joint_state",
    "split_ns",
]

ENCAPSULATION_LE = b"\x00\x01\x00\x00"
_ENCAP_WORD = 0x0100  # little-endian uint32 whose bytes are 00 01 00 00

_FLOAT64 = struct.Struct("<Id")
_CLOCK = struct.Struct("<IiI")
_FLOAT64_PACK = _FLOAT64.pack
_CLOCK_PACK = _CLOCK.pack


class JointStateData(NamedTuple):
    """A decoded sensor_msgs/msg/JointState."""

    sec: int
    nanosec: int
    frame_id: str
    name: list[str]
    position: list[float]
    velocity: list[float]
    effort: list[float]

    @property
    def stamp_ns(self) -> int:
        return self.sec * 1_000_000_000 + self.nanosec


def split_ns(stamp_ns: int) -> tuple[int, int]:
    """Nanoseconds -> (sec, nanosec) as in builtin_interfaces/msg/Time (nanosec in [0, 1e9))."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return sec, nanosec


# --------------------------------------------------------------------------- encoders


def encode_float64(value: float) -> bytes:
    """std_msgs/msg/Float64 -> 12 bytes of CDR."""
    return _FLOAT64_PACK(_ENCAP_WORD, value)


def encode_clock(sec: int, nanosec: int) -> bytes:
    """rosgraph_msgs/msg/Clock (its builtin_interfaces/Time ``clock``) -> 12 bytes of CDR."""
    return _CLOCK_PACK(_ENCAP_WORD, sec, nanosec)


def _cdr_string(text: str, offset: int) -> tuple[bytes, int]:
    """Bytes of one CDR string placed at ``offset`` (4-aligned before it), and the new offset."""
    if "\x00" in text:
        raise CdrError(f"CDR strings cannot contain NUL characters: {text!r}")
    try:
        raw = text.encode("utf-8") + b"\x00"
    except UnicodeEncodeError as err:
        raise CdrError(f"CDR strings must be valid UTF-8: {err}") from None
    pad = -offset % 4
    out = b"\x00" * pad + struct.pack("<I", len(raw)) + raw
    return out, offset + len(out)


class _JointStateLayout:
    """A precompiled struct for one JointState shape (frame id, names, array lengths)."""

    __slots__ = ("pack",)

    def __init__(self, frame_id: str, names: tuple[str, ...], npos: int, nvel: int, neff: int):
        offset = 8  # stamp: int32 sec + uint32 nanosec
        middle = bytearray()
        piece, offset = _cdr_string(frame_id, offset)
        middle += piece
        pad = -offset % 4
        middle += b"\x00" * pad
        offset += pad
        middle += struct.pack("<I", len(names))
        offset += 4
        for name in names:
            piece, offset = _cdr_string(name, offset)
            middle += piece
        fmt = ["<IiI", f"{len(middle)}s"] if middle else ["<IiI"]
        for count in (npos, nvel, neff):
            pad = -offset % 4
            fmt.append("x" * pad + "I")
            offset += pad + 4
            if count:
                pad = -offset % 8
                fmt.append("x" * pad + f"{count}d")
                offset += pad + 8 * count
        packer = struct.Struct("".join(fmt))
        constant = bytes(middle)
        raw_pack = packer.pack

        def pack(sec, nanosec, position, velocity, effort):
            return raw_pack(
                _ENCAP_WORD,
                sec,
                nanosec,
                constant,
                npos,
                *position,
                nvel,
                *velocity,
                neff,
                *effort,
            )

        self.pack = pack


_LAYOUTS: dict[tuple, _JointStateLayout] = {}


def encode_joint_state(
    sec: int,
    nanosec: int,
    frame_id: str,
    name: Sequence[str],
    position: Sequence[float] = (),
    velocity: Sequence[float] = (),
    effort: Sequence[float] = (),
) -> bytes:
    """sensor_msgs/msg/JointState -> CDR bytes. Repeated shapes reuse a compiled layout."""
    key = (frame_id, tuple(name), len(position), len(velocity), len(effort))
    layout = _LAYOUTS.get(key)
    if layout is None:
        if len(_LAYOUTS) > 256:
            _LAYOUTS.clear()
        layout = _LAYOUTS[key] = _JointStateLayout(*key)
    try:
        return layout.pack(sec, nanosec, position, velocity, effort)
    except struct.error as err:
        raise CdrError(f"cannot encode JointState: {err}") from None


# --------------------------------------------------------------------------- decoders


class _Cursor:
    __slots__ = ("data", "end", "order", "pos")

    def __init__(self, data: bytes | bytearray | memoryview, type_name: str) -> None:
        data = bytes(data)
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise CdrError(f"{type_name}: invalid or unsupported CDR encapsulation header")
        self.order = "<" if data[1] == 1 else ">"
        self.data = data
        self.pos = 4
        self.end = len(data)

    def _align(self, n: int) -> None:
        self.pos += -(self.pos - 4) % n

    def unpack(self, fmt: str, align: int, size: int) -> tuple:
        self._align(align)
        if self.pos + size > self.end:
            raise CdrError("CDR data too short")
        values = struct.unpack_from(self.order + fmt, self.data, self.pos)
        self.pos += size
        return values

    def uint32(self) -> int:
        return self.unpack("I", 4, 4)[0]

    def string(self) -> str:
        length = self.uint32()
        if length == 0 or self.pos + length > self.end:
            raise CdrError("CDR string length out of range")
        raw = self.data[self.pos : self.pos + length]
        self.pos += length
        if raw[-1] != 0:
            raise CdrError("CDR string is not NUL-terminated")
        return raw[:-1].decode("utf-8")

    def float64_seq(self) -> list[float]:
        count = self.uint32()
        if count == 0:
            return []
        if count > self.end:
            raise CdrError("CDR sequence length out of range")
        return list(self.unpack(f"{count}d", 8, 8 * count))

    def finish(self, type_name: str, strict: bool) -> None:
        if strict and self.end - self.pos > 3:
            raise CdrError(f"{type_name}: {self.end - self.pos} unexpected trailing bytes")


def decode_float64(data: bytes | bytearray | memoryview, *, strict: bool = True) -> float:
    """CDR -> the ``data`` field of std_msgs/msg/Float64."""
    cur = _Cursor(data, "std_msgs/msg/Float64")
    (value,) = cur.unpack("d", 8, 8)
    cur.finish("std_msgs/msg/Float64", strict)
    return value


def decode_clock(data: bytes | bytearray | memoryview, *, strict: bool = True) -> tuple[int, int]:
    """CDR rosgraph_msgs/msg/Clock -> (sec, nanosec)."""
    cur = _Cursor(data, "rosgraph_msgs/msg/Clock")
    sec, nanosec = cur.unpack("iI", 4, 8)
    cur.finish("rosgraph_msgs/msg/Clock", strict)
    return sec, nanosec


def decode_joint_state(
    data: bytes | bytearray | memoryview, *, strict: bool = True
) -> JointStateData:
    """CDR sensor_msgs/msg/JointState -> :class:`JointStateData`."""
    cur = _Cursor(data, "sensor_msgs/msg/JointState")
    try:
        sec, nanosec = cur.unpack("iI", 4, 8)
        frame_id = cur.string()
        count = cur.uint32()
        if count > cur.end:
            raise CdrError("CDR sequence length out of range")
        names = [cur.string() for _ in range(count)]
        position = cur.float64_seq()
        velocity = cur.float64_seq()
        effort = cur.float64_seq()
    except (struct.error, UnicodeDecodeError) as err:
        raise CdrError(f"sensor_msgs/msg/JointState: {err}") from None
    cur.finish("sensor_msgs/msg/JointState", strict)
    return JointStateData(sec, nanosec, frame_id, names, position, velocity, effort)
