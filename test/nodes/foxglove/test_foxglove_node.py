"""In-process tests of the ``foxglove`` bridge with a rig, seen by an independent protocol
client (``fox_client``): channels with ros2msg schemas, CDR that decodes to stick-slip, client
publish through the allow-list, and bad input from clients. No timing asserts."""

import base64
import os
import socket
import struct
from concurrent.futures import ThreadPoolExecutor

import pytest
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64, String

from drill_sim_ros.bag.msgdefs import message_definition
from drill_sim_ros.nodes.foxglove import FoxgloveBridgeNode, FoxgloveParameterError
from drill_sim_ros.nodes.rig import RigNode

from ..ros_graph import RosGraph
from .fox_client import FoxgloveClient

FLOAT64 = "std_msgs/msg/Float64"


class Bridge(RosGraph):
    """A rig (4x real time), the bridge on a free port, a probe node, and clients."""

    def __init__(self, *bridge_params, rig=True):
        super().__init__("probe")
        if rig:
            self.add(RigNode(context=self.context, use_global_arguments=False,
                             parameter_overrides=[Parameter("real_time_factor", value=4.0)]))
        self.bridge = self.add(FoxgloveBridgeNode(
            context=self.context, use_global_arguments=False,
            parameter_overrides=[Parameter("port", value=0), *bridge_params]))
        self.clients = []

    def client(self):
        c = FoxgloveClient(self.bridge.url)
        self.clients.append(c)
        return c

    def until(self, client, condition):
        """Spin ROS and read the client until ``condition()``."""
        def check():
            client.poll()
            return condition()
        return self.spin_until(check)

    def close(self):
        for c in self.clients:
            c.close()
        super().close()


@pytest.fixture
def bridge(node_factory):
    return node_factory(Bridge)


def floats(client, sub_id):
    return [deserialize_message(payload, Float64).data for _, payload in client.messages[sub_id]]


def test_channels_schemas_stick_slip_and_client_publish(bridge):
    client = bridge.client()
    assert bridge.until(client, lambda: {"/bit_speed", "/top_drive_speed", "/joint_states",
                                         "/diagnostics"} <= set(client.channels))
    info = client.server_info
    assert "clientPublish" in info["capabilities"] and info["supportedEncodings"] == ["cdr"]
    bit = client.channels["/bit_speed"]
    assert (bit["encoding"], bit["schemaEncoding"], bit["schemaName"]) == ("cdr", "ros2msg",
                                                                           FLOAT64)
    assert bit["schema"] == message_definition(FLOAT64)
    joints = client.channels["/joint_states"]
    assert joints["schema"] == message_definition("sensor_msgs/msg/JointState")
    assert "MSG: std_msgs/Header" in joints["schema"]

    client.subscribe("/bit_speed", 1)
    client.subscribe("/top_drive_speed", 2)
    # Stick-slip: the bit stands still (exactly 0.0) and then overshoots the 50 rad/s drive.
    assert bridge.until(client, lambda: 0.0 in floats(client, 1)
                        and max(floats(client, 1), default=0.0) > 100.0), floats(client, 1)[-20:]

    client.advertise(10, "/cmd_speed", FLOAT64)
    assert bridge.spin_until(lambda: bridge.bridge.client_publications)
    client.publish(10, serialize_message(Float64(data=20.0)))
    assert bridge.until(client, lambda: floats(client, 2)[-1:] == [20.0]), floats(client, 2)[-5:]
    assert bridge.bridge.accepted_client_messages == 1

    # Outside the allow-list, or the wrong type on an allowed topic: refused and told.
    evil = bridge.node.create_subscription(Float64, "/evil", lambda m: None, QoSProfile(depth=10))
    client.advertise(11, "/evil", FLOAT64)
    client.advertise(12, "/cmd_torque", "std_msgs/msg/String")
    assert bridge.until(client, lambda: len(client.statuses) >= 2)
    text = " ".join(s["message"] for s in client.statuses)
    assert "'/evil': not in publish_topics" in text
    assert "/cmd_torque carries std_msgs/msg/Float64, not std_msgs/msg/String" in text
    client.publish(11, serialize_message(Float64(data=99.0)))
    client.publish(12, serialize_message(String(data="x")))
    client.publish(10, b"\x00\x01")  # malformed CDR on an accepted channel
    client.publish(10, serialize_message(Float64(data=25.0)))  # sent after the bad ones
    assert bridge.until(client, lambda: floats(client, 2)[-1:] == [25.0])
    assert bridge.bridge.refused_client_messages == 3
    assert bridge.bridge.accepted_client_messages == 2
    assert evil.get_publisher_count() == 0


