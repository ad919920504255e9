"""The controller's ``measurements``: the surface estimator against closed forms, the topics
each source reads, the settings it refuses, and the Z-torque law on the rig's instruments
offline."""

import math

import pytest

from drill_sim_ros.control import Settings
from drill_sim_ros.control.loop import closed_loop
from drill_sim_ros.control.measurements import SurfaceEstimator, topics_for
from drill_sim_ros.physics import COLUMN, ConfigError, RigConfig


def test_block_speed_is_the_slope_over_the_window_and_rop_needs_the_bit_on_bottom():
    est = SurfaceEstimator(speed_window=1.0, on_bottom_wob=10e3)
    for j in range(1101):  # off bottom, rotating, the block still: the zero over 10 s
        t = j / 100.0
        est.on_message("surface/top_drive_speed", t, 12.0)
        est.on_message("surface/block_position", t, 30.0)
        est.on_message("surface/hook_load", t, 1.0e6 + (100.0 if j % 2 else -100.0))
    assert est.hook_zero.zero == pytest.approx(1.0e6, abs=0.1)
    v = 0.004  # m/s
    t0 = 11.0
    for j in range(300):
        t = t0 + j / 100.0
        est.on_message("surface/block_position", t, 30.0 + v * (t - t0))
    m = est.measurements()
    assert m.block_speed == pytest.approx(v, rel=1e-6)
    assert m.rop == 0.0  # off bottom
    est.on_message("surface/hook_load", t0 + 3.0, 1.0e6 - 20e3)  # 20 kN on the bit
    est.on_message("surface/block_position", t0 + 3.01, 30.0 + v * 3.01)
    m = est.measurements()
    assert m.rop == pytest.approx(v, rel=1e-6) and m.hook_load == 1.0e6 - 20e3
    assert est.received["rop"] == est.received["block_speed"] == 1100 + 300 + 1
    assert math.isnan(m.wob)
    est.on_message("downhole/wob", t0 + 3.2, 6.0e4)
    assert est.measurements().wob == 6.0e4


def test_each_source_reads_its_topics():
    names = ("string_torque", "top_drive_speed", "rop", "block_speed", "hook_load")
    assert topics_for(names, "exact") == {n: n for n in names}
    assert topics_for(names, "surface") == {
        "surface/string_torque": "string_torque", "surface/top_drive_speed": "top_drive_speed",
        "surface/hook_load": "hook_load", "surface/block_position": "block_position"}
    assert topics_for(("motor_torque",), "surface") == {}


def test_surface_has_no_motor_torque():
    with pytest.raises(ConfigError, match="torque_source"):
        Settings.from_values({"measurements": "surface", "torque_source": "motor_torque"})
    with pytest.raises(ConfigError, match="measurements"):
        Settings.from_values({"measurements": "noisy"})


def test_ztorque_on_the_rigs_instruments_removes_stick_slip_offline():
    cfg = RigConfig.from_params({"sensors.enabled": True})
    rows = closed_loop(90.0, {"mode": "ztorque", "measurements": "surface"}, cfg)
    b = rows[rows[:, 0] > 60.0, COLUMN["bit_speed"]]
    assert (b.max() - b.min()) / (2.0 * b.mean()) < 0.1
    constant = closed_loop(60.0, {"mode": "constant", "measurements": "surface"}, cfg)
    b = constant[constant[:, 0] > 30.0, COLUMN["bit_speed"]]
    assert (b.max() - b.min()) / (2.0 * b.mean()) > 1.0  # the sensors alone damp nothing
    with pytest.raises(ValueError, match="sensors"):
        closed_loop(1.0, {"measurements": "surface"}, RigConfig.from_params())
