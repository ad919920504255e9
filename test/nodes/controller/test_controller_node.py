"""In-process tests of the ``controller`` node: fresh context per test, no timing asserts."""

import functools

import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from drill_sim_ros.nodes.controller import ControllerNode
from drill_sim_ros.surface_wob import ZERO_TIME

from ..ros_graph import RosGraph


class Harness(RosGraph):
    """A controller and a fake rig node in one fresh context and executor."""

    def __init__(self, *overrides):
        super().__init__()
        self.ctl = self.add(ControllerNode(context=self.context,
                                           parameter_overrides=list(overrides)))
        self.rig = self.create_node("fake_rig")
        self.pub = {name: self.rig.create_publisher(Float64, name, 10)
                    for name in ("string_torque", "top_drive_speed", "motor_torque",
                                 "hook_load", "wob", "rop", "block_speed")}
        self.clock = self.rig.create_publisher(Clock, "/clock", 10)
        self.commands = []
        self.rig.create_subscription(Float64, "cmd_speed",
                                     lambda msg: self.commands.append(msg.data), 100)
        self.block_commands = []
        self.rig.create_subscription(Float64, "cmd_block_speed",
                                     lambda msg: self.block_commands.append(msg.data), 100)
        self.fed = {}
        self.rig.create_timer(0.01, lambda: self.measure(**self.fed))

    def feed(self, **values):
        """Keep publishing these measurements at 100 Hz, as the rig does."""
        self.fed = values

    def measure(self, speed=None, torque=None, motor=None, **axial):
        """Publish these; ``axial`` by topic name (hook_load, wob, rop, block_speed)."""
        for name, value in (("top_drive_speed", speed), ("string_torque", torque),
                            ("motor_torque", motor), *axial.items()):
            if value is not None:
                self.pub[name].publish(Float64(data=float(value)))

    def tick(self, seconds):
        msg = Clock()
        msg.clock.sec = int(seconds)
        msg.clock.nanosec = round((seconds - int(seconds)) * 1e9)
        self.clock.publish(msg)

@pytest.fixture
def harness(node_factory):
    return functools.partial(node_factory, Harness)


def connected(h):
    return (h.rig.count_subscribers("top_drive_speed") > 0
            and h.rig.count_publishers("cmd_speed") > 0 and h.ctl.count_subscribers(
                "cmd_speed") > 0)


def test_waits_for_speed_then_ramps_on_wall_time(harness):
    h = harness(Parameter("max_acceleration", value=10.0))
    assert h.spin_until(lambda: connected(h))
    h.spin_for(0.3)
    assert h.commands == []  # nothing before the top drive's speed is known
    h.feed(speed=0.0, torque=0.0)
    assert h.spin_until(lambda: len(h.commands) >= 20)
    assert h.commands[0] < 5.0
    assert all(b >= a for a, b in zip(h.commands, h.commands[1:], strict=False))
    assert max(h.commands) <= 50.0


def test_rejects_bad_parameters_with_reason(harness):
    h = harness()
    result = h.ctl.set_parameters([Parameter("setpoint", value=150.0)])[0]
    assert not result.successful and "max_speed" in result.reason
    result = h.ctl.set_parameters([Parameter("mode", value="turbo")])[0]
    assert not result.successful and "mode" in result.reason
    result = h.ctl.set_parameters([Parameter("impedance", value=-3.0)])[0]
    assert not result.successful
    result = h.ctl.set_parameters([Parameter("profile.times", value=[0.0, 5.0, 1.0]),
                                   Parameter("profile.speeds", value=[0.0, 1.0, 2.0])])
    assert not all(r.successful for r in result)
    result = h.ctl.set_parameters_atomically([Parameter("min_speed", value=60.0),
                                              Parameter("setpoint", value=70.0)])
    assert result.successful
    assert h.ctl.settings["setpoint"] == 70.0 and h.ctl.controller.settings["min_speed"] == 60.0
    desc = h.ctl.describe_parameter("impedance")
    assert "N*m*s/rad" in desc.description and desc.floating_point_range


