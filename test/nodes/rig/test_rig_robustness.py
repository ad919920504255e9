"""The rig never dies, never hangs and never publishes NaN, whatever it is sent: bounded work
per step, a failing step that is reported and recovered from, rejected values that change
nothing, cheap friction commands on a large chain, integers for doubles over the service."""

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from drill_sim_ros.nodes.rig import RigNode

from ..ros_graph import RosGraph


class Rig(RosGraph):
    """A rig plus a probe with command publishers and output subscribers."""

    def __init__(self, *overrides):
        super().__init__()
        self.rig = self.add(RigNode(context=self.context, parameter_overrides=list(overrides),
                                    use_global_arguments=False))
        self.probe = self.create_node("probe")
        self.joints, self.diags = [], []
        self.probe.create_subscription(JointState, "/joint_states", self.joints.append, 1000)
        self.probe.create_subscription(DiagnosticArray, "/diagnostics", self.diags.append, 100)
        self.cmd = {t: self.probe.create_publisher(Float64, t, 1000)
                    for t in ("cmd_speed", "cmd_torque", "cmd_wob")}
        self.reset = self.probe.create_client(Trigger, "/rig/reset")
        self.pause = self.probe.create_client(SetBool, "/rig/pause")
        self.params = AsyncParameterClient(self.probe, "rig")

    def set_remote(self, *params):
        """Set parameters over the parameter service; the SetParametersResult list."""
        assert self.spin_until(lambda: self.params.services_are_ready())
        future = self.params.set_parameters(list(params))
        assert self.spin_until(future.done)
        return future.result().results


@pytest.fixture
def rig(node_factory):
    return functools.partial(node_factory, Rig)


def _finite(joints):
    return all(math.isfinite(x) for m in joints for x in (*m.position, *m.velocity, *m.effort))


@pytest.mark.parametrize("params, name", [
    ([Parameter("friction.stribeck_speed", value=1e-7)], "friction.stribeck_speed"),
    ([Parameter("friction.stribeck_speed", value=1e-300)], "friction.stribeck_speed"),
    ([Parameter("friction.static_torque", value=1e300)], "friction.static_torque"),
    ([Parameter("string.stiffness", value=[1e300])], "string.stiffness"),
    ([Parameter("string.inertia", value=[2900.0, 1e-300])], "string.inertia"),
    ([Parameter("drive.torque_limit", value=1e308)], "drive.torque_limit"),
])
def test_values_implying_unbounded_work_or_overflow_are_rejected(rig, params, name):
    h = rig()
    result = h.rig.set_parameters(params)[0]
    assert not result.successful and name in result.reason, result.reason
    assert "\n" not in result.reason
    # Nothing changed: a reset brings back the same model and it keeps stepping.
    assert h.call(h.reset, Trigger.Request()).success
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 100)
    assert not h.rig.runtime.fault and _finite(h.joints)


def test_a_failing_step_is_reported_and_reset_recovers(rig):
    h = rig(Parameter("real_time_factor", value=0.0))
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 0)
    real_run = h.rig.runtime.model.run

    def broken(*args, **kw):
        raise RuntimeError("injected failure")

    h.rig.runtime.model.run = broken
    assert h.spin_until(lambda: h.rig.runtime.fault == "injected failure")
    h.diags.clear()
    assert h.spin_until(lambda: any(s.level == DiagnosticStatus.ERROR
                                    and "injected failure" in s.message
                                    for d in h.diags for s in d.status))
    # Still answering services and parameters while stopped.
    assert h.call(h.pause, SetBool.Request(data=False)).success
    assert h.rig.set_parameters([Parameter("drive.kp", value=40000.0)])[0].successful
    h.rig.runtime.model.run = broken  # the parameter cleared the fault; fail again
    assert h.spin_until(lambda: h.rig.runtime.fault == "injected failure")
    h.rig.runtime.model.run = real_run
    response = h.call(h.reset, Trigger.Request())
    assert response.success and "stepping resumed" in response.message
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 1000)
    assert not h.rig.runtime.fault and h.rig.runtime.faults == 2 and _finite(h.joints)


