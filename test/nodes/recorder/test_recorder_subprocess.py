"""The installed ``recorder`` executable: signals, kill -9 + reindex, bad input; and the
rig + recorder round trip in separate processes, read back with rosbags and mcap-ros2."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rclpy.duration import Duration
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64

from drill_sim_ros import catalogue
from drill_sim_ros.bag import api
from drill_sim_ros.bag.reader import BagReader
from drill_sim_ros.nodes.start import pip_name

from ..ros_graph import RosGraph

BIN = Path(sys.executable).parent
RECORDER = BIN / pip_name("recorder")
RIG = BIN / pip_name("rig")
TIMEOUT = 60.0

pytestmark = pytest.mark.skipif(not RECORDER.exists(), reason="recorder not installed")


class Probe(RosGraph):
    def __init__(self):
        super().__init__("test_probe", timeout=TIMEOUT)

@pytest.fixture
def probe(node_factory):
    return node_factory(Probe)


def start_recorder(out, *params):
    args = [str(RECORDER), "--ros-args", "-p", f"output:={out}"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc, sig=signal.SIGINT):
    if sig is not None and proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return proc.returncode, out, err


def publish_and_wait(probe, topic, n):
    pub = probe.node.create_publisher(Float64, topic, QoSProfile(depth=1000))
    assert probe.spin_until(lambda: pub.get_subscription_count() >= 1), "recorder never subscribed"
    for i in range(n):
        pub.publish(Float64(data=float(i)))
    assert pub.wait_for_all_acked(Duration(seconds=TIMEOUT))
    return pub


def wait_recorded(bag, n):
    """Poll the (still open) bag until n messages are on disk (chunks flush every second)."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        try:
            if BagReader(bag).message_count >= n:
                return True
        except Exception:
            pass
        time.sleep(0.1)
    return False


def wait_topics_recorded(bag, names):
    """Poll the open bag until each topic has a message on disk: proof that the publisher
    has matched the recorder's subscription (the graph only shows that the latter exists)."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        try:
            recorded = BagReader(bag).topics
            if all(name in recorded and recorded[name].message_count > 0 for name in names):
                return True
        except Exception:
            pass
        time.sleep(0.1)
    return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_closes_the_bag(tmp_path, probe, sig):
    bag = tmp_path / "sig"
    proc = start_recorder(bag, "topics:=[/rec_signal]")
    publish_and_wait(probe, "/rec_signal", 200)
    assert wait_recorded(bag, 200)
    code, _out, err = finish(proc, sig)
    assert code == 0, err
    assert "Traceback" not in err
    assert (bag / "metadata.yaml").is_file()
    reader = BagReader(bag)
    assert reader.complete and not reader.warnings
    values = [deserialize_message(m.data, Float64).data for m in reader.messages()]
    assert values == [float(i) for i in range(200)]
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as any_reader:
        assert sum(1 for _ in any_reader.messages()) == 200


def test_kill_9_keeps_flushed_chunks_and_reindex_recovers(tmp_path, probe):
    bag = tmp_path / "killed"
    proc = start_recorder(bag, "topics:=[/rec_kill]")
    publish_and_wait(probe, "/rec_kill", 300)
    assert wait_recorded(bag, 300), "chunks were not flushed to disk while recording"
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=TIMEOUT)
    assert not (bag / "metadata.yaml").exists()
    meta = api.reindex(bag)  # at once: the kernel dropped the dead recorder's file lock
    assert meta["message_count"] == 300
    reader = BagReader(bag)
    values = [deserialize_message(m.data, Float64).data for m in reader.messages()]
    assert values == [float(i) for i in range(300)]
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as any_reader:
        assert sum(1 for _ in any_reader.messages()) == 300


def test_reindex_refuses_a_bag_a_live_recorder_writes(tmp_path, probe):
    bag = tmp_path / "live"
    proc = start_recorder(bag, "topics:=[/rec_live]")
    try:
        publish_and_wait(probe, "/rec_live", 100)
        assert wait_recorded(bag, 100)
        run = subprocess.run([str(BIN / "drill-sim"), "bag", "reindex", str(bag)],
                             capture_output=True, text=True, timeout=TIMEOUT)
        lines = run.stderr.strip().splitlines()
        assert run.returncode == 2 and len(lines) == 1, run.stderr
        assert f"still being written by process {proc.pid} ({RECORDER.name})" in lines[0]
        assert not (bag / "metadata.yaml").exists()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 0 and (bag / "metadata.yaml").exists()


def test_a_full_disk_is_one_line_exit_1_and_the_bag_stays_readable(tmp_path, probe):
    if os.geteuid() != 0 or subprocess.run(["unshare", "-m", "true"]).returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root and mount namespaces)")
    disk = tmp_path / "disk"
    disk.mkdir()
    script = (f"mount -t tmpfs -o size=200k tmpfs {disk} && {RECORDER} --ros-args -p "
              f"output:={disk}/bag -p topics:=[/rec_full] -p compression:=none; "
              f"echo rc=$?; {BIN / 'drill-sim'} bag info {disk}/bag > /dev/null && echo info=0")
    proc = subprocess.Popen(["unshare", "-m", "sh", "-c", script], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    pub = probe.node.create_publisher(Float64, "/rec_full", QoSProfile(depth=1000))
    assert probe.spin_until(lambda: pub.get_subscription_count() >= 1)
    deadline = time.monotonic() + TIMEOUT
    i = 0
    while proc.poll() is None and time.monotonic() < deadline:  # until the disk is full
        for _ in range(500):
            pub.publish(Float64(data=float(i)))
            i += 1
        probe.spin_for(0.02)
    out, err = proc.communicate(timeout=TIMEOUT)
    lines = [line for line in err.strip().splitlines() if "[INFO]" not in line]
    assert "rc=1" in out and "info=0" in out, out + err
    assert len(lines) == 1 and "No space left on device" in lines[0], err
    assert f"{disk}/bag" in lines[0] and "Traceback" not in err


def test_existing_output_is_refused(tmp_path):
    (tmp_path / "exists").mkdir()
    code, _out, err = finish(start_recorder(tmp_path / "exists"), None)
    assert code == 2
    assert err.strip().startswith("recorder: error:") and "already exists" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_parameter_exits_2(tmp_path):
    code, _out, err = finish(start_recorder(tmp_path / "b", "compression:=lzma"), None)
    assert code == 2
    assert err.strip().splitlines() == [
        "recorder: error: parameter compression: 'lzma' is not 'zstd' or 'none'"
    ]
    assert not (tmp_path / "b").exists()


# ---------------------------------------------------------------- rig + recorder round trip

RIG_PARAMS = """\
rig:
  ros__parameters:
    lockstep: true
    publish_clock: true
