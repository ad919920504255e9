"""Golden-bag regression: replay the recorded commands of ``test/data/golden_lockstep`` into
a fresh lockstep rig (through the ``replay`` node) and require the recorded outputs, bit for
bit. Regenerate the bag with ``test/data/make_golden_bag.py`` after intended changes."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from drill_sim_ros import catalogue
from drill_sim_ros.bag.reader import BagReader
from drill_sim_ros.nodes.main import make_executor
from drill_sim_ros.nodes.replay import ReplayNode
from drill_sim_ros.nodes.rig import RigNode

DATA = Path(__file__).resolve().parents[2] / "data"
GOLDEN = DATA / "golden_lockstep"
FLOATS = tuple("/" + name for name in catalogue.SCALAR_TOPICS)
TIMEOUT = 120.0


def _golden():
    reader = BagReader(GOLDEN)
    assert reader.complete and not reader.warnings
    commands = [deserialize_message(m.data, Float64).data for m in reader.messages(["/cmd_speed"])]
    rows = [deserialize_message(m.data, JointState) for m in reader.messages(["/joint_states"])]
    rows = [r for r in rows if _stamp(r) > 0]  # drop the lockstep re-offers of the initial row
    floats = {
        t: [deserialize_message(m.data, Float64).data for m in reader.messages([t])][
            -len(commands) :
        ]
        for t in FLOATS
    }
    return commands, rows, floats


def test_golden_bag_is_small_and_consistent():
    commands, rows, floats = _golden()
    assert len(commands) == 400 and len(rows) == 400
    assert all(len(v) == 400 for v in floats.values())
    assert sum(f.stat().st_size for f in GOLDEN.iterdir()) < 300 * 1024
    assert [_stamp(r) for r in rows] == [(i + 1) * 10_000_000 for i in range(400)]
    assert min(r.velocity[1] for r in rows[200:]) == 0.0  # the bit sticks: stick-slip


@pytest.mark.parametrize("executor_kind", ["events", "single_threaded"])
def test_replayed_commands_reproduce_recorded_outputs(executor_kind):
    commands, golden_rows, golden_floats = _golden()
    context = Context()
    rclpy.init(context=context)
    nodes = []
    try:
        rig = RigNode(
            context=context,
            cli_args=["--ros-args", "--params-file", str(DATA / "golden_rig.yaml")],
            use_global_arguments=False,
        )
        nodes.append(rig)
        probe = rclpy.create_node("golden_probe", context=context)
        nodes.append(probe)
        rows, floats = [], {t: [] for t in FLOATS}
        qos = QoSProfile(depth=1000)
        probe.create_subscription(JointState, "/joint_states", rows.append, qos)
        for t in FLOATS:
            probe.create_subscription(Float64, t, lambda m, t=t: floats[t].append(m.data), qos)
        replay = ReplayNode(
            context=context,
            parameter_overrides=[
                Parameter("bag", value=str(GOLDEN)),
                Parameter("topics", value=["/cmd_speed"]),
            ],
            use_global_arguments=False,
            autostart=False,
        )
        nodes.append(replay)
        executor = make_executor(executor_kind, context)
        for n in nodes:
            executor.add_node(n)

        def spin_until(cond, timeout=TIMEOUT):
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.005)
                if cond():
                    return True
            return False

        pub = replay.topic_publishers["/cmd_speed"]
        assert spin_until(lambda: pub.get_subscription_count() >= 1)
        assert spin_until(lambda: all(probe.count_publishers(t) >= 1 for t in FLOATS))
        # the publisher side has matched; give the rig's reader side time to match the replay
        # writer too (a volatile reader drops samples from a writer it has not matched yet)
        settle = time.monotonic() + 1.5
        spin_until(lambda: time.monotonic() >= settle)
        replay.start()
        last = 400 * 10_000_000
        ok = spin_until(lambda: any(_stamp(r) >= last for r in rows), timeout=20)
        assert ok, (
            len(rows),
            max(map(_stamp, rows), default=None),
            replay.published,
            replay.error,
            replay.done.is_set(),
        )
        assert spin_until(replay.done.is_set)
        final = {t: golden_floats[t][-1] for t in FLOATS}
        assert spin_until(
            lambda: all(len(v) >= 400 and v[-1] == final[t] for t, v in floats.items()),
            timeout=30,
        ), {t: len(v) for t, v in floats.items()}
        assert replay.error is None
        assert replay.published == len(commands)
    finally:
        for n in reversed(nodes):
            n.destroy_node()
        rclpy.try_shutdown(context=context)

    moving = [r for r in rows if _stamp(r) > 0]
    assert [_stamp(r) for r in moving] == [_stamp(g) for g in golden_rows]
    for got, want in zip(moving, golden_rows, strict=True):
        assert list(got.position) == list(want.position)  # bit-identical, no tolerance
        assert list(got.velocity) == list(want.velocity)
        assert list(got.effort) == list(want.effort)
    for t in FLOATS:
        assert floats[t][-400:] == golden_floats[t], t


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
