"""In-process tests of the ``rig`` node: a fresh rclpy Context per test, no timing asserts."""

import functools
import itertools
import math

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from drill_sim_ros.nodes.rig import FLOAT_TOPICS, RigNode
from drill_sim_ros.physics import COLUMN as F
from drill_sim_ros.physics import (
    Commands,
    ConfigError,
    RigConfig,
    RigModel,
)
from drill_sim_ros.rig_parameters import RIG_SPECS as SPECS

from ..ros_graph import RosGraph

QOS = QoSProfile(depth=1000)


class Harness(RosGraph):
    """A rig and a probe node (publishers of commands, subscribers of everything) in one
    fresh context and executor."""

    def __init__(self, *overrides, namespace=None):
        super().__init__()
        self.rig = self.add(RigNode(context=self.context, parameter_overrides=list(overrides),
                                    namespace=namespace, use_global_arguments=False))
        ns = self.rig.get_namespace().rstrip("/")
        self.probe = self.create_node("probe")
        self.joints = []
        self.floats = {t: [] for t in FLOAT_TOPICS}
        self.clock = []
        self.diags = []
        self.probe.create_subscription(JointState, f"{ns}/joint_states", self.joints.append,
                                       QOS)
        for topic in FLOAT_TOPICS:
            self.probe.create_subscription(Float64, f"{ns}/{topic}",
                                           lambda m, t=topic: self.floats[t].append(m.data),
                                           QOS)
        self.probe.create_subscription(Clock, "/clock", self.clock.append, QOS)
        self.probe.create_subscription(DiagnosticArray, f"{ns}/diagnostics", self.diags.append,
                                       QOS)
        self.cmd = {t: self.probe.create_publisher(Float64, f"{ns}/{t}", 100)
                    for t in ("cmd_speed", "cmd_torque", "cmd_wob")}
        self.pause = self.probe.create_client(SetBool, f"{ns}/rig/pause")
        self.reset = self.probe.create_client(Trigger, f"{ns}/rig/reset")

    def connected(self):
        return (self.rig.count_subscribers(self.rig.resolve_topic_name("joint_states")) > 0
                and all(self.rig.count_publishers(self.rig.resolve_topic_name(t)) > 0
                        for t in self.cmd))

    def send(self, topic, value):
        self.cmd[topic].publish(Float64(data=float(value)))

@pytest.fixture
def harness(node_factory):
    return functools.partial(node_factory, Harness)


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_declares_every_parameter_with_descriptors(harness):
    h = harness()
    for spec in SPECS.values():
        assert h.rig.has_parameter(spec.name), spec.name
        if spec.name == "use_sim_time":
            continue
        desc = h.rig.describe_parameter(spec.name)
        assert spec.description in desc.description
        if spec.unit:
            assert f"[{spec.unit}]" in desc.description
        value = h.rig.get_parameter(spec.name).value
        assert list(value) == spec.default if spec.kind == "double_array" else \
            value == spec.default
    assert h.rig.describe_parameter("real_time_factor").floating_point_range[0].to_value == 1000
    assert h.rig.describe_parameter("string.elements").integer_range[0].to_value == 2000
    assert "reset" in h.rig.describe_parameter("string.inertia").description
    assert h.rig.describe_parameter("lockstep").read_only


def test_publishes_every_output_topic_in_real_time(harness):
    h = harness()
    assert h.spin_until(lambda: len(h.joints) >= 30 and len(h.clock) >= 30
                        and all(len(v) >= 30 for v in h.floats.values())
                        and len(h.diags) >= 1)
    js = h.joints[-1]
    assert list(js.name) == ["top_drive", "bit"]
    assert len(js.position) == len(js.velocity) == len(js.effort) == 2
    stamps = [stamp(m) for m in h.joints]
    assert all(b > a for a, b in itertools.pairwise(stamps))
    # 100 Hz output from 1 kHz steps: stamps on the 10-ms grid.
    assert all(abs(s * 100 - round(s * 100)) < 1e-6 for s in stamps)
    assert js.velocity[0] == 50.0  # ideal speed source at the paper's 50 rad/s
    clock = h.clock[-1].clock
    assert clock.sec + clock.nanosec * 1e-9 > 0.0
    names = [s.name for s in h.diags[-1].status]
    assert names == ["/rig: timing", "/rig: stick-slip", "/rig: commands", "/rig: drilling"]
    keys = {kv.key for s in h.diags[-1].status for kv in s.values}
    assert {"achieved_real_time_factor", "overruns", "worst_lateness_s", "stuck",
            "stick_slip_index", "rejected_commands_total"} <= keys


