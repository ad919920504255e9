"""The ``wits`` node: the rig's drilling data as a WITS level 0 feed over TCP (record 01).

Rig software (a drilling display, a data logger, an advisory system) connects to
``HOST:PORT`` with a plain TCP socket and reads one frame every ``1/rate_hz`` seconds: a
line ``&&``, lines of a four-digit item code and its value, a line ``!!``, CR LF line ends
(``drill_sim_ros.wits``; items and units in docs/wits.md). Parameters (read once at start,
``drill_sim_ros.wits.feed.WITS_PARAMETERS``):

- ``host`` (string, default ``127.0.0.1``; any other address logs a warning: the feed has no
  authentication) and ``port`` (integer, default 12345; 0 = any free port).
- ``rate_hz`` (double, Hz, default 1): frames per second of wall time.
- ``units`` (string, default ``metric``): the unit set (``metric``, ``metric_tonnes``,
  ``metric_kdan``, ``imperial``, ``si``).
- ``source`` (string, default ``auto``): ``surface`` sends the surface sensors'
  ``surface/<channel>`` topics, ``exact`` the rig's exact ones, ``auto`` each surface channel
  while its topic has a publisher, else the exact one.
- ``max_clients`` (integer, default 32) and ``send_buffer_limit`` (integer, bytes, default
  65536 per client; a client that does not read loses its oldest queued frames).

Topics (std_msgs/Float64, SI, reliable keep-last-1 subscriptions): ``bit_depth``,
``hole_depth``, ``block_position``, ``rop``, ``hook_load``, ``string_torque``,
``top_drive_speed``, ``standpipe_pressure``, ``flow_rate`` and ``surface/<channel>`` for
the six surface channels. The subscriptions live on a sampling node that no executor spins:
each frame takes the newest sample of every topic (``take_message``), so the rig's output
rate costs this node no Python work per message. The date (0105) and time (0106) are the
node's ROS clock: sim time with ``use_sim_time: true`` (the rig publishes /clock).
"""

from __future__ import annotations

import contextlib
import sys
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from ..wits import Feed, WitsServer
from ..wits.feed import EXACT_CHANNELS, SURFACE_CHANNELS, WITS_PARAMETERS, settings
from .hosts import bracketed, is_loopback
from .main import run_node
from .params import descriptor, take_overrides

__all__ = ["WitsNode", "main"]

SAMPLE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
#: The surface topics (at most a sensor's 50 Hz) keep every sample between two frames, for
#: the surface WOB's zero.
SURFACE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
SURFACE = "surface"


