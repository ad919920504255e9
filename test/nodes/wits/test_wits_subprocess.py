"""The ``wits`` executable as a process: it serves frames at ``rate_hz`` with the values of
the topics it hears, warns off loopback, exits 0 on SIGINT/SIGTERM without a traceback, 2
on bad parameters and 1 on a port in use, with one line.

``node_process.NodeProcess`` says which executable runs.
"""

from __future__ import annotations

import re
import signal
import socket
import time
from pathlib import Path

import pytest
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64

from ...wits.wits0 import Client
from ..node_process import TIMEOUT, NodeProcess
from ..ros_graph import RosGraph

SERVING = r"serving WITS0 record 01 on tcp://([\d.]+):(\d+)"


class WitsProcess(NodeProcess):
    """A running feed."""

    def __init__(self, tmp_path: Path, *params: str) -> None:
        super().__init__("wits", tmp_path, *params)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_serves_the_topics_it_hears_and_stops_cleanly(node_factory, tmp_path, sig):
    feed = node_factory(WitsProcess, tmp_path, "port:=0", "rate_hz:=10.0", "source:=exact")
    found = feed.wait_for(SERVING)
    assert found, feed.text()
    graph = node_factory(RosGraph, "publisher")
    hook_load = graph.node.create_publisher(Float64, "/hook_load", QoSProfile(depth=10))
    client = Client(int(found[2]))
    deadline = time.monotonic() + TIMEOUT
    got = {}
    while "0114" not in got and time.monotonic() < deadline:
        hook_load.publish(Float64(data=812345.0))
        graph.spin_for(0.05)
        (got,) = client.next_frames(1)
    assert got.get("0114") == "812.35", got  # kN
    assert re.fullmatch(r"\d{6}", got["0105"]) and re.fullmatch(r"\d{6}", got["0106"])
    start = time.monotonic()
    client.next_frames(5)
    assert 0.2 < time.monotonic() - start < 5.0  # about 10 Hz
    client.close()
    assert feed.finish(sig) == 0, feed.text()
    assert "Traceback" not in feed.text()
    assert "no authentication" not in feed.text()
    assert re.search(r"sent \d+ frames; clients: 1 accepted", feed.text()), feed.text()


def test_other_host_warns_about_authentication(node_factory, tmp_path):
    feed = node_factory(WitsProcess, tmp_path, "port:=0", "host:=0.0.0.0")
    assert feed.wait_for(r"serving WITS0 record 01 on tcp://0\.0\.0\.0:\d+"), feed.text()
    assert "listening on 0.0.0.0: the WITS feed has no authentication" in feed.text()
    assert feed.finish() == 0


@pytest.mark.parametrize("param, line", [
    ("rate_hz:=0.0", "wits: error: rate_hz: must be >= 0.01, got 0"),
    ("units:=furlongs", "wits: error: units: must be one of metric, metric_tonnes, "
                        "metric_kdan, imperial, si, got 'furlongs'"),
    ("bogus:=1", "wits: error: bogus: unknown parameter"),
])
def test_bad_parameter_exits_2_with_one_line(node_factory, tmp_path, param, line):
    feed = node_factory(WitsProcess, tmp_path, param)
    assert feed.finish(sig=None) == 2
    assert feed.text().strip().splitlines() == [line]


def test_port_in_use_exits_1_with_one_line(node_factory, tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        feed = node_factory(WitsProcess, tmp_path, f"port:={busy.getsockname()[1]}")
        assert feed.finish(sig=None) == 1
    errors = [ln for ln in feed.text().splitlines() if "error" in ln]
    assert len(errors) == 1 and errors[0].startswith("wits: error: cannot listen on ") \
        and "Address already in use" in errors[0], feed.text()
    assert "Traceback" not in feed.text()