def lockstep_reference(n_periods, k, commands=()):
    """What ``drill-sim simulate`` does: rows of RigModel.run on the publish grid."""
    model = RigModel(RigConfig.from_params())
    rows = [np.array(model.outputs())]
    for i in range(n_periods):
        if i < len(commands) and commands[i] is not None:
            model.command(commands[i])
        rows.append(model.run(k, every=k)[-1])
    return np.array(rows)


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def joint_row(msg):
    return (stamp_ns(msg), msg.position[0], msg.velocity[0], msg.position[1], msg.velocity[1],
            msg.effort[0], msg.effort[1])


def ref_joint_row(row):
    return (round(row[F["time"]] * 1e9), row[F["top_drive_angle"]], row[F["top_drive_speed"]],
            row[F["bit_angle"]], row[F["bit_speed"]], row[F["motor_torque"]],
            row[F["bit_torque"]])


def test_lockstep_one_period_per_command_bit_identical(harness):
    h = harness(Parameter("lockstep", value=True))
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)  # the initial outputs (re-offered)
    h.spin_for(0.3)
    assert {stamp(m) for m in h.joints} == {0.0}  # nothing advances without commands
    n = 40
    for i in range(n):
        seen = len({stamp(m) for m in h.joints})
        h.send("cmd_speed", 50.0)
        assert h.spin_until(lambda s=seen: len({stamp(m) for m in h.joints}) > s), i
    h.spin_for(0.2)
    by_stamp = {}
    for m in h.joints:
        by_stamp.setdefault(stamp(m), joint_row(m))
    got = [by_stamp[t] for t in sorted(by_stamp)]
    ref = lockstep_reference(n, 10)
    assert len(got) == n + 1
    assert got == [ref_joint_row(r) for r in ref]  # bit-identical, == on floats
    # Each Float64 topic carries the same values (after the re-offers of t = 0).
    bit_speed = [v for v in h.floats["bit_speed"]]
    assert bit_speed[-n:] == [r[F["bit_speed"]] for r in ref[1:]]
    assert h.rig.runtime.gate.periods == n


def test_lockstep_takes_every_command_of_a_burst(harness):
    """Each command is one period, also when many arrive while the executor is busy."""
    h = harness(Parameter("lockstep", value=True))
    assert h.spin_until(h.connected)
    n = 100  # all sent before the rig's executor takes any
    for _ in range(n):
        h.send("cmd_speed", 50.0)
    assert h.spin_until(lambda: h.rig.runtime.gate.periods >= n)
    h.spin_for(0.2)
    assert h.rig.runtime.gate.periods == n and h.rig.runtime.model.step_count == 10 * n


def test_bad_commands_are_rejected_counted_and_harmless(harness):
    h = harness(Parameter("lockstep", value=True))
    assert h.spin_until(h.connected)
    bad = [("cmd_speed", math.nan), ("cmd_speed", math.inf), ("cmd_speed", 1e6),
           ("cmd_torque", -math.inf), ("cmd_torque", 1e9), ("cmd_wob", -1.0),
           ("cmd_wob", math.nan)]
    for i, (topic, value) in enumerate(bad):
        h.send(topic, value)
        assert h.spin_until(lambda i=i: h.rig.runtime.gate.periods == i + 1)
    assert h.rig.runtime.rejects.total == len(bad)
    assert h.rig.runtime.rejects.counts == {"cmd_speed": 3, "cmd_torque": 2, "cmd_wob": 2}
    assert h.rig.runtime.model.speed_setpoint == 50.0 and h.rig.runtime.model.wob == 100000.0
    # A rejected command still releases its period (the controller is waiting), holding the
    # previous commands: the run equals the plain one.
    ref = lockstep_reference(len(bad), 10)
    assert h.spin_until(lambda: any(stamp(m) == pytest.approx(0.07) for m in h.joints))
    last = [m for m in h.joints if stamp(m) == pytest.approx(0.07)][-1]
    assert joint_row(last) == ref_joint_row(ref[-1])
    assert all(math.isfinite(x) for m in h.joints for x in (*m.position, *m.velocity,
                                                             *m.effort))
    d = h.rig.diagnostics_values()
    assert d["rejected_commands_total"] == len(bad) and d["rejected_cmd_wob"] == 2
    assert "cmd_wob" in d["last_rejection"]
    # Good commands still work afterwards.
    h.send("cmd_speed", 30.0)
    assert h.spin_until(lambda: h.rig.runtime.model.speed_setpoint == 30.0)