class WitsNode(Node):
    """The feed; see the module docstring for the parameters."""

    def __init__(self, *, node_name: str = "wits", **node_options: Any) -> None:
        """``node_options`` go to rclpy's Node (context, namespace, parameter_overrides...)."""
        node_options.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(node_name, **node_options)
        self.server: WitsServer | None = None
        self._sampler: Node | None = None
        try:
            self._setup()
        except BaseException:
            self._teardown()
            super().destroy_node()
            raise

    def _setup(self) -> None:
        # ConfigError (a ValueError) names a bad or unknown start-up parameter: exit 2
        self.settings = s = settings(take_overrides(self))
        for spec in WITS_PARAMETERS.values():
            self.declare_parameter(spec.name, s[spec.name], descriptor(spec),
                                   ignore_override=True)
        self.feed = Feed(s["units"], s["source"])
        self._sampler = rclpy.create_node(f"{self.get_name()}_sampler",
                                          namespace=self.get_namespace(), context=self.context,
                                          start_parameter_services=False, enable_rosout=False)
        sub = self._sampler.create_subscription
        self._exact = {name: sub(Float64, name, _never_called, SAMPLE_QOS)
                       for name in EXACT_CHANNELS}
        self._surface = {name: sub(Float64, f"{SURFACE}/{name}", _never_called, SURFACE_QOS)
                         for name in SURFACE_CHANNELS}
        self._surface_topics = {name: self._sampler.resolve_topic_name(f"{SURFACE}/{name}")
                                for name in SURFACE_CHANNELS}
        self.server = WitsServer(s["host"], s["port"], max_clients=s["max_clients"],
                                 buffer_limit=s["send_buffer_limit"])
        self.stats = self.server.stats
        try:
            self.server.start()
        except OSError as exc:  # port in use, unknown host: exit 1
            raise RuntimeError(f"cannot listen on {s['host']}:{s['port']}: "
                               f"{exc.strerror or exc}") from None
        self.address = f"{bracketed(s['host'])}:{self.server.port}"
        if not is_loopback(s["host"]):
            self.get_logger().warning(
                f"listening on {s['host']}: the WITS feed has no authentication; anyone who "
                "can reach this address can read the rig's data")
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._frame_timer = self.create_timer(1.0 / s["rate_hz"], self.send_frame, clock=steady)
        self._ready_text = (f"serving WITS0 record 01 on tcp://{self.address} at "
                            f"{s['rate_hz']:g} Hz ({s['units']} units, source {s['source']})")
        self._ready_timer = self.create_timer(0.0, self._ready, clock=steady)

    def _ready(self) -> None:
        """Say where the feed is once the node spins."""
        self.destroy_timer(self._ready_timer)
        self.get_logger().info(self._ready_text)

    # ------------------------------------------------------------------ frames
    def sample(self) -> None:
        """Take the newest message of every exact topic and every message of the surface
        ones into the feed."""
        for name, subscription in self._exact.items():
            value = _newest(subscription)
            if value is not None:
                self.feed.take_exact(name, value)
        for name, subscription in self._surface.items():
            value = _newest(subscription)
            while value is not None:
                self.feed.take_surface(name, value)
                value = _newest(subscription)

    def live_surface(self) -> set[str]:
        """The surface channels whose topics have a publisher."""
        if self.feed.source != "auto":
            return set()
        return {name for name, topic in self._surface_topics.items()
                if self._sampler.count_publishers(topic) > 0}

    def build_frame(self) -> bytes:
        """Sample the topics and build one frame at the node's clock time."""
        self.sample()
        t = self.get_clock().now().nanoseconds * 1e-9
        return self.feed.frame(t, self.live_surface())

    def send_frame(self) -> None:
        """The frame timer: one frame to every client (errors are logged, not raised)."""
        try:
            if self.server is not None:
                self.server.broadcast(self.build_frame())
        except Exception as exc:  # the EventsExecutor would log a raised one as FATAL
            self.get_logger().error(f"frame not sent: {exc}", throttle_duration_sec=5.0)

    # ------------------------------------------------------------------ shutdown
    def summary(self) -> str:
        """One line: frames, clients, frames dropped from stalled clients, bytes ignored."""
        st = self.stats
        return (f"sent {st.frames} frames; clients: {st.accepted} accepted, {st.refused} "
                f"refused (max_clients), {st.closed} gone; {st.dropped_frames} frames dropped "
                f"from stalled clients; {st.bytes_ignored} bytes from clients ignored")

    def _teardown(self) -> None:
        server, self.server = self.server, None
        if server is not None:
            server.close()
            if self.context.ok():
                self.get_logger().info(self.summary())
            else:  # after SIGINT/SIGTERM: /rosout is gone, the console is not
                print(f"[wits] {self.summary()}", file=sys.stderr)
        sampler, self._sampler = self._sampler, None
        if sampler is not None:
            with contextlib.suppress(Exception):
                sampler.destroy_node()

    def destroy_node(self) -> None:
        self._teardown()
        super().destroy_node()


def _newest(subscription: Any) -> float | None:
    with subscription.handle:
        got = subscription.handle.take_message(Float64, False)
    return None if got is None else float(got[0].data)


def _never_called(_msg: Float64) -> None:
    """The sampling node is never spun: its subscriptions are read by ``take_message``."""




def main(args: list[str] | None = None) -> int:
    """Console entry point ``wits``: 0 after SIGINT/SIGTERM, 2 on bad parameters, 1 if the
    server cannot listen (port in use, unknown host)."""
    return run_node("wits", WitsNode, args, exit_codes=((RuntimeError, 1),))


if __name__ == "__main__":
    sys.exit(main())
