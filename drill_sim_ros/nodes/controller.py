"""The ``controller`` node: a top-drive stick-slip controller driving the rig over topics.

Thin ROS glue around ``drill_sim_ros.control.Controller`` (the laws are pure Python there):

- subscribes ``string_torque`` (N·m), ``top_drive_speed`` (rad/s), ``motor_torque`` (N·m),
  all ``std_msgs/msg/Float64``;
- publishes ``cmd_speed`` (rad/s, Float64) at ``control_rate_hz`` on the node's clock: sim
  time with ``use_sim_time: true`` (the rig's ``/clock``; faster than real time works, and
  a paused clock pauses the controller) or wall time;
- parameters (``drill_sim_ros.control.CONTROLLER_PARAMETERS``) all changeable at run time,
  ``mode`` included, validated as a whole: a bad value is rejected with the reason;
- with ``hoist_mode: autodriller`` (the auto-driller, beside the rotation ``mode``) also
  subscribes ``hook_load`` (N), ``wob`` (N), ``rop`` (m/s), ``block_speed`` (m/s) and
  publishes ``cmd_block_speed`` (m/s, positive lowers the block) at ``control_rate_hz``,
  once the WOB source (``wob`` or ``hook_load``), ``rop``, ``string_torque`` and
  ``block_speed`` have arrived (it starts from the block's speed). With
  ``hoist_mode: none`` (the default) nothing is published on ``cmd_block_speed``: the
  block topics are only created when the auto-driller is first engaged, and stay idle
  after a switch back to ``none`` (the rig then keeps the last command);
- with the auto-driller also subscribes ``standpipe_pressure`` (Pa) for its differential
  pressure loop (needed, and waited for, only with ``delta_p_setpoint`` or
  ``delta_p_limit`` set), and serves ``~/zero_off_bottom`` (``std_srvs/srv/Trigger``): the
  driller's zero, taking the latest standpipe pressure as the off-bottom one and the
  off-bottom hook load again by the driller's rule (``drill_sim_ros.surface_wob``);
- with ``autodriller.rig_file`` set, the auto-driller's gains are derived from that rig
  parameter file (``drill_sim_ros.control.tuning``) and logged;
- with ``measurements: surface`` it reads the rig's instruments instead of the exact topics
  (``drill_sim_ros.control.measurements``: ``surface/*`` and ``downhole/wob``, the block
  speed and ROP from ``surface/block_position``); a switch at run time subscribes the other
  set.

Nothing is published until a ``top_drive_speed`` has arrived, so that the first command
ramps from the speed the top drive actually has.

    ros2 run drill_sim_ros controller --ros-args -p use_sim_time:=true -p mode:=ztorque
"""

from __future__ import annotations

import sys
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from ..control import CONTROLLER_PARAMETERS, PARAMS, Controller, Measurements, Settings
from ..control.measurements import SurfaceEstimator, topics_for
from .main import run_node
from .params import descriptor, integers_as_doubles, take_overrides

__all__ = ["ControllerNode", "main"]

MEASURED = ("string_torque", "top_drive_speed", "motor_torque")
HOIST_MEASURED = ("hook_load", "wob", "rop", "block_speed", "standpipe_pressure")


