"""The rig's instruments over topics (``sensors.enabled``, lockstep): the readings a lockstep rig
publishes are those ``drill-sim simulate`` records, bit for bit; and the Z-torque law and
the auto-driller do their jobs on ``measurements: surface`` with the default sensors."""

import functools
import struct
from pathlib import Path

import numpy as np
import pytest
from std_msgs.msg import Float64

from drill_sim_ros.bag.reader import BagReader
from drill_sim_ros.control import Controller, Settings
from drill_sim_ros.control.measurements import SurfaceEstimator
from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.physics import RigConfig, RigModel
from drill_sim_ros.physics.instruments import Instruments
from drill_sim_ros.simulate import OutputBag, simulate

from ..lockstep_rig import QOS, LockstepRig

CONFIG = Path(__file__).resolve().parents[3] / "config"
VIEW = {"sensors.enabled": True, "sensors.seed": 5, "telemetry.bit_rate": 6.0}


class SensorRig(LockstepRig):
    """A lockstep rig with its instruments on; every reading goes to ``values`` and, stamped with
    the period it came with, to ``estimator`` (the controller's surface measurements)."""

    def __init__(self, preset, commands, **changes):
        topics = _settings(preset, changes).sensors.topics()
        super().__init__(preset, (), commands, **changes)
        self.estimator = SurfaceEstimator()
        self.values = {t: [] for t in topics}
        self.now = 0.0
        for topic in topics:
            self.probe.create_subscription(
                Float64, f"/{topic}", lambda m, t=topic: self._take(t, m.data), QOS)
        self.taken = 0

    def _take(self, topic, value):
        self.taken += 1
        self.values[topic].append(value)
        self.estimator.on_message(topic, self.now, value)

    def connected(self):
        return super().connected() and all(self.rig.count_subscribers(f"/{t}") > 0
                                           for t in self.values)

    def period(self, cmd, t):
        """Send one period's commands (topic -> value) and wait for its outputs."""
        start = len(self.joints)
        self.now = t  # the time of the readings this period brings
        for topic, value in cmd.items():
            self.cmd[topic].publish(Float64(data=float(value)))
        assert self.spin_until(lambda: len(self.joints) > start)
        # A single-threaded executor takes one message per callback: take the period's
        # other readings before the controller reads them.
        idle = 0
        while idle < 2:
            taken = self.taken
            self.executor.spin_once(timeout_sec=0.0)
            idle = idle + 1 if self.taken == taken else 0


def _settings(preset, changes):
    from drill_sim_ros.rig_parameters import RigSettings

    values = {**preset, "lockstep": True, "publish_rate_hz": 100.0, **changes}
    return RigSettings.from_params(values).config


@pytest.fixture
def sensor_rig(node_factory):
    return functools.partial(node_factory, SensorRig)


def _float(data):
    return struct.unpack("<d", bytes(data[4:12]))[0]


def test_lockstep_readings_are_the_simulate_bag_bit_for_bit(sensor_rig, tmp_path):
    h = sensor_rig({}, ("cmd_speed",), **VIEW)
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    duration, n = 20.0, 2000
    for k in range(n):
        h.period({"cmd_speed": 50.0}, (k + 1) / 100.0)
    h.spin_for(0.3)
    cfg = RigConfig.from_params({**VIEW, "publish_rate_hz": 100.0})
    bag = OutputBag(tmp_path / "bag", instruments=cfg.sensors.topics())
    simulate(cfg, duration, 100.0, bag=bag)
    bag.close()
    recorded = {t: [] for t in h.values}
    for msg in BagReader(tmp_path / "bag").messages([f"/{t}" for t in h.values],
                                                    start_ns=1):
        recorded[msg.topic[1:]].append(_float(msg.data))
    assert recorded["downhole/frame_age"]  # frames arrived
    assert recorded["surface/string_torque"]
    for topic, values in recorded.items():
        # the readings at t = 0 go out while the rig starts, before the probe listens
        got = h.values[topic]
        assert len(got) - len(values) in (0, 1), topic
        assert got[len(got) - len(values):] == values, topic  # == on floats


