"""A client of ROS 2's standard simulator interface, written only against the standard's
types (``simulation_interfaces``) and the common message packages, as a test harness for
any simulator would be: it imports nothing of drill_sim_ros. It times every call, and records
``/clock`` and a simulator's ``joint_states`` and Float64 outputs as they arrive."""

import time
from collections import defaultdict

import rclpy
from rclpy.action import ActionClient
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from simulation_interfaces.action import SimulateSteps
from simulation_interfaces.msg import SimulationState
from simulation_interfaces.srv import (
    GetSimulationState,
    GetSimulatorFeatures,
    ResetSimulation,
    SetSimulationState,
    StepSimulation,
)
from std_msgs.msg import Float64

#: depth of the output subscriptions: a long stepping run publishes many periods at once
DEPTH = 100_000


class SimClient:
    """The standard services and action of the simulator node ``node`` in ``namespace``, and
    the outputs it publishes in that namespace (``joint_states`` and the ``floats``)."""

    def __init__(self, node: str, namespace: str = "", floats: tuple[str, ...] = (),
                 timeout: float = 60.0) -> None:
        self.timeout = timeout
        self.context = Context()
        rclpy.init(context=self.context)
        # Outputs and calls on two nodes with an executor each: an answer is taken as soon as
        # it arrives, not after the outputs a long run of steps published before it.
        self.executor = SingleThreadedExecutor(context=self.context)
        self.node = rclpy.create_node("standard_client", context=self.context)
        self.executor.add_node(self.node)
        self.call_executor = SingleThreadedExecutor(context=self.context)
        self.caller = rclpy.create_node("standard_client_calls", context=self.context)
        self.call_executor.add_node(self.caller)
        self.sim = f"{namespace}/{node}"
        self.durations: list[tuple[str, float]] = []  # (call, s until answered)
        self.clock: list[int] = []  # ns, in order of arrival
        self.joints: dict[int, tuple] = {}  # header stamp ns -> (names, pos, vel, effort)
        self.floats: dict[str, list[float]] = defaultdict(list)
        qos = QoSProfile(depth=DEPTH)
        self.node.create_subscription(Clock, "/clock", self._on_clock, QoSProfile(depth=DEPTH))
        self.node.create_subscription(JointState, f"{namespace}/joint_states", self._on_joints,
                                      qos)
        for topic in floats:
            self.node.create_subscription(Float64, f"{namespace}/{topic}",
                                          lambda m, t=topic: self.floats[t].append(m.data), qos)
        self._clients = {}
        self.action = ActionClient(self.caller, SimulateSteps, f"{self.sim}/simulate_steps")

    def close(self) -> None:
        self.executor.shutdown()
        self.call_executor.shutdown()
        self.caller.destroy_node()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    # ------------------------------------------------------------------ spinning
    def spin_until(self, condition, timeout: float | None = None) -> bool:
        """Spin outputs and calls until ``condition()``; False after ``timeout``."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while time.monotonic() < deadline:
            self.call_executor.spin_once(timeout_sec=0.005)
            self.executor.spin_once(timeout_sec=0.005)
            if condition():
                return True
        return False

    def settle(self, quiet: float = 0.3) -> None:
        """Take the outputs in flight: spin until none has arrived for ``quiet`` s (a paused
        simulator publishes nothing, so this ends)."""
        def count():
            return len(self.clock) + len(self.joints) + sum(map(len, self.floats.values()))

        seen, last = count(), time.monotonic()
        deadline = last + self.timeout
        while time.monotonic() - last < quiet and time.monotonic() < deadline:
            self.spin_until(lambda: False, timeout=0.05)
            if count() != seen:
                seen, last = count(), time.monotonic()

    def _wait_call(self, condition, timeout: float | None = None) -> bool:
        """Spin the calls only (the outputs wait in their queues) until ``condition()``."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while time.monotonic() < deadline:
            self.call_executor.spin_once(timeout_sec=0.01)
            if condition():
                return True
        return False

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, timeout=seconds)

    def _on_clock(self, msg: Clock) -> None:
        self.clock.append(msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    def _on_joints(self, msg: JointState) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.joints[stamp] = (tuple(msg.name), tuple(msg.position), tuple(msg.velocity),
                              tuple(msg.effort))

    # ------------------------------------------------------------------ calls
    def ready(self, timeout: float) -> bool:
        """Wait until the simulator serves GetSimulatorFeatures (the one every simulator
        following the standard serves)."""
        client = self._clients["get_simulator_features"] = self.caller.create_client(
            GetSimulatorFeatures, f"{self.sim}/get_simulator_features")
        return self.spin_until(client.service_is_ready, timeout=timeout)

    def call(self, srv_type, name: str, request):
        """Call ``<sim>/<name>``; the response. Records how long the answer took."""
        client = self._clients.get(name)
        if client is None:
            client = self._clients[name] = self.caller.create_client(
                srv_type, f"{self.sim}/{name}")
        assert self.spin_until(client.service_is_ready), f"{self.sim}/{name} is not served"
        start = time.monotonic()
        future = client.call_async(request)
        assert self._wait_call(future.done), f"{self.sim}/{name} did not answer"
        self.durations.append((name, time.monotonic() - start))
        return future.result()

    def features(self):
        return self.call(GetSimulatorFeatures, "get_simulator_features",
                         GetSimulatorFeatures.Request()).features

    def state(self) -> int:
        response = self.call(GetSimulationState, "get_simulation_state",
                             GetSimulationState.Request())
        assert response.result.result == response.result.OK, response.result
        return response.state.state

    def set_state(self, state: int):
        """The result (code and message) of SetSimulationState."""
        return self.call(SetSimulationState, "set_simulation_state",
                         SetSimulationState.Request(state=SimulationState(state=state))).result

    def step(self, steps: int):
        return self.call(StepSimulation, "step_simulation",
                         StepSimulation.Request(steps=steps)).result

    def reset(self, scope: int):
        return self.call(ResetSimulation, "reset_simulation",
                         ResetSimulation.Request(scope=scope)).result

    # ------------------------------------------------------------------ the action
    def send_goal(self, steps: int, feedback: list):
        """Send a SimulateSteps goal; its goal handle (accepted). Feedback goes to
        ``feedback`` as (completed, remaining)."""
        assert self.spin_until(self.action.server_is_ready)

        def on_feedback(msg):
            feedback.append((msg.feedback.completed_steps, msg.feedback.remaining_steps))

        future = self.action.send_goal_async(SimulateSteps.Goal(steps=steps),
                                             feedback_callback=on_feedback)
        assert self.spin_until(future.done)
        handle = future.result()
        assert handle.accepted
        return handle

    def result(self, handle):
        """(status, Result) of a goal, once it ends."""
        future = handle.get_result_async()
        assert self.spin_until(future.done)
        return future.result().status, future.result().result.result

    def cancel(self, handle):
        future = handle.cancel_goal_async()
        assert self.spin_until(future.done)
        return future.result()
