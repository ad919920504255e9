"""The auto-driller on a mud motor over topics: the ``rig`` (config/drilling_motor.yaml, faster
than real time, publishing /clock) and the ``controller`` (``mode: constant`` at the preset's
6 rad/s, ``hoist_mode: autodriller`` with the gains ``autodriller.rig_file`` derives from the
preset, on sim time) in separate processes.

Drilling on ΔP: the auto-driller is engaged off bottom once the string and the mud column
have settled (its off-bottom zero is the standpipe pressure then), lowers the block, tags
bottom, builds the motor's differential pressure to its setpoint, holds it within 3 % and
drills more than 5 m. Stall: with the ΔP loop off, a WOB setpoint too high for the motor
stalls it (rotor speed exactly 0, the rig's diagnostics say "motor stalled"); a WOB setpoint
of 0 lifts the load off and the rotor turns again."""

import math
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Float64

from .test_controller_closed_loop import _start, watch

PRESET = Path(__file__).resolve().parents[3] / "config" / "drilling_motor.yaml"
RTF = 20.0
WALL_LIMIT = 300.0
SETPOINT = 3.0e6  # Pa
ENGAGE = 45.0  # s of sim time: off bottom, the pumps' start-up transient over
NO_LOAD = 2.0 * math.pi * 0.0333 / 0.0189  # rad/s, the preset's 2 pi Q/D


def run(duration, controller, at=()):
    """Rig and controller for ``duration`` s of sim time; returns the joint_states samples
    (sim time, block, bit depth, WOB, rotor speed), the (sim time, value) of the
    standpipe_pressure and differential_pressure topics and (sim time, message) of the rig's
    drilling diagnostics."""
    args = ["-p", "use_sim_time:=true", "-p", "mode:=constant", "-p", "setpoint:=6.0",
            "-p", f"autodriller.rig_file:={PRESET}", "-p", "control_rate_hz:=10.0"]
    for name, value in controller.items():
        args += ["-p", f"{name}:={value}"]
    procs = [_start("drill_sim_ros.nodes.controller", *args)]
    procs.append(_start("drill_sim_ros.nodes.rig", "-r", "__node:=rig", "--params-file",
                        str(PRESET), "-p", "real_time_factor:=1.0",
                        "-p", "publish_rate_hz:=10.0"))
    now = [0.0]
    topics = {"standpipe_pressure": [], "differential_pressure": []}
    drilling = []

    def sample(msg):
        assert list(msg.name) == ["top_drive", "bit", "block", "bit_axial", "motor"]
        now[0] = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        return msg.position[2], msg.position[3], msg.effort[3], msg.velocity[4]

    def on_diagnostics(msg):
        drilling.extend((now[0], s.message) for s in msg.status if s.name.endswith("drilling"))

    subscribe = [(name, Float64, lambda m, v=values: v.append((now[0], m.data)))
                 for name, values in topics.items()]
    subscribe.append(("/diagnostics", DiagnosticArray, on_diagnostics))
    # speed up once the controller publishes: cmd_speed comes with any hoist mode
    samples = watch(procs, sample, duration, WALL_LIMIT, speed_up=(RTF, "cmd_speed"),
                    subscribe=subscribe, at=at)
    a = np.array(samples)
    return (a[np.argsort(a[:, 0], kind="stable")],
            {k: np.array(v) for k, v in topics.items()}, drilling)


def test_delta_p_loop_tags_bottom_holds_the_setpoint_and_drills_5_m():
    a, topics, _ = run(500.0, {"hoist_mode": "none", "wob_setpoint": 200e3,
                               "rop_limit": 0.05, "delta_p_setpoint": SETPOINT},
                       at=[(ENGAGE, "controller", {"hoist_mode": "autodriller"})])
    t, bit, wob, rotor = a[:, 0], a[:, 2], a[:, 3], a[:, 4]
    assert np.all(wob[t < ENGAGE] == 0.0)
    tag = t[np.argmax(wob > 0.0)]
    assert ENGAGE + 45.0 < tag < ENGAGE + 65.0  # 1 m at the 0.02 m/s cap
    steady = t > tag + 150.0
    dp_t, dp = topics["differential_pressure"].T  # the rig's motor dP
    assert np.max(np.abs(dp[dp_t > tag + 150.0] / SETPOINT - 1.0)) < 0.03
    spp_t, spp = topics["standpipe_pressure"].T  # as the controller measures it
    off = spp[np.argmax(spp_t >= ENGAGE)]
    assert np.max(np.abs((spp[spp_t > tag + 150.0] - off) / SETPOINT - 1.0)) < 0.03
    assert np.all(wob[steady] < 0.9 * 200e3)  # the ΔP loop rules, not WOB
    assert np.all((rotor[steady] > 0.0) & (rotor[steady] < NO_LOAD))
    assert bit[-1] - bit[t >= tag][0] > 5.0


def test_too_much_wob_stalls_the_motor_the_diagnostics_say_so_and_lifting_off_restarts_it():
    # The rig's diagnostics come once per wall second, 20 s of sim time at RTF: the 40 s after
    # 180 s hold at least one whatever their phase.
    a, _, drilling = run(220.0, {"hoist_mode": "autodriller", "wob_setpoint": 250e3,
                                 "rop_limit": 0.1, "block_speed_limit": 0.05},
                         at=[(120.0, "controller", {"wob_setpoint": 0.0})])
    t, wob, rotor = a[:, 0], a[:, 3], a[:, 4]
    stalled = (t > 90.0) & (t < 120.0)
    assert np.all(rotor[stalled] == 0.0)
    assert np.all(wob[stalled] > 150e3)
    assert any("motor stalled" in m for when, m in drilling if 90.0 < when < 120.0)
    recovered = t > 170.0
    assert np.all(rotor[recovered] > 0.9 * NO_LOAD)
    assert np.all(wob[recovered] < 1e3)
    late = [m for when, m in drilling if when > 180.0]
    assert late and not any("motor stalled" in m for m in late)
