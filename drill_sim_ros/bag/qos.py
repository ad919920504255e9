"""QoS profiles as plain dicts, in the form rosbag2 (Jazzy, metadata version 9) stores them.

One profile is::

    {"history": "keep_last", "depth": 10, "reliability": "reliable",
     "durability": "volatile", "deadline": {"sec": 9223372036, "nsec": 854775807},
     "lifespan": {...}, "liveliness": "automatic",
     "liveliness_lease_duration": {...}, "avoid_ros_namespace_conventions": False}

Version 9 writes the four policies as the lowercase rmw names (``keep_last``, ``keep_all``,
``system_default``, ``reliable``, ``best_effort``, ``best_available``, ``transient_local``,
``volatile``, ``automatic``, ``manual_by_topic``, ``unknown``); versions <= 8 wrote the rmw
enum integers, which :func:`normalize_profile` still accepts (as rosbag2's reader does).
Durations are ``{sec, nsec}``; "infinite" (what the ROS graph reports for an unset deadline,
lifespan or lease) is ``{sec: 9223372036, nsec: 854775807}``, i.e. INT64_MAX nanoseconds.

The list of profiles goes into metadata.yaml as a YAML list and into the MCAP channel
metadata ``offered_qos_profiles`` as the same YAML list dumped to a string. No rclpy here: the
nodes convert to and from ``rclpy.qos.QoSProfile``.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping
from typing import Any

import yaml

from .errors import BagError

__all__ = [
    "DURABILITY",
    "HISTORY",
    "INFINITE",
    "LIVELINESS",
    "RELIABILITY",
    "UNSPECIFIED",
    "adapt_request_to_offers",
    "discovered_profile",
    "dump_profiles",
    "duration_ns",
    "make_profile",
    "normalize_profile",
    "parse_profiles",
    "publisher_profile",
]

INT64_MAX = 2**63 - 1
INFINITE: dict[str, int] = {"sec": INT64_MAX // 1_000_000_000, "nsec": INT64_MAX % 1_000_000_000}
UNSPECIFIED: dict[str, int] = {"sec": 0, "nsec": 0}

# rmw enum integer -> rosbag2 v9 name (rmw/types.h, Jazzy)
HISTORY = {0: "system_default", 1: "keep_last", 2: "keep_all", 3: "unknown"}
RELIABILITY = {
    0: "system_default",
    1: "reliable",
    2: "best_effort",
    3: "unknown",
    4: "best_available",
}
DURABILITY = {
    0: "system_default",
    1: "transient_local",
    2: "volatile",
    3: "unknown",
    4: "best_available",
}
LIVELINESS = {
    0: "system_default",
    1: "automatic",
    3: "manual_by_topic",
    4: "unknown",
    5: "best_available",
}

_POLICIES = {
    "history": HISTORY,
    "reliability": RELIABILITY,
    "durability": DURABILITY,
    "liveliness": LIVELINESS,
}
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")
KEYS = (
    "history",
    "depth",
    "reliability",
    "durability",
    "deadline",
    "lifespan",
    "liveliness",
    "liveliness_lease_duration",
    "avoid_ros_namespace_conventions",
)

# Durations the DDS vendors reported as "infinite" before rmw had RMW_DURATION_INFINITE (Foxy
# bags); rosbag2 maps them to INFINITE when reading, and so do we.
_LEGACY_INFINITE = {
    (0x7FFFFFFF, 0xFFFFFFFF),
    (0x7FFFFFFF, 0x7FFFFFFF),
    (INT64_MAX // 1_000_000_000, INT64_MAX % 1_000_000_000),
}


def _duration(value: Any, key: str) -> dict[str, int]:
    if value is None:
        return dict(INFINITE)
    if isinstance(value, Mapping):
        try:
            sec, nsec = int(value["sec"]), int(value["nsec"])
        except (KeyError, TypeError, ValueError):
            raise BagError(f"QoS {key}: want {{sec, nsec}}, got {value!r}") from None
    elif isinstance(value, int) and not isinstance(value, bool):
        if value >= INT64_MAX:
            return dict(INFINITE)
        sec, nsec = divmod(value, 1_000_000_000)
    else:
        raise BagError(f"QoS {key}: want {{sec, nsec}} or nanoseconds, got {value!r}")
    if (sec, nsec) in _LEGACY_INFINITE:
        return dict(INFINITE)
    return {"sec": sec, "nsec": nsec}


def _policy(value: Any, key: str) -> str:
    names = _POLICIES[key]
    if isinstance(value, bool):
        raise BagError(f"QoS {key}: invalid value {value!r}")
    if isinstance(value, int):
        if value not in names:
            raise BagError(f"QoS {key}: invalid value {value!r}")
        return names[value]
    text = str(value).strip().lower()
    if text not in names.values():
        raise BagError(f"QoS {key}: invalid value {value!r} (want one of {sorted(names.values())})")
    return text


def duration_ns(value: Mapping[str, int]) -> int:
    """``{sec, nsec}`` -> nanoseconds (INFINITE -> INT64_MAX)."""
    return min(int(value["sec"]) * 1_000_000_000 + int(value["nsec"]), INT64_MAX)


def make_profile(
    *,
    history: str | int = "keep_last",
    depth: int = 10,
    reliability: str | int = "reliable",
    durability: str | int = "volatile",
    deadline: Mapping[str, int] | int | None = None,
    lifespan: Mapping[str, int] | int | None = None,
    liveliness: str | int = "automatic",
    liveliness_lease_duration: Mapping[str, int] | int | None = None,
    avoid_ros_namespace_conventions: bool = False,
) -> dict[str, Any]:
    """One profile dict; durations are ``{sec, nsec}``, nanoseconds, or None for infinite."""
    return normalize_profile(
        {
            "history": history,
            "depth": depth,
            "reliability": reliability,
            "durability": durability,
            "deadline": deadline,
            "lifespan": lifespan,
            "liveliness": liveliness,
            "liveliness_lease_duration": liveliness_lease_duration,
            "avoid_ros_namespace_conventions": avoid_ros_namespace_conventions,
        }
    )


def publisher_profile(
    depth: int = 10, *, reliability: str = "reliable", durability: str = "volatile"
) -> dict[str, Any]:
    """What a default ``create_publisher(T, topic, depth)`` offers: keep_last(depth),
    reliable, volatile, infinite deadline/lifespan/lease, automatic liveliness."""
    return make_profile(depth=depth, reliability=reliability, durability=durability)


def discovered_profile(
    reliability: str | int = "reliable", durability: str | int = "volatile"
) -> dict[str, Any]:
    """A publisher's profile as the ROS graph reports it for a remote endpoint (history
    unknown, depth 0: DDS discovery does not carry history), which is what ``ros2 bag record``
    stores."""
    return make_profile(history="unknown", depth=0, reliability=reliability, durability=durability)


def normalize_profile(profile: Mapping[str, Any]) -> dict[str, Any]:
    """Validate a profile dict (v9 names or legacy integers) and return it in v9 form, with
    the keys in rosbag2's order."""
    if not isinstance(profile, Mapping):
        raise BagError(f"QoS profile must be a mapping, got {type(profile).__name__}")
    unknown = set(profile) - set(KEYS)
    if unknown:
        raise BagError(f"QoS profile has unknown keys: {sorted(unknown)}")
    out: dict[str, Any] = {}
    for key in KEYS:
        value = profile.get(key)
        if key in _POLICIES:
            out[key] = _policy("unknown" if value is None else value, key)
        elif key == "depth":
            try:
                out[key] = int(value or 0)
            except (TypeError, ValueError):
                raise BagError(f"QoS depth: want an integer, got {value!r}") from None
        elif key in _DURATIONS:
            out[key] = _duration(value, key)
        else:
            out[key] = bool(value)
    return out


