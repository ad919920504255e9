"""In-process tests of the ``replay`` node: a fresh rclpy Context per test, polling with
generous timeouts; timing checked only loosely (ordering and a lower bound on duration)."""

from __future__ import annotations

import functools
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, String

from drill_sim_ros.bag import cdr, qos
from drill_sim_ros.bag.writer import BagWriter
from drill_sim_ros.nodes.replay import (
    ReplayError,
    ReplayNode,
    ReplayParameterError,
)

from ..ros_graph import RosGraph

N = 40
STEP_NS = 10_000_000  # 10 ms between messages: 0.39 s of bag
T0 = 1_700_000_000 * 10**9
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


def _string_cdr(text: str) -> bytes:
    raw = text.encode() + b"\x00"
    return cdr.ENCAPSULATION_LE + len(raw).to_bytes(4, "little") + raw


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / "source"
    with BagWriter(path) as w:
        w.add_topic("/speed", "std_msgs/msg/Float64", [qos.discovered_profile()])
        w.add_topic("/other", "std_msgs/msg/Float64", [qos.discovered_profile()])
        w.add_topic(
            "/latched",
            "std_msgs/msg/String",
            [qos.discovered_profile("reliable", "transient_local")],
        )
        w.write("/latched", _string_cdr("config"), T0)
        for i in range(N):
            w.write("/speed", cdr.encode_float64(float(i)), T0 + i * STEP_NS)
            w.write("/other", cdr.encode_float64(-float(i)), T0 + i * STEP_NS + 1)
    return path


class Player(RosGraph):
    def __init__(self, bag, **params):
        super().__init__()
        self.probe = self.create_node("probe")
        self.got = {"/speed": [], "/other": [], "/latched": [], "/clock": []}
        self.arrival = []
        self.probe.create_subscription(Float64, "/speed", self._speed, RELIABLE)
        self.probe.create_subscription(
            Float64, "/other", lambda m: self.got["/other"].append(m.data), RELIABLE
        )
        self.probe.create_subscription(
            String, "/latched", lambda m: self.got["/latched"].append(m.data), LATCHED
        )
        self.probe.create_subscription(
            Clock,
            "/clock",
            lambda m: self.got["/clock"].append(m.clock.sec * 10**9 + m.clock.nanosec),
            RELIABLE,
        )
        overrides = [Parameter(k, value=v) for k, v in {"bag": str(bag), **params}.items()]
        self.node = self.add(ReplayNode(
            context=self.context,
            parameter_overrides=overrides,
            use_global_arguments=False,
            autostart=False,
        ))

    def _speed(self, msg):
        self.got["/speed"].append(msg.data)
        self.arrival.append(time.monotonic())

    def play(self, until=None):
        pubs = list(self.node.topic_publishers.values())
        if self.node._clock_pub is not None:
            pubs.append(self.node._clock_pub)
        assert self.spin_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs))
        started = time.monotonic()
        self.node.start()
        assert self.spin_until(self.node.done.is_set if until is None else until)
        self.spin_for(0.3)  # let the last messages arrive
        return time.monotonic() - started

@pytest.fixture
def player(node_factory):
    return functools.partial(node_factory, Player)


def test_plays_everything_in_order_with_recorded_spacing(player, bag):
    p = player(bag)
    elapsed = p.play()
    assert p.node.error is None
    assert p.got["/speed"] == [float(i) for i in range(N)]
    assert p.got["/other"] == [-float(i) for i in range(N)]
    assert p.got["/latched"] == ["config"]
    assert p.node.published == 2 * N + 1
    assert elapsed >= (N - 1) * STEP_NS / 1e9 * 0.9  # not faster than recorded
    spread = p.arrival[-1] - p.arrival[0]
    assert spread >= (N - 1) * STEP_NS / 1e9 * 0.8


