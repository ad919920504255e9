"""Closed loop over topics: the ``rig`` and the ``controller`` in separate processes on sim
time (the rig's /clock, faster than real time), the paper case (config/paper_table1.yaml)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from drill_sim_ros.physics.metrics import stick_fraction, stick_slip_index

PAPER = Path(__file__).resolve().parents[3] / "config" / "paper_table1.yaml"
DURATION = 90.0  # s of sim time
RTF = 6.0
WALL_LIMIT = 240.0


def _start(module, *ros_args):
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return subprocess.Popen([sys.executable, "-m", module, "--ros-args", *ros_args], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def run_closed_loop(mode, **params):
    """Returns joint_states samples: (sim time s, top-drive speed, bit speed) rows."""
    ctl_args = ["-p", "use_sim_time:=true", "-p", f"mode:={mode}"]
    for name, value in params.items():
        ctl_args += ["-p", f"{name}:={value}"]
    procs = [_start("drill_sim_ros.nodes.controller", *ctl_args)]
    procs.append(_start("drill_sim_ros.nodes.rig", "-r", "__node:=rig", "--params-file",
                        str(PAPER), "-p", f"real_time_factor:={RTF}"))
    return np.array(watch(procs, lambda msg: (msg.velocity[0], msg.velocity[1]), DURATION,
                          WALL_LIMIT))


def watch(procs, sample, duration, wall_limit, speed_up=None, subscribe=(), at=()):
    """Follow ``joint_states`` until its sim time reaches ``duration`` s (or ``wall_limit``
    s pass; a process that dies fails the test), stop ``procs``; (sim time, *sample(msg))
    rows. With ``speed_up = (factor, topic)`` the rig is started slow and, once this monitor
    has the rig's joint_states and a Float64 on ``topic`` (the controller is running), its
    ``real_time_factor`` is set to ``factor``: however long discovery takes, the monitor
    sees the run from its first seconds. ``subscribe`` lists (topic, type, callback) the
    monitor subscribes to besides; ``at`` lists (sim time s, node, {parameter: value}) set
    on that node once joint_states reaches that time."""
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node("closed_loop_monitor", context=context)
    samples, commands, speeding = [], [], None

    def on_joint_state(msg):
        samples.append((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, *sample(msg)))

    node.create_subscription(JointState, "joint_states", on_joint_state, 1000)
    if speed_up is not None:
        node.create_subscription(Float64, speed_up[1], commands.append, 10)
        rig_parameters = AsyncParameterClient(node, "rig")
    for topic, msg_type, callback in subscribe:
        node.create_subscription(msg_type, topic, callback, 1000)
    pending = [(when, AsyncParameterClient(node, name), values) for when, name, values in at]
    changes = []
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    deadline = time.monotonic() + wall_limit
    try:
        while time.monotonic() < deadline and not (samples and samples[-1][0] >= duration):
            executor.spin_once(timeout_sec=0.05)
            for p in procs:
                assert p.poll() is None, p.stderr.read().decode()[-2000:]
            if (speeding is None and speed_up is not None and samples and commands
                    and rig_parameters.services_are_ready()):  # a request sent before is lost
                speeding = rig_parameters.set_parameters(
                    [Parameter("real_time_factor", value=speed_up[0])])
            if speeding is not None and speeding.done():
                assert speeding.result().results[0].successful, speeding.result()
            while pending and samples and samples[-1][0] >= pending[0][0]:
                _, client, values = pending.pop(0)
                assert client.wait_for_services(timeout_sec=5.0)
                changes.append(client.set_parameters(
                    [Parameter(k, value=v) for k, v in values.items()]))
            for change in [c for c in changes if c.done()]:
                assert all(r.successful for r in change.result().results), change.result()
                changes.remove(change)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        _stop(procs)
    assert samples and samples[-1][0] >= duration, f"the run did not reach {duration:g} s"
    assert [p.returncode for p in procs] == [0] * len(procs), [
        (p.args[2], p.returncode, p.stderr.read().decode()[-2000:]) for p in procs]
    return samples


def last_30s(a):
    sel = a[:, 0] > DURATION - 30.0
    bit = a[sel, 2]
    return stick_slip_index(bit), stick_fraction(bit == 0.0), float(bit.max())


def test_constant_over_topics_gives_full_stick_slip():
    ssi, stuck, peak = last_30s(run_closed_loop("constant", setpoint=50.0))
    assert ssi > 1.0
    assert stuck > 0.1
    assert peak > 100.0


def test_ztorque_over_topics_removes_stick_slip():
    a = run_closed_loop("ztorque", impedance=409.4)
    ssi, stuck, peak = last_30s(a)
    assert ssi < 0.05
    assert stuck == 0.0
    assert peak < 55.0
    assert abs(np.mean(a[a[:, 0] > 60.0, 1]) - 50.0) < 1.0
