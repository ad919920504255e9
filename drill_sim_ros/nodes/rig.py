"""The ``rig`` node: the simulated drilling rig on the ROS graph.

External controllers drive it over ``cmd_speed`` / ``cmd_torque`` / ``cmd_wob`` /
``cmd_block_speed`` / ``cmd_flow_rate`` (Float64) and read its outputs (Float64 topics,
``joint_states``, ``/clock``, ``diagnostics``; with ``sensors.enabled`` also the rig's
instruments, ``surface/*``, ``downhole/*`` and ``downhole_memory/*``, from
:mod:`drill_sim_ros.physics.instruments`). Three timing modes (docs/nodes.md): real
time (default; sim time follows the steady clock times ``real_time_factor``), as fast as
possible (``real_time_factor: 0``) and ``lockstep`` (one publish period per command
message, bit-identical to ``drill-sim simulate``). Besides its own ``~/pause`` and ``~/reset``
it serves ROS 2's standard simulator services (:mod:`.simulation_services`).

The rig itself is :class:`drill_sim_ros.runtime.Rig` (model, instruments, pacing thread,
pause, reset, parameter changes, counters; docs/runtime.md); this module is the ROS glue:
parameters, publishers, subscriptions, services and the diagnostics message.
"""

from __future__ import annotations

import operator
import sys
from collections.abc import Sequence
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from .. import catalogue, diagnostics
from ..bag import cdr
from ..physics import COLUMN, Commands, RigConfig
from ..rig_parameters import RIG_PARAMETERS, RIG_SPECS, RigSettings
from ..runtime import Rig
from . import simulation_services
from .main import run_node, spin_forever
from .params import descriptor, integers_as_doubles, plain, take_overrides

__all__ = ["COMMAND_QOS", "FLOAT_TOPICS", "LOCKSTEP_COMMAND_QOS", "OUTPUT_QOS", "RigNode", "main"]

#: Float64 output topics (relative names), as in offline bags (drill_sim_ros.catalogue).
FLOAT_TOPICS = tuple(catalogue.SCALAR_TOPICS)
COMMAND_TOPICS = catalogue.COMMAND_TOPICS
DIAGNOSTICS_PERIOD_S = 1.0

OUTPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=catalogue.OUTPUT_QOS.depth,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
COMMAND_QOS = OUTPUT_QOS
#: Lockstep: each command is one period, so none may fall out of a short queue while the
#: executor is busy (a lost one would stall the controller's loop, which waits for outputs).
LOCKSTEP_COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST,
                                  depth=catalogue.COMMAND_QOS.lockstep_depth,
                                  reliability=ReliabilityPolicy.RELIABLE,
                                  durability=DurabilityPolicy.VOLATILE)
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=catalogue.CLOCK_QOS.depth,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

_TIME = COLUMN["time"]
_RCLPY_OWNED = {"use_sim_time"}  # declared by rclpy itself