def run_clock(h, start, seconds):
    """Publish /clock from ``start`` for ``seconds`` of sim time in 10 ms ticks, as fast as
    the executor takes them."""
    for i in range(1, round(seconds / 0.01) + 1):
        h.tick(start + 0.01 * i)
        h.spin_for(0.002)


def test_follows_sim_time_and_pauses_with_the_clock(harness):
    h = harness(Parameter("use_sim_time", value=True), Parameter("max_acceleration", value=10.0))
    assert h.spin_until(lambda: connected(h) and h.ctl.count_subscribers("/clock") > 0)
    h.tick(100.0)
    h.measure(speed=0.0, torque=0.0)
    assert h.spin_until(lambda: h.ctl.received["top_drive_speed"] > 0)
    run_clock(h, 100.0, 2.0)  # faster than real time
    assert h.spin_until(lambda: h.ctl.controller._t is not None
                        and h.ctl.controller._t > 101.99)
    # The ramp follows sim time, not wall time: 2 s at 10 rad/s^2 -> 20 rad/s.
    assert h.commands[-1] == pytest.approx(20.0, abs=0.5)
    # Paused clock: once the commands already in flight have arrived, no more come.
    h.spin_for(0.5)
    count = len(h.commands)
    h.spin_for(1.0)
    assert len(h.commands) == count


def test_sim_time_timer_goes_on_when_the_clock_jumps_back(harness):
    """A rig's ~/reset sends /clock back to 0: the controller's timer fires on the new times
    and the controller starts again from there."""
    h = harness(Parameter("use_sim_time", value=True))
    assert h.spin_until(lambda: connected(h) and h.ctl.count_subscribers("/clock") > 0)
    h.feed(speed=50.0, torque=0.0)
    h.tick(100.0)
    assert h.spin_until(lambda: h.ctl.received["top_drive_speed"] > 0)
    run_clock(h, 100.0, 0.5)
    assert h.spin_until(lambda: h.ctl.controller._t is not None
                        and h.ctl.controller._t > 100.4)
    h.tick(0.0)
    run_clock(h, 0.0, 0.5)
    assert h.spin_until(lambda: h.ctl.controller._t < 0.6), h.ctl.controller._t
    count = len(h.commands)
    run_clock(h, 0.5, 0.2)
    assert h.spin_until(lambda: len(h.commands) > count)


def test_mode_changes_at_run_time_over_the_parameter_service(harness):
    h = harness()
    client_node = rclpy.create_node("demo_client", context=h.context)
    h.executor.add_node(client_node)
    client = AsyncParameterClient(client_node, "controller")
    assert h.spin_until(lambda: client.services_are_ready())
    h.feed(speed=50.0, torque=38000.0)
    assert h.spin_until(lambda: len(h.commands) >= 3)
    future = client.set_parameters([Parameter("mode", value="ztorque")])
    assert h.spin_until(future.done)
    assert future.result().results[0].successful
    assert h.ctl.controller.mode == "ztorque"
    future = client.set_parameters([Parameter("ztorque.gain", value=-1.0)])
    assert h.spin_until(future.done)
    assert not future.result().results[0].successful
    # Let ztorque's filter start from the steady 38 kN*m (mode changes are bumpless: it
    # starts from the torque of its first update), then step the torque.
    h.commands.clear()
    h.feed(speed=50.0, torque=38000.0)
    assert h.spin_until(lambda: len(h.commands) >= 3)
    # A torque rise of 4094 N*m slows the top drive by about 4094 / 409.4 = 10 rad/s.
    h.commands.clear()
    h.feed(speed=50.0, torque=38000.0 + 4094.0)
    assert h.spin_until(lambda: len(h.commands) >= 3 and h.commands[-1] < 45.0)
    assert min(h.commands) > 35.0
    client_node.destroy_node()


def test_control_rate_change_restarts_timer(harness):
    h = harness()
    assert h.ctl.set_parameters([Parameter("control_rate_hz", value=20.0)])[0].successful
    assert h.ctl._timer.timer_period_ns == 50_000_000


DRILLING = {"speed": 12.0, "torque": 9.0e3, "hook_load": 1.2e6, "rop": 0.0, "block_speed": 0.0}


