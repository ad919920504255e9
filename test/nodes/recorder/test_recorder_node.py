"""In-process tests of the ``recorder`` node: a fresh rclpy Context per test, polling with
generous timeouts (no timing asserts)."""

from __future__ import annotations

import functools
import time

import pytest
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

from drill_sim_ros.bag import BagError, cdr
from drill_sim_ros.bag.reader import BagReader
from drill_sim_ros.nodes.qos import profile_from_qos
from drill_sim_ros.nodes.recorder import RecorderNode, RecorderParameterError

from ..ros_graph import RosGraph


class Graph(RosGraph):
    """One context with a recorder and a probe node (publishers), one executor."""

    def __init__(self, tmp_path, **params):
        super().__init__()
        self.out = tmp_path / params.pop("name", "bag")
        self.probe = self.create_node("probe")
        self.recorder = None
        self.params = {"output": str(self.out), "executor": self.executor_kind, **params}

    def start_recorder(self):
        overrides = [Parameter(k, value=v) for k, v in self.params.items()]
        self.recorder = self.add(RecorderNode(
            context=self.context, parameter_overrides=overrides, use_global_arguments=False
        ))
        return self.recorder

    def recorded(self, topic):
        entry = self.recorder.recorded.get(topic)
        return entry is not None and entry.subscription is not None

    def matched(self, publisher, n=1):
        return publisher.get_subscription_count() >= n

    def close_bag(self):
        self.recorder.close_bag()
        return BagReader(self.out)

@pytest.fixture
def graph(node_factory, tmp_path):
    return functools.partial(node_factory, Graph, tmp_path)


def test_records_raw_bytes_times_and_qos(graph):
    g = graph()
    pub = g.probe.create_publisher(Float64, "/speed", 10)
    js_pub = g.probe.create_publisher(JointState, "/joint_states", 10)
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/speed") and g.recorded("/joint_states"))
    assert g.spin_until(lambda: g.matched(pub) and g.matched(js_pub))
    t_before = time.time_ns()
    for i in range(50):
        pub.publish(Float64(data=i * 0.5))
        js = JointState(name=["top_drive", "bit"], position=[float(i), 0.0])
        js.header.stamp.sec = i
        js_pub.publish(js)
    assert g.spin_until(lambda: rec.count("/speed") >= 50 and rec.count("/joint_states") >= 50)
    reader = g.close_bag()
    assert reader.topics["/speed"].type == "std_msgs/msg/Float64"
    offered = reader.topics["/speed"].offered_qos_profiles
    assert offered == [profile_from_qos(pub.qos_profile)] or offered[0]["reliability"] == "reliable"
    msgs = list(reader.messages(["/speed"]))
    assert [deserialize_message(m.data, Float64).data for m in msgs] == [i * 0.5 for i in range(50)]
    for m in msgs:
        value = deserialize_message(m.data, Float64).data
        assert m.data == cdr.encode_float64(value)  # exact wire bytes
        assert m.log_time_ns >= t_before and m.publish_time_ns >= t_before
        assert m.publish_time_ns <= m.log_time_ns  # source stamp, then receive stamp
    states = [deserialize_message(m.data, JointState) for m in reader.messages(["/joint_states"])]
    assert [s.header.stamp.sec for s in states] == list(range(50))
    assert states[3].name == ["top_drive", "bit"] and list(states[3].position) == [3.0, 0.0]
    assert (g.out / "metadata.yaml").is_file()


def test_discovers_topics_that_appear_later(graph):
    g = graph()
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/rosout"))  # already there at start
    late = g.probe.create_publisher(String, "/late_topic", 10)
    assert g.spin_until(lambda: g.recorded("/late_topic"))
    assert g.spin_until(lambda: g.matched(late))
    for i in range(5):
        late.publish(String(data=f"hello {i}"))
    assert g.spin_until(lambda: rec.count("/late_topic") >= 5)
    reader = g.close_bag()
    assert reader.topics["/late_topic"].message_count == 5
    assert reader.topics["/late_topic"].type == "std_msgs/msg/String"


def test_topic_filter_and_hidden_topics(graph):
    g = graph(topics=["wanted"])
    keep = g.probe.create_publisher(Float64, "/wanted", 10)
    skip = g.probe.create_publisher(Float64, "/unwanted", 10)
    rec = g.start_recorder()
    assert rec.wanted == {"/wanted"}
    assert g.spin_until(lambda: g.matched(keep))
    for i in range(3):
        keep.publish(Float64(data=float(i)))
        skip.publish(Float64(data=float(i)))
    assert g.spin_until(lambda: rec.messages >= 3)
    reader = g.close_bag()
    assert set(reader.topics) == {"/wanted"}
    assert skip.get_subscription_count() == 0


