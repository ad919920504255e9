"""Message definitions and type hashes from the installed ``share/<pkg>/msg`` files.

rosbag2 stores, per type, one MCAP schema with encoding ``ros2msg`` whose text is the root
``.msg`` file followed by every (transitive) dependency, each once, in sorted order, depth
first: a newline, a line of 80 ``=``, a newline, ``MSG: pkg/Type``, a newline, the text.

Lookups search every prefix of ``AMENT_PREFIX_PATH`` (or ``sys.prefix`` when it is unset) for
``share/<pkg>/msg/<Type>.msg`` and ``.json`` (the latter holds the RIHS01 type hash).
"""

from __future__ import annotations

import functools
import json
import os
import sys
from pathlib import Path

from .errors import UnknownMessageTypeError

__all__ = [
    "dependencies",
    "message_definition",
    "normalize_type",
    "short_type",
    "type_hash",
]

SEPARATOR = "=" * 80

PRIMITIVES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
        # ROS 1 leftovers still accepted by rosidl for .msg files
        "time",
        "duration",
    }
)


def normalize_type(type_name: str) -> tuple[str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into ``(pkg, Type)``."""
    parts = type_name.strip().split("/")
    if len(parts) == 3 and parts[1] == "msg":
        pkg, name = parts[0], parts[2]
    elif len(parts) == 2:
        pkg, name = parts
    else:
        raise UnknownMessageTypeError(
            f"invalid message type name {type_name!r} (want pkg/msg/Type)"
        )
    if not pkg or not name:
        raise UnknownMessageTypeError(
            f"invalid message type name {type_name!r} (want pkg/msg/Type)"
        )
    return pkg, name


def short_type(type_name: str) -> str:
    """``pkg/msg/Type`` -> ``pkg/Type`` (the form used after ``MSG:`` in schema text)."""
    pkg, name = normalize_type(type_name)
    return f"{pkg}/{name}"


def _prefixes() -> tuple[str, ...]:
    raw = os.environ.get("AMENT_PREFIX_PATH", "")
    prefixes = tuple(p for p in raw.split(os.pathsep) if p)
    return prefixes or (sys.prefix,)


@functools.lru_cache(maxsize=512)
def _find_file(prefixes: tuple[str, ...], pkg: str, name: str, suffix: str) -> Path | None:
    for prefix in prefixes:
        candidate = Path(prefix) / "share" / pkg / "msg" / f"{name}{suffix}"
        if candidate.is_file():
            return candidate
    return None


def _locate(prefixes: tuple[str, ...], pkg: str, name: str, suffix: str) -> Path:
    found = _find_file(prefixes, pkg, name, suffix)
    if found is None:
        where = os.pathsep.join(prefixes)
        raise UnknownMessageTypeError(
            f"unknown message type {pkg}/msg/{name}: no share/{pkg}/msg/{name}{suffix} "
            f"under AMENT_PREFIX_PATH={where}"
        )
    return found


@functools.lru_cache(maxsize=512)
def _msg_text(prefixes: tuple[str, ...], pkg: str, name: str) -> str:
    path = _locate(prefixes, pkg, name, ".msg")
    return path.read_text(encoding="utf-8")


def _field_type(line: str) -> str | None:
    """The (array- and bound-stripped) type token of one .msg line, or None."""
    code = line.split("#", 1)[0].strip()
    if not code:
        return None
    token = code.split()[0]
    token = token.split("[", 1)[0]
    token = token.split("<=", 1)[0]
    return token or None


def _direct_dependencies(pkg: str, text: str) -> list[str]:
    deps: set[str] = set()
    for line in text.splitlines():
        token = _field_type(line)
        if token is None or token in PRIMITIVES:
            continue
        if "/" in token:
            dep = short_type(token)
        elif token == "Header":
            dep = "std_msgs/Header"
        else:
            dep = f"{pkg}/{token}"
        deps.add(dep)
    return sorted(deps)


def dependencies(type_name: str) -> list[str]:
    """Direct dependencies of a type, as sorted ``pkg/Type`` names."""
    pkg, name = normalize_type(type_name)
    return _direct_dependencies(pkg, _msg_text(_prefixes(), pkg, name))


@functools.lru_cache(maxsize=256)
def _full_definition(prefixes: tuple[str, ...], root: str) -> str:
    seen: set[str] = set()

    def expand(short: str) -> str:
        pkg, name = normalize_type(short)
        text = _msg_text(prefixes, pkg, name)
        out = [text]
        for dep in _direct_dependencies(pkg, text):
            if dep in seen:
                continue
            seen.add(dep)
            out.append(f"\n{SEPARATOR}\nMSG: {dep}\n")
            out.append(expand(dep))
        return "".join(out)

    return expand(root)


def message_definition(type_name: str) -> str:
    """The rosbag2 ``ros2msg`` schema text for ``pkg/msg/Type`` (cached)."""
    return _full_definition(_prefixes(), short_type(type_name))


@functools.lru_cache(maxsize=512)
def _type_hash(prefixes: tuple[str, ...], pkg: str, name: str) -> str:
    path = _locate(prefixes, pkg, name, ".json")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise UnknownMessageTypeError(f"cannot read type hash from {path}: {err}") from None
    wanted = f"{pkg}/msg/{name}"
    for entry in doc.get("type_hashes", []):
        if entry.get("type_name") == wanted and entry.get("hash_string"):
            return str(entry["hash_string"])
    raise UnknownMessageTypeError(f"{path} holds no type hash for {wanted}")


def type_hash(type_name: str) -> str:
    """The ``RIHS01_...`` type description hash of ``pkg/msg/Type`` (cached)."""
    pkg, name = normalize_type(type_name)
    return _type_hash(_prefixes(), pkg, name)
