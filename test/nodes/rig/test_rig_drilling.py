"""In-process tests of the ``rig`` node with axial dynamics: drilling topics, the prismatic
joints, ``cmd_block_speed`` and the rejection of ``cmd_wob`` (lockstep, so every assert is on
sim time, none on wall time)."""

import functools
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Float64

from drill_sim_ros import catalogue
from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.physics import AXIAL_COLUMN, Commands, RigConfig, RigModel

from ..lockstep_rig import QOS, LockstepRig

PRESET = load_param_file(Path(__file__).parents[3] / "config" / "drilling_vertical.yaml")


class Drilling(LockstepRig):
    """A lockstep rig on the vertical-well preset and a probe of its drilling topics."""

    def __init__(self, **changes):
        super().__init__(PRESET, catalogue.AXIAL_TOPICS,
                         ("cmd_speed", "cmd_wob", "cmd_block_speed"), **changes)
        self.diags = []
        self.probe.create_subscription(DiagnosticArray, "/diagnostics", self.diags.append, QOS)


@pytest.fixture
def drilling(node_factory):
    return functools.partial(node_factory, Drilling)


def test_drilling_topics_follow_the_model_in_lockstep(drilling):
    h = drilling()
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)  # the offered state at t = 0
    h.joints.clear()
    for v in h.values.values():
        v.clear()
    got = h.steps("cmd_block_speed", 0.2, 100)  # 1 s lowering at 0.2 m/s
    model = RigModel(RigConfig.from_params({**PRESET, "publish_rate_hz": 100.0}))
    model.command(Commands(block_speed=0.2))
    rows = model.run(1000, every=10)
    assert len(got) == 100
    js = got[-1]
    assert list(js.name) == ["top_drive", "bit", "block", "bit_axial"]
    c = AXIAL_COLUMN
    assert list(js.position) == [rows[-1, c[f]] for f in ("top_drive_angle", "bit_angle",
                                                            "block_position", "bit_depth")]
    assert list(js.effort)[2:] == [rows[-1, c["hook_load"]], rows[-1, c["wob"]]]
    for topic, field in catalogue.AXIAL_TOPICS.items():
        assert np.array_equal(h.values[topic][-100:], rows[:, c[field]]), topic
    assert h.values["block_position"][-1] == pytest.approx(0.2, rel=1e-12)


def test_cmd_wob_is_rejected_naming_cmd_block_speed(drilling):
    h = drilling()
    assert h.spin_until(h.connected)
    h.cmd["cmd_wob"].publish(Float64(data=5e4))
    h.cmd["cmd_block_speed"].publish(Float64(data=5.0))  # beyond hoist.max_block_speed
    assert h.spin_until(lambda: h.rig.runtime.rejects.total >= 2)
    assert h.rig.runtime.rejects.counts == {"cmd_wob": 1, "cmd_block_speed": 1}
    assert h.rig.runtime.model.block_speed_command == 0.0
    assert "cmd_block_speed" in h.rig.diagnostics_values()["last_rejection"] or \
        "hoist.max_block_speed" in h.rig.diagnostics_values()["last_rejection"]


def test_drilling_diagnostics_and_initial_hook_load(drilling):
    h = drilling()
    assert h.spin_until(h.connected)
    h.rig._publish_diagnostics()
    assert h.spin_until(lambda: h.diags)
    status = {s.name: s for s in h.diags[-1].status}["/rig: drilling"]
    values = dict((kv.key, kv.value) for kv in status.values)
    assert status.message == "off bottom, bit 1.00 m above bottom"
    weight = h.rig.config.axial.buoyed_weight
    assert float(values["hook_load_n"]) == pytest.approx(weight, rel=1e-9)
    assert float(values["on_bottom"]) == 0.0
