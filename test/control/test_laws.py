"""Unit tests of the control laws and the controller logic (no ROS, no rig)."""

import math

import pytest

from drill_sim_ros.control import (
    Controller,
    HighPass,
    Measurements,
    RampLimiter,
    Settings,
    SoftTorque,
    SpeedProfile,
    TorqueEstimator,
    ZTorque,
)


def m(tau=0.0, w=50.0, motor=math.nan):
    return Measurements(string_torque=tau, top_drive_speed=w, motor_torque=motor)


def test_highpass_step_decays_with_time_constant():
    hp = HighPass(5.0)
    hp.reset(0.0)
    y0 = hp.update(1.0, 0.01)
    assert y0 == pytest.approx(1.0, rel=1e-2)
    for _ in range(499):  # 5 s more
        y = hp.update(1.0, 0.01)
    assert y == pytest.approx(math.exp(-1.0), rel=1e-2)


def test_highpass_reset_under_steady_input_is_silent():
    hp = HighPass(5.0)
    hp.reset(37000.0)
    assert hp.update(37000.0, 0.01) == 0.0


def test_profile_interpolates_and_holds():
    p = SpeedProfile([0.0, 10.0, 20.0], [0.0, 20.0, 50.0])
    assert p(-1.0) == 0.0
    assert p(5.0) == pytest.approx(10.0)
    assert p(15.0) == pytest.approx(35.0)
    assert p(100.0) == 50.0
    assert p.duration == 20.0


@pytest.mark.parametrize("times,speeds,word", [
    ([], [], "length"), ([0.0, 1.0], [1.0], "length"), ([0.0, 0.0], [1.0, 2.0], "increase"),
    ([-1.0], [1.0], ">= 0"), ([0.0, math.nan], [1.0, 2.0], "finite"),
])
def test_profile_rejects(times, speeds, word):
    with pytest.raises(ValueError, match=word):
        SpeedProfile(times, speeds)


def test_ztorque_subtracts_highpassed_torque_over_impedance():
    law = ZTorque(setpoint=50.0, impedance=400.0, gain=1.0, highpass_time_constant=5.0)
    law.reset(0.0, m(tau=37000.0), 50.0)
    assert law.update(0.01, m(tau=37000.0)) == 50.0  # steady torque: no correction
    w = law.update(0.02, m(tau=37000.0 + 4000.0))  # a torque rise slows the top drive
    assert w == pytest.approx(50.0 - 4000.0 / 400.0, rel=1e-2)


def test_ztorque_without_torque_holds_setpoint():
    law = ZTorque(setpoint=42.0)
    law.reset(0.0, Measurements(), 0.0)
    assert law.update(0.01, Measurements()) == 42.0


def test_softtorque_is_bumpless_and_yields_to_torque():
    law = SoftTorque(setpoint=50.0, kp=1637.6, frequency=0.168, inertia=2900.0)
    law.reset(0.0, m(tau=38000.0), 50.0)
    assert law.update(0.01, m(tau=38000.0)) == pytest.approx(50.0)
    assert law.update(0.02, m(tau=48000.0)) < 50.0
    assert law.ki == pytest.approx((2 * math.pi * 0.168) ** 2 * 2900.0)


def test_torque_estimator_motor_source_subtracts_inertial_torque():
    est = TorqueEstimator("motor_torque", inertia=2900.0)
    assert est.estimate(0.0, m(w=50.0, motor=1000.0)) == 1000.0
    assert est.estimate(0.01, m(w=50.1, motor=1000.0)) == pytest.approx(1000.0 - 2900.0 * 10)
    with pytest.raises(ValueError):
        TorqueEstimator("bogus")


def test_ramp_limiter():
    r = RampLimiter(10.0, 0.0)
    assert r.update(50.0, 0.5) == pytest.approx(5.0)
    assert r.update(0.0, 10.0) == 0.0


@pytest.mark.parametrize("values,word", [
    ({"mode": "turbo"}, "mode"),
    ({"impedance": -1.0}, "impedance"),
    ({"impedance": math.inf}, "finite"),
    ({"ztorque.gain": "x"}, "number"),
    ({"setpoint": 150.0}, "max_speed"),
    ({"min_speed": 60.0}, "min_speed"),
    ({"profile.times": [0.0, 10.0, 5.0], "profile.speeds": [0.0, 1.0, 2.0]}, "increase"),
    ({"profile.speeds": [0.0, "fast"]}, "list of numbers"),
    ({"nope": 1.0}, "unknown"),
    ({"softtorque.frequency": 0.0}, "softtorque.frequency"),
])
def test_settings_reject_with_reason(values, word):
    with pytest.raises(ValueError, match=word):
        Settings.from_values(values)


def test_settings_defaults_are_valid_and_documented():
    s = Settings.from_values()
    assert s["mode"] == "constant" and s["impedance"] == 409.4
    assert s["control_rate_hz"] == 100.0


def test_controller_ramps_from_measured_speed_and_clips():
    ctl = Controller(Settings.from_values({"setpoint": 50.0, "max_acceleration": 10.0}))
    assert ctl.update(0.0, m(w=0.0)) == 0.0
    assert ctl.update(1.0, m(w=0.0)) == pytest.approx(10.0)
    assert ctl.update(10.0, m(w=10.0)) == 50.0
    ctl.configure(Settings.from_values({"max_speed": 40.0, "setpoint": 40.0},
                                       base=ctl.settings))
    assert ctl.update(20.0, m()) == 40.0


def test_controller_mode_switch_is_bumpless():
    ctl = Controller(Settings.from_values({"setpoint": 50.0}))
    ctl.update(0.0, m(w=50.0, tau=20000.0))
    ctl.configure(Settings.from_values({"mode": "ztorque"}, base=ctl.settings))
    assert ctl.mode == "ztorque"
    assert ctl.update(0.01, m(tau=55000.0)) == 50.0  # the filter starts at this torque
    assert ctl.update(0.02, m(tau=56000.0)) < 50.0
    ctl.configure(Settings.from_values({"mode": "softtorque"}, base=ctl.settings))
    w = ctl.update(0.03, m(tau=56000.0))
    assert abs(w - ctl.command) < 1e-12 and 45.0 < w <= 50.0


def test_controller_restarts_when_time_goes_back():
    ctl = Controller(Settings.from_values({"mode": "profile"}))
    ctl.update(100.0, m(w=0.0))
    ctl.update(100.5, m(w=0.0))
    assert ctl.update(1.0, m(w=0.0)) == 0.0  # restarted from the measured speed
