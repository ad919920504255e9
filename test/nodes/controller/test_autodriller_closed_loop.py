"""The auto-driller over topics: the ``rig`` (config/drilling_vertical.yaml, faster than real
time, publishing /clock: in real time until the monitor and the controller are connected,
then 20x) and the ``controller`` (``hoist_mode: autodriller`` beside ``mode: constant``, on
sim time) in separate processes. From 1 m off bottom the block
lowers, the bit tags bottom, WOB builds to the setpoint and holds it within 2 %, and the bit
drills more than 5 m."""

from pathlib import Path

import numpy as np

from .test_controller_closed_loop import _start, watch

PRESET = Path(__file__).resolve().parents[3] / "config" / "drilling_vertical.yaml"
DURATION = 900.0  # s of sim time
RTF = 20.0
WALL_LIMIT = 300.0
SETPOINT = 60e3  # N


def test_autodriller_tags_bottom_holds_wob_and_drills_5_m():
    procs = [_start("drill_sim_ros.nodes.controller", "-p", "use_sim_time:=true",
                    "-p", "mode:=constant", "-p", "setpoint:=12.0",
                    "-p", "hoist_mode:=autodriller", "-p", f"wob_setpoint:={SETPOINT}",
                    "-p", "control_rate_hz:=10.0")]
    procs.append(_start("drill_sim_ros.nodes.rig", "-r", "__node:=rig", "--params-file",
                        str(PRESET), "-p", "real_time_factor:=1.0",
                        "-p", "publish_rate_hz:=10.0"))

    def sample(msg):
        assert list(msg.name) == ["top_drive", "bit", "block", "bit_axial"]
        return msg.position[2], msg.position[3], msg.effort[3]  # block, bit depth, WOB

    samples = watch(procs, sample, DURATION, WALL_LIMIT, speed_up=(RTF, "cmd_block_speed"))
    a = np.array(samples)
    a = a[np.argsort(a[:, 0], kind="stable")]
    t, block, bit, wob = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
    assert wob[0] == 0.0 and block[-1] > block[0]
    tag = t[np.argmax(wob > 0.0)]
    assert 40.0 < tag < 120.0  # 1 m off bottom, lowered at up to 0.02 m/s
    steady = t > tag + 200.0
    assert np.max(np.abs(wob[steady] / SETPOINT - 1.0)) < 0.02
    assert bit[-1] - bit[0] > 6.0  # 1 m to bottom, then more than 5 m drilled
