"""Produce the golden lockstep bag ``test/data/golden_lockstep`` (commit the result).

    tools/isolated .venv/bin/python test/data/make_golden_bag.py [--out DIR] [--commands N]

One process, one rclpy context: a lockstep ``rig`` with ``test/data/golden_rig.yaml``, the
``recorder`` (commands and outputs) and a commander that sends N ``cmd_speed`` values (a ramp
from 0 to 50 rad/s over the first quarter, then 50 rad/s: the paper's stick-slip), one every
5 ms after the previous command's outputs arrived. ``test_replay_golden.py`` replays the
recorded commands into a fresh lockstep rig and expects bit-identical outputs: regenerate the
bag (and review why) whenever the physics or the rig's publishing intentionally changes.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from drill_sim_ros import catalogue
from drill_sim_ros.nodes.recorder import RecorderNode
from drill_sim_ros.nodes.rig import RigNode

HERE = Path(__file__).resolve().parent


OUTPUTS = ["/" + name for name in catalogue.SCALAR_TOPICS] + ["/joint_states"]
TOPICS = ["/cmd_speed", *OUTPUTS]
PERIOD_NS = 10_000_000


def speed_profile(n: int) -> list[float]:
    ramp = max(1, n // 4)
    return [50.0 * min(1.0, (i + 1) / ramp) for i in range(n)]


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", type=Path, default=HERE / "golden_lockstep")
    parser.add_argument("--commands", type=int, default=400)
    args = parser.parse_args()
    if args.out.exists():
        shutil.rmtree(args.out)
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    rig = RigNode(
        context=context,
        cli_args=["--ros-args", "--params-file", str(HERE / "golden_rig.yaml")],
        use_global_arguments=False,
    )
    recorder = RecorderNode(
        context=context,
        parameter_overrides=[
            Parameter("output", value=str(args.out)),
            Parameter("topics", value=TOPICS),
        ],
        use_global_arguments=False,
    )
    commander = rclpy.create_node("commander", context=context)
    cmd = commander.create_publisher(Float64, "/cmd_speed", 10)
    seen = [0]
    commander.create_subscription(
        JointState,
        "/joint_states",
        lambda m: seen.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec),
        100,
    )
    for node in (rig, recorder, commander):
        executor.add_node(node)

    def spin_until(cond, timeout=60.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.005)
            if cond():
                return True
        raise SystemExit("timed out")

    spin_until(
        lambda: (
            all(
                recorder.recorded.get(t) is not None
                and recorder.recorded[t].subscription is not None
                for t in TOPICS
            )
            and cmd.get_subscription_count() >= 2
        )
    )
    settle = time.monotonic() + 0.5  # let discovery settle before the first command
    spin_until(lambda: time.monotonic() >= settle)
    for i, value in enumerate(speed_profile(args.commands)):
        cmd.publish(Float64(data=value))
        spin_until(lambda i=i: max(seen) >= (i + 1) * PERIOD_NS)
        end = time.monotonic() + 0.005
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.001)
    spin_until(lambda: recorder.count("/joint_states") >= args.commands)
    spin_until(lambda: all(recorder.count(t) >= args.commands for t in OUTPUTS))
    recorder.close_bag()
    executor.shutdown()
    for node in (commander, recorder, rig):
        node.destroy_node()
    rclpy.try_shutdown(context=context)
    size = sum(f.stat().st_size for f in args.out.iterdir())
    print(f"wrote {args.out} ({size / 1024:.1f} KiB, {args.commands} commands)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
