"""The rig's instruments through the standard simulator interface: steps taken with StepSimulation,
in odd numbers, give the readings of a continuous offline run, bit for bit."""

import os
import subprocess
import sys

import pytest

from ...needs_interfaces import ROOT, require_simulation_interfaces

require_simulation_interfaces()

from simulation_interfaces.msg import Result, SimulationState  # noqa: E402

from drill_sim_ros.physics import RigConfig, RigModel  # noqa: E402
from drill_sim_ros.physics.instruments import Instruments  # noqa: E402

from .sim_client import SimClient  # noqa: E402

pytestmark = pytest.mark.slow
VIEW = {"sensors.enabled": True, "sensors.seed": 4}


def test_stepped_readings_are_the_offline_ones(tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    args = [sys.executable, "-m", "drill_sim_ros.nodes.rig", "--ros-args"]
    for name, value in VIEW.items():
        args += ["-p", f"{name}:={str(value).lower()}"]
    log = tmp_path / "rig.log"
    with log.open("w") as out:
        proc = subprocess.Popen(args, env=env, stdout=out, stderr=subprocess.STDOUT,
                                cwd=tmp_path)
    c = SimClient("rig", floats=("surface/string_torque",))
    try:
        assert c.ready(240.0), log.read_text()
        assert c.set_state(SimulationState.STATE_STOPPED).result == Result.OK
        c.settle()
        c.floats.clear()
        for n in [7] * 100 + [300]:  # 1,000 steps off the 10-step publish grid
            assert c.step(n).result == Result.OK
        assert c.spin_until(lambda: c.clock[-1:] == [1_000_000_000])
        c.settle()
    finally:
        c.close()
        proc.terminate()
        proc.wait(timeout=30)
    cfg = RigConfig.from_params(VIEW)
    model = RigModel(cfg)
    instruments = Instruments(cfg)
    instruments.start(model.outputs())
    instruments.run(model, 1000, 10)
    want = [v for t, topic, v in instruments.take() if topic == "surface/string_torque" and t > 0]
    got = c.floats["surface/string_torque"]
    assert len(got) - len(want) in (0, 1)  # the reading at t = 0 of the stop's reset
    assert got[len(got) - len(want):] == want  # == on floats
