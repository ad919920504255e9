"""The auto-driller's fourth loop, on the differential pressure of a mud motor, against the
drilling plant of test_autodriller.py with a standpipe pressure written here:
SPP = P_OFF + C_P·T_bit, T_bit = MU_T·WOB (the motor's dP = 2 pi T/(eta D) on top of the
off-bottom losses)."""

import math

import pytest

from drill_sim_ros.control import Controller, Measurements, Settings

from .test_autodriller import DT, MU_T, Plant, between, run

P_OFF = 1.8e7  # Pa, off-bottom standpipe pressure
C_P = 415.0  # Pa per N·m


class MotorPlant(Plant):
    def measure(self):
        m = super().measure()
        return Measurements(**{**m.__dict__, "standpipe_pressure": P_OFF + C_P * MU_T * m.wob})


def test_off_by_default_needs_no_pressure_and_changes_nothing():
    plain = run(300.0)
    with_pressure = run(300.0, plant=MotorPlant())
    assert [r[1] for r in plain] == [r[1] for r in with_pressure]
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller"}))
    assert ctl.hoist.active() == ("wob", "rop", "torque")


@pytest.mark.parametrize("key", ["delta_p_setpoint", "delta_p_limit"])
def test_the_loop_holds_its_differential_pressure(key):
    target = 2.5e6  # Pa: a WOB of 2.5e6/(C_P MU_T) = 60 kN, below the 100 kN setpoint
    rows = run(400.0, {key: target}, plant=MotorPlant())
    steady = between(rows, 250.0)
    assert all(r[5] == "delta_p" for r in steady)
    assert all(abs(C_P * MU_T * r[2] - target) < 0.02 * target for r in steady)


def test_the_smaller_of_setpoint_and_limit_rules():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller",
                                           "delta_p_setpoint": 3.0e6,
                                           "delta_p_limit": 2.0e6}))
    assert ctl.hoist.delta_p_target() == 2.0e6
    ctl.configure(Settings.from_values({"delta_p_limit": 0.0}, base=ctl.settings))
    assert ctl.hoist.delta_p_target() == 3.0e6


def test_differential_pressure_counts_from_the_off_bottom_pressure():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller",
                                           "delta_p_setpoint": 2.0e6}))
    m = Measurements(wob=0.0, rop=0.0, string_torque=4.0e3, block_speed=0.0,
                     standpipe_pressure=P_OFF)
    ctl.update_hoist(0.0, m)
    assert ctl.hoist.off_bottom_pressure == P_OFF
    assert ctl.hoist.measured_delta_p(Measurements(standpipe_pressure=P_OFF + 1e6)) == 1e6
    # the driller re-zeroes off bottom (a higher flow: a higher off-bottom pressure)
    ctl.hoist.zero_off_bottom(Measurements(standpipe_pressure=P_OFF + 3e5, hook_load=1.1e6))
    assert ctl.hoist.off_bottom_pressure == P_OFF + 3e5
    assert ctl.hoist.hook_zero.zeroing  # the hook load's zero is taken again, over time
    assert ctl.hoist.measured_delta_p(Measurements(standpipe_pressure=P_OFF + 1e6)) == 7e5
    with pytest.raises(ValueError, match="standpipe_pressure"):
        ctl.hoist.zero_off_bottom(Measurements(wob=1.0))


def test_a_set_loop_without_pressure_brings_the_block_to_rest():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller",
                                           "delta_p_setpoint": 2.0e6}))
    m = Measurements(wob=0.0, rop=0.0, string_torque=4.0e3, block_speed=0.01)
    assert ctl.update_hoist(0.0, m) == 0.01
    assert ctl.update_hoist(2.0, m) == 0.0 and ctl.hoist.limiting is None


def test_switching_the_loop_on_is_bumpless():
    plant = MotorPlant()
    rows = run(600.0, schedule=[(300.0, {"delta_p_setpoint": 5.0e6}),
                                (400.0, {"delta_p_setpoint": 3.6e6})], plant=plant)
    # switched on above the 4.15 MPa in force: the WOB loop keeps the block speed unchanged
    k = next(i for i, r in enumerate(rows) if r[0] >= 300.0)
    assert abs(rows[k][1] - rows[k - 1][1]) < 1e-9
    assert all(r[5] == "wob" for r in between(rows, 300.0, 400.0))
    assert rows[-1][5] == "delta_p"
    assert rows[-1][2] == pytest.approx(3.6e6 / (C_P * MU_T), rel=0.02)


@pytest.mark.parametrize("values,word", [
    ({"delta_p_setpoint": -1.0}, "delta_p_setpoint"),
    ({"delta_p_limit": math.inf}, "finite"),
    ({"autodriller.delta_p_kp": 0.0}, "autodriller.delta_p_kp"),
    ({"autodriller.filter_time": -1.0}, "autodriller.filter_time"),
])
def test_bad_values_are_refused_in_one_line(values, word):
    with pytest.raises(ValueError, match=word) as info:
        Settings.from_values(values)
    assert "\n" not in str(info.value)


def test_filter_time_zero_passes_the_measurement_through():
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller",
                                           "autodriller.filter_time": 0.0}))
    m = Measurements(wob=5.0e4, rop=1e-3, string_torque=4.0e3, block_speed=0.0)
    ctl.update_hoist(0.0, m)
    ctl.update_hoist(DT, Measurements(**{**m.__dict__, "wob": 6.0e4}))
    assert ctl.hoist.filtered["wob"] == 6.0e4
    ctl = Controller(Settings.from_values({"hoist_mode": "autodriller"}))  # tau_f 1.25 s
    ctl.update_hoist(0.0, m)
    ctl.update_hoist(0.5, Measurements(**{**m.__dict__, "wob": 6.0e4}))
    assert ctl.hoist.filtered["wob"] == pytest.approx(5.0e4 + 1.0e4 * (1 - math.exp(-0.4)))