def test_all_topics_skip_hidden(graph):
    g = graph()
    hidden = g.probe.create_publisher(Float64, "/_hidden/x", 10)
    shown = g.probe.create_publisher(Float64, "/shown", 10)
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/shown"))
    assert "/_hidden/x" not in rec.recorded
    del hidden, shown


def test_transient_local_publisher_latched_message_recorded(graph):
    g = graph()
    latched = QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
    )
    pub = g.probe.create_publisher(String, "/config_latched", latched)
    pub.publish(String(data="published before the recorder existed"))
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/config_latched"))
    assert rec.recorded["/config_latched"].request["durability"] == "transient_local"
    assert g.spin_until(lambda: rec.count("/config_latched") >= 1)
    reader = g.close_bag()
    (profile,) = reader.topics["/config_latched"].offered_qos_profiles
    assert profile["durability"] == "transient_local"
    assert reader.topics["/config_latched"].message_count == 1


def test_best_effort_and_mixed_publishers(graph):
    g = graph()
    be = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    pub_be = g.probe.create_publisher(Float64, "/be", be)
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/be"))
    assert rec.recorded["/be"].request["reliability"] == "best_effort"
    # a reliable publisher joins a topic first recorded reliable: still reliable
    pub_rel = g.probe.create_publisher(Float64, "/mixed", 10)
    assert g.spin_until(lambda: g.recorded("/mixed"))
    assert rec.recorded["/mixed"].request["reliability"] == "reliable"
    # then a best-effort one: the recorder re-subscribes best effort to reach both
    pub_mixed_be = g.probe.create_publisher(Float64, "/mixed", be)
    assert g.spin_until(lambda: rec.recorded["/mixed"].request["reliability"] == "best_effort")
    assert g.spin_until(
        lambda: g.matched(pub_rel) and g.matched(pub_mixed_be) and g.matched(pub_be)
    )
    pub_mixed_be.publish(Float64(data=1.0))
    pub_rel.publish(Float64(data=2.0))
    assert g.spin_until(lambda: rec.count("/mixed") >= 2)
    reader = g.close_bag()
    reliabilities = sorted(p["reliability"] for p in reader.topics["/mixed"].offered_qos_profiles)
    assert reliabilities == ["best_effort", "reliable"]


def test_sim_time_log_times(graph):
    g = graph(use_sim_time=True)
    clock_pub = g.probe.create_publisher(Clock, "/clock", 10)
    data = g.probe.create_publisher(Float64, "/sim_data", 10)
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/sim_data") and g.matched(data))
    assert g.spin_until(lambda: g.matched(clock_pub))
    stamp = Clock()
    stamp.clock.sec = 42
    clock_pub.publish(stamp)
    assert g.spin_until(lambda: rec.get_clock().now().nanoseconds == 42 * 10**9)
    data.publish(Float64(data=1.0))
    assert g.spin_until(lambda: rec.count("/sim_data") >= 1)
    reader = g.close_bag()
    (msg,) = list(reader.messages(["/sim_data"]))
    assert msg.log_time_ns == 42 * 10**9
    if g.executor_kind == "events":  # no message info: the log time stands for both
        assert msg.publish_time_ns == msg.log_time_ns
    else:
        assert msg.publish_time_ns > 42 * 10**9  # the source stamp is wall time


def test_split_by_duration(graph):
    g = graph(max_bag_duration=0.2, topics=["/split"])
    pub = g.probe.create_publisher(Float64, "/split", 10)
    rec = g.start_recorder()
    assert g.spin_until(lambda: g.recorded("/split") and g.matched(pub))
    for i in range(12):
        pub.publish(Float64(data=float(i)))
        g.spin_for(0.05)
    assert g.spin_until(lambda: rec.messages >= 12)
    reader = g.close_bag()
    assert len(reader.files) >= 2
    assert reader.message_count == 12


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"compression": "lzma"}, "compression"),
        ({"max_bag_duration": -1.0}, "max_bag_duration"),
        ({"max_bag_size": "big"}, "max_bag_size"),
        ({"topics": [1, 2]}, "topics"),
    ],
)
def test_bad_parameters(graph, params, match):
    g = graph(**params)
    with pytest.raises(RecorderParameterError, match=match) as exc:
        g.start_recorder()
    assert "\n" not in str(exc.value)


def test_refuses_existing_output(graph, tmp_path):
    (tmp_path / "exists").mkdir()
    g = graph(name="exists")
    with pytest.raises(BagError, match="already exists"):
        g.start_recorder()


def test_use_sim_time_cannot_change_while_recording(graph):
    g = graph()
    rec = g.start_recorder()
    (result,) = rec.set_parameters([Parameter("use_sim_time", value=True)])
    assert not result.successful and "use_sim_time is read at start-up" in result.reason
    assert rec.get_parameter("use_sim_time").value is False
    assert not rec.get_clock().ros_time_is_active  # the clock did not switch either
    assert rec.set_parameters([Parameter("use_sim_time", value=False)])[0].successful
