"""In-process tests of the ``controller`` node's auto-driller: the standpipe pressure, the
``~/zero_off_bottom`` service and the auto-driller's parameters (fresh context per test)."""

import functools
import time
from pathlib import Path

import pytest
from rclpy.parameter import Parameter
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from .test_controller_node import DRILLING, Harness

RIG_FILE = str(Path(__file__).resolve().parents[3] / "config" / "drilling_vertical.yaml")


class PumpHarness(Harness):
    """The fake rig also publishes a standpipe pressure; a client for the zero service."""

    def __init__(self, *overrides):
        super().__init__(*overrides)
        self.pub["standpipe_pressure"] = self.rig.create_publisher(Float64,
                                                                   "standpipe_pressure", 10)
        self.zero = self.rig.create_client(Trigger, "/controller/zero_off_bottom")


@pytest.fixture
def harness(node_factory):
    return functools.partial(node_factory, PumpHarness)


def engaged(h):
    return (h.rig.count_subscribers("standpipe_pressure") > 0
            and h.ctl.count_subscribers("cmd_block_speed") > 0)


def test_zero_off_bottom_records_the_latest_pressure_and_answers_within_a_second(harness):
    h = harness(Parameter("hoist_mode", value="autodriller"))
    assert h.spin_until(lambda: engaged(h))
    h.feed(wob=0.0, standpipe_pressure=1.8e7, **DRILLING)
    assert h.spin_until(lambda: h.ctl.received["standpipe_pressure"] > 0
                        and len(h.block_commands) > 0)
    assert h.ctl.controller.hoist.off_bottom_pressure == 1.8e7  # taken at engagement
    h.feed(wob=0.0, standpipe_pressure=1.9e7, **{**DRILLING, "hook_load": 1.1e6})
    assert h.spin_until(lambda: h.ctl._last["standpipe_pressure"] == 1.9e7
                        and h.ctl._last["hook_load"] == 1.1e6)
    assert h.spin_until(h.zero.service_is_ready)
    start = time.monotonic()
    response = h.call(h.zero, Trigger.Request())
    assert time.monotonic() - start < 1.0
    assert response.success and "1.9e+07 Pa" in response.message, response.message
    assert "the block held" in response.message, response.message
    hoist = h.ctl.controller.hoist
    assert hoist.off_bottom_pressure == 1.9e7
    assert hoist.hook_zero.zeroing  # the hook load's zero is taken again, over time


def test_zero_off_bottom_refuses_with_a_reason(harness):
    h = harness()  # hoist_mode none
    response = h.call(h.zero, Trigger.Request())
    assert not response.success and "hoist_mode" in response.message
    assert h.ctl.set_parameters([Parameter("hoist_mode", value="autodriller")])[0].successful
    response = h.call(h.zero, Trigger.Request())  # nothing measured yet
    assert not response.success and "standpipe_pressure" in response.message


def test_delta_p_loop_waits_for_the_pressure(harness):
    h = harness(Parameter("hoist_mode", value="autodriller"),
                Parameter("delta_p_setpoint", value=2.0e6))
    assert h.spin_until(lambda: engaged(h))
    h.feed(wob=0.0, **DRILLING)
    assert h.spin_until(lambda: len(h.commands) >= 10)
    assert h.block_commands == []  # no pressure, no block command
    h.feed(wob=0.0, standpipe_pressure=1.8e7, **DRILLING)
    assert h.spin_until(lambda: len(h.block_commands) >= 3)
    # with the loop off again, nothing waits for the pressure
    assert h.ctl.set_parameters([Parameter("delta_p_setpoint", value=0.0)])[0].successful
    assert h.ctl.controller.hoist.active() == ("wob", "rop", "torque")


def test_autodriller_parameters_have_ranges_and_bad_values_are_refused(harness):
    h = harness()
    desc = h.ctl.describe_parameter("delta_p_setpoint")
    assert "Pa" in desc.description and desc.floating_point_range
    assert desc.floating_point_range[0].from_value == 0.0
    desc = h.ctl.describe_parameter("autodriller.delta_p_kp")
    assert desc.floating_point_range[0].from_value > 0.0
    for name, value, word in (("delta_p_setpoint", -1.0, "delta_p_setpoint"),
                              ("delta_p_limit", 2.0e8, "delta_p_limit"),
                              ("autodriller.filter_time", -1.0, "autodriller.filter_time"),
                              ("autodriller.rig_file", "no_such_rig.yaml", "No such file")):
        result = h.ctl.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and word in result.reason, (name, result.reason)
        assert "\n" not in result.reason
    assert h.ctl.settings.derived == {}
    result = h.ctl.set_parameters([Parameter("autodriller.rig_file", value=RIG_FILE),
                                   Parameter("setpoint", value=12.0)])
    assert all(r.successful for r in result)
    derived = h.ctl.controller.settings.derived
    assert derived["autodriller.integral_time"] == pytest.approx(23.78, rel=1e-3)
    assert h.ctl.controller.hoist.gains()["wob"] == derived["autodriller.wob_kp"]
    assert h.ctl.set_parameters([Parameter("delta_p_setpoint", value=3)])[0].successful
    assert h.ctl.settings["delta_p_setpoint"] == 3.0  # an integer taken as a double
