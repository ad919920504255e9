"""The rig driven like any ROS 2 simulator, through the standard ``simulation_interfaces``.

The rig runs as its own process (``python -m drill_sim_ros.nodes.rig``), on each executor;
the client (``sim_client.SimClient``) knows only the standard's types. It goes through the
features, every state transition with its result code, pause, one step, 1,000 steps, the
SimulateSteps action with its feedback and with a cancel, and every reset scope, and checks
that what the steps published from t = 0 (``/clock``, ``joint_states``, ``string_torque``) is,
bit for bit, what ``drill-sim simulate`` writes for the same file; every call answers within
1 s; QUITTING ends the process with status 0."""

import os
import subprocess
import sys

import pytest
from std_srvs.srv import SetBool

from ...needs_interfaces import ROOT, require_simulation_interfaces

require_simulation_interfaces()

from action_msgs.msg import GoalStatus  # noqa: E402
from simulation_interfaces.msg import Result, SimulationState, SimulatorFeatures  # noqa: E402
from simulation_interfaces.srv import ResetSimulation, SetSimulationState  # noqa: E402

from .sim_client import SimClient  # noqa: E402

pytestmark = pytest.mark.slow

PARAMS = ROOT / "config" / "paper_table1.yaml"
RATE_HZ = 1000  # the file's step rate
PERIOD_NS = 10_000_000  # its outputs every 10 steps (100 Hz)
STOPPED, PLAYING, PAUSED, QUITTING = (SimulationState.STATE_STOPPED,
                                      SimulationState.STATE_PLAYING,
                                      SimulationState.STATE_PAUSED,
                                      SimulationState.STATE_QUITTING)
SET = SetSimulationState.Response
SCOPE = ResetSimulation.Request
START_TIMEOUT = 240.0  # a fresh machine compiles the step loop first


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return env


@pytest.fixture(params=["events", "single_threaded"])
def rig(request, tmp_path):
    log = tmp_path / "rig.log"
    with log.open("w") as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "drill_sim_ros.nodes.rig", "--ros-args", "--params-file",
             str(PARAMS), "-p", f"executor:={request.param}"],
            env=_env(), stdout=out, stderr=subprocess.STDOUT, cwd=tmp_path)
    try:
        yield proc, log
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.fixture
def client():
    c = SimClient("rig", floats=("string_torque",))
    yield c
    c.close()


