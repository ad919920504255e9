"""rosbag2 ``metadata.yaml`` (version 9): build, dump (no aliases), load and validate."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from . import qos as qos_mod
from .errors import BagError

__all__ = [
    "METADATA_FILENAME",
    "METADATA_VERSION",
    "FileStats",
    "TopicStats",
    "build_metadata",
    "dump_metadata",
    "load_metadata",
    "parse_metadata",
]

METADATA_FILENAME = "metadata.yaml"
METADATA_VERSION = 9
TOP_KEY = "rosbag2_bagfile_information"
NO_MESSAGES_START = 2**63 - 1  # rosbag2's starting_time when a bag holds no message

# every key rosbag2's reader requires for a version-9 file, in the order rosbag2 writes them
REQUIRED_KEYS = (
    "version",
    "storage_identifier",
    "duration",
    "starting_time",
    "message_count",
    "topics_with_message_count",
    "compression_format",
    "compression_mode",
    "relative_file_paths",
    "files",
    "custom_data",
    "ros_distro",
)


@dataclass
class TopicStats:
    name: str
    type: str
    offered_qos_profiles: list[dict[str, Any]] = field(default_factory=list)
    type_description_hash: str = ""
    serialization_format: str = "cdr"
    message_count: int = 0


@dataclass
class FileStats:
    path: str  # relative to the bag directory
    message_count: int = 0
    start_ns: int | None = None
    end_ns: int | None = None

    def add(self, count: int, start_ns: int, end_ns: int) -> None:
        if count <= 0:
            return
        self.message_count += count
        self.start_ns = start_ns if self.start_ns is None else min(self.start_ns, start_ns)
        self.end_ns = end_ns if self.end_ns is None else max(self.end_ns, end_ns)

    @property
    def duration_ns(self) -> int:
        if self.start_ns is None or self.end_ns is None:
            return 0
        return self.end_ns - self.start_ns


def _span(files: Iterable[FileStats]) -> tuple[int, int]:
    starts = [f.start_ns for f in files if f.start_ns is not None]
    ends = [f.end_ns for f in files if f.end_ns is not None]
    if not starts:
        return NO_MESSAGES_START, 0
    return min(starts), max(ends) - min(starts)


def build_metadata(
    topics: Iterable[TopicStats],
    files: Iterable[FileStats],
    *,
    ros_distro: str = "jazzy",
    storage_identifier: str = "mcap",
    custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The inner ``rosbag2_bagfile_information`` mapping, keys in rosbag2's order.

    Chunk compression inside MCAP is a storage detail, so ``compression_format`` and
    ``compression_mode`` stay empty (as with ``ros2 bag record --storage-preset-profile``).
    """
    files = list(files)
    topics = list(topics)
    start, duration = _span(files)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": storage_identifier,
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.message_count for f in files),
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": [
                        qos_mod.normalize_profile(p) for p in t.offered_qos_profiles
                    ],
                    "type_description_hash": t.type_description_hash,
                },
                "message_count": t.message_count,
            }
            for t in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [
            {
                "path": f.path,
                "starting_time": {
                    "nanoseconds_since_epoch": NO_MESSAGES_START
                    if f.start_ns is None
                    else f.start_ns
                },
                "duration": {"nanoseconds": f.duration_ns},
                "message_count": f.message_count,
            }
            for f in files
        ],
        "custom_data": dict(custom_data) if custom_data else None,
        "ros_distro": ros_distro,
    }


class _Dumper(qos_mod.NoAliasDumper):
    pass


def _represent_none(dumper: yaml.SafeDumper, _data: None) -> yaml.Node:
    return dumper.represent_scalar("tag:yaml.org,2002:null", "~")


def _represent_str(dumper: yaml.SafeDumper, data: str) -> yaml.Node:
    if data == "":
        return dumper.represent_scalar("tag:yaml.org,2002:str", "", style='"')
    return dumper.represent_str(data)


_Dumper.add_representer(type(None), _represent_none)
_Dumper.add_representer(str, _represent_str)


def dump_yaml(data: Any) -> str:
    """metadata.yaml text: qos.yaml_dump with rosbag2's ``~`` and ``""`` scalars."""
    return qos_mod.yaml_dump(data, dumper=_Dumper)


def dump_metadata(inner: Mapping[str, Any], *, top_key: bool = True) -> str:
    """YAML text of the metadata: with the top key for metadata.yaml, without it for the MCAP
    ``rosbag2`` metadata record (``serialized_metadata``)."""
    return dump_yaml({TOP_KEY: dict(inner)} if top_key else dict(inner))


def write_metadata_file(bag_dir: Path, inner: Mapping[str, Any]) -> Path:
    """Write ``metadata.yaml`` atomically (temp file + rename)."""
    target = Path(bag_dir) / METADATA_FILENAME
    tmp = target.with_name(METADATA_FILENAME + ".tmp")
    tmp.write_text(dump_metadata(inner), encoding="utf-8")
    tmp.replace(target)
    return target


def parse_metadata(doc: Any, source: str = METADATA_FILENAME) -> dict[str, Any]:
    """Validate a loaded metadata document (with or without the top key); return the inner
    mapping with QoS normalized to v9 dicts. Raises BagError on anything rosbag2 rejects."""
    if isinstance(doc, Mapping) and TOP_KEY in doc:
        doc = doc[TOP_KEY]
    if not isinstance(doc, Mapping):
        raise BagError(f"{source}: no {TOP_KEY} mapping")
    version = doc.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise BagError(f"{source}: missing or invalid version")
    if version > METADATA_VERSION:
        raise BagError(f"{source}: metadata version {version} is newer than {METADATA_VERSION}")
    wanted = [k for k in REQUIRED_KEYS if _key_since(k) <= version]
    missing = [k for k in wanted if k not in doc]
    if missing:
        raise BagError(f"{source}: missing keys for version {version}: {', '.join(missing)}")
    inner = dict(doc)
    try:
        topics = []
        for entry in doc.get("topics_with_message_count") or []:
            meta = dict(entry["topic_metadata"])
            meta["offered_qos_profiles"] = qos_mod.parse_profiles(meta.get("offered_qos_profiles"))
            meta.setdefault("type_description_hash", "")
            meta.setdefault("serialization_format", "cdr")
            topics.append(
                {"topic_metadata": meta, "message_count": int(entry.get("message_count", 0))}
            )
        inner["topics_with_message_count"] = topics
        inner["relative_file_paths"] = [str(p) for p in doc.get("relative_file_paths") or []]
        inner["files"] = list(doc.get("files") or [])
        int(doc["duration"]["nanoseconds"])
        int(doc["starting_time"]["nanoseconds_since_epoch"])
    except (KeyError, TypeError, ValueError) as err:
        raise BagError(f"{source}: malformed metadata ({type(err).__name__}: {err})") from None
    return inner


def _key_since(key: str) -> int:
    return {
        "compression_format": 3,
        "compression_mode": 3,
        "relative_file_paths": 4,
        "files": 5,
        "custom_data": 6,
        "ros_distro": 8,
    }.get(key, 1)


def load_metadata(bag_dir: Path) -> dict[str, Any]:
    """Read and validate ``<bag_dir>/metadata.yaml``; BagError if missing or invalid."""
    path = Path(bag_dir) / METADATA_FILENAME
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise BagError(f"{path}: no such file") from None
    except OSError as err:
        raise BagError(f"{path}: {err.strerror}") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise BagError(f"{path}: invalid YAML ({first})") from None
    return parse_metadata(doc, str(path))
