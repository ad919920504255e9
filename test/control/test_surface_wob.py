"""The surface WOB's zero (drill_sim_ros.surface_wob): the driller's conditions one by one,
a request, and the surface WOB on the drilling presets, with and without the hook load's
noise, against the exact hook load's WOB and the bit's exact WOB."""

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from drill_sim_ros.control import closed_loop
from drill_sim_ros.control.measurements import SurfaceEstimator
from drill_sim_ros.control.tuning import load_rig_config
from drill_sim_ros.physics import HYDRAULIC_COLUMN as C
from drill_sim_ros.surface_wob import BLOCK_TOLERANCE, MIN_SPEED, ZERO_TIME, SurfaceWob

ROOT = Path(__file__).resolve().parents[2]
STEADY = {"off_bottom": True, "speed": 12.0, "block_speed": 0.0, "flow": 0.03}


def feed(w, t0, seconds, hook_load=1.0e6, rate=10.0, **conditions):
    """Samples at ``rate`` Hz for ``seconds`` s from ``t0``; the time after them."""
    n = round(seconds * rate)
    for k in range(n):
        w.sample(t0 + k / rate, hook_load, **{**STEADY, **conditions})
    return t0 + n / rate


def test_the_zero_is_the_mean_over_the_zero_time_and_unknown_before():
    w = SurfaceWob()
    for k in range(round(ZERO_TIME * 10)):
        w.sample(k / 10.0, 1.0e6 + (500.0 if k % 2 else -500.0), **STEADY)
        assert math.isnan(w.wob(9.0e5)) and w.zeroing
    w.sample(ZERO_TIME, 1.0e6 - 500.0, **STEADY)
    assert not w.zeroing
    assert w.zero == pytest.approx(1.0e6 - 500.0 / (10 * ZERO_TIME + 1), rel=1e-12)
    feed(w, 20.0, 20.0, hook_load=5.0e5)  # no request: the zero stays
    assert w.wob(9.4e5) == pytest.approx(w.zero - 9.4e5)


@pytest.mark.parametrize("broken", [
    {"off_bottom": False}, {"speed": 0.5 * MIN_SPEED}, {"speed": math.nan},
    {"block_speed": 2.0 * BLOCK_TOLERANCE}, {"block_speed": math.nan}, {"flow": 0.0}])
def test_each_condition_restarts_the_window(broken):
    w = SurfaceWob()
    t = feed(w, 0.0, ZERO_TIME - 1.0)
    t = feed(w, t, 0.5, hook_load=2.0e6, **broken)  # these samples never count
    assert w.zeroing
    t = feed(w, t, ZERO_TIME - 1.0)
    assert w.zeroing  # the window restarted after the broken samples
    feed(w, t, 1.1)
    assert w.zero == 1.0e6


def test_the_speed_and_the_flow_must_be_held():
    w = SurfaceWob()
    t = feed(w, 0.0, 5.0)
    t = feed(w, t, 0.1, speed=13.0)  # 8 % off the window's mean: a new window from here
    t = feed(w, t, ZERO_TIME - 0.2, speed=13.0)
    assert w.zeroing
    feed(w, t, 0.2, speed=13.0, flow=0.0302)  # the flow within 5 %: the window holds
    assert not w.zeroing


def test_a_request_keeps_the_old_zero_until_the_new_one_is_taken():
    w = SurfaceWob()
    t = feed(w, 0.0, ZERO_TIME + 0.1)
    w.request()
    t = feed(w, t, ZERO_TIME - 1.0, hook_load=1.1e6)
    assert w.zero == 1.0e6 and w.zeroing
    feed(w, t, 1.1, hook_load=1.1e6)
    assert w.zero == 1.1e6 and not w.zeroing


SECONDS, WINDOW = 200.0, 100.0  # s: each run, and the steady drilling at its end


@functools.cache
def surface_and_exact_wob(preset, noise):
    """The auto-driller at 60 kN on the hook load (``measurements: surface``) from off
    bottom: means over the last WINDOW s of the surface WOB of the controller's estimator,
    of the exact hook load's WOB (the exact off-bottom hook load at rest less the exact hook
    load) and of the exact WOB at the bit."""
    changes = {"sensors.enabled": True}
    if not noise:
        changes["sensors.hook_load.noise"] = 0.0
    config = load_rig_config(str(ROOT / "config" / preset)).with_updates(changes)
    readings = []
    rows = closed_loop(SECONDS, {"mode": "constant",
                                 "setpoint": config.values["drive.speed_setpoint"],
                                 "hoist_mode": "autodriller", "wob_setpoint": 60.0e3,
                                 "wob_source": "hook_load", "measurements": "surface",
                                 "control_rate_hz": 10.0}, config, every=100,
                       readings=readings)
    estimator = SurfaceEstimator()
    surface = []
    for t, topic, value in readings:
        estimator.on_message(topic, t, value)
        if topic == "surface/hook_load" and t > SECONDS - WINDOW:
            surface.append(estimator.hook_zero.wob(value))
    steady = rows[rows[:, 0] > SECONDS - WINDOW]
    assert steady[:, C["wob"]].min() > 20.0e3  # drilling, on bottom all the window
    hook_load_wob = rows[0, C["hook_load"]] - steady[:, C["hook_load"]]
    return (float(np.mean(surface)), float(np.mean(hook_load_wob)),
            float(np.mean(steady[:, C["wob"]])))


NOISE = pytest.mark.parametrize("noise", [False, True], ids=["no noise", "noise"])


@NOISE
@pytest.mark.parametrize("preset", ["drilling_vertical.yaml", "drilling_deviated.yaml",
                                    "drilling_build_hold.yaml", "drilling_motor.yaml"])
def test_the_zero_gives_the_exact_hook_loads_wob_within_one_percent(preset, noise):
    surface, hook_load_wob, _ = surface_and_exact_wob(preset, noise)
    assert surface == pytest.approx(hook_load_wob, rel=0.01), (surface, hook_load_wob)


@NOISE
@pytest.mark.parametrize("preset", ["drilling_vertical.yaml", "drilling_motor.yaml"])
def test_the_surface_wob_is_the_bits_within_one_percent_in_a_vertical_well(preset, noise):
    """(In the deviated presets the wall's drag on the string sliding down at the ROP
    lowers the hook load by about 2 % of the WOB more than the bit takes: no zero taken
    with the block still contains it; docs/controllers.md.)"""
    surface, _, bit = surface_and_exact_wob(preset, noise)
    assert surface == pytest.approx(bit, rel=0.01), (surface, bit)

