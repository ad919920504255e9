"""The ``foxglove`` executable as a process: it serves, warns off loopback, exits 0 on
SIGINT/SIGTERM without a traceback, 2 on bad parameters and 1 on a port in use, with one line.

``node_process.NodeProcess`` says which executable runs.
"""

from __future__ import annotations

import signal
import socket
from pathlib import Path

import pytest

from ..node_process import NodeProcess
from .fox_client import FoxgloveClient


class BridgeProcess(NodeProcess):
    """A running bridge."""

    def __init__(self, tmp_path: Path, *params: str) -> None:
        super().__init__("foxglove", tmp_path, *params)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_serves_and_stops_cleanly(node_factory, tmp_path, sig):
    bridge = node_factory(BridgeProcess, tmp_path, "port:=0")
    found = bridge.wait_for(r"serving (ws://127\.0\.0\.1:(\d+))")
    assert found, bridge.text()
    client = FoxgloveClient(found[1])
    client.poll(timeout=10.0)
    assert client.server_info["name"] == "drill_sim_ros"
    client.close()
    assert bridge.finish(sig) == 0, bridge.text()
    assert "Traceback" not in bridge.text()
    assert "no authentication" not in bridge.text()


def test_other_host_warns_about_authentication(node_factory, tmp_path):
    bridge = node_factory(BridgeProcess, tmp_path, "port:=0", "host:=0.0.0.0")
    assert bridge.wait_for(r"serving ws://0\.0\.0\.0:\d+"), bridge.text()
    assert "listening on 0.0.0.0: the WebSocket server has no authentication" in bridge.text()
    assert bridge.finish() == 0


def test_bad_parameter_exits_2_with_one_line(node_factory, tmp_path):
    bridge = node_factory(BridgeProcess, tmp_path, "max_rate_hz:=-5.0")
    assert bridge.finish(sig=None) == 2
    lines = bridge.text().strip().splitlines()
    assert lines == ["foxglove: error: parameter max_rate_hz: want a number > 0 and <= 1000 Hz,"
                     " got -5.0"], lines


def test_port_in_use_exits_1_with_one_line(node_factory, tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        bridge = node_factory(BridgeProcess, tmp_path, f"port:={busy.getsockname()[1]}")
        assert bridge.finish(sig=None) == 1
    errors = [ln for ln in bridge.text().splitlines() if "error" in ln]
    assert len(errors) == 1 and errors[0].startswith("foxglove: error: ") \
        and "Address already in use" in errors[0], bridge.text()
    assert "Traceback" not in bridge.text()