def test_rate_limit_keeps_the_newest_message(node_factory):
    bridge = node_factory(Bridge, Parameter("max_rate_hz", value=5.0), rig=False)
    pub = bridge.node.create_publisher(Float64, "/bit_speed", QoSProfile(depth=10))
    client = bridge.client()
    assert bridge.until(client, lambda: "/bit_speed" in client.channels)
    client.subscribe("/bit_speed", 1)
    assert bridge.spin_until(lambda: bridge.bridge.bridged["/bit_speed"].channel.has_sinks())
    sent = 0

    def burst_then_check():
        nonlocal sent
        for _ in range(50):  # faster than 5 Hz: only the newest one of each period goes out
            sent += 1
            pub.publish(Float64(data=float(sent)))
        client.poll()
        return len(floats(client, 1)) >= 3

    assert bridge.spin_until(burst_then_check)
    got = floats(client, 1)
    assert len(got) < sent / 10
    assert got == sorted(got) and all(v % 50 == 0 for v in got[1:]), got


def test_channels_follow_the_publishers(node_factory):
    bridge = node_factory(Bridge, Parameter("topics", value=["*"]), rig=False)
    client = bridge.client()
    bridge.node.create_publisher(Float64, "/_hidden", QoSProfile(depth=10))
    assert bridge.spin_until(lambda: bridge.bridge.count_publishers("/_hidden") == 1)
    pub = bridge.node.create_publisher(Float64, "/appearing", QoSProfile(depth=10))
    assert bridge.until(client, lambda: "/appearing" in client.channels)
    assert "/_hidden" not in client.channels  # hidden topics only when listed
    bridge.node.destroy_publisher(pub)
    assert bridge.until(client, lambda: "/appearing" not in client.channels)
    pub = bridge.node.create_publisher(Float64, "/appearing", QoSProfile(depth=10))
    assert bridge.until(client, lambda: "/appearing" in client.channels)


def raw_handshake(port):
    """A TCP connection that has done the WebSocket upgrade, to send broken frames on."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                  f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                  "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
                  ).encode())
    assert sock.recv(4096).startswith(b"HTTP/1.1 101")
    return sock


def test_bad_clients_do_not_stop_the_bridge(bridge):
    watcher = bridge.client()
    assert bridge.until(watcher, lambda: "/bit_speed" in watcher.channels)
    watcher.subscribe("/bit_speed", 1)
    assert bridge.until(watcher, lambda: len(watcher.messages[1]) >= 5)

    bad = bridge.client()
    for frame in (b"\xff garbage", b"", "{not json", '{"op": "nonsense"}',
                  '{"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 99999}]}',
                  struct.pack("<BI", 1, 4242) + b"\x00" * 12):
        bad.send_raw(frame)
    # A client that disconnects in the middle of a frame: header says 100 bytes, 3 are sent.
    sock = raw_handshake(bridge.bridge.port)
    sock.sendall(bytes([0x82, 0x80 | 100]) + os.urandom(4) + b"abc")
    sock.close()
    # Fifty clients at once.
    with ThreadPoolExecutor(max_workers=50) as pool:
        crowd = list(pool.map(lambda _: bridge.client(), range(50)))
    for c in crowd:
        c.poll(timeout=5.0)
    assert all(c.server_info is not None for c in crowd)
    for c in crowd:
        c.close()

    seen = len(watcher.messages[1])
    assert bridge.until(watcher, lambda: len(watcher.messages[1]) >= seen + 10)
    assert not watcher.closed
    late = bridge.client()  # and new clients still get served
    assert bridge.until(late, lambda: "/bit_speed" in late.channels)


@pytest.mark.parametrize("param, text", [
    (Parameter("port", value=70000), "parameter port: want an integer 0 to 65535"),
    (Parameter("max_rate_hz", value=0.0), "parameter max_rate_hz: want a number > 0"),
    (Parameter("send_buffer_limit", value=0), "parameter send_buffer_limit"),
    (Parameter("topics", value=["bad name!"]), "parameter topics:"),
    (Parameter("host", value=""), "parameter host: want a non-empty string"),
])
def test_bad_parameters_are_one_line_errors(node_factory, param, text):
    graph = node_factory(RosGraph)
    with pytest.raises(FoxgloveParameterError, match=text.replace("(", r"\(")) as err:
        FoxgloveBridgeNode(context=graph.context, use_global_arguments=False,
                           parameter_overrides=[param])
    assert "\n" not in str(err.value)
