"""physics.vector.advance_many: K rigs in one call, each bit-identical to RigModel.run of
the same rig alone, whatever K, its place among them and the step counts of the others."""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.physics import RigConfig, RigModel
from drill_sim_ros.physics.vector import RigBatch, advance_many

BASE = {"friction.bit_radius": 0.108, "friction.static_coefficient": 0.8,
        "friction.coulomb_coefficient": 0.5108, "friction.stribeck_speed": 0.1}


def _models(drive: str, wobs) -> list[RigModel]:
    return [RigModel(RigConfig.from_params({**BASE, "drive.mode": drive, "friction.wob": w,
                                            "drive.speed_setpoint": 40.0 + w * 1e-6}))
            for w in wobs]


@pytest.mark.parametrize("drive", ["ideal_speed", "pi_speed", "torque"])
def test_each_rig_is_its_model_run_alone(drive):
    wobs = [1e5, 6.7e5, 2e6, 4e5, 9e5]
    batch = _models(drive, wobs)
    alone = _models(drive, wobs)
    assert len({m.nsub for m in batch}) > 1  # rigs with different substep counts
    s = RigBatch.of(batch)
    rows = np.zeros((len(batch), 5, 10))
    for _ in range(6):  # 3 s in blocks of 0.5 s, rows every 100 steps
        advance_many(s, 500, 100, rows)
        for k, model in enumerate(alone):
            expected = model.run(500, every=100)
            assert np.array_equal(rows[k], expected)
    for k, model in enumerate(alone):
        inputs = model.kernel_inputs()
        assert np.array_equal(s.x[k], inputs.x)
        assert s.modes[k] == inputs.mode
        assert s.step0[k] == inputs.step == 3000


def test_a_rig_does_not_depend_on_the_width_or_its_neighbours():
    def run(wobs, index):
        models = _models("ideal_speed", wobs)
        s = RigBatch.of(models)
        rows = np.zeros((len(models), 1, 10))
        advance_many(s, 2000, 2000, rows)
        return s.x[index]

    alone = run([6.7e5], 0)
    assert np.array_equal(alone, run([1e5, 6.7e5, 3e6], 1))
    assert np.array_equal(alone, run([6.7e5] * 7, 6))


def test_a_batch_takes_only_rigs_of_its_drive_and_chain():
    batch = RigBatch.like(_models("ideal_speed", [6.7e5])[0], 2)
    with pytest.raises(ValueError, match="drive"):
        batch.load(1, _models("torque", [6.7e5])[0])
    with pytest.raises(ValueError, match="torsional"):
        RigModel(RigConfig.from_params({**BASE, "axial.enabled": True})).kernel_inputs()
