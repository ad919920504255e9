"""The batch path gives bit-identical metrics to a full RigModel.run + metrics.summarize."""

import math

import numpy as np
import pytest

from drill_sim_ros.physics import COLUMN, RigConfig, RigModel
from drill_sim_ros.physics.batch import case_metrics, steady_state, window_metrics
from drill_sim_ros.physics.metrics import summarize
from drill_sim_ros.simulate import simulate

CASES = [
    {},
    {"drive.speed_setpoint": 20.0, "friction.stribeck_exponent": 2.0},
    {"drive.mode": "pi_speed"},
    {"string.model": "geometry", "string.elements": 3},
    {"friction.bit_radius": 0.1, "friction.wob": 800000.0, "drive.speed_setpoint": 30.0},
]


def _full_run(model: RigModel, duration: float, window: float) -> dict:
    """Every 10 ms row of the whole run, then the last window of them: the plain way."""
    rows = np.vstack([np.array([model.outputs()]),
                      model.run(round(duration * model.config.rate_hz), every=10)])
    size = max(2, round(min(window, duration / 2) * 100.0) + 1)
    return window_metrics(rows[-size:])


def _same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        assert a[key] == b[key] or (math.isnan(a[key]) and math.isnan(b[key])), key


@pytest.mark.parametrize("params", CASES)
@pytest.mark.parametrize("duration,window", [(20.0, 5.0), (12.345, 30.0), (0.05, 1.0)])
def test_rest_bit_identical(params, duration, window):
    cfg = RigConfig.from_params(params)
    _same(case_metrics(cfg, duration, window), _full_run(RigModel(cfg), duration, window))


@pytest.mark.parametrize("params", CASES)
def test_steady_bit_identical(params):
    cfg = RigConfig.from_params(params)
    model = RigModel(cfg)
    angles, speeds = steady_state(cfg, cfg.values["drive.speed_setpoint"])
    model.reset(angles=angles, speeds=speeds)
    _same(case_metrics(cfg, 15.0, 5.0, initial="steady"), _full_run(model, 15.0, 5.0))


def test_same_as_drill_sim_simulate():
    cfg = RigConfig.from_params()
    batch = case_metrics(cfg, 30.0, 10.0)
    plain = simulate(cfg, 30.0, 100.0, window=10.0).summary["metrics"]
    _same({k: batch[k] for k in plain}, plain)


def test_steady_state_is_an_equilibrium():
    """The bit turns with the top drive and nothing accelerates (eq. (6) with dw/dt = 0)."""
    cfg = RigConfig.from_params({"string.model": "geometry", "string.elements": 4})
    model = RigModel(cfg)
    angles, speeds = steady_state(cfg, 50.0)
    model.reset(angles=angles, speeds=speeds)
    out = model.run(1000, every=1000)[-1]
    assert out[COLUMN["bit_speed"]] == pytest.approx(50.0, abs=1e-9)
    # surface torque = friction at 50 rad/s + every ground damper below the top drive
    static, coulomb = cfg.friction.torques()
    friction = coulomb + (static - coulomb) * math.exp(-50.0)
    expected = friction + 50.0 * float(np.sum(cfg.chain.ground_damping[1:]))
    assert out[COLUMN["string_torque"]] == pytest.approx(expected, rel=1e-9)


def test_bistable_paper_case():
    """The paper's case sticks from rest at 50 rad/s but keeps turning from steady rotation."""
    cfg = RigConfig.from_params()
    assert case_metrics(cfg, 60.0, 20.0)["stick_fraction"] > 0.2
    assert case_metrics(cfg, 60.0, 20.0, initial="steady")["stick_slip_index"] < 1e-6


def test_summarize_of_window():
    rows = np.zeros((3, len(COLUMN)))
    rows[:, COLUMN["bit_speed"]] = [0.0, 10.0, 20.0]
    rows[:, COLUMN["top_drive_speed"]] = 10.0
    rows[:, COLUMN["string_torque"]] = [1.0, 2.0, 6.0]
    m = window_metrics(rows)
    assert m["mean_surface_torque_nm"] == 3.0 and m["max_surface_torque_nm"] == 6.0
    c = COLUMN
    plain = summarize(rows[:, c["time"]], rows[:, c["bit_speed"]],
                      rows[:, c["top_drive_speed"]], rows[:, c["stuck"]])
    assert m["stick_slip_index"] == plain["stick_slip_index"] == 1.0
