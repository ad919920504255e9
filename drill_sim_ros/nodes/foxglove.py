"""The ``foxglove`` node: a Foxglove WebSocket bridge for the rig (``foxglove-sdk``).

Foxglove (and Lichtblick) connect to ``ws://HOST:PORT`` and get one channel per ROS topic,
with the topic's ``ros2msg`` schema (the text the recorder writes) and the serialized CDR
bytes exactly as received, so they decode ROS messages natively. Parameters (read once at
start; see docs/foxglove.md):

- ``host`` (string, default ``127.0.0.1``; any other address logs a warning: the server has
  no authentication) and ``port`` (integer, default 8765; 0 = any free port).
- ``topics`` (string array): topics to bridge; default the rig's outputs and command topics,
  ``['*']`` every topic discovered (hidden ``_…`` topics only when listed).
- ``max_rate_hz`` (double, Hz, default 50): at most this many messages per topic and second,
  always the newest one.
- ``send_buffer_limit`` (integer, messages, default 1024): per-client send queue; when a
  client does not keep up its oldest queued messages are dropped (the bridge never blocks
  or grows), and each full-queue report of the SDK is counted and logged.
- ``publish_topics`` (string array): the only topics a client may publish on (default the
  rig's command topics); anything else is refused with a warning and a status message to
  the clients, malformed payloads are dropped with a warning.

Each bridged topic has a keep-last-1 raw subscription on a sampling node that no executor
spins: a timer at ``max_rate_hz`` takes the newest sample of every topic a client is
subscribed to, so 1 kHz topics cost no Python work per message. Channels appear when a
topic gets publishers and disappear when it has none. ROS parameters and services are not
bridged.
"""

from __future__ import annotations

import contextlib
import logging
import math
import sys
import threading
from typing import Any

import foxglove
import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message

from .. import catalogue
from ..bag import qos as bag_qos
from ..bag.errors import UnknownMessageTypeError
from ..bag.msgdefs import message_definition
from .hosts import is_loopback
from .main import run_node
from .params import NodeParameterError, declare_executor, plain
from .params import read_only_descriptor as _descriptor
from .qos import chosen, import_message_type, profile_from_qos, qos_from_profile, topic_list

__all__ = ["DEFAULT_PUBLISH_TOPICS", "DEFAULT_TOPICS", "FoxgloveBridgeNode", "main"]

#: The rig's outputs and command topics (relative names), bridged by default (the drilling
#: ones once a rig publishes them).
DEFAULT_TOPICS = (*catalogue.scalar_topics(axial=True), "joint_states", "diagnostics",
                  *catalogue.COMMAND_TOPICS)
#: Topics a client may publish on by default: the rig's commands.
DEFAULT_PUBLISH_TOPICS = catalogue.COMMAND_TOPICS
ALL_TOPICS = "*"
DISCOVERY_PERIOD_S = 0.5
COMMAND_QOS = QoSProfile(depth=10)  # the rig's command subscriptions: reliable, keep last 10
MAX_RATE_HZ = 1000.0
SDK_LOGGER = "foxglove"
OUTBOX_FULL = "outbox for client"  # how foxglove-sdk reports dropping a slow client's messages


class FoxgloveParameterError(NodeParameterError):
    """A start-up parameter has a wrong type or value (one-line message naming it)."""


class _Bridged:
    """One bridged topic: its type, raw subscription, Foxglove channel and counters."""

    __slots__ = ("channel", "forwarded", "msg_type", "publishers", "request", "subscription",
                 "type_name")

    def __init__(self, type_name: str, msg_type: type, channel: foxglove.Channel) -> None:
        self.type_name = type_name
        self.msg_type = msg_type
        self.channel = channel
        self.request: dict[str, Any] | None = None
        self.subscription = None
        self.publishers = 0  # publisher count the subscription's QoS is chosen for
        self.forwarded = 0  # messages sent to the server (which fans them out to clients)


class _ClientPublication:
    """An accepted client channel: where its messages go."""

    __slots__ = ("msg_type", "topic")

    def __init__(self, topic: str, msg_type: type) -> None:
        self.topic = topic
        self.msg_type = msg_type


class _SdkLogHandler(logging.Handler):
    """foxglove-sdk's log records -> the node's ROS logger (client errors as warnings)."""

    def __init__(self, node: FoxgloveBridgeNode) -> None:
        super().__init__(level=logging.INFO)
        self.node = node

    def emit(self, record: logging.LogRecord) -> None:
        if not self.node.context.ok():
            return  # shutting down: /rosout is gone
        text = f"foxglove-sdk: {record.getMessage()}"
        if OUTBOX_FULL in text:
            self.node.outbox_full_reports += 1
            self.node.get_logger().warning(f"{text} (dropping its oldest queued messages)")
        elif record.levelno >= logging.WARNING:  # a client's bad frame is not the bridge's error
            self.node.get_logger().warning(text)
        else:
            self.node.get_logger().info(text)


