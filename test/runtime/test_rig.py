"""drill_sim_ros.runtime.Rig without ROS: stepping, pause, the three resets, commands and
their rejection log, parameter changes, the pacing thread."""

from __future__ import annotations

import logging
import time

import numpy as np
import pytest

from drill_sim_ros.physics import COLUMN, Commands, RigConfig, RigModel
from drill_sim_ros.rig_parameters import RigSettings
from drill_sim_ros.runtime import Rig, StaleError

LOCKSTEP = {"lockstep": True, "publish_rate_hz": 100.0}


class Outputs:
    """What a rig publishes: the rows and the instruments' readings."""

    def __init__(self) -> None:
        self.rows: list[list[float]] = []
        self.readings: list = []

    def __call__(self, row, readings) -> None:
        self.rows.append(list(row))
        self.readings += readings


def _rig(params=None, **kwargs) -> tuple[Rig, Outputs]:
    rig = Rig(RigSettings.from_params({**LOCKSTEP, **(params or {})}), **kwargs)
    out = Outputs()
    rig.start(out)
    return rig, out


def test_run_is_the_model_run_and_step_periods_publishes_each_period():
    config = RigConfig.from_params()
    rig, alone = Rig(config), RigModel(config)
    rows = rig.run(250, every=10)
    assert np.array_equal(rows, alone.run(250, every=10))
    assert rig.step_count == 250 and rig.time == alone.time
    assert rig.outputs() == rows[-1].tolist()
    published, out = _rig()
    assert len(out.rows) == 1 and out.rows[0][COLUMN["time"]] == 0.0  # start publishes t = 0
    published.step_periods(3)
    assert [row[COLUMN["time"]] for row in out.rows[1:]] == pytest.approx([0.01, 0.02, 0.03])
    assert published.step_count == 30 and published.published == 4


def test_a_command_advances_one_period_in_lockstep_unless_paused():
    rig, out = _rig()
    rig.command("cmd_speed", Commands(speed_setpoint=20.0))
    assert rig.step_count == 10 and rig.model.speed_setpoint == 20.0
    assert rig.pause(True).startswith("paused at t = 0.010000")
    rig.command("cmd_speed", Commands(speed_setpoint=30.0))
    assert rig.step_count == 10 and rig.model.speed_setpoint == 30.0
    rig.pause(False)  # the held command's period
    assert rig.step_count == 20 and len(out.rows) == 3


def test_a_rejected_command_is_logged_once_with_its_parameter_then_counted(caplog):
    rig, _ = _rig()
    with caplog.at_level(logging.WARNING, logger="drill_sim_ros.rig"):
        for _ in range(100):
            rig.command("cmd_speed", Commands(speed_setpoint=1000.0))
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 1, lines
    assert "change the rig parameter drive.max_speed" in lines[0] and "cmd_speed" in lines[0]
    assert rig.rejects.counts["cmd_speed"] == 100
    assert rig.model.speed_setpoint == RigConfig.from_params().values["drive.speed_setpoint"]


def test_further_rejections_are_logged_as_a_count(caplog, monkeypatch):
    import drill_sim_ros.runtime.rig as rig_module

    rig, _ = _rig()
    monkeypatch.setattr(rig_module, "REJECTION_SUMMARY_S", 0.0)
    with caplog.at_level(logging.WARNING, logger="drill_sim_ros.rig"):
        rig.command("cmd_torque", Commands(torque=1e12))
        rig.command("cmd_torque", Commands(torque=1e12))
    first, second = (r.getMessage() for r in caplog.records)
    assert "drive.torque_limit" in first
    assert second.startswith("rejected cmd_torque 1 more times") and "(2 in all)" in second


def test_reset_time_keeps_the_state_and_reset_state_keeps_the_time():
    rig, out = _rig({"lockstep": False, "real_time_factor": 1.0})
    try:
        rig.pause(True)
        done, rows = rig.step_paused(500, rig.step_count, until=time.monotonic() + 5.0,
                                     budget_s=5.0, more=lambda rows: True)
        assert done == 500 and rows == 50
        state = rig.model.state
        assert rig.reset_time().success and rig.step_count == 0
        assert np.array_equal(rig.model.state, state)
        rig.step_paused(200, 0, until=time.monotonic() + 5.0, budget_s=5.0,
                        more=lambda rows: True)
        assert rig.reset_state().success and rig.step_count == 200
        assert np.array_equal(rig.model.state, RigModel(rig.config).state)
        assert out.rows[-1][COLUMN["time"]] == pytest.approx(0.2)
        with pytest.raises(StaleError):
            rig.step_paused(10, 123, until=time.monotonic() + 1.0, budget_s=1.0,
                            more=lambda rows: True)
    finally:
        rig.stop()


def test_a_structural_change_waits_for_the_reset_and_the_reset_applies_it():
    rig, out = _rig()
    assert rig.check_updates({"drive.mode": "pi_speed"}) == ""
    rig.apply_updates()
    assert rig.config.drive.mode == "ideal_speed" and rig.pending.config.drive.mode == "pi_speed"
    rig.step_periods(2)
    answer = rig.reset()
    deadline = time.monotonic() + 60.0
    while rig.preparing and time.monotonic() < deadline:
        time.sleep(0.05)
    assert answer.success
    assert rig.config.drive.mode == "pi_speed" and rig.step_count == 0
    assert out.rows[-1][COLUMN["time"]] == 0.0
    assert rig.check_updates({"rate_hz": -1.0}).startswith("rate_hz")


def test_the_pacing_thread_steps_as_fast_as_possible_and_stops():
    rig, out = _rig({"lockstep": False, "real_time_factor": 0.0})
    try:
        deadline = time.monotonic() + 30.0
        while rig.step_count < 1000 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert rig.step_count >= 1000
    finally:
        rig.stop()
    steps = rig.step_count
    time.sleep(0.05)
    assert rig.step_count == steps
    d = rig.diagnostics_values()
    assert d["mode"] == "as_fast_as_possible" and d["published"] == rig.published
    assert len(out.rows) == rig.published > 100
