"""The ``rig`` node: the simulated drilling rig on the ROS graph.

External controllers drive it over ``cmd_speed`` / ``cmd_torque`` / ``cmd_wob`` /
``cmd_block_speed`` / ``cmd_flow_rate`` (Float64) and read its outputs (Float64 topics,
``joint_states``, ``/clock``, ``diagnostics``; with ``sensors.enabled`` also the rig's own
view, ``surface/*``, ``downhole/*`` and ``downhole_memory/*``, from
:mod:`drill_sim_ros.physics.instruments`). Three timing modes (docs/nodes.md): real
time (default; sim time follows the steady clock times ``real_time_factor``), as fast as
possible (``real_time_factor: 0``) and ``lockstep`` (one publish period per command
message, bit-identical to ``drill-sim simulate``). Besides its own ``~/pause`` and ``~/reset``
it serves ROS 2's standard simulator services (:mod:`.simulation_services`).

The physics is :class:`drill_sim_ros.physics.RigModel`; timing and bookkeeping are in
:mod:`drill_sim_ros.pacing`. This module is the ROS glue. Real-time and as-fast-as-possible
stepping runs in a pacing thread that sleeps to absolute steady-clock deadlines (rclpy's
executor is too coarse for a 1 kHz tick); callbacks run in the executor and share one lock
with it, so commands, parameter changes, pause and reset all take effect between steps.
"""

from __future__ import annotations

import math
import operator
import os
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (
    SetParametersResult,
)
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
from ..pacing import (
    LockstepGate,
    RealTimePacer,
    RejectCounter,
    StickSlipWindow,
    TimingStats,
    steps_per_period,
)
from ..physics import (
    AXIAL_COLUMN,
    COLUMN,
    HYDRAULIC_COLUMN,
    Commands,
    ConfigError,
    RigConfig,
    RigModel,
)
from ..physics.instruments import Instruments
from ..physics.warmup import compile_kernels
from ..rig_parameters import RIG_PARAMETERS, RIG_SPECS, RigSettings
from . import simulation_services
from .main import one_line, run_node, spin_forever
from .params import descriptor, integers_as_doubles, plain, take_overrides

__all__ = ["COMMAND_QOS", "FLOAT_TOPICS", "LOCKSTEP_COMMAND_QOS", "OUTPUT_QOS", "RigNode", "main"]

#: Float64 output topics (relative names), as in offline bags (drill_sim_ros.catalogue).
FLOAT_TOPICS = tuple(catalogue.SCALAR_TOPICS)
COMMAND_TOPICS = catalogue.COMMAND_TOPICS
SSI_WINDOW_S = 10.0
DIAGNOSTICS_PERIOD_S = 1.0
#: s a structural ~/reset waits for its new model before answering "applying" instead.
PREPARE_WAIT_S = 0.5
#: SCHED_FIFO priority tried for the pacing thread in real-time mode (0 disables).
RT_PRIORITY = int(os.environ.get("DRILL_SIM_RT_PRIORITY", "10") or 0)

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

