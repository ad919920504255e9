"""In-process test of the ``rig`` node with regenerative cutting (``bit.regenerative``):
``~/reset`` restores the bottom-hole surface the blades cut, so the same lockstep commands
after a reset give the same outputs to the last bit."""

import functools
from pathlib import Path

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from drill_sim_ros import catalogue
from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.physics import AXIAL_COLUMN, Commands, RigConfig, RigModel

from ..lockstep_rig import LockstepRig

PRESET = load_param_file(Path(__file__).parents[3] / "config" / "regenerative_lumped.yaml")
BLOCK_SPEED = 0.01  # m/s (the preset's): the bit, 20 mm off bottom, tags it after 2 s
PERIODS = 400  # 4 s at 100 Hz


class Regenerative(LockstepRig):
    """A lockstep rig on the regenerative preset and a probe of its outputs."""

    def __init__(self):
        super().__init__(PRESET, catalogue.AXIAL_TOPICS, ("cmd_block_speed",))
        self.reset = self.probe.create_client(Trigger, "/rig/reset")

    def run(self, n):
        """Send ``n`` lockstep block-speed commands; the outputs of the n periods they
        advance, one tuple per period (stamp, joint positions, velocities and efforts, then
        every axial topic). The offered state at t = 0 (re-sent until the first command)
        is left out."""
        start = len(self.joints)

        def advanced():
            return sum(1 for m in self.joints[start:] if _stamp(m) > 0)

        for i in range(n):
            self.cmd["cmd_block_speed"].publish(Float64(data=BLOCK_SPEED))
            assert self.spin_until(lambda k=i + 1: advanced() >= k)
        assert self.spin_until(lambda: all(len(v) == len(self.joints)
                                           for v in self.values.values()))
        return [(_stamp(m), *m.position, *m.velocity, *m.effort,
                 *(self.values[t][k] for t in catalogue.AXIAL_TOPICS))
                for k, m in enumerate(self.joints) if k >= start and _stamp(m) > 0]


def _stamp(message: JointState) -> int:
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


@pytest.fixture
def regenerative(node_factory):
    return functools.partial(node_factory, Regenerative)


def test_reset_restores_the_cut_surface_bit_for_bit(regenerative):
    h = regenerative()
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)  # the offered state at t = 0
    assert h.rig.config.values["bit.regenerative"]
    first = h.run(PERIODS)
    surface = h.rig.runtime.model.surface
    on_going = h.run(PERIODS)  # the same commands, continuing without a reset
    assert h.call(h.reset, Trigger.Request()).success
    assert np.all(h.rig.runtime.model.surface == PRESET["well.hole_depth"])  # a flat bottom again
    again = h.run(PERIODS)

    assert len(first) == len(again) == len(on_going) == PERIODS
    assert first == again  # every output of every period, bit for bit

    # The run exercises the surface: the blades cut below the initial bottom, the bit
    # bounces off it and lands on it again, and the surface they left is not flat.
    c = {t: 1 + 3 * 4 + i for i, t in enumerate(catalogue.AXIAL_TOPICS)}  # tuple positions
    hole = np.array([row[c["hole_depth"]] for row in first])
    wob = np.array([row[c["wob"]] for row in first])
    assert hole[-1] > PRESET["well.hole_depth"] + 2e-3 and np.all(np.diff(hole) >= 0.0)
    tag = int(np.argmax(wob > 0.0))  # the first period on bottom
    assert tag > 100 and (wob[:tag] == 0.0).all()
    assert (wob[tag:] == 0.0).any() and (wob[-100:] > 0.0).any()  # it bounces, and cuts again
    assert np.ptp(surface) > 1e-4
    # The check can fail: the same commands without the reset give other outputs.
    for t in ("hole_depth", "wob", "depth_of_cut", "bit_depth"):
        assert [row[c[t]] for row in on_going] != [row[c[t]] for row in first], t

    # And the node steps the model as the model alone does (an offline run, no ROS).
    model = RigModel(RigConfig.from_params({**PRESET, "publish_rate_hz": 100.0}))
    model.command(Commands(block_speed=BLOCK_SPEED))
    rows = model.run(PERIODS * 10, every=10)
    for t in ("hole_depth", "wob", "depth_of_cut"):
        assert [row[c[t]] for row in first] == list(rows[:, AXIAL_COLUMN[t]]), t
