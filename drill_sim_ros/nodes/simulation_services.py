"""ROS 2's standard simulator interface (``simulation_interfaces``) on the rig node.

Test harnesses, scenario runners and learning frameworks written for the standard drive
Gazebo, Isaac Sim and O3DE through these services; :func:`attach` gives the rig the same
ones, under its node name (docs/nodes.md):

- ``~/get_simulator_features`` (``GetSimulatorFeatures``): reset (default, all, time, state),
  state getting and setting with pause, single and multiple steps, the stepping action; no
  spawn formats; ``custom_info`` names the rig and the model it runs.
- ``~/get_simulation_state`` / ``~/set_simulation_state``: PLAYING (stepping in its timing
  mode), PAUSED, STOPPED (paused at t = 0) and QUITTING (a clean shutdown, as SIGINT).
- ``~/step_simulation`` (``StepSimulation``) and the ``~/simulate_steps`` action
  (``SimulateSteps``): physics steps of 1/``rate_hz`` while the rig is paused, publishing the
  outputs and ``/clock`` of every publish period they cross, as a running rig does.
- ``~/reset_simulation`` (``ResetSimulation``): DEFAULT and ALL as the rig's ``~/reset``;
  TIME sets sim time back to 0 keeping the state; STATE puts the state back to rest with the
  commands the parameters give, keeping the time; SPAWNED is unsupported.

Pause, state and time are the rig's own (:class:`drill_sim_ros.runtime.Rig`'s pause and step
count), so the rig's ``~/pause`` and ``~/reset`` and these services always agree. Every call
goes through the runtime, which runs it between two steps; the action steps in a thread of
its own in chunks, so that every other call is answered meanwhile.

The types come from ROS 2's ``simulation_interfaces`` package (a ROS install) or from the
project's copy built into a pip venv by ``make venv`` (``interfaces/``); without either,
:func:`attach` logs one warning and the rig runs without these services.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from typing import Any

from .. import __version__
from ..paramspec import one_line
from ..runtime import Rig, StaleError

__all__ = ["SimulationServices", "attach"]

#: s a StepSimulation call may step before it answers (every call answers within 1 s).
STEP_BUDGET_S = 0.6
#: s of stepping per hold of the rig's lock (commands and calls get in between).
CHUNK_S = 0.005
#: Publish periods per wall second at most while these interfaces step the rig: unpaced, the
#: rig publishes some 200,000 messages a second, which overflows a subscriber's transport
#: queues, and a reply lost with them comes only with the middleware's next heartbeat,
#: seconds later.
MAX_PERIODS_PER_S = 5000.0
#: s between two SimulateSteps feedback messages (and one after the last step).
FEEDBACK_PERIOD_S = 0.05
#: s between answering QUITTING and the SIGINT that stops the process.
QUIT_DELAY_S = 0.2


def attach(node: Any, rig: Rig) -> SimulationServices | None:
    """Serve the standard interface for ``rig`` on ``node`` (the ``rig.RigNode``, which
    calls this from its set-up); None, after one warning, without the types."""
    try:
        import simulation_interfaces  # noqa: F401
    except ImportError as exc:
        node.get_logger().warning(
            f"simulation_interfaces is not installed ({one_line(exc)}): the standard "
            f"simulator services (~/get_simulator_features ...) are off; on the pip route "
            f"`make venv` builds them where a C/C++ compiler and CMake are found")
        return None
    return SimulationServices(node, rig)


def _note(message: str) -> str:
    """The rig's ``~/reset`` answer as an error_message: empty for a plain reset, else the
    answer (a reset still being prepared, a failure)."""
    return "" if message == "reset to t = 0" else message


class SimulationServices:
    """The standard services and action on one rig node (built by :func:`attach`)."""

    def __init__(self, node: Any, rig: Rig) -> None:
        from rclpy.action import ActionServer, CancelResponse, GoalResponse
        from simulation_interfaces.action import SimulateSteps
        from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures
        from simulation_interfaces.srv import (
            GetSimulationState,
            GetSimulatorFeatures,
            ResetSimulation,
            SetSimulationState,
            StepSimulation,
        )

        self.node, self.rig = node, rig
        self._Result, self._State, self._Features = Result, SimulationState, SimulatorFeatures
        self._Set, self._Reset, self._Action = SetSimulationState, ResetSimulation, SimulateSteps
        self._busy = False  # a SimulateSteps goal is stepping
        self._pace_start, self._paced = time.monotonic(), 0  # periods published since
        self._quit_timer: threading.Timer | None = None
        self._services = [
            node.create_service(GetSimulatorFeatures, "~/get_simulator_features",
                                self._on_features),
            node.create_service(GetSimulationState, "~/get_simulation_state",
                                self._on_get_state),
            node.create_service(SetSimulationState, "~/set_simulation_state",
                                self._on_set_state),
            node.create_service(StepSimulation, "~/step_simulation", self._on_step),
            node.create_service(ResetSimulation, "~/reset_simulation", self._on_reset),
        ]
        self._action = ActionServer(
            node, SimulateSteps, "~/simulate_steps", execute_callback=self._execute,
            goal_callback=lambda goal: GoalResponse.ACCEPT,
            cancel_callback=lambda goal: CancelResponse.ACCEPT)
        self._thread_done = threading.Event()
        self._thread_done.set()

    def close(self) -> None:
        """Stop a running SimulateSteps goal and remove the action server."""
        self._busy = False
        self._thread_done.wait(timeout=2.0)
        if self._quit_timer is not None:
            self._quit_timer.cancel()
        self._action.destroy()

    # ------------------------------------------------------------------ state
    def state(self) -> int:
        """The standard's state of the rig: PLAYING, PAUSED, or STOPPED (paused at t = 0)."""
        s = self._State
        paused, steps = self.rig.paused_at()
        if not paused:
            return s.STATE_PLAYING
        return s.STATE_STOPPED if steps == 0 else s.STATE_PAUSED

    def _result(self, result: Any, code: int, message: str = "") -> Any:
        result.result = code
        result.error_message = message
        return result

    def _on_features(self, request: Any, response: Any) -> Any:
        f, rig = self._Features, self.rig
        response.features.features = [
            f.SIMULATION_RESET, f.SIMULATION_RESET_TIME, f.SIMULATION_RESET_STATE,
            f.SIMULATION_STATE_GETTING, f.SIMULATION_STATE_SETTING, f.SIMULATION_STATE_PAUSE,
            f.STEP_SIMULATION_SINGLE, f.STEP_SIMULATION_MULTIPLE, f.STEP_SIMULATION_ACTION]
        response.features.spawn_formats = []
        axial = rig.config.axial is not None
        response.features.custom_info = (
            f"drill_sim_ros {__version__} rig {self.node.get_fully_qualified_name()}: "
            f"{'axial and torsional' if axial else 'torsional'} model; {rig.banner()} (one step = "
            f"1/rate_hz); docs/nodes.md")
        return response

    def _on_get_state(self, request: Any, response: Any) -> Any:
        response.state.state = self.state()
        self._result(response.result, self._Result.OK)
        return response

    def _on_set_state(self, request: Any, response: Any) -> Any:
        s, r, srv = self._State, self._Result, self._Set.Response
        target = request.state.state
        try:
            current = self.state()
            names = {s.STATE_STOPPED: "STOPPED", s.STATE_PLAYING: "PLAYING",
                     s.STATE_PAUSED: "PAUSED", s.STATE_QUITTING: "QUITTING"}
            if target not in names:
                code = r.FEATURE_UNSUPPORTED if target in (
                    s.STATE_NO_WORLD, s.STATE_LOADING_WORLD) else srv.INCORRECT_TRANSITION
                self._result(response.result, code,
                             f"state {target} is not one the rig takes (it has no worlds)")
            elif target == current:
                self._result(response.result, srv.ALREADY_IN_TARGET_STATE,
                             f"already {names[target]}")
            elif target == s.STATE_PAUSED and current == s.STATE_STOPPED:
                self._result(response.result, srv.INCORRECT_TRANSITION,
                             "a stopped rig is already paused at t = 0: step it, or play it")
            elif target == s.STATE_QUITTING:
                self._quit_timer = threading.Timer(
                    QUIT_DELAY_S, os.kill, (os.getpid(), signal.SIGINT))
                self._quit_timer.daemon = True
                self._quit_timer.start()
                self._result(response.result, r.OK, "quitting")
            elif target == s.STATE_STOPPED:
                self.rig.pause(True)
                reset = self.rig.reset()
                self._result(response.result, r.OK if reset.success else
                             srv.STATE_TRANSITION_ERROR, _note(reset.message))
            else:  # PLAYING or PAUSED, from one of the others
                self.rig.pause(target == s.STATE_PAUSED)
                self._result(response.result, r.OK)
        except Exception as exc:  # never let a call kill the node
            self._result(response.result, srv.STATE_TRANSITION_ERROR, one_line(exc))
        return response

    # ------------------------------------------------------------------ reset
    def _on_reset(self, request: Any, response: Any) -> Any:
        rq, r, rig = self._Reset.Request, self._Result, self.rig
        scope = request.scope
        full = scope in (rq.SCOPE_DEFAULT, rq.SCOPE_ALL, rq.SCOPE_TIME | rq.SCOPE_STATE)
        try:
            if not full and scope & ~(rq.SCOPE_TIME | rq.SCOPE_STATE):
                self._result(response.result, r.FEATURE_UNSUPPORTED,
                             f"scope {scope}: the rig resets TIME, STATE or both (DEFAULT, "
                             f"ALL); it spawns no entities")
            else:
                reset = (rig.reset() if full else rig.reset_state()
                         if scope == rq.SCOPE_STATE else rig.reset_time())
                self._result(response.result, r.OK if reset.success else r.OPERATION_FAILED,
                             _note(reset.message))
        except Exception as exc:
            self._result(response.result, r.OPERATION_FAILED, one_line(exc))
        return response

    # ------------------------------------------------------------------ stepping
    def _refusal(self) -> tuple[int, str] | None:
        """Why stepping cannot start now (result code, message); None if it can."""
        r, rig = self._Result, self.rig
        if not rig.paused:
            return r.INCORRECT_STATE, "the rig is playing: pause it (STATE_PAUSED) to step"
        if self._busy:
            return r.INCORRECT_STATE, "a SimulateSteps goal is stepping the rig"
        if rig.fault:
            return r.OPERATION_FAILED, f"stepping stopped: {rig.fault} (reset to resume)"
        if rig.preparing:
            return r.OPERATION_FAILED, f"a reset applying {rig.preparing} is being prepared"
        return None

    def _start_pacing(self) -> None:
        """A call or goal starts stepping: the publish rate counts from here."""
        self._pace_start, self._paced = time.monotonic(), 0

    def _chunk(self, remaining: int, expect: int, until: float) -> int:
        """Step up to ``remaining`` steps for about CHUNK_S (and not past ``until``) from step
        ``expect``, publishing every period crossed, no faster than MAX_PERIODS_PER_S since
        ``_start_pacing``; the steps done. StaleError if the rig left that paused run."""
        ahead = self._paced / MAX_PERIODS_PER_S - (time.monotonic() - self._pace_start)
        if ahead > 0.0:  # outside the lock: commands and calls go on meanwhile
            time.sleep(min(ahead, max(0.0, until - time.monotonic())))
        paced, start = self._paced, self._pace_start
        done, published = self.rig.step_paused(
            remaining, expect, until=until, budget_s=CHUNK_S,
            more=lambda rows: (paced + rows) / MAX_PERIODS_PER_S <= time.monotonic() - start)
        self._paced += published
        return done

    def _on_step(self, request: Any, response: Any) -> Any:
        r = self._Result
        try:
            refusal = self._refusal()
            if refusal is not None:
                self._result(response.result, *refusal)
                return response
            total = request.steps
            done = 0
            expect = self.rig.step_count
            until = time.monotonic() + STEP_BUDGET_S
            self._start_pacing()
            while done < total and time.monotonic() < until:
                n = self._chunk(total - done, expect + done, until)
                done += n
            if done < total:
                self._result(response.result, r.OPERATION_FAILED,
                              f"stepped {done} of {total} steps within {STEP_BUDGET_S:g} s; "
                              f"the rest is not done: use the SimulateSteps action for long "
                              f"runs")
            else:
                self._result(response.result, r.OK)
        except StaleError as exc:
            self._result(response.result, r.OPERATION_FAILED, str(exc))
        except Exception as exc:
            self._result(response.result, r.OPERATION_FAILED, one_line(exc))
        return response

    async def _execute(self, goal: Any) -> Any:
        """SimulateSteps: the steps run in a thread; this coroutine waits for it, so that
        the executor serves every other call (and the cancel) meanwhile."""
        from rclpy.task import Future

        result = self._Action.Result()
        refusal = self._refusal()
        if refusal is not None:
            goal.abort()
            self._result(result.result, *refusal)
            return result
        self._busy = True
        self._thread_done.clear()
        finished: Future = Future()
        threading.Thread(target=self._run_goal, args=(goal, finished),
                         name="rig-simulate-steps", daemon=True).start()
        outcome, message = await finished
        if outcome == "canceled":
            goal.canceled()
            self._result(result.result, self._Result.OK, message)
        elif outcome == "succeeded":
            goal.succeed()
            self._result(result.result, self._Result.OK)
        else:
            goal.abort()
            self._result(result.result, self._Result.OPERATION_FAILED, message)
        return result

    def _run_goal(self, goal: Any, finished: Any) -> None:
        """Stepping thread of one SimulateSteps goal: chunks, feedback, cancel."""
        total = goal.request.steps
        done = 0
        outcome, message = "succeeded", ""
        try:
            expect = self.rig.step_count
            next_feedback = time.monotonic() + FEEDBACK_PERIOD_S
            self._start_pacing()
            while done < total:
                if goal.is_cancel_requested:
                    outcome, message = "canceled", f"canceled after {done} of {total} steps"
                    break
                if not self._busy:
                    outcome, message = "aborted", "the rig node is shutting down"
                    break
                done += self._chunk(total - done, expect + done, float("inf"))
                now = time.monotonic()
                if now >= next_feedback or done == total:
                    goal.publish_feedback(self._Action.Feedback(
                        completed_steps=done, remaining_steps=total - done))
                    next_feedback = now + FEEDBACK_PERIOD_S
                time.sleep(0)  # let the executor thread take the GIL between chunks
        except StaleError as exc:
            outcome, message = "aborted", f"after {done} of {total} steps: {exc}"
        except Exception as exc:
            outcome, message = "aborted", f"after {done} of {total} steps: {one_line(exc)}"
        finally:
            self._busy = False
            self._thread_done.set()
            finished.set_result((outcome, message))
