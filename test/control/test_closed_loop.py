"""Offline closed loop on the paper case: a Controller driving RigModel every 10 steps.

The measured numbers are in the README's results table (``python -m
drill_sim_ros.control.results`` prints them)."""

from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.control import closed_loop
from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.physics import COLUMN, RigConfig
from drill_sim_ros.physics.metrics import summarize

PAPER = Path(__file__).resolve().parents[2] / "config" / "paper_table1.yaml"


@pytest.fixture(scope="module")
def paper():
    return RigConfig.from_params(load_param_file(str(PAPER)))


def last(rows, seconds=30.0):
    t = rows[:, COLUMN["time"]]
    sel = t > t[-1] - seconds
    return summarize(t[sel], rows[sel, COLUMN["bit_speed"]], rows[sel, COLUMN["top_drive_speed"]],
                     rows[sel, COLUMN["stuck"]])


def test_constant_gives_full_stick_slip(paper):
    s = last(closed_loop(90.0, {"mode": "constant", "setpoint": 50.0}, paper))
    assert s["stick_slip_index"] > 1.0
    assert s["stick_fraction"] > 0.1
    assert s["peak_bit_speed_rad_s"] > 100.0


def test_ztorque_removes_stick_slip(paper):
    s = last(closed_loop(90.0, {"mode": "ztorque", "impedance": 409.4}, paper))
    assert s["stick_slip_index"] < 0.05
    assert s["stick_fraction"] == 0.0
    assert s["mean_bit_speed_rad_s"] == pytest.approx(50.0, abs=0.5)


def test_softtorque_removes_stick_slip(paper):
    s = last(closed_loop(90.0, {"mode": "softtorque"}, paper))
    assert s["stick_slip_index"] < 0.05
    assert s["stick_fraction"] == 0.0


@pytest.mark.parametrize("law", ["ztorque", "softtorque"])
def test_switch_in_mid_stick_slip_cures_it(paper, law):
    rows = closed_loop(120.0, {"mode": "constant"}, paper, schedule=[(60.0, {"mode": law})])
    t = rows[:, COLUMN["time"]]
    before = rows[(t > 30.0) & (t <= 60.0)]
    assert before[:, COLUMN["stuck"]].max() == 1.0
    cmd = rows[:, -1]
    k = int(np.searchsorted(t, 60.0))
    assert abs(cmd[k] - cmd[k - 1]) < 1.0  # bumpless switch
    s = last(rows)
    assert s["stick_slip_index"] < 0.05 and s["stick_fraction"] == 0.0


def test_profile_ramps_to_50(paper):
    settings = {"mode": "profile", "profile.times": [0.0, 30.0], "profile.speeds": [0.0, 50.0],
                "max_acceleration": 10.0}
    rows = closed_loop(40.0, settings, paper)
    t, cmd = rows[:, COLUMN["time"]], rows[:, -1]
    assert np.all(np.diff(cmd) >= -1e-12)  # monotone start-up
    slope = np.diff(cmd) / np.diff(t)
    assert slope.max() <= 50.0 / 30.0 + 1e-6
    assert cmd[np.searchsorted(t, 15.0)] == pytest.approx(25.0, abs=0.1)
    assert cmd[-1] == 50.0
    assert rows[-1, COLUMN["top_drive_speed"]] == 50.0


def test_profile_with_ztorque_damping_starts_up_smoothly(paper):
    settings = {"mode": "profile", "profile.damping": "ztorque"}
    s = last(closed_loop(90.0, settings, paper))
    assert s["stick_slip_index"] < 0.05 and s["stick_fraction"] == 0.0