_F = COLUMN
_RCLPY_OWNED = {"use_sim_time"}  # declared by rclpy itself
_AS_COMMAND = {"drive.speed_setpoint": "speed_setpoint", "drive.torque": "torque",
               "friction.wob": "wob", "hoist.block_speed": "block_speed",
               "pumps.flow_rate": "flow_rate"}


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
        try:
            self._setup()
        except BaseException:
            self._stop_thread()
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
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._rt_sched: bool | None = None
        self._rt_warned = False
        self.rt_priority = 0  # SCHED_FIFO priority of the pacing thread, 0 = normal
        self._cfg = cfg  # what runs: the model's configuration and the run-time values
        self._pending = cfg  # every parameter as set (structural ones wait for ~/reset)
        self._staged: tuple[RigSettings, RigSettings, dict[str, Any]] | None = None
        self._preparing = ""  # structural changes whose model is being prepared for a reset
        self._prepared: tuple[RigSettings, str] | None = None  # (settings, error) when ready
        self._reset_when_ready = False  # the reset call has answered "applying"
        model_cfg = cfg.config
        compile_kernels(model_cfg, notice=self.get_logger().info)  # before the clock starts
        self.model = RigModel(model_cfg)
        self.lockstep = bool(cfg.runtime["lockstep"])
        self.paused = False
        self._k = steps_per_period(model_cfg.rate_hz, model_cfg.values["publish_rate_hz"])
        self._publish_clock = bool(cfg.runtime["publish_clock"])
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        now = time.monotonic()
        rtf = cfg.runtime["real_time_factor"]
        self.pacer = RealTimePacer(model_cfg.rate_hz, self._k, rtf if rtf > 0 else 1.0, now)
        self.stats = TimingStats(now, 0.0)
        self.window = StickSlipWindow(SSI_WINDOW_S)
        self.gate = LockstepGate()
        self.rejects = RejectCounter()
        self.published = 0
        self.fault = ""  # why stepping stopped ("" while it runs)
        self.faults = 0
        self._last_row: list[float] = list(self.model.outputs())

        axial = model_cfg.axial is not None  # axial.enabled is read-only: fixed for the node
        hydraulic = model_cfg.hydraulics is not None  # so are hydraulics and the motor
        motor = model_cfg.motor is not None
        col = HYDRAULIC_COLUMN if hydraulic else AXIAL_COLUMN if axial else COLUMN
        self._fields = tuple(col)
        scalar = catalogue.scalar_topics(axial, hydraulic, motor)
        self._float_columns = tuple((t, col[field]) for t, field in scalar.items())
        names, position, velocity, effort = catalogue.joints(axial, motor)
        self._position = operator.itemgetter(*(col[f] for f in position))
        self._velocity = operator.itemgetter(*(col[f] for f in velocity))
        self._effort = operator.itemgetter(*(col[f] for f in effort))
        self._float_pubs = {t: self.create_publisher(Float64, t, OUTPUT_QOS) for t in scalar}
        self._joint_pub = self.create_publisher(JointState, "joint_states", OUTPUT_QOS)
        self._clock_pub = self.create_publisher(ClockMsg, "/clock", CLOCK_QOS)
        self._diag_pub = self.create_publisher(DiagnosticArray, "diagnostics", OUTPUT_QOS)
        # Outputs go out as CDR bytes from drill_sim_ros.bag.cdr (the messages rclpy would
        # build, for a third of the CPU): (publisher, column) per Float64 topic.
        self._float_outputs = tuple((self._float_pubs[t], c) for t, c in self._float_columns)
        self._joint_names = names
        command_qos = LOCKSTEP_COMMAND_QOS if self.lockstep else COMMAND_QOS
        for topic, field in catalogue.COMMANDS.items():
            self.create_subscription(
                Float64, topic, lambda msg, t=topic, f=field: self._on_command(t, f, msg),
                command_qos)
        self.create_service(SetBool, "~/pause", self._on_pause)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self._simulation = simulation_services.attach(self)  # the standard's services
        self.add_pre_set_parameters_callback(integers_as_doubles(RIG_SPECS))
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._diag_next = time.monotonic() + DIAGNOSTICS_PERIOD_S
        if self.lockstep:
            # Without a pacing thread, executor timers do the periodic work. (With one, the
            # thread publishes diagnostics itself: an executor timer, even an idle one, holds
            # the GIL for about a millisecond each time it fires, just when a tick is due.)
            self._diag_timer = self.create_timer(DIAGNOSTICS_PERIOD_S,
                                                 self._publish_diagnostics, clock=self._steady)
            self._offer_timer = self.create_timer(0.1, self._reoffer, clock=self._steady)
        self._view_pubs: dict[str, Any] = {}
        self._start_view()
        with self._lock:
            self._publish_row(self._last_row)
            self.gate.offered(now)
        self.get_logger().info(self._banner())
        if not self.lockstep:
            self._reanchor(time.monotonic())  # the clock starts when set-up ends
            self._thread = threading.Thread(target=self._run_loop, name="rig-pacing",
                                            daemon=True)
            self._thread.start()

    def _banner(self) -> str:
        v = self._cfg.values
        mode = ("lockstep" if self.lockstep else "as fast as possible"
                if v["real_time_factor"] == 0 else f"real time x{v['real_time_factor']:g}")
        return (f"rig: {mode}; {v['rate_hz']:g} Hz steps, outputs every {self._k} steps "
                f"({self.effective_publish_rate:g} Hz); {len(self.config.chain.inertia)} "
                f"inertias ({v['string.model']}), drive {v['drive.mode']}")

    @property
    def effective_publish_rate(self) -> float:
        """The publish rate actually served: rate_hz / whole steps per period, Hz."""
        return self.config.rate_hz / self._k

    @property
    def config(self) -> RigConfig:
        """The configuration the model runs."""
        return self._cfg.config

    def destroy_node(self) -> None:
        """Stop the pacing thread, then destroy the node."""
        if getattr(self, "_simulation", None) is not None:
            self._simulation.close()
        self._stop_thread()
        super().destroy_node()

    def _stop_thread(self) -> None:
        stop = getattr(self, "_stop", None)
        if stop is None:
            return
        stop.set()
        with self._cond:
            self._cond.notify_all()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=5.0)

    # ------------------------------------------------------------------ publishing
    def _start_view(self) -> None:
        """The instruments of ``sensors.enabled`` afresh from the model's current step (t = 0
        after a reset; None without)."""
        self._instruments = None
        if self.config.sensors is not None:
            self._instruments = Instruments(self.config)
            for topic in self._instruments.topics:
                if topic not in self._view_pubs:
                    self._view_pubs[topic] = self.create_publisher(Float64, topic, OUTPUT_QOS)
            self._instruments.start(self._last_row, self.model.step_count)

    def _run(self, n: int) -> Any:
        """``model.run(n, every=k)``, through the instruments when there are any."""
        if self._instruments is None:
            return self.model.run(n, every=self._k)
        return self._instruments.run(self.model, n, self._k)

    def _publish_row(self, row: Sequence[float]) -> None:
        """Publish one output row (OUTPUT_FIELDS order), and the instruments' readings up
        to its time; call with the lock held."""
        if self._instruments is not None:
            for _, topic, value in self._instruments.take(row[_F["time"]]):
                self._view_pubs[topic].publish(cdr.encode_float64(value))
        for publisher, column in self._float_outputs:
            publisher.publish(cdr.encode_float64(row[column]))
        sec, nanosec = cdr.split_ns(round(row[_F["time"]] * 1e9))
        if self._publish_clock:
            self._clock_pub.publish(cdr.encode_clock(sec, nanosec))
        self._joint_pub.publish(cdr.encode_joint_state(
            sec, nanosec, "", self._joint_names, self._position(row), self._velocity(row),
            self._effort(row)))
        self.published += 1

    def _take_rows(self, rows: Any) -> None:
        """Bookkeeping for freshly integrated rows (stick-slip window, latest outputs)."""
        t, speed, stuck = _F["time"], _F["bit_speed"], _F["stuck"]
        for row in rows:
            self.window.add(row[t], row[speed], row[stuck] > 0.5)
        if len(rows):
            self._last_row = rows[-1].tolist()

    def _advance_period(self) -> None:
        """Integrate up to the next publish boundary and publish its outputs (lock held)."""
        step = self.model.step_count
        n = (step // self._k + 1) * self._k - step
        rows = self._run(n)
        self._take_rows(rows)
        self._publish_row(self._last_row)

    # ------------------------------------------------------------------ pacing thread
    def _set_thread_priority(self, real_time: bool) -> None:
        """Real-time ticks: SCHED_FIFO at RT_PRIORITY when the OS allows it (the thread sleeps
        between ticks); as fast as possible: back to the normal scheduler."""
        if real_time == self._rt_sched or not hasattr(os, "sched_setscheduler"):
            return
        self._rt_sched = real_time
        try:
            if real_time and RT_PRIORITY > 0:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(RT_PRIORITY))
                self.rt_priority = RT_PRIORITY
            elif self.rt_priority:
                os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
                self.rt_priority = 0
        except (OSError, ValueError) as exc:
            if not self._rt_warned:
                self._rt_warned = True
                self.get_logger().info(f"pacing thread keeps the normal scheduler "
                                       f"(SCHED_FIFO {RT_PRIORITY}: {exc.strerror or exc})")

    def _run_loop(self) -> None:
        """Pacing thread. A step that fails stops the stepping, never the thread: the rig
        reports the fault (diagnostics ERROR) and ``~/reset`` or a parameter change resumes."""
        while not self._stop.is_set():
            try:
                with self._cond:
                    if self.paused or self.fault:
                        self._cond.wait(0.1)
                        self._diagnostics_due(time.monotonic())
                        continue
                    fast = self._cfg.runtime["real_time_factor"] == 0.0
                    self._set_thread_priority(not fast)
                    if fast:
                        self._fast_chunk()
                        self._diagnostics_due(time.monotonic())
                    else:
                        wait = self._real_time_tick()
                        if wait > 0.0:
                            self._cond.wait(wait)
                        continue
                time.sleep(0)  # let the executor thread take the GIL between chunks
            except Exception as exc:
                if self._stop.is_set() or not self.context.ok():
                    return  # shutting down: the publishers are gone
                self._set_fault(exc)

    def _set_fault(self, exc: BaseException) -> None:
        """Stop stepping with a reason (shown on diagnostics until reset or a new value)."""
        with self._lock:
            self.fault = one_line(exc)
            self.faults += 1
        self.get_logger().error(f"stepping stopped: {self.fault} (call ~/reset or change a "
                                f"parameter to resume)")
        self._publish_diagnostics()

    def _real_time_tick(self) -> float:
        """Integrate what is due and publish once; returns how long to wait for the next."""
        now = time.monotonic()
        step = self.model.step_count
        n = self.pacer.due(now, step)
        if n == 0:
            return self.pacer.deadline(step) - now
        boundary = step + n
        rows = self._run(n)
        self._take_rows(rows)
        self._publish_row(self._last_row)
        end = time.monotonic()
        periods = boundary // self._k - step // self._k
        late = now - self.pacer.boundary_time(self.pacer.next_boundary(step))
        self.stats.tick(late, periods, end - now, now,
                        self._k / self.pacer.steps_per_second)
        if self._diagnostics_due(end):  # in the slack after the tick
            end = time.monotonic()
        return self.pacer.deadline(boundary) - end

    def _diagnostics_due(self, now: float) -> bool:
        """Pacing thread: publish diagnostics if a period has passed; True if it did."""
        if now < self._diag_next:
            return False
        self._diag_next = max(self._diag_next + DIAGNOSTICS_PERIOD_S, now)
        self._publish_diagnostics()
        return True

    def _fast_chunk(self, budget_s: float = 0.005, periods: int = 10) -> None:
        """As fast as possible: integrate and publish periods for about ``budget_s``."""
        t_end = time.monotonic() + budget_s
        while True:
            step = self.model.step_count
            n = (step // self._k + periods) * self._k - step
            rows = self._run(n)
            self._take_rows(rows)
            for row in rows:
                self._publish_row(row)
            if time.monotonic() >= t_end or self._stop.is_set():
                return

    # ------------------------------------------------------------------ commands
    def _on_command(self, topic: str, field: str, msg: Float64) -> None:
        try:
            with self._lock:
                try:
                    self.model.command(Commands(**{field: float(msg.data)}))
                except (ConfigError, TypeError, ValueError) as exc:
                    self._reject(topic, str(exc))
                if self.lockstep and not self.fault and self.gate.on_command(self.paused):
                    self._advance_period()
        except Exception as exc:  # a failing step: never die on a message
            self._set_fault(exc)

    def _reject(self, topic: str, reason: str) -> None:
        n = self.rejects.reject(topic, reason)
        self.get_logger().warning(f"rejected {topic} ({n} so far): {reason}",
                                  throttle_duration_sec=1.0)

    def _reoffer(self) -> None:
        """Lockstep: until the first command, re-publish the current outputs at intervals."""
        now = time.monotonic()
        with self._lock:
            if not self.paused and self.gate.should_reoffer(now):
                self._publish_row(self._last_row)
                self.gate.offered(now)

    # ------------------------------------------------------------------ services
    def _on_pause(self, request: SetBool.Request, response: SetBool.Response
                  ) -> SetBool.Response:
        with self._cond:
            was = self.paused
            self.paused = bool(request.data)
            if was and not self.paused:
                now = time.monotonic()
                self._reanchor(now)
                if self.lockstep and self.gate.on_resume():
                    self._advance_period()
            self._cond.notify_all()
            response.success = True
            state = "paused" if self.paused else "running"
            response.message = f"{state} at t = {self.model.time:.6f} s"
        return response

    def _on_reset(self, request: Trigger.Request, response: Trigger.Response
                  ) -> Trigger.Response:
        """Reset to t = 0 with every parameter as set. A reset that changes structural
        parameters first builds and compiles the new model off the executor (a long chain,
        the first use of a drive model): if that takes more than ``PREPARE_WAIT_S``, the
        call answers "applying" at once, the rig keeps stepping the current model and the
        preparation thread resets it, between steps, when the new one is ready."""
        with self._cond:
            if self._preparing:
                response.success = True
                response.message = (f"applying: {self._preparing} still being prepared; the "
                                    f"rig resets to t = 0 when it is ready")
                return response
            target = self._pending
            changed = target.structural_differences(self._cfg)
            if not changed:
                return self._reset_now(target, response)
            self._preparing = ", ".join(changed)
            self._prepared = None
            self._reset_when_ready = False
        threading.Thread(target=self._prepare, args=(target,), name="rig-prepare",
                         daemon=True).start()
        with self._cond:
            self._cond.wait_for(lambda: self._prepared is not None, timeout=PREPARE_WAIT_S)
            if self._prepared is None:
                self._reset_when_ready = True
                response.success = True
                response.message = (f"applying {self._preparing}: building the model off the "
                                    f"executor; the rig keeps stepping and resets to t = 0 "
                                    f"when it is ready")
                self.get_logger().info(response.message)
                return response
            return self._finish_preparation(response)

    def _prepare(self, target: RigSettings) -> None:
        """Preparation thread: build the target's model and run one step of it (compiling
        its step loop, or loading it from numba's cache), then hand it over."""
        try:
            RigModel(target.config).run(1)
            error = ""
        except Exception as exc:  # validated when set; never let a reset kill the node
            error = one_line(exc)
        with self._cond:
            self._prepared = (target, error)
            if self._reset_when_ready:
                response = self._finish_preparation(Trigger.Response())
                log = self.get_logger().info if response.success else self.get_logger().warning
                log(response.message)
            self._cond.notify_all()

    def _finish_preparation(self, response: Trigger.Response) -> Trigger.Response:
        """Reset to the prepared model (lock held)."""
        target, error = self._prepared
        self._preparing, self._prepared, self._reset_when_ready = "", None, False
        if error:
            response.success = False
            response.message = f"reset failed: {error}"
            return response
        return self._reset_now(target, response)

    def _reset_now(self, target: RigSettings, response: Trigger.Response
                   ) -> Trigger.Response:
        """Reset the model to ``target`` at t = 0 and publish its first outputs (lock held)."""
        try:
            self.model.reset(target.config)
        except Exception as exc:
            response.success = False
            response.message = one_line(exc)
            return response
        changed = target.structural_differences(self._cfg)
        self._cfg = target
        self._k = steps_per_period(self.config.rate_hz, self.config.values["publish_rate_hz"])
        resumed = self._restart_outputs()
        response.success = True
        response.message = "reset to t = 0" + (
            f" (applied {', '.join(changed)})" if changed else "") + (
            "; stepping resumed" if resumed else "")
        self.get_logger().info(response.message)
        return response

    def _restart_outputs(self) -> bool:
        """Go on from the model's state and time as they are after a reset (lock held):
        pacing, stick-slip window and lockstep gate start over, the fault clears, the outputs
        are published. True if that resumed stepping after a fault."""
        now = time.monotonic()
        self._reanchor(now)
        self.window.clear()
        self.gate.on_reset()
        resumed = bool(self.fault)
        self.fault = ""
        self._last_row = list(self.model.outputs())
        self._start_view()
        self._publish_row(self._last_row)
        self.gate.offered(now)
        self._cond.notify_all()
        return resumed

    def _reanchor(self, now: float) -> None:
        rtf = self._cfg.runtime["real_time_factor"]
        self.pacer.anchor(now, self.model.step_count, rate_hz=self.config.rate_hz,
                          steps_per_period=self._k, real_time_factor=rtf if rtf > 0 else 1.0)
        self.stats.restart(now, self.model.time)

    # ------------------------------------------------------------------ parameters
    def _validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        updates = {p.name: plain(p.value) for p in params
                   if p.name in RIG_SPECS and p.name not in _RCLPY_OWNED}
        if not updates:
            return SetParametersResult(successful=True)
        try:
            with self._lock:
                pending = self._pending.with_updates(updates)
                running = self._cfg.with_updates(
                    {n: v for n, v in updates.items() if not RIG_SPECS[n].structural})
                # ... also at the WOB that cmd_wob set, which the new values will act on
                wob = updates.get("friction.wob", self.model.wob)
                running.config.substeps(wob, changed=updates)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._staged = (pending, running, updates)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params: list[Parameter]) -> None:
        staged, self._staged = self._staged, None
        if staged is None:
            return
        pending, running, updates = staged
        try:
            with self._cond:
                self._pending = pending
                model_cfg = running.config
                self.model.apply(model_cfg)
                self._cfg = running
                # the commands this rig has no use for: a set WOB with axial dynamics (the
                # WOB comes from the contact), a block speed without them, a flow rate
                # without hydraulics
                idle = {"wob" if model_cfg.axial is not None else "block_speed"}
                if model_cfg.hydraulics is None:
                    idle.add("flow_rate")
                for name, field in _AS_COMMAND.items():
                    if name in updates and field not in idle:
                        self.model.command(Commands(**{field: model_cfg.values[name]}))
                self._publish_clock = bool(running.runtime["publish_clock"])
                if {"publish_rate_hz", "real_time_factor"} & updates.keys() or self.fault:
                    self._k = steps_per_period(model_cfg.rate_hz,
                                               model_cfg.values["publish_rate_hz"])
                    self._reanchor(time.monotonic())
                if self.fault:
                    self.get_logger().info(f"stepping resumed after {', '.join(updates)}")
                self.fault = ""
                self._cond.notify_all()
        except Exception as exc:  # validated above; never let a parameter kill the node
            self.get_logger().error(f"applying {', '.join(updates)} failed: {exc}")
            return
        structural = [n for n in updates if RIG_SPECS[n].structural]
        if structural:
            self.get_logger().info(f"{', '.join(structural)}: applied on the next ~/reset")

    # ------------------------------------------------------------------ diagnostics
    def diagnostics_values(self) -> dict[str, Any]:
        """Everything the diagnostics message reports, as plain values."""
        with self._lock:
            now = time.monotonic()
            rtf = self._cfg.runtime["real_time_factor"]
            mode = ("lockstep" if self.lockstep else "as_fast_as_possible"
                    if rtf == 0 else "real_time")
            return diagnostics.values(
                mode=mode, paused=self.paused, fault=self.fault, faults=self.faults,
                sim_time=self.model.time,
                steps=self.model.step_count, real_time_factor=rtf,
                timing=self.stats.snapshot(now, self.model.time),
                publish_rate_hz=self.effective_publish_rate, published=self.published,
                rt_priority=self.rt_priority, stuck=self._last_row[_F["stuck"]] > 0.5,
                bit_speed=self._last_row[_F["bit_speed"]], window=self.window,
                speed_setpoint=self.model.speed_setpoint,
                torque_command=self.model.torque_command, wob=self.model.wob,
                rejects=self.rejects, gate=self.gate,
                outputs=dict(zip(self._fields, self._last_row, strict=True)),
                flow_rate_command=(self.model.flow_rate_command
                                   if self.config.hydraulics is not None else math.nan),
                motor_stalled=self.model.motor_stalled, preparing=self._preparing)

    def _publish_diagnostics(self) -> None:
        try:
            d = self.diagnostics_values()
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
        if not node.lockstep:
            # Bound how long the executor thread can keep the pacing thread off the GIL.
            sys.setswitchinterval(0.001)
        spin_forever(executor)
        return 0

    return run_node("rig", RigNode, args, spin=spin)

if __name__ == "__main__":
    sys.exit(main())