def test_autodriller_lowers_off_bottom_and_hoists_above_the_setpoint(harness):
    h = harness(Parameter("hoist_mode", value="autodriller"),
                Parameter("block_speed_limit", value=0.02),
                Parameter("block_acceleration_limit", value=1.0))
    assert h.spin_until(lambda: h.rig.count_subscribers("wob") > 0
                        and h.ctl.count_subscribers("cmd_block_speed") > 0)
    h.feed(wob=0.0, **DRILLING)  # off bottom: lower at the cap
    assert h.spin_until(lambda: h.block_commands and h.block_commands[-1] == 0.02)
    assert all(0.0 <= v <= 0.02 for v in h.block_commands)
    h.feed(wob=3.0e5, **DRILLING)  # 200 kN over the setpoint: pick up at the cap
    assert h.spin_until(lambda: h.block_commands[-1] == -0.02)
    assert len(h.commands) > 0  # the rotation channel runs beside it


def test_hook_load_source_waits_for_the_hook_load(harness):
    h = harness(Parameter("hoist_mode", value="autodriller"),
                Parameter("wob_source", value="hook_load"))
    assert h.spin_until(lambda: h.rig.count_subscribers("hook_load") > 0
                        and h.ctl.count_subscribers("cmd_block_speed") > 0)
    h.feed(speed=12.0, torque=9.0e3, wob=0.0, rop=0.0)
    assert h.spin_until(lambda: len(h.commands) >= 5)
    assert h.block_commands == [] and h.ctl.block_published == 0
    h.feed(**DRILLING)
    assert h.spin_until(lambda: len(h.block_commands) >= 3)
    hoist = h.ctl.controller.hoist
    assert hoist.hook_zero.zeroing and set(h.block_commands) == {0.0}  # held for the zero
    assert h.spin_until(lambda: not hoist.hook_zero.zeroing, timeout=ZERO_TIME + 10.0)
    assert hoist.off_bottom_hook_load == 1.2e6


def test_hoist_mode_none_sends_nothing_until_engaged_at_run_time(harness):
    h = harness()
    assert h.spin_until(lambda: connected(h))
    h.feed(wob=0.0, **DRILLING)
    assert h.spin_until(lambda: len(h.commands) >= 10)
    assert h.rig.count_publishers("cmd_block_speed") == 0
    assert h.block_commands == [] and h.ctl.block_published == 0
    h.feed(wob=0.0, **{**DRILLING, "block_speed": 0.004})
    assert h.ctl.set_parameters([Parameter("hoist_mode", value="autodriller")])[0].successful
    assert h.spin_until(lambda: len(h.block_commands) >= 3)
    assert h.block_commands[0] == pytest.approx(0.004)  # bumpless: from the block's speed
    assert h.ctl.set_parameters([Parameter("hoist_mode", value="none")])[0].successful
    sent, count = h.ctl.block_published, len(h.commands)
    assert h.spin_until(lambda: len(h.commands) >= count + 10)
    assert h.ctl.block_published == sent


def test_surface_measurements_read_only_the_rigs_view(harness):
    h = harness(Parameter("measurements", value="surface"), Parameter("setpoint", value=5.0))
    surface = h.rig.create_publisher(Float64, "surface/top_drive_speed", 10)
    assert h.spin_until(lambda: h.rig.count_subscribers("surface/top_drive_speed") > 0
                        and h.ctl.count_subscribers("cmd_speed") > 0)
    h.feed(speed=5.0, torque=0.0)  # the exact topics: ignored
    h.spin_for(0.3)
    assert h.commands == []
    surface.publish(Float64(data=5.0))
    assert h.spin_until(lambda: len(h.commands) >= 3)
    assert h.ctl.estimator.received["top_drive_speed"] == 1
    # back to exact at run time: the exact topics take over
    assert h.ctl.set_parameters([Parameter("measurements", value="exact")])[0].successful
    assert h.spin_until(lambda: h.ctl.received["top_drive_speed"] > 0)
    bad = h.ctl.set_parameters_atomically([Parameter("measurements", value="surface"),
                                           Parameter("torque_source", value="motor_torque")])
    assert not bad.successful and "torque_source" in bad.reason
