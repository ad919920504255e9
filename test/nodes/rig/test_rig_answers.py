"""The rig answers every service and parameter call within a second, whatever it changes.

A client switches a running real-time rig to the longest chain it accepts (a geometry string
of 2,000 elements) and to the highest step rate, resets, and keeps calling meanwhile (pause,
resume, get and set parameters, reset again, back to the small chain): every call is timed
from the request to the answer on the client's side, and the rig's outputs keep coming."""

import functools
import time

import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from drill_sim_ros.nodes.rig import RigNode

from ..ros_graph import RosGraph

ANSWER_S = 1.0  # s: the longest a call may take
PREPARING_S = 5.0  # s a preparation takes in the slow-preparation test


class Client(RosGraph):
    """A real-time rig and a client that times each call it makes."""

    def __init__(self, *overrides):
        super().__init__()
        self.rig = self.add(RigNode(context=self.context, parameter_overrides=list(overrides),
                                    use_global_arguments=False))
        self.probe = self.create_node("client")
        self.joints = []
        self.probe.create_subscription(JointState, "/joint_states", self.joints.append, 1000)
        self.reset = self.probe.create_client(Trigger, "/rig/reset")
        self.pause = self.probe.create_client(SetBool, "/rig/pause")
        self.params = AsyncParameterClient(self.probe, "rig")
        assert self.spin_until(lambda: self.params.services_are_ready()
                               and self.reset.service_is_ready())
        self.took: list[tuple[str, float]] = []

    def timed(self, what, future):
        """Spin until ``future`` is done; record how long it took; its result."""
        start = time.monotonic()
        assert self.spin_until(future.done, timeout=10.0), f"{what}: no answer in 10 s"
        self.took.append((what, time.monotonic() - start))
        return future.result()

    def set(self, *params):
        results = self.timed(f"set {params[0].name}", self.params.set_parameters(list(params)))
        assert all(r.successful for r in results.results), results
        return results

    def call(self, what, client, request):
        return self.timed(what, client.call_async(request))

    def exercise(self, switched=lambda: True, timeout=60.0):
        """Reset, then pause, resume and read while the new model is prepared (compiled on
        its loop's first use) until ``switched()``, and while it runs."""
        assert self.call("reset", self.reset, Trigger.Request()).success
        end = time.monotonic() + timeout
        while not switched():
            assert time.monotonic() < end, f"no switch to the new model in {timeout:g} s"
            assert self.call("pause", self.pause, SetBool.Request(data=True)).success
            assert self.call("resume", self.pause, SetBool.Request(data=False)).success
            self.timed("get", self.params.get_parameters(["rate_hz", "string.elements"]))
            self.spin_for(0.05)
        for _ in range(3):
            assert self.call("pause", self.pause, SetBool.Request(data=True)).success
            assert self.call("resume", self.pause, SetBool.Request(data=False)).success
            self.timed("get", self.params.get_parameters(["rate_hz", "string.elements"]))
        seen = len(self.joints)
        assert self.spin_until(lambda: len(self.joints) > seen + 5), "the outputs stopped"

    def slow_calls(self):
        return [(what, round(s, 3)) for what, s in self.took if s > ANSWER_S]


@pytest.fixture
def client(node_factory):
    return functools.partial(node_factory, Client)


def test_switching_to_the_longest_chain_answers_every_call_within_a_second(client):
    h = client(Parameter("real_time_factor", value=1.0))
    h.set(Parameter("string.model", value="geometry"), Parameter("string.elements", value=2000))
    h.exercise(lambda: h.rig.runtime.model.config.chain.elements == 2000)
    h.set(Parameter("string.elements", value=1))
    h.exercise(lambda: h.rig.runtime.model.config.chain.elements == 1)
    assert not h.slow_calls(), h.took


def test_the_highest_step_rate_answers_every_call_within_a_second(client):
    h = client(Parameter("real_time_factor", value=1.0))
    h.set(Parameter("rate_hz", value=100000.0))
    h.exercise(lambda: h.rig.runtime.model.config.rate_hz == 100000.0)
    h.set(Parameter("rate_hz", value=1000.0))
    h.exercise(lambda: h.rig.runtime.model.config.rate_hz == 1000.0)
    assert not h.slow_calls(), h.took


def test_a_slow_preparation_answers_applying_and_switches_between_steps(client, monkeypatch):
    """A model that takes seconds to prepare (as the first use of a drive model compiles its
    step loop): the reset answers at once, the current model keeps stepping, the diagnostics
    say what is prepared, and the rig switches to the new model when it is ready."""
    import drill_sim_ros.runtime.rig as rig_module

    h = client(Parameter("real_time_factor", value=1.0))
    started = []

    class SlowToPrepare(rig_module.RigModel):
        def run(self, n_steps, *args, **kwargs):
            if n_steps == 1 and not started:
                started.append(time.monotonic())
                time.sleep(PREPARING_S)  # the preparation thread's "compile"
            return super().run(n_steps, *args, **kwargs)

    monkeypatch.setattr(rig_module, "RigModel", SlowToPrepare)
    h.set(Parameter("drive.mode", value="pi_speed"))
    answer = h.call("reset", h.reset, Trigger.Request())
    assert answer.success and answer.message.startswith("applying drive.mode"), answer.message
    assert started and h.rig.diagnostics_values()["preparing"] == "drive.mode"
    before = h.rig.runtime.model.time
    assert h.call("reset again", h.reset, Trigger.Request()).message.startswith("applying")
    assert h.call("pause", h.pause, SetBool.Request(data=True)).success
    assert h.call("resume", h.pause, SetBool.Request(data=False)).success
    seen = len(h.joints)  # the current model steps on, in real time, while it prepares
    assert h.spin_until(lambda: h.rig.runtime.model.time > before + 0.1
                        and len(h.joints) > seen + 5)
    assert h.rig.runtime.model.config.drive.mode == "ideal_speed"
    # (then the real compile, if this process has not used the PI loop yet)
    assert h.spin_until(lambda: h.rig.runtime.model.config.drive.mode == "pi_speed", timeout=180.0)
    assert time.monotonic() - started[0] >= PREPARING_S
    assert h.rig.runtime.model.time < 1.0 and h.rig.diagnostics_values()["preparing"] == ""
    assert not h.slow_calls(), h.took