class ControllerNode(Node):
    """Subscribes surface measurements, publishes ``cmd_speed`` from the active law."""

    def __init__(self, *, node_name: str = "controller", **node_options: Any) -> None:
        """``node_options`` go to rclpy's Node (context, namespace, parameter_overrides...)."""
        node_options.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(node_name, **node_options)
        # ConfigError (a ValueError) names a bad or unknown start-up parameter
        self.settings = Settings.from_values(take_overrides(self))
        for p in CONTROLLER_PARAMETERS:
            self.declare_parameter(p.name, self.settings[p.name], descriptor(p),
                                   ignore_override=True)
        self.controller = Controller(self.settings)
        self._last: dict[str, float] = {name: float("nan") for name in MEASURED}
        self.received = dict.fromkeys(MEASURED, 0)
        self.estimator = SurfaceEstimator(self.settings["surface.speed_window"],
                                          self.settings["surface.on_bottom_wob"])
        self._subscribed: set[str] = set()
        self._subscribe(MEASURED)
        qos = QoSProfile(depth=10)
        self.publisher = self.create_publisher(Float64, "cmd_speed", qos)
        self.published = 0
        self._timer = None
        self._start_timer()
        self.block_publisher = None  # cmd_block_speed, created when the auto-driller engages
        self.block_published = 0
        self._hoist_timer = None
        self._start_hoist_timer()
        self.zero_service = self.create_service(Trigger, "~/zero_off_bottom",
                                                self._on_zero_off_bottom)
        self._log_gains()
        self.add_pre_set_parameters_callback(integers_as_doubles(PARAMS))
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)
        self.get_logger().info(
            f"mode {self.settings['mode']}, setpoint {self.settings['setpoint']:g} rad/s, "
            f"{self.settings['control_rate_hz']:g} Hz on "
            f"{'sim' if self.get_parameter('use_sim_time').value else 'wall'} time")

    # -------------------------------------------------------------- parameters
    def _ours(self, params: list[Parameter]) -> dict[str, Any]:
        return {p.name: p.value for p in params if p.name in PARAMS}

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        try:
            Settings.from_values(self._ours(params), base=self.settings)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        changes = self._ours(params)
        if not changes:
            return
        old = self.settings
        self.settings = Settings.from_values(changes, base=old)
        self.controller.configure(self.settings)
        if self.settings["control_rate_hz"] != old["control_rate_hz"]:
            self._start_timer()
        if self.settings["mode"] != old["mode"]:
            self.get_logger().info(f"mode {old['mode']} -> {self.settings['mode']}")
        hoist, was = self.settings["hoist_mode"], old["hoist_mode"]
        if hoist != was or self.settings["control_rate_hz"] != old["control_rate_hz"]:
            self._start_hoist_timer()
        if hoist != was:
            self.get_logger().info(f"hoist_mode {was} -> {hoist}")
        if self.settings.derived != old.derived:
            self._log_gains()
        self.estimator.speed_window = self.settings["surface.speed_window"]
        self.estimator.on_bottom_wob = self.settings["surface.on_bottom_wob"]
        if self.settings["measurements"] != old["measurements"]:
            self._subscribe(MEASURED + (HOIST_MEASURED if self.block_publisher else ()))

    def _log_gains(self) -> None:
        derived = self.settings.derived
        if derived:
            gains = ", ".join(f"{name.split('.', 1)[1]} {value:.4g}"
                              for name, value in derived.items())
            self.get_logger().info(f"auto-driller gains from "
                                   f"{self.settings['autodriller.rig_file']}: {gains}")

    def _on_zero_off_bottom(self, request: Trigger.Request,
                            response: Trigger.Response) -> Trigger.Response:
        """Take the latest standpipe pressure as the off-bottom one and the off-bottom hook
        load again by the driller's rule."""
        if self.settings["hoist_mode"] == "none":
            response.success = False
            response.message = "the auto-driller is not engaged (hoist_mode none)"
            return response
        try:
            self.controller.hoist.zero_off_bottom(self._measurements())
        except ValueError as exc:
            response.success = False
            response.message = str(exc)
            return response
        hoist = self.controller.hoist
        response.success = True
        response.message = (f"off-bottom standpipe pressure {hoist.off_bottom_pressure:.6g} Pa; "
                            f"taking the off-bottom hook load over "
                            f"{hoist.hook_zero.zero_time:g} s, the block held")
        return response

    def _start_timer(self) -> None:
        if self._timer is not None:
            self.destroy_timer(self._timer)
        self._timer = self.create_timer(1.0 / self.settings["control_rate_hz"], self._on_timer)

    def _start_hoist_timer(self) -> None:
        """(Re)start the auto-driller's timer, or stop it with ``hoist_mode: none``; the
        block topics are created on first engagement."""
        if self._hoist_timer is not None:
            self.destroy_timer(self._hoist_timer)
            self._hoist_timer = None
        if self.settings["hoist_mode"] == "none":
            return
        if self.block_publisher is None:
            qos = QoSProfile(depth=10)
            self._last.update(dict.fromkeys(HOIST_MEASURED, float("nan")))
            self.received.update(dict.fromkeys(HOIST_MEASURED, 0))
            self._subscribe(HOIST_MEASURED)
            self.block_publisher = self.create_publisher(Float64, "cmd_block_speed", qos)
        self._hoist_timer = self.create_timer(1.0 / self.settings["control_rate_hz"],
                                              self._on_hoist_timer)

    # -------------------------------------------------------------- data path
    def _subscribe(self, names: tuple[str, ...]) -> None:
        """Subscribe the topics of the measurements ``names`` under ``measurements`` (each
        topic once)."""
        qos = QoSProfile(depth=10)
        surface = self.settings["measurements"] == "surface"
        for topic, name in topics_for(names, self.settings["measurements"]).items():
            if topic not in self._subscribed:
                self._subscribed.add(topic)
                callback = self._reader(topic) if surface else self._setter(name)
                self.create_subscription(Float64, topic, callback, qos)

    def _reader(self, topic: str):
        def callback(msg: Float64) -> None:
            t = self.get_clock().now().nanoseconds * 1e-9
            self.estimator.on_message(topic, t, msg.data)
        return callback

    def _surface(self) -> bool:
        return self.settings["measurements"] == "surface"

    def _measurements(self) -> Measurements:
        """The latest measurements from the source ``measurements`` names."""
        return self.estimator.measurements() if self._surface() else Measurements(**self._last)

    def _received(self, name: str) -> int:
        return (self.estimator.received if self._surface() else self.received)[name]

    def _setter(self, name: str):
        def callback(msg: Float64) -> None:
            self._last[name] = msg.data
            self.received[name] += 1
        return callback

    def _on_timer(self) -> None:
        if not self._received("top_drive_speed"):
            return
        t = self.get_clock().now().nanoseconds * 1e-9
        cmd = self.controller.update(t, self._measurements())
        self.publisher.publish(Float64(data=float(cmd)))
        self.published += 1

    def _on_hoist_timer(self) -> None:
        needed = (self.settings["wob_source"], "rop", "string_torque", "block_speed")
        if self.controller.hoist.delta_p_target() is not None:
            needed += ("standpipe_pressure",)
        if not all(self._received(name) for name in needed):
            return
        t = self.get_clock().now().nanoseconds * 1e-9
        cmd = self.controller.update_hoist(t, self._measurements())
        if cmd is not None:
            self.block_publisher.publish(Float64(data=float(cmd)))
            self.block_published += 1


def main(args: list[str] | None = None) -> int:
    """``ros2 run drill_sim_ros controller``: 0 on SIGINT/SIGTERM, 2 on bad parameters."""
    return run_node("controller", ControllerNode, args)

if __name__ == "__main__":
    sys.exit(main())
