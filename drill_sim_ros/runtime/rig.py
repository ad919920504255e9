"""The simulated rig as one object: model, instruments, pacing and bookkeeping (no ROS).

:class:`Rig` owns a :class:`~drill_sim_ros.physics.RigModel`, its
:class:`~drill_sim_ros.physics.instruments.Instruments` (``sensors.enabled``: surface
sensors, telemetry, downhole memory), the real-time pacer and the counters the rig's
diagnostics report, and offers them by name:

- stepping: :meth:`Rig.run` (n steps, rows every ``every``), :meth:`Rig.step_periods`
  (publish periods, outputs published), :meth:`Rig.step_paused` (steps of a paused rig, the
  simulation services' stepping), and the pacing thread of :meth:`Rig.start` (real time,
  or as fast as possible with ``real_time_factor: 0``; none in ``lockstep``);
- :meth:`Rig.pause`, :meth:`Rig.reset` (a reset that changes structural parameters builds
  and compiles its model off the caller's thread), :meth:`Rig.reset_time`,
  :meth:`Rig.reset_state`;
- :meth:`Rig.command` (the commands), :meth:`Rig.check_updates` and
  :meth:`Rig.apply_updates` (parameter changes);
- reading: :attr:`Rig.config`, :meth:`Rig.outputs`, :meth:`Rig.readings` (the
  instruments'), :attr:`Rig.time`, :attr:`Rig.step_count`, the event counters and
  :meth:`Rig.diagnostics_values`.

Every method takes the rig's lock itself, so that commands, parameter changes, pauses,
resets and steps take effect between two steps, whichever thread calls them. Outputs go to
the ``publish`` callable given to :meth:`Rig.start`, one call per published row with the
instruments' readings up to its time, under the lock and in step order.
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import diagnostics
from ..pacing import (
    LockstepGate,
    RealTimePacer,
    RejectCounter,
    StickSlipWindow,
    TimingStats,
    steps_per_period,
)
from ..paramspec import one_line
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
from ..rig_parameters import RIG_SPECS, RUNTIME_PARAMETERS, RigSettings

__all__ = ["COMMAND_LIMITS", "PREPARE_WAIT_S", "Answer", "Reading", "Rig", "StaleError"]

#: An instrument reading: (time s, relative topic, value).
Reading = tuple[float, str, float]
#: Receives each published output row and the instruments' readings up to its time.
Publish = Callable[[Sequence[float], list[Reading]], None]

SSI_WINDOW_S = 10.0
#: s between two diagnostics reports of the pacing thread.
DIAGNOSTICS_PERIOD_S = 1.0
#: s a structural reset waits for its new model before answering "applying" instead.
PREPARE_WAIT_S = 0.5
#: s between two log lines counting the further rejections of one command topic.
REJECTION_SUMMARY_S = 10.0
#: SCHED_FIFO priority tried for the pacing thread in real-time mode (0 disables).
RT_PRIORITY = int(os.environ.get("DRILL_SIM_RT_PRIORITY", "10") or 0)
#: The rig parameter that bounds each command topic's values.
COMMAND_LIMITS = {"cmd_speed": "drive.max_speed", "cmd_torque": "drive.torque_limit",
                  "cmd_block_speed": "hoist.max_block_speed",
                  "cmd_flow_rate": "pumps.max_flow_rate"}

_F = COLUMN
_AS_COMMAND = {"drive.speed_setpoint": "speed_setpoint", "drive.torque": "torque",
               "friction.wob": "wob", "hoist.block_speed": "block_speed",
               "pumps.flow_rate": "flow_rate"}
_RCLPY_OWNED = {"use_sim_time"}  # the node's clock parameter, not the rig's


@dataclass(frozen=True)
class Answer:
    """The outcome of a call that can fail: ``success`` and a one-line ``message``."""

    success: bool
    message: str


class StaleError(RuntimeError):
    """The paused run that a caller steps has been left (resumed, reset, stepping stopped,
    or a reset being prepared)."""


def _settings(settings: RigSettings | RigConfig) -> RigSettings:
    if isinstance(settings, RigConfig):  # a model alone: the run-time values' defaults
        return RigSettings(config=settings,
                           runtime={spec.name: spec.default for spec in RUNTIME_PARAMETERS})
    return settings


class Rig:
    """One simulated rig (see the module docstring). ``settings``: the rig's parameters
    (``RigSettings``, or a ``RigConfig`` with the run-time defaults); ``log``: where it
    logs (info, warning, error: a ``logging.Logger`` or a node's logger); ``warm``: compile
    the kernels first, telling ``log`` if that takes long."""

    def __init__(self, settings: RigSettings | RigConfig, *, log: Any = None,
                 warm: bool = False) -> None:
        settings = _settings(settings)
        self._log = log if log is not None else logging.getLogger("drill_sim_ros.rig")
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._settings = settings  # what runs: the model's configuration, run-time values
        self._pending = settings  # every parameter as set (structural ones wait for reset)
        self._staged: tuple[RigSettings, RigSettings, dict[str, Any]] | None = None
        self._preparing = ""  # structural changes whose model is being prepared for a reset
        self._prepared: tuple[RigSettings, str] | None = None  # (settings, error) when ready
        self._reset_when_ready = False  # the reset call has answered "applying"
        config = settings.config
        if warm:
            compile_kernels(config, notice=self._log.info)  # before the clock starts
        self._model = RigModel(config)
        self._lockstep = bool(settings.runtime["lockstep"])
        self._paused = False
        self._k = steps_per_period(config.rate_hz, config.values["publish_rate_hz"])
        now = time.monotonic()
        rtf = settings.runtime["real_time_factor"]
        self._pacer = RealTimePacer(config.rate_hz, self._k, rtf if rtf > 0 else 1.0, now)
        self._stats = TimingStats(now, 0.0)
        self._window = StickSlipWindow(SSI_WINDOW_S)
        self._gate = LockstepGate()
        self._rejects = RejectCounter()
        self._rejections_logged: dict[str, tuple[float, int]] = {}  # topic: (when, count)
        self._published = 0
        self._fault = ""  # why stepping stopped ("" while it runs)
        self._faults = 0
        self._last_row: list[float] = list(self._model.outputs())
        self._instruments: Instruments | None = None
        self._start_instruments()
        self._publish: Publish | None = None
        self._report: Callable[[], None] = lambda: None
        self._alive: Callable[[], bool] = lambda: True
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._rt_sched: bool | None = None
        self._rt_warned = False
        self._rt_priority = 0
        self._diag_next = now + DIAGNOSTICS_PERIOD_S

    # ------------------------------------------------------------------ reading
    @property
    def config(self) -> RigConfig:
        """The configuration the model runs."""
        return self._settings.config

    @property
    def settings(self) -> RigSettings:
        """The parameters that run (structural changes not yet reset excluded)."""
        return self._settings

    @property
    def pending(self) -> RigSettings:
        """Every parameter as set, structural ones waiting for a reset included."""
        return self._pending

    @property
    def model(self) -> RigModel:
        """The model (read its state and commands; step it through the rig)."""
        return self._model

    @property
    def columns(self) -> dict[str, int]:
        """Column of each output field in this rig's rows."""
        config = self.config
        return HYDRAULIC_COLUMN if config.hydraulics is not None else \
            AXIAL_COLUMN if config.axial is not None else COLUMN

    @property
    def lockstep(self) -> bool:
        """One publish period per command message (no pacing thread)."""
        return self._lockstep

    @property
    def real_time_factor(self) -> float:
        """Sim time over wall time (0: as fast as possible)."""
        return self._settings.runtime["real_time_factor"]

    @property
    def publish_clock(self) -> bool:
        """Whether ``/clock`` goes out with the outputs."""
        return bool(self._settings.runtime["publish_clock"])

    @property
    def steps_per_period(self) -> int:
        """Physics steps per publish period."""
        return self._k

    @property
    def publish_rate(self) -> float:
        """The publish rate actually served: rate_hz / whole steps per period, Hz."""
        return self.config.rate_hz / self._k

    @property
    def time(self) -> float:
        """Sim time, s."""
        return self._model.time

    @property
    def step_count(self) -> int:
        """Steps since t = 0."""
        return self._model.step_count

    @property
    def paused(self) -> bool:
        """Whether stepping is paused."""
        return self._paused

    @property
    def fault(self) -> str:
        """Why stepping stopped ("" while it runs)."""
        return self._fault

    @property
    def faults(self) -> int:
        """How often stepping stopped."""
        return self._faults

    @property
    def preparing(self) -> str:
        """The structural changes a reset waits for while their model is built ("")."""
        return self._preparing

    @property
    def published(self) -> int:
        """Output rows published."""
        return self._published

    @property
    def rejects(self) -> RejectCounter:
        """Rejected commands per topic."""
        return self._rejects

    @property
    def gate(self) -> LockstepGate:
        """The lockstep bookkeeping (commands and periods)."""
        return self._gate

    @property
    def rt_priority(self) -> int:
        """SCHED_FIFO priority of the pacing thread, 0 = normal."""
        return self._rt_priority

    @property
    def instrument_topics(self) -> tuple[str, ...]:
        """The instruments' Float64 topics (relative names; empty without sensors)."""
        return () if self._instruments is None else self._instruments.topics

    def paused_at(self) -> tuple[bool, int]:
        """(paused, step count), read together."""
        with self._lock:
            return self._paused, self._model.step_count

    def outputs(self) -> list[float]:
        """The latest outputs (one row, the model's output fields)."""
        with self._lock:
            return list(self._last_row)

    def readings(self, until: float = math.inf) -> list[Reading]:
        """The instruments' queued readings up to ``until`` s, in time order (taken)."""
        with self._lock:
            return [] if self._instruments is None else self._instruments.take(until)

    def banner(self) -> str:
        """One line: timing mode, rates, the chain and the drive."""
        with self._lock:
            v = self._settings.values
            mode = ("lockstep" if self._lockstep else "as fast as possible"
                    if v["real_time_factor"] == 0 else f"real time x{v['real_time_factor']:g}")
            return (f"{mode}; {v['rate_hz']:g} Hz steps, outputs every {self._k} steps "
                    f"({self.publish_rate:g} Hz); {len(self.config.chain.inertia)} "
                    f"inertias ({v['string.model']}), drive {v['drive.mode']}")

    # ------------------------------------------------------------------ stepping
    def run(self, n_steps: int, every: int | None = None) -> np.ndarray:
        """Advance ``n_steps`` steps; the rows after every step number that is a multiple
        of ``every`` (default: the publish period), the instruments fed on the way. Nothing
        is published: take the instruments' readings with :meth:`readings`."""
        with self._lock:
            return self._run(n_steps, self._k if every is None else every)

    def step_periods(self, periods: int = 1) -> None:
        """Integrate up to the ``periods``-th next publish boundary, publishing each
        period's outputs."""
        with self._lock:
            self._advance(self._to_boundary(periods), every_row=True)

    def step_paused(self, steps: int, expect: int, *, until: float, budget_s: float,
                    more: Callable[[int], bool]) -> tuple[int, int]:
        """A paused rig at step ``expect``: step up to ``steps`` steps for about
        ``budget_s`` (and not past the steady-clock ``until``) while ``more(rows published
        so far)``, publishing every period crossed; (steps done, rows published).
        StaleError if the rig is not paused at ``expect`` any more, or a step fails (which
        stops stepping, as in a running rig)."""
        with self._cond:
            if (not self._paused or self._model.step_count != expect or self._fault
                    or self._preparing):
                raise StaleError("the rig was resumed, reset or stopped meanwhile")
            end = min(time.monotonic() + budget_s, until)
            k = self._k
            done = published = 0
            while done < steps:
                step = self._model.step_count
                n = min(steps - done, (step // k + 10) * k - step)
                try:
                    rows = self._run(n, k)
                except Exception as exc:
                    self._set_fault(exc)
                    raise StaleError(self._fault) from exc
                self._watch(rows)
                for row in rows:
                    self._publish_row(row)
                published += len(rows)
                done += n
                if time.monotonic() >= end or not more(published):
                    break
        return done, published

    def _to_boundary(self, periods: int) -> int:
        step = self._model.step_count
        return (step // self._k + periods) * self._k - step

    def _run(self, n: int, every: int) -> np.ndarray:
        """``model.run(n, every=every)``, through the instruments when there are any; the
        last row becomes the latest outputs (lock held)."""
        if self._instruments is None:
            rows = self._model.run(n, every=every)
        else:
            rows = self._instruments.run(self._model, n, every)
        if len(rows):
            self._last_row = rows[-1].tolist()
        return rows

    def _watch(self, rows: np.ndarray) -> None:
        """Freshly integrated rows into the stick-slip window (lock held)."""
        t, speed, stuck = _F["time"], _F["bit_speed"], _F["stuck"]
        for row in rows:
            self._window.add(row[t], row[speed], row[stuck] > 0.5)

    def _advance(self, n: int, every_row: bool) -> None:
        """Integrate ``n`` steps (to a publish boundary) and publish the rows of every
        period, or only the last one (lock held)."""
        rows = self._run(n, self._k)
        self._watch(rows)
        if every_row:
            for row in rows:
                self._publish_row(row)
        else:
            self._publish_row(self._last_row)

    def _publish_row(self, row: Sequence[float]) -> None:
        """One output row and the instruments' readings up to its time (lock held)."""
        if self._publish is None:
            return
        readings = [] if self._instruments is None else self._instruments.take(row[_F["time"]])
        self._publish(row, readings)
        self._published += 1

    def _start_instruments(self) -> None:
        """The instruments of ``sensors.enabled`` afresh from the model's current step (t = 0
        after a reset; None without)."""
        self._instruments = None
        if self.config.sensors is not None:
            self._instruments = Instruments(self.config)
            self._instruments.start(self._last_row, self._model.step_count)

    # ------------------------------------------------------------------ pacing thread
    def start(self, publish: Publish, report: Callable[[], None] | None = None,
              alive: Callable[[], bool] | None = None) -> None:
        """Connect the outputs and publish the current ones; unless ``lockstep``, start the
        pacing thread, whose clock starts here. ``report()`` publishes diagnostics (each
        DIAGNOSTICS_PERIOD_S from the pacing thread, and when stepping stops); ``alive()``
        is False once the outputs are gone (a failing step then ends the thread quietly)."""
        with self._lock:
            self._publish = publish
            if report is not None:
                self._report = report
            if alive is not None:
                self._alive = alive
            self._publish_row(self._last_row)
            self._gate.offered(time.monotonic())
        if not self._lockstep:
            self._reanchor(time.monotonic())
            self._thread = threading.Thread(target=self._run_loop, name="rig-pacing",
                                            daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """Stop the pacing thread (waits up to 5 s for it)."""
        self._stop.set()
        with self._cond:
            self._cond.notify_all()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=5.0)

    def _set_thread_priority(self, real_time: bool) -> None:
        """Real-time ticks: SCHED_FIFO at RT_PRIORITY when the OS allows it (the thread sleeps
        between ticks); as fast as possible: back to the normal scheduler."""
        if real_time == self._rt_sched or not hasattr(os, "sched_setscheduler"):
            return
        self._rt_sched = real_time
        try:
            if real_time and RT_PRIORITY > 0:
                os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(RT_PRIORITY))
                self._rt_priority = RT_PRIORITY
            elif self._rt_priority:
                os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
                self._rt_priority = 0
        except (OSError, ValueError) as exc:
            if not self._rt_warned:
                self._rt_warned = True
                self._log.info(f"pacing thread keeps the normal scheduler "
                               f"(SCHED_FIFO {RT_PRIORITY}: {exc.strerror or exc})")

    def _run_loop(self) -> None:
        """Pacing thread. A step that fails stops the stepping, never the thread: the rig
        reports the fault and a reset or a parameter change resumes."""
        while not self._stop.is_set():
            try:
                with self._cond:
                    if self._paused or self._fault:
                        self._cond.wait(0.1)
                        self._report_due(time.monotonic())
                        continue
                    fast = self.real_time_factor == 0.0
                    self._set_thread_priority(not fast)
                    if fast:
                        self._fast_chunk()
                        self._report_due(time.monotonic())
                    else:
                        wait = self._real_time_tick()
                        if wait > 0.0:
                            self._cond.wait(wait)
                        continue
                time.sleep(0)  # let other threads take the GIL between chunks
            except Exception as exc:
                if self._stop.is_set() or not self._alive():
                    return  # shutting down: the outputs are gone
                self._set_fault(exc)

    def _set_fault(self, exc: BaseException) -> None:
        """Stop stepping with a reason (shown on diagnostics until reset or a new value)."""
        with self._lock:
            self._fault = one_line(exc)
            self._faults += 1
        self._log.error(f"stepping stopped: {self._fault} (call ~/reset or change a "
                        f"parameter to resume)")
        self._report()

    def _real_time_tick(self) -> float:
        """Integrate what is due and publish once; returns how long to wait for the next."""
        now = time.monotonic()
        step = self._model.step_count
        n = self._pacer.due(now, step)
        if n == 0:
            return self._pacer.deadline(step) - now
        boundary = step + n
        self._advance(n, every_row=False)
        end = time.monotonic()
        periods = boundary // self._k - step // self._k
        late = now - self._pacer.boundary_time(self._pacer.next_boundary(step))
        self._stats.tick(late, periods, end - now, now,
                         self._k / self._pacer.steps_per_second)
        if self._report_due(end):  # in the slack after the tick
            end = time.monotonic()
        return self._pacer.deadline(boundary) - end

    def _report_due(self, now: float) -> bool:
        """Pacing thread: report diagnostics if a period has passed; True if it did."""
        if now < self._diag_next:
            return False
        self._diag_next = max(self._diag_next + DIAGNOSTICS_PERIOD_S, now)
        self._report()
        return True

    def _fast_chunk(self, budget_s: float = 0.005, periods: int = 10) -> None:
        """As fast as possible: integrate and publish periods for about ``budget_s``."""
        t_end = time.monotonic() + budget_s
        while True:
            self._advance(self._to_boundary(periods), every_row=True)
            if time.monotonic() >= t_end or self._stop.is_set():
                return

    def _reanchor(self, now: float) -> None:
        rtf = self.real_time_factor
        self._pacer.anchor(now, self._model.step_count, rate_hz=self.config.rate_hz,
                           steps_per_period=self._k, real_time_factor=rtf if rtf > 0 else 1.0)
        self._stats.restart(now, self._model.time)

    # ------------------------------------------------------------------ commands
    def command(self, topic: str, commands: Commands) -> None:
        """Take commands that came from ``topic`` (a rejected one is counted and logged, and
        the current command stays); in lockstep, advance one period unless paused. A
        failing step stops stepping."""
        try:
            with self._lock:
                try:
                    self._model.command(commands)
                except (ConfigError, TypeError, ValueError) as exc:
                    self._reject(topic, str(exc))
                if self._lockstep and not self._fault and self._gate.on_command(self._paused):
                    self._advance(self._to_boundary(1), every_row=False)
        except Exception as exc:  # a failing step: never raise into a message callback
            self._set_fault(exc)

    def _reject(self, topic: str, reason: str) -> None:
        """Count a rejection; log the first one of a topic with the parameter that bounds
        it, then every REJECTION_SUMMARY_S the count of further ones."""
        total = self._rejects.reject(topic, reason)
        now = time.monotonic()
        logged = self._rejections_logged.get(topic)
        if logged is None:
            limit = COMMAND_LIMITS.get(topic, "")
            hint = (f"; to accept such values, change the rig parameter {limit}"
                    if limit and limit in reason else "")
            self._log.warning(f"rejected {topic}: {reason}; the rig keeps its current "
                              f"command{hint}. Further rejections of {topic} are counted "
                              f"(diagnostics: rejected_{topic})")
            self._rejections_logged[topic] = (now, total)
        elif now - logged[0] >= REJECTION_SUMMARY_S:
            self._log.warning(f"rejected {topic} {total - logged[1]} more times in the last "
                              f"{now - logged[0]:.0f} s ({total} in all): {reason}")
            self._rejections_logged[topic] = (now, total)

    def reoffer(self) -> None:
        """Lockstep: until the first command, publish the current outputs again at
        intervals (call it periodically)."""
        now = time.monotonic()
        with self._lock:
            if not self._paused and self._gate.should_reoffer(now):
                self._publish_row(self._last_row)
                self._gate.offered(now)

    # ------------------------------------------------------------------ pause and reset
    def pause(self, paused: bool) -> str:
        """Pause or resume (in lockstep a command held during the pause then advances one
        period); the state and the time, as a message."""
        with self._cond:
            was = self._paused
            self._paused = bool(paused)
            if was and not self._paused:
                self._reanchor(time.monotonic())
                if self._lockstep and self._gate.on_resume():
                    self._advance(self._to_boundary(1), every_row=False)
            self._cond.notify_all()
            state = "paused" if self._paused else "running"
            return f"{state} at t = {self._model.time:.6f} s"

    def reset(self) -> Answer:
        """Reset to t = 0 with every parameter as set. A reset that changes structural
        parameters first builds and compiles the new model off the caller's thread (a long
        chain, the first use of a drive model): if that takes more than
        ``PREPARE_WAIT_S``, it answers "applying" at once, the rig keeps stepping the
        current model and the preparation thread resets it, between steps, when the new
        one is ready."""
        with self._cond:
            if self._preparing:
                return Answer(True, f"applying: {self._preparing} still being prepared; the "
                                    f"rig resets to t = 0 when it is ready")
            target = self._pending
            changed = target.structural_differences(self._settings)
            if not changed:
                return self._reset_now(target)
            self._preparing = ", ".join(changed)
            self._prepared = None
            self._reset_when_ready = False
        threading.Thread(target=self._prepare, args=(target,), name="rig-prepare",
                         daemon=True).start()
        with self._cond:
            self._cond.wait_for(lambda: self._prepared is not None, timeout=PREPARE_WAIT_S)
            if self._prepared is None:
                self._reset_when_ready = True
                message = (f"applying {self._preparing}: building the model off the "
                           f"caller's thread; the rig keeps stepping and resets to t = 0 "
                           f"when it is ready")
                self._log.info(message)
                return Answer(True, message)
            return self._finish_preparation()

    def _prepare(self, target: RigSettings) -> None:
        """Preparation thread: build the target's model and run one step of it (compiling
        its step loop, or loading it from numba's cache), then hand it over."""
        try:
            RigModel(target.config).run(1)
            error = ""
        except Exception as exc:  # validated when set; never let a reset kill the rig
            error = one_line(exc)
        with self._cond:
            self._prepared = (target, error)
            if self._reset_when_ready:
                answer = self._finish_preparation()
                (self._log.info if answer.success else self._log.warning)(answer.message)
            self._cond.notify_all()

    def _finish_preparation(self) -> Answer:
        """Reset to the prepared model (lock held)."""
        target, error = self._prepared
        self._preparing, self._prepared, self._reset_when_ready = "", None, False
        if error:
            return Answer(False, f"reset failed: {error}")
        return self._reset_now(target)

    def _reset_now(self, target: RigSettings) -> Answer:
        """Reset the model to ``target`` at t = 0 and publish its first outputs (lock held)."""
        try:
            self._model.reset(target.config)
        except Exception as exc:
            return Answer(False, one_line(exc))
        changed = target.structural_differences(self._settings)
        self._settings = target
        self._k = steps_per_period(self.config.rate_hz, self.config.values["publish_rate_hz"])
        resumed = self._restart_outputs()
        message = "reset to t = 0" + (
            f" (applied {', '.join(changed)})" if changed else "") + (
            "; stepping resumed" if resumed else "")
        self._log.info(message)
        return Answer(True, message)

    def reset_time(self) -> Answer:
        """Sim time back to 0, the state kept (not while a reset is being prepared)."""
        return self._partial_reset(state=False)

    def reset_state(self) -> Answer:
        """The state back to rest with the commands the parameters give, the time kept
        (not while a reset is being prepared)."""
        return self._partial_reset(state=True)

    def _partial_reset(self, state: bool) -> Answer:
        with self._cond:
            if self._preparing:
                return Answer(False, f"a reset applying {self._preparing} is being prepared")
            steps = self._model.step_count
            if state:
                self._model.reset(self.config)
            self._model.set_step_count(steps if state else 0)
            self._restart_outputs()
        return Answer(True, "")

    def _restart_outputs(self) -> bool:
        """Go on from the model's state and time as they are after a reset (lock held):
        pacing, stick-slip window and lockstep gate start over, the fault clears, the outputs
        are published. True if that resumed stepping after a fault."""
        now = time.monotonic()
        self._reanchor(now)
        self._window.clear()
        self._gate.on_reset()
        resumed = bool(self._fault)
        self._fault = ""
        self._last_row = list(self._model.outputs())
        self._start_instruments()
        self._publish_row(self._last_row)
        self._gate.offered(now)
        self._cond.notify_all()
        return resumed

    # ------------------------------------------------------------------ parameters
    def check_updates(self, updates: Mapping[str, Any]) -> str:
        """Validate parameter changes (names of ``RIG_SPECS``; others are left out) and
        stage them for :meth:`apply_updates`; "" if they are good, else why not."""
        updates = {n: v for n, v in updates.items()
                   if n in RIG_SPECS and n not in _RCLPY_OWNED}
        if not updates:
            return ""
        try:
            with self._lock:
                pending = self._pending.with_updates(updates)
                running = self._settings.with_updates(
                    {n: v for n, v in updates.items() if not RIG_SPECS[n].structural})
                # ... also at the WOB that cmd_wob set, which the new values will act on
                wob = updates.get("friction.wob", self._model.wob)
                running.config.substeps(wob, changed=updates)
        except ConfigError as exc:
            return str(exc)
        self._staged = (pending, running, updates)
        return ""

    def apply_updates(self) -> None:
        """Apply what :meth:`check_updates` staged: non-structural values at once (a
        command parameter sets that command; a fault clears), structural ones at the next
        :meth:`reset`."""
        staged, self._staged = self._staged, None
        if staged is None:
            return
        pending, running, updates = staged
        try:
            with self._cond:
                self._pending = pending
                config = running.config
                self._model.apply(config)
                self._settings = running
                # the commands this rig has no use for: a set WOB with axial dynamics (the
                # WOB comes from the contact), a block speed without them, a flow rate
                # without hydraulics
                idle = {"wob" if config.axial is not None else "block_speed"}
                if config.hydraulics is None:
                    idle.add("flow_rate")
                for name, field in _AS_COMMAND.items():
                    if name in updates and field not in idle:
                        self._model.command(Commands(**{field: config.values[name]}))
                if {"publish_rate_hz", "real_time_factor"} & updates.keys() or self._fault:
                    self._k = steps_per_period(config.rate_hz,
                                               config.values["publish_rate_hz"])
                    self._reanchor(time.monotonic())
                if self._fault:
                    self._log.info(f"stepping resumed after {', '.join(updates)}")
                self._fault = ""
                self._cond.notify_all()
        except Exception as exc:  # validated above; never let a parameter kill the rig
            self._log.error(f"applying {', '.join(updates)} failed: {exc}")
            return
        structural = [n for n in updates if RIG_SPECS[n].structural]
        if structural:
            self._log.info(f"{', '.join(structural)}: applied on the next ~/reset")

    # ------------------------------------------------------------------ diagnostics
    def diagnostics_values(self) -> dict[str, Any]:
        """Everything the rig's diagnostics report, as plain values
        (:func:`drill_sim_ros.diagnostics.values`)."""
        with self._lock:
            now = time.monotonic()
            rtf = self.real_time_factor
            mode = ("lockstep" if self._lockstep else "as_fast_as_possible"
                    if rtf == 0 else "real_time")
            model, row = self._model, self._last_row
            fields = tuple(self.columns)
            return diagnostics.values(
                mode=mode, paused=self._paused, fault=self._fault, faults=self._faults,
                sim_time=model.time, steps=model.step_count, real_time_factor=rtf,
                timing=self._stats.snapshot(now, model.time),
                publish_rate_hz=self.publish_rate, published=self._published,
                rt_priority=self._rt_priority, stuck=row[_F["stuck"]] > 0.5,
                bit_speed=row[_F["bit_speed"]], window=self._window,
                speed_setpoint=model.speed_setpoint,
                torque_command=model.torque_command, wob=model.wob,
                rejects=self._rejects, gate=self._gate,
                outputs=dict(zip(fields, row, strict=True)),
                flow_rate_command=(model.flow_rate_command
                                   if self.config.hydraulics is not None else math.nan),
                motor_stalled=model.motor_stalled, preparing=self._preparing)
