"""QoS and message-type glue shared by the recorder and replay nodes.

rosbag2 keeps QoS profiles as plain dicts (:mod:`drill_sim_ros.bag.qos`); these functions
turn them into rclpy ``QoSProfile`` objects and back, and find the generated Python class of
a ``pkg/msg/Type`` name.
"""

from __future__ import annotations

import importlib
from typing import Any

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from ..bag import qos as bag_qos
from .params import NodeParameterError

__all__ = ["chosen", "import_message_type", "profile_from_qos", "qos_from_profile", "topic_list"]


def profile_from_qos(profile: QoSProfile) -> dict[str, Any]:
    """rclpy QoSProfile (e.g. a discovered publisher's) -> rosbag2 v9 profile dict."""

    def ns(duration: Duration) -> int:
        return int(duration.nanoseconds)

    return bag_qos.make_profile(
        history=int(profile.history),
        depth=int(profile.depth),
        reliability=int(profile.reliability),
        durability=int(profile.durability),
        deadline=ns(profile.deadline),
        lifespan=ns(profile.lifespan),
        liveliness=int(profile.liveliness),
        liveliness_lease_duration=ns(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


_HISTORY = {
    "system_default": HistoryPolicy.SYSTEM_DEFAULT,
    "keep_last": HistoryPolicy.KEEP_LAST,
    "keep_all": HistoryPolicy.KEEP_ALL,
}
_RELIABILITY = {
    "system_default": ReliabilityPolicy.SYSTEM_DEFAULT,
    "reliable": ReliabilityPolicy.RELIABLE,
    "best_effort": ReliabilityPolicy.BEST_EFFORT,
    "best_available": getattr(ReliabilityPolicy, "BEST_AVAILABLE", ReliabilityPolicy.RELIABLE),
}
_DURABILITY = {
    "system_default": DurabilityPolicy.SYSTEM_DEFAULT,
    "transient_local": DurabilityPolicy.TRANSIENT_LOCAL,
    "volatile": DurabilityPolicy.VOLATILE,
    "best_available": getattr(DurabilityPolicy, "BEST_AVAILABLE", DurabilityPolicy.VOLATILE),
}
_LIVELINESS = {
    "system_default": LivelinessPolicy.SYSTEM_DEFAULT,
    "automatic": LivelinessPolicy.AUTOMATIC,
    "manual_by_topic": LivelinessPolicy.MANUAL_BY_TOPIC,
    "best_available": getattr(LivelinessPolicy, "BEST_AVAILABLE", LivelinessPolicy.AUTOMATIC),
}
_INT64_MAX = 2**63 - 1


def _duration(value: dict[str, int]) -> Duration:
    ns = bag_qos.duration_ns(value)
    if ns >= _INT64_MAX:
        return Duration(nanoseconds=_INT64_MAX)  # rmw's "infinite"
    return Duration(nanoseconds=ns)


def qos_from_profile(profile: dict[str, Any], *, depth: int | None = None) -> QoSProfile:
    """rosbag2 v9 profile dict -> rclpy QoSProfile ("unknown" policies -> system default)."""
    p = bag_qos.normalize_profile(profile)
    history = _HISTORY.get(p["history"], HistoryPolicy.KEEP_LAST)
    return QoSProfile(
        history=history,
        depth=depth if depth is not None else max(1, p["depth"]),
        reliability=_RELIABILITY.get(p["reliability"], ReliabilityPolicy.SYSTEM_DEFAULT),
        durability=_DURABILITY.get(p["durability"], DurabilityPolicy.SYSTEM_DEFAULT),
        deadline=_duration(p["deadline"]),
        lifespan=_duration(p["lifespan"]),
        liveliness=_LIVELINESS.get(p["liveliness"], LivelinessPolicy.SYSTEM_DEFAULT),
        liveliness_lease_duration=_duration(p["liveliness_lease_duration"]),
        avoid_ros_namespace_conventions=p["avoid_ros_namespace_conventions"],
    )


def import_message_type(type_name: str) -> type:
    """``pkg/msg/Type`` -> the generated Python class (ImportError with one line if absent)."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        raise ImportError(f"not a message type name: {type_name!r}")
    pkg, _, name = parts
    try:
        module = importlib.import_module(f"{pkg}.msg")
        return getattr(module, name)
    except (ImportError, AttributeError):
        raise ImportError(f"message type {type_name} is not installed (no Python module)") from None


def topic_list(value: Any, name: str) -> list[str]:
    """A string-array parameter that may also be given as one string (or left empty)."""
    if value is None or value == "":
        return []
    if isinstance(value, str):
        return [value]
    if isinstance(value, (list, tuple)) or hasattr(value, "tolist"):
        items = list(value)
        if all(isinstance(v, str) for v in items):
            return items
        if not items:
            return []
    raise NodeParameterError(f"parameter {name}: want a list of topic names, got {value!r}")


def chosen(name: str, wanted: set[str] | None) -> bool:
    """Whether a discovered topic is taken: listed in ``wanted``, or, with no list, not
    hidden (no path element starting with ``_``)."""
    if wanted is not None:
        return name in wanted
    return not any(part.startswith("_") for part in name.split("/"))