class NoAliasDumper(yaml.SafeDumper):
    """A SafeDumper that never writes ``&id001`` anchors (rosbag2's yaml-cpp cannot share)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True

    def increase_indent(self, flow: bool = False, indentless: bool = False):
        # indent block sequences under their key, like yaml-cpp does
        return super().increase_indent(flow, False)


def yaml_dump(data: Any, dumper: type[yaml.SafeDumper] = NoAliasDumper) -> str:
    """YAML in block style, keys in insertion order, no aliases (``dumper``: a subclass of
    ``NoAliasDumper`` with more representers)."""
    return yaml.dump(
        data,
        Dumper=dumper,
        default_flow_style=False,
        sort_keys=False,
        allow_unicode=True,
        width=4096,
    )


def dump_profiles(profiles: Iterable[Mapping[str, Any]]) -> str:
    """The list as the YAML string rosbag2 puts in the channel metadata (no trailing newline;
    ``""`` for no profiles)."""
    items = [normalize_profile(p) for p in profiles]
    if not items:
        return ""
    return yaml_dump(items).rstrip("\n")


def parse_profiles(data: str | Iterable[Mapping[str, Any]] | None) -> list[dict[str, Any]]:
    """A YAML string (channel metadata, or pre-v9 metadata.yaml) or a list -> v9 dicts."""
    if data is None or data == "":
        return []
    if isinstance(data, str):
        try:
            loaded = yaml.safe_load(data)
        except yaml.YAMLError as err:
            raise BagError(f"offered_qos_profiles is not valid YAML: {err}") from None
        if loaded is None:
            return []
        data = loaded
    if isinstance(data, Mapping) or not isinstance(data, Iterable):
        raise BagError("offered_qos_profiles must be a list of profiles")
    return [normalize_profile(p) for p in data]


def adapt_request_to_offers(offers: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The subscription profile rosbag2's recorder requests for a topic with these publisher
    profiles: reliable only if every publisher is reliable, transient_local only if every one
    is transient_local; otherwise best_effort / volatile (so it connects to all). With no
    publishers known, rosbag2's default (reliable, volatile)."""
    offers = [normalize_profile(o) for o in offers]
    request = make_profile(
        depth=10,
        deadline=UNSPECIFIED,
        lifespan=UNSPECIFIED,
        liveliness="system_default",
        liveliness_lease_duration=UNSPECIFIED,
    )
    if not offers:
        return request
    if not all(o["reliability"] == "reliable" for o in offers):
        request["reliability"] = "best_effort"
    if all(o["durability"] == "transient_local" for o in offers):
        request["durability"] = "transient_local"
    return request


def adapt_offer_to_recorded_offers(profiles: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The profile replay offers for a topic recorded with these publisher profiles (rosbag2
    play): the recorded one if all agree on the policies that affect compatibility
    (reliability, durability, deadline, liveliness, lease), with history reset to keep_last
    10; otherwise the default publisher profile."""
    items = [normalize_profile(p) for p in profiles]
    if not items:
        return publisher_profile(10)
    keys = ("reliability", "durability", "deadline", "liveliness", "liveliness_lease_duration")
    first = items[0]
    if all(all(p[k] == first[k] for k in keys) for p in items[1:]):
        chosen = copy.deepcopy(first)
        chosen["history"] = "keep_last"
        chosen["depth"] = 10
        return chosen
    return publisher_profile(10)