def test_commands_apply_in_real_time(harness):
    h = harness(Parameter("friction.bit_radius", value=0.1),
                Parameter("drive.mode", value="pi_speed"))
    assert h.spin_until(h.connected)
    h.send("cmd_speed", 20.0)
    h.send("cmd_wob", 50000.0)
    model = h.rig.runtime.model
    assert h.spin_until(lambda: model.speed_setpoint == 20.0 and model.wob == 5e4)
    assert h.rig.runtime.model.friction_torques == pytest.approx((0.8 * 0.1 * 5e4, 0.5 * 0.1 * 5e4))
    h.send("cmd_speed", 1000.0)  # beyond drive.max_speed
    assert h.spin_until(lambda: h.rig.runtime.rejects.total == 1)
    assert h.rig.runtime.model.speed_setpoint == 20.0


def test_parameter_changes_validated_and_applied_between_steps(harness):
    h = harness()
    bad = [
        ([Parameter("friction.coulomb_torque", value=70000.0)], "friction.coulomb_torque"),
        ([Parameter("publish_rate_hz", value=5000.0)], "publish_rate_hz"),
        ([Parameter("friction.stribeck_speed", value=0.0)], "friction.stribeck_speed"),
        ([Parameter("drive.speed_setpoint", value=500.0)], "drive.speed_setpoint"),
        ([Parameter("string.inertia", value=[2900.0, -1.0])], "string.inertia"),
        ([Parameter("string.stiffness", value=[432.0, 10.0])], "string"),
    ]
    for params, name in bad:
        result = h.rig.set_parameters(params)[0]
        assert not result.successful, name
        assert name in result.reason, result.reason
    # rclpy's own descriptor checks: range, type, read-only.
    assert not h.rig.set_parameters([Parameter("real_time_factor", value=-1.0)])[0].successful
    assert not h.rig.set_parameters([Parameter("friction.wob", value="heavy")])[0].successful
    assert not h.rig.set_parameters([Parameter("lockstep", value=True)])[0].successful
    assert h.rig.config.values["friction.coulomb_torque"] == 37000.0
    # Good ones apply at once, between steps, keeping the state.
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 0)
    result = h.rig.set_parameters_atomically([Parameter("friction.static_torque", value=60000.0),
                                              Parameter("drive.speed_setpoint", value=40.0),
                                              Parameter("publish_rate_hz", value=50.0)])
    assert result.successful
    assert h.rig.runtime.model.config.values["friction.static_torque"] == 60000.0
    assert h.rig.runtime.model.friction_torques[0] == 60000.0
    assert h.rig.runtime.model.speed_setpoint == 40.0
    assert h.rig.runtime.publish_rate == 50.0
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 0)
    # Structural ones wait for ~/reset.
    result = h.rig.set_parameters([Parameter("string.inertia", value=[2900.0, 200.0])])[0]
    assert result.successful
    assert h.rig.runtime.model.config.chain.inertia[-1] == 388.0
    h.joints.clear()
    response = h.call(h.reset, Trigger.Request())
    assert response.success and "string.inertia" in response.message
    assert h.rig.runtime.model.config.chain.inertia[-1] == 200.0
    assert h.spin_until(lambda: any(stamp(m) == 0.0 for m in h.joints))
    # The reset restores the initial commands of the (current) parameters.
    assert h.rig.runtime.model.speed_setpoint == 40.0


def test_pause_freezes_and_reset_rewinds(harness):
    h = harness()
    assert h.spin_until(lambda: h.rig.runtime.model.time > 0.2)
    response = h.call(h.pause, SetBool.Request(data=True))
    assert response.success and "paused" in response.message
    frozen = h.rig.runtime.model.step_count
    h.spin_for(0.5)
    assert h.rig.runtime.model.step_count == frozen
    count = len(h.joints)
    h.spin_for(0.2)
    assert len(h.joints) == count  # nothing published while paused
    assert h.call(h.pause, SetBool.Request(data=False)).success
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > frozen)
    h.joints.clear()
    assert h.call(h.reset, Trigger.Request()).success
    assert h.spin_until(lambda: any(stamp(m) == 0.0 for m in h.joints))
    # After the reset, time restarts from 0 and grows again.
    assert h.spin_until(lambda: len(h.joints) > 5)
    after = [stamp(m) for m in h.joints[h.joints.index(
        next(m for m in h.joints if stamp(m) == 0.0)):]]
    assert all(b > a for a, b in itertools.pairwise(after))
    assert after[-1] < 5.0