def _stamp(seconds: float) -> Time:
    ns = round(seconds * 1e9)
    sec, nanosec = divmod(ns, 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


class RigNode(Node):
    """The simulated rig. Raises ConfigError (after cleaning up) for bad parameters."""

    def __init__(self, *, node_name: str = "rig", **node_options: Any) -> None:
        """``node_options`` go to rclpy's Node (context, namespace, parameter_overrides...)."""
        node_options.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(node_name, **node_options)
        self.runtime: Rig | None = None
        self._simulation = None
        try:
            self._setup()
        except BaseException:
            if self.runtime is not None:
                self.runtime.stop()
            super().destroy_node()
            raise

    # ------------------------------------------------------------------ set-up
    def _setup(self) -> None:
        cfg = RigSettings.from_params(take_overrides(self))  # ConfigError names the parameter
        values = cfg.values
        for spec in RIG_PARAMETERS:
            if spec.name in _RCLPY_OWNED and self.has_parameter(spec.name):
                continue
            self.declare_parameter(spec.name, values[spec.name], descriptor(spec),
                                   ignore_override=True)
        rig = self.runtime = Rig(cfg, log=self.get_logger(), warm=True)
        config = rig.config
        axial = config.axial is not None  # axial.enabled is read-only: fixed for the node
        hydraulic = config.hydraulics is not None  # so are hydraulics and the motor
        motor = config.motor is not None
        col = rig.columns
        scalar = catalogue.scalar_topics(axial, hydraulic, motor)
        names, position, velocity, effort = catalogue.joints(axial, motor)
        self._position = operator.itemgetter(*(col[f] for f in position))
        self._velocity = operator.itemgetter(*(col[f] for f in velocity))
        self._effort = operator.itemgetter(*(col[f] for f in effort))
        self._joint_names = names
        # Outputs go out as CDR bytes from drill_sim_ros.bag.cdr (the messages rclpy would
        # build, for a third of the CPU): (publisher, column) per Float64 topic.
        self._float_outputs = tuple(
            (self.create_publisher(Float64, t, OUTPUT_QOS), col[field])
            for t, field in scalar.items())
        self._joint_pub = self.create_publisher(JointState, "joint_states", OUTPUT_QOS)
        self._clock_pub = self.create_publisher(ClockMsg, "/clock", CLOCK_QOS)
        self._diag_pub = self.create_publisher(DiagnosticArray, "diagnostics", OUTPUT_QOS)
        self._instrument_pubs: dict[str, Any] = {}
        self._add_instrument_publishers()
        command_qos = LOCKSTEP_COMMAND_QOS if rig.lockstep else COMMAND_QOS
        for topic, field in catalogue.COMMANDS.items():
            self.create_subscription(
                Float64, topic,
                lambda msg, t=topic, f=field: rig.command(t, Commands(**{f: float(msg.data)})),
                command_qos)
        self.create_service(SetBool, "~/pause", self._on_pause)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self._simulation = simulation_services.attach(self, rig)  # the standard's services
        self.add_pre_set_parameters_callback(integers_as_doubles(RIG_SPECS))
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        if rig.lockstep:
            # Without a pacing thread, executor timers do the periodic work. (With one, the
            # thread publishes diagnostics itself: an executor timer, even an idle one, holds
            # the GIL for about a millisecond each time it fires, just when a tick is due.)
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self._diag_timer = self.create_timer(DIAGNOSTICS_PERIOD_S,
                                                 self._publish_diagnostics, clock=steady)
            self._offer_timer = self.create_timer(0.1, rig.reoffer, clock=steady)
        self.get_logger().info("rig: " + rig.banner())
        rig.start(self._publish_row, report=self._publish_diagnostics, alive=self.context.ok)

    @property
    def config(self) -> RigConfig:
        """The configuration the model runs."""
        return self.runtime.config

    def destroy_node(self) -> None:
        """Stop the pacing thread, then destroy the node."""
        if self._simulation is not None:
            self._simulation.close()
        if self.runtime is not None:
            self.runtime.stop()
        super().destroy_node()

    # ------------------------------------------------------------------ publishing
    def _add_instrument_publishers(self) -> None:
        """A publisher for each of the instruments' topics that has none yet."""
        for topic in self.runtime.instrument_topics:
            if topic not in self._instrument_pubs:
                self._instrument_pubs[topic] = self.create_publisher(Float64, topic,
                                                                     OUTPUT_QOS)

    def _publish_row(self, row: Sequence[float], readings: list) -> None:
        """The runtime's outputs: one output row (OUTPUT_FIELDS order) and the instruments'
        readings up to its time (called with the rig's lock held)."""
        pubs = self._instrument_pubs
        for _, topic, value in readings:
            publisher = pubs.get(topic)
            if publisher is None:  # a reset changed the instruments
                self._add_instrument_publishers()
                publisher = pubs[topic]
            publisher.publish(cdr.encode_float64(value))
        for publisher, column in self._float_outputs:
            publisher.publish(cdr.encode_float64(row[column]))
        sec, nanosec = cdr.split_ns(round(row[_TIME] * 1e9))
        if self.runtime.publish_clock:
            self._clock_pub.publish(cdr.encode_clock(sec, nanosec))
        self._joint_pub.publish(cdr.encode_joint_state(
            sec, nanosec, "", self._joint_names, self._position(row), self._velocity(row),
            self._effort(row)))

    # ------------------------------------------------------------------ services
    def _on_pause(self, request: SetBool.Request, response: SetBool.Response
                  ) -> SetBool.Response:
        response.message = self.runtime.pause(bool(request.data))
        response.success = True
        return response

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response
                  ) -> Trigger.Response:
        """Reset to t = 0 with every parameter as set (``Rig.reset``: a structural change
        is prepared off the executor, and the call answers within PREPARE_WAIT_S)."""
        answer = self.runtime.reset()
        response.success, response.message = answer.success, answer.message
        return response

    # ------------------------------------------------------------------ parameters
    def _validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        reason = self.runtime.check_updates({p.name: plain(p.value) for p in params})
        return SetParametersResult(successful=not reason, reason=reason)

    def _apply_parameters(self, params: list[Parameter]) -> None:
        self.runtime.apply_updates()

    # ------------------------------------------------------------------ diagnostics
    def diagnostics_values(self) -> dict[str, Any]:
        """Everything the diagnostics message reports, as plain values."""
        return self.runtime.diagnostics_values()

    def _publish_diagnostics(self) -> None:
        try:
            d = self.runtime.diagnostics_values()
            arr = DiagnosticArray(status=[
                DiagnosticStatus(name=s.name, level=bytes([s.level]), message=s.message,
                                 hardware_id="drill_sim_ros",
                                 values=[KeyValue(key=k, value=t) for k, t in s.values])
                for s in diagnostics.statuses(d, self.get_fully_qualified_name())])
            arr.header.stamp = _stamp(d["sim_time_s"])
            self._diag_pub.publish(arr)
        except Exception as exc:
            if self.context.ok():
                self.get_logger().error(f"diagnostics failed: {exc}",
                                        throttle_duration_sec=10.0)


def main(args: list[str] | None = None) -> int:
    """Console entry point ``rig``: exit 0 on SIGINT/SIGTERM, 2 on bad parameters."""

    def spin(executor: Executor, node: RigNode) -> int:
        if not node.runtime.lockstep:
            # Bound how long the executor thread can keep the pacing thread off the GIL.
            sys.setswitchinterval(0.001)
        spin_forever(executor)
        return 0

    return run_node("rig", RigNode, args, spin=spin)

if __name__ == "__main__":
    sys.exit(main())