def test_rate_scales_time(player, bag):
    p = player(bag, rate=4.0)
    p.play()
    assert p.got["/speed"] == [float(i) for i in range(N)]
    spread = p.arrival[-1] - p.arrival[0]
    assert spread >= (N - 1) * STEP_NS / 1e9 / 4 * 0.8
    assert spread < (N - 1) * STEP_NS / 1e9 * 0.9 + 0.5  # clearly faster than rate 1 (loose)


def test_topic_filter_and_start_offset(player, bag):
    p = player(bag, topics=["/speed"], start_offset=0.2)
    assert set(p.node.topic_publishers) == {"/speed"}
    p.play()
    assert p.got["/other"] == [] and p.got["/latched"] == []
    assert p.got["/speed"] == [float(i) for i in range(20, N)]


def test_transient_local_replayed_latched(player, bag):
    p = player(bag, topics=["/latched"])
    pub = p.node.topic_publishers["/latched"]
    assert pub.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    p.play()
    assert p.got["/latched"] == ["config"]


def test_clock_published_from_bag_time(player, bag):
    p = player(bag, clock=True, topics=["/speed"])
    p.play()
    clocks = p.got["/clock"]
    assert p.node.error is None, p.node.error
    assert clocks, "no /clock"
    assert clocks == sorted(clocks)
    assert clocks[0] >= T0 and clocks[-1] == T0 + (N - 1) * STEP_NS
    assert {T0 + i * STEP_NS for i in range(N)} <= set(clocks)


def test_loop_plays_again(player, bag):
    p = player(bag, loop=True, rate=8.0, topics=["/speed"])
    p.play(until=lambda: len(p.got["/speed"]) >= 2 * N + 5)
    p.node.stop()
    assert p.got["/speed"][N : 2 * N] == [float(i) for i in range(N)]
    assert p.node.error is None


def test_truncated_bag_plays_what_can_be_read(player, bag, tmp_path):
    data = (bag / "source_0.mcap").read_bytes()
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "cut_0.mcap").write_bytes(data[: len(data) * 2 // 3])
    p = player(cut, rate=8.0)
    assert any("truncated" in w for w in p.node.warnings)
    p.play()
    assert p.node.error is not None and "truncated" in p.node.error
    # nothing in the first chunk is lost: it is complete (one chunk: cut inside -> nothing)
    assert p.node.published == len(p.got["/speed"]) + len(p.got["/other"]) + len(p.got["/latched"])


@pytest.mark.parametrize(
    ("params", "error", "match"),
    [
        ({"rate": 0.0}, ReplayParameterError, "rate"),
        ({"start_offset": -1.0}, ReplayParameterError, "start_offset"),
        ({"topics": [3]}, ReplayParameterError, "topics"),
        ({"bag": ""}, ReplayParameterError, "bag"),
        ({"bag": "/nonexistent/bag"}, ReplayError, "no such bag"),
    ],
)
def test_bad_input(bag, params, error, match):
    context = Context()
    rclpy.init(context=context)
    try:
        overrides = [Parameter(k, value=v) for k, v in {"bag": str(bag), **params}.items()]
        with pytest.raises(error, match=match) as exc:
            ReplayNode(context=context, parameter_overrides=overrides, use_global_arguments=False)
        assert "\n" not in str(exc.value)
    finally:
        rclpy.try_shutdown(context=context)


def test_unknown_message_type(tmp_path):
    path = tmp_path / "custom"
    with BagWriter(path) as w:
        w.add_topic(
            "/thing",
            "not_a_pkg/msg/Thing",
            [qos.publisher_profile()],
            message_definition="float64 data\n",
            type_description_hash="",
        )
        w.write("/thing", cdr.encode_float64(1.0), 1)
    context = Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(ReplayError, match="not installed"):
            ReplayNode(
                context=context,
                parameter_overrides=[Parameter("bag", value=str(path))],
                use_global_arguments=False,
            )
    finally:
        rclpy.try_shutdown(context=context)