def test_lockstep_pause_holds_command_until_resume(harness):
    h = harness(Parameter("lockstep", value=True))
    assert h.spin_until(h.connected)
    assert h.call(h.pause, SetBool.Request(data=True)).success
    h.send("cmd_speed", 45.0)
    assert h.spin_until(lambda: h.rig.runtime.model.speed_setpoint == 45.0)
    assert h.rig.runtime.model.step_count == 0
    assert h.call(h.pause, SetBool.Request(data=False)).success
    assert h.rig.runtime.model.step_count == 10


def test_as_fast_as_possible_and_sim_time_on_the_rig(harness):
    h = harness(Parameter("real_time_factor", value=0.0), Parameter("use_sim_time", value=True))
    # The rig is the clock source: use_sim_time must not stall it.
    assert h.spin_until(lambda: h.rig.runtime.model.time > 5.0)
    assert h.spin_until(lambda: len(h.clock) > 100)
    assert h.rig.diagnostics_values()["mode"] == "as_fast_as_possible"
    # Its own ROS clock follows the /clock it publishes.
    assert h.spin_until(lambda: h.rig.get_clock().now().nanoseconds > 1e9)
    # Switch to real time at run time and back.
    assert h.rig.set_parameters([Parameter("real_time_factor", value=1.0)])[0].successful
    assert h.rig.diagnostics_values()["mode"] == "real_time"


def test_namespace_for_a_second_rig(harness):
    h = harness(Parameter("publish_clock", value=False), namespace="/rig2")
    assert h.rig.get_fully_qualified_name() == "/rig2/rig"
    assert h.spin_until(lambda: len(h.joints) > 3 and len(h.floats["bit_speed"]) > 3)
    assert h.clock == []  # publish_clock: false
    assert h.call(h.pause, SetBool.Request(data=True)).success
    assert h.rig.runtime.paused


def test_parameter_overrides_like_a_params_file():
    context = Context()
    rclpy.init(context=context)
    try:
        # Integers where doubles are expected (as rcl types "57950") are accepted.
        node = RigNode(context=context, use_global_arguments=False, parameter_overrides=[
            Parameter("friction.static_torque", value=60000),
            Parameter("string.inertia", value=[2900, 388]),
            Parameter("rate_hz", value=2000)])
        assert node.get_parameter("friction.static_torque").value == 60000.0
        assert node.get_parameter("string.inertia").value == [2900.0, 388.0]
        assert node.config.rate_hz == 2000.0
        assert node.runtime.publish_rate == 100.0
        node.destroy_node()
        for params, name in [
            ([Parameter("friction.static_torque", value="big")], "friction.static_torque"),
            ([Parameter("no.such_thing", value=1.0)], "no.such_thing"),
            ([Parameter("string.elements", value=0)], "string.elements"),
            ([Parameter("drive.mode", value="turbo")], "drive.mode"),
            ([Parameter("friction.static_torque", value=math.nan)], "friction.static_torque"),
        ]:
            with pytest.raises(ConfigError) as info:
                RigNode(context=context, use_global_arguments=False,
                        parameter_overrides=params)
            assert info.value.name == name
            assert "\n" not in str(info.value)
    finally:
        rclpy.try_shutdown(context=context)


def test_commanded_run_equals_model_with_same_commands(harness):
    """Lockstep with changing commands follows RigModel with the same command sequence."""
    h = harness(Parameter("lockstep", value=True), Parameter("drive.mode", value="pi_speed"),
                Parameter("publish_rate_hz", value=50.0))
    assert h.spin_until(h.connected)
    speeds = [50.0, 40.0, 30.0, 30.0, 60.0, 55.0, 50.0, 45.0]
    for i, s in enumerate(speeds):
        h.send("cmd_speed", s)
        assert h.spin_until(lambda i=i: h.rig.runtime.gate.periods == i + 1)
    cfg = RigConfig.from_params({"drive.mode": "pi_speed", "publish_rate_hz": 50.0})
    model = RigModel(cfg)
    for s in speeds:
        model.command(Commands(speed_setpoint=s))
        row = model.run(20, every=20)[-1]
    assert h.spin_until(lambda: stamp(h.joints[-1]) == pytest.approx(row[F["time"]]))
    assert joint_row(h.joints[-1]) == ref_joint_row(row)