def test_a_rejected_command_changes_nothing(rig):
    h = rig(Parameter("friction.bit_radius", value=10.0),
            Parameter("friction.stribeck_speed", value=0.01),
            Parameter("friction.wob", value=100.0))
    model = h.rig.runtime.model
    before = (model.wob, model.friction_torques, model.nsub)
    for value in (1e308, math.inf, -1.0, 1e8):  # 1e8 N is in range but needs too many substeps
        h.cmd["cmd_wob"].publish(Float64(data=value))
    assert h.spin_until(lambda: h.rig.runtime.rejects.counts.get("cmd_wob", 0) == 4)
    assert (model.wob, model.friction_torques, model.nsub) == before
    assert "substeps" in h.rig.runtime.rejects.last_reason
    assert all(math.isfinite(x) for x in h.rig.runtime.model.friction_torques)


def test_torque_commands_cannot_overflow_the_state(rig):
    h = rig(Parameter("drive.mode", value="torque"),
            Parameter("drive.torque_limit", value=1e8),
            Parameter("real_time_factor", value=0.0))
    h.cmd["cmd_torque"].publish(Float64(data=1e308))
    h.cmd["cmd_torque"].publish(Float64(data=1e8))
    assert h.spin_until(lambda: h.rig.runtime.rejects.counts.get("cmd_torque", 0) == 1
                        and h.rig.runtime.model.torque_command == 1e8)
    assert h.spin_until(lambda: h.rig.runtime.model.time > 20.0)
    assert not h.rig.runtime.fault and np.isfinite(h.rig.runtime.model.state).all()
    assert _finite(h.joints)


def test_wob_commands_on_a_large_chain_solve_no_eigenproblem(rig, monkeypatch):
    n = 200
    h = rig(Parameter("string.inertia", value=[2900.0] + [2.0] * (n - 1) + [388.0]),
            Parameter("string.stiffness", value=[432.0 * n] * n),
            Parameter("string.damping", value=[0.0] * n),
            Parameter("string.ground_damping", value=[0.01] * n + [18.0]),
            Parameter("friction.bit_radius", value=0.1))
    solves = []
    real = np.linalg.eigvals
    monkeypatch.setattr(np.linalg, "eigvals", lambda a: solves.append(a.shape) or real(a))
    assert h.spin_until(lambda: h.rig.count_publishers("/cmd_wob") > 0
                        and h.probe.count_subscribers("/cmd_wob") > 0)
    values = [90_000.0 + 100.0 * i for i in range(100)]
    for value in values + [values[-1]] * 20:  # a flood, then repeats of the last value
        h.cmd["cmd_wob"].publish(Float64(data=value))
    assert h.spin_until(lambda: h.rig.runtime.model.wob == values[-1])
    h.spin_for(0.3)
    assert solves == []
    assert h.rig.runtime.rejects.total == 0 and not h.rig.runtime.fault


def test_integers_set_over_the_service_become_doubles(rig):
    h = rig()
    results = h.set_remote(Parameter("drive.speed_setpoint", value=30),
                           Parameter("string.ground_damping", value=[18, 20]),
                           Parameter("friction.wob", value="heavy"))
    assert [r.successful for r in results] == [True, True, False]
    value = h.rig.get_parameter("drive.speed_setpoint")
    assert value.type_ == Parameter.Type.DOUBLE and value.value == 30.0
    assert h.rig.runtime.model.speed_setpoint == 30.0
    assert list(h.rig.get_parameter("string.ground_damping").value) == [18.0, 20.0]
    # A string where a double is declared is still refused, and an integer that does not
    # convert exactly stays an integer (and is refused).
    assert not h.set_remote(Parameter("drive.kp", value=2**53 + 1))[0].successful


@pytest.mark.parametrize("param", [
    Parameter("well.survey_md", value=[0.0, 1000.0, 2000.0]),  # unequal to the others
    Parameter("well.survey_azimuth", value=[0.0, 0.0, float("nan"), 0.0]),
    Parameter("well.survey_inclination", value=[0.0, 0.0, 60.0, 1e308]),
])
def test_a_bad_survey_on_a_running_rig_is_rejected_and_changes_nothing(rig, param):
    from drill_sim_ros.paramfile import load_param_file

    preset = load_param_file(str(Path(__file__).parents[3] / "config" /
                                 "drilling_build_hold.yaml"))
    h = rig(*(Parameter(k, value=v) for k, v in preset.items()))
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 10)
    result = h.rig.set_parameters([param])[0]
    assert not result.successful and "survey" in result.reason, result.reason
    assert "\n" not in result.reason
    assert h.call(h.reset, Trigger.Request()).success
    assert h.spin_until(lambda: h.rig.runtime.model.step_count > 100)
    assert not h.rig.runtime.fault and _finite(h.joints)