def _offline(tmp_path, duration):
    """``drill-sim simulate`` of the file: (joints by stamp, string_torque in order, stamps)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = tmp_path / "offline"
    run = subprocess.run([sys.executable, "-m", "drill_sim_ros.cli", "simulate", str(PARAMS),
                          "--duration", str(duration), "--record-rate", "100", "--out",
                          str(out)], env=_env(), capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stdout + run.stderr
    joints, torque = {}, []
    with next(out.glob("*.mcap")).open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, msg in reader.iter_decoded_messages():
            if channel.topic == "/joint_states":
                s = msg.header.stamp
                joints[s.sec * 1_000_000_000 + s.nanosec] = (
                    tuple(msg.name), tuple(msg.position), tuple(msg.velocity),
                    tuple(msg.effort))
            elif channel.topic == "/string_torque":
                torque.append((message.log_time, msg.data))
    return joints, [v for _, v in sorted(torque)]


def _ok(result, message=None):
    assert result.result == Result.OK, (result.result, result.error_message)
    if message is not None:
        assert message in result.error_message


def _code(result, code):
    assert result.result == code, (result.result, result.error_message)
    assert result.error_message, "a refusal says why"


def test_the_standard_interface_drives_the_rig(rig, client, tmp_path):
    proc, log = rig
    c = client

    # ---- features (the first call waits for the rig to start)
    assert c.ready(START_TIMEOUT), log.read_text()
    f = c.features()
    assert set(f.features) == {
        SimulatorFeatures.SIMULATION_RESET, SimulatorFeatures.SIMULATION_RESET_TIME,
        SimulatorFeatures.SIMULATION_RESET_STATE, SimulatorFeatures.SIMULATION_STATE_GETTING,
        SimulatorFeatures.SIMULATION_STATE_SETTING, SimulatorFeatures.SIMULATION_STATE_PAUSE,
        SimulatorFeatures.STEP_SIMULATION_SINGLE, SimulatorFeatures.STEP_SIMULATION_MULTIPLE,
        SimulatorFeatures.STEP_SIMULATION_ACTION}
    assert list(f.spawn_formats) == []
    assert "rig" in f.custom_info and "torsional" in f.custom_info
    assert "1000 Hz" in f.custom_info and "2 inertias" in f.custom_info

    # ---- playing: stepping is refused, as the standard says for an incorrect state
    assert c.state() == PLAYING
    _code(c.set_state(PLAYING), SET.ALREADY_IN_TARGET_STATE)
    _code(c.step(1), Result.INCORRECT_STATE)
    refused = c.send_goal(10, [])
    status, result = c.result(refused)
    assert status == GoalStatus.STATUS_ABORTED
    _code(result, Result.INCORRECT_STATE)

    # ---- pause through one interface shows through the other
    _ok(c.set_state(PAUSED))
    assert c.state() == PAUSED
    _code(c.set_state(PAUSED), SET.ALREADY_IN_TARGET_STATE)
    assert c.call(SetBool, "pause", SetBool.Request(data=False)).success
    assert c.state() == PLAYING
    assert c.call(SetBool, "pause", SetBool.Request(data=True)).success
    assert c.state() == PAUSED
    for state in (4, 5):  # no worlds here
        _code(c.set_state(state), Result.FEATURE_UNSUPPORTED)
    _code(c.set_state(42), SET.INCORRECT_TRANSITION)

    # ---- stopped: reset to t = 0 and paused; from here on the outputs are recorded
    c.settle()  # the outputs of the playing rig are in
    c.clock.clear()
    c.joints.clear()
    c.floats["string_torque"].clear()
    _ok(c.set_state(STOPPED))
    assert c.state() == STOPPED
    _code(c.set_state(STOPPED), SET.ALREADY_IN_TARGET_STATE)
    _code(c.set_state(PAUSED), SET.INCORRECT_TRANSITION)
    assert c.spin_until(lambda: c.clock == [0])

    # ---- one step (inside the first publish period: nothing published), then 1,000
    _ok(c.step(1))
    assert c.state() == PAUSED
    c.spin_for(0.2)
    assert c.clock == [0]
    _ok(c.step(1000))
    assert c.spin_until(lambda: c.clock[-1:] == [100 * PERIOD_NS])

    # ---- the action, with feedback: 2,000 steps more, to step 3,001
    feedback = []
    goal = c.send_goal(2000, feedback)
    status, result = c.result(goal)
    assert status == GoalStatus.STATUS_SUCCEEDED
    _ok(result)
    assert c.spin_until(lambda: feedback and feedback[-1] == (2000, 0))
    assert all(done + left == 2000 for done, left in feedback)
    assert [d for d, _ in feedback] == sorted({d for d, _ in feedback})
    periods = 300
    assert c.spin_until(lambda: c.clock[-1:] == [periods * PERIOD_NS]
                        and len(c.floats["string_torque"]) == periods + 1
                        and len(c.joints) == periods + 1)

    # ---- the same outputs, bit for bit, as drill-sim simulate of the file
    assert c.clock == [i * PERIOD_NS for i in range(periods + 1)]
    joints, torque = _offline(tmp_path, periods * PERIOD_NS / 1e9)
    assert sorted(c.joints) == sorted(joints)
    mismatched = [t for t in joints if c.joints[t] != joints[t]]
    assert not mismatched, (mismatched[:3], c.joints[mismatched[0]], joints[mismatched[0]])
    assert c.floats["string_torque"] == torque
    assert any(v[2][1] == 0.0 for v in joints.values()), "the bit sticks in this run"

    # ---- the action with a cancel: other calls answer while it steps
    feedback = []
    goal = c.send_goal(10**12, feedback)
    assert c.spin_until(lambda: len(feedback) >= 2)
    assert c.state() == PAUSED
    _code(c.step(1), Result.INCORRECT_STATE)  # one stepping at a time
    assert c.cancel(goal).goals_canceling
    status, result = c.result(goal)
    assert status == GoalStatus.STATUS_CANCELED
    assert "canceled after" in result.error_message
    assert feedback[-1][0] < 10**12

    # ---- a StepSimulation too long for one second answers in time and says so
    too_long = c.step(10**12)
    _code(too_long, Result.OPERATION_FAILED)
    assert "SimulateSteps" in too_long.error_message
    c.settle()

    # ---- reset scopes
    c.joints.clear()
    _ok(c.reset(SCOPE.SCOPE_TIME))  # time to 0, the state as it is
    assert c.spin_until(lambda: c.clock[-1:] == [0] and 0 in c.joints)
    assert c.joints[0][1] != (0.0, 0.0), "the state is kept: the string is wound up"
    assert c.state() == STOPPED
    _ok(c.step(100))
    assert c.spin_until(lambda: c.clock[-1:] == [10 * PERIOD_NS])
    _ok(c.reset(SCOPE.SCOPE_STATE))  # the rest state at the same time
    assert c.spin_until(lambda: c.joints[10 * PERIOD_NS][1] == (0.0, 0.0))
    assert c.clock[-1] == 10 * PERIOD_NS
    assert c.state() == PAUSED
    _code(c.reset(SCOPE.SCOPE_SPAWNED), Result.FEATURE_UNSUPPORTED)
    _code(c.reset(SCOPE.SCOPE_SPAWNED | SCOPE.SCOPE_TIME), Result.FEATURE_UNSUPPORTED)
    for scope in (SCOPE.SCOPE_TIME | SCOPE.SCOPE_STATE, SCOPE.SCOPE_DEFAULT, SCOPE.SCOPE_ALL):
        _ok(c.step(500))
        assert c.spin_until(lambda: c.clock[-1:] == [60 * PERIOD_NS] or
                            c.clock[-1:] == [50 * PERIOD_NS])
        _ok(c.reset(scope))
        assert c.spin_until(lambda: c.clock[-1:] == [0])
        assert c.state() == STOPPED

    # ---- the remaining transitions
    c.settle()
    _ok(c.set_state(PLAYING))  # from STOPPED
    assert c.spin_until(lambda: c.clock[-1] > 20 * PERIOD_NS)
    _ok(c.reset(SCOPE.SCOPE_ALL))  # a playing rig plays on from t = 0
    assert c.state() == PLAYING
    _ok(c.set_state(STOPPED))  # from PLAYING
    assert c.state() == STOPPED
    c.settle()
    assert c.clock[-1] == 0
    _ok(c.set_state(PLAYING))
    assert c.spin_until(lambda: c.clock[-1] > 0)
    _ok(c.set_state(PAUSED))
    assert c.state() == PAUSED
    _ok(c.set_state(STOPPED))  # from PAUSED
    assert c.state() == STOPPED

    slow = [(name, s) for name, s in c.durations if s >= 1.0]
    assert not slow, slow

    # ---- quitting: answered, then a clean stop
    _ok(c.set_state(QUITTING))
    assert proc.wait(timeout=10) == 0, log.read_text()
    text = log.read_text()
    assert "Traceback" not in text, text
