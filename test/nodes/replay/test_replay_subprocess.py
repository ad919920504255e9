"""The installed ``replay`` executable: exit codes, one-line errors, remapping."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64

from drill_sim_ros.bag import cdr, qos
from drill_sim_ros.bag.reader import BagReader
from drill_sim_ros.bag.writer import BagWriter
from drill_sim_ros.nodes.start import pip_name

REPLAY = Path(sys.executable).parent / pip_name("replay")
TIMEOUT = 60.0
N = 30

pytestmark = pytest.mark.skipif(not REPLAY.exists(), reason="replay not installed")


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / "src"
    with BagWriter(path) as w:
        w.add_topic("/replay_speed", "std_msgs/msg/Float64", [qos.discovered_profile()])
        for i in range(N):
            w.write("/replay_speed", cdr.encode_float64(float(i)), 10**9 + i * 5_000_000)
    return path


def run_replay(*params, remap=(), timeout=TIMEOUT):
    args = [str(REPLAY), "--ros-args"]
    for p in params:
        args += ["-p", p]
    for r in remap:
        args += ["-r", r]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def listen(topic, proc):
    """Collect Float64 data on ``topic`` until ``proc`` exits."""
    context = Context()
    rclpy.init(context=context)
    got = []
    try:
        node = rclpy.create_node("listener", context=context)
        node.create_subscription(
            Float64, topic, lambda m: got.append(m.data), QoSProfile(depth=100)
        )
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + TIMEOUT
        while proc.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    _out, err = proc.communicate(timeout=TIMEOUT)
    return proc.returncode, got, err


def one_line_error(err):
    lines = [line for line in err.strip().splitlines() if not line.startswith(("[WARN]", "[INFO]"))]
    assert "Traceback" not in err
    assert len(lines) == 1 and lines[0].startswith("replay: error:"), err
    return lines[0]


def test_plays_to_the_end_and_exits_0(bag):
    code, got, err = listen(
        "/replay_speed", run_replay(f"bag:={bag}", "wait_for_subscribers:=1", "rate:=2.0")
    )
    assert code == 0, err
    assert got == [float(i) for i in range(N)]


def test_remapping(bag):
    code, got, err = listen(
        "/renamed",
        run_replay(f"bag:={bag}", "wait_for_subscribers:=1", remap=["/replay_speed:=/renamed"]),
    )
    assert code == 0, err
    assert got == [float(i) for i in range(N)]


def test_missing_bag(tmp_path):
    proc = run_replay(f"bag:={tmp_path / 'none'}")
    _out, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 1
    assert "no such bag" in one_line_error(err)


def test_no_bag_parameter():
    proc = run_replay()
    _out, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 2
    assert "parameter bag" in one_line_error(err)


def test_corrupt_bag(bag):
    path = bag / "src_0.mcap"
    (chunk,) = BagReader(bag).file_infos[0].chunks
    data = bytearray(path.read_bytes())
    data[chunk.offset + 10 : chunk.offset + 40] = bytes(30)  # inside the (only) chunk
    path.write_bytes(bytes(data))
    proc = run_replay(f"bag:={bag}")
    _out, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 1
    one_line_error(err)


def test_not_an_mcap(tmp_path):
    (tmp_path / "junk.mcap").write_text("hello")
    proc = run_replay(f"bag:={tmp_path / 'junk.mcap'}")
    _out, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 1
    assert "not an MCAP" in one_line_error(err)


def test_truncated_bag_plays_readable_part_then_fails(tmp_path):
    path = tmp_path / "long"
    with BagWriter(path, chunk_size=200) as w:  # many small chunks
        w.add_topic("/replay_speed", "std_msgs/msg/Float64", [qos.discovered_profile()])
        for i in range(N):
            w.write("/replay_speed", cdr.encode_float64(float(i)), 10**9 + i * 5_000_000)
    chunks = BagReader(path).file_infos[0].chunks
    data = (path / "long_0.mcap").read_bytes()
    (path / "long_0.mcap").write_bytes(data[: chunks[len(chunks) // 2].offset + 5])
    (path / "metadata.yaml").unlink()
    code, got, err = listen(
        "/replay_speed", run_replay(f"bag:={path}", "wait_for_subscribers:=1", "rate:=4.0")
    )
    assert code == 1
    assert "truncated" in err and "[WARN]" in err
    assert "truncated" in one_line_error(err)
    assert 0 < len(got) < N and got == [float(i) for i in range(len(got))]


def test_unknown_message_type(tmp_path):
    path = tmp_path / "custom"
    with BagWriter(path) as w:
        w.add_topic(
            "/thing",
            "not_a_pkg/msg/Thing",
            message_definition="float64 data\n",
            type_description_hash="",
        )
        w.write("/thing", cdr.encode_float64(1.0), 1)
    proc = run_replay(f"bag:={path}")
    _out, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 1
    assert "not installed" in one_line_error(err)
