"""In-process tests of the ``rig`` node with hydraulics and the mud motor: the pumps' and the
motor's topics, the ``motor`` joint, ``cmd_flow_rate`` and its rejection, the pumps and
stall diagnostics (lockstep, so every assert is on sim time, none on wall time)."""

import functools
from pathlib import Path

import numpy as np
import pytest
from std_msgs.msg import Float64

from drill_sim_ros import catalogue, diagnostics
from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.physics import HYDRAULIC_COLUMN, Commands, RigConfig, RigModel

from ..lockstep_rig import LockstepRig

PRESET = load_param_file(Path(__file__).parents[3] / "config" / "drilling_motor.yaml")
NEW_TOPICS = {**catalogue.HYDRAULIC_TOPICS, **catalogue.MOTOR_TOPICS}


class MotorRig(LockstepRig):
    """A lockstep rig on the motor preset and a probe of its hydraulic topics."""

    def __init__(self, **changes):
        super().__init__(PRESET, NEW_TOPICS, ("cmd_block_speed", "cmd_flow_rate"), **changes)


@pytest.fixture
def motor_rig(node_factory):
    return functools.partial(node_factory, MotorRig)


def test_hydraulic_topics_and_the_motor_joint_follow_the_model_in_lockstep(motor_rig):
    h = motor_rig(**{"well.bit_off_bottom": 0.0})
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)  # the offered state at t = 0
    h.joints.clear()
    for v in h.values.values():
        v.clear()
    got = h.steps("cmd_flow_rate", 0.025, 50)  # 0.5 s: the pumps ramp down, the bit cuts
    model = RigModel(RigConfig.from_params({**PRESET, "well.bit_off_bottom": 0.0,
                                            "publish_rate_hz": 100.0}))
    model.command(Commands(flow_rate=0.025))
    rows = model.run(500, every=10)
    assert len(got) == 50
    js = got[-1]
    assert list(js.name) == ["top_drive", "bit", "block", "bit_axial", "motor"]
    c = HYDRAULIC_COLUMN
    assert js.position[4] == rows[-1, c["motor_angle"]]
    assert js.velocity[4] == rows[-1, c["motor_speed"]]
    assert js.effort[4] == rows[-1, c["rotor_torque"]]
    for topic, field in NEW_TOPICS.items():
        assert np.array_equal(h.values[topic][-50:], rows[:, c[field]]), topic
    assert h.values["flow_rate"][-1] == pytest.approx(0.0333 - 0.5 * 0.005, rel=1e-9)
    assert h.rig.runtime.model.flow_rate_command == 0.025
    d = h.rig.diagnostics_values()
    assert d["pumps_on"] is True and d["motor_stalled"] is False
    assert d["flow_rate_command_m3_s"] == 0.025
    assert d["standpipe_pressure_pa"] == rows[-1, c["standpipe_pressure"]]


def test_cmd_flow_rate_beyond_the_maximum_is_rejected(motor_rig):
    h = motor_rig()
    assert h.spin_until(h.connected)
    h.cmd["cmd_flow_rate"].publish(Float64(data=0.07))  # beyond pumps.max_flow_rate 0.06
    h.cmd["cmd_flow_rate"].publish(Float64(data=-0.01))
    assert h.spin_until(lambda: h.rig.runtime.rejects.total >= 2)
    assert h.rig.runtime.rejects.counts == {"cmd_flow_rate": 2}
    assert h.rig.runtime.model.flow_rate_command == 0.0333
    d = h.rig.diagnostics_values()
    assert d["rejected_cmd_flow_rate"] == 2
    assert d["last_rejection"].startswith("cmd_flow_rate:")


def test_the_diagnostics_say_when_the_motor_stalls(motor_rig):
    h = motor_rig(**{"well.bit_off_bottom": 0.0, "hoist.block_speed": 0.01,
                     "motor.max_differential_pressure": 1.0e6, "publish_rate_hz": 10.0})
    assert h.spin_until(h.connected)
    h.steps("cmd_block_speed", 0.01, 200)  # 20 s drilling with too much WOB for the motor
    assert h.rig.runtime.model.motor_stalled
    d = h.rig.diagnostics_values()
    assert d["motor_stalled"] is True and d["motor_speed_rad_s"] == 0.0
    status = {s.name: s for s in diagnostics.statuses(d, "/rig")}["/rig: drilling"]
    assert status.level == diagnostics.WARN and "motor stalled" in status.message
    assert h.values["motor_speed"][-1] == 0.0