"""
OUTPUTS = tuple("/" + name for name in catalogue.SCALAR_TOPICS)


@pytest.mark.skipif(not RIG.exists(), reason="rig not installed")
def test_rig_and_recorder_round_trip(tmp_path, probe):
    """A lockstep rig publishes exactly one output row per command: record K commands and
    their outputs from another process, then read the bag with rosbags and mcap-ros2."""
    params = tmp_path / "rig.yaml"
    params.write_text(RIG_PARAMS)
    bag = tmp_path / "roundtrip"
    rec = start_recorder(bag)
    rig = subprocess.Popen(
        [str(RIG), "--ros-args", "--params-file", str(params)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    k = 150
    try:
        node = probe.node
        cmd = node.create_publisher(Float64, "/cmd_speed", 10)
        from sensor_msgs.msg import JointState

        stamps_seen = [0]
        node.create_subscription(
            JointState,
            "/joint_states",
            lambda m: stamps_seen.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec),
            1000,
        )

        def ready():
            return (
                cmd.get_subscription_count() >= 2  # the rig and the recorder
                and node.count_subscribers("/joint_states") >= 2  # the probe and the recorder
                and all(node.count_subscribers(t) >= 1 for t in OUTPUTS)
            )

        assert probe.spin_until(ready), "rig/recorder did not connect"
        # the graph shows the recorder's subscriptions before the rig's publishers have matched
        # them; the initial rows the rig re-offers every 0.5 s reaching the bag prove they have
        assert wait_topics_recorded(bag, ("/joint_states", *OUTPUTS)), "rig-recorder unmatched"
        for i in range(k):
            cmd.publish(Float64(data=10.0 + i * 0.1))
            # lockstep: wait for this command's outputs before sending the next one
            want = (i + 1) * 10_000_000
            assert probe.spin_until(lambda w=want: max(stamps_seen) >= w), f"no output for {i}"
        assert cmd.wait_for_all_acked(Duration(seconds=TIMEOUT))
        assert wait_recorded(bag, 8 * k)  # commands, 6 Float64 outputs, joint states
    finally:
        code, _out, err = finish(rec)
        finish(rig)
    assert code == 0, err

    reader = BagReader(bag)
    assert reader.topics["/cmd_speed"].message_count == k
    commands = [deserialize_message(m.data, Float64).data for m in reader.messages(["/cmd_speed"])]
    assert commands == [10.0 + i * 0.1 for i in range(k)]
    states = [deserialize_message(m.data, JointState) for m in reader.messages(["/joint_states"])]
    stamps = [s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in states]
    moving = [s for s in stamps if s > 0]
    assert len(moving) == k  # one row per command, none lost
    assert moving == [(i + 1) * 10_000_000 for i in range(k)]  # 100 Hz periods, no gaps
    counts = {t: reader.topics[t].message_count for t in ("/joint_states", *OUTPUTS)}
    # before the first command the lockstep rig re-offers its initial row every 0.5 s; how many
    # of those a topic caught depends on when the recorder subscribed to it. After that every
    # topic has exactly one message per command, the same row as /joint_states:
    rows = [s for s, stamp in zip(states, stamps, strict=True) if stamp > 0]

    def tail(topic):
        values = [deserialize_message(m.data, Float64).data for m in reader.messages([topic])]
        return values[-k:]

    assert tail("/top_drive_speed") == [r.velocity[0] for r in rows]
    assert tail("/bit_speed") == [r.velocity[1] for r in rows]
    assert tail("/motor_torque") == [r.effort[0] for r in rows]
    assert tail("/bit_torque") == [r.effort[1] for r in rows]
    assert all(k <= c <= k + 20 for c in counts.values()), counts

    from mcap_ros2.reader import read_ros2_messages
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as any_reader:
        rosbags_counts = {c.topic: c.msgcount for c in any_reader.connections}
        decoded = [
            any_reader.deserialize(raw, c.msgtype).data
            for c, _, raw in any_reader.messages(
                [c for c in any_reader.connections if c.topic == "/cmd_speed"]
            )
        ]
    assert decoded == commands
    assert all(rosbags_counts[t] == reader.topics[t].message_count for t in counts)
    mcap_counts: dict[str, int] = {}
    for f in reader.files:
        for m in read_ros2_messages(f):
            mcap_counts[m.channel.topic] = mcap_counts.get(m.channel.topic, 0) + 1
    assert {t: mcap_counts[t] for t in counts} == counts
    assert mcap_counts["/cmd_speed"] == k