@pytest.mark.slow
def test_ztorque_on_surface_measurements_over_topics(sensor_rig):
    h = sensor_rig({}, ("cmd_speed",), **{"sensors.enabled": True})
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    first = 0
    while not h.estimator.received["top_drive_speed"]:  # as the node, wait for a reading
        first += 1
        h.period({"cmd_speed": 50.0}, first / 100.0)
    ctl = Controller(Settings.from_values({"mode": "ztorque", "measurements": "surface"}))
    for k in range(first, 9000):  # to 90 s at 100 Hz
        t = k / 100.0
        h.period({"cmd_speed": ctl.update(t, h.estimator.measurements())}, t + 0.01)
    speed = np.array([(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.velocity[1])
                      for m in h.joints])
    b = speed[speed[:, 0] > 60.0, 1]
    assert len(b) > 2900
    assert (b.max() - b.min()) / (2.0 * b.mean()) < 0.1


@pytest.mark.slow
def test_autodriller_holds_wob_on_surface_measurements_over_topics(sensor_rig):
    preset = load_param_file(CONFIG / "drilling_vertical.yaml")
    changes = {"sensors.enabled": True, "publish_rate_hz": 10.0, "well.bit_off_bottom": 0.3}
    h = sensor_rig(preset, ("cmd_speed", "cmd_block_speed"), **changes)
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    first = 0
    while not h.estimator.received["top_drive_speed"]:  # as the node, wait for a reading
        first += 1
        h.period({"cmd_speed": 12.0}, first / 10.0)
    setpoint = 60e3
    ctl = Controller(Settings.from_values({
        "mode": "constant", "setpoint": 12.0, "hoist_mode": "autodriller",
        "wob_setpoint": setpoint, "wob_source": "hook_load", "measurements": "surface",
        "control_rate_hz": 10.0}))
    for k in range(first, 2600):  # to 260 s at 10 Hz; one command message per period
        t = k / 10.0
        m = h.estimator.measurements()
        if h.estimator.received["block_speed"]:
            cmd = {"cmd_block_speed": ctl.update_hoist(t, m)}
        else:
            cmd = {"cmd_speed": ctl.update(t, m)}  # constant 12 rad/s
        h.period(cmd, t + 0.1)
    wob = np.array([(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.effort[3])
                    for m in h.joints])
    tag = wob[np.argmax(wob[:, 1] > 0.0), 0]
    assert tag < 60.0
    steady = wob[wob[:, 0] > tag + 150.0, 1]
    assert len(steady) > 300
    assert np.max(np.abs(steady / setpoint - 1.0)) < 0.05
    assert h.joints[-1].position[3] - h.joints[0].position[3] > 1.0  # it drills


def test_reset_restarts_the_instruments_with_new_parameters(sensor_rig):
    from rclpy.parameter import Parameter
    from std_srvs.srv import Trigger

    h = sensor_rig({}, ("cmd_speed",), **VIEW)
    reset = h.probe.create_client(Trigger, "/rig/reset")
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    for k in range(30):
        h.period({"cmd_speed": 50.0}, (k + 1) / 100.0)
    assert h.rig.set_parameters([Parameter("sensors.seed", value=9)])[0].successful
    assert h.call(reset, Trigger.Request()).success
    h.spin_for(0.2)
    h.values = {t: [] for t in h.values}
    for k in range(100):
        h.period({"cmd_speed": 50.0}, (k + 1) / 100.0)
    h.spin_for(0.3)
    cfg = RigConfig.from_params({**VIEW, "sensors.seed": 9})
    model = RigModel(cfg)
    instruments = Instruments(cfg)
    instruments.start(model.outputs())
    instruments.run(model, 1000, 10)
    want = [v for t, topic, v in instruments.take() if topic == "surface/string_torque" and t > 0]
    got = h.values["surface/string_torque"]
    assert got[len(got) - len(want):] == want and len(got) - len(want) in (0, 1)
