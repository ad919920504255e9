"""QoS glue shared by the recorder and replay: rclpy profiles <-> rosbag2 dicts, topic lists."""

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from drill_sim_ros.bag import qos
from drill_sim_ros.nodes.params import NodeParameterError
from drill_sim_ros.nodes.qos import (
    import_message_type,
    profile_from_qos,
    qos_from_profile,
    topic_list,
)


def test_qos_conversions_round_trip():
    rel_tl = QoSProfile(
        depth=5, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
    )
    d = profile_from_qos(rel_tl)
    assert d["reliability"] == "reliable" and d["durability"] == "transient_local"
    assert d["history"] == "keep_last" and d["depth"] == 5
    back = qos_from_profile(d)
    assert back.reliability == ReliabilityPolicy.RELIABLE
    assert back.durability == DurabilityPolicy.TRANSIENT_LOCAL
    inf = qos_from_profile(qos.discovered_profile())
    assert inf.deadline.nanoseconds == 2**63 - 1
    assert inf.depth == 1


def test_topic_list_and_message_types():
    assert topic_list("", "topics") == [] and topic_list("/a", "topics") == ["/a"]
    assert topic_list(["/a", "b"], "topics") == ["/a", "b"]
    with pytest.raises(NodeParameterError, match="parameter topics: want a list"):
        topic_list([1, 2], "topics")
    assert import_message_type("std_msgs/msg/Float64").__name__ == "Float64"
    with pytest.raises(ImportError, match="not a message type name"):
        import_message_type("std_msgs/Float64")
    with pytest.raises(ImportError, match="is not installed"):
        import_message_type("no_such_pkg/msg/Thing")