class FoxgloveBridgeNode(Node):
    """The bridge; see the module docstring for the parameters."""

    def __init__(self, *, node_name: str = "foxglove", **node_options: Any) -> None:
        """``node_options`` go to rclpy's Node (context, namespace, parameter_overrides...)."""
        super().__init__(node_name, **node_options)
        self.server: foxglove.WebSocketServer | None = None
        self._sampler: Node | None = None
        self._log_handler: _SdkLogHandler | None = None
        try:
            self._setup()
        except BaseException:
            self._teardown()
            super().destroy_node()
            raise

    # ------------------------------------------------------------------ set-up
    def _setup(self) -> None:
        text, texts = ParameterType.PARAMETER_STRING, ParameterType.PARAMETER_STRING_ARRAY
        integer, double = ParameterType.PARAMETER_INTEGER, ParameterType.PARAMETER_DOUBLE
        self.declare_parameter("host", "127.0.0.1",
                               _descriptor(text, "address to listen on (no authentication)"))
        self.declare_parameter("port", 8765, _descriptor(integer, "TCP port (0: any free)"))
        self.declare_parameter("topics", list(DEFAULT_TOPICS),
                               _descriptor(texts, "topics to bridge; ['*'] = all", dynamic=True))
        self.declare_parameter("max_rate_hz", 50.0,
                               _descriptor(double, "messages per topic per second [Hz]",
                                           dynamic=True))
        self.declare_parameter("send_buffer_limit", 1024,
                               _descriptor(integer, "messages queued per client [messages]"))
        self.declare_parameter("publish_topics", list(DEFAULT_PUBLISH_TOPICS),
                               _descriptor(texts, "topics clients may publish on",
                                           dynamic=True))
        declare_executor(self)
        host = self._string("host")
        port = self._integer("port", 0, 65535)
        rate = self._rate()
        buffer_limit = self._integer("send_buffer_limit", 1, 2**31 - 1)
        wanted = self._topics("topics")
        self.wanted: set[str] | None = None if wanted == [ALL_TOPICS] else self._resolve(
            "topics", wanted)
        self.publish_topics = self._resolve("publish_topics", self._topics("publish_topics"))
        self.max_rate_hz = rate
        self.bridged: dict[str, _Bridged] = {}
        self.client_publications: dict[tuple[int, int], _ClientPublication] = {}
        self.publishers_by_topic: dict[str, Any] = {}
        self.accepted_client_messages = 0
        self.refused_client_messages = 0
        self.outbox_full_reports = 0
        self._lock = threading.Lock()  # SDK threads (client publish) vs the executor
        self._warned: set[str] = set()
        self._attach_sdk_log()
        self._sampler = rclpy.create_node(f"{self.get_name()}_sampler",
                                          namespace=self.get_namespace(), context=self.context,
                                          start_parameter_services=False, enable_rosout=False)
        self.fox_context = foxglove.Context()
        self.server = foxglove.start_server(
            name="drill_sim_ros", host=host, port=port,
            capabilities=[foxglove.Capability.ClientPublish], server_listener=self,
            supported_encodings=["cdr"], context=self.fox_context,
            message_backlog_size=buffer_limit)
        self.port = self.server.port
        self.url = f"ws://{host}:{self.port}"
        if not is_loopback(host):
            self.get_logger().warning(
                f"listening on {host}: the WebSocket server has no authentication; anyone who "
                "can reach this address can watch the rig and publish its commands")
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery_timer = self.create_timer(DISCOVERY_PERIOD_S, self._discover,
                                                  clock=steady)
        self._sample_timer = self.create_timer(1.0 / rate, self._sample, clock=steady)
        what = "all topics" if self.wanted is None else ", ".join(sorted(self.wanted))
        self._ready_text = (
            f"serving {self.url} (subprotocol foxglove.sdk.v1): {what} at <= {rate:g} Hz; "
            f"clients may publish {', '.join(sorted(self.publish_topics)) or 'nothing'}")
        self._ready_timer = self.create_timer(0.0, self._ready, clock=steady)
        self._discover()

    def _ready(self) -> None:
        """Say where the server is once the node spins (a signal after it stops it cleanly)."""
        self.destroy_timer(self._ready_timer)
        self.get_logger().info(self._ready_text)

    def _attach_sdk_log(self) -> None:
        sdk = logging.getLogger(SDK_LOGGER)
        sdk.propagate = False
        self._log_handler = _SdkLogHandler(self)
        sdk.addHandler(self._log_handler)
        foxglove.set_log_level(logging.INFO)  # takes effect once per process

    def _string(self, name: str) -> str:
        value = self.get_parameter(name).value
        if not isinstance(value, str) or not value.strip():
            raise FoxgloveParameterError(f"parameter {name}: want a non-empty string, "
                                         f"got {value!r}")
        return value.strip()

    def _integer(self, name: str, low: int, high: int) -> int:
        value = self.get_parameter(name).value
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise FoxgloveParameterError(f"parameter {name}: want an integer {low} to {high}, "
                                         f"got {value!r}")
        return value

    def _rate(self) -> float:
        value = self.get_parameter("max_rate_hz").value
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not 0.0 < value <= MAX_RATE_HZ or not math.isfinite(value):
            raise FoxgloveParameterError(
                f"parameter max_rate_hz: want a number > 0 and <= {MAX_RATE_HZ:g} Hz, "
                f"got {value!r}")
        return float(value)

    def _topics(self, name: str) -> list[str]:
        try:
            return topic_list(plain(self.get_parameter(name).value), name)
        except NodeParameterError as exc:
            raise FoxgloveParameterError(str(exc)) from None

    def _resolve(self, name: str, names: list[str]) -> set[str]:
        try:
            return {self.resolve_topic_name(t) for t in names}
        except Exception as exc:  # rclpy's InvalidTopicNameException and friends
            raise FoxgloveParameterError(f"parameter {name}: {exc}") from None

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)

    # ------------------------------------------------------------------ ROS -> Foxglove
    def _discover(self) -> None:
        """Add channels for new topics, re-subscribe on QoS changes, drop vanished ones."""
        if self.server is None:
            return
        try:
            names_and_types = dict(self.get_topic_names_and_types())
        except Exception:  # the context is shutting down
            return
        for name in list(self.bridged):
            if name not in names_and_types or self.count_publishers(name) == 0:
                self._remove(name)
        for name, types in names_and_types.items():
            if not chosen(name, self.wanted):
                continue
            if len(types) != 1:
                self._warn_once(f"types:{name}", f"not bridging {name}: several types {types}")
                continue
            self._update(name, types[0])

    def _update(self, name: str, type_name: str) -> None:
        entry = self.bridged.get(name)
        count = self.count_publishers(name)
        if entry is not None and entry.type_name == type_name and entry.publishers == count:
            return  # nothing changed since the last look
        infos = [i for i in self.get_publishers_info_by_topic(name) if i.topic_type == type_name]
        if not infos:
            return
        if entry is not None and entry.type_name != type_name:
            self._remove(name)
            entry = None
        if entry is None:
            entry = self._add(name, type_name)
            if entry is None:
                return
        entry.publishers = count
        request = bag_qos.adapt_request_to_offers([profile_from_qos(i.qos_profile)
                                                   for i in infos])
        if entry.request is not None and all(
                entry.request[k] == request[k] for k in ("reliability", "durability")):
            return
        if entry.subscription is not None:
            self._sampler.destroy_subscription(entry.subscription)
        entry.request = request
        entry.subscription = self._sampler.create_subscription(
            entry.msg_type, name, _never_called, qos_from_profile(request, depth=1), raw=True)

    def _add(self, name: str, type_name: str) -> _Bridged | None:
        try:
            msg_type = import_message_type(type_name)
            schema = message_definition(type_name)
        except (ImportError, UnknownMessageTypeError) as exc:
            self._warn_once(f"type:{name}", f"not bridging {name}: {exc}")
            return None
        channel = foxglove.Channel(
            name, schema=foxglove.Schema(name=type_name, encoding="ros2msg",
                                         data=schema.encode()),
            message_encoding="cdr", context=self.fox_context)
        entry = self.bridged[name] = _Bridged(type_name, msg_type, channel)
        self.get_logger().info(f"bridging {name} [{type_name}]")
        return entry

    def _remove(self, name: str) -> None:
        entry = self.bridged.pop(name)
        if entry.subscription is not None and self._sampler is not None:
            with contextlib.suppress(Exception):
                self._sampler.destroy_subscription(entry.subscription)
        entry.channel.close()
        if self.context.ok():
            self.get_logger().info(f"closed the channel of {name}")

    def _sample(self) -> None:
        """Forward the newest message of every topic some client is subscribed to."""
        for entry in self.bridged.values():
            if entry.subscription is None or not entry.channel.has_sinks():
                continue
            with entry.subscription.handle:
                got = entry.subscription.handle.take_message(entry.msg_type, True)
            if got is None:
                continue
            data, info = got
            entry.channel.log(data, log_time=info.get("received_timestamp") or None)
            entry.forwarded += 1

    # ------------------------------------------------------------------ Foxglove -> ROS
    # foxglove.websocket.ServerListener callbacks; they run on the SDK's threads.
    def on_client_advertise(self, client: Any, channel: Any) -> None:
        """Accept a client channel on an allowed topic with a CDR-encoded installed type."""
        reason = self._refusal(channel)
        if reason is not None:
            self._refuse(f"client {client.id}: refused to publish on {channel.topic!r}: {reason}")
            return
        topic = self.resolve_topic_name(channel.topic)
        msg_type = import_message_type(channel.schema_name)
        with self._lock:
            if topic not in self.publishers_by_topic:
                self.publishers_by_topic[topic] = self.create_publisher(msg_type, topic,
                                                                        COMMAND_QOS)
            self.client_publications[(client.id, channel.id)] = _ClientPublication(topic,
                                                                                   msg_type)
        self.get_logger().info(f"client {client.id} publishes {topic} [{channel.schema_name}]")

    def _refusal(self, channel: Any) -> str | None:
        try:
            topic = self.resolve_topic_name(channel.topic)
        except Exception:
            return "not a valid topic name"
        if topic not in self.publish_topics:
            return "not in publish_topics"
        if channel.encoding != "cdr":
            return f"encoding {channel.encoding!r} is not 'cdr'"
        try:
            import_message_type(channel.schema_name)
        except ImportError as exc:
            return str(exc)
        types = dict(self.get_topic_names_and_types()).get(topic)
        if types and channel.schema_name not in types:
            return f"{topic} carries {', '.join(types)}, not {channel.schema_name}"
        return None

    def _refuse(self, text: str) -> None:
        """Warn and tell the clients (a status message) that an advertisement is refused."""
        self.get_logger().warning(text)
        if self.server is not None:
            self.server.publish_status(text, foxglove.StatusLevel.Warning)

    def on_client_unadvertise(self, client: Any, client_channel_id: int) -> None:
        """Forget a client channel (the topic's publisher stays for other clients)."""
        with self._lock:
            self.client_publications.pop((client.id, client_channel_id), None)

    def on_message_data(self, client: Any, client_channel_id: int, data: bytes) -> None:
        """Publish a client's CDR message on its accepted topic; drop anything else."""
        with self._lock:
            target = self.client_publications.get((client.id, client_channel_id))
            if target is None:
                self.refused_client_messages += 1
                self.get_logger().warning(
                    f"client {client.id}: dropped a message on channel {client_channel_id}, "
                    "which was not accepted", throttle_duration_sec=1.0)
                return
            try:
                msg = deserialize_message(bytes(data), target.msg_type)
            except Exception as exc:
                self.refused_client_messages += 1
                self.get_logger().warning(
                    f"client {client.id}: dropped a malformed {target.topic} message "
                    f"({len(data)} bytes): {' '.join(str(exc).split()) or type(exc).__name__}",
                    throttle_duration_sec=1.0)
                return
            self.publishers_by_topic[target.topic].publish(msg)
            self.accepted_client_messages += 1

    # ------------------------------------------------------------------ shutdown
    def summary(self) -> str:
        """One line: messages forwarded, client messages accepted and refused, drops."""
        forwarded = sum(e.forwarded for e in self.bridged.values())
        return (f"forwarded {forwarded} messages on {len(self.bridged)} topics; client "
                f"messages: {self.accepted_client_messages} published, "
                f"{self.refused_client_messages} refused; {self.outbox_full_reports} "
                "full send-queue reports")

    def _teardown(self) -> None:
        handler, self._log_handler = self._log_handler, None
        if handler is not None:
            logging.getLogger(SDK_LOGGER).removeHandler(handler)
        server, self.server = self.server, None
        if server is not None:
            server.stop()
            if self.context.ok():
                self.get_logger().info(self.summary())
            else:  # after SIGINT/SIGTERM: /rosout is gone, the console is not
                print(f"[foxglove] {self.summary()}", file=sys.stderr)
        for name in list(getattr(self, "bridged", {})):
            self._remove(name)
        sampler, self._sampler = self._sampler, None
        if sampler is not None:
            sampler.destroy_node()

    def destroy_node(self) -> None:
        self._teardown()
        super().destroy_node()


def _never_called(_data: bytes) -> None:
    """The sampling node is never spun: its subscriptions are read by ``take_message``."""



def main(args: list[str] | None = None) -> int:
    """Console entry point ``foxglove``: 0 after SIGINT/SIGTERM, 2 on bad parameters, 1 if
    the server cannot listen (port in use, unknown host)."""
    return run_node("foxglove", FoxgloveBridgeNode, args,
                    exit_codes=((FoxgloveParameterError, 2), (RuntimeError, 1)))


if __name__ == "__main__":
    sys.exit(main())
